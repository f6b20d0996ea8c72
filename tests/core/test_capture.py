"""The capture folder format (jsl.core.readers.capture): fixtures written by hand from the spec,
write -> read round trips (plain and packed depth), and the defects it must report."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
from jsl_synth import make_recording

from jsl.core.readers.capture import read_capture, sensor_intrinsics, write_capture
from jsl.core.readers import RealDataError
from jsl.core.recording import INFERRED, JOINT_INDEX, JOINTS, NOT_TRACKED, TRACKED, Recording

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "realdata"
J = JOINT_INDEX


def _copy(name: str, tmp_path: Path) -> Path:
    dst = tmp_path / Path(name).name
    shutil.copytree(FIX / name, dst)
    return dst


# --------------------------------------------------------------------------- fixtures

def test_kinect_v1_packed_fixture():
    rec = read_capture(FIX / "capture" / "kinect_v1_packed")
    # 6 frames, the first untracked (all zeros, state 0): trimmed.
    assert rec.n_frames == 5 and rec.meta["trimmed_frames"] == [1, 0]
    assert rec.meta["sign"] == "arigatou" and rec.meta["subject"] == "s01"
    assert rec.meta["repetition"] == 2 and rec.meta["distance_mm"] == 1800
    assert rec.fps == 30.0
    # No intrinsics in the sidecar: the SDK's nominal ones at 80x60.
    assert rec.intrinsics == sensor_intrinsics("kinect_v1", 80, 60)
    assert rec.intrinsics.fx == pytest.approx(285.63 / 4)
    # Packed depth << 3 | player unpacked into millimetres and a user mask.
    raw = cv2.imread(str(FIX / "capture/kinect_v1_packed/depth/000001.png"), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(rec.depth_mm[0], raw >> 3)
    np.testing.assert_array_equal(rec.user_mask[0], (raw & 7) != 0)
    assert rec.depth_mm.max() == 3500 and 1500 < rec.depth_mm[rec.user_mask].min() < 1900
    assert rec.user_mask.any(axis=(1, 2)).all() and not rec.user_mask.all()
    # The right hand is on the image's right (the SDK's mirrored view).
    u, v = rec.intrinsics.project(rec.skeleton_m[0, J["HAND_RIGHT"]])
    assert u > rec.intrinsics.width / 2 and rec.user_mask[0, round(v), round(u)]
    # FOOT_LEFT at (0, 0, 0) with state 2 in the file's frame 3 -> not tracked.
    assert rec.tracking_state[2, J["FOOT_LEFT"]] == NOT_TRACKED
    assert (rec.tracking_state[2, :J["FOOT_LEFT"]] == TRACKED).all()


def test_kinect_v2_body_index_fixture():
    rec = read_capture(FIX / "capture" / "kinect_v2_bodyindex")
    assert rec.n_frames == 5 and rec.meta["sign"] == "konnichiwa"
    # Two bodies in frames 1-2: body 7, tracked in every frame, is chosen.
    assert rec.meta["body_id"] == "7"
    # 25 v2 joints in millimetres -> 20 v1 joints in metres.
    np.testing.assert_allclose(rec.skeleton_m[0, J["HIP_CENTER"]], [0, -0.1, 2.4], atol=1e-4)
    # SHOULDER_CENTER is SpineShoulder (y 0.40), not the Neck (y 0.47).
    assert rec.skeleton_m[0, J["SHOULDER_CENTER"], 1] == pytest.approx(0.40, abs=1e-4)
    assert (rec.tracking_state == TRACKED).all()
    # Body-index masks: 255 = background, anything else a body.
    raw = cv2.imread(str(FIX / "capture/kinect_v2_bodyindex/mask/0000.png"), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(rec.user_mask[0], raw != 255)
    assert rec.intrinsics == sensor_intrinsics("kinect_v2", 64, 53)
    assert rec.fps == 30.0 and rec.meta["fps_source"] == "timestamps"
    # Skeleton-only reading.
    bare = read_capture(FIX / "capture" / "kinect_v2_bodyindex", with_depth=False)
    assert bare.depth_mm is None and bare.user_mask is None
    np.testing.assert_array_equal(bare.skeleton_m, rec.skeleton_m)


def test_capture_without_skeleton_is_an_error():
    with pytest.raises(RealDataError, match="no skeleton"):
        read_capture(FIX / "capture_bad" / "no_skeleton")


# --------------------------------------------------------------------------- round trips

def _assert_same(a: Recording, b: Recording) -> None:
    assert b.n_frames == a.n_frames and b.fps == a.fps and b.intrinsics == a.intrinsics
    np.testing.assert_array_equal(b.skeleton_m, a.skeleton_m)
    np.testing.assert_array_equal(b.tracking_state, a.tracking_state)
    np.testing.assert_array_equal(b.depth_mm, a.depth_mm)
    np.testing.assert_array_equal(b.user_mask, a.user_mask)
    assert b.meta["sign"] == a.meta["sign"]


@pytest.mark.parametrize("packed, mask_format, skeleton_format", [
    (False, "binary", "csv"), (True, "binary", "csv"), (False, "body_index", "json")])
def test_write_read_round_trip(tmp_path, packed, mask_format, skeleton_format):
    rec = make_recording("circle", 6, seed=3)
    rec = Recording(rec.skeleton_m, rec.tracking_state, rec.fps,
                    {"sign": "circle", "subject": "s07", "repetition": 1, "distance_mm": 2000.0},
                    rec.intrinsics, rec.depth_mm, rec.user_mask)
    out = write_capture(tmp_path / "cap", rec, packed=packed, mask_format=mask_format,
                        skeleton_format=skeleton_format)
    side = json.loads((out / "recording.json").read_text())
    assert side["depth_packed"] is packed
    assert (out / "mask").is_dir() is (not packed)
    assert (out / f"skeleton.{skeleton_format}").is_file()
    if packed:
        raw = cv2.imread(str(out / "depth" / "000000.png"), cv2.IMREAD_UNCHANGED)
        np.testing.assert_array_equal(raw, (rec.depth_mm[0] << 3) | rec.user_mask[0])
    back = read_capture(out)
    _assert_same(rec, back)
    assert {k: back.meta[k] for k in ("subject", "repetition", "distance_mm")} == \
        {"subject": "s07", "repetition": 1, "distance_mm": 2000.0}


def test_round_trip_keeps_states_and_trims_untracked_ends(tmp_path):
    rec = make_recording("updown", 8, seed=1)
    ts = rec.tracking_state.copy()
    sk = rec.skeleton_m.copy()
    ts[:2] = NOT_TRACKED                         # an untracked start (what the SDK writes)
    sk[:2] = 0
    ts[5] = NOT_TRACKED                          # an untracked frame mid-sequence
    sk[5] = 0
    ts[3, J["HAND_LEFT"]] = INFERRED
    rec = Recording(sk, ts, rec.fps, dict(rec.meta), rec.intrinsics, rec.depth_mm, rec.user_mask)
    out = write_capture(tmp_path / "cap", rec)
    kept = read_capture(out, trim_untracked=False)
    _assert_same(rec, kept)
    trimmed = read_capture(out)
    assert trimmed.meta["trimmed_frames"] == [2, 0] and trimmed.n_frames == 6
    np.testing.assert_array_equal(trimmed.depth_mm, rec.depth_mm[2:])
    assert (trimmed.tracking_state[3] == NOT_TRACKED).all()          # file frame 5, kept
    assert trimmed.tracking_state[1, J["HAND_LEFT"]] == INFERRED


def test_skeleton_only_round_trip(tmp_path):
    rec = make_recording("circle", 5, with_depth=False)
    out = write_capture(tmp_path / "cap", rec)
    assert not (out / "depth").exists()
    back = read_capture(out)
    assert back.depth_mm is None and back.intrinsics == rec.intrinsics
    np.testing.assert_array_equal(back.skeleton_m, rec.skeleton_m)


def test_write_refuses_a_non_empty_folder_and_packs_only_13_bits(tmp_path):
    rec = make_recording("circle", 3)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "x.txt").write_text("mine")
    with pytest.raises(ValueError, match="not empty"):
        write_capture(tmp_path / "busy", rec)
    assert (tmp_path / "busy" / "x.txt").read_text() == "mine"
    out = write_capture(tmp_path / "cap", rec)
    with pytest.raises(ValueError, match="overwrite"):
        write_capture(out, rec)
    write_capture(out, rec, overwrite=True)
    far = Recording(rec.skeleton_m, rec.tracking_state, rec.fps, rec.meta, rec.intrinsics,
                    np.full_like(rec.depth_mm, 9000), rec.user_mask)
    with pytest.raises(ValueError, match="8191"):
        write_capture(tmp_path / "far", far, packed=True)
    assert not (tmp_path / "far").exists()


# --------------------------------------------------------------------------- defects

def test_camera_view_depth_is_flipped_into_the_mirrored_view(tmp_path):
    rec = make_recording("circle", 3)
    out = write_capture(tmp_path / "cap", rec)
    for sub in ("depth", "mask"):                # re-save as a camera (non-mirrored) view
        for p in (out / sub).iterdir():
            img = cv2.imread(str(p), cv2.IMREAD_UNCHANGED)
            cv2.imwrite(str(p), img[:, ::-1].copy())
    side = json.loads((out / "recording.json").read_text())
    side["depth_mirrored"] = False
    (out / "recording.json").write_text(json.dumps(side))
    back = read_capture(out)
    np.testing.assert_array_equal(back.depth_mm, rec.depth_mm)
    np.testing.assert_array_equal(back.user_mask, rec.user_mask)


def test_mirrored_skeleton_is_reported_and_flip_x_fixes_it(tmp_path):
    rec = make_recording("circle", 4, with_depth=False)
    flipped = rec.skeleton_m * np.array([-1, 1, 1], np.float32)
    out = write_capture(tmp_path / "cap", Recording(flipped, rec.tracking_state, rec.fps, rec.meta))
    with pytest.raises(RealDataError, match="mirrored"):
        read_capture(out)
    side = json.loads((out / "recording.json").read_text())
    side["skeleton_flip_x"] = True
    (out / "recording.json").write_text(json.dumps(side))
    np.testing.assert_allclose(read_capture(out).skeleton_m, rec.skeleton_m)


def test_bad_csv_line_names_file_and_line(tmp_path):
    cap = _copy("capture/kinect_v1_packed", tmp_path)
    lines = (cap / "skeleton.csv").read_text().splitlines()
    lines[3] = lines[3].rsplit(",", 1)[0]
    (cap / "skeleton.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(RealDataError, match=r"skeleton\.csv:4: expected 82 values"):
        read_capture(cap)
    lines = (FIX / "capture/kinect_v1_packed/skeleton.csv").read_text().splitlines()
    lines[2] = lines[2].replace(",2,", ",7,", 1)
    (cap / "skeleton.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(RealDataError, match=r"skeleton\.csv:3: tracking state"):
        read_capture(cap)


def test_frame_gaps_and_missing_sidecar_are_errors(tmp_path):
    cap = _copy("capture/kinect_v1_packed", tmp_path)
    (cap / "depth" / "000002.png").unlink()
    with pytest.raises(RealDataError, match="frame 2 is missing"):
        read_capture(cap)
    (cap / "recording.json").unlink()
    with pytest.raises(RealDataError, match="no recording.json"):
        read_capture(cap)


def test_all_untracked_capture_is_an_error(tmp_path):
    cap = _copy("capture/kinect_v1_packed", tmp_path)
    lines = (cap / "skeleton.csv").read_text().splitlines()
    header, rows = lines[0], lines[1:]
    zero = [",".join(r.split(",")[:2] + ["0"] * (len(JOINTS) * 4)) for r in rows]
    (cap / "skeleton.csv").write_text("\n".join([header] + zero) + "\n")
    with pytest.raises(RealDataError, match="no tracked skeleton"):
        read_capture(cap)


def test_unknown_sensor_needs_intrinsics(tmp_path):
    cap = _copy("capture/kinect_v1_packed", tmp_path)
    side = json.loads((cap / "recording.json").read_text())
    side["sensor"] = "realsense"
    (cap / "recording.json").write_text(json.dumps(side))
    with pytest.raises(RealDataError, match="give 'intrinsics'"):
        read_capture(cap)
    side["intrinsics"] = {"width": 80, "height": 60, "fx": 70.0, "fy": 70.0, "cx": 40, "cy": 30}
    (cap / "recording.json").write_text(json.dumps(side))
    assert read_capture(cap).intrinsics.fx == 70.0
