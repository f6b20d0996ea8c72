#!/usr/bin/env python
"""Simulated vs real Kinect v1 skeletons, side by side, with the ratio sim / real.

Real side: the committed statistics ``assets/fidelity/kinect_v1_skeleton.json``
(derived from MSRC-12), or, with ``--real DIR``, statistics recomputed from a local
copy of MSRC-12's csv files; ``--write-assets`` then also replaces the committed file.
Simulated side: :func:`jsl.fidelity.skeleton.simulated_skeleton_statistics` with the
given seed and skeleton-noise level (4 signs x 4 subjects at 2.5 m by default).

Targets (PASS/FAIL column): every length ratio within 10 % of the real median;
still-joint step median and 95th percentile within 1.5x; torso jump rate within 2x.

    .venv/bin/python benchmarks/fidelity_skeleton.py                       # committed real stats
    .venv/bin/python benchmarks/fidelity_skeleton.py --json out.json
    .venv/bin/python benchmarks/fidelity_skeleton.py --preset legacy         # the old noise
    .venv/bin/python benchmarks/fidelity_skeleton.py --real PATH/MicrosoftGestureDataset-RC/data \
        --write-assets                                                      # re-derive the asset
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from jsl.core.dataset import write_json_atomic
from jsl.fidelity.skeleton import (LENGTHS, real_skeleton_statistics,
                                   simulated_skeleton_statistics)

ROOT = Path(__file__).resolve().parents[1]
ASSET = ROOT / "assets" / "fidelity" / "kinect_v1_skeleton.json"
#: Where MSRC-12 comes from: the copy the statistics were derived from.
MSRC12_ORIGIN = {
    "repository": "https://github.com/corazza/pose",
    "commit": "d480ab327de810810ee52cf5e1d4ac7666c6e6dc",
    "folder": "MicrosoftGestureDataset-RC/data",
    "paper": "Fothergill, Mentis, Kohli & Nowozin, 'Instructing people for training gestural "
             "interactive systems', CHI 2012",
}
HOW = ("jsl.fidelity.skeleton.real_skeleton_statistics on every csv file (whole files, "
       "cut='none'); lengths per recording = median over frames with both joints present, "
       "divided by the recording's median shoulder-joint separation; summaries over recordings. "
       "Recompute: benchmarks/fidelity_skeleton.py --real DIR --write-assets")

LENGTH_TOL = 0.10
JITTER_TOL = 1.5
JUMP_TOL = 2.0


def compare(real: dict[str, Any], sim: dict[str, Any]) -> list[dict[str, Any]]:
    """Rows (measure, real, sim, ratio, target, ok) of the comparison."""
    rows: list[dict[str, Any]] = []

    def row(name: str, r: float | None, s: float | None, tol: float | None, kind: str) -> None:
        ratio = s / r if (r and s is not None) else None
        if tol is None or ratio is None:
            ok = None
        elif kind == "pct":
            ok = abs(ratio - 1.0) <= tol
        else:
            ok = 1.0 / tol <= ratio <= tol
        rows.append({"measure": name, "real": r, "sim": s, "ratio": ratio,
                     "target": None if tol is None else (f"±{tol:.0%}" if kind == "pct"
                                                         else f"within {tol:g}x"),
                     "ok": ok})

    row("shoulder width (m)", real["shoulder_width_m"]["median"],
        sim["shoulder_width_m"]["median"], None, "")
    for name in LENGTHS:
        if name == "shoulder_width":
            continue
        row(f"{name} / shoulder width", real["length_ratio"][name]["median"],
            sim["length_ratio"][name]["median"], LENGTH_TOL, "pct")
    for q in ("median", "p95"):
        row(f"still step {q} (mm)", real["still_step_mm"][q], sim["still_step_mm"][q],
            JITTER_TOL, "x")
    row("jump rate > 10 cm, torso", real["jump_rate"]["torso"], sim["jump_rate"]["torso"],
        JUMP_TOL, "x")
    row("jump rate > 10 cm, arms", real["jump_rate"]["arms"], sim["jump_rate"]["arms"], None, "")
    for name in ("upper_arm", "forearm", "shoulder_width", "spine_hip_center"):
        row(f"{name} sd in a sequence (mm)", real["length_sd_mm"][name],
            sim["length_sd_mm"][name], None, "")
    row("inferred joint-frames", real["inferred_rate"], sim["inferred_rate"], None, "")
    row("frames not tracked", real["not_tracked_rate"], sim["not_tracked_rate"], None, "")
    return rows


def _fmt(v: Any) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "PASS" if v else "FAIL"
    if isinstance(v, float):
        return f"{v:.4f}" if abs(v) < 0.1 else f"{v:.3f}"
    return str(v)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--real", help="folder with MSRC-12's csv files (default: committed stats)")
    p.add_argument("--every", type=int, default=1, help="with --real: every n-th file")
    p.add_argument("--write-assets", action="store_true",
                   help="with --real: replace assets/fidelity/kinect_v1_skeleton.json")
    p.add_argument("--seed", type=int, default=100, help="simulated sequences' base seed")
    p.add_argument("--skeleton-noise", type=float, default=1.0, help="skeleton-noise level")
    p.add_argument("--preset", default="kinect_v1", choices=("kinect_v1", "legacy"),
                   help="skeleton-noise model (legacy: the estimates before the calibration)")
    p.add_argument("--distance", type=float, default=2500.0, help="sensor distance, mm")
    p.add_argument("--json", help="write real, sim and the comparison rows here")
    args = p.parse_args(argv)

    if args.real:
        real = real_skeleton_statistics(args.real, every=args.every)
        real["source"].update(MSRC12_ORIGIN, how=HOW)
        if args.write_assets:
            write_json_atomic(ASSET, real)
            print(f"wrote {ASSET.relative_to(ROOT)}", file=sys.stderr)
    else:
        import json
        real = json.loads(ASSET.read_text())

    from jsl.sim.skeleton_noise import SkeletonNoise
    sim = simulated_skeleton_statistics(args.seed, distance_mm=args.distance,
                                        skeleton_noise=SkeletonNoise.preset(args.preset,
                                                                          args.skeleton_noise))
    rows = compare(real, sim)
    print(f"real: {real['source']['dataset']}, {real['n_recordings']} recordings, "
          f"{real['n_frames']} frames; sim: {sim['n_recordings']} sequences, "
          f"{sim['n_frames']} frames, skeleton noise {args.preset} level {args.skeleton_noise:g}\n")
    print("| measure | real | sim | sim / real | target | |\n|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['measure']} | {_fmt(r['real'])} | {_fmt(r['sim'])} | {_fmt(r['ratio'])} "
              f"| {r['target'] or ''} | {_fmt(r['ok']) if r['ok'] is not None else ''} |")
    if args.json:
        write_json_atomic(args.json, {"real": real, "sim": sim, "comparison": rows})
    return 0 if all(r["ok"] is not False for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
