"""Simulated Kinect v1 recordings of a MuJoCo signer performing JSL signs.

Importing the package chooses MuJoCo's headless OpenGL backend (``MUJOCO_GL``) before
``mujoco`` is imported; without one, everything but rendering still works.
"""

from ._gl import ensure_gl_backend

ensure_gl_backend(required=False)

from .camera import KINECT_V1, KINECT_V2, DepthSensor, sensor_preset  # noqa: E402

__all__ = ["DepthSensor", "KINECT_V1", "KINECT_V2", "sensor_preset"]
