"""The whole recognizer (Fig. 1): recordings → per-frame features → PCA → one HMM per sign.

:class:`SignRecognizer` wires the stages and nothing else; it is composed of a
:class:`~jsl.recognizer.config.FeatureConfig` (the features) and a
:class:`~jsl.recognizer.config.HmmConfig` (the HMM training), plus the few settings of
its own (which feature groups, the PCA size, the stream weights). ``SignRecognizer()`` is
the project's best pipeline; :meth:`SignRecognizer.preset` gives the named settings of
:data:`~jsl.recognizer.config.PRESETS` (``"paper"``: the paper's pipeline exactly).

Its methods accept either :class:`~jsl.core.recording.Recording` objects (features are
extracted on the fly) or :class:`~jsl.recognizer.frames.FrameFeatures` made by
:func:`~jsl.recognizer.features.extract_features` with the same ``features`` config, so
experiment code can extract once and reuse the features across folds. Nothing is cached
on disk.

HMM input dimension per frame:

==============  ======================  ============================  ==========
method          subset="both"           "arm"                         "hand"
==============  ======================  ============================  ==========
paper           16 + 2·n_pca = 32       16 (24 for arm_variant unit)  2·n_pca = 16
proposed        28 + 2·16 = 60          28                            32
conventional    12 + 8 = 20             8 (4 without velocity)        12
==============  ======================  ============================  ==========
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from numbers import Integral, Real
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.metrics import accuracy_score
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted

from .augment import check_factor, farther
from .config import PRESETS, SUBSETS, FeatureConfig, HmmConfig
from .features import extract_features
from .frames import FrameFeatures
from .hmm import HmmSignClassifier, log_posterior
from .reduce import REDUCTIONS, HandPCA
from jsl.core.recording import Recording

__all__ = ["SignRecognizer"]

_DEFAULT = PRESETS["proposed"]


class SignRecognizer(ClassifierMixin, BaseEstimator):
    """Takimoto, Lee & Kanagawa (2013) sign recognizer, or the Sato et al. baseline.

    Parameters
    ----------
    features : FeatureConfig, default ``PRESETS["proposed"]["features"]``
        Every choice of the per-frame features, including ``method`` (``"proposed"``:
        the paper's depth features; ``"conventional"``: the 2-D appearance baseline).
    subset : {"both", "arm", "hand"}, default "both"
        Which feature groups feed the HMMs (see the module table). ``"arm"`` works on
        skeleton-only recordings (proposed; conventional needs intrinsics).
    hmm : HmmConfig, default ``HmmConfig()``
        HMM training (:class:`~jsl.recognizer.hmm.HmmSignClassifier`): 3 states and 5
        mixtures per sign, the paper's.
    n_pca : int, default 13
        Components per hand of the hand reduction (proposed method; the paper's 8 in the
        ``"paper"`` preset).
    pca_shared : bool, default False
        One PCA for both hands instead of one per hand.
    reduction : {"pca", "lda", "pca-lda"}, default "pca-lda"
        How the hand descriptors are reduced to ``n_pca`` values per hand
        (:class:`~jsl.recognizer.reduce.HandPCA` ``method``): the paper's PCA, or
        (departure) a linear discriminant analysis with each training frame labelled
        with its recording's sign, which keeps what separates the signs' hand shapes
        (at most ``n_signs − 1`` components; the rest are 0), on the descriptor
        (``"lda"``) or on its first 384 principal components (``"pca-lda"``,
        :data:`~jsl.recognizer.reduce.LDA_PRIOR_COMPONENTS`).
    arm_weight : float or None, default 0.35
        None: one HMM per sign on the concatenated per-frame vector (the paper). A
        number ``w`` (departure; ignored unless ``subset="both"``): two HMM streams per
        sign, one on the arm features and one on the hand features, each with the same
        topology, scored ``w · log p(arm) + log p(hand)``: a multi-stream HMM with fixed
        stream weights, as in audio-visual speech recognition. Each stream then
        decides where the other cannot: the arm paths of the handshape pairs are the
        same, and the hand shapes of compare and heavy are.
    arm_covar_scale, hand_covar_scale : float, default 3 and 1
        Departure (1 = off): the HMMs score with the variances of the arm features and
        of the hand features widened by these factors (``covar_scale`` of
        :class:`~jsl.recognizer.hmm.HmmSignClassifier`, per column, so also in the one HMM
        on both).
    farther_factors : tuple (or list) of float, default (1.25, 1.5)
        Departure (``()`` = off, the paper): :meth:`fit` also trains the hand reduction
        and the hand stream on a copy of each training recording per factor ``k``, on
        the pixel grid of a sensor ``k`` times as far away
        (:func:`jsl.recognizer.augment.farther`), so the coarser hands of a farther
        sensor are in the training data; 1.25 and 1.5 are the paper's test distances
        over its training distance. Copies are made of :class:`Recording` items only;
        pre-extracted features are used as given (:mod:`jsl.recognizer.experiment`
        extracts the copies' features itself and passes them with ``hand_only``).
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
    per hand fitted on valid training frames only (:class:`~jsl.recognizer.reduce.HandPCA`);
    filling of missing joints and hands (:mod:`jsl.recognizer.missing`); in the default
    (``"proposed"``) settings also those listed at :data:`~jsl.recognizer.config.PRESETS`.
    ``SignRecognizer.preset("paper")`` has the paper's settings wherever the paper gives
    one (3 states, 5 mixtures, 8 components per hand, 250 mm window, atan of ratios).
    """

    _parameter_constraints: dict = {
        "features": [FeatureConfig],
        "subset": [StrOptions(set(SUBSETS))],
        "hmm": [HmmConfig],
        "n_pca": [Interval(Integral, 1, None, closed="left")],
        "pca_shared": ["boolean"],
        "reduction": [StrOptions(set(REDUCTIONS))],
        "arm_weight": [Interval(Real, 0, None, closed="left"), None],
        "arm_covar_scale": [Interval(Real, 0, None, closed="neither")],
        "hand_covar_scale": [Interval(Real, 0, None, closed="neither")],
        "farther_factors": [tuple, list],
        "random_state": ["random_state"],
    }

    def __init__(self, features: FeatureConfig = _DEFAULT["features"], subset: str = "both",
                 hmm: HmmConfig = _DEFAULT["hmm"], n_pca: int = _DEFAULT["n_pca"],
                 pca_shared: bool = _DEFAULT["pca_shared"],
                 reduction: str = _DEFAULT["reduction"],
                 arm_weight: float | None = _DEFAULT["arm_weight"],
                 arm_covar_scale: float = _DEFAULT["arm_covar_scale"],
                 hand_covar_scale: float = _DEFAULT["hand_covar_scale"],
                 farther_factors: Sequence[float] = _DEFAULT["farther_factors"],
                 random_state: int | None = 0):
        self.features = features
        self.subset = subset
        self.hmm = hmm
        self.n_pca = n_pca
        self.pca_shared = pca_shared
        self.reduction = reduction
        self.arm_weight = arm_weight
        self.arm_covar_scale = arm_covar_scale
        self.hand_covar_scale = hand_covar_scale
        self.farther_factors = farther_factors
        self.random_state = random_state

    @classmethod
    def preset(cls, name: str, **params: Any) -> SignRecognizer:
        """A recognizer with the settings named ``name`` in
        :data:`~jsl.recognizer.config.PRESETS` (``"proposed"``, ``"paper"``,
        ``"conventional"``), ``params`` overriding single parameters."""
        if name not in PRESETS:
            raise ValueError(f"unknown preset {name!r}; choose from {', '.join(PRESETS)}")
        return cls(**{**PRESETS[name], **params})

    @property
    def method(self) -> str:
        """``features.method``: ``"proposed"`` or ``"conventional"``."""
        return self.features.method

    def to_json(self) -> dict[str, Any]:
        """The parameters as plain JSON values (configs as dicts); :meth:`from_json` inverts it."""
        params = self.get_params(deep=False)
        return {**params, "features": asdict(self.features), "hmm": asdict(self.hmm)}

    @classmethod
    def from_json(cls, params: dict[str, Any]) -> SignRecognizer:
        """The recognizer whose :meth:`to_json` is ``params``."""
        p = dict(params)
        p.setdefault("reduction", "pca")        # model files written before the options
        p["farther_factors"] = tuple(p.get("farther_factors", ()))
        return cls(**{**p, "features": FeatureConfig(**p["features"]),
                      "hmm": HmmConfig(**p["hmm"])})

    # ------------------------------------------------------------------ features
    def extract(self, recordings: Sequence[Recording]) -> list[FrameFeatures]:
        """``extract_features(recordings, self.features)``."""
        return extract_features(recordings, self.features)

    def _frames(self, X: Sequence[Recording | FrameFeatures]) -> list[FrameFeatures]:
        self._validate_params()
        for k in self.farther_factors:
            check_factor(k)
        if isinstance(X, (Recording, FrameFeatures)):
            raise ValueError("expected a list of recordings or FrameFeatures, got a single one")
        X = list(X)
        if not X:
            raise ValueError("no recordings given")
        want = self.features.to_dict()
        recs = [x for x in X if isinstance(x, Recording)]
        extracted = iter(extract_features(recs, self.features)) if recs else iter(())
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
        return self.subset in ("both", "hand")

    @staticmethod
    def _stacked_hands(frames: list[FrameFeatures]) -> NDArray[np.float32]:
        """Every frame's hand descriptors, one row per frame (both hands side by side)."""
        missing = [ff.source for ff in frames if ff.hand is None]
        if missing:
            raise ValueError(f"{missing[0]}: recording has no depth, so no hand features; "
                             "use subset='arm'")
        return np.concatenate([ff.hand.reshape(ff.n_frames, -1) for ff in frames])

    def _sequences(self, frames: list[FrameFeatures], stacked: NDArray[np.float32] | None = None
                   ) -> list[NDArray[np.float64]]:
        """Each item's HMM input; ``stacked``: :meth:`_stacked_hands` of ``frames`` if
        already made."""
        hands: list[NDArray[np.float64]] = []
        if self._uses_hand():
            hand = self._stacked_hands(frames) if stacked is None else stacked
            hand = (self.pca_.transform(hand) if self.pca_ is not None
                    else hand.astype(np.float64))         # one reduction for all frames
            hands = np.split(hand, np.cumsum([ff.n_frames for ff in frames])[:-1])
        seqs = []
        for i, ff in enumerate(frames):
            parts = [ff.arm] if self.subset in ("both", "arm") else []
            if hands:
                parts.append(hands[i])
            seqs.append(np.concatenate(parts, axis=1))
        return seqs

    # ------------------------------------------------------------------ fit / predict
    def fit(self, X: Sequence[Recording | FrameFeatures], labels: Sequence[Any] | None = None,
            *, hand_only: Sequence[bool] | None = None) -> SignRecognizer:
        """Fit the hand reduction (training frames only) and one HMM per sign.

        Parameters
        ----------
        X : list of Recording or FrameFeatures
        labels : sequence, optional
            One per item; default each recording's ``meta["sign"]``.
        hand_only : sequence of bool, optional
            One per item: True for an item that trains the hand reduction and the hand
            stream only (a copy whose arm features repeat another item's, such as
            :func:`jsl.recognizer.augment.farther`'s). With ``arm_weight`` set and
            ``subset="both"`` the arm stream is fitted on the other items; with
            ``subset="arm"`` these items are left out; otherwise they are used whole.
            The copies of ``farther_factors`` are added as such items.
        """
        if not isinstance(X, (Recording, FrameFeatures)):
            X = list(X)
        frames = self._frames(X)
        y = self._labels(frames, labels)
        flags = np.zeros(len(frames), bool) if hand_only is None else np.asarray(hand_only, bool)
        if flags.shape != (len(frames),):
            raise ValueError(f"hand_only must have one entry per recording ({len(frames)}), "
                             f"got shape {flags.shape}")
        copies = [(farther(x, k), label) for k in self.farther_factors
                  for x, label in zip(X, y)
                  if isinstance(x, Recording) and x.depth_mm is not None
                  ] if self._uses_hand() else []
        if copies:
            frames += self._frames([rec for rec, _ in copies])
            y = np.concatenate([y, [label for _, label in copies]])
            flags = np.concatenate([flags, np.ones(len(copies), bool)])
        arm_items = ~flags
        if self.subset == "arm":
            frames = [f for f, keep in zip(frames, arm_items) if keep]
            y, arm_items = y[arm_items], arm_items[arm_items]
        if self.subset != "hand" and not arm_items.any():
            raise ValueError("hand_only marks every recording; the arm needs some")
        self.pca_ = hand = None
        if self.method == "proposed" and self._uses_hand():
            hand = self._stacked_hands(frames)
            valid = np.concatenate([ff.hand_valid for ff in frames])
            frame_y = np.repeat(y, [ff.n_frames for ff in frames])
            self.pca_ = HandPCA(n_components=self.n_pca, n_hands=frames[0].hand.shape[1],
                                shared=self.pca_shared, method=self.reduction
                                ).fit(hand, frame_y, valid=valid)
        seqs = self._sequences(frames, hand)
        self.n_features_ = int(seqs[0].shape[1])
        self.n_arm_features_ = int(frames[0].arm.shape[1]) if self.subset != "hand" else 0
        streams = self._split_streams(seqs)
        k = self.n_arm_features_
        scale = np.repeat([float(self.arm_covar_scale), float(self.hand_covar_scale)],
                          [k, self.n_features_ - k])        # per column of the vector
        scales = [scale[:k], scale[k:]] if self._two_streams() else [scale]
        if len(streams) == 2:        # the arm stream on the items that are not hand-only
            streams[0] = [seq for seq, keep in zip(streams[0], arm_items) if keep]
        self.classifier_ = self._new_classifier(scales[0]).fit(
            streams[0], y[arm_items] if len(streams) == 2 else y)
        self.hand_classifier_ = (self._new_classifier(scales[1]).fit(streams[1], y)
                                 if len(streams) == 2 else None)
        self.classes_ = self.classifier_.classes_
        return self

    def _two_streams(self) -> bool:
        return self.arm_weight is not None and self.subset == "both"

    def _new_classifier(self, covar_scale: NDArray[np.float64]) -> HmmSignClassifier:
        return HmmSignClassifier(**self.hmm.to_dict(), covar_scale=covar_scale.tolist(),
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
        scores = self.decision_function(X)
        return self.classes_[np.argmax(scores, axis=1)]

    def predict_log_proba(self, X: Sequence[Recording | FrameFeatures]) -> NDArray[np.float64]:
        """Log posterior over signs with equal priors: the scores normalised per recording."""
        return log_posterior(self.decision_function(X))

    def predict_proba(self, X: Sequence[Recording | FrameFeatures]) -> NDArray[np.float64]:
        """Posterior over signs with equal priors, shape (n_recordings, n_classes); rows
        sum to 1 (``exp`` of :meth:`predict_log_proba`)."""
        return np.exp(self.predict_log_proba(X))

    def score(self, X: Sequence[Recording | FrameFeatures], labels: Sequence[Any] | None = None,
              sample_weight: Any = None) -> float:
        """Accuracy on ``X`` (labels default to ``meta["sign"]``)."""
        frames = self._frames(X)
        y = self._labels(frames, labels)
        return float(accuracy_score(y, self.predict(frames), sample_weight=sample_weight))

    # explicit names for pre-extracted features (same behaviour as the methods above)
    def fit_features(self, frames: Sequence[FrameFeatures], labels: Sequence[Any] | None = None,
                     *, hand_only: Sequence[bool] | None = None) -> SignRecognizer:
        """:meth:`fit` on features from :func:`extract_features` (settings are checked)."""
        return self.fit(frames, labels, hand_only=hand_only)

    def predict_features(self, frames: Sequence[FrameFeatures]) -> NDArray[Any]:
        """:meth:`predict` on pre-extracted features."""
        return self.predict(frames)

    def decision_function_features(self, frames: Sequence[FrameFeatures]) -> NDArray[np.float64]:
        """:meth:`decision_function` on pre-extracted features."""
        return self.decision_function(frames)
