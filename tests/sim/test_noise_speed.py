"""The fast paths of jsl.sim.noise: the maps the steps of one frame share are exactly
what each step would compute on its own, the random fields keep their statistics, and
the chain's output is pinned by digests.

The digests below are SHA-256 of the outputs of the generator-1.5.0 chain on a
synthetic scene with everything the steps react to: a floor seen at grazing angles, a
wall, a torso and a hand in front of it (depth steps, projector shadows) and holes.
A deliberate change of a step's model changes its digest: regenerate them with
``python tests/sim/test_noise_speed.py`` (and bump the generator version).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from jsl.sim import noise as N
from jsl.sim.camera import KINECT_V1

SENSOR = KINECT_V1


def scene_depth_m() -> np.ndarray:
    """Planar depth (m) of a floor 1 m below the sensor, a wall at 3.5 m, a torso
    (0.5 x 0.7 m) at 2.2 m, a hand (0.12 m) at 1.8 m, a few holes; inf = no reading."""
    intr = SENSOR.intrinsics
    v, u = np.mgrid[0:SENSOR.height, 0:SENSOR.width].astype(np.float64)
    x, y = (u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy      # ray (x, y, 1), y down
    z = np.full(x.shape, 3.5)
    floor = np.where(y > 0, 1.0 / np.maximum(y, 1e-9), np.inf)
    z = np.minimum(z, floor)
    for (x0, x1, y0, y1), depth in (((-0.25, 0.25, -0.5, 0.45), 2.2),
                                    ((0.1, 0.22, -0.1, 0.02), 1.8)):
        X, Y = x * depth, y * depth
        inside = (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)
        z = np.where(inside, np.minimum(z, depth), z)
    z[100:104, 40:47] = np.inf
    z[200, 10] = np.inf
    return z.astype(np.float32)


def kinect_v1_steps(noise_module=N):
    """The steps of ``noise_preset("kinect_v1")`` as calibrated, one by one."""
    m = noise_module
    return (m.WindowFill(), m.ProjectorShadow(),
            m.LateralNoise(sigma_px=0.5, coherence_px=2.0, edge_jump_disparity_px=0.5),
            m.EdgeDropout(min_jump_disparity_px=0.5, probability=0.5, coherence_px=1.5,
                          planar=True),
            m.GrazingDropout(),
            m.DisparityNoise(sigma_raw=0.44, depth_law="nguyen", correlated_fraction=1.0,
                             correlation_px=1.0, incidence_scale=1.0),
            m.RandomHoles(pixel_rate=1.3e-4), m.RangeLimit())


def outputs(noise_module=N) -> dict[str, np.ndarray]:
    """Each step alone on the scene (seed 1), then three frames of the whole chain
    (seed 2) and of the legacy chain (seed 3), as uint16 millimetres."""
    m = noise_module
    d = scene_depth_m()
    out = {}
    for step in kinect_v1_steps(m):
        out[type(step).__name__] = step.apply(d, sensor=SENSOR, rng=np.random.default_rng(1))
    for seed, steps in ((2, kinect_v1_steps(m)),
                        (3, m.noise_preset("kinect_v1_legacy").steps)):
        chain = m.DepthNoise("reference", steps)
        rng = np.random.default_rng(seed)
        out[f"chain seed {seed}"] = np.stack([
            m.to_depth_mm(chain.apply(d, sensor=SENSOR, rng=rng)) for _ in range(3)])
    return out


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:24]


REFERENCE = {
    'WindowFill': '1924a9f9b9eb8593b8c18149',
    'ProjectorShadow': '89c35097154460adb44e5c92',
    'LateralNoise': 'a10a223b7bb8bdef38ca4a16',
    'EdgeDropout': 'ee95dfb9f290793a5bfb4073',
    'GrazingDropout': 'dbc966e22f7257c19b8adf54',
    'DisparityNoise': '48befbd5a3a832b874a15ac7',
    'RandomHoles': '385319fec491a1bcf21a55e6',
    'RangeLimit': '26f6ed29fe5fd3e3b2904a2f',
    'chain seed 2': '19df969186c3b1d23532ea4b',
    'chain seed 3': '7282960915c2477ccf15cbd2',
}


def test_the_steps_are_the_preset():
    assert kinect_v1_steps() == N.noise_preset("kinect_v1").steps


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_same_bits_as_recorded(name):
    got = outputs()[name]
    assert digest(got) == REFERENCE[name]


def test_memory_layout_of_the_input_does_not_matter():
    """A non-contiguous depth map (a Fortran-ordered copy) gives every step the same
    output: the fast paths write into views, never into lost copies."""
    d = scene_depth_m()
    for step in kinect_v1_steps():
        a = step.apply(d, sensor=SENSOR, rng=np.random.default_rng(1))
        b = step.apply(np.asfortranarray(d), sensor=SENSOR, rng=np.random.default_rng(1))
        np.testing.assert_array_equal(a, b, err_msg=type(step).__name__)


def test_restore_isolated_with_and_without_the_dropped_indices():
    """Given the dropped pixels or searching for them: the same pixels come back, the
    lone holes inside a valid neighbourhood only (not on the border, not in a patch)."""
    rng = np.random.default_rng(0)
    clean = rng.uniform(1.0, 3.0, (30, 40)).astype(np.float32)
    clean[5:8, 5:8] = np.inf
    out = clean.copy()
    dropped = np.ravel_multi_index(([10, 0, 20, 20, 6, 15], [10, 12, 20, 21, 8, 39]),
                                   clean.shape)
    out.flat[dropped] = np.inf
    a, b = out.copy(), out.copy()
    N._restore_isolated(a, clean)
    N._restore_isolated(b, clean, dropped)
    np.testing.assert_array_equal(a, b)
    back = np.isfinite(a) & ~np.isfinite(out)
    assert sorted(np.flatnonzero(back)) == [np.ravel_multi_index((10, 10), clean.shape)]


@pytest.mark.parametrize("shape", [(240, 320), (120, 160), (4,), (6,), (1,), (3, 5)])
@pytest.mark.parametrize("before", ["fresh", "half a 32-bit draw left", "a 64-bit draw"])
def test_uint16_codes_are_the_generators_integers(shape, before):
    """The fast 16-bit codes are ``Generator.integers``' numbers, and the generator
    continues with the same numbers afterwards, whatever was drawn before (a 32-bit
    half left over from an odd draw included) and for any count."""
    def start():
        rng = np.random.default_rng(42)
        if before == "half a 32-bit draw left":
            rng.integers(0, 2 ** 16, size=1, dtype=np.uint16)     # leaves a 32-bit half
            assert rng.bit_generator.state["has_uint32"]
        elif before == "a 64-bit draw":
            rng.random(3)
        return rng
    a, b = start(), start()
    want = a.integers(0, 2 ** 16, size=shape, dtype=np.uint16)
    got = N._uint16_codes(b, shape)
    assert got.dtype == np.uint16 and got.shape == shape
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(b.integers(0, 2 ** 16, size=7, dtype=np.uint16),
                                  a.integers(0, 2 ** 16, size=7, dtype=np.uint16))
    assert b.random() == a.random()


def test_chain_shares_maps_without_changing_the_result():
    """The chain hands the planarity and incidence maps from step to step; running the
    steps one by one (each computing its maps afresh) gives the same bits."""
    for seed, shape in ((4, None), (5, (239, 317))):        # also odd sizes
        sensor = SENSOR if shape is None else SENSOR.at_resolution(shape[1], shape[0])
        d = scene_depth_m() if shape is None else scene_depth_m()[:shape[0], :shape[1]]
        chain = N.DepthNoise("v1", kinect_v1_steps())
        a = chain.apply(d, sensor=sensor, rng=np.random.default_rng(seed))
        b, rng = d, np.random.default_rng(seed)
        for step in chain.steps:
            b = step.apply(b, sensor=sensor, rng=rng)
        np.testing.assert_array_equal(a, b)
        stages = list(chain.stages(d, sensor=sensor, rng=np.random.default_rng(seed)))
        assert [s for s, _ in stages] == list(chain.steps)
        np.testing.assert_array_equal(stages[-1][1], a)


def test_planarity_map_after_a_change_is_recomputed_exactly():
    """Changing some pixels (also on the image border) and refreshing the map around
    them gives the map of the changed depth."""
    rng = np.random.default_rng(0)
    d = scene_depth_m()
    for rows, cols in (([0, 5, 6, 120], [3, 0, 319, 200]), ([239, 238], [319, 100])):
        kink = N._disparity_kink(d)
        e = d.copy()
        v, u = np.array(rows), np.array(cols)
        e[v, u] = rng.choice([np.inf, 1.0, 2.5], v.size).astype(np.float32)
        N._kink_after_change(kink, e, v, u)
        np.testing.assert_array_equal(kink, N._disparity_kink(e))


def test_incidence_map_after_drops_equals_recomputation():
    """Pixels that lose their reading set the half-resolution incidence map to normal
    incidence around them: the map of the new depth, bit for bit."""
    d = scene_depth_m()
    idx = np.random.default_rng(1).choice(d.size, 3000, replace=False)
    e = d.copy()
    e.reshape(-1)[idx] = np.inf
    frame = N._Frame()
    frame.cos(d, SENSOR)
    frame.dropped(d, e, idx)
    assert frame.cos_of is e
    np.testing.assert_array_equal(frame.cos(e, SENSOR), N._incidence_cos(e, SENSOR))


@pytest.mark.parametrize("shape", [(240, 320), (239, 317)])
def test_oblique_pixels_are_the_blocks_below_the_threshold(shape):
    d = scene_depth_m()[:shape[0], :shape[1]]
    sensor = SENSOR.at_resolution(shape[1], shape[0])
    cos_half = N._incidence_cos(d, sensor)
    cos, idx, keep = N._oblique_pixels(cos_half, 0.5, shape)
    full = np.repeat(np.repeat(cos_half, 2, 0), 2, 1)[:shape[0], :shape[1]]
    assert sorted(idx) == list(np.flatnonzero(full < 0.5))
    np.testing.assert_array_equal(N._per_pixel(cos, keep), full.reshape(-1)[idx])


@pytest.mark.parametrize("sigma_px", [1.0, 1.5, 2.0, 3.0])
def test_smooth_fields_keep_their_statistics(sigma_px):
    """Unit variance (less the dip between half-resolution samples for sigma >= 2),
    Gaussian lag-1 correlation exp(-1/(4 sigma²)) below 2 px, a Gaussian marginal,
    the same at the border as inside (stationary), independent channels."""
    from scipy.stats import kurtosis

    rng = np.random.default_rng(7)
    f = np.stack([N._smooth_normal(rng, (120, 160), sigma_px, channels=2, scale=2.0)
                  for _ in range(12)])
    assert f.shape == (12, 120, 160, 2) and f.dtype == np.float32
    x = f[..., 0] / 2.0
    var = {1.0: 1.0, 1.5: 1.0, 2.0: 0.84, 3.0: 0.93}[sigma_px]
    assert x.var() == pytest.approx(var, rel=0.06)
    assert x[:, :6].var() == pytest.approx(x[:, 50:70].var(), rel=0.15)     # the border
    if sigma_px < 2:
        lag1 = np.mean(x[..., 1:] * x[..., :-1]) / x.var()
        assert lag1 == pytest.approx(np.exp(-1 / (4 * sigma_px ** 2)), abs=0.02)
    assert abs(kurtosis(x.ravel())) < 0.1
    assert abs(np.corrcoef(f[..., 0].ravel(), f[..., 1].ravel())[0, 1]) < 0.05


def test_field_at_reads_a_field_of_the_bounding_box():
    v, u = np.array([3, 10, 40]), np.array([7, 2, 30])
    a = N._field_at(np.random.default_rng(3), v, u, 2.0, channels=2)
    box = N._smooth_normal(np.random.default_rng(3), (39, 29), 2.0, channels=2)
    np.testing.assert_array_equal(a, box[v - 2, u - 2])       # the box starts at (2, 2)


def test_grazing_quantile_table_gives_the_model_probability():
    from scipy.special import ndtr

    step = N.GrazingDropout()
    nodes = step._quantile_table()
    cos_start = np.cos(np.deg2rad(step.start_deg))
    cos = np.random.default_rng(0).uniform(0, cos_start, 100_000).astype(np.float32)
    at = cos * np.float32((nodes.size - 2) / cos_start)
    i = at.astype(np.intp)
    q = nodes[i] + (at - i) * (nodes[i + 1] - nodes[i])
    assert np.max(np.abs(ndtr(q) - step.drop_probability(cos))) < 2e-4


def test_disparity_noise_marks_lost_readings_with_positive_inf():
    """Disparity rounded to zero or below (and a pixel without a reading) is +inf,
    never -inf or NaN."""
    d = np.full((SENSOR.height, SENSOR.width), 4.0, np.float32)
    d[:5] = np.inf
    out = N.DisparityNoise(sigma_raw=60.0).apply(d, sensor=SENSOR, rng=np.random.default_rng(0))
    lost = ~np.isfinite(out)
    assert lost[:5].all() and lost[5:].mean() > 0.05
    assert (out[lost] == np.inf).all() and (out[~lost] > 0).all()


if __name__ == "__main__":
    for key, value in outputs().items():
        print(f"    {key!r}: {digest(value)!r},")
