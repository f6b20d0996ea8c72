"""Body-normalised skeleton features and classifiers for whole-body gestures (skeleton only).

The paper's features (§III-B arm angles, §III-C hand descriptor) describe the two arms
of a signer seen in depth. Whole-body gestures (bow, duck, kick; MSRC-12) and skeleton-
only recordings need the whole skeleton instead, made independent of where the person
stands, how they face the sensor and how tall they are. This stage replaces §III-B/C
with such a per-frame vector. Two classifiers read it (:class:`SkeletonRecognizer`):

- ``"forest"`` (default): the sequence is summarised by :func:`temporal_pool` (the mean
  vector in each of ``n_segments`` equal stretches of time, and the standard deviation
  over the whole sequence) and classified by extremely randomised trees
  (``sklearn.ensemble.ExtraTreesClassifier``, each split drawing from 10 % of the pooled
  values), after Deboeverie et al. (2016), whose
  random forest is the MSRC-12 anchor. A fitted forest is saved as plain arrays
  (:class:`~jsl.recognizer.forest.ArrayForest`, :mod:`jsl.recognizer.model_io`).
- ``"hmm"``: the paper's §III-D, one left-right GMM-HMM per class
  (:class:`~jsl.recognizer.hmm.HmmSignClassifier`) on the per-frame vectors.

Per-frame vector (:func:`skeleton_features`, ``D = 3·(J + R + B + V) + A + 3`` with the
defaults ``J = 12`` posture joints, ``R = 5`` joint pairs, ``B = 10`` bones, ``V = 5``
velocity joints and ``A = 4`` angles: 103 values):

1. *Body frame*, one per recording: origin HIP_CENTER of each frame; axes ``right``
   (the median over the recording of SHOULDER_LEFT→SHOULDER_RIGHT plus
   HIP_LEFT→HIP_RIGHT, made horizontal), ``up`` (the sensor's +y) and
   ``forward = up × right`` (towards the sensor for a person facing it). One rotation
   about the vertical for the whole recording keeps a bow or a turn visible.
2. *Scale*: positions are divided by the torso length (median over the recording of
   |SHOULDER_CENTER − HIP_CENTER|), so tall and short people give the same numbers.
3. *Posture*: the posture joints relative to the hip centre, in torso lengths.
4. *Relations*: differences of joint pairs (hands relative to the head and to each
   other, elbows relative to the shoulders), in the same units.
5. *Bone directions*: unit vectors along the upper arms, forearms, torso, neck, thighs
   and shins (no lengths: free of the person's proportions).
6. *Angles*: the elbow and knee angles in radians (pi = straight).
7. *Displacement*: the hip centre relative to its median over the recording (a duck
   moves it down, a kick a little sideways).
8. *Velocity*: central differences of the velocity joints' body-frame positions (hip-
   relative), in torso lengths per second.

*Handedness* (:func:`canonical_skeleton`, optional, at recognition time only): with
``mirror_log_ratio`` set (e.g. 1.5), an instance whose left hand moves more than
``e^mirror_log_ratio`` times as fast as its right hand (mean hip-relative speed) is
mirrored first (left and right joints swapped, the sensor's x negated), so that a
one-handed gesture done with the left hand is read in the right-handed form of a
training set that holds right-handed performances only (a simulated one). Training
instances are left as they are. The decision reads one instance's own skeleton, no label
and no other instance. Off by default: on real MSRC-12 people, whose training set holds
left-handed performances of its own, it mended nothing (``docs/msrc12.md``).

*Within-person smoothing* (forest, transductive; :func:`smooth_within_person`): when
several instances are known to come from one person (leave-one-subject-out: the held-out
person's recordings; at use: a user's recordings), :meth:`SkeletonRecognizer.predict`
with ``same_person=True`` first computes every instance's vote shares independently, then
lets each instance lean towards the instances of the same person with the most similar
vote shares (label propagation over a k-nearest-neighbour graph). It reads no label of
that person: only the forest's outputs on their own instances.

Positions are first smoothed with a centred moving average of ``smooth_frames``
frames; joints reported at the origin or as NaN are filled by linear interpolation in
time (held at the ends).

Departures from the paper: this module is not in it (the paper's features need the
depth image and describe arms only). The default classifier is a forest, not HMMs: on
MSRC-12 it was both more accurate on the validation subjects (p01, p02) and about 20x
faster to train on this project's 2-core machine; the bone directions and angles were
added after a comparison on the development subjects p01-p05 (``docs/msrc12.md``), and so
was the within-person smoothing (a transductive step with no counterpart in the paper),
as was the optional mirroring of left-handed instances and the forest's 10 % of values
per split (instead of scikit-learn's square root, about 3 %; compared over three forest
seeds). The
HMM option uses ``n_states`` = 6 (whole-body gestures last longer than the paper's
signs), a single EM start and per-feature standardisation as
:class:`~jsl.recognizer.hmm.HmmSignClassifier` does.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.ensemble import ExtraTreesClassifier
from sklearn.utils.validation import check_is_fitted

from jsl.core.recording import JOINT_INDEX, Recording

from .hmm import HmmSignClassifier, log_posterior

__all__ = ["SkeletonFeatureConfig", "skeleton_features", "temporal_pool", "SkeletonRecognizer",
           "smooth_within_person", "mirror_skeleton", "hand_speed_log_ratio",
           "canonical_skeleton",
           "POSTURE_JOINTS", "VELOCITY_JOINTS"]

#: Joints whose hip-relative positions form the posture part of the vector.
POSTURE_JOINTS: tuple[str, ...] = (
    "SPINE", "SHOULDER_CENTER", "HEAD", "ELBOW_LEFT", "HAND_LEFT", "ELBOW_RIGHT", "HAND_RIGHT",
    "KNEE_LEFT", "ANKLE_LEFT", "KNEE_RIGHT", "ANKLE_RIGHT", "SHOULDER_LEFT",
)
#: Joints whose velocities are part of the vector.
VELOCITY_JOINTS: tuple[str, ...] = ("HEAD", "HAND_LEFT", "HAND_RIGHT", "ANKLE_LEFT",
                                    "ANKLE_RIGHT")
#: (a, b) joint pairs whose difference a - b is part of the vector: where the hands are
#: relative to the head and to each other, the elbows relative to the shoulders.
RELATION_PAIRS: tuple[tuple[str, str], ...] = (
    ("HAND_LEFT", "HEAD"), ("HAND_RIGHT", "HEAD"), ("HAND_LEFT", "HAND_RIGHT"),
    ("ELBOW_LEFT", "SHOULDER_LEFT"), ("ELBOW_RIGHT", "SHOULDER_RIGHT"),
)
#: (a, b) bones whose unit direction a → b (body frame) is part of the vector: arms,
#: torso, head and legs, free of the person's limb lengths.
DIRECTION_BONES: tuple[tuple[str, str], ...] = (
    ("SHOULDER_LEFT", "ELBOW_LEFT"), ("ELBOW_LEFT", "WRIST_LEFT"),
    ("SHOULDER_RIGHT", "ELBOW_RIGHT"), ("ELBOW_RIGHT", "WRIST_RIGHT"),
    ("HIP_CENTER", "SHOULDER_CENTER"), ("SHOULDER_CENTER", "HEAD"),
    ("HIP_LEFT", "KNEE_LEFT"), ("KNEE_LEFT", "ANKLE_LEFT"),
    ("HIP_RIGHT", "KNEE_RIGHT"), ("KNEE_RIGHT", "ANKLE_RIGHT"),
)
#: (a, b, c) joint triples whose angle at b (radians, pi = straight) is part of the vector:
#: elbows and knees.
ANGLE_JOINTS: tuple[tuple[str, str, str], ...] = (
    ("SHOULDER_LEFT", "ELBOW_LEFT", "WRIST_LEFT"), ("SHOULDER_RIGHT", "ELBOW_RIGHT", "WRIST_RIGHT"),
    ("HIP_LEFT", "KNEE_LEFT", "ANKLE_LEFT"), ("HIP_RIGHT", "KNEE_RIGHT", "ANKLE_RIGHT"),
)
_MIN_TORSO_M = 0.05
#: Joint index of each joint's mirror image (a ``_LEFT`` joint and its ``_RIGHT`` twin swap).
MIRROR_JOINTS: NDArray[np.intp] = np.array([
    JOINT_INDEX[n.replace("_LEFT", "_RIGHT") if n.endswith("_LEFT")
                else n.replace("_RIGHT", "_LEFT") if n.endswith("_RIGHT") else n]
    for n in JOINT_INDEX])


@dataclass(frozen=True)
class SkeletonFeatureConfig:
    """Settings of :func:`skeleton_features` (see the module docstring)."""

    posture_joints: tuple[str, ...] = POSTURE_JOINTS
    velocity_joints: tuple[str, ...] = VELOCITY_JOINTS
    relation_pairs: tuple[tuple[str, str], ...] = RELATION_PAIRS
    direction_bones: tuple[tuple[str, str], ...] = DIRECTION_BONES
    angle_joints: tuple[tuple[str, str, str], ...] = ANGLE_JOINTS
    smooth_frames: int = 5
    displacement: bool = True
    #: Keep every ``frame_step``-th frame (after smoothing and differentiation).
    frame_step: int = 1

    def __post_init__(self) -> None:
        for name in (*self.posture_joints, *self.velocity_joints,
                     *(n for pair in self.relation_pairs for n in pair),
                     *(n for pair in self.direction_bones for n in pair),
                     *(n for triple in self.angle_joints for n in triple)):
            if name not in JOINT_INDEX:
                raise ValueError(f"unknown joint {name!r}; joints: {', '.join(JOINT_INDEX)}")
        if self.smooth_frames < 1 or self.frame_step < 1:
            raise ValueError(f"smooth_frames and frame_step must be at least 1, got "
                             f"{self.smooth_frames} and {self.frame_step}")

    @property
    def n_features(self) -> int:
        return (3 * (len(self.posture_joints) + len(self.velocity_joints)
                     + len(self.relation_pairs) + len(self.direction_bones))
                + len(self.angle_joints) + (3 if self.displacement else 0))

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: [list(x) if isinstance(x, tuple) else x for x in v]
                if isinstance(v, tuple) else v for k, v in d.items()}


def _fill_missing(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """Linear interpolation in time over frames where a joint is NaN or at the origin."""
    p = p.copy()
    bad = ~np.isfinite(p).all(axis=2) | (np.abs(p).sum(axis=2) == 0.0)      # (T, J)
    t = np.arange(p.shape[0])
    for j in np.flatnonzero(bad.any(axis=0)):
        good = ~bad[:, j]
        if not good.any():
            p[:, j] = 0.0                    # never seen: left at the origin (hip-relative 0)
            continue
        for c in range(3):
            p[bad[:, j], j, c] = np.interp(t[bad[:, j]], t[good], p[good, j, c])
    return p


def _smooth(p: NDArray[np.float64], frames: int) -> NDArray[np.float64]:
    """Centred moving average along time, edges padded by repetition."""
    if frames <= 1 or p.shape[0] < 2:
        return p
    half = frames // 2
    padded = np.concatenate([np.repeat(p[:1], half, 0), p, np.repeat(p[-1:], frames - 1 - half, 0)])
    c = np.cumsum(padded, axis=0)
    c = np.concatenate([np.zeros_like(c[:1]), c])
    return (c[frames:] - c[:-frames]) / frames


def _body_axes(p: NDArray[np.float64]) -> NDArray[np.float64]:
    """(3, 3) rows right, up, forward in sensor space (module docstring, step 1)."""
    j = JOINT_INDEX
    across = (p[:, j["SHOULDER_RIGHT"]] - p[:, j["SHOULDER_LEFT"]]
              + p[:, j["HIP_RIGHT"]] - p[:, j["HIP_LEFT"]])
    right = np.median(across, axis=0)
    right[1] = 0.0
    if np.linalg.norm(right) < 1e-6:        # no width seen: assume the person faces the sensor
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.array([0.0, 1.0, 0.0])
    return np.stack([right, up, np.cross(up, right)])


def _unit(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Vectors along the last axis scaled to length 1 (zero vectors stay zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-9)


def skeleton_features(skeleton_m: NDArray[np.floating], fps: float,
                      config: SkeletonFeatureConfig = SkeletonFeatureConfig(),
                      source: str = "<skeleton>") -> NDArray[np.float64]:
    """The per-frame vector of the module docstring, shape (T, ``config.n_features``).

    Parameters
    ----------
    skeleton_m : array (T, 20, 3)
        Kinect SDK v1 joints in skeleton space (metres, +y up), e.g. ``Recording.skeleton_m``.
    fps : float
        Frame rate (velocities are per second).
    config : SkeletonFeatureConfig
    source : str
        Named in errors.
    """
    p = np.asarray(skeleton_m, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (len(JOINT_INDEX), 3) or p.shape[0] == 0:
        raise ValueError(f"{source}: skeleton must have shape (T>0, 20, 3), got {p.shape}")
    if not fps > 0:
        raise ValueError(f"{source}: fps must be positive, got {fps}")
    p = _smooth(_fill_missing(p), config.smooth_frames)
    j = JOINT_INDEX
    hip = p[:, j["HIP_CENTER"]]
    torso = float(np.median(np.linalg.norm(p[:, j["SHOULDER_CENTER"]] - hip, axis=1)))
    if not torso > _MIN_TORSO_M:
        raise ValueError(f"{source}: torso length {torso:.3f} m is too small for a person")
    axes = _body_axes(p)
    rel = np.einsum("tjc,kc->tjk", p - hip[:, None, :], axes) / torso       # (T, 20, 3)
    parts = [rel[:, [j[n] for n in config.posture_joints]].reshape(len(p), -1)]
    if config.relation_pairs:
        a = [j[x] for x, _ in config.relation_pairs]
        b = [j[y] for _, y in config.relation_pairs]
        parts.append((rel[:, a] - rel[:, b]).reshape(len(p), -1))
    if config.direction_bones:
        a = [j[x] for x, _ in config.direction_bones]
        b = [j[y] for _, y in config.direction_bones]
        parts.append(_unit(rel[:, b] - rel[:, a]).reshape(len(p), -1))
    if config.angle_joints:
        u = _unit(rel[:, [j[x] for x, _, _ in config.angle_joints]]
                  - rel[:, [j[y] for _, y, _ in config.angle_joints]])
        w = _unit(rel[:, [j[z] for _, _, z in config.angle_joints]]
                  - rel[:, [j[y] for _, y, _ in config.angle_joints]])
        parts.append(np.arccos(np.clip((u * w).sum(axis=2), -1.0, 1.0)))
    if config.displacement:
        parts.append(((hip - np.median(hip, axis=0)) @ axes.T) / torso)
    if config.velocity_joints:
        v = rel[:, [j[n] for n in config.velocity_joints]]
        vel = np.gradient(v, axis=0) * fps if len(p) > 1 else np.zeros_like(v)
        parts.append(vel.reshape(len(p), -1))
    return np.concatenate(parts, axis=1)[::config.frame_step]


def mirror_skeleton(skeleton_m: NDArray[np.floating]) -> NDArray[np.float64]:
    """The skeleton of the person's mirror image: every left joint swapped with its right
    twin and the sensor's x negated, shape (T, 20, 3) as given.

    In the body frame of :func:`skeleton_features` this swaps the left and right parts of
    the vector and negates their ``right`` components, whatever way the person faces."""
    m = np.asarray(skeleton_m, dtype=np.float64)[:, MIRROR_JOINTS].copy()
    m[..., 0] *= -1.0
    return m


def hand_speed_log_ratio(skeleton_m: NDArray[np.floating], smooth_frames: int = 5) -> float:
    """``log`` of the left hand's mean speed over the right hand's (hip-relative positions,
    gaps filled and smoothed as for :func:`skeleton_features`); 0 for a still or one-frame
    skeleton. Positive: the left hand moves more."""
    p = np.asarray(skeleton_m, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (len(JOINT_INDEX), 3) or len(p) < 2:
        return 0.0
    p = _smooth(_fill_missing(p), smooth_frames)
    hands = [JOINT_INDEX["HAND_LEFT"], JOINT_INDEX["HAND_RIGHT"]]
    rel = p[:, hands] - p[:, None, JOINT_INDEX["HIP_CENTER"]]
    speed = np.linalg.norm(np.gradient(rel, axis=0), axis=2).mean(axis=0) + 1e-6   # m / frame
    return float(np.log(speed[0] / speed[1]))


def canonical_skeleton(skeleton_m: NDArray[np.floating], mirror_log_ratio: float | None,
                       smooth_frames: int = 5) -> tuple[NDArray[np.float64], bool]:
    """The skeleton in right-handed form (module docstring, *Handedness*) and whether it
    was mirrored: mirrored when :func:`hand_speed_log_ratio` exceeds ``mirror_log_ratio``
    (None: never)."""
    p = np.asarray(skeleton_m, dtype=np.float64)
    if mirror_log_ratio is not None and hand_speed_log_ratio(p, smooth_frames) > mirror_log_ratio:
        return mirror_skeleton(p), True
    return p, False


def temporal_pool(features: NDArray[np.floating], n_segments: int) -> NDArray[np.float64]:
    """One vector per sequence: the mean of each of ``n_segments`` equal stretches of time,
    then the standard deviation over the sequence; shape ``((n_segments + 1) * D,)``.
    Sequences shorter than ``n_segments`` repeat frames."""
    f = np.asarray(features, dtype=np.float64)
    edges = np.linspace(0, len(f), n_segments + 1).round().astype(int)
    means = [f[a:max(b, a + 1)].mean(axis=0) if a < len(f) else f[-1]
             for a, b in zip(edges[:-1], edges[1:])]
    return np.concatenate([*means, f.std(axis=0)])


def smooth_within_person(proba: NDArray[np.floating], n_neighbours: int = 3,
                         self_weight: float = 0.2, n_iter: int = 20) -> NDArray[np.float64]:
    """Class probabilities of one person's instances, each pulled towards its neighbours.

    Label propagation (Zhou et al. 2004) on the instances' own probability vectors: a
    symmetric ``n_neighbours``-nearest-neighbour graph (Euclidean distance between rows of
    ``proba``), rows normalised to ``W``, then ``F <- self_weight * proba + (1 - self_weight)
    * W @ F`` for ``n_iter`` steps. Uses no labels; the rows keep summing to 1.

    Parameters
    ----------
    proba : array (n, n_classes)
        Independent class probabilities of n instances of one person.
    n_neighbours : int
        Neighbours per instance (0, or fewer than two instances: ``proba`` unchanged).
    self_weight : float in (0, 1]
        Weight of an instance's own probabilities.
    n_iter : int
    """
    p = np.asarray(proba, dtype=np.float64)
    if p.ndim != 2:
        raise ValueError(f"proba must be (n, n_classes), got shape {p.shape}")
    if not 0.0 < self_weight <= 1.0:
        raise ValueError(f"self_weight must lie in (0, 1], got {self_weight}")
    k = min(int(n_neighbours), len(p) - 1)
    if k < 1:
        return p.copy()
    d = ((p[:, None, :] - p[None, :, :]) ** 2).sum(axis=2)
    np.fill_diagonal(d, np.inf)
    near = np.argsort(d, axis=1, kind="stable")[:, :k]
    w = np.zeros_like(d)
    np.put_along_axis(w, near, 1.0, axis=1)
    w = np.maximum(w, w.T)
    w /= w.sum(axis=1, keepdims=True)
    f = p.copy()
    for _ in range(n_iter):
        f = self_weight * p + (1.0 - self_weight) * (w @ f)
    return f


class SkeletonRecognizer(ClassifierMixin, BaseEstimator):
    """Whole-body gestures from :func:`skeleton_features` (skeleton only; module docstring).

    Parameters
    ----------
    classifier : {"forest", "hmm"}, default "forest"
    n_segments, n_trees : int, default 8, 200
        Forest: stretches of :func:`temporal_pool` and trees.
    max_features : float or {"sqrt", "log2"}, default 0.1
        Forest: the share of the pooled values each split draws from (scikit-learn's
        ``max_features``; 0.1: 92 of 927).
    n_states, n_mix : int, default 6, 2
        HMM: states per gesture and Gaussians per state.
    n_iter, tol, n_restarts, min_covar, covar_scale
        HMM: passed to :class:`~jsl.recognizer.hmm.HmmSignClassifier`.
    person_neighbours, person_self_weight : int, float, default 3, 0.2
        Forest: :func:`smooth_within_person` settings for ``predict(..., same_person=True)``.
    mirror_log_ratio : float or None, default None
        Recordings given to :meth:`predict` whose :func:`hand_speed_log_ratio` exceeds it
        are mirrored first (:func:`canonical_skeleton`); None: never. Not applied in
        :meth:`fit`, nor to feature arrays (computed by the caller).
    smooth_frames : int, default 5
    frame_step : int, default 2
        Keep every second frame (15 Hz for Kinect data): half the HMM cost.
    velocity : bool, default True
        Include the velocity part of the vector.
    random_state : int or None, default 0

    Attributes
    ----------
    classes_ : ndarray of shape (n_classes,)
    classifier_ : ExtraTreesClassifier or HmmSignClassifier
    n_features_ : int
        Per-frame vector length.
    """

    def __init__(self, classifier: str = "forest", n_segments: int = 8, n_trees: int = 200,
                 max_features: float | str = 0.1,
                 n_states: int = 6, n_mix: int = 2, n_iter: int = 30, tol: float = 1e-2,
                 n_restarts: int = 1, min_covar: float = 1e-2, covar_scale: float = 1.0,
                 person_neighbours: int = 3, person_self_weight: float = 0.2,
                 mirror_log_ratio: float | None = None, smooth_frames: int = 5,
                 frame_step: int = 2, velocity: bool = True, random_state: int | None = 0):
        self.classifier = classifier
        self.n_segments = n_segments
        self.n_trees = n_trees
        self.max_features = max_features
        self.n_states = n_states
        self.n_mix = n_mix
        self.n_iter = n_iter
        self.tol = tol
        self.n_restarts = n_restarts
        self.min_covar = min_covar
        self.covar_scale = covar_scale
        self.person_neighbours = person_neighbours
        self.person_self_weight = person_self_weight
        self.mirror_log_ratio = mirror_log_ratio
        self.smooth_frames = smooth_frames
        self.frame_step = frame_step
        self.velocity = velocity
        self.random_state = random_state

    def feature_config(self) -> SkeletonFeatureConfig:
        return SkeletonFeatureConfig(smooth_frames=self.smooth_frames, frame_step=self.frame_step,
                                     velocity_joints=VELOCITY_JOINTS if self.velocity else ())

    def transform(self, X: Sequence[Recording | NDArray[np.floating]], *,
                  canonical: bool = False) -> list[NDArray[np.float64]]:
        """Per-frame vectors of recordings (arrays given are taken as already computed);
        ``canonical``: recordings in right-handed form first (:func:`canonical_skeleton`
        with ``mirror_log_ratio``), as :meth:`predict` reads them."""
        if isinstance(X, Recording):
            raise ValueError("expected a list of recordings, got a single one")
        config = self.feature_config()
        out = []
        for x in X:
            if isinstance(x, Recording):
                skel = x.skeleton_m
                if canonical:
                    skel, _ = canonical_skeleton(skel, self.mirror_log_ratio,
                                                 self.smooth_frames)
                out.append(skeleton_features(skel, x.fps, config, source=str(x.source)))
            else:
                a = np.asarray(x, dtype=np.float64)
                if a.ndim != 2 or a.shape[1] != config.n_features:
                    raise ValueError(f"feature arrays must be (T, {config.n_features}), "
                                     f"got {a.shape}")
                out.append(a)
        if not out:
            raise ValueError("no recordings given")
        return out

    def fit(self, X: Sequence[Recording | NDArray[np.floating]],
            labels: Sequence[Any] | None = None) -> SkeletonRecognizer:
        """Fit the forest or one HMM per gesture; labels default to each recording's
        ``meta["sign"]``."""
        if labels is None:
            labels = [x.meta.get("sign") if isinstance(x, Recording) else None for x in X]
            if any(lb is None for lb in labels):
                raise ValueError("labels are needed for feature arrays and unlabelled "
                                 "recordings")
        seqs = self.transform(X)
        if len(labels) != len(seqs):
            raise ValueError(f"labels must have one entry per recording ({len(seqs)}), got "
                             f"{len(labels)}")
        if self.classifier == "forest":
            self.classifier_ = ExtraTreesClassifier(
                n_estimators=self.n_trees, max_features=self.max_features,
                random_state=self.random_state, n_jobs=1
            ).fit(self._pooled(seqs), np.asarray(labels))
        elif self.classifier == "hmm":
            self.classifier_ = HmmSignClassifier(
                n_states=self.n_states, n_mix=self.n_mix, n_iter=self.n_iter, tol=self.tol,
                n_restarts=self.n_restarts, min_covar=self.min_covar,
                covar_scale=self.covar_scale, random_state=self.random_state
            ).fit(seqs, list(labels))
        else:
            raise ValueError(f"classifier must be 'forest' or 'hmm', got {self.classifier!r}")
        self.classes_ = self.classifier_.classes_
        self.n_features_ = int(seqs[0].shape[1])
        return self

    def n_pooled_features(self, n_features: int) -> int:
        """Length of the forest's input (:func:`temporal_pool`) for ``n_features`` per frame."""
        return (self.n_segments + 1) * n_features

    def _pooled(self, seqs: list[NDArray[np.float64]]) -> NDArray[np.float64]:
        return np.stack([temporal_pool(s, self.n_segments) for s in seqs])

    def decision_function(self, X: Sequence[Recording | NDArray[np.floating]], *,
                          same_person: bool = False) -> NDArray[np.float64]:
        """Per-gesture scores, shape (n, n_classes): HMM log-likelihoods, or the log of the
        forest's vote shares (floored at 1e-6). ``same_person``: the instances are one
        person's, and the forest's vote shares are smoothed among them first
        (:func:`smooth_within_person`; no effect on HMMs). Recordings are read as
        :meth:`transform` with ``canonical=True`` reads them (left-handed ones mirrored
        when ``mirror_log_ratio`` is set)."""
        check_is_fitted(self, "classifier_")
        seqs = self.transform(X, canonical=True)
        if self.classifier == "forest":
            proba = self.classifier_.predict_proba(self._pooled(seqs))
            if same_person:
                proba = smooth_within_person(proba, self.person_neighbours,
                                             self.person_self_weight)
            return np.log(np.maximum(proba, 1e-6))
        return self.classifier_.decision_function(seqs)

    def predict(self, X: Sequence[Recording | NDArray[np.floating]], *,
                same_person: bool = False) -> NDArray[Any]:
        """Gesture of each instance; ``same_person``: see :meth:`decision_function`."""
        return self.classes_[np.argmax(self.decision_function(X, same_person=same_person),
                                       axis=1)]

    def predict_log_proba(self, X: Sequence[Recording | NDArray[np.floating]], *,
                          same_person: bool = False) -> NDArray[np.float64]:
        return log_posterior(self.decision_function(X, same_person=same_person))
