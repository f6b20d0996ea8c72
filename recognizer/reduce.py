"""Stage 4's dimension reduction: the PCA of the hand descriptors (§III-C-2), 256 → 8 per hand.

:class:`HandPCA` is an sklearn transformer fitted on the valid hand frames of the
training recordings only; :func:`n_proposed_features` gives the HMM input dimension.
Departures from the paper: one PCA per hand (the paper does not say) fitted on measured
frames only (the paper does not discuss missing hands).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.decomposition import PCA
from sklearn.utils.validation import check_is_fitted

from .arm import ArmVariant, n_arm_features
from .frames import HANDS

__all__ = ["HandPCA", "n_proposed_features"]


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
                                 "cannot fit the hand-shape PCA (use subset='arm')")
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
