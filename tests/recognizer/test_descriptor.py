"""Stage 4: the SURF-like depth-gradient descriptor (jsl.recognizer.descriptor)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from jsl_synth import blob_crop, shaped_hand_crop
from jsl.recognizer import hand_descriptor, hand_orientation_rad
from jsl.recognizer.descriptor import (BOX_VALUES, UP_RAD, cell_histograms, gradient_blocks,
                                       gradient_histograms, hand_box_px, n_descriptor_features,
                                       normalize_hand)


def render_hand(side: int, beta: float, base_mm: float = 1800.0) -> np.ndarray:
    """A 250 mm crop of a hand-like depth shape whose forearm axis points along ``beta``
    (image angle): a tilted palm plus one finger, sampled at ``side`` pixels."""
    c = (side - 1) / 2
    mm = 250.0 / side
    v, u = np.mgrid[0:side, 0:side].astype(float)
    x, y = (u - c) * mm, (v - c) * mm
    a = x * np.cos(beta) + y * np.sin(beta)
    b = -x * np.sin(beta) + y * np.cos(beta)
    palm = (a / 70) ** 2 + (b / 50) ** 2 <= 1
    finger = (a > 40) & (a < 110) & (np.abs(b - 20) < 9)
    d = np.zeros((side, side))
    d[palm] = base_mm + 0.3 * a[palm] + 0.5 * b[palm]
    d[finger] = base_mm - 20 + 0.2 * a[finger]
    return np.round(d).astype(np.uint16)


def rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def test_shape_and_empty_mask():
    d = hand_descriptor(shaped_hand_crop(), UP_RAD)
    assert d.shape == (256,) == (n_descriptor_features(8),) and d.dtype == np.float32
    assert np.isfinite(d).all() and np.abs(d).sum() > 0
    z = hand_descriptor(np.zeros((30, 30), np.uint16), 0.3)
    np.testing.assert_array_equal(z, 0.0)


def test_orientation_is_image_angle_of_elbow_to_hand():
    assert hand_orientation_rad([100, 150], [100, 120]) == pytest.approx(-np.pi / 2)  # up
    assert hand_orientation_rad([100, 150], [130, 150]) == pytest.approx(0.0)        # +u
    np.testing.assert_allclose(hand_orientation_rad(np.array([[0, 0], [0, 0]]),
                                                    np.array([[1, 1], [-1, 0]])),
                               [np.pi / 4, np.pi])


def test_invariant_to_depth_offset():
    crop = shaped_hand_crop()
    d0 = hand_descriptor(crop, UP_RAD + 0.4)
    shifted = crop.astype(np.int32)
    shifted[crop > 0] += 650
    np.testing.assert_array_equal(hand_descriptor(shifted.astype(np.uint16), UP_RAD + 0.4), d0)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_invariant_to_quarter_turns_with_consistent_angle(k):
    crop = shaped_hand_crop()
    ang = UP_RAD + 0.3
    du, dv = np.cos(ang), np.sin(ang)
    for _ in range(k):           # np.rot90 maps an image direction (du, dv) to (dv, -du)
        du, dv = dv, -du
    d0 = hand_descriptor(crop, ang)
    d1 = hand_descriptor(np.ascontiguousarray(np.rot90(crop, k)), float(np.arctan2(dv, du)))
    np.testing.assert_allclose(d1, d0, atol=1e-5 * np.abs(d0).max())
    # and the angle matters: a wrong one gives a different descriptor
    assert rel(hand_descriptor(np.ascontiguousarray(np.rot90(crop, k)), ang), d0) > 0.3


@pytest.mark.parametrize("beta", [0.0, 0.7, 2.0, -2.5])
@pytest.mark.parametrize("side", [24, 36, 60])
def test_invariant_to_rotation_and_scale_up_to_resampling(beta, side):
    """The same hand at any image angle and distance (crop size) gives nearly the same
    vector; a differently shaped hand does not."""
    ref = hand_descriptor(render_hand(36, UP_RAD), UP_RAD)
    d = hand_descriptor(render_hand(side, beta), beta)
    other = hand_descriptor(np.ascontiguousarray(np.rot90(render_hand(36, UP_RAD))), UP_RAD)
    assert np.corrcoef(d, ref)[0, 1] > 0.9
    assert rel(d, ref) < 0.45 < rel(other, ref)


def test_gradient_units_mm_per_patch_pixel():
    """A ramp of 2 mm per crop pixel along +u: crop side 32 -> 32 patch px gives 2 mm per
    patch px; a 64 px crop of the same world window gives 4 mm per patch px."""
    for side, want in ((32, 2.0), (64, 4.0)):
        c = np.arange(side)[None, :].repeat(side, 0)
        crop = (1500 + 2 * c).astype(np.uint16)
        patch, pmask = normalize_hand(crop, UP_RAD, out_size=32)
        b = gradient_blocks(patch, pmask, n_blocks=8)
        inner = b[2:6, 2:6]          # away from the crop border (background outside)
        np.testing.assert_allclose(inner[..., 0], want, rtol=0.02)
        np.testing.assert_allclose(inner[..., 1], 0.0, atol=1e-3)
        np.testing.assert_allclose(inner[..., 2], np.abs(inner[..., 0]), rtol=1e-6)


def test_rotation_direction_forearm_points_up_in_patch():
    """With the forearm along +u (angle 0), +u of the crop becomes 'up' in the patch, so a
    ramp rising along +u becomes a ramp rising towards the top: dy < 0, dx ~ 0."""
    side = 32
    c = np.arange(side)[None, :].repeat(side, 0)
    crop = (1500 + 2 * c).astype(np.uint16)
    patch, pmask = normalize_hand(crop, 0.0, out_size=32)
    b = gradient_blocks(patch, pmask)[2:6, 2:6]
    np.testing.assert_allclose(b[..., 1], -2.0, rtol=0.02)
    np.testing.assert_allclose(b[..., 0], 0.0, atol=1e-3)


def test_block_sums_divided_by_block_size():
    """Eqs. 8-11 by hand on a patch with one step edge."""
    patch = np.zeros((32, 32), np.float32)
    patch[:, 16:] = 8.0
    b = gradient_blocks(patch, None, n_blocks=8)          # blocks are 4 x 4 pixels
    # central difference: columns 15 and 16 each have dx = 4; they fall in block column 3
    # (cols 12-15) and 4 (cols 16-19): sum over the block 4 rows * 4 = 16, over 16 px = 1
    np.testing.assert_allclose(b[:, 3, 0], 1.0)
    np.testing.assert_allclose(b[:, 4, 0], 1.0)
    np.testing.assert_allclose(np.delete(b[..., 0], [3, 4], axis=1), 0.0)
    np.testing.assert_allclose(b[..., 1], 0.0)


def test_background_is_far_threshold_not_body_or_zero():
    """The body behind the hand (masked out) must not change the descriptor."""
    hand = blob_crop(side=36, near_mm=1800, far_mm=2300, radius=9)
    mask = hand == 1800
    d_body = hand_descriptor(hand, UP_RAD, mask=mask)
    no_body = np.where(mask, hand, 0).astype(np.uint16)
    np.testing.assert_array_equal(hand_descriptor(no_body, UP_RAD), d_body)
    # a flat disc gives gradients only at its rim, where they are 0 relative to the far
    # hand depth: a flat hand is all zeros
    np.testing.assert_allclose(d_body, 0.0)


def test_edge_step_puts_the_silhouette_into_the_descriptor():
    """edge_step_mm: a flat hand, all zeros with the paper's rule, gets rim gradients of
    the step's size; hand pixels sit the step below the background."""
    hand = blob_crop(side=36, near_mm=1800, far_mm=2300, radius=9)
    mask = hand == 1800
    patch, pmask = normalize_hand(hand, UP_RAD, mask=mask, edge_step_mm=30.0)
    inner = pmask & (np.abs(patch + 30.0) < 1e-3)
    assert inner.sum() > 0.5 * pmask.sum() and patch[0, 0] == 0
    assert np.all((patch[~pmask] >= -30.0) & (patch[~pmask] <= 0))
    d = hand_descriptor(hand, UP_RAD, mask=mask, edge_step_mm=30.0).reshape(8, 8, 4)
    rim = d[..., 2] + d[..., 3]
    assert rim.max() > 3.0 and rim[0, 0] == 0 and rim[3:5, 3:5].max() < rim.max() / 3
    np.testing.assert_allclose(hand_descriptor(hand, UP_RAD, mask=mask, edge_step_mm=0.0),
                               hand_descriptor(hand, UP_RAD, mask=mask))


def test_patch_smoothing_stays_on_the_hand_and_removes_disparity_steps():
    """sigma_px: a normalised convolution over hand pixels: a flat hand stays exactly
    flat inside (a plain blur would pull it towards the background), the background
    stays 0, and a slope sensed with the noise and the 26 mm steps of a Kinect v1 at 3 m
    loses most of the |gradient| they add while the slope is kept."""
    flat = blob_crop(side=36, near_mm=1800, far_mm=2300, radius=12)
    mask = flat == 1800
    plain, pmask = normalize_hand(flat, UP_RAD, mask=mask, edge_step_mm=30.0)
    smooth, smask = normalize_hand(flat, UP_RAD, mask=mask, edge_step_mm=30.0, sigma_px=1.0)
    np.testing.assert_array_equal(smask, pmask)
    inner = cv2.erode(pmask.astype(np.uint8), np.ones((9, 9), np.uint8)).astype(bool)
    assert inner.sum() > 20
    np.testing.assert_allclose(smooth[inner], -30.0, atol=1e-3)
    assert np.all(smooth[~pmask] == 0) and np.any(plain[~pmask] != 0)

    v, u = np.mgrid[0:36, 0:36]
    ramp = 2.0 * u                                    # 2.25 mm per patch pixel (36 -> 32)
    disc = (u - 17.5) ** 2 + (v - 17.5) ** 2 <= 14 ** 2
    noise = np.random.default_rng(0).normal(0.0, 13.0, ramp.shape)   # sigma_z at 3 m
    sensed = np.where(disc, 1800 + 26 * np.round((ramp + noise) / 26), 0).astype(np.uint16)
    clean = np.where(disc, 1800 + ramp, 0).astype(np.uint16)

    def inner_blocks(crop, sigma_px):
        return hand_descriptor(crop, UP_RAD, mask=disc, sigma_px=sigma_px
                               ).reshape(8, 8, 4)[2:6, 2:6].mean(axis=(0, 1))

    raw, soft = inner_blocks(sensed, 0.0), inner_blocks(sensed, 1.5)
    assert raw[3] > 4.0 and soft[3] < 0.3 * raw[3]          # sum |dy|: noise only
    assert soft[2] < 0.5 * raw[2]                            # sum |dx|
    assert soft[0] == pytest.approx(2.25, rel=0.1)           # the slope is kept
    assert inner_blocks(clean, 1.5)[0] == pytest.approx(2.25, rel=0.05)
    np.testing.assert_array_equal(hand_descriptor(sensed, UP_RAD, mask=disc, sigma_px=0.0),
                                  hand_descriptor(sensed, UP_RAD, mask=disc))


def test_l2_normalisation_option():
    crop = shaped_hand_crop()
    d = hand_descriptor(crop, UP_RAD, normalize="l2")
    assert np.linalg.norm(d) == pytest.approx(1.0, rel=1e-5)
    # contrast invariance: doubling the depth relief does not change the unit vector
    c2 = crop.astype(np.int64)
    ref = c2[crop > 0].max()
    c2[crop > 0] = ref + 2 * (c2[crop > 0] - ref)
    d2 = hand_descriptor(c2.astype(np.uint16), UP_RAD, normalize="l2")
    np.testing.assert_allclose(d2, d, atol=0.02)
    with pytest.raises(ValueError, match="normalize"):
        hand_descriptor(crop, UP_RAD, normalize="l1")


def test_bad_inputs():
    with pytest.raises(ValueError, match="multiple"):
        gradient_blocks(np.zeros((30, 30), np.float32), n_blocks=8)
    with pytest.raises(ValueError, match="finite"):
        hand_descriptor(shaped_hand_crop(), float("nan"))


# --------------------------------------------------------------- oriented-gradient histograms
def test_hog_shape_normalisation_and_empty_mask():
    """The HOG-like descriptor has (n_cells − 1)² blocks of 4 cells x n_bins, each block of
    unit norm at most (L2-Hys), and an empty hand gives zeros like the paper's."""
    d = hand_descriptor(shaped_hand_crop(), UP_RAD, descriptor="hog")
    assert d.shape == (n_descriptor_features(8, "hog", 8),) == (49 * 32,)
    blocks = d.reshape(49, 32)
    norms = np.linalg.norm(blocks, axis=1)
    assert norms.max() <= 1.0 + 1e-5 and norms.max() > 0.9
    z = hand_descriptor(np.zeros((30, 30), np.uint16), 0.3, descriptor="hog")
    np.testing.assert_array_equal(z, 0.0)
    with pytest.raises(ValueError, match="descriptor"):
        hand_descriptor(shaped_hand_crop(), UP_RAD, descriptor="sift")


def test_hog_bins_follow_the_edge_direction():
    """A straight depth step votes into the bin of its gradient direction; turned by 90°
    (same step, other axis) it votes into the bin a quarter turn on; signed bins tell a
    step up from a step down, unsigned ones do not."""
    p = np.zeros((32, 32), np.float32)
    p[:, 16:] = -50.0                             # nearer on the right: gradient along −u
    h = gradient_histograms(p, n_cells=4, n_bins=8).reshape(9, 4, 8).sum(axis=(0, 1))
    assert int(np.argmax(h)) in (3, 4)            # angle π: bins 3-4 of 8 (centres at 22.5°+)
    h90 = gradient_histograms(np.ascontiguousarray(p.T), n_cells=4, n_bins=8
                              ).reshape(9, 4, 8).sum(axis=(0, 1))
    assert int(np.argmax(h90)) in (5, 6)          # angle 3π/2 (−v): a quarter turn on
    flipped = gradient_histograms(-p, n_cells=4, n_bins=8).reshape(9, 4, 8).sum(axis=(0, 1))
    assert int(np.argmax(flipped)) in (7, 0)      # the opposite direction
    unsigned = [gradient_histograms(q, n_cells=4, n_bins=8, signed=False) for q in (p, -p)]
    np.testing.assert_allclose(unsigned[0], unsigned[1], atol=1e-6)


def test_hog_ignores_relief_scale_and_depth_offset():
    """Block normalisation: doubling the hand's relief changes the histograms little (the
    paper's block sums double); adding a constant depth changes nothing."""
    crop = render_hand(40, UP_RAD).astype(np.float64)
    mask = crop > 0
    base = float(crop[mask].max())
    steep = np.where(mask, base + 2.0 * (crop - base), 0).round().astype(np.uint16)
    d = hand_descriptor(crop.astype(np.uint16), UP_RAD, mask=mask, descriptor="hog",
                        edge_step_mm=30.0)
    d2 = hand_descriptor(steep, UP_RAD, mask=mask, descriptor="hog", edge_step_mm=60.0)
    assert rel(d2, d) < 0.05
    b = hand_descriptor(crop.astype(np.uint16), UP_RAD, mask=mask, edge_step_mm=30.0)
    b2 = hand_descriptor(steep, UP_RAD, mask=mask, edge_step_mm=60.0)
    assert rel(b2, b) > 0.5
    shifted = np.where(mask, crop + 300, 0).astype(np.uint16)
    np.testing.assert_array_equal(hand_descriptor(shifted, UP_RAD, mask=mask, descriptor="hog"),
                                  hand_descriptor(crop.astype(np.uint16), UP_RAD, mask=mask,
                                                  descriptor="hog"))


def test_hog_rejects_bad_grids():
    with pytest.raises(ValueError, match="multiple of n_cells"):
        gradient_histograms(np.zeros((30, 30), np.float32), n_cells=8)
    with pytest.raises(ValueError, match="n_bins"):
        gradient_histograms(np.zeros((32, 32), np.float32), n_bins=1)


@pytest.mark.parametrize("signed", [True, False])
def test_cell_histograms_conserve_each_cells_gradient(signed):
    """Every pixel's magnitude lands, split in two, in its own cell's histogram: per cell
    the bins add up to the cell's summed magnitude, also for directions next to the
    wrap-around of the circle (no vote leaks to a neighbouring cell or is lost)."""
    rng = np.random.default_rng(5)
    p = rng.normal(0, 20, (32, 32)).astype(np.float32)
    p[:, :8] = np.arange(32, dtype=np.float32)[:, None] * 3.0   # gradient along +v exactly
    mask = rng.random((32, 32)) > 0.2
    h = cell_histograms(p, mask, n_cells=4, n_bins=9, signed=signed)
    dx = cv2.Sobel(p, cv2.CV_32F, 1, 0, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(p, cv2.CV_32F, 0, 1, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    mag = np.hypot(dx, dy) * mask
    np.testing.assert_allclose(h.sum(axis=2), mag.reshape(4, 8, 4, 8).sum(axis=(1, 3)),
                               rtol=1e-4)
    assert (h >= 0).all()
    ang = np.arctan2(-1.0, 0.0) % (2 * np.pi)      # a patch sloping along −v only
    q = np.repeat(-np.arange(32, dtype=np.float32)[:, None], 32, axis=1)
    k = cell_histograms(q, None, n_cells=4, n_bins=8, signed=True)[1, 1]
    centre = int(ang / (2 * np.pi) * 8)             # 3π/2 sits between bins 5 and 6
    assert set(np.nonzero(k > 1e-6)[0]) == {centre - 1, centre}


# ------------------------------------------------------------------- the hand's box ("hog-box")
def test_hand_box_px_of_a_rectangle():
    """A 20 x 30 pixel rectangle in a 100-pixel window sampled to 32: its box in window
    patch pixels is 20 and 30 crop pixels at 0.32 patch pixels each, where the crop
    pixels' edges fall; turned by 90° with the angle, width and height swap."""
    mask = np.zeros((100, 100), bool)
    mask[10:40, 40:60] = True                       # rows 10..39, columns 40..59
    x0, y0, w, h = hand_box_px(mask, UP_RAD, out_size=32, side_px=100.0)
    to_patch = lambda c: (c - 49.5) * 0.32 + 15.5   # crop pixel -> window patch pixel
    np.testing.assert_allclose((x0, y0, w, h), (to_patch(39.5), to_patch(9.5), 6.4, 9.6),
                               atol=1e-9)
    turned = hand_box_px(mask, 0.0, out_size=32, side_px=100.0)
    np.testing.assert_allclose(turned[2:], (9.6, 6.4), atol=1e-9)
    assert hand_box_px(np.zeros((10, 10), bool), UP_RAD) is None


def test_hog_box_keeps_the_shape_of_a_smaller_hand_and_measures_its_size():
    """The same hand 0.6 times as large: stretched to the patch, its histograms are
    nearly the large hand's (the window descriptor's are not), and the size values, in
    tenths of the 250 mm window, are 0.6 times as large (the depth extent unchanged)."""
    big = render_hand(100, UP_RAD)
    small = np.zeros_like(big)
    s = cv2.resize(big, (60, 60), interpolation=cv2.INTER_NEAREST)
    small[20:80, 20:80] = s
    kw = dict(descriptor="hog-box", n_bins=9, edge_step_mm=30.0)
    d_big, d_small = hand_descriptor(big, UP_RAD, **kw), hand_descriptor(small, UP_RAD, **kw)
    assert d_big.shape == (n_descriptor_features(8, "hog-box", 9),) == (49 * 36 + BOX_VALUES,)
    # (the same window sampled at 60 instead of 100 pixels alone differs by 0.25)
    assert rel(d_small[:-BOX_VALUES], d_big[:-BOX_VALUES]) < 0.35
    window = [hand_descriptor(c, UP_RAD, descriptor="hog", n_bins=9, edge_step_mm=30.0)
              for c in (big, small)]
    assert rel(window[1], window[0]) > 2 * rel(d_small[:-BOX_VALUES], d_big[:-BOX_VALUES])
    # palm 100 mm across, palm + finger 180 mm along the forearm (up), one pixel 2.5 mm
    np.testing.assert_allclose(d_big[-BOX_VALUES:-2], (4.0, 7.2), atol=0.15)
    hand = big > 0
    extent = (float(big[hand].max()) - float(big[hand].min())) / 25.0
    np.testing.assert_allclose(d_big[-2:], (np.sqrt(hand.sum()) / 10.0, extent), rtol=1e-5)
    np.testing.assert_allclose(d_small[-BOX_VALUES:-1], 0.6 * d_big[-BOX_VALUES:-1], rtol=0.05)
    assert d_small[-1] == pytest.approx(d_big[-1])


def test_hog_box_turns_with_the_hand_and_handles_empty_masks():
    """A hand turned in the image, with its orientation, gives nearly the upright hand's
    descriptor (size values included); an empty mask gives zeros; window_mm is the unit."""
    up = hand_descriptor(render_hand(100, UP_RAD), UP_RAD, descriptor="hog-box")
    beta = UP_RAD + 0.7
    turned = hand_descriptor(render_hand(100, beta), beta, descriptor="hog-box")
    assert rel(turned[:-BOX_VALUES], up[:-BOX_VALUES]) < 0.25
    np.testing.assert_allclose(turned[-BOX_VALUES:-1], up[-BOX_VALUES:-1], rtol=0.05)
    np.testing.assert_array_equal(
        hand_descriptor(np.zeros((30, 30), np.uint16), 0.3, descriptor="hog-box"), 0.0)
    half = hand_descriptor(render_hand(100, UP_RAD), UP_RAD, descriptor="hog-box",
                           window_mm=125.0)
    np.testing.assert_allclose(half[-1], 2 * up[-1], rtol=1e-6)


# --------------------------------------------------------- the histograms' fast path, checked
def plain_cell_histograms(p: np.ndarray, mask: np.ndarray | None, n_cells: int, n_bins: int,
                          signed: bool) -> np.ndarray:
    """Reference: cv2.Sobel's central differences, then cell by cell (a Python loop) each
    pixel's two votes, the lower and the upper bin's summed on their own as the fast
    path sums them (so the sums are the same to the last bit)."""
    dx = cv2.Sobel(p, cv2.CV_32F, 1, 0, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(p, cv2.CV_32F, 0, 1, ksize=1, scale=0.5, borderType=cv2.BORDER_REPLICATE)
    mag, ang = cv2.cartToPolar(dx, dy)
    if mask is not None:
        mag = mag * mask
    if not signed:
        ang = np.where(ang >= np.pi, ang - np.float32(np.pi), ang)
    pos = ang * np.float32(n_bins / (2 * np.pi if signed else np.pi)) + np.float32(0.5)
    size = p.shape[0] // n_cells
    out = np.zeros((n_cells, n_cells, n_bins))
    for i in range(n_cells):
        for j in range(n_cells):
            cell = np.s_[i * size:(i + 1) * size, j * size:(j + 1) * size]
            lo = pos[cell].astype(np.intp).ravel()                      # bin lo - 1 .. lo
            w_hi = (pos[cell].ravel() - lo) * mag[cell].ravel()
            w_lo = mag[cell].ravel() - w_hi
            slots = (np.bincount(lo, w_lo, n_bins + 2)
                     + np.bincount(lo + 1, w_hi, n_bins + 2))
            slots[n_bins] += slots[0]
            slots[1] += slots[n_bins + 1]
            out[i, j] = slots[1:n_bins + 1]
    return out


def plain_block_normalised(cells: np.ndarray, clip: float = 0.2) -> np.ndarray:
    """Reference: the 2 x 2 blocks concatenated, L2-Hys normalised one block at a time."""
    n = cells.shape[0]
    rows = []
    for i in range(n - 1):
        for j in range(n - 1):
            b = np.concatenate([cells[i, j], cells[i, j + 1], cells[i + 1, j],
                                cells[i + 1, j + 1]])
            b = b / np.sqrt(np.einsum("i,i->", b, b) + 1e-3)
            b = np.minimum(b, clip)
            rows.append(b / np.sqrt(np.einsum("i,i->", b, b) + 1e-3))
    return np.array(rows, np.float32)


def random_patches(rng: np.random.Generator, k: int, n: int = 32) -> np.ndarray:
    """Patches like the descriptor's: relief where the hand is, exact zeros around it
    (flat background, zero gradients), steps and plateaus."""
    p = np.round(rng.normal(0, 25, (k, n, n))).astype(np.float32)
    p[:, : n // 4] = 0.0
    p[:, :, -n // 5:] = -40.0
    p[rng.random((k, n, n)) < 0.1] = 0.0
    return p


@pytest.mark.parametrize("signed", [True, False])
def test_cell_histograms_fast_path_is_the_plain_per_cell_vote(signed):
    """The vectorised votes (array differences for the gradient, two bincounts over the
    whole patch) are the per-cell reference's bit for bit, with and without a mask."""
    rng = np.random.default_rng(11)
    for p in random_patches(rng, 6):
        for mask in (None, rng.random(p.shape) > 0.3):
            got = cell_histograms(p, mask, n_cells=8, n_bins=9, signed=signed)
            np.testing.assert_array_equal(got, plain_cell_histograms(p, mask, 8, 9, signed))


def test_gradient_histograms_of_a_stack_are_each_patchs():
    """A stack's histograms (one call, as batch extraction takes them) equal the patches'
    one by one and the plain reference's block normalisation, exactly."""
    rng = np.random.default_rng(12)
    stack = random_patches(rng, 7)
    masks = rng.random(stack.shape) > 0.2
    got = gradient_histograms(stack, masks, n_cells=8, n_bins=9)
    assert got.shape == (7, 49, 36) and got.dtype == np.float32
    for k in range(len(stack)):
        one = gradient_histograms(stack[k], masks[k], n_cells=8, n_bins=9)
        np.testing.assert_array_equal(got[k], one)
        cells = plain_cell_histograms(stack[k], masks[k], 8, 9, True)
        np.testing.assert_array_equal(one, plain_block_normalised(cells))


def test_box_patch_is_the_first_step_of_hog_box():
    """hand_descriptor("hog-box") is box_patch's size values and its patch's histograms."""
    from jsl.recognizer.descriptor import box_patch
    crop = shaped_hand_crop(40)
    mask = crop > 0
    full = hand_descriptor(crop, 0.7, mask=mask, descriptor="hog-box", n_bins=9,
                           edge_step_mm=30.0)
    patch, values = box_patch(crop, 0.7, mask=mask, edge_step_mm=30.0)
    np.testing.assert_array_equal(full[-BOX_VALUES:], np.float32(values))
    np.testing.assert_array_equal(full[:-BOX_VALUES],
                                  gradient_histograms(patch, n_cells=8, n_bins=9).ravel())
    assert box_patch(crop, 0.7, mask=np.zeros_like(mask)) is None
