"""Leave-one-subject-out on real MSRC-12 instances, each held-out person adapted to by
self-training (:func:`jsl.recognizer.adapt.adapt_rounds`), against the plain forest.

Each fold trains the skeleton forest (the defaults of
:class:`~jsl.recognizer.skeleton.SkeletonRecognizer`) on every person but one and gives
the held-out person's unlabelled instances to the adaptation as its "test people":
optional per-person standardisation (of the 29 training people and of the held-out one),
within-person smoothing and self-training on the surest ``fraction`` of each predicted
gesture. The held-out labels are read only to score the rounds afterwards. Every round
of one run is scored (round 0 is the forest before self-training; with
``standardise=false`` it is the plain LOSO of ``jsl evaluate --features skeleton``:
``forest`` each instance alone, ``together`` after the smoothing), so one run with
``--rounds 2`` gives rounds 1 and 2 both. Round 0 is fitted once per fold and reused
across fractions (same rows, same seed: the same forest).

Usage::

    python benchmarks/msrc12_loso_adapt.py REAL --folds p01,p02,p03,p04,p05 --seeds 0,1,2 \\
        --standardise false,true --fractions 0.3,0.5 --rounds 2 \\
        --cache real_features.npz --json loso_adapt.json

``--json`` keeps every finished (seed, standardise, fraction, person) run and is read
back on the next call: runs already there are skipped, so a sweep can be extended one
setting at a time. The summary pools the tested people's instances, per seed and as the
mean over the seeds.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
from sklearn.base import clone
from sklearn.ensemble import ExtraTreesClassifier

from jsl.core.dataset import Dataset, write_json_atomic
from jsl.recognizer.adapt import AdaptSettings, adapt_rounds
from jsl.recognizer.skeleton import SkeletonRecognizer, temporal_pool

sys.path.insert(0, str(Path(__file__).resolve().parent))
from msrc12_transfer import _real_features  # noqa: E402  (beside this script)


class _PlainFitReuse:
    """``make_classifier`` for :func:`adapt_rounds` that fits every new training set, but
    reuses the forest already fitted on the plain training rows (round 0)."""

    def __init__(self, template: ExtraTreesClassifier, n_plain: int):
        self.template, self.n_plain = template, n_plain
        self.plain: dict[str, Any] = {}
        self.seconds_fit: list[float] = []

    def __call__(self) -> _PlainFitReuse._Fit:
        return self._Fit(self)

    class _Fit:
        def __init__(self, owner: _PlainFitReuse):
            self.owner = owner

        def fit(self, x: np.ndarray, y: np.ndarray) -> Any:
            o = self.owner
            key = hashlib.sha1(x.tobytes() + "\0".join(map(str, y)).encode()).hexdigest()
            if key in o.plain:
                self.clf = o.plain[key]
            else:
                t0 = time.process_time()
                self.clf = clone(o.template).fit(x, y)
                o.seconds_fit.append(time.process_time() - t0)
                if len(x) == o.n_plain:
                    o.plain[key] = self.clf
            self.classes_ = self.clf.classes_
            return self

        def predict_proba(self, x: np.ndarray) -> np.ndarray:
            return self.clf.predict_proba(x)


def _bools(text: str) -> list[bool]:
    return [{"true": True, "false": False}[t.strip().lower()] for t in text.split(",")]


def _key(seed: int, standardise: bool, fraction: float, person: str) -> str:
    return f"seed={seed},standardise={str(standardise).lower()},fraction={fraction:g},{person}"


def summary(runs: dict[str, dict]) -> list[dict]:
    """Per (standardise, fraction, round): pooled accuracy per seed and the seeds' mean."""
    groups: dict[tuple, dict[int, list[dict]]] = {}
    for run in runs.values():
        groups.setdefault((run["standardise"], run["fraction"]), {}).setdefault(
            run["seed"], []).append(run)
    rows = []
    for (standardise, fraction), by_seed in sorted(groups.items()):
        people = sorted({r["person"] for rs in by_seed.values() for r in rs})
        n_rounds = min(len(r["correct_together"]) for rs in by_seed.values() for r in rs)
        for rnd in range(n_rounds):
            row: dict[str, Any] = {"standardise": standardise, "fraction": fraction,
                                   "round": rnd, "people": people, "per_seed": {}}
            for seed, rs in sorted(by_seed.items()):
                if sorted(r["person"] for r in rs) != people:
                    continue
                n = sum(r["n"] for r in rs)
                row["per_seed"][seed] = {
                    "together": sum(r["correct_together"][rnd] for r in rs) / n,
                    "forest": sum(r["correct_forest"][rnd] for r in rs) / n}
            for k in ("together", "forest"):
                row[k] = float(np.mean([v[k] for v in row["per_seed"].values()]))
            rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("real", help="imported MSRC-12 instances (jsl import --format msrc12)")
    ap.add_argument("--folds", default="p01,p02,p03,p04,p05", help="held-out people")
    ap.add_argument("--seeds", default="0", help="forest seeds, comma-separated")
    ap.add_argument("--standardise", default="false", help="e.g. false,true")
    ap.add_argument("--fractions", default="0.5", help="self-training fractions")
    ap.add_argument("--rounds", type=int, default=2, help="self-training rounds (all scored)")
    ap.add_argument("--cache", type=Path, help="npz keeping the real instances' features")
    ap.add_argument("--json", type=Path, required=True, help="runs and summary (resumed)")
    args = ap.parse_args(argv)

    ds = Dataset.open(args.real)
    est = SkeletonRecognizer()
    t0 = time.perf_counter()
    pooled = np.stack([temporal_pool(x, est.n_segments)
                       for x in _real_features(ds, est, args.cache)])
    print(f"{len(ds)} instances pooled in {time.perf_counter() - t0:.0f} s", flush=True)
    labels = np.asarray([str(r["sign"]) for r in ds.rows])
    people = np.asarray([str(r.get("subject")) for r in ds.rows])
    doc = json.loads(args.json.read_text()) if args.json.is_file() else {}
    runs: dict[str, dict] = doc.get("runs", {})
    for seed in (int(s) for s in args.seeds.split(",")):
        template = ExtraTreesClassifier(n_estimators=est.n_trees, max_features=est.max_features,
                                        random_state=seed, n_jobs=1)
        for standardise in _bools(args.standardise):
            for person in args.folds.split(","):
                fit, test = people != person, people == person
                reuse = _PlainFitReuse(template, int(fit.sum()))
                for fraction in (float(f) for f in args.fractions.split(",")):
                    key = _key(seed, standardise, fraction, person)
                    if key in runs and len(runs[key]["correct_together"]) > args.rounds:
                        continue
                    settings = AdaptSettings(standardise=standardise, smooth=True,
                                             self_train_fraction=fraction,
                                             self_train_rounds=args.rounds)
                    t1 = time.process_time()
                    together, forest = [], []
                    for step in adapt_rounds(reuse, pooled[fit], labels[fit], people[fit],
                                             pooled[test], people[test], settings):
                        # the held-out labels are read here only, after each round
                        truth = labels[test]
                        together.append(int(np.sum(step.classes[step.proba.argmax(1)] == truth)))
                        forest.append(int(np.sum(
                            step.classes[step.forest_proba.argmax(1)] == truth)))
                    runs[key] = {"seed": seed, "standardise": standardise, "fraction": fraction,
                                 "person": person, "n": int(test.sum()),
                                 "correct_together": together, "correct_forest": forest,
                                 "cpu_seconds": round(time.process_time() - t1, 1)}
                    print(f"{key}: together {together}, forest {forest} of {int(test.sum())} "
                          f"({runs[key]['cpu_seconds']} CPU s)", flush=True)
                    write_json_atomic(args.json, {
                        "dataset": str(ds.root), "manifest_sha256": ds.manifest_hash(),
                        "params": est.get_params(), "runs": runs, "summary": summary(runs)})
    for row in summary(runs):
        seeds = ", ".join(f"{s}: {100 * v['together']:.1f}" for s, v in row["per_seed"].items())
        print(f"standardise={row['standardise']!s:5} fraction={row['fraction']:g} "
              f"round {row['round']}: together {100 * row['together']:.2f} % "
              f"(forest {100 * row['forest']:.2f} %; seeds {seeds})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
