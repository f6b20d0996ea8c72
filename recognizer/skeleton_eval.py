"""Skeleton-only experiments: leave-one-subject-out on one dataset, or train on one dataset
and test on another (simulated → real).

Both use :class:`~jsl.recognizer.skeleton.SkeletonRecognizer` and give one JSON-ready
dict with ``accuracy``, ``per_class`` (accuracy per true class), ``n_test``,
``confusion`` (rows true, columns predicted, in ``classes`` order) and ``per_subject``
at the top level, plus ``per_fold`` (LOSO) and ``settings``.

- :func:`evaluate_loso`: every subject of the dataset (or only ``held_out`` ones) is
  tested by a recognizer trained on all the others; results are pooled over the tested
  subjects. The held-out person's instances are recognized together
  (``SkeletonRecognizer.predict(..., same_person=True)``: transductive, no labels of that
  person are read); ``settings["accuracy_instances_alone"]`` is the accuracy when each
  instance is recognized on its own. Test instances are read as
  ``SkeletonRecognizer.predict`` reads recordings: left-handed ones mirrored when
  ``mirror_log_ratio`` is set (``settings["mirrored_instances"]`` counts them per
  subject); training instances as they are.
- :func:`evaluate_transfer`: train on every sequence of one dataset, test on every
  sequence of another. A ``label_map`` renames training classes first (e.g. script names
  of a simulated vocabulary → the labels of an imported dataset). Every test class must
  be a training class, else :class:`~jsl.recognizer.experiment.ExperimentError` names the
  test dataset and the class. ``adapt`` adapts the forest to the unlabelled test people
  (:mod:`jsl.recognizer.adapt`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from sklearn.base import clone

from jsl.core.dataset import Dataset

from .adapt import AdaptSettings, adapt_transfer
from .experiment import ExperimentError, _pool_map, _summary, open_dataset, plot_confusion
from .skeleton import SkeletonRecognizer, canonical_skeleton, skeleton_features, temporal_pool

__all__ = ["evaluate_loso", "evaluate_transfer", "train_skeleton", "read_label_map",
           "format_summary"]


def _features(ds: Dataset, est: SkeletonRecognizer, *, canonical: bool = False
              ) -> tuple[list[np.ndarray], list[np.ndarray], list[bool]]:
    """Per-frame vectors of every sequence as given (for training) and as the recognizer
    reads them at test time (``canonical``: left-handed instances mirrored,
    :func:`~jsl.recognizer.skeleton.canonical_skeleton`), and which ones were mirrored."""
    config = est.feature_config()
    plain, test, mirrored = [], [], []
    for row in ds.rows:
        rec = ds.load(row, with_depth=False)
        plain.append(skeleton_features(rec.skeleton_m, rec.fps, config, source=str(rec.source)))
        skel, flip = (canonical_skeleton(rec.skeleton_m, est.mirror_log_ratio, est.smooth_frames)
                      if canonical else (rec.skeleton_m, False))
        test.append(skeleton_features(skel, rec.fps, config, source=str(rec.source))
                    if flip else plain[-1])
        mirrored.append(flip)
    return plain, test, mirrored


def read_label_map(path: str | os.PathLike[str]) -> dict[str, str]:
    """A ``{name: label}`` mapping from a YAML or JSON file (one-line errors naming it)."""
    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ExperimentError(f"{path}: cannot read label map ({exc.strerror})") from None
    except yaml.YAMLError:
        raise ExperimentError(f"{path}: label map is not valid YAML/JSON") from None
    if not isinstance(doc, dict) or not all(isinstance(v, (str, int)) for v in doc.values()):
        raise ExperimentError(f"{path}: label map must map names to labels")
    return {str(k): str(v) for k, v in doc.items()}


def _fit_predict(task: tuple) -> tuple[list[str], list[str]]:
    """Train on one fold; predict its held-out person's instances jointly
    (``same_person=True``) and, for comparison, one by one. The held-out labels are not
    part of the task."""
    params, train, labels, test = task
    est = SkeletonRecognizer(**params).fit(train, labels)
    return (est.predict(test, same_person=True).tolist(),
            est.predict(test, same_person=False).tolist())


def _result(truth: Sequence[str], pred: Sequence[str], classes: Sequence[str],
            subjects: Sequence[Any], settings: dict[str, Any]) -> dict[str, Any]:
    s = _summary(truth, pred, classes, subjects)
    n = s.pop("n")
    return {"accuracy": s["accuracy"], "per_class": s["per_class"], "n_test": n,
            "classes": list(classes), "confusion": s["confusion"],
            "per_subject": s.get("per_subject", {}), "settings": settings}


def evaluate_loso(dataset_dir: str | os.PathLike[str], *, held_out: Sequence[str] | None = None,
                  params: Mapping[str, Any] | None = None, seed: int = 0, workers: int = 1,
                  progress: bool = True, plots_dir: str | os.PathLike[str] | None = None
                  ) -> dict[str, Any]:
    """Leave-one-subject-out accuracy of the skeleton recognizer (module docstring).

    ``held_out``: test only these subjects (each still against all others); default all.
    ``plots_dir``: write the confusion matrix there as ``confusion_skeleton_loso.png``
    (its path is the result's ``plots``).
    """
    ds = open_dataset(dataset_dir)
    params = {**dict(params or {}), "random_state": seed}
    est = SkeletonRecognizer(**params)
    subjects = [str(r.get("subject")) for r in ds.rows]
    people = sorted(set(subjects))
    if len(people) < 2:
        raise ExperimentError(f"{ds.root}: leave-one-subject-out needs at least two subjects, "
                              f"got {len(people)}")
    tested = list(held_out) if held_out else people
    unknown = [s for s in tested if s not in people]
    if unknown:
        raise ExperimentError(f"{ds.root}: no subject {unknown[0]!r} (subjects: "
                              f"{', '.join(people)})")
    labels = [str(r["sign"]) for r in ds.rows]
    t0 = time.perf_counter()
    feats, test_feats, mirrored = _features(ds, est, canonical=True)
    t_features = time.perf_counter() - t0
    tasks, tests = [], []
    for person in tested:
        fit = [i for i, s in enumerate(subjects) if s != person]
        test = [i for i, s in enumerate(subjects) if s == person]
        missing = sorted({labels[i] for i in test} - {labels[i] for i in fit})
        if missing:
            raise ExperimentError(f"{ds.root}: class {missing[0]!r} of subject {person} has no "
                                  "training sequence from the other subjects")
        tasks.append((params, [feats[i] for i in fit], [labels[i] for i in fit],
                      [test_feats[i] for i in test]))
        tests.append(test)
    t1 = time.perf_counter()
    preds = _pool_map(_fit_predict, tasks, workers, desc="folds", progress=progress)
    t_folds = time.perf_counter() - t1
    truth, pred, alone, who, per_fold = [], [], [], [], {}
    for person, test, (out, out_alone) in zip(tested, tests, preds):
        t = [labels[i] for i in test]
        truth += t
        pred += out
        alone += out_alone
        who += [person] * len(test)
        per_fold[f"subject={person}"] = float(np.mean(np.asarray(t) == np.asarray(out)))
    settings = {"protocol": "loso", "dataset": str(ds.root),
                "manifest_sha256": ds.manifest_hash(), "n_sequences": len(ds),
                "held_out": tested, "all_subjects": len(people) == len(tested),
                "features": "skeleton", "feature_config": est.feature_config().to_dict(),
                "params": est.get_params(), "seconds_features": round(t_features, 1),
                "seconds_folds": round(t_folds, 1), "workers": workers,
                "mirrored_instances": {p: int(sum(mirrored[i] for i in test))
                                       for p, test in zip(tested, tests)},
                "accuracy_instances_alone": float(np.mean(np.asarray(truth) == np.asarray(alone))),
                "per_subject_instances_alone": {
                    p: float(np.mean([a == b for a, b, w in zip(truth, alone, who) if w == p]))
                    for p in tested}}
    result = {**_result(truth, pred, sorted(set(labels)), who, settings), "per_fold": per_fold}
    if plots_dir is not None:
        title = (f"skeleton recognizer, leave one subject out ({len(tested)} folds): "
                 f"{100 * result['accuracy']:.1f} %")
        result["plots"] = [str(plot_confusion(result["confusion"], result["classes"], title,
                                              Path(plots_dir) / "confusion_skeleton_loso.png",
                                              ylabel="true class"))]
    return result


def evaluate_transfer(train_dir: str | os.PathLike[str], test_dir: str | os.PathLike[str], *,
                      params: Mapping[str, Any] | None = None,
                      label_map: Mapping[str, str] | None = None, seed: int = 0,
                      max_train: int | None = None, shared_only: bool = False,
                      adapt: AdaptSettings | None = None) -> dict[str, Any]:
    """Train on ``train_dir``, test on every sequence of ``test_dir`` (module docstring).

    ``max_train``: use only the first N training sequences of each class (learning curves).
    ``shared_only``: test only the sequences whose class is a training class (the others
    are counted in ``settings["left_out_classes"]``) instead of refusing them.
    ``adapt``: adapt the forest to the test people, label-free
    (:func:`~jsl.recognizer.adapt.adapt_transfer`; the rows' ``subject`` is the person,
    rows without one count as one person); ``settings["accuracy_without_adaptation"]`` is
    the plain forest's accuracy.
    """
    train, test = open_dataset(train_dir), open_dataset(test_dir)
    label_map = dict(label_map or {})
    train_labels = [label_map.get(str(r["sign"]), str(r["sign"])) for r in train.rows]
    known = set(train_labels)
    left_out: dict[str, int] = {}
    if shared_only:
        for r in test.rows:
            if str(r["sign"]) not in known:
                left_out[str(r["sign"])] = left_out.get(str(r["sign"]), 0) + 1
        test = Dataset(test.root, tuple(r for r in test.rows if str(r["sign"]) in known),
                       test.generator, test.config)
    test_labels = [str(r["sign"]) for r in test.rows]
    if not known & set(test_labels):
        raise ExperimentError(f"{test.root}: no class in common with {train.root} (test "
                              f"classes {', '.join(sorted(set(test_labels))[:4])}...; training "
                              f"classes {', '.join(sorted(known)[:4])}...; a label map can "
                              "rename training classes)")
    missing = sorted(set(test_labels) - known)
    if missing:
        raise ExperimentError(f"{test.root}: class {missing[0]!r} is not among the training "
                              f"classes of {train.root} ({', '.join(sorted(known))})")
    params = {**dict(params or {}), "random_state": seed}
    est = SkeletonRecognizer(**params)
    if adapt is not None and est.classifier != "forest":
        raise ExperimentError("adaptation to the test people needs the forest classifier")
    keep = list(range(len(train)))
    if max_train is not None:
        count: dict[str, int] = {}
        keep = []
        for i, lb in enumerate(train_labels):
            count[lb] = count.get(lb, 0) + 1
            if count[lb] <= max_train:
                keep.append(i)
    train = Dataset(train.root, tuple(train.rows[i] for i in keep), train.generator, train.config)
    train_labels = [train_labels[i] for i in keep]
    t0 = time.perf_counter()
    train_x = _features(train, est)[0]
    est.fit(train_x, train_labels)
    t_fit = time.perf_counter() - t0
    _, test_x, mirrored = _features(test, est, canonical=True)
    pred = est.predict(test_x).tolist()
    adapted: dict[str, Any] = {}
    if adapt is not None:
        plain = float(np.mean(np.asarray(pred) == np.asarray(test_labels)))
        t0 = time.perf_counter()
        classes_, proba = adapt_transfer(
            lambda: clone(est.classifier_),
            np.stack([temporal_pool(x, est.n_segments) for x in train_x]), train_labels,
            [r.get("subject") for r in train.rows],
            np.stack([temporal_pool(x, est.n_segments) for x in test_x]),
            [r.get("subject") for r in test.rows], adapt)
        pred = classes_[proba.argmax(axis=1)].tolist()
        adapted = {"adapt": adapt.to_dict(), "accuracy_without_adaptation": plain,
                   "seconds_adapt": round(time.perf_counter() - t0, 1)}
    settings = {"protocol": "transfer", "train": str(train.root), "test": str(test.root),
                "train_manifest_sha256": train.manifest_hash(),
                "test_manifest_sha256": test.manifest_hash(), "n_train": len(train),
                "label_map": label_map, "left_out_classes": left_out, "features": "skeleton",
                "feature_config": est.feature_config().to_dict(), "params": est.get_params(),
                "seconds_fit": round(t_fit, 1), "n_test_mirrored": int(sum(mirrored)),
                **adapted}
    classes = sorted(known)
    return _result(test_labels, pred, classes, [r.get("subject") for r in test.rows], settings)


def train_skeleton(dataset_dir: str | os.PathLike[str], out: str | os.PathLike[str], *,
                   params: Mapping[str, Any] | None = None, seed: int = 0,
                   distance_mm: float | None = None) -> Path:
    """Fit the skeleton recognizer on every sequence of a dataset (or of one distance) and
    save it (:func:`~jsl.recognizer.model_io.save_model`: arrays and JSON, no pickle)."""
    from .model_io import save_model

    ds = open_dataset(dataset_dir)
    if distance_mm is not None:
        ds = ds.select(distance_mm=float(distance_mm))
        if len(ds) == 0:
            raise ExperimentError(f"{dataset_dir}: no sequences to train on at "
                                  f"{distance_mm:g} mm")
    est = SkeletonRecognizer(**{**dict(params or {}), "random_state": seed})
    labels = [str(r["sign"]) for r in ds.rows]
    if len(set(labels)) < 2:
        raise ExperimentError(f"{ds.root}: training needs at least two classes, got "
                              f"{len(set(labels))}")
    est.fit(_features(ds, est)[0], labels)
    return Path(save_model(out, est, manifest_hash=ds.manifest_hash(),
                           extra={"dataset": str(ds.root), "distance_mm": distance_mm,
                                  "n_sequences": len(ds)}))


def format_summary(result: dict[str, Any]) -> str:
    """Accuracy, per-class and per-subject accuracy and the confusion matrix as text."""
    classes = result["classes"]
    s = result["settings"]
    head = (f"{s['protocol']}: accuracy {100 * result['accuracy']:.1f} % on "
            f"{result['n_test']} test sequences")
    lines = [head, "per class: " + ", ".join(f"{c} {100 * v:.1f}"
                                             for c, v in result["per_class"].items())]
    if result.get("per_subject"):
        lines.append("per subject: " + ", ".join(f"{p} {100 * v:.1f}"
                                                 for p, v in result["per_subject"].items()))
    width = max(len(c) for c in classes)
    lines.append("confusion (rows true, columns predicted):")
    lines.append(" " * (width + 1) + " ".join(f"{c:>{max(4, len(c))}}" for c in classes))
    for c, row in zip(classes, result["confusion"]):
        lines.append(f"{c:<{width}} " + " ".join(f"{v:>{max(4, len(k))}}"
                                                  for v, k in zip(row, classes)))
    return "\n".join(lines)
