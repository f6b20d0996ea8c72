"""Stage 4 of the paper (§III-C-2, Fig. 6-7, eqs. 8-11): a SURF-like depth-gradient hand descriptor.

SURF's detector and orientation assignment (Bay et al., CVIU 110(3), 2008,
doi:10.1016/j.cviu.2007.09.014) are replaced by the hand joint (keypoint) and the
image angle of the elbow→hand vector (orientation). The crop is rotated so that the
forearm direction is fixed, resampled to a fixed size, and divided into 8x8 blocks;
each block gives Σdx, Σdy, Σ|dx|, Σ|dy| of the depth gradient divided by the block
size sh·sw, 8·8·4 = 256 values per hand.

Departures, each a ``descriptor`` option: ``"hog"``, histograms of oriented depth
gradients in the same patch (:func:`gradient_histograms`); ``"hog-box"``, those
histograms of the segmented hand's box in the rotated window (:func:`hand_box_px`)
stretched to fill the patch, followed by the box's size, the hand's area and its depth
extent (:func:`hand_descriptor`).

This module works on a depth crop plus an angle alone (no skeleton needed), so hand
datasets that ship crops can use it directly.
"""

from __future__ import annotations

import functools
import math
from typing import Any, Literal

import cv2
import numpy as np
from numpy.typing import NDArray

from .config import DESCRIPTORS, Descriptor
from .crop import HAND_SIZE_MM

__all__ = ["hand_orientation_rad", "hand_box_px", "normalize_hand", "box_patch",
           "gradient_blocks", "gradient_histograms", "cell_histograms", "hand_descriptor",
           "n_descriptor_features", "DESCRIPTORS", "BOX_VALUES", "UP_RAD"]

#: ``"hog-box"``: values appended after the histograms (:func:`hand_descriptor`).
BOX_VALUES = 4

#: ``"hog-box"``: Gaussian anti-aliasing before the box is resampled, its standard
#: deviation per crop pixel that one patch pixel spans (about a box filter's, 0.29).
BOX_PREFILTER = 0.35

#: Default direction of the forearm in the normalised patch: pointing up (−v), fingers on top.
UP_RAD = -np.pi / 2


def hand_orientation_rad(elbow_px: NDArray[np.floating],
                         hand_px: NDArray[np.floating]) -> NDArray[np.float64] | float:
    """Orientation of stage 4 (§III-C-2, Fig. 6): image angle of the elbow→hand vector.

    Parameters
    ----------
    elbow_px, hand_px : array-like of shape (..., 2)
        ``(u, v)`` image coordinates in pixels (column, row; v grows downwards; the
        image is the SDK's mirrored depth image).

    Returns
    -------
    float or ndarray of shape (...)
        ``atan2(v_hand − v_elbow, u_hand − u_elbow)`` in radians, (−π, π]; −π/2 means
        the forearm points straight up in the image. A zero-length vector gives 0;
        callers that care should test the length first (see
        :func:`jsl.recognizer.features.extract_frames`).
    """
    e = np.asarray(elbow_px, dtype=np.float64)
    h = np.asarray(hand_px, dtype=np.float64)
    d = h - e
    out = np.arctan2(d[..., 1], d[..., 0])
    return float(out) if out.ndim == 0 else out


def _affine_inverse(angle_rad: float, center_px: tuple[float, float], side_px: float,
                    out_size: int, target_rad: float) -> NDArray[np.float64]:
    """2x3 map from normalised-patch pixel (x', y') to crop pixel (x, y)."""
    a = angle_rad - target_rad
    scale = side_px / out_size
    c, s = scale * math.cos(a), scale * math.sin(a)
    co = (out_size - 1) / 2.0        # the patch centre maps to center_px
    return np.array([[c, -s, center_px[0] - (c - s) * co],
                     [s, c, center_px[1] - (s + c) * co]])


def hand_box_px(mask: NDArray[np.bool_], angle_rad: float, *, out_size: int = 32,
                center_px: tuple[float, float] | None = None, side_px: float | None = None,
                target_rad: float = UP_RAD) -> tuple[float, float, float, float] | None:
    """The box around the hand pixels in the rotated window (departure, ``"hog-box"``).

    Parameters
    ----------
    mask : ndarray of shape (H, W), bool
        Hand pixels of the crop (stage 2).
    angle_rad, out_size, center_px, side_px, target_rad
        The window as :func:`normalize_hand` resamples it.

    Returns
    -------
    (x0_px, y0_px, width_px, height_px) or None
        The smallest box, aligned with the rotated window, that holds every hand pixel
        (each a square of the crop's pixel size), in pixels of the ``out_size`` window
        patch: its top-left corner (the patch's first pixel spans −0.5 to 0.5) and its
        sides. One window patch pixel is ``hand_size_mm / out_size`` in the world, so
        the sides measure the hand. None for an empty mask.
    """
    h, w = mask.shape
    center_px, side = _window(center_px, side_px, w, h)
    return _box_in_window(mask, _affine_inverse(float(angle_rad), center_px, side, out_size,
                                                target_rad), out_size, side)


def _window(center_px: tuple[float, float] | None, side_px: float | None, w: int, h: int
            ) -> tuple[tuple[float, float], float]:
    """The defaults of ``center_px`` (the crop's centre) and ``side_px`` (its width)."""
    if center_px is None:
        center_px = ((w - 1) / 2.0, (h - 1) / 2.0)
    return center_px, float(w) if side_px is None else float(side_px)


def _box_in_window(mask: NDArray[np.bool_], m: NDArray[np.float64], out_size: int,
                   side_px: float) -> tuple[float, float, float, float] | None:
    """:func:`hand_box_px` of the window whose patch-to-crop map is ``m``."""
    points = cv2.findNonZero(mask.view(np.uint8))
    if points is None:
        return None
    inverse = cv2.invertAffineTransform(m)
    uv = points.reshape(-1, 2).astype(np.float64)
    half = 0.5 * out_size / side_px     # half a crop pixel in patch pixels
    x_min, x_max = cv2.minMaxLoc(uv @ inverse[0, :2])[:2]
    y_min, y_max = cv2.minMaxLoc(uv @ inverse[1, :2])[:2]
    (_, _, x_off), (_, _, y_off) = inverse.tolist()
    x0, x1 = x_min + x_off - half, x_max + x_off + half
    y0, y1 = y_min + y_off - half, y_max + y_off + half
    return x0, y0, x1 - x0, y1 - y0


def _checked_crop(crop_mm: NDArray[np.integer | np.floating], mask: NDArray[np.bool_] | None,
                  angle_rad: float) -> tuple[NDArray[Any], NDArray[np.bool_]]:
    """The crop as a 2-D array and its hand mask (the valid pixels when none is given),
    checked with the angle: one-line ``ValueError`` naming what is wrong."""
    crop = np.asarray(crop_mm)
    if crop.ndim != 2:
        raise ValueError(f"crop_mm must be 2-D (H, W), got shape {crop.shape}")
    if mask is None:
        mask = crop > 0
    elif mask.shape != crop.shape:
        raise ValueError(f"mask must have shape {crop.shape}, got {mask.shape}")
    if not math.isfinite(angle_rad):
        raise ValueError(f"angle_rad must be finite, got {angle_rad}")
    return crop, mask


def normalize_hand(crop_mm: NDArray[np.integer | np.floating], angle_rad: float, *,
                   mask: NDArray[np.bool_] | None = None, out_size: int = 32,
                   center_px: tuple[float, float] | None = None,
                   side_px: float | None = None, target_rad: float = UP_RAD,
                   background_mm: float | None = None, edge_step_mm: float = 0.0,
                   sigma_px: float = 0.0, interpolation: int = cv2.INTER_LINEAR,
                   box_px: tuple[float, float, float, float] | None = None,
                   ) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """Stage 4 normalisation (§III-C-2, Fig. 7a): rotate and resample the hand region.

    Parameters
    ----------
    crop_mm : ndarray of shape (H, W)
        Depth crop, planar z in millimetres (0 = no reading).
    angle_rad : float
        Orientation (:func:`hand_orientation_rad`), radians, image coordinates.
    mask : ndarray of shape (H, W), dtype bool, optional
        Hand pixels (stage 2). Default: every nonzero pixel.
    out_size : int, default 32
        Side of the normalised patch, pixels.
    center_px : (float, float), optional
        ``(u, v)`` of the keypoint (hand joint) in crop coordinates; default the crop's
        centre ``((W − 1) / 2, (H − 1) / 2)``.
    side_px : float, optional
        Side, in crop pixels, of the square that is resampled to ``out_size``;
        default ``W`` (the whole crop).
    target_rad : float, default −π/2
        Direction the forearm gets in the patch (up).
    background_mm : float, optional
        Depth given to non-hand pixels and to samples outside the crop. Default: the
        far-most hand pixel, so the silhouette edge contributes a gradient equal to the
        hand's own depth relief, not the jump to the body or to "no reading".
    edge_step_mm : float, default 0
        With the default background rule, put the background this much farther than
        the far-most hand pixel (departure, see
        :class:`jsl.recognizer.config.FeatureConfig`); ignored with ``background_mm``.
    sigma_px : float, default 0
        Departure (0 = off): smooth the hand's depth in the patch with a Gaussian of
        this standard deviation (patch pixels), over hand pixels only (normalised
        convolution: ``G*(patch·mask) / G*mask`` on the mask, 0 off it), so the
        silhouette stays where it is. A Kinect v1's depth comes in disparity steps
        (12 mm at 2 m, 26 mm at 3 m, about a finger's thickness) with noise (σ 6 and
        13 mm); unsmoothed, the pixels dithering between steps put into Σ|dx|, Σ|dy| a
        relief the hand does not have, the more the farther it is.
    interpolation : int, default cv2.INTER_LINEAR
    box_px : (float, float, float, float), optional
        Departure (``"hog-box"``): resample this box of the window
        (:func:`hand_box_px`) to fill the patch instead of the whole window, stretched
        along each side as the HOG baseline stretches a tight crop; the depth image and
        the mask are first smoothed with a Gaussian of :data:`BOX_PREFILTER` times the
        crop pixels one patch pixel spans (anti-aliasing, where that is over 0.3 px).

    Returns
    -------
    patch_mm : ndarray of shape (out_size, out_size), float32
        Depth relative to the background depth (hand pixels ≤ 0, background 0),
        millimetres; relative, so adding a constant to the crop changes nothing.
        With ``sigma_px``, 0 wherever ``patch_mask`` is False.
    patch_mask : ndarray of shape (out_size, out_size), bool
        Hand pixels in the patch (resampled mask ≥ 0.5).

    Notes
    -----
    Departures from the paper: the paper "normalises by rotating and fitting hand
    pixels" without details; here the fixed 250 mm window (scale from stage 1) is
    resampled, so one patch pixel is always 250 / out_size mm in the world and the
    gradients in mm per patch pixel do not depend on the distance. The background
    rule (``background_mm``) is a choice the paper leaves open.
    """
    crop, mask = _checked_crop(crop_mm, mask, angle_rad)
    h, w = crop.shape
    if out_size < 2:
        raise ValueError(f"out_size must be at least 2, got {out_size}")
    center_px, side = _window(center_px, side_px, w, h)
    if not mask.any():
        return (np.zeros((out_size, out_size), np.float32),
                np.zeros((out_size, out_size), bool))
    # the float32 of the far-most hand depth (rounding is monotonic: the max's rounding)
    ref = (float(np.float32(crop[mask].max())) + edge_step_mm if background_mm is None
           else float(background_mm))
    m = _affine_inverse(float(angle_rad), center_px, side, out_size, target_rad)
    return _resampled(crop, mask, m, out_size, ref, sigma_px, interpolation, box_px)


def _resampled(crop: NDArray[Any], mask: NDArray[np.bool_], m: NDArray[np.float64],
               out_size: int, ref_mm: float, sigma_px: float, interpolation: int,
               box_px: tuple[float, float, float, float] | None,
               ) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """:func:`normalize_hand` of a checked crop with a non-empty mask: ``m`` the window's
    patch-to-crop map, ``ref_mm`` the background depth."""
    if box_px is None:
        img = _relief(crop, mask, ref_mm, np.zeros(crop.shape, np.float32))
        weight = mask.astype(np.float32)
    else:
        m, img, weight = _box_map(m, box_px, out_size, crop, mask, ref_mm)
    flags = interpolation | cv2.WARP_INVERSE_MAP
    patch = cv2.warpAffine(img, m, (out_size, out_size), flags=flags,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    pmask = cv2.warpAffine(weight, m, (out_size, out_size),
                           flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    keep = pmask >= 0.5
    if sigma_px > 0:        # normalised convolution: hand pixels averaged with hand pixels
        inside = keep.astype(np.float32)
        num = cv2.GaussianBlur(patch * inside, (0, 0), sigma_px)
        den = cv2.GaussianBlur(inside, (0, 0), sigma_px)
        patch = np.where(keep, num / np.maximum(den, np.float32(1e-6)), np.float32(0.0))
    return patch, keep


def _box_map(m: NDArray[np.float64], box_px: tuple[float, float, float, float], out_size: int,
             crop: NDArray[Any], mask: NDArray[np.bool_], ref_mm: float,
             ) -> tuple[NDArray[np.float64], NDArray[np.float32], NDArray[np.float32]]:
    """The window map ``m`` narrowed to ``box_px``, and the image (hand depths relative
    to ``ref_mm``, 0 elsewhere) and the mask weight, anti-aliased for it, over the hand's
    bounding rectangle and the filter's reach only (see :func:`normalize_hand`)."""
    x0, y0, wx, wy = box_px
    sx, sy = max(wx, 1e-6) / out_size, max(wy, 1e-6) / out_size
    (a00, a01, b0), (a10, a11, b1) = m.tolist()
    # output pixel 0's centre in the window, then in the crop
    t0, t1 = (m[:, :2] @ np.array([x0 + 0.5 * sx, y0 + 0.5 * sy])).tolist()
    u00, u01, u10, u11 = a00 * sx, a01 * sy, a10 * sx, a11 * sy
    # the anti-aliasing follows the crop pixels one patch pixel spans (mean column length)
    sigma = BOX_PREFILTER * (0.5 * float(np.hypot(u00, u10) + np.hypot(u01, u11)))
    col, row, n_cols, n_rows = cv2.boundingRect(mask.view(np.uint8))
    pad = int(math.ceil(3 * sigma)) + 2
    r0, c0 = max(row - pad, 0), max(col - pad, 0)
    r1 = min(row + n_rows + pad, crop.shape[0])
    c1 = min(col + n_cols + pad, crop.shape[1])
    narrowed = np.array([[u00, u01, t0 + b0 - c0], [u10, u11, t1 + b1 - r0]])
    inside = mask[r0:r1, c0:c1]
    if sigma <= 0.3:
        return (narrowed, _relief(crop[r0:r1, c0:c1], inside, ref_mm,
                                  np.zeros(inside.shape, np.float32)),
                inside.astype(np.float32))
    both = np.zeros((r1 - r0, c1 - c0, 2), np.float32)       # image and weight interleaved
    _relief(crop[r0:r1, c0:c1], inside, ref_mm, both[..., 0])
    both[..., 1] = inside
    both = cv2.GaussianBlur(both, (0, 0), sigma)
    return narrowed, both[..., 0].copy(), both[..., 1].copy()


def _relief(crop: NDArray[Any], mask: NDArray[np.bool_], ref_mm: float,
            out: NDArray[np.float32]) -> NDArray[np.float32]:
    """Into ``out`` (zeros, float32): the hand pixels' depth relative to ``ref_mm``,
    ``float32(depth) − float32(ref_mm)``; the other pixels stay 0."""
    np.subtract(crop, np.float32(ref_mm), out=out, where=mask, dtype=np.float32)
    return out


def gradient_blocks(patch_mm: NDArray[np.float32], patch_mask: NDArray[np.bool_] | None = None,
                    *, n_blocks: int = 8) -> NDArray[np.float32]:
    """Eqs. 8-11 (§III-C-2, Fig. 7b-c): per-block Σdx, Σdy, Σ|dx|, Σ|dy| over sh·sw.

    Parameters
    ----------
    patch_mm : ndarray of shape (N, N), float
        Normalised depth patch (:func:`normalize_hand`), millimetres.
    patch_mask : ndarray of shape (N, N), bool, optional
        If given, gradients outside it are set to 0 (the sums run over hand pixels only).
    n_blocks : int, default 8
        Blocks per side; ``N`` must be a multiple of it.

    Returns
    -------
    ndarray of shape (n_blocks, n_blocks, 4), float32
        ``[..., 0] = Σdx / (sh sw)``, ``[..., 1] = Σdy / (sh sw)``, ``[..., 2] = Σ|dx| / (sh sw)``,
        ``[..., 3] = Σ|dy| / (sh sw)``, in mm per patch pixel; block ``[i, j]`` is row
        ``i``, column ``j``. ``dx`` is along columns (+u), ``dy`` along rows (+v).

    Notes
    -----
    The gradient is the central difference ``(I[x+1] − I[x−1]) / 2`` (one-sided halves at
    the patch border); SURF uses Haar wavelet responses instead (departure, simpler and
    equivalent up to smoothing at this size).
    """
    p = np.asarray(patch_mm, dtype=np.float32)
    n = p.shape[0]
    if p.ndim != 2 or p.shape[1] != n or n % n_blocks:
        raise ValueError(f"patch must be square with a side that is a multiple of n_blocks="
                         f"{n_blocks}, got shape {p.shape}")
    dx = cv2.Sobel(p, cv2.CV_32F, 1, 0, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(p, cv2.CV_32F, 0, 1, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    if patch_mask is not None:
        keep = patch_mask.astype(np.float32)
        dx *= keep
        dy *= keep
    # INTER_AREA at an integer factor is the block mean, all four maps in one call
    stack = cv2.merge([dx, dy, np.abs(dx), np.abs(dy)])
    return cv2.resize(stack, (n_blocks, n_blocks), interpolation=cv2.INTER_AREA)


def gradient_histograms(patch_mm: NDArray[np.float32],
                        patch_mask: NDArray[np.bool_] | None = None, *, n_cells: int = 8,
                        n_bins: int = 8, signed: bool = True, clip: float = 0.2,
                        ) -> NDArray[np.float32]:
    """Departure from eqs. 8-11: histograms of oriented depth gradients (HOG-like).

    The gradient of the normalised depth patch (the same central differences as
    :func:`gradient_blocks`) is binned by direction into ``n_bins`` orientation bins per
    cell of an ``n_cells`` x ``n_cells`` grid, each pixel voting its gradient magnitude
    (mm per patch pixel) into the two nearest bins (linear in the angle). Every 2 x 2
    block of neighbouring cells (stride one cell) is normalised to unit L2 norm,
    clipped at ``clip`` and normalised again (Lowe's and Dalal & Triggs' "L2-Hys",
    CVPR 2005, doi:10.1109/CVPR.2005.177).

    Parameters
    ----------
    patch_mm : ndarray of shape (N, N) or (K, N, N), float
        Normalised depth patch (:func:`normalize_hand`), millimetres, or a stack of K
        patches (the histograms of each, computed together: what K calls give).
    patch_mask : ndarray of shape (N, N) or (K, N, N), bool, optional
        If given, only hand pixels vote.
    n_cells : int, default 8
        Cells per side; ``N`` must be a multiple of it.
    n_bins : int, default 8
        Orientation bins.
    signed : bool, default True
        Bins over the full circle (a depth gradient's sign says which side is nearer,
        so it is kept) or over half of it, as HOG on intensity images.
    clip : float, default 0.2
        L2-Hys clipping value.

    Returns
    -------
    ndarray of shape ((n_cells − 1)², 4 n_bins), float32
        Per block (row-major), its four cells (row-major) of ``n_bins`` values each;
        for a stack, shape (K, (n_cells − 1)², 4 n_bins).

    Notes
    -----
    Why: the paper's block sums Σdx, Σdy, Σ|dx|, Σ|dy| add up gradients of every
    direction in a block, so a finger edge and the palm's slope can cancel or mix, and
    their scale follows the hand's depth relief; binning by direction keeps the edge
    directions apart and the block normalisation removes the relief's scale. On real
    Kinect v1 crops of 24 handshapes, after an LDA to 12 values: 0.799 accuracy against
    the block sums' 0.758 (``docs/handshape.md``).
    """
    p = np.asarray(patch_mm, dtype=np.float32)
    n = p.shape[-1]
    if p.ndim not in (2, 3) or p.shape[-2] != n or n % n_cells or n_cells < 2:
        raise ValueError(f"patch must be square with a side that is a multiple of n_cells="
                         f"{n_cells} (>= 2), got shape {p.shape}")
    if n_bins < 2:
        raise ValueError(f"n_bins must be at least 2, got {n_bins}")
    stack = p.reshape(-1, n, n)
    if patch_mask is not None:
        patch_mask = np.asarray(patch_mask, dtype=bool).reshape(stack.shape)
    slots = _cell_slots(stack, patch_mask, n_cells, n_bins, signed)
    index = _block_index(n_cells, n_bins)
    rows = slots.reshape(len(stack), -1).take(index, axis=1).reshape(-1, 4 * n_bins)
    eps = 1e-3
    rows /= np.sqrt(np.einsum("ij,ij->i", rows, rows) + eps)[:, None]
    np.minimum(rows, clip, out=rows)
    rows /= np.sqrt(np.einsum("ij,ij->i", rows, rows) + eps)[:, None]
    out = rows.astype(np.float32).reshape(len(stack), *index.shape)
    return out if p.ndim == 3 else out[0]


def cell_histograms(patch_mm: NDArray[np.float32], patch_mask: NDArray[np.bool_] | None,
                    *, n_cells: int, n_bins: int, signed: bool) -> NDArray[np.float64]:
    """The unnormalised cell histograms of :func:`gradient_histograms`, shape
    (n_cells, n_cells, n_bins): per cell, each pixel's gradient magnitude split between
    the two orientation bins nearest its direction (bin ``k`` centred at
    ``(k + 0.5) · span / n_bins``, circularly)."""
    p = np.asarray(patch_mm, dtype=np.float32)
    mask = None if patch_mask is None else np.asarray(patch_mask, dtype=bool)[None]
    slots = _cell_slots(p[None], mask, n_cells, n_bins, signed)[0]
    return slots[:, 1:n_bins + 1].reshape(n_cells, n_cells, n_bins)


def _cell_slots(stack: NDArray[np.float32], stack_mask: NDArray[np.bool_] | None,
                n_cells: int, n_bins: int, signed: bool) -> NDArray[np.float64]:
    """:func:`cell_histograms` of a stack of K patches (K, N, N), as (K, n_cells²,
    n_bins + 2) slots per cell, the histogram in slots 1 .. n_bins (the two outer slots
    are the circular wrap, already folded in).

    The whole stack at once: the central differences as array differences (what
    ``cv2.Sobel`` with ``ksize=1``, ``scale=0.5`` and replicated borders gives, bit for
    bit), one ``cv2.cartToPolar``, and two ``np.bincount`` over (patch, cell, slot)
    indices that vote every pixel: slot ``s = bin + 1``; the lower of the two bins a
    pixel votes into is ``floor(pos) − 1``, in −1 .. n_bins − 1, the upper one up to
    n_bins. A bin's votes are summed in pixel order, as one patch alone would sum them.
    """
    k, n, _ = stack.shape
    half = np.float32(0.5)
    dx = np.empty_like(stack)
    np.subtract(stack[:, :, 2:], stack[:, :, :-2], out=dx[:, :, 1:-1])
    np.subtract(stack[:, :, 1], stack[:, :, 0], out=dx[:, :, 0])
    np.subtract(stack[:, :, -1], stack[:, :, -2], out=dx[:, :, -1])
    dx *= half
    dy = np.empty_like(stack)
    np.subtract(stack[:, 2:], stack[:, :-2], out=dy[:, 1:-1])
    np.subtract(stack[:, 1], stack[:, 0], out=dy[:, 0])
    np.subtract(stack[:, -1], stack[:, -2], out=dy[:, -1])
    dy *= half
    mag, ang = cv2.cartToPolar(dx.reshape(-1, n), dy.reshape(-1, n))   # ang in [0, 2π)
    mag = mag.reshape(-1)
    if stack_mask is not None:
        mag *= stack_mask.reshape(-1)
    pos = ang.reshape(-1)
    if not signed:
        pos[pos >= np.pi] -= np.float32(np.pi)
    pos *= np.float32(n_bins / (2 * np.pi if signed else np.pi))
    pos += half
    lo = pos.astype(np.intp)
    w_hi = pos - lo                                     # float64, exact
    w_hi *= mag
    w_lo = mag - w_hi
    stride = n_bins + 2
    size = n_cells * n_cells * stride
    index = _cell_offsets(k, n, n_cells, stride) + lo
    hist = np.bincount(index, w_lo, k * size)
    index += 1
    hist += np.bincount(index, w_hi, k * size)
    hist = hist.reshape(-1, stride)
    hist[:, n_bins] += hist[:, 0]                       # bin −1 is bin n_bins − 1
    hist[:, 1] += hist[:, n_bins + 1]                   # bin n_bins is bin 0
    return hist.reshape(k, n_cells * n_cells, stride)


@functools.lru_cache(maxsize=16)
def _block_index(n_cells: int, n_bins: int) -> NDArray[np.intp]:
    """Per 2 x 2 block of cells (row-major), the :func:`_cell_slots` indices (flattened)
    of its four cells' histograms (row-major), ``n_bins`` each."""
    stride = n_bins + 2
    cell = np.arange(n_cells * n_cells).reshape(n_cells, n_cells)
    four = np.stack([cell[:-1, :-1], cell[:-1, 1:], cell[1:, :-1], cell[1:, 1:]], axis=-1)
    index = (four.reshape(-1, 4, 1) * stride + 1 + np.arange(n_bins)).reshape(-1, 4 * n_bins)
    index.flags.writeable = False
    return index


@functools.lru_cache(maxsize=16)
def _cell_offsets(k: int, n: int, n_cells: int, stride: int) -> NDArray[np.intp]:
    """Per pixel of a stack of k n x n patches (row-major), its cell's first histogram
    index (read-only)."""
    c = np.arange(n) // (n // n_cells)
    cells = (c[:, None] * n_cells + c[None, :]).ravel()
    offsets = ((np.arange(k)[:, None] * n_cells * n_cells + cells) * stride).ravel()
    offsets.flags.writeable = False
    return offsets


def n_descriptor_features(n_blocks: int = 8, descriptor: str = "blocks", n_bins: int = 8
                          ) -> int:
    """Length of :func:`hand_descriptor`: ``4 n_blocks²`` for ``"blocks"`` (256 for the
    paper's 8x8), ``4 n_bins (n_blocks − 1)²`` for ``"hog"`` (``n_blocks`` cells per side)
    and :data:`BOX_VALUES` more for ``"hog-box"``."""
    if descriptor == "hog":
        return 4 * n_bins * (n_blocks - 1) ** 2
    if descriptor == "hog-box":
        return 4 * n_bins * (n_blocks - 1) ** 2 + BOX_VALUES
    return 4 * n_blocks * n_blocks


def hand_descriptor(crop_mm: NDArray[np.integer | np.floating], angle_rad: float, *,
                    mask: NDArray[np.bool_] | None = None, out_size: int = 32,
                    n_blocks: int = 8, center_px: tuple[float, float] | None = None,
                    side_px: float | None = None, target_rad: float = UP_RAD,
                    background_mm: float | None = None, edge_step_mm: float = 0.0,
                    sigma_px: float = 0.0, gradient_on: Literal["hand", "all"] = "hand",
                    normalize: Literal["l2"] | None = None,
                    descriptor: Descriptor = "blocks", n_bins: int = 8,
                    signed: bool = True, window_mm: float = HAND_SIZE_MM) -> NDArray[np.float32]:
    """Stage 4 (§III-C-2, eqs. 8-11): the 256-value depth-gradient descriptor of one hand.

    Parameters
    ----------
    crop_mm : ndarray of shape (H, W)
        Depth crop in millimetres (stage 1), 0 = no reading.
    angle_rad : float
        Orientation, radians (:func:`hand_orientation_rad`).
    mask : ndarray of shape (H, W), bool, optional
        Hand pixels (stage 2); default every nonzero pixel.
    out_size : int, default 32
        Side of the normalised patch (a multiple of ``n_blocks``).
    n_blocks : int, default 8
        The paper's 8x8 blocks.
    center_px, side_px, target_rad, background_mm, edge_step_mm, sigma_px
        See :func:`normalize_hand`.
    gradient_on : {"hand", "all"}, default "hand"
        Sum gradients over hand pixels only, or over the whole patch (background is
        flat, so the difference is the outer side of the silhouette edge).
    normalize : {None, "l2"}, default None
        ``"l2"`` divides the vector by its Euclidean norm, as SURF does for contrast
        invariance (departure; the paper only normalises by block size). A zero vector
        stays zero.
    descriptor : {"blocks", "hog", "hog-box"}, default "blocks"
        ``"blocks"``: the paper's block sums (:func:`gradient_blocks`). ``"hog"``
        (departure): orientation histograms in ``n_blocks`` x ``n_blocks`` cells,
        normalised over 2 x 2 blocks of cells (:func:`gradient_histograms`).
        ``"hog-box"`` (departure): the same histograms of the hand's box in the rotated
        window (:func:`hand_box_px`) stretched to fill the patch, then
        :data:`BOX_VALUES` values that keep the size the stretching removes: the box's
        width and height, the square root of the hand's area and its depth extent
        (far-most minus nearest hand pixel), each in tenths of ``window_mm`` (25 mm
        for the 250 mm window). Every patch pixel votes (``gradient_on`` is not read):
        the stretched silhouette's outer edge is part of the shape.
    n_bins, signed
        Orientation bins and signed orientations of ``"hog"`` and ``"hog-box"``.
    window_mm : float, default 250
        ``"hog-box"``: the world side of the window ``side_px`` covers
        (``hand_size_mm``), the unit of the size values.

    Returns
    -------
    ndarray of shape (n_descriptor_features(n_blocks, descriptor, n_bins),), float32
        ``"blocks"``: block-major order ``(block_row, block_col, [Σdx, Σdy, Σ|dx|,
        Σ|dy|])``, mm per patch pixel. ``"hog"``: see :func:`gradient_histograms`. An
        empty mask gives all zeros.

    Notes
    -----
    Invariances: adding a constant depth to the crop changes nothing (depths are taken
    relative to the background); rotating the crop together with a consistently
    rotated ``angle_rad`` changes nothing up to resampling; the crop's scale is removed
    by resampling the 250 mm window.

    Departures from the paper: the background rule, the optional smoothing of the
    hand's depth (``sigma_px``), the central-difference gradient (SURF: Haar
    wavelets), the optional L2 normalisation, and the fixed target direction (see
    :func:`normalize_hand` and :func:`gradient_blocks`).
    """
    if descriptor == "hog-box":
        return _box_descriptor(crop_mm, angle_rad, mask=mask, out_size=out_size,
                               n_cells=n_blocks, center_px=center_px, side_px=side_px,
                               target_rad=target_rad, background_mm=background_mm,
                               edge_step_mm=edge_step_mm, sigma_px=sigma_px, n_bins=n_bins,
                               signed=signed, window_mm=window_mm, normalize=normalize)
    patch, pmask = normalize_hand(crop_mm, angle_rad, mask=mask, out_size=out_size,
                                  center_px=center_px, side_px=side_px,
                                  target_rad=target_rad, background_mm=background_mm,
                                  edge_step_mm=edge_step_mm, sigma_px=sigma_px)
    if gradient_on not in ("hand", "all"):
        raise ValueError(f"gradient_on must be 'hand' or 'all', got {gradient_on!r}")
    on = pmask if gradient_on == "hand" else None
    if descriptor == "hog":
        if not pmask.any():
            return np.zeros(n_descriptor_features(n_blocks, "hog", n_bins), np.float32)
        v = gradient_histograms(patch, on, n_cells=n_blocks, n_bins=n_bins,
                                signed=signed).reshape(-1)
    elif descriptor == "blocks":
        v = gradient_blocks(patch, on, n_blocks=n_blocks).reshape(-1)
    else:
        raise ValueError(f"descriptor must be one of {', '.join(DESCRIPTORS)}, got "
                         f"{descriptor!r}")
    return _normalized(v, normalize)


def _normalized(v: NDArray[np.floating], normalize: str | None) -> NDArray[np.float32]:
    """``hand_descriptor``'s optional L2 normalisation of the whole vector."""
    if normalize == "l2":
        norm = float(np.linalg.norm(v))
        if norm > 0:
            v = v / np.float32(norm)
    elif normalize is not None:
        raise ValueError(f"normalize must be None or 'l2', got {normalize!r}")
    return v.astype(np.float32, copy=False)


def _box_descriptor(crop_mm: NDArray[np.integer | np.floating], angle_rad: float, *,
                    mask: NDArray[np.bool_] | None, out_size: int, n_cells: int,
                    center_px: tuple[float, float] | None, side_px: float | None,
                    target_rad: float, background_mm: float | None, edge_step_mm: float,
                    sigma_px: float, n_bins: int, signed: bool, window_mm: float,
                    normalize: str | None) -> NDArray[np.float32]:
    """``hand_descriptor(descriptor="hog-box")``: the box's histograms and its size."""
    out = np.zeros(n_descriptor_features(n_cells, "hog-box", n_bins), np.float32)
    found = box_patch(crop_mm, angle_rad, mask=mask, out_size=out_size,
                      center_px=center_px, side_px=side_px, target_rad=target_rad,
                      background_mm=background_mm, edge_step_mm=edge_step_mm,
                      sigma_px=sigma_px, window_mm=window_mm)
    if found is None:
        return out
    patch, out[-BOX_VALUES:] = found
    out[:-BOX_VALUES] = gradient_histograms(patch, None, n_cells=n_cells, n_bins=n_bins,
                                            signed=signed).reshape(-1)
    return _normalized(out, normalize)


def box_patch(crop_mm: NDArray[np.integer | np.floating], angle_rad: float, *,
              mask: NDArray[np.bool_] | None = None, out_size: int = 32,
              center_px: tuple[float, float] | None = None, side_px: float | None = None,
              target_rad: float = UP_RAD, background_mm: float | None = None,
              edge_step_mm: float = 0.0, sigma_px: float = 0.0,
              window_mm: float = HAND_SIZE_MM,
              ) -> tuple[NDArray[np.float32], tuple[float, float, float, float]] | None:
    """The first step of ``"hog-box"`` (:func:`hand_descriptor`): the hand's box stretched
    to the patch, and the :data:`BOX_VALUES` size values.

    Parameters as :func:`hand_descriptor`. Returns ``(patch_mm, values)``, the patch
    (``out_size`` square, float32) whose :func:`gradient_histograms` (all pixels voting)
    are the descriptor's first values, or None where the descriptor is all zeros (an
    empty mask, or no hand pixel left in the patch). Batch extraction takes the
    histograms of a whole recording's patches in one call.
    """
    crop, mask = _checked_crop(crop_mm, mask, angle_rad)
    h, w = crop.shape
    center_px, side = _window(center_px, side_px, w, h)
    m = _affine_inverse(float(angle_rad), center_px, side, out_size, target_rad)
    box = _box_in_window(mask, m, out_size, side)
    if box is None:
        return None
    if out_size < 2:
        raise ValueError(f"out_size must be at least 2, got {out_size}")
    depths = crop[mask]
    if depths.dtype == np.uint16:       # both extremes in one call, exact
        near, far = cv2.minMaxLoc(depths)[:2]
    else:
        far, near = float(depths.max()), float(depths.min())
    ref = (float(np.float32(far)) + edge_step_mm if background_mm is None
           else float(background_mm))
    patch, pmask = _resampled(crop, mask, m, out_size, ref, sigma_px, cv2.INTER_LINEAR, box)
    if not pmask.any():
        return None
    tenth = 10.0 / out_size                    # window patch pixels -> tenths of the window
    return patch, (box[2] * tenth, box[3] * tenth,
                   math.sqrt(float(depths.size)) * 10.0 / side,
                   (far - near) * 10.0 / window_mm)
