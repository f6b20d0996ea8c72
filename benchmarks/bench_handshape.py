"""Handshape benchmark: the hand descriptor and its reduction on static depth crops.

Usage::

    python benchmarks/bench_handshape.py FOLDER --json OUT [--focal-px F] [--preset P]
        [--descriptor {blocks,hog,hog-box}] [--reduction {pca,lda,pca-lda}] [--n-pca K]
        [--out-size N] [--cells C] [--bins B] [--unsigned] [--sigma-px S]
        [--gradient-on {hand,all}] [--min-gap-mm G]
    python benchmarks/bench_handshape.py FOLDER --simulate --json OUT [--seed N]
    python benchmarks/bench_handshape.py FOLDER --train-on SIMFOLDER --label-map MAP.yaml
        --json OUT [--train-focal-px F] [--figure PNG]

FOLDER holds one subfolder per handshape class with 16-bit depth PNG crops in
millimetres (0 = no reading); 8-bit or colour images beside them are ignored. Per class,
the frames in name order are thinned to every 2nd one, and the first half of those
trains, the second half tests. Every descriptor goes through the same classifier, a
StandardScaler and a LinearSVC fitted on the training frames:

- ``accuracy``: the pipeline's descriptor and reduction (``--preset``, default
  ``proposed``, its hand settings overridden by ``--descriptor``, ``--reduction``,
  ``--n-pca``, ``--out-size``, ``--cells``, ``--bins``, ``--unsigned``, ``--sigma-px``,
  ``--gradient-on``), the values the
  hand-stream HMMs see; the reduction is fitted on the training frames with their
  handshape labels where it is a discriminant analysis;
- ``descriptor_accuracy``: the same descriptor before the reduction;
- ``paper_accuracy``: the paper's descriptor and PCA to 8 (the ``paper`` preset);
- ``hog_accuracy``: Dalal & Triggs' HOG (9 unsigned orientations, 8 x 8 cells, 2 x 2
  blocks, L2-Hys, 1764 values; this project's numpy version, as neither scikit-image
  nor OpenCV's HOGDescriptor is installed) of the segmented crop as a relief image
  (nearest hand pixel 255) resized to 64 x 64.

Crops carry no skeleton, so each is segmented as the recognizer does (Otsu, its depth
gates measured from the crop's nearest depths, the connected part at the crop centre),
the 250 mm window is resampled around the crop centre at the hand's median depth
(``--focal-px``: the crops' focal length, default a Kinect v1 at 640 x 480) and the
orientation is the crop's up.

``--simulate`` first renders FOLDER (new or empty): the signer's vocabulary handshapes
held in front of the chest, palm to the sensor, by the four built-in subjects at 1, 2
and 3 m with the default sensor and noise models, the dominant hand cropped where the
recognizer crops it (its measured keypoint). File names start with the subject, so the
first half of each class is two subjects and the second half the other two.

``--train-on SIMFOLDER`` trains on crops of another folder (one made by ``--simulate``)
and tests on FOLDER: every crop of SIMFOLDER's classes named in ``--label-map`` (a YAML
or JSON mapping of SIMFOLDER's class names to FOLDER's), each also mirrored left to
right (a depth crop of a right hand, mirrored, is the left hand's; whether FOLDER's
camera mirrors its images is not known), trains the same descriptors, reductions and
classifier, and the test half of FOLDER's mapped classes tests them. ``real_trained``
holds the same accuracies trained on FOLDER's own training half of those classes.
``--train-focal-px`` is SIMFOLDER's focal length (default the simulator's Kinect v1 at
320 x 240). ``--figure PNG`` writes three simulated and three real crops of each mapped
class side by side (nearer is brighter, black is no reading).

Writes ``{"accuracy", "hog_accuracy", "n_train", "n_test", ...}`` to ``--json``, with
``confusion`` (of ``accuracy``: rows the true classes in ``classes``' order, columns the
predicted ones) and ``hull_hole_fraction``: per class, the share of pixels without a
reading inside the convex hull of the segmented hand, for the training and the test crops
(what the sensor, real or simulated, loses of a hand).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import cv2  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import NDArray  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402
from sklearn.svm import LinearSVC  # noqa: E402

from jsl.core.dataset import write_json_atomic  # noqa: E402
from jsl.core.sensors import SENSOR_FOCAL  # noqa: E402
from jsl.recognizer.config import PRESETS, FeatureConfig  # noqa: E402
from jsl.recognizer.descriptor import (DESCRIPTORS, UP_RAD, gradient_histograms,  # noqa: E402
                                       hand_descriptor)
from jsl.recognizer.reduce import REDUCTIONS, HandPCA  # noqa: E402
from jsl.recognizer.segment import nearest_component, segment_hand  # noqa: E402

#: A Kinect v1's focal length at 640 x 480, pixels.
KINECT_V1_FOCAL_640_PX = SENSOR_FOCAL["kinect_v1"][1] * 640 / SENSOR_FOCAL["kinect_v1"][0]


#: Descriptor sizes above which :func:`svm_predict` solves the LinearSVC in the dual.
DUAL_ABOVE = 256


class HandshapeDataError(ValueError):
    """A crop folder that cannot be benchmarked; the message names the folder."""


@dataclass(frozen=True)
class Split:
    """Crops and class indices of the training and test halves."""

    classes: tuple[str, ...]
    train: list[NDArray[np.uint16]]
    train_y: NDArray[np.int64]
    test: list[NDArray[np.uint16]]
    test_y: NDArray[np.int64]


def _depth_crops(sub: Path) -> list[NDArray[np.uint16]]:
    """The 16-bit PNGs of one class folder in name order (8-bit or colour ones skipped)."""
    crops = []
    for f in sorted(sub.glob("*.png")):
        img = cv2.imread(str(f), cv2.IMREAD_UNCHANGED)
        if img is None:
            raise HandshapeDataError(f"{f}: not a readable PNG")
        if img.ndim == 2 and img.dtype == np.uint16:
            crops.append(img)
    return crops


def load_split(folder: Path) -> Split:
    """Every 2nd 16-bit PNG of each class subfolder in name order; first half trains."""
    if not folder.is_dir():
        raise HandshapeDataError(f"{folder}: not a folder")
    classes, train, train_y, test, test_y = [], [], [], [], []
    for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
        crops = _depth_crops(sub)[::2]
        if not crops:
            continue
        if len(crops) < 2:
            raise HandshapeDataError(f"{sub}: fewer than 3 depth crops, cannot split")
        half = len(crops) // 2
        k = len(classes)
        classes.append(sub.name)
        train += crops[:half]
        train_y += [k] * half
        test += crops[half:]
        test_y += [k] * (len(crops) - half)
    if len(classes) < 2:
        raise HandshapeDataError(f"{folder}: needs at least two subfolders with 16-bit depth "
                                 f"PNG crops, found {len(classes)}")
    return Split(tuple(classes), train, np.array(train_y), test, np.array(test_y))


def transfer_split(sim_folder: Path, real: Split, mapping: dict[str, str]
                   ) -> tuple[Split, Split]:
    """(every crop of ``sim_folder``'s mapped classes and its mirror image to train, the
    test half of ``real``'s mapped classes to test; ``real`` restricted to those classes)
    with the classes of ``real`` that ``mapping`` names, in ``real``'s order."""
    if not sim_folder.is_dir():
        raise HandshapeDataError(f"{sim_folder}: not a folder")
    unknown = sorted(set(mapping.values()) - set(real.classes))
    if unknown:
        raise HandshapeDataError(f"--label-map: {unknown[0]!r} is not a class of the test "
                                 f"folder ({', '.join(real.classes)})")
    classes = tuple(c for c in real.classes if c in set(mapping.values()))
    if len(classes) < 2:
        raise HandshapeDataError("--label-map: needs at least two test classes")
    train, train_y = [], []
    for sim_class, real_class in sorted(mapping.items()):
        sub = sim_folder / sim_class
        crops = _depth_crops(sub)
        if not crops:
            raise HandshapeDataError(f"{sub}: no 16-bit depth PNG crops")
        train += crops + [np.ascontiguousarray(c[:, ::-1]) for c in crops]
        train_y += [classes.index(real_class)] * (2 * len(crops))
    old = {k: classes.index(c) for k, c in enumerate(real.classes) if c in classes}

    def keep(crops: list, ys: NDArray) -> tuple[list, NDArray]:
        chosen = [i for i, y in enumerate(ys) if int(y) in old]
        return [crops[i] for i in chosen], np.array([old[int(ys[i])] for i in chosen])

    test, test_y = keep(real.test, real.test_y)
    own_train, own_train_y = keep(real.train, real.train_y)
    return (Split(classes, train, np.array(train_y), test, test_y),
            Split(classes, own_train, own_train_y, test, test_y))


def crop_mask(crop_mm: NDArray[np.uint16], cfg: FeatureConfig) -> NDArray[np.bool_]:
    """Stage 2 on a crop without a skeleton: Otsu with ``cfg``'s gates, measured from the
    crop's 5th-percentile depth, and (``component="nearest"``) the part at the centre."""
    valid = crop_mm > 0
    if not valid.any():
        return valid
    near = float(np.percentile(crop_mm[valid], 5))
    mask = segment_hand(crop_mm, bin_mm=cfg.bin_mm, joint_depth_mm=near,
                        gate_behind_joint_mm=cfg.gate_behind_joint_mm,
                        max_behind_joint_mm=cfg.max_behind_joint_mm, min_gap_mm=cfg.min_gap_mm)
    if cfg.component == "nearest":
        h, w = crop_mm.shape
        mask = nearest_component(mask, ((w - 1) / 2.0, (h - 1) / 2.0))
    return mask


def hull_hole_fraction(crops: list[NDArray[np.uint16]], ys: NDArray[np.int64],
                       classes: tuple[str, ...], cfg: FeatureConfig) -> dict[str, float]:
    """Per class, the mean share of pixels without a reading inside the convex hull of
    each crop's segmented hand (:func:`crop_mask`; hands under 20 pixels skipped): what
    the sensor loses of a hand, comparable between real and simulated crops at similar
    pixels per hand (``docs/fidelity-depth.md``, "Hands")."""
    shares: dict[int, list[float]] = {}
    for crop, y in zip(crops, ys):
        mask = crop_mask(crop, cfg)
        if mask.sum() < 20:
            continue
        hull = np.zeros(mask.shape, np.uint8)
        cv2.fillConvexPoly(hull, cv2.convexHull(cv2.findNonZero(mask.astype(np.uint8))), 1)
        shares.setdefault(int(y), []).append(float(np.mean(crop[hull.view(bool)] == 0)))
    return {classes[k]: round(float(np.mean(v)), 4) for k, v in sorted(shares.items())}


def crop_descriptor(crop_mm: NDArray[np.uint16], cfg: FeatureConfig, focal_px: float
                    ) -> NDArray[np.float32]:
    """Stage 4 of one crop with ``cfg``: the 250 mm window at the hand's median depth
    around the crop centre, the crop's up as the orientation."""
    mask = crop_mask(crop_mm, cfg)
    z_mm = float(np.median(crop_mm[mask])) if mask.any() else 1000.0
    return hand_descriptor(crop_mm, UP_RAD, mask=mask, out_size=cfg.out_size,
                           n_blocks=cfg.n_blocks, side_px=cfg.hand_size_mm * focal_px / z_mm,
                           gradient_on=cfg.gradient_on, normalize=cfg.normalize,
                           edge_step_mm=cfg.edge_step_mm, sigma_px=cfg.patch_sigma_px,
                           descriptor=cfg.descriptor, n_bins=cfg.n_bins,
                           signed=cfg.signed_bins, window_mm=cfg.hand_size_mm)


def crop_hog(crop_mm: NDArray[np.uint16], cfg: FeatureConfig) -> NDArray[np.float32]:
    """Dalal & Triggs' HOG of the segmented crop as a relief image (the nearest hand pixel
    255, the far-most 30 mm above the background's 0, resized to 64 x 64): 9 unsigned
    orientation bins, 8 x 8 cells, 2 x 2 blocks, L2-Hys, 1764 values (the project's
    :func:`~jsl.recognizer.descriptor.gradient_histograms` with those settings)."""
    mask = crop_mask(crop_mm, cfg)
    img = np.zeros(crop_mm.shape, np.float32)
    if mask.any():
        d = crop_mm[mask].astype(np.float32)
        far = float(d.max()) + 30.0
        img[mask] = 255.0 * (far - d) / (far - float(d.min()))
    small = np.round(cv2.resize(img, (64, 64), interpolation=cv2.INTER_AREA))
    return gradient_histograms(small, n_cells=8, n_bins=9, signed=False).ravel()


def svm_predict(train: NDArray, train_y: NDArray, test: NDArray) -> NDArray[np.int64]:
    """The test rows' classes by StandardScaler + LinearSVC fitted on the training rows.

    The LinearSVC is solved in the dual (liblinear's coordinate descent) for rows of
    more than :data:`DUAL_ABOVE` values: the same fit, which the primal solver that
    scikit-learn picks for more rows than columns takes minutes to reach on 1568- or
    1764-value descriptors."""
    dual = train.shape[1] > DUAL_ABOVE
    clf = make_pipeline(StandardScaler(), LinearSVC(max_iter=5000, random_state=0, dual=dual))
    clf.fit(train, train_y)
    return clf.predict(test)


def svm_accuracy(train: NDArray, train_y: NDArray, test: NDArray, test_y: NDArray) -> float:
    """Test accuracy of :func:`svm_predict`."""
    return float(np.mean(svm_predict(train, train_y, test) == test_y))


def evaluate(split: Split, focal_px: float, preset: str = "proposed", *,
             descriptor: str | None = None, reduction: str | None = None,
             n_pca: int | None = None, min_gap_mm: float | None = None,
             train_focal_px: float | None = None, **features: object) -> dict[str, object]:
    """The benchmark's accuracies on one split (see the module docstring); ``descriptor``,
    ``reduction``, ``n_pca`` and ``features`` (:class:`FeatureConfig` fields: ``out_size``,
    ``n_blocks``, ``n_bins``, ``signed_bins``, ...) override the preset's hand settings;
    ``min_gap_mm`` sets the segmentation's single-object rule
    (:func:`~jsl.recognizer.segment.segment_hand`) for every descriptor, the HOG
    baseline's included; ``train_focal_px``: the training crops' focal length, where it
    is not the test crops' ``focal_px``."""
    train_focal_px = focal_px if train_focal_px is None else train_focal_px
    out: dict[str, object] = {"n_train": len(split.train), "n_test": len(split.test),
                              "n_classes": len(split.classes), "classes": list(split.classes),
                              "preset": preset, "focal_px": focal_px}
    chosen = dict(PRESETS[preset])
    if descriptor is not None:
        features["descriptor"] = descriptor
    chosen["features"] = replace(chosen["features"], **features)
    chosen.update({k: v for k, v in (("reduction", reduction), ("n_pca", n_pca))
                   if v is not None})
    gap = {"min_gap_mm": min_gap_mm} if min_gap_mm is not None else {}
    out["min_gap_mm"] = min_gap_mm
    for p, key in ((chosen, "accuracy"), (PRESETS["paper"], "paper_accuracy")):
        cfg = replace(p["features"], **gap)
        t0 = time.perf_counter()
        tr = np.array([crop_descriptor(c, cfg, train_focal_px) for c in split.train],
                      np.float64)
        te = np.array([crop_descriptor(c, cfg, focal_px) for c in split.test], np.float64)
        out[f"{key.replace('accuracy', '')}descriptor_us"] = (
            1e6 * (time.perf_counter() - t0) / (len(tr) + len(te)))
        red = HandPCA(n_components=p["n_pca"], n_hands=1, method=p["reduction"])
        red.fit(tr, split.train_y)
        pred = svm_predict(red.transform(tr), split.train_y, red.transform(te))
        out[key] = float(np.mean(pred == split.test_y))
        if key == "accuracy":        # rows: true class, columns: predicted, test crops
            confusion = np.zeros((len(split.classes),) * 2, np.int64)
            np.add.at(confusion, (split.test_y, pred), 1)
            out["confusion"] = confusion.tolist()
        if key == "accuracy":
            out["descriptor_accuracy"] = svm_accuracy(tr, split.train_y, te, split.test_y)
            out["n_descriptor"] = int(tr.shape[1])
            out["n_reduced"] = int(p["n_pca"])
            out["reduction"] = p["reduction"]
            out["descriptor"] = cfg.descriptor
            out.update(out_size=cfg.out_size, n_blocks=cfg.n_blocks, n_bins=cfg.n_bins,
                       signed_bins=cfg.signed_bins, patch_sigma_px=cfg.patch_sigma_px,
                       gradient_on=cfg.gradient_on)
    cfg = replace(chosen["features"], **gap)
    tr = np.array([crop_hog(c, cfg) for c in split.train])
    te = np.array([crop_hog(c, cfg) for c in split.test])
    out["hog_accuracy"] = svm_accuracy(tr, split.train_y, te, split.test_y)
    out["hull_hole_fraction"] = {
        "train": hull_hole_fraction(split.train, split.train_y, split.classes, cfg),
        "test": hull_hole_fraction(split.test, split.test_y, split.classes, cfg)}
    return out


def simulate_crops(folder: Path, *, seed: int, subjects: str = "4",
                   distances_mm: tuple[float, ...] = (1000.0, 2000.0, 3000.0),
                   resolution: str | None = None) -> float:
    """Render the vocabulary's handshapes into ``folder`` (see the module docstring);
    returns the crops' focal length in pixels."""
    from jsl.core.dataset import Dataset
    from jsl.recognizer.hand import segmented_hands
    from jsl.sim.dataset import generate, preset_config
    from jsl.sim.signs import default_directory, load_vocabulary

    if folder.exists() and any(folder.iterdir()):
        raise HandshapeDataError(f"{folder}: --simulate needs a new or empty folder")
    vocab = load_vocabulary()
    shapes = [h for h in vocab.handshapes]
    with tempfile.TemporaryDirectory() as tmp:
        scripts = Path(tmp) / "signs"
        scripts.mkdir()
        (scripts / "_vocabulary.yaml").write_text(
            (Path(default_directory()) / "_vocabulary.yaml").read_text())
        for h in shapes:
            key = "{p: [0.50, -0.15, -0.20], n: [1, 0, 0], f: [0, 0, 1], hs: %s}" % h
            (scripts / f"hs_{h.lower()}.yaml").write_text(
                f"name: hs_{h.lower()}\nja: {h}\ndescription: the {h} handshape held still\n"
                f"hands: 1\nduration_s: 1.2\nconfidence: synthetic (benchmark)\nkeys:\n"
                f"  - {{t: 0.00, L: REST, R: REST}}\n  - {{t: 0.30, R: {key}}}\n"
                f"  - {{t: 0.70, R: {key}}}\n  - {{t: 1.00, L: REST, R: REST}}\n")
        root = Path(tmp) / "data"
        cfg = preset_config("quick", signs=tuple(f"hs_{h.lower()}" for h in shapes),
                            subjects=subjects, distances_mm=distances_mm, seed=seed,
                            vocabulary=str(scripts), resolution=resolution)
        generate(root, cfg)
        ds = Dataset.open(root)
        feat = PRESETS["proposed"]["features"]
        focal = 0.0
        for row in ds.rows:
            rec = ds.load(row)
            intr = rec.intrinsics
            focal = intr.fx
            shape = rec.label.removeprefix("hs_").upper()
            out = folder / shape
            out.mkdir(parents=True, exist_ok=True)
            n = rec.n_frames
            for t in range(int(0.4 * n), int(0.6 * n) + 1):      # the held handshape
                for h, crop, _, _ in segmented_hands(rec.depth_mm[t], rec.user_mask[t],
                                                     rec.skeleton_m[t],
                                                     rec.tracking_state[t] > 0, intr, feat):
                    if h == 1:                                   # the right hand
                        name = (f"{rec.meta['subject']}_{int(rec.meta['distance_mm']):04d}"
                                f"_{t:03d}.png")
                        cv2.imwrite(str(out / name), crop.depth_mm)
    return focal


def _relief(crop_mm: NDArray[np.uint16], side_px: int) -> NDArray[np.uint8]:
    """A crop as an 8-bit image for the eye: nearer is brighter (the nearest tenth of the
    readings' range white), no reading black, resized to ``side_px`` (nearest pixel)."""
    valid = crop_mm > 0
    img = np.zeros(crop_mm.shape, np.uint8)
    if valid.any():
        lo, hi = np.percentile(crop_mm[valid], (1, 60))
        hi += 60.0
        img[valid] = np.clip(55 + 200 * (hi - crop_mm[valid]) / max(hi - lo, 1.0), 55, 255)
    return cv2.resize(img, (side_px, side_px), interpolation=cv2.INTER_NEAREST)


def contact_sheet(path: Path, sim_folder: Path, real: Split, mapping: dict[str, str], *,
                  per_side: int = 3, side_px: int = 128) -> None:
    """``--figure``: per mapped class a row of ``per_side`` simulated crops (evenly spaced
    through ``sim_folder``'s class) and as many real test crops, side by side."""
    from jsl.core.atomic import atomic_path

    if path.suffix.lower() != ".png":
        raise HandshapeDataError(f"{path}: --figure writes a .png file")
    rows = []
    for sim_class, real_class in sorted(mapping.items()):
        sims = _depth_crops(sim_folder / sim_class)
        reals = [c for c, y in zip(real.test, real.test_y) if real.classes[y] == real_class]
        picks = [crops[int(i)] for crops in (sims, reals)
                 for i in np.linspace(0, len(crops) - 1, per_side).round()]
        rows.append(np.hstack([_relief(c, side_px) for c in picks]))
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), np.vstack(rows)):
            raise HandshapeDataError(f"{path}: cannot write the figure")


def _label_map(path: Path | None) -> dict[str, str]:
    """``--label-map``: a YAML (or JSON) mapping of class names to class names."""
    import yaml
    if path is None:
        raise HandshapeDataError("--train-on needs --label-map")
    try:
        mapping = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise HandshapeDataError(f"{path}: {' '.join(str(exc).split())}") from None
    if not isinstance(mapping, dict) or not mapping or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in mapping.items()):
        raise HandshapeDataError(f"{path}: expected a mapping of class names to class names")
    return mapping


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--json", type=Path, required=True)
    parser.add_argument("--focal-px", type=float, default=KINECT_V1_FOCAL_640_PX,
                        help="the crops' focal length (default: Kinect v1 at 640x480)")
    parser.add_argument("--preset", default="proposed", choices=sorted(PRESETS))
    parser.add_argument("--descriptor", choices=DESCRIPTORS,
                        help="override the preset's hand descriptor")
    parser.add_argument("--reduction", choices=REDUCTIONS,
                        help="override the preset's hand reduction")
    parser.add_argument("--n-pca", type=int, help="override the preset's components per hand")
    parser.add_argument("--out-size", type=int, help="override the normalised patch's side")
    parser.add_argument("--cells", type=int,
                        help="override the blocks (cells for hog) per side of the patch")
    parser.add_argument("--bins", type=int, help="override hog's orientation bins")
    parser.add_argument("--sigma-px", type=float,
                        help="override the smoothing of the hand's depth (patch pixels)")
    parser.add_argument("--gradient-on", choices=("hand", "all"),
                        help="override which patch pixels vote (hand pixels or all)")
    parser.add_argument("--unsigned", action="store_true",
                        help="hog's bins over half the circle (default: the preset's)")
    parser.add_argument("--min-gap-mm", type=float,
                        help="segmentation of every descriptor: keep the whole crop when "
                             "Otsu's two classes are closer than this (crops holding the "
                             "hand alone)")
    parser.add_argument("--simulate", action="store_true",
                        help="render FOLDER from the vocabulary's handshapes first")
    parser.add_argument("--seed", type=int, default=0, help="--simulate's dataset seed")
    parser.add_argument("--subjects", default="4",
                        help="--simulate: built-in subjects, a count or random:K (default 4)")
    parser.add_argument("--train-on", type=Path, metavar="SIMFOLDER",
                        help="train on this folder's crops, test on FOLDER's (see above)")
    parser.add_argument("--label-map", type=Path,
                        help="--train-on: YAML/JSON mapping SIMFOLDER's classes to FOLDER's")
    parser.add_argument("--figure", type=Path, metavar="PNG",
                        help="--train-on: write simulated and real crops of each mapped "
                             "class side by side to this PNG")
    parser.add_argument("--train-focal-px", type=float, default=SENSOR_FOCAL["kinect_v1"][1],
                        help="--train-on: SIMFOLDER's focal length (default: the "
                             "simulator's Kinect v1 at 320x240)")
    parser.add_argument("--distances", default="1000,2000,3000",
                        help="--simulate: distances in mm (default 1000,2000,3000)")
    parser.add_argument("--resolution", help="--simulate: the sensor's image size, e.g. "
                                             "640x480 (default: the dataset default)")
    args = parser.parse_args(argv)
    try:
        focal = args.focal_px
        if args.simulate:
            distances = tuple(float(d) for d in args.distances.split(","))
            focal = simulate_crops(args.folder, seed=args.seed, subjects=args.subjects,
                                   distances_mm=distances, resolution=args.resolution)
        t0 = time.perf_counter()
        features = {k: v for k, v in (("out_size", args.out_size), ("n_blocks", args.cells),
                                      ("n_bins", args.bins), ("patch_sigma_px", args.sigma_px),
                                      ("gradient_on", args.gradient_on)) if v is not None}
        if args.unsigned:
            features["signed_bins"] = False
        settings = dict(descriptor=args.descriptor, reduction=args.reduction, n_pca=args.n_pca,
                        min_gap_mm=args.min_gap_mm, **features)
        split = load_split(args.folder)
        if args.train_on is not None:
            mapping = _label_map(args.label_map)
            if args.figure is not None:
                contact_sheet(args.figure, args.train_on, split, mapping)
            split, own = transfer_split(args.train_on, split, mapping)
            out = evaluate(split, focal, args.preset, train_focal_px=args.train_focal_px,
                           **settings)
            real = evaluate(own, focal, args.preset, **settings)
            out.update(train_source=args.train_on.name, label_map=str(args.label_map),
                       real_trained={k: real[k] for k in ("accuracy", "descriptor_accuracy",
                                                          "paper_accuracy", "hog_accuracy",
                                                          "n_train", "n_test")})
        else:
            out = evaluate(split, focal, args.preset, **settings)
    except (ValueError, OSError) as exc:   # HandshapeDataError, bad settings, unwritable
        print(f"bench_handshape: error: {exc}", file=sys.stderr)
        return 2
    out.update(source=args.folder.name, simulated=bool(args.simulate),
               seconds=time.perf_counter() - t0,
               machine=f"{platform.machine()}, {os.cpu_count()} cores")
    write_json_atomic(args.json, out)
    print(json.dumps({k: v for k, v in out.items() if k != "classes"}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
