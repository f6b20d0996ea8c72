"""The per-frame hand path's fast steps (jsl.recognizer.hand), checked against plain ones."""

from __future__ import annotations

import cv2
import numpy as np

from jsl_synth import make_recording
import jsl.recognizer.features as features
from jsl.recognizer.config import PROPOSED_FEATURES
from jsl.recognizer.hand import mask_moments


def test_mask_moments_are_opencvs_binary_moments_bit_for_bit():
    """On random blobs, speckle, lines and tiny masks: the same m00, m10, m01 and central
    second moments as cv2.moments(binaryImage=True)."""
    rng = np.random.default_rng(31)
    masks = [np.zeros((9, 9), bool), np.eye(12, dtype=bool), np.ones((1, 5), bool)]
    for _ in range(300):
        side = rng.integers(8, 70)
        field = cv2.GaussianBlur(rng.random((side, side)), (0, 0), rng.uniform(0.5, 4))
        masks.append(field > np.quantile(field, rng.uniform(0.3, 0.97)))
    for mask in masks:
        m = cv2.moments(mask.view(np.uint8), binaryImage=True)
        assert mask_moments(mask) == (m["m00"], m["m10"], m["m01"], m["mu20"], m["mu11"],
                                      m["mu02"])


def test_batched_box_histograms_equal_the_per_hand_descriptor(monkeypatch):
    """Batch extraction takes the "hog-box" histograms of several frames' patches in one
    call; the features are those of hand_frame computing each hand's descriptor alone."""
    rec = make_recording("circle", 11, seed=4, hand_shape="bar")
    batched = features.extract_frames(rec, PROPOSED_FEATURES)
    assert batched.hand_valid.any()
    per_hand = features.hand_frame

    def alone(*args, **kwargs):
        kwargs.pop("patches_out")
        kwargs.pop("patched_out")
        return per_hand(*args, **kwargs)

    monkeypatch.setattr(features, "hand_frame", alone)
    single = features.extract_frames(rec, PROPOSED_FEATURES)
    np.testing.assert_array_equal(batched.hand, single.hand)
    np.testing.assert_array_equal(batched.arm, single.arm)
    np.testing.assert_array_equal(batched.hand_valid, single.hand_valid)
