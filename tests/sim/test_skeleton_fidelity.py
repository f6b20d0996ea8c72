"""The calibrated joint sites and skeleton noise against real Kinect v1 statistics.

The real side is the committed ``assets/fidelity/kinect_v1_skeleton.json`` (MSRC-12);
targets: every length ratio within 10 % of the real median, still-joint step median
and 95th percentile within 1.5x, torso jump rate within 2x.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from jsl.core.recording import JOINT_INDEX, NOT_TRACKED, TRACKED, Recording
from jsl.fidelity.skeleton import (LENGTHS, SIM_SIGNS, real_skeleton_statistics,
                                   simulated_skeleton_statistics, skeleton_statistics)
from jsl.sim.body import SUBJECTS, get_subject
from jsl.sim.build import build_model
from jsl.sim.camera import sensor_preset
from jsl.sim.perform import NOMINAL, perform
from jsl.sim.signs import get_sign
from jsl.sim.skeleton_noise import SkeletonNoise

ASSET = Path(__file__).resolve().parents[2] / "assets" / "fidelity" / "kinect_v1_skeleton.json"
FPS = 30.0
J_HC, J_SPINE, J_SC, J_HEAD = (JOINT_INDEX[j] for j in
                               ("HIP_CENTER", "SPINE", "SHOULDER_CENTER", "HEAD"))


@pytest.fixture(scope="module")
def real() -> dict:
    return json.loads(ASSET.read_text())


def _ratio_ok(sim: float | None, real: float | None, tol: float) -> bool:
    return sim is not None and real is not None and 1 / tol <= sim / real <= tol


def _sites(subject: str, sign: str | None = None) -> np.ndarray:
    """Clean joint sites (T, 20, 3), world metres, of ``subject`` performing ``sign``
    (None: the zero pose, one frame)."""
    sm = build_model(get_subject(subject), sensor_preset("kinect_v1"))
    qpos = (sm.model.qpos0[None] if sign is None
            else perform(sm, get_sign(sign), NOMINAL, fps=FPS)[0])
    return sm.joint_positions_m(qpos)


def _recording(joints_m: np.ndarray, states: np.ndarray | None = None) -> Recording:
    states = np.full(joints_m.shape[:2], TRACKED, np.uint8) if states is None else states
    return Recording(skeleton_m=joints_m.astype(np.float32), tracking_state=states, fps=FPS)


@functools.lru_cache(maxsize=4)
def _still_pose(depth_m: float) -> np.ndarray:
    """The 1.76 m subject standing, zero pose, as SDK joints with HIP_CENTER at ``depth_m``."""
    sm = build_model(get_subject("haruto"), sensor_preset("kinect_v1"))
    data = mujoco.MjData(sm.model)
    mujoco.mj_kinematics(sm.model, data)
    w = data.site_xpos[sm.joint_sites]
    return np.stack([-w[:, 1], w[:, 2] - 1.0, depth_m - w[:, 0]], axis=-1)


def _noisy_still(noise: SkeletonNoise, depth_m: float, n: int = 16, frames: int = 150):
    pose = np.repeat(_still_pose(depth_m)[None], frames, axis=0)
    visible = np.ones(pose.shape[:2], bool)
    for seed in range(n):
        out, states = noise.apply(pose, visible, fps=FPS, rng=np.random.default_rng(seed))
        yield _recording(out, states)


def test_asset_names_its_source(real: dict) -> None:
    src = real["source"]
    assert src["repository"].endswith("corazza/pose")
    assert src["commit"] == "d480ab327de810810ee52cf5e1d4ac7666c6e6dc"
    assert src["n_people"] == 30 and src["n_files"] > 550
    assert real["n_frames"] > 500_000
    # the real Kinect: sub-millimetre still steps, rare torso jumps
    assert 0.2 < real["still_step_mm"]["median"] < 0.6
    assert real["jump_rate"]["torso"] < 0.01


def test_joint_sites_match_real_proportions(real: dict) -> None:
    """Zero pose, median over the four built-in subjects (1.55-1.90 m): every length but
    the upper arm's (which depends on the arm's pose) within 10 % of the real median."""
    stats = skeleton_statistics([_recording(np.repeat(_sites(name), 12, axis=0))
                                 for name in sorted(SUBJECTS)])
    for name in LENGTHS:
        if name != "upper_arm":
            sim, ref = stats["length_ratio"][name]["median"], real["length_ratio"][name]["median"]
            assert sim == pytest.approx(ref, rel=0.10), name
    # the separation itself: 0.19 of stature for the average proportions (1.76 m: 33 cm)
    assert stats["length_m"]["shoulder_width"]["median"] == pytest.approx(
        0.19 * np.median([s.stature_m for s in SUBJECTS.values()]), rel=0.05)


@pytest.mark.slow
def test_performed_sites_match_real_proportions(real: dict) -> None:
    """Signing (the benchmark's signs, clean joints, no rendering): every length."""
    stats = skeleton_statistics([_recording(_sites(name, sign)) for name in sorted(SUBJECTS)
                                 for sign in SIM_SIGNS])
    for name in LENGTHS:
        sim, ref = stats["length_ratio"][name]["median"], real["length_ratio"][name]["median"]
        assert sim == pytest.approx(ref, rel=0.10), name


def test_anatomical_sites_would_fail(real: dict) -> None:
    """The check discriminates: the anatomical shoulder width and hip joints are far off."""
    a = get_subject("haruto")
    hip_width_ratio = 2 * 0.085 * a.stature_m / a.shoulder_width_m
    assert not 0.9 < hip_width_ratio / real["length_ratio"]["hip_width"]["median"] < 1.1


def test_calibrated_noise_hits_real_jitter_and_jumps(real: dict) -> None:
    stats = skeleton_statistics(_noisy_still(SkeletonNoise(), real["skeleton_depth_m"]))
    for q in ("median", "p95"):
        assert _ratio_ok(stats["still_step_mm"][q], real["still_step_mm"][q], 1.5), q
    assert _ratio_ok(stats["jump_rate"]["torso"], real["jump_rate"]["torso"], 2.0)
    # lengths barely change with the noise
    for name in ("hip_width", "spine_hip_center", "head_shoulder_center"):
        assert stats["length_ratio"][name]["median"] == pytest.approx(
            skeleton_statistics([_recording(np.repeat(
                _still_pose(real["skeleton_depth_m"])[None], 20, axis=0))])
            ["length_ratio"][name]["median"], rel=0.05)


def test_legacy_noise_misses_the_real_jitter(real: dict) -> None:
    stats = skeleton_statistics(_noisy_still(SkeletonNoise.preset("legacy"),
                                             real["skeleton_depth_m"], n=6))
    assert stats["still_step_mm"]["median"] > 10 * real["still_step_mm"]["median"]
    assert stats["jump_rate"]["torso"] > 4 * real["jump_rate"]["torso"]


@pytest.mark.slow
def test_simulated_sequences_hit_the_targets(real: dict) -> None:
    """Rendered sequences (occlusion, performance variation, depth noise) end to end."""
    sim = simulated_skeleton_statistics(7, signs=("meet", "come"), subjects=("ken", "haruto"))
    assert sim["n_recordings"] == 4 and sim["still_step_mm"]["n_steps"] > 100
    for name in LENGTHS:
        assert sim["length_ratio"][name]["median"] == pytest.approx(
            real["length_ratio"][name]["median"], rel=0.10), name
    for q in ("median", "p95"):
        assert _ratio_ok(sim["still_step_mm"][q], real["still_step_mm"][q], 1.5), q
    # bones wobble within a sequence as the real tracker's do (the pose-dependent arm
    # error; tuned on seed 100, reported on seed 200, checked here on seed 7)
    for name in ("upper_arm", "forearm", "shoulder_width"):
        assert _ratio_ok(sim["length_sd_mm"][name], real["length_sd_mm"][name], 1.5), name


# ---------------------------------------------------------------- the statistics themselves

def test_statistics_of_a_known_skeleton() -> None:
    """Lengths, rest detection, still steps and jumps on a skeleton built to known values."""
    n = 90
    pose = np.repeat(_still_pose(2.5)[None], n, axis=0)   # a copy: the cache stays intact
    pose[:, J_HC, 0] += 0.0005 * np.arange(n)             # HIP_CENTER drifts 0.5 mm per frame
    pose[40, J_HEAD] += [0.0, 0.2, 0.0]                   # one 20 cm spike: two jumps
    moving = pose.copy()
    moving[:, [J_HC, J_SPINE, J_SC], 0] += 0.12 * np.arange(n)[:, None]  # 3.6 m/s: jumps
    states = np.full(pose.shape[:2], TRACKED, np.uint8)
    states[10:12] = NOT_TRACKED                           # a lost skeleton
    stats = skeleton_statistics([_recording(pose, states), _recording(moving)])
    assert stats["n_recordings"] == 2 and stats["n_frames"] == 2 * n
    assert stats["not_tracked_rate"] == pytest.approx(2 / (2 * n))
    assert stats["still_step_mm"]["per_joint"]["HIP_CENTER"] == pytest.approx(0.5, abs=1e-3)
    assert stats["still_step_mm"]["per_joint"]["SPINE"] == pytest.approx(0.0, abs=1e-3)
    # only the first recording rests, away from the lost frames (window: 2 x 0.25 s)
    assert 0.3 < stats["still_step_mm"]["rest_fraction"] < 0.5
    n_torso_steps = 6 * ((n - 1) - 3) + 6 * (n - 1)        # 3 steps touch the lost frames
    assert stats["jump_rate"]["torso"] == pytest.approx((2 + 2 + 3 * (n - 1)) / n_torso_steps)
    widths = [np.linalg.norm(p[0, 4] - p[0, 8]) for p in (pose, moving)]
    assert stats["shoulder_width_m"]["median"] == pytest.approx(np.median(widths), rel=1e-6)
    with pytest.raises(ValueError, match="no recordings"):
        skeleton_statistics([])


def test_real_statistics_read_msrc12_files() -> None:
    fixture = Path(__file__).resolve().parents[1] / "fixtures" / "realdata" / "msrc12"
    stats = real_skeleton_statistics(fixture)
    assert stats["source"]["n_files"] == 2 and stats["source"]["n_people"] == 2
    assert stats["inferred_rate"] is None          # MSRC-12 stores no tracking states
    assert stats["n_frames"] > 50
    json.dumps(stats)                              # JSON-ready
    with pytest.raises(ValueError, match="no such file"):
        real_skeleton_statistics(fixture / "missing")
    with pytest.raises(ValueError, match="every"):
        real_skeleton_statistics(fixture, every=0)
