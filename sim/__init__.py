"""Simulated Kinect v1 recordings of a MuJoCo signer performing JSL signs."""

from ._gl import ensure_gl_backend

ensure_gl_backend()

from .camera import KINECT_V1, KINECT_V2, DepthSensor, sensor_preset  # noqa: E402

__all__ = ["DepthSensor", "KINECT_V1", "KINECT_V2", "sensor_preset"]
