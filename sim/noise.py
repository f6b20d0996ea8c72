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
- §2.1-2.2 Khoshelham & Oude Elberink 2012 and Nguyen et al. 2012: σz ≈
  1.425e-3·z² m, reproduced by σ = 0.4 raw units of disparity noise plus rounding;
- §2.3 simkinect (Handa): Gaussian pixel shifts of σ = 0.5 px (lateral noise);
- §2.4-2.5 BlenSor / render_kinect: projector shadow, correlation-window failure
  at depth edges, random dropouts, range gate;
- §2.6 the recommended v1 pipeline this module follows;
- §3 Fankhauser et al. 2015 for Kinect v2 (time of flight): σz[mm] =
  1.5 − 0.5·z + 0.3·z², and flying pixels at depth discontinuities.

Defaults marked [E] in the reference are engineering choices, not measurements.

Kinect v1 chain (``noise_preset("kinect_v1")``), in order: ProjectorShadow
(geometry, so on the clean depth), LateralNoise, EdgeDropout (on noise-free
values, so disparity noise cannot fake edges), DisparityNoise, RandomHoles,
RangeLimit (the device's range gate acts on the reported depth). Up to
DisparityNoise the chain invents no depth value: every valid pixel holds one of
the clean depths.

Speed: Gaussian samples come from a 16-bit inverse-CDF table (see
:func:`_standard_normal`), several times cheaper than
``Generator.standard_normal``; the whole v1 chain costs well under 2 ms per
320x240 frame.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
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
    "ProjectorShadow",
    "EdgeDropout",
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


def _standard_normal(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """N(0, 1) float32 samples by inverse-CDF lookup of 16-bit uniform integers.

    Exact Gaussian quantiles at a probability resolution of 2**-16, truncated at
    ±4.32 σ: indistinguishable from Gaussian for sensor noise, and about 4x faster
    than ``rng.standard_normal`` (0.2 vs 0.8 ms for 320x240 samples).
    """
    codes = rng.integers(0, 2 ** _LUT_BITS, size=shape, dtype=np.uint16)
    return np.take(_normal_table(), codes)


@functools.lru_cache(maxsize=8)
def _shift_sampler(sigma_px: float, height: int, width: int
                   ) -> tuple[int, NDArray[np.int32], NDArray[np.int32]]:
    """Tables that draw rounded 2-D Gaussian pixel shifts with one 16-bit code per pixel.

    The shift (round(σ·n_v), round(σ·n_u)), n ~ N(0, 1) independent, takes
    values in [-R, R]² with R = ceil(4.4·σ − 0.5) (a larger shift has probability
    1e-5, under the table's resolution). Its joint distribution is tabulated as an
    inverse CDF over 2**16 equal-probability codes, each holding the shift as a
    flat index offset into the image padded by R pixels. The arrays are read-only.

    Returns
    -------
    (R, base, offsets)
        ``base`` (H, W): flat index of every pixel in the padded image;
        ``offsets`` (2**16,): flat index offset for each code.
    """
    from scipy.special import ndtr

    reach = max(0, int(np.ceil(4.4 * sigma_px - 0.5)))
    k = np.arange(-reach, reach + 1)
    p = ndtr((k + 0.5) / sigma_px) - ndtr((k - 0.5) / sigma_px)
    padded_w = width + 2 * reach
    joint = np.outer(p, p).ravel()
    flat_offset = (k[:, None] * padded_w + k[None, :]).ravel()
    cdf = np.cumsum(joint) / joint.sum()
    codes = (np.arange(2 ** _LUT_BITS) + 0.5) / 2 ** _LUT_BITS
    pick = np.minimum(np.searchsorted(cdf, codes), joint.size - 1)
    offsets = flat_offset[pick].astype(np.int32)
    base = ((np.arange(height)[:, None] + reach) * padded_w
            + np.arange(width)[None, :] + reach).astype(np.int32)
    base.setflags(write=False)
    offsets.setflags(write=False)
    return reach, base, offsets


def _as_depth(depth_m: NDArray[np.floating], sensor: DepthSensor) -> NDArray[np.float32]:
    """``depth_m`` as float32 (no copy when it already is), checked against the sensor."""
    d = np.asarray(depth_m, dtype=np.float32)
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

    Parameters
    ----------
    sigma_px
        Standard deviation of the shift, per axis, in pixels of the output image.
        0.5 px is simkinect's value (§2.3); Nguyen's lateral σ is 0.8 px at
        640x480 (§2.2). [E]
    """

    sigma_px: float = 0.5

    def __post_init__(self) -> None:
        _check_non_negative("sigma_px", self.sigma_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Resample ``depth_m`` at randomly shifted pixel positions; see the class docstring."""
        d = _as_depth(depth_m, sensor)
        if self.sigma_px == 0:
            return d.copy()
        h, w = d.shape
        reach, base, offsets = _shift_sampler(float(self.sigma_px), h, w)
        # Edge replication = clamping the shifted position to the image.
        padded = cv2.copyMakeBorder(d, reach, reach, reach, reach, cv2.BORDER_REPLICATE)
        codes = rng.integers(0, 2 ** _LUT_BITS, size=(h, w), dtype=np.uint16)
        return np.take(padded.ravel(), base + np.take(offsets, codes))

    def scaled(self, factor: float) -> LateralNoise:
        return dataclasses.replace(self, sigma_px=self.sigma_px * _check_factor(factor))


@dataclass(frozen=True, slots=True)
class DisparityNoise:
    """Disparity noise and 1/``subpixel``-px quantization of structured light (§1.3, §2.2).

    Depth ``z`` becomes continuous raw disparity ``r = subpixel·b·f / z`` (in units
    of 1/``subpixel`` px, f = ``sensor.disparity_focal_px`` of the native 640x480
    sensor, b = ``sensor.baseline_m``); then ``r' = round(r + N(0, sigma_raw))`` and
    ``z' = subpixel·b·f / r'``. One raw unit is a depth step
    Δz = z² / (subpixel·b·f): 2.9 mm at 1 m, 11.6 mm at 2 m, 26 mm at 3 m. The
    total disparity error is sqrt(sigma_raw² + 1/12) ≈ 0.49 units, which gives
    σz ≈ 1.42e-3·z² m: Khoshelham & Oude Elberink's 1.425e-3·z² and, within 10 %,
    Nguyen et al.'s 0.0012 + 0.0019·(z − 0.4)² (the "disparity-domain equivalent"
    of §2.2). The grid sits on whole raw units; the device's offset d_off only
    shifts its phase, which is not observable.

    Passes the depth through unchanged for a sensor without a baseline (ToF).

    Parameters
    ----------
    sigma_raw
        Standard deviation of the disparity noise before rounding, in raw units
        (1/``subpixel`` px). [D/E, §2.2]
    subpixel
        Sub-pixel interpolation factor of the disparity (8 for Kinect v1, §1.1).
    """

    sigma_raw: float = 0.4
    subpixel: int = 8

    def __post_init__(self) -> None:
        _check_non_negative("sigma_raw", self.sigma_raw)
        if self.subpixel < 1:
            raise ValueError(f"subpixel must be a positive integer, got {self.subpixel}")

    def depth_step_m(self, depth_m: float | NDArray[np.floating], sensor: DepthSensor
                     ) -> float | NDArray[np.floating]:
        """Depth change per raw disparity unit at ``depth_m``: z² / (subpixel·b·f), metres."""
        return np.asarray(depth_m) ** 2 / (self.subpixel * sensor.baseline_m
                                           * sensor.disparity_focal_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Add disparity noise and quantize; see the class docstring."""
        d = _as_depth(depth_m, sensor)
        if sensor.baseline_m == 0:
            return d.copy()
        k = np.float32(self.subpixel * sensor.baseline_m * sensor.disparity_focal_px)
        raw = k / d  # inf (no reading) -> 0
        if self.sigma_raw > 0:
            raw += np.float32(self.sigma_raw) * _standard_normal(rng, d.shape)
        raw = np.rint(raw)
        # r' <= 0 (beyond ~500 m, or no reading) has no depth.
        good = np.isfinite(d) & (raw > 0)
        return np.divide(k, raw, out=np.full_like(d, _INF), where=good)

    def scaled(self, factor: float) -> DisparityNoise:
        return dataclasses.replace(self, sigma_raw=self.sigma_raw * _check_factor(factor))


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
    K = ceil(max(f·b/Z) − min(f·b/Z)) pixels (a farther pixel u' < u − K has
    u_p(u') < u_p(u)), so a 1xK grey dilation replaces ``np.maximum.accumulate``
    (3x faster); it falls back to the full scan when K is as wide as the image.
    """

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Set projector-shadowed pixels to inf; ``rng`` is unused (deterministic step)."""
        d = _as_depth(depth_m, sensor)
        if sensor.baseline_m == 0:
            return d.copy()
        h, w = d.shape
        shift_px = np.float32(sensor.focal_px * sensor.baseline_m) / d  # inf -> 0
        u_p = shift_px + np.arange(w, dtype=np.float32)
        reach = int(np.ceil(shift_px.max() - shift_px.min())) + 1
        if reach < w:
            # max over the window [u - reach + 1, u]; the border counts as -inf.
            running = cv2.dilate(u_p, np.ones((1, reach), np.uint8), anchor=(reach - 1, 0))
        else:
            running = np.maximum.accumulate(u_p, axis=1)
        lit = np.ones((h, w), dtype=bool)
        lit[:, 1:] = u_p[:, 1:] > running[:, :-1]
        return np.where(lit, d, _INF)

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

    Parameters
    ----------
    min_jump_disparity_px
        Disparity span, in native-resolution pixels, above which a pixel is an
        edge pixel (inlier tolerance 0.05-0.1 px per dot in BlenSor/simkinect,
        accumulated over the window). [E]
    probability
        Chance that an edge pixel is dropped. [E]
    window_px
        Side of the neighbourhood in output pixels (odd).
    """

    min_jump_disparity_px: float = 0.5
    probability: float = 0.5
    window_px: int = 3

    def __post_init__(self) -> None:
        _check_non_negative("min_jump_disparity_px", self.min_jump_disparity_px)
        _check_probability("probability", self.probability)
        _check_window("window_px", self.window_px)

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Drop edge pixels at random; see the class docstring."""
        d = _as_depth(depth_m, sensor)
        out = d.copy()
        if self.probability == 0 or sensor.baseline_m == 0:
            return out
        valid = np.isfinite(d)
        inv_lo, inv_hi = _local_range(np.float32(1.0) / d, valid, self.window_px)
        # span in native pixels = b·f·(inv_hi − inv_lo); compare in 1/m instead.
        min_jump_inv_m = self.min_jump_disparity_px / (sensor.baseline_m
                                                       * sensor.disparity_focal_px)
        edge = np.flatnonzero(valid & (inv_hi - inv_lo > min_jump_inv_m))
        out.flat[edge[rng.random(edge.size) < self.probability]] = _INF
        return out

    def scaled(self, factor: float) -> EdgeDropout:
        """Probability times ``factor``, capped at 1."""
        return dataclasses.replace(
            self, probability=min(1.0, self.probability * _check_factor(factor)))


@dataclass(frozen=True, slots=True)
class RandomHoles:
    """A few small random dropouts per frame (§2.5.4: dark, glossy or specular spots; [E]).

    Each frame gets Poisson(``rate``) elliptical holes, uniformly placed, with
    semi-axes uniform in [``min_radius_px``, ``max_radius_px``] and a uniform
    orientation; pixels inside become inf.

    Parameters
    ----------
    rate
        Mean number of holes per frame. [E]
    min_radius_px, max_radius_px
        Range of the semi-axes, in output pixels. [E]
    """

    rate: float = 2.0
    max_radius_px: float = 4.0
    min_radius_px: float = 1.0

    def __post_init__(self) -> None:
        _check_non_negative("rate", self.rate)
        if not 0 < self.min_radius_px <= self.max_radius_px:
            raise ValueError(f"need 0 < min_radius_px <= max_radius_px, got "
                             f"{self.min_radius_px}, {self.max_radius_px}")

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Punch Poisson-many elliptical holes; see the class docstring."""
        d = _as_depth(depth_m, sensor)
        out = d.copy()
        n = int(rng.poisson(self.rate)) if self.rate > 0 else 0
        if n == 0:
            return out
        h, w = d.shape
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
        return out

    def scaled(self, factor: float) -> RandomHoles:
        """Rate times ``factor`` (hole sizes unchanged)."""
        return dataclasses.replace(self, rate=self.rate * _check_factor(factor))


@dataclass(frozen=True, slots=True)
class RangeLimit:
    """The device's range gate (§1.4, §2.5.5): depths outside
    [``sensor.min_range_mm``, ``sensor.max_range_mm``] become inf. Deterministic."""

    def apply(self, depth_m: NDArray[np.float32], *, sensor: DepthSensor,
              rng: np.random.Generator) -> NDArray[np.float32]:
        """Set out-of-range depths to inf; ``rng`` is unused."""
        d = _as_depth(depth_m, sensor)
        inside = (d >= np.float32(sensor.min_range_mm / 1000.0)) & (
            d <= np.float32(sensor.max_range_mm / 1000.0))
        return np.where(inside, d, _INF)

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
        out.flat[fly] = lo.flat[fly] + mix * (hi.flat[fly] - lo.flat[fly])
        return out

    def scaled(self, factor: float) -> FlyingPixels:
        """Probability times ``factor``, capped at 1."""
        return dataclasses.replace(
            self, probability=min(1.0, self.probability * _check_factor(factor)))


# --------------------------------------------------------------------------- chains

_STEP_TYPES: dict[str, type] = {cls.__name__: cls for cls in (
    LateralNoise, DisparityNoise, ProjectorShadow, EdgeDropout, RandomHoles, RangeLimit,
    ToFNoise, FlyingPixels)}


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
              rng: np.random.Generator) -> NDArray[np.float32]:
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

        Returns
        -------
        numpy.ndarray
            New float32 (H, W) depth map, inf = no reading.
        """
        d = _as_depth(depth_m, sensor)
        if not np.all(d > 0):
            raise ValueError("depth_m must be positive metres or inf (found NaN, 0 or < 0)")
        out = d
        for step in self.steps:  # every step returns a new array
            out = step.apply(out, sensor=sensor, rng=rng)
        return out.copy() if out is d else out

    def scaled(self, factor: float) -> DepthNoise:
        """The same chain with every stochastic magnitude multiplied by ``factor``.

        Scaled: LateralNoise.sigma_px, DisparityNoise.sigma_raw,
        EdgeDropout.probability and FlyingPixels.probability (capped at 1),
        RandomHoles.rate, ToFNoise.sigma_coeffs_mm. Unchanged: ProjectorShadow,
        RangeLimit, the disparity quantization, thresholds and hole sizes. So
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
        return (ProjectorShadow(), LateralNoise(), EdgeDropout(), DisparityNoise(),
                RandomHoles(), RangeLimit())
    if name == "kinect_v2":
        return (FlyingPixels(), ToFNoise(), RangeLimit())
    raise ValueError(f"unknown noise preset {name!r}; choose one of {', '.join(NOISE_PRESETS)}")




def noise_preset(name: str = "kinect_v1") -> DepthNoise:
    """A named noise chain.

    - ``"ideal"``: RangeLimit only (clean depth, range-gated).
    - ``"kinect_v1"`` (default): ProjectorShadow, LateralNoise(0.5 px),
      EdgeDropout(0.5 px jump, p = 0.5), DisparityNoise(0.4 raw, 1/8 px),
      RandomHoles(2 per frame, radius 1-4 px), RangeLimit.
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
    mm = np.rint(np.asarray(depth_m, dtype=np.float64) * 1000.0)
    ok = np.isfinite(mm) & (mm > 0) & (mm <= np.iinfo(np.uint16).max)
    return np.where(ok, mm, 0.0).astype(np.uint16)
