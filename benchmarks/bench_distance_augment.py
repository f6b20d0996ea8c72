"""Case 2 with the training recordings also seen from farther away: does the hand stream
carry from 2 m to 2.5 and 3 m better when it is trained on the farther pixel pitch too?

Usage::

    python benchmarks/bench_distance_augment.py DATASET [--subset hand] [--factors 1.25,1.5]
        [--no-case1] [--json OUT]

DATASET is a dataset of the paper preset (``jsl reproduce`` writes one to
``OUT/data-paper``). The ``proposed`` preset (``--subset``: ``hand``, ``arm`` or ``both``)
is trained on the recordings at the nearest distance, Case 2's training set, twice: as
they are, and together with each of them as the sensor would sample it from ``factor``
times as far (:func:`jsl.recognizer.augment.farther`, one copy per factor). Both models
are tested on the other distances (Case 2) and, unless ``--no-case1``, the same two ways
of training are run leaving one signer out at the nearest distance (Case 1). Prints and
writes (``--json``) ``{"plain": {...}, "augmented": {...}}``, each with ``case1``,
``case2`` and ``case2_per_distance`` (%), and ``n_train``, ``n_test``.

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


def _percent(ok: np.ndarray) -> float:
    return round(100 * float(np.mean(ok)), 2)


def run(root: str | Path, *, subset: str = "hand", factors: tuple[float, ...] = (1.25, 1.5),
        case1: bool = True) -> dict:
    """Case 2 (and Case 1: leave one signer out at the nearest distance) of ``subset``,
    trained with and without the :func:`farther` copies (module doc)."""
    ds = Dataset.open(root)
    rows = list(ds)
    near = min(r["distance_mm"] for r in rows)
    train = [r for r in rows if r["distance_mm"] == near]
    test = [r for r in rows if r["distance_mm"] != near]
    if not test:
        raise ValueError(f"{root}: every recording is at {near:g} mm; Case 2 needs farther ones")
    config = SignRecognizer.preset("proposed", subset=subset).features
    recordings = [ds.load(r) for r in train]
    labels = np.array([r["sign"] for r in train])
    t0 = time.process_time()
    plain = extract_features(recordings, config)
    copies = [extract_features([farther(r, k) for r in recordings], config) for k in factors]
    frames_test = extract_features([ds.load(r) for r in test], config)
    truth = np.array([r["sign"] for r in test])
    distance_mm = np.array([r["distance_mm"] for r in test], dtype=float)
    subjects = np.array([r.get("subject") for r in train])

    def fit(idx: list[int], augmented: bool) -> SignRecognizer:
        sets = [plain] + (copies if augmented else [])
        frames = [frames[i] for frames in sets for i in idx]
        model = SignRecognizer.preset("proposed", subset=subset)
        return model.fit_features(frames, list(labels[idx]) * len(sets))

    out = {"dataset": str(root), "subset": subset, "factors": list(factors),
           "train_distance_mm": near, "n_train": len(train), "n_test": len(test)}
    for name, augmented in (("plain", False), ("augmented", True)):
        ok = np.asarray(fit(list(range(len(train))), augmented).predict_features(frames_test)) \
            == truth
        out[name] = {"case2": _percent(ok),
                     "case2_per_distance": {f"{d:g}": _percent(ok[distance_mm == d])
                                            for d in np.unique(distance_mm)}}
        if case1:
            hits = []
            for s in np.unique(subjects):
                held = np.flatnonzero(subjects == s)
                model = fit(list(np.flatnonzero(subjects != s)), augmented)
                hits += list(np.asarray(model.predict_features([plain[i] for i in held]))
                             == labels[held])
            out[name]["case1"] = _percent(np.array(hits))
    out["cpu_s"] = round(time.process_time() - t0, 1)
    out["machine"] = f"{platform.machine()}, {os.cpu_count()} cores"
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset")
    ap.add_argument("--subset", choices=SUBSETS, default="hand")
    ap.add_argument("--factors", default="1.25,1.5",
                    help="comma-separated distance factors of the copies (default 1.25,1.5)")
    ap.add_argument("--no-case1", action="store_true", help="Case 2 only")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    try:
        factors = tuple(float(x) for x in args.factors.split(","))
        result = run(args.dataset, subset=args.subset, factors=factors,
                     case1=not args.no_case1)
    except (ValueError, OSError) as exc:
        print(f"bench_distance_augment: error: {exc}", file=sys.stderr)
        return 2
    for name in ("plain", "augmented"):
        r = result[name]
        per = ", ".join(f"{d} mm: {a:.1f}" for d, a in r["case2_per_distance"].items())
        case1 = f"Case 1 {r['case1']:.1f}, " if "case1" in r else ""
        print(f"{name:9s} {args.subset}: {case1}Case 2 {r['case2']:.1f} ({per})")
    if args.json:
        write_json_atomic(args.json, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
