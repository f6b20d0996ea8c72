"""Skeleton statistics of a set of recordings, real or simulated, to compare the two.

What is measured (every length in metres unless the key says otherwise):

- **Joint placement**: per recording, the median over frames of each length of
  :data:`LENGTHS` (bones and joint offsets; left and right pooled) where both of its
  joints are TRACKED, divided by the same recording's median shoulder-joint
  separation (``SHOULDER_LEFT``-``SHOULDER_RIGHT``). Real subjects' statures are
  unknown, and the shoulder separation is a length measured the same way on both
  sides; ratios are then summarised over recordings (median, 25th and 75th
  percentiles). The absolute shoulder separation is reported too.
- **Bone-length variation**: per recording and length, the standard deviation over
  frames in mm; the median over recordings.
- **Still-joint jitter**: the frame-to-frame step |p_t - p_{t-1}| (3D, mm) of the
  torso joints :data:`STILL_JOINTS` over frames where the body is at rest: every
  torso joint tracked over a centred window of ``2 * rest_window_s`` and the mean
  position of the window's first half within ``rest_drift_m`` of its second half's,
  for every torso joint. Median and 95th percentile of the pooled steps.
- **Jump rate**: fraction of steps longer than :data:`JUMP_M` between consecutive
  TRACKED frames, for the torso (:data:`TORSO_JOINTS`) and, for information, the arms,
  over all frames (motion included).
- **Tracking states**: fraction of INFERRED joint-frames among frames with a skeleton,
  and of frames with no tracked joint (NOT_TRACKED).

:func:`skeleton_statistics` is pure; :func:`real_skeleton_statistics` reads a local
copy of MSRC-12 (Fothergill et al., CHI 2012) and :func:`simulated_skeleton_statistics`
renders simulated sequences.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import INFERRED, JOINT_INDEX, NOT_TRACKED, TRACKED, Recording

__all__ = ["LENGTHS", "STILL_JOINTS", "TORSO_JOINTS", "ARM_JOINTS", "JUMP_M", "SIM_SIGNS",
           "SIM_SUBJECTS", "skeleton_statistics", "real_skeleton_statistics",
           "simulated_skeleton_statistics"]

#: Measured lengths: name -> joint pairs (both sides pooled).
LENGTHS: dict[str, tuple[tuple[str, str], ...]] = {
    "shoulder_width": (("SHOULDER_LEFT", "SHOULDER_RIGHT"),),
    "hip_width": (("HIP_LEFT", "HIP_RIGHT"),),
    "spine_hip_center": (("SPINE", "HIP_CENTER"),),
    "shoulder_center_spine": (("SHOULDER_CENTER", "SPINE"),),
    "head_shoulder_center": (("HEAD", "SHOULDER_CENTER"),),
    "shoulder_center_shoulder": (("SHOULDER_CENTER", "SHOULDER_LEFT"),
                                 ("SHOULDER_CENTER", "SHOULDER_RIGHT")),
    "hip_center_hip": (("HIP_CENTER", "HIP_LEFT"), ("HIP_CENTER", "HIP_RIGHT")),
    "upper_arm": (("SHOULDER_LEFT", "ELBOW_LEFT"), ("SHOULDER_RIGHT", "ELBOW_RIGHT")),
    "forearm": (("ELBOW_LEFT", "WRIST_LEFT"), ("ELBOW_RIGHT", "WRIST_RIGHT")),
    "wrist_hand": (("WRIST_LEFT", "HAND_LEFT"), ("WRIST_RIGHT", "HAND_RIGHT")),
    "thigh": (("HIP_LEFT", "KNEE_LEFT"), ("HIP_RIGHT", "KNEE_RIGHT")),
    "shank": (("KNEE_LEFT", "ANKLE_LEFT"), ("KNEE_RIGHT", "ANKLE_RIGHT")),
    "ankle_foot": (("ANKLE_LEFT", "FOOT_LEFT"), ("ANKLE_RIGHT", "FOOT_RIGHT")),
}
#: Joints whose steps measure still-joint jitter, and which define "at rest".
STILL_JOINTS: tuple[str, ...] = ("HIP_CENTER", "SPINE", "SHOULDER_CENTER")
#: Joints whose jump rate is a target (they barely move while signing or gesturing).
TORSO_JOINTS: tuple[str, ...] = ("HIP_CENTER", "SPINE", "SHOULDER_CENTER", "HEAD",
                                 "SHOULDER_LEFT", "SHOULDER_RIGHT")
ARM_JOINTS: tuple[str, ...] = ("ELBOW_LEFT", "ELBOW_RIGHT", "WRIST_LEFT", "WRIST_RIGHT",
                               "HAND_LEFT", "HAND_RIGHT")
#: A frame-to-frame step longer than this is a jump, metres.
JUMP_M = 0.10
_MIN_FRAMES = 10


def _idx(names: Sequence[str]) -> NDArray[np.intp]:
    return np.array([JOINT_INDEX[n] for n in names], np.intp)


def _summary(values: Sequence[float] | NDArray[np.floating]) -> dict[str, float | None]:
    v = np.asarray(values, np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"median": None, "p25": None, "p75": None, "n": 0}
    p25, p50, p75 = np.percentile(v, [25, 50, 75])
    return {"median": float(p50), "p25": float(p25), "p75": float(p75), "n": int(v.size)}


def _rest_frames(pos: NDArray[np.float64], ok: NDArray[np.bool_], half: int,
                 drift_m: float) -> NDArray[np.bool_]:
    """(T,) frames at rest: see the module docstring. ``pos`` (T, J, 3), ``ok`` (T, J)."""
    n = len(pos)
    rest = np.zeros(n, bool)
    if n < 2 * half + 1:
        return rest
    p = np.where(ok[..., None], pos, 0.0)
    csum = np.concatenate([np.zeros((1,) + p.shape[1:]), np.cumsum(p, axis=0)])
    cok = np.concatenate([[0], np.cumsum(ok.all(axis=1))])
    t = np.arange(half, n - half)
    before = (csum[t] - csum[t - half]) / half                  # frames t-half .. t-1
    after = (csum[t + half + 1] - csum[t + 1]) / half           # frames t+1 .. t+half
    drift = np.linalg.norm(after - before, axis=-1).max(axis=1)
    all_ok = (cok[t + half + 1] - cok[t - half]) == 2 * half + 1
    rest[t] = all_ok & (drift < drift_m)
    return rest


def skeleton_statistics(recordings: Iterable[Recording], *, rest_window_s: float = 0.25,
                        rest_drift_m: float = 0.01) -> dict[str, Any]:
    """Skeleton statistics of ``recordings`` (see the module docstring).

    Parameters
    ----------
    recordings
        Any iterable of recordings; consumed once, one at a time.
    rest_window_s
        Half-length of the window that decides whether the body is at rest, seconds.
    rest_drift_m
        Largest shift of a torso joint's mean position across that window at rest.

    Returns
    -------
    dict
        JSON-ready: ``n_recordings``, ``n_frames``, ``skeleton_depth_m`` (median
        HIP_CENTER depth), ``shoulder_width_m``, ``length_ratio`` and ``length_m`` (per
        :data:`LENGTHS` name, summaries over recordings), ``length_sd_mm``,
        ``still_step_mm`` (``median``, ``p95``, ``per_joint`` medians, ``n_steps``,
        ``rest_fraction``), ``jump_rate`` (``torso``, ``arms``), ``inferred_rate``,
        ``not_tracked_rate``, ``settings``.
    """
    still = _idx(STILL_JOINTS)
    groups = {"torso": _idx(TORSO_JOINTS), "arms": _idx(ARM_JOINTS)}
    ratios: dict[str, list[float]] = {k: [] for k in LENGTHS}
    metres: dict[str, list[float]] = {k: [] for k in LENGTHS}
    sds: dict[str, list[float]] = {k: [] for k in LENGTHS}
    steps: list[NDArray[np.float64]] = []
    jumps = {g: [0, 0] for g in groups}          # [jumps, steps]
    n_rec = n_frames = n_rest = n_lost = n_joint_frames = n_inferred = 0
    depth: list[float] = []
    for rec in recordings:
        pos = np.asarray(rec.skeleton_m, np.float64)
        state = np.asarray(rec.tracking_state)
        tracked = state == TRACKED
        n_rec += 1
        n_frames += len(pos)
        lost = (state == NOT_TRACKED).all(axis=1)
        n_lost += int(lost.sum())
        n_joint_frames += int((~lost).sum()) * state.shape[1]
        n_inferred += int((state[~lost] == INFERRED).sum())
        hc = tracked[:, JOINT_INDEX["HIP_CENTER"]]
        if hc.any():
            depth.append(float(np.median(pos[hc, JOINT_INDEX["HIP_CENTER"], 2])))

        per_rec: dict[str, NDArray[np.float64]] = {}
        for name, pairs in LENGTHS.items():
            vals = [np.linalg.norm(pos[both, JOINT_INDEX[a]] - pos[both, JOINT_INDEX[b]], axis=-1)
                    for a, b in pairs
                    for both in [tracked[:, JOINT_INDEX[a]] & tracked[:, JOINT_INDEX[b]]]]
            per_rec[name] = np.concatenate(vals)
        width = per_rec["shoulder_width"]
        if width.size >= _MIN_FRAMES:
            w = float(np.median(width))
            for name, v in per_rec.items():
                if v.size >= _MIN_FRAMES:
                    metres[name].append(float(np.median(v)))
                    ratios[name].append(float(np.median(v)) / w)
                    sds[name].append(float(v.std()) * 1e3)

        half = max(1, round(rest_window_s * rec.fps))
        rest = _rest_frames(pos[:, still], tracked[:, still], half, rest_drift_m)
        n_rest += int(rest.sum())
        both_rest = rest[1:] & rest[:-1]
        step = np.linalg.norm(np.diff(pos, axis=0), axis=-1)          # (T-1, 20)
        steps.append(step[both_rest][:, still])
        pair_ok = tracked[1:] & tracked[:-1]
        for g, idx in groups.items():
            ok = pair_ok[:, idx]
            jumps[g][0] += int((step[:, idx][ok] > JUMP_M).sum())
            jumps[g][1] += int(ok.sum())

    if n_rec == 0:
        raise ValueError("skeleton_statistics: no recordings")
    still_steps_mm = (np.concatenate(steps) if steps else np.zeros((0, len(still)))) * 1e3
    flat = still_steps_mm.ravel()
    return {
        "n_recordings": n_rec,
        "n_frames": n_frames,
        "skeleton_depth_m": float(np.median(depth)) if depth else None,
        "shoulder_width_m": _summary(metres["shoulder_width"]),
        "length_ratio": {k: _summary(v) for k, v in ratios.items()},
        "length_m": {k: _summary(v) for k, v in metres.items()},
        "length_sd_mm": {k: _summary(v)["median"] for k, v in sds.items()},
        "still_step_mm": {
            "median": float(np.median(flat)) if flat.size else None,
            "p95": float(np.percentile(flat, 95)) if flat.size else None,
            "per_joint": {name: (float(np.median(still_steps_mm[:, k]))
                                 if len(still_steps_mm) else None)
                          for k, name in enumerate(STILL_JOINTS)},
            "n_steps": int(flat.size),
            "rest_fraction": n_rest / n_frames if n_frames else None,
        },
        "jump_rate": {g: (j / s if s else None) for g, (j, s) in jumps.items()},
        "inferred_rate": n_inferred / n_joint_frames if n_joint_frames else None,
        "not_tracked_rate": n_lost / n_frames if n_frames else None,
        "settings": {"rest_window_s": rest_window_s, "rest_drift_m": rest_drift_m,
                     "jump_m": JUMP_M, "still_joints": list(STILL_JOINTS),
                     "torso_joints": list(TORSO_JOINTS), "normaliser": "shoulder_width"},
    }


# ------------------------------------------------------------------------------ real data

def real_skeleton_statistics(msrc12_dir: str | os.PathLike[str], *, every: int = 1,
                             **options: Any) -> dict[str, Any]:
    """:func:`skeleton_statistics` of a local copy of MSRC-12's ``*.csv`` files.

    Each file is read whole (``cut="none"``; a missing ``.tagstream`` is no error),
    leading and trailing frames without a skeleton trimmed. MSRC-12 stores no tracking
    states, so ``inferred_rate`` is None.

    Parameters
    ----------
    msrc12_dir
        A folder holding MSRC-12's csv files (searched recursively).
    every
        Use every ``every``-th file in sorted order (1: all).
    **options
        Passed to :func:`skeleton_statistics`.

    Raises
    ------
    jsl.core.readers.RealDataError
        When the folder holds no csv file or none can be read.
    """
    from jsl.core.readers import RealDataError, source_files
    from jsl.core.readers.msrc12 import read_msrc12

    if every < 1:
        raise ValueError(f"every must be >= 1, got {every}")
    files, _ = source_files(msrc12_dir, "msrc12")
    files = files[::every]
    if not files:
        raise RealDataError(f"{msrc12_dir}: no MSRC-12 csv files")
    used: list[str] = []
    skipped: list[str] = []
    subjects: set[str] = set()

    def recordings() -> Iterator[Recording]:
        for path in files:
            try:
                recs = read_msrc12(path, cut="none", missing_tags="whole")
            except RealDataError:
                skipped.append(path.name)
                continue
            used.append(path.name)
            for rec in recs:
                subjects.add(str(rec.meta.get("subject", "")))
                yield rec

    try:
        stats = skeleton_statistics(recordings(), **options)
    except ValueError:
        raise RealDataError(f"{msrc12_dir}: none of {len(files)} MSRC-12 files could be read")\
            from None
    stats["inferred_rate"] = None
    stats["source"] = {"dataset": "MSRC-12 (Fothergill et al., CHI 2012), Kinect v1 SDK skeletons",
                       "n_files": len(used), "n_people": len(subjects - {""}),
                       "files_skipped": skipped, "every_nth_file": every}
    return stats


# ------------------------------------------------------------------------------ simulated

#: Signs, subjects and distance of the default simulated set.
SIM_SIGNS: tuple[str, ...] = ("meet", "come", "west", "size")
SIM_SUBJECTS: tuple[str, ...] = ("aiko", "ken", "haruto", "daichi")


def simulated_skeleton_statistics(seed: int, *, signs: Sequence[str] = SIM_SIGNS,
                                  subjects: Sequence[str] = SIM_SUBJECTS,
                                  distance_mm: float = 2500.0, skeleton_noise: Any = None,
                                  resolution: str = "320x240", **options: Any) -> dict[str, Any]:
    """:func:`skeleton_statistics` of freshly simulated sequences.

    One sequence per (sign, subject) pair, in order, each with the seed
    :func:`jsl.sim.dataset.sequence_seed` gives for ``seed``; default depth noise and
    performance variation.

    Parameters
    ----------
    seed
        Base seed of the sequences.
    signs, subjects
        Built-in sign and subject names.
    distance_mm
        Sensor to neutral hand position, mm.
    skeleton_noise
        A :class:`jsl.sim.skeleton_noise.SkeletonNoise`; default: level 1.
    resolution
        Sensor resolution preset.
    **options
        Passed to :func:`skeleton_statistics`.
    """
    from jsl.sim.body import get_subject
    from jsl.sim.camera import sensor_preset
    from jsl.sim.dataset import sequence_seed
    from jsl.sim.noise import noise_preset
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.skeleton_noise import SkeletonNoise

    noise = SkeletonNoise() if skeleton_noise is None else skeleton_noise
    sensor = sensor_preset("kinect_v1", resolution)
    depth_noise = noise_preset("kinect_v1")

    def recordings() -> Iterator[Recording]:
        for sign in signs:
            for name in subjects:
                subject = get_subject(name)
                spec = SequenceSpec(sign=sign, subject=subject, distance_mm=distance_mm,
                                    repetition=0,
                                    seed=sequence_seed(seed, sign, name, distance_mm, 0),
                                    sensor=sensor, noise=depth_noise, skeleton_noise=noise)
                yield simulate(spec).recording

    stats = skeleton_statistics(recordings(), **options)
    stats["source"] = {"dataset": "simulator", "seed": int(seed), "signs": list(signs),
                       "subjects": list(subjects), "distance_mm": float(distance_mm),
                       "skeleton_noise_level": float(noise.level), "resolution": resolution}
    return stats
