"""The simulator's skeletons are in the Kinect SDK's conventions, so a real skeleton and a
simulated one of the same pose give the same arm features (jsl.recognizer.arm).

SDK skeleton space (shared/reference/kinect-formats.md): metres, origin at the sensor,
+x towards the sensor's left = the subject's right when facing it, +y up, +z away from
the sensor; the depth image is mirrored, u = cx + f X / Z. Each test builds a skeleton
by hand in those conventions from a description of the pose, makes the same pose with
the simulator (built-in subject, joint angles set, camera placed in front of the
signer with ``camera_pose``: the signer faces +x, the camera stands at +x looking -x)
and compares.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from jsl.recognizer.arm import arm_angles_rad, arm_features
from jsl.core.recording import JOINT_INDEX
from jsl.sim.body import SUBJECTS
from jsl.sim.build import (KINECT_ELBOW_FRACTION, KINECT_HAND_FRACTION, KINECT_SHOULDER_FRACTION,
                           KINECT_TORSO_SITES, build_model)
from jsl.sim.camera import KINECT_V1
from jsl.sim.perform import NOMINAL, place_signer
from jsl.sim.render import DepthRenderer
from jsl.sim.skeleton import camera_pose, set_camera, world_to_sdk

J = JOINT_INDEX
DISTANCE_M = 2.0
ARMS = {"left": ("SHOULDER_LEFT", "ELBOW_LEFT", "HAND_LEFT"),
        "right": ("SHOULDER_RIGHT", "ELBOW_RIGHT", "HAND_RIGHT")}


@pytest.fixture(scope="module")
def signer():
    return build_model(SUBJECTS["ken"], KINECT_V1)


def simulated_pose(sm, joints_deg: dict[str, float], *, tilt_deg: float = 0.0):
    """SDK-space joints (20, 3) of the signer with ``joints_deg`` set, the camera in front
    of its chest at DISTANCE_M; also the MjData and camera pose."""
    data = mujoco.MjData(sm.model)
    place_signer(sm, data, NOMINAL)
    for name, deg in joints_deg.items():
        data.qpos[sm.qpos_addr(name)] = np.radians(deg)
    mujoco.mj_kinematics(sm.model, data)
    world = data.site_xpos[sm.joint_sites].copy()
    cam_pos, cam_axes = camera_pose(world[J["SPINE"]], DISTANCE_M,
                                    height_m=sm.sensor.height_m, tilt_deg=tilt_deg)
    return world_to_sdk(world, cam_pos, cam_axes), data, cam_pos, cam_axes


def hand_built(sm, right_upper: np.ndarray, right_fore: np.ndarray) -> np.ndarray:
    """A skeleton written directly in SDK conventions: subject facing the sensor at
    DISTANCE_M, shoulders level (the right one at +x), left arm hanging straight down,
    right arm along the given unit directions (SDK axes). The joints are the tracker's
    (jsl.sim.build): shoulders below and inside the shoulder pivots, the elbow a little
    down the forearm, the hand at the knuckles."""
    a = sm.subject
    H = a.stature_m
    down = np.array([0.0, -1.0, 0.0])
    half = 0.5 * KINECT_SHOULDER_FRACTION * a.shoulder_width_m
    pivot_up = (a.shoulder_height_m - KINECT_TORSO_SITES["SHOULDER"][3] * H)
    pivot_out = 0.5 * a.shoulder_width_m - half
    elbow_down = KINECT_ELBOW_FRACTION * a.forearm_m
    fore = a.forearm_m + KINECT_HAND_FRACTION * a.hand_length_m
    sk = np.zeros((20, 3))
    sk[J["SHOULDER_CENTER"]] = [0.0, 0.40, DISTANCE_M]
    for name, x, out in (("LEFT", -half, -1.0), ("RIGHT", +half, +1.0)):
        sk[J[f"SHOULDER_{name}"]] = [x, 0.38, DISTANCE_M]
        pivot = sk[J[f"SHOULDER_{name}"]] + [out * pivot_out, pivot_up, 0.0]
        u, f = (down, down) if name == "LEFT" else (np.asarray(right_upper), np.asarray(right_fore))
        elbow_joint = pivot + a.upper_arm_m * u
        sk[J[f"ELBOW_{name}"]] = elbow_joint + elbow_down * f
        sk[J[f"HAND_{name}"]] = elbow_joint + fore * f
    return sk


def assert_same_arm_features(real: np.ndarray, sim: np.ndarray, *, paper_arms=("right",)):
    """Unit-direction features agree everywhere; the paper's atan angles agree in sign and
    value for the arms whose segments are not vertical (atan(dy/dx) is ill-posed at dx = 0)."""
    for arm, (s, e, h) in ARMS.items():
        u_real = arm_angles_rad(real[None, J[s]], real[None, J[e]], real[None, J[h]],
                                variant="unit")[0]
        u_sim = arm_angles_rad(sim[None, J[s]], sim[None, J[e]], sim[None, J[h]],
                               variant="unit")[0]
        np.testing.assert_allclose(u_sim, u_real, atol=0.06, err_msg=f"{arm} arm directions")
        big = np.abs(u_real) > 0.2
        assert (np.sign(u_sim[big]) == np.sign(u_real[big])).all(), f"{arm} arm: signs differ"
    for arm in paper_arms:
        s, e, h = ARMS[arm]
        a_real = arm_angles_rad(real[None, J[s]], real[None, J[e]], real[None, J[h]])[0]
        a_sim = arm_angles_rad(sim[None, J[s]], sim[None, J[e]], sim[None, J[h]])[0]
        np.testing.assert_allclose(a_sim, a_real, atol=0.06, err_msg=f"{arm} arm angles")
        big = np.abs(a_real) > 0.1
        assert (np.sign(a_sim[big]) == np.sign(a_real[big])).all(), f"{arm} arm: angle signs"


def assert_right_hand_on_the_right(sdk: np.ndarray, sensor=KINECT_V1) -> None:
    intr = sensor.intrinsics
    assert sdk[J["SHOULDER_RIGHT"], 0] > 0 > sdk[J["SHOULDER_LEFT"], 0]
    assert sdk[J["HAND_RIGHT"], 0] > 0
    u, _ = intr.project(sdk[J["HAND_RIGHT"]])
    assert u > intr.width / 2


def test_standing_signer_in_sdk_axes(signer):
    sdk, *_ = simulated_pose(signer, {})
    assert_right_hand_on_the_right(sdk)
    assert sdk[J["HEAD"], 1] > sdk[J["SHOULDER_CENTER"], 1] > sdk[J["HIP_CENTER"], 1]  # +y up
    assert sdk[J["SPINE"], 2] == pytest.approx(DISTANCE_M, abs=1e-6)                   # +z away
    assert sdk[J["FOOT_LEFT"], 2] < sdk[J["ANKLE_LEFT"], 2]        # the toes point at the sensor
    assert_same_arm_features(hand_built(signer, [0, -1, 0], [0, -1, 0]), sdk, paper_arms=())


def test_tilted_sensor_keeps_the_sides(signer):
    sdk, *_ = simulated_pose(signer, {}, tilt_deg=12.0)
    assert_right_hand_on_the_right(sdk)


def test_right_forearm_forward_and_out_to_the_right(signer):
    """Right upper arm hanging, elbow bent 90 deg and the arm rotated outwards 60 deg: the
    forearm is horizontal, pointing 60 deg from straight ahead towards the subject's right.
    In SDK axes that is (sin 60, 0, -cos 60) (ahead = towards the sensor = -z)."""
    sdk, *_ = simulated_pose(signer, {"r_elbow": 90, "r_shoulder_rot": 60})
    fore = [np.sin(np.radians(60)), 0.0, -np.cos(np.radians(60))]
    real = hand_built(signer, [0, -1, 0], fore)
    assert_right_hand_on_the_right(sdk)
    assert_same_arm_features(real, sdk)
    # theta2 = atan(dz / dx) of the forearm is -30 deg; a mirrored skeleton gives +30 deg.
    theta2 = arm_features(sdk[None])[0, 8 + 1]
    assert theta2 == pytest.approx(-np.pi / 6, abs=0.05)


@pytest.mark.parametrize("abd_deg, elbow_deg", [(90, 0), (75, 30)])
def test_right_arm_raised_to_the_side_left_arm_hanging(signer, abd_deg, elbow_deg):
    """Right arm abducted by ``abd_deg`` (raised sideways towards the subject's right) with
    the elbow bent ``elbow_deg`` forwards; left arm hanging. In SDK axes the upper arm is
    (sin a, -cos a, 0) and the forearm cos(e) * upper + sin(e) * (0, 0, -1)."""
    a, e = np.radians(abd_deg), np.radians(elbow_deg)
    upper = np.array([np.sin(a), -np.cos(a), 0.0])
    fore = np.cos(e) * upper + np.sin(e) * np.array([0.0, 0.0, -1.0])
    real = hand_built(signer, upper, fore)
    sdk, *_ = simulated_pose(signer, {"r_shoulder_abd": abd_deg, "r_elbow": elbow_deg})
    assert_right_hand_on_the_right(sdk)
    assert sdk[J["HAND_RIGHT"], 0] > sdk[J["SHOULDER_RIGHT"], 0] + 0.3
    assert_same_arm_features(real, sdk)


@pytest.mark.render
def test_rendered_depth_shows_the_right_hand_where_the_skeleton_projects(signer):
    """The mirrored depth image and the skeleton agree: the right hand's pixel (u > W/2)
    sees the hand, its mirror-image pixel sees the room behind."""
    sdk, data, cam_pos, cam_axes = simulated_pose(signer, {"r_elbow": 90, "r_shoulder_rot": 60})
    set_camera(signer.model, cam_pos, cam_axes)
    mujoco.mj_camlight(signer.model, data)
    intr = signer.sensor.intrinsics
    with DepthRenderer(signer.model, signer.sensor) as renderer:
        depth_m = renderer.render_m(data)
    u, v = np.rint(intr.project(sdk[J["HAND_RIGHT"]])).astype(int)
    z = sdk[J["HAND_RIGHT"], 2]
    assert u > intr.width / 2
    assert z - 0.1 < depth_m[v, u] <= z + 0.01
    mirror = depth_m[v, intr.width - 1 - u]
    assert not np.isfinite(mirror) or mirror > z + 0.3
