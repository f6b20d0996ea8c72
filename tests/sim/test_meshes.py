"""The body's mesh primitives: closed, outward, and the sizes they were asked for."""

import numpy as np
import pytest

from jsl.sim.meshes import Section, loft, rounded_hull, tapered_capsule


def test_tapered_capsule_radii_and_length():
    mesh = tapered_capsule([0, 0, 0], [0, 0, -0.3], 0.05, 0.02)
    assert mesh.is_watertight and mesh.volume > 0
    lo, hi = mesh.bounds
    assert hi[2] == pytest.approx(0.05, abs=1e-3) and lo[2] == pytest.approx(-0.32, abs=1e-3)
    near_top = mesh.vertices[np.abs(mesh.vertices[:, 2]) < 0.01]
    near_end = mesh.vertices[np.abs(mesh.vertices[:, 2] + 0.3) < 0.005]
    assert np.hypot(*near_top[:, :2].T).max() == pytest.approx(0.05, rel=0.02)
    assert np.hypot(*near_end[:, :2].T).max() == pytest.approx(0.02, rel=0.05)


def test_loft_follows_its_sections():
    sections = [Section(0.0, 0.15, 0.10, 0.12), Section(0.2, 0.10, 0.05, 0.06, x_m=0.01, exponent=2.0)]
    mesh = loft(sections, n_around=32)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    lo, hi = mesh.bounds
    np.testing.assert_allclose(lo, [-0.12, -0.15, 0.0], atol=1e-9)
    np.testing.assert_allclose(hi, [0.10, 0.15, 0.2], atol=1e-9)
    # Between two elliptic sections the volume lies between the two prisms'.
    area = [np.pi / 4 * (0.10 + 0.12) * 2 * 0.15, np.pi / 4 * (0.05 + 0.06) * 2 * 0.10]
    assert 0.2 * min(area) < mesh.volume < 0.2 * 1.3 * max(area)


def test_loft_rejects_unordered_sections():
    with pytest.raises(ValueError, match="increasing z_m"):
        loft([Section(0.1, 0.1, 0.1, 0.1), Section(0.0, 0.1, 0.1, 0.1)])


def test_rounded_hull_covers_its_spheres():
    centres = np.array([[0.0, 0, 0], [0.05, 0, 0], [0, 0.05, 0.02]])
    mesh = rounded_hull(centres, 0.01)
    assert mesh.is_watertight
    lo, hi = mesh.bounds
    np.testing.assert_allclose(lo, centres.min(axis=0) - 0.01, atol=2e-4)
    np.testing.assert_allclose(hi, centres.max(axis=0) + 0.01, atol=2e-4)
