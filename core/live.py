"""A live source: the frames of a capture folder, read as a capture program writes them.

A capture program (a Kinect SDK bridge, a replay tool, :class:`CaptureWriter`) writes::

    CAPTURE/capture.json        {"format": "jsl-capture", "format_version": 1,
                                 "fps": 30.0, "intrinsics": [w, h, fx, fy, cx, cy] or null}
    CAPTURE/frames/000000.npz   skeleton_m (20, 3) float32, tracking_state (20,) uint8,
    CAPTURE/frames/000001.npz   and, with intrinsics, depth_mm (H, W) uint16 and
    ...                         user_mask (H, W) bool: one frame each, in the axes and
                                units of :mod:`jsl.core.recording`
    CAPTURE/end                 written last: no more frames

each file written under another name and renamed into place, so a reader never sees half
of one. :class:`CaptureFolder` yields the frames in order as they appear (polling), one
frame in memory at a time, each checked as :class:`~jsl.core.recording.Recording` checks
a recording, and stops at ``end``; it is what ``jsl recognize MODEL CAPTURE --stream``
reads when CAPTURE is a folder.
"""

from __future__ import annotations

import json
import os
import time
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .recording import Intrinsics, Recording, RecordingError

__all__ = ["CaptureFolder", "CaptureWriter", "CAPTURE_FORMAT"]

#: ``format`` of ``capture.json``.
CAPTURE_FORMAT = "jsl-capture"
_VERSION = 1
#: How often the folder is looked at while waiting for the next frame.
_POLL_S = 0.005

Frame = tuple[NDArray[np.float32], NDArray[np.uint8], NDArray[np.uint16] | None,
              NDArray[np.bool_] | None]


def _frame_path(root: Path, index: int) -> Path:
    return root / "frames" / f"{index:06d}.npz"


class CaptureFolder:
    """The frames of a capture folder, in order, as they are written (module docstring).

    Parameters
    ----------
    path
        The capture folder.
    timeout_s
        How long to wait for ``capture.json`` or for the next frame before giving up
        with a :class:`~jsl.core.recording.RecordingError` (the capture program stalled
        or died without writing ``end``).

    Attributes
    ----------
    fps : float
    intrinsics : Intrinsics or None
    has_depth : bool
        Whether the frames carry depth and mask (the capture has intrinsics).
    n_frames : int
        Frames read so far.
    """

    def __init__(self, path: str | os.PathLike[str], *, timeout_s: float = 30.0):
        self.path = Path(path)
        self.timeout_s = float(timeout_s)
        self.n_frames = 0
        header = self._wait_for(self.path / "capture.json", "capture.json", until_end=False)
        try:
            info = json.loads(header.read_text())
            if not isinstance(info, dict) or info.get("format") != CAPTURE_FORMAT:
                raise ValueError(f"not a {CAPTURE_FORMAT} header")
            if info.get("format_version") != _VERSION:
                raise ValueError(f"format_version {info.get('format_version')!r} is not "
                                 f"{_VERSION}")
            self.fps = float(info["fps"])
            intr = info.get("intrinsics")
            self.intrinsics = None if intr is None else Intrinsics.from_array(np.asarray(intr))
        except (ValueError, KeyError, TypeError) as exc:
            raise RecordingError(f"{header}: {exc}") from None
        self.has_depth = self.intrinsics is not None
        # a zero-frame recording checks fps and intrinsics the way every frame is checked
        self._check(np.zeros((1, 20, 3), np.float32), np.zeros((1, 20), np.uint8),
                    None, None, header)

    def _wait_for(self, file: Path, what: str, *, until_end: bool = True) -> Path | None:
        """``file`` once it exists; None when ``end`` is there and ``file`` is not (the
        writer renames a frame into place before it writes ``end``)."""
        deadline = time.monotonic() + self.timeout_s
        while True:
            if file.exists():
                return file
            if until_end and (self.path / "end").exists():
                return file if file.exists() else None
            if time.monotonic() > deadline:
                raise RecordingError(f"{self.path}: no {what} after {self.timeout_s:g} s "
                                     "(the capture stopped without writing 'end')")
            time.sleep(_POLL_S)

    def _check(self, sk, ts, depth, mask, source: Path) -> None:
        Recording(sk, ts, self.fps, intrinsics=self.intrinsics, depth_mm=depth,
                  user_mask=mask, source=str(source))

    def _read(self, file: Path) -> Frame:
        try:
            with np.load(file, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise RecordingError(f"{file}: unreadable frame ({exc})") from None
        try:
            sk, ts = arrays["skeleton_m"], arrays["tracking_state"]
        except KeyError as exc:
            raise RecordingError(f"{file}: frame has no {exc.args[0]}") from None
        depth, mask = arrays.get("depth_mm"), arrays.get("user_mask")
        if self.has_depth and (depth is None or mask is None):
            raise RecordingError(f"{file}: the capture has intrinsics but the frame has no "
                                 "depth_mm and user_mask")
        self._check(sk[None], ts[None], None if depth is None else depth[None],
                    None if mask is None else mask[None], file)
        return sk, ts, depth, mask

    def __iter__(self) -> Iterator[Frame]:
        while True:
            file = self._wait_for(_frame_path(self.path, self.n_frames),
                                  f"frame {self.n_frames}")
            if file is None:
                return
            frame = self._read(file)
            self.n_frames += 1
            yield frame

    def __enter__(self) -> CaptureFolder:
        return self

    def __exit__(self, *exc: object) -> None:
        pass


class CaptureWriter:
    """Write a capture folder frame by frame (what a capture program does; module docstring).

    Use it as a context manager: leaving the block writes ``end``::

        with CaptureWriter(folder, fps=30.0, intrinsics=intr) as capture:
            for skeleton_m, tracking_state, depth_mm, user_mask in frames:
                capture.write(skeleton_m, tracking_state, depth_mm, user_mask)
    """

    def __init__(self, path: str | os.PathLike[str], *, fps: float,
                 intrinsics: Intrinsics | None = None):
        self.path = Path(path)
        (self.path / "frames").mkdir(parents=True, exist_ok=False)
        self.n_frames = 0
        header: dict[str, Any] = {"format": CAPTURE_FORMAT, "format_version": _VERSION,
                                  "fps": float(fps),
                                  "intrinsics": None if intrinsics is None
                                  else intrinsics.to_array().tolist()}
        self._publish(self.path / "capture.json", json.dumps(header).encode())

    @staticmethod
    def _publish(file: Path, data: bytes) -> None:
        tmp = file.with_name(f".{file.name}.writing")
        tmp.write_bytes(data)
        os.replace(tmp, file)

    def write(self, skeleton_m, tracking_state, depth_mm=None, user_mask=None) -> None:
        """Append one frame (arrays of one frame's shapes; see the module docstring)."""
        arrays = {"skeleton_m": np.asarray(skeleton_m, np.float32),
                  "tracking_state": np.asarray(tracking_state, np.uint8)}
        if depth_mm is not None:
            arrays["depth_mm"] = np.asarray(depth_mm, np.uint16)
            arrays["user_mask"] = np.asarray(user_mask, np.bool_)
        file = _frame_path(self.path, self.n_frames)
        tmp = file.with_name(f".{file.name}.writing")
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmp, file)
        self.n_frames += 1

    def close(self) -> None:
        self._publish(self.path / "end", b"")

    def __enter__(self) -> CaptureWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
