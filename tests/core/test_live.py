"""The live source: a capture folder read while it is being written."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from jsl.core.live import CaptureFolder, CaptureWriter
from jsl.core.recording import Intrinsics, RecordingError

INTR = Intrinsics(width=8, height=6, fx=7.0, fy=7.0, cx=4.0, cy=3.0)


def _frames(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        sk = rng.uniform(-0.5, 0.5, (20, 3)).astype(np.float32)
        sk[:, 2] += 2.0
        yield (sk, np.full(20, 2, np.uint8), rng.integers(500, 4000, (6, 8)).astype(np.uint16),
               rng.random((6, 8)) < 0.5)


def _write_slowly(folder, frames, *, delay_s=0.01, end=True):
    writer = CaptureWriter(folder, fps=30.0, intrinsics=INTR)
    for frame in frames:
        time.sleep(delay_s)
        writer.write(*frame)
    if end:
        writer.close()


def test_frames_arrive_in_order_while_being_written_and_stop_at_end(tmp_path):
    folder = tmp_path / "capture"
    sent = list(_frames(25))
    writer = threading.Thread(target=_write_slowly, args=(folder, sent))
    writer.start()
    while not (folder / "capture.json").exists():      # the reader may start first
        time.sleep(0.001)
    with CaptureFolder(folder, timeout_s=5.0) as capture:
        assert capture.fps == 30.0 and capture.intrinsics == INTR and capture.has_depth
        got = list(capture)
    writer.join()
    assert capture.n_frames == len(got) == 25
    for (a_sk, a_ts, a_d, a_m), (b_sk, b_ts, b_d, b_m) in zip(sent, got):
        assert np.array_equal(a_sk, b_sk) and np.array_equal(a_ts, b_ts)
        assert np.array_equal(a_d, b_d) and np.array_equal(a_m, b_m)


def test_a_stalled_capture_and_a_missing_header_time_out_with_one_line(tmp_path):
    with pytest.raises(RecordingError, match="no capture.json after 0.1 s"):
        CaptureFolder(tmp_path, timeout_s=0.1)
    folder = tmp_path / "stalled"
    _write_slowly(folder, _frames(3), delay_s=0.0, end=False)
    capture = CaptureFolder(folder, timeout_s=0.2)
    with pytest.raises(RecordingError, match="no frame 3 after 0.2 s .*without writing 'end'"):
        list(capture)
    assert capture.n_frames == 3


def test_a_bad_frame_is_named(tmp_path):
    folder = tmp_path / "capture"
    writer = CaptureWriter(folder, fps=30.0, intrinsics=INTR)
    sk, ts, depth, mask = next(_frames(1))
    writer.write(sk, ts, depth[:, :4], mask[:, :4])               # wrong image size
    writer.close()
    with pytest.raises(RecordingError, match=r"000000\.npz: depth_mm frames are 4x6"):
        list(CaptureFolder(folder, timeout_s=1.0))
    (folder / "capture.json").write_text('{"format": "jsl-capture", "format_version": 7}')
    with pytest.raises(RecordingError, match="format_version 7"):
        CaptureFolder(folder, timeout_s=1.0)
