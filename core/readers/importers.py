"""Real Kinect data in: readers of public skeleton formats, and the dataset importer.

Every reader returns :class:`~jsl.core.recording.Recording` objects in the SDK v1
conventions of :mod:`jsl.core.recording` (metres, +x = the subject's right when
facing the sensor, +y up, +z away from the sensor; 20 joints in :data:`JOINTS`
order; tracking states 0 / 1 / 2). Skeleton-only formats give ``depth_mm=None`` and
``intrinsics=None``; the recognizer then uses arm features only.

Formats (``format=`` of :func:`read_any` and :func:`import_dataset`)
--------------------------------------------------------------------

``"capture"``
    A folder written by a person from a real Kinect / OpenNI / libfreenect session
    (depth PNGs, optional masks, a skeleton file, a ``recording.json`` sidecar); see
    :mod:`jsl.core.readers.capture`. A source folder is either one capture folder or a tree
    holding several (every folder with a ``recording.json``).
``"msrc12"``
    MSRC-12 gestures (Kinect v1): ``*.csv`` (timestamp + 20 joints x 4 per line) and
    ``*.tagstream`` action points. See :func:`read_msrc12` for how instances are cut.
``"ntu"``
    NTU RGB+D ``*.skeleton`` (Kinect v2, 25 joints, 0 / 1 / 2+ bodies per frame). See
    :func:`read_ntu` for the body selection.
``"text"``
    Generic text skeletons: one frame per line, J joints x 3 (or 4) numbers, joint
    order given by name. See :func:`read_text`.

Kinect v2 to v1 joints, by name (one table, :data:`V2_TO_V1`, used by every reader)
-------------------------------------------------------------------------------------

SpineBase→HIP_CENTER, SpineMid→SPINE, SpineShoulder→SHOULDER_CENTER (Neck is used
for SHOULDER_CENTER only when a file has no SpineShoulder), Head→HEAD, and
Shoulder/Elbow/Wrist/Hand/Hip/Knee/Ankle/Foot Left/Right→the v1 joint of the same name.
HandTip*, Thumb* (and Neck when SpineShoulder is present) are dropped. These are the
nearest equivalents, not identical joints. Names are matched ignoring case, ``_``,
``-`` and spaces and a ``JointType_`` / ``NUI_SKELETON_POSITION_`` prefix, so
``SpineBase``, ``SPINE_BASE``, ``JointType_SpineBase`` and ``HipCenter`` all work.
A v1 joint a file does not give is written as (0, 0, 0) with state 0 (not tracked).

Real-data defects and what the readers do
-----------------------------------------

=======================================  =================================================
defect                                   handling
=======================================  =================================================
frames with no tracked joint (all        state 0 everywhere; with ``trim_untracked=True``
zeros) at the start / end                (default) leading and trailing ones are removed
                                         (``meta["trimmed_frames"] = [lead, trail]``)
such frames in the middle                kept as not-tracked frames (the time axis stays
                                         uniform; the recognizer interpolates over them)
a file with no tracked frame at all      :class:`RealDataError` ("no tracked skeleton")
a joint at exactly (0, 0, 0), or NaN /   that joint: state 0 (not tracked), position 0
inf, inside a tracked frame
several bodies per frame (NTU, capture)  one body per recording, chosen by ``body=``
                                         (default ``"most_tracked"``), or ``"all"``
csv / label names differing in case      the label file is found case-insensitively
a missing MSRC-12 ``.tagstream``         :class:`RealDataError` (default), or
                                         ``missing_tags="whole"``: the whole file is one
                                         instance labelled from its file name
a line with the wrong number of values,  :class:`RealDataError` naming ``file:line``
or a value that is not a number
a tracking state other than 0, 1, 2      :class:`RealDataError` naming ``file:line``
a mirrored skeleton (capture, text)      :class:`RealDataError` when SHOULDER_RIGHT is
                                         left of SHOULDER_LEFT in most frames (pass
                                         ``flip_x=True`` or fix the joint order), unless
                                         ``check_mirror=False``
=======================================  =================================================

Every error is a one-line :class:`RealDataError` (a ``ValueError``) naming the file.
"""

from __future__ import annotations

import inspect
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..dataset import MANIFEST_NAME, DatasetError, read_manifest, write_manifest
from ..recording import JOINT_INDEX, JOINTS, NOT_TRACKED, TRACKED, Recording, RecordingError, \
    save_recording

__all__ = [
    "RealDataError", "FORMATS", "V2_JOINTS", "V2_TO_V1", "UNITS",
    "v1_joint_name", "joint_mapping", "map_to_v1", "trim_untracked_frames",
    "select_bodies", "check_handedness", "fps_from_step",
    "MSRC12_GESTURES", "parse_msrc12_name", "msrc12_tick_to_us", "read_msrc12_tags",
    "action_point_windows", "read_msrc12",
    "parse_ntu_name", "read_ntu", "read_text",
    "source_files", "read_any", "import_dataset", "IMPORTER_VERSION",
]

#: Version of the importer's output (the manifest's ``generator.version``).
IMPORTER_VERSION = 1
#: The ``format=`` values of :func:`read_any` and :func:`import_dataset`.
FORMATS: tuple[str, ...] = ("capture", "msrc12", "ntu", "text")
#: Metres per unit of the ``units=`` options.
UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}


class RealDataError(RecordingError):
    """Real data that cannot be read as given; the one-line message names the file (and
    line). A :class:`~jsl.core.recording.RecordingError`, hence a ``ValueError``."""


# --------------------------------------------------------------------------- joint names

#: Kinect SDK v2 joint order (``JointType``), as NTU RGB+D writes it.
V2_JOINTS: tuple[str, ...] = (
    "SpineBase", "SpineMid", "Neck", "Head",
    "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
    "ShoulderRight", "ElbowRight", "WristRight", "HandRight",
    "HipLeft", "KneeLeft", "AnkleLeft", "FootLeft",
    "HipRight", "KneeRight", "AnkleRight", "FootRight",
    "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight",
)
#: Kinect v2 joint → nearest v1 joint (None: no v1 counterpart). ``Neck`` fills
#: SHOULDER_CENTER only where no ``SpineShoulder`` is given (see :func:`joint_mapping`).
V2_TO_V1: dict[str, str | None] = {
    "SpineBase": "HIP_CENTER", "SpineMid": "SPINE", "SpineShoulder": "SHOULDER_CENTER",
    "Neck": "SHOULDER_CENTER", "Head": "HEAD",
    **{f"{part}{side}": f"{part.upper()}_{side.upper()}"
       for side in ("Left", "Right")
       for part in ("Shoulder", "Elbow", "Wrist", "Hand", "Hip", "Knee", "Ankle", "Foot")},
    "HandTipLeft": None, "ThumbLeft": None, "HandTipRight": None, "ThumbRight": None,
}
_FALLBACK_V2 = frozenset({"Neck"})
_PLACEHOLDERS = frozenset({"", "-", "_", "none", "skip"})


def _key(name: str) -> str:
    k = re.sub(r"[^A-Z0-9]", "", str(name).upper())
    for prefix in ("NUISKELETONPOSITION", "JOINTTYPE"):
        if k.startswith(prefix) and len(k) > len(prefix):
            k = k[len(prefix):]
    return k


# key -> (v1 name or None, priority): 0 a v1 name, 1 a v2 name, 2 a v2 fallback.
_NAME_TABLE: dict[str, tuple[str | None, int]] = {}
for _v2, _v1 in V2_TO_V1.items():
    _NAME_TABLE[_key(_v2)] = (_v1, 2 if _v2 in _FALLBACK_V2 else 1)
for _v1 in JOINTS:
    _NAME_TABLE[_key(_v1)] = (_v1, 0)
del _v1, _v2


def v1_joint_name(name: str) -> str | None:
    """The v1 joint (:data:`JOINTS`) a v1 or v2 joint name stands for; None if it has none.

    Raises ``ValueError`` for a name that is neither.
    """
    hit = _NAME_TABLE.get(_key(name))
    if hit is None:
        raise ValueError(f"unknown joint name {name!r}: use Kinect v1 names (HIP_CENTER, "
                         "SPINE, ...) or v2 names (SpineBase, SpineMid, ...)")
    return hit[0]


def joint_mapping(names: Sequence[str]) -> list[int | None]:
    """For each name of a file's joint order, the v1 joint index it fills (None: dropped).

    ``"-"`` (or an empty name) marks a column group to ignore. Where two names map to
    one v1 joint the better one wins (a v1 name over a v2 name over ``Neck``); two
    equally good ones (e.g. ``HEAD`` twice) raise ``ValueError``.
    """
    best: dict[int, tuple[int, int]] = {}          # v1 index -> (priority, position)
    for pos, name in enumerate(names):
        if str(name).strip().lower() in _PLACEHOLDERS:
            continue
        v1 = v1_joint_name(name)
        if v1 is None:
            continue
        prio = _NAME_TABLE[_key(name)][1]
        j = JOINT_INDEX[v1]
        if j in best:
            if best[j][0] == prio:
                raise ValueError(f"joint {v1} given twice ({names[best[j][1]]!r} and {name!r})")
            if best[j][0] < prio:
                continue
        best[j] = (prio, pos)
    out: list[int | None] = [None] * len(names)
    for j, (_, pos) in best.items():
        out[pos] = j
    return out


def map_to_v1(positions_m: NDArray[np.floating], states: NDArray[np.integer] | None,
              names: Sequence[str]) -> tuple[NDArray[np.float32], NDArray[np.uint8]]:
    """Joints (T, J, 3) in a file's order ``names`` to the v1 layout (T, 20, 3) + states.

    ``states`` (T, J) default to 2 (tracked). v1 joints the file lacks, joints at
    exactly (0, 0, 0) and non-finite joints get position 0 and state 0.
    """
    pos = np.asarray(positions_m, np.float64)
    if pos.ndim != 3 or pos.shape[1:] != (len(names), 3):
        raise ValueError(f"positions must have shape (T, {len(names)}, 3), got {pos.shape}")
    n = pos.shape[0]
    st = (np.full((n, len(names)), TRACKED, np.int64) if states is None
          else np.asarray(states, np.int64))
    sk = np.zeros((n, len(JOINTS), 3), np.float64)
    ts = np.zeros((n, len(JOINTS)), np.uint8)
    for src, j in enumerate(joint_mapping(names)):
        if j is None:
            continue
        p = pos[:, src]
        good = np.isfinite(p).all(axis=1) & (p != 0).any(axis=1) & (st[:, src] > NOT_TRACKED)
        sk[good, j] = p[good]
        ts[good, j] = st[good, src]
    return sk.astype(np.float32), ts


def trim_untracked_frames(tracking_state: NDArray[np.integer], source: str
                          ) -> tuple[slice, int, int]:
    """The frames from the first to the last with any tracked (or inferred) joint.

    Returns ``(frames, n_leading, n_trailing)``; raises :class:`RealDataError` naming
    ``source`` when no frame has one.
    """
    any_tracked = np.asarray(tracking_state).reshape(len(tracking_state), -1).max(axis=1) > 0 \
        if len(tracking_state) else np.zeros(0, bool)
    idx = np.flatnonzero(any_tracked)
    if idx.size == 0:
        raise RealDataError(f"{source}: no tracked skeleton in any frame")
    first, last = int(idx[0]), int(idx[-1])
    return slice(first, last + 1), first, len(any_tracked) - 1 - last


def select_bodies(tracks: dict[str, tuple[NDArray[np.float64], NDArray[np.int64]]],
                  mode: str, source: str
                  ) -> list[tuple[str, NDArray[np.float64], NDArray[np.int64]]]:
    """Pick the body (or bodies) of a multi-body file.

    ``tracks`` maps a body id to ``(positions (T, J, 3), states (T, J))`` over the
    whole file (frames without that body: zeros, state 0), in order of appearance.
    ``mode``: ``"most_tracked"`` (the body tracked in the most frames; ties: the most
    motion), ``"most_motion"`` (the largest summed variance of its tracked joint
    positions over time; ties: the most tracked frames) or ``"all"`` (every body, in
    order of first appearance).
    """
    if mode not in ("most_tracked", "most_motion", "all"):
        raise RealDataError(f"{source}: body must be 'most_tracked', 'most_motion' or 'all', "
                            f"got {mode!r}")
    items = list(tracks.items())
    if not items:
        raise RealDataError(f"{source}: no tracked skeleton in any frame")
    if mode == "all":
        return [(bid, p, s) for bid, (p, s) in items]

    def scores(p: NDArray[np.float64], s: NDArray[np.int64]) -> tuple[int, float]:
        tracked = s.max(axis=1) > 0
        motion = 0.0
        if tracked.sum() > 1:
            valid = s[tracked] > 0
            q = p[tracked]
            for j in range(q.shape[1]):
                if valid[:, j].sum() > 1:
                    motion += float(q[valid[:, j], j].var(axis=0).sum())
        return int(tracked.sum()), motion

    ranked = [(scores(p, s), k) for k, (_, (p, s)) in enumerate(items)]
    if mode == "most_tracked":
        best = max(ranked, key=lambda r: (r[0][0], r[0][1], -r[1]))[1]
    else:
        best = max(ranked, key=lambda r: (r[0][1], r[0][0], -r[1]))[1]
    bid, (p, s) = items[best]
    return [(bid, p, s)]


def check_handedness(skeleton_m: NDArray[np.floating], tracking_state: NDArray[np.integer],
                     source: str) -> None:
    """Raise :class:`RealDataError` when the skeleton looks mirrored.

    In SDK conventions SHOULDER_RIGHT has the larger x for a subject facing the sensor.
    The check uses the frames where both shoulders are tracked or inferred and fails
    when the median of x_right − x_left is negative. No such frame: no check.
    """
    sl, sr = JOINT_INDEX["SHOULDER_LEFT"], JOINT_INDEX["SHOULDER_RIGHT"]
    st = np.asarray(tracking_state)
    both = (st[:, sl] > 0) & (st[:, sr] > 0)
    if not both.any():
        return
    dx = np.asarray(skeleton_m)[both, sr, 0] - np.asarray(skeleton_m)[both, sl, 0]
    med = float(np.median(dx))
    if med < 0:
        raise RealDataError(
            f"{source}: SHOULDER_RIGHT is left of SHOULDER_LEFT (median x_right - x_left = "
            f"{med:.3f} m): the skeleton is mirrored (use flip_x) or the joint order is wrong")


def _finish(sk: NDArray[np.float32], st: NDArray[np.uint8], *, fps: float, meta: dict[str, Any],
            source: str, trim: bool) -> Recording:
    """Trim (or check) untracked frames and build the skeleton-only Recording."""
    frames, lead, trail = trim_untracked_frames(st, source)
    if trim:
        sk, st = sk[frames], st[frames]
        meta = {**meta, "trimmed_frames": [lead, trail]}
    return Recording(skeleton_m=np.ascontiguousarray(sk), tracking_state=np.ascontiguousarray(st),
                     fps=float(fps), meta=meta, source=source)


# --------------------------------------------------------------------------- text parsing

_SPLIT = re.compile(r"[,;\s]+")


def _numbers(text: str, where: str) -> list[float]:
    parts = [p for p in _SPLIT.split(text.strip()) if p]
    out = []
    for p in parts:
        try:
            out.append(float(p))
        except ValueError:
            raise RealDataError(f"{where}: not a number: {p[:30]!r}") from None
    return out


def _lines(path: Path) -> Iterator[tuple[int, str]]:
    """(1-based line number, text) of the non-blank lines of a text file."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise RealDataError(f"{path}: no such file") from None
    except OSError as exc:
        raise RealDataError(f"{path}: cannot read ({exc.strerror})") from None
    for i, line in enumerate(text.splitlines(), 1):
        if line.strip():
            yield i, line


def _states(values: NDArray[np.float64], where: Callable[[int], str],
            rows: Sequence[int]) -> NDArray[np.int64]:
    """Tracking states given as numbers; anything but 0 / 1 / 2 is an error."""
    st = np.rint(values).astype(np.int64)
    bad = ~np.isin(values, (0.0, 1.0, 2.0))
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise RealDataError(f"{where(rows[r])}: tracking state must be 0, 1 or 2, "
                            f"got {values[r, c]:g}")
    return st


def _fps_from_times(times_s: NDArray[np.float64], default: float) -> tuple[float, str]:
    """Frame rate from timestamps (median step), or ``default`` when implausible.

    A rate within 2 % of a whole number is rounded to it (timestamps jitter).
    """
    if len(times_s) > 1:
        step = float(np.median(np.diff(times_s)))
        return _plausible_fps(step, default)
    return float(default), "assumed"


def fps_from_step(step_s: float, default: float = 30.0) -> tuple[float, str]:
    """``(fps, "timestamps")`` for a frame step in seconds, or ``(default, "assumed")``
    when it is not a rate between 5 and 200 fps; see :func:`_fps_from_times`."""
    return _plausible_fps(step_s, default)


def _plausible_fps(step_s: float, default: float) -> tuple[float, str]:
    if step_s > 0 and 5.0 <= 1.0 / step_s <= 200.0:
        fps = 1.0 / step_s
        if abs(fps - round(fps)) <= 0.02 * fps:
            fps = float(round(fps))
        return fps, "timestamps"
    return float(default), "assumed"


# --------------------------------------------------------------------------- MSRC-12

#: MSRC-12's gesture classes (the ``G<n>`` of file names and tags).
MSRC12_GESTURES: dict[int, str] = {
    1: "lift outstretched arms", 2: "duck", 3: "push right", 4: "goggles", 5: "wind it up",
    6: "shoot", 7: "bow", 8: "throw", 9: "had enough", 10: "change weapon",
    11: "beat both", 12: "kick",
}
_MSRC12_NAME = re.compile(
    r"^P(?P<a>\d+)_(?P<b>\d+)_(?P<gesture>\d+)(?P<variant>A?)_p(?P<subject>\d+)$", re.IGNORECASE)
_MSRC12_COLUMNS = 1 + 20 * 4


def parse_msrc12_name(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """Labels from ``P<a>_<b>_<gesture>[A]_p<subject>.csv``, or None if it is not one.

    Gives ``sign`` (``"G<gesture>"``), ``gesture``, ``gesture_name``, ``subject``
    (``"p<subject>"`` as written), ``msrc12_a``, ``msrc12_b`` (the two leading numbers)
    and ``msrc12_variant`` (``"A"`` or ``""``).
    """
    m = _MSRC12_NAME.match(Path(path).stem)
    if m is None:
        return None
    g = int(m["gesture"])
    return {"sign": f"G{g}", "gesture": g, "gesture_name": MSRC12_GESTURES.get(g, ""),
            "subject": f"p{m['subject']}", "msrc12_a": int(m["a"]), "msrc12_b": int(m["b"]),
            "msrc12_variant": m["variant"].upper()}


def msrc12_tick_to_us(tick: int) -> int:
    """A ``.tagstream`` tick on the csv clock: ``(tick * 1000 + 49875 / 2) / 49875``
    (integer arithmetic, as MSRC-12's documentation gives it)."""
    return (int(tick) * 1000 + 49875 // 2) // 49875


def _find_case_insensitive(folder: Path, name: str) -> Path | None:
    exact = folder / name
    if exact.is_file():
        return exact
    want = name.lower()
    hits = sorted(p for p in folder.iterdir() if p.is_file() and p.name.lower() == want)
    return hits[0] if hits else None


def read_msrc12_tags(path: str | os.PathLike[str]) -> list[tuple[int, str, int]]:
    """``(tick, tag, line)`` per action point of a ``.tagstream`` file, in file order.

    The first line is the header ``XQPCTick;Tag``; every other non-blank line is
    ``tick;tag``. Anything else is a :class:`RealDataError` naming ``file:line``.
    """
    path = Path(path)
    out = []
    first = True
    for lineno, line in _lines(path):
        text = line.strip()
        if first and text.lower().startswith("xqpctick"):
            first = False
            continue
        first = False
        tick, sep, tag = text.partition(";")
        try:
            value = int(tick.strip())
        except ValueError:
            value = None
        if not sep or value is None:
            raise RealDataError(f"{path}:{lineno}: expected 'tick;tag', got {text[:40]!r}")
        out.append((value, tag.strip(), lineno))
    return out


def action_point_windows(action_frames: Sequence[int], n_frames: int, fps: float,
                         max_half_window_s: float | None = 2.0) -> list[tuple[int, int]]:
    """Frame ranges ``[start, end)`` of the instances around sorted action points.

    Instance k runs from halfway between action points k−1 and k to halfway between k
    and k+1 (frames closer to an action point belong to it; the midpoint frame to the
    later one). The first starts at the file's first frame and the last ends at its
    last frame. Every boundary is also kept within ``max_half_window_s`` of its action
    point (None: no limit), so a long lead-in or tail is not part of an instance.
    """
    a = [int(f) for f in action_frames]
    h = None if max_half_window_s is None else max(1, int(round(max_half_window_s * fps)))
    out = []
    for k, f in enumerate(a):
        start = 0 if k == 0 else (a[k - 1] + f + 1) // 2
        end = n_frames if k == len(a) - 1 else (f + a[k + 1] + 1) // 2
        if h is not None:
            start, end = max(start, f - h), min(end, f + h + 1)
        out.append((max(0, start), min(n_frames, max(end, start + 1))))
    return out


def read_msrc12(path: str | os.PathLike[str], *, cut: str = "action_points",
                max_half_window_s: float | None = 2.0, missing_tags: str = "error",
                fps: float | None = None, trim_untracked: bool = True) -> list[Recording]:
    """One MSRC-12 ``.csv`` (+ its ``.tagstream``) as recordings, one per gesture instance.

    Parameters
    ----------
    path : the ``.csv`` file. Its ``.tagstream`` is the file of the same stem in the
        same folder, found ignoring letter case.
    cut : ``"action_points"`` (default): one recording per action point, cut by
        :func:`action_point_windows`; ``"none"``: the whole file as one recording with
        every action point's frame in ``meta["action_frames"]``.
    max_half_window_s : float or None, default 2.0
        Longest stretch kept before and after an action point (None: up to the file's
        ends / the midpoints).
    missing_tags : ``"error"`` (default: :class:`RealDataError`) or ``"whole"`` (no
        tagstream: the whole file as one recording labelled from the file name).
    fps : float, optional
        Frame rate; by default from the csv timestamps (microseconds; a file whose
        steps are only plausible as milliseconds is read in milliseconds), 30 if those
        are implausible.
    trim_untracked : bool, default True
        Remove each recording's leading and trailing frames without a tracked joint.

    Tick to time: :func:`msrc12_tick_to_us`; an action point's frame is the frame with
    the nearest timestamp. Labels: the tag's ``G<n>`` if it has one, else the file
    name's gesture; ``subject`` etc. from :func:`parse_msrc12_name`; ``repetition`` =
    ``instance`` = the action point's index in the file; ``action_frame`` its frame in
    the cut recording.
    """
    path = Path(path)
    src = str(path)
    if cut not in ("action_points", "none"):
        raise RealDataError(f"{src}: cut must be 'action_points' or 'none', got {cut!r}")
    if missing_tags not in ("error", "whole"):
        raise RealDataError(f"{src}: missing_tags must be 'error' or 'whole', got {missing_tags!r}")
    rows, linenos = [], []
    for lineno, line in _lines(path):
        values = _numbers(line, f"{src}:{lineno}")
        if len(values) != _MSRC12_COLUMNS:
            raise RealDataError(f"{src}:{lineno}: expected {_MSRC12_COLUMNS} values "
                                f"(timestamp + 20 joints x 4), got {len(values)}")
        rows.append(values)
        linenos.append(lineno)
    if not rows:
        raise RealDataError(f"{src}: no frames")
    data = np.asarray(rows, np.float64)
    joints = data[:, 1:].reshape(-1, 20, 4)[..., :3]
    sk, st = map_to_v1(joints, None, JOINTS)
    # The csv clock is microseconds (the documented one); a file whose steps only make
    # sense as milliseconds is read as such. Untracked lines may carry timestamp 0.
    stamps = data[:, 0]
    steps = np.diff(stamps[stamps > 0])
    step = float(np.median(steps[steps > 0])) if (steps > 0).any() else 0.0
    csv_unit_us = 1e3 if fps_from_step(step / 1e6)[1] != "timestamps" and \
        fps_from_step(step / 1e3)[1] == "timestamps" else 1.0
    t_us = stamps * csv_unit_us
    if fps is None:
        fps_val, fps_source = fps_from_step(step * csv_unit_us / 1e6, 30.0)
    else:
        fps_val, fps_source = float(fps), "given"
    labels = parse_msrc12_name(path) or {}
    base = {**labels, "source": "msrc12", "source_format": "msrc12", "source_file": src,
            "fps_source": fps_source}

    tag_path = _find_case_insensitive(path.parent, path.stem + ".tagstream")
    if tag_path is None:
        if missing_tags == "error":
            raise RealDataError(f"{src}: no {path.stem}.tagstream beside it (any letter case); "
                                "pass missing_tags='whole' to import the file as one instance")
        return [_finish(sk, st, fps=fps_val, meta={**base, "action_frames": []}, source=src,
                        trim=trim_untracked)]
    tags = read_msrc12_tags(tag_path)
    base["tag_file"] = str(tag_path)
    step_us = 1e6 / fps_val
    action = []
    for tick, tag, lineno in tags:
        t = msrc12_tick_to_us(tick)
        if t < t_us[0] - step_us or t > t_us[-1] + step_us:
            raise RealDataError(f"{tag_path}:{lineno}: action point at {t} us is outside the "
                                f"csv's time range [{t_us[0]:.0f}, {t_us[-1]:.0f}] us")
        action.append((int(np.argmin(np.abs(t_us - t))), tag, t, lineno))
    action.sort(key=lambda a: a[0])
    if cut == "none" or not action:
        meta = {**base}
        if "sign" not in meta and action and _tag_sign(action[0][1]):
            meta["sign"] = _tag_sign(action[0][1])
        lead = trim_untracked_frames(st, src)[1] if trim_untracked else 0
        meta["action_frames"] = [a[0] - lead for a in action]
        return [_finish(sk, st, fps=fps_val, meta=meta, source=src, trim=trim_untracked)]

    out = []
    windows = action_point_windows([a[0] for a in action], len(sk), fps_val, max_half_window_s)
    for k, ((frame, tag, t, lineno), (start, end)) in enumerate(zip(action, windows)):
        meta = {**base, "instance": k, "repetition": k, "tag": tag, "action_time_us": int(t),
                "source_frames": [start, end]}
        sign = _tag_sign(tag)
        if sign:
            meta["sign"] = sign
        where = f"{tag_path}:{lineno}"
        try:
            rec = _finish(sk[start:end], st[start:end], fps=fps_val, meta=meta, source=src,
                          trim=trim_untracked)
        except RealDataError:
            raise RealDataError(f"{where}: no tracked skeleton around this action point "
                                f"(frames {start}-{end - 1} of {src})") from None
        lead = rec.meta["trimmed_frames"][0] if trim_untracked else 0
        rec.meta["action_frame"] = int(np.clip(frame - start - lead, 0, rec.n_frames - 1))
        out.append(rec)
    return out


def _tag_sign(tag: str) -> str | None:
    m = re.match(r"\s*G(\d+)\b", tag, re.IGNORECASE)
    return f"G{int(m[1])}" if m else None


# --------------------------------------------------------------------------- NTU RGB+D

_NTU_NAME = re.compile(r"S(?P<setup>\d+)C(?P<camera>\d+)P(?P<performer>\d+)"
                       r"R(?P<replication>\d+)A(?P<action>\d+)", re.IGNORECASE)


def parse_ntu_name(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """Labels from ``S<setup>C<camera>P<performer>R<replication>A<action>.skeleton``.

    ``sign`` = ``"A%03d"``, ``subject`` = ``"P%03d"``, ``repetition`` = replication,
    plus ``setup``, ``camera``, ``action``, ``performer`` as integers. None if the name
    does not have that form.
    """
    m = _NTU_NAME.search(Path(path).stem)
    if m is None:
        return None
    v = {k: int(x) for k, x in m.groupdict().items()}
    return {"sign": f"A{v['action']:03d}", "subject": f"P{v['performer']:03d}",
            "repetition": v["replication"], **v}


def read_ntu(path: str | os.PathLike[str], *, body: str = "most_tracked",
             trim_untracked: bool = True) -> list[Recording]:
    """One NTU RGB+D ``.skeleton`` file (Kinect v2, 25 joints) as v1 recordings.

    ``body``: which body of a file with several (see :func:`select_bodies`):
    ``"most_tracked"`` (default; one recording), ``"most_motion"`` (one) or ``"all"``
    (one per body id, ``meta["body_index"]`` in order of appearance). Frames without
    the chosen body are not-tracked frames. Joints are mapped by :data:`V2_TO_V1`;
    the 2-D depth/colour coordinates and orientations in the file are not used. Labels
    from :func:`parse_ntu_name`; fps is 30 (Kinect v2).
    """
    path = Path(path)
    src = str(path)
    lines = list(_lines(path))
    pos = 0

    def take(expect: str) -> tuple[int, list[float]]:
        nonlocal pos
        if pos >= len(lines):
            raise RealDataError(f"{src}: file ends early (expected {expect})")
        lineno, text = lines[pos]
        pos += 1
        return lineno, _numbers(text, f"{src}:{lineno}")

    def count(expect: str) -> int:
        lineno, v = take(expect)
        if len(v) != 1 or v[0] != int(v[0]) or v[0] < 0:
            raise RealDataError(f"{src}:{lineno}: expected one count ({expect}), "
                                f"got {len(v)} values")
        return int(v[0])

    n_frames = count("the number of frames")
    if n_frames == 0:
        raise RealDataError(f"{src}: no frames")
    tracks: dict[str, tuple[list[int], list[NDArray], list[NDArray]]] = {}
    n_max = 0
    for f in range(n_frames):
        n_bodies = count(f"the number of bodies of frame {f}")
        n_max = max(n_max, n_bodies)
        seen: set[str] = set()
        for _ in range(n_bodies):
            lineno, info = take(f"a body line of frame {f}")
            if len(info) != 10:
                raise RealDataError(f"{src}:{lineno}: expected 10 body values, got {len(info)}")
            bid = lines[pos - 1][1].split()[0]
            if bid in seen:                    # the same id twice in one frame: keep both
                bid = f"{bid}#{sum(1 for b in seen if b.split('#')[0] == bid)}"
            seen.add(bid)
            jl, jv = take(f"the number of joints of frame {f}")
            if len(jv) != 1 or jv[0] != 25:
                raise RealDataError(f"{src}:{jl}: expected the joint count 25, got "
                                    f"{' '.join(f'{x:g}' for x in jv[:3])}")
            joints = np.empty((25, 12))
            for j in range(25):
                lj, vals = take(f"joint {j} of frame {f}")
                if len(vals) != 12:
                    raise RealDataError(f"{src}:{lj}: expected 12 joint values, got {len(vals)}")
                if vals[11] not in (0.0, 1.0, 2.0):
                    raise RealDataError(f"{src}:{lj}: tracking state must be 0, 1 or 2, "
                                        f"got {vals[11]:g}")
                joints[j] = vals
            track = tracks.setdefault(bid, ([], [], []))
            track[0].append(f)
            track[1].append(joints[:, :3])
            track[2].append(joints[:, 11].astype(np.int64))
    if pos < len(lines):
        raise RealDataError(f"{src}:{lines[pos][0]}: unexpected content after frame {n_frames - 1}")

    full: dict[str, tuple[NDArray[np.float64], NDArray[np.int64]]] = {}
    for bid, (frames, p, s) in tracks.items():
        P = np.zeros((n_frames, 25, 3))
        S = np.zeros((n_frames, 25), np.int64)
        P[frames] = np.asarray(p)
        S[frames] = np.asarray(s)
        if (S > 0).any():
            full[bid] = (P, S)
    chosen = select_bodies(full, body, src)
    labels = parse_ntu_name(path) or {}
    out = []
    order = list(full)
    for bid, P, S in chosen:
        sk, st = map_to_v1(P, S, V2_JOINTS)
        meta = {**labels, "source": "ntu", "source_format": "ntu", "source_file": src,
                "sensor": "kinect_v2", "body_id": bid,
                "body_index": order.index(bid), "body_selection": body,
                "n_bodies_max": int(n_max)}
        out.append(_finish(sk, st, fps=30.0, meta=meta, source=src, trim=trim_untracked))
    return out


# --------------------------------------------------------------------------- generic text

def _joint_list(joints: Sequence[str] | str | None, source: str) -> list[str]:
    if joints is None:
        raise RealDataError(f"{source}: the text format needs the joint order (joints=...)")
    names = [j.strip() for j in joints.split(",")] if isinstance(joints, str) else list(joints)
    if not names:
        raise RealDataError(f"{source}: empty joint order")
    try:
        joint_mapping(names)
    except ValueError as exc:
        raise RealDataError(f"{source}: {exc}") from None
    return names


def _pattern_labels(path: Path, pattern: str | re.Pattern[str] | None) -> dict[str, Any] | None:
    """Named groups of ``pattern`` searched in the file name; {} without a pattern,
    None when it does not match. Integer-looking ``repetition`` values become ints."""
    if pattern is None:
        return {}
    try:
        rx = re.compile(pattern)
    except re.error as exc:
        raise RealDataError(f"bad file-name pattern {pattern!r}: {exc}") from None
    m = rx.search(path.name)
    if m is None:
        return None
    out: dict[str, Any] = {k: v for k, v in m.groupdict().items() if v is not None}
    rep = out.get("repetition")
    if isinstance(rep, str) and rep.strip().lstrip("+-").isdigit():
        out["repetition"] = int(rep)
    return out


def read_text(path: str | os.PathLike[str], *, joints: Sequence[str] | str | None = None,
              units: str = "m", timestamp_column: bool = False,
              timestamp_unit: str | None = None, fps: float = 30.0, fourth: str = "ignore",
              pattern: str | None = None, labels: dict[str, Any] | None = None,
              flip_x: bool = False, trim_untracked: bool = True,
              check_mirror: bool = True) -> Recording:
    """A generic skeleton text file: one frame per line, J joints x 3 (or 4) numbers.

    Parameters
    ----------
    joints : list of names, or one comma-separated string
        The file's joint order: Kinect v1 or v2 names in any order (v2 names are mapped
        by :data:`V2_TO_V1`; ``"-"`` skips a joint's values). v1 joints not listed are
        not tracked.
    units : ``"m"`` | ``"mm"`` | ``"cm"``
    timestamp_column : bool
        The first value of each line is a frame number or timestamp (dropped, unless
        ``timestamp_unit`` says how to read it).
    timestamp_unit : ``"s"`` | ``"ms"`` | ``"us"``, optional
        With ``timestamp_column``: derive the frame rate from the timestamps.
    fps : float, default 30
        Frame rate when not derived from timestamps.
    fourth : ``"ignore"`` (default) | ``"state"``
        With 4 values per joint: ignore the 4th (e.g. MSRC-12's w = 1) or read it as
        the tracking state 0 / 1 / 2.
    pattern : regex, optional
        Searched in the file name; its named groups ``sign``, ``subject``,
        ``repetition`` (and any other) become labels.
    labels : dict, optional
        Labels added to (and overriding) the pattern's.
    flip_x : bool
        Negate x (for files whose +x is the subject's left).
    trim_untracked, check_mirror : see the module docstring's defect table.

    Values may be separated by whitespace, commas or semicolons. Blank lines and lines
    starting with ``#`` are skipped, and so is a first line that is not numeric (a
    header). Every frame line must have the same count: J x 3 or J x 4 (+1 with
    ``timestamp_column``); any other count is a :class:`RealDataError` naming
    ``file:line``.
    """
    path = Path(path)
    src = str(path)
    names = _joint_list(joints, src)
    if units not in UNITS:
        raise RealDataError(f"{src}: units must be one of {', '.join(UNITS)}, got {units!r}")
    if fourth not in ("ignore", "state"):
        raise RealDataError(f"{src}: fourth must be 'ignore' or 'state', got {fourth!r}")
    if timestamp_unit is not None and timestamp_unit not in ("s", "ms", "us"):
        raise RealDataError(f"{src}: timestamp_unit must be 's', 'ms' or 'us', "
                            f"got {timestamp_unit!r}")
    found = _pattern_labels(path, pattern)
    if found is None:
        raise RealDataError(f"{src}: file name does not match the pattern {pattern!r}")
    n_joints, lead = len(names), int(bool(timestamp_column))
    allowed = {n_joints * 3 + lead: 3, n_joints * 4 + lead: 4}
    if fourth == "state":
        allowed = {n_joints * 4 + lead: 4}
    width = None
    rows: list[list[float]] = []
    linenos: list[int] = []
    header_allowed = True
    for lineno, line in _lines(path):
        if line.lstrip().startswith("#"):
            continue
        where = f"{src}:{lineno}"
        try:
            values = _numbers(line, where)
        except RealDataError:
            if header_allowed:               # a non-numeric first line: a header
                header_allowed = False
                continue
            raise
        header_allowed = False
        if width is None:
            if len(values) not in allowed:
                expect = " or ".join(f"{n}" for n in allowed)
                raise RealDataError(
                    f"{where}: expected {expect} values ({n_joints} joints x "
                    f"{'4' if fourth == 'state' else '3 or 4'}{' + timestamp' if lead else ''}), "
                    f"got {len(values)}")
            width = len(values)
        elif len(values) != width:
            raise RealDataError(f"{where}: expected {width} values like the first frame line, "
                                f"got {len(values)}")
        rows.append(values)
        linenos.append(lineno)
    if not rows:
        raise RealDataError(f"{src}: no frames")
    data = np.asarray(rows, np.float64)
    per = allowed[width]
    body = data[:, lead:].reshape(len(rows), n_joints, per)
    pos = body[..., :3] * UNITS[units]
    if flip_x:
        pos[..., 0] *= -1
    states = None
    if per == 4 and fourth == "state":
        states = _states(body[..., 3], lambda r: f"{src}:{r}", linenos)
    sk, st = map_to_v1(pos, states, names)
    fps_val, fps_source = float(fps), "given"
    if timestamp_column and timestamp_unit is not None:
        scale = {"s": 1.0, "ms": 1e-3, "us": 1e-6}[timestamp_unit]
        fps_val, fps_source = _fps_from_times(data[:, 0] * scale, fps)
    meta = {**found, **(labels or {}), "source": "text", "source_format": "text",
            "source_file": src, "units": units, "fps_source": fps_source}
    rec = _finish(sk, st, fps=fps_val, meta=meta, source=src, trim=trim_untracked)
    if check_mirror:
        check_handedness(rec.skeleton_m, rec.tracking_state, src)
    return rec


# --------------------------------------------------------------------------- any format

_TEXT_SUFFIXES = (".txt", ".csv", ".dat")


def _hidden(path: Path, root: Path) -> bool:
    return any(part.startswith(".") for part in path.relative_to(root).parts)


def source_files(source: str | os.PathLike[str], format: str, *,
                 pattern: str | None = None, glob: str | None = None
                 ) -> tuple[list[Path], list[Path]]:
    """The inputs of ``format`` under ``source`` (a file or folder, searched recursively,
    hidden names skipped), sorted, and those skipped for not matching ``pattern``.

    capture: folders holding ``recording.json`` (``source`` itself if it is one);
    msrc12: ``*.csv``; ntu: ``*.skeleton``; text: ``glob`` if given, else ``*.txt``,
    ``*.csv``, ``*.dat`` (suffixes in any letter case). For the text format in a
    folder, files whose name the ``pattern`` does not match are skipped.
    """
    if format not in FORMATS:
        raise RealDataError(f"unknown format {format!r}; formats: {', '.join(FORMATS)}")
    root = Path(source)
    if not root.exists():
        raise RealDataError(f"{root}: no such file or folder")
    if format == "capture":
        from .capture import SIDECAR_NAME
        if (root / SIDECAR_NAME).is_file():
            return [root], []
        if not root.is_dir():
            raise RealDataError(f"{root}: a capture is a folder with {SIDECAR_NAME}")
        found = sorted(p.parent for p in root.rglob(SIDECAR_NAME)
                       if p.is_file() and not _hidden(p, root))
        return found, []
    if root.is_file():
        return [root], []
    if format == "msrc12":
        cands = [p for p in root.rglob("*") if p.suffix.lower() == ".csv"]
    elif format == "ntu":
        cands = [p for p in root.rglob("*") if p.suffix.lower() == ".skeleton"]
    elif glob is not None:
        cands = list(root.rglob(glob))
    else:
        cands = [p for p in root.rglob("*") if p.suffix.lower() in _TEXT_SUFFIXES]
    cands = sorted(p for p in cands if p.is_file() and not _hidden(p, root))
    skipped: list[Path] = []
    if format == "text" and pattern is not None:
        keep = []
        for p in cands:
            (keep if _pattern_labels(p, pattern) is not None else skipped).append(p)
        cands = keep
    return cands, skipped


def _reader(format: str) -> Callable[..., list[Recording]]:
    if format == "capture":
        from .capture import read_capture
        return lambda p, **o: [read_capture(p, **o)]
    if format == "msrc12":
        return read_msrc12
    if format == "ntu":
        return read_ntu
    if format == "text":
        return lambda p, **o: [read_text(p, **o)]
    raise RealDataError(f"unknown format {format!r}; formats: {', '.join(FORMATS)}")


def _reader_options(format: str) -> tuple[str, ...]:
    if format == "capture":
        from .capture import read_capture
        fn: Callable[..., Any] = read_capture
    else:
        fn = {"msrc12": read_msrc12, "ntu": read_ntu, "text": read_text}[format]
    params = inspect.signature(fn).parameters.values()
    return tuple(p.name for p in params if p.kind is inspect.Parameter.KEYWORD_ONLY)


def _check_options(format: str, options: dict[str, Any]) -> tuple[dict[str, Any], str | None]:
    """Split ``options`` into the reader's and the file search's (``glob``)."""
    if format not in FORMATS:
        raise RealDataError(f"unknown format {format!r}; formats: {', '.join(FORMATS)}")
    opts = dict(options)
    glob = opts.pop("glob", None) if format == "text" else None
    known = _reader_options(format)
    unknown = sorted(set(opts) - set(known))
    if unknown:
        raise RealDataError(f"unknown option {unknown[0]!r} for format {format!r}; options: "
                            f"{', '.join(known + (('glob',) if format == 'text' else ()))}")
    return opts, glob


def read_any(path: str | os.PathLike[str], format: str, **options: Any) -> list[Recording]:
    """Every recording of ``format`` at ``path`` (a file, a folder searched recursively, or
    for ``"capture"`` one capture folder or a tree of them), in sorted file order.

    ``options`` are the keyword options of the format's reader (:func:`read_msrc12`,
    :func:`read_ntu`, :func:`read_text`, :func:`jsl.core.readers.capture.read_capture`);
    ``glob`` selects the text files of a folder. Raises :class:`RealDataError` on the
    first unreadable file, or when there is no input at all.
    """
    opts, glob = _check_options(format, options)
    files, _ = source_files(path, format, pattern=opts.get("pattern"), glob=glob)
    if not files:
        raise RealDataError(f"{path}: no {format} input found")
    read = _reader(format)
    out: list[Recording] = []
    for f in files:
        out.extend(read(f, **opts))
    return out


# --------------------------------------------------------------------------- import_dataset

_GENERATOR_NAME = "jsl-import"
_ROW_EXTRAS = ("instance", "action_frame", "body_id", "body_index", "setup", "camera",
               "gesture_name", "tag")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-.")[:80] or "rec"


def _json_safe(obj: Any) -> Any:
    try:
        json.dumps(obj)
        return obj
    except TypeError:
        if isinstance(obj, dict):
            return {str(k): _json_safe(v) for k, v in obj.items()}
        if isinstance(obj, (list, tuple)):
            return [_json_safe(v) for v in obj]
        return str(obj)


def _prepare_out(out: Path, overwrite: bool) -> bool:
    """Check ``out``; True when an earlier import there is to be replaced."""
    if out.exists() and not out.is_dir():
        raise RealDataError(f"{out}: exists and is not a directory")
    if not out.is_dir() or not any(out.iterdir()):
        return False
    ours = False
    if (out / MANIFEST_NAME).is_file():
        try:
            ours = read_manifest(out).get("generator", {}).get("name") == _GENERATOR_NAME
        except DatasetError:
            ours = False
    if not ours:
        raise RealDataError(f"{out}: directory is not empty and holds no imported dataset; "
                            "choose an empty or new output folder")
    if not overwrite:
        raise RealDataError(f"{out}: holds an earlier import; choose another output folder "
                            "(or pass overwrite=True to replace it)")
    return True


def _row(file: str, rec: Recording, rel: str, format: str) -> dict[str, Any]:
    m = rec.meta
    subject = m.get("subject")
    row: dict[str, Any] = {
        "file": file, "sign": str(m["sign"]),
        "subject": None if subject is None else str(subject),
        "repetition": m.get("repetition"), "source": rel, "format": format,
        "n_frames": rec.n_frames, "fps": rec.fps, "has_depth": rec.has_depth,
    }
    if m.get("distance_mm") is not None:
        row["distance_mm"] = float(m["distance_mm"])
    for key in _ROW_EXTRAS:
        if key in m:
            row[key] = m[key]
    return _json_safe(row)


def import_dataset(source: str | os.PathLike[str], out_dir: str | os.PathLike[str], *,
                   format: str, on_error: str = "raise", overwrite: bool = False,
                   progress: Callable[[int, int], None] | None = None,
                   **options: Any) -> Path:
    """Convert real data at ``source`` into a dataset directory (:mod:`jsl.core.dataset`).

    Writes ``out_dir/sequences/NNNNN_<source name>[...].npz`` (:func:`save_recording`)
    and ``out_dir/manifest.json`` (:func:`write_manifest`) with one row per recording:
    ``file``, ``sign``, ``subject``, ``repetition`` (None where unknown), ``source``
    (the input path relative to ``source``), ``format``, ``n_frames``, ``fps``,
    ``has_depth``, ``distance_mm`` when known, and the reader's ``instance``,
    ``action_frame`` (msrc12), ``setup``, ``camera``, ``body_id`` (ntu) where given.
    The manifest's ``generator`` is ``{"name": "jsl-import", ...}`` and its ``config``
    holds the format, the source, the options and the skipped inputs.

    Everything is written into a hidden temporary folder beside ``out_dir`` and renamed
    into place at the end, so ``out_dir`` is either complete or untouched. A non-empty
    ``out_dir`` that is not an earlier import is refused; an earlier import is replaced
    only with ``overwrite=True``.

    Parameters
    ----------
    format : ``"capture"`` | ``"msrc12"`` | ``"ntu"`` | ``"text"``
    on_error : ``"raise"`` (default) or ``"skip"``: inputs that raise a
        :class:`RealDataError` / ``RecordingError`` are left out and listed in
        ``config["skipped"]`` with their message.
    options : the format reader's keyword options (see :func:`read_any`).

    Every recording needs a ``sign`` label (from the file name, tags or sidecar);
    one without is an error (or skipped). Raises :class:`RealDataError`.
    """
    if on_error not in ("raise", "skip"):
        raise RealDataError(f"on_error must be 'raise' or 'skip', got {on_error!r}")
    opts, glob = _check_options(format, options)
    src_root = Path(source)
    out = Path(out_dir)
    replace_old = _prepare_out(out, overwrite)
    files, unmatched = source_files(src_root, format, pattern=opts.get("pattern"), glob=glob)
    skipped: list[dict[str, str]] = [
        {"source": _rel(p, src_root), "error": "file name does not match the pattern"}
        for p in unmatched]
    if not files:
        raise RealDataError(f"{src_root}: no {format} input found"
                            + (f" ({len(unmatched)} files do not match the pattern)"
                               if unmatched else ""))
    read = _reader(format)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.importing-", dir=out.parent))
    try:
        (tmp / "sequences").mkdir()
        rows: list[dict[str, Any]] = []
        for i, f in enumerate(files):
            rel = _rel(f, src_root)
            try:
                recs = read(f, **opts)
                for rec in recs:
                    if rec.meta.get("sign") in (None, ""):
                        raise RealDataError(f"{f}: no sign label ({_SIGN_HINT[format]})")
            except RecordingError as exc:
                if on_error == "raise":
                    raise
                skipped.append({"source": rel, "error": str(exc)})
                continue
            stem = _slug(Path(rel).stem if f.is_file() else rel)
            for k, rec in enumerate(recs):
                suffix = ""
                if "instance" in rec.meta:
                    suffix = f"_i{int(rec.meta['instance']):02d}"
                elif len(recs) > 1:
                    suffix = f"_b{k}"
                name = f"sequences/{len(rows):05d}_{stem}{suffix}.npz"
                save_recording(tmp / name, rec)
                rows.append(_row(name, rec, rel, format))
            if progress is not None:
                progress(i + 1, len(files))
        if not rows:
            raise RealDataError(f"{src_root}: no {format} input could be imported "
                                f"({len(skipped)} skipped; first: {skipped[0]['error']})")
        generator = {"name": _GENERATOR_NAME, "version": IMPORTER_VERSION, "format": format,
                     "numpy": np.__version__}
        config = {"format": format, "source": str(src_root.resolve()),
                  "options": _json_safe({**opts, **({"glob": glob} if glob else {})}),
                  "n_inputs": len(files), "skipped": skipped}
        write_manifest(tmp, rows, generator=generator, config=config)
        os.chmod(tmp, 0o777 & ~_umask())
        if replace_old:
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / "d")
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            if out.is_dir():
                out.rmdir()              # empty (checked above)
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


_SIGN_HINT = {
    "capture": "set labels.sign in recording.json",
    "msrc12": "name the file P<a>_<b>_<gesture>_p<subject>.csv or tag it G<n>",
    "ntu": "name the file S<setup>C<camera>P<performer>R<replication>A<action>.skeleton",
    "text": "give a pattern with a (?P<sign>...) group, or labels",
}


def _rel(path: Path, root: Path) -> str:
    try:
        rel = path.relative_to(root)
    except ValueError:
        return path.name
    return rel.as_posix() if str(rel) != "." else path.name


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
