"""Stopping: SIGTERM or Ctrl-C ends the pool workers too, with one line and no output."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from jsl.core.dataset import write_manifest
from jsl.core.recording import Recording, save_recording
from jsl.core.workers import process_pool

sys.path.insert(0, str(Path(__file__).resolve().parent / "recognizer"))
from jsl_synth import make_recording  # noqa: E402


def _sleep(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def _running(pid: int) -> bool:
    """Whether the operating system still runs ``pid`` (a zombie does not count).

    ``Process.is_alive`` reports a child alive whenever ``waitpid`` fails, which it does
    for a child already reaped elsewhere (the pool's manager thread joins the same
    workers); the operating system is the one to ask."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except FileNotFoundError:               # gone meanwhile, or no /proc
        return not Path("/proc/self").exists()


def test_an_interrupt_inside_the_pool_ends_its_workers_at_once():
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        with process_pool(2) as pool:
            futures = [pool.submit(_sleep, 60.0) for _ in range(4)]
            procs = list(pool._processes.values())
            while not all(p.is_alive() for p in procs) or len(procs) < 2:
                time.sleep(0.05)
                procs = list(pool._processes.values())
            raise KeyboardInterrupt
    for p in procs:                                 # reaped: a join returns at once
        p.join(10.0)
    assert time.perf_counter() - t0 < 20.0          # not the 60 s of the running tasks
    assert not any(_running(p.pid) for p in procs)
    assert all(f.cancelled() or f.done() for f in futures)


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory) -> Path:
    """8 recordings of 300 frames (one rendered clip's frames repeated: cheap to write,
    slow enough to extract that the workers are still busy when the signal comes)."""
    root = tmp_path_factory.mktemp("stop") / "data"
    rows = []
    clips = {kind: make_recording(kind, 20, seed=k, sign=kind)
             for k, kind in enumerate(("circle", "updown"))}
    for subject in ("a", "b"):
        for k in range(4):
            kind = ("circle", "updown")[k % 2]
            c = clips[kind]
            rec = Recording(np.tile(c.skeleton_m, (15, 1, 1)),
                            np.tile(c.tracking_state, (15, 1)), c.fps, {"sign": kind},
                            c.intrinsics, np.tile(c.depth_mm, (15, 1, 1)),
                            np.tile(c.user_mask, (15, 1, 1)))
            file = f"sequences/{subject}_{k}.npz"
            save_recording(root / file, rec)
            rows.append({"file": file, "sign": kind, "subject": subject,
                         "distance_mm": 2000.0, "repetition": k // 2, "n_frames": rec.n_frames})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


def _stat(pid: int) -> list[str] | None:
    """Fields of ``/proc/PID/stat`` after the command name (state, ppid, ...), or None."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None


def _descendants(pid: int) -> list[int]:
    kids = [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()
            and (st := _stat(int(p.name))) is not None and int(st[1]) == pid]
    return kids + [d for k in kids for d in _descendants(k)]


def _running(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"


def _workers_of(pid: int, timeout_s: float) -> list[int]:
    """The pool's worker processes once both run (the resource tracker aside)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        kids = []
        for kid in _descendants(pid):
            try:
                cmd = (Path("/proc") / str(kid) / "cmdline").read_bytes()
            except OSError:
                continue
            if b"resource_tracker" not in cmd:
                kids.append(kid)
        if len(kids) >= 2:
            return kids
        time.sleep(0.1)
    raise AssertionError("the pool's workers never started")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_evaluate_stopped_by_a_signal_leaves_no_workers_and_no_output(tiny_dataset, tmp_path,
                                                                       signum):
    data = tiny_dataset
    out = tmp_path / "results.json"
    # the command starts with Ctrl-C's default action, as from a terminal's foreground:
    # a suite run as a background job has SIGINT ignored, a child inherits that, and
    # Python then never raises KeyboardInterrupt
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "jsl.cli", "evaluate", str(data), "--workers", "2",
             "--method", "proposed", "--json", str(out)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    finally:
        signal.signal(signal.SIGINT, previous)
    try:
        everyone = set(_workers_of(proc.pid, 60.0)) | set(_descendants(proc.pid))
        time.sleep(0.5)                           # the workers are importing or working
        proc.send_signal(signum)
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=60)
        stop_s = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    assert stop_s < 15.0, "waited for the running tasks instead of stopping them"
    assert err.strip().splitlines()[-1] == "jsl: interrupted"
    deadline = time.monotonic() + 10.0
    while any(map(_running, everyone)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in everyone if _running(pid)], "orphaned workers"
    assert "leaked semaphore" not in err
    assert not out.exists()
    assert not list(tmp_path.glob("*.json"))      # no partial file either (no fold finished)
