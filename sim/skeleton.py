"""Ground-truth Kinect skeletons: the 20 joint sites seen from the sensor.

The signer carries a site per SDK v1 joint (:data:`jsl.core.recording.JOINTS`) at
the joint centre. This module places the sensor camera in the room and maps world
points into the SDK's skeleton space (metres, +y up, +z away from the sensor, +x to
the sensor's left; see :mod:`jsl.sim.camera`). Noise is :mod:`jsl.sim.skeleton_noise`'s job.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import Intrinsics

from .camera import DepthSensor
from .render import CAMERA_NAME

__all__ = ["camera_pose", "set_camera", "world_to_sdk", "joint_visibility"]

_DEG = np.pi / 180


def camera_pose(target_world: NDArray[np.float64], distance_m: float, *, height_m: float,
                tilt_deg: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sensor position and axes (columns: MuJoCo camera x, y, z) facing -x.

    The sensor stands on the line y = 0 at ``height_m``, pitched up by ``tilt_deg``,
    and as far along +x as puts ``target_world`` at planar depth ``distance_m``.
    """
    tau = tilt_deg * _DEG
    z_cam = np.array([np.cos(tau), 0.0, -np.sin(tau)])     # MuJoCo cameras look along -z
    y_cam = np.array([np.sin(tau), 0.0, np.cos(tau)])
    x_cam = np.cross(y_cam, z_cam)
    # depth = (c - p) . z_cam with c = (cx, 0, h): solve for cx.
    p = np.asarray(target_world, np.float64)
    rest = (0.0 - p[1]) * z_cam[1] + (height_m - p[2]) * z_cam[2]
    cx = p[0] + (distance_m - rest) / z_cam[0]
    return np.array([cx, 0.0, height_m]), np.column_stack([x_cam, y_cam, z_cam])


def set_camera(model: mujoco.MjModel, pos: NDArray[np.float64], axes: NDArray[np.float64]) -> None:
    """Move the sensor camera of ``model`` (a world-body camera) to ``pos`` / ``axes``."""
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(axes).reshape(9))
    model.cam_pos[cid] = pos
    model.cam_quat[cid] = quat


def world_to_sdk(points_world: NDArray[np.floating], cam_pos: NDArray[np.float64],
                 cam_axes: NDArray[np.float64]) -> NDArray[np.float64]:
    """World points (..., 3) to SDK skeleton space: X = -x_cam, Y = y_cam, Z = -z_cam."""
    local = (np.asarray(points_world, np.float64) - cam_pos) @ cam_axes
    return local * np.array([-1.0, 1.0, -1.0])


def joint_visibility(joints_sdk_m: NDArray[np.float64], depth_m: NDArray[np.float32],
                     intrinsics: Intrinsics, sensor: DepthSensor, *,
                     occlusion_margin_m: float = 0.12) -> NDArray[np.bool_]:
    """Which joints (..., 20) the sensor sees: inside the image and the range, not occluded.

    A joint sits inside a limb, so it counts as seen when the rendered surface at its
    pixel is at most ``occlusion_margin_m`` in front of it (a limb's thickness);
    anything nearer, such as the other hand crossing it, occludes it.
    """
    uv = intrinsics.project(joints_sdk_m)
    z = joints_sdk_m[..., 2]
    with np.errstate(invalid="ignore"):
        col = np.rint(uv[..., 0])
        row = np.rint(uv[..., 1])
        inside = ((col >= 0) & (col < intrinsics.width) & (row >= 0) & (row < intrinsics.height)
                  & (z * 1000 >= sensor.min_range_mm) & (z * 1000 <= sensor.max_range_mm))
    col = np.where(inside, col, 0).astype(np.intp)
    row = np.where(inside, row, 0).astype(np.intp)
    surface = depth_m[..., row, col] if depth_m.ndim == 2 else \
        np.take_along_axis(depth_m.reshape(depth_m.shape[0], -1),
                           row * intrinsics.width + col, axis=1)
    return inside & (surface >= z - occlusion_margin_m)
