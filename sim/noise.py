"""Depth-sensor noise: turns a clean rendered depth map into a Kinect-like one.

Every step takes a depth map ``depth_m``: float32 (H, W), planar z in metres, in
the SDK's mirrored image orientation (:mod:`jsl.sim.render`), ``np.inf`` where there is
no reading. It returns a new array of the same kind and never modifies its input.
Steps are frozen dataclasses; :class:`DepthNoise` chains them and
:func:`noise_preset` names the usual chains. All randomness comes from the
``rng`` keyword, a :class:`numpy.random.Generator`.

Sources: ``shared/reference/kinect_models.md`` (cited below as "§n"):

- §1.3 disparity <-> depth and the 1/8-px raw disparity grid (depth step
  Δz = z² / (8·b·f) = 11.6 mm at 2 m, with f = 575.8 px, b = 0.075 m);
- §2.1-2.2 Khoshelham & Oude Elberink 2012 (σz ≈ 1.425e-3·z² m, reproduced by
  σ = 0.4 raw units of disparity noise plus rounding) and Nguyen et al. 2012
  (σz = 0.0012 + 0.0019·(z − 0.4)² m, the calibrated chain's law);
- §2.3 simkinect (Handa): Gaussian pixel shifts of σ = 0.5 px (lateral noise);
- §2.4-2.5 BlenSor / render_kinect: projector shadow, correlation-window failure
  at depth edges, random dropouts, range gate;
- §2.6 the recommended v1 pipeline this module follows;
- §3 Fankhauser et al. 2015 for Kinect v2 (time of flight): σz[mm] =
  1.5 − 0.5·z + 0.3·z², and flying pixels at depth discontinuities.

Defaults marked [E] in the reference are engineering choices, not measurements.

Kinect v1 chain (``noise_preset("kinect_v1")``), in order: WindowFill (gaps
narrower than the correlation window closed, on the rendered geometry),
ProjectorShadow (geometry, so on the clean depth), LateralNoise (at depth edges only),
EdgeDropout (on noise-free values, so disparity noise cannot fake edges),
GrazingDropout, DisparityNoise (spatially correlated, with Nguyen's incidence
term), RandomHoles, RangeLimit (the device's range gate acts on the reported
depth). Up to DisparityNoise the chain invents no depth value: every valid pixel
holds one of the clean depths.

Calibration. The v1 chain is fitted to real Kinect v1 (PrimeSense) depth frames
of a person: spatially coherent edge dropout (connected runs, no salt-and-pepper
fringe), lone one-pixel holes at the real rate, lag-1 noise correlation and
sigma against incidence angle (flat to 60 deg, Nguyen et al. 2012); see
``docs/fidelity-depth.md`` and ``benchmarks/fidelity_depth.py``. Generator 1.4.0
added the window fill, checked against real hand crops (the share of a hand's
outline without a reading), and re-tuned the edge dropout's coherence for it.
Generator 1.5.0 gave the disparity noise Nguyen's depth law (more noise in raw
units near the sensor, as the real frames show) and a correlation length of 1 px
instead of 1.5, which brought the noise on smooth patches from 0.69x to 0.92x of
the real and its lag-1 correlation from 0.75x to 0.95x. The chain used
before that calibration is ``noise_preset("kinect_v1_legacy")`` (every step at
its defaults): independent edge drops, lateral jitter everywhere, white noise.

Speed (generator 1.3.0). The steps of one frame share what they derive from the
depth (:class:`_Frame`): the planarity map is computed once and, after
LateralNoise, recomputed only around the pixels it moved; the half-resolution
incidence map is computed once and, after GrazingDropout, set to normal incidence
around the pixels it dropped. Both carry-overs are exact (running the steps one by
one gives the same bits). Random fields are drawn only over the bounding box of
the pixels a step acts on (edge pixels, grazing pixels), with a margin so that
their statistics do not depend on the box; their white noise is one uniform byte
per sample through a 256-entry normal quantile table (``cv2.LUT``), blurred.
Unblurred Gaussian samples come from a 16-bit inverse-CDF table
(:func:`_standard_normal`), several times cheaper than
``Generator.standard_normal``. Per-block quantities of the incidence angle (drop
quantile, Nguyen's extra sigma) are computed once per 2x2 block. See
``docs/speed.md`` for the costs.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import cv2
import numpy as np
from numpy.typing import NDArray

from jsl.core.sensors import NOISE_PRESETS  # names accepted by noise_preset

from .camera import DepthSensor

__all__ = [
    "NoiseStep",
    "LateralNoise",
    "DisparityNoise",
    "WindowFill",
    "ProjectorShadow",
    "EdgeDropout",
    "GrazingDropout",
    "RandomHoles",
    "RangeLimit",
    "ToFNoise",
    "FlyingPixels",
    "DepthNoise",
    "NOISE_PRESETS",
    "noise_preset",
    "to_depth_mm",
]

_INF = np.float32(np.inf)
_LUT_BITS = 16
_LITTLE_ENDIAN = sys.byteorder == "little"


@runtime_checkable
class NoiseStep(Protocol):
    """One stage of a :class:`DepthNoise` chain."""

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Return a new noisy depth map; ``depth_m`` is left untouched."""
        ...

    def scaled(self, factor: float) -> NoiseStep:
        """This step with every stochastic magnitude (sigma, rate) times ``factor``."""
        ...


# --------------------------------------------------------------------------- helpers


@functools.cache
def _normal_table() -> NDArray[np.float32]:
    """Standard-normal quantiles at the centres of 2**16 equal-probability bins.

    Renormalised to unit variance (cutting the tails at ±4.32 σ loses 2e-5 of it).
    Read-only: it is shared.
    """
    from scipy.special import ndtri

    q = ndtri((np.arange(2 ** _LUT_BITS) + 0.5) / 2 ** _LUT_BITS)
    table = (q / q.std()).astype(np.float32)
    table.setflags(write=False)
    return table


def _uint16_codes(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.uint16]:
    """``rng.integers(0, 2**16, size=shape, dtype=np.uint16)``: the same numbers, and the
    generator left in the same state.

    For the full 16-bit range NumPy takes every code from a 32-bit draw, low half first,
    and PCG64 makes its 32-bit draws from 64-bit outputs, low half first: the codes are
    the raw 64-bit outputs read as little-endian 16-bit words. When they use whole
    outputs (a multiple of 4 codes, no 32-bit half left over from an earlier draw) they
    are read that way, twice as fast; otherwise (another bit generator, a big-endian
    machine) ``integers`` draws them.
    """
    n = math.prod(shape)
    bits = rng.bit_generator
    if (n % 4 == 0 and _LITTLE_ENDIAN and type(bits) is np.random.PCG64
            and not bits.state["has_uint32"]):
        return bits.random_raw(n // 4).view(np.uint16).reshape(shape)
    return rng.integers(0, 2 ** _LUT_BITS, size=shape, dtype=np.uint16)


def _standard_normal(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """N(0, 1) float32 samples by inverse-CDF lookup of 16-bit uniform integers.

    Exact Gaussian quantiles at a probability resolution of 2**-16, truncated at
    ±4.32 σ: indistinguishable from Gaussian for sensor noise, and about 4x faster
    than ``rng.standard_normal`` (0.2 vs 0.8 ms for 320x240 samples).
    """
    codes = _uint16_codes(rng, shape)
    return np.take(_normal_table(), codes.astype(np.int32))   # faster than uint16 indices


@functools.lru_cache(maxsize=32)
def _byte_normal_table(scale: float) -> NDArray[np.float32]:
    """``scale`` times the standard-normal quantiles at the centres of 256
    equal-probability bins, renormalised to unit variance: a (1, 256) table for
    ``cv2.LUT``. Read-only: it is shared."""
    from scipy.special import ndtri

    q = ndtri((np.arange(256) + 0.5) / 256)
    table = (q * (scale / q.std())).astype(np.float32).reshape(1, 256)
    table.setflags(write=False)
    return table


def _white_bytes(rng: np.random.Generator, shape: tuple[int, ...], scale: float
                 ) -> NDArray[np.float32]:
    """White noise for smooth fields: unit-variance samples (times ``scale``) read from
    one uniform byte each through :func:`_byte_normal_table`.

    A byte resolves the normal distribution only to 1/256 in probability (tails cut
    at ±2.9 σ), but every field blurs at least 12 such samples into each value, so the
    field is Gaussian to within the central limit (excess kurtosis under 0.01), with
    the same variance and the same correlation. Eight bytes come from each raw 64-bit
    output of the bit generator.
    """
    n = math.prod(shape)
    codes = rng.bit_generator.random_raw(-(-n // 8)).view(np.uint8)[:n].reshape(shape)
    return cv2.LUT(codes, _byte_normal_table(float(scale)))


@functools.lru_cache(maxsize=8)
def _shift_sampler(sigma_px: float) -> tuple[int, NDArray[np.int32], NDArray[np.int32]]:
    """Tables that draw rounded 2-D Gaussian pixel shifts with one 16-bit code per pixel.

    The shift (round(σ·n_v), round(σ·n_u)), n ~ N(0, 1) independent, takes
    values in [-R, R]² with R = ceil(4.4·σ − 0.5) (a larger shift has probability
    1e-5, under the table's resolution). Its joint distribution is tabulated as an
    inverse CDF over 2**16 equal-probability codes. The arrays are read-only.

    Returns
    -------
    (R, dv, du)
        The reach R and the row and column shift for each code (2**16,).
    """
    from scipy.special import ndtr

    reach = max(0, int(np.ceil(4.4 * sigma_px - 0.5)))
    k = np.arange(-reach, reach + 1)
    p = ndtr((k + 0.5) / sigma_px) - ndtr((k - 0.5) / sigma_px)
    joint = np.outer(p, p).ravel()
    cdf = np.cumsum(joint) / joint.sum()
    codes = (np.arange(2 ** _LUT_BITS) + 0.5) / 2 ** _LUT_BITS
    pick = np.minimum(np.searchsorted(cdf, codes), joint.size - 1)
    dv, du = (a.astype(np.int32) for a in np.divmod(pick, k.size))
    dv -= reach
    du -= reach
    for a in (dv, du):
        a.setflags(write=False)
    return reach, dv, du


@functools.lru_cache(maxsize=16)
def _blur_gain(sigma_px: float) -> tuple[int, float]:
    """Kernel size of a Gaussian blur of ``sigma_px`` and the gain that restores unit
    variance to blurred white noise (1 / sqrt(sum of the 2-D kernel's squares))."""
    ksize = 2 * int(np.ceil(3.0 * sigma_px)) + 1
    k = cv2.getGaussianKernel(ksize, sigma_px).ravel()
    return ksize, float(1.0 / np.sum(k * k))


def _smooth_normal(rng: np.random.Generator, shape: tuple[int, int], sigma_px: float, *,
                   channels: int = 1, scale: float = 1.0) -> NDArray[np.float32]:
    """A stationary, spatially correlated N(0, ``scale``²) field of ``shape``: white noise
    blurred by a Gaussian of ``sigma_px`` and rescaled (lag-1 correlation
    exp(-1/(4·σ²))). ``channels`` > 1 gives that many independent fields, stacked last.

    The white noise covers the field and a margin of the blur's reach, so every value,
    also at the border, has the same statistics (a window cut from a field over a
    larger image is distributed alike, which lets the steps draw fields over the part
    of the image they act on only). For ``sigma_px`` >= 2 the white noise is drawn at
    half resolution, blurred by ``sigma_px``/2 and upsampled bilinearly (4x fewer
    random numbers; the variance between the coarse samples dips by under 10 %).
    """
    h, w = shape
    full = shape if channels == 1 else (h, w, channels)
    if sigma_px <= 0:
        return np.float32(scale) * _standard_normal(rng, full)
    if sigma_px >= 2.0:
        # Coarse pixel j sits at full-resolution position 2j + 0.5; the first and last
        # two upsampled rows and columns lean on the resize's border and are cut off.
        ch, cw = (h + 1) // 2 + 2, (w + 1) // 2 + 2
        coarse = _smooth_normal(rng, (ch, cw), sigma_px / 2, channels=channels, scale=scale)
        up = cv2.resize(coarse, (2 * cw, 2 * ch), interpolation=cv2.INTER_LINEAR)
        return up[2:2 + h, 2:2 + w]
    ksize, gain = _blur_gain(float(sigma_px))
    m = ksize // 2
    white = _white_bytes(rng, (h + 2 * m, w + 2 * m) + full[2:], scale * gain)
    return cv2.GaussianBlur(white, (ksize, ksize), sigma_px, dst=white)[m:m + h, m:m + w]


def _field_at(rng: np.random.Generator, v: NDArray[np.intp], u: NDArray[np.intp],
              sigma_px: float, *, channels: int = 1, scale: float = 1.0) -> NDArray[np.float32]:
    """The values of a field of :func:`_smooth_normal` at pixels (``v``, ``u``), non-empty:
    the field is drawn over their bounding box only (from an even row and column, the
    phase of the half-resolution grid). Shape (n,) or (n, ``channels``)."""
    v0, u0 = int(v.min()) & ~1, int(u.min()) & ~1
    fh, fw = int(v.max()) + 1 - v0, int(u.max()) + 1 - u0
    field = np.ascontiguousarray(_smooth_normal(rng, (fh, fw), sigma_px, channels=channels,
                                                scale=scale))
    at = (v - v0) * fw + (u - u0)
    return field.reshape(fh * fw, channels)[at] if channels > 1 else _pixels(field)[at]


#: Second-difference kernels: horizontal, vertical and both diagonals.
_KINK_KERNELS = tuple(np.array(k, np.float32) for k in (
    [[0, 0, 0], [1, -2, 1], [0, 0, 0]], [[0, 1, 0], [0, -2, 0], [0, 1, 0]],
    [[1, 0, 0], [0, -2, 0], [0, 0, 1]], [[0, 0, 1], [0, -2, 0], [1, 0, 0]]))
_KERNEL3 = np.ones((3, 3), np.uint8)


def _disparity_kink(depth_m: NDArray[np.float32]) -> NDArray[np.float32]:
    """Largest departure from planarity of inverse depth at each pixel, in 1/m.

    A plane is affine in inverse depth, so its second differences vanish at any
    incidence angle; at a depth step they equal the step. The maximum over the
    horizontal, vertical and both diagonal second differences is returned; pixels
    with a neighbour without a reading, and the image's outermost pixels, get 0
    (holes do not grow). A value depends on the pixel's 3x3 neighbourhood only.
    """
    inv0 = np.float32(1.0) / depth_m             # no reading (inf) -> 0
    kink = None
    for k in _KINK_KERNELS:
        second = cv2.filter2D(inv0, -1, k, borderType=cv2.BORDER_REPLICATE)
        np.abs(second, out=second)
        kink = second if kink is None else np.maximum(kink, second, out=kink)
    # Incomplete neighbourhoods (a hole, the image border) are not tested.
    complete = cv2.erode(np.isfinite(depth_m).view(np.uint8), _KERNEL3,
                         borderType=cv2.BORDER_CONSTANT, borderValue=0)
    np.multiply(kink, complete, out=kink)
    return kink


def _bounding_box(v: NDArray[np.intp], u: NDArray[np.intp], grow: int, h: int, w: int
                  ) -> tuple[int, int, int, int]:
    """Rows [v0, v1) and columns [u0, u1) around the pixels, grown by ``grow`` px and
    clipped to the image."""
    return (max(int(v.min()) - grow, 0), min(int(v.max()) + 1 + grow, h),
            max(int(u.min()) - grow, 0), min(int(u.max()) + 1 + grow, w))


def _kink_after_change(kink: NDArray[np.float32], depth_m: NDArray[np.float32],
                       v: NDArray[np.intp], u: NDArray[np.intp]) -> None:
    """Turn ``kink``, :func:`_disparity_kink` of a depth map that differs from
    ``depth_m`` only at the pixels (``v``, ``u``) (non-empty), into that of ``depth_m``,
    in place.

    Only pixels within one pixel of a change can differ: they are recomputed, over
    the bounding box of the changes grown by one pixel, from a crop grown by one
    more (so that their neighbourhoods are the image's; where the crop meets the
    image border, the border pixels' value is 0 in both).
    """
    h, w = depth_m.shape
    v0, v1, u0, u1 = _bounding_box(v, u, 1, h, w)
    c0, c1, d0, d1 = max(v0 - 1, 0), min(v1 + 1, h), max(u0 - 1, 0), min(u1 + 1, w)
    local = _disparity_kink(np.ascontiguousarray(depth_m[c0:c1, d0:d1]))
    kink[v0:v1, u0:u1] = local[v0 - c0:v1 - c0, u0 - d0:u1 - d0]


def _ring8_offsets(width: int) -> tuple[int, ...]:
    """Flat index offsets of a pixel's 8 neighbours in an image ``width`` wide."""
    return (-width - 1, -width, -width + 1, -1, 1, width - 1, width, width + 1)


def _restore_isolated(out: NDArray[np.float32], clean: NDArray[np.float32],
                      dropped: NDArray[np.intp] | None = None) -> None:
    """Give back, in place, every pixel of ``out`` that lost its reading (``clean`` has
    one) while all 8 neighbours kept theirs: the correlation window's fill (§2.3,
    "fill every window pixel with r² <= 9") never leaves a one-pixel hole in a
    valid neighbourhood. Pixels on the image border are never given back.

    ``dropped``, the flat indices of the pixels the step set to inf (with or without a
    reading in ``clean``), saves the search for them; only their neighbourhoods are
    read.
    """
    h, w = out.shape
    flat_out, flat_clean = _pixels(out), _pixels(clean)
    if dropped is None:
        dropped = np.flatnonzero(~np.isfinite(out) & np.isfinite(clean))
    else:
        dropped = dropped[np.isfinite(flat_clean[dropped]) & ~np.isfinite(flat_out[dropped])]
    row, col = np.divmod(dropped, w)
    cand = dropped[(row > 0) & (row < h - 1) & (col > 0) & (col < w - 1)]
    alone = np.ones(cand.size, dtype=bool)
    for offset in _ring8_offsets(w):
        alone &= np.isfinite(flat_out[cand + offset])
    back = cand[alone]
    flat_out[back] = flat_clean[back]


@functools.lru_cache(maxsize=8)
def _ray_tables(width: int, height: int, fx: float, fy: float, cx: float, cy: float
                ) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.float32]]:
    """Normalised image coordinates x (1, W), y (H, 1) and 1/sqrt(1 + x² + y²) (H, W)."""
    x = ((np.arange(width, dtype=np.float32) - cx) / fx)[None, :]
    y = ((np.arange(height, dtype=np.float32) - cy) / fy)[:, None]
    inv_norm = (1.0 / np.sqrt(1 + x * x + y * y)).astype(np.float32)
    for a in (x, y, inv_norm):
        a.setflags(write=False)
    return x, y, inv_norm


@functools.lru_cache(maxsize=8)
def _diff_kernels(fx: float, fy: float) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Central-difference kernels (1x3 and 3x1) scaled to derivatives per unit of the
    normalised image coordinates."""
    return (np.array([[-0.5 * fx, 0, 0.5 * fx]], np.float32),
            np.array([[-0.5 * fy], [0], [0.5 * fy]], np.float32))


def _incidence_cos(depth_m: NDArray[np.float32], sensor: DepthSensor) -> NDArray[np.float32]:
    """Cosine of the angle between the ray and the surface normal, on every other row
    and column (pixel (2i, 2j) of ``depth_m`` at [i, j]).

    From the gradient of inverse depth w = 1/z, which is affine for a plane
    n·X = c: with normalised image coordinates (x, y), ∂w/∂x = n_x/c, ∂w/∂y = n_y/c
    and w − x·∂w/∂x − y·∂w/∂y = n_z/c, so cos θ = w / (|g|·sqrt(1 + x² + y²)).
    The angle varies slowly, so it is computed at half resolution (central
    differences over 2 px) and stands for the 2x2 block (:func:`_oblique_pixels`).
    It is 1 (normal incidence) where a neighbour has no reading and across depth
    steps (a second difference of inverse depth above 0.5 native disparity px,
    :func:`_disparity_kink`'s edge threshold), where a surface angle means nothing.
    A value depends on the 3x3 half-resolution neighbourhood only.
    """
    intr = sensor.intrinsics
    inv = np.float32(1.0) / depth_m[::2, ::2]               # no reading (inf) -> 0
    x, y, inv_norm = _ray_tables(inv.shape[1], inv.shape[0], intr.fx / 2, intr.fy / 2,
                                 intr.cx / 2, intr.cy / 2)
    kx, ky = _diff_kernels(intr.fx / 2, intr.fy / 2)
    gx = cv2.filter2D(inv, -1, kx, borderType=cv2.BORDER_REPLICATE)
    gy = cv2.filter2D(inv, -1, ky, borderType=cv2.BORDER_REPLICATE)
    gz = inv - x * gx - y * gy
    norm = cv2.magnitude(cv2.magnitude(gx, gy), gz)
    with np.errstate(divide="ignore", invalid="ignore"):
        cos = inv * inv_norm / norm
    complete = cv2.erode((inv > 0).view(np.uint8), _KERNEL3).view(bool)
    if sensor.baseline_m > 0:
        step_inv_m = np.float32(0.5 / (sensor.baseline_m * sensor.disparity_focal_px))
        for k in (_KINK_KERNELS[0], _KINK_KERNELS[1]):
            second = cv2.filter2D(inv, -1, k, borderType=cv2.BORDER_REPLICATE)
            complete &= np.abs(second) <= step_inv_m
    cos[~(complete & (cos <= 1))] = 1.0          # also NaN (0/0 without readings)
    return cos


def _oblique_pixels(cos_half: NDArray[np.float32], below: float, shape: tuple[int, int]
                    ) -> tuple[NDArray[np.float32], NDArray[np.intp], NDArray[np.bool_] | None]:
    """The pixels whose incidence cosine, from the half-resolution map of
    :func:`_incidence_cos`, is below ``below``: every half-resolution pixel stands for
    its 2x2 block of an image of ``shape``.

    Returns
    -------
    (cos, idx, keep)
        The cosine of each such block (n,); the flat indices of their pixels, the
        blocks' top-left pixels first, then the top-right, bottom-left and
        bottom-right ones; and, where the image's edge cuts blocks (odd sizes), which
        of the 4n block pixels exist (else None). :func:`_per_pixel` spreads per-block
        values over ``idx``.
    """
    h, w = shape
    hw = cos_half.shape[1]
    half = np.flatnonzero(cos_half < np.float32(below))
    i, j = np.divmod(half, hw)
    base = 2 * i * w + 2 * j
    idx = np.concatenate((base, base + 1, base + w, base + w + 1))
    keep = None
    if h % 2 or w % 2:
        keep = np.concatenate((np.ones(half.size, bool), 2 * j + 1 < w, 2 * i + 1 < h,
                               (2 * i + 1 < h) & (2 * j + 1 < w)))
        idx = idx[keep]
    return _pixels(cos_half)[half], idx, keep


def _per_pixel(values: NDArray[Any], keep: NDArray[np.bool_] | None) -> NDArray[Any]:
    """Per-block values of :func:`_oblique_pixels` for each of its pixels."""
    out = np.tile(values, 4)
    return out if keep is None else out[keep]


class _Frame:
    """Maps the steps derive from one frame's depth, passed from step to step.

    Each map belongs to one depth array (held, compared by identity): a step asks for
    the map of its input and gets it computed once. A step that knows how its output
    differs from its input carries the map over: after pixels change their values
    (:meth:`moved`) the planarity map is recomputed around them only; after pixels
    lose their readings (:meth:`dropped`) the incidence map is set to normal
    incidence around them, which is what recomputing it would give. A map nobody
    carried over is computed afresh, so the result never depends on the carrying.
    """

    __slots__ = ("kink_of", "kink_map", "cos_of", "cos_map")

    def __init__(self) -> None:
        self.kink_of = self.cos_of = None

    def kink(self, depth_m: NDArray[np.float32]) -> NDArray[np.float32]:
        """:func:`_disparity_kink` of ``depth_m`` (read-only)."""
        if self.kink_of is not depth_m:
            self.kink_of, self.kink_map = depth_m, _disparity_kink(depth_m)
        return self.kink_map

    def cos(self, depth_m: NDArray[np.float32], sensor: DepthSensor) -> NDArray[np.float32]:
        """:func:`_incidence_cos` of ``depth_m`` (read-only)."""
        if self.cos_of is not depth_m:
            self.cos_of, self.cos_map = depth_m, _incidence_cos(depth_m, sensor)
        return self.cos_map

    def moved(self, before: NDArray[np.float32], after: NDArray[np.float32],
              v: NDArray[np.intp], u: NDArray[np.intp]) -> None:
        """``after`` is ``before`` except at the pixels (``v``, ``u``)."""
        if self.kink_of is before:
            self.kink_of = after
            if v.size:            # the map is the frame's own: updated in place
                _kink_after_change(self.kink_map, after, v, u)

    def dropped(self, before: NDArray[np.float32], after: NDArray[np.float32],
                idx: NDArray[np.intp]) -> None:
        """``after`` is ``before`` with the pixels ``idx`` (flat) set to inf."""
        if self.cos_of is before:
            self.cos_of = after
            w = before.shape[1]
            v, u = np.divmod(idx, w)
            sampled = (v % 2 == 0) & (u % 2 == 0)     # pixels the half-resolution map reads
            if sampled.any():
                hit = np.zeros(self.cos_map.shape, np.uint8)
                hit[v[sampled] // 2, u[sampled] // 2] = 1
                self.cos_map[cv2.dilate(hit, _KERNEL3).view(bool)] = 1.0   # the frame's own


@functools.lru_cache(maxsize=8)
def _column_table(width: int) -> NDArray[np.float32]:
    """Column numbers 0 .. ``width`` - 1 as a read-only float32 row (1, W)."""
    u = np.arange(width, dtype=np.float32)[None, :]
    u.setflags(write=False)
    return u


def _pixels(image: NDArray[Any]) -> NDArray[Any]:
    """``image`` as one row of pixels: a view of a C-contiguous array (writes go
    through; every array the steps make is one), else a copy (for reading). Indexing
    it is several times faster than ``image.flat[...]``, with the same result."""
    return image.reshape(-1)


def _as_depth(depth_m: NDArray[np.floating], sensor: DepthSensor) -> NDArray[np.float32]:
    """``depth_m`` as C-contiguous float32 (no copy when it already is), checked against
    the sensor. The arrays the steps derive from it are then C-contiguous too, so
    :func:`_pixels` of them are views."""
    d = np.ascontiguousarray(depth_m, dtype=np.float32)
    if d.shape != (sensor.height, sensor.width):
        raise ValueError(f"depth map has shape {d.shape}, but sensor {sensor.name!r} streams "
                         f"{sensor.width}x{sensor.height} (expected ({sensor.height}, "
                         f"{sensor.width}))")
    return d


def _check_probability(name: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a probability in [0, 1], got {value}")


def _check_non_negative(name: str, value: float) -> None:
    if not value >= 0.0:  # also rejects NaN
        raise ValueError(f"{name} must be >= 0, got {value}")


def _check_window(name: str, value: int) -> None:
    if value < 3 or value % 2 == 0:
        raise ValueError(f"{name} must be odd and >= 3, got {value}")


def _check_factor(factor: float) -> float:
    factor = float(factor)
    if not factor >= 0.0:
        raise ValueError(f"scale factor must be >= 0, got {factor}")
    return factor


def _local_range(values: NDArray[np.float32], valid: NDArray[np.bool_],
                 window_px: int) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Min and max of ``values`` over valid pixels in each ``window_px`` square window.

    Pixels with no valid neighbour get (inf, 0). Image borders are ignored
    (OpenCV's default morphology border).
    """
    kernel = np.ones((window_px, window_px), np.uint8)
    lo = cv2.erode(np.where(valid, values, _INF), kernel)
    hi = cv2.dilate(np.where(valid, values, np.float32(0.0)), kernel)
    return lo, hi


# --------------------------------------------------------------------------- Kinect v1 steps


@dataclass(frozen=True, slots=True)
class LateralNoise:
    """Random lateral shifts of where each pixel samples the scene (§2.3, §2.6).

    Every output pixel reads the input at its own position plus a Gaussian shift
    of ``sigma_px`` per axis, rounded to the nearest pixel (and clamped to the
    image). It is a pure lookup: edges get ragged, holes may grow or shrink by a
    pixel, but no depth value is invented (simkinect interpolates bilinearly,
    which makes mixed depths; for v1 the correlation window invalidates those,
    §2.5.6, so nearest-neighbour is the closer model).

    With the defaults every pixel is shifted independently (the legacy model,
    which frays every silhouette into a salt-and-pepper fringe and roughens
    slanted surfaces). Real edges are clean and wobble smoothly, because the
    correlation window moves them by the same amount over several pixels; two
    fields model that (``noise_preset("kinect_v1")`` uses both):
    ``coherence_px`` > 0 draws the shifts from a smooth random field (white
    noise blurred by a Gaussian of that width, rescaled to unit variance), and
    ``edge_jump_disparity_px`` > 0 shifts only pixels within one pixel of a depth
    step of at least that many native disparity pixels (see :class:`EdgeDropout`),
    so smooth and slanted surfaces keep their exact depths.

    Parameters
    ----------
    sigma_px
        Standard deviation of the shift, per axis, in pixels of the output image.
        0.5 px is simkinect's value (§2.3); Nguyen's lateral σ is 0.8 px at
        640x480 (§2.2). [E]
    coherence_px
        Correlation length of the shift field in output pixels; 0 = independent. [E]
    edge_jump_disparity_px
        Depth steps (native disparity pixels, planarity test) whose neighbourhood
        is shifted; 0 = every pixel. [E]
    """

    sigma_px: float = 0.5
    coherence_px: float = 0.0
    edge_jump_disparity_px: float = 0.0

    def __post_init__(self) -> None:
        _check_non_negative("sigma_px", self.sigma_px)
        _check_non_negative("coherence_px", self.coherence_px)
        _check_non_negative("edge_jump_disparity_px", self.edge_jump_disparity_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Resample ``depth_m`` at randomly shifted pixel positions; see the class docstring."""
        return self._run(_as_depth(depth_m, sensor), sensor, rng, _Frame())

    def _run(self, d: NDArray[np.float32], sensor: DepthSensor, rng: np.random.Generator,
             frame: _Frame) -> NDArray[np.float32]:
        if self.sigma_px == 0:
            return d.copy()
        h, w = d.shape
        reach, dv_table, du_table = _shift_sampler(float(self.sigma_px))
        if self.edge_jump_disparity_px > 0 and sensor.baseline_m > 0:
            jump_inv_m = np.float32(self.edge_jump_disparity_px
                                    / (sensor.baseline_m * sensor.disparity_focal_px))
            near_edge = cv2.dilate((frame.kink(d) > jump_inv_m).view(np.uint8), _KERNEL3)
            idx = np.flatnonzero(near_edge.view(bool))
            v, u = np.divmod(idx, w)
        else:                                    # every pixel
            idx = None
            v, u = (a.ravel() for a in np.indices((h, w)))
        if v.size == 0:
            out = d.copy()
        else:
            if self.coherence_px > 0:
                field = (_field_at(rng, v, u, self.coherence_px, channels=2,
                                   scale=self.sigma_px) if idx is not None else
                         _smooth_normal(rng, (h, w), self.coherence_px, channels=2,
                                        scale=self.sigma_px).reshape(-1, 2))
                shift = np.clip(np.rint(field), -reach, reach).astype(np.intp)
                dv, du = shift[:, 0], shift[:, 1]
            else:
                codes = _uint16_codes(rng, (v.size,))
                dv, du = dv_table[codes], du_table[codes]
            # Clamping the shifted position to the image = edge replication.
            at = np.clip(v + dv, 0, h - 1) * w + np.clip(u + du, 0, w - 1)
            if idx is None:
                return _pixels(d)[at].reshape(h, w)
            out = d.copy()
            _pixels(out)[idx] = _pixels(d)[at]
        frame.moved(d, out, v, u)
        return out

    def scaled(self, factor: float) -> LateralNoise:
        return dataclasses.replace(self, sigma_px=self.sigma_px * _check_factor(factor))


@dataclass(frozen=True, slots=True)
class DisparityNoise:
    """Disparity noise and 1/``subpixel``-px quantization of structured light (§1.3, §2.2).

    Depth ``z`` becomes continuous raw disparity ``r = subpixel·b·f / z`` (in units
    of 1/``subpixel`` px, f = ``sensor.disparity_focal_px`` of the native 640x480
    sensor, b = ``sensor.baseline_m``); then ``r' = round(r + N(0, sigma_raw))`` and
    ``z' = subpixel·b·f / r'``. One raw unit is a depth step
    Δz = z² / (subpixel·b·f): 2.9 mm at 1 m, 11.6 mm at 2 m, 26 mm at 3 m. With the
    default, constant law the total disparity error is sqrt(sigma_raw² + 1/12) ≈ 0.49
    units, which gives σz ≈ 1.42e-3·z² m: Khoshelham & Oude Elberink's 1.425e-3·z² and,
    within 10 % at 2-3 m, Nguyen et al.'s 0.0012 + 0.0019·(z − 0.4)² (the
    "disparity-domain equivalent" of §2.2). The grid sits on whole raw units; the
    device's offset d_off only shifts its phase, which is not observable.

    Passes the depth through unchanged for a sensor without a baseline (ToF).

    Three refinements, off by default (the legacy model) and on in
    ``noise_preset("kinect_v1")``:

    - Depth law (``depth_law="nguyen"``). Nguyen et al.'s axial σ_z = 0.0012 +
      0.0019·(z − 0.4)² m is not proportional to z²: in raw units it is 0.52 at
      2-3 m but 0.61 at 1.1 m and 0.82 at 0.8 m, and real frames of a person at
      1.1 m show 0.52 units of noise on smooth patches alone, more than the
      constant model's whole error. With this law the noise before rounding at
      depth z is sigma_raw·h(z)/h(2 m), where h(z) = sqrt((σ_z(z)/Δz)² − 1/12)
      is Nguyen's σ in raw units less the rounding; sigma_raw = 0.44 gives
      Nguyen's σ_z at every depth (6.06 mm at 2 m).
    - Spatial correlation. The correlation window makes neighbouring pixels share
      most of their dots, so their errors are correlated (real Kinect v1 frames:
      lag-1 correlation 0.40 at 320x240). A share ``correlated_fraction`` of the
      noise variance comes from a smooth field (:func:`_smooth_normal`, correlation
      length ``correlation_px``), the rest is white; the total stays ``sigma_raw``.
    - Incidence angle (Nguyen et al. 2012, §2.2): axial σ is flat up to 60 deg and
      then grows by 0.0001/√z·θ²/(π/2 − θ)² m. ``incidence_scale`` times that term
      is added (in quadrature, as raw units at the pixel's depth); θ comes from the
      local gradient of inverse depth (:func:`_incidence_cos`), one per 2x2 block,
      and so does the term (at the depth of the block's pixel the angle is read
      at); the extra noise is drawn per pixel.

    Parameters
    ----------
    sigma_raw
        Standard deviation of the disparity noise before rounding, in raw units
        (1/``subpixel`` px); with ``depth_law="nguyen"``, its value at 2 m. [D/E, §2.2]
    subpixel
        Sub-pixel interpolation factor of the disparity (8 for Kinect v1, §1.1).
    correlated_fraction
        Share of the noise variance that is spatially correlated, in [0, 1]. [E, fitted]
    correlation_px
        Correlation length of that share, in output pixels. [E]
    incidence_scale
        Multiplier of Nguyen's grazing-angle term; 0 = off.
    depth_law
        ``"constant"`` (σ_z ∝ z², Khoshelham & Oude Elberink) or ``"nguyen"``
        (Nguyen et al.'s axial law, above). [D, §2.2]
    """

    sigma_raw: float = 0.4
    subpixel: int = 8
    correlated_fraction: float = 0.0
    correlation_px: float = 1.0
    incidence_scale: float = 0.0
    depth_law: str = "constant"

    def __post_init__(self) -> None:
        _check_non_negative("sigma_raw", self.sigma_raw)
        if self.subpixel < 1:
            raise ValueError(f"subpixel must be a positive integer, got {self.subpixel}")
        if self.depth_law not in _DEPTH_LAWS:
            raise ValueError(f"depth_law must be one of {', '.join(_DEPTH_LAWS)}, "
                             f"got {self.depth_law!r}")
        _check_probability("correlated_fraction", self.correlated_fraction)
        if not self.correlation_px > 0:
            raise ValueError(f"correlation_px must be > 0, got {self.correlation_px}")
        _check_non_negative("incidence_scale", self.incidence_scale)

    def depth_step_m(self, depth_m: float | NDArray[np.floating], sensor: DepthSensor
                     ) -> float | NDArray[np.floating]:
        """Depth change per raw disparity unit at ``depth_m``: z² / (subpixel·b·f), metres."""
        return np.asarray(depth_m) ** 2 / (self.subpixel * sensor.baseline_m
                                           * sensor.disparity_focal_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Add disparity noise and quantize; see the class docstring."""
        return self._run(_as_depth(depth_m, sensor), sensor, rng, _Frame())

    def _run(self, d: NDArray[np.float32], sensor: DepthSensor, rng: np.random.Generator,
             frame: _Frame) -> NDArray[np.float32]:
        if sensor.baseline_m == 0:
            return d.copy()
        k = self._raw_per_inverse_m(sensor)
        raw = k / d  # inf (no reading) -> 0
        if self.sigma_raw > 0:
            scale, shape = self._sigma_at(raw, k)    # sigma = scale (x shape, per pixel)
            f = self.correlated_fraction
            noise = (_smooth_normal(rng, d.shape, self.correlation_px,
                                    scale=scale * math.sqrt(f)) if f > 0 else None)
            if f < 1:
                white = np.float32(scale * math.sqrt(1 - f)) * _standard_normal(rng, d.shape)
                noise = white if noise is None else np.add(noise, white, out=noise)
            if shape is not None:
                noise *= shape
            raw += noise
        if self.incidence_scale > 0:
            idx, sigma = self._incidence_sigma_raw(d, frame.cos(d, sensor), sensor)
            if idx.size:
                _pixels(raw)[idx] += sigma * _standard_normal(rng, (idx.size,))
        np.rint(raw, out=raw)
        # r' <= 0 (beyond ~500 m, or no reading) has no depth: r' = +0, so k / r' = inf.
        raw[~np.isfinite(d) | (raw <= 0)] = 0
        with np.errstate(divide="ignore"):
            return np.divide(k, raw, out=raw)

    def _incidence_sigma_raw(self, d: NDArray[np.float32], cos_half: NDArray[np.float32],
                             sensor: DepthSensor
                             ) -> tuple[NDArray[np.intp], NDArray[np.float32]]:
        """Flat indices of the pixels seen beyond 60 deg (from the half-resolution
        incidence map ``cos_half``), and Nguyen's extra σ there (times
        ``incidence_scale``) in raw units, computed once per 2x2 block at the depth of
        the block's top-left pixel (the one the angle is computed from)."""
        cos, idx, keep = _oblique_pixels(cos_half, 0.5, d.shape)     # beyond 60 deg only
        theta = np.arccos(cos)
        z = _pixels(d)[idx[:cos.size]]                 # the blocks' top-left pixels
        # Nguyen's term, switched on beyond 60 deg (it is 0.3 mm there at 2 m).
        sigma_m = (np.float32(1e-4) / np.sqrt(z) * theta ** 2
                   / np.maximum(np.float32(np.pi / 2) - theta, np.float32(1e-3)) ** 2)
        # raw = k/z, so σ_raw = σ_z·k/z². Nguyen adds the term to σ, so an independent
        # term x on top of the base b = sqrt(sigma_raw² + 1/12) is sqrt(x² + 2·b·x):
        # then sqrt(b² + that²) = b + x.
        k = self._raw_per_inverse_m(sensor)
        x = np.float32(self.incidence_scale) * sigma_m * k / (z * z)
        scale, shape = self._sigma_at(k / z, k)
        sigma = np.float32(scale) if shape is None else np.float32(scale) * shape
        b = np.sqrt(sigma * sigma + np.float32(1 / 12))
        return idx, _per_pixel(np.sqrt(x * x + 2 * b * x).astype(np.float32), keep)

    def _raw_per_inverse_m(self, sensor: DepthSensor) -> np.float32:
        """k of raw = k / z: subpixel·b·f, in raw units times metres."""
        return np.float32(self.subpixel * sensor.baseline_m * sensor.disparity_focal_px)

    def _sigma_at(self, raw: NDArray[np.float32], k: np.float32
                  ) -> tuple[float, NDArray[np.float32] | None]:
        """The noise before rounding at raw disparities ``raw`` (0 = no reading), in raw
        units, as ``(scale, shape)``: sigma = scale x shape, pixel by pixel.

        The constant law is ``(sigma_raw, None)``; Nguyen's is shape = h(z) at each pixel
        (:func:`_nguyen_shape`) and scale = sigma_raw / h(2 m)."""
        if self.depth_law == "constant":
            return self.sigma_raw, None
        at_2m = float(_nguyen_shape(np.array([k / np.float32(2.0)]), k)[0])
        return self.sigma_raw / at_2m, _nguyen_shape(raw, k)

    def scaled(self, factor: float) -> DisparityNoise:
        """sigma_raw and incidence_scale times ``factor``."""
        factor = _check_factor(factor)
        return dataclasses.replace(self, sigma_raw=self.sigma_raw * factor,
                                   incidence_scale=self.incidence_scale * factor)


_DEPTH_LAWS = ("constant", "nguyen")


def _nguyen_shape(raw: NDArray[np.float32], k: np.float32) -> NDArray[np.float32]:
    """h = sqrt(t² − 1/12) at raw disparities ``raw``, where t is Nguyen's axial σ_z in
    raw units: σ_z(z)·k/z² with z = k/r, the quadratic (0.0012·r² + 0.0019·(k − 0.4·r)²)/k
    in r (finite at r = 0, no reading). One new array, computed in place."""
    k = float(k)
    h = raw * np.float32((0.0012 + 0.0019 * 0.4 ** 2) / k)
    h -= np.float32(2 * 0.0019 * 0.4)
    h *= raw
    h += np.float32(0.0019 * k)
    np.square(h, out=h)
    h -= np.float32(1 / 12)
    np.maximum(h, 0, out=h)
    return np.sqrt(h, out=h)


@dataclass(frozen=True, slots=True)
class WindowFill:
    """The correlation window's fill: gaps narrower than the window read as the
    surface around them (§2.3 step 3, §2.4 step 4, §2.5.2: "the window fill dilates
    valid regions by about 3 px").

    The Kinect matches a 9x9 window of speckle and fills every pixel within r <= 3
    native pixels of a matched one (simkinect; BlenSor's fill radius 3.1 px). A gap
    a few pixels wide, between two fingers of a fist or two fingers held together,
    is never matched on its own: the window around it is dominated by the nearer
    surface on both sides, so the sensor reports that surface and the gap is closed.
    A render has no window, so a simulated hand shows every gap between its finger
    capsules, and :class:`EdgeDropout` then empties them; without this step a
    simulated fist at 1 m has 1.5x the real share of missing pixels inside its
    outline (``docs/fidelity-depth.md``, "Hands").

    Model: a grey closing of the disparity (1/z; no reading = 0), which is an
    opening of the depth, with a square of side ``window_native_px`` native pixels
    scaled to the output width (640 px is native) and rounded down to an odd size:
    7x7 at 640x480, 3x3 at 320x240, so that a gap up to 6 native pixels wide between
    nearer surfaces takes one of their depths. A closing leaves straight edges and
    convex outlines where they are and only fills concave notches and gaps: no
    surface grows, none is thinned. Under 3 output pixels it does nothing.
    Deterministic; it goes first in the chain, on the rendered geometry
    (:meth:`DepthNoise.seen_depth`, on which the simulator labels the user image).

    Departures: the device's fill also spreads into small holes the other steps
    make; here it acts on the geometry only, so that the calibrated holes
    (projector shadows, edge and grazing dropouts) are untouched.

    Parameters
    ----------
    window_native_px
        Side of the filled square at 640 px width: 2 x the fill radius of 3 native
        pixels, plus one.
    """

    window_native_px: int = 7

    def __post_init__(self) -> None:
        _check_window("window_native_px", self.window_native_px)

    def side_px(self, width_px: int) -> int:
        """The square's side in output pixels for an image ``width_px`` wide (odd;
        1 = nothing to fill)."""
        return 2 * int(self.window_native_px * width_px / 1280.0) + 1

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Close gaps narrower than the window; ``rng`` is unused (deterministic step)."""
        d = _as_depth(depth_m, sensor)
        side = self.side_px(d.shape[1])
        if side < 3:
            return d.copy()
        # A closing of 1/z is an opening of z (1/z falls as z grows): each pixel takes
        # one of the depths around it, bit for bit.
        return cv2.morphologyEx(d, cv2.MORPH_OPEN, np.ones((side, side), np.uint8))

    def scaled(self, factor: float) -> WindowFill:
        _check_factor(factor)
        return self


@dataclass(frozen=True, slots=True)
class ProjectorShadow:
    """Invalidates pixels the IR projector cannot light (§2.4 step 2, §2.5.1).

    Derivation. The projector sits ``b = sensor.baseline_m`` from the IR camera
    towards the sensor's right, at X_sdk = −b (camera frame +x, as in
    render_kinect/BlenSor), with parallel axes. A point (X, Y, Z) appears in the
    mirrored SDK image at column u = cx + f·X/Z and, in the projector's (equally
    mirrored) image, at u_p = cx + f·(X + b)/Z = u + f·b/Z on the same row
    (rows are the epipolar lines). Take two points of a row with u_A < u_B: the
    projector is on A's side, and if u_p(A) >= u_p(B) the surface the camera sees
    between A and B crosses the projector's ray to B before B (the stereo
    ordering constraint), so B is dark. Hence pixel u is lit iff
    u_p(u) > max(u_p(u') for u' < u). Shadows are bands on the right side of
    foreground objects in the SDK image, f·b·(1/z_fg − 1/z_bg) px wide
    (f = ``sensor.focal_px``, the output image's focal length): 10.7 px for 1 m
    in front of 2 m at 320x240.

    Pixels without a reading (inf) have u_p = u and never occlude. Only surfaces
    the camera sees can cast shadows (an occluder hidden from the camera but in
    the projector's way is missed; rare for a person in front of a wall).

    Implementation: the running maximum only needs the last
    K = ceil(max(f·b/Z) − min(f·b/Z)) + 1 pixels (a farther pixel u' < u − K has
    u_p(u') < u_p(u)), so a grey dilation over the K pixels before each one
    replaces ``np.maximum.accumulate`` (3x faster); it falls back to the full scan
    when K is as wide as the image.
    """

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Set projector-shadowed pixels to inf; ``rng`` is unused (deterministic step)."""
        d = _as_depth(depth_m, sensor)
        if sensor.baseline_m == 0:
            return d.copy()
        h, w = d.shape
        u_p = np.float32(sensor.focal_px * sensor.baseline_m) / d  # shift in px; inf -> 0
        lo, hi, _, _ = cv2.minMaxLoc(u_p)
        reach = int(np.ceil(hi - lo)) + 1
        u_p += _column_table(w)
        out = d.copy()
        if reach < w:
            # max over the window [u - reach, u - 1]; the border counts as -inf.
            window = np.ones((1, reach + 1), np.uint8)
            window[0, -1] = 0
            before = cv2.dilate(u_p, window, anchor=(reach, 0))
            out[cv2.compare(u_p, before, cv2.CMP_LE).view(bool)] = _INF
        else:
            running = np.maximum.accumulate(u_p, axis=1)
            out[:, 1:][u_p[:, 1:] <= running[:, :-1]] = _INF
        return out

    def scaled(self, factor: float) -> ProjectorShadow:
        _check_factor(factor)
        return self


@dataclass(frozen=True, slots=True)
class EdgeDropout:
    """Correlation-window failure at depth edges (§2.5.2; [E] model).

    The Kinect matches a 9x9 speckle window; where the window straddles two
    surfaces whose disparities differ by more than the inlier tolerance, too few
    dots agree and the pixel is invalid. This erodes edges and thin structures
    (fingers) and removes the "flying" mixed depths. Model: a valid pixel whose
    ``window_px`` square neighbourhood spans a disparity jump of more than
    ``min_jump_disparity_px`` native pixels, i.e. b·f·(1/z_min − 1/z_max) > jump
    with f = ``sensor.disparity_focal_px``, becomes invalid with probability
    ``probability``, independently per pixel. Neighbours without a reading are
    ignored (holes do not grow). Measuring the jump in disparity keeps smooth
    slanted surfaces intact (a floor 1 m below the sensor spans 0.3 px in a 3x3
    window at 320x240) while a 5 cm step at 2 m (0.5 px) or a hand 0.3 m in front
    of the torso triggers it.

    Passes the depth through unchanged for a sensor without a baseline.

    The defaults are the legacy model: the window's span also fires on steep
    slopes (a plane at 60 deg and 2 m loses 15 % of its pixels, at 70 deg half),
    and independent drops leave a salt-and-pepper fringe with a third of the
    silhouette's band empty, where a real Kinect draws clean, connected edges.
    ``noise_preset("kinect_v1")`` sets the two fields that fix both:
    ``planar=True`` measures the jump as the departure from a plane (the largest
    second difference of inverse depth, which is zero on a plane at any angle;
    slopes are :class:`GrazingDropout`'s business), and ``coherence_px`` > 0 drops
    where a smooth random field (correlation length ``coherence_px``) falls under
    its ``probability`` quantile, so that the edge loses connected runs of
    pixels: it moves, it does not fray; a dropped pixel whose 8 neighbours all
    kept their readings is given back (the window's fill never leaves such a hole).

    Parameters
    ----------
    min_jump_disparity_px
        Disparity span, in native-resolution pixels, above which a pixel is an
        edge pixel (inlier tolerance 0.05-0.1 px per dot in BlenSor/simkinect,
        accumulated over the window). [E]
    probability
        Chance that an edge pixel is dropped. [E]
    window_px
        Side of the neighbourhood in output pixels (odd); unused when ``planar``.
    coherence_px
        Correlation length of the drop decisions along an edge, in output pixels;
        0 = independent per pixel. [E]
    planar
        Jump = departure from a plane (True) or span of the window (False).
    """

    min_jump_disparity_px: float = 0.5
    probability: float = 0.5
    window_px: int = 3
    coherence_px: float = 0.0
    planar: bool = False

    def __post_init__(self) -> None:
        _check_non_negative("min_jump_disparity_px", self.min_jump_disparity_px)
        _check_probability("probability", self.probability)
        _check_window("window_px", self.window_px)
        _check_non_negative("coherence_px", self.coherence_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Drop edge pixels at random; see the class docstring."""
        return self._run(_as_depth(depth_m, sensor), sensor, rng, _Frame())

    def _run(self, d: NDArray[np.float32], sensor: DepthSensor, rng: np.random.Generator,
             frame: _Frame) -> NDArray[np.float32]:
        out = d.copy()
        if self.probability == 0 or sensor.baseline_m == 0:
            return out
        # jump in native pixels = b·f·Δ(1/z); compare in 1/m instead.
        min_jump_inv_m = np.float32(self.min_jump_disparity_px
                                    / (sensor.baseline_m * sensor.disparity_focal_px))
        if self.planar:
            edge = frame.kink(d) > min_jump_inv_m      # 0 where a neighbour has no reading
        else:
            valid = np.isfinite(d)
            inv_lo, inv_hi = _local_range(np.float32(1.0) / d, valid, self.window_px)
            edge = valid & (inv_hi - inv_lo > min_jump_inv_m)
        edge_idx = np.flatnonzero(edge)
        if self.coherence_px > 0:
            from scipy.special import ndtri

            if edge_idx.size:
                v, u = np.divmod(edge_idx, d.shape[1])
                field = _field_at(rng, v, u, self.coherence_px)
                drop = edge_idx[field < np.float32(ndtri(self.probability))]
                _pixels(out)[drop] = _INF
                _restore_isolated(out, d, drop)
            return out
        _pixels(out)[edge_idx[rng.random(edge_idx.size) < self.probability]] = _INF
        return out

    def scaled(self, factor: float) -> EdgeDropout:
        """Probability times ``factor``, capped at 1."""
        return dataclasses.replace(
            self, probability=min(1.0, self.probability * _check_factor(factor)))


@dataclass(frozen=True, slots=True)
class GrazingDropout:
    """Returns lost at grazing incidence (§2.5.3: few holes before 70-80 deg; [E]).

    A pixel whose surface is seen at θ > ``start_deg`` from its normal
    (:func:`_incidence_cos`) is dropped with probability
    ``strength``·((θ − start)/(``full_deg`` − start))², capped at 1, decided by a
    smooth random field (correlation length ``coherence_px``) so that holes come
    in patches, not as isolated pixels (a lone dropped pixel is given back, as in
    :class:`EdgeDropout`). Below ``start_deg`` nothing is dropped. A pixel is
    dropped where the field is under the probability's normal quantile, read by
    interpolation from a table over the incidence cosine (the probability it gives
    is within 2e-4 of the formula); the angle, and so the quantile, is one per 2x2
    block (:func:`_incidence_cos`), the field one per pixel.

    Parameters
    ----------
    start_deg, full_deg
        Angle where losses begin and where every return is lost. [E]
    strength
        Multiplier of the drop probability (what :meth:`scaled` scales).
    coherence_px
        Correlation length of the drop decisions, output pixels. [E]
    """

    start_deg: float = 70.0
    full_deg: float = 88.0
    strength: float = 1.0
    coherence_px: float = 2.0

    def __post_init__(self) -> None:
        if not 0 <= self.start_deg < self.full_deg <= 90:
            raise ValueError(f"need 0 <= start_deg < full_deg <= 90, got "
                             f"{self.start_deg}, {self.full_deg}")
        _check_non_negative("strength", self.strength)
        _check_non_negative("coherence_px", self.coherence_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Drop patches of grazing-angle pixels; see the class docstring."""
        return self._run(_as_depth(depth_m, sensor), sensor, rng, _Frame())

    def _run(self, d: NDArray[np.float32], sensor: DepthSensor, rng: np.random.Generator,
             frame: _Frame) -> NDArray[np.float32]:
        out = d.copy()
        if self.strength == 0:
            return out
        cos_start = math.cos(math.radians(self.start_deg))
        cos, idx, keep = _oblique_pixels(frame.cos(d, sensor), cos_start, d.shape)
        if idx.size == 0:
            return out
        # Φ(field) is uniform on [0, 1] and spatially smooth: drop where Φ(field) < p,
        # i.e. where the field is under the p-quantile (one per 2x2 block).
        nodes = self._quantile_table()
        at = cos * np.float32((nodes.size - 2) / cos_start)
        i = at.astype(np.intp)
        at -= i
        quantile = nodes[i] + at * (nodes[i + 1] - nodes[i])
        v, u = np.divmod(idx, d.shape[1])
        field = _field_at(rng, v, u, self.coherence_px)
        drop = idx[field < _per_pixel(quantile, keep)]
        _pixels(out)[drop] = _INF
        _restore_isolated(out, d, drop)
        frame.dropped(d, out, drop[~np.isfinite(_pixels(out)[drop])])
        return out

    def drop_probability(self, cos: NDArray[np.floating]) -> NDArray[np.float64]:
        """The drop probability at incidence cosines ``cos``: the model above."""
        theta_deg = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        frac = np.clip((theta_deg - self.start_deg) / (self.full_deg - self.start_deg), 0, 1)
        return np.minimum(self.strength * frac * frac, 1.0)

    def _quantile_table(self) -> NDArray[np.float32]:
        """Φ⁻¹ of :meth:`drop_probability` at 4096 equal steps of the cosine from 0 to
        cos(``start_deg``) (and once more past it), clipped to ±8 (a probability under
        1e-15 or over 1 - 1e-15): read by linear interpolation, it moves a
        probability by under 1e-4 of itself where that is above 1e-4."""
        return _grazing_quantiles(self.start_deg, self.full_deg, self.strength)

    def scaled(self, factor: float) -> GrazingDropout:
        """Strength times ``factor``."""
        return dataclasses.replace(self, strength=self.strength * _check_factor(factor))


@functools.lru_cache(maxsize=16)
def _grazing_quantiles(start_deg: float, full_deg: float, strength: float
                       ) -> NDArray[np.float32]:
    """:meth:`GrazingDropout._quantile_table`, cached per parameters (read-only)."""
    from scipy.special import ndtri

    n = 4096
    cos = np.arange(n + 2) * (math.cos(math.radians(start_deg)) / n)
    p = GrazingDropout(start_deg, full_deg, strength).drop_probability(cos)
    table = np.clip(ndtri(p), -8.0, 8.0).astype(np.float32)
    table.setflags(write=False)
    return table


@dataclass(frozen=True, slots=True)
class RandomHoles:
    """A few small random dropouts per frame (§2.5.4: dark, glossy or specular spots; [E]).

    Each frame gets Poisson(``rate``) elliptical holes, uniformly placed, with
    semi-axes uniform in [``min_radius_px``, ``max_radius_px``] and a uniform
    orientation; pixels inside become inf. In addition every pixel loses its
    reading with probability ``pixel_rate``, independently: the lone one-pixel
    holes of a real sensor (0.013 % of the valid body pixels in real Kinect v1
    frames, where the window's fill leaves no other kind).

    Parameters
    ----------
    rate
        Mean number of holes per frame. [E]
    min_radius_px, max_radius_px
        Range of the semi-axes, in output pixels. [E]
    pixel_rate
        Probability that a pixel drops out alone; 0 = none (the legacy model). [fitted]
    """

    rate: float = 2.0
    max_radius_px: float = 4.0
    min_radius_px: float = 1.0
    pixel_rate: float = 0.0

    def __post_init__(self) -> None:
        _check_non_negative("rate", self.rate)
        _check_probability("pixel_rate", self.pixel_rate)
        if not 0 < self.min_radius_px <= self.max_radius_px:
            raise ValueError(f"need 0 < min_radius_px <= max_radius_px, got "
                             f"{self.min_radius_px}, {self.max_radius_px}")

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Punch Poisson-many elliptical holes; see the class docstring."""
        d = _as_depth(depth_m, sensor)
        out = d.copy()
        h, w = d.shape
        n = int(rng.poisson(self.rate)) if self.rate > 0 else 0
        if n:
            self._punch(out, n, rng)
        if self.pixel_rate > 0:
            lone = rng.binomial(h * w, self.pixel_rate)
            _pixels(out)[rng.integers(0, h * w, lone)] = _INF
        return out

    def _punch(self, out: NDArray[np.float32], n: int, rng: np.random.Generator) -> None:
        """Set ``n`` random ellipses of ``out`` to inf, in place."""
        h, w = out.shape
        centre_v = rng.uniform(0, h, n)
        centre_u = rng.uniform(0, w, n)
        semi = rng.uniform(self.min_radius_px, self.max_radius_px, (n, 2))
        angle = rng.uniform(0, np.pi, n)
        r_max = int(np.ceil(self.max_radius_px))
        for cv, cu, (ra, rb), th in zip(centre_v, centre_u, semi, angle):  # n is ~2
            v0, v1 = max(0, int(cv) - r_max), min(h, int(cv) + r_max + 1)
            u0, u1 = max(0, int(cu) - r_max), min(w, int(cu) + r_max + 1)
            dv = np.arange(v0, v1)[:, None] - cv
            du = np.arange(u0, u1)[None, :] - cu
            c, s = np.cos(th), np.sin(th)
            inside = ((du * c + dv * s) / ra) ** 2 + ((dv * c - du * s) / rb) ** 2 <= 1.0
            out[v0:v1, u0:u1][inside] = _INF

    def scaled(self, factor: float) -> RandomHoles:
        """Rate and pixel_rate (capped at 1) times ``factor`` (hole sizes unchanged)."""
        factor = _check_factor(factor)
        return dataclasses.replace(self, rate=self.rate * factor,
                                   pixel_rate=min(1.0, self.pixel_rate * factor))


@dataclass(frozen=True, slots=True)
class RangeLimit:
    """The device's range gate (§1.4, §2.5.5): depths outside
    [``sensor.min_range_mm``, ``sensor.max_range_mm``] become inf. Deterministic."""

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Set out-of-range depths to inf; ``rng`` is unused."""
        d = _as_depth(depth_m, sensor)
        out = d.copy()
        out[(d < np.float32(sensor.min_range_mm / 1000.0))
            | (d > np.float32(sensor.max_range_mm / 1000.0))] = _INF
        return out

    def scaled(self, factor: float) -> RangeLimit:
        _check_factor(factor)
        return self


# --------------------------------------------------------------------------- Kinect v2 steps


@dataclass(frozen=True, slots=True)
class ToFNoise:
    """Axial time-of-flight noise of Kinect v2 (§3, Fankhauser et al. 2015).

    Adds N(0, σz) with σz[mm] = c0 + c1·z + c2·z² (z in m), the normal-incidence
    part of Fankhauser's model: 1.3 mm at 1 m, 1.7 mm at 2 m, 2.7 mm at 3 m,
    4.3 mm at 4 m. No quantization (v2 reports whole millimetres, which
    :func:`to_depth_mm` applies).

    Parameters
    ----------
    sigma_coeffs_mm
        (c0, c1, c2) of the polynomial above, in mm, mm/m and mm/m².
    """

    sigma_coeffs_mm: tuple[float, float, float] = (1.5, -0.5, 0.3)

    def __post_init__(self) -> None:
        if len(self.sigma_coeffs_mm) != 3:
            raise ValueError(f"sigma_coeffs_mm needs 3 coefficients, got {self.sigma_coeffs_mm}")
        object.__setattr__(self, "sigma_coeffs_mm", tuple(float(c) for c in self.sigma_coeffs_mm))

    def sigma_m(self, depth_m: float | NDArray[np.floating]) -> float | NDArray[np.floating]:
        """σz at ``depth_m``, in metres (never negative)."""
        c0, c1, c2 = self.sigma_coeffs_mm
        z = np.asarray(depth_m)
        return np.maximum(c0 + c1 * z + c2 * z * z, 0.0) * 1e-3

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Add depth-dependent Gaussian noise to valid pixels."""
        d = _as_depth(depth_m, sensor)
        if not any(self.sigma_coeffs_mm):
            return d.copy()
        valid = np.isfinite(d)
        z = np.where(valid, d, np.float32(0.0))
        noisy = z + self.sigma_m(z).astype(np.float32) * _standard_normal(rng, d.shape)
        return np.where(valid & (noisy > 0), noisy, _INF)

    def scaled(self, factor: float) -> ToFNoise:
        f = _check_factor(factor)
        c0, c1, c2 = self.sigma_coeffs_mm
        return dataclasses.replace(self, sigma_coeffs_mm=(c0 * f, c1 * f, c2 * f))


@dataclass(frozen=True, slots=True)
class FlyingPixels:
    """Mixed ("flying") pixels of time of flight at depth discontinuities (§3 artifact 1; [E]).

    A ToF pixel straddling an edge integrates both surfaces. Model: a valid pixel
    whose ``window_px`` neighbourhood spans more than ``min_jump_m`` (valid
    neighbours only) takes, with probability ``probability``, a depth uniform
    between the neighbourhood's nearest and farthest depth.

    Parameters
    ----------
    min_jump_m
        Depth span that makes a pixel an edge pixel, metres.
    probability
        Chance that an edge pixel flies.
    window_px
        Side of the neighbourhood in pixels (odd).
    """

    min_jump_m: float = 0.05
    probability: float = 0.3
    window_px: int = 3

    def __post_init__(self) -> None:
        _check_non_negative("min_jump_m", self.min_jump_m)
        _check_probability("probability", self.probability)
        _check_window("window_px", self.window_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Blend some edge pixels between foreground and background depth."""
        d = _as_depth(depth_m, sensor)
        out = d.copy()
        if self.probability == 0:
            return out
        valid = np.isfinite(d)
        lo, hi = _local_range(d, valid, self.window_px)
        edge = np.flatnonzero(valid & (hi - lo > self.min_jump_m))
        fly = edge[rng.random(edge.size) < self.probability]
        mix = rng.random(fly.size, dtype=np.float32)
        _pixels(out)[fly] = _pixels(lo)[fly] + mix * (_pixels(hi)[fly] - _pixels(lo)[fly])
        return out

    def scaled(self, factor: float) -> FlyingPixels:
        """Probability times ``factor``, capped at 1."""
        return dataclasses.replace(
            self, probability=min(1.0, self.probability * _check_factor(factor)))


# --------------------------------------------------------------------------- chains

_STEP_TYPES: dict[str, type] = {cls.__name__: cls for cls in (
    WindowFill, LateralNoise, DisparityNoise, ProjectorShadow, EdgeDropout, GrazingDropout,
    RandomHoles, RangeLimit, ToFNoise, FlyingPixels)}


@dataclass(frozen=True, slots=True)
class DepthNoise:
    """A named chain of noise steps applied in order.

    Parameters
    ----------
    name
        Label for manifests, e.g. the preset name.
    steps
        The steps, each a :class:`NoiseStep`.
    """

    name: str
    steps: tuple[NoiseStep, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", tuple(self.steps))
        for step in self.steps:
            if not isinstance(step, NoiseStep):
                raise TypeError(f"{step!r} is not a noise step (needs apply() and scaled())")

    def apply(self, depth_m: NDArray[np.floating], *, sensor: DepthSensor,
              rng: np.random.Generator, from_seen: bool = False) -> NDArray[np.float32]:
        """Run every step on a copy of ``depth_m``.

        Parameters
        ----------
        depth_m
            (H, W) planar depth in metres, SDK-mirrored, inf = no reading; H, W
            must match ``sensor``. Must not contain NaN, zero or negative values.
        sensor
            The sensor that recorded it (focal lengths, baseline, range).
        rng
            Source of all randomness.
        from_seen
            ``depth_m`` is :meth:`seen_depth`'s output: the steps it ran are skipped
            (the same result as the whole chain on the render, without filling twice).

        Returns
        -------
        numpy.ndarray
            New float32 (H, W) depth map, inf = no reading.
        """
        out = None
        for _, out in self.stages(depth_m, sensor=sensor, rng=rng, from_seen=from_seen):
            pass
        if out is None:                                  # no steps
            return _as_depth(depth_m, sensor).copy()
        return out.copy() if out is depth_m else out

    def seen_depth(self, depth_m: NDArray[np.floating], *, sensor: DepthSensor
                   ) -> NDArray[np.float32]:
        """``depth_m`` as the sensor's matching sees the scene, before any noise: the
        chain's leading :class:`WindowFill` applied (``depth_m`` itself, as float32,
        for a chain without one). The simulator labels the user (player) pixels on
        it, as the SDK labels them on its depth image, so that a gap the sensor fills
        with a hand's depth is the user's too.
        """
        out = _as_depth(depth_m, sensor)
        for step in self.steps[:self._n_seen()]:
            out = step.apply(out, sensor=sensor, rng=None)
        return out

    def _n_seen(self) -> int:
        """How many leading steps :meth:`seen_depth` runs (the window fills)."""
        n = 0
        while n < len(self.steps) and isinstance(self.steps[n], WindowFill):
            n += 1
        return n

    def stages(self, depth_m: NDArray[np.floating], *, sensor: DepthSensor,
               rng: np.random.Generator, from_seen: bool = False
               ) -> Iterator[tuple[NoiseStep, NDArray[np.float32]]]:
        """Run the chain step by step: yields each step and its output, in order (the
        last output is what :meth:`apply` returns). Same arguments as :meth:`apply`
        (with ``from_seen`` the steps of :meth:`seen_depth` are neither run nor yielded).

        The steps of one frame share the maps they derive from the depth (the
        planarity test, the incidence angle): each is computed once and carried
        from step to step where a step knows what it changed (:class:`_Frame`);
        a step run on its own computes them itself, with the same result.
        """
        d = _as_depth(depth_m, sensor)
        if not np.all(d > 0):
            raise ValueError("depth_m must be positive metres or inf (found NaN, 0 or < 0)")
        frame = _Frame()
        out = d
        for step in self.steps[self._n_seen() if from_seen else 0:]:  # each returns a new array
            run = getattr(step, "_run", None)
            out = (run(_as_depth(out, sensor), sensor, rng, frame) if run is not None
                   else step.apply(out, sensor=sensor, rng=rng))
            yield step, out

    def scaled(self, factor: float) -> DepthNoise:
        """The same chain with every stochastic magnitude multiplied by ``factor``.

        Scaled: LateralNoise.sigma_px, DisparityNoise.sigma_raw and
        incidence_scale, EdgeDropout.probability and FlyingPixels.probability
        (capped at 1), GrazingDropout.strength, RandomHoles.rate and pixel_rate,
        ToFNoise.sigma_coeffs_mm. Unchanged: ProjectorShadow, RangeLimit, the
        disparity quantization, correlation lengths, thresholds and hole sizes. So
        ``scaled(0)`` is deterministic: projector shadow, quantization to the
        disparity grid and the range gate only (for kinect_v2, the range gate).
        The name gets a ``"@<factor>"`` suffix unless ``factor`` is 1.
        """
        factor = _check_factor(factor)
        if factor == 1.0:
            return self
        return DepthNoise(f"{self.name}@{factor:g}", tuple(s.scaled(factor) for s in self.steps))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description: ``{"name": ..., "steps": [{"step": class name, **fields}]}``."""
        steps = [{"step": type(s).__name__, **dataclasses.asdict(s)}  # type: ignore[call-overload]
                 for s in self.steps]
        return {"name": self.name, "steps": steps}

    @classmethod
    def from_dict(cls, description: Mapping[str, Any]) -> DepthNoise:
        """Inverse of :meth:`to_dict` (also accepts its JSON round trip)."""
        steps = []
        for entry in description["steps"]:
            fields = dict(entry)
            kind = fields.pop("step")
            if kind not in _STEP_TYPES:
                raise ValueError(f"unknown noise step {kind!r}; known: {', '.join(_STEP_TYPES)}")
            steps.append(_STEP_TYPES[kind](**{k: tuple(v) if isinstance(v, list) else v
                                              for k, v in fields.items()}))
        return cls(str(description["name"]), tuple(steps))


def _preset_steps(name: str) -> tuple[NoiseStep, ...]:
    if name == "ideal":
        return (RangeLimit(),)
    if name == "kinect_v1":
        return (WindowFill(), ProjectorShadow(),
                LateralNoise(sigma_px=0.5, coherence_px=2.0, edge_jump_disparity_px=0.5),
                EdgeDropout(min_jump_disparity_px=0.5, probability=0.5, coherence_px=1.5,
                            planar=True),
                GrazingDropout(),
                DisparityNoise(sigma_raw=0.44, depth_law="nguyen", correlated_fraction=1.0,
                               correlation_px=1.0, incidence_scale=1.0),
                RandomHoles(pixel_rate=1.3e-4), RangeLimit())
    if name == "kinect_v1_legacy":
        return (ProjectorShadow(), LateralNoise(), EdgeDropout(), DisparityNoise(),
                RandomHoles(), RangeLimit())
    if name == "kinect_v2":
        return (FlyingPixels(), ToFNoise(), RangeLimit())
    raise ValueError(f"unknown noise preset {name!r}; choose one of {', '.join(NOISE_PRESETS)}")




def noise_preset(name: str = "kinect_v1") -> DepthNoise:
    """A named noise chain.

    - ``"ideal"``: RangeLimit only (clean depth, range-gated).
    - ``"kinect_v1"`` (default; calibrated on real Kinect v1 frames): WindowFill
      (gaps under 6 native px closed), ProjectorShadow,
      LateralNoise(0.5 px, coherent over 2 px, at edges only), EdgeDropout(0.5 px
      jump by the planarity test, p = 0.5, coherent over 1.5 px), GrazingDropout(70-88
      deg), DisparityNoise(Nguyen's axial law, 0.44 raw at 2 m, 1/8 px, all of it
      correlated over 1 px, Nguyen's incidence term), RandomHoles(2 per frame, radius
      1-4 px, lone pixels 1.3e-4), RangeLimit.
    - ``"kinect_v1_legacy"``: the chain before calibration, every step at its
      defaults: ProjectorShadow, LateralNoise(0.5 px), EdgeDropout(0.5 px jump,
      p = 0.5), DisparityNoise(0.4 raw, 1/8 px), RandomHoles(2 per frame), RangeLimit.
    - ``"kinect_v2"``: FlyingPixels(5 cm jump, p = 0.3), ToFNoise (Fankhauser),
      RangeLimit.

    Raises
    ------
    ValueError
        For an unknown name; the message lists :data:`NOISE_PRESETS`.
    """
    return DepthNoise(name, _preset_steps(name))


def to_depth_mm(depth_m: NDArray[np.floating]) -> NDArray[np.uint16]:
    """Depth in metres to the SDK's uint16 millimetres (rounded), 0 = no reading.

    inf, NaN, values <= 0 and values that round above 65535 mm all become 0.
    """
    mm = np.multiply(depth_m, 1000.0, dtype=np.float64)
    np.rint(mm, out=mm)
    # NaN and -inf fail the first test, inf the second
    mm[~((mm > 0) & (mm <= np.iinfo(np.uint16).max))] = 0.0
    return mm.astype(np.uint16)
