"""The recognizer's settings as typed, frozen objects, its named presets and its lists.

:class:`FeatureConfig` holds every choice of the per-frame feature extraction
(:func:`~jsl.recognizer.features.extract_frames`), :class:`HmmConfig` the HMM training
(:class:`~jsl.recognizer.hmm.HmmSignClassifier`); a
:class:`~jsl.recognizer.pipeline.SignRecognizer` is composed of one of each.
:data:`PRESETS` names complete recognizer settings: ``"proposed"`` (the project's best,
:class:`~jsl.recognizer.pipeline.SignRecognizer`'s default), ``"paper"`` (the paper's
pipeline exactly, §III) and ``"conventional"`` (the Sato et al. baseline, §IV).

Every list of names the recognizer accepts is defined here once (:data:`METHODS`,
:data:`SUBSETS`, :data:`ARM_VARIANTS`, :data:`FILLS`, :data:`DESCRIPTORS`,
:data:`SYSTEMS`); the command line reads its choices from here (and the sensor names from
:mod:`jsl.core.sensors`). This module imports no OpenCV, scikit-learn or hmmlearn.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Literal, get_args

from .arm import ARM_VARIANTS, ArmVariant
from .crop import HAND_SIZE_MM
from jsl.core.recording import INFERRED

__all__ = ["FeatureConfig", "HmmConfig", "PRESETS", "PROPOSED_FEATURES", "HAND_BLOCKS_SETTINGS",
           "FARTHER_FACTORS",
           "SYSTEMS", "PROTOCOLS", "METHODS", "SUBSETS", "ARM_VARIANTS", "FILLS", "DESCRIPTORS",
           "Subset"]

Fill = Literal["hold", "interpolate", "zero"]
Method = Literal["proposed", "conventional"]
Subset = Literal["both", "arm", "hand"]
Descriptor = Literal["blocks", "hog", "hog-box"]

#: Feature methods: the paper's depth features, or the 2-D appearance baseline.
METHODS: tuple[str, ...] = get_args(Method)
#: Feature groups that can feed the HMMs (:class:`~jsl.recognizer.pipeline.SignRecognizer`
#: ``subset``): arm and hand features together, or one group alone.
SUBSETS: tuple[str, ...] = get_args(Subset)
#: How invalid joints and hand features are filled over time.
FILLS: tuple[str, ...] = get_args(Fill)
#: Stage 4's descriptor kinds (:func:`~jsl.recognizer.descriptor.hand_descriptor`): the
#: paper's block sums (eqs. 8-11), histograms of oriented depth gradients in cells
#: normalised over blocks of cells (departure, HOG-like), or those histograms of the
#: hand's box stretched to fill the patch, followed by the box's size (departure).
DESCRIPTORS: tuple[str, ...] = get_args(Descriptor)
#: Options only the proposed method reads; with ``method="conventional"`` they must keep
#: their defaults (a set value would be silently ignored).
_PROPOSED_ONLY = ("arm_variant", "hand_position", "smooth_frames", "hand_point")


class _Settings:
    """What the settings dataclasses share: their field names and a JSON-ready dict."""

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class FeatureConfig(_Settings):
    """Every choice of the per-frame feature extraction (all have the paper's value or a
    documented default). Field names are the keyword options of
    :func:`~jsl.recognizer.features.extract_frames`.

    Attributes
    ----------
    method : {"proposed", "conventional"}
        The paper's features or the Sato et al. baseline (:mod:`jsl.recognizer.conventional`).
    arm_variant : {"paper", "atan2", "unit"}
        Stage 3 variant (:func:`jsl.recognizer.arm.arm_angles_rad`).
    hand_size_mm : float
        Stage 1 window side in the world (250 mm).
    bin_mm, gate_behind_joint_mm, max_behind_joint_mm, min_gap_mm
        Stage 2 options (:func:`jsl.recognizer.segment.segment_hand`).
    use_user_mask : bool
        Restrict segmentation to the recording's user mask when it has one.
    out_size, n_blocks, gradient_on, normalize
        Stage 4 options (:func:`jsl.recognizer.descriptor.hand_descriptor`).
    descriptor : {"blocks", "hog", "hog-box"}
        Stage 4: the paper's 8 x 8 block sums Σdx, Σdy, Σ|dx|, Σ|dy| (eqs. 8-11) or,
        departure, histograms of oriented depth gradients in ``n_blocks`` x
        ``n_blocks`` cells normalised over 2 x 2 blocks of cells
        (:func:`~jsl.recognizer.descriptor.gradient_histograms`), which keep edge
        directions apart that the block sums add up; ``"hog-box"``, departure, takes
        them of the segmented hand's box in the rotated window stretched to fill the
        patch, and appends the box's size, the hand's area and its depth extent
        (:func:`~jsl.recognizer.descriptor.hand_descriptor`).
    n_bins, signed_bins : int, bool
        ``descriptor="hog"`` or ``"hog-box"``: orientation bins, over the full circle
        (signed, a depth gradient's sign says which side is nearer) or half of it.
    min_hand_px : int
        Fewer segmented pixels than this marks the hand invalid in that frame.
    min_forearm_px : float
        Shorter elbow→hand image vectors do not define an orientation; the hand's
        previous orientation is used (−π/2, no rotation, before the first one).
    min_state : int
        Lowest tracking state treated as valid (1 = inferred, 2 = tracked only).
    joint_fill, hand_fill : {"hold", "interpolate", "zero"}
        How invalid joints and invalid hand features are filled.
    hand_position : bool
        Proposed method, departure: append the hands' positions relative to
        SHOULDER_CENTER in units of the recording's median shoulder width (their mean
        and half difference, :func:`~jsl.recognizer.features.hand_positions`) and their
        frame differences (12 values). Where a sign is made (face, chest, belly) is part
        of it, and the paper's angles only see it through the arm's shape; these values are
        invariant to the sensor distance and the signer's size, like the angles.
    keypoint : {"joint", "tip"}
        Where stage 1 centres the crop: the hand joint (the paper) or, departure, a
        keypoint measured on the segmented hand itself ``tip_offset_mm`` back from
        its far end (:func:`~jsl.recognizer.hand.tip_keypoint_m`), which the skeleton's
        noise does not move.
    tip_offset_mm : float
        See ``keypoint``: about half a hand length.
    tip_search_mm : float or None
        With ``keypoint="tip"``: side of the first window, the one the keypoint is
        searched in (None: ``hand_size_mm``, and the hand is cropped and segmented
        again around the keypoint). A hand joint a few centimetres off (the tracker's
        per-sequence bias) cuts the fingertips out of a 250 mm window centred on it, and
        the keypoint then lands short of them by as much. With a search window, the
        final ``hand_size_mm`` window around the keypoint takes its mask from the search
        window's segmentation: one segmentation per hand.
    hand_point : {"joint", "measured"}
        Proposed method, departure: the hand point of the arm features (eqs. 3-4 and
        ``hand_position``): the skeleton's hand joint (the paper) or, with
        ``keypoint="tip"``, the keypoint measured on the segmented hand in the depth
        image, interpolated over frames where the hand was not measured (the joint where
        it never was). A Kinect v1 hand joint is off by several centimetres for a whole
        sequence (kinect_models.md §4.4-4.5) and that offset turns the forearm angles by
        10-15°; the depth image places the hand to a few millimetres.
    hand_smooth_frames : int
        Departure: centred moving average of each hand's descriptor over this many
        frames (1 = off, the paper): a handshape is held for many frames while the
        per-frame descriptor carries sensor noise.
    orientation : {"elbow", "blob"}
        Stage 4's orientation: the elbow→hand angle in the image (the paper) or,
        departure, the segmented blob's principal axis pointed away from the elbow
        (:func:`~jsl.recognizer.hand.blob_axis`), which skeleton noise does not turn.
    smooth_frames : int
        Proposed method, departure: centred moving average of the (filled) skeleton over
        this many frames before the arm features (1 = off, the paper). Kinect skeletons
        are noisy frame to frame, and the angular velocities of eq. 7 amplify it; the
        SDK's own output is usually smoothed too (kinect_models.md §4.3).
    patch_sigma_px : float
        Departure (0 = off): Gaussian smoothing of the hand's depth in the normalised
        patch, over hand pixels only (``sigma_px`` of
        :func:`~jsl.recognizer.descriptor.normalize_hand`), against the steps of the
        disparity quantization.
    edge_step_mm : float
        Departure (0 = off, the paper's rule): the background of the normalised patch is
        put this far behind the hand's far-most pixel
        (:func:`~jsl.recognizer.descriptor.normalize_hand`), so the silhouette, which the
        segmentation measures more reliably than the hand's depth relief (a few
        disparity steps at 3 m), gives the descriptor's edge gradients a fixed weight.
    component : {"all", "nearest"}
        Stage 2: keep Otsu's whole near class (the paper) or, departure, only its
        connected part nearest to the keypoint
        (:func:`~jsl.recognizer.segment.nearest_component`), which drops the other hand when
        the hands are side by side or one above the other.
    axes_unit : {"px", "crop"}
        Conventional method: ellipse axes in image pixels (2-D, as the baseline) or as a
        fraction of the crop side.
    centroid_velocity : bool
        Conventional method: add frame differences of the hand centroids.
    """

    method: Method = "proposed"
    arm_variant: ArmVariant = "paper"
    hand_size_mm: float = HAND_SIZE_MM
    bin_mm: float = 1.0
    gate_behind_joint_mm: float | None = None
    max_behind_joint_mm: float | None = None
    min_gap_mm: float | None = None
    use_user_mask: bool = True
    out_size: int = 32
    n_blocks: int = 8
    gradient_on: Literal["hand", "all"] = "hand"
    normalize: Literal["l2"] | None = None
    descriptor: Descriptor = "blocks"
    n_bins: int = 8
    signed_bins: bool = True
    min_hand_px: int = 10
    min_forearm_px: float = 2.0
    min_state: int = INFERRED
    joint_fill: Fill = "interpolate"
    hand_fill: Fill = "hold"
    hand_position: bool = False
    smooth_frames: int = 1
    keypoint: Literal["joint", "tip"] = "joint"
    hand_smooth_frames: int = 1
    orientation: Literal["elbow", "blob"] = "elbow"
    tip_offset_mm: float = 90.0
    tip_search_mm: float | None = None
    hand_point: Literal["joint", "measured"] = "joint"
    patch_sigma_px: float = 0.0
    edge_step_mm: float = 0.0
    component: Literal["all", "nearest"] = "all"
    axes_unit: Literal["px", "crop"] = "px"
    centroid_velocity: bool = True

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {', '.join(METHODS)}, got {self.method!r}")
        for name in ("joint_fill", "hand_fill"):
            if getattr(self, name) not in FILLS:
                raise ValueError(f"{name} must be one of {', '.join(FILLS)}, "
                                 f"got {getattr(self, name)!r}")
        for name in ("smooth_frames", "hand_smooth_frames"):
            value = getattr(self, name)
            if value < 1 or value % 2 == 0:
                raise ValueError(f"{name} must be a positive odd number, got {value}")
        if self.hand_point not in ("joint", "measured"):
            raise ValueError(f"hand_point must be 'joint' or 'measured', got {self.hand_point!r}")
        if self.hand_point == "measured" and self.keypoint != "tip":
            raise ValueError("hand_point='measured' needs keypoint='tip' (the measured keypoint)")
        if self.tip_search_mm is not None and not self.tip_search_mm > 0:
            raise ValueError(f"tip_search_mm must be positive, got {self.tip_search_mm}")
        if not self.patch_sigma_px >= 0:
            raise ValueError(f"patch_sigma_px must be >= 0, got {self.patch_sigma_px}")
        if self.arm_variant not in ARM_VARIANTS:
            raise ValueError(f"arm_variant must be one of {', '.join(ARM_VARIANTS)}, "
                             f"got {self.arm_variant!r}")
        if self.method == "conventional":
            for name in _PROPOSED_ONLY:
                if getattr(self, name) != _DEFAULTS[name]:
                    raise ValueError(f"{name}={getattr(self, name)!r} is an option of the "
                                     "proposed method; the conventional baseline does not "
                                     "read it")
        if self.descriptor not in DESCRIPTORS:
            raise ValueError(f"descriptor must be one of {', '.join(DESCRIPTORS)}, got "
                             f"{self.descriptor!r}")
        if self.descriptor != "blocks" and (self.n_bins < 2 or self.n_blocks < 2):
            raise ValueError(f"descriptor={self.descriptor!r} needs n_bins >= 2 and "
                             f"n_blocks >= 2, got {self.n_bins} and {self.n_blocks}")
        if self.out_size % self.n_blocks:
            raise ValueError(f"out_size ({self.out_size}) must be a multiple of n_blocks "
                             f"({self.n_blocks})")



_DEFAULTS = {f.name: f.default for f in fields(FeatureConfig)}


@dataclass(frozen=True)
class HmmConfig(_Settings):
    """HMM training settings: the parameters of
    :class:`~jsl.recognizer.hmm.HmmSignClassifier` that do not depend on the data
    (see there for each; ``covar_scale`` and ``random_state`` are set by the recognizer).

    The paper gives 3 states and 5 mixtures per sign model (§III-D) and nothing else;
    the rest are departures documented in :class:`~jsl.recognizer.hmm.HmmSignClassifier`.
    ``n_restarts`` is 1 here (the classifier's own default is 3): three EM starts cost
    three times the time and changed no Case 1 fold's accuracy in the experiments.
    """

    n_states: int = 3
    n_mix: int = 5
    covariance_type: Literal["diag", "spherical"] = "diag"
    n_iter: int = 100
    tol: float = 1e-2
    n_restarts: int = 1
    transmat_prior: float = 1.01
    weights_prior: float = 1.01
    means_weight: float = 0.01
    covars_prior: float = -1.0
    covars_weight: float = 0.01
    min_covar: float = 1e-2
    max_jump: int = 1
    standardize: bool = True
    implementation: Literal["log", "scaling"] = "log"

    def __post_init__(self) -> None:
        for name in ("n_states", "n_mix", "n_iter", "n_restarts", "max_jump"):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ValueError(f"{name} must be a positive whole number, got "
                                 f"{getattr(self, name)!r}")
        if self.covariance_type not in ("diag", "spherical"):
            raise ValueError(f"covariance_type must be 'diag' or 'spherical', got "
                             f"{self.covariance_type!r}")
        if self.implementation not in ("log", "scaling"):
            raise ValueError(f"implementation must be 'log' or 'scaling', got "
                             f"{self.implementation!r}")
        if not self.min_covar > 0 or not self.tol > 0:
            raise ValueError(f"min_covar and tol must be positive, got {self.min_covar}, "
                             f"{self.tol}")



#: The project's proposed method: the paper's pipeline with its documented departures,
#: each described where it is implemented (:class:`FeatureConfig`,
#: :mod:`jsl.recognizer.segment`, :mod:`jsl.recognizer.descriptor`,
#: :class:`~jsl.recognizer.pipeline.SignRecognizer`): atan2 arm angles, hand positions
#: relative to the shoulders, a 5-frame skeleton smoothing, a hand keypoint and
#: orientation measured on the depth image instead of taken from the noisy skeleton
#: (searched in a 400 mm window, and also the arm features' hand point), Otsu restricted
#: to 400 mm around the hand joint's depth and to 150 mm behind the hand, only the
#: connected part of the hand mask at the keypoint, a 30 mm silhouette step, and as the
#: hand's descriptor the oriented-gradient histograms of the segmented hand's box
#: stretched to the patch plus the box's size (``descriptor="hog-box"``, 9 signed bins),
#: the best of the descriptors measured on real Kinect v1 handshape crops
#: (``docs/handshape.md``).
PROPOSED_FEATURES = FeatureConfig(
    arm_variant="atan2", hand_position=True, smooth_frames=5, keypoint="tip",
    orientation="blob", gate_behind_joint_mm=400.0, max_behind_joint_mm=150.0,
    component="nearest", edge_step_mm=30.0, hand_point="measured", tip_search_mm=400.0,
    descriptor="hog-box", n_bins=9)

#: The ``"proposed"`` preset's earlier hand setting, as
#: :class:`~jsl.recognizer.pipeline.SignRecognizer` parameters to lay over it:
#: ``SignRecognizer.preset("proposed", **HAND_BLOCKS_SETTINGS)``. The paper's block sums
#: (eqs. 8-11) of the 250 mm window with the hand's depth smoothed (1.5 px), reduced by a
#: PCA to 16 values per hand.
HAND_BLOCKS_SETTINGS: dict[str, Any] = {
    "features": replace(PROPOSED_FEATURES, descriptor="blocks", n_bins=8, patch_sigma_px=1.5),
    "reduction": "pca", "n_pca": 16}

#: The ``"proposed"`` preset's training copies from farther away
#: (:func:`jsl.recognizer.augment.farther`): the paper's test distances, 2500 and
#: 3000 mm, over its training distance, 2000 mm. Not tuned.
FARTHER_FACTORS: tuple[float, ...] = (1.25, 1.5)

#: Named recognizer settings: every constructor parameter of
#: :class:`~jsl.recognizer.pipeline.SignRecognizer` but ``subset`` and ``random_state``.
#: ``"proposed"`` adds to :data:`PROPOSED_FEATURES` a PCA of each hand's descriptor to
#: 384 directions followed by a discriminant analysis of the training frames' signs to
#: 13 values per hand (``reduction="pca-lda"``), and separate arm and hand HMM streams
#: whose log-likelihoods are summed with the arm weighted 0.35, its Gaussians widened
#: 3x for scoring (chosen on the paper's dataset preset, seeds 0 and 1, checked on seeds
#: 2 and 3), and hand-only training copies of every recording as a sensor 1.25 and 1.5
#: times as far away would see it (:data:`FARTHER_FACTORS`). HMM topology, states and
#: mixtures stay the paper's in every preset.
PRESETS: dict[str, dict[str, Any]] = {
    "proposed": {"features": PROPOSED_FEATURES, "hmm": HmmConfig(), "n_pca": 13,
                 "pca_shared": False, "reduction": "pca-lda", "arm_weight": 0.35,
                 "arm_covar_scale": 3.0, "hand_covar_scale": 1.0,
                 "farther_factors": FARTHER_FACTORS},
    "paper": {"features": FeatureConfig(), "hmm": HmmConfig(), "n_pca": 8,
              "pca_shared": False, "reduction": "pca", "arm_weight": None,
              "arm_covar_scale": 1.0, "hand_covar_scale": 1.0, "farther_factors": ()},
    "conventional": {"features": FeatureConfig(method="conventional"), "hmm": HmmConfig(),
                     "n_pca": 8, "pca_shared": False, "reduction": "pca", "arm_weight": None,
                     "arm_covar_scale": 1.0, "hand_covar_scale": 1.0, "farther_factors": ()},
}

#: Case 1 cross-validation protocols of the experiment: leave one subject out, or leave
#: one repetition out (k-fold; the paper's reading).
PROTOCOLS: tuple[str, ...] = ("loso", "kfold")

#: The systems the experiment compares (Table IV's rows and this project's): name ->
#: preset. ``proposed_paper`` is the paper's exact pipeline, ``proposed`` adds the
#: project's departures.
SYSTEMS: dict[str, str] = {"proposed": "proposed", "proposed_paper": "paper",
                           "conventional": "conventional"}
