"""Training recordings seen from farther away (jsl.recognizer.augment)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from jsl_synth import make_recording
from jsl.core.recording import JOINTS
from jsl.recognizer.augment import farther


def test_farther_moves_the_pixel_grid_and_keeps_the_depths():
    """At 1.5 times the distance the frame is 1.5 times smaller, a joint projects with the
    new intrinsics to the pixel that holds what it held before, and the user covers about
    1 / 1.5² of the pixels."""
    rec = make_recording("circle", 6, seed=1)
    far = farther(rec, 1.5)
    n, h, w = rec.depth_mm.shape
    assert far.depth_mm.shape == (n, round(h / 1.5), round(w / 1.5))
    assert far.user_mask.shape == far.depth_mm.shape and far.user_mask.dtype == bool
    assert (far.intrinsics.width, far.intrinsics.height) == far.depth_mm.shape[:0:-1]
    np.testing.assert_array_equal(far.skeleton_m, rec.skeleton_m)
    ratio = far.user_mask.sum() / rec.user_mask.sum()
    assert abs(ratio * 1.5 ** 2 - 1) < 0.1
    hand = rec.skeleton_m[:, JOINTS.index("HAND_RIGHT")].astype(np.float64)
    before = np.rint(rec.intrinsics.project(hand)).astype(int)
    after = np.rint(far.intrinsics.project(hand)).astype(int)
    np.testing.assert_allclose(after, (before + 0.5) / 1.5 - 0.5, atol=1.0)
    for t in range(n):
        (u0, v0), (u1, v1) = before[t], after[t]
        assert rec.user_mask[t, v0, u0] and far.user_mask[t, v1, u1]
        assert abs(int(far.depth_mm[t, v1, u1]) - int(rec.depth_mm[t, v0, u0])) < 30
    np.testing.assert_array_equal(farther(rec, 1.0).depth_mm, rec.depth_mm)
    with pytest.raises(ValueError, match="at least 1"):
        farther(rec, 0.5)
    with pytest.raises(ValueError, match="needs depth"):
        farther(make_recording("circle", 4, with_depth=False), 1.5)
    unmasked = farther(dataclasses.replace(rec, user_mask=None), 1.5)
    assert unmasked.user_mask is None
    np.testing.assert_array_equal(unmasked.depth_mm, far.depth_mm)
