"""The sensor geometry: a rendered point lands where the intrinsics say, in SDK axes."""

import mujoco
import numpy as np
import pytest

from jsl.sim.camera import KINECT_V1, KINECT_V2, sensor_preset
from jsl.sim.render import CAMERA_NAME, DepthRenderer
from jsl.sim.skeleton import camera_pose, set_camera, world_to_sdk


def _sphere_scene(sensor, centre, radius):
    spec = mujoco.MjSpec()
    spec.stat.extent = 10.0
    spec.visual.map.znear = 0.01
    spec.visual.map.zfar = 1.0
    spec.visual.quality.offsamples = 0
    spec.visual.quality.numslices = 64
    spec.visual.quality.numstacks = 32
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], pos=list(centre))
    spec.worldbody.add_camera(name=CAMERA_NAME, pos=[0, 0, 0], fovy=sensor.fovy_deg)
    return spec.compile()


def test_sdk_focal_length_and_fov():
    assert KINECT_V1.focal_px == pytest.approx(285.63)
    assert KINECT_V1.intrinsics.cx == pytest.approx(159.5)
    big = sensor_preset("kinect_v1", "640x480")
    assert big.focal_px == pytest.approx(571.26)
    assert big.fovy_deg == pytest.approx(KINECT_V1.fovy_deg)
    assert KINECT_V1.fovy_deg == pytest.approx(45.6, abs=0.1)      # SDK's 45.6 deg vertical
    with pytest.raises(ValueError, match="unknown resolution"):
        sensor_preset("kinect_v1", "100x100")


@pytest.mark.render
@pytest.mark.parametrize("sensor", [KINECT_V1, sensor_preset("kinect_v1", "640x480"), KINECT_V2],
                         ids=["320x240", "640x480", "v2"])
@pytest.mark.parametrize("centre", [(-2.5, 0.25, 1.3), (-1.8, -0.35, 0.8), (-3.2, 0.5, 0.55)])
def test_sphere_lands_at_predicted_pixel_and_depth(sensor, centre):
    radius = 0.03
    model = _sphere_scene(sensor, centre, radius)
    cam_pos, axes = camera_pose(np.array([-2.0, 0.0, 1.0]), 2.0, height_m=1.0, tilt_deg=4.0)
    set_camera(model, cam_pos, axes)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with DepthRenderer(model, sensor) as renderer:
        depth_m = renderer.render_m(data)
    hit = np.isfinite(depth_m)
    rows, cols = np.nonzero(hit)
    weights = 1.0 / depth_m[hit]              # nothing else in the scene
    u, v = cols.mean(), rows.mean()
    centre_sdk = world_to_sdk(np.array(centre), cam_pos, axes)
    u_pred, v_pred = sensor.intrinsics.project(centre_sdk)
    assert abs(u - u_pred) <= 1.0 and abs(v - v_pred) <= 1.0
    # The nearest surface point of a sphere is about Z - r (planar z, small angles).
    nearest_pred = centre_sdk[2] - radius * np.linalg.norm(centre_sdk) / centre_sdk[2]
    assert depth_m[hit].min() == pytest.approx(nearest_pred, abs=0.002)
    assert weights.size > 4


def test_sdk_axes_right_hand_side():
    """A point to the subject's right (camera's left) has X > 0 and projects right of centre."""
    # Signer faces +x, so the subject's right is world -y; the camera stands at +x.
    cam_pos, axes = camera_pose(np.array([0.0, 0.0, 1.2]), 2.0, height_m=1.0, tilt_deg=0.0)
    right_hand = world_to_sdk(np.array([0.0, -0.3, 1.5]), cam_pos, axes)
    assert right_hand[0] > 0 and right_hand[1] > 0 and right_hand[2] > 0
    u, v = KINECT_V1.intrinsics.project(right_hand)
    assert u > KINECT_V1.width / 2 and v < KINECT_V1.height / 2
    assert world_to_sdk(np.array([0.0, 0.0, 1.2]), cam_pos, axes)[2] == pytest.approx(2.0)
