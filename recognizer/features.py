"""Per-recording feature extraction (stages 1-4 wired per frame) and the PCA of stage 4.

:func:`extract_frames` turns one :class:`~jsl.core.recording.Recording` into
:class:`FrameFeatures`: per-frame arm features, raw per-hand features and per-frame
validity. :func:`extract_features` does it for a list (extract once, reuse across
folds). :class:`HandPCA` is the PCA 256 → 8 per hand of §III-C-2, an sklearn
transformer fitted on training frames only.

Handling of missing data (the paper says nothing about it):

- A joint is *invalid* in a frame when its tracking state is below ``min_state``
  (default 1: "inferred" joints are used, "not tracked" ones are not), when it is at
  exactly (0, 0, 0) (what the SDK and many datasets write for "no data") or when it is
  not finite. Invalid joint positions are filled over time (``joint_fill``: linear
  interpolation between valid frames, held at the ends; or hold-last-valid); a joint
  never valid in the recording is filled with zeros and the features of its arm are
  set to 0 in every frame.
- A hand is *invalid* in a frame when its joint is invalid, the crop is None (outside
  the image, behind the camera), or segmentation leaves fewer than ``min_hand_px``
  pixels. Its features are filled (``hand_fill``: hold the last valid frame, leading
  frames take the first valid one; or interpolate; or zeros); a hand never valid gets
  zeros. ``hand_valid`` records which frames were real.
- A recording without depth (``depth_mm is None``) gives arm features only
  (``hand is None``).
- With ``hand_point="measured"`` the arm features' hand point is the keypoint measured
  on the segmented hand; frames where the hand was not measured are interpolated
  between measured ones (held at the ends), and a hand never measured (or a recording
  without depth) keeps its filled hand joint.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from typing import Any, Literal

import cv2
import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from sklearn.utils.validation import check_is_fitted

from .arm import ARM_JOINTS, ARMS, ArmVariant, arm_features, n_arm_features
from .crop import HAND_SIZE_MM, HandCrop, crop_hand
from .descriptor import UP_RAD, hand_descriptor, n_descriptor_features
from jsl.core.recording import INFERRED, JOINT_INDEX, Intrinsics, Recording
from .segment import nearest_component, segment_hand

__all__ = ["FeatureConfig", "FrameFeatures", "HandPCA", "joint_validity", "fill_invalid",
           "fill_joints", "extract_frames", "extract_features", "hand_frame", "arm_block",
           "HANDS"]

#: Hand order of every (T, 2, ...) array (same as :data:`jsl.recognizer.arm.ARMS`).
HANDS: tuple[str, ...] = ARMS
_HAND_IDX = tuple(JOINT_INDEX[f"HAND_{s.upper()}"] for s in HANDS)
_ELBOW_IDX = tuple(JOINT_INDEX[f"ELBOW_{s.upper()}"] for s in HANDS)

Fill = Literal["hold", "interpolate", "zero"]
Method = Literal["proposed", "conventional"]


@dataclass(frozen=True)
class FeatureConfig:
    """Every choice of the per-frame feature extraction (all have the paper's value or a
    documented default). Field names are the keyword options of :func:`extract_frames`.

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
        and half difference, :func:`hand_positions`) and their frame differences
        (12 values). Where a sign is made (face, chest, belly) is part of it,
        and the paper's angles only see it through the arm's shape; these values are
        invariant to the sensor distance and the signer's size, like the angles.
    keypoint : {"joint", "tip"}
        Where stage 1 centres the crop: the hand joint (the paper) or, departure, a
        keypoint measured on the segmented hand itself ``tip_offset_mm`` back from
        its far end (:func:`_tip_keypoint_m`), which the skeleton's noise does not move.
    tip_offset_mm : float
        See ``keypoint``: about half a hand length.
    tip_search_mm : float or None
        With ``keypoint="tip"``: side of the first window, the one the keypoint is
        searched in (None: ``hand_size_mm``, and the hand is cropped and segmented
        again around the keypoint). A hand joint a few centimetres off (the tracker's
        per-sequence bias) cuts the fingertips out of a 250 mm window centred on it, and
        the keypoint then lands short of them by as much. With a search window, the
        final ``hand_size_mm`` window around the keypoint takes its mask from the search
        window's segmentation (:func:`_cut_from_search`): one segmentation per hand.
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
        (:func:`blob_axis`), which skeleton noise does not turn.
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
        if self.method not in ("proposed", "conventional"):
            raise ValueError(f"method must be 'proposed' or 'conventional', got {self.method!r}")
        for name in ("joint_fill", "hand_fill"):
            if getattr(self, name) not in ("hold", "interpolate", "zero"):
                raise ValueError(f"{name} must be 'hold', 'interpolate' or 'zero', "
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
        if self.out_size % self.n_blocks:
            raise ValueError(f"out_size ({self.out_size}) must be a multiple of n_blocks "
                             f"({self.n_blocks})")

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class FrameFeatures:
    """Per-frame features of one recording.

    Attributes
    ----------
    arm : ndarray of shape (T, D_arm), float64
        Proposed: arm angles and angular velocities (16 for ``"paper"``/``"atan2"``,
        24 for ``"unit"``). Conventional: hand centroids (u, v) in pixels and, with
        ``centroid_velocity``, their differences (8; 4 without velocity).
    hand : ndarray of shape (T, 2, D_hand), or None
        Proposed: raw descriptors (D_hand = 256). Conventional: 2-D shape features
        (D_hand = 6). Invalid frames already filled. None without depth.
    hand_valid : ndarray of shape (T, 2), bool
        Frames where the hand was really measured (``[:, 0]`` left, ``[:, 1]`` right).
    arm_valid : ndarray of shape (T, 2), bool
        Frames where shoulder, elbow and hand of the arm were all valid.
    label : str or None
        ``recording.meta["sign"]``.
    source : str
        The recording's source (file name).
    config : dict
        :class:`FeatureConfig` as a dict (checked when features are reused).
    """

    arm: NDArray[np.float64]
    hand: NDArray[np.float32] | None
    hand_valid: NDArray[np.bool_]
    arm_valid: NDArray[np.bool_]
    label: Any = None
    source: str = "<memory>"
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.arm.shape[0])

    @property
    def method(self) -> str:
        return str(self.config.get("method", "proposed"))


# --------------------------------------------------------------------------- missing data

def joint_validity(skeleton_m: NDArray[np.floating], tracking_state: NDArray[np.integer], *,
                   min_state: int = INFERRED) -> NDArray[np.bool_]:
    """Which joints are usable, per frame.

    Parameters
    ----------
    skeleton_m : ndarray of shape (T, 20, 3), metres
    tracking_state : ndarray of shape (T, 20), 0 / 1 / 2
    min_state : int, default 1 (inferred)

    Returns
    -------
    ndarray of shape (T, 20), bool
        ``tracking_state >= min_state`` and finite and not exactly (0, 0, 0).
    """
    sk = np.asarray(skeleton_m)
    return ((np.asarray(tracking_state) >= min_state) & np.isfinite(sk).all(axis=-1)
            & (sk != 0).any(axis=-1))


def fill_invalid(values: NDArray[np.floating], valid: NDArray[np.bool_], *,
                 mode: Fill = "hold") -> NDArray[np.floating]:
    """Fill the invalid frames of a per-frame array.

    Parameters
    ----------
    values : ndarray of shape (T, ...)
    valid : ndarray of shape (T,), bool
    mode : {"hold", "interpolate", "zero"}
        ``"hold"``: the last valid frame (frames before the first valid one take the
        first valid one); ``"interpolate"``: linear in the frame index between valid
        frames, held at both ends; ``"zero"``: 0.

    Returns
    -------
    ndarray like ``values`` (a copy). With no valid frame at all, zeros.
    """
    v = np.array(values, copy=True)
    valid = np.asarray(valid, dtype=bool)
    if valid.shape != v.shape[:1]:
        raise ValueError(f"valid must have shape ({v.shape[0]},), got {valid.shape}")
    if valid.all():
        return v
    if not valid.any() or mode == "zero":
        v[~valid] = 0
        return v
    t = np.arange(v.shape[0])
    idx_valid = np.flatnonzero(valid)
    if mode == "hold":
        last = np.maximum.accumulate(np.where(valid, t, -1))
        src = np.where(last >= 0, last, idx_valid[0])
        return v[src]
    if mode == "interpolate":
        flat = v.reshape(v.shape[0], -1).astype(np.float64)
        out = np.empty_like(flat)
        for j in range(flat.shape[1]):
            out[:, j] = np.interp(t, idx_valid, flat[idx_valid, j])
        return out.reshape(v.shape).astype(v.dtype, copy=False)
    raise ValueError(f"mode must be 'hold', 'interpolate' or 'zero', got {mode!r}")


def fill_joints(skeleton_m: NDArray[np.floating], tracking_state: NDArray[np.integer], *,
                min_state: int = INFERRED, mode: Fill = "interpolate",
                ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Fill invalid joints over time (see the module docstring).

    Returns
    -------
    filled_m : ndarray of shape (T, 20, 3), float64, metres
        Valid joints unchanged; invalid ones filled per joint with ``mode``; joints
        never valid are 0.
    valid : ndarray of shape (T, 20), bool
        :func:`joint_validity`.
    """
    sk = np.asarray(skeleton_m, dtype=np.float64)
    valid = joint_validity(sk, tracking_state, min_state=min_state)
    out = np.where(valid[..., None], sk, 0.0)
    for j in np.flatnonzero(~valid.all(axis=0)):
        out[:, j] = fill_invalid(out[:, j], valid[:, j], mode=mode)
    return out, valid


# --------------------------------------------------------------------------- the frame loop

def _config(config: FeatureConfig | None, options: dict[str, Any]) -> FeatureConfig:
    unknown = set(options) - set(FeatureConfig.names())
    if unknown:
        raise TypeError(f"unknown feature option(s): {', '.join(sorted(unknown))}; "
                        f"expected some of {', '.join(FeatureConfig.names())}")
    base = config if config is not None else FeatureConfig()
    return replace(base, **options) if options else base


def _segmented_hands(depth_mm: NDArray[np.uint16], user: NDArray[np.bool_] | None,
                     skeleton_m: NDArray[np.float64], valid: NDArray[np.bool_],
                     intr: Intrinsics, cfg: FeatureConfig,
                     ) -> Iterator[tuple[int, HandCrop, NDArray[np.bool_], NDArray[np.float64]]]:
    """Yield ``(hand, crop, mask, point_m)`` for every hand of one frame that crops and
    segments; ``point_m`` (3,) is the skeleton-space point the crop is centred on (the
    keypoint measured on the hand for ``keypoint="tip"``, else the hand joint).

    ``skeleton_m`` (20, 3) and ``valid`` (20,) are that frame's raw joints and validity.
    """
    tip = cfg.keypoint == "tip"
    for h, j in enumerate(_HAND_IDX):
        if not valid[j]:
            continue
        point = skeleton_m[j]
        found = _crop_and_segment(depth_mm, point, intr, user, cfg,
                                  size_mm=cfg.tip_search_mm if tip else None)
        if found is None:
            continue
        crop, mask = found
        if tip:
            refined = _tip_keypoint_m(crop, mask, skeleton_m[_ELBOW_IDX[h]], intr, cfg)
            if refined is not None:
                point = refined
                found = (_cut_from_search(crop, mask, depth_mm, point, intr, user, cfg)
                         if cfg.tip_search_mm is not None
                         else _crop_and_segment(depth_mm, point, intr, user, cfg))
                if found is None:
                    continue
                crop, mask = found
        yield h, crop, mask, point


def _cut_from_search(search: HandCrop, search_mask: NDArray[np.bool_],
                     depth_mm: NDArray[np.uint16], point_m: NDArray[np.float64],
                     intr: Intrinsics, user: NDArray[np.bool_] | None, cfg: FeatureConfig,
                     ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """The ``hand_size_mm`` window at ``point_m`` with its mask cut out of the search
    window's segmentation (one Otsu per hand and frame instead of two); segmented anew
    only where the window reaches past the search window."""
    crop = crop_hand(depth_mm, point_m, intr, user_mask=user, hand_size_mm=cfg.hand_size_mm)
    if crop is None:
        return None
    g, s = crop.geometry, search.geometry
    r, c, k = g.row0 - s.row0, g.col0 - s.col0, g.side_px
    if not (0 <= r and 0 <= c and r + k <= s.side_px and c + k <= s.side_px):
        return _segment(crop, cfg)
    mask = search_mask[r:r + k, c:c + k]
    if cfg.max_behind_joint_mm is not None:     # now behind the keypoint, not the joint
        mask = mask & (crop.depth_mm <= g.joint_depth_mm + cfg.max_behind_joint_mm)
    return _usable(crop, mask, cfg)


def _crop_and_segment(depth_mm: NDArray[np.uint16], joint_m: NDArray[np.float64],
                      intr: Intrinsics, user: NDArray[np.bool_] | None, cfg: FeatureConfig,
                      size_mm: float | None = None,
                      ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """Stages 1-2 for one hand: the crop (side ``size_mm``, default ``cfg.hand_size_mm``)
    and its segmentation, or None if unusable."""
    crop = crop_hand(depth_mm, joint_m, intr, user_mask=user,
                     hand_size_mm=cfg.hand_size_mm if size_mm is None else size_mm)
    return None if crop is None else _segment(crop, cfg)


def _segment(crop: HandCrop, cfg: FeatureConfig) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """Stage 2 of one crop: ``(crop, mask)``, or None with too few hand pixels."""
    mask = segment_hand(crop.depth_mm, user_mask=crop.user_mask, bin_mm=cfg.bin_mm,
                        joint_depth_mm=crop.geometry.joint_depth_mm,
                        gate_behind_joint_mm=cfg.gate_behind_joint_mm,
                        max_behind_joint_mm=cfg.max_behind_joint_mm,
                        min_gap_mm=cfg.min_gap_mm)
    if cfg.component == "nearest":
        mask = nearest_component(mask, crop.geometry.center_in_crop_px)
    return _usable(crop, mask, cfg)


def _usable(crop: HandCrop, mask: NDArray[np.bool_], cfg: FeatureConfig,
            ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """``(crop, mask)``, or None with fewer than ``cfg.min_hand_px`` hand pixels."""
    return (crop, mask) if np.count_nonzero(mask) >= cfg.min_hand_px else None


def blob_axis(crop: HandCrop, mask: NDArray[np.bool_], elbow_px: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Principal axis of a segmented hand blob (image moments), pointing away from the elbow.

    Returns the blob's centroid ``(u, v)`` in image coordinates and the unit axis, or
    None for a degenerate blob.
    """
    m = cv2.moments(mask.view(np.uint8), binaryImage=True)
    if m["m00"] < 3:
        return None
    g = crop.geometry
    cu, cv = m["m10"] / m["m00"] + g.col0, m["m01"] / m["m00"] + g.row0
    theta = 0.5 * math.atan2(2 * m["mu11"], m["mu20"] - m["mu02"])
    au, av = math.cos(theta), math.sin(theta)
    eu, ev = float(elbow_px[0]), float(elbow_px[1])
    if math.isfinite(eu) and math.isfinite(ev) and au * (cu - eu) + av * (cv - ev) < 0:
        au, av = -au, -av
    return np.array([cu, cv]), np.array([au, av])


def _tip_keypoint_m(crop: HandCrop, mask: NDArray[np.bool_], elbow_m: NDArray[np.float64],
                    intr: Intrinsics, cfg: FeatureConfig) -> NDArray[np.float64] | None:
    """Departure (``keypoint="tip"``): a hand keypoint measured on the depth image.

    Kinect hand joints carry centimetres of bias and jitter, which shift the crop and
    (through the elbow) turn it. Here the segmented blob's principal axis (image
    moments), pointed away from the elbow, runs to the blob's far end (the 98th
    percentile along the axis, the fingertips); the keypoint is ``tip_offset_mm``
    back from there along the axis, at the blob's median depth. Back-projected to
    skeleton space so stage 1 can crop again around it.
    """
    found = blob_axis(crop, mask, intr.project(elbow_m))
    if found is None:
        return None
    centre, axis = found
    rows, cols = np.nonzero(mask)
    g = crop.geometry
    along = (cols + g.col0 - centre[0]) * axis[0] + (rows + g.row0 - centre[1]) * axis[1]
    k = 0.98 * (along.size - 1)             # np.percentile(along, 98), linear, by partition
    lo = int(k)
    hi = min(lo + 1, along.size - 1)
    part = np.partition(along, (lo, hi))
    reach = part[lo] + (part[hi] - part[lo]) * (k - lo)
    z_mm = _median(crop.depth_mm[mask])
    key = centre + axis * (reach - cfg.tip_offset_mm * intr.fx / z_mm)
    z_m = z_mm / 1000.0
    return np.array([(key[0] - intr.cx) * z_m / intr.fx, (intr.cy - key[1]) * z_m / intr.fy, z_m])


def _median(values: NDArray[np.generic]) -> float:
    """``np.median`` of a non-empty 1-D array, by partition (a fraction of its cost)."""
    k = values.size // 2
    if values.size % 2:
        return float(np.partition(values, k)[k])
    part = np.partition(values, (k - 1, k))
    return (float(part[k - 1]) + float(part[k])) / 2.0


def arm_validity(valid: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """(T, 2): frames where shoulder, elbow and hand of each arm are all valid."""
    return np.stack([valid[:, list(ARM_JOINTS[side])].all(axis=1) for side in ARMS], axis=1)


def moving_average(values: NDArray[np.floating], frames: int) -> NDArray[np.float64]:
    """Centred moving average over ``frames`` (odd) frames along axis 0, edges padded by
    repetition; ``frames=1`` returns the input."""
    if frames <= 1:
        return values
    half = frames // 2
    padded = np.concatenate([np.repeat(values[:1], half, axis=0), values,
                             np.repeat(values[-1:], half, axis=0)])
    csum = np.cumsum(padded, axis=0, dtype=np.float64)
    csum = np.concatenate([np.zeros_like(csum[:1]), csum])
    return (csum[frames:] - csum[:-frames]) / frames


def hand_positions(skeleton_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Where the two hands are, relative to SHOULDER_CENTER in shoulder widths: their mean
    and their half difference, and the frame differences of both.

    Returns (T, 12): (left + right) / 2 as (x, y, z), (left − right) / 2 as (x, y, z),
    then their frame differences (0 at the first frame). A departure from the paper
    (see :class:`FeatureConfig`). Mean and half difference rather than left and right:
    the HMMs' Gaussians are diagonal, so they cannot hold a correlation between two
    coordinates, and the two hands' correlation is what tells hands that move together
    (heavy: both lowered) from hands that move against each other (compare, size:
    like the pans of a balance). In this basis it becomes which coordinate varies.
    """
    sc = skeleton_m[:, JOINT_INDEX["SHOULDER_CENTER"]]
    width = np.median(np.linalg.norm(skeleton_m[:, JOINT_INDEX["SHOULDER_LEFT"]]
                                     - skeleton_m[:, JOINT_INDEX["SHOULDER_RIGHT"]], axis=1))
    width = width if np.isfinite(width) and width > 1e-3 else 1.0
    left = (skeleton_m[:, JOINT_INDEX["HAND_LEFT"]] - sc) / width
    right = (skeleton_m[:, JOINT_INDEX["HAND_RIGHT"]] - sc) / width
    rel = np.concatenate([(left + right) / 2, (left - right) / 2], axis=1)
    return np.concatenate([rel, np.diff(rel, axis=0, prepend=rel[:1])], axis=1)


def arm_block(skeleton_f: NDArray[np.float64], valid: NDArray[np.bool_], cfg: FeatureConfig,
              hand_points_m: NDArray[np.float64] | None = None,
              ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Stage 3 (and the hand positions) of a filled skeleton (T, 20, 3) with validity (T, 20).

    ``hand_points_m`` (T, 2, 3), NaN where not measured: the hands' measured keypoints,
    used instead of the hand joints when ``cfg.hand_point == "measured"``.
    Returns ``(arm, arm_valid)`` as in :class:`FrameFeatures`.
    """
    if cfg.hand_point == "measured" and hand_points_m is not None:
        skeleton_f = skeleton_f.copy()
        for h, j in enumerate(_HAND_IDX):
            seen = np.isfinite(hand_points_m[:, h, 0])
            if seen.any():
                skeleton_f[:, j] = fill_invalid(hand_points_m[:, h], seen, mode="interpolate")
    smoothed = moving_average(skeleton_f, cfg.smooth_frames)
    arm = arm_features(smoothed, variant=cfg.arm_variant)
    per = arm.shape[1] // len(ARMS)
    for a, side in enumerate(ARMS):
        if not valid[:, list(ARM_JOINTS[side])].any(axis=0).all():   # a joint never valid
            arm[:, a * per:(a + 1) * per] = 0.0
    arm_valid = arm_validity(valid)
    if cfg.hand_position:
        arm = np.concatenate([arm, hand_positions(smoothed)], axis=1)
    return arm, arm_valid


def _proposed_frames(rec: Recording, cfg: FeatureConfig) -> FrameFeatures:
    sk = np.asarray(rec.skeleton_m, dtype=np.float64)
    skf, valid = fill_joints(sk, rec.tracking_state, min_state=cfg.min_state,
                             mode=cfg.joint_fill)
    n = rec.n_frames
    hand_valid = np.zeros((n, len(HANDS)), bool)
    hand = None
    points = np.full((n, len(HANDS), 3), np.nan)
    if rec.depth_mm is not None:
        intr = rec.intrinsics
        assert intr is not None
        dim = n_descriptor_features(cfg.n_blocks)
        hand = np.zeros((n, len(HANDS), dim), np.float32)
        elbow_px = intr.project(skf[:, list(_ELBOW_IDX)])        # (T, 2, 2)
        elbow_known = valid[:, list(_ELBOW_IDX)].any(axis=0)    # elbow valid somewhere
        last_angle = [UP_RAD] * len(HANDS)
        user = rec.user_mask if cfg.use_user_mask else None
        for t in range(n):
            hand_valid[t] = hand_frame(rec.depth_mm[t], None if user is None else user[t],
                                       sk[t], valid[t], elbow_px[t], elbow_known, last_angle,
                                       intr, cfg, out=hand[t], points_out=points[t])
        for h in range(len(HANDS)):
            hand[:, h] = moving_average(
                fill_invalid(hand[:, h], hand_valid[:, h], mode=cfg.hand_fill),
                cfg.hand_smooth_frames)
    arm, arm_valid = arm_block(skf, valid, cfg, points)
    return FrameFeatures(arm, hand, hand_valid, arm_valid, rec.label, rec.source,
                         cfg.to_dict())


def hand_frame(depth_mm: NDArray[np.uint16], user_mask: NDArray[np.bool_] | None,
               skeleton_m: NDArray[np.float64], valid: NDArray[np.bool_],
               elbow_px: NDArray[np.float64], elbow_known: NDArray[np.bool_],
               last_angle: list[float], intr: Intrinsics, cfg: FeatureConfig, *,
               out: NDArray[np.float32], points_out: NDArray[np.float64] | None = None,
               ) -> NDArray[np.bool_]:
    """Stages 1, 2 and 4 for both hands of one frame (the proposed method's per-frame part).

    Writes each measured hand's raw descriptor into ``out`` (2, D) and returns which hands
    were measured, shape (2,). ``skeleton_m`` (20, 3) and ``valid`` (20,) are the frame's
    raw joints; ``elbow_px`` (2, 2) the elbows' pixels and ``elbow_known`` (2,) whether
    each elbow is usable at all (only for ``orientation="elbow"`` or a degenerate blob);
    ``last_angle`` (per hand, radians) is the orientation state carried between frames,
    updated in place. ``points_out`` (2, 3), if given, receives each measured hand's crop
    centre in skeleton space (:func:`_segmented_hands`); the other rows are left alone.
    """
    measured = np.zeros(len(HANDS), bool)
    for h, crop, mask, point in _segmented_hands(depth_mm, user_mask, skeleton_m, valid, intr,
                                                 cfg):
        if points_out is not None:
            points_out[h] = point
        g = crop.geometry
        angle = last_angle[h]
        blob = blob_axis(crop, mask, elbow_px[h]) if cfg.orientation == "blob" else None
        if blob is not None:
            angle = float(np.arctan2(blob[1][1], blob[1][0]))
        elif elbow_known[h]:
            du = g.center_px[0] - elbow_px[h, 0]
            dv = g.center_px[1] - elbow_px[h, 1]
            if np.isfinite(du) and np.isfinite(dv) and du * du + dv * dv >= \
                    cfg.min_forearm_px ** 2:
                angle = float(np.arctan2(dv, du))
        last_angle[h] = angle
        out[h] = hand_descriptor(crop.depth_mm, angle, mask=mask, out_size=cfg.out_size,
                                 n_blocks=cfg.n_blocks, center_px=g.center_in_crop_px,
                                 side_px=g.side_exact_px, gradient_on=cfg.gradient_on,
                                 normalize=cfg.normalize, edge_step_mm=cfg.edge_step_mm,
                                 sigma_px=cfg.patch_sigma_px)
        measured[h] = True
    return measured


def extract_frames(recording: Recording, config: FeatureConfig | None = None,
                   **options: Any) -> FrameFeatures:
    """Per-frame features of one recording (stages 1-4 of §III, per frame).

    Parameters
    ----------
    recording : Recording
    config : FeatureConfig, optional
        All extraction choices; default :class:`FeatureConfig` ().
    **options
        Overrides of single :class:`FeatureConfig` fields, e.g. ``method="conventional"``,
        ``arm_variant="atan2"``.

    Returns
    -------
    FrameFeatures
        Proposed: ``arm`` (T, 16) (``"unit"``: (T, 24)), ``hand`` (T, 2, 256) raw
        descriptors or None without depth, validity masks. Conventional: see
        :func:`jsl.recognizer.conventional.conventional_frames`.

    Notes
    -----
    Per frame and hand: stage 1 :func:`~jsl.recognizer.crop.crop_hand` (§III-B, eqs. 1-2),
    stage 2 :func:`~jsl.recognizer.segment.segment_hand` (§III-B), orientation from the
    projected elbow and hand joints (§III-C-2, Fig. 6), stage 4
    :func:`~jsl.recognizer.descriptor.hand_descriptor` (eqs. 8-11); per recording, stage 3
    :func:`~jsl.recognizer.arm.arm_features` (eqs. 3-7). Missing data never raises: see the
    module docstring for what each case gives.

    Departures from the paper: (I) missing joints and hands are filled over time and
    flagged (the paper does not discuss them); (II) the descriptor resamples the exact
    250 mm window around the sub-pixel joint projection (the integer crop only bounds
    it); (III) a forearm shorter than ``min_forearm_px`` in the image (pointing at the
    camera) has no defined orientation, so the hand's previous orientation is kept.
    """
    cfg = _config(config, options)
    if cfg.method == "conventional":
        from .conventional import conventional_frames
        return conventional_frames(recording, cfg)
    return _proposed_frames(recording, cfg)


def extract_features(recordings: Sequence[Recording], config: FeatureConfig | None = None,
                     **options: Any) -> list[FrameFeatures]:
    """:func:`extract_frames` for each recording, in order (extract once, reuse across folds).

    ``method`` is one of the ``options`` (``"proposed"`` or ``"conventional"``).
    """
    cfg = _config(config, options)
    return [extract_frames(rec, cfg) for rec in recordings]


# --------------------------------------------------------------------------- stage 4 PCA

class HandPCA(TransformerMixin, BaseEstimator):
    """PCA of the hand descriptors, 256 → ``n_components`` per hand (§III-C-2).

    Works on 2-D frame matrices: ``X`` of shape (n_frames, n_hands · D) with each hand's
    D values contiguous (``FrameFeatures.hand.reshape(T, -1)``).

    Parameters
    ----------
    n_components : int, default 8
        Components per hand (the paper's 8).
    n_hands : int, default 2
    shared : bool, default False
        False: one PCA per hand (left and right hands play different roles in signing,
        the dominant hand moves more, so their principal shapes differ); True: one PCA
        fitted on the valid frames of both hands.

    Attributes
    ----------
    pcas_ : list of sklearn.decomposition.PCA
        One per hand (or one shared).
    n_features_in_ : int

    Notes
    -----
    ``fit`` takes ``valid`` (n_frames, n_hands) and uses only valid frames, so filled
    frames do not bias the components; fit it on training frames only. If a hand has
    fewer valid frames (or features) than ``n_components``, the surplus output columns
    are 0 (the output dimension stays ``n_hands · n_components``). A hand without any
    valid training frame raises ValueError. Departure from the paper: the paper does
    not say whether the PCA is per hand or shared, nor how it treats missing hands.
    """

    def __init__(self, n_components: int = 8, n_hands: int = 2, shared: bool = False):
        self.n_components = n_components
        self.n_hands = n_hands
        self.shared = shared

    def _split(self, X: NDArray) -> NDArray:
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] % self.n_hands:
            raise ValueError(f"X must have shape (n_frames, n_hands * D) with n_hands="
                             f"{self.n_hands}, got {X.shape}")
        if not np.isfinite(X).all():
            raise ValueError("X contains NaN or infinite values")
        return X.reshape(X.shape[0], self.n_hands, -1)

    def fit(self, X: NDArray, y: Any = None, valid: NDArray[np.bool_] | None = None) -> HandPCA:
        Xh = self._split(X)
        n, nh, d = Xh.shape
        valid = np.ones((n, nh), bool) if valid is None else np.asarray(valid, bool)
        if valid.shape != (n, nh):
            raise ValueError(f"valid must have shape ({n}, {nh}), got {valid.shape}")
        groups = [np.arange(nh)] if self.shared else [np.array([h]) for h in range(nh)]
        self.pcas_ = []
        for g in groups:
            rows = np.concatenate([Xh[valid[:, h], h] for h in g])
            if rows.shape[0] == 0:
                names = ", ".join(HANDS[h] if nh == len(HANDS) else str(h) for h in g)
                raise ValueError(f"HandPCA: no valid training frames for hand(s) {names}; "
                                 "cannot fit the hand-shape PCA (use features='arm')")
            k = max(1, min(self.n_components, rows.shape[0], d))
            self.pcas_.append(PCA(n_components=k, svd_solver="full").fit(rows))
        self.n_features_in_ = nh * d
        return self

    def transform(self, X: NDArray) -> NDArray[np.float64]:
        check_is_fitted(self, "pcas_")
        Xh = self._split(X)
        if Xh.shape[1] * Xh.shape[2] != self.n_features_in_:
            raise ValueError(f"X has {Xh.shape[1] * Xh.shape[2]} features, HandPCA was "
                             f"fitted with {self.n_features_in_}")
        out = np.zeros((Xh.shape[0], self.n_hands, self.n_components))
        for h in range(self.n_hands):
            pca = self.pcas_[0 if self.shared else h]
            out[:, h, :pca.n_components_] = pca.transform(Xh[:, h])
        return out.reshape(Xh.shape[0], -1)

    def get_feature_names_out(self, input_features: Any = None) -> NDArray[np.object_]:
        return np.array([f"{HANDS[h] if self.n_hands == 2 else h}_pc{i}"
                         for h in range(self.n_hands) for i in range(self.n_components)],
                        dtype=object)


def n_proposed_features(features: str = "both", *, arm_variant: ArmVariant = "paper",
                        n_pca: int = 8, hand_position: bool = False) -> int:
    """Dimension of the proposed method's HMM input (32 for the paper's settings)."""
    arm = n_arm_features(arm_variant) + (12 if hand_position else 0)
    hand = len(HANDS) * n_pca
    return {"both": arm + hand, "arm": arm, "hand": hand}[features]
