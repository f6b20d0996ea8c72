"""The one input type of the recognizer, and its on-disk form.

A :class:`Recording` is what a Kinect v1 session gives: depth frames, the user
(player) mask, a 20-joint skeleton with tracking states, the depth camera's
intrinsics, the frame rate and labels. The simulator writes it, real-data importers
produce it, and every recognizer stage reads it.

Conventions (the Kinect SDK's, see ``shared/reference/kinect-formats.md``):

- Skeleton space: metres, origin at the depth sensor, +y up, +z away from the
  sensor, +x towards the sensor's left (the subject's right when facing it).
- Depth image: mirrored like the SDK's, planar z in millimetres, 0 = no reading.
  A point projects as ``u = cx + fx * X / Z``, ``v = cy - fy * Y / Z`` with pixel
  index ``i`` centred on ``u = i`` (so ``cx = (W - 1) / 2`` for a centred camera;
  the SDK writes ``W / 2`` in its pixel-corner convention, half a pixel away).
- Joint order and names: :data:`JOINTS` (``NUI_SKELETON_POSITION_INDEX``).
- Tracking states: 0 not tracked, 1 inferred, 2 tracked.

File format (one ``.npz`` per sequence, read with ``allow_pickle=False``):

=====================  ==================  ========  =====================================
key                    shape               dtype     meaning
=====================  ==================  ========  =====================================
``skeleton_m``         (T, 20, 3)          float32   reported joints, skeleton space
``tracking_state``     (T, 20)             uint8     0 / 1 / 2 per joint
``fps``                ()                  float64   frames per second
``meta``               ()                  str       JSON object: labels and parameters
``intrinsics``         (6,)                float64   width, height, fx, fy, cx, cy (optional)
``depth_mm``           (T, H, W)           uint16    planar z, 0 = no reading (optional)
``user_mask``          (T, H, W)           bool      pixels of the tracked person (optional)
``skeleton_px``        (T, 20, 2)          float32   (u, v) of ``skeleton_m`` (optional)
``skeleton_clean_m``   (T, 20, 3)          float32   ground truth (simulator only)
``skeleton_clean_px``  (T, 20, 2)          float32   ground truth (simulator only)
=====================  ==================  ========  =====================================
"""

from __future__ import annotations

import json
import math
import os
import zipfile
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from isal import isal_zlib
from numpy.typing import NDArray

from .atomic import atomic_path

__all__ = [
    "JOINTS",
    "JOINT_INDEX",
    "BONES",
    "NOT_TRACKED",
    "INFERRED",
    "TRACKED",
    "FORMAT_VERSION",
    "Intrinsics",
    "Recording",
    "RecordingError",
    "save_recording",
    "load_recording",
    "check_format_version",
    "FrameReader",
    "recording_nbytes",
    "read_npy_header",
]

#: Kinect SDK v1 joint order (``NUI_SKELETON_POSITION_INDEX``).
JOINTS: tuple[str, ...] = (
    "HIP_CENTER", "SPINE", "SHOULDER_CENTER", "HEAD",
    "SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT",
    "SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT",
    "HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT", "FOOT_LEFT",
    "HIP_RIGHT", "KNEE_RIGHT", "ANKLE_RIGHT", "FOOT_RIGHT",
)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(JOINTS)}
#: The 19 bones of the SDK's SkeletonBasics sample, as (parent, child) joint indices.
BONES: tuple[tuple[int, int], ...] = tuple(
    (JOINT_INDEX[a], JOINT_INDEX[b]) for a, b in (
        ("HEAD", "SHOULDER_CENTER"), ("SHOULDER_CENTER", "SHOULDER_LEFT"),
        ("SHOULDER_CENTER", "SHOULDER_RIGHT"), ("SHOULDER_CENTER", "SPINE"),
        ("SPINE", "HIP_CENTER"), ("HIP_CENTER", "HIP_LEFT"), ("HIP_CENTER", "HIP_RIGHT"),
        ("SHOULDER_LEFT", "ELBOW_LEFT"), ("ELBOW_LEFT", "WRIST_LEFT"), ("WRIST_LEFT", "HAND_LEFT"),
        ("SHOULDER_RIGHT", "ELBOW_RIGHT"), ("ELBOW_RIGHT", "WRIST_RIGHT"),
        ("WRIST_RIGHT", "HAND_RIGHT"), ("HIP_LEFT", "KNEE_LEFT"), ("KNEE_LEFT", "ANKLE_LEFT"),
        ("ANKLE_LEFT", "FOOT_LEFT"), ("HIP_RIGHT", "KNEE_RIGHT"), ("KNEE_RIGHT", "ANKLE_RIGHT"),
        ("ANKLE_RIGHT", "FOOT_RIGHT")))
NOT_TRACKED, INFERRED, TRACKED = 0, 1, 2

#: Version of the ``.npz`` layout above; bump it when a key changes meaning.
FORMAT_VERSION = 1
#: Farther than any Kinect measures (v1 and v2 read to about 8 m): a joint or depth value
#: beyond this is a broken file, not a far subject.
MAX_RANGE_MM = 20_000


class RecordingError(ValueError):
    """A recording file or array is malformed; the message names the file and the problem."""


@dataclass(frozen=True, slots=True)
class Intrinsics:
    """Pinhole intrinsics of a depth image in the SDK's mirrored convention.

    ``fx, fy, cx, cy`` are pixels; pixel index ``i`` is centred on coordinate ``i``.
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        values = (self.width, self.height, self.fx, self.fy, self.cx, self.cy)
        if not all(isinstance(v, (int, float, np.integer, np.floating)) and math.isfinite(v)
                   for v in values):
            raise ValueError(f"intrinsics must be finite numbers, got {values}")
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"image size must be positive, got {self.width}x{self.height}")
        if not (self.fx > 0 and self.fy > 0):
            raise ValueError(f"focal lengths must be positive, got fx={self.fx}, fy={self.fy}")

    @classmethod
    def from_array(cls, values: NDArray[np.float64]) -> Intrinsics:
        v = np.asarray(values)
        if v.dtype.kind not in "fiu":
            raise ValueError(f"intrinsics must be real numbers, got dtype {v.dtype}")
        v = v.astype(np.float64).reshape(6)
        if not np.isfinite(v).all():
            raise ValueError(f"intrinsics must be finite numbers, got {v.tolist()}")
        w, h, fx, fy, cx, cy = (float(x) for x in v)
        return cls(int(w), int(h), fx, fy, cx, cy)

    def to_array(self) -> NDArray[np.float64]:
        return np.array([self.width, self.height, self.fx, self.fy, self.cx, self.cy], np.float64)

    def project(self, points_m: NDArray[np.floating]) -> NDArray[np.float64]:
        """Skeleton-space points of shape (..., 3) to pixel coordinates (..., 2) as (u, v).

        Points with z <= 0 give NaN.
        """
        p = np.asarray(points_m, dtype=np.float64)
        z = np.where(p[..., 2] > 0, p[..., 2], np.nan)
        u = self.cx + self.fx * p[..., 0] / z
        v = self.cy - self.fy * p[..., 1] / z
        return np.stack([u, v], axis=-1)

    def mm_per_px(self, depth_mm: float | NDArray[np.floating]) -> float | NDArray[np.floating]:
        """Side of one pixel on a fronto-parallel plane at ``depth_mm`` (the paper's x_world)."""
        return np.asarray(depth_mm) / self.fx


@dataclass(frozen=True, slots=True)
class Recording:
    """One signed sequence from a (real or simulated) Kinect; see the module docstring."""

    skeleton_m: NDArray[np.float32]
    tracking_state: NDArray[np.uint8]
    fps: float
    meta: dict[str, Any] = field(default_factory=dict)
    intrinsics: Intrinsics | None = None
    depth_mm: NDArray[np.uint16] | None = None
    user_mask: NDArray[np.bool_] | None = None
    skeleton_clean_m: NDArray[np.float32] | None = None
    source: str = "<memory>"

    def __post_init__(self) -> None:
        def fail(problem: str) -> None:
            raise RecordingError(f"{self.source}: {problem}")

        sk = self.skeleton_m
        if not isinstance(sk, np.ndarray) or sk.ndim != 3 or sk.shape[1:] != (len(JOINTS), 3):
            fail(f"skeleton_m must have shape (T, 20, 3), got {getattr(sk, 'shape', type(sk))}")
        n = sk.shape[0]
        if n < 1:
            fail("recording has no frames")
        if not np.issubdtype(sk.dtype, np.floating):
            fail(f"skeleton_m must be floating point, got {sk.dtype}")
        ts = self.tracking_state
        if not isinstance(ts, np.ndarray) or ts.shape != (n, len(JOINTS)):
            fail(f"tracking_state must have shape ({n}, 20), got {getattr(ts, 'shape', type(ts))}")
        if ts.size and (ts.min() < 0 or ts.max() > TRACKED):
            fail("tracking_state values must be 0, 1 or 2")
        if not (isinstance(self.fps, (int, float, np.integer, np.floating))
                and math.isfinite(self.fps) and self.fps > 0):
            fail(f"fps must be a positive number, got {self.fps!r}")
        seen = ts > NOT_TRACKED
        joints = sk[seen]
        joints = joints[np.isfinite(joints).all(axis=-1)]   # NaN: a joint the reader lost
        if joints.size:
            if np.abs(joints).max() * 1000.0 > MAX_RANGE_MM:
                fail(f"skeleton_m has tracked joints {np.abs(joints).max():.3g} m from the "
                     f"sensor (beyond any Kinect's {MAX_RANGE_MM / 1000:g} m)")
            if not (joints[:, 2] > 0).any():
                fail("every tracked joint is behind the sensor (z <= 0); is z flipped?")
        if self.depth_mm is not None:
            d = self.depth_mm
            if d.dtype != np.uint16 or d.ndim != 3 or d.shape[0] != n:
                fail(f"depth_mm must be uint16 of shape ({n}, H, W), got {d.dtype} {d.shape}")
            if self.intrinsics is None:
                fail("depth_mm needs intrinsics")
            if d.size and int(d.max()) > MAX_RANGE_MM:
                fail(f"depth_mm reaches {int(d.max())} mm, beyond any Kinect's range "
                     f"({MAX_RANGE_MM} mm; 0 marks 'no reading')")
            if d.shape[1:] != (self.intrinsics.height, self.intrinsics.width):
                fail(f"depth_mm frames are {d.shape[2]}x{d.shape[1]} but intrinsics say "
                     f"{self.intrinsics.width}x{self.intrinsics.height}")
        if self.user_mask is not None:
            if self.depth_mm is None or self.user_mask.shape != self.depth_mm.shape:
                fail("user_mask must have the shape of depth_mm")
            if self.user_mask.dtype != np.bool_:
                fail(f"user_mask must be bool, got {self.user_mask.dtype}")
        if self.skeleton_clean_m is not None and self.skeleton_clean_m.shape != sk.shape:
            fail(f"skeleton_clean_m must have shape {sk.shape}, got {self.skeleton_clean_m.shape}")

    @property
    def n_frames(self) -> int:
        return int(self.skeleton_m.shape[0])

    @property
    def has_depth(self) -> bool:
        return self.depth_mm is not None

    @property
    def label(self) -> str | None:
        return self.meta.get("sign")

    def joint(self, name: str) -> NDArray[np.float32]:
        """Trajectory (T, 3) of one joint, by SDK name."""
        return self.skeleton_m[:, JOINT_INDEX[name]]


def save_recording(path: str | os.PathLike[str], rec: Recording, *,
                   skeleton_px: NDArray[np.float32] | None = None,
                   skeleton_clean_px: NDArray[np.float32] | None = None,
                   compresslevel: int = 1) -> Path:
    """Write ``rec`` to ``path`` atomically (temporary file in the same folder, then rename).

    ``compresslevel`` is zlib's (1 = fastest); depth frames dominate the file size. Level
    1 deflates with ISA-L (:func:`_deflate_fast`), the others with zlib.
    """
    path = Path(path)
    arrays: dict[str, NDArray[Any]] = {
        "skeleton_m": np.asarray(rec.skeleton_m, np.float32),
        "tracking_state": np.asarray(rec.tracking_state, np.uint8),
        "fps": np.asarray(rec.fps, np.float64),
        "meta": np.asarray(json.dumps({**rec.meta, "format_version": FORMAT_VERSION},
                                      sort_keys=True)),
    }
    optional = {
        "intrinsics": None if rec.intrinsics is None else rec.intrinsics.to_array(),
        "depth_mm": rec.depth_mm,
        "user_mask": rec.user_mask,
        "skeleton_clean_m": rec.skeleton_clean_m,
        "skeleton_px": skeleton_px,
        "skeleton_clean_px": skeleton_clean_px,
    }
    arrays.update({k: np.asarray(v) for k, v in optional.items() if v is not None})
    with atomic_path(path) as tmp, zipfile.ZipFile(
            tmp, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=compresslevel) as zf:
        for key, value in arrays.items():
            with zf.open(f"{key}.npy", "w", force_zip64=True) as member:
                if compresslevel == 1:
                    _deflate_fast(member)
                np.lib.format.write_array(member, np.require(value, requirements="C"),
                                          allow_pickle=False)
    return path


def _deflate_fast(member: Any) -> None:
    """Deflate the zip member ``member``, just opened for writing, with ISA-L's level 1
    instead of zlib's: the same format (a raw deflate stream every zip reader inflates) in
    about a third of the CPU time, for depth frames within 5 % of the size.

    :mod:`zipfile` has no public hook for its compressor, so this replaces the zlib
    compressor its member writer holds (``_compressor``, Python 3.6 to 3.13); should
    that ever change, the member is written by zlib as before.
    """
    if isinstance(getattr(member, "_compressor", None), _ZLIB_COMPRESS):
        member._compressor = isal_zlib.compressobj(1, zlib.DEFLATED, -zlib.MAX_WBITS)


_ZLIB_COMPRESS = type(zlib.compressobj())
_REQUIRED = ("skeleton_m", "tracking_state", "fps", "meta")


def check_format_version(version: Any, newest: int, what: str,
                         error: type[Exception] = RecordingError) -> int:
    """``version`` of a file format, checked: a whole number this reader knows (at most
    ``newest``); else ``error`` with a message that starts with ``what``."""
    if not isinstance(version, int) or isinstance(version, bool):
        raise error(f"{what} must be a whole number, got {version!r}")
    if version > newest:
        raise error(f"{what} is {version}, newer than this reader ({newest})")
    return version
#: What a damaged archive raises while it is read (zlib: a corrupt deflate stream;
#: MemoryError: a header that declares an absurd array shape; RuntimeError: an
#: unsupported or encrypted zip member).
_BROKEN = (zipfile.BadZipFile, zlib.error, struct.error, ValueError, OSError, EOFError,
           MemoryError, RuntimeError)


def read_npy_header(stream: Any) -> tuple[tuple[int, ...], bool, np.dtype]:
    """Shape, Fortran order and dtype from the header of a ``.npy`` stream (a member of an
    ``.npz`` opened from its zip), leaving the stream at the data; nothing is allocated, so
    a reader can check the declared size first. ``ValueError`` for an unknown version."""
    version = np.lib.format.read_magic(stream)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(stream)
    if version == (2, 0):
        return np.lib.format.read_array_header_2_0(stream)
    raise ValueError(f"unsupported .npy version {version}")


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def load_recording(path: str | os.PathLike[str], *, with_depth: bool = True) -> Recording:
    """Read a sequence file written by :func:`save_recording` (never unpickles).

    ``with_depth=False`` skips the depth and mask arrays (skeleton-only use).
    Raises :class:`RecordingError` naming the file for a truncated, foreign or
    inconsistent file.
    """
    path = Path(path)
    src = str(path)
    try:
        npz = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise RecordingError(f"{src}: no such file") from None
    except _BROKEN as exc:
        raise RecordingError(f"{src}: not a readable sequence file ({_one_line(exc)})") from None
    if not isinstance(npz, np.lib.npyio.NpzFile):
        raise RecordingError(f"{src}: not a sequence file (a single array, not an .npz archive)")
    with npz:
        missing = [k for k in _REQUIRED if k not in npz.files]
        if missing:
            raise RecordingError(f"{src}: not a sequence file (missing {', '.join(missing)})")
        try:
            def get(key: str) -> NDArray[Any] | None:
                return npz[key] if key in npz.files else None

            meta = json.loads(str(npz["meta"][()]))
            if not isinstance(meta, dict):
                raise RecordingError(f"{src}: meta is not a JSON object")
            check_format_version(meta.get("format_version", FORMAT_VERSION), FORMAT_VERSION,
                                 f"{src}: meta.format_version", RecordingError)
            fps = npz["fps"]
            if fps.shape != () or fps.dtype.kind not in "fiu":
                raise RecordingError(f"{src}: fps must be one number, got shape {fps.shape} "
                                     f"{fps.dtype}")
            intr = get("intrinsics")
            skeleton = npz["skeleton_m"]
            if np.issubdtype(skeleton.dtype, np.floating) and not np.isfinite(skeleton).all():
                raise RecordingError(f"{src}: skeleton_m has NaN or infinite joints")
            return Recording(
                skeleton_m=skeleton,
                tracking_state=npz["tracking_state"],
                fps=float(fps[()]),
                meta=meta,
                intrinsics=None if intr is None else Intrinsics.from_array(intr),
                depth_mm=get("depth_mm") if with_depth else None,
                user_mask=get("user_mask") if with_depth else None,
                skeleton_clean_m=get("skeleton_clean_m"),
                source=src,
            )
        except RecordingError:
            raise
        except (*_BROKEN, KeyError, TypeError, OverflowError) as exc:
            raise RecordingError(f"{src}: corrupt sequence file ({_one_line(exc)})") from None


# ---------------------------------------------------------------------------- lazy frames

#: Frames read from the archive at a time by :class:`FrameReader`.
CHUNK_FRAMES = 64


class FrameReader:
    """The frames of a sequence file, read one chunk at a time (bounded memory).

    The skeleton arrays (a few hundred bytes a frame) are read whole and checked as
    :func:`load_recording` checks them; the depth and mask members are decompressed from
    the zip stream :data:`CHUNK_FRAMES` frames at a time, each chunk checked (shape,
    range) as it arrives, so a 100,000-frame file needs a few megabytes, not the
    tens of gigabytes of its arrays. Use it as a context manager::

        with FrameReader(path) as frames:
            for skeleton_m, tracking_state, depth_mm, user_mask in frames:
                ...

    Attributes
    ----------
    recording : Recording
        The file without depth and mask (skeleton, states, fps, meta, intrinsics).
    has_depth : bool
        Whether the file has depth frames (and they are read: ``with_depth=True``).
    """

    def __init__(self, path: str | os.PathLike[str], *, with_depth: bool = True,
                 chunk_frames: int = CHUNK_FRAMES):
        self.path = Path(path)
        self.recording = load_recording(self.path, with_depth=False)
        self.chunk_frames = max(1, int(chunk_frames))
        self._zip = zipfile.ZipFile(self.path)
        names = set(self._zip.namelist())
        self._members = [k for k in ("depth_mm", "user_mask")
                         if with_depth and f"{k}.npy" in names]
        if self._members and self.recording.intrinsics is None:
            self.close()
            raise RecordingError(f"{self.path}: depth_mm needs intrinsics")
        self.has_depth = "depth_mm" in self._members

    @property
    def n_frames(self) -> int:
        return self.recording.n_frames

    @property
    def intrinsics(self) -> Intrinsics | None:
        return self.recording.intrinsics

    def close(self) -> None:
        self._zip.close()

    def __enter__(self) -> FrameReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _open_member(self, key: str) -> tuple[Any, np.dtype, tuple[int, ...]]:
        """The member's stream positioned at its data, its dtype and frame shape."""
        src = self.path
        n = self.n_frames
        member = self._zip.open(f"{key}.npy")
        shape, fortran, dtype = read_npy_header(member)
        want = {"depth_mm": np.dtype(np.uint16), "user_mask": np.dtype(np.bool_)}[key]
        intr = self.recording.intrinsics
        frame = (intr.height, intr.width)
        if fortran or dtype != want or tuple(shape) != (n, *frame):
            raise RecordingError(f"{src}: {key} must be {want} of shape ({n}, {frame[0]}, "
                                 f"{frame[1]}), got {dtype} {tuple(shape)}")
        return member, dtype, frame

    def chunks(self) -> Iterator[tuple[int, dict[str, NDArray[Any]]]]:
        """``(first frame, {member: (k, H, W) array})`` per chunk of depth / mask frames."""
        if not self._members:
            return
        src = self.path
        try:
            opened = {k: self._open_member(k) for k in self._members}
            for start in range(0, self.n_frames, self.chunk_frames):
                k = min(self.chunk_frames, self.n_frames - start)
                out = {}
                for key, (member, dtype, frame) in opened.items():
                    size = k * frame[0] * frame[1] * dtype.itemsize
                    buf = member.read(size)
                    if len(buf) != size:
                        raise RecordingError(f"{src}: {key} is truncated at frame {start}")
                    out[key] = np.frombuffer(buf, dtype).reshape(k, *frame)
                depth = out.get("depth_mm")
                if depth is not None and int(depth.max()) > MAX_RANGE_MM:
                    raise RecordingError(f"{src}: depth_mm reaches {int(depth.max())} mm in "
                                         f"frames {start}-{start + k - 1}, beyond any Kinect's "
                                         f"range ({MAX_RANGE_MM} mm; 0 marks 'no reading')")
                yield start, out
            for member, _, _ in opened.values():
                member.read()                     # to the end: zipfile checks the CRC
        except RecordingError:
            raise
        except (*_BROKEN, KeyError) as exc:
            raise RecordingError(f"{src}: corrupt sequence file ({_one_line(exc)})") from None

    def __iter__(self) -> Iterator[tuple[NDArray[np.float32], NDArray[np.uint8],
                                         NDArray[np.uint16] | None, NDArray[np.bool_] | None]]:
        """``(skeleton_m (20, 3), tracking_state (20,), depth_mm (H, W) or None,
        user_mask (H, W) or None)`` per frame."""
        sk, ts = self.recording.skeleton_m, self.recording.tracking_state
        if not self._members:
            for t in range(self.n_frames):
                yield sk[t], ts[t], None, None
            return
        for start, chunk in self.chunks():
            depth, mask = chunk.get("depth_mm"), chunk.get("user_mask")
            for i in range(len(depth if depth is not None else mask)):
                t = start + i
                yield (sk[t], ts[t], None if depth is None else depth[i],
                       None if mask is None else mask[i])


def recording_nbytes(path: str | os.PathLike[str]) -> int:
    """Bytes the arrays of a sequence file take in memory, from its headers alone."""
    path = Path(path)
    total = 0
    try:
        with zipfile.ZipFile(path) as zf:
            for name in zf.namelist():
                with zf.open(name) as member:
                    version = np.lib.format.read_magic(member)
                    read = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                            else np.lib.format.read_array_header_2_0)
                    shape, _, dtype = read(member)
                    total += math.prod(shape) * dtype.itemsize
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except _BROKEN as exc:
        raise RecordingError(f"{path}: not a readable sequence file ({_one_line(exc)})") \
            from None
    return total
