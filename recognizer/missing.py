"""Missing joints and hands: which are usable in a frame, and how gaps are filled.

The paper says nothing about missing data; everything here is a departure from it.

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

import numpy as np
from numpy.typing import NDArray

from .arm import ARM_JOINTS, ARMS
from .config import Fill
from jsl.core.recording import INFERRED

__all__ = ["joint_validity", "fill_invalid", "fill_joints", "arm_validity"]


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


def arm_validity(valid: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """(T, 2): frames where shoulder, elbow and hand of each arm are all valid."""
    return np.stack([valid[:, list(ARM_JOINTS[side])].all(axis=1) for side in ARMS], axis=1)
