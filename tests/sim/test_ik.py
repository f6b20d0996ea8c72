"""Inverse kinematics reaches every keyframe of every sign for every built-in subject."""

import mujoco
import numpy as np
import pytest

from jsl.sim.body import SUBJECTS
from jsl.sim.build import build_model
from jsl.sim.camera import KINECT_V1
from jsl.sim.ik import solve_palm
from jsl.sim.perform import NOMINAL, Variation, perform
from jsl.sim.signs import load_signs

SIGNS = load_signs()


@pytest.fixture(scope="module", params=list(SUBJECTS))
def signer(request):
    return build_model(SUBJECTS[request.param], KINECT_V1)


def _key_times(sign):
    keys = np.union1d(sign.key_times("L"), sign.key_times("R"))
    # Dense frames between the keys, as in a real performance (warm starts), keys included.
    return np.union1d(keys, np.linspace(0, 1, 31))


def test_reach_error_below_1cm_at_all_keyframes(signer):
    worst = 0.0
    for sign in SIGNS.values():
        t = _key_times(sign)
        _, err = perform(signer, sign, NOMINAL, fps=30.0, t_norm=t)
        at_keys = np.isin(t, np.union1d(sign.key_times("L"), sign.key_times("R")))
        worst = max(worst, err[at_keys].max())
    assert worst <= 0.01, f"worst keyframe reach error {worst * 1000:.1f} mm"


def test_solver_reaches_pose_of_a_known_configuration(signer):
    """A target made from a real joint configuration is reached in position and orientation."""
    data = mujoco.MjData(signer.model)
    data.qpos[3] = 1
    data.qpos[signer.arm_qpos["r"]] = np.radians([40, 20, -10, 70, 30, 10, 5])
    mujoco.mj_kinematics(signer.model, data)
    site = signer.palm_sites["r"]
    pos, rot = data.site_xpos[site].copy(), data.site_xmat[site].reshape(3, 3).copy()
    data.qpos[signer.arm_qpos["r"]] = np.radians([10, 5, 0, 40, 0, 0, 0])
    result = solve_palm(signer, data, "r", pos, rot)
    assert result.pos_error_m < 1e-3 and result.rot_error_rad < np.radians(2)


def test_variation_moves_the_hands_but_nominal_is_reproducible(signer):
    sign = SIGNS["compare"]
    q1, _ = perform(signer, sign, NOMINAL, fps=30.0)
    q2, _ = perform(signer, sign, NOMINAL, fps=30.0)
    np.testing.assert_array_equal(q1, q2)
    varied = Variation().sample(rng=np.random.default_rng(5))
    q3, _ = perform(signer, sign, varied, fps=30.0)
    assert len(q3) != len(q1) or not np.allclose(q3, q1)
    assert Variation(enabled=False).sample(rng=np.random.default_rng(5)) == NOMINAL
