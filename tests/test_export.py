"""`jsl export`: each format read back with its own conventions; bad input is one line.

The dataset is one rendered recording (cut to a few frames) stored under four labels
(two subjects x two distances, two signs), enough for every split and format.
"""

import json
import pickle
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from jsl.cli import main
from jsl.core.dataset import Dataset, write_manifest
from jsl.core.readers.capture import read_capture
from jsl.core.readers import import_dataset
from jsl.core.recording import BONES, JOINTS, save_recording
from jsl.export import ExportError, coco_rle, export_dataset

LABELS = [("meet", "aiko", 2000.0), ("come", "aiko", 3000.0), ("meet", "ken", 2000.0),
          ("come", "ken", 3000.0)]


CAPTURE = Path(__file__).parent / "fixtures" / "realdata" / "capture" / "kinect_v1_packed"


def _rendered():
    from jsl.sim.body import get_subject
    from jsl.sim.camera import sensor_preset
    from jsl.sim.noise import noise_preset
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.skeleton_noise import SkeletonNoise
    spec = SequenceSpec(sign="meet", subject=get_subject("aiko"), distance_mm=2000.0,
                        repetition=0, seed=7, sensor=sensor_preset("kinect_v1"),
                        noise=noise_preset("kinect_v1"), skeleton_noise=SkeletonNoise())
    rec = simulate(spec).recording
    keep = slice(18, 24)                       # arms raised
    return replace(rec, skeleton_m=rec.skeleton_m[keep], tracking_state=rec.tracking_state[keep],
                   depth_mm=rec.depth_mm[keep], user_mask=rec.user_mask[keep],
                   skeleton_clean_m=rec.skeleton_clean_m[keep])


@pytest.fixture(scope="module", params=["capture", pytest.param("rendered", marks=[
    pytest.mark.slow, pytest.mark.render])])
def recording(request):
    """A small real-format capture (80 x 60, 5 frames) or a rendered Kinect v1 recording."""
    rec = read_capture(CAPTURE) if request.param == "capture" else _rendered()
    state = rec.tracking_state.copy()
    state[1, 7] = 1                            # one inferred and one lost joint for sure
    state[2, 11] = 0
    return replace(rec, tracking_state=state)


def _write_dataset(root, rec, labels=LABELS, *, sentence=False, with_depth=True):
    rows = []
    for k, (sign, subject, distance) in enumerate(labels):
        meta = {**rec.meta, "sign": sign, "subject": subject, "distance_mm": distance,
                "repetition": 0}
        r = replace(rec, meta=meta)
        if not with_depth:
            r = replace(r, depth_mm=None, user_mask=None)
        file = f"sequences/{sign}_{subject}_{distance:g}mm.npz"
        save_recording(root / file, r)
        row = {"file": file, "sign": sign, "subject": subject, "distance_mm": distance,
               "repetition": 0, "n_frames": rec.n_frames}
        if sentence:
            row.update(kind="sentence", segments=[
                {"sign": "meet", "kind": "sign", "start_frame": 1, "end_frame": 2},
                {"sign": "come", "kind": "sign", "start_frame": 3, "end_frame": 4}])
        rows.append(row)
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


@pytest.fixture(scope="module")
def dataset(recording, tmp_path_factory):
    return _write_dataset(tmp_path_factory.mktemp("data"), recording)


def test_pyskl_annotations_have_the_documented_keys_and_splits(dataset, recording, tmp_path):
    out = export_dataset(dataset, tmp_path / "pyskl", format="pyskl")
    classes = (out / "label_map.txt").read_text().split()
    assert classes == ["come", "meet"]
    with open(out / "jsl_3d.pkl", "rb") as f:
        doc3 = pickle.load(f)
    with open(out / "jsl_2d.pkl", "rb") as f:
        doc2 = pickle.load(f)
    T = recording.n_frames
    names = [a["frame_dir"] for a in doc3["annotations"]]
    assert len(set(names)) == 4
    for ann, (sign, _, _) in zip(doc3["annotations"], LABELS):
        assert classes[ann["label"]] == sign and ann["total_frames"] == T
        assert ann["keypoint"].shape == (1, T, 20, 3) and ann["keypoint"].dtype == np.float32
        np.testing.assert_array_equal(ann["keypoint"][0], recording.skeleton_m)
        assert ann["img_shape"] == (recording.intrinsics.height, recording.intrinsics.width)
    px = recording.intrinsics.project(recording.skeleton_m)
    for ann in doc2["annotations"]:
        assert ann["keypoint"].shape == (1, T, 20, 2) and ann["keypoint_score"].shape == (1, T, 20)
        score = ann["keypoint_score"][0]
        assert score[1, 7] == 0.5 and score[2, 11] == 0.0 and score[0, 0] == 1.0
        np.testing.assert_allclose(ann["keypoint"][0][score > 0], px[score > 0], atol=1e-4)
        assert not ann["keypoint"][0][score == 0].any()
    split = doc3["split"]
    assert split == doc2["split"]
    by_name = dict(zip(names, LABELS))
    for s in ("aiko", "ken"):
        train, val = split[f"loso_{s}_train"], split[f"loso_{s}_val"]
        assert sorted(train + val) == sorted(names) and not set(train) & set(val)
        assert {by_name[n][1] for n in val} == {s} and s not in {by_name[n][1] for n in train}
    assert {by_name[n][2] for n in split["distance_2000mm"]} == {2000.0}
    assert len(split["distance_2000mm"]) == len(split["distance_3000mm"]) == 2
    layout = json.loads((out / "layout.json").read_text())
    assert layout["joints"] == list(JOINTS) and len(layout["bones"]) == len(BONES)


def _rle_decode(rle):
    """COCO's uncompressed RLE, decoded from its definition (column-major runs, zeros first)."""
    h, w = rle["size"]
    flat = np.zeros(h * w, bool)
    pos, value = 0, False
    for n in rle["counts"]:
        flat[pos:pos + n] = value
        pos, value = pos + n, not value
    assert pos == h * w
    return flat.reshape((h, w), order="F")


def test_coco_keypoints_images_and_masks_read_back(dataset, recording, tmp_path):
    out = export_dataset(dataset, tmp_path / "coco", format="coco")
    doc = json.loads((out / "annotations" / "person_keypoints.json").read_text())
    assert set(doc) >= {"images", "annotations", "categories"}
    (cat,) = doc["categories"]
    assert cat["keypoints"] == list(JOINTS)
    assert all(1 <= a <= 20 and 1 <= b <= 20 for a, b in cat["skeleton"])
    T = recording.n_frames
    assert len(doc["images"]) == len(doc["annotations"]) == 4 * T
    images = {im["id"]: im for im in doc["images"]}
    px = recording.intrinsics.project(recording.skeleton_m)
    for ann in doc["annotations"][:T]:
        im = images[ann["image_id"]]
        k = im["frame_index"]
        depth = cv2.imread(str(out / "images" / im["file_name"]), cv2.IMREAD_UNCHANGED)
        assert depth.dtype == np.uint16
        np.testing.assert_array_equal(depth, recording.depth_mm[k])
        kp = np.array(ann["keypoints"]).reshape(20, 3)
        vis = kp[:, 2]
        w, h = recording.intrinsics.width, recording.intrinsics.height
        inside = ((px[k] >= -0.5) & (px[k] <= [w - 0.5, h - 0.5])).all(axis=1)
        np.testing.assert_array_equal(vis > 0, (recording.tracking_state[k] > 0) & inside)
        np.testing.assert_array_equal(vis[vis > 0], recording.tracking_state[k][vis > 0])
        assert not kp[vis == 0, :2].any()
        np.testing.assert_allclose(kp[vis > 0, :2], px[k][vis > 0], atol=0.006)
        assert ann["num_keypoints"] == int((vis > 0).sum())
        mask = _rle_decode(ann["segmentation"])
        np.testing.assert_array_equal(mask, recording.user_mask[k])
        x, y, w, h = ann["bbox"]
        rows, cols = np.nonzero(mask)
        assert (x, y, x + w - 1, y + h - 1) == (cols.min(), rows.min(), cols.max(), rows.max())
        assert ann["area"] == mask.sum()


def test_coco_file_loads_in_pycocotools(dataset, recording, tmp_path):
    coco_api = pytest.importorskip("pycocotools.coco")
    out = export_dataset(dataset, tmp_path / "coco", format="coco")
    coco = coco_api.COCO(str(out / "annotations" / "person_keypoints.json"))
    ann = coco.loadAnns(coco.getAnnIds(imgIds=[3]))[0]
    np.testing.assert_array_equal(coco.annToMask(ann).astype(bool), recording.user_mask[2])


def test_rle_of_a_mask_that_starts_with_the_user():
    mask = np.array([[1, 0, 0], [1, 1, 0]], bool)
    rle = coco_rle(mask)
    assert rle["counts"] == [0, 2, 1, 1, 2] and rle["size"] == [2, 3]    # columns: 11 01 00
    np.testing.assert_array_equal(_rle_decode(rle), mask)


def test_png16_round_trips_through_the_capture_importer(dataset, tmp_path):
    out = export_dataset(dataset, tmp_path / "png", format="png16")
    back = Dataset.open(import_dataset(out, tmp_path / "back", format="capture"))
    orig = Dataset.open(dataset)
    assert len(back) == len(orig)
    by_source = {r["source"]: r for r in back.rows}
    for row in orig.rows:
        got = by_source[row["file"].split("/")[-1][:-4]]
        assert (got["sign"], got["subject"], got["distance_mm"]) == \
            (row["sign"], row["subject"], row["distance_mm"])
        a, b = orig.load(row), back.load(got)
        seen = a.tracking_state > 0            # a lost joint reads back as (0, 0, 0), as the SDK's
        np.testing.assert_array_equal(a.skeleton_m[seen], b.skeleton_m[seen])
        assert not b.skeleton_m[~seen].any()
        for key in ("tracking_state", "depth_mm", "user_mask"):
            x, y = getattr(a, key), getattr(b, key)
            assert x.dtype == y.dtype, key
            np.testing.assert_array_equal(x, y, err_msg=key)
        assert a.intrinsics == b.intrinsics and a.fps == b.fps
    depth = cv2.imread(str(next((out).glob("*/depth/000000.png"))), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16


def test_sentences_go_to_coco_with_a_sign_per_frame_but_not_to_pyskl(recording, tmp_path):
    data = _write_dataset(tmp_path / "sent", recording, LABELS[:1], sentence=True)
    with pytest.raises(ExportError, match="sentences"):
        export_dataset(data, tmp_path / "p", format="pyskl")
    assert not (tmp_path / "p").exists()
    out = export_dataset(data, tmp_path / "c", format="coco")
    doc = json.loads((out / "annotations" / "person_keypoints.json").read_text())
    n = recording.n_frames
    want = ([None, "meet", "meet", "come", "come"] + [None] * n)[:n]
    assert [im["sign"] for im in doc["images"]] == want


def test_bad_input_is_one_line_and_writes_nothing(dataset, recording, tmp_path, capsys):
    with pytest.raises(ExportError, match="unknown export format"):
        export_dataset(dataset, tmp_path / "x", format="hdf5")
    taken = tmp_path / "taken"
    taken.mkdir()
    (taken / "keep.txt").write_text("mine")
    assert main(["export", str(dataset), "--format", "pyskl", "--out", str(taken)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("jsl: error: ") and "already exists" in err and err.count("\n") == 1
    assert sorted(p.name for p in taken.iterdir()) == ["keep.txt"]
    skel = _write_dataset(tmp_path / "skel", recording, LABELS[:1], with_depth=False)
    assert main(["export", str(skel), "--format", "coco", "--out", str(tmp_path / "c")]) == 2
    assert "has no depth frames" in capsys.readouterr().err
    imported = import_dataset(CAPTURE, tmp_path / "imp", format="capture", with_depth=False)
    assert Dataset.open(imported).rows[0]["has_depth"] is False
    assert main(["export", str(imported), "--format", "png16", "--out", str(tmp_path / "c")]) == 2
    assert "sequences/00000_" in capsys.readouterr().err
    assert not (tmp_path / "c").exists() and not list(tmp_path.glob(".c.*"))
    assert main(["export", str(skel), "--format", "pyskl", "--out", str(tmp_path / "p")]) == 0
    assert (tmp_path / "p" / "jsl_3d.pkl").is_file()
    assert main(["export", str(tmp_path / "nothing"), "--format", "png16",
                 "--out", str(tmp_path / "n")]) == 2
    assert "not a directory" in capsys.readouterr().err
