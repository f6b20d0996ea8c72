"""The fast paths of jsl.sim.noise give exactly the depth maps of the straightforward
code they replaced (the same bits for the same seed).

The digests below are SHA-256 of the outputs of the code before the speed work, on a
synthetic scene with everything the steps react to: a floor seen at grazing angles, a
wall, a torso and a hand in front of it (depth steps, projector shadows) and holes.
A deliberate change of a step's model changes its digest: regenerate them with
``python tests/sim/test_noise_speed.py`` from the code whose output is the reference.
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
    return (m.ProjectorShadow(),
            m.LateralNoise(sigma_px=0.5, coherence_px=2.0, edge_jump_disparity_px=0.5),
            m.EdgeDropout(min_jump_disparity_px=0.5, probability=0.5, coherence_px=3.0,
                          planar=True),
            m.GrazingDropout(),
            m.DisparityNoise(sigma_raw=0.4, correlated_fraction=1.0, correlation_px=1.5,
                             incidence_scale=1.0),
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
    'ProjectorShadow': '89c35097154460adb44e5c92',
    'LateralNoise': 'd0cdc70befb816e126354aed',
    'EdgeDropout': 'dd81295bc45a2578269590d7',
    'GrazingDropout': '958e464e84f420330e9c52c5',
    'DisparityNoise': '1ca577e284cf4160bfb458e0',
    'RandomHoles': '385319fec491a1bcf21a55e6',
    'RangeLimit': '26f6ed29fe5fd3e3b2904a2f',
    'chain seed 2': '77d0b11d92902610cc7e2484',
    'chain seed 3': '7282960915c2477ccf15cbd2',
}


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_same_bits_as_the_reference_code(name):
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


if __name__ == "__main__":
    for key, value in outputs().items():
        print(f"    {key!r}: {digest(value)!r},")
