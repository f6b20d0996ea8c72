"""The whole recognizer (Fig. 1): recordings → per-frame features → PCA → one HMM per sign.

:class:`SignRecognizer` wires the stages and nothing else. Its methods accept either
:class:`~jsl.core.recording.Recording` objects (features are extracted on the fly)
or :class:`~jsl.recognizer.features.FrameFeatures` made by
:func:`~jsl.recognizer.features.extract_features` with the same settings
(:meth:`SignRecognizer.feature_config`), so experiment code can extract once and reuse
the features across folds. Nothing is cached on disk.

HMM input dimension per frame:

==============  ======================  ============================  ==========
method          features="both"         "arm"                         "hand"
==============  ======================  ============================  ==========
proposed        16 + 2·n_pca = 32       16 (24 for arm_variant unit)  2·n_pca = 16
conventional    12 + 8 = 20             8 (4 without velocity)        12
==============  ======================  ============================  ==========
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.metrics import accuracy_score
from sklearn.utils.validation import check_is_fitted

from .features import FeatureConfig, FrameFeatures, HandPCA, extract_features
from .hmm import HmmSignClassifier, log_posterior
from jsl.core.recording import Recording

__all__ = ["SignRecognizer"]

_FEATURES = ("both", "arm", "hand")


class SignRecognizer(ClassifierMixin, BaseEstimator):
    """Takimoto, Lee & Kanagawa (2013) sign recognizer, or the Sato et al. baseline.

    Parameters
    ----------
    method : {"proposed", "conventional"}, default "proposed"
        The paper's depth features (arm angles + gradient descriptor + PCA) or the 2-D
        appearance baseline (:mod:`jsl.recognizer.conventional`).
    features : {"both", "arm", "hand"}, default "both"
        Which feature groups feed the HMM (see the module table). ``"arm"`` works on
        skeleton-only recordings (proposed; conventional needs intrinsics).
    n_states, n_mix : int, default 3, 5
        HMM states per sign and Gaussians per state (the paper's).
    n_pca : int, default 8
        PCA components per hand (proposed method; the paper's 8).
    arm_variant : {"paper", "atan2", "unit"}, default "paper"
        Stage 3 variant (:func:`jsl.recognizer.arm.arm_angles_rad`).
    pca_shared : bool, default False
        One PCA for both hands instead of one per hand.
    standardize, n_restarts, n_iter, tol, min_covar, covars_weight, transmat_prior
        Passed to :class:`~jsl.recognizer.hmm.HmmSignClassifier`.
    arm_covar_scale, hand_covar_scale : float, default 1
        Departure (1 = off): the HMMs score with the variances of the arm features and
        of the hand features widened by these factors (``covar_scale`` of
        :class:`~jsl.recognizer.hmm.HmmSignClassifier`, per column, so also in the one HMM
        on both).
    hand_size_mm, gate_behind_joint_mm, max_behind_joint_mm, min_gap_mm, descriptor_size,
    n_blocks, descriptor_normalize, gradient_on, hand_fill, joint_fill, min_state, min_hand_px,
    axes_unit, centroid_velocity, hand_position, smooth_frames, keypoint, orientation,
    tip_offset_mm, tip_search_mm, hand_smooth_frames, edge_step_mm, component, hand_point,
    patch_sigma_px
        Feature options (:class:`~jsl.recognizer.features.FeatureConfig`;
        ``descriptor_size`` is ``out_size``, ``descriptor_normalize`` is ``normalize``).
    arm_weight : float or None, default None
        None: one HMM per sign on the concatenated per-frame vector (the paper). A
        number ``w`` (departure; ignored unless ``features="both"``): two HMM streams per sign,
        one on the arm features and one on the hand features, each with the same
        topology, scored ``w · log p(arm) + log p(hand)``: a multi-stream HMM with fixed
        stream weights, as in audio-visual speech recognition. Each stream then
        decides where the other cannot: the arm paths of the handshape pairs are the
        same, and the hand shapes of compare and heavy are.
    random_state : int or None, default 0
        Seeds the HMM training.

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
    pca_ : HandPCA or None
        Fitted on the valid hand frames of the training recordings only.
    classifier_ : HmmSignClassifier
        The HMMs on the whole per-frame vector, or (``arm_weight`` set) on the arm part.
    hand_classifier_ : HmmSignClassifier or None
        The hand-stream HMMs (``arm_weight`` set), else None.
    n_features_ : int
        Per-frame HMM input dimension (both streams together).
    n_arm_features_ : int
        How many leading columns of the per-frame vector are arm features.

    Notes
    -----
    The per-frame vector is ``[arm features, PCA(left hand), PCA(right hand)]``
    (§III-C; 32 values with the paper's settings, not the 36 its text states).

    Departures from the paper: per-feature standardisation before the HMMs, the HMM
    priors, floor and restarts (:class:`~jsl.recognizer.hmm.HmmSignClassifier`); one PCA
    per hand fitted on valid training frames only (:class:`~jsl.recognizer.features.HandPCA`);
    filling of missing joints and hands (:mod:`jsl.recognizer.features`). Where the paper
    gives a setting it is the default (3 states, 5 mixtures, 8 components per hand,
    250 mm window, atan of ratios); the departures are parameters (e.g.
    ``standardize=False``, ``n_restarts=1``, ``max_behind_joint_mm``, ``arm_variant``).
    """

    def __init__(self, method: str = "proposed", features: str = "both", n_states: int = 3,
                 n_mix: int = 5, n_pca: int = 8, arm_variant: str = "paper",
                 pca_shared: bool = False, standardize: bool = True, n_restarts: int = 3,
                 n_iter: int = 100, tol: float = 1e-2, min_covar: float = 1e-2,
                 covars_weight: float = 0.01, transmat_prior: float = 1.01,
                 arm_covar_scale: float = 1.0, hand_covar_scale: float = 1.0,
                 hand_size_mm: float = 250.0, gate_behind_joint_mm: float | None = None,
                 max_behind_joint_mm: float | None = None,
                 min_gap_mm: float | None = None, descriptor_size: int = 32,
                 n_blocks: int = 8, descriptor_normalize: str | None = None,
                 gradient_on: str = "hand", hand_fill: str = "hold",
                 joint_fill: str = "interpolate", min_state: int = 1, min_hand_px: int = 10,
                 axes_unit: str = "px", centroid_velocity: bool = True,
                 hand_position: bool = False, smooth_frames: int = 1,
                 keypoint: str = "joint", orientation: str = "elbow",
                 tip_offset_mm: float = 90.0, tip_search_mm: float | None = None,
                 hand_smooth_frames: int = 1,
                 edge_step_mm: float = 0.0, component: str = "all",
                 hand_point: str = "joint", patch_sigma_px: float = 0.0,
                 arm_weight: float | None = None, random_state: int | None = 0):
        self.method = method
        self.features = features
        self.n_states = n_states
        self.n_mix = n_mix
        self.n_pca = n_pca
        self.arm_variant = arm_variant
        self.pca_shared = pca_shared
        self.standardize = standardize
        self.n_restarts = n_restarts
        self.n_iter = n_iter
        self.tol = tol
        self.min_covar = min_covar
        self.covars_weight = covars_weight
        self.transmat_prior = transmat_prior
        self.arm_covar_scale = arm_covar_scale
        self.hand_covar_scale = hand_covar_scale
        self.hand_size_mm = hand_size_mm
        self.gate_behind_joint_mm = gate_behind_joint_mm
        self.max_behind_joint_mm = max_behind_joint_mm
        self.min_gap_mm = min_gap_mm
        self.descriptor_size = descriptor_size
        self.n_blocks = n_blocks
        self.descriptor_normalize = descriptor_normalize
        self.gradient_on = gradient_on
        self.hand_fill = hand_fill
        self.joint_fill = joint_fill
        self.min_state = min_state
        self.min_hand_px = min_hand_px
        self.axes_unit = axes_unit
        self.centroid_velocity = centroid_velocity
        self.hand_position = hand_position
        self.smooth_frames = smooth_frames
        self.keypoint = keypoint
        self.orientation = orientation
        self.tip_offset_mm = tip_offset_mm
        self.tip_search_mm = tip_search_mm
        self.hand_smooth_frames = hand_smooth_frames
        self.edge_step_mm = edge_step_mm
        self.component = component
        self.hand_point = hand_point
        self.patch_sigma_px = patch_sigma_px
        self.arm_weight = arm_weight
        self.random_state = random_state

    # ------------------------------------------------------------------ features
    def feature_config(self) -> FeatureConfig:
        """The :class:`FeatureConfig` these parameters mean (for :func:`extract_features`)."""
        return FeatureConfig(
            method=self.method, arm_variant=self.arm_variant, hand_size_mm=self.hand_size_mm,
            gate_behind_joint_mm=self.gate_behind_joint_mm,
            max_behind_joint_mm=self.max_behind_joint_mm, min_gap_mm=self.min_gap_mm,
            out_size=self.descriptor_size, n_blocks=self.n_blocks,
            gradient_on=self.gradient_on, normalize=self.descriptor_normalize,
            min_hand_px=self.min_hand_px, min_state=self.min_state,
            joint_fill=self.joint_fill, hand_fill=self.hand_fill, axes_unit=self.axes_unit,
            centroid_velocity=self.centroid_velocity,
            hand_position=self.hand_position and self.method == "proposed",
            smooth_frames=self.smooth_frames if self.method == "proposed" else 1,
            keypoint=self.keypoint, orientation=self.orientation,
            tip_offset_mm=self.tip_offset_mm, tip_search_mm=self.tip_search_mm,
            hand_smooth_frames=self.hand_smooth_frames,
            edge_step_mm=self.edge_step_mm, patch_sigma_px=self.patch_sigma_px,
            component=self.component,
            hand_point=self.hand_point if self.method == "proposed" else "joint")

    def extract(self, recordings: Sequence[Recording]) -> list[FrameFeatures]:
        """``extract_features(recordings, self.feature_config())``."""
        return extract_features(recordings, self.feature_config())

    def _frames(self, X: Sequence[Recording | FrameFeatures]) -> list[FrameFeatures]:
        if self.features not in _FEATURES:
            raise ValueError(f"features must be one of {_FEATURES}, got {self.features!r}")
        if isinstance(X, (Recording, FrameFeatures)):
            raise ValueError("expected a list of recordings or FrameFeatures, got a single one")
        X = list(X)
        if not X:
            raise ValueError("no recordings given")
        want = self.feature_config().to_dict()
        recs = [x for x in X if isinstance(x, Recording)]
        extracted = iter(extract_features(recs, self.feature_config())) if recs else iter(())
        out = []
        for x in X:
            if isinstance(x, Recording):
                out.append(next(extracted))
            elif isinstance(x, FrameFeatures):
                diff = sorted(k for k in set(want) | set(x.config)
                              if want.get(k) != x.config.get(k))
                if diff:
                    raise ValueError(f"{x.source}: features were extracted with other settings "
                                     f"({', '.join(f'{k}={x.config.get(k)!r}' for k in diff)};"
                                     f" this recognizer wants "
                                     f"{', '.join(f'{k}={want.get(k)!r}' for k in diff)})")
                out.append(x)
            else:
                raise TypeError(f"expected Recording or FrameFeatures, got {type(x).__name__}")
        return out

    def _uses_hand(self) -> bool:
        return self.features in ("both", "hand")

    def _sequences(self, frames: list[FrameFeatures]) -> list[NDArray[np.float64]]:
        seqs = []
        for ff in frames:
            parts = []
            if self.features in ("both", "arm"):
                parts.append(ff.arm)
            if self._uses_hand():
                if ff.hand is None:
                    raise ValueError(f"{ff.source}: recording has no depth, so no hand features;"
                                     " use features='arm'")
                hand = ff.hand.reshape(ff.n_frames, -1).astype(np.float64)
                parts.append(self.pca_.transform(hand) if self.pca_ is not None else hand)
            seqs.append(np.concatenate(parts, axis=1))
        return seqs

    # ------------------------------------------------------------------ fit / predict
    def fit(self, X: Sequence[Recording | FrameFeatures], labels: Sequence[Any] | None = None
            ) -> SignRecognizer:
        """Fit the PCA (training frames only) and one HMM per sign.

        Parameters
        ----------
        X : list of Recording or FrameFeatures
        labels : sequence, optional
            One per item; default each recording's ``meta["sign"]``.
        """
        frames = self._frames(X)
        y = self._labels(frames, labels)
        self.pca_ = None
        if self.method == "proposed" and self._uses_hand():
            missing = [ff.source for ff in frames if ff.hand is None]
            if missing:
                raise ValueError(f"{missing[0]}: recording has no depth, so no hand features; "
                                 "use features='arm'")
            hand = np.concatenate([ff.hand.reshape(ff.n_frames, -1) for ff in frames])
            valid = np.concatenate([ff.hand_valid for ff in frames])
            self.pca_ = HandPCA(n_components=self.n_pca, n_hands=frames[0].hand.shape[1],
                                shared=self.pca_shared).fit(hand, valid=valid)
        seqs = self._sequences(frames)
        self.n_features_ = int(seqs[0].shape[1])
        self.n_arm_features_ = int(frames[0].arm.shape[1]) if self.features != "hand" else 0
        streams = self._split_streams(seqs)
        k = self.n_arm_features_
        scale = np.repeat([float(self.arm_covar_scale), float(self.hand_covar_scale)],
                          [k, self.n_features_ - k])        # per column of the vector
        scales = [scale[:k], scale[k:]] if self._two_streams() else [scale]
        self.classifier_ = self._new_classifier(scales[0]).fit(streams[0], y)
        self.hand_classifier_ = (self._new_classifier(scales[1]).fit(streams[1], y)
                                 if len(streams) == 2 else None)
        self.classes_ = self.classifier_.classes_
        return self

    def _two_streams(self) -> bool:
        return self.arm_weight is not None and self.features == "both"

    def _new_classifier(self, covar_scale: NDArray[np.float64]) -> HmmSignClassifier:
        return HmmSignClassifier(
            n_states=self.n_states, n_mix=self.n_mix, n_iter=self.n_iter, tol=self.tol,
            n_restarts=self.n_restarts, transmat_prior=self.transmat_prior,
            covars_weight=self.covars_weight, min_covar=self.min_covar,
            covar_scale=covar_scale.tolist(), standardize=self.standardize,
            random_state=self.random_state)

    def _split_streams(self, seqs: list[NDArray[np.float64]]
                       ) -> list[list[NDArray[np.float64]]]:
        """[whole vectors], or [arm parts, hand parts] with ``arm_weight``."""
        if not self._two_streams():
            return [seqs]
        k = self.n_arm_features_
        return [[s[:, :k] for s in seqs], [s[:, k:] for s in seqs]]

    def score_sequences(self, sequences: Sequence[NDArray[np.floating]]) -> NDArray[np.float64]:
        """Per-sign scores of per-frame HMM inputs (:meth:`transform_sequences`), shape
        (n_sequences, n_classes): the log-likelihoods, or with ``arm_weight`` their
        weighted sum over the two streams."""
        check_is_fitted(self, "classifier_")
        streams = self._split_streams([np.asarray(s, dtype=np.float64) for s in sequences])
        scores = self.classifier_.decision_function(streams[0])
        if self.hand_classifier_ is not None:
            scores = self.arm_weight * scores + self.hand_classifier_.decision_function(streams[1])
        return scores

    @staticmethod
    def _labels(frames: list[FrameFeatures], labels: Sequence[Any] | None) -> NDArray[Any]:
        if labels is None:
            missing = [ff.source for ff in frames if ff.label is None]
            if missing:
                raise ValueError(f"{missing[0]}: no label (meta['sign']); pass labels=")
            return np.asarray([ff.label for ff in frames])
        y = np.asarray(labels)
        if y.shape != (len(frames),):
            raise ValueError(f"labels must have one entry per recording ({len(frames)}), got "
                             f"shape {y.shape}")
        return y

    def transform_sequences(self, X: Sequence[Recording | FrameFeatures]
                            ) -> list[NDArray[np.float64]]:
        """The per-frame HMM input of each item, list of (T_i, n_features_) arrays."""
        check_is_fitted(self, "classifier_")
        return self._sequences(self._frames(X))

    def decision_function(self, X: Sequence[Recording | FrameFeatures]) -> NDArray[np.float64]:
        """Per-sign log-likelihoods (:meth:`score_sequences`), shape (n_recordings, n_classes)."""
        return self.score_sequences(self.transform_sequences(X))

    def predict(self, X: Sequence[Recording | FrameFeatures]) -> NDArray[Any]:
        """The sign with the highest HMM likelihood for each recording."""
        return self.classes_[np.argmax(self.decision_function(X), axis=1)]

    def predict_log_proba(self, X: Sequence[Recording | FrameFeatures]) -> NDArray[np.float64]:
        """Log posterior over signs with equal priors: the scores normalised per recording."""
        return log_posterior(self.decision_function(X))

    def score(self, X: Sequence[Recording | FrameFeatures], labels: Sequence[Any] | None = None,
              sample_weight: Any = None) -> float:
        """Accuracy on ``X`` (labels default to ``meta["sign"]``)."""
        frames = self._frames(X)
        y = self._labels(frames, labels)
        return float(accuracy_score(y, self.predict(frames), sample_weight=sample_weight))

    # explicit names for pre-extracted features (same behaviour as the methods above)
    def fit_features(self, frames: Sequence[FrameFeatures], labels: Sequence[Any] | None = None
                     ) -> SignRecognizer:
        """:meth:`fit` on features from :func:`extract_features` (settings are checked)."""
        return self.fit(frames, labels)

    def predict_features(self, frames: Sequence[FrameFeatures]) -> NDArray[Any]:
        """:meth:`predict` on pre-extracted features."""
        return self.predict(frames)

    def decision_function_features(self, frames: Sequence[FrameFeatures]) -> NDArray[np.float64]:
        """:meth:`decision_function` on pre-extracted features."""
        return self.decision_function(frames)
