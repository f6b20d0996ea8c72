"""Stage 3 of the paper (§III-C-1, eqs. 3-7): arm movement features from skeleton joints.

Per arm, with 1 = shoulder, 2 = elbow, 3 = hand in skeleton space (metres):

- θ1 = atan((y3 − y2) / (x3 − x2)),  θ2 = atan((z3 − z2) / (x3 − x2))   (eqs. 3-4, elbow→hand)
- θ3 = atan((y2 − y1) / (x2 − x1)),  θ4 = atan((z2 − z1) / (x2 − x1))   (eqs. 5-6, shoulder→elbow)
- angular velocities θi(t) − θi(t−1)                                      (eq. 7)

8 values per arm, 16 for both arms.
"""

from __future__ import annotations

from typing import Literal, get_args

import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import JOINT_INDEX

__all__ = ["ARMS", "ARM_JOINTS", "ARM_VARIANTS", "ArmVariant", "arm_angles_rad",
           "angular_velocity", "arm_features", "arm_feature_names", "n_arm_features"]

#: Arm order used by every multi-arm output of this package.
ARMS: tuple[str, ...] = ("left", "right")
#: (shoulder, elbow, hand) joint indices per arm, SDK order.
ARM_JOINTS: dict[str, tuple[int, int, int]] = {
    side: (JOINT_INDEX[f"SHOULDER_{side.upper()}"], JOINT_INDEX[f"ELBOW_{side.upper()}"],
           JOINT_INDEX[f"HAND_{side.upper()}"]) for side in ARMS
}

ArmVariant = Literal["paper", "atan2", "unit"]
#: The stage 3 variants (:func:`arm_angles_rad`), the paper's first.
ARM_VARIANTS: tuple[str, ...] = get_args(ArmVariant)


def _atan_ratio(num: NDArray[np.float64], den: NDArray[np.float64]) -> NDArray[np.float64]:
    """``atan(num / den)`` without dividing: ``atan2(s num, |den|)`` with s = sign(den), s(0) = +1.

    Equal to the ratio's arctangent wherever ``den != 0``; at ``den == 0`` it is the
    limit from ``den -> 0+`` (±π/2, or 0 when ``num == 0`` too), never NaN or inf.
    """
    s = np.where(den < 0, -1.0, 1.0)
    return np.arctan2(s * num, np.abs(den))


def arm_angles_rad(shoulder_m: NDArray[np.floating], elbow_m: NDArray[np.floating],
                   hand_m: NDArray[np.floating], *,
                   variant: ArmVariant = "paper") -> NDArray[np.float64]:
    """Eqs. 3-6 (§III-C-1): the arm's angles, per frame.

    Parameters
    ----------
    shoulder_m, elbow_m, hand_m : ndarray of shape (T, 3)
        Joints 1, 2, 3 of one arm in skeleton space (metres; x, y, z as the SDK).
    variant : {"paper", "atan2", "unit"}
        ``"paper"``: ``atan`` of the ratios, values in [−π/2, π/2] (computed without
        division, so ``x3 == x2`` gives ±π/2 rather than a crash or NaN);
        ``"atan2"``: ``atan2(y3 − y2, x3 − x2)`` etc., values in (−π, π], which does not
        fold opposite directions onto each other;
        ``"unit"``: not angles but the unit direction vectors of elbow→hand and
        shoulder→elbow (3 + 3 components), smooth everywhere except for a zero-length
        segment (then 0).

    Returns
    -------
    ndarray of shape (T, 4) (``"paper"``, ``"atan2"``: θ1, θ2, θ3, θ4 in radians) or
    (T, 6) (``"unit"``: hand−elbow direction xyz, elbow−shoulder direction xyz).

    Notes
    -----
    Departures from the paper: the ``"atan2"`` and ``"unit"`` variants are additions.
    The paper's ``atan`` of a ratio folds directions 180° apart onto one value and
    jumps by π when the segment crosses ``x3 == x2`` (e.g. a forearm pointing straight
    at the camera or straight up), which is common in signing. The paper's text names
    "wrist" once; the equations use the elbow, which is what is used here.
    """
    if variant not in ARM_VARIANTS:
        raise ValueError(f"variant must be one of {ARM_VARIANTS}, got {variant!r}")
    s = np.asarray(shoulder_m, dtype=np.float64)
    e = np.asarray(elbow_m, dtype=np.float64)
    h = np.asarray(hand_m, dtype=np.float64)
    if not (s.shape == e.shape == h.shape) or s.shape[-1] != 3:
        raise ValueError(f"joints must share a shape (T, 3), got {s.shape}, {e.shape}, {h.shape}")
    fore = h - e       # elbow -> hand
    upper = e - s      # shoulder -> elbow
    if variant == "unit":
        def unit(v: NDArray[np.float64]) -> NDArray[np.float64]:
            n = np.linalg.norm(v, axis=-1, keepdims=True)
            return np.divide(v, n, out=np.zeros_like(v), where=n > 0)
        return np.concatenate([unit(fore), unit(upper)], axis=-1)
    f = _atan_ratio if variant == "paper" else np.arctan2
    return np.stack([f(fore[..., 1], fore[..., 0]), f(fore[..., 2], fore[..., 0]),
                     f(upper[..., 1], upper[..., 0]), f(upper[..., 2], upper[..., 0])],
                    axis=-1)


def angular_velocity(angles: NDArray[np.floating], *, wrap: bool = False) -> NDArray[np.float64]:
    """Eq. 7: frame differences ``θ(t) − θ(t−1)``, shape preserved, first frame 0.

    Parameters
    ----------
    angles : ndarray of shape (T, K)
        Per-frame angles in radians (or unit-vector components).
    wrap : bool, default False
        Wrap differences to (−π, π] (use with atan2 angles, whose value jumps by 2π
        when a direction crosses the branch cut).

    Returns
    -------
    ndarray of shape (T, K), radians per frame.

    Notes
    -----
    Departures from the paper: the paper does not say what the first frame gets;
    here it is 0 (no motion observed yet). Units are per frame, not per second, as in
    eq. 7 (so the values depend on the frame rate, 30 fps in the paper).
    """
    a = np.asarray(angles, dtype=np.float64)
    d = np.zeros_like(a)
    if a.shape[0] > 1:
        d[1:] = a[1:] - a[:-1]
        if wrap:
            d[1:] = np.pi - np.mod(np.pi - d[1:], 2 * np.pi)   # -> (−π, π]
    return d


def n_arm_features(variant: ArmVariant = "paper", n_arms: int = 2) -> int:
    """Dimension of :func:`arm_features`: 8 per arm for angles, 12 per arm for ``"unit"``."""
    return n_arms * (12 if variant == "unit" else 8)


def arm_feature_names(variant: ArmVariant = "paper",
                      arms: tuple[str, ...] = ARMS) -> list[str]:
    """Column names of :func:`arm_features`."""
    if variant == "unit":
        base = [f"{seg}_{c}" for seg in ("fore", "upper") for c in "xyz"]
    else:
        base = ["theta1", "theta2", "theta3", "theta4"]
    return [f"{arm}_{kind}{name}" for arm in arms
            for kind, names in (("", base), ("d_", base)) for name in names]


def arm_features(skeleton_m: NDArray[np.floating], *, variant: ArmVariant = "paper",
                 arms: tuple[str, ...] = ARMS) -> NDArray[np.float64]:
    """Stage 3 (§III-C-1, eqs. 3-7): angles and angular velocities of both arms.

    Parameters
    ----------
    skeleton_m : ndarray of shape (T, 20, 3)
        Joints in skeleton space, metres, SDK order (missing joints must already be
        filled, see :func:`jsl.recognizer.missing.fill_joints`).
    variant : {"paper", "atan2", "unit"}
        See :func:`arm_angles_rad`. Velocities of ``"atan2"`` angles are wrapped to
        (−π, π]; those of ``"paper"`` are not (the reference behaviour).
    arms : tuple of str
        Which arms, in order (default ``("left", "right")``).

    Returns
    -------
    ndarray of shape (T, 8 * len(arms)) (``"unit"``: (T, 12 * len(arms)))
        Per arm: θ1..θ4 then Δθ1..Δθ4 (``"unit"``: 6 direction components then their
        6 differences); see :func:`arm_feature_names`.

    Notes
    -----
    Departures from the paper: see :func:`arm_angles_rad` and :func:`angular_velocity`.
    """
    sk = np.asarray(skeleton_m, dtype=np.float64)
    if sk.ndim != 3 or sk.shape[1:] != (20, 3):
        raise ValueError(f"skeleton_m must have shape (T, 20, 3), got {sk.shape}")
    blocks = []
    for arm in arms:
        if arm not in ARM_JOINTS:
            raise ValueError(f"unknown arm {arm!r}; expected one of {ARMS}")
        i_s, i_e, i_h = ARM_JOINTS[arm]
        ang = arm_angles_rad(sk[:, i_s], sk[:, i_e], sk[:, i_h], variant=variant)
        blocks += [ang, angular_velocity(ang, wrap=(variant == "atan2"))]
    return np.concatenate(blocks, axis=1)
