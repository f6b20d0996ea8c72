"""One simulated recording: perform, render, add sensor noise, read the skeleton.

:func:`simulate` turns a :class:`SequenceSpec` into a :class:`jsl.core.recording.Recording`
with everything the recognizer and a person checking the data need: noisy depth,
the user mask, the noisy and the clean skeleton (3D and pixel) with tracking states,
intrinsics, frame rate and every parameter in ``meta``.

Random streams: the spec's ``seed`` seeds a ``numpy.random.SeedSequence`` whose
three children drive, in this order, the performance variation, the depth noise
and the skeleton noise. Changing the noise settings therefore never changes the
movement, and any sequence can be regenerated alone from its manifest row.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import Recording

from .body import Anthropometry
from .build import SignerModel, build_model
from .camera import DepthSensor
from .noise import DepthNoise, to_depth_mm
from .perform import Performance, Variation, neutral_point_world, perform
from .render import DepthRenderer
from .signs import DEFAULT_VOCABULARY, Sign, get_sign
from .skeleton import camera_pose, joint_visibility, set_camera, world_to_sdk
from .skeleton_noise import SkeletonNoise

__all__ = [
    "GENERATOR_VERSION",
    "SequenceSpec",
    "SimulatedSequence",
    "render_performance",
    "simulate",
    "worker_cache",
]

#: Bumped whenever the output for the same spec changes (see the README's changelog).
GENERATOR_VERSION = "1.5.0"

#: Background pixels nearer than this to the signer-less render count as the user.
_USER_MARGIN_M = 0.02


@dataclass(frozen=True)
class SequenceSpec:
    """Everything that determines one simulated sequence."""

    sign: str
    subject: Anthropometry
    distance_mm: float
    repetition: int
    seed: int
    sensor: DepthSensor
    noise: DepthNoise
    skeleton_noise: SkeletonNoise
    variation: Variation = field(default_factory=Variation)
    #: The vocabulary ``sign`` belongs to (a built-in name or a folder).
    vocabulary: str = DEFAULT_VOCABULARY


@dataclass(frozen=True)
class SimulatedSequence:
    recording: Recording
    skeleton_px: NDArray[np.float32]
    skeleton_clean_px: NDArray[np.float32]
    performance: Performance
    ik_error_max_m: float


class _WorkerCache:
    """Per-process signer models and renderers, built on first use and reused.

    Holds a GL context once a renderer exists: create it only inside worker
    processes (or the one process doing the work), never before forking.
    """

    def __init__(self) -> None:
        self._entries: dict[tuple, tuple[SignerModel, DepthRenderer]] = {}

    def get(self, subject: Anthropometry, sensor: DepthSensor) -> tuple[SignerModel, DepthRenderer]:
        key = (subject, sensor)
        if key not in self._entries:
            if len(self._entries) >= 8:          # sampled subjects: keep memory bounded
                _, (_, old) = self._entries.popitem()
                old.close()
            sm = build_model(subject, sensor)
            self._entries[key] = (sm, DepthRenderer(sm.model, sensor))
        return self._entries[key]


worker_cache = _WorkerCache()


def simulate(spec: SequenceSpec, *, cache: _WorkerCache = worker_cache) -> SimulatedSequence:
    """Render ``spec`` into a recording (see the module docstring)."""
    rng_perf, rng_depth, rng_skel = (np.random.default_rng(s)
                                     for s in np.random.SeedSequence(spec.seed).spawn(3))
    perf = spec.variation.sample(rng=rng_perf)
    meta = {
        "sign": spec.sign,
        "subject": spec.subject.name,
        "distance_mm": float(spec.distance_mm),
        "repetition": int(spec.repetition),
        "seed": int(spec.seed),
    }
    sign = get_sign(spec.sign, spec.vocabulary)
    return render_performance(spec, sign, perf, meta=meta, rng_depth=rng_depth,
                              rng_skel=rng_skel, cache=cache, source=f"<simulated {spec.sign}>")


def place_camera(sm: SignerModel, renderer: DepthRenderer, spec: Any, perf: Performance,
                 qpos0: NDArray[np.float64]
                 ) -> tuple[mujoco.MjData, NDArray[np.float32], NDArray[np.float64],
                            NDArray[np.float64]]:
    """Aim the sensor at the performance's neutral point from ``spec.distance_mm`` (with
    the performance's camera height and tilt); return the MuJoCo data in the first pose
    ``qpos0``, the background's depth in metres (the scene without the signer) and the
    camera's position and axes in the world."""
    sensor = spec.sensor
    cam_pos, cam_axes = camera_pose(
        neutral_point_world(sm, perf), spec.distance_mm / 1000.0,
        height_m=sensor.height_m + perf.camera_height_m,
        tilt_deg=sensor.tilt_deg + perf.camera_tilt_deg)
    set_camera(sm.model, cam_pos, cam_axes)
    data = mujoco.MjData(sm.model)
    data.qpos[:] = qpos0
    mujoco.mj_kinematics(sm.model, data)
    mujoco.mj_camlight(sm.model, data)
    return data, renderer.render_m(data, signer=False), cam_pos, cam_axes


def frame_buffers(n: int, sensor: DepthSensor
                  ) -> tuple[NDArray[np.uint16], NDArray[np.float32], NDArray[np.bool_],
                             NDArray[np.float64]]:
    """Arrays for ``n`` frames: noisy depth (mm), clean depth (m), user mask, and the 20
    joints in the world."""
    shape = (n, sensor.height, sensor.width)
    return (np.empty(shape, np.uint16), np.empty(shape, np.float32), np.empty(shape, np.bool_),
            np.empty((n, 20, 3)))


def render_performance(spec: Any, sign: Sign, perf: Performance, *, meta: dict[str, Any],
                       rng_depth: np.random.Generator, rng_skel: np.random.Generator,
                       t_norm: NDArray[np.float64] | None = None,
                       cache: _WorkerCache = worker_cache, source: str = "<simulated>",
                       ) -> SimulatedSequence:
    """Perform ``sign`` with ``perf``, render it and add the sensor's noise.

    ``spec`` supplies ``subject``, ``distance_mm``, ``sensor``, ``noise``,
    ``skeleton_noise`` and ``variation`` (a :class:`SequenceSpec` or a
    :class:`jsl.sim.sentence.SentenceSpec`); ``t_norm`` the frames' normalised times
    (default: the performance's duration at the sensor's frame rate). ``meta`` gives the
    recording's labels; the parameters every recording carries are added to it.
    """
    sm, renderer = cache.get(spec.subject, spec.sensor)
    m = sm.model
    sensor = spec.sensor
    intr = sensor.intrinsics
    qpos, ik_err = perform(sm, sign, perf, fps=sensor.fps, t_norm=t_norm)
    data, background_m, cam_pos, cam_axes = place_camera(sm, renderer, spec, perf, qpos[0])

    n = len(qpos)
    depth_mm, clean_m, user, joints_world = frame_buffers(n, sensor)
    user_below_m = background_m - _USER_MARGIN_M
    for k in range(n):
        data.qpos[:] = qpos[k]
        mujoco.mj_kinematics(m, data)
        mujoco.mj_camlight(m, data)
        clean = renderer.render_m(data, background_m=background_m)
        clean_m[k] = clean
        seen = spec.noise.seen_depth(clean, sensor=sensor)   # the user image is labelled on it
        depth_mm[k] = to_depth_mm(spec.noise.apply(seen, sensor=sensor, rng=rng_depth,
                                                   from_seen=True))
        np.less(seen, user_below_m, out=user[k])
        user[k] &= depth_mm[k] > 0
        joints_world[k] = data.site_xpos[sm.joint_sites]

    joints_m = world_to_sdk(joints_world, cam_pos, cam_axes)
    visible = joint_visibility(joints_m, clean_m, intr, sensor)
    noisy_m, tracking = spec.skeleton_noise.apply(joints_m, visible, fps=sensor.fps, rng=rng_skel)

    meta = {
        **meta,
        "source": "simulator",
        "generator_version": GENERATOR_VERSION,
        "subject_dims": spec.subject.to_dict(),
        "sensor": {"name": sensor.name, "width": sensor.width, "height": sensor.height,
                   "focal_px": sensor.focal_px, "height_m": sensor.height_m,
                   "tilt_deg": sensor.tilt_deg},
        "noise": spec.noise.to_dict(),
        "skeleton_noise": spec.skeleton_noise.to_dict(),
        "variation": spec.variation.to_dict(),
        "performance": perf.to_dict(),
        "camera_pos_m": cam_pos.tolist(),
        "ik_error_max_mm": float(ik_err.max() * 1000),
    }
    rec = Recording(
        skeleton_m=noisy_m.astype(np.float32), tracking_state=tracking.astype(np.uint8),
        fps=sensor.fps, meta=meta, intrinsics=intr, depth_mm=depth_mm, user_mask=user,
        skeleton_clean_m=joints_m.astype(np.float32), source=source)
    return SimulatedSequence(
        recording=rec,
        skeleton_px=intr.project(noisy_m).astype(np.float32),
        skeleton_clean_px=intr.project(joints_m).astype(np.float32),
        performance=perf,
        ik_error_max_m=float(ik_err.max()),
    )
