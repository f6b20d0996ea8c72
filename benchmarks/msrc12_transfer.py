"""Simulator-trained, real-tested on MSRC-12: accuracy by people, amount of synthetic data
and sensor model.

Trains the skeleton recognizer (:class:`jsl.recognizer.skeleton.SkeletonRecognizer`, its
defaults) on a generated MSRC-12 dataset and tests it on every imported real instance,
as ``jsl evaluate SYNTH --test-on REAL --label-map assets/msrc12/_labels.yaml`` does, and
reports besides:

- accuracy on all people, on the development people p01-p10 (the ones the scripts were
  revised on) and on the held-out people p11-p30, per gesture and as a confusion matrix
  (development and held-out people);
- the learning curve: the first 1, 2, 4, ... sampled signers of the synthetic set, two
  forest seeds each;
- the sensor model: the same sequences with the tracker's noise (``skeleton_m``, the
  default calibrated Kinect v1 model) and without it (``skeleton_clean_m``, an ideal
  tracker), same signers, movements and forest seeds.

``--adapt`` adapts every forest to the real people without their labels
(:func:`jsl.recognizer.adapt.adapt_transfer`, as ``jsl evaluate --adapt``); each run
keeps the plain forest's scores too (``plain``). ``--adapt KEY=VALUE,...`` changes
fields of :class:`~jsl.recognizer.adapt.AdaptSettings` (e.g.
``standardise=false,self_train_rounds=0``).

``--perform random:8`` trains instead on the scripts performed without rendering
(:func:`performed_skeletons`: the same movements and skeleton noise as ``jsl generate``,
no occlusion): a one-minute estimate while revising the scripts; reported numbers come
from rendered datasets. ``--quick`` makes one run a forest seed (all signers, calibrated
noise; ``--seeds``, default the first seed only).

Usage::

    python benchmarks/msrc12_transfer.py SYNTH REAL --json transfer.json
    python benchmarks/msrc12_transfer.py SYNTH REAL --cache real_features.npz   # reuse
    python benchmarks/msrc12_transfer.py SYNTH REAL --adapt --json adapted.json
    python benchmarks/msrc12_transfer.py --perform random:8 REAL --quick --cache real_features.npz
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from jsl.core.atomic import atomic_path
from jsl.core.dataset import Dataset, write_json_atomic
from sklearn.base import clone

from jsl.recognizer.adapt import AdaptSettings, adapt_transfer
from jsl.recognizer.skeleton import SkeletonRecognizer, skeleton_features, temporal_pool

DEV_PEOPLE = frozenset(f"p{i:02d}" for i in range(1, 11))


def _features(ds: Dataset, est: SkeletonRecognizer, *, clean: bool = False) -> list[np.ndarray]:
    config = est.feature_config()
    out = []
    for row in ds.rows:
        rec = ds.load(row, with_depth=False)
        sk = rec.skeleton_clean_m if clean else rec.skeleton_m
        out.append(skeleton_features(sk, rec.fps, config, source=str(rec.source)))
    return out


def performed_skeletons(config: Any, *, clean: bool = False) -> Iterator[tuple[Any, np.ndarray]]:
    """The sequences ``config`` describes, performed without rendering: (spec, skeleton).

    The same specs, movements, camera placement and skeleton noise as ``jsl generate``
    with ``config``, but a joint counts as seen wherever it is inside the image and the
    sensor's range (no occlusion test, which needs the depth render): a quick estimate
    for revising the scripts; measured numbers come from rendered datasets.
    """
    from jsl.sim.build import build_model
    from jsl.sim.dataset import sequence_specs
    from jsl.sim.perform import neutral_point_world, perform
    from jsl.sim.signs import get_sign
    from jsl.sim.skeleton import camera_pose, joint_visibility, world_to_sdk

    models: dict = {}
    for spec in sequence_specs(config):
        rng_perf, _, rng_skel = (np.random.default_rng(s)
                                 for s in np.random.SeedSequence(spec.seed).spawn(3))
        perf = spec.variation.sample(rng=rng_perf)
        if spec.subject not in models:
            models[spec.subject] = build_model(spec.subject, spec.sensor)
        sm = models[spec.subject]
        qpos, _ = perform(sm, get_sign(spec.sign, spec.vocabulary), perf, fps=spec.sensor.fps)
        cam_pos, cam_axes = camera_pose(
            neutral_point_world(sm, perf), spec.distance_mm / 1000.0,
            height_m=spec.sensor.height_m + perf.camera_height_m,
            tilt_deg=spec.sensor.tilt_deg + perf.camera_tilt_deg)
        joints_m = world_to_sdk(sm.joint_positions_m(qpos), cam_pos, cam_axes)
        if clean:
            yield spec, joints_m
            continue
        nothing_m = np.full((len(qpos), spec.sensor.height, spec.sensor.width), np.inf,
                            np.float32)
        visible = joint_visibility(joints_m, nothing_m, spec.sensor.intrinsics, spec.sensor)
        yield spec, spec.skeleton_noise.apply(joints_m, visible, fps=spec.sensor.fps,
                                              rng=rng_skel)[0]


def performed_features(config: Any, est: SkeletonRecognizer, *, clean: bool = False
                       ) -> tuple[list[np.ndarray], list[str], list[str]]:
    """:func:`performed_skeletons`' features, sign names and subject names."""
    feats, signs, subjects = [], [], []
    for spec, sk in performed_skeletons(config, clean=clean):
        feats.append(skeleton_features(sk, spec.sensor.fps, est.feature_config(),
                                       source=spec.sign))
        signs.append(spec.sign)
        subjects.append(spec.subject.name)
    return feats, signs, subjects


def _real_features(ds: Dataset, est: SkeletonRecognizer, cache: Path | None) -> list[np.ndarray]:
    """The real instances' features, read from ``cache`` when it holds them for the same
    dataset and the same feature settings, else computed (and written there)."""
    key = json.dumps({"manifest": ds.manifest_hash(),
                      "features": est.feature_config().to_dict()}, sort_keys=True)
    if cache is not None and cache.is_file():
        with np.load(cache, allow_pickle=False) as z:
            if "key" in z and str(z["key"]) == key:
                return [z[f"f{i}"] for i in range(len(ds))]
    feats = _features(ds, est)
    if cache is not None:
        with atomic_path(cache) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, key=np.array(key), **{f"f{i}": f for i, f in enumerate(feats)})
    return feats


def _scores(truth: np.ndarray, pred: np.ndarray, people: np.ndarray,
            classes: list[str]) -> dict:
    out = {}
    for name, keep in (("all", np.ones(len(truth), bool)),
                       ("dev_p01_p10", np.isin(people, sorted(DEV_PEOPLE))),
                       ("heldout_p11_p30", ~np.isin(people, sorted(DEV_PEOPLE)))):
        if not keep.any():
            continue
        t, p = truth[keep], pred[keep]
        out[name] = {
            "accuracy": float(np.mean(t == p)), "n_test": int(keep.sum()),
            "per_class": {c: float(np.mean(p[t == c] == c)) for c in classes if (t == c).any()},
            "confusion": [[int(np.sum((t == a) & (p == b))) for b in classes] for a in classes],
        }
    return out


_PARTS = ("all", "dev_p01_p10", "heldout_p11_p30")


def _line(run: dict) -> str:
    """'all 83.4 %, p01-p10 81.5 %, p11-p30 84.3 %' for the parts a run has."""
    names = {"all": "all", "dev_p01_p10": "p01-p10", "heldout_p11_p30": "p11-p30"}
    return ", ".join(f"{names[p]} {100 * run[p]['accuracy']:.1f} %" for p in _PARTS if p in run)


def _adapt_settings(text: str) -> AdaptSettings:
    """``--adapt KEY=VALUE,...``: the default settings with those fields changed (values
    read as YAML: true, 2, 0.5)."""
    pairs = [kv.split("=", 1) for kv in text.split(",") if kv]
    if any(len(kv) != 2 for kv in pairs):
        raise SystemExit(f"--adapt: expected KEY=VALUE,..., got {text!r}")
    try:
        return AdaptSettings(**{k.strip(): yaml.safe_load(v) for k, v in pairs})
    except (TypeError, ValueError) as exc:
        raise SystemExit(f"--adapt: {exc}") from None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("synth", type=Path, nargs="?",
                    help="generated dataset to train on (or --perform)")
    ap.add_argument("real", type=Path)
    ap.add_argument("--label-map", type=Path,
                    default=Path(__file__).resolve().parents[1] / "assets/msrc12/_labels.yaml")
    ap.add_argument("--json", type=Path, help="write every number here")
    ap.add_argument("--cache", type=Path, help="npz keeping the real instances' features")
    ap.add_argument("--seeds", help="forest seeds (default 0,1; --quick: 0)")
    ap.add_argument("--perform", metavar="SUBJECTS",
                    help="train on the scripts performed without rendering for these "
                         "subjects (e.g. random:8) instead of a generated dataset")
    ap.add_argument("--vocabulary", default="msrc12", help="with --perform")
    ap.add_argument("--distances", default="2500,3000", help="with --perform, in mm")
    ap.add_argument("--reps", type=int, default=1, help="with --perform")
    ap.add_argument("--skeleton-noise", type=float, default=1.0,
                    help="with --perform: the tracker noise level (1 = Kinect v1)")
    ap.add_argument("--adapt", nargs="?", const="", metavar="KEY=VALUE,...",
                    help="adapt each forest to the real people (no labels read); optionally "
                         "with AdaptSettings fields changed")
    ap.add_argument("--heldout-only", action="store_true",
                    help="test on p11-p30 only (with --adapt: no development person is seen)")
    ap.add_argument("--quick", action="store_true",
                    help="one run only (all signers, calibrated noise, first seed)")
    args = ap.parse_args(argv)
    if (args.synth is None) == (args.perform is None):
        ap.error("give a generated dataset or --perform SUBJECTS (one of them)")

    label_map = {str(k): str(v) for k, v in yaml.safe_load(args.label_map.read_text()).items()}
    real = Dataset.open(args.real)
    est = SkeletonRecognizer()
    t0 = time.perf_counter()
    real_x = _real_features(real, est, args.cache)
    truth = np.array([str(r["sign"]) for r in real.rows])
    people = np.array([str(r["subject"]) for r in real.rows])
    if args.heldout_only:
        test = ~np.isin(people, sorted(DEV_PEOPLE))
        real_x, truth, people = [x for x, t in zip(real_x, test) if t], truth[test], people[test]
    real_pooled = np.stack([temporal_pool(x, est.n_segments) for x in real_x])
    t_real = time.perf_counter() - t0
    t0 = time.perf_counter()
    if args.perform is None:
        synth = Dataset.open(args.synth)
        signs = [str(r["sign"]) for r in synth.rows]
        signers = [str(r["subject"]) for r in synth.rows]
        feats = {"calibrated": _features(synth, est)}
        if not args.quick:
            feats["ideal"] = _features(synth, est, clean=True)
    else:
        from jsl.sim.dataset import preset_config
        config = preset_config("quick", vocabulary=args.vocabulary, signs=None,
                               subjects=args.perform, repetitions=args.reps,
                               skeleton_noise=args.skeleton_noise,
                               distances_mm=[float(d) for d in args.distances.split(",")])
        feats = {}
        feats["calibrated"], signs, signers = performed_features(config, est)
        if not args.quick:
            feats["ideal"] = performed_features(config, est, clean=True)[0]
    t_synth = time.perf_counter() - t0
    labels = [label_map.get(s, s) for s in signs]
    order = list(dict.fromkeys(signers))
    classes = sorted(set(labels), key=lambda c: int(c[1:]) if c[1:].isdigit() else c)
    seeds = [int(s) for s in (args.seeds or ("0" if args.quick else "0,1")).split(",")]
    adapt = None if args.adapt is None else _adapt_settings(args.adapt)

    results: dict = {"synth": str(args.synth) if args.perform is None
                     else f"performed without rendering: {args.perform}",
                     "adapt": None if adapt is None else adapt.to_dict(),
                     "real": str(args.real), "classes": classes,
                     "n_real": len(real), "n_synth": len(labels), "signers": order,
                     "seconds_real_features": round(t_real, 1),
                     "seconds_synth_features": round(t_synth, 1), "runs": []}
    counts = sorted({1, 2, *range(4, len(order) + 1, 4), len(order)})
    for model in feats:
        for n in counts if model == "calibrated" and not args.quick else [len(order)]:
            keep = [i for i, s in enumerate(signers) if s in order[:n]]
            for seed in seeds:
                t1 = time.perf_counter()
                rec = SkeletonRecognizer(random_state=seed).fit(
                    [feats[model][i] for i in keep], [labels[i] for i in keep])
                pred = rec.predict(real_x).astype(str)
                run = {"sensor_model": model, "n_signers": n, "n_train": len(keep),
                       "seed": seed}
                if adapt is not None:
                    run["plain"] = _scores(truth, pred, people, classes)
                    got, proba = adapt_transfer(
                        lambda: clone(rec.classifier_),
                        np.stack([temporal_pool(feats[model][i], est.n_segments) for i in keep]),
                        [labels[i] for i in keep], [signers[i] for i in keep], real_pooled,
                        people, adapt)
                    pred = got[proba.argmax(axis=1)].astype(str)
                run.update(seconds=round(time.perf_counter() - t1, 1),
                           **_scores(truth, pred, people, classes))
                results["runs"].append(run)
                plain = (f" (plain forest: {_line(run['plain'])})" if adapt is not None else "")
                print(f"{model:10s} signers={n:2d} n_train={len(keep):4d} seed={seed}: "
                      f"{_line(run)}{plain}", flush=True)
    best = next(r for r in results["runs"] if r["sensor_model"] == "calibrated"
                and r["n_signers"] == len(order) and r["seed"] == seeds[0])
    full = [r for r in results["runs"] if r["sensor_model"] == "calibrated"
            and r["n_signers"] == len(order)]
    print(f"\nmean over forest seeds {', '.join(str(r['seed']) for r in full)}: " + ", ".join(
        f"{part} {100 * np.mean([r[part]['accuracy'] for r in full]):.1f} %"
        for part in _PARTS if part in best))
    for part in (p for p in _PARTS if p in best):
        print(f"\n{part}: " + ", ".join(f"{c} {100 * v:.1f}"
                                        for c, v in best[part]["per_class"].items()))
    for part, who in (("dev_p01_p10", "development people p01-p10"),
                      ("heldout_p11_p30", "held-out people p11-p30")):
        if part not in best:
            continue
        print(f"\nconfusion, {who} (rows true, columns predicted):")
        print("     " + " ".join(f"{c:>4s}" for c in classes))
        for c, row in zip(classes, best[part]["confusion"]):
            print(f"{c:>4s} " + " ".join(f"{v:4d}" for v in row))
    if args.json:
        write_json_atomic(args.json, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
