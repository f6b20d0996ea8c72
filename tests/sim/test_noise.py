"""Tests of jsl.sim.noise: rendered walls and boxes against the published Kinect numbers
(shared/reference/kinect_models.md §1.3, §2.1, §2.5), plus properties of every step."""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Iterator

import jsl.sim  # noqa: F401  (chooses MUJOCO_GL before mujoco is imported)

import mujoco
import numpy as np
import pytest

from jsl.sim.camera import KINECT_V1, KINECT_V2, DepthSensor
from jsl.sim.noise import (
    NOISE_PRESETS,
    DepthNoise,
    DisparityNoise,
    EdgeDropout,
    FlyingPixels,
    GrazingDropout,
    LateralNoise,
    ProjectorShadow,
    RandomHoles,
    RangeLimit,
    ToFNoise,
    WindowFill,
    noise_preset,
    to_depth_mm,
)
from jsl.sim.render import CAMERA_NAME, DepthRenderer

SENSOR = KINECT_V1
#: 8·b·f of Kinect v1 (§1.3): one raw disparity unit is z²/K metres of depth.
K_RAW_M = 8 * SENSOR.baseline_m * SENSOR.disparity_focal_px


# --------------------------------------------------------------------------- scenes


class WallScene:
    """A wall facing the sensor and an optional box in front of it, rendered by MuJoCo."""

    BOX_HALF_M = (0.2, 0.3, 0.02)  # half width, height, thickness

    def __init__(self, sensor: DepthSensor) -> None:
        spec = mujoco.MjSpec()
        spec.stat.extent = 1.0
        spec.visual.map.znear = 0.05  # times extent: near plane 5 cm
        spec.visual.map.zfar = 20.0  # far plane 20 m
        box = mujoco.mjtGeom.mjGEOM_BOX
        # Mocap bodies, so that the test can move them between renders.
        wall = spec.worldbody.add_body(name="wall", mocap=True)
        wall.add_geom(type=box, size=[20.0, 20.0, 0.05], pos=[0.0, 0.0, -0.05])
        front = spec.worldbody.add_body(name="box", mocap=True)
        front.add_geom(type=box, size=list(self.BOX_HALF_M), pos=[0.0, 0.0, -self.BOX_HALF_M[2]])
        # MuJoCo cameras look along -z of their body.
        rig = spec.worldbody.add_body(name="rig", mocap=True)
        rig.add_camera(name=CAMERA_NAME, fovy=sensor.fovy_deg)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.renderer = DepthRenderer(self.model, sensor)
        self._mocap = {name: int(self.model.body(name).mocapid[0])
                       for name in ("wall", "box", "rig")}

    def render(self, wall_m: float, box_m: float | None = None,
               camera_x_m: float = 0.0) -> np.ndarray:
        """Depth with the wall's and box's front faces at the given planar depths."""
        self.data.mocap_pos[self._mocap["wall"]] = [0.0, 0.0, -wall_m]
        box_z = 10.0 if box_m is None else -box_m  # 10: behind the camera, out of view
        self.data.mocap_pos[self._mocap["box"]] = [0.0, 0.0, box_z]
        self.data.mocap_pos[self._mocap["rig"]] = [camera_x_m, 0.0, 0.0]
        mujoco.mj_forward(self.model, self.data)
        return self.renderer.render_m(self.data)

    def close(self) -> None:
        self.renderer.close()


@pytest.fixture(scope="module")
def scene() -> Iterator[WallScene]:
    s = WallScene(SENSOR)
    yield s
    s.close()


def synthetic_depth(sensor: DepthSensor = SENSOR) -> np.ndarray:
    """A person-like blob at 1.8 m before a slanted wall, with holes and out-of-range bits."""
    h, w = sensor.height, sensor.width
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    d = 3.0 + 0.002 * (u - w / 2)  # slanted wall, 2.7-3.3 m
    d[((u - w / 2) / (0.2 * w)) ** 2 + ((v - h / 2) / (0.4 * h)) ** 2 < 1] = 1.8
    d[: h // 10, : w // 10] = np.inf  # nothing hit
    d[-5:, :20] = 0.5  # too near
    d[-5:, -20:] = 4.6  # too far
    return d.astype(np.float32)


def v1_steps() -> list:
    return list(noise_preset("kinect_v1").steps)


# --------------------------------------------------------------------------- rendered checks


@pytest.mark.render
def test_rendered_wall_is_flat(scene: WallScene) -> None:
    for z in (1.0, 2.0, 3.0):
        clean = scene.render(z)
        assert np.isfinite(clean).all()
        np.testing.assert_allclose(clean, z, atol=1e-4)


@pytest.mark.render
@pytest.mark.parametrize("wall_m", [1.0, 2.0, 3.0])
def test_disparity_quantization_step(scene: WallScene, wall_m: float) -> None:
    """Distinct noisy depths are one raw unit apart: Δz = z²/(8·b·f) (§1.3)."""
    clean = scene.render(wall_m)
    noisy = DisparityNoise().apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
    levels = np.unique(noisy)
    assert np.isfinite(levels).all() and 3 <= levels.size <= 12
    expected_m = wall_m ** 2 / K_RAW_M  # 2.9 / 11.6 / 26 mm
    np.testing.assert_allclose(np.diff(levels), expected_m, rtol=0.2)
    # every value lies on the grid of whole raw units
    raw = K_RAW_M / levels.astype(np.float64)
    np.testing.assert_allclose(raw, np.rint(raw), atol=1e-3)


def _nguyen_sigma_m(z_m: float) -> float:
    return 0.0012 + 0.0019 * (z_m - 0.4) ** 2


@pytest.mark.render
@pytest.mark.parametrize("wall_m", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("preset", [None, "kinect_v1"])
def test_depth_noise_matches_its_axial_law(scene: WallScene, wall_m: float,
                                           preset: str | None) -> None:
    """The constant law gives σz = 1.425e-3·z² m (Khoshelham & Oude Elberink 2012, §2.1),
    the calibrated chain Nguyen et al.'s 0.0012 + 0.0019·(z − 0.4)² m (§2.2), within
    10 %; the two differ by 32 % at 1 m, so the 1 m case tells them apart."""
    clean = scene.render(wall_m)
    noise = DisparityNoise() if preset is None else noise_preset(preset)
    noisy = noise.apply(clean, sensor=SENSOR, rng=np.random.default_rng(1))
    valid = noisy[np.isfinite(noisy)].astype(np.float64)
    assert valid.size > 0.95 * noisy.size
    law = 1.425e-3 * wall_m ** 2 if preset is None else _nguyen_sigma_m(wall_m)
    assert valid.std() == pytest.approx(law, rel=0.1)
    assert valid.mean() == pytest.approx(wall_m, abs=valid.std())  # no bias to speak of


@pytest.mark.parametrize("z_m", [0.8, 1.1, 2.0, 3.0, 4.0])
def test_nguyen_law_sets_sigma_per_pixel_from_its_depth(z_m: float) -> None:
    """With depth_law="nguyen", white noise on a wall has Nguyen's σz at the wall's depth
    (sigma_raw = 0.44 is its value at 2 m), and sigma_raw scales it everywhere. The wall
    leans by 1 % of its depth across the image, so that rounding meets every phase of
    the raw grid."""
    lean = np.linspace(-0.005, 0.005, 320, dtype=np.float32)
    wall = np.broadcast_to(np.float32(z_m) * (1 + lean), (240, 320))
    rng = np.random.default_rng(3)
    step = DisparityNoise(sigma_raw=0.44, depth_law="nguyen")
    sigma_m = (step.apply(wall, sensor=SENSOR, rng=rng) - wall).std(dtype=np.float64)
    assert sigma_m == pytest.approx(_nguyen_sigma_m(z_m), rel=0.05)
    half = (step.scaled(0.5).apply(wall, sensor=SENSOR, rng=rng) - wall).std(dtype=np.float64)
    # half the noise before rounding: sqrt(s²/4 + 1/12) raw units instead of sqrt(s² + 1/12)
    raw_m = z_m ** 2 / K_RAW_M
    s_raw = math.sqrt((sigma_m / raw_m) ** 2 - 1 / 12)
    assert half / raw_m == pytest.approx(math.sqrt(s_raw ** 2 / 4 + 1 / 12), rel=0.05)


def test_depth_law_must_be_known() -> None:
    with pytest.raises(ValueError, match="depth_law"):
        DisparityNoise(depth_law="khoshelham")


def _box_columns(clean: np.ndarray, box_m: float) -> tuple[np.ndarray, int, int]:
    """Rows fully crossing the box, and its first and last column there."""
    on_box = np.abs(clean - box_m) < 1e-3
    rows = np.flatnonzero(on_box.any(axis=1))
    rows = rows[len(rows) // 4: -len(rows) // 4]  # middle half, away from top/bottom
    cols = np.flatnonzero(on_box[rows[0]])
    assert on_box[rows][:, cols[0]: cols[-1] + 1].all()  # a rectangle
    return rows, int(cols[0]), int(cols[-1])


@pytest.mark.render
@pytest.mark.parametrize(("box_m", "wall_m"), [(1.0, 2.0), (1.5, 3.0), (1.0, 1.2), (2.0, 4.0)])
def test_projector_shadow_width_and_side(scene: WallScene, box_m: float, wall_m: float) -> None:
    """A band f·b·(1/z_fg − 1/z_bg) px wide right of the box in the SDK image (§2.5.1)."""
    clean = scene.render(wall_m, box_m)
    shadowed = ProjectorShadow().apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
    rows, first, last = _box_columns(clean, box_m)
    expected_px = SENSOR.focal_px * SENSOR.baseline_m * (1 / box_m - 1 / wall_m)
    band = ~np.isfinite(shadowed[rows])
    # all shadow pixels of these rows are right of the box, contiguous with it
    widths = band.sum(axis=1)
    assert np.array_equal(widths, band[:, last + 1: last + 1 + widths.max()].sum(axis=1))
    assert np.all(band[:, last + 1: last + 1 + widths.min()])
    assert not band[:, : first + 1].any()  # nothing on the left side, box itself lit
    assert abs(widths.mean() - expected_px) <= 2.0
    # rows that miss the box are fully lit
    box_rows = (np.abs(clean - box_m) < 1e-3).any(axis=1)
    assert np.isfinite(shadowed[~box_rows]).all()


@pytest.mark.render
def test_projector_shadow_agrees_with_shadow_map(scene: WallScene) -> None:
    """Cross-check against geometry: render from the projector pose (camera +x by b,
    i.e. X_sdk = −b) and z-test each camera pixel there (§2.5.1, §6)."""
    box_m, wall_m = 1.0, 2.0
    clean = scene.render(wall_m, box_m).astype(np.float64)
    projector = scene.render(wall_m, box_m, camera_x_m=SENSOR.baseline_m).astype(np.float64)
    h, w = clean.shape
    u_p = np.arange(w)[None, :] + SENSOR.focal_px * SENSOR.baseline_m / clean
    col = np.rint(u_p).astype(int)
    inside = (col >= 0) & (col < w)
    seen_depth = np.take_along_axis(projector, np.clip(col, 0, w - 1), axis=1)
    lit_geometric = ~inside | (np.abs(seen_depth - clean) < 0.01 * clean)
    lit_model = np.isfinite(
        ProjectorShadow().apply(clean.astype(np.float32), sensor=SENSOR,
                                rng=np.random.default_rng(0)))
    assert (~lit_geometric).sum() > 100  # there is a shadow to compare
    # Same bands up to one pixel per row (sub-pixel position of the box edge in
    # either image), and any disagreement touches a band of the model.
    rows_diff = (~lit_geometric).sum(axis=1) - (~lit_model).sum(axis=1)
    assert np.abs(rows_diff).max() <= 1
    disagree = lit_geometric != lit_model
    near_band = ~lit_model | np.roll(~lit_model, 1, axis=1) | np.roll(~lit_model, -1, axis=1)
    assert not (disagree & ~near_band).any()


# --------------------------------------------------------------------------- properties


def test_ideal_preset_is_clean_depth_within_range() -> None:
    clean = synthetic_depth()
    out = noise_preset("ideal").apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
    in_range = (clean >= 0.8) & (clean <= 4.0)
    assert np.array_equal(out[in_range], clean[in_range])
    assert np.isinf(out[~in_range]).all()
    assert (~in_range).sum() > 100


@pytest.mark.parametrize("step", [ProjectorShadow(), EdgeDropout(), DisparityNoise(),
                                  EdgeDropout(coherence_px=2.0, planar=True),
                                  GrazingDropout(start_deg=0.0), RandomHoles(rate=30.0),
                                  RangeLimit(), ToFNoise(), FlyingPixels()],
                         ids=lambda s: type(s).__name__)
def test_steps_never_create_readings(step) -> None:
    clean = synthetic_depth()
    before = clean.copy()
    out = step.apply(clean, sensor=SENSOR, rng=np.random.default_rng(3))
    assert out.dtype == np.float32 and out.shape == clean.shape
    assert not (np.isfinite(out) & ~np.isfinite(clean)).any()
    assert np.array_equal(clean, before)  # input untouched


@pytest.mark.parametrize(("width", "closed_px"), [(320, 2), (640, 6)])
def test_window_fill_closes_gaps_narrower_than_the_window(width: int, closed_px: int) -> None:
    """Gaps up to 6 native pixels (2 px at 320x240) between two nearer surfaces take
    one of their depths; a wider gap, straight edges, convex outlines and a thin
    finger in front of a far background are left exactly as they were."""
    sensor = SENSOR.at_resolution(width, width * 3 // 4)
    d = np.full((sensor.height, sensor.width), np.inf, np.float32)   # nothing behind
    d[20:80, 20:40] = 1.00
    d[20:80, 40 + closed_px:60] = 1.02                 # a gap the window cannot see
    d[20:80, 60 + closed_px + 1:80] = 1.01              # one pixel wider: it stays
    d[100:160, 30] = 0.9                                # a one-pixel finger
    d[100:160, 60:90] = 2.0                             # a palm, with a far slot ...
    d[120:124, 70:80] = 3.0                             # ... 4 px high: closed at 640 only
    out = WindowFill().apply(d, sensor=sensor, rng=np.random.default_rng(0))
    assert np.isin(out[np.isfinite(out)], d[np.isfinite(d)]).all()   # depths copied
    gap = out[20:80, 40:40 + closed_px]
    assert np.isin(gap, np.float32([1.00, 1.02])).all()
    assert np.isinf(out[20:80, 60:60 + closed_px + 1]).all()
    changed = out != d
    changed[20:80, 40:40 + closed_px] = False
    changed[120:124, 70:80] = False
    assert not changed.any()
    assert (out[120:124, 70:80] == (2.0 if width == 640 else 3.0)).all()
    # Too coarse an image for a 3x3 square: nothing to fill.
    coarse = SENSOR.at_resolution(160, 120)
    small = d[:120, :160]
    np.testing.assert_array_equal(WindowFill().apply(small, sensor=coarse, rng=None), small)
    assert [WindowFill().side_px(w) for w in (160, 320, 640)] == [1, 3, 7]


def test_seen_depth_is_the_chains_window_fill() -> None:
    """What the user mask is labelled on: the render after the chain's leading
    WindowFill, and the render itself for a chain without one."""
    clean = synthetic_depth()
    clean[60:90, 100:102] = np.inf                     # a 2-px slot the window fills
    seen = noise_preset("kinect_v1").seen_depth(clean, sensor=SENSOR)
    np.testing.assert_array_equal(seen, WindowFill().apply(clean, sensor=SENSOR, rng=None))
    assert np.isfinite(seen[60:90, 100:102]).all()
    for name in ("ideal", "kinect_v1_legacy"):
        np.testing.assert_array_equal(noise_preset(name).seen_depth(clean, sensor=SENSOR),
                                      clean)


def test_apply_from_seen_depth_is_the_whole_chain() -> None:
    """The simulator fills once: the chain from seen_depth's output with ``from_seen``
    gives the bits of the whole chain on the render."""
    clean = synthetic_depth()
    clean[60:90, 100:102] = np.inf
    chain = noise_preset("kinect_v1")
    whole = chain.apply(clean, sensor=SENSOR, rng=np.random.default_rng(4))
    seen = chain.seen_depth(clean, sensor=SENSOR)
    np.testing.assert_array_equal(
        chain.apply(seen, sensor=SENSOR, rng=np.random.default_rng(4), from_seen=True), whole)
    assert [type(s) for s, _ in chain.stages(seen, sensor=SENSOR, rng=np.random.default_rng(4),
                                             from_seen=True)] == [type(s) for s in chain.steps[1:]]


def test_lateral_noise_only_moves_existing_depths() -> None:
    clean = synthetic_depth()
    before = clean.copy()
    out = LateralNoise().apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
    assert np.array_equal(clean, before)
    assert np.isin(out, clean).all()
    assert not np.array_equal(out, clean)


def test_v1_chain_invents_no_depth_before_disparity_noise() -> None:
    """Up to DisparityNoise, every reading is one of the clean depths; afterwards
    every reading lies on the disparity grid."""
    clean = synthetic_depth()
    steps = [s for s in v1_steps() if not isinstance(s, DisparityNoise)]
    out = DepthNoise("no_disparity", tuple(steps)).apply(
        clean, sensor=SENSOR, rng=np.random.default_rng(0))
    assert np.isin(out[np.isfinite(out)], clean).all()
    full = noise_preset("kinect_v1").apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
    raw = K_RAW_M / full[np.isfinite(full)].astype(np.float64)
    np.testing.assert_allclose(raw, np.rint(raw), atol=1e-3)


def test_lateral_noise_shift_statistics() -> None:
    """Rounded N(0, 0.5 px) shifts: a pixel keeps its own value with P(|n| < 1σ)² = 0.466."""
    rng = np.random.default_rng(0)
    clean = rng.uniform(1.0, 3.0, (SENSOR.height, SENSOR.width)).astype(np.float32)
    out = LateralNoise(sigma_px=0.5).apply(clean, sensor=SENSOR, rng=rng)
    interior = (slice(3, -3), slice(3, -3))
    assert np.mean(out[interior] == clean[interior]) == pytest.approx(0.6827 ** 2, abs=0.01)


@pytest.mark.parametrize("name", ["kinect_v1", "kinect_v1_legacy", "kinect_v2"])
def test_seed_determinism(name: str) -> None:
    sensor = SENSOR if name == "kinect_v1" else KINECT_V2
    clean = synthetic_depth(sensor)
    noise = noise_preset(name)
    a = noise.apply(clean, sensor=sensor, rng=np.random.default_rng(7))
    b = noise.apply(clean, sensor=sensor, rng=np.random.default_rng(7))
    c = noise.apply(clean, sensor=sensor, rng=np.random.default_rng(8))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_scaled_zero_keeps_only_deterministic_parts() -> None:
    clean = synthetic_depth()
    v1 = noise_preset("kinect_v1").scaled(0.0)
    a = v1.apply(clean, sensor=SENSOR, rng=np.random.default_rng(1))
    b = v1.apply(clean, sensor=SENSOR, rng=np.random.default_rng(2))
    assert np.array_equal(a, b)
    expected = clean
    for step in (WindowFill(), ProjectorShadow(), DisparityNoise(sigma_raw=0.0), RangeLimit()):
        expected = step.apply(expected, sensor=SENSOR, rng=np.random.default_rng(0))
    assert np.array_equal(a, expected)
    assert v1.name == "kinect_v1@0"

    v2_sensor = KINECT_V2.at_resolution(320, 240)
    v2 = noise_preset("kinect_v2").scaled(0.0)  # range gate only
    ideal = noise_preset("ideal").apply(clean, sensor=v2_sensor, rng=np.random.default_rng(0))
    assert np.array_equal(v2.apply(clean, sensor=v2_sensor, rng=np.random.default_rng(5)), ideal)


def test_scaled_multiplies_stochastic_magnitudes() -> None:
    half = noise_preset("kinect_v1").scaled(0.5)
    by_type = {type(s): s for s in half.steps}
    assert by_type[LateralNoise].sigma_px == 0.25
    assert by_type[DisparityNoise].sigma_raw == 0.22
    assert by_type[DisparityNoise].subpixel == 8
    assert by_type[EdgeDropout].probability == 0.25
    assert by_type[EdgeDropout].min_jump_disparity_px == EdgeDropout().min_jump_disparity_px
    assert by_type[RandomHoles].rate == 1.0
    assert by_type[RandomHoles].max_radius_px == RandomHoles().max_radius_px
    assert by_type[RandomHoles].pixel_rate == pytest.approx(0.65e-4)
    assert by_type[GrazingDropout].strength == 0.5
    assert by_type[DisparityNoise].incidence_scale == 0.5
    assert by_type[DisparityNoise].correlation_px == 1.0   # lengths are not magnitudes
    assert by_type[DisparityNoise].depth_law == "nguyen"
    assert by_type[EdgeDropout].coherence_px == 1.5
    assert EdgeDropout(probability=0.5).scaled(5.0).probability == 1.0
    assert ToFNoise().scaled(2.0).sigma_m(2.0) == pytest.approx(2 * ToFNoise().sigma_m(2.0))
    assert noise_preset("kinect_v1").scaled(1.0) == noise_preset("kinect_v1")
    with pytest.raises(ValueError):
        noise_preset("kinect_v1").scaled(-1.0)


def test_disparity_noise_passes_through_without_baseline() -> None:
    sensor = KINECT_V2.at_resolution(320, 240)
    clean = synthetic_depth(sensor)
    for step in (DisparityNoise(), ProjectorShadow(), EdgeDropout()):
        assert np.array_equal(step.apply(clean, sensor=sensor, rng=np.random.default_rng(0)),
                              clean)


def test_edge_dropout_hits_depth_edges_not_slopes() -> None:
    h, w = SENSOR.height, SENSOR.width
    v, u = np.mgrid[0:h, 0:w]
    floor_like = (2.0 + 0.01 * v).astype(np.float32)  # steep smooth slope: 1 cm per row
    step = EdgeDropout(probability=1.0)
    assert np.isfinite(step.apply(floor_like, sensor=SENSOR, rng=np.random.default_rng(0))).all()
    edge = np.where(u < w // 2, 1.8, 2.5).astype(np.float32)  # 0.5 native px jump ≈ 5 cm at 2 m
    out = EdgeDropout(probability=0.5).apply(edge, sensor=SENSOR, rng=np.random.default_rng(0))
    dropped = ~np.isfinite(out)
    assert not dropped[:, : w // 2 - 1].any() and not dropped[:, w // 2 + 1:].any()
    assert dropped[1:-1, w // 2 - 1: w // 2 + 1].mean() == pytest.approx(0.5, abs=0.07)  # 3σ
    small_step = np.where(u < w // 2, 2.0, 2.02).astype(np.float32)  # 0.2 px: survives
    assert np.isfinite(step.apply(small_step, sensor=SENSOR, rng=np.random.default_rng(0))).all()


def test_random_holes_are_small_and_poisson() -> None:
    clean = np.full((SENSOR.height, SENSOR.width), 2.0, np.float32)
    holes = RandomHoles(rate=3.0, max_radius_px=4.0)
    rng = np.random.default_rng(0)
    lost = np.array([(~np.isfinite(holes.apply(clean, sensor=SENSOR, rng=rng))).sum()
                     for _ in range(1000)])
    # mean area of an ellipse with semi-axes ~U(1, 4): π·2.5² ≈ 20 px, 3 per frame
    assert 40 < lost.mean() < 80
    assert (lost == 0).mean() == pytest.approx(np.exp(-3.0), abs=0.02)  # Poisson P(0), 3σ
    assert np.array_equal(RandomHoles(rate=0.0).apply(clean, sensor=SENSOR, rng=rng), clean)


def test_range_limit_is_inclusive() -> None:
    d = np.full((SENSOR.height, SENSOR.width), 2.0, np.float32)
    d[0, :4] = [0.8, 0.7999, 4.0, 4.0001]
    out = RangeLimit().apply(d, sensor=SENSOR, rng=np.random.default_rng(0))
    assert out[0, 0] == np.float32(0.8) and out[0, 2] == np.float32(4.0)
    assert np.isinf(out[0, 1]) and np.isinf(out[0, 3])


def test_tof_noise_follows_fankhauser() -> None:
    sensor = KINECT_V2
    for z, sigma_mm in ((1.0, 1.3), (2.0, 1.7), (4.0, 4.3)):  # §3 table
        clean = np.full((sensor.height, sensor.width), z, np.float32)
        out = ToFNoise().apply(clean, sensor=sensor, rng=np.random.default_rng(0))
        assert out.std() * 1e3 == pytest.approx(sigma_mm, rel=0.05)
        assert out.mean() == pytest.approx(z, abs=1e-4)


def test_flying_pixels_lie_between_surfaces() -> None:
    sensor = KINECT_V2
    u = np.arange(sensor.width)[None, :].repeat(sensor.height, axis=0)
    edge = np.where(u < 200, 1.5, 3.0).astype(np.float32)
    out = FlyingPixels(probability=1.0).apply(edge, sensor=sensor, rng=np.random.default_rng(0))
    changed = out != edge
    assert changed[:, 199:201].mean() > 0.99 and not changed[:, :199].any()
    assert ((out[changed] > 1.5) & (out[changed] < 3.0)).all()


def test_to_depth_mm() -> None:
    d = np.array([[1.2344, 1.2346, np.inf, np.nan], [-1.0, 0.0, 65.5355, 70.0]], np.float32)
    mm = to_depth_mm(d)
    assert mm.dtype == np.uint16
    assert mm.tolist() == [[1234, 1235, 0, 0], [0, 0, 65535, 0]]


def test_presets_and_errors() -> None:
    assert NOISE_PRESETS == ("ideal", "kinect_v1", "kinect_v1_legacy", "kinect_v2")
    assert noise_preset() == noise_preset("kinect_v1")
    assert [type(s) for s in noise_preset("kinect_v1").steps] == [
        WindowFill, ProjectorShadow, LateralNoise, EdgeDropout, GrazingDropout, DisparityNoise,
        RandomHoles, RangeLimit]
    # The legacy chain is the defaults of every step, as before calibration.
    assert noise_preset("kinect_v1_legacy").steps == (
        ProjectorShadow(), LateralNoise(), EdgeDropout(), DisparityNoise(), RandomHoles(),
        RangeLimit())
    assert [type(s) for s in noise_preset("kinect_v2").steps] == [FlyingPixels, ToFNoise,
                                                                  RangeLimit]
    with pytest.raises(ValueError, match="ideal, kinect_v1, kinect_v1_legacy, kinect_v2"):
        noise_preset("kinect_v3")
    noise = noise_preset("kinect_v1")
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="shape"):
        noise.apply(np.ones((10, 10), np.float32), sensor=SENSOR, rng=rng)
    bad = np.full((SENSOR.height, SENSOR.width), 2.0, np.float32)
    bad[3, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        noise.apply(bad, sensor=SENSOR, rng=rng)
    with pytest.raises(ValueError):
        EdgeDropout(probability=1.5)
    with pytest.raises(ValueError, match="odd"):
        WindowFill(window_native_px=6)
    with pytest.raises(ValueError):
        LateralNoise(sigma_px=-1.0)
    with pytest.raises(TypeError):
        DepthNoise("broken", (object(),))  # type: ignore[arg-type]


@pytest.mark.parametrize("name", NOISE_PRESETS)
def test_to_dict_round_trip(name: str) -> None:
    noise = noise_preset(name).scaled(0.5)
    description = json.loads(json.dumps(noise.to_dict()))
    assert description["name"] == f"{name}@0.5"
    assert [s["step"] for s in description["steps"]] == [type(s).__name__ for s in noise.steps]
    assert DepthNoise.from_dict(description) == noise
    for step in noise.steps:
        assert dataclasses.is_dataclass(step)
        for f in dataclasses.fields(step):
            with pytest.raises(dataclasses.FrozenInstanceError):
                setattr(step, f.name, getattr(step, f.name))


# --------------------------------------------------------------------------- calibrated v1


def tilted_plane(angle_deg: float, depth_m: float = 2.0) -> np.ndarray:
    """Planar depth of a plane through (0, 0, depth_m) turned about the vertical axis."""
    intr = SENSOR.intrinsics
    x = (np.arange(SENSOR.width) - intr.cx) / intr.fx
    a = np.deg2rad(angle_deg)
    denom = np.sin(a) * x + np.cos(a)
    z = np.cos(a) * depth_m / np.where(denom > 1e-3, denom, np.nan)
    z = np.where(np.isfinite(z), z, np.inf)  # the plane is not hit there
    return np.broadcast_to(z, (SENSOR.height, SENSOR.width)).astype(np.float32)


def calibrated_without_random_holes() -> DepthNoise:
    return DepthNoise("v1", tuple(s for s in v1_steps() if not isinstance(s, RandomHoles)))


@pytest.mark.parametrize("angle_deg", [0, 20, 40, 55])
def test_smooth_slope_below_60_deg_keeps_every_pixel(angle_deg: float) -> None:
    """The calibrated chain drops nothing on a smooth slope below 60 deg (apart from
    RandomHoles): no isolated holes, no holes at all; the legacy chain frays it at 55 deg."""
    clean = tilted_plane(angle_deg)
    # Incidence at each column: the nominal angle minus the ray's horizontal angle
    # (vertically the rays add at most 1.5 deg here); rows near the top and bottom skipped.
    intr = SENSOR.intrinsics
    ray_deg = np.degrees(np.arctan((np.arange(SENSOR.width) - intr.cx) / intr.fx))
    columns = (angle_deg - ray_deg < 58) & (clean[0] > 0.85) & (clean[0] < 3.9)
    region = (slice(20, -20), columns)
    out = calibrated_without_random_holes().apply(clean, sensor=SENSOR,
                                                  rng=np.random.default_rng(angle_deg))
    assert region[1].sum() > 100
    assert np.isfinite(out[region]).all()
    if angle_deg == 55:
        legacy = DepthNoise("legacy", tuple(s for s in noise_preset("kinect_v1_legacy").steps
                                            if not isinstance(s, RandomHoles)))
        lost = ~np.isfinite(legacy.apply(clean, sensor=SENSOR, rng=np.random.default_rng(0)))
        assert lost[region].mean() > 0.001


def _run_lengths(dropped: np.ndarray) -> np.ndarray:
    """Lengths of the runs of True in a 1-D boolean array."""
    padded = np.concatenate([[False], dropped, [False]]).astype(np.int8)
    change = np.flatnonzero(np.diff(padded))
    return change[1::2] - change[::2]


def test_calibrated_edge_dropout_is_coherent() -> None:
    """Along a depth step the calibrated dropout removes connected runs, not single pixels;
    it still removes about ``probability`` of the edge pixels."""
    h, w = SENSOR.height, SENSOR.width
    u = np.arange(w)[None, :].repeat(h, 0)
    edge = np.where(u < w // 2, 1.8, 2.5).astype(np.float32)
    col = w // 2 - 1  # the near side of the step
    runs = {}
    for name, step in (("coherent", EdgeDropout(coherence_px=3.0, planar=True)),
                       ("legacy", EdgeDropout())):
        dropped = np.concatenate([~np.isfinite(step.apply(
            edge, sensor=SENSOR, rng=np.random.default_rng(seed)))[1:-1, col]
            for seed in range(10)])
        assert dropped.mean() == pytest.approx(0.5, abs=0.15)
        runs[name] = _run_lengths(dropped)
    single = {k: np.mean(r == 1) for k, r in runs.items()}
    assert single["coherent"] < 0.15 < 0.35 < single["legacy"]
    assert np.median(runs["coherent"]) >= 3


def test_planar_edge_test_ignores_slopes_at_any_angle() -> None:
    step = EdgeDropout(probability=1.0, planar=True)
    for angle in (30, 60, 75, 85):
        clean = tilted_plane(angle)
        out = step.apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
        assert np.array_equal(np.isfinite(out), np.isfinite(clean))


def test_correlated_disparity_noise_keeps_sigma_and_correlates_neighbours() -> None:
    """correlated_fraction moves variance into a smooth field: the per-pixel sigma (and
    so the wall tests) is unchanged, neighbours become correlated."""
    clean = np.full((SENSOR.height, SENSOR.width), 2.0, np.float32)
    k = np.float32(K_RAW_M)
    stats = {}
    for f in (0.0, 1.0):
        step = DisparityNoise(correlated_fraction=f, correlation_px=1.5)
        out = step.apply(clean, sensor=SENSOR, rng=np.random.default_rng(1))
        err = (k / out - k / clean)[4:-4, 4:-4].astype(np.float64)
        lag1 = np.corrcoef(err[:, :-1].ravel(), err[:, 1:].ravel())[0, 1]
        stats[f] = (err.std(), lag1)
    assert stats[0.0][0] == pytest.approx(np.sqrt(0.4 ** 2 + 1 / 12), rel=0.05)
    assert stats[1.0][0] == pytest.approx(stats[0.0][0], rel=0.05)
    assert abs(stats[0.0][1]) < 0.03
    assert stats[1.0][1] > 0.4


def test_incidence_term_is_zero_to_60_deg_and_grows_beyond() -> None:
    step = DisparityNoise(sigma_raw=0.0, incidence_scale=1.0)
    centre = (slice(60, 180), slice(150, 170))  # the plane is hit there at every angle
    sigma = {}
    for angle in (40, 80):
        clean = tilted_plane(angle)
        out = step.apply(clean, sensor=SENSOR, rng=np.random.default_rng(0))
        sigma[angle] = float(np.std(out[centre] - clean[centre])) * 1000
    step_80 = 1000 * 2.0 ** 2 / K_RAW_M  # only quantization at 40 deg
    assert sigma[40] < 0.35 * step_80
    assert sigma[80] > 4.0  # Nguyen: 6.1 + 4.5 mm at 2 m


def test_grazing_dropout_spares_moderate_angles() -> None:
    step = GrazingDropout()
    rng = np.random.default_rng(0)
    centre = (slice(None), slice(140, 180))  # incidence within 4 deg of the nominal angle
    assert np.isfinite(step.apply(tilted_plane(65), sensor=SENSOR, rng=rng)[centre]).all()
    lost_85 = (~np.isfinite(step.apply(tilted_plane(85), sensor=SENSOR, rng=rng)))[:, 140:180]
    assert 0.3 < lost_85.mean() < 0.9
    with pytest.raises(ValueError):
        GrazingDropout(start_deg=80.0, full_deg=70.0)
