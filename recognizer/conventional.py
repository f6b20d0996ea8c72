"""The paper's baseline (§IV, ref. [5]: Sato, Shinoda & Furui, MIRU 2010): 2-D appearance features.

Hand shape is described by the ratio and an ellipse approximation of the segmented
hand, arm movement by the 2-D image coordinates of both hands' centroids; the same
HMM classifier is used. Hands are found and segmented exactly as in the proposed
method (stages 1-2), so the comparison isolates the features.

Feature list (per frame; hands in the order left, right):

=====  ===========================  =========================================================
index  name                         meaning
=====  ===========================  =========================================================
hand shape (``FrameFeatures.hand``, 6 per hand, 12 in all)
0      ``area_ratio``               hand pixels / window pixels (side_px²), dimensionless
1      ``major_axis``               full major axis of the moment ellipse, 4 √λ1
2      ``minor_axis``               full minor axis, 4 √λ2 (pixels, or fraction of the
                                    window side with ``axes_unit="crop"``)
3      ``cos_2phi``                 cos 2φ of the major axis angle φ (image coordinates)
4      ``sin_2phi``                 sin 2φ (φ and φ + π are the same ellipse)
5      ``eccentricity``             √(1 − λ2 / λ1), 0 for a disc
arm movement (``FrameFeatures.arm``, 4 per hand, 8 in all)
0, 1   ``u``, ``v``                 hand centroid in image pixels (column, row)
2, 3   ``du``, ``dv``               frame differences of the centroid (``centroid_velocity``)
=====  ===========================  =========================================================

Dimension: 12 + 8 = **20** (16 without velocities). The paper reports 58 for this
baseline, which its text does not explain (Sato et al. also used contour features that
the paper does not specify); 20 is what the listed features give.
"""

from __future__ import annotations

from typing import Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from .config import FeatureConfig
from .frames import HAND_JOINTS, HANDS, FrameFeatures
from .hand import segmented_hands
from .missing import arm_validity, fill_invalid, fill_joints
from jsl.core.recording import Recording

__all__ = ["SHAPE_FEATURES", "MOVEMENT_FEATURES", "hand_shape_features", "hand_centroid_px",
           "conventional_frames", "n_conventional_features"]

SHAPE_FEATURES = ("area_ratio", "major_axis", "minor_axis", "cos_2phi", "sin_2phi",
                  "eccentricity")
MOVEMENT_FEATURES = ("u", "v", "du", "dv")


def _moments(mask: NDArray[np.bool_]) -> dict[str, float]:
    return cv2.moments(mask.astype(np.uint8), binaryImage=True)


def hand_shape_features(mask: NDArray[np.bool_], *, axes_unit: Literal["px", "crop"] = "px",
                        ) -> NDArray[np.float64]:
    """2-D hand-shape features of the baseline: area ratio and moment ellipse.

    Parameters
    ----------
    mask : ndarray of shape (k, k), bool
        Segmented hand in its stage-1 window (the window is the whole array).
    axes_unit : {"px", "crop"}, default "px"
        Axis lengths in image pixels (they shrink with distance, as 2-D appearance
        features do) or divided by the window side ``k``.

    Returns
    -------
    ndarray of shape (6,)
        ``[area_ratio, major_axis, minor_axis, cos_2phi, sin_2phi, eccentricity]``
        (see the module docstring). An empty mask gives zeros.

    Notes
    -----
    The ellipse has the mask's second central moments: with ``a = μ20/m00``,
    ``b = μ11/m00``, ``c = μ02/m00``, ``λ1,2 = (a + c)/2 ± √(((a − c)/2)² + b²)``,
    ``φ = ½ atan2(2b, a − c)``.

    Departures from the paper: the paper (§IV) names only "the ratio and ellipse
    approximation of extracted hand shape"; the formulas are the standard moment
    ellipse (as in scikit-image's ``regionprops``), the ratio is taken against the
    stage-1 window, and φ enters as (cos 2φ, sin 2φ) so that the 180° ambiguity of an
    axis and the wrap at ±90° do not make jumps.
    """
    if axes_unit not in ("px", "crop"):
        raise ValueError(f"axes_unit must be 'px' or 'crop', got {axes_unit!r}")
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise ValueError(f"mask must be 2-D, got shape {m.shape}")
    mo = _moments(m)
    m00 = mo["m00"]
    if m00 <= 0:
        return np.zeros(len(SHAPE_FEATURES))
    a, b, c = mo["mu20"] / m00, mo["mu11"] / m00, mo["mu02"] / m00
    root = np.sqrt(((a - c) / 2) ** 2 + b * b)
    l1 = max((a + c) / 2 + root, 0.0)
    l2 = max((a + c) / 2 - root, 0.0)
    phi = 0.5 * np.arctan2(2 * b, a - c)
    scale = 1.0 / m.shape[1] if axes_unit == "crop" else 1.0
    ecc = np.sqrt(1.0 - l2 / l1) if l1 > 0 else 0.0
    return np.array([m00 / m.size, 4 * np.sqrt(l1) * scale, 4 * np.sqrt(l2) * scale,
                     np.cos(2 * phi), np.sin(2 * phi), ecc])


def hand_centroid_px(mask: NDArray[np.bool_], row0: int, col0: int) -> NDArray[np.float64]:
    """Centroid ``(u, v)`` in full-image pixels of a window mask whose top-left pixel is
    ``(row0, col0)``; NaN for an empty mask."""
    mo = _moments(np.asarray(mask, bool))
    if mo["m00"] <= 0:
        return np.full(2, np.nan)
    return np.array([col0 + mo["m10"] / mo["m00"], row0 + mo["m01"] / mo["m00"]])


def n_conventional_features(features: str = "both", *, centroid_velocity: bool = True) -> int:
    """Dimension of the baseline's HMM input: 20 ("both"), 8 ("arm"), 12 ("hand")."""
    arm = len(HANDS) * (4 if centroid_velocity else 2)
    hand = len(HANDS) * len(SHAPE_FEATURES)
    return {"both": arm + hand, "arm": arm, "hand": hand}[features]


def conventional_frames(recording: Recording, config: FeatureConfig | None = None,
                        ) -> FrameFeatures:
    """Per-frame baseline features of one recording (see the module docstring).

    Parameters
    ----------
    recording : Recording
    config : FeatureConfig, optional
        Stage 1-2 options, ``hand_fill`` (shape features), ``joint_fill`` (centroids
        are positions, so they are filled like joints), ``axes_unit``,
        ``centroid_velocity``.

    Returns
    -------
    FrameFeatures
        ``arm`` (T, 8): per hand ``u, v, du, dv``; ``hand`` (T, 2, 6) shape features or
        None without depth; ``hand_valid`` (T, 2).

    Notes
    -----
    Without depth, the centroid is replaced by the projected hand joint (needs
    intrinsics; else ValueError); hand-shape features are then unavailable. Invalid
    frames are filled as in :mod:`jsl.recognizer.missing`; a hand never valid gets zeros.

    Departures from the paper: hands are found and segmented with the proposed
    method's stages 1-2 (Sato et al. used a time-of-flight camera and their own hand
    extraction); the feature list is the one above (20 values, not the paper's 58).
    """
    cfg = config if config is not None else FeatureConfig(method="conventional")
    sk = np.asarray(recording.skeleton_m, dtype=np.float64)
    skf, valid = fill_joints(sk, recording.tracking_state, min_state=cfg.min_state,
                             mode=cfg.joint_fill)
    arm_valid = arm_validity(valid)
    n = recording.n_frames
    nh = len(HANDS)
    centroid = np.full((n, nh, 2), np.nan)
    hand_valid = np.zeros((n, nh), bool)
    hand = None
    if recording.depth_mm is not None:
        hand = np.zeros((n, nh, len(SHAPE_FEATURES)))
        user = recording.user_mask if cfg.use_user_mask else None
        for t in range(n):
            for h, crop, mask, _ in segmented_hands(recording.depth_mm[t],
                                                    None if user is None else user[t], sk[t],
                                                    valid[t], recording.intrinsics, cfg):
                g = crop.geometry
                hand[t, h] = hand_shape_features(mask, axes_unit=cfg.axes_unit)
                centroid[t, h] = hand_centroid_px(mask, g.row0, g.col0)
                hand_valid[t, h] = True
        for h in range(nh):
            hand[:, h] = fill_invalid(hand[:, h], hand_valid[:, h], mode=cfg.hand_fill)
        centroid_valid = hand_valid
    else:
        if recording.intrinsics is None:
            raise ValueError(f"{recording.source}: the conventional method needs depth or, "
                             "for arm features only, intrinsics to project the hand joints")
        centroid = recording.intrinsics.project(sk[:, list(HAND_JOINTS)])
        centroid_valid = valid[:, list(HAND_JOINTS)] & np.isfinite(centroid).all(axis=-1)
    for h in range(nh):
        centroid[:, h] = fill_invalid(np.nan_to_num(centroid[:, h]), centroid_valid[:, h],
                                      mode=cfg.joint_fill)
    blocks = []
    for h in range(nh):
        c = centroid[:, h]
        blocks.append(c)
        if cfg.centroid_velocity:
            d = np.zeros_like(c)
            d[1:] = c[1:] - c[:-1]
            blocks.append(d)
    arm = np.concatenate(blocks, axis=1)
    return FrameFeatures(arm, hand, hand_valid, arm_valid, recording.label, recording.source,
                         cfg.to_dict())
