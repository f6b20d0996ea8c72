"""The depth sensors a recording can come from, by name: the one list the simulator, the
real-data readers and the command line share.

Nominal values from the SDKs (see ``docs/`` for the sources): the Kinect v1 depth stream
at 320x240 has a focal length of 285.63 px (scaled by width / 320 at other widths), the
Kinect v2 one 365.456 px at 512x424.
"""

from __future__ import annotations

__all__ = ["SENSOR_FOCAL", "SENSORS", "RESOLUTIONS", "NOISE_PRESETS", "SKELETON_NOISE_PRESETS"]

#: Nominal depth focal length per sensor: (reference width in px, focal length there).
SENSOR_FOCAL: dict[str, tuple[int, float]] = {"kinect_v1": (320, 285.63),
                                              "kinect_v2": (512, 365.456)}
#: Sensor names.
SENSORS: tuple[str, ...] = tuple(SENSOR_FOCAL)
#: Depth resolutions by name: (width, height) in pixels.
RESOLUTIONS: dict[str, tuple[int, int]] = {"320x240": (320, 240), "640x480": (640, 480),
                                           "512x424": (512, 424)}
#: Depth noise models (``jsl.sim.noise.noise_preset``): none but the range limit, one per
#: sensor, and the Kinect v1 model before its calibration on real depth frames.
NOISE_PRESETS: tuple[str, ...] = ("ideal", "kinect_v1", "kinect_v1_legacy", "kinect_v2")
#: Skeleton (tracker) noise models (``jsl.sim.skeleton_noise.SkeletonNoise.preset``): the
#: one calibrated on real Kinect v1 skeletons, and the estimates used before it.
SKELETON_NOISE_PRESETS: tuple[str, ...] = ("kinect_v1", "legacy")
