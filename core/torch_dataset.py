"""A map-style view of a dataset directory for deep-learning data loaders.

:class:`SequenceDataset` has ``__len__`` and ``__getitem__`` and nothing else a
``torch.utils.data.DataLoader`` needs, so it works with PyTorch (or any loader that
indexes a sequence) without this package depending on torch. Item ``i`` is
``(sample, label)``: ``sample`` a dict of numpy arrays of one recording, ``label``
the index of its sign in :attr:`SequenceDataset.classes`. Recordings have different
lengths; :func:`pad_collate` batches them by zero-padding the time axis (or give
``batch_size=None`` to the loader, or a ``transform`` that resamples to a fixed length).

Example::

    from torch.utils.data import DataLoader
    from jsl.core.torch_dataset import SequenceDataset, pad_collate

    train = SequenceDataset("data", subjects=["aiko", "ken", "haruto"], with_depth=False)
    loader = DataLoader(train, batch_size=8, shuffle=True, collate_fn=pad_collate)
    for batch, labels in loader:
        batch["skeleton_m"]            # (B, T_max, 20, 3) float32, zero after batch["n_frames"]
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .dataset import Dataset, DatasetError

__all__ = ["SequenceDataset", "pad_collate"]

#: Arrays of a sample, in this order; the depth ones only with ``with_depth``.
SAMPLE_KEYS = ("skeleton_m", "tracking_state", "depth_mm", "user_mask")


def _listed(values: Any) -> list[Any] | None:
    if values is None:
        return None
    if isinstance(values, (str, bytes, int, float)):
        return [values]
    return list(values)


class SequenceDataset:
    """The isolated-sign recordings of a dataset directory, indexable by position.

    Parameters
    ----------
    root : a dataset directory (:mod:`jsl.core.dataset`) or an open :class:`Dataset`.
    subjects, distances_mm, signs : keep only rows with one of these values (a single
        value or a list; None keeps all). Distances compare as floats.
    with_depth : include ``depth_mm`` (T, H, W) uint16 and ``user_mask`` (T, H, W) bool
        (False reads only the skeleton: much faster).
    transform : called on each ``sample`` dict; its result is returned in its place.
    classes : the label order (default: the sorted signs of the whole dataset, before
        selection, so that subsets of one dataset agree on the labels).

    Items are ``(sample, label)`` with ``sample`` = ``{"skeleton_m": (T, 20, 3)
    float32, "tracking_state": (T, 20) uint8, ["depth_mm", "user_mask"],
    "n_frames": int}`` (:mod:`jsl.core.recording` for the conventions) and ``label``
    an int. :meth:`row` gives the manifest row (subject, distance, ...) of an item.
    Raises :class:`DatasetError` for a sentence dataset (continuous signing has no
    single label per recording) or a selection that keeps nothing.
    """

    def __init__(self, root: str | os.PathLike[str] | Dataset, *,
                 subjects: Iterable[str] | str | None = None,
                 distances_mm: Iterable[float] | float | None = None,
                 signs: Iterable[str] | str | None = None, with_depth: bool = True,
                 transform: Callable[[dict[str, Any]], Any] | None = None,
                 classes: Sequence[str] | None = None) -> None:
        data = root if isinstance(root, Dataset) else Dataset.open(root)
        if any(r.get("kind") == "sentence" for r in data.rows):
            raise DatasetError(f"{data.root}: holds sentences (continuous signing); a "
                               "SequenceDataset needs one sign per recording")
        self.classes: tuple[str, ...] = (tuple(classes) if classes is not None
                                         else tuple(sorted({str(r["sign"]) for r in data})))
        self.class_index = {name: i for i, name in enumerate(self.classes)}
        criteria: dict[str, Any] = {}
        if (s := _listed(subjects)) is not None:
            criteria["subject"] = [str(v) for v in s]
        if (g := _listed(signs)) is not None:
            criteria["sign"] = [str(v) for v in g]
        selected = data.select(**criteria)
        if (d := _listed(distances_mm)) is not None:
            want = {float(v) for v in d}
            rows = tuple(r for r in selected.rows
                         if r.get("distance_mm") is not None and float(r["distance_mm"]) in want)
            selected = Dataset(selected.root, rows, selected.generator, selected.config)
        unknown = sorted({str(r["sign"]) for r in selected} - set(self.classes))
        if unknown:
            raise DatasetError(f"{data.root}: sign {unknown[0]!r} is not in the given classes")
        if not len(selected):
            raise DatasetError(f"{data.root}: no recordings match the selection {criteria}"
                               + (f" and distances {sorted(want)}" if d is not None else ""))
        self.dataset = selected
        self.with_depth = with_depth
        self.transform = transform

    def __len__(self) -> int:
        return len(self.dataset)

    def row(self, index: int) -> dict[str, Any]:
        """The manifest row of item ``index``."""
        return self.dataset.rows[index]

    def __getitem__(self, index: int) -> tuple[Any, int]:
        if not isinstance(index, (int, np.integer)):
            raise TypeError(f"index must be an integer, got {type(index).__name__}")
        n = len(self)
        if not -n <= index < n:
            raise IndexError(f"index {index} out of range for {n} recordings")
        row = self.dataset.rows[int(index)]
        rec = self.dataset.load(row, with_depth=self.with_depth)
        sample: dict[str, Any] = {"skeleton_m": np.asarray(rec.skeleton_m, np.float32),
                                  "tracking_state": np.asarray(rec.tracking_state, np.uint8),
                                  "n_frames": rec.n_frames}
        if self.with_depth:
            if rec.depth_mm is None:
                raise DatasetError(f"{rec.source}: has no depth frames (use with_depth=False)")
            sample["depth_mm"] = rec.depth_mm
            if rec.user_mask is not None:
                sample["user_mask"] = rec.user_mask
        label = self.class_index[str(row["sign"])]
        return (sample if self.transform is None else self.transform(sample)), label


def pad_collate(batch: Sequence[tuple[dict[str, Any], int]]
                ) -> tuple[dict[str, NDArray[Any]], NDArray[np.int64]]:
    """Stack ``(sample, label)`` items into one batch, zero-padding the time axis.

    Returns ``(arrays, labels)``: each array key of the samples stacked to
    (B, T_max, ...), ``arrays["n_frames"]`` the true lengths (B,), ``labels`` (B,).
    Pass it as a data loader's ``collate_fn``; the result is numpy (``torch.from_numpy``
    turns an array into a tensor without a copy).
    """
    if not batch:
        raise ValueError("cannot collate an empty batch")
    samples = [s for s, _ in batch]
    lengths = np.array([int(s["n_frames"]) for s in samples], np.int64)
    t_max = int(lengths.max())
    out: dict[str, NDArray[Any]] = {"n_frames": lengths}
    for key in samples[0]:
        if key == "n_frames":
            continue
        first = np.asarray(samples[0][key])
        stacked = np.zeros((len(samples), t_max, *first.shape[1:]), first.dtype)
        for b, s in enumerate(samples):
            a = np.asarray(s[key])
            if a.shape[1:] != first.shape[1:]:
                raise ValueError(f"cannot collate {key!r}: shapes {first.shape} and {a.shape}")
            stacked[b, :len(a)] = a
        out[key] = stacked
    return out, np.array([lab for _, lab in batch], np.int64)
