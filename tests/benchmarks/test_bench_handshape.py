"""The handshape benchmark (benchmarks/bench_handshape.py) on tiny crops written here."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import bench_handshape as bench  # noqa: E402


def _crop(shape: str, k: int, rng: np.random.Generator) -> np.ndarray:
    """A 48 x 48 crop, hand at ~800 mm in front of a body at 1100 mm: a fist (disc) or a
    flat hand (palm with four fingers up), shifted by a pixel or two, with depth noise.
    At :data:`FOCAL_PX` the crop is the 250 mm window."""
    v, u = np.mgrid[0:48, 0:48]
    du, dv = rng.integers(-2, 3, size=2)
    u, v = u - du, v - dv
    if shape == "fist":
        hand = (u - 24) ** 2 + (v - 26) ** 2 <= 11 ** 2
    else:
        hand = (abs(u - 24) <= 10) & (v >= 22) & (v <= 40)
        for x in (16, 21, 27, 32):
            hand |= (abs(u - x) <= 1) & (v >= 6) & (v < 22)
    depth = np.full((48, 48), 1100.0) + rng.normal(0, 2, (48, 48))
    depth[hand] = 800 + 0.3 * v[hand] + rng.normal(0, 1, hand.sum())
    return np.round(depth).astype(np.uint16)


FOCAL_PX = 48 * 800 / 250


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    rng = np.random.default_rng(7)
    for shape in ("fist", "flat"):
        d = tmp_path / "crops" / shape
        d.mkdir(parents=True)
        for k in range(8):
            cv2.imwrite(str(d / f"{k:03d}.png"), _crop(shape, k, rng))
        cv2.imwrite(str(d / "colour_000.png"), np.zeros((8, 8, 3), np.uint8))   # ignored
    return tmp_path / "crops"


def test_split_every_second_frame_first_half_trains(folder: Path):
    split = bench.load_split(folder)
    assert split.classes == ("fist", "flat")
    assert len(split.train) == len(split.test) == 4            # 8 -> 4 -> 2 + 2 per class
    assert split.train_y.tolist() == [0, 0, 1, 1]
    frames = [cv2.imread(str(folder / "fist" / f"{k:03d}.png"), cv2.IMREAD_UNCHANGED)
              for k in (0, 2, 4, 6)]
    np.testing.assert_array_equal(split.train[1], frames[1])
    np.testing.assert_array_equal(split.test[0], frames[2])


def test_evaluate_separates_two_clear_shapes(folder: Path):
    out = bench.evaluate(bench.load_split(folder), FOCAL_PX, descriptor="hog",
                         reduction="lda", n_pca=12, n_bins=8)
    assert out["n_train"] == out["n_test"] == 4
    assert out["accuracy"] == out["hog_accuracy"] == out["descriptor_accuracy"] == 1.0
    assert out["confusion"] == [[2, 0], [0, 2]]
    assert out["n_descriptor"] == 49 * 32 and out["reduction"] == "lda"


def test_evaluate_finer_cells_and_pca_lda(folder: Path):
    out = bench.evaluate(bench.load_split(folder), FOCAL_PX, descriptor="hog",
                         reduction="pca-lda", n_pca=23, out_size=64, n_blocks=16, n_bins=9,
                         signed_bins=False, gradient_on="all")
    assert out["accuracy"] == 1.0
    assert out["n_descriptor"] == 15 * 15 * 4 * 9 and out["reduction"] == "pca-lda"
    assert (out["n_blocks"], out["n_bins"], out["signed_bins"]) == (16, 9, False)


def test_main_writes_json_and_rejects_bad_folders(folder: Path, tmp_path: Path, capsys):
    target = tmp_path / "out.json"
    assert bench.main([str(folder), "--json", str(target), "--focal-px", str(FOCAL_PX)]) == 0
    assert set(json.loads(target.read_text())) >= {"accuracy", "hog_accuracy", "n_train",
                                                   "n_test"}
    (tmp_path / "empty").mkdir()
    bad = tmp_path / "bad.json"
    assert bench.main([str(tmp_path / "empty"), "--json", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bench_handshape: error: ") and "empty" in err
    assert not bad.exists()


def test_evaluate_hand_box_descriptor(folder: Path):
    """``"hog-box"`` (the ``proposed`` preset's): the hand's box histograms (9 signed bins) and
    its 4 size values; the single-object
    rule of the segmentation is recorded (here the body is 300 mm behind: it keeps Otsu's
    split)."""
    out = bench.evaluate(bench.load_split(folder), FOCAL_PX, descriptor="hog-box",
                         reduction="pca-lda", n_pca=23, n_bins=9, patch_sigma_px=0.0,
                         min_gap_mm=80.0)
    assert out["accuracy"] == out["hog_accuracy"] == 1.0
    assert out["descriptor"] == "hog-box" and out["reduction"] == "pca-lda"
    assert out["n_descriptor"] == 49 * 36 + 4 and out["patch_sigma_px"] == 0.0
    assert out["min_gap_mm"] == 80.0


def test_min_gap_keeps_a_hand_alone_whole():
    """A crop holding only the hand (the background past the depth gate): Otsu alone
    splits the hand's own relief; with the single-object rule the whole hand is kept."""
    from dataclasses import replace
    from jsl.recognizer.config import PRESETS
    v, u = np.mgrid[0:48, 0:48]
    hand = (abs(u - 24) <= 12) & (abs(v - 24) <= 16)
    crop = np.full((48, 48), 3000, np.uint16)
    crop[hand] = (780 + 2 * (v[hand] - 8)).astype(np.uint16)       # 780..844 mm, tilted
    cfg = PRESETS["proposed"]["features"]
    assert bench.crop_mask(crop, cfg).sum() < 0.8 * hand.sum()
    np.testing.assert_array_equal(bench.crop_mask(crop, replace(cfg, min_gap_mm=80.0)), hand)


def test_train_on_another_folder_tests_on_the_mapped_classes(folder: Path, tmp_path: Path,
                                                             capsys):
    """``--train-on``: crops of another folder at another focal length (here half the
    pixels, as a coarser sensor would see them), mapped to the test folder's class names,
    mirrored too, train; the mapped classes' test half tests; an unmapped test class is
    left out; ``real_trained`` is the same on the test folder's own training half."""
    rng = np.random.default_rng(11)
    sim = tmp_path / "sim"
    for name, shape in (("DISC", "fist"), ("BAR", "flat")):
        (sim / name).mkdir(parents=True)
        for k in range(6):
            crop = cv2.resize(_crop(shape, k, rng), (24, 24), interpolation=cv2.INTER_NEAREST)
            cv2.imwrite(str(sim / name / f"{k:03d}.png"), crop)
    other = folder / "other"
    other.mkdir()
    for k in range(8):
        cv2.imwrite(str(other / f"{k:03d}.png"), _crop("fist", k, rng))
    labels = tmp_path / "map.yaml"
    labels.write_text("DISC: fist\nBAR: flat\n")
    target = tmp_path / "out.json"
    argv = [str(folder), "--json", str(target), "--focal-px", str(FOCAL_PX), "--train-on",
            str(sim), "--train-focal-px", str(FOCAL_PX / 2), "--descriptor", "hog-box",
            "--n-pca", "1"]
    figure = tmp_path / "side_by_side.png"
    assert bench.main([*argv, "--label-map", str(labels), "--figure", str(figure)]) == 0
    sheet = cv2.imread(str(figure), cv2.IMREAD_GRAYSCALE)
    assert sheet.shape == (2 * 128, 6 * 128)          # BAR and DISC rows, 3 sim + 3 real
    first_bar = cv2.imread(str(sim / "BAR" / "000.png"), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(sheet[:128, :128], bench._relief(first_bar, 128))
    first_flat_test = bench.load_split(folder).test[2]               # fist 2, then flat
    np.testing.assert_array_equal(sheet[:128, 3 * 128:4 * 128],
                                  bench._relief(first_flat_test, 128))
    out = json.loads(target.read_text())
    assert out["classes"] == ["fist", "flat"]
    assert out["n_train"] == 2 * 2 * 6 and out["n_test"] == 4       # mirrored; 2 + 2 tested
    assert out["accuracy"] == 1.0 and out["real_trained"]["accuracy"] == 1.0
    assert out["real_trained"]["n_train"] == out["real_trained"]["n_test"] == 4
    split, own = bench.transfer_split(sim, bench.load_split(folder), {"DISC": "fist",
                                                                      "BAR": "flat"})
    np.testing.assert_array_equal(split.train[6], split.train[0][:, ::-1])
    assert [len(s.test) for s in (split, own)] == [4, 4]
    labels.write_text("DISC: fist\nBAR: palm\n")
    capsys.readouterr()
    assert bench.main([*argv, "--label-map", str(labels)]) == 2
    assert "'palm' is not a class of the test folder" in capsys.readouterr().err
    assert bench.main(argv) == 2
    assert "--train-on needs --label-map" in capsys.readouterr().err
    labels.write_text("DISC: fist\nBAR: flat\n")
    assert bench.main([*argv, "--label-map", str(labels), "--figure",
                       str(tmp_path / "sheet.jpg")]) == 2
    assert "--figure writes a .png file" in capsys.readouterr().err


def test_hull_hole_fraction_counts_the_holes_inside_the_hand():
    """A flat hand whose fingers have a missing column between two of them, and a solid
    fist: the share of pixels without a reading inside the hand's convex hull."""
    from jsl.recognizer.config import PRESETS
    rng = np.random.default_rng(0)
    flat, fist = _crop("flat", 0, np.random.default_rng(1)), _crop("fist", 0, rng)
    holed = flat.copy()
    holed[6:22, 23:26] = 0                                   # a gap between two fingers
    cfg = PRESETS["proposed"]["features"]
    got = bench.hull_hole_fraction([flat, holed, fist], np.array([0, 1, 2]),
                                   ("flat", "holed", "fist"), cfg)
    assert got["fist"] == 0.0 and got["flat"] == 0.0
    hull = np.zeros(flat.shape, np.uint8)
    mask = bench.crop_mask(holed, cfg)
    cv2.fillConvexPoly(hull, cv2.convexHull(cv2.findNonZero(mask.astype(np.uint8))), 1)
    assert got["holed"] == pytest.approx(48 / hull.sum(), abs=1e-4)
    assert 0.05 < got["holed"] < 0.2
