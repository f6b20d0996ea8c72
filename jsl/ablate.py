"""Ablations: how much does each nuisance hurt recognition? One sweep per nuisance.

A sweep varies one generation setting over ``levels`` and, for each, generates a
dataset (:func:`jsl.sim.dataset.generate`) and runs the experiment on it
(:func:`jsl.recognizer.experiment.evaluate`: Case 1 and Case 2) for the four lines of
:data:`LINES`: the proposed method with arm + hand, arm-only and hand-only features,
and the conventional baseline.

============== ======================================= ===================================
sweep          levels                                  what is generated and evaluated
============== ======================================= ===================================
skeleton-noise ``0,0.5,1,2,4`` (x the default)         one dataset per level
depth-noise    ``ideal,kinect_v1,kinect_v1x2,kinect_v2`` one dataset per level (``NAMExK``:
                                                       preset NAME, random parts x K)
resolution     ``320x240,640x480``                     one dataset per level
distance       test distances in mm, e.g.              one dataset: the training distance
               ``1000,1500,...,3500``                  plus every level; train at 2000 mm
body-size      test statures in m, e.g. ``1.5,...,2.0`` one dataset: the training subjects
                                                       plus ``per_level`` unseen signers of
                                                       each stature; train on the first
============== ======================================= ===================================

**Error bars** are the standard deviation over held-out signers: Case 1 over the
leave-one-subject-out folds (one accuracy per held-out subject), Case 2 over the test
subjects (per-subject accuracy at the test distances), the body-size sweep over the
``per_level`` unseen signers of each stature; with several ``seeds`` (each its own
dataset) the values of every seed are pooled. The plotted value is their mean; the
files also keep the pooled accuracy over all test sequences.

**Cache**: each dataset lives in ``data_cache/<key>``, ``key`` a hash of the full
generation config and the generator version, so a dataset with the same parameters,
in this sweep or another one, is reused (generation is resumable, so a half-made one
is completed). The skeleton-noise sweep regenerates the depth too: the skeleton noise's
occlusion step reads the clean depth render, which a dataset does not store, so
re-noising a stored skeleton would not be exact.

**Resume**: each evaluation's results are written atomically to
``out/points/<key>.json``, ``key`` a hash of everything that determines them (dataset
key, seed, training distance and subjects, lines, recognizer parameters); a re-run, or
another sweep with the same ``out``, reuses every evaluation it finds and computes the
rest. ``out/<sweep>.json``, ``.csv`` and ``.png`` are written last and depend only on
the points (no timings), so a resumed sweep writes the same files.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import re
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from jsl.core.atomic import atomic_path
from jsl.core.dataset import write_json_atomic
from jsl.recognizer.config import HmmConfig

if TYPE_CHECKING:           # the simulator is imported where a sweep runs, not to plan one
    from jsl.sim.body import Anthropometry
    from jsl.sim.dataset import DatasetConfig

__all__ = ["DEFAULT_LEVELS", "LINES", "SWEEPS", "AblationError", "Run", "data_key", "plan",
           "plot_sweep", "run_sweep", "subject_of_stature"]

SWEEPS: tuple[str, ...] = ("skeleton-noise", "depth-noise", "distance", "resolution", "body-size")

#: What a sweep can plot: (system, features) -> legend label.
LINES: dict[tuple[str, str], str] = {
    ("proposed", "both"): "proposed (arm + hand)",
    ("proposed", "arm"): "proposed, arm only",
    ("proposed", "hand"): "proposed, hand only",
    ("conventional", "both"): "conventional (Sato et al.)",
}

#: Short names of :data:`LINES` (``jsl ablate --methods``).
LINE_NAMES: dict[str, tuple[str, str]] = {"proposed": ("proposed", "both"),
                                          "arm": ("proposed", "arm"),
                                          "hand": ("proposed", "hand"),
                                          "conventional": ("conventional", "both")}

DEFAULT_LEVELS: dict[str, str] = {
    "skeleton-noise": "0,0.5,1,2,4",
    "depth-noise": "ideal,kinect_v1,kinect_v1x2,kinect_v1x4,kinect_v2",
    "distance": "1000,1500,2000,2500,3000,3500",
    "resolution": "320x240,640x480",
    "body-size": "1.5,1.6,1.7,1.8,1.9,2.0",
}

#: The swept value's axis label.
_AXIS = {"skeleton-noise": "skeleton noise level (x the Kinect v1 default; 0 = clean)",
         "depth-noise": "depth noise (preset, x scale of its random parts)",
         "distance": "test distance, sensor to hand (mm)",
         "resolution": "depth resolution (pixels)",
         "body-size": "stature of the unseen test signers (m)"}
#: The DatasetConfig field each sweep sets (so the caller must not set it too).
SWEPT_FIELD = {"skeleton-noise": "skeleton_noise", "depth-noise": "noise",
               "distance": "distances_mm", "resolution": "resolution", "body-size": "subjects"}

_RESOLUTIONS = ("320x240", "640x480")
_DEPTH_LEVEL = re.compile(r"^(?P<name>[a-z0-9_]+?)(?:x(?P<scale>\d+(?:\.\d+)?))?$")


class AblationError(ValueError):
    """Bad sweep settings or output folder; the message is one line."""


@dataclass(frozen=True)
class Run:
    """One unit of work: generate one dataset, evaluate it once.

    ``levels`` are the sweep levels (as given) this run's results yield points for;
    ``lines`` the (system, features) pairs of :data:`LINES` it evaluates.
    """

    name: str
    levels: tuple[str, ...]
    config: DatasetConfig
    seed: int
    train_distance_mm: float
    train_subjects: tuple[str, ...] | None = None
    #: body-size: level -> the names of that stature's test subjects
    level_subjects: tuple[tuple[str, tuple[str, ...]], ...] = ()
    lines: tuple[tuple[str, str], ...] = tuple(LINES)

    def settings(self, hmm: HmmConfig | None = None) -> dict[str, Any]:
        """What determines this run's results (compared when resuming); ``hmm``: the HMM
        settings given to :func:`jsl.recognizer.experiment.evaluate` (None: the systems')."""
        return {"data_key": data_key(self.config), "seed": self.seed,
                "params": {} if hmm is None else hmm.to_dict(),
                "train_distance_mm": self.train_distance_mm,
                "train_subjects": None if self.train_subjects is None else list(self.train_subjects),
                "lines": [list(k) for k in self.lines]}

    def eval_key(self, hmm: HmmConfig | None = None) -> str:
        """The name of this run's stored results: a hash of :meth:`settings`."""
        text = json.dumps(self.settings(hmm), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def data_key(config: DatasetConfig) -> str:
    """The cache key of a dataset: a hash of its full config and the generator version."""
    from jsl.sim.sequence import GENERATOR_VERSION
    text = json.dumps({"config": config.to_dict(), "generator_version": GENERATOR_VERSION},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def subject_of_stature(name: str, stature_m: float, *, rng: np.random.Generator) -> Anthropometry:
    """A new signer of exactly ``stature_m``: :func:`jsl.sim.body.sample_subject`'s random
    proportions, every length rescaled to the given stature."""
    from jsl.sim.body import sample_subject
    drawn = sample_subject(name, rng=rng)
    k = stature_m / drawn.stature_m
    return replace(drawn, **{f.name: getattr(drawn, f.name) * k
                             for f in fields(drawn) if f.name != "name"})


# ---------------------------------------------------------------------------- planning

def _parse_levels(sweep: str, levels: Sequence[str]) -> list[tuple[str, Any]]:
    """(label, value) per level, checked; raises :class:`AblationError` naming the level."""
    from jsl.sim.noise import NOISE_PRESETS
    items = [str(v).strip() for v in levels if str(v).strip()]
    if not items:
        raise AblationError(f"{sweep}: no levels given")
    out: list[tuple[str, Any]] = []
    for item in items:
        if sweep in ("skeleton-noise", "distance", "body-size"):
            try:
                value: Any = float(item)
            except ValueError:
                raise AblationError(f"{sweep}: level {item!r} is not a number") from None
            if not math.isfinite(value) or value < 0:
                raise AblationError(f"{sweep}: level {item!r} must be a non-negative number")
            if sweep == "body-size" and not 1.0 <= value <= 2.4:
                raise AblationError(f"body-size: stature {item} m is outside 1.0-2.4 m")
        elif sweep == "depth-noise":
            m = _DEPTH_LEVEL.match(item)
            if not m or m["name"] not in NOISE_PRESETS:
                raise AblationError(f"depth-noise: level {item!r} is not a noise preset "
                                    f"({', '.join(NOISE_PRESETS)}) optionally followed by xK")
            value = (m["name"], float(m["scale"] or 1.0))
        elif sweep == "resolution":
            if item not in _RESOLUTIONS:
                raise AblationError(f"resolution: level {item!r} is not one of "
                                    f"{', '.join(_RESOLUTIONS)}")
            value = item
        else:
            raise AblationError(f"unknown sweep {sweep!r}; choose from {', '.join(SWEEPS)}")
        out.append((item, value))
    values = [v for _, v in out]
    if len(set(values)) != len(values):
        raise AblationError(f"{sweep}: levels repeat a value ({', '.join(items)})")
    return out


def plan(sweep: str, levels: Sequence[str], base: DatasetConfig, *,
         seeds: Sequence[int] | None = None, train_distance_mm: float = 2000.0,
         train_subjects: Sequence[str] = ("ken", "haruto"), per_level: int = 2,
         methods: Sequence[str] = tuple(LINE_NAMES)) -> list[Run]:
    """The runs of a sweep around ``base`` (its swept field is replaced).

    ``seeds``: dataset (and training) seeds, one dataset per seed and level; default
    ``base.seed``. ``methods``: which lines, by their :data:`LINE_NAMES`.
    """
    from jsl.sim.dataset import GenerationError
    if sweep not in SWEEPS:
        raise AblationError(f"unknown sweep {sweep!r}; choose from {', '.join(SWEEPS)}")
    unknown = [m for m in methods if m not in LINE_NAMES]
    if unknown or not methods:
        raise AblationError(f"unknown method {unknown[0]!r}; choose from "
                            f"{', '.join(LINE_NAMES)}" if unknown else "no methods given")
    lines = tuple(LINE_NAMES[m] for m in dict.fromkeys(methods))
    if sweep != "body-size" and len(base.subjects) < 2:
        raise AblationError(f"{sweep}: Case 1 leaves one signer out, so it needs at least two "
                            f"subjects (got {', '.join(s.name for s in base.subjects)})")
    parsed = _parse_levels(sweep, levels)
    seeds = list(dict.fromkeys(int(s) for s in (seeds if seeds is not None else [base.seed])))
    if not seeds or min(seeds) < 0:
        raise AblationError("seeds must be non-negative whole numbers")
    labels = tuple(label for label, _ in parsed)
    runs: list[Run] = []
    try:
        for seed in seeds:
            cfg = replace(base, seed=seed)
            if sweep == "distance":
                dists = (train_distance_mm,) + tuple(v for _, v in parsed if v != train_distance_mm)
                runs.append(Run(f"all_seed{seed}", labels, replace(cfg, distances_mm=dists),
                                seed, train_distance_mm))
            elif sweep == "body-size":
                runs.append(_body_size_run(cfg, parsed, seed, train_distance_mm,
                                           tuple(train_subjects), per_level))
            else:
                for label, value in parsed:
                    if sweep == "skeleton-noise":
                        c = replace(cfg, skeleton_noise=value)
                    elif sweep == "depth-noise":
                        c = replace(cfg, noise=value[0], noise_scale=value[1])
                    else:
                        c = replace(cfg, resolution=value)
                    runs.append(Run(f"{_safe(label)}_seed{seed}", (label,), c, seed,
                                    train_distance_mm))
    except GenerationError as exc:
        raise AblationError(f"{sweep}: {exc}") from None
    runs = [replace(run, lines=lines) for run in runs]
    for run in runs:
        if train_distance_mm not in run.config.distances_mm:
            raise AblationError(f"{sweep}: the training distance {train_distance_mm:g} mm is not "
                                "among the generated distances "
                                f"({', '.join(f'{d:g}' for d in run.config.distances_mm)})")
    return runs


def _body_size_run(cfg: DatasetConfig, parsed: list[tuple[str, Any]], seed: int,
                   train_distance_mm: float, train_subjects: tuple[str, ...],
                   per_level: int) -> Run:
    from jsl.sim.body import SUBJECTS
    unknown = [s for s in train_subjects if s not in SUBJECTS]
    if unknown or not train_subjects:
        raise AblationError(f"body-size: training subjects must be built-in ones "
                            f"({', '.join(SUBJECTS)}), got {', '.join(train_subjects) or 'none'}")
    if per_level < 1:
        raise AblationError(f"body-size: per-level must be at least 1, got {per_level}")
    subjects = [SUBJECTS[s] for s in train_subjects]
    level_subjects = []
    for i, (label, stature) in enumerate(parsed):
        names = []
        for k in range(per_level):
            rng = np.random.default_rng(np.random.SeedSequence([seed, 0xB0D7, i, k]))
            name = f"h{round(stature * 100):03d}{'abcdefghijklmnopqrstuvwxyz'[k % 26]}{k // 26 or ''}"
            subjects.append(subject_of_stature(name, stature, rng=rng))
            names.append(name)
        level_subjects.append((label, tuple(names)))
    return Run(f"all_seed{seed}", tuple(lbl for lbl, _ in parsed),
               replace(cfg, subjects=tuple(subjects)), seed, train_distance_mm,
               train_subjects=train_subjects, level_subjects=tuple(level_subjects))


def _safe(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9.]+", "_", label)


# ---------------------------------------------------------------------------- running

def _evaluate(data_dir: Path, run: Run, workers: int, hmm: HmmConfig | None
              ) -> dict[str, Any]:
    from jsl.recognizer.experiment import evaluate
    features: dict[str, list[str]] = {}
    for system, feats in run.lines:
        features.setdefault(system, []).append(feats)
    return evaluate(data_dir, methods=tuple(features), features=features, protocol="loso",
                    train_distance_mm=run.train_distance_mm, seed=run.seed, workers=workers,
                    progress=False, train_subjects=run.train_subjects, hmm=hmm)


def _load_point(path: Path, run: Run, hmm: HmmConfig | None) -> dict[str, Any] | None:
    """A finished run's stored results, or None if absent, unreadable or made otherwise."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return None
    if not isinstance(doc, dict) or doc.get("settings") != run.settings(hmm):
        return None
    return doc


def run_sweep(sweep: str, runs: Sequence[Run], out_dir: str | os.PathLike[str], *,
              data_cache: str | os.PathLike[str] | None = None, workers: int = 1,
              hmm: HmmConfig | None = None, progress: bool = True,
              log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Generate and evaluate every run not finished yet, then write the sweep's files.

    ``hmm`` replaces the HMM training settings of every system (e.g. fewer EM
    iterations in tests); ``workers`` is used for generation and evaluation alike.

    Returns ``{"json", "csv", "png"}`` (paths), ``"computed"`` and ``"reused"`` (run
    names) and ``"rendered"`` (sequences generated in this call).
    """
    from jsl.sim.dataset import GenerationError, generate
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise AblationError(f"{out}: exists and is not a directory")
    cache = Path(data_cache) if data_cache is not None else out / "data"
    points_dir = out / "points"
    say = log or (lambda msg: print(msg, file=sys.stderr))
    done: dict[str, dict[str, Any]] = {}
    for run in runs:
        doc = _load_point(points_dir / f"{run.eval_key(hmm)}.json", run, hmm)
        if doc is not None:
            done[run.name] = doc
    todo = [r for r in runs if r.name not in done]
    reused = [r.name for r in runs if r.name in done]
    if reused:
        say(f"{sweep}: {len(reused)} of {len(runs)} runs already done in {points_dir}, "
            f"{len(todo)} to go")
    rendered = 0
    bar = None
    if progress and todo:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(runs), initial=len(reused), unit="run", desc=sweep,
                   bar_format="{desc}: {n}/{total} runs |{bar}| {elapsed}<{remaining} {postfix}")
    try:
        for i, run in enumerate(todo):
            where = f"{run.name} ({i + 1} of {len(todo)} to go, level(s) {', '.join(run.levels)})"
            data_dir = cache / data_key(run.config)
            n_seq = run.config.n_sequences()
            counted = {"n": 0}

            def advance(n_done: int, total: int, where: str = where,
                        counted: dict[str, int] = counted) -> None:
                counted["n"] += 1
                if bar is not None:
                    bar.set_postfix_str(f"{where}: rendering {counted['n']} new sequences")

            if bar is not None:
                bar.set_postfix_str(f"{where}: data {data_dir.name} ({n_seq} sequences)")
            else:
                say(f"{sweep}: {where}: data {data_dir}")
            t0 = time.perf_counter()
            try:
                generate(data_dir, run.config, workers=workers, progress=advance)
            except GenerationError as exc:
                raise AblationError(str(exc)) from None
            rendered += counted["n"]
            t1 = time.perf_counter()
            if bar is not None:
                bar.set_postfix_str(f"{where}: training and testing")
            results = _evaluate(data_dir, run, workers, hmm)
            t2 = time.perf_counter()
            doc = {"sweep": sweep, "run": run.name, "levels": list(run.levels),
                   "settings": run.settings(hmm), "data_dir": str(data_dir.resolve()),
                   "config": run.config.to_dict(), "elapsed_s": {"generate": round(t1 - t0, 1), "evaluate": round(t2 - t1, 1)},
                   "rendered_sequences": counted["n"], "results": results}
            write_json_atomic(points_dir / f"{run.eval_key(hmm)}.json", doc)
            done[run.name] = doc
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    summary = summarize(sweep, [(r, done[r.name]) for r in runs])
    paths = write_outputs(summary, out)
    return {**paths, "computed": [r.name for r in todo], "reused": reused, "rendered": rendered}


# ---------------------------------------------------------------------------- points

def _groups(sweep: str, run: Run, level: str, detail: dict[str, Any]
            ) -> dict[str, dict[str, Any]]:
    """case -> {accuracy, values (group -> accuracy), n, per_class} for one level and line."""
    out: dict[str, dict[str, Any]] = {}
    if sweep == "distance":
        if float(level) == run.train_distance_mm:
            c1 = detail["case1"]
            out["case1"] = {"accuracy": c1["accuracy"], "values": c1["per_fold"], "n": c1["n"],
                            "per_class": c1["per_class"]}
        else:
            d = detail["case2"]["per_distance_detail"][f"{float(level):g}"]
            values = {f"subject={s}": v for s, v in d["per_subject"].items()}
            out["case2"] = {"accuracy": d["accuracy"], "values": values, "n": d["n"],
                            "per_class": d["per_class"]}
        return out
    if sweep == "body-size":
        names = dict(run.level_subjects)[level]
        for case in ("case1", "case2"):
            if case in detail:
                per = detail[case]["per_subject"]
                values = {f"subject={s}": per[s] for s in names if s in per}
                out[case] = {"accuracy": float(np.mean(list(values.values()))), "values": values,
                             "n": None, "per_class": None}
        return out
    c1 = detail["case1"]
    out["case1"] = {"accuracy": c1["accuracy"], "values": c1["per_fold"], "n": c1["n"],
                    "per_class": c1["per_class"]}
    if "case2" in detail:
        c2 = detail["case2"]
        out["case2"] = {"accuracy": c2["accuracy"],
                        "values": {f"subject={s}": v for s, v in c2["per_subject"].items()},
                        "n": c2["n"], "per_class": c2["per_class"]}
    return out


def _x_value(sweep: str, label: str) -> float | str:
    return float(label) if sweep in ("skeleton-noise", "distance", "body-size") else label


def _generation_settings(config: dict[str, Any]) -> dict[str, Any]:
    return {"signs": config["signs"], "subjects": [s["name"] for s in config["subjects"]],
            "distances_mm": config["distances_mm"], "repetitions": config["repetitions"],
            "sensor": config["sensor"], "resolution": config["resolution"],
            "noise": config["noise"], "noise_scale": config["noise_scale"],
            "skeleton_noise": config["skeleton_noise"],
            "skeleton_model": config.get("skeleton_model", "kinect_v1"),
            "variation": config["variation"]}


def summarize(sweep: str, finished: Sequence[tuple[Run, dict[str, Any]]]) -> dict[str, Any]:
    """The sweep's points from its runs and their stored results (seeds pooled per point)."""
    levels: list[str] = []
    for run, _ in finished:
        levels += [lvl for lvl in run.levels if lvl not in levels]
    lines = [k for k in LINES if any(k in run.lines for run, _ in finished)]
    points = []
    for level in levels:
        for system, feats in lines:
            label = LINES[(system, feats)]
            per_case: dict[str, list[tuple[dict[str, Any], dict[str, Any]]]] = {}
            for run, doc in finished:
                if level not in run.levels:
                    continue
                detail = doc["results"][system]["by_features"][feats]
                for case, g in _groups(sweep, run, level, detail).items():
                    per_case.setdefault(case, []).append((doc, g))
            for case, items in per_case.items():
                values = {(f"seed={d['settings']['seed']}/" if len(items) > 1 else "") + k: v
                          for d, g in items for k, v in g["values"].items()}
                vals = np.array(list(values.values()), float)
                per_class = None
                if items[0][1]["per_class"] is not None:
                    signs = items[0][1]["per_class"].keys()
                    per_class = {s: float(np.mean([g["per_class"][s] for _, g in items]))
                                 for s in signs}
                points.append({
                    "sweep": sweep, "level": level, "x": _x_value(sweep, level),
                    "line": label, "method": system, "features": feats, "case": case,
                    "accuracy": float(np.mean([g["accuracy"] for _, g in items])),
                    "mean": float(vals.mean()),
                    "std": float(vals.std(ddof=1)) if len(vals) > 1 else 0.0,
                    "n_groups": len(vals), "values": values,
                    "n_sequences": None if items[0][1]["n"] is None else
                    int(sum(g["n"] for _, g in items)),
                    "per_class": per_class,
                    "seeds": [d["settings"]["seed"] for d, _ in items],
                    "data_dirs": [d["data_dir"] for d, _ in items],
                    "generation": _generation_settings(items[0][0]["config"]),
                })
    first = finished[0][0]
    return {"format": "jsl-ablation", "format_version": 1, "sweep": sweep,
            "x_label": _AXIS[sweep], "levels": levels,
            "error_bars": "standard deviation over held-out signers (Case 1: leave-one-"
                          "subject-out folds; Case 2 and body-size: test subjects), seeds pooled",
            "train_distance_mm": first.train_distance_mm,
            "train_subjects": None if first.train_subjects is None else list(first.train_subjects),
            "seeds": sorted({run.seed for run, _ in finished}),
            "lines": [LINES[k] for k in lines],
            "runs": [{"run": run.name, "levels": list(run.levels), "data_dir": d["data_dir"],
                      "data_key": d["settings"]["data_key"]} for run, d in finished],
            "points": points}


_CSV_FIELDS = ("sweep", "level", "x", "line", "method", "features", "case", "accuracy", "mean",
               "std", "n_groups", "n_sequences", "values", "seeds", "data_dirs", "signs",
               "subjects", "distances_mm", "repetitions", "sensor", "resolution", "noise",
               "noise_scale", "skeleton_noise", "skeleton_model", "variation")


def _csv_text(summary: dict[str, Any]) -> str:
    classes = sorted({c for p in summary["points"] for c in (p["per_class"] or {})})
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(_CSV_FIELDS) + [f"acc_{c}" for c in classes])
    for p in summary["points"]:
        gen = p["generation"]
        row = {**p, **gen}
        row["values"] = ";".join(f"{k}:{v:.4f}" for k, v in p["values"].items())
        for key in ("seeds", "data_dirs", "signs", "subjects", "distances_mm"):
            row[key] = ";".join(str(v) for v in row[key])
        for key in ("accuracy", "mean", "std"):
            row[key] = f"{row[key]:.4f}"
        cells = ["" if row.get(k) is None else row[k] for k in _CSV_FIELDS]
        w.writerow(cells + [f"{p['per_class'][c]:.4f}" if p["per_class"] and c in p["per_class"]
                            else "" for c in classes])
    return buf.getvalue()


def write_outputs(summary: dict[str, Any], out_dir: str | os.PathLike[str]) -> dict[str, str]:
    """``<sweep>.json``, ``<sweep>.csv`` and ``<sweep>.png`` in ``out_dir``, each atomic."""
    out = Path(out_dir)
    stem = summary["sweep"].replace("-", "_")
    json_path = write_json_atomic(out / f"{stem}.json", summary)
    csv_path = out / f"{stem}.csv"
    with atomic_path(csv_path) as tmp:
        tmp.write_text(_csv_text(summary), encoding="utf-8")
    png_path = plot_sweep(summary, out / f"{stem}.png")
    return {"json": str(json_path), "csv": str(csv_path), "png": str(png_path)}


# ---------------------------------------------------------------------------- plot

_STYLE = {("proposed", "both"): ("tab:blue", "o"), ("proposed", "arm"): ("tab:green", "s"),
          ("proposed", "hand"): ("tab:purple", "^"), ("conventional", "both"): ("tab:red", "D")}


def plot_sweep(summary: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Accuracy vs the swept value, one line per method, error bars; Case 1 and Case 2 as
    two panels (the distance sweep: one panel, Case 1 at the training distance hollow)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep = summary["sweep"]
    levels = summary["levels"]
    numeric = sweep in ("skeleton-noise", "distance", "body-size")
    cases = ["case1", "case2"] if sweep != "distance" else ["distance"]
    cases = [c for c in cases if c == "distance" or any(p["case"] == c for p in summary["points"])]
    pos = {lvl: i for i, lvl in enumerate(levels)}
    xs_all = [float(v) for v in levels] if numeric else list(range(len(levels)))
    span = max(max(xs_all) - min(xs_all), 1.0) if numeric else 4.0
    fig, axes = plt.subplots(1, len(cases), figsize=(max(5.2 * len(cases) + 1.5, 8.5), 4.8),
                             dpi=110,
                             sharey=True, squeeze=False)
    for ax, case in zip(axes[0], cases):
        for k, ((system, feats), label) in enumerate(LINES.items()):
            colour, marker = _STYLE[(system, feats)]
            pts = [p for p in summary["points"] if (p["method"], p["features"]) == (system, feats)
                   and (case == "distance" or p["case"] == case)]
            if not pts:
                continue
            offset = (k - 1.5) * 0.01 * span     # lines side by side, error bars apart

            def xs(ps: list[dict[str, Any]], offset: float = offset) -> list[float]:
                return [(p["x"] if numeric else pos[p["level"]]) + offset for p in ps]

            main = [p for p in pts if p["case"] != "case1" or case != "distance"]
            ax.errorbar(xs(main), [100 * p["mean"] for p in main],
                        yerr=[100 * p["std"] for p in main], color=colour, marker=marker,
                        capsize=3, lw=1.5, ms=5, label=label)
            extra = [p for p in pts if case == "distance" and p["case"] == "case1"]
            if extra:
                ax.errorbar(xs(extra), [100 * p["mean"] for p in extra],
                            yerr=[100 * p["std"] for p in extra], color=colour, marker=marker,
                            mfc="white", capsize=3, ls="none", ms=7)
        if not numeric:
            ax.set_xticks(range(len(levels)), levels, rotation=20)
        else:
            ax.set_xticks([float(v) for v in levels],
                          [f"{float(v):g}" for v in levels])
        ax.set_xlabel(summary["x_label"])
        ax.set_ylim(0, 102)
        ax.grid(alpha=0.3)
        if case == "case1":
            ax.set_title("Case 1: train and test at "
                         f"{summary['train_distance_mm']:g} mm" +
                         (" (unseen signers)" if sweep == "body-size" else " (leave one signer out)"))
        elif case == "case2":
            ax.set_title(f"Case 2: train at {summary['train_distance_mm']:g} mm, "
                         "test at the other distances")
        else:
            ax.set_title(f"train at {summary['train_distance_mm']:g} mm (all signers); hollow: "
                         "Case 1, leave one signer out")
    axes[0][0].set_ylabel("recognition accuracy (%)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    ncol = len(labels) if len(cases) > 1 else 2
    fig.legend(handles, labels, loc="lower center", ncol=ncol, fontsize=9, frameon=False)
    seeds = summary["seeds"]
    fig.suptitle(f"{sweep} sweep: mean ± std over held-out signers"
                 f"{'' if len(seeds) == 1 else f', {len(seeds)} seeds pooled'}", fontsize=11)
    fig.tight_layout(rect=(0, 0.07 if ncol == len(labels) else 0.12, 1, 1))
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path
