"""The Sato et al. baseline's 2-D features (jsl.recognizer.conventional)."""

from __future__ import annotations

import numpy as np
import pytest

from jsl_synth import make_recording
from jsl.recognizer import extract_frames, hand_shape_features
from jsl.recognizer.conventional import (SHAPE_FEATURES, hand_centroid_px,
                                     n_conventional_features)


def disc(side=41, radius=12.0):
    r, c = np.mgrid[0:side, 0:side]
    return (r - 20) ** 2 + (c - 20) ** 2 <= radius ** 2


def test_disc_ellipse():
    f = dict(zip(SHAPE_FEATURES, hand_shape_features(disc())))
    m = disc()
    assert f["area_ratio"] == pytest.approx(m.sum() / m.size)
    # a disc's moment ellipse is a circle of the disc's diameter
    assert f["major_axis"] == pytest.approx(24.0, rel=0.03)
    assert f["minor_axis"] == pytest.approx(24.0, rel=0.03)
    assert f["eccentricity"] < 0.1


@pytest.mark.parametrize("orient, cos2, sin2", [("horizontal", 1, 0), ("vertical", -1, 0),
                                                ("diagonal", 0, 1)])
def test_bar_orientation_in_image_coordinates(orient, cos2, sin2):
    r, c = np.mgrid[0:41, 0:41] - 20
    if orient == "horizontal":
        m = (np.abs(r) <= 2) & (np.abs(c) <= 15)
    elif orient == "vertical":
        m = (np.abs(c) <= 2) & (np.abs(r) <= 15)
    else:   # along u = v (down-right in the image): phi = +45 deg with v pointing down
        m = (np.abs(r - c) <= 2) & (np.abs(r + c) <= 24)
    f = dict(zip(SHAPE_FEATURES, hand_shape_features(m)))
    assert f["cos_2phi"] == pytest.approx(cos2, abs=0.05)
    assert f["sin_2phi"] == pytest.approx(sin2, abs=0.05)
    assert f["major_axis"] > 3 * f["minor_axis"] and f["eccentricity"] > 0.9


def test_axes_unit_and_empty_mask():
    px = hand_shape_features(disc())
    crop = hand_shape_features(disc(), axes_unit="crop")
    assert crop[1] == pytest.approx(px[1] / 41)
    np.testing.assert_array_equal(hand_shape_features(np.zeros((9, 9), bool)), 0.0)
    with pytest.raises(ValueError, match="axes_unit"):
        hand_shape_features(disc(), axes_unit="mm")


def test_centroid_in_full_image_pixels():
    m = np.zeros((10, 10), bool)
    m[2:4, 6:8] = True
    np.testing.assert_allclose(hand_centroid_px(m, row0=100, col0=50), [56.5, 102.5])
    assert np.isnan(hand_centroid_px(np.zeros((3, 3), bool), 0, 0)).all()


def test_frames_dimension_and_distance_dependence():
    near = extract_frames(make_recording("circle", 10, seed=2, distance_m=2.0),
                          method="conventional")
    far = extract_frames(make_recording("circle", 10, seed=2, distance_m=3.0),
                         method="conventional")
    assert near.arm.shape == (10, 8) and near.hand.shape == (10, 2, 6)
    assert near.arm.shape[1] + near.hand[0].size == 20 == n_conventional_features("both")
    assert n_conventional_features("arm", centroid_velocity=False) == 4
    # 2-D centroids move towards the image centre with distance: the baseline's weakness
    u_near, u_far = near.arm[:, 4], far.arm[:, 4]          # right hand u
    assert np.all(np.abs(u_far - 159.5) < np.abs(u_near - 159.5))
    # the ellipse axes (pixels) shrink with distance
    assert near.hand[:, 1, 1].mean() > 1.3 * far.hand[:, 1, 1].mean()


def test_skeleton_only_uses_projected_joints():
    rec = make_recording("updown", 8, seed=3, with_depth=False)
    ff = extract_frames(rec, method="conventional")
    assert ff.hand is None and ff.arm.shape == (8, 8)
    u, v = rec.intrinsics.project(rec.skeleton_m[0, 11].astype(float))
    np.testing.assert_allclose(ff.arm[0, 4:6], [u, v], rtol=1e-5)
