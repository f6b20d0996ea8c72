"""Hostile and clumsy input to the data contract: one clear error, never a traceback,
nothing read or written where it does not belong."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from jsl.core.atomic import NotARegularFileError, atomic_path
from jsl.core.dataset import Dataset, DatasetError, write_json_atomic, write_manifest
from jsl.core.recording import (JOINTS, Intrinsics, Recording, RecordingError, load_recording,
                                save_recording)


def _recording(n: int = 4, **kw) -> Recording:
    rng = np.random.default_rng(0)
    sk = (rng.normal(0, 0.2, (n, len(JOINTS), 3)) + [0, 0, 2.0]).astype(np.float32)
    args = dict(skeleton_m=sk, tracking_state=np.full((n, len(JOINTS)), 2, np.uint8), fps=30.0,
                meta={"sign": "meet"})
    args.update(kw)
    return Recording(**args)


def _dataset(root: Path, rows: list[dict]) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    (root / "manifest.json").write_text(json.dumps(
        {"format": "jsl-dataset", "format_version": 1, "generator": {}, "config": {},
         "sequences": rows}))
    return root


# ------------------------------------------------------------------ manifests

@pytest.mark.parametrize("file,problem", [
    ("../../outside/x.npz", "not a path inside"),
    ("/etc/passwd", "not a path inside"),
    ("sequences/../../x.npz", "not a path inside"),
    ("~/x.npz", "not a path inside"),
    ("a\\..\\x.npz", "not a path inside"),
    (17, "must be a path string"),
    (None, "must be a path string"),
    ("", "must be a path string"),
])
def test_manifest_paths_stay_inside_the_dataset(tmp_path, file, problem):
    (tmp_path / "outside").mkdir()
    save_recording(tmp_path / "outside" / "x.npz", _recording())
    root = _dataset(tmp_path / "ds" / "inner", [{"file": file, "sign": "meet"}])
    with pytest.raises(DatasetError, match=problem) as err:
        Dataset.open(root)
    assert "manifest.json" in str(err.value) and "\n" not in str(err.value)


def test_manifest_rows_are_unique_and_typed(tmp_path):
    row = {"file": "sequences/a.npz", "sign": "meet"}
    with pytest.raises(DatasetError, match="listed twice"):
        Dataset.open(_dataset(tmp_path / "a", [row, dict(row)]))
    with pytest.raises(DatasetError, match="'sign' must be"):
        Dataset.open(_dataset(tmp_path / "b", [{"file": "x.npz", "sign": 3}]))
    with pytest.raises(DatasetError, match="listed twice"):
        write_manifest(tmp_path / "c", [row, dict(row)], generator={}, config={})
    assert not (tmp_path / "c" / "manifest.json").exists()


@pytest.mark.parametrize("version", ["2", None, 1.5, True, [1]])
def test_manifest_version_must_be_an_integer(tmp_path, version):
    root = _dataset(tmp_path, [])
    doc = json.loads((root / "manifest.json").read_text())
    doc["format_version"] = version
    (root / "manifest.json").write_text(json.dumps(doc))
    with pytest.raises(DatasetError, match="format_version must be a whole number"):
        Dataset.open(root)


# ------------------------------------------------------------------ atomic writes

def test_atomic_write_refuses_what_is_not_a_regular_file(tmp_path):
    target = tmp_path / "fifo"
    os.mkfifo(target)
    with pytest.raises(NotARegularFileError, match="not a regular file"):
        write_json_atomic(target, {"a": 1})
    assert stat.S_ISFIFO(target.stat().st_mode)
    (tmp_path / "dir").mkdir()
    with pytest.raises(NotARegularFileError, match="a directory"):
        write_json_atomic(tmp_path / "dir", {"a": 1})
    assert list(tmp_path.iterdir()) == [target, tmp_path / "dir"] or \
        sorted(p.name for p in tmp_path.iterdir()) == ["dir", "fifo"]


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_atomic_write_leaves_device_nodes_alone():
    with pytest.raises(NotARegularFileError):
        with atomic_path("/dev/full") as tmp:
            tmp.write_text("x")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_atomic_write_goes_through_a_symlink(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("{}")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    write_json_atomic(link, {"a": 1})
    assert link.is_symlink() and json.loads(real.read_text()) == {"a": 1}


def test_atomic_write_keeps_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        write_json_atomic(tmp_path / "x.json", {})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "x.json").stat().st_mode) == 0o640


# ------------------------------------------------------------------ recordings

def _write_npz(path: Path, arrays: dict) -> Path:
    np.savez(path, **arrays)
    return path


def _valid_arrays() -> dict:
    rec = _recording()
    return {"skeleton_m": rec.skeleton_m, "tracking_state": rec.tracking_state,
            "fps": np.float64(30.0), "meta": np.asarray(json.dumps({"sign": "meet"}))}


@pytest.mark.parametrize("change,problem", [
    ({"meta": np.asarray(json.dumps({"format_version": "1"}))}, "format_version must be"),
    ({"fps": np.array([30.0, 30.0])}, "fps must be one number"),
    ({"fps": np.float64(np.nan)}, "fps must be a positive"),
    ({"intrinsics": np.array([320, 240, np.nan, 285.6, 159.5, 119.5])}, "finite"),
    ({"meta": np.asarray("[1, 2]")}, "not a JSON object"),
])
def test_sequence_files_with_wrong_types_are_refused(tmp_path, change, problem):
    path = _write_npz(tmp_path / "x.npz", {**_valid_arrays(), **change})
    with pytest.raises(RecordingError, match=problem) as err:
        load_recording(path)
    assert str(path) in str(err.value)


def test_a_plain_npy_named_npz_is_refused(tmp_path):
    path = tmp_path / "x.npz"
    with open(path, "wb") as f:
        np.save(f, np.zeros(3))
    with pytest.raises(RecordingError, match="single array"):
        load_recording(path)


@pytest.mark.parametrize("edit,problem", [
    (lambda sk: sk.__setitem__((Ellipsis, 2), -1.0), "behind the sensor"),
    (lambda sk: sk.__setitem__((0, 3), 1e30), "beyond any Kinect"),
])
def test_impossible_geometry_is_refused(edit, problem):
    rec = _recording()
    sk = rec.skeleton_m.copy()
    edit(sk)
    with pytest.raises(RecordingError, match=problem):
        _recording(skeleton_m=sk)


def test_depth_beyond_range_is_refused():
    intr = Intrinsics(8, 6, 5.0, 5.0, 3.5, 2.5)
    with pytest.raises(RecordingError, match="beyond any Kinect's range"):
        _recording(intrinsics=intr, depth_mm=np.full((4, 6, 8), 65535, np.uint16))


def test_untracked_joints_may_be_anywhere():
    rec = _recording()
    sk, ts = rec.skeleton_m.copy(), rec.tracking_state.copy()
    sk[:, 5] = 0.0                         # SDK: a not-tracked joint reads (0, 0, 0)
    ts[:, 5] = 0
    assert _recording(skeleton_m=sk, tracking_state=ts).n_frames == 4


# ------------------------------------------------------------------ fuzz

def _mutations(data: bytes, rng: np.random.Generator, n: int):
    for _ in range(n):
        kind = rng.integers(4)
        b = bytearray(data)
        if kind == 0:                                       # truncate
            yield bytes(b[: rng.integers(len(b))])
        elif kind == 1:                                     # flip bytes
            for i in rng.integers(0, len(b), size=rng.integers(1, 16)):
                b[i] = int(rng.integers(256))
            yield bytes(b)
        elif kind == 2:                                     # random bytes
            yield rng.bytes(int(rng.integers(0, 4096)))
        else:                                               # zip with a swapped member
            yield None


def test_fuzzed_sequence_files_give_one_line_errors(tmp_path):
    """Random bytes, truncations, byte flips and type/shape swaps of members: every outcome
    is a valid recording or a one-line RecordingError naming the file."""
    rng = np.random.default_rng(20261217)
    good = tmp_path / "good.npz"
    save_recording(good, _recording(), compresslevel=0)
    data = good.read_bytes()
    swaps = [{"skeleton_m": np.zeros((4, 20))}, {"tracking_state": np.full((4, 20), 7)},
             {"skeleton_m": np.array(["a"] * 240).reshape(4, 20, 3)},
             {"fps": np.asarray("thirty")}, {"meta": np.zeros(3)},
             {"tracking_state": np.zeros((3, 20), np.uint8)},
             {"depth_mm": np.zeros((4, 6, 8), np.float32)}]
    outcomes = {"ok": 0, "error": 0}
    for i, blob in enumerate(_mutations(data, rng, 300)):
        path = tmp_path / f"f{i}.npz"
        if blob is None:
            _write_npz(path, {**_valid_arrays(), **swaps[i % len(swaps)]})
        else:
            path.write_bytes(blob)
        try:
            load_recording(path)
            outcomes["ok"] += 1
        except RecordingError as exc:
            msg = str(exc)
            assert msg.startswith(str(path)) and "\n" not in msg, msg
            outcomes["error"] += 1
    assert outcomes["error"] > 200


def test_fuzzed_manifests_give_one_line_errors(tmp_path):
    rng = np.random.default_rng(7)
    good = json.dumps({"format": "jsl-dataset", "format_version": 1, "generator": {},
                       "config": {}, "sequences": [{"file": "sequences/a.npz", "sign": "meet"}]})
    values = [None, 1, -1, 2.5, "x", "../x", [], {}, [1], {"file": 1}, True]
    keys = ["format", "format_version", "generator", "config", "sequences"]
    for i in range(200):
        root = tmp_path / f"d{i}"
        root.mkdir()
        if i % 2:
            doc = json.loads(good)
            doc[keys[rng.integers(len(keys))]] = values[rng.integers(len(values))]
            text = json.dumps(doc)
        else:
            b = bytearray(good.encode())
            text = bytes(b[: rng.integers(len(b))]).decode(errors="replace")
        (root / "manifest.json").write_text(text)
        try:
            Dataset.open(root)
        except DatasetError as exc:
            assert "\n" not in str(exc) and "manifest.json" in str(exc), str(exc)
