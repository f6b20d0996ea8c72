"""Stage 1: distance-scaled hand crop (jsl.recognizer.crop)."""

from __future__ import annotations

import numpy as np
import pytest

from jsl_synth import FX, INTR
from jsl.recognizer import Intrinsics, crop_hand, hand_window
from jsl.recognizer.crop import HAND_SIZE_MM


def index_image(intr: Intrinsics = INTR) -> np.ndarray:
    """uint32 image whose value encodes the pixel: 1000 * row + col + 1 (never 0)."""
    r, c = np.mgrid[0:intr.height, 0:intr.width]
    return (r * 1000 + c + 1).astype(np.uint32)


def test_side_follows_paper_equation_from_fx():
    g = hand_window([0.0, 0.0, 2.0], INTR)
    assert g.mm_per_px == pytest.approx(2000.0 / FX)
    assert g.side_exact_px == pytest.approx(250.0 * FX / 2000.0)
    assert g.side_px == round(250.0 * FX / 2000.0) == 36
    # the paper's constant x_world = 0.00354 z is z / f with f = 282.5 px
    paper_intr = Intrinsics(320, 240, 282.5, 282.5, 159.5, 119.5)
    g2 = hand_window([0.0, 0.0, 2.0], paper_intr)
    assert g2.mm_per_px / 2000.0 == pytest.approx(0.00354, rel=1e-3)


@pytest.mark.parametrize("z_m", [0.8, 1.5, 2.0, 2.5, 3.0, 4.0])
def test_window_covers_250_mm_at_every_distance(z_m):
    g = hand_window([0.1, -0.05, z_m], INTR)
    assert g.side_px * g.mm_per_px == pytest.approx(HAND_SIZE_MM, abs=g.mm_per_px / 2 + 1e-9)


def test_window_is_centred_on_projected_joint():
    joint = np.array([0.21, 0.13, 2.3])
    u, v = INTR.project(joint)
    g = hand_window(joint, INTR)
    assert g.center_px == pytest.approx((u, v))
    cu, cv = g.center_in_crop_px
    # the crop centre (k - 1) / 2 is within half a pixel of the joint
    assert abs(cu - (g.side_px - 1) / 2) <= 0.5 + 1e-9
    assert abs(cv - (g.side_px - 1) / 2) <= 0.5 + 1e-9
    img = index_image()
    crop = crop_hand(img, joint, INTR)
    assert crop.depth_mm.shape == (g.side_px, g.side_px)
    r, c = int(round(v)), int(round(u))
    rr, cc = r - g.row0, c - g.col0
    assert crop.depth_mm[rr, cc] == img[r, c]


def test_mirrored_convention_right_hand_right_of_centre():
    """Subject's right hand has x > 0 and lands at u > cx (SDK mirrored depth image)."""
    g = hand_window([0.3, 0.0, 2.0], INTR)
    assert g.center_px[0] > INTR.cx
    g_up = hand_window([0.0, 0.3, 2.0], INTR)
    assert g_up.center_px[1] < INTR.cy   # +y up means smaller row


def test_padding_outside_image_is_no_reading():
    img = np.full((INTR.height, INTR.width), 1500, np.uint16)
    mask = np.ones_like(img, bool)
    # a joint projecting onto the top-left pixel: 3/4 of the window lies outside
    z = 2.0
    joint = [(0 - INTR.cx) * z / FX, (INTR.cy - 0) * z / FX, z]
    crop = crop_hand(img, joint, INTR, user_mask=mask)
    k = crop.geometry.side_px
    assert crop.depth_mm.shape == (k, k) and crop.user_mask.shape == (k, k)
    assert crop.geometry.row0 < 0 and crop.geometry.col0 < 0
    inside = crop.depth_mm > 0
    assert inside.sum() == (k - (k - 1) // 2) ** 2
    assert (crop.depth_mm[~inside] == 0).all() and not crop.user_mask[~inside].any()


@pytest.mark.parametrize("joint, state", [
    ([0.0, 0.0, -1.0], 2),          # behind the camera
    ([0.0, 0.0, 0.0], 2),           # SDK "no data"
    ([np.nan, 0.0, 2.0], 2),        # not finite
    ([0.1, 0.1, 2.0], 0),           # not tracked
    ([5.0, 0.0, 2.0], 2),           # projects far outside the image
])
def test_unusable_hand_gives_none(joint, state):
    img = np.full((INTR.height, INTR.width), 1500, np.uint16)
    assert hand_window(joint, INTR, tracking_state=state) is None
    assert crop_hand(img, joint, INTR, tracking_state=state) is None


def test_outside_image_allowed_when_asked():
    g = hand_window([5.0, 0.0, 2.0], INTR, require_center_inside=False)
    assert g is not None
    crop = crop_hand(np.ones((240, 320), np.uint16), [5.0, 0.0, 2.0], INTR,
                     require_center_inside=False)
    assert (crop.depth_mm == 0).all()


def test_inferred_joint_is_cropped():
    assert hand_window([0.0, 0.0, 2.0], INTR, tracking_state=1) is not None


def test_bad_depth_shape_raises():
    with pytest.raises(ValueError, match="shape"):
        crop_hand(np.zeros((10, 10), np.uint16), [0, 0, 2.0], INTR)
