"""Stage 2 of the paper (§III-B, Fig. 3-4): hand segmentation by Otsu's threshold on depth.

A histogram of the valid depths in the hand crop is split in two by Otsu's method
(N. Otsu, IEEE Trans. SMC 9(1), 1979, doi:10.1109/TSMC.1979.4310076); the class
nearer to the sensor is the hand, the rest (body, head) is dropped.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

__all__ = ["otsu_threshold_mm", "segment_hand", "nearest_component", "at_most"]


def otsu_threshold_mm(depths_mm: NDArray[np.integer | np.floating], *,
                      bin_mm: float = 1.0) -> float | None:
    """Otsu's threshold of a set of depth values, in millimetres.

    The histogram has bins ``bin_mm`` wide starting at the smallest value, so the
    threshold keeps the sensor's full resolution (no 8-bit rescale). The between-class
    variance ``w0 w1 (mu0 - mu1)^2`` is maximised over all bin edges; of equal maxima
    (an empty gap between two clusters) the lowest edge is taken, which puts the
    threshold just past the near cluster.

    Parameters
    ----------
    depths_mm : array-like of shape (N,)
        Valid depths (no zeros), millimetres.
    bin_mm : float, default 1
        Histogram bin width, millimetres.

    Returns
    -------
    float or None
        The threshold ``t``: values ``<= t`` form the near class. None for an empty
        input; for a single distinct value, that value (everything is near).
    """
    if bin_mm <= 0:
        raise ValueError(f"bin_mm must be positive, got {bin_mm}")
    d = np.asarray(depths_mm).ravel()
    if d.size == 0:
        return None
    if bin_mm == 1.0 and d.dtype.kind == "u" and d.dtype.itemsize <= 2:
        return _otsu_mm(d)
    lo = d.min()
    hi = d.max()
    if hi == lo:
        return float(lo)
    if bin_mm == 1.0 and np.issubdtype(d.dtype, np.integer):
        idx = (d - lo).astype(np.intp)
    else:
        idx = ((d.astype(np.float64) - lo) / bin_mm).astype(np.intp)
    best = _otsu_bin(np.bincount(idx), d.size)
    # Values in bins 0..best are near; report the upper edge of bin ``best`` in mm.
    if bin_mm == 1.0 and np.issubdtype(d.dtype, np.integer):
        return float(lo + best)
    return float(lo + (best + 1) * bin_mm - 1e-9 * bin_mm)


def _otsu_mm(values: NDArray[np.unsignedinteger]) -> float:
    """:func:`otsu_threshold_mm` of a non-empty 1-D array of unsigned 8- or 16-bit depths
    in millimetre bins: one bincount from 0, cut at the minimum."""
    lo = int(values.min())
    hist = np.bincount(values)[lo:]
    return float(lo + _otsu_bin(hist, values.size)) if hist.size > 1 else float(lo)


#: Bin numbers 0, 1, ... of a 16-bit histogram (read-only), sliced by :func:`_otsu_bin`.
_LEVELS = np.arange(1 << 16, dtype=np.int64)
_LEVELS.flags.writeable = False


def _otsu_bin(hist: NDArray[np.intp], n: int) -> int:
    """Otsu's split of a histogram of ``n`` values (counts, at least two bins, the first
    and the last non-empty): the last bin of the near class.

    The between-class variance ``(mu_t omega - mu)^2 / (omega (1 - omega))`` (with
    ``omega``, ``mu`` the cumulative share and first moment, in bins, of the values up
    to each bin) is maximised over the thresholds after bins 0 .. nbins − 2, where
    ``0 < omega < 1``. The cumulative sums are taken in integers, exactly.
    """
    levels = _LEVELS[:hist.size] if hist.size <= _LEVELS.size else np.arange(hist.size)
    total = float(n)
    omega = np.add.accumulate(hist[:-1]) / total
    moment = np.add.accumulate(hist * levels)
    sigma_b2 = omega * (moment[-1] / total)
    sigma_b2 -= moment[:-1] / total
    sigma_b2 *= sigma_b2
    spread = 1.0 - omega
    spread *= omega
    sigma_b2 /= spread
    return int(sigma_b2.argmax())


def at_most(crop: NDArray[np.generic], limit_mm: float) -> NDArray[np.bool_]:
    """``crop <= limit_mm``, the pixels at most ``limit_mm`` deep; unsigned integer depths
    are compared in their own type (``v <= x`` is ``v <= floor(x)`` for integers), without
    a float copy of the crop."""
    if crop.dtype == np.uint16 and 0 <= limit_mm < 65535:       # the pipeline's case
        return crop <= int(limit_mm)
    if crop.dtype.kind == "u" and math.isfinite(limit_mm):
        top = (1 << (8 * crop.dtype.itemsize)) - 1
        if limit_mm < 0:
            return np.zeros(crop.shape, bool)
        if limit_mm >= top:
            return np.ones(crop.shape, bool)
        return crop <= math.floor(limit_mm)
    return crop <= limit_mm


def segment_hand(crop_mm: NDArray[np.uint16], *, user_mask: NDArray[np.bool_] | None = None,
                 invalid_mm: int = 0, bin_mm: float = 1.0,
                 joint_depth_mm: float | None = None,
                 gate_behind_joint_mm: float | None = None,
                 max_behind_joint_mm: float | None = None,
                 min_gap_mm: float | None = None) -> NDArray[np.bool_]:
    """Stage 2 (§III-B, Fig. 3-4): hand mask of a depth crop by Otsu's threshold.

    Parameters
    ----------
    crop_mm : ndarray of shape (H, W), dtype uint16 (any real dtype accepted)
        Planar z-depth in millimetres (distance to the camera plane). Pixels equal
        to ``invalid_mm`` are "no reading" and never foreground.
    user_mask : ndarray of shape (H, W), dtype bool, optional
        The SDK's user image; when given, only its pixels enter the histogram and
        the mask (the paper uses the user image, §III-A).
    invalid_mm : int, default 0
        The "no reading" value.
    bin_mm : float, default 1
        Histogram bin width (see :func:`otsu_threshold_mm`).
    joint_depth_mm : float, optional
        Depth of the hand joint; needed by ``gate_behind_joint_mm`` and
        ``max_behind_joint_mm``.
    gate_behind_joint_mm : float, optional
        Departure (off by default): before Otsu, leave pixels farther than
        ``joint_depth_mm + gate_behind_joint_mm`` (e.g. 400 mm) out of the histogram and
        the mask. Otsu's criterion is dominated by a few far outliers (flying pixels at
        the user-mask edge, a wall seen through the mask), which otherwise put the
        hand *and* the body into the near class.
    max_behind_joint_mm : float, optional
        Departure (off by default): after Otsu, also drop pixels farther than
        ``joint_depth_mm + max_behind_joint_mm`` (e.g. 150 mm), which removes the
        body when the other class split happens inside the hand.
    min_gap_mm : float, optional
        Departure (off by default): if the means of Otsu's two classes differ by
        less than this (e.g. 80 mm, about a hand's thickness), the crop is taken to
        hold a single object and every valid pixel is kept instead of the near half.

    Returns
    -------
    mask : ndarray of shape (H, W), dtype bool
        True for hand pixels (near class, valid, inside the user mask).

    Notes
    -----
    Edge cases: an all-invalid crop gives an all-False mask; a crop with a single
    distinct valid depth gives all valid pixels.

    Departures from the paper: (I) the histogram uses 1 mm bins on the raw
    millimetre values (the paper does not give its binning); (II) the optional
    ``gate_behind_joint_mm``, ``max_behind_joint_mm`` and ``min_gap_mm`` rules above. The paper keeps the near
    class unconditionally, so when the crop contains only the hand (no body behind
    it, background removed by the user image), Otsu splits the hand itself.
    """
    crop = np.asarray(crop_mm)
    if crop.ndim != 2:
        raise ValueError(f"crop_mm must be 2-D (H, W), got shape {crop.shape}")
    if user_mask is not None and user_mask.shape != crop.shape:
        raise ValueError(f"user_mask must have shape {crop.shape}, got {user_mask.shape}")
    if (gate_behind_joint_mm is not None or max_behind_joint_mm is not None) \
            and joint_depth_mm is None:
        raise ValueError("gate_behind_joint_mm and max_behind_joint_mm need joint_depth_mm")
    gate = None if gate_behind_joint_mm is None else joint_depth_mm + gate_behind_joint_mm
    valid = _valid(crop, user_mask, invalid_mm, gate)
    values = crop[valid]
    if values.size == 0:
        return valid  # all False
    t = (_otsu_mm(values) if bin_mm == 1.0 and values.dtype == np.uint16
         else otsu_threshold_mm(values, bin_mm=bin_mm))
    behind = None if max_behind_joint_mm is None else joint_depth_mm + max_behind_joint_mm
    if min_gap_mm is None:          # near and not too far behind: one comparison
        mask = at_most(crop, t if behind is None else min(t, behind))
        mask &= valid
        return mask
    mask = at_most(crop, t)
    mask &= valid
    near = values[values <= t]
    far = values[values > t]
    if far.size == 0 or float(far.mean()) - float(near.mean()) < min_gap_mm:
        mask = valid.copy()
    if behind is not None:
        mask &= at_most(crop, behind)
    return mask


def _valid(crop: NDArray[np.generic], user_mask: NDArray[np.bool_] | None, invalid_mm: int,
           top_mm: float | None) -> NDArray[np.bool_]:
    """The pixels that enter the histogram: a reading (not ``invalid_mm``), in the user
    mask if given, at most ``top_mm`` if given."""
    valid = crop != invalid_mm
    if user_mask is not None:
        valid &= user_mask
    if top_mm is not None:
        valid &= at_most(crop, top_mm)
    return valid


def nearest_component(mask: NDArray[np.bool_], point_px: tuple[float, float], *,
                      min_fraction: float = 0.1) -> NDArray[np.bool_]:
    """Departure: the 8-connected part of a hand mask nearest to the keypoint.

    Otsu's near class also holds whatever else is as near as the hand: the other hand
    when the two are side by side or one above the other (tanabata, shougatsu), and
    specks of mixed pixels along the silhouette. This keeps the connected component
    with the pixel nearest to ``point_px``, among the components of at least
    ``min_fraction`` of the largest one's area (so a speck beside the keypoint does not
    win over the hand).

    Parameters
    ----------
    mask : ndarray of shape (H, W), bool
    point_px : (float, float)
        ``(u, v)`` in the mask's pixel coordinates (column, row), e.g. the hand joint.
    min_fraction : float, default 0.1

    Returns
    -------
    ndarray of shape (H, W), bool
        A subset of ``mask``; ``mask`` itself when it has at most one component.
    """
    # BBDT (Grana et al. 2010): the fastest of OpenCV's 8-connected labellings here; the
    # result does not depend on how the components are numbered
    n, labels = cv2.connectedComponentsWithAlgorithm(mask.view(np.uint8), 8, cv2.CV_32S,
                                                     cv2.CCL_BBDT)
    if n <= 2:
        return mask
    area = np.bincount(labels.ravel(), minlength=n)
    area[0] = 0
    candidate = area >= min_fraction * area.max()
    r, c = round(point_px[1]), round(point_px[0])      # half to even, as np.rint
    if 0 <= r < mask.shape[0] and 0 <= c < mask.shape[1] and candidate[labels[r, c]]:
        return labels == labels[r, c]           # the point's own pixel: nearest of all
    points = cv2.findNonZero(candidate.take(labels).view(np.uint8)).reshape(-1, 2)  # row-major
    cols, rows = points[:, 0], points[:, 1]
    d2 = (cols - point_px[0]) ** 2 + (rows - point_px[1]) ** 2
    i = int(np.argmin(d2))
    return labels == labels[rows[i], cols[i]]
