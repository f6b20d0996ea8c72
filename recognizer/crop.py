"""Stage 1 of the paper (§III-B, eqs. 1-2): a distance-scaled square crop around a hand joint.

The hand joint (skeleton space, metres) is projected into the mirrored depth image
with the camera's intrinsics (:meth:`jsl.core.recording.Intrinsics.project`), and a
square window whose side covers ``hand_size_mm`` (250 mm in the paper) on a
fronto-parallel plane at the joint's depth is cut out around it.

References
----------
H. Takimoto, J. Lee, A. Kanagawa, "A Robust Gesture Recognition Using Depth Data",
IJMLC 3(2), 2013. doi:10.7763/IJMLC.2013.V3.312
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import NOT_TRACKED, Intrinsics

__all__ = ["CropGeometry", "HandCrop", "hand_window", "crop_hand", "cut_window",
           "HAND_SIZE_MM"]

#: The paper's hand size in the world (§III-B: "We define a hand size in real-world as 250x250 mm").
HAND_SIZE_MM = 250.0


@dataclass(frozen=True, slots=True)
class CropGeometry:
    """Where a hand crop lies in the depth image.

    All pixel quantities use the pixel-centre convention of
    :mod:`jsl.core.recording` (pixel index ``i`` is centred on coordinate ``i``).

    Attributes
    ----------
    center_px : tuple of float
        ``(u, v)`` projection of the hand joint in the full image (column, row), sub-pixel.
    row0, col0 : int
        Image row and column of the crop's top-left pixel (may be negative or past the
        image border; such pixels are padded with 0 = no reading).
    side_px : int
        Side of the square crop in pixels (``round(side_exact_px)``, at least 1).
    side_exact_px : float
        ``hand_size_mm / mm_per_px`` before rounding (the paper's ``k_size``, eq. 2).
    joint_depth_mm : float
        Planar z of the hand joint in millimetres.
    mm_per_px : float
        Side of one pixel at the joint's depth, ``joint_depth_mm / fx`` (the paper's
        ``x_world``, eq. 1).
    """

    center_px: tuple[float, float]
    row0: int
    col0: int
    side_px: int
    side_exact_px: float
    joint_depth_mm: float
    mm_per_px: float

    @property
    def center_in_crop_px(self) -> tuple[float, float]:
        """``(u, v)`` of the joint inside the crop (column, row), sub-pixel."""
        return (self.center_px[0] - self.col0, self.center_px[1] - self.row0)

    @property
    def slices(self) -> tuple[slice, slice]:
        """Row and column slices of the (unclipped) window in image coordinates."""
        return (slice(self.row0, self.row0 + self.side_px),
                slice(self.col0, self.col0 + self.side_px))


@dataclass(frozen=True, slots=True)
class HandCrop:
    """A hand crop: depth (and user mask) of shape (side_px, side_px) plus its geometry.

    Attributes
    ----------
    depth_mm : ndarray of shape (side_px, side_px), dtype uint16
        Planar z in millimetres; 0 = no reading, also where the window leaves the image.
    user_mask : ndarray of shape (side_px, side_px), dtype bool, or None
        The SDK's user (player) pixels inside the window, False outside the image;
        None when the recording has no user mask.
    geometry : CropGeometry
    """

    depth_mm: NDArray[np.uint16]
    user_mask: NDArray[np.bool_] | None
    geometry: CropGeometry


def hand_window(joint_m: NDArray[np.floating], intrinsics: Intrinsics, *,
                hand_size_mm: float = HAND_SIZE_MM,
                tracking_state: int | None = None,
                require_center_inside: bool = True) -> CropGeometry | None:
    """Stage 1 geometry (§III-B, eqs. 1-2): the crop window of one hand joint.

    ``mm_per_px = z_mm / fx`` (eq. 1, the paper's ``x_world = 0.00354 z`` is this with
    fx = 282.5 px) and ``side = hand_size_mm / mm_per_px`` pixels (eq. 2), square,
    centred on the projected joint ``u = cx + fx X / Z``, ``v = cy - fy Y / Z``.

    Parameters
    ----------
    joint_m : array-like of shape (3,)
        Hand joint in skeleton space, metres (SDK convention).
    intrinsics : Intrinsics
        Depth camera intrinsics (pixels).
    hand_size_mm : float, default 250
        World side of the window, millimetres.
    tracking_state : int or None
        The joint's SDK tracking state; 0 (not tracked) gives None.
    require_center_inside : bool, default True
        If True, a joint projecting outside the image gives None; if False, the
        window is returned even when it does not overlap the image at all.

    Returns
    -------
    CropGeometry or None
        None when the hand is not usable: tracking state 0, a joint at exactly
        (0, 0, 0) (the SDK's "no data"), non-finite coordinates, z <= 0 (behind the
        camera), or (with ``require_center_inside``) a projection outside the image.

    Notes
    -----
    Departures from the paper: (I) the pixel size is computed from the intrinsics'
    ``fx`` rather than the constant 0.00354 (identical for fx = 282.5 px); only the
    horizontal focal length is used, so pixels are assumed square. (II) The side is
    rounded to the nearest integer; the exact value is kept in ``side_exact_px`` so
    that the descriptor (stage 4) can resample the exact 250 mm window.
    """
    if hand_size_mm <= 0:
        raise ValueError(f"hand_size_mm must be positive, got {hand_size_mm}")
    if tracking_state is not None and int(tracking_state) == NOT_TRACKED:
        return None
    x, y, z = np.asarray(joint_m, dtype=np.float64).reshape(3).tolist()
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)) \
            or not (x or y or z) or z <= 0:
        return None
    z_mm = z * 1000.0
    u = intrinsics.cx + intrinsics.fx * x / z
    v = intrinsics.cy - intrinsics.fy * y / z
    if require_center_inside and not (-0.5 <= u < intrinsics.width - 0.5
                                      and -0.5 <= v < intrinsics.height - 0.5):
        return None
    mm_per_px = z_mm / intrinsics.fx
    side_exact = hand_size_mm / mm_per_px
    side = max(1, int(round(side_exact)))
    half = (side - 1) / 2.0
    col0 = math.floor(u - half + 0.5)
    row0 = math.floor(v - half + 0.5)
    return CropGeometry((float(u), float(v)), row0, col0, side, float(side_exact),
                        float(z_mm), float(mm_per_px))


def _cut(image: NDArray, geom: CropGeometry, fill: int | bool) -> NDArray:
    """The window of ``image`` (H, W), padded with ``fill`` outside the image."""
    h, w = image.shape
    k = geom.side_px
    r0, c0 = geom.row0, geom.col0
    if 0 <= r0 and 0 <= c0 and r0 + k <= h and c0 + k <= w:
        return image[r0:r0 + k, c0:c0 + k].copy()
    out = np.full((k, k), fill, dtype=image.dtype)
    ir0, ir1 = max(r0, 0), min(r0 + k, h)
    ic0, ic1 = max(c0, 0), min(c0 + k, w)
    if ir0 < ir1 and ic0 < ic1:
        out[ir0 - r0:ir1 - r0, ic0 - c0:ic1 - c0] = image[ir0:ir1, ic0:ic1]
    return out


def crop_hand(depth_mm: NDArray[np.uint16], joint_m: NDArray[np.floating],
              intrinsics: Intrinsics, *, user_mask: NDArray[np.bool_] | None = None,
              hand_size_mm: float = HAND_SIZE_MM, tracking_state: int | None = None,
              require_center_inside: bool = True) -> HandCrop | None:
    """Stage 1 (§III-B, eqs. 1-2): cut the distance-scaled hand window out of a depth frame.

    Parameters
    ----------
    depth_mm : ndarray of shape (H, W), dtype uint16
        One mirrored depth frame, planar z in millimetres, 0 = no reading;
        ``(H, W) == (intrinsics.height, intrinsics.width)``.
    joint_m : array-like of shape (3,)
        Hand joint, skeleton space, metres.
    intrinsics : Intrinsics
    user_mask : ndarray of shape (H, W), dtype bool, optional
        The SDK user image (pixels of the tracked person); cropped alongside.
    hand_size_mm, tracking_state, require_center_inside
        See :func:`hand_window`.

    Returns
    -------
    HandCrop or None
        None in the cases listed in :func:`hand_window`. Where the window leaves the
        image, depth is padded with 0 (no reading) and the user mask with False.

    Notes
    -----
    Departures from the paper: see :func:`hand_window`. The paper does not say what
    happens at the image border; padding with "no reading" keeps the window's scale
    (and so the descriptor's) independent of the border.
    """
    depth = np.asarray(depth_mm)
    if depth.ndim != 2 or depth.shape != (intrinsics.height, intrinsics.width):
        raise ValueError(f"depth_mm must have shape ({intrinsics.height}, {intrinsics.width}),"
                         f" got {depth.shape}")
    geom = hand_window(joint_m, intrinsics, hand_size_mm=hand_size_mm,
                       tracking_state=tracking_state,
                       require_center_inside=require_center_inside)
    return None if geom is None else cut_window(depth, geom, user_mask=user_mask)


def cut_window(depth_mm: NDArray[np.uint16], geometry: CropGeometry, *,
               user_mask: NDArray[np.bool_] | None = None) -> HandCrop:
    """The window ``geometry`` (:func:`hand_window`) cut out of a depth frame (H, W) and
    its user mask: :func:`crop_hand` once the window is known, padded the same way."""
    depth = np.asarray(depth_mm)
    if depth.ndim != 2:
        raise ValueError(f"depth_mm must be 2-D (H, W), got shape {depth.shape}")
    crop = _cut(depth, geometry, 0)
    mask = None
    if user_mask is not None:
        if user_mask.shape != depth.shape:
            raise ValueError(f"user_mask must have shape {depth.shape}, got {user_mask.shape}")
        mask = _cut(np.asarray(user_mask, dtype=bool), geometry, False)
    return HandCrop(crop, mask, geometry)
