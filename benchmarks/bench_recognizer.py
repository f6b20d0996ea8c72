"""Recognizer speed: feature extraction, classification latency, training time.

Usage::

    python benchmarks/bench_recognizer.py DATASET [--json PATH]
    python benchmarks/bench_recognizer.py DATASET --baseline OLD_RECOGNIZER [--rounds 3]

DATASET is a simulated dataset (``jsl generate --preset paper`` for the paper's
numbers). Measures, on one core (this process, no pool):

- feature extraction frames/s (both hands + arms, 320x240), for the paper's exact
  pipeline, the improved one and the conventional baseline, on recordings already
  loaded in memory;
- training time of 14 HMMs on every 2000 mm sequence;
- classification latency per sequence against the 14 HMMs (decision function over
  all classes, features already extracted), median and 95th percentile.

With ``--baseline OLD_RECOGNIZER`` (the ``recognizer/`` folder of another version, e.g.
``git archive REV recognizer | tar -x -C OLD`` gives ``OLD/recognizer``) the extraction
is timed for both versions instead, side by side in this process: every recording is
extracted by the two in turn (which goes first alternating), ``--rounds`` times, with
CPU and wall time per version and system, whether the two give the same features
(``np.array_equal`` of every arm and hand array and mask) and the load average at the
start and the end; training and classification are skipped.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import platform
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OPENCV_FOR_THREADS_NUM", "1")   # OpenCV's own pool: one core

import numpy as np  # noqa: E402

from jsl.core.dataset import Dataset  # noqa: E402
from jsl.recognizer import config as current_config  # noqa: E402
from jsl.recognizer import features as current_features  # noqa: E402
from jsl.recognizer.experiment import system_recognizer  # noqa: E402
from jsl.recognizer.features import extract_frames  # noqa: E402

from _table import report  # noqa: E402  (beside this script)

SYSTEMS = ("proposed_paper", "proposed", "conventional")


def load_baseline(folder: str) -> tuple[ModuleType, ModuleType]:
    """Another version's recognizer package (its ``features`` and ``config`` modules),
    imported from ``folder`` under its own name beside the current one (it imports
    ``jsl.core``, which both versions share)."""
    root = Path(folder)
    if not (root / "features.py").is_file():
        raise SystemExit(f"bench_recognizer: error: {folder}: no features.py (expected a "
                         "recognizer/ folder)")
    name = "jsl_baseline_recognizer"
    spec = importlib.util.spec_from_file_location(name, root / "__init__.py",
                                                  submodule_search_locations=[str(root)])
    assert spec is not None and spec.loader is not None
    package = importlib.util.module_from_spec(spec)
    sys.modules[name] = package
    spec.loader.exec_module(package)
    return importlib.import_module(f"{name}.features"), importlib.import_module(f"{name}.config")


def _same(a: Any, b: Any) -> bool:
    """Two FrameFeatures with equal arrays (arm, hand, masks)."""
    pairs = [(a.arm, b.arm), (a.hand_valid, b.hand_valid), (a.arm_valid, b.arm_valid)]
    if (a.hand is None) != (b.hand is None):
        return False
    if a.hand is not None:
        pairs.append((a.hand, b.hand))
    return all(x.dtype == y.dtype and np.array_equal(x, y) for x, y in pairs)


def side_by_side(recs: list[Any], baseline: str, rounds: int) -> dict[str, object]:
    """Extraction of both versions, alternating recording by recording (see the module
    docstring)."""
    old_features, old_config = load_baseline(baseline)
    versions = {"baseline": old_features, "current": current_features}
    configs = {"baseline": old_config, "current": current_config}
    n_frames = sum(r.n_frames for r in recs)
    out: dict[str, object] = {"load_average_start": os.getloadavg()[0]}
    for name in SYSTEMS:
        cfgs = {v: configs[v].PRESETS[configs[v].SYSTEMS[name]]["features"] for v in versions}
        cpu = {v: 0.0 for v in versions}
        wall = {v: 0.0 for v in versions}
        same = True
        for k in range(rounds):
            for i, rec in enumerate(recs):
                order = ("baseline", "current") if (i + k) % 2 == 0 else ("current", "baseline")
                got = {}
                for v in order:
                    c0, w0 = time.process_time(), time.perf_counter()
                    got[v] = versions[v].extract_frames(rec, cfgs[v])
                    cpu[v] += time.process_time() - c0
                    wall[v] += time.perf_counter() - w0
                same = same and _same(got["baseline"], got["current"])
        for v in versions:
            out[f"extract_fps_{name}_{v}_cpu"] = rounds * n_frames / cpu[v]
            out[f"extract_fps_{name}_{v}_wall"] = rounds * n_frames / wall[v]
        out[f"speedup_{name}_cpu"] = cpu["baseline"] / cpu["current"]
        out[f"identical_{name}"] = same
    out["load_average_end"] = os.getloadavg()[0]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--sequences", type=int, default=60,
                        help="recordings timed for extraction (default 60)")
    parser.add_argument("--baseline", metavar="OLD_RECOGNIZER",
                        help="another version's recognizer/ folder: time extraction of both")
    parser.add_argument("--rounds", type=int, default=3,
                        help="with --baseline: passes over the recordings (default 3)")
    parser.add_argument("--json")
    args = parser.parse_args()
    ds = Dataset.open(args.dataset)
    rows = list(ds.rows)
    pick = rows[:: max(1, len(rows) // args.sequences)][: args.sequences]
    recs = [ds.load(r) for r in pick]
    n_frames = sum(r.n_frames for r in recs)
    out: dict[str, object] = {"machine": f"{platform.machine()}, {os.cpu_count()} cores",
                              "frames_timed": n_frames}
    if args.baseline:
        out.update(side_by_side(recs, args.baseline, args.rounds))
        report(out, args.json, digits=2)
        return
    for name in SYSTEMS:
        cfg = system_recognizer(name).features
        t0 = time.perf_counter()
        for rec in recs:
            extract_frames(rec, cfg)
        out[f"extract_fps_{name}"] = n_frames / (time.perf_counter() - t0)

    est = system_recognizer("proposed")
    train = ds.select(distance_mm=2000.0)
    frames = [extract_frames(ds.load(r), est.features) for r in train.rows]
    labels = [r["sign"] for r in train.rows]
    t0 = time.perf_counter()
    est.fit_features(frames, labels)
    out["train_s_14_hmms"] = time.perf_counter() - t0
    out["train_sequences"] = len(frames)
    lat = []
    for f in frames[:100]:
        t0 = time.perf_counter()
        est.decision_function_features([f])
        lat.append(time.perf_counter() - t0)
    out["classify_ms_median"] = 1000 * float(np.median(lat))
    out["classify_ms_p95"] = 1000 * float(np.percentile(lat, 95))
    out["frames_per_sequence_mean"] = float(np.mean([f.n_frames for f in frames]))

    report(out, args.json, digits=1)


if __name__ == "__main__":
    main()
