"""The simulated depth sensor: Kinect v1 (and v2) geometry as frozen dataclasses.

Values and sources: ``shared/reference/kinect_models.md`` §0-1 (SDK nominal focal
length 285.63 px at 320x240, scaled by width/320; range 800-4000 mm; 30 fps;
projector-camera baseline 7.5 cm) and §3 (Kinect v2: 512x424, f = 365.5 px).

Camera frames. MuJoCo cameras look along their -z axis with +y up and +x to the
image right. The SDK's skeleton space has +y up, +z away from the sensor and +x to
the sensor's left, and its depth image is mirrored. So ``X_sdk = -x_cam``,
``Y_sdk = y_cam``, ``Z_sdk = -z_cam``, and the SDK image is MuJoCo's image flipped
left-right; :mod:`jsl.sim.render` does both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from jsl.core.recording import Intrinsics
from jsl.core.sensors import RESOLUTIONS, SENSOR_FOCAL, SENSORS

__all__ = ["DepthSensor", "KINECT_V1", "KINECT_V2", "sensor_preset"]

_SDK_FOCAL_320_PX = SENSOR_FOCAL["kinect_v1"][1]  # NUI_CAMERA_DEPTH_NOMINAL_FOCAL_LENGTH_IN_PIXELS


@dataclass(frozen=True, slots=True)
class DepthSensor:
    """A depth camera: resolution, focal length, range and mounting.

    ``focal_px`` is the focal length at this resolution. ``disparity_focal_px`` is
    the focal length of the native sensor that computes disparity (640x480 for
    Kinect v1); quantization steps depend on it, not on the output resolution,
    since the SDK's 320x240 stream is a decimation of the 640x480 one.
    ``height_m`` is the optical centre's height above the floor and ``tilt_deg``
    the upward pitch of the optical axis.
    """

    name: str
    width: int
    height: int
    focal_px: float
    min_range_mm: float
    max_range_mm: float
    fps: float = 30.0
    baseline_m: float = 0.075
    disparity_focal_px: float = 575.8
    height_m: float = 1.0
    tilt_deg: float = 0.0

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"sensor resolution must be positive, got {self.width}x{self.height}")
        if not 0 < self.min_range_mm < self.max_range_mm:
            raise ValueError(f"need 0 < min_range_mm < max_range_mm, got "
                             f"{self.min_range_mm}, {self.max_range_mm}")
        if self.focal_px <= 0 or self.fps <= 0:
            raise ValueError(f"focal_px and fps must be positive, got {self.focal_px}, {self.fps}")

    @property
    def intrinsics(self) -> Intrinsics:
        """Centred principal point in the pixel-centre convention (see jsl.core.recording)."""
        return Intrinsics(self.width, self.height, self.focal_px, self.focal_px,
                          (self.width - 1) / 2, (self.height - 1) / 2)

    @property
    def fovy_deg(self) -> float:
        """Vertical field of view, what a MuJoCo ``<camera fovy>`` needs."""
        return float(np.degrees(2 * np.arctan(self.height / 2 / self.focal_px)))

    def at_resolution(self, width: int, height: int) -> DepthSensor:
        """The same sensor streaming at another resolution (focal length scales with width)."""
        from dataclasses import replace
        return replace(self, width=width, height=height,
                       focal_px=self.focal_px * width / self.width)


#: Kinect v1 through the SDK at 320x240, the paper's setting (Table I).
KINECT_V1 = DepthSensor("kinect_v1", 320, 240, _SDK_FOCAL_320_PX, 800.0, 4000.0)
#: Kinect v2 (time of flight), 512x424; the baseline is irrelevant (no projector shadow).
KINECT_V2 = DepthSensor("kinect_v2", 512, 424, SENSOR_FOCAL["kinect_v2"][1], 500.0, 4500.0,
                        baseline_m=0.0, disparity_focal_px=SENSOR_FOCAL["kinect_v2"][1])

_SENSORS = {"kinect_v1": KINECT_V1, "kinect_v2": KINECT_V2}
assert tuple(_SENSORS) == SENSORS


def sensor_preset(name: str = "kinect_v1", resolution: str | None = None) -> DepthSensor:
    """A named sensor, optionally at another resolution string such as ``"640x480"``."""
    base = _SENSORS.get(name)
    if base is None:
        raise ValueError(f"unknown sensor {name!r}; choose one of {', '.join(SENSORS)}")
    if resolution is None:
        return base
    if resolution not in RESOLUTIONS:
        raise ValueError(f"unknown resolution {resolution!r}; choose one of "
                         f"{', '.join(RESOLUTIONS)}")
    return base.at_resolution(*RESOLUTIONS[resolution])
