"""Case 2 with the training recordings also seen from farther away: does the hand stream
carry from 2 m to 2.5 and 3 m better when it is trained on the farther pixel pitch too?

Usage::

    python benchmarks/bench_distance_augment.py DATASET [--subset hand] [--factors 1.25,1.5]
        [--json OUT]

DATASET is a dataset of the paper preset (``jsl reproduce`` writes one to
``OUT/data-paper``). The ``proposed`` preset (``--subset``: ``hand``, ``arm`` or ``both``)
is trained on the recordings at the nearest distance, Case 2's training set, twice: as
they are, and together with each of them as the sensor would sample it from ``factor``
times as far (:func:`jsl.recognizer.augment.farther`, one copy per factor). Both models are tested on the
other distances. Prints and writes (``--json``) ``{"plain": {...}, "augmented": {...}}``,
each with ``accuracy`` and ``per_distance``, and ``n_train``, ``n_test``.

The copies only move the pixel grid: the depth image and the user mask are subsampled
(nearest pixel) by ``1 / factor`` and the intrinsics scaled with them, so a hand covers
the pixels it would cover ``factor`` times as far. The depth values, their noise and
quantisation stay those of the nearer distance; the skeleton is unchanged.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from jsl.core.dataset import Dataset, write_json_atomic  # noqa: E402
from jsl.recognizer.features import extract_features  # noqa: E402
from jsl.recognizer.augment import farther  # noqa: E402
from jsl.recognizer.config import SUBSETS  # noqa: E402
from jsl.recognizer.pipeline import SignRecognizer  # noqa: E402


def _accuracy(pred: np.ndarray, truth: np.ndarray, distance_mm: np.ndarray) -> dict:
    ok = pred == truth
    return {"accuracy": round(100 * float(ok.mean()), 2),
            "per_distance": {f"{d:g}": round(100 * float(ok[distance_mm == d].mean()), 2)
                             for d in np.unique(distance_mm)}}


def run(root: str | Path, *, subset: str = "hand", factors: tuple[float, ...] = (1.25, 1.5)
        ) -> dict:
    """Case 2 of ``subset`` trained with and without :func:`farther` copies (module doc)."""
    ds = Dataset.open(root)
    rows = list(ds)
    near = min(r["distance_mm"] for r in rows)
    train = [r for r in rows if r["distance_mm"] == near]
    test = [r for r in rows if r["distance_mm"] != near]
    if not test:
        raise ValueError(f"{root}: every recording is at {near:g} mm; Case 2 needs farther ones")
    config = SignRecognizer.preset("proposed", subset=subset).features
    recordings = [ds.load(r) for r in train]
    labels = [r["sign"] for r in train]
    t0 = time.process_time()
    plain = extract_features(recordings, config)
    copies = [f for k in factors
              for f in extract_features([farther(r, k) for r in recordings], config)]
    frames_test = extract_features([ds.load(r) for r in test], config)
    truth = np.array([r["sign"] for r in test])
    distance_mm = np.array([r["distance_mm"] for r in test], dtype=float)
    out = {"dataset": str(root), "subset": subset, "factors": list(factors),
           "train_distance_mm": near, "n_train": len(train), "n_test": len(test)}
    for name, frames, y in (("plain", plain, labels),
                            ("augmented", plain + copies, labels * (1 + len(factors)))):
        model = SignRecognizer.preset("proposed", subset=subset).fit_features(frames, y)
        out[name] = _accuracy(np.asarray(model.predict_features(frames_test)), truth,
                              distance_mm)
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
    except (ValueError, OSError) as exc:
        print(f"bench_distance_augment: error: {exc}", file=sys.stderr)
        return 2
    for name in ("plain", "augmented"):
        r = result[name]
        per = ", ".join(f"{d} mm: {a:.1f}" for d, a in r["per_distance"].items())
        print(f"{name:9s} {args.subset}: Case 2 {r['accuracy']:.1f} ({per})")
    if args.json:
        write_json_atomic(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
