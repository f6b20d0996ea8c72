"""Real-data readers (jsl.core.readers, one module per format behind one registry) on small
hand-written fixtures in each format (tests/fixtures/realdata, made by make_fixtures.py from
the format descriptions), the Kinect v2 -> v1 mapping, every real-data defect, and
import_dataset round trips."""

from __future__ import annotations

import importlib.util
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.core.readers import (
    FORMATS, V2_JOINTS, V2_TO_V1, RealDataError, action_point_windows, import_dataset,
    joint_mapping, map_to_v1, msrc12_tick_to_us, parse_msrc12_name, parse_ntu_name, read_any,
    read_msrc12, read_ntu, read_text, v1_joint_name)
from jsl.core.recording import INFERRED, JOINT_INDEX, JOINTS, NOT_TRACKED, TRACKED, \
    RecordingError

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "realdata"
J = JOINT_INDEX
_spec = importlib.util.spec_from_file_location("realdata_fixtures", FIX / "make_fixtures.py")
mk = importlib.util.module_from_spec(_spec)       # the fixtures' poses, to check values read
_spec.loader.exec_module(mk)

MSRC = FIX / "msrc12" / "P1_1_5_p07.csv"
NTU = FIX / "ntu" / "S001C002P003R002A010.skeleton"
PATTERN = r"s(?P<subject>\d+)_(?P<sign>[a-z]+)_r(?P<repetition>\d+)"
TEXT_V2 = dict(joints=",".join(mk.TEXT_V2_ORDER), units="mm", timestamp_column=True,
               timestamp_unit="ms", pattern=PATTERN)
TEXT_V1 = dict(joints=list(mk.TEXT_V1_ORDER), fourth="state", pattern=PATTERN)


# --------------------------------------------------------------------------- v2 -> v1 names

def test_v2_to_v1_table_is_the_documented_one():
    assert set(V2_TO_V1) == set(V2_JOINTS) and len(V2_JOINTS) == 25
    assert V2_TO_V1["SpineBase"] == "HIP_CENTER" and V2_TO_V1["SpineMid"] == "SPINE"
    assert V2_TO_V1["SpineShoulder"] == "SHOULDER_CENTER" and V2_TO_V1["Head"] == "HEAD"
    for side in ("Left", "Right"):
        for part in ("Shoulder", "Elbow", "Wrist", "Hand", "Hip", "Knee", "Ankle", "Foot"):
            assert V2_TO_V1[part + side] == f"{part.upper()}_{side.upper()}"
        assert V2_TO_V1[f"HandTip{side}"] is None and V2_TO_V1[f"Thumb{side}"] is None
    mapped = {v for v in V2_TO_V1.values() if v}
    assert mapped == set(JOINTS)                 # every v1 joint has a v2 counterpart


def test_joint_names_in_any_spelling():
    for name in ("SpineBase", "SPINE_BASE", "spine base", "JointType_SpineBase", "HIP_CENTER",
                 "HipCenter", "NUI_SKELETON_POSITION_HIP_CENTER"):
        assert v1_joint_name(name) == "HIP_CENTER"
    assert v1_joint_name("HandTipLeft") is None
    with pytest.raises(ValueError, match="unknown joint name 'Tail'"):
        v1_joint_name("Tail")


def test_spine_shoulder_wins_over_neck_and_neck_is_the_fallback():
    full = joint_mapping(V2_JOINTS)
    assert full[V2_JOINTS.index("SpineShoulder")] == J["SHOULDER_CENTER"]
    assert full[V2_JOINTS.index("Neck")] is None
    no_spine_shoulder = [n for n in V2_JOINTS if n != "SpineShoulder"]
    assert joint_mapping(no_spine_shoulder)[no_spine_shoulder.index("Neck")] == \
        J["SHOULDER_CENTER"]
    with pytest.raises(ValueError, match="given twice"):
        joint_mapping(["HEAD", "Head"])
    assert joint_mapping(["HEAD", "-", "ElbowLeft"]) == [J["HEAD"], None, J["ELBOW_LEFT"]]


def test_map_to_v1_missing_and_zero_joints_are_not_tracked():
    names = ["Head", "HandRight", "HandTipRight", "SpineBase"]
    pos = np.array([[[0, 0.6, 2], [0.3, 0.1, 1.8], [0.35, 0.1, 1.8], [0, -0.1, 2]],
                    [[0, 0.6, 2], [0, 0, 0], [0.35, 0.1, 1.8], [np.nan, 0, 2]]])
    st = np.array([[2, 1, 2, 2], [2, 2, 2, 2]])
    sk, ts = map_to_v1(pos, st, names)
    assert sk.shape == (2, 20, 3) and ts.shape == (2, 20)
    assert ts[0, J["HEAD"]] == TRACKED and ts[0, J["HAND_RIGHT"]] == INFERRED
    assert ts[1, J["HAND_RIGHT"]] == NOT_TRACKED          # (0, 0, 0) in a tracked frame
    assert ts[1, J["HIP_CENTER"]] == NOT_TRACKED          # NaN
    assert (sk[1, J["HIP_CENTER"]] == 0).all()
    assert (ts[:, J["SPINE"]] == NOT_TRACKED).all()       # not in the file


# --------------------------------------------------------------------------- MSRC-12

def test_msrc12_name_and_ticks():
    assert parse_msrc12_name("P3_2_8A_p31.csv") == {
        "sign": "G8", "gesture": 8, "gesture_name": "throw", "subject": "p31",
        "msrc12_a": 3, "msrc12_b": 2, "msrc12_variant": "A"}
    assert parse_msrc12_name("other.csv") is None
    assert msrc12_tick_to_us(49875) == 1000
    assert msrc12_tick_to_us(24) == 0 and msrc12_tick_to_us(25) == 1   # rounds to nearest


def test_action_point_windows():
    assert action_point_windows([10, 30, 50], 70, 30, None) == [(0, 20), (20, 40), (40, 70)]
    # capped at 0.2 s = 6 frames either side
    assert action_point_windows([10, 30, 50], 70, 30, 0.2) == [(4, 17), (24, 37), (44, 57)]
    assert action_point_windows([5], 8, 30, None) == [(0, 8)]


def test_msrc12_instances_labels_and_defects():
    recs = read_msrc12(MSRC)
    # The tagstream is P1_1_5_P07.TagStream: found although its name differs in case.
    assert len(recs) == 3
    assert [r.meta["repetition"] for r in recs] == [0, 1, 2]
    for r in recs:
        assert r.meta["sign"] == "G5" and r.meta["subject"] == "p07"
        assert r.meta["gesture_name"] == "wind it up" and r.fps == 30.0
        assert r.depth_mm is None and r.intrinsics is None
    # Action points at frames 12, 30, 48: cuts at the midpoints 21 and 39.
    assert [r.meta["source_frames"] for r in recs] == [[0, 21], [21, 39], [39, 60]]
    # Three all-zero frames at the start: trimmed from the first instance.
    assert recs[0].meta["trimmed_frames"] == [3, 0] and recs[0].n_frames == 18
    assert recs[0].meta["action_frame"] == 9
    # HAND_LEFT at (0, 0, 0) in file frame 20 -> not tracked; the rest tracked.
    assert recs[0].tracking_state[17, J["HAND_LEFT"]] == NOT_TRACKED
    assert (np.delete(recs[0].tracking_state[17], J["HAND_LEFT"]) == TRACKED).all()
    # The all-zero frame 35 mid-file is kept as an untracked frame (uniform time axis).
    assert recs[1].n_frames == 18 and (recs[1].tracking_state[35 - 21] == NOT_TRACKED).all()
    # Values: the fixture's pose at file frame 4 (SDK space, metres).
    np.testing.assert_allclose(recs[0].skeleton_m[1], mk.pose_v1(2 * np.pi * 4 / 18), atol=1e-4)


def test_msrc12_whole_file_and_missing_tagstream():
    whole = read_msrc12(MSRC, cut="none")
    assert len(whole) == 1 and whole[0].n_frames == 57
    assert whole[0].meta["action_frames"] == [9, 27, 45]
    missing = FIX / "msrc12" / "P2_1_12A_p21.csv"
    with pytest.raises(RealDataError, match=r"P2_1_12A_p21\.csv: no P2_1_12A_p21\.tagstream"):
        read_msrc12(missing)
    (rec,) = read_msrc12(missing, missing_tags="whole")
    assert rec.meta["sign"] == "G12" and rec.meta["subject"] == "p21" and rec.n_frames == 30
    assert rec.meta["msrc12_variant"] == "A"


def test_msrc12_wrong_value_count_names_file_and_line():
    with pytest.raises(RealDataError, match=r"P1_2_3_p02\.csv:5: expected 81 values .* got 80"):
        read_msrc12(FIX / "msrc12_bad" / "P1_2_3_p02.csv")


def test_msrc12_millisecond_clock_is_recognised(tmp_path):
    lines = []
    for line in MSRC.read_text().splitlines():
        t, rest = line.split(" ", 1)
        lines.append(f"{int(t) // 1000} {rest}")
    (tmp_path / MSRC.name).write_text("\n".join(lines) + "\n")
    shutil.copy(MSRC.with_name("P1_1_5_P07.TagStream"), tmp_path)
    recs = read_msrc12(tmp_path / MSRC.name)
    assert [r.meta["source_frames"] for r in recs] == [[0, 21], [21, 39], [39, 60]]
    assert recs[0].fps == 30.0


def test_msrc12_untracked_file_is_an_error(tmp_path):
    (tmp_path / "P1_1_1_p01.csv").write_text("\n".join(" ".join(["0"] * 81)
                                                       for _ in range(5)) + "\n")
    with pytest.raises(RealDataError, match="no tracked skeleton"):
        read_msrc12(tmp_path / "P1_1_1_p01.csv", missing_tags="whole")


# --------------------------------------------------------------------------- NTU RGB+D

def test_ntu_name():
    assert parse_ntu_name("S017C003P020R002A060.skeleton") == {
        "sign": "A060", "subject": "P020", "repetition": 2, "setup": 17, "camera": 3,
        "performer": 20, "replication": 2, "action": 60}
    assert parse_ntu_name("clip.skeleton") is None


def test_ntu_body_selection_mapping_and_defects():
    (rec,) = read_ntu(NTU)
    assert rec.meta["sign"] == "A010" and rec.meta["subject"] == "P003"
    assert rec.meta["repetition"] == 2 and rec.meta["camera"] == 2 and rec.meta["setup"] == 1
    # Body 1 is in frames 2-37, body 2 only in 10-14: the most tracked one is body 1.
    assert rec.meta["body_id"] == "72057594037931101" and rec.meta["n_bodies_max"] == 2
    # Frames 0-1 and 38-39 have no body: trimmed.
    assert rec.meta["trimmed_frames"] == [2, 2] and rec.n_frames == 36
    # v2 -> v1: SHOULDER_CENTER is SpineShoulder; values are the fixture's pose.
    np.testing.assert_allclose(rec.skeleton_m[0], mk.pose_v1(2 * np.pi * 2 / 20, z=2.5),
                               atol=1e-4)
    assert (rec.tracking_state[:, J["WRIST_RIGHT"]] == INFERRED).all()
    # WristLeft at (0, 0, 0) but "tracked" in frame 20 -> not tracked.
    assert rec.tracking_state[18, J["WRIST_LEFT"]] == NOT_TRACKED
    assert rec.tracking_state[17, J["WRIST_LEFT"]] == TRACKED


def test_ntu_other_body_choices():
    (moving,) = read_ntu(NTU, body="most_motion")
    assert moving.meta["body_id"] == "72057594037931345" and moving.n_frames == 5
    both = read_ntu(NTU, body="all")
    assert [r.meta["body_index"] for r in both] == [0, 1]
    assert [r.n_frames for r in both] == [36, 5]


def test_ntu_errors():
    with pytest.raises(RealDataError, match="A001.skeleton: no tracked skeleton"):
        read_ntu(FIX / "ntu_bad" / "S001C001P001R001A001.skeleton")
    with pytest.raises(RealDataError, match=r"A002\.skeleton:12: expected 12 joint values, got 11"):
        read_ntu(FIX / "ntu_bad" / "S001C001P001R001A002.skeleton")


# --------------------------------------------------------------------------- generic text

def test_text_v2_order_mm_timestamps_commas_and_pattern():
    rec = read_text(FIX / "text_v2" / "s03_hello_r2.txt", **TEXT_V2)
    assert rec.meta["sign"] == "hello" and rec.meta["subject"] == "03"
    assert rec.meta["repetition"] == 2 and rec.n_frames == 20
    assert rec.fps == 30.0 and rec.meta["fps_source"] == "timestamps"   # 33 ms steps
    np.testing.assert_allclose(rec.skeleton_m[3], mk.pose_v1(0.35 * 3), atol=1e-4)
    assert (rec.tracking_state == TRACKED).all()


def test_text_v1_subset_with_states_header_and_untracked_start():
    rec = read_text(FIX / "text_v1" / "s04_thanks_r1.txt", **TEXT_V1)
    assert rec.meta["sign"] == "thanks" and rec.meta["trimmed_frames"] == [2, 0]
    assert rec.n_frames == 14 and rec.fps == 30.0
    for missing in ("SPINE", "WRIST_LEFT", "WRIST_RIGHT", "FOOT_LEFT", "FOOT_RIGHT"):
        assert (rec.tracking_state[:, J[missing]] == NOT_TRACKED).all()
        assert (rec.skeleton_m[:, J[missing]] == 0).all()
    assert rec.tracking_state[7, J["HAND_RIGHT"]] == INFERRED
    np.testing.assert_allclose(rec.skeleton_m[0, J["HAND_RIGHT"]],
                               mk.pose_v1(0.4 * 2)[J["HAND_RIGHT"]], atol=1e-4)


def test_text_errors():
    with pytest.raises(RealDataError, match=r"s01_short_r1\.txt:5: expected 76 values"):
        read_text(FIX / "text_bad" / "s01_short_r1.txt", **TEXT_V2)
    mirrored = FIX / "text_bad" / "s02_mirror_r1.txt"
    with pytest.raises(RealDataError, match="mirrored"):
        read_text(mirrored, **TEXT_V2)
    rec = read_text(mirrored, **TEXT_V2, flip_x=True)
    np.testing.assert_allclose(rec.skeleton_m[0], mk.pose_v1(0.0), atol=1e-4)
    with pytest.raises(RealDataError, match="does not match the pattern"):
        read_text(FIX / "text_v2" / "notes.txt", **TEXT_V2)
    with pytest.raises(RealDataError, match="needs the joint order"):
        read_text(FIX / "text_v2" / "s03_hello_r2.txt")
    with pytest.raises(RealDataError, match="unknown joint name"):
        read_text(FIX / "text_v2" / "s03_hello_r2.txt", joints="Head,Tail")
    with pytest.raises(RealDataError, match="units"):
        read_text(FIX / "text_v2" / "s03_hello_r2.txt", **{**TEXT_V2, "units": "inch"})


def test_text_bad_tracking_state_names_the_line(tmp_path):
    lines = (FIX / "text_v1" / "s04_thanks_r1.txt").read_text().splitlines()
    vals = lines[6].split()
    vals[3] = "5"
    lines[6] = " ".join(vals)
    (tmp_path / "s04_thanks_r1.txt").write_text("\n".join(lines) + "\n")
    with pytest.raises(RealDataError, match=r"s04_thanks_r1\.txt:7: tracking state"):
        read_text(tmp_path / "s04_thanks_r1.txt", **TEXT_V1)


# --------------------------------------------------------------------------- read_any

def test_read_any_each_format():
    assert len(read_any(FIX / "msrc12" / "P1_1_5_p07.csv", "msrc12")) == 3
    assert len(read_any(FIX / "msrc12", "msrc12", missing_tags="whole")) == 4
    assert len(read_any(FIX / "ntu", "ntu")) == 1
    assert [r.meta["subject"] for r in read_any(FIX / "text_v2", "text", **TEXT_V2)] == ["03", "05"]
    caps = read_any(FIX / "capture", "capture")
    assert [r.meta["sign"] for r in caps] == ["arigatou", "konnichiwa"]
    with pytest.raises(RealDataError, match="unknown option 'jionts'"):
        read_any(FIX / "ntu", "ntu", jionts="x")
    with pytest.raises(RealDataError, match="unknown format"):
        read_any(FIX / "ntu", "kinect")
    with pytest.raises(RealDataError, match="no such file"):
        read_any(FIX / "nothing-here", "ntu")
    assert FORMATS == ("capture", "msrc12", "ntu", "text")


# --------------------------------------------------------------------------- import_dataset

def _load_all(root: Path) -> tuple[Dataset, list]:
    ds = Dataset.open(root)
    return ds, [ds.load(row) for row in ds]


def test_import_msrc12_round_trip(tmp_path):
    out = import_dataset(FIX / "msrc12", tmp_path / "ds", format="msrc12", missing_tags="whole")
    ds, recs = _load_all(out)
    assert [r["sign"] for r in ds.rows] == ["G5", "G5", "G5", "G12"]
    assert [r["subject"] for r in ds.rows] == ["p07", "p07", "p07", "p21"]
    assert [r["repetition"] for r in ds.rows] == [0, 1, 2, None]
    assert ds.rows[0]["source"] == "P1_1_5_p07.csv" and ds.rows[0]["action_frame"] == 9
    assert ds.rows[0]["file"] == "sequences/00000_P1_1_5_p07_i00.npz"
    assert "distance_mm" not in ds.rows[0] and ds.generator["name"] == "jsl-import"
    assert ds.config["format"] == "msrc12" and ds.config["skipped"] == []
    assert [r.n_frames for r in recs] == [18, 18, 21, 30]
    np.testing.assert_array_equal(recs[0].skeleton_m, read_msrc12(MSRC)[0].skeleton_m)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no temp left


def test_import_skips_bad_inputs_when_asked(tmp_path):
    with pytest.raises(RealDataError, match="tagstream"):
        import_dataset(FIX / "msrc12", tmp_path / "a", format="msrc12")
    assert not (tmp_path / "a").exists()                # nothing half-written
    assert not list(tmp_path.iterdir())
    out = import_dataset(FIX / "msrc12", tmp_path / "b", format="msrc12", on_error="skip")
    ds = Dataset.open(out)
    assert len(ds) == 3
    (skip,) = ds.config["skipped"]
    assert skip["source"] == "P2_1_12A_p21.csv" and "tagstream" in skip["error"]


def test_import_ntu_text_and_capture(tmp_path):
    ds, recs = _load_all(import_dataset(FIX / "ntu", tmp_path / "ntu", format="ntu"))
    assert ds.rows[0]["sign"] == "A010" and ds.rows[0]["subject"] == "P003"
    assert ds.rows[0]["camera"] == 2 and ds.rows[0]["body_id"] == "72057594037931101"
    assert recs[0].n_frames == 36

    ds, recs = _load_all(import_dataset(FIX / "text_v2", tmp_path / "txt", format="text",
                                        **TEXT_V2))
    assert [(r["sign"], r["subject"], r["repetition"]) for r in ds.rows] == \
        [("hello", "03", 2), ("hello", "05", 1)]
    assert ds.config["skipped"] == [{"source": "notes.txt",
                                     "error": "file name does not match the pattern"}]
    assert ds.config["options"]["units"] == "mm"

    ds, recs = _load_all(import_dataset(FIX / "capture", tmp_path / "cap", format="capture"))
    assert [r["sign"] for r in ds.rows] == ["arigatou", "konnichiwa"]
    assert ds.rows[0]["distance_mm"] == 1800.0 and "distance_mm" not in ds.rows[1]
    assert ds.rows[0]["source"] == "kinect_v1_packed" and ds.rows[0]["has_depth"] is True
    assert recs[0].depth_mm.shape == (5, 60, 80) and recs[0].user_mask.any()
    one = import_dataset(FIX / "capture" / "kinect_v1_packed", tmp_path / "one",
                         format="capture")
    assert len(Dataset.open(one)) == 1


def test_import_refuses_foreign_folders_and_replaces_only_its_own(tmp_path):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("keep me")
    with pytest.raises(RealDataError, match="not empty") as err:
        import_dataset(FIX / "ntu", foreign, format="ntu")
    assert "\n" not in str(err.value)
    assert (foreign / "thesis.tex").read_text() == "keep me"
    empty = tmp_path / "empty"
    empty.mkdir()
    assert len(Dataset.open(import_dataset(FIX / "ntu", empty, format="ntu"))) == 1
    with pytest.raises(RealDataError, match="earlier import"):
        import_dataset(FIX / "ntu", empty, format="ntu")
    import_dataset(FIX / "ntu", empty, format="ntu", body="all", overwrite=True)
    ds = Dataset.open(empty)
    assert len(ds) == 2 and ds.rows[1]["file"].endswith("_b1.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "foreign"]


def test_import_needs_a_sign(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(FIX / "text_v2" / "s03_hello_r2.txt", src / "take1.txt")
    opts = {k: v for k, v in TEXT_V2.items() if k != "pattern"}
    with pytest.raises(RealDataError, match="no sign label"):
        import_dataset(src, tmp_path / "out", format="text", **opts)
    out = import_dataset(src, tmp_path / "out", format="text", labels={"sign": "hello"}, **opts)
    assert Dataset.open(out).rows[0]["subject"] is None


def test_imported_skeletons_feed_the_recognizer(tmp_path):
    from jsl.recognizer.features import extract_frames
    from jsl.recognizer.config import HmmConfig
    from jsl.recognizer.pipeline import SignRecognizer
    out = import_dataset(FIX / "msrc12", tmp_path / "ds", format="msrc12", missing_tags="whole")
    ds, recs = _load_all(out)
    frames = extract_frames(recs[1])
    assert frames.hand is None and np.isfinite(frames.arm).all()
    model = SignRecognizer.preset("paper", subset="arm",
                                  hmm=HmmConfig(n_states=2, n_mix=1, n_iter=5))
    model.fit(recs, [r["sign"] for r in ds.rows])
    assert set(model.predict(recs)) <= {"G5", "G12"}


def test_recognizer_never_imports_the_simulator():
    code = ("import sys, jsl.core.readers; "
            "bad = [m for m in ('sim', 'mujoco') if m in sys.modules]; "
            "sys.exit(f'imported {bad}' if bad else 0)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[2])
    assert res.returncode == 0, res.stderr + res.stdout


def test_errors_are_value_errors_with_one_line():
    assert issubclass(RealDataError, RecordingError) and issubclass(RealDataError, ValueError)
    with pytest.raises(ValueError) as err:
        read_msrc12(FIX / "msrc12_bad" / "P1_2_3_p02.csv")
    assert "\n" not in str(err.value)
    assert json.dumps(str(err.value))


def test_one_module_per_format_behind_one_registry_without_a_circle():
    import ast

    from jsl.core import readers
    from jsl.core.readers import READERS
    assert tuple(READERS) == FORMATS
    folder = Path(readers.__file__).parent
    for name, reader in READERS.items():
        assert reader.name == name and reader.sign_hint and reader.options
        assert (folder / f"{name}.py").is_file()
    # A format module imports the shared part and jsl.core, never another format or the
    # package (the registry imports them, so either would be a circle).
    for path in sorted(folder.glob("*.py")):
        if path.name == "__init__.py":
            continue
        siblings = {node.module for node in ast.walk(ast.parse(path.read_text()))
                    if isinstance(node, ast.ImportFrom) and node.level == 1}
        allowed = set() if path.name == "_common.py" else {"_common"}
        assert siblings <= allowed, f"{path.name} imports {siblings - allowed}"
