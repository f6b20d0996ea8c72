"""Stage 4's dimension reduction of the hand descriptors (§III-C-2): PCA, 256 → 8 per hand.

:class:`HandPCA` is an sklearn transformer fitted on the valid hand frames of the
training recordings only; :func:`n_proposed_features` gives the HMM input dimension.
Departures from the paper: one projection per hand (the paper does not say) fitted on
measured frames only (the paper does not discuss missing hands); optionally a linear
discriminant analysis on the frames' sign labels instead of the PCA
(``method="lda"``), which keeps the directions that separate the signs' hand shapes
rather than those of largest variance (pose, size and depth noise), or the same
analysis after a PCA to :data:`LDA_PRIOR_COMPONENTS` directions (``method="pca-lda"``,
the "Fisherfaces" order of Belhumeur, Hespanha & Kriegman, TPAMI 19(7), 1997), which
fits the discriminant on the descriptor's well-measured directions only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from scipy.linalg import eigh
from sklearn.covariance import ledoit_wolf_shrinkage
from sklearn.utils.validation import check_is_fitted

from .arm import ArmVariant, n_arm_features
from .frames import HANDS

__all__ = ["HandPCA", "REDUCTIONS", "n_proposed_features"]

#: Hand reductions: the paper's PCA, a linear discriminant analysis on frame labels, or
#: a PCA followed by that analysis.
REDUCTIONS: tuple[str, ...] = ("pca", "lda", "pca-lda")

#: ``method="pca-lda"``: principal directions kept before the discriminant analysis
#: (fewer where the training frames or the descriptor have fewer). Chosen on validation
#: frames of real Kinect v1 handshape crops (``docs/handshape.md``).
LDA_PRIOR_COMPONENTS = 384


class HandPCA(TransformerMixin, BaseEstimator):
    """Linear reduction of the hand descriptors, D → ``n_components`` per hand (§III-C-2).

    The paper's PCA, or (departure) a linear discriminant analysis of the frames' labels.
    Works on 2-D frame matrices: ``X`` of shape (n_frames, n_hands · D) with each hand's
    D values contiguous (``FrameFeatures.hand.reshape(T, -1)``).

    Parameters
    ----------
    n_components : int, default 8
        Components per hand (the paper's 8).
    n_hands : int, default 2
    shared : bool, default False
        False: one projection per hand (left and right hands play different roles in
        signing, the dominant hand moves more, so their principal shapes differ); True:
        one fitted on the valid frames of both hands.
    method : {"pca", "lda", "pca-lda"}, default "pca"
        ``"pca"``: the directions of largest variance (the paper). ``"lda"``
        (departure): Fisher's linear discriminant analysis of the labels ``y`` given
        to :meth:`fit` (in the recognizer, each frame gets its recording's sign), with
        a Ledoit-Wolf shrunk within-label covariance: the directions that separate the
        labels relative to their spread within a label, in units of that spread. At
        most ``n_labels − 1`` components. ``"pca-lda"`` (departure): the same analysis
        on the first :data:`LDA_PRIOR_COMPONENTS` principal components of the valid
        training frames, stored as one projection of the descriptor.

    Attributes
    ----------
    pcas_ : list of sklearn.decomposition.PCA
        One per hand (or one shared). Every method's projection is kept as a PCA
        object (``mean_``, ``components_``; for LDA the discriminant directions, not
        orthonormal), so transforming and saving a model do not depend on the method.
    n_features_in_ : int

    Notes
    -----
    ``fit`` takes ``valid`` (n_frames, n_hands) and uses only valid frames, so filled
    frames do not bias the components; fit it on training frames only. If a hand has
    fewer valid frames (or features, or labels) than ``n_components`` allows, the
    surplus output columns are 0 (the output dimension stays
    ``n_hands · n_components``). A hand without any valid training frame raises
    ValueError. Departures from the paper: the paper does not say whether the PCA is
    per hand or shared, nor how it treats missing hands; ``method="lda"``.
    """

    def __init__(self, n_components: int = 8, n_hands: int = 2, shared: bool = False,
                 method: str = "pca"):
        self.n_components = n_components
        self.n_hands = n_hands
        self.shared = shared
        self.method = method

    def _split(self, X: NDArray, keep_float32: bool = False) -> NDArray:
        """``X`` as (n_frames, n_hands, D), float64 (or float32 kept with ``keep_float32``)."""
        X = np.asarray(X)
        if not (keep_float32 and X.dtype == np.float32):
            X = X.astype(np.float64, copy=False)
        if X.ndim != 2 or X.shape[1] % self.n_hands:
            raise ValueError(f"X must have shape (n_frames, n_hands * D) with n_hands="
                             f"{self.n_hands}, got {X.shape}")
        if not np.isfinite(X).all():
            raise ValueError("X contains NaN or infinite values")
        return X.reshape(X.shape[0], self.n_hands, -1)

    def fit(self, X: NDArray, y: Any = None, valid: NDArray[np.bool_] | None = None) -> HandPCA:
        """Fit on the valid frames of ``X``; ``y`` (n_frames,): frame labels, needed for
        ``method="lda"`` and ignored by the PCA. Float32 descriptors (the extractor's)
        stay float32 for the discriminant's large products (:func:`_principal_directions`)."""
        if self.method not in REDUCTIONS:
            raise ValueError(f"method must be one of {', '.join(REDUCTIONS)}, got "
                             f"{self.method!r}")
        Xh = self._split(X, keep_float32=True)
        n, nh, d = Xh.shape
        valid = np.ones((n, nh), bool) if valid is None else np.asarray(valid, bool)
        if valid.shape != (n, nh):
            raise ValueError(f"valid must have shape ({n}, {nh}), got {valid.shape}")
        if self.method != "pca":
            if y is None:
                raise ValueError(f"HandPCA(method={self.method!r}) needs frame labels y")
            y = np.asarray(y)
            if y.shape != (n,):
                raise ValueError(f"y must have shape ({n},), got {y.shape}")
        groups = [np.arange(nh)] if self.shared else [np.array([h]) for h in range(nh)]
        self.pcas_ = []
        for g in groups:
            rows = np.concatenate([Xh[valid[:, h], h] for h in g])
            if rows.shape[0] == 0:
                names = ", ".join(HANDS[h] if nh == len(HANDS) else str(h) for h in g)
                raise ValueError(f"HandPCA: no valid training frames for hand(s) {names}; "
                                 "cannot fit the hand-shape reduction (use subset='arm')")
            if self.method != "pca":
                labels = np.concatenate([y[valid[:, h]] for h in g])
                prior = LDA_PRIOR_COMPONENTS if self.method == "pca-lda" else None
                self.pcas_.append(_lda_projection(rows, labels, self.n_components, prior))
            else:
                k = max(1, min(self.n_components, rows.shape[0], d))
                self.pcas_.append(PCA(n_components=k, svd_solver="full").fit(
                    rows.astype(np.float64, copy=False)))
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


def _lda_projection(rows: NDArray[np.float64], labels: NDArray[Any], n_components: int,
                    n_prior: int | None = None) -> PCA:
    """The discriminant directions of ``rows`` (n, D) for ``labels`` (n,), as a fitted PCA
    object (``mean_`` the rows' mean, ``components_`` the directions, ``whiten`` False).

    With ``n_prior``, the analysis runs on the rows' first ``n_prior`` principal
    components (at most ``min(n − 1, D)``) and its directions are mapped back to the
    descriptor, so the result is again one projection of the rows.

    Fisher's LDA on the standardised columns: the generalised eigenvectors of the
    between-label covariance against the within-label covariance, the latter shrunk
    towards a multiple of the identity by the Ledoit-Wolf amount (at least 1e-3), so
    it stays invertible with few frames or many columns. The directions are scaled to unit
    within-label variance. Columns constant over the rows (cells the hand never reaches)
    get weight 0. One label (nothing to discriminate) gives the PCA's first direction.
    """
    if n_prior is not None and min(n_prior, rows.shape[0] - 1) < rows.shape[1]:
        mean, directions = _principal_directions(rows, max(1, min(n_prior, rows.shape[0] - 1)))
        scores = (rows - mean.astype(rows.dtype)) @ directions.T.astype(rows.dtype)
        proj = _lda_projection(scores.astype(np.float64, copy=False), labels, n_components)
        proj.components_ = proj.components_ @ directions
        proj.mean_ = mean
        proj.n_features_in_ = rows.shape[1]
        return proj
    rows = rows.astype(np.float64, copy=False)
    mean = rows.mean(axis=0)
    scale = rows.std(axis=0)
    used = scale > 1e-9 * max(float(scale.max()), 1e-300)
    names, inverse = np.unique(labels, return_inverse=True)
    if names.size < 2 or not used.any():
        return PCA(n_components=1, svd_solver="full").fit(rows)
    z = (rows[:, used] - mean[used]) / scale[used]
    counts = np.bincount(inverse).astype(np.float64)
    means = np.zeros((names.size, z.shape[1]))
    np.add.at(means, inverse, z)
    means /= counts[:, None]
    within = z - means[inverse]
    n, d = z.shape
    s_w = within.T @ within / n
    s_b = (means * (counts / n)[:, None]).T @ means
    alpha = max(float(ledoit_wolf_shrinkage(within, assume_centered=True)), 1e-3)
    s_w = (1 - alpha) * s_w + alpha * (np.trace(s_w) / d) * np.eye(d)
    values, vectors = eigh(s_b, s_w)
    k = max(1, min(n_components, names.size - 1, d))
    top = np.argsort(values)[::-1][:k]
    components = np.zeros((k, rows.shape[1]))
    components[:, used] = (vectors[:, top] / scale[used][:, None]).T
    proj = PCA(n_components=k)
    proj.components_ = components
    proj.mean_ = mean
    proj.explained_variance_ = values[top]      # between / within variance per direction
    proj.n_components_ = k
    proj.n_features_in_ = rows.shape[1]
    proj.whiten = False
    return proj


def _principal_directions(rows: NDArray[np.float64], k: int
                          ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The mean of ``rows`` (n, D) and their ``k`` principal directions (k, D), largest
    variance first: exact, as a full PCA gives them.

    With at least as many frames as values, only the top ``k`` eigenvectors of the
    covariance are computed (2-4x cheaper than an SVD of the frames, and than all D
    eigenvectors); with fewer, the SVD. Float32 rows (descriptors, whose own precision
    is a few digits) give the covariance's product in float32, twice as fast; the mean
    and the eigenvectors are float64 either way.
    """
    mean = rows.mean(axis=0, dtype=np.float64)
    centred = rows - mean.astype(rows.dtype)
    n, d = rows.shape
    if n >= d:
        scatter = (centred.T @ centred).astype(np.float64, copy=False)
        _, vectors = eigh(scatter, subset_by_index=[d - k, d - 1], driver="evr")
        return mean, np.ascontiguousarray(vectors[:, ::-1].T)
    centred = centred.astype(np.float64, copy=False)
    return mean, np.linalg.svd(centred, full_matrices=False)[2][:k]


def n_proposed_features(features: str = "both", *, arm_variant: ArmVariant = "paper",
                        n_pca: int = 8, hand_position: bool = False) -> int:
    """Dimension of the proposed method's HMM input (32 for the paper's settings)."""
    arm = n_arm_features(arm_variant) + (12 if hand_position else 0)
    hand = len(HANDS) * n_pca
    return {"both": arm + hand, "arm": arm, "hand": hand}[features]
