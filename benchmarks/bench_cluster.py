#!/usr/bin/env python
"""Generation throughput: local process pool vs dask LocalCluster (frames/s).

Modes, each on the same dataset, each run in a fresh Python process (cold model
caches, no GL context shared) into a fresh temporary directory (removed after):

- ``pool:N``  ``generate(..., workers=N)``: the local ``spawn`` process pool;
- ``local:N`` ``generate(..., cluster="local:N")``: a dask ``LocalCluster`` of N worker
  processes with one thread each (:mod:`jsl.sim.distributed`).

The clock starts right before ``generate()`` (after ``import sim``) and stops when it
returns, so ``fps total`` includes all start-up: the pool's or the cluster's worker
processes, their imports, one model build and GL context per worker. For the
clusters the run is also timed with the cluster started beforehand (``connect``, then
``generate(scheduler=client)``): ``cluster start s`` and ``fps (started)`` are the
cluster's own start-up and the rate once it is up (what a long-lived cluster gives).
``other cores`` is the CPU that every other process on the machine used meanwhile
(from ``/proc/stat``); well above 0 means the machine was shared and the numbers low.

Usage::

    .venv/bin/python benchmarks/bench_cluster.py                 # pool:2, local:1, local:2
    .venv/bin/python benchmarks/bench_cluster.py --modes pool:2,local:2 --repeat 3 \\
        --signs meet,place,study,cheer_up --reps 3 --json out.json

Prints a Markdown table (the median of ``--repeat`` runs per mode).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any
from _table import machine_busy_s  # beside this script

_REPO = Path(__file__).resolve().parents[1]
if str(_REPO) not in sys.path:
    sys.path.insert(0, str(_REPO))

_TAG = "@@BENCH_CLUSTER@@ "


def _process_tree_cpu_s() -> float:
    """CPU-seconds of this process and of its children, reaped or still alive."""
    import resource
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def child(p: dict[str, Any]) -> dict[str, Any]:
    """One run of one mode in this (fresh) process."""
    import jsl.sim  # noqa: F401  (chooses the GL backend; exported to the workers)
    from jsl.core.dataset import read_manifest
    from jsl.sim.dataset import generate, preset_config
    from jsl.sim.distributed import connect

    config = preset_config("quick", signs=tuple(p["signs"]), subjects=tuple(p["subjects"]),
                           distances_mm=tuple(p["distances_mm"]), repetitions=p["reps"],
                           resolution=p["resolution"], seed=p["seed"])
    kind, n = p["mode"].split(":")
    tmp = Path(tempfile.mkdtemp(prefix=f"jsl-bench-cluster-{kind}{n}-"))
    root = tmp / "data"
    out: dict[str, Any] = {"mode": p["mode"], "prestarted": p["prestarted"]}
    try:
        busy0, cpu0 = machine_busy_s(), _process_tree_cpu_s()
        t0 = time.perf_counter()
        t_start = t0                      # when the workers are up, for the started runs
        if kind == "pool":
            generate(root, config, workers=int(n), progress=False)
        elif p["prestarted"]:
            with connect(cluster=p["mode"]) as client:
                client.wait_for_workers(int(n))
                t_start = time.perf_counter()
                generate(root, config, scheduler=client, progress=False)
                t_end = time.perf_counter()
        else:
            generate(root, config, cluster=p["mode"], progress=False)
        if not p["prestarted"]:
            t_end = time.perf_counter()
        wall = time.perf_counter() - t0
        busy = machine_busy_s() - busy0
        ours = _process_tree_cpu_s() - cpu0    # workers reaped by now (pool/cluster closed)
        rows = read_manifest(root)["sequences"]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    frames = sum(int(r["n_frames"]) for r in rows)
    out.update({"frames": frames, "sequences": len(rows), "wall_s": wall,
                "start_s": t_start - t0, "gen_s": t_end - t_start,
                "machine_cores": busy / wall, "ours_cores": ours / wall})
    return out


def run_child(p: dict[str, Any]) -> dict[str, Any]:
    proc = subprocess.run([sys.executable, __file__, "--_child", json.dumps(p)],
                          capture_output=True, text=True, cwd=_REPO, timeout=1800)
    for line in proc.stdout.splitlines():
        if line.startswith(_TAG):
            return json.loads(line[len(_TAG):])
    raise RuntimeError(f"{p['mode']} run failed (exit {proc.returncode}):\n{proc.stderr[-3000:]}")


def wait_idle(limit_s: float, threshold_cores: float = 0.3) -> float:
    """Wait (at most ``limit_s``) until the machine uses under ``threshold_cores``."""
    t_end = time.monotonic() + limit_s
    load = math.nan
    while True:
        b0 = machine_busy_s()
        time.sleep(2.0)
        load = (machine_busy_s() - b0) / 2.0
        if load < threshold_cores or time.monotonic() >= t_end:
            return load


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--modes", default="pool:2,local:1,local:2")
    ap.add_argument("--signs", default="meet,place,study,cheer_up,size,which")
    ap.add_argument("--subjects", default="aiko")
    ap.add_argument("--distances", default="2000")
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--resolution", default="320x240")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=2, help="runs per mode (median reported)")
    ap.add_argument("--wait-idle", type=float, default=60.0,
                    help="before each run, wait up to this many seconds for a quiet machine")
    ap.add_argument("--json", help="also write every run here")
    ap.add_argument("--_child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._child:
        print(_TAG + json.dumps(child(json.loads(args._child))), flush=True)
        return 0

    base = {"signs": args.signs.split(","), "subjects": args.subjects.split(","),
            "distances_mm": [float(d) for d in args.distances.split(",")], "reps": args.reps,
            "resolution": args.resolution, "seed": args.seed}
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    runs: list[dict[str, Any]] = []
    for rep in range(args.repeat):
        for mode in modes:
            variants = [False, True] if mode.startswith("local:") else [False]
            for prestarted in variants:
                idle = wait_idle(args.wait_idle) if args.wait_idle > 0 else math.nan
                r = run_child({**base, "mode": mode, "prestarted": prestarted})
                r["idle_before_cores"] = idle
                runs.append(r)
                print(f"# {mode}{' (started)' if prestarted else ''} run {rep + 1}: "
                      f"{r['frames']} frames in {r['wall_s']:.2f} s", file=sys.stderr)

    frames = runs[0]["frames"]
    print(f"\n{runs[0]['sequences']} sequences, {frames} frames at {args.resolution}; "
          f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}; "
          f"median of {args.repeat} run(s) per mode\n")
    print("| mode | wall s | fps total | cluster start s | fps (started) | other cores |")
    print("|---|---:|---:|---:|---:|---:|")
    for mode in modes:
        cold = [r for r in runs if r["mode"] == mode and not r["prestarted"]]
        warm = [r for r in runs if r["mode"] == mode and r["prestarted"]]
        wall = statistics.median(r["wall_s"] for r in cold)
        other = statistics.median(max(0.0, r["machine_cores"] - r["ours_cores"]) for r in cold)
        start = f"{statistics.median(r['start_s'] for r in warm):.2f}" if warm else "-"
        started = (f"{statistics.median(r['frames'] / r['gen_s'] for r in warm):.1f}"
                   if warm else "-")
        print(f"| {mode} | {wall:.2f} | {frames / wall:.1f} | {start} | {started} | "
              f"{other:.2f} |")
    if args.json:
        Path(args.json).write_text(json.dumps({"config": base, "runs": runs}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
