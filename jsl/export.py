"""A dataset in the formats other tools read: pyskl, COCO keypoints, 16-bit PNG captures.

:func:`export_dataset` writes one of

``pyskl``
    The annotation files of pyskl / mmaction2 skeleton action recognition: a pickle of
    ``{"split": {name: [frame_dir, ...]}, "annotations": [{"frame_dir", "label",
    "total_frames", "img_shape", "original_shape", "keypoint", ...}]}``.
    ``jsl_3d.pkl``: ``keypoint`` (M=1, T, V=20, C=3) float32, the Kinect skeleton in
    metres (:mod:`jsl.core.recording`'s axes), as pyskl's NTU-RGB+D 3D annotations.
    ``jsl_2d.pkl`` (datasets with intrinsics): ``keypoint`` (1, T, 20, 2) in depth-image
    pixels and ``keypoint_score`` (1, T, 20) = 1.0 tracked, 0.5 inferred, 0 not tracked,
    as pyskl's 2D (HRNet) annotations. Splits: ``loso_<subject>_train`` /
    ``loso_<subject>_val`` (leave one subject out; with two subjects or more),
    ``distance_<mm>mm`` (every
    recording at one distance: the paper's Case 2 trains on one, tests on the others)
    and ``all``. ``label_map.txt`` names the labels (line i = label i);
    ``layout.json`` the joints and bones for a custom pyskl graph layout.
``coco``
    ``annotations/person_keypoints.json`` in the COCO keypoint format (``images``,
    ``annotations``, ``categories``) with one person per depth frame, the 20 joints as
    ``keypoints`` ``[u, v, visibility, ...]`` in depth pixels (pixel index = pixel
    centre, COCO's convention; visibility 2 tracked, 1 inferred, 0 not tracked or
    outside the image, then u = v = 0), ``bbox`` and ``area`` and an uncompressed RLE
    ``segmentation`` from the user mask; the depth frames as 16-bit PNGs (mm) under
    ``images/<recording>/<frame>.png``.
``png16``
    One capture folder per recording (:mod:`jsl.core.readers.capture`: 16-bit depth
    PNGs in mm, 8-bit mask PNGs, ``skeleton.csv``, ``recording.json``), which
    ``jsl import --format capture`` reads back into the same arrays.

Output goes to a new (or empty) folder, written beside it and renamed into place.
"""

from __future__ import annotations

import json
import os
import pickle
import re
from dataclasses import replace
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jsl.core.atomic import atomic_dir
from jsl.core.dataset import Dataset
from jsl.core.readers.capture import write_capture
from jsl.core.recording import BONES, JOINTS, Recording

__all__ = ["FORMATS", "ExportError", "export_dataset", "coco_rle"]

FORMATS = ("pyskl", "coco", "png16")
#: keypoint_score / COCO visibility per tracking state (not tracked, inferred, tracked).
_SCORE = np.array([0.0, 0.5, 1.0], np.float32)
_VISIBILITY = np.array([0, 1, 2], np.int64)


class ExportError(ValueError):
    """A dataset cannot be exported as asked; the message names the path and the problem."""


def export_dataset(dataset: str | os.PathLike[str], out_dir: str | os.PathLike[str], *,
                   format: str, progress: Callable[[int, int], None] | None = None) -> Path:
    """Write the dataset directory ``dataset`` to the new folder ``out_dir`` as ``format``.

    Parameters
    ----------
    format : ``"pyskl"`` | ``"coco"`` | ``"png16"`` (see the module docstring).
    progress : called with (recordings done, total) after each recording.

    Raises :class:`ExportError` for an unknown format, an ``out_dir`` that exists and is
    not empty, a sentence dataset for pyskl (one label per sample) or a dataset without
    depth frames for coco and png16; :class:`jsl.core.dataset.DatasetError` /
    :class:`jsl.core.recording.RecordingError` for a bad dataset. Nothing is left
    half-written.
    """
    if format not in FORMATS:
        raise ExportError(f"unknown export format {format!r}; formats: {', '.join(FORMATS)}")
    data = Dataset.open(dataset)
    if not len(data):
        raise ExportError(f"{data.root}: the dataset has no recordings")
    if format == "pyskl" and any(r.get("kind") == "sentence" for r in data.rows):
        raise ExportError(f"{data.root}: holds sentences (continuous signing); pyskl needs "
                          "one label per sample (export coco or png16 instead)")
    bare = [r for r in data.rows if r.get("has_depth") is False]
    if format in ("coco", "png16") and bare:
        raise ExportError(f"{data.path(bare[0])}: has no depth frames; {format} exports them "
                          "(pyskl exports skeletons alone)")
    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ExportError(f"{out}: already exists; choose a new or empty output folder")
    names = _sample_names(data)
    writer = {"pyskl": _write_pyskl, "coco": _write_coco, "png16": _write_png16}[format]
    with atomic_dir(out, tag="exporting") as tmp:
        writer(data, names, tmp, progress)
    return out


# ---------------------------------------------------------------------------- shared

def _sample_names(data: Dataset) -> list[str]:
    """One unique, file-system safe name per row: the sequence file's stem."""
    names: list[str] = []
    seen: set[str] = set()
    for i, row in enumerate(data.rows):
        name = re.sub(r"[^A-Za-z0-9._-]+", "-", Path(row["file"]).stem).strip("-.") or "rec"
        if name in seen:
            name = f"{i:05d}_{name}"
        seen.add(name)
        names.append(name)
    return names


def _recordings(data: Dataset, *, with_depth: bool, need_depth: bool, format: str,
                progress: Callable[[int, int], None] | None):
    for i, row in enumerate(data.rows):
        rec = data.load(row, with_depth=with_depth)
        if need_depth and (rec.depth_mm is None or rec.intrinsics is None):
            raise ExportError(f"{rec.source}: has no depth frames; {format} exports them "
                              "(pyskl exports skeletons alone)")
        yield i, row, rec
        if progress is not None:
            progress(i + 1, len(data))


def _pixels(rec: Recording) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """Joints in depth pixels (T, 20, 2) and whether each is a usable keypoint (T, 20):
    tracked or inferred, in front of the sensor and inside the image."""
    assert rec.intrinsics is not None
    px = rec.intrinsics.project(rec.skeleton_m)
    w, h = rec.intrinsics.width, rec.intrinsics.height
    inside = (np.isfinite(px).all(-1) & (px[..., 0] >= -0.5) & (px[..., 0] <= w - 0.5)
              & (px[..., 1] >= -0.5) & (px[..., 1] <= h - 0.5))
    ok = inside & (rec.tracking_state > 0)
    return np.where(ok[..., None], px, 0.0).astype(np.float32), ok


# ---------------------------------------------------------------------------- pyskl

def _write_pyskl(data: Dataset, names: list[str], out: Path,
                 progress: Callable[[int, int], None] | None) -> None:
    classes = sorted({str(r["sign"]) for r in data.rows})
    label = {c: i for i, c in enumerate(classes)}
    ann3d: list[dict[str, Any]] = []
    ann2d: list[dict[str, Any]] = []
    for i, row, rec in _recordings(data, with_depth=False, need_depth=False, format="pyskl",
                                   progress=progress):
        base: dict[str, Any] = {"frame_dir": names[i], "label": label[str(row["sign"])],
                                "total_frames": rec.n_frames}
        if rec.intrinsics is not None:
            shape = (rec.intrinsics.height, rec.intrinsics.width)
            base.update(img_shape=shape, original_shape=shape)
        ann3d.append({**base, "keypoint": np.asarray(rec.skeleton_m, np.float32)[None]})
        if rec.intrinsics is not None:
            px, ok = _pixels(rec)
            score = np.where(ok, _SCORE[rec.tracking_state], 0.0).astype(np.float32)
            ann2d.append({**base, "keypoint": px[None], "keypoint_score": score[None]})
    split = _splits(data, names)
    with open(out / "jsl_3d.pkl", "wb") as f:
        pickle.dump({"split": split, "annotations": ann3d}, f, protocol=4)
    if len(ann2d) == len(ann3d):
        with open(out / "jsl_2d.pkl", "wb") as f:
            pickle.dump({"split": split, "annotations": ann2d}, f, protocol=4)
    (out / "label_map.txt").write_text("".join(f"{c}\n" for c in classes), encoding="utf-8")
    layout = {"joints": list(JOINTS), "bones": [list(b) for b in BONES], "center": 0,
              "keypoint_3d": "metres; x towards the subject's right, y up, z away from the "
                             "sensor (Kinect SDK skeleton space)",
              "keypoint_2d": "depth-image pixels (u, v), mirrored like the Kinect SDK's "
                             "depth stream; pixel index = pixel centre",
              "classes": classes}
    (out / "layout.json").write_text(json.dumps(layout, indent=1) + "\n", encoding="utf-8")


def _splits(data: Dataset, names: list[str]) -> dict[str, list[str]]:
    split: dict[str, list[str]] = {"all": list(names)}
    subjects = sorted({str(r["subject"]) for r in data.rows if r.get("subject") is not None})
    for s in subjects if len(subjects) > 1 else ():
        split[f"loso_{s}_train"] = [n for n, r in zip(names, data.rows)
                                    if r.get("subject") is not None and str(r["subject"]) != s]
        split[f"loso_{s}_val"] = [n for n, r in zip(names, data.rows)
                                  if r.get("subject") is not None and str(r["subject"]) == s]
    distances = sorted({float(r["distance_mm"]) for r in data.rows
                        if r.get("distance_mm") is not None})
    for d in distances:
        split[f"distance_{d:g}mm"] = [n for n, r in zip(names, data.rows)
                                      if r.get("distance_mm") is not None
                                      and float(r["distance_mm"]) == d]
    return split


# ---------------------------------------------------------------------------- coco

def coco_rle(mask: NDArray[np.bool_]) -> dict[str, Any]:
    """A binary mask (H, W) as COCO's uncompressed RLE: ``{"counts": [...], "size": [H, W]}``
    (run lengths of the column-major pixels, starting with a run of zeros)."""
    flat = np.asarray(mask, bool).ravel(order="F")
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate([[0], change, [flat.size]])
    counts = np.diff(bounds).tolist()
    if flat.size and flat[0]:
        counts = [0] + counts
    return {"counts": counts, "size": [int(mask.shape[0]), int(mask.shape[1])]}


def _frame_signs(row: dict[str, Any], n_frames: int) -> list[str | None]:
    """The sign of each frame: the row's, or for a sentence the segment it falls in."""
    if row.get("kind") != "sentence":
        return [str(row["sign"])] * n_frames
    signs: list[str | None] = [None] * n_frames
    for seg in row.get("segments", []):
        if seg.get("kind") == "sign":
            for k in range(max(0, int(seg["start_frame"])),
                           min(n_frames, int(seg["end_frame"]) + 1)):
                signs[k] = str(seg["sign"])
    return signs


def _write_depth_png(path: Path, depth_mm: NDArray[np.uint16]) -> None:
    import cv2
    if not cv2.imwrite(str(path), np.ascontiguousarray(depth_mm, np.uint16),
                       [cv2.IMWRITE_PNG_COMPRESSION, 1]):
        raise OSError(f"{path}: cannot write PNG")


def _write_coco(data: Dataset, names: list[str], out: Path,
                progress: Callable[[int, int], None] | None) -> None:
    images: list[dict[str, Any]] = []
    annotations: list[dict[str, Any]] = []
    for i, row, rec in _recordings(data, with_depth=True, need_depth=True, format="coco",
                                   progress=progress):
        assert rec.depth_mm is not None and rec.intrinsics is not None
        folder = out / "images" / names[i]
        folder.mkdir(parents=True)
        px, ok = _pixels(rec)
        vis = np.where(ok, _VISIBILITY[rec.tracking_state], 0)
        signs = _frame_signs(row, rec.n_frames)
        for k in range(rec.n_frames):
            _write_depth_png(folder / f"{k:06d}.png", rec.depth_mm[k])
            image_id = len(images) + 1
            images.append({"id": image_id, "file_name": f"{names[i]}/{k:06d}.png",
                           "width": rec.intrinsics.width, "height": rec.intrinsics.height,
                           "sequence": names[i], "frame_index": k, "sign": signs[k],
                           "subject": row.get("subject"), "distance_mm": row.get("distance_mm"),
                           "depth_units": "mm"})
            kp = np.column_stack([np.round(px[k], 2), vis[k]]).ravel().tolist()
            ann: dict[str, Any] = {"id": len(annotations) + 1, "image_id": image_id,
                                   "category_id": 1, "iscrowd": 0, "keypoints": kp,
                                   "num_keypoints": int(ok[k].sum())}
            mask = None if rec.user_mask is None else rec.user_mask[k]
            if mask is not None and mask.any():
                rows_, cols = np.nonzero(mask)
                ann["bbox"] = [int(cols.min()), int(rows_.min()), int(cols.max() - cols.min() + 1),
                               int(rows_.max() - rows_.min() + 1)]
                ann["area"] = int(mask.sum())
                ann["segmentation"] = coco_rle(mask)
            elif ok[k].any():
                u, v = px[k][ok[k]].T
                x0, y0 = float(np.floor(u.min() + 0.5)), float(np.floor(v.min() + 0.5))
                w = float(np.floor(u.max() + 0.5)) - x0 + 1
                h = float(np.floor(v.max() + 0.5)) - y0 + 1
                ann["bbox"], ann["area"] = [x0, y0, w, h], w * h
            else:
                continue                   # nothing of the person in this frame
            annotations.append(ann)
    category = {"id": 1, "name": "person", "supercategory": "person",
                "keypoints": list(JOINTS), "skeleton": [[a + 1, b + 1] for a, b in BONES]}
    doc = {"info": {"description": "jsl-depth dataset exported from " + data.root.name,
                    "version": "1.0"},
           "licenses": [], "images": images, "annotations": annotations,
           "categories": [category]}
    (out / "annotations").mkdir()
    (out / "annotations" / "person_keypoints.json").write_text(json.dumps(doc) + "\n",
                                                               encoding="utf-8")


# ---------------------------------------------------------------------------- png16

def _write_png16(data: Dataset, names: list[str], out: Path,
                 progress: Callable[[int, int], None] | None) -> None:
    for i, row, rec in _recordings(data, with_depth=True, need_depth=True, format="png16",
                                   progress=progress):
        meta = {**rec.meta, "sign": row["sign"]}
        for key in ("subject", "distance_mm", "repetition"):
            if row.get(key) is not None:
                meta.setdefault(key, row[key])
        write_capture(out / names[i], replace(rec, meta=meta))

