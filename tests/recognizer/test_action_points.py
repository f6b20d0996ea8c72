"""Action-point detection over whole recordings: windows, detections, the matching rule."""

from __future__ import annotations

import numpy as np
import pytest

from jsl.core.recording import JOINT_INDEX
from jsl.recognizer.action_points import (BACKGROUND, ActionPoint, ActionPointDetector,
                                          DetectorConfig, match_action_points,
                                          training_windows, window_starts)
from jsl.recognizer.skeleton import SkeletonRecognizer, skeleton_features

J = JOINT_INDEX
#: A standing person facing the sensor, metres (+x the person's right, +y up).
STAND = {
    "HIP_CENTER": (0, 0.95, 2), "SPINE": (0, 1.15, 2), "SHOULDER_CENTER": (0, 1.45, 2),
    "HEAD": (0, 1.65, 2), "SHOULDER_LEFT": (-0.18, 1.42, 2), "ELBOW_LEFT": (-0.2, 1.15, 2),
    "WRIST_LEFT": (-0.21, 0.92, 2), "HAND_LEFT": (-0.21, 0.85, 2),
    "SHOULDER_RIGHT": (0.18, 1.42, 2), "ELBOW_RIGHT": (0.2, 1.15, 2),
    "WRIST_RIGHT": (0.21, 0.92, 2), "HAND_RIGHT": (0.21, 0.85, 2),
    "HIP_LEFT": (-0.1, 0.9, 2), "KNEE_LEFT": (-0.1, 0.5, 2), "ANKLE_LEFT": (-0.1, 0.08, 2),
    "FOOT_LEFT": (-0.1, 0.03, 1.92), "HIP_RIGHT": (0.1, 0.9, 2), "KNEE_RIGHT": (0.1, 0.5, 2),
    "ANKLE_RIGHT": (0.1, 0.08, 2), "FOOT_RIGHT": (0.1, 0.03, 1.92),
}
BASE = np.array([STAND[n] for n in J], dtype=np.float64)
ARMS = {"right": ("ELBOW_RIGHT", "WRIST_RIGHT", "HAND_RIGHT"),
        "left": ("ELBOW_LEFT", "WRIST_LEFT", "HAND_LEFT")}


def take(gesture: str, rng: np.random.Generator, reps: int = 6):
    """A continuous take: rest, then ``reps`` times (raise one hand and lower it, 40
    frames, action point at the top), with rests of 15-40 frames between; noise 5 mm."""
    frames, aps = [np.repeat(BASE[None], int(rng.integers(20, 40)), 0)], []
    n = sum(len(f) for f in frames)
    for _ in range(reps):
        up = np.sin(np.linspace(0, np.pi, 40))
        g = np.repeat(BASE[None], 40, 0)
        for name, lift in zip(ARMS[gesture], (0.4, 0.8, 0.85)):
            g[:, J[name], 1] += lift * up
        aps.append(n + 20)
        rest = np.repeat(BASE[None], int(rng.integers(15, 40)), 0)
        frames += [g, rest]
        n += len(g) + len(rest)
    sk = np.concatenate(frames) + rng.normal(0, 0.005, (n, 20, 3))
    return sk, aps


@pytest.fixture(scope="module")
def detector():
    rng = np.random.default_rng(0)
    est = SkeletonRecognizer(n_trees=30, random_state=0)
    cfg = DetectorConfig(window_frames=40, far_frames=16, threshold=0.5, nms_frames=20)
    X, y = [], []
    for gesture in ("left", "right"):
        for _ in range(2):
            sk, aps = take(gesture, rng)
            feats = skeleton_features(sk, 30.0, est.feature_config())
            w, lb = training_windows(feats, [a // est.frame_step for a in aps], gesture,
                                     length=cfg.window_frames // est.frame_step,
                                     far=cfg.far_frames // est.frame_step, rng=rng)
            X += w
            y += lb
    est.fit(X, y)
    return ActionPointDetector(est, cfg)


def test_window_starts_stay_inside():
    assert window_starts(10, [0, 5, 9], 4).tolist() == [0, 3, 6]
    assert window_starts(3, [1], 8).tolist() == [0]


def test_training_windows_label_action_points_and_background():
    rng = np.random.default_rng(1)
    f = np.arange(100, dtype=float)[:, None].repeat(3, 1)
    w, lb = training_windows(f, [30, 70], "g", length=10, far=15, jitter=1, n_background=4,
                             rng=rng)
    assert lb.count("g") == 6 and lb.count(BACKGROUND) == 4
    assert all(x.shape == (10, 3) for x in w)
    centres = [x[5, 0] for x, label in zip(w, lb) if label == "g"]
    assert sorted(centres) == [29, 30, 31, 69, 70, 71]
    for x, label in zip(w, lb):
        if label == BACKGROUND:             # centred at least 15 from both action points
            assert min(abs(x[5, 0] - 30), abs(x[5, 0] - 70)) >= 15


def test_detects_each_execution_once_near_its_action_point(detector):
    sk, aps = take("right", np.random.default_rng(7))
    found = detector.detect(sk, 30.0)
    assert [d.gesture for d in found] == ["right"] * len(aps)
    assert all(abs(d.frame - a) <= 6 for d, a in zip(found, aps))
    truth = [("right", a) for a in aps]
    assert len(match_action_points(truth, found, 10)) == len(aps)


def test_rest_only_gives_no_detection(detector):
    rng = np.random.default_rng(3)
    sk = np.repeat(BASE[None], 200, 0) + rng.normal(0, 0.005, (200, 20, 3))
    assert detector.detect(sk, 30.0) == []


def test_detector_needs_a_background_class():
    rng = np.random.default_rng(0)
    est = SkeletonRecognizer(n_trees=5).fit([rng.normal(size=(20, 103)) for _ in range(4)],
                                            ["a", "b", "a", "b"])
    with pytest.raises(ValueError, match="_background"):
        ActionPointDetector(est)


def test_matching_is_one_to_one_within_tolerance_and_needs_the_gesture():
    truth = [("g", 100), ("g", 200)]
    dets = [ActionPoint("g", 104, 0.9), ActionPoint("g", 106, 0.8), ActionPoint("h", 200, 0.9),
            ActionPoint("g", 215, 0.9)]
    assert match_action_points(truth, dets, 10) == [(0, 0)]
    assert match_action_points(truth, dets, 15) == [(0, 0), (1, 3)]
