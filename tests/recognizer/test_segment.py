"""Stage 2: Otsu segmentation on depth (jsl.recognizer.segment)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from jsl_synth import blob_crop
from jsl.recognizer import otsu_threshold_mm, segment_hand
from jsl.recognizer.segment import nearest_component


def brute_force_otsu(values: np.ndarray) -> float:
    """Reference: try every split between distinct values, maximise w0 w1 (mu0 - mu1)^2."""
    v = np.sort(values.astype(np.float64))
    best, best_t = -1.0, None
    for t in np.unique(v)[:-1]:
        a, b = v[v <= t], v[v > t]
        s = a.size * b.size * (a.mean() - b.mean()) ** 2
        if s > best + 1e-9:
            best, best_t = s, t
    return best_t


def test_near_blob_on_far_background():
    crop = blob_crop(side=36, near_mm=1800, far_mm=2300, radius=9)
    mask = segment_hand(crop)
    assert mask.shape == crop.shape and mask.dtype == bool
    np.testing.assert_array_equal(mask, crop == 1800)


def test_three_layers_keeps_only_nearest_class():
    crop = blob_crop(side=40, near_mm=1500, far_mm=2500, radius=12)
    crop[:5] = 3000                     # a head/wall stripe even farther away
    crop[:, :3] = 0                     # no reading
    mask = segment_hand(crop)
    assert mask.any()
    assert (crop[mask] == 1500).all()
    assert not mask[:, :3].any()


def test_threshold_matches_brute_force():
    rs = np.random.RandomState(3)       # fixed seed: random depth clusters
    for _ in range(5):
        vals = np.concatenate([rs.normal(1700, 25, 300), rs.normal(2200, 60, 500),
                               rs.normal(2600, 40, 100)]).round().astype(np.uint16)
        t = otsu_threshold_mm(vals)
        ref = brute_force_otsu(vals)
        # same partition of the data
        np.testing.assert_array_equal(vals <= t, vals <= ref)


def test_full_millimetre_resolution():
    """Two classes 3 mm apart inside a 2.5 m range are still separated (no 8-bit rescale)."""
    crop = np.full((20, 20), 1003, np.uint16)
    crop[5:15, 5:15] = 1000
    crop[0, 0] = 3500                   # one far outlier stretches the range
    mask = segment_hand(crop)
    # Otsu puts the outlier alone only if it dominates; here the 1000/1003 split is not
    # forced, but the near class must never contain a farther pixel than a non-mask one
    assert crop[mask].max() < crop[~mask & (crop > 0)].min()
    t = otsu_threshold_mm(np.array([1000] * 50 + [1003] * 50, np.uint16))
    assert 1000 <= t < 1003


def test_all_invalid_gives_all_false():
    mask = segment_hand(np.zeros((30, 30), np.uint16))
    assert mask.shape == (30, 30) and not mask.any()
    assert otsu_threshold_mm(np.array([], np.uint16)) is None


def test_single_depth_keeps_all_valid_pixels():
    crop = np.full((10, 10), 1800, np.uint16)
    crop[0] = 0
    mask = segment_hand(crop)
    np.testing.assert_array_equal(mask, crop > 0)


def test_user_mask_restricts_histogram_and_mask():
    crop = blob_crop(side=36, near_mm=1800, far_mm=2300, radius=9)
    crop[:4, :4] = 1000                 # something near the sensor that is not the user
    user = np.ones_like(crop, bool)
    user[:4, :4] = False
    np.testing.assert_array_equal(segment_hand(crop, user_mask=user), crop == 1800)
    assert segment_hand(crop)[:4, :4].all()   # without the user mask it wins


def test_invariant_to_depth_offset():
    crop = blob_crop(near_mm=1800, far_mm=2300)
    np.testing.assert_array_equal(segment_hand(crop), segment_hand(crop + 700))


def test_max_behind_joint_drops_far_pixels():
    crop = np.full((20, 20), 1800, np.uint16)
    crop[:, 10:] = 1850                 # the near class by Otsu is 1800 only
    crop[:2] = 2400
    m = segment_hand(crop, joint_depth_mm=1800, max_behind_joint_mm=30, min_gap_mm=100)
    # min_gap keeps 1800 and 1850 together; the margin then drops 1850 and the far row
    np.testing.assert_array_equal(m, crop == 1800)
    with pytest.raises(ValueError, match="joint_depth_mm"):
        segment_hand(crop, max_behind_joint_mm=30)


def test_min_gap_keeps_a_single_object_whole():
    """A hand alone in the crop (a 60 mm depth ramp, no body behind it)."""
    r, c = np.mgrid[0:30, 0:30]
    crop = (1800 + 2 * c).astype(np.uint16)
    assert not segment_hand(crop).all()                  # the paper's rule halves it
    assert segment_hand(crop, min_gap_mm=80).all()        # the departure keeps it


def test_gate_removes_far_outliers_before_otsu():
    """A few flying pixels far behind would make Otsu keep the hand and the body."""
    crop = blob_crop(side=36, near_mm=1900, far_mm=2050, radius=9)
    crop[0, :4] = 3450                  # four outliers at the wall depth
    paper = segment_hand(crop)
    assert (paper & (crop == 2050)).any()                 # the body is kept
    gated = segment_hand(crop, joint_depth_mm=1900, gate_behind_joint_mm=400)
    np.testing.assert_array_equal(gated, crop == 1900)
    with pytest.raises(ValueError, match="joint_depth_mm"):
        segment_hand(crop, gate_behind_joint_mm=400)


def test_nearest_component_keeps_the_hand_at_the_keypoint():
    """Two hands one above the other (tanabata) and a speck: only the hand under the
    keypoint stays; a speck next to the keypoint does not win over a hand."""
    mask = np.zeros((40, 40), bool)
    mask[2:14, 10:30] = True            # the other hand, above
    mask[20:36, 12:28] = True           # this hand
    mask[17, 20] = True                 # a speck between them, nearest to the keypoint
    kept = nearest_component(mask, (20.0, 18.0))
    np.testing.assert_array_equal(kept[20:36, 12:28], True)
    assert kept.sum() == 16 * 16
    upper = nearest_component(mask, (20.0, 5.0))
    assert upper.sum() == 12 * 20 and upper[2, 10]
    single = np.zeros((8, 8), bool)
    single[2:5, 2:5] = True
    assert nearest_component(single, (7.0, 7.0)) is single


# ------------------------------------------------------------ the fast paths, checked exactly
def plain_otsu_threshold_mm(values: np.ndarray) -> float:
    """Reference: Otsu over millimetre bins in floating point, as the textbook writes it
    (float histogram, float cumulative sums, the variance guarded where a class is empty)."""
    lo = int(values.min())
    hist = np.bincount(values.astype(np.intp) - lo).astype(np.float64)
    if hist.size == 1:
        return float(lo)
    n = hist.sum()
    omega = np.cumsum(hist) / n
    mu = np.cumsum(hist * np.arange(hist.size)) / n
    omega, mu_t, mu = omega[:-1], mu[-1], mu[:-1]
    between = omega * (1.0 - omega)
    sigma = np.divide((mu_t * omega - mu) ** 2, between, out=np.full_like(between, -1.0),
                      where=between > 0)
    return float(lo + int(np.argmax(sigma)))


def test_otsu_integer_sums_are_the_float_formula_exactly():
    """The 16-bit path (one bincount, integer cumulative sums) gives the float formula's
    threshold on every draw, ties (equal maxima, empty gaps, two values) included; so
    does the general path (any integer dtype)."""
    rng = np.random.default_rng(21)
    draws = [np.array([1000, 1010] * 7, np.uint16), np.array([1500] * 3 + [1501], np.uint16)]
    for _ in range(300):
        k = rng.integers(1, 4)
        centres = rng.integers(500, 4000, k)
        vals = np.concatenate([rng.normal(c, rng.uniform(1, 60), rng.integers(1, 400))
                               for c in centres])
        step = rng.choice([1, 7, 12])                   # disparity-like quantisation
        draws.append((np.round(np.clip(vals, 1, 8000) / step) * step).astype(np.uint16))
    for v in draws:
        ref = plain_otsu_threshold_mm(v)
        assert otsu_threshold_mm(v) == ref
        assert otsu_threshold_mm(v.astype(np.int32)) == ref


def test_integer_depth_comparisons_are_the_float_ones():
    """The gates compare 16-bit depths with floor(limit) as integers: the same pixels as
    comparing with the float limit, fractional, negative, past 65535 or NaN."""
    from jsl.recognizer.segment import at_most
    rng = np.random.default_rng(22)
    crop = rng.integers(0, 65536, (30, 30)).astype(np.uint16)
    crop[0, :3] = (0, 65535, 1234)
    for limit in [1234.0, 1234.5, 1233.999, -0.5, -3.0, 0.0, 65534.5, 65535.0, 7e5,
                  float("nan"), float("inf"), *rng.uniform(-10, 70000, 50)]:
        np.testing.assert_array_equal(at_most(crop, limit), crop <= limit)


def test_nearest_component_matches_the_labelled_reference():
    """The BBDT labelling with areas from a bincount picks the component OpenCV's default
    labelling with statistics picks, on random speckled masks and keypoints."""
    rng = np.random.default_rng(23)

    def reference(mask, point, min_fraction=0.1):
        n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.view(np.uint8),
                                                               connectivity=8)
        if n <= 2:
            return mask
        area = stats[:, cv2.CC_STAT_AREA].copy()
        area[0] = 0
        candidate = area >= min_fraction * area.max()
        r, c = int(np.rint(point[1])), int(np.rint(point[0]))
        if 0 <= r < mask.shape[0] and 0 <= c < mask.shape[1] and candidate[labels[r, c]]:
            return labels == labels[r, c]
        rows, cols = np.nonzero(candidate[labels])
        i = int(np.argmin((cols - point[0]) ** 2 + (rows - point[1]) ** 2))
        return labels == labels[rows[i], cols[i]]

    for _ in range(200):
        mask = cv2.GaussianBlur(rng.random((40, 40)), (0, 0), 2.0) > rng.uniform(0.45, 0.55)
        point = tuple(rng.uniform(-5, 45, 2))
        np.testing.assert_array_equal(nearest_component(mask, point), reference(mask, point))
