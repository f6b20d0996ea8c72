"""The signer model: compiles, has the advertised structure, and its bones match the body."""

import mujoco
import numpy as np
import pytest

from jsl.core.recording import JOINTS
from jsl.sim.body import SUBJECTS, Anthropometry, get_subject, sample_subject
from jsl.sim.build import (ARM_JOINTS, HAND_JOINTS, KINECT_ELBOW_FRACTION, KINECT_SHOULDER_FRACTION,
                           KINECT_WRIST_FRACTION, N_HINGES, build_model)
from jsl.sim.camera import KINECT_V1


@pytest.fixture(scope="module", params=list(SUBJECTS))
def signer(request):
    return build_model(SUBJECTS[request.param], KINECT_V1)


def _site(sm, data, name):
    return data.site_xpos[mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_SITE, name)]


def test_compiles_with_pinned_counts(signer):
    m = signer.model
    assert m.njnt == 1 + N_HINGES == 60          # free root + 59 hinges
    assert m.nq == 7 + N_HINGES
    assert m.nbody == 42
    assert len(HAND_JOINTS) == 20                 # at least 20 DOF per hand
    assert len(ARM_JOINTS) == 7
    for side in ("l", "r"):
        for j in ARM_JOINTS:
            assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_{j}") >= 0
        for j in HAND_JOINTS:
            assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_{j}") >= 0


def test_kinect_sites_in_sdk_order(signer):
    names = [mujoco.mj_id2name(signer.model, mujoco.mjtObj.mjOBJ_SITE, int(s))
             for s in signer.joint_sites]
    assert names == list(JOINTS)


def test_steps_without_warnings(signer):
    data = mujoco.MjData(signer.model)
    data.qpos[2] = signer.subject.hip_height_m
    data.qpos[3] = 1
    for _ in range(3):
        mujoco.mj_step(signer.model, data)
    assert not any(w.number for w in data.warning)


def test_kinect_sites_ride_their_bones(signer):
    """Sites where the Kinect tracker puts them, rigidly on their bodies in any pose."""
    a = signer.subject
    data = mujoco.MjData(signer.model)
    data.qpos[3] = 1
    rng = np.random.default_rng(3)
    data.qpos[7:] = rng.uniform(-0.5, 0.5, signer.model.nq - 7)
    mujoco.mj_kinematics(signer.model, data)
    for side in ("LEFT", "RIGHT"):
        elbow, wrist = _site(signer, data, f"ELBOW_{side}"), _site(signer, data, f"WRIST_{side}")
        assert np.linalg.norm(wrist - elbow) == pytest.approx(
            (KINECT_WRIST_FRACTION - KINECT_ELBOW_FRACTION) * a.forearm_m, abs=1e-9)
    width = np.linalg.norm(_site(signer, data, "SHOULDER_LEFT") - _site(signer, data, "SHOULDER_RIGHT"))
    assert width == pytest.approx(KINECT_SHOULDER_FRACTION * a.shoulder_width_m, abs=1e-9)
    # standing: the tracker's joints, not the anatomical centres (kinect_models.md §4.6)
    data.qpos[:] = signer.model.qpos0
    mujoco.mj_kinematics(signer.model, data)
    H = a.stature_m
    height = {j: _site(signer, data, j)[2] for j in JOINTS}
    assert height["SPINE"] - height["HIP_CENTER"] == pytest.approx(0.044 * H, abs=0.005)
    hips = np.linalg.norm(_site(signer, data, "HIP_LEFT") - _site(signer, data, "HIP_RIGHT"))
    assert hips == pytest.approx(0.085 * H, abs=0.005)
    pivot = data.xpos[mujoco.mj_name2id(signer.model, mujoco.mjtObj.mjOBJ_BODY, "l_upper_arm")]
    assert pivot[2] - height["SHOULDER_LEFT"] > 0.05 * H      # below the shoulder joint
    assert height["HEAD"] == pytest.approx(height["SHOULDER_CENTER"] + 0.107 * H, abs=0.005)


def test_standing_heights_and_hand_size(signer):
    a = signer.subject
    data = mujoco.MjData(signer.model)
    data.qpos[2] = a.hip_height_m
    data.qpos[3] = 1
    mujoco.mj_kinematics(signer.model, data)
    pivot = data.xpos[mujoco.mj_name2id(signer.model, mujoco.mjtObj.mjOBJ_BODY, "l_upper_arm")]
    assert pivot[2] == pytest.approx(a.shoulder_height_m, abs=0.01)
    # Hand ~19 cm for an adult: wrist to the tip of the middle finger's last capsule.
    m = signer.model
    tip_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "r_middle_3")
    wrist = data.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "r_hand")]   # the crease
    reach = data.geom_xmat[tip_geom].reshape(3, 3)[:, 2] * (
        m.geom_size[tip_geom][1] + m.geom_size[tip_geom][0])
    ends = data.geom_xpos[tip_geom] + np.array([reach, -reach])
    length = np.linalg.norm(ends - wrist, axis=1).max()
    assert length == pytest.approx(a.hand_length_m, rel=0.12)
    assert 0.16 < SUBJECTS["haruto"].hand_length_m < 0.21


def test_subjects_span_statures():
    statures = sorted(s.stature_m for s in SUBJECTS.values())
    assert len(statures) >= 4 and statures[0] <= 1.56 and statures[-1] >= 1.89


def test_sampled_subjects_are_seeded_and_plausible():
    a = sample_subject("x", rng=np.random.default_rng(7))
    b = sample_subject("x", rng=np.random.default_rng(7))
    c = sample_subject("x", rng=np.random.default_rng(8))
    assert a == b and a != c
    assert 1.45 <= a.stature_m <= 2.05
    assert 0.15 < a.upper_arm_m / a.stature_m < 0.22


def test_bad_subjects_rejected():
    with pytest.raises(ValueError, match="unknown subject 'nobody'"):
        get_subject("nobody")
    with pytest.raises(ValueError, match="must be positive"):
        Anthropometry.from_stature("bad", 1.7, forearm_m=-0.1)
