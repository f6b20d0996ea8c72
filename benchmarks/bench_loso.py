"""Leave-one-subject-out HMM evaluation at real-dataset scale, on a synthetic stand-in.

Usage::

    python benchmarks/bench_loso.py [--sequences 3000] [--classes 30] [--signers 10]
                                    [--frames 70] [--dim 16] [--workers 2]
                                    [--engine numpy|hmmlearn] [--folds N] [--json PATH]

The stand-in for a skeleton dataset (about 70 frames per sign, arm features): each class
is a random left-right 3-state HMM whose states emit Gaussian frames around smooth
per-class means; each signer adds a fixed offset of their own (another body), every
frame its noise; sequence lengths vary by +-30 %. Then the arm pipeline's classifier
(:class:`jsl.recognizer.HmmSignClassifier`, 3 states, 5 mixtures, one EM start as in
the experiment) is trained on all signers but one and tested on that one, for every
signer, the folds spread over ``--workers`` spawn processes. Reported: wall time of the
whole evaluation (pool start-up included), CPU-seconds per fold, the accuracy and the
load average before and after (the machine may be shared).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from _table import report  # noqa: E402  (beside this script)


def synthetic_dataset(n_sequences: int, n_classes: int, n_signers: int, n_frames: int,
                      dim: int, seed: int) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """Sequences, class labels and signer ids of the stand-in dataset."""
    rng = np.random.default_rng(seed)
    class_means = rng.normal(0.0, 1.0, (n_classes, 3, dim))
    signer_offset = rng.normal(0.0, 0.5, (n_signers, dim))
    seqs, labels, signers = [], [], []
    for i in range(n_sequences):
        c, s = i % n_classes, (i // n_classes) % n_signers
        n = int(rng.integers(int(0.7 * n_frames), int(1.3 * n_frames) + 1))
        cuts = np.sort(rng.integers(1, n, size=2))
        state = np.searchsorted(cuts, np.arange(n), side="right")
        seqs.append(class_means[c, state] + signer_offset[s]
                    + rng.normal(0.0, 1.0, (n, dim)))
        labels.append(c)
        signers.append(s)
    return seqs, np.array(labels), np.array(signers)


def run_fold(task: tuple) -> tuple[float, float, int]:
    """Train on all but one signer, test on that one: (CPU s, accuracy, test count)."""
    from jsl.recognizer import HmmSignClassifier

    train, y_train, test, y_test, engine = task
    t0 = time.process_time()
    clf = HmmSignClassifier(n_restarts=1, engine=engine).fit(train, y_train)
    acc = float(np.mean(clf.predict(test) == y_test))
    return time.process_time() - t0, acc, len(test)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--sequences", type=int, default=3000)
    parser.add_argument("--classes", type=int, default=30)
    parser.add_argument("--signers", type=int, default=10)
    parser.add_argument("--frames", type=int, default=70, help="mean sequence length")
    parser.add_argument("--dim", type=int, default=16, help="features per frame")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--engine", default="numpy", choices=("numpy", "hmmlearn"))
    parser.add_argument("--folds", type=int, default=None, help="only the first N folds")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json")
    args = parser.parse_args()

    seqs, y, who = synthetic_dataset(args.sequences, args.classes, args.signers,
                                     args.frames, args.dim, args.seed)
    folds = sorted(set(who.tolist()))[:args.folds]
    tasks = [([s for s, w in zip(seqs, who) if w != f], y[who != f],
              [s for s, w in zip(seqs, who) if w == f], y[who == f], args.engine)
             for f in folds]
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    if args.workers > 1:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(args.workers, len(tasks)),
                                 mp_context=ctx) as pool:
            out = list(pool.map(run_fold, tasks))
    else:
        out = [run_fold(t) for t in tasks]
    wall = time.perf_counter() - t0
    cpu = [o[0] for o in out]
    n_test = sum(o[2] for o in out)
    report({
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "load average before (1, 5, 15 min)": ", ".join(f"{v:.2f}" for v in load_before),
        "load average after (1, 5, 15 min)": ", ".join(f"{v:.2f}" for v in os.getloadavg()),
        "engine": args.engine, "workers": args.workers,
        "sequences x classes x signers": f"{args.sequences} x {args.classes} x {args.signers}",
        "frames": int(sum(len(s) for s in seqs)), "dim": args.dim, "folds": len(folds),
        "wall s": wall, "CPU s per fold (mean)": float(np.mean(cpu)),
        "accuracy": float(sum(o[1] * o[2] for o in out) / n_test),
    }, args.json, digits=2)


if __name__ == "__main__":
    main()
