"""Training recordings as the sensor would see them from farther away (departure).

The paper trains at 2000 mm and tests at 2500 and 3000 mm (Case 2). Its features are
metric and angular, but a hand farther away covers fewer pixels, so its crop is
resampled from fewer readings and its shape descriptor changes. :func:`farther` gives a
training recording the pixel grid of a sensor ``factor`` times as far away, so that a
model can be trained on the coarser hands too; the paper does not do this.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np

from jsl.core.recording import Intrinsics, Recording

__all__ = ["farther", "check_factor"]


def check_factor(factor: float) -> float:
    """``factor`` as a float; ``ValueError`` unless it is finite and at least 1."""
    k = float(factor)
    if not (np.isfinite(k) and k >= 1.0):
        raise ValueError(f"farther factors must be finite and at least 1, got {k:g}")
    return k


def farther(rec: Recording, factor: float) -> Recording:
    """``rec`` on the pixel grid of a sensor ``factor`` (>= 1) times as far away.

    Every depth frame and user mask (a recording may have none) is resized to
    ``1 / factor`` of its width and height with the nearest pixel (a depth camera samples
    the scene, it does not average it), and the intrinsics with them: the focal lengths
    by the size ratio, the principal point by the same ratio about the pixel grid's
    outer corner. Only the grid moves: the depth values, their noise and their
    quantisation stay those of the nearer distance, and the skeleton is unchanged.
    """
    factor = check_factor(factor)
    if rec.depth_mm is None or rec.intrinsics is None:
        raise ValueError(f"{rec.source}: needs depth frames and intrinsics")
    n, h, w = rec.depth_mm.shape
    size = (max(1, round(w / factor)), max(1, round(h / factor)))
    depth = np.empty((n, size[1], size[0]), rec.depth_mm.dtype)
    mask = None if rec.user_mask is None else np.empty((n, size[1], size[0]), np.uint8)
    for t in range(n):
        cv2.resize(rec.depth_mm[t], size, dst=depth[t], interpolation=cv2.INTER_NEAREST)
        if mask is not None:
            cv2.resize(rec.user_mask[t].view(np.uint8), size, dst=mask[t],
                       interpolation=cv2.INTER_NEAREST)
    i = rec.intrinsics
    sx, sy = size[0] / w, size[1] / h
    intrinsics = Intrinsics(size[0], size[1], i.fx * sx, i.fy * sy,
                            (i.cx + 0.5) * sx - 0.5, (i.cy + 0.5) * sy - 0.5)
    return dataclasses.replace(rec, depth_mm=depth, intrinsics=intrinsics,
                               user_mask=None if mask is None else mask.view(bool))
