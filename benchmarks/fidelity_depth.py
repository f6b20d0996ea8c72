#!/usr/bin/env python
"""Depth fidelity: real Kinect v1 depth against the simulator, side by side, with ratios.

Usage (from the repository root)::

    .venv/bin/python benchmarks/fidelity_depth.py                    # committed real statistics
    .venv/bin/python benchmarks/fidelity_depth.py --real DIR         # recompute them from DIR
    .venv/bin/python benchmarks/fidelity_depth.py --real DIR --derive   # and rewrite the asset
    .venv/bin/python benchmarks/fidelity_depth.py --json out.json    # also write every number

``DIR`` holds real 640x480 uint16 depth frames in mm (``*.bin``, 16-bit ``*.png`` or
``*.npy``); see ``docs/fidelity-depth.md`` for where the committed ones came from.
The simulated side renders the signer (``jsl.fidelity.depth.simulated_depth_statistics``)
with the calibrated ``kinect_v1`` chain and with ``kinect_v1_legacy``, on ``--seed``
(default 2; the chain was tuned on seed 1), ``--frames`` frames spread over the sign.
It also times the noise chains on one 320x240 frame (frames/s of the noise step alone,
median of ``--repeat`` runs).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from jsl.core.atomic import atomic_path
from jsl.fidelity.depth import real_depth_statistics, simulated_depth_statistics

ROOT = Path(__file__).resolve().parents[1]
ASSET = ROOT / "assets" / "fidelity" / "kinect_v1_depth.json"

#: statistic key path -> (label, target ratio band or None)
ROWS: list[tuple[tuple[str, ...], str, tuple[float, float] | None]] = [
    (("edge_zero_fraction",), "zero fraction, 1-px silhouette band", (0.5, 2.0)),
    (("isolated_hole_rate",), "isolated 1-px holes / valid body px", (0.5, 2.0)),
    (("interior_hole_fraction",), "hole pixels / body px (band excluded)", None),
    (("interior_holes_on_body",), "of which on the person", (0.5, 2.0)),
    (("enclosed_background",), "of which background enclosed between limbs", None),
    (("hole_clusters", "per_10k_body_px"), "hole clusters per 10k body px", None),
    (("hole_clusters", "median_px"), "hole cluster size, median (px)", None),
    (("hole_clusters", "p90_px"), "hole cluster size, p90 (px)", None),
    (("speckle_rate",), "speckle (> 4 steps off 3x3 median)", None),
    (("noise", "sigma_raw"), "noise sigma on smooth patches (raw units)", (0.8, 1.2)),
    (("noise", "lag1_correlation"), "noise lag-1 correlation", (0.8, 1.2)),
    (("median_depth_mm",), "median body depth (mm)", None),
]

SOURCE = {
    "description": "Four real 640x480 depth frames of a person raising a hand at 0.7-1.2 m, "
                   "from a PrimeSense structured-light sensor (the Kinect v1's depth "
                   "engine), committed to a public repository: two as raw uint16 mm dumps "
                   "(the repository's code clips depth beyond 2 m to 2001 mm) and two as "
                   "FastLZ-compressed RGB-D captures whose depth carries the sensor's own "
                   "user segmentation (decoded by benchmarks/kinecthands_rgbd.py, depth "
                   "outside the user mask grown by 4 px set to 0). A third capture in the "
                   "repository's history (kinect_image.bin at 439324c) is the same frame as "
                   "the first raw dump and is not counted twice.",
    "repository": "github.com/jonathantompson/KinectHands",
    "files": [
        {"path": "HandNets/kinect_depth_image_uncompressed.bin",
         "commit": "64deb0d3f16d97adb3e73fcc5f33113a7cff2470"},
        {"path": "TOG_Paper/figures/kinect_texture.bin",
         "commit": "79259013c64a7e49ee9d06ab35575d3e54579e0f"},
        {"path": "kinect_image.bin",
         "commit": "57713dcbfe7d9ac968c39e5aba7e46bf4282a69e"},
        {"path": "kinect_image.bin",
         "commit": "cb79bb2616dfd64c8f555cd1428660f560c0bac2"},
    ],
    "raw_check": "distinct depth values step by 2.85e-3 z^2 mm (2-3 mm at 1 m, 1.4 mm "
                 "at 0.7 m): raw disparity-quantized sensor depth, not smoothed",
    "analysis": "decimated by 2 to 320x240; silhouettes = readings in [400, 2000) mm "
                "closed by 1 px with enclosed holes filled (jsl.fidelity.depth)",
}


def _get(d: dict[str, Any], path: tuple[str, ...]) -> float:
    for k in path:
        d = d[k]
    return float(d)  # type: ignore[arg-type]


def _ratio(sim: float, real: float) -> float:
    return sim / real if real else float("nan")


def noise_speed(repeat: int) -> dict[str, float]:
    """Frames/s of each v1 chain on one 320x240 person-like frame (median of runs)."""
    from jsl.sim.camera import KINECT_V1
    from jsl.sim.noise import noise_preset

    h, w = KINECT_V1.height, KINECT_V1.width
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    frame = 3.0 + 0.002 * (u - w / 2)
    frame[((u - w / 2) / (0.2 * w)) ** 2 + ((v - h / 2) / (0.4 * h)) ** 2 < 1] = 1.8
    frame[((u - w / 2 - 30) / 12) ** 2 + ((v - h / 2 + 20) / 18) ** 2 < 1] = 1.5  # a hand
    frame = frame.astype(np.float32)
    out = {}
    for name in ("kinect_v1_legacy", "kinect_v1"):
        chain = noise_preset(name)
        rng = np.random.default_rng(0)
        chain.apply(frame, sensor=KINECT_V1, rng=rng)  # tables, caches
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            for _ in range(20):
                chain.apply(frame, sensor=KINECT_V1, rng=rng)
            times.append((time.perf_counter() - t0) / 20)
        out[name] = 1.0 / float(np.median(times))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--real", type=Path, help="folder of real depth frames")
    ap.add_argument("--derive", action="store_true",
                    help="rewrite assets/fidelity/kinect_v1_depth.json from --real")
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--frames", type=int, default=24,
                    help="simulated frames, spread over the sign (default 24: a frame "
                         "holds one or two of the lone one-pixel holes)")
    ap.add_argument("--resolution", default="320x240", choices=("320x240", "640x480"),
                    help="the simulated sensor's; 640x480 is decimated by 2 before the "
                         "analysis, as the real frames are (default 320x240)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", type=Path, help="write every number here")
    args = ap.parse_args(argv)
    if args.derive and args.real is None:
        ap.error("--derive needs --real DIR")

    if args.real is not None:
        real = real_depth_statistics(args.real)
        real["source"] = SOURCE
        if args.derive:
            ASSET.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(ASSET) as tmp:
                tmp.write_text(json.dumps(real, indent=2) + "\n")
            print(f"wrote {ASSET.relative_to(ROOT)}")
    else:
        real = json.loads(ASSET.read_text())

    if args.frames < 1:
        ap.error("--frames must be at least 1")
    resolution = tuple(int(v) for v in args.resolution.split("x"))
    sim = {name: simulated_depth_statistics(args.seed, noise=name, distance_mm=900.0,
                                            frames=args.frames, resolution=resolution)
           for name in ("kinect_v1", "kinect_v1_legacy")}
    cal, old = sim["kinect_v1"], sim["kinect_v1_legacy"]

    print(f"Depth fidelity, real ({real['frames']} frames) vs simulated (seed {args.seed}, "
          f"{cal['frames']} frames, {args.resolution}"
          + (", decimated to 320x240" if args.resolution != "320x240" else "") + ")\n")
    print("| statistic | real | kinect_v1 | ratio | kinect_v1_legacy | ratio | target |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    for path, label, band in ROWS:
        r, c, o = _get(real, path), _get(cal, path), _get(old, path)
        ok = "" if band is None else (
            "PASS" if band[0] <= _ratio(c, r) <= band[1] else "FAIL")
        target = "" if band is None else f"{band[0]:g}-{band[1]:g}x {ok}"
        print(f"| {label} | {r:.4g} | {c:.4g} | {_ratio(c, r):.2f} | {o:.4g} | "
              f"{_ratio(o, r):.2f} | {target} |")
        rows.append({"statistic": ".".join(path), "real": r, "kinect_v1": c,
                     "kinect_v1_legacy": o, "ratio": _ratio(c, r),
                     "legacy_ratio": _ratio(o, r), "target": band, "pass": ok or None})

    print(f"\nIncidence angle, plane at {cal['incidence']['depth_m']} m "
          "(Nguyen et al. 2012 as the reference)\n")
    print("| angle (deg) | Nguyen sigma (mm) | kinect_v1 sigma | ratio | holes | "
          "legacy sigma | ratio | legacy holes |")
    print("|---|---|---|---|---|---|---|---|")
    for a, b in zip(cal["incidence"]["angles"], old["incidence"]["angles"]):
        n = a["nguyen_sigma_mm"]
        print(f"| {a['angle_deg']:g} | {n:.2f} | {a['sigma_mm']:.2f} | {a['sigma_mm'] / n:.2f} "
              f"| {100 * a['hole_fraction']:.1f} % | {b['sigma_mm']:.2f} | "
              f"{b['sigma_mm'] / n:.2f} | {100 * b['hole_fraction']:.1f} % |")
    within = all(0.8 <= a["sigma_mm"] / a["nguyen_sigma_mm"] <= 1.2
                 for a in cal["incidence"]["angles"] if a["angle_deg"] <= 60)
    print(f"\nsigma within 20 % of Nguyen up to 60 deg: {'PASS' if within else 'FAIL'}")

    speed = noise_speed(args.repeat)
    print("\nNoise step alone, one 320x240 frame: "
          + ", ".join(f"{k} {v:.0f} frames/s" for k, v in speed.items()))

    if args.json is not None:
        with atomic_path(args.json) as tmp:
            tmp.write_text(json.dumps({"real": real, "simulated": sim, "rows": rows,
                                       "incidence_within_20pct_to_60deg": within,
                                       "noise_frames_per_s": speed}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
