"""Depth fidelity: statistics of Kinect v1 depth maps, real and simulated, side by side.

The statistics describe what a recognizer sees at a person's silhouette and inside it:

- ``edge_zero_fraction``: pixels without a reading in the 1-px band just inside a
  silhouette (a salt-and-pepper fringe scores high, a clean edge near 0);
- ``isolated_hole_rate``: one-pixel holes (all 8 neighbours valid) per valid pixel
  inside the body; ``interior_hole_fraction``: every hole pixel inside the body
  (the band excluded) per body pixel; ``hole_clusters``: their connected
  components (count per 10 000 body pixels, median and p90 size in pixels);
  ``interior_holes_on_body``: the same share counting only the holes where the
  person is (for a simulated frame: where the noise-free render has a reading, so
  that background seen through a gap between a hanging arm and the torso, which the
  silhouette fill encloses, is left out and reported as ``enclosed_background``;
  the real frames show no such gap, so for them it equals ``interior_hole_fraction``);
- ``speckle_rate``: valid pixels that deviate by more than 4 disparity steps from
  the median of their 3x3 neighbourhood (outliers, "flying" pixels);
- ``noise``: on smooth patches (5x5 all valid, span under 8 disparity steps) the
  residual after subtracting the 5x5 mean, in raw disparity units (a local
  plane is preserved by a symmetric mean, so for planes only the noise remains):
  its standard deviation and its lag-1 correlation between horizontal and
  vertical neighbours;
- ``incidence``: sigma and hole fraction on a simulated plane tilted by 0-80 deg,
  against Nguyen et al. 2012 (``shared/reference/kinect_models.md`` §2.2).

Silhouettes are cut the same way from real and simulated frames: the pixels with a
reading in the person's depth range, closed by one pixel and with enclosed holes
filled (:func:`silhouette_masks`). Frames are analysed at 320x240 (a 640x480 frame is
decimated by 2, which is what the SDK's 320x240 stream does).

Real data: 640x480 uint16 millimetre frames (raw ``.bin`` dumps of 614 400 bytes,
16-bit ``.png`` or ``.npy``) in one folder, read by :func:`read_depth_frames`.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DepthDataError",
    "K_RAW_MM",
    "depth_statistics",
    "incidence_statistics",
    "nguyen_sigma_mm",
    "read_depth_frames",
    "real_depth_statistics",
    "silhouette_masks",
    "simulated_depth_statistics",
    "tilted_plane_m",
]

#: 8·b·f of Kinect v1 in px·mm: one raw disparity unit is z²/K_RAW_MM millimetres.
K_RAW_MM = 8 * 0.075 * 575.8 * 1000.0
#: Depths at or beyond this are treated as no reading in real and simulated frames alike
#: (the real frames used here clip everything beyond 2 m to 2001 mm).
FAR_CLIP_MM = 2000.0
_KERNEL3 = np.ones((3, 3), np.uint8)


class DepthDataError(ValueError):
    """A real depth file that cannot be read as Kinect depth."""


# --------------------------------------------------------------------------- reading


def _read_one(path: Path) -> NDArray[np.uint16]:
    if path.suffix == ".bin":
        raw = path.read_bytes()
        if len(raw) != 640 * 480 * 2:
            raise DepthDataError(f"{path}: expected a 640x480 uint16 frame (614400 bytes), "
                                 f"got {len(raw)} bytes")
        return np.frombuffer(raw, "<u2").reshape(480, 640).copy()
    if path.suffix == ".npy":
        d = np.load(path, allow_pickle=False)
    else:
        d = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if d is None:
            raise DepthDataError(f"{path}: not a readable image")
    if d.dtype != np.uint16 or d.ndim != 2:
        raise DepthDataError(f"{path}: expected a 2-D uint16 depth map in mm, got "
                             f"{d.dtype} with shape {d.shape}")
    return d


#: Image shape (H, W) -> the step that decimates it to the analysed 320x240.
_DECIMATION = {(480, 640): 2, (240, 320): 1}


def _at_320x240(image: NDArray[Any]) -> NDArray[Any]:
    """A 640x480 image decimated by 2 (what the SDK's 320x240 stream does); 320x240 as is."""
    step = _DECIMATION[image.shape[-2:]]
    return image[..., ::step, ::step]


def read_depth_frames(folder: str | Path) -> list[NDArray[np.uint16]]:
    """Every depth frame in ``folder`` (``*.bin``, ``*.png``, ``*.npy``), at 320x240, in mm.

    Values at or beyond :data:`FAR_CLIP_MM` become 0 (no reading). 640x480 frames are
    decimated by 2.

    Raises
    ------
    DepthDataError
        If the folder holds no frame or a file is not a uint16 depth map.
    """
    folder = Path(folder)
    files = sorted(p for p in folder.glob("*") if p.suffix in (".bin", ".png", ".npy"))
    if not files:
        raise DepthDataError(f"{folder}: no depth frames (*.bin, *.png, *.npy)")
    frames = []
    for path in files:
        d = _read_one(path)
        if d.shape not in _DECIMATION:
            raise DepthDataError(f"{path}: expected 640x480 or 320x240, got {d.shape}")
        d = _at_320x240(d)
        frames.append(np.where(d < FAR_CLIP_MM, d, 0).astype(np.uint16))
    return frames


# --------------------------------------------------------------------------- statistics


def silhouette_masks(depth_mm: NDArray[np.uint16], near_mm: float = 400.0,
                     far_mm: float = FAR_CLIP_MM,
                     region: NDArray[np.bool_] | None = None) -> NDArray[np.bool_]:
    """The person's silhouette: readings in [near, far), closed by 1 px, holes filled.

    ``region`` (optional) restricts the readings first (the simulator passes the
    dilated true user mask, so that the room's floor does not join the person).
    """
    fg = ((depth_mm >= near_mm) & (depth_mm < far_mm)).astype(np.uint8)
    if region is not None:
        fg &= region.astype(np.uint8)
    closed = cv2.morphologyEx(fg, cv2.MORPH_CLOSE, _KERNEL3)
    # Fill enclosed holes: flood the outside from a border of zeros.
    padded = np.pad(closed, 1)
    outside = padded.copy()
    cv2.floodFill(outside, None, (0, 0), 2)
    filled = (outside != 2)[1:-1, 1:-1]
    # Keep components of a reasonable size only (drop specks and cables).
    n, labels, stats, _ = cv2.connectedComponentsWithStats(filled.astype(np.uint8), 8)
    keep = np.zeros(n, bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= 400
    return keep[labels]


def _step_mm(depth_mm: NDArray[np.floating]) -> NDArray[np.floating]:
    return np.asarray(depth_mm, np.float64) ** 2 / K_RAW_MM


def depth_statistics(depth_mm_frames: Sequence[NDArray[np.uint16]],
                     masks: Sequence[NDArray[np.bool_]],
                     clean_depth_mm_frames: Sequence[NDArray[np.uint16]] | None = None
                     ) -> dict[str, Any]:
    """Edge, hole, speckle and noise statistics of depth frames within silhouettes.

    Parameters
    ----------
    depth_mm_frames
        (H, W) uint16 depth in mm, 0 = no reading.
    masks
        (H, W) bool silhouettes (:func:`silhouette_masks`), one per frame.
    clean_depth_mm_frames
        Optional noise-free renders of the same frames (simulated data): a hole
        where the clean frame has no reading either is background enclosed by the
        silhouette, not a sensor hole on the person.

    Returns
    -------
    dict
        The statistics of the module docstring, pooled over the frames, plus
        ``frames``, ``body_pixels`` and ``median_depth_mm``.
    """
    if len(depth_mm_frames) != len(masks) or not len(masks):
        raise ValueError("need one mask per depth frame, and at least one frame")
    if clean_depth_mm_frames is not None and len(clean_depth_mm_frames) != len(masks):
        raise ValueError("need one clean frame per depth frame")
    n_band = n_band_zero = n_body = n_valid = n_iso = n_hole = n_speck = n_gap = 0
    sizes: list[int] = []
    resid_all: list[NDArray] = []
    pairs_h: list[NDArray] = []
    pairs_v: list[NDArray] = []
    depths: list[NDArray] = []
    for k, (d_u16, mask) in enumerate(zip(depth_mm_frames, masks)):
        d = np.asarray(d_u16, np.float32)
        mask = np.asarray(mask, bool)
        valid = d > 0
        inner = cv2.erode(mask.astype(np.uint8), _KERNEL3, borderValue=0).astype(bool)
        band = mask & ~inner
        n_band += int(band.sum())
        n_band_zero += int((band & ~valid).sum())
        body_valid = inner & valid
        n_body += int(inner.sum())
        n_valid += int(body_valid.sum())
        depths.append(d[body_valid])
        # Isolated one-pixel holes: all 8 neighbours valid.
        n_valid_nb = cv2.filter2D(valid.astype(np.float32), -1, np.ones((3, 3), np.float32),
                                  borderType=cv2.BORDER_CONSTANT)
        hole = inner & ~valid
        n_iso += int((hole & (n_valid_nb >= 8 - 1e-3)).sum())
        n_hole += int(hole.sum())
        if clean_depth_mm_frames is not None:
            n_gap += int((hole & (np.asarray(clean_depth_mm_frames[k]) == 0)).sum())
        _, _, st, _ = cv2.connectedComponentsWithStats(hole.astype(np.uint8), 8)
        sizes.extend(st[1:, cv2.CC_STAT_AREA].tolist())
        # Speckle: deviation from the median of the valid pixels of the 3x3 neighbourhood.
        filled = np.where(valid, d, np.float32(0))
        med = _median3(filled, valid)
        step = _step_mm(np.maximum(d, 1.0))
        n_speck += int((body_valid & (np.abs(d - med) > 4 * step)).sum())
        # Noise on smooth patches, in raw disparity units (5x5 all valid, small span).
        all_valid = cv2.erode(valid.astype(np.uint8), np.ones((5, 5), np.uint8),
                              borderValue=0).astype(bool) & inner
        hi = cv2.dilate(filled, np.ones((5, 5), np.uint8))
        lo = cv2.erode(np.where(valid, d, np.float32(1e9)), np.ones((5, 5), np.uint8))
        smooth = all_valid & (hi - lo < 8 * step)
        mean = cv2.blur(filled, (5, 5), borderType=cv2.BORDER_REPLICATE)
        resid = np.where(smooth, (d - mean) / step, np.nan)
        resid_all.append(resid[smooth])
        pairs_h.append(np.stack([resid[:, :-1].ravel(), resid[:, 1:].ravel()]))
        pairs_v.append(np.stack([resid[:-1, :].ravel(), resid[1:, :].ravel()]))
    ph = np.concatenate(pairs_h, axis=1)
    pv = np.concatenate(pairs_v, axis=1)
    sizes_a = np.asarray(sizes, float)
    dep = np.concatenate(depths) if depths else np.zeros(0)
    resid = np.concatenate(resid_all)
    return {
        "frames": len(masks),
        "body_pixels": n_body,
        "median_depth_mm": float(np.median(dep)) if dep.size else float("nan"),
        "edge_zero_fraction": n_band_zero / max(n_band, 1),
        "isolated_hole_rate": n_iso / max(n_valid, 1),
        "interior_hole_fraction": n_hole / max(n_body, 1),
        "interior_holes_on_body": (n_hole - n_gap) / max(n_body, 1),
        "enclosed_background": n_gap / max(n_body, 1),
        "speckle_rate": n_speck / max(n_valid, 1),
        "hole_clusters": {
            "per_10k_body_px": 1e4 * sizes_a.size / max(n_body, 1),
            "median_px": float(np.median(sizes_a)) if sizes_a.size else 0.0,
            "p90_px": float(np.percentile(sizes_a, 90)) if sizes_a.size else 0.0,
        },
        "noise": {
            "smooth_pixels": int(resid.size),
            "sigma_raw": float(np.std(resid)) if resid.size else float("nan"),
            "lag1_correlation": float(np.mean([_pair_corr(ph), _pair_corr(pv)])),
        },
    }


def _median3(values: NDArray[np.float32], valid: NDArray[np.bool_]) -> NDArray[np.float32]:
    """3x3 median over the valid pixels of each neighbourhood (the pixel itself included)."""
    h, w = values.shape
    pad = np.pad(np.where(valid, values, np.nan), 1, constant_values=np.nan)
    stack = np.stack([pad[i:i + h, j:j + w] for i in range(3) for j in range(3)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # all-NaN neighbourhoods
        med = np.nanmedian(stack, axis=0)
    return np.where(np.isfinite(med), med, values).astype(np.float32)


def _pair_corr(pairs: NDArray[np.floating]) -> float:
    ok = np.isfinite(pairs).all(axis=0)
    if ok.sum() < 100:
        return float("nan")
    a, b = pairs[:, ok]
    if a.std() == 0 or b.std() == 0:
        return float("nan")
    return float(np.corrcoef(a, b)[0, 1])


# --------------------------------------------------------------------------- incidence


def nguyen_sigma_mm(depth_m: float, angle_rad: float | NDArray[np.floating]
                    ) -> float | NDArray[np.floating]:
    """Axial sigma of Nguyen et al. 2012 (§2.2) in mm, the term for angles over 60 deg added
    beyond 60 deg."""
    theta = np.asarray(angle_rad, float)
    base = 0.0012 + 0.0019 * (depth_m - 0.4) ** 2
    extra = np.where(theta > np.pi / 3,
                     0.0001 / np.sqrt(depth_m) * theta ** 2 / (np.pi / 2 - theta) ** 2, 0.0)
    return 1000.0 * (base + extra)


def tilted_plane_m(angle_rad: float, depth_m: float, *, width: int = 320, height: int = 240,
                   focal_px: float = 285.63) -> NDArray[np.float32]:
    """Planar depth (metres) of a plane through (0, 0, depth_m) turned about the vertical
    axis by ``angle_rad`` (0 = facing the sensor); inf where the plane is not hit."""
    u = (np.arange(width) - (width - 1) / 2) / focal_px
    v = (np.arange(height) - (height - 1) / 2) / focal_px
    xn, _ = np.meshgrid(u, v)
    # n = (sin a, 0, cos a), n·X = cos a · depth; X = z (xn, yn, 1).
    denom = np.sin(angle_rad) * xn + np.cos(angle_rad)
    with np.errstate(divide="ignore"):
        z = np.where(denom > 1e-6, np.cos(angle_rad) * depth_m / denom, np.inf)
    return z.astype(np.float32)


def incidence_statistics(noise: Any, sensor: Any, *, seed: int,
                         angles_deg: Sequence[float] = (0, 10, 20, 30, 40, 50, 60, 70, 75, 80),
                         depth_m: float = 2.0, frames: int = 8) -> dict[str, Any]:
    """Sigma (mm) and hole fraction on a tilted plane at ``depth_m``, per angle, with
    Nguyen's sigma beside it. The central 16 columns (incidence within 1.6 deg of the
    nominal angle) of the central 60 % of the rows are used."""
    rng = np.random.default_rng(seed)
    h, w = sensor.height, sensor.width
    rows = []
    for a in angles_deg:
        clean = tilted_plane_m(np.deg2rad(a), depth_m, width=w, height=h,
                               focal_px=sensor.focal_px)
        centre = (slice(int(0.2 * h), int(0.8 * h)), slice(w // 2 - 8, w // 2 + 8))
        resid, holes, total = [], 0, 0
        for _ in range(frames):
            out = noise.apply(clean, sensor=sensor, rng=rng)[centre]
            c = clean[centre]
            ok = np.isfinite(out) & np.isfinite(c)
            resid.append(((out - c) * 1000.0)[ok])
            holes += int((~ok & np.isfinite(c)).sum())
            total += int(np.isfinite(c).sum())
        r = np.concatenate(resid)
        rows.append({"angle_deg": float(a),
                     "sigma_mm": float(np.std(r)) if r.size > 10 else float("nan"),
                     "hole_fraction": holes / max(total, 1),
                     "nguyen_sigma_mm": float(nguyen_sigma_mm(depth_m, np.deg2rad(a)))})
    return {"depth_m": depth_m, "angles": rows}


# --------------------------------------------------------------------------- real and simulated


def real_depth_statistics(folder: str | Path) -> dict[str, Any]:
    """:func:`depth_statistics` of the real frames in ``folder`` (:func:`read_depth_frames`)."""
    frames = read_depth_frames(folder)
    masks = [silhouette_masks(d) for d in frames]
    stats = depth_statistics(frames, masks)
    stats["enclosed_background"] = 0.0  # the real frames show no gap between the limbs
    stats["interior_holes_on_body"] = stats["interior_hole_fraction"]
    stats["files"] = sorted(p.name for p in Path(folder).glob("*")
                            if p.suffix in (".bin", ".png", ".npy"))
    return stats


def simulated_depth_statistics(seed: int, *, noise: str = "kinect_v1", sign: str = "come",
                               distance_mm: float = 900.0, frames: int = 6,
                               stature_m: float = 1.70,
                               resolution: tuple[int, int] = (320, 240)) -> dict[str, Any]:
    """:func:`depth_statistics` of a simulated signer, plus the incidence sweep.

    The signer performs ``sign`` at ``distance_mm`` (the real frames show people at
    0.7-1.2 m); ``frames`` frames spread over the sign are analysed, cut out with
    :func:`silhouette_masks` (restricted to the true user mask dilated by 2 px).
    The same sequence is rendered once more without noise (the ``ideal`` chain, same
    seed, so the same motion) to tell sensor holes on the person from background
    enclosed between the limbs (``interior_holes_on_body``). ``resolution`` (W, H),
    320x240 or 640x480, is the sensor's; a 640x480 recording is decimated by 2 before
    the analysis, as the real frames are. The incidence sweep is at 320x240.
    """
    from jsl.sim.body import Anthropometry
    from jsl.sim.camera import sensor_preset
    from jsl.sim.noise import noise_preset
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.skeleton_noise import SkeletonNoise

    if tuple(resolution)[::-1] not in _DECIMATION:
        raise ValueError(f"resolution must be 320x240 or 640x480, got {resolution}")
    sensor = sensor_preset("kinect_v1")
    chain = noise_preset(noise)
    spec = SequenceSpec(sign=sign, subject=Anthropometry.from_stature("fidelity", stature_m),
                        distance_mm=distance_mm, repetition=0, seed=seed,
                        sensor=sensor.at_resolution(*resolution), noise=chain,
                        skeleton_noise=SkeletonNoise(level=0.0))
    rec = simulate(spec).recording
    clean = simulate(dataclasses.replace(spec, noise=noise_preset("ideal"))).recording
    assert rec.depth_mm is not None and rec.user_mask is not None
    assert clean.depth_mm is not None
    picks = np.linspace(0, len(rec.depth_mm) - 1, frames).round().astype(int)
    depth, masks, clean_depth = [], [], []
    kernel = np.ones((5, 5), np.uint8)
    for k in picks:
        d, user, c = (_at_320x240(a[k]) for a in (rec.depth_mm, rec.user_mask, clean.depth_mm))
        d = np.where(d < FAR_CLIP_MM, d, 0).astype(np.uint16)
        region = cv2.dilate(user.astype(np.uint8), kernel).astype(bool)
        depth.append(d)
        masks.append(silhouette_masks(d, region=region))
        clean_depth.append(np.where(c < FAR_CLIP_MM, c, 0))
    stats = depth_statistics(depth, masks, clean_depth)
    stats["incidence"] = incidence_statistics(chain, sensor, seed=seed)
    stats["setup"] = {"noise": noise, "sign": sign, "distance_mm": distance_mm,
                      "frames": frames, "stature_m": stature_m, "seed": seed,
                      "resolution": f"{resolution[0]}x{resolution[1]}"}
    return stats

