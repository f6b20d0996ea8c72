"""MSRC-12 action-point detection over whole recordings: real-trained and simulator-trained.

Usage::

    python benchmarks/msrc12_stream.py MSRC12_DATA --synth SYNTH_DATASET --cache DIR
        [--dev p01,p02,p03,p04,p05] [--folds 5] [--tolerance 10] [--json PATH]

MSRC12_DATA is the folder of MSRC-12's ``*.csv`` + ``*.tagstream`` files, read whole
(``read_msrc12(cut="none")``, every action point's frame in the recording). SYNTH_DATASET
is a ``jsl generate --vocabulary msrc12`` dataset (rest-to-rest clips, script names mapped
to ``G<n>`` by ``assets/msrc12/_labels.yaml``). Per-frame vectors are cached in DIR.

Protocol (:mod:`jsl.recognizer.action_points`): a detection is correct when its gesture
is the labelled one and it lies within ``--tolerance`` frames of an action point (one-to-
one). Settings (window length, threshold) are chosen on the development people (default
p01-p05: trained on every other person, scored on them); the report is leave-subjects-out
over the other people in ``--folds`` folds (each trained on every person outside the
fold, development people included). The simulator-trained model learns from the synthetic
clips only (a clip's middle frame as its action point, its first and last frames held
for a window either side as background) and is scored on the same real recordings, with
its threshold chosen on the development people. One process, one core.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import warnings
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from jsl.core.dataset import Dataset
from jsl.core.readers.msrc12 import parse_msrc12_name, read_msrc12
from jsl.recognizer.action_points import (ActionPointDetector, DetectorConfig,
                                          match_action_points, training_windows)
from jsl.recognizer.skeleton import SkeletonRecognizer, skeleton_features
from jsl.recognizer.skeleton_eval import read_label_map

LABELS = Path(__file__).resolve().parents[1] / "assets" / "msrc12" / "_labels.yaml"


def load_real(folder: Path, cache: Path, est: SkeletonRecognizer) -> list[dict]:
    """Every csv of ``folder`` as {file, subject, gesture, features, action_vectors}."""
    cache.mkdir(parents=True, exist_ok=True)
    out = []
    for csv in sorted(folder.glob("*.csv")):
        labels = parse_msrc12_name(csv)
        if labels is None:
            continue
        hit = cache / f"{csv.stem}_s{est.frame_step}.npz"
        if hit.exists():
            z = np.load(hit)
            f, aps = z["features"], z["action_frames"]
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    rec = read_msrc12(csv, cut="none")[0]
                except ValueError as exc:          # a file the importer skips
                    print(f"skipped: {exc}", file=sys.stderr)
                    continue
            f = est.transform([rec])[0]
            aps = np.asarray(rec.meta["action_frames"], int)
            np.savez(hit, features=f, action_frames=aps)
        out.append({"file": csv.name, "subject": labels["subject"], "gesture": labels["sign"],
                    "features": f, "action_frames": aps})
    return out


def fit(takes: list[dict], length: int, far: int, seed: int, n_trees: int) -> SkeletonRecognizer:
    rng = np.random.default_rng(seed)
    X, y = [], []
    for t in takes:
        w, lb = training_windows(t["features"], t["action_frames"] // t["step"], t["gesture"],
                                 length=length, far=far, rng=rng)
        X += w
        y += lb
    return SkeletonRecognizer(n_trees=n_trees, random_state=seed).fit(X, y)


def score(det: ActionPointDetector, takes: list[dict], thresholds: list[float],
          tolerances: list[int]) -> dict:
    """P, R, F1 per threshold and tolerance over ``takes``; ``det`` has threshold 0 (every
    peak), a threshold keeps the peaks scoring at least it (the same as detecting at it)."""
    counts = {(th, tol): [0, 0, 0] for th in thresholds for tol in tolerances}
    for t in takes:
        truth = [(t["gesture"], int(a)) for a in t["action_frames"]]
        base = det.detect_vectors(t["features"])      # threshold 0: every peak
        for th in thresholds:
            d = [x for x in base if x.score >= th]
            for tol in tolerances:
                c = counts[(th, tol)]
                c[0] += len(match_action_points(truth, d, tol))
                c[1] += len(d)
                c[2] += len(truth)
    return {k: prf(*v) for k, v in counts.items()}


def prf(matched: int, detections: int, truth: int) -> dict:
    p = matched / detections if detections else 0.0
    r = matched / truth if truth else 0.0
    return {"precision": p, "recall": r, "f1": 2 * p * r / (p + r) if p + r else 0.0,
            "matched": matched, "detections": detections, "action_points": truth}


def load_synth(path: Path, est: SkeletonRecognizer, label_map: dict[str, str],
               pad: int) -> list[dict]:
    ds = Dataset.open(path)
    out = []
    for row in ds.rows:
        rec = ds.load(row, with_depth=False)
        sk = np.asarray(rec.skeleton_m)
        sk = np.concatenate([np.repeat(sk[:1], pad, 0), sk, np.repeat(sk[-1:], pad, 0)])
        f = skeleton_features(sk, rec.fps, est.feature_config(), source=str(rec.source))
        out.append({"file": row["file"], "subject": row["subject"],
                    "gesture": label_map[row["sign"]], "features": f,
                    "action_frames": np.array([pad + rec.n_frames // 2])})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", type=Path)
    ap.add_argument("--synth", type=Path, required=True)
    ap.add_argument("--cache", type=Path, required=True)
    ap.add_argument("--dev", default="p01,p02,p03,p04,p05")
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--tolerance", type=int, default=10)
    ap.add_argument("--windows", default="40,60", help="window lengths (frames) to choose from")
    ap.add_argument("--trees", type=int, default=100)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    t0, c0 = time.time(), time.process_time()
    est = SkeletonRecognizer()
    takes = load_real(args.data, args.cache, est)
    for t in takes:
        t["step"] = est.frame_step
    dev = set(args.dev.split(","))
    people = sorted({t["subject"] for t in takes})
    rest = [p for p in people if p not in dev]
    thresholds = [round(x, 2) for x in np.arange(0.2, 0.95, 0.05)]
    tolerances = sorted({args.tolerance, 2 * args.tolerance, 3 * args.tolerance})
    print(f"{len(takes)} recordings, {sum(len(t['action_frames']) for t in takes)} action "
          f"points, {len(people)} people; loaded in {time.time() - t0:.0f} s", flush=True)

    # -- choose on the development people
    choice = {}
    for w in [int(x) for x in args.windows.split(",")]:
        cfg = DetectorConfig(window_frames=w, threshold=0.0)
        length = max(1, w // est.frame_step)
        far = max(1, cfg.far_frames // est.frame_step)
        model = fit([t for t in takes if t["subject"] not in dev], length, far, 0, args.trees)
        res = score(ActionPointDetector(model, cfg), [t for t in takes if t["subject"] in dev],
                    thresholds, [args.tolerance])
        th, best = max(((th, r) for (th, _), r in res.items()), key=lambda x: x[1]["f1"])
        print(f"dev window {w}: best threshold {th} F1 {best['f1']:.3f}", flush=True)
        choice[w] = (th, best)
    window = max(choice, key=lambda w: choice[w][1]["f1"])
    threshold = choice[window][0]
    cfg = DetectorConfig(window_frames=window, threshold=threshold)
    length, far = max(1, window // est.frame_step), max(1, cfg.far_frames // est.frame_step)
    all_peaks = DetectorConfig(window_frames=window, threshold=0.0)

    # -- report: folds over the other people
    folds = [rest[i::args.folds] for i in range(args.folds)]
    real = {k: [0, 0, 0] for k in tolerances}
    per_fold = []
    for k, fold in enumerate(folds):
        model = fit([t for t in takes if t["subject"] not in fold], length, far, k, args.trees)
        res = score(ActionPointDetector(model, all_peaks),
                    [t for t in takes if t["subject"] in fold], [threshold], tolerances)
        for tol in tolerances:
            r = res[(threshold, tol)]
            for i, key in enumerate(("matched", "detections", "action_points")):
                real[tol][i] += r[key]
        per_fold.append({"people": fold, **res[(threshold, args.tolerance)]})
        print(f"fold {k} {fold}: F1 {res[(threshold, args.tolerance)]['f1']:.3f}", flush=True)

    # -- simulator only
    lmap = read_label_map(LABELS)
    synth = load_synth(args.synth, est, lmap, pad=window)
    for t in synth:
        t["step"] = est.frame_step
    sim_model = fit(synth, length, far, 0, args.trees)
    sim_det = ActionPointDetector(sim_model, all_peaks)
    sim_dev = score(sim_det, [t for t in takes if t["subject"] in dev], thresholds,
                    [args.tolerance])
    sim_th = max(thresholds, key=lambda th: sim_dev[(th, args.tolerance)]["f1"])
    sim = score(sim_det, [t for t in takes if t["subject"] in rest], [sim_th], tolerances)

    out = {"machine": f"{platform.node()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
           "recordings": len(takes), "people": people, "dev_people": sorted(dev),
           "chosen": {"window_frames": window, "threshold": threshold, "far_frames": cfg.far_frames,
                      "nms_frames": cfg.nms_frames, "dev": {str(w): c for w, c in choice.items()}},
           "real": {str(tol): prf(*real[tol]) for tol in tolerances}, "real_folds": per_fold,
           "simulator": {"threshold": sim_th, "dev": sim_dev[(sim_th, args.tolerance)],
                         **{str(tol): sim[(sim_th, tol)] for tol in tolerances}},
           "tolerance_frames": args.tolerance,
           "wall_s": time.time() - t0, "cpu_s": time.process_time() - c0}
    text = json.dumps(out, indent=1, default=float)
    print(text)
    if args.json:
        args.json.write_text(text)


if __name__ == "__main__":
    main()
