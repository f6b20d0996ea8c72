"""The depth renderer gives ``mujoco.Renderer``'s depth maps bit for bit (mirrored, far
plane as inf), with or without the room rendered once beforehand, leaves the model's
settings alone and refuses to render once closed."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from jsl.sim.body import SUBJECTS
from jsl.sim.build import build_model
from jsl.sim.camera import KINECT_V1
from jsl.sim.render import CAMERA_NAME, SIGNER_GROUP, DepthRenderer
from jsl.sim.skeleton import camera_pose, set_camera

pytestmark = pytest.mark.render


def _reference_m(model, data, sensor, *, signer: bool) -> np.ndarray:
    """Depth through ``mujoco.Renderer`` (depth mode), SDK-mirrored, inf beyond 0.99 zfar."""
    option = mujoco.MjvOption()
    option.geomgroup[SIGNER_GROUP] = int(signer)
    with mujoco.Renderer(model, sensor.height, sensor.width) as r:
        r.enable_depth_rendering()
        r.update_scene(data, camera=CAMERA_NAME, scene_option=option)
        z = r.render()[:, ::-1]
    far_m = 0.99 * model.vis.map.zfar * model.stat.extent
    return np.where(z < far_m, z, np.float32(np.inf)).astype(np.float32)


@pytest.mark.parametrize("resolution", [(320, 240), (640, 480)])
def test_same_bits_as_mujoco_renderer(resolution):
    sensor = KINECT_V1.at_resolution(*resolution)
    sm = build_model(SUBJECTS["aiko"], sensor)
    m = sm.model
    data = mujoco.MjData(m)
    data.qpos[2] = sm.subject.hip_height_m
    data.qpos[sm.qpos_addr("r_shoulder_flex")] = 1.2     # an arm in front of the body
    data.qpos[sm.qpos_addr("r_elbow")] = 1.0
    mujoco.mj_kinematics(m, data)
    pos, axes = camera_pose(data.xpos[1] + [0, 0, 0.3], 2.2, height_m=0.8, tilt_deg=5.0)
    set_camera(m, pos, axes)
    mujoco.mj_camlight(m, data)
    offscreen = (m.vis.global_.offwidth, m.vis.global_.offheight)
    with DepthRenderer(m, sensor) as renderer:
        assert (m.vis.global_.offwidth, m.vis.global_.offheight) == offscreen
        for signer in (True, False, True):           # the room alone between two frames
            got = renderer.render_m(data, signer=signer)
            want = _reference_m(m, data, sensor, signer=signer)
            assert got.dtype == np.float32 and got.shape == (sensor.height, sensor.width)
            assert got.tobytes() == want.tobytes()
            assert 0.05 < np.isfinite(got).mean()
        # The signer laid over the room rendered once: the whole scene's bits, in poses
        # where the arm is in front of the body and the feet touch the floor.
        background = renderer.render_m(data, signer=False)
        for flex in (1.2, 0.3, 2.0):
            data.qpos[sm.qpos_addr("r_shoulder_flex")] = flex
            mujoco.mj_kinematics(m, data)
            mujoco.mj_camlight(m, data)
            want = _reference_m(m, data, sensor, signer=True)
            got = renderer.render_m(data, background_m=background)
            assert got.tobytes() == want.tobytes()
            assert np.isfinite(got).sum() > np.isfinite(background).sum() * 0.5
        with pytest.raises(ValueError, match="shape"):
            renderer.render_m(data, background_m=background[1:])
        with pytest.raises(ValueError, match="signer=False"):
            renderer.render_m(data, signer=False, background_m=background)
    with pytest.raises(RuntimeError, match="close"):
        renderer.render_m(data)
