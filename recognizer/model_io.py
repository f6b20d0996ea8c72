"""Trained-model files that never execute code on load (no pickle).

A model file is a ``.npz`` (zip of ``.npy`` arrays, read with ``allow_pickle=False``):

==========================  ====================================================
key                         content
==========================  ====================================================
``header``                  () str: JSON object (below)
``scaler.mean``             (D,) StandardScaler ``mean_`` (if standardised)
``scaler.scale``            (D,) ``scale_``;  ``scaler.var`` (D,) ``var_``
``pca.<h>.components``      (k, 256) PCA ``components_`` of hand (group) ``h``
``pca.<h>.mean``            (256,) ``mean_``; ``pca.<h>.explained_variance`` (k,)
``hmm.<c>.startprob``       (S,) of class index ``c``
``hmm.<c>.transmat``        (S, S)
``hmm.<c>.weights``         (S, M)
``hmm.<c>.means``           (S, M, D)
``hmm.<c>.covars``          (S, M, D) diag, (S, M) spherical
``hand.scaler.*``,          the hand stream's scaler and HMMs, as above, when
``hand.hmm.<c>.*``          the recognizer has two streams (``arm_weight``)
==========================  ====================================================

The JSON header holds ``format`` (``"jsl-sign-recognizer"``), ``format_version``,
``estimator`` (``"SignRecognizer"``, ``"HmmSignClassifier"`` or ``"SkeletonRecognizer"``), the library versions
(numpy, scikit-learn, hmmlearn, python), every constructor parameter
(:meth:`~jsl.recognizer.pipeline.SignRecognizer.to_json`: the feature and HMM configs as
objects), the class names, per-class state counts, the feature dimension,
the dataset manifest hash and a free ``extra`` object; ``hand_classifier`` holds the
hand stream's parameters, state counts and dimension (null with one stream), and
``n_arm_features`` where the per-frame vector splits. Version 2 added the hand stream;
version 3 stores the recognizer's parameters as configs (``features``, ``hmm``) instead of
43 flat ones. Version 1 and 2 files still load: their flat parameters are converted
(:func:`convert_flat_params`) to the same settings, including the ones the old recognizer
forced for the conventional method.

A :class:`~jsl.recognizer.skeleton.SkeletonRecognizer` file (``estimator``
``"SkeletonRecognizer"``, written compressed) holds its constructor parameters, feature
settings, per-frame and pooled feature counts in the header, and either the forest's
node arrays ``forest.offsets``, ``forest.children_left``, ``forest.children_right``,
``forest.feature``, ``forest.threshold``, ``forest.value``
(:class:`~jsl.recognizer.forest.ArrayForest`: every tree's nodes, no pickled estimator)
or, for ``classifier="hmm"``, the ``scaler.*`` and ``hmm.<c>.*`` arrays above. A file
without ``params.mirror_log_ratio`` or ``params.max_features`` (written before those
settings existed) loads with the mirroring off and ``"sqrt"``, as it was fitted, and
recognizes as it did. The arrays
are checked on load (shapes, finite values, child and feature indices in range).

A model file is untrusted input. Before anything is built from it, the reader checks
the header's types and ranges (every size bounded by the ``MAX_*`` limits below, so a
crafted header cannot make it allocate without limit), that the feature settings give
the dimensions the stored HMM streams have, and every array: its declared size against
the bytes the file holds, its shape, finite values, positive variances, mixture weights
and transition rows that are probabilities summing to 1. A truncated, foreign or
inconsistent file raises :class:`ModelFileError` (a ``ValueError``) whose one-line
message names the file and the field. The ``check_*`` helpers are the checks, for any
reader of this container.
"""

from __future__ import annotations

import json
import math
import os
import platform
import zipfile
import zlib
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

import numpy as np
from numpy.typing import NDArray

from jsl.core.atomic import atomic_path
from jsl.core.recording import read_npy_header
from .config import SUBSETS, FeatureConfig, HmmConfig
from .conventional import n_conventional_features
from .descriptor import n_descriptor_features
from .frames import HANDS
from .hmm import HmmSignClassifier
from .pipeline import SignRecognizer
from .reduce import HandPCA, n_proposed_features
from .skeleton import SkeletonRecognizer

__all__ = ["ModelFileError", "save_model", "load_model", "read_model_header",
           "convert_flat_params", "MODEL_FORMAT", "MODEL_FORMAT_VERSION",
           "check_whole", "check_number", "check_choice", "check_bool", "check_config",
           "read_array", "check_probabilities", "MAX_ARRAY_BYTES", "MAX_CLASSES",
           "MAX_STATES", "MAX_FEATURES", "ESTIMATORS"]

MODEL_FORMAT = "jsl-sign-recognizer"
MODEL_FORMAT_VERSION = 3
#: The header's ``estimator`` values this reader builds (any other is refused on opening).
ESTIMATORS: tuple[str, ...] = ("SignRecognizer", "HmmSignClassifier", "SkeletonRecognizer")

#: Flat parameters of format versions 1-2 whose FeatureConfig field has another name.
_RENAMED = {"descriptor_size": "out_size", "descriptor_normalize": "normalize"}
#: Flat parameters of format versions 1-2 that were the recognizer's own.
_OWN = ("n_pca", "pca_shared", "arm_weight", "arm_covar_scale", "hand_covar_scale",
        "random_state")


def convert_flat_params(old: dict[str, Any]) -> dict[str, Any]:
    """A version 1-2 header's ``params`` (one flat dict) as version 3 ``params``.

    The old recognizer built its features from its flat parameters and replaced three for
    the conventional method (no hand positions, no skeleton smoothing, the joint as the
    hand point); the converted :class:`FeatureConfig` is the one it really used.
    """
    old = dict(old)
    method = old.get("method", "proposed")
    feats = {_RENAMED.get(k, k): v for k, v in old.items()
             if _RENAMED.get(k, k) in FeatureConfig.names()}
    if method != "proposed":
        feats.update(hand_position=False, smooth_frames=1, hand_point="joint",
                     arm_variant=FeatureConfig().arm_variant)
    hmm = {k: v for k, v in old.items() if k in HmmConfig.names()}
    new = {k: old[k] for k in _OWN if k in old}
    new.update(features=FeatureConfig(**feats).to_dict(), hmm=HmmConfig(**hmm).to_dict(),
               subset=old.get("features", "both"))
    # defaults of the old recognizer where an old file did not store a parameter
    new.setdefault("n_pca", 8)
    new.setdefault("arm_weight", None)
    new.setdefault("arm_covar_scale", 1.0)
    new.setdefault("hand_covar_scale", 1.0)
    return new


class ModelFileError(ValueError):
    """A model file is unreadable, foreign or inconsistent; the message names the file."""


# ---------------------------------------------------------------------------- validation

#: The arrays of one file together, uncompressed (a real model holds a few MB).
MAX_ARRAY_BYTES = 1 << 30
#: Classes (signs) of one model.
MAX_CLASSES = 10_000
#: HMM states and mixture components per state.
MAX_STATES = 100
#: Per-frame feature dimension of one HMM stream.
MAX_FEATURES = 10_000
#: Bounds of the whole-number settings (others: 0 to ``_MAX_WHOLE``); ``out_size`` and
#: ``n_blocks`` size the hand descriptor's images (``out_size``² per hand and frame).
_WHOLE_BOUNDS: dict[str, tuple[int, int]] = {
    "out_size": (2, 512), "n_blocks": (1, 64), "smooth_frames": (1, 999),
    "hand_smooth_frames": (1, 999), "min_state": (0, 2), "n_states": (1, MAX_STATES),
    "n_mix": (1, MAX_STATES), "max_jump": (1, MAX_STATES), "n_iter": (1, 1_000_000),
    "n_restarts": (1, 1000), "n_pca": (1, 4 * 64 * 64), "n_bins": (1, 64)}
_MAX_WHOLE = 1_000_000
#: Bounds of the real-valued settings that size an allocation or divide (others: finite).
_NUMBER_BOUNDS: dict[str, tuple[float, float]] = {
    "hand_size_mm": (1.0, 5000.0), "bin_mm": (0.01, 1000.0), "tip_search_mm": (1.0, 5000.0),
    "tip_offset_mm": (0.0, 5000.0), "patch_sigma_px": (0.0, 100.0),
    "gate_behind_joint_mm": (0.0, 10_000.0), "max_behind_joint_mm": (0.0, 10_000.0),
    "min_gap_mm": (0.0, 10_000.0), "edge_step_mm": (0.0, 10_000.0),
    "min_forearm_px": (0.0, 10_000.0)}


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def check_whole(src: str, field: str, value: Any, lo: int = 0, hi: int = _MAX_WHOLE) -> int:
    """``value`` if it is a whole number (not a bool) in ``lo``..``hi``, else
    :class:`ModelFileError` naming ``src`` and ``field``."""
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ModelFileError(f"{src}: {field} must be a whole number in {lo}-{hi}, "
                             f"got {_show(value)}")
    return value


def check_number(src: str, field: str, value: Any, lo: float = -math.inf,
                 hi: float = math.inf, *, positive: bool = False,
                 optional: bool = False) -> float | None:
    """``value`` as a float if it is a finite real number in ``lo``..``hi`` (> 0 with
    ``positive``; None allowed with ``optional``), else :class:`ModelFileError`."""
    if value is None and optional:
        return None
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
          and math.isfinite(value) and lo <= value <= hi and (value > 0 or not positive))
    if not ok:
        what = "a positive" if positive else "a finite"
        span = "" if (lo, hi) == (-math.inf, math.inf) else f" in {lo:g}-{hi:g}"
        raise ModelFileError(f"{src}: {field} must be {what} number{span}"
                             f"{' or null' if optional else ''}, got {_show(value)}")
    return float(value)


def check_choice(src: str, field: str, value: Any, choices: tuple[Any, ...]) -> Any:
    """``value`` if it is one of ``choices``, else :class:`ModelFileError`."""
    if isinstance(value, (dict, list)) or value not in choices or \
            (isinstance(value, bool) and not any(c is value for c in choices)):
        raise ModelFileError(f"{src}: {field} must be one of "
                             f"{', '.join(map(repr, choices))}, got {_show(value)}")
    return value


def check_bool(src: str, field: str, value: Any) -> bool:
    """``value`` if it is true or false, else :class:`ModelFileError`."""
    if not isinstance(value, bool):
        raise ModelFileError(f"{src}: {field} must be true or false, got {_show(value)}")
    return value


def _check_dict(src: str, field: str, value: Any, known: tuple[str, ...] | None = None
                ) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ModelFileError(f"{src}: {field} must be an object, got {_show(value)}")
    if known is not None:
        unknown = sorted(set(value) - set(known))
        if unknown:
            raise ModelFileError(f"{src}: {field} has unknown setting {unknown[0]!r}")
    return value


def _literal_options(hint: Any) -> tuple[Any, ...] | None:
    """The values a ``Literal`` (or optional ``Literal``) type hint allows, else None."""
    if get_origin(hint) is Literal:
        return get_args(hint)
    if get_origin(hint) is Union or type(hint).__name__ == "UnionType":
        opts = [_literal_options(a) if a is not type(None) else (None,) for a in get_args(hint)]
        if all(o is not None for o in opts):
            return tuple(v for o in opts for v in o)
    return None


def _check_setting(src: str, field: str, name: str, value: Any, hint: Any) -> None:
    options = _literal_options(hint)
    optional = value is None and type(None) in get_args(hint)
    if options is not None:
        check_choice(src, field, value, options)
    elif optional:
        return
    elif hint is bool:
        check_bool(src, field, value)
    elif hint is int:
        check_whole(src, field, value, *_WHOLE_BOUNDS.get(name, (0, _MAX_WHOLE)))
    elif hint is float or float in get_args(hint):
        check_number(src, field, value, *_NUMBER_BOUNDS.get(name, (-math.inf, math.inf)))


def check_config(src: str, field: str, cls: type, values: Any) -> Any:
    """An instance of the settings dataclass ``cls`` (:class:`FeatureConfig`,
    :class:`HmmConfig`) from ``values``, each field's type and bounds checked first;
    :class:`ModelFileError` names ``field.name`` of the first bad one."""
    assert is_dataclass(cls)
    values = _check_dict(src, field, values, tuple(f.name for f in fields(cls)))
    hints = get_type_hints(cls)
    for name, value in values.items():
        _check_setting(src, f"{field}.{name}", name, value, hints[name])
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise ModelFileError(f"{src}: {field}: {' '.join(str(exc).split())}") from None


def _member_header(src: str, npz: Any, key: str) -> tuple[tuple[int, ...], np.dtype]:
    """Shape and dtype member ``key`` declares, read before the member itself; refused
    when the declared size exceeds the bytes the file stores for it."""
    where = f"{src}: array {key}"
    try:
        info = npz.zip.getinfo(f"{key}.npy")
        with npz.zip.open(info) as fh:
            shape, _, dtype = read_npy_header(fh)
    except KeyError:
        raise ModelFileError(f"{where} is missing") from None
    except _READ_ERRORS as exc:
        raise ModelFileError(f"{where} is unreadable ({type(exc).__name__})") from None
    if dtype.hasobject or math.prod(shape) * dtype.itemsize > info.file_size:
        raise ModelFileError(f"{where} declares shape {tuple(shape)} of {dtype}, more "
                             "than the file holds")
    return tuple(shape), dtype


#: What reading a damaged zip member can raise.
_READ_ERRORS = (zipfile.BadZipFile, zlib.error, ValueError, OSError, EOFError,
                NotImplementedError, RecursionError, OverflowError)


def read_array(src: str, npz: Any, key: str, shape: tuple[int, ...] | None = None, *,
               positive: bool = False, non_negative: bool = False) -> NDArray[np.float64]:
    """Member ``key`` of an open ``.npz`` as float64, checked: present, its declared size
    within the bytes the file stores for it (checked before it is read, so a crafted
    header cannot make it allocate more), numbers, of ``shape`` (if given), finite, and
    ``> 0`` / ``>= 0`` with ``positive`` / ``non_negative``."""
    where = f"{src}: array {key}"
    declared, dtype = _member_header(src, npz, key)
    if dtype.kind not in "fiub":
        raise ModelFileError(f"{where} must hold numbers, got dtype {dtype}")
    if shape is not None and declared != tuple(shape):
        raise ModelFileError(f"{where} has shape {declared}, expected {tuple(shape)}")
    try:
        a = np.asarray(npz[key], dtype=np.float64)
    except _READ_ERRORS as exc:
        raise ModelFileError(f"{where} is unreadable ({type(exc).__name__})") from None
    if not np.isfinite(a).all():
        raise ModelFileError(f"{where} has non-finite values (NaN or infinite)")
    if positive and not (a > 0).all():
        raise ModelFileError(f"{where} must be positive everywhere (variances, scales)")
    if non_negative and not (a >= 0).all():
        raise ModelFileError(f"{where} must not be negative")
    return a


def check_probabilities(src: str, key: str, a: NDArray[np.float64]) -> NDArray[np.float64]:
    """``a`` if every row (last axis) is a probability distribution: values in 0..1 that
    sum to 1 (to 1e-6); else :class:`ModelFileError` naming the array."""
    if not ((a >= 0).all() and (a <= 1).all() and np.allclose(a.sum(axis=-1), 1.0,
                                                               rtol=0, atol=1e-6)):
        raise ModelFileError(f"{src}: array {key} must hold probabilities summing to 1 "
                             "(per row)")
    return a


def _versions() -> dict[str, str]:
    import hmmlearn
    import sklearn
    return {"numpy": np.__version__, "scikit-learn": sklearn.__version__,
            "hmmlearn": hmmlearn.__version__, "python": platform.python_version()}


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    return value


def _classifier_arrays(clf: HmmSignClassifier, arrays: dict[str, NDArray[Any]],
                       prefix: str = "") -> dict[str, Any]:
    """Put one classifier's arrays under ``prefix``; return its header entries."""
    if clf.scaler_ is not None:
        arrays[f"{prefix}scaler.mean"] = clf.scaler_.mean_
        arrays[f"{prefix}scaler.scale"] = clf.scaler_.scale_
        arrays[f"{prefix}scaler.var"] = clf.scaler_.var_
    for c, m in enumerate(clf.models_):
        for name in ("startprob", "transmat", "weights", "means", "covars"):
            arrays[f"{prefix}hmm.{c}.{name}"] = np.asarray(getattr(m, f"{name}_"),
                                                           dtype=np.float64)
    return {"classifier_params": _jsonable(clf.get_params()),
            "n_states": _jsonable(clf.n_states_), "n_features": int(clf.n_features_in_),
            "standardized": clf.scaler_ is not None}


def save_model(path: str | os.PathLike[str],
               recognizer: SignRecognizer | HmmSignClassifier | SkeletonRecognizer, *,
               manifest_hash: str | None = None, extra: dict[str, Any] | None = None) -> Path:
    """Write a fitted recognizer (or bare HMM classifier) to ``path`` atomically.

    Parameters
    ----------
    path : path-like
        Destination; ``.npz`` is the conventional suffix (not added).
    recognizer : SignRecognizer, HmmSignClassifier or SkeletonRecognizer, fitted
    manifest_hash : str, optional
        :meth:`jsl.core.dataset.Dataset.manifest_hash` of the training data.
    extra : dict, optional
        Any JSON-serialisable metadata (seeds, fold, accuracy, ...).

    Returns
    -------
    Path of the written file.
    """
    path = Path(path)
    if isinstance(recognizer, SkeletonRecognizer):
        return _save_skeleton(path, recognizer, manifest_hash=manifest_hash, extra=extra)
    if isinstance(recognizer, SignRecognizer):
        if not hasattr(recognizer, "classifier_"):
            raise ValueError("save_model: the recognizer is not fitted")
        clf = recognizer.classifier_
    elif isinstance(recognizer, HmmSignClassifier):
        if not hasattr(recognizer, "models_"):
            raise ValueError("save_model: the classifier is not fitted")
        clf = recognizer
    else:
        raise TypeError(f"save_model: expected SignRecognizer or HmmSignClassifier, got "
                        f"{type(recognizer).__name__}")
    classes = clf.classes_
    if classes.dtype.kind not in "iuUSb":
        raise ValueError(f"save_model: class labels must be strings or integers, got dtype "
                         f"{classes.dtype}")
    arrays: dict[str, NDArray[Any]] = {}
    main = _classifier_arrays(clf, arrays)
    hand_clf = getattr(recognizer, "hand_classifier_", None)
    hand_info = None if hand_clf is None else _classifier_arrays(hand_clf, arrays, "hand.")
    pca_info = None
    if isinstance(recognizer, SignRecognizer) and recognizer.pca_ is not None:
        pca = recognizer.pca_
        for h, p in enumerate(pca.pcas_):
            arrays[f"pca.{h}.components"] = p.components_
            arrays[f"pca.{h}.mean"] = p.mean_
            arrays[f"pca.{h}.explained_variance"] = p.explained_variance_
        pca_info = {"n_groups": len(pca.pcas_), "n_features_in": int(pca.n_features_in_),
                    "params": _jsonable(pca.get_params())}
    header = {
        "format": MODEL_FORMAT, "format_version": MODEL_FORMAT_VERSION,
        "estimator": type(recognizer).__name__,
        "versions": _versions(),
        "params": _jsonable(recognizer.to_json() if isinstance(recognizer, SignRecognizer)
                            else recognizer.get_params()),
        **main,
        "hand_classifier": hand_info,
        "n_arm_features": int(getattr(recognizer, "n_arm_features_", 0)),
        "classes": _jsonable(classes),
        "classes_kind": classes.dtype.kind,
        "pca": pca_info,
        "manifest_hash": manifest_hash,
        "extra": _jsonable(extra) if extra is not None else None,
    }
    return _write(path, header, arrays)


def _write(path: Path, header: dict[str, Any], arrays: dict[str, NDArray[Any]], *,
           compressed: bool = False) -> Path:
    """The model file: ``arrays`` and the JSON ``header``, written atomically."""
    try:
        arrays["header"] = np.asarray(json.dumps(header, sort_keys=True))
    except TypeError as exc:
        raise ValueError(f"save_model: metadata is not JSON-serialisable ({exc})") from None
    save = np.savez_compressed if compressed else np.savez
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        save(fh, **arrays)          # a file object: no ".npz" is appended to the name
    return path


def _open(path: Path) -> tuple[Any, dict[str, Any]]:
    """The open ``.npz`` and its JSON header, checked: a model file of a version this
    reader knows, whose arrays fit :data:`MAX_ARRAY_BYTES`."""
    src = str(path)
    try:
        npz = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise ModelFileError(f"{src}: no such model file") from None
    except _READ_ERRORS as exc:
        raise ModelFileError(f"{src}: not a readable model file ({type(exc).__name__})") from None
    if not hasattr(npz, "files"):
        raise ModelFileError(f"{src}: not a model file (a single .npy array)")
    try:
        total = sum(i.file_size for i in npz.zip.infolist())
        if total > MAX_ARRAY_BYTES:
            raise ModelFileError(f"{src}: its arrays take {total} bytes, more than a model "
                                 f"file may ({MAX_ARRAY_BYTES})")
        if "header" not in npz.files:
            raise ModelFileError(f"{src}: not a {MODEL_FORMAT} file (no header)")
        shape, dtype = _member_header(src, npz, "header")
        if shape != () or dtype.kind != "U":
            raise ModelFileError(f"{src}: not a {MODEL_FORMAT} file (the header is not text)")
        header = json.loads(str(npz["header"][()]))
    except ModelFileError:
        npz.close()
        raise
    except (*_READ_ERRORS, KeyError) as exc:
        npz.close()
        raise ModelFileError(f"{src}: corrupt model file ({type(exc).__name__})") from None
    if not isinstance(header, dict) or header.get("format") != MODEL_FORMAT:
        npz.close()
        raise ModelFileError(f"{src}: not a {MODEL_FORMAT} file")
    version = header.get("format_version")
    try:
        if isinstance(version, int) and not isinstance(version, bool) \
                and version > MODEL_FORMAT_VERSION:
            raise ModelFileError(f"{src}: model format version {version} is newer than this "
                                 f"reader ({MODEL_FORMAT_VERSION})")
        check_whole(src, "format_version", version, 1, MODEL_FORMAT_VERSION)
        check_choice(src, "estimator", header.get("estimator"), ESTIMATORS)
    except ModelFileError:
        npz.close()
        raise
    return npz, header


def read_model_header(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The JSON header of a model file (versions, settings, classes, manifest hash)."""
    npz, header = _open(Path(path))
    npz.close()
    return header


#: JSON type of the class labels by ``classes_kind``.
_CLASS_TYPES = {"U": str, "i": int, "u": int, "b": bool}


def _classes(src: str, header: dict[str, Any]) -> NDArray[Any]:
    kind = check_choice(src, "classes_kind", header.get("classes_kind"), tuple(_CLASS_TYPES))
    classes = header.get("classes")
    if not isinstance(classes, list) or not 1 <= len(classes) <= MAX_CLASSES:
        raise ModelFileError(f"{src}: classes must be a list of 1-{MAX_CLASSES} labels, got "
                             f"{_show(classes)}")
    want = _CLASS_TYPES[kind]
    for c in classes:
        if not isinstance(c, want) or (want is int and (isinstance(c, bool)
                                                        or not -2**63 <= c < 2**63)):
            raise ModelFileError(f"{src}: classes of kind {kind!r} must be "
                                 f"{want.__name__} labels, got {_show(c)}")
    if len(set(classes)) != len(classes):
        raise ModelFileError(f"{src}: classes are not unique")
    if kind in "iu":
        return np.asarray(classes, dtype=np.int64)
    return np.asarray(classes, dtype=bool if kind == "b" else None)


def _classifier_params(src: str, field: str, params: Any, n_features: int) -> dict[str, Any]:
    """The ``classifier_params`` of one stream, every value's type and range checked."""
    known = tuple(HmmSignClassifier().get_params())
    params = _check_dict(src, field, params, known)
    hints = get_type_hints(HmmConfig)
    for name, value in params.items():
        where = f"{field}.{name}"
        if name in hints:
            _check_setting(src, where, name, value, hints[name])
        elif name == "covar_scale":
            values = value if isinstance(value, list) else [value]
            if isinstance(value, list) and len(value) != n_features:
                raise ModelFileError(f"{src}: {where} has {len(value)} values for "
                                     f"{n_features} features")
            for v in values:
                check_number(src, where, v, positive=True)
        elif name == "random_state":
            if value is not None:
                check_whole(src, where, value, 0, 2**32 - 1)
        elif name == "engine":
            check_choice(src, where, value, ("numpy", "hmmlearn"))
        elif name == "classes" and value is not None and not isinstance(value, list):
            raise ModelFileError(f"{src}: {where} must be a list or null, got {_show(value)}")
    return params


def _build_classifier(src: str, npz: Any, info: Any, classes: NDArray[Any],
                      prefix: str = "", field: str = "") -> HmmSignClassifier:
    """One classifier from its header entries (``info``, named ``field`` + name in
    messages) and its arrays under ``prefix``, every entry and array checked."""
    from sklearn.preprocessing import StandardScaler

    info = _check_dict(src, field.rstrip(".") or "header", info)
    d = check_whole(src, f"{field}n_features", info.get("n_features"), 1, MAX_FEATURES)
    params = _classifier_params(src, f"{field}classifier_params",
                                info.get("classifier_params"), d)
    n_states = info.get("n_states")
    if not isinstance(n_states, list) or len(n_states) != len(classes):
        raise ModelFileError(f"{src}: {field}n_states must list one state count per class "
                             f"({len(classes)}), got {_show(n_states)}")
    for k in n_states:
        check_whole(src, f"{field}n_states", k, 1, MAX_STATES)
    clf = HmmSignClassifier(**params)
    try:
        clf._check_params()
    except (TypeError, ValueError) as exc:
        raise ModelFileError(f"{src}: {field}classifier_params: {exc}") from None
    clf.n_features_in_ = d
    if check_bool(src, f"{field}standardized", info.get("standardized")):
        sc = StandardScaler()
        sc.mean_ = read_array(src, npz, f"{prefix}scaler.mean", (d,))
        sc.scale_ = read_array(src, npz, f"{prefix}scaler.scale", (d,), positive=True)
        sc.var_ = read_array(src, npz, f"{prefix}scaler.var", (d,), non_negative=True)
        sc.n_features_in_ = d
        sc.n_samples_seen_ = 0
        clf.scaler_ = sc
    else:
        clf.scaler_ = None
    m_mix = clf.n_mix
    models = []
    for c, k in enumerate(n_states):
        m = clf.make_model(k)
        key = f"{prefix}hmm.{c}."
        m.startprob_ = check_probabilities(src, key + "startprob",
                                           read_array(src, npz, key + "startprob", (k,)))
        m.transmat_ = check_probabilities(src, key + "transmat",
                                          read_array(src, npz, key + "transmat", (k, k)))
        m.weights_ = check_probabilities(src, key + "weights",
                                         read_array(src, npz, key + "weights", (k, m_mix)))
        m.means_ = read_array(src, npz, key + "means", (k, m_mix, d))
        covars = (k, m_mix, d) if clf.covariance_type == "diag" else (k, m_mix)
        m.covars_ = read_array(src, npz, key + "covars", covars, positive=True)
        m.n_features = d
        m._check()     # hmmlearn's own shape and sum checks (ValueError)
        models.append(m)
    clf.models_ = models
    clf.classes_ = classes
    clf.n_states_ = np.array(n_states, dtype=int)
    clf.fit_history_ = []
    clf.fit_report_ = []
    return clf


def _recognizer(src: str, params: Any) -> SignRecognizer:
    """The (unfitted) recognizer of a version 3 ``params`` object, every setting checked."""
    known = tuple(SignRecognizer().get_params())
    p = dict(_check_dict(src, "params", params, known))
    p["features"] = check_config(src, "params.features", FeatureConfig, p.get("features"))
    p["hmm"] = check_config(src, "params.hmm", HmmConfig, p.get("hmm"))
    if "subset" in p:
        check_choice(src, "params.subset", p["subset"], SUBSETS)
    if "n_pca" in p:
        check_whole(src, "params.n_pca", p["n_pca"], *_WHOLE_BOUNDS["n_pca"])
    if "pca_shared" in p:
        check_bool(src, "params.pca_shared", p["pca_shared"])
    if "arm_weight" in p:
        check_number(src, "params.arm_weight", p["arm_weight"], 0.0, optional=True)
    for name in ("arm_covar_scale", "hand_covar_scale"):
        if name in p:
            check_number(src, f"params.{name}", p[name], positive=True)
    if p.get("random_state") is not None:
        check_whole(src, "params.random_state", p["random_state"], 0, 2**32 - 1)
    factors = p.get("farther_factors", [])        # files written before the option: none
    if not isinstance(factors, list):
        raise ModelFileError(f"{src}: params.farther_factors must be a list, got "
                             f"{type(factors).__name__}")
    for i, k in enumerate(factors):
        check_number(src, f"params.farther_factors[{i}]", k, 1.0)
    p["farther_factors"] = tuple(float(k) for k in factors)
    rec = SignRecognizer(**p)
    try:
        rec._validate_params()
    except (TypeError, ValueError) as exc:
        raise ModelFileError(f"{src}: params: {' '.join(str(exc).split())}") from None
    return rec


def _stream_sizes(rec: SignRecognizer) -> tuple[int, int]:
    """(arm, hand) columns of the per-frame vector that ``rec``'s settings give."""
    f = rec.features
    if f.method == "conventional":
        arm = n_conventional_features("arm", centroid_velocity=f.centroid_velocity)
        hand = n_conventional_features("hand")
    else:
        arm = n_proposed_features("arm", arm_variant=f.arm_variant,
                                  hand_position=f.hand_position)
        hand = len(HANDS) * rec.n_pca
    return {"both": (arm, hand), "arm": (arm, 0), "hand": (0, hand)}[rec.subset]


def _check_streams(src: str, rec: SignRecognizer, header: dict[str, Any]) -> None:
    """The stored HMM streams have the dimensions the recognizer's settings give."""
    arm, hand = _stream_sizes(rec)
    n_arm = check_whole(src, "n_arm_features", header.get("n_arm_features", 0), 0, MAX_FEATURES)
    if n_arm != arm:
        raise ModelFileError(f"{src}: n_arm_features is {n_arm}, but params (features, "
                             f"subset) give {arm} arm features")
    two = rec._two_streams()
    if two != (header.get("hand_classifier") is not None):
        raise ModelFileError(f"{src}: hand_classifier must be {'an object' if two else 'null'}"
                             f" with params.arm_weight {rec.arm_weight} and params.subset "
                             f"{rec.subset!r}")
    streams = [("n_features", header, arm if two else arm + hand)]
    if two:
        streams.append(("hand_classifier.n_features", header["hand_classifier"], hand))
    for field, info, want in streams:
        got = info.get("n_features") if isinstance(info, dict) else None
        if got != want:
            raise ModelFileError(f"{src}: {field} is {_show(got)}, but params (features, "
                                 f"subset, n_pca) give {want} features per frame")
    needs_pca = rec.method == "proposed" and rec._uses_hand()
    if needs_pca != (header.get("pca") is not None):
        raise ModelFileError(f"{src}: pca must be {'an object' if needs_pca else 'null'} with "
                             f"params.features.method {rec.method!r} and params.subset "
                             f"{rec.subset!r}")


def _hand_pca(src: str, npz: Any, info: Any, rec: SignRecognizer) -> HandPCA:
    """The hand PCA of the header's ``pca`` entry and its arrays, checked against ``rec``."""
    from sklearn.decomposition import PCA

    info = _check_dict(src, "pca", info)
    params = _check_dict(src, "pca.params", info.get("params"),
                         ("n_components", "n_hands", "shared", "method"))
    want = {"n_components": rec.n_pca, "n_hands": len(HANDS), "shared": rec.pca_shared,
            "method": rec.reduction}
    for name, value in want.items():
        got = params.get(name, HandPCA().get_params()[name])
        if got != value or isinstance(got, bool) != isinstance(value, bool):
            raise ModelFileError(f"{src}: pca.params.{name} is {_show(got)}, but params "
                                 f"give {value!r}")
    f = rec.features
    per_hand = n_descriptor_features(f.n_blocks, f.descriptor, f.n_bins)
    n_groups = 1 if rec.pca_shared else len(HANDS)
    for name, value in (("n_groups", n_groups), ("n_features_in", len(HANDS) * per_hand)):
        if info.get(name) != value or isinstance(info.get(name), bool):
            raise ModelFileError(f"{src}: pca.{name} is {_show(info.get(name))}, expected "
                                 f"{value}")
    pca = HandPCA(**params)
    pca.n_features_in_ = len(HANDS) * per_hand
    pca.pcas_ = []
    for h in range(n_groups):
        key = f"pca.{h}."
        shape, _ = _member_header(src, npz, key + "components")
        if len(shape) != 2 or not 1 <= shape[0] <= rec.n_pca or shape[1] != per_hand:
            raise ModelFileError(f"{src}: array {key}components has shape {shape}, expected "
                                 f"(1-{rec.n_pca}, {per_hand})")
        p = PCA(n_components=shape[0])
        p.components_ = read_array(src, npz, key + "components", shape)
        p.mean_ = read_array(src, npz, key + "mean", (per_hand,))
        p.explained_variance_ = read_array(src, npz, key + "explained_variance", shape[:1],
                                           non_negative=True)
        p.n_components_ = shape[0]
        p.n_features_in_ = per_hand
        p.whiten = False
        pca.pcas_.append(p)
    return pca


def load_model(path: str | os.PathLike[str]
               ) -> SignRecognizer | HmmSignClassifier | SkeletonRecognizer:
    """Read a model written by :func:`save_model` (never unpickles).

    Returns the same estimator type that was saved, fitted, giving the same
    ``decision_function``; the header is attached as ``model_header_``. Every header
    entry and array is checked first (see the module's notes).

    Raises
    ------
    ModelFileError
        For a missing, truncated, foreign, newer-format or inconsistent file; the one-line
        message names the file and the field.
    """
    path = Path(path)
    src = str(path)
    npz, header = _open(path)
    try:
        with npz:
            classes = _classes(src, header)
            if header["estimator"] == "SkeletonRecognizer":
                return _load_skeleton(src, npz, header, classes)
            if header["estimator"] == "HmmSignClassifier":
                clf = _build_classifier(src, npz, header, classes)
                clf.model_header_ = header
                return clf
            params = header.get("params")
            if header["format_version"] < 3:
                try:
                    params = convert_flat_params(_check_dict(src, "params", params))
                except (TypeError, ValueError) as exc:
                    raise ModelFileError(f"{src}: params: {exc}") from None
            rec = _recognizer(src, params)
            _check_streams(src, rec, header)
            clf = _build_classifier(src, npz, header, classes)
            rec.classifier_ = clf
            hand = header.get("hand_classifier")
            rec.hand_classifier_ = (None if hand is None
                                    else _build_classifier(src, npz, hand, classes, "hand.",
                                                           "hand_classifier."))
            rec.classes_ = clf.classes_
            rec.n_features_ = clf.n_features_in_ + (0 if hand is None else int(hand["n_features"]))
            rec.n_arm_features_ = int(header.get("n_arm_features", 0))
            info = header.get("pca")
            rec.pca_ = None if info is None else _hand_pca(src, npz, info, rec)
            rec.model_header_ = header
            return rec
    except ModelFileError:
        raise
    except (*_READ_ERRORS, TypeError, KeyError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ModelFileError(f"{path}: corrupt or inconsistent model file ({msg})") from None


# ---------------------------------------------------------------------------- skeleton

def _save_skeleton(path: Path, recognizer: SkeletonRecognizer, *, manifest_hash: str | None,
                   extra: dict[str, Any] | None) -> Path:
    """:func:`save_model` for a :class:`SkeletonRecognizer`: the forest's node arrays
    (``forest.*``, :class:`~jsl.recognizer.forest.ArrayForest`) or the HMMs (``hmm.*``, as
    for the sign recognizer), compressed."""
    from .forest import ArrayForest

    if not hasattr(recognizer, "classifier_"):
        raise ValueError("save_model: the recognizer is not fitted")
    classes = recognizer.classes_
    if classes.dtype.kind not in "iuUSb":
        raise ValueError(f"save_model: class labels must be strings or integers, got dtype "
                         f"{classes.dtype}")
    arrays: dict[str, NDArray[Any]] = {}
    clf = recognizer.classifier_
    if isinstance(clf, HmmSignClassifier):
        classifier = _classifier_arrays(clf, arrays)
    else:
        forest = clf if isinstance(clf, ArrayForest) else ArrayForest.from_sklearn(clf)
        arrays.update({f"forest.{k}": v for k, v in forest.to_arrays().items()})
        classifier = {"n_pooled_features": forest.n_features}
    header = {
        "format": MODEL_FORMAT, "format_version": MODEL_FORMAT_VERSION,
        "estimator": "SkeletonRecognizer", "versions": _versions(),
        "params": _jsonable(recognizer.get_params()),
        "feature_config": recognizer.feature_config().to_dict(),
        "n_features": int(recognizer.n_features_), **classifier,
        "classes": _jsonable(classes), "classes_kind": classes.dtype.kind,
        "manifest_hash": manifest_hash,
        "extra": _jsonable(extra) if extra is not None else None,
    }
    return _write(path, header, arrays, compressed=True)


def _load_skeleton(src: str, npz: Any, header: dict[str, Any], classes: NDArray[Any]
                   ) -> SkeletonRecognizer:
    """:func:`load_model` for a :class:`SkeletonRecognizer` file; ``ValueError`` (turned into
    a :class:`ModelFileError` naming the file) when its arrays do not fit its header."""
    from .forest import FOREST_ARRAYS, ArrayForest

    params = dict(_check_dict(src, "params", header.get("params"),
                              tuple(SkeletonRecognizer().get_params())))
    # Forests fitted before max_features was a setting drew sqrt(D) values per split.
    params.setdefault("max_features", "sqrt")
    mf = params["max_features"]
    if not (mf in ("sqrt", "log2") or (isinstance(mf, float) and 0.0 < mf <= 1.0)
            or (isinstance(mf, int) and not isinstance(mf, bool) and mf >= 1)):
        raise ModelFileError(f"{src}: params.max_features must be 'sqrt', 'log2', a share "
                             f"in (0, 1] or a count, got {_show(mf)}")
    if "mirror_log_ratio" in params:        # absent from files written before it existed
        params["mirror_log_ratio"] = check_number(src, "params.mirror_log_ratio",
                                                  params["mirror_log_ratio"], 0.0, 20.0,
                                                  optional=True)
    rec = SkeletonRecognizer(**params)
    d = check_whole(src, "n_features", header.get("n_features"), 1, MAX_FEATURES)
    if d != rec.feature_config().n_features:
        raise ValueError(f"n_features {d} does not match the feature settings "
                         f"({rec.feature_config().n_features})")
    if rec.classifier == "hmm":
        clf = _build_classifier(src, npz, header, classes)
        if clf.n_features_in_ != d:
            raise ValueError(f"the HMMs read {clf.n_features_in_} features, not {d}")
    else:
        n_pooled = rec.n_pooled_features(d)
        if int(header["n_pooled_features"]) != n_pooled:
            raise ValueError(f"n_pooled_features {header['n_pooled_features']} does not match "
                             f"the pooling settings ({n_pooled})")
        for k in FOREST_ARRAYS:           # declared sizes checked before anything is read
            _member_header(src, npz, f"forest.{k}")
        clf = ArrayForest.from_arrays({k: npz[f"forest.{k}"] for k in FOREST_ARRAYS},
                                      n_pooled, len(classes))
    rec.classifier_ = clf
    rec.classes_ = classes
    rec.n_features_ = d
    rec.model_header_ = header
    return rec
