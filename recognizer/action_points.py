"""Action-point detection in whole skeleton recordings (MSRC-12's continuous takes).

An MSRC-12 recording is one take of about ten repetitions of a gesture, each labelled
with an *action point*: the one frame at which a game should react (the arms fully
out, the shot fired). :class:`ActionPointDetector` finds them in the unsegmented take:

1. **Per-frame vectors** of the whole recording: :func:`~jsl.recognizer.skeleton.skeleton_features`
   through the classifier's own :meth:`~jsl.recognizer.skeleton.SkeletonRecognizer.transform`
   (every ``frame_step``-th frame).
2. **Sliding window.** A window of ``window_frames`` vectors centred on every vector
   frame is classified by the :class:`~jsl.recognizer.skeleton.SkeletonRecognizer`
   (the forest on :func:`~jsl.recognizer.skeleton.temporal_pool` of the window), which
   was trained on windows of the same length: centred on the labelled action points
   (one class per gesture) and a **background** class (:data:`BACKGROUND`) of windows
   centred at least ``far_frames`` from every action point (between repetitions, the
   lead-in and the tail). The score of a frame is the highest gesture probability.
3. **Non-maximum suppression**: a frame whose score is at least ``threshold`` and the
   highest within ``nms_frames`` on either side is a detection of its best gesture, at
   that frame: one detection per execution.

Scoring (:func:`match_action_points`, after Fothergill et al., "Instructing people for
training gestural interactive systems", CHI 2012, who published the data): a detection
is correct when its gesture is the labelled one and it lies within ``tolerance_frames``
of a labelled action point not matched yet (one-to-one, nearest first); precision,
recall and F1 over detections and action points.

Departures: the window is centred, so a detection is known ``window_frames / 2``
vector frames after the frame it names (offline scoring of the frame, as the protocol
scores the frame; not a live latency); the body frame, torso length and hip median of
the feature vector are those of the whole recording, not of each window; Fothergill
et al. trained a detector per gesture, here one forest covers all gestures and the
background.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .skeleton import SkeletonRecognizer, skeleton_features

__all__ = ["BACKGROUND", "ActionPoint", "ActionPointDetector", "DetectorConfig",
           "match_action_points", "training_windows", "window_starts"]

#: Label of the no-gesture class of the window classifier.
BACKGROUND = "_background"


@dataclass(frozen=True)
class DetectorConfig:
    """Settings of :class:`ActionPointDetector`; lengths in recording frames.

    Attributes
    ----------
    window_frames : int
        Length of the classified window (recording frames; the classifier sees
        ``window_frames // frame_step`` vectors).
    far_frames : int
        Background training windows are centred at least this far from every action point.
    threshold : float
        Lowest gesture probability that can be a detection.
    nms_frames : int
        A detection is the highest score within this many frames on either side.
    """

    window_frames: int = 60
    far_frames: int = 24
    threshold: float = 0.5
    nms_frames: int = 20

    def __post_init__(self) -> None:
        for name in ("window_frames", "far_frames", "nms_frames"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f"threshold must be within [0, 1], got {self.threshold}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class ActionPoint:
    """One detection: ``frame`` in the recording, its gesture and probability."""

    gesture: str
    frame: int
    score: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def window_starts(n_vectors: int, centres: Sequence[int], length: int) -> NDArray[np.intp]:
    """Start index of a ``length``-vector window centred on each centre, kept inside
    ``0 .. n_vectors`` (shorter recordings: 0)."""
    c = np.asarray(centres, dtype=np.intp)
    return np.clip(c - length // 2, 0, max(n_vectors - length, 0))


def training_windows(features: NDArray[np.floating], action_vectors: Sequence[int],
                     gesture: str, *, length: int, far: int, jitter: int = 1,
                     n_background: int = 8, rng: np.random.Generator,
                     ) -> tuple[list[NDArray[np.float64]], list[str]]:
    """Training windows of one recording's vectors ``features`` (T, D).

    For each action point (vector index): windows centred on it and ``jitter`` vectors
    either side, labelled ``gesture``; up to ``n_background`` windows centred at least
    ``far`` vectors from every action point (drawn with ``rng``), labelled
    :data:`BACKGROUND`. Lengths in vectors.
    """
    f = np.asarray(features, dtype=np.float64)
    n = len(f)
    aps = np.asarray(sorted(int(a) for a in action_vectors), dtype=np.intp)
    windows, labels = [], []
    for a in aps:
        for c in window_starts(n, [a + d for d in range(-jitter, jitter + 1)], length):
            windows.append(f[c:c + length])
            labels.append(gesture)
    if n_background:
        centres = np.arange(n)
        if aps.size:
            gap = np.abs(centres[:, None] - aps[None, :]).min(axis=1)
            centres = centres[gap >= far]
        if centres.size:
            pick = rng.choice(centres, size=min(n_background, centres.size), replace=False)
            for c in window_starts(n, np.sort(pick), length):
                windows.append(f[c:c + length])
                labels.append(BACKGROUND)
    return windows, labels


class ActionPointDetector:
    """Finds action points in a whole recording with a window classifier (module docstring).

    Parameters
    ----------
    classifier : SkeletonRecognizer
        Fitted on windows of ``config.window_frames`` recording frames
        (:func:`training_windows`), with a :data:`BACKGROUND` class.
    config : DetectorConfig, optional
    """

    def __init__(self, classifier: SkeletonRecognizer, config: DetectorConfig | None = None):
        if not hasattr(classifier, "classifier_"):
            raise ValueError("ActionPointDetector needs a fitted SkeletonRecognizer")
        if BACKGROUND not in list(classifier.classes_):
            raise ValueError(f"the classifier has no {BACKGROUND!r} class: train it with "
                             "background windows (training_windows)")
        self.classifier = classifier
        self.config = config if config is not None else DetectorConfig()
        self.step = int(classifier.frame_step)
        self.length = max(1, self.config.window_frames // self.step)

    def vectors(self, skeleton_m: NDArray[np.floating], fps: float,
                source: str = "<skeleton>") -> NDArray[np.float64]:
        """The classifier's per-frame vectors of a whole recording (every ``frame_step``-th)."""
        return skeleton_features(skeleton_m, fps, self.classifier.feature_config(), source=source)

    def scores(self, features: NDArray[np.floating]) -> NDArray[np.float64]:
        """Class probabilities of the window centred on every vector: (T, n_classes)."""
        f = np.asarray(features, dtype=np.float64)
        starts = window_starts(len(f), np.arange(len(f)), self.length)
        logp = self.classifier.predict_log_proba([f[s:s + self.length] for s in starts])
        return np.exp(logp)

    def detect_vectors(self, features: NDArray[np.floating]) -> list[ActionPoint]:
        """Detections in a recording's vectors; frames are recording frames."""
        cfg = self.config
        prob = self.scores(features)
        classes = np.asarray(self.classifier.classes_)
        gesture = classes != BACKGROUND
        p = prob[:, gesture]
        best = p.max(axis=1)
        label = classes[gesture][p.argmax(axis=1)]
        r = max(1, cfg.nms_frames // self.step)
        out = []
        for t in np.flatnonzero(best >= cfg.threshold):
            lo, hi = max(0, t - r), min(len(best), t + r + 1)
            window = best[lo:hi]
            # the first of equal maxima wins, so a plateau gives one detection
            if best[t] == window.max() and t - lo == int(np.argmax(window)):
                out.append(ActionPoint(str(label[t]), int(t * self.step), float(best[t])))
        return out

    def detect(self, skeleton_m: NDArray[np.floating], fps: float,
               source: str = "<skeleton>") -> list[ActionPoint]:
        """Detections in a whole recording's skeleton (T, 20, 3)."""
        return self.detect_vectors(self.vectors(skeleton_m, fps, source))


def match_action_points(truth: Sequence[tuple[str, int]], detections: Sequence[ActionPoint],
                        tolerance_frames: int) -> list[tuple[int, int]]:
    """One-to-one matches ``(truth index, detection index)``: same gesture and
    ``|frame difference| <= tolerance_frames``, the nearest pairs first."""
    pairs = sorted((abs(d.frame - f), i, j) for i, (g, f) in enumerate(truth)
                   for j, d in enumerate(detections)
                   if d.gesture == g and abs(d.frame - f) <= tolerance_frames)
    used_t, used_d, out = set(), set(), []
    for _, i, j in pairs:
        if i not in used_t and j not in used_d:
            used_t.add(i)
            used_d.add(j)
            out.append((i, j))
    return sorted(out)
