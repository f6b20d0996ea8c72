"""Whole-body motion: the ``body:`` channels of a script (bend, crouch, kick), their
validation, the legs' inverse kinematics, and the JSL signs performed as before."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from jsl.core.recording import JOINT_INDEX
from jsl.sim import signs as S
from jsl.sim.body import get_subject
from jsl.sim.build import LEG_JOINTS, build_model
from jsl.sim.camera import sensor_preset
from jsl.sim.ik import solve_leg
from jsl.sim.perform import NOMINAL, Variation, perform

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "sim" / "meet_ken_2000mm_seed3.json"

HEADER = """name: {name}
description: "test gesture"
ja: "-"
hands: 2
duration_s: 1.0
confidence: test
keys:
"""


def _vocabulary(tmp_path: Path, **scripts: str) -> Path:
    d = tmp_path / "voc"
    d.mkdir(parents=True, exist_ok=True)
    shutil.copy(S.default_directory() / "_vocabulary.yaml", d)
    for name, keys in scripts.items():
        (d / f"{name}.yaml").write_text(HEADER.format(name=name) + keys, encoding="utf-8")
    return d


BOW = """  - {t: 0.0, L: REST, R: REST}
  - {t: 0.5, body: {bend_deg: 45}}
  - {t: 1.0, L: REST, R: REST}
"""
CROUCH = """  - {t: 0.0, L: REST, R: REST}
  - {t: 0.5, body: {drop_L: 0.6}}
  - {t: 1.0, L: REST, R: REST}
"""
KICK = """  - {t: 0.0, L: REST, R: REST}
  - {t: 0.5, body: {lift_R_deg: 70, knee_R_deg: 10}}
  - {t: 1.0, L: REST, R: REST}
"""


@pytest.fixture(scope="module")
def signer():
    return build_model(get_subject("ken"), sensor_preset("kinect_v1"))


@pytest.fixture(scope="module")
def moves(tmp_path_factory):
    d = _vocabulary(tmp_path_factory.mktemp("moves"), bow=BOW, crouch=CROUCH, kick=KICK)
    return S.load_signs(d)


def _joints(signer, qpos: np.ndarray) -> np.ndarray:
    """(T, 20, 3) world positions of the Kinect joint sites; z up, x forward."""
    return signer.joint_positions_m(qpos)


def _track(joints: np.ndarray, name: str) -> np.ndarray:
    return joints[:, JOINT_INDEX[name]]


def _moved_m(joints: np.ndarray, name: str) -> float:
    track = _track(joints, name)
    return float(np.linalg.norm(track - track[0], axis=1).max())


def test_bow_lowers_the_head_and_shoulders_over_planted_feet(signer, moves):
    qpos, err = perform(signer, moves["bow"], NOMINAL, fps=30)
    j = _joints(signer, qpos)
    mid = len(qpos) // 2
    head, shoulders = _track(j, "HEAD"), _track(j, "SHOULDER_CENTER")
    assert head[0, 2] - head[mid, 2] > 0.12 and head[mid, 0] - head[0, 0] > 0.3
    assert shoulders[0, 2] - shoulders[mid, 2] > 0.08
    lean = np.degrees(np.arctan2(*(shoulders[mid] - _track(j, "HIP_CENTER")[mid])[[0, 2]]))
    assert 38 < lean < 52                                   # the trunk leans by bend_deg
    for foot in ("FOOT_LEFT", "FOOT_RIGHT", "ANKLE_LEFT", "ANKLE_RIGHT"):
        assert _moved_m(j, foot) < 0.01
    assert err.max() < 0.01                                 # the arms ride along
    np.testing.assert_allclose(qpos[-1], qpos[0], atol=1e-3)   # back to standing


def test_crouch_lowers_the_hips_with_the_feet_planted(signer, moves):
    qpos, _ = perform(signer, moves["crouch"], NOMINAL, fps=30)
    j = _joints(signer, qpos)
    mid = len(qpos) // 2
    drop_m = 0.6 * signer.subject.arm_reach_m
    hips = _track(j, "HIP_CENTER")
    assert hips[0, 2] - hips[mid, 2] == pytest.approx(drop_m, abs=0.02)
    knee = qpos[mid, signer.leg_qpos["r"][list(LEG_JOINTS).index("knee")]]
    assert np.degrees(knee) > 60
    knees = _track(j, "KNEE_RIGHT")
    assert knees[mid, 0] - knees[0, 0] > 0.1                 # the knees go forward
    for foot in ("FOOT_LEFT", "FOOT_RIGHT"):
        assert _moved_m(j, foot) < 0.005
    for ankle in ("ANKLE_LEFT", "ANKLE_RIGHT"):
        assert _moved_m(j, ankle) < 0.015                   # the tracker's ankle: on the shin
    assert j[:, :, 2].min() > -0.005                        # nothing goes below the floor


def test_kick_lifts_one_foot_while_the_other_stays_on_the_floor(signer, moves):
    qpos, _ = perform(signer, moves["kick"], NOMINAL, fps=30)
    j = _joints(signer, qpos)
    right, left = _track(j, "FOOT_RIGHT"), _track(j, "FOOT_LEFT")
    assert right[:, 2].max() - right[0, 2] > 0.3 and right[:, 0].max() - right[0, 0] > 0.4
    assert _moved_m(j, "FOOT_LEFT") < 1e-9 and _moved_m(j, "HIP_CENTER") < 1e-9
    assert left[0, 2] == pytest.approx(right[0, 2])


def test_the_leg_solution_reaches_its_target():
    thigh, shank = 0.42, 0.40
    for fwd, up in ((0.0, -0.82), (0.2, -0.5), (-0.1, -0.3), (0.3, -0.7)):
        hip, knee = solve_leg(thigh, shank, fwd, up)
        beta = hip - knee                                   # the shank's angle forward
        reached = thigh * np.array([np.sin(hip), -np.cos(hip)]) + \
            shank * np.array([np.sin(beta), -np.cos(beta)])
        np.testing.assert_allclose(reached, [fwd, up], atol=1e-9)
        assert knee >= 0                                    # the knee bends forward only
    assert solve_leg(thigh, shank, 0.0, -2.0) == pytest.approx((0.0, 0.0))   # out of reach


def test_body_channels_interpolate_from_and_to_standing(moves):
    body = moves["crouch"].sample_body(np.linspace(0, 1, 11))
    assert set(body) == set(S.BODY_FIELDS)
    drop = body["drop_L"]
    assert drop[0] == drop[-1] == 0.0 and drop[5] == pytest.approx(0.6)
    assert np.all(np.diff(drop[:6]) >= 0) and drop.max() <= 0.6 + 1e-12   # no overshoot
    assert not np.any(body["bend_deg"]) and not np.any(body["lift_R_deg"])
    assert S.get_sign("meet").sample_body([0.5]) is None


def test_the_amplitude_variation_scales_the_body_motion(signer, moves):
    perf = Variation().sample(rng=np.random.default_rng(4))
    qpos, _ = perform(signer, moves["crouch"], perf, fps=30)
    hips = _track(_joints(signer, qpos), "HIP_CENTER")
    drop_m = 0.6 * signer.subject.arm_reach_m * perf.amplitude
    assert hips[0, 2] - hips[:, 2].min() == pytest.approx(drop_m, abs=0.02)


@pytest.mark.parametrize("keys, problem", [
    ("  - {t: 0.0, L: REST, R: REST}\n  - {t: 0.5, body: {bend: 30}}\n"
     "  - {t: 1.0, L: REST, R: REST}\n", "keys[1] (t=0.5) body: unknown field(s) ['bend']"),
    ("  - {t: 0.0, L: REST, R: REST}\n  - {t: 0.5, body: {drop_L: 1.5}}\n"
     "  - {t: 1.0, L: REST, R: REST}\n", "keys[1] (t=0.5) body drop_L = 1.5 is outside [0.0, 1.0]"),
    ("  - {t: 0.0, L: REST, R: REST}\n  - {t: 0.5, body: {lift_R_deg: 40, knee_L_deg: 20}}\n"
     "  - {t: 1.0, L: REST, R: REST}\n", "keys[1] (t=0.5) body: both legs lifted"),
    ("  - {t: 0.0, L: REST, R: REST}\n  - {t: 0.5, body: 30}\n"
     "  - {t: 1.0, L: REST, R: REST}\n", "keys[1] (t=0.5) body must be a mapping"),
    ("  - {t: 0.0, L: REST, R: REST}\n  - {t: 0.5, body: {bend_deg: deep}}\n"
     "  - {t: 1.0, L: REST, R: REST}\n", "keys[1] (t=0.5) body bend_deg must be a finite number"),
])
def test_bad_body_keys_give_one_line_errors(tmp_path, keys, problem):
    d = _vocabulary(tmp_path, bad=keys)
    with pytest.raises(S.SignSpecError) as e:
        S.load_signs(d)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(d / "bad.yaml")) and problem in msg


def test_a_body_only_key_keeps_the_arms_on_their_own_keys(tmp_path):
    d = _vocabulary(tmp_path, hold=BOW)
    sign = S.load_signs(d)["hold"]
    assert [k.t for k in sign.keys["R"]] == [0.0, 1.0]
    assert [k.t for k in sign.body.keys] == [0.0, 0.5, 1.0]


def test_the_msrc12_whole_body_gestures_move_the_legs_and_trunk():
    signs = S.load_signs("msrc12")
    assert len(signs) >= 12           # 12 gestures, some in several performance styles
    peak = {name: {f: float(v.max()) for f, v in signs[name].sample_body(
        np.linspace(0, 1, 101)).items()} for name in ("duck", "bow", "kick")}
    assert peak["duck"]["drop_L"] > 0.5 and peak["bow"]["bend_deg"] > 40
    assert peak["kick"]["lift_R_deg"] > 45 and peak["kick"]["lift_L_deg"] == 0
    assert all(signs[n].body is None for n in signs if n not in ("duck", "bow", "kick"))


@pytest.mark.render
@pytest.mark.slow
def test_jsl_signs_render_bit_identically_to_the_arm_only_simulator():
    """A JSL sign (no body: keys) renders exactly what the simulator rendered before the
    legs had joints (digests recorded from that version, same machine type). The skeleton
    noise's pose-dependent arm error came later; it is off here, so the digests still
    compare the body alone. The depth digest is that of generator 1.5.0's noise chain
    (re-recorded when the chain changed; the skeleton digests are still the first
    ones)."""
    from jsl.sim.noise import noise_preset
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.skeleton_noise import SkeletonNoise
    spec = SequenceSpec(sign="meet", subject=get_subject("ken"), distance_mm=2000.0,
                        repetition=0, seed=3, sensor=sensor_preset("kinect_v1"),
                        noise=noise_preset("kinect_v1"), skeleton_noise=SkeletonNoise(level=1.0, pose_error_mm=(0.0, 0.0, 0.0, 0.0)))
    rec = simulate(spec).recording
    expected = json.loads(FIXTURE.read_text())
    got = {k: hashlib.sha256(np.ascontiguousarray(getattr(rec, k)).tobytes()).hexdigest()
           for k in expected}
    assert got == expected
