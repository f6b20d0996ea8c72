"""Offscreen depth rendering of a scene through the simulated sensor.

MuJoCo's ``Renderer`` in depth mode returns float32 planar z in metres (distance
along the optical axis, the Kinect's definition; ``shared/reference/rendering-notes.md``).
This module flips it into the SDK's mirrored image and marks pixels that hit
nothing as ``inf``. Noise and quantization come afterwards (:mod:`jsl.sim.noise`).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from ._gl import ensure_gl_backend
from .camera import DepthSensor

__all__ = ["DepthRenderer", "CAMERA_NAME", "SIGNER_GROUP"]

#: Name of the sensor camera in every scene the simulator builds.
CAMERA_NAME = "kinect"
#: Geom group of the signer's body (the room is group 0).
SIGNER_GROUP = 1


class DepthRenderer:
    """Renders the camera :data:`CAMERA_NAME` of ``model`` at the sensor's resolution.

    The model's camera must already have the sensor's field of view (``fovy``);
    :func:`jsl.sim.build.build_scene` sets it. Create one per process: it owns a GL context.
    """

    def __init__(self, model: mujoco.MjModel, sensor: DepthSensor) -> None:
        ensure_gl_backend()                 # a clear GLBackendError where none works
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
        if cam_id < 0:
            raise ValueError(f"model has no camera named {CAMERA_NAME!r}")
        fovy = float(model.cam_fovy[cam_id])
        if abs(fovy - sensor.fovy_deg) > 1e-3:
            raise ValueError(f"camera fovy {fovy:.4f} deg does not match the sensor's "
                             f"{sensor.fovy_deg:.4f} deg")
        self.model = model
        self.sensor = sensor
        self._cam_id = cam_id
        self._renderer = mujoco.Renderer(model, sensor.height, sensor.width)
        self._renderer.enable_depth_rendering()
        self._far_m = 0.99 * model.vis.map.zfar * model.stat.extent
        self._room_only = mujoco.MjvOption()
        self._room_only.geomgroup[SIGNER_GROUP] = 0

    def render_m(self, data: mujoco.MjData, *, signer: bool = True) -> NDArray[np.float32]:
        """Planar depth (H, W) float32 in metres, SDK-mirrored, ``inf`` where nothing is hit.

        ``signer=False`` renders the room alone (the background the user mask is cut from).
        ``data`` must have its camera poses computed (``mj_camlight`` or ``mj_forward``).
        """
        option = None if signer else self._room_only
        self._renderer.update_scene(data, camera=self._cam_id, scene_option=option)
        z = self._renderer.render()[:, ::-1]
        return np.where(z < self._far_m, z, np.float32(np.inf)).astype(np.float32, copy=False)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> DepthRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
