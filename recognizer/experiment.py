"""The paper's experiment (Section IV, Table IV) on a dataset directory.

- **Case 1**: train and test at the training distance (2000 mm) with
  cross-validation: leave one subject out (default; no signer is ever in both
  sets), or ``protocol="kfold"``, leave one repetition out (the paper's reading:
  the same four signers appear in training and test).
- **Case 2**: train on every sequence at the training distance, test on each other
  distance (2500 mm and 3000 mm in the paper), reported per distance and together.

Accuracies are pooled over all test sequences (per-fold values are kept too).
Features are extracted once per recording and method and reused by every fold and
feature subset. The ``proposed`` system's fits also train on copies of their training
recordings as a sensor farther away would sample them (its ``farther_factors``, a
departure; see :func:`evaluate`).
Fits run in a ``spawn`` process pool when ``workers > 1``.
"""

from __future__ import annotations

import os
import platform
import tempfile
from collections.abc import Callable, Collection, Sequence
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from jsl.core.dataset import Dataset, DatasetError
from jsl.core.workers import process_pool
from .augment import check_factor, farther
from .config import PROTOCOLS, SUBSETS, SYSTEMS, HmmConfig
from .hmm import fit_progress
from .features import extract_frames
from .frames import FrameFeatures
from .pipeline import SignRecognizer

__all__ = ["PAPER_TABLE_IV", "evaluate", "format_table", "train_model", "extract_dataset",
           "system_recognizer", "ExperimentError"]

#: Table IV of the paper, digits repaired (see shared/paper/README.md).
PAPER_TABLE_IV = {"proposed": {"case1": 0.818, "case2": 0.819},
                  "conventional": {"case1": 0.776, "case2": 0.684}}

METHODS = tuple(SYSTEMS)
FEATURES = SUBSETS
#: What `jsl evaluate` and `jsl reproduce` run by default: Table IV's rows, and the
#: arm-only and hand-only ablations of the proposed method.
DEFAULT_FEATURES: dict[str, tuple[str, ...]] = {"proposed": FEATURES, "proposed_paper": ("both",),
                                                "conventional": ("both",)}


class ExperimentError(ValueError):
    """The dataset cannot support the requested experiment; one line, naming it."""


def open_dataset(path: str | os.PathLike[str]) -> Dataset:
    """The dataset at ``path`` for an experiment: :class:`ExperimentError` if it cannot be
    opened or holds no sequences."""
    try:
        ds = Dataset.open(path)
    except DatasetError as exc:
        raise ExperimentError(str(exc)) from None
    if len(ds) == 0:
        raise ExperimentError(f"{ds.root}: dataset has no sequences")
    return ds


# ---------------------------------------------------------------------------- features

def system_recognizer(name: str, hmm: HmmConfig | None = None,
                      farther_factors: Sequence[float] | None = None) -> SignRecognizer:
    """The (unfitted) recognizer of a system of :data:`SYSTEMS`: its preset, with ``hmm``
    replacing the preset's HMM training settings and ``farther_factors`` its training
    copies' factors when given."""
    if name not in SYSTEMS:
        raise ExperimentError(f"unknown method {name!r}; choose from {', '.join(SYSTEMS)}")
    est = SignRecognizer.preset(SYSTEMS[name])
    if hmm is not None:
        est.set_params(hmm=hmm)
    if farther_factors is not None:
        est.set_params(farther_factors=_check_factors(farther_factors))
    return est


def _extract_row(args: tuple[str, dict[str, Any], dict[str, tuple[float, ...]]]
                 ) -> tuple[dict[str, FrameFeatures], dict[str, list[FrameFeatures]]]:
    """One row's features per system, and those of its :func:`farther` copy per factor
    of the system (``factors``: system -> factors, empty for none; none either for a
    recording without depth, which has no hand features): the file is read once, and
    each copy made once."""
    root, row, factors = args
    ds = Dataset(Path(root), (row,), {}, {})
    rec = ds.load(row)
    if rec.depth_mm is None:
        factors = {name: () for name in factors}
    try:                              # before extracting: depth without intrinsics fails fast
        far = {k: farther(rec, k) for k in sorted({k for ks in factors.values() for k in ks})}
    except ValueError as exc:         # names the file
        raise ExperimentError(f"{exc} to be copied from farther away") from None
    configs = {name: system_recognizer(name).features for name in factors}
    plain = {name: extract_frames(rec, config) for name, config in configs.items()}
    copies = {name: [extract_frames(far[k], configs[name]) for k in ks]
              for name, ks in factors.items()}
    return plain, copies


#: ``mapper(func, items) -> list`` in order: how evaluation can run its tasks elsewhere,
#: e.g. ``functools.partial(jsl.sim.distributed.map_on_cluster, scheduler=client)``.
Mapper = Callable[[Callable, list], list]


def _pool_map(func: Callable, items: list, workers: int, *, desc: str, progress: bool,
              mapper: Mapper | None = None,
              on_result: Callable[[int, Any], None] | None = None) -> list:
    """``[func(x) for x in items]``: through ``mapper`` when given, else in a spawn
    process pool when ``workers > 1``, else here. ``on_result(i, result)`` is called as
    each result arrives, in order (with ``mapper``: once all have)."""
    if mapper is not None:
        out = list(mapper(func, items))
        for i, result in enumerate(out):
            if on_result is not None:
                on_result(i, result)
        return out
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(items), desc=desc, unit="task")
    out = []
    try:
        if workers <= 1 or len(items) <= 1:
            for item in items:
                out.append(func(item))
                if on_result is not None:
                    on_result(len(out) - 1, out[-1])
                if bar is not None:
                    bar.update(1)
        else:
            with process_pool(min(workers, len(items))) as ex:
                for result in ex.map(func, items):
                    out.append(result)
                    if on_result is not None:
                        on_result(len(out) - 1, result)
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return out


def extract_dataset(ds: Dataset, methods: Sequence[str], *, workers: int = 1,
                    progress: bool = True, mapper: Mapper | None = None
                    ) -> dict[str, list[FrameFeatures]]:
    """Per-frame features of every row of ``ds`` for each system of :data:`SYSTEMS`
    (one file read per row)."""
    return _extract_with_copies(ds, {m: () for m in methods}, workers=workers,
                                progress=progress, mapper=mapper)[0]


def _extract_with_copies(ds: Dataset, factors: dict[str, tuple[float, ...]],
                         copy_rows: Collection[int] = (), *, workers: int = 1,
                         progress: bool = True, mapper: Mapper | None = None
                         ) -> tuple[dict[str, list[FrameFeatures]],
                                    dict[str, list[list[FrameFeatures | None]]]]:
    """:func:`extract_dataset` for the systems ``factors`` names, and the features of a
    :func:`farther` copy per factor of each system (``factors[method]``) of the rows
    ``copy_rows``: ``copies[method][j][i]`` is row ``i`` seen ``factors[method][j]``
    times as far (None for a row not in ``copy_rows``). Each file is read once."""
    wanted = set(copy_rows)
    none = {m: () for m in factors}
    items = [(str(ds.root), row, factors if i in wanted else none)
             for i, row in enumerate(ds.rows)]
    per_row = _pool_map(_extract_row, items, workers, desc="features", progress=progress,
                        mapper=mapper)
    frames = {m: [plain[m] for plain, _ in per_row] for m in factors}
    copies = {m: [[c[m][j] if c[m] else None for _, c in per_row]
                  for j in range(len(factors[m]))] for m in factors}
    return frames, copies


def _check_factors(factors: Sequence[float]) -> tuple[float, ...]:
    """``factors`` as a tuple of floats; :class:`ExperimentError` unless each is finite
    and at least 1."""
    try:
        return tuple(check_factor(k) for k in factors)
    except ValueError as exc:
        raise ExperimentError(str(exc)) from None


def _with_copies(frames: list[FrameFeatures], copies: list[list[FrameFeatures | None]],
                 labels: Sequence[str], rows: Sequence[int]
                 ) -> tuple[list[FrameFeatures], list[str], list[bool]]:
    """A training set: the rows' frames, then each factor's copies of them (where the
    row has one), same labels, and which items are copies (their arm features repeat
    the rows': hand-only items)."""
    extra = [(c[i], labels[i]) for c in copies for i in rows if c[i] is not None]
    return ([frames[i] for i in rows] + [f for f, _ in extra],
            [labels[i] for i in rows] + [label for _, label in extra],
            [False] * len(rows) + [True] * len(extra))


# ---------------------------------------------------------------------------- fitting

class _HandsOnDisk(list):
    """A list of :class:`FrameFeatures` whose large hand arrays are also in ``.npy`` files
    of this machine (``paths``, None for an array that is not). Pickled for a worker
    process, it carries the file names instead of those arrays and unpickles as a plain
    list of the same features with their hands memory-mapped from the files (so from the
    page cache the processes share): a fit task crosses the pipe in kilobytes instead of
    the hundreds of megabytes of its descriptors, and each array is written once however
    many folds read it."""

    def __init__(self, frames: Sequence[FrameFeatures], paths: Sequence[str | None]):
        super().__init__(frames)
        self.paths = list(paths)

    def __reduce__(self) -> tuple[Callable, tuple]:
        light = [f if p is None else replace(f, hand=None) for f, p in zip(self, self.paths)]
        return _open_hands, (light, self.paths)


def _open_hands(frames: list[FrameFeatures], paths: list[str | None]) -> list[FrameFeatures]:
    return [f if p is None else replace(f, hand=np.load(p, mmap_mode="r"))
            for f, p in zip(frames, paths)]


#: Hand arrays at least this large go to disk for the workers (:class:`_HandsOnDisk`).
_ON_DISK_BYTES = 1 << 16


def _hands_on_disk(tasks: list[tuple], folder: Path) -> list[tuple]:
    """The fit tasks of :func:`_fit_predict` with their training and test features as
    :class:`_HandsOnDisk` lists, each large hand array written once to ``folder``;
    ``tasks`` as they are if the folder cannot take them."""
    paths: dict[int, str] = {}

    def on_disk(frames: list[FrameFeatures]) -> _HandsOnDisk:
        out: list[str | None] = []
        for f in frames:
            if f.hand is None or f.hand.nbytes < _ON_DISK_BYTES:
                out.append(None)
                continue
            if id(f.hand) not in paths:          # the arrays live as long as ``tasks``
                path = str(folder / f"{len(paths)}.npy")
                np.save(path, f.hand, allow_pickle=False)
                paths[id(f.hand)] = path
            out.append(paths[id(f.hand)])
        return _HandsOnDisk(frames, out)

    try:
        return [(*t[:3], on_disk(t[3]), t[4], t[5], {k: on_disk(v) for k, v in t[6].items()},
                 t[7]) for t in tasks]
    except OSError:            # e.g. a full temporary folder: send the arrays themselves
        return tasks


def _fit_predict(task: tuple) -> dict[str, dict[str, Any]]:
    """One fit, its predictions per test set: ``{features: {test name: labels}}``.

    ``features`` is a subset name, or a tuple ``("both", "arm", "hand", ...)``: the
    two-stream model's arm and hand streams are then also the arm-only and hand-only
    models (the same inputs, settings and seeds), so one fit answers all of them.
    """
    name, features, hmm, train, train_labels, hand_only, tests, seed = task
    subsets = (features,) if isinstance(features, str) else tuple(features)
    est = system_recognizer(name, hmm).set_params(subset=subsets[0], random_state=seed)
    est.fit_features(train, train_labels, hand_only=hand_only)
    out: dict[str, dict[str, Any]] = {f: {} for f in subsets}
    for test_name, frames in tests.items():
        seqs = est.transform_sequences(frames)
        if len(subsets) == 1:
            scores = {subsets[0]: est.score_sequences(seqs)}
        else:
            arm_seqs, hand_seqs = est._split_streams(seqs)
            arm = est.classifier_.decision_function(arm_seqs)
            hand = est.hand_classifier_.decision_function(hand_seqs)
            scores = {"both": est.arm_weight * arm + hand, "arm": arm, "hand": hand}
        for f in subsets:
            out[f][test_name] = est.classes_[np.argmax(scores[f], axis=1)].tolist()
    return out


def _fit_groups(system: str, features: Sequence[str]) -> list[tuple[str, ...]]:
    """Feature subsets grouped by the fit that answers them: with two streams
    (``arm_weight``), "both" also answers "arm" and "hand"."""
    if "both" in features and system_recognizer(system).arm_weight is not None:
        shared = ("both",) + tuple(f for f in features if f in ("arm", "hand"))
        return [shared] + [(f,) for f in features if f not in shared]
    return [(f,) for f in features]


def _strip(frames: list[FrameFeatures | None], features: str) -> list[FrameFeatures | None]:
    """Drop arrays a feature subset never reads (smaller pickles for the workers)."""
    if features == "arm":
        return [None if f is None else replace(f, hand=None) for f in frames]
    return frames


def _confusion(truth: Sequence[str], pred: Sequence[str], classes: Sequence[str]) -> list[list[int]]:
    index = {c: i for i, c in enumerate(classes)}
    cm = np.zeros((len(classes), len(classes)), int)
    for t, p in zip(truth, pred):
        cm[index[t], index[p]] += 1
    return cm.tolist()


def _summary(truth: Sequence[str], pred: Sequence[str], classes: Sequence[str],
             subjects: Sequence[Any] | None = None) -> dict[str, Any]:
    """Accuracy, per-class accuracy and confusion; per-subject accuracy when ``subjects``
    (one per test sequence) is given and names at least one subject."""
    truth, pred = np.asarray(truth), np.asarray(pred)
    per_class = {c: float(np.mean(pred[truth == c] == c)) for c in classes if np.any(truth == c)}
    out = {"accuracy": float(np.mean(truth == pred)), "n": int(len(truth)),
           "per_class": per_class, "confusion": _confusion(truth, pred, classes)}
    if subjects is not None and any(s is not None for s in subjects):
        who = np.asarray([str(s) for s in subjects])
        out["per_subject"] = {s: float(np.mean(truth[who == s] == pred[who == s]))
                              for s in sorted(set(who.tolist()))}
    return out


def _case1_folds(train: Dataset, protocol: str, train_subjects: Sequence[str] | None = None
                 ) -> list[tuple[str, list[int], list[int]]]:
    rows = train.rows
    if train_subjects is not None:
        fit = [i for i, r in enumerate(rows) if r.get("subject") in train_subjects]
        test = [i for i, r in enumerate(rows) if r.get("subject") not in train_subjects]
        if not fit or not test:
            raise ExperimentError(f"{train.root}: training on subjects {', '.join(train_subjects)} "
                                  f"leaves {'no training' if not fit else 'no test'} sequence "
                                  "at the training distance")
        return [("train=" + "+".join(train_subjects), fit, test)]
    key = {"loso": "subject", "kfold": "repetition"}[protocol]
    groups = sorted({r.get(key) for r in rows}, key=str)
    if len(groups) < 2:
        raise ExperimentError(f"{train.root}: Case 1 with protocol {protocol!r} needs at least "
                              f"two distinct {key} values at the training distance, got "
                              f"{len(groups)}")
    folds = []
    for g in groups:
        test = [i for i, r in enumerate(rows) if r.get(key) == g]
        fit = [i for i, r in enumerate(rows) if r.get(key) != g]
        folds.append((f"{key}={g}", fit, test))
    return folds


def _chosen_folds(train: Dataset, folds: list[tuple[str, list[int], list[int]]],
                  held_out: Sequence[str]) -> list[tuple[str, list[int], list[int]]]:
    """The folds whose held-out group (the part of the fold name after ``=``) is one of
    ``held_out``, in the folds' order; an unknown group is an error listing them."""
    groups = {name.partition("=")[2]: (name, fit, test) for name, fit, test in folds}
    unknown = [str(g) for g in held_out if str(g) not in groups]
    if unknown or not held_out:
        raise ExperimentError(f"{train.root}: no fold holds out "
                              f"{unknown[0] if unknown else '(none given)'}; folds hold out "
                              f"{', '.join(groups)}")
    return [groups[g] for g in groups if g in {str(h) for h in held_out}]


def _check_classes(ds: Dataset, train_rows: Sequence[dict], test_rows: Sequence[dict]) -> None:
    known = {r["sign"] for r in train_rows}
    missing = sorted({r["sign"] for r in test_rows} - known)
    if missing:
        raise ExperimentError(f"{ds.root}: sign {missing[0]!r} is in the test data but has no "
                              "training sequence")


def evaluate(dataset_dir: str | os.PathLike[str], *, methods: Sequence[str] | None = None,
             features: Sequence[str] | dict[str, Sequence[str]] | None = None,
             protocol: str = "loso",
             train_distance_mm: float | None = 2000.0, seed: int = 0,
             plots_dir: str | os.PathLike[str] | None = None, workers: int = 1,
             hmm: HmmConfig | None = None, progress: bool = True,
             mapper: Mapper | None = None,
             train_subjects: Sequence[str] | None = None,
             held_out: Sequence[str] | None = None,
             on_fold: Callable[[dict[str, Any]], None] | None = None,
             farther_factors: Sequence[float] | None = None) -> dict[str, Any]:
    """Case 1 and Case 2 for each method and feature subset; a JSON-ready dict.

    ``features`` is one list for every system, or a dict system -> list. ``hmm``
    replaces every system's HMM training settings (e.g. fewer EM iterations). ``mapper``
    runs the per-recording and per-fold tasks somewhere else (a Dask cluster).
    ``train_distance_mm=None`` (or a dataset without distances, such as most real
    data) runs Case 1 on every sequence and skips Case 2.
    ``train_subjects``: instead of cross-validation, train on these subjects only and
    test on every other subject (Case 1 at the training distance, Case 2 at the others;
    ``protocol`` is then ignored): the body-size ablation. Every summary has
    ``per_subject`` accuracies when the rows name their subjects.
    ``held_out``: run only the Case 1 folds that hold out these groups (subjects for
    ``"loso"``, repetitions for ``"kfold"``), and no Case 2. ``on_fold(record)`` is
    called as each fold (and each Case 2 training) finishes, with ``method``,
    ``features``, ``case``, ``fold``, ``accuracy``, ``n`` (test sequences) and
    ``n_train`` (training sequences, copies included).
    ``farther_factors``: every fit of a system whose features include the hand also
    trains its hand stream on a copy of each of its training recordings per factor
    ``k``, on the pixel grid of a sensor ``k`` times as far away
    (:func:`jsl.recognizer.augment.farther`, a departure from the paper), with the same
    label; the test sets are unchanged. None (default): each system's own
    (``SignRecognizer.farther_factors``: 1.25 and 1.5 for ``proposed``, none for the
    others); a sequence replaces every system's, ``()`` turns them off. Needs depth
    frames. Extraction costs one more feature pass per factor over the rows that are
    ever trained on.
    """
    methods = tuple(methods or METHODS)
    if features is None:
        features = {m: DEFAULT_FEATURES[m] for m in methods if m in DEFAULT_FEATURES}
    elif not isinstance(features, dict):
        features = {m: tuple(features) for m in methods}
    recognizers = {m: system_recognizer(m, hmm, farther_factors) for m in methods}
    for m in methods:
        for f in features.get(m, ()):
            if f not in FEATURES:
                raise ExperimentError(f"unknown features {f!r}; choose from "
                                      f"{', '.join(FEATURES)}")
    if protocol not in PROTOCOLS:
        raise ExperimentError(f"unknown protocol {protocol!r}; choose {' or '.join(PROTOCOLS)}")
    factors = {m: recognizers[m].farther_factors
               if {"both", "hand"} & set(features.get(m, ())) else () for m in methods}
    ds = open_dataset(dataset_dir)
    distances = sorted({r["distance_mm"] for r in ds.rows if r.get("distance_mm") is not None})
    if train_distance_mm is not None and distances:
        if train_distance_mm not in distances:
            raise ExperimentError(f"{ds.root}: no sequences at the training distance "
                                  f"{train_distance_mm:g} mm (has {', '.join(f'{d:g}' for d in distances)})")
        train_idx = [i for i, r in enumerate(ds.rows) if r.get("distance_mm") == train_distance_mm]
    else:
        train_idx = list(range(len(ds)))
    test_distances = [d for d in distances if train_distance_mm is not None and d != train_distance_mm]
    train_ds = Dataset(ds.root, tuple(ds.rows[i] for i in train_idx), ds.generator, ds.config)
    if train_subjects is not None:
        train_subjects = tuple(train_subjects)
        protocol = "subjects"
    folds = _case1_folds(train_ds, protocol, train_subjects)
    if held_out is not None:
        folds = _chosen_folds(train_ds, folds, held_out)
        test_distances = []
    case2_idx = {d: [i for i, r in enumerate(ds.rows) if r.get("distance_mm") == d
                     and (train_subjects is None or r.get("subject") not in train_subjects)]
                 for d in test_distances}
    case2_fit = train_idx if train_subjects is None else \
        [train_idx[i] for i in folds[0][1]]
    _check_classes(ds, train_ds.rows, [ds.rows[i] for idx in case2_idx.values() for i in idx])
    for name, fit, _ in folds:
        _check_classes(ds, [train_ds.rows[i] for i in fit], train_ds.rows)

    trained = {train_idx[i] for _, fit, _ in folds for i in fit}
    trained.update(case2_fit if case2_idx else ())
    frames, copies = _extract_with_copies(ds, factors, trained,
                                          workers=workers, progress=progress, mapper=mapper)
    labels = [r["sign"] for r in ds.rows]
    subjects = [r.get("subject") for r in ds.rows]
    classes = sorted(set(labels))

    tasks, keys, owner = [], [], []       # owner: the task that answers each key
    for m in methods:
        for group in _fit_groups(m, features[m]):
            fm = _strip(frames[m], group[0])
            cm = [_strip(c, group[0]) for c in copies[m]] if group[0] != "arm" else []
            task_f = group[0] if len(group) == 1 else group
            for name, fit, test in folds:
                fit_rows = [train_idx[i] for i in fit]
                test_rows = [train_idx[i] for i in test]
                tasks.append((m, task_f, hmm, *_with_copies(fm, cm, labels, fit_rows),
                              {"test": [fm[i] for i in test_rows]}, seed))
                keys += [(m, f, "case1", name, test_rows) for f in group]
                owner += [len(tasks) - 1] * len(group)
            if case2_idx:
                tasks.append((m, task_f, hmm, *_with_copies(fm, cm, labels, case2_fit),
                              {f"{d:g}": [fm[i] for i in idx] for d, idx in case2_idx.items()},
                              seed))
                keys += [(m, f, "case2", None, None) for f in group]
                owner += [len(tasks) - 1] * len(group)

    def finished(i: int, out: dict[str, dict[str, Any]]) -> None:
        """Report each (method, features, fold) that task ``i`` answered."""
        if on_fold is None:
            return
        for (m, f, case, name, test_rows), o in zip(keys, owner):
            if o != i:
                continue
            if case == "case1":
                truth, pred = [labels[j] for j in test_rows], out[f]["test"]
            else:
                truth = [labels[j] for idx in case2_idx.values() for j in idx]
                pred = [p for d in case2_idx for p in out[f][f"{d:g}"]]
            on_fold({"method": m, "features": f, "case": case, "fold": name, "n": len(truth),
                     "n_train": len(tasks[i][3]),
                     "accuracy": float(np.mean(np.asarray(truth) == np.asarray(pred)))})

    local_pool = mapper is None and workers > 1 and len(tasks) > 1
    with (tempfile.TemporaryDirectory(prefix="jsl-hands-", ignore_cleanup_errors=True)
          if local_pool else nullcontext()) as tmp:
        if tmp is not None:
            tasks = _hands_on_disk(tasks, Path(tmp))
        answers = _pool_map(_fit_predict, tasks, workers, desc="train+test",
                            progress=progress, mapper=mapper, on_result=finished)
    preds = [answers[i][k[1]] for i, k in zip(owner, keys)]

    results: dict[str, Any] = {}
    for m in methods:
        results[m] = {"by_features": {}}
        for f in features[m]:
            c1_truth, c1_pred, c1_subjects, per_fold = [], [], [], {}
            case2 = None
            for (km, kf, case, name, test_rows), out in zip(keys, preds):
                if (km, kf) != (m, f):
                    continue
                if case == "case1":
                    truth = [labels[i] for i in test_rows]
                    c1_truth += truth
                    c1_pred += out["test"]
                    c1_subjects += [subjects[i] for i in test_rows]
                    per_fold[name] = float(np.mean(np.asarray(truth) == np.asarray(out["test"])))
                else:
                    truth_all, pred_all, who_all, per_distance = [], [], [], {}
                    for d, idx in case2_idx.items():
                        truth = [labels[i] for i in idx]
                        who = [subjects[i] for i in idx]
                        per_distance[f"{d:g}"] = _summary(truth, out[f"{d:g}"], classes, who)
                        truth_all += truth
                        pred_all += out[f"{d:g}"]
                        who_all += who
                    case2 = {**_summary(truth_all, pred_all, classes, who_all),
                             "per_distance": {d: s["accuracy"] for d, s in per_distance.items()},
                             "per_distance_detail": per_distance}
            detail = {"case1": {**_summary(c1_truth, c1_pred, classes, c1_subjects),
                                "per_fold": per_fold,
                                "protocol": protocol}}
            if case2 is not None:
                detail["case2"] = case2
            results[m]["by_features"][f] = detail
        main = results[m]["by_features"].get("both") or next(iter(results[m]["by_features"].values()))
        results[m]["case1"] = main["case1"]["accuracy"]
        results[m]["case2"] = main["case2"]["accuracy"] if "case2" in main else None

    results["paper"] = PAPER_TABLE_IV
    results["classes"] = classes
    results["settings"] = {"protocol": protocol, "train_distance_mm": train_distance_mm,
                           "train_subjects": None if train_subjects is None else list(train_subjects),
                           "held_out": None if held_out is None else [str(g) for g in held_out],
                           "test_distances_mm": test_distances, "seed": seed,
                           "farther_factors": {m: list(factors[m]) for m in methods},
                           "methods": list(methods),
                           "features": {m: list(features[m]) for m in methods},
                           "params": {m: est.to_json() for m, est in recognizers.items()},
                           "n_sequences": len(ds),
                           "manifest_sha256": ds.manifest_hash(),
                           "dataset": str(ds.root.resolve())}
    results["versions"] = _versions()
    if plots_dir is not None:
        results["plots"] = plot_confusions(results, plots_dir)
    return results


def _versions() -> dict[str, str]:
    import hmmlearn
    import sklearn
    return {"python": platform.python_version(), "numpy": np.__version__,
            "scikit-learn": sklearn.__version__, "hmmlearn": hmmlearn.__version__}


# ---------------------------------------------------------------------------- output

def plot_confusion(confusion: Sequence[Sequence[int]], classes: Sequence[str], title: str,
                   path: str | os.PathLike[str], ylabel: str = "true sign") -> Path:
    """One confusion matrix (rows true, columns predicted) as a PNG, written atomically."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsl.core.atomic import atomic_path

    cm = np.asarray(confusion, float)
    rates = cm / np.maximum(cm.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    ax.imshow(rates, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(len(classes)), classes, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(classes)), classes, fontsize=8)
    for i in range(len(classes)):
        for j in range(len(classes)):
            if cm[i, j]:
                ax.text(j, i, int(cm[i, j]), ha="center", va="center", fontsize=7,
                        color="white" if rates[i, j] > 0.5 else "black")
    ax.set_xlabel("predicted")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def plot_confusions(results: dict[str, Any], plots_dir: str | os.PathLike[str]) -> list[str]:
    """One confusion-matrix PNG per method, case and feature subset; returns the paths."""
    out_dir = Path(plots_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    classes = results["classes"]
    written = []
    for method in METHODS:
        for features, detail in results.get(method, {}).get("by_features", {}).items():
            for case in ("case1", "case2"):
                if case not in detail:
                    continue
                title = (f"{method}, {features} features, {case.replace('case', 'Case ')}: "
                         f"{100 * detail[case]['accuracy']:.1f} %")
                path = out_dir / f"confusion_{method}_{features}_{case}.png"
                written.append(str(plot_confusion(detail[case]["confusion"], classes, title,
                                                  path)))
    return written


def _pct(x: float | None) -> str:
    return "   -  " if x is None else f"{100 * x:5.1f}"


def format_table(results: dict[str, Any]) -> str:
    """Table IV as the paper prints it, ours beside the paper's, then the ablations."""
    lines = ["Recognition accuracy (%)  [Table IV]",
             "| method         | Case 1 | Case 2 | paper Case 1 | paper Case 2 |",
             "|----------------|--------|--------|--------------|--------------|"]
    for m in METHODS:
        if m not in results:
            continue
        p = PAPER_TABLE_IV.get(system_recognizer(m).method)
        lines.append(f"| {m:<14} | {_pct(results[m]['case1'])}  | {_pct(results[m]['case2'])}  |"
                     f"     {_pct(p['case1'])}    |     {_pct(p['case2'])}    |")
    lines += ["", "By feature subset and distance (%):",
              "| method         | features | Case 1 | Case 2 | per test distance |",
              "|----------------|----------|--------|--------|-------------------|"]
    for m in METHODS:
        for f, d in results.get(m, {}).get("by_features", {}).items():
            c2 = d.get("case2")
            per = ", ".join(f"{k} mm: {100 * v:.1f}" for k, v in (c2 or {}).get(
                "per_distance", {}).items())
            lines.append(f"| {m:<14} | {f:<8} | {_pct(d['case1']['accuracy'])}  | "
                         f"{_pct(c2['accuracy'] if c2 else None)}  | {per} |")
    s = results.get("settings", {})
    lines.append("")
    lines.append(f"Case 1: {s.get('protocol')} cross-validation at {s.get('train_distance_mm')} mm; "
                 f"Case 2: train at {s.get('train_distance_mm')} mm, test at "
                 f"{', '.join(f'{d:g}' for d in s.get('test_distances_mm', []))} mm; "
                 f"{s.get('n_sequences')} sequences.")
    for m, ks in (s.get("farther_factors") or {}).items():
        if ks:
            times = " and ".join(f"{k:g}" for k in ks)
            lines.append(f"{m}: the hand stream also trained on each training recording as "
                         f"seen {times} times as far.")
    return "\n".join(lines)


def training_dataset(dataset_dir: str | os.PathLike[str],
                     distance_mm: float | None = None) -> Dataset:
    """The sequences of a dataset to train on (those at ``distance_mm`` if given); a
    one-line :class:`ExperimentError` when there are none."""
    ds = open_dataset(dataset_dir)
    if distance_mm is not None:
        ds = ds.select(distance_mm=float(distance_mm))
    if len(ds) == 0:
        raise ExperimentError(f"{dataset_dir}: no sequences to train on"
                              + (f" at {distance_mm:g} mm" if distance_mm is not None else ""))
    return ds


def train_model(dataset_dir: str | os.PathLike[str], out: str | os.PathLike[str], *,
                method: str = "proposed", features: str = "both",
                distance_mm: float | None = None, seed: int = 0,
                hmm: HmmConfig | None = None, workers: int = 1,
                farther_factors: Sequence[float] | None = None) -> Path:
    """Fit one recognizer on a dataset (optionally one distance) and save it.

    ``farther_factors``: the training copies from farther away, as in :func:`evaluate`
    (None: the method's own); the model's parameters record them.
    """
    from .model_io import save_model

    ds = training_dataset(dataset_dir, distance_mm)
    est = system_recognizer(method, hmm, farther_factors).set_params(subset=features,
                                                                    random_state=seed)
    factors = est.farther_factors if features != "arm" else ()
    frames, copies = _extract_with_copies(ds, {method: factors}, range(len(ds)),
                                          workers=workers, progress=True)
    train, labels, hand_only = _with_copies(frames[method], copies[method],
                                            [r["sign"] for r in ds.rows], range(len(ds)))
    with fit_progress(f"training {method} ({features})"):
        est.fit_features(train, labels, hand_only=hand_only)
    extra = {"dataset": str(ds.root), "distance_mm": distance_mm, "n_sequences": len(ds)}
    return Path(save_model(out, est, manifest_hash=ds.manifest_hash(), extra=extra))
