"""Offscreen depth rendering of a scene through the simulated sensor.

MuJoCo renders planar z in metres (distance along the optical axis, the Kinect's
definition; ``shared/reference/rendering-notes.md``). This module flips it into the SDK's
mirrored image and marks pixels that hit nothing as ``inf``. Noise and quantization come
afterwards (:mod:`jsl.sim.noise`).

The renderer drives MuJoCo's own pipeline (``mjv_updateScene``, ``mjr_render``,
``mjr_readPixels``) with exactly the settings and arithmetic of ``mujoco.Renderer`` in
depth mode (segmentation colours, the depth map's reversed z undone in float64, then
float32), so its depth maps are ``mujoco.Renderer``'s bit for bit; it reads into a
buffer it keeps, converts, flips and gates the far plane in one pass, and sizes the
offscreen framebuffer to the sensor (MuJoCo's default, 640x480, is cleared and resolved
whole on every frame).

The room is static and a sequence keeps its camera, so a sequence renders the room once
(``signer=False``) and each frame's signer alone over it (``background_m``): the nearest
surface at each pixel is the nearer of the two, so the depth map is the whole scene's bit
for bit, and the software rasteriser fills the signer's pixels instead of every pixel
(2.9 instead of 3.9 CPU ms per 320x240 render in the generation benchmark).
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
#: Scene capacity (``mujoco.Renderer``'s default; a signer's scene holds about 60 geoms).
_MAX_GEOM = 10000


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
        h, w = sensor.height, sensor.width
        self._camera = mujoco.MjvCamera()
        self._camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._camera.fixedcamid = cam_id
        self._scene = mujoco.MjvScene(model, maxgeom=_MAX_GEOM)
        # Flat segmentation colours: what mujoco.Renderer sets for depth (no lighting,
        # textures, shadows or reflections; more accurate depth far away).
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        self._scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        self._everything = mujoco.MjvOption()
        self._room_only = mujoco.MjvOption()
        self._room_only.geomgroup[SIGNER_GROUP] = 0
        self._signer_only = mujoco.MjvOption()             # the complement of the room
        self._signer_only.geomgroup[:] = 0
        self._signer_only.geomgroup[SIGNER_GROUP] = 1
        self._rect = mujoco.MjrRect(0, 0, w, h)
        self._gl: mujoco.GLContext | None = mujoco.GLContext(w, h)
        self._gl.make_current()
        # The offscreen framebuffer at the sensor's size (read from the model when the
        # context is made); the model keeps its own setting.
        glob = model.vis.global_
        size = glob.offwidth, glob.offheight
        glob.offwidth, glob.offheight = w, h
        try:
            self._context: mujoco.MjrContext | None = mujoco.MjrContext(
                model, mujoco.mjtFontScale.mjFONTSCALE_150)
        finally:
            glob.offwidth, glob.offheight = size
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._context.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR
        # Reversed z to metric depth, in mujoco.Renderer's float32 constants:
        # z = d / (buffer + c) in float64.
        extent = model.stat.extent
        znear = np.float32(model.vis.map.znear * extent)
        zfar = np.float32(model.vis.map.zfar * extent)
        c = -(zfar + znear) / (zfar - znear)
        d = -(np.float32(2) * zfar * znear) / (zfar - znear)
        self._c = np.float64(np.float32(-0.5) * c - np.float32(0.5))
        self._d = np.float64(np.float32(-0.5) * d)
        self._far_m = 0.99 * model.vis.map.zfar * extent
        self._raw = np.empty((h, w), np.float32)
        self._z64 = np.empty((h, w), np.float64)

    def render_m(self, data: mujoco.MjData, *, signer: bool = True,
                 background_m: NDArray[np.float32] | None = None) -> NDArray[np.float32]:
        """Planar depth (H, W) float32 in metres, SDK-mirrored, ``inf`` where nothing is hit.

        ``signer=False`` renders the room alone (the background the user mask is cut from).
        ``background_m``, such a render from the camera's current pose, makes the call
        rasterise only the signer and lay it over the room: the same depth map as
        without it, for less. ``data`` must have its camera poses computed
        (``mj_camlight`` or ``mj_forward``). A new array each call.
        """
        if self._context is None:
            raise RuntimeError("render_m called after close()")
        if background_m is not None:
            if not signer:
                raise ValueError("background_m is laid under the signer: signer=False "
                                 "renders the room itself")
            if background_m.shape != self._raw.shape:
                raise ValueError(f"background_m has shape {background_m.shape}, the sensor "
                                 f"renders {self._raw.shape}")
            z = self._render(data, self._signer_only)
            # Depth is monotone in the buffer value, so the nearer of the two surfaces is
            # what the depth test of the whole scene keeps.
            return np.minimum(z, background_m, out=z)
        return self._render(data, self._everything if signer else self._room_only)

    def _render(self, data: mujoco.MjData, option: mujoco.MjvOption) -> NDArray[np.float32]:
        self._gl.make_current()
        mujoco.mjv_updateScene(self.model, data, option, None, self._camera,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._context)
        mujoco.mjr_readPixels(None, self._raw, self._rect, self._context)
        z64 = self._z64
        np.add(self._raw, self._c, out=z64)
        np.divide(self._d, z64, out=z64)
        # OpenGL's rows run bottom-up and the SDK mirrors the columns: both axes flip.
        z = np.empty_like(self._raw)
        z[::-1, ::-1] = z64
        z[~(z < self._far_m)] = np.inf
        return z

    def close(self) -> None:
        if self._context is not None:
            self._gl.make_current()
            self._context.free()
            self._context = None
        if self._gl is not None:
            self._gl.free()
            self._gl = None

    def __enter__(self) -> DepthRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
