"""Recognizer speed: feature extraction, classification latency, training time.

Usage::

    python benchmarks/bench_recognizer.py DATASET [--json PATH]

DATASET is a simulated dataset (``jsl generate --preset paper`` for the paper's
numbers). Measures, on one core (this process, no pool):

- feature extraction frames/s (both hands + arms, 320x240), for the paper's exact
  pipeline and for the improved one, on recordings already loaded in memory;
- training time of 14 HMMs on every 2000 mm sequence;
- classification latency per sequence against the 14 HMMs (decision function over
  all classes, features already extracted), median and 95th percentile.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OPENCV_FOR_THREADS_NUM", "1")   # OpenCV's own pool: one core

import numpy as np  # noqa: E402

from jsl.core.dataset import Dataset  # noqa: E402
from jsl.recognizer.experiment import system_recognizer  # noqa: E402
from jsl.recognizer.features import extract_frames  # noqa: E402

from _table import report  # noqa: E402  (beside this script)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dataset")
    parser.add_argument("--sequences", type=int, default=60,
                        help="recordings timed for extraction (default 60)")
    parser.add_argument("--json")
    args = parser.parse_args()
    ds = Dataset.open(args.dataset)
    rows = list(ds.rows)
    pick = rows[:: max(1, len(rows) // args.sequences)][: args.sequences]
    recs = [ds.load(r) for r in pick]
    n_frames = sum(r.n_frames for r in recs)
    out: dict[str, object] = {"machine": f"{platform.machine()}, {os.cpu_count()} cores",
                              "frames_timed": n_frames}
    for name in ("proposed_paper", "proposed", "conventional"):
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
