"""Case 1 and Case 2 with the training recordings also seen from farther away: does the
hand stream carry from 2 m to 2.5 and 3 m better when it is trained on the farther pixel
pitch too?

Usage::

    python benchmarks/bench_distance_augment.py DATASET [--subset hand] [--factors 1.25,1.5]
        [--json OUT]

DATASET is a dataset of the paper preset (``jsl reproduce`` writes one to
``OUT/data-paper``). The ``proposed`` system (``--subset``: ``hand``, ``arm`` or ``both``)
is evaluated twice by :func:`jsl.recognizer.experiment.evaluate`, trained at the nearest
distance: without copies (``jsl evaluate --farther none``), and with ``--factors``
(every fit also trains its hand stream on a copy of each training recording per factor,
as the sensor would sample it from that many times as far,
:func:`jsl.recognizer.augment.farther`; 1.25 and 1.5 are the preset's default, what
``jsl evaluate`` does). HMM seed 0. Prints and writes (``--json``) ``{"plain": {...},
"augmented": {...}}``, each with ``case1``, ``case2`` and ``case2_per_distance`` (%), and
``n_train``, ``n_test``.

The copies only move the pixel grid: the depth image and the user mask are subsampled
(nearest pixel) by ``1 / factor`` and the intrinsics scaled with them, so a hand covers
the pixels it would cover ``factor`` times as far. The depth values, their noise and
quantisation stay those of the nearer distance; the skeleton is unchanged."""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from jsl.core.dataset import Dataset, write_json_atomic  # noqa: E402
from jsl.recognizer.config import SUBSETS  # noqa: E402
from jsl.recognizer.experiment import evaluate  # noqa: E402


def _percent(x: float) -> float:
    return round(100 * x, 2)


def run(root: str | Path, *, subset: str = "hand", factors: tuple[float, ...] = (1.25, 1.5)
        ) -> dict:
    """Case 1 and Case 2 of ``subset``, trained without and with the farther copies
    (module doc)."""
    rows = list(Dataset.open(root))
    near = min(r["distance_mm"] for r in rows)
    if all(r["distance_mm"] == near for r in rows):
        raise ValueError(f"{root}: every recording is at {near:g} mm; Case 2 needs farther ones")
    out = {"dataset": str(root), "subset": subset, "factors": list(factors),
           "train_distance_mm": near,
           "n_train": sum(r["distance_mm"] == near for r in rows),
           "n_test": sum(r["distance_mm"] != near for r in rows)}
    t0 = time.process_time()
    for name, farther_factors in (("plain", ()), ("augmented", factors)):
        result = evaluate(root, methods=("proposed",), features=[subset],
                          train_distance_mm=near, progress=False,
                          farther_factors=farther_factors)["proposed"]["by_features"][subset]
        out[name] = {"case1": _percent(result["case1"]["accuracy"]),
                     "case2": _percent(result["case2"]["accuracy"]),
                     "case2_per_distance": {d: _percent(a) for d, a
                                            in result["case2"]["per_distance"].items()}}
    out["cpu_s"] = round(time.process_time() - t0, 1)
    out["machine"] = f"{platform.machine()}, {os.cpu_count()} cores"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("--subset", choices=SUBSETS, default="hand")
    ap.add_argument("--factors", default="1.25,1.5",
                    help="comma-separated distance factors of the copies (default 1.25,1.5)")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    try:
        factors = tuple(float(x) for x in args.factors.split(","))
        result = run(args.dataset, subset=args.subset, factors=factors)
    except (ValueError, OSError) as exc:      # ExperimentError and DatasetError too
        print(f"bench_distance_augment: error: {exc}", file=sys.stderr)
        return 2
    for name in ("plain", "augmented"):
        r = result[name]
        per = ", ".join(f"{d} mm: {a:.1f}" for d, a in r["case2_per_distance"].items())
        print(f"{name:9s} {args.subset}: Case 1 {r['case1']:.1f}, Case 2 {r['case2']:.1f} ({per})")
    if args.json:
        write_json_atomic(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
