"""Lazy frames: a sequence file read chunk by chunk equals the whole file, in bounded memory."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import zipfile
import zlib

import numpy as np
import pytest

from jsl.core.recording import (JOINTS, TRACKED, FrameReader, Intrinsics, Recording,
                                RecordingError, load_recording, recording_nbytes,
                                save_recording)
from jsl_synth import make_recording


def _long_recording(n_frames: int, width: int = 64, height: int = 48) -> Recording:
    """``n_frames`` frames of a still subject at 2 m, a moving blob in depth."""
    sk = np.zeros((n_frames, len(JOINTS), 3), np.float32)
    sk[..., 2] = 2.0
    sk[..., 1] = np.linspace(-0.8, 0.7, len(JOINTS))
    ts = np.full((n_frames, len(JOINTS)), TRACKED, np.uint8)
    depth = np.zeros((n_frames, height, width), np.uint16)
    t = np.arange(n_frames)
    depth[t, (t // 7) % height, t % width] = 1000 + t % 3000
    mask = depth > 0
    intr = Intrinsics(width, height, 57.0, 57.0, (width - 1) / 2, (height - 1) / 2)
    return Recording(sk, ts, 30.0, {"sign": "still"}, intr, depth, mask)


def test_frames_read_lazily_equal_the_loaded_recording(tmp_path):
    rec = _long_recording(150)                           # 3 chunks of 64, the last short
    path = save_recording(tmp_path / "a.npz", rec)
    whole = load_recording(path)
    with FrameReader(path) as frames:
        assert frames.has_depth and frames.n_frames == 150
        got = list(frames)
    assert len(got) == 150
    for t in (0, 63, 64, 149):
        sk, ts, depth, mask = got[t]
        np.testing.assert_array_equal(sk, whole.skeleton_m[t])
        np.testing.assert_array_equal(ts, whole.tracking_state[t])
        np.testing.assert_array_equal(depth, whole.depth_mm[t])
        np.testing.assert_array_equal(mask, whole.user_mask[t])
    with np.load(path) as npz:
        assert recording_nbytes(path) == sum(npz[k].nbytes for k in npz.files)


def test_level_1_deflates_with_isal_into_a_standard_zip(tmp_path):
    """The default level deflates with ISA-L, not zlib, and any zip reader reads it."""
    rng = np.random.default_rng(0)
    rec = _long_recording(20)
    rec.depth_mm[:] = 2000 + rng.integers(0, 40, rec.depth_mm.shape)   # noisy, like depth
    fast = save_recording(tmp_path / "fast.npz", rec)
    slow = save_recording(tmp_path / "slow.npz", rec, compresslevel=2)
    with zipfile.ZipFile(fast) as zf:
        assert zf.testzip() is None                          # every member's CRC
        data = zf.read("depth_mm.npy")
        assert zf.getinfo("depth_mm.npy").compress_type == zipfile.ZIP_DEFLATED
    zlib1 = zlib.compressobj(1, zlib.DEFLATED, -15)
    assert zlib1.compress(data) + zlib1.flush() not in fast.read_bytes()   # not zlib's
    with np.load(fast) as npz, np.load(slow) as ref:
        for key in ref.files:
            np.testing.assert_array_equal(npz[key], ref[key])
    np.testing.assert_array_equal(load_recording(fast).depth_mm, rec.depth_mm)


def test_a_corrupt_depth_member_is_a_one_line_error_naming_the_file(tmp_path):
    path = save_recording(tmp_path / "a.npz", _long_recording(100), compresslevel=0)
    with zipfile.ZipFile(path) as zf:
        info = zf.getinfo("depth_mm.npy")
    data = bytearray(path.read_bytes())
    data[info.header_offset + 30 + len(info.filename) + 400] ^= 0x01   # a low byte of a frame
    bad = tmp_path / "bad.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(RecordingError, match=r"bad\.npz: corrupt sequence file"):
        with FrameReader(bad) as frames:
            for _ in frames:
                pass


def test_depth_of_the_wrong_frame_size_is_refused_before_any_frame(tmp_path):
    rec = make_recording("circle", 10, seed=2)
    path = save_recording(tmp_path / "a.npz", rec)
    arrays = dict(np.load(path))
    arrays["intrinsics"] = np.array([160, 120, 100.0, 100.0, 79.5, 59.5])
    odd = tmp_path / "odd.npz"
    np.savez(odd, **arrays)
    with pytest.raises(RecordingError, match=r"odd\.npz: depth_mm must be uint16 of shape"):
        with FrameReader(odd) as frames:
            next(iter(frames))


def test_reading_a_long_recording_needs_far_less_memory_than_its_arrays(tmp_path):
    path = save_recording(tmp_path / "long.npz", _long_recording(20_000))
    frames_bytes = 20_000 * 64 * 48 * 3                   # depth + mask: 184 MB
    # Peak RSS of the child itself: VmHWM (ru_maxrss would start at this process's peak).
    script = textwrap.dedent("""
        import sys
        import numpy as np
        from jsl.core.recording import FrameReader

        def kib(key):
            return next(int(l.split()[1]) for l in open("/proc/self/status")
                        if l.startswith(key))
        before = kib("VmRSS:")
        n = total = 0
        with FrameReader(sys.argv[1]) as frames:
            for sk, ts, depth, mask in frames:
                total += int(depth.max()) + int(mask.sum())
                n += 1
        print(n, (kib("VmHWM:") - before) * 1024, total)
    """)
    out = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True,
                         text=True, timeout=120, check=True).stdout.split()
    n, growth_bytes = int(out[0]), int(out[1])
    assert n == 20_000
    # What grows is the skeleton (5 MB) and its checks' temporaries, plus a chunk of frames;
    # holding the depth alone would be 123 MB.
    assert growth_bytes < 0.25 * frames_bytes, (growth_bytes, frames_bytes)
