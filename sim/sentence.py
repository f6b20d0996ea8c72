"""Sentences: several signs in a row, with transitions, rest, idle and out-of-vocabulary movement.

A sentence is composed as one long keyframe script (a :class:`jsl.sim.signs.Sign`) and then
performed, rendered and noised exactly like a single sign (:func:`jsl.sim.sequence.render_performance`).

Composition (:func:`compose_script`, all draws from an explicit generator):

- The sentence opens and closes with the hands at rest (REST held ``lead_s``).
- Each word is the sign's own keyframe script with per-sign variation (the ranges of
  :class:`jsl.sim.perform.Variation`): duration x U(0.85, 1.2), time warp (of the key times),
  amplitude about the sign's mean palm position and a palm offset per hand.
- Between two words, with probability ``p_direct`` a *direct* transition (the hands go from
  the last keyframe of one sign to the first keyframe of the next in
  ``transition_s`` without returning to rest; an arm a sign does not use rests during it),
  otherwise a return to rest held ``rest_hold_s``.
- In a rest hold (or the lead-in), with probability ``p_idle`` an *idle* fidget: one or
  both hands drift a few centimetres from rest and back (jsl_signs-free: hands stay low).
- With probability ``p_oov`` one *out-of-vocabulary* movement is inserted between two
  words (or before/after): a chin scratch or a wave (:data:`OOV_MOVEMENTS`), which the
  recognizer must not report as a sign.

Everything else of the performance (body place and yaw, sensor height and tilt, finger
flexion habits) is drawn once per sentence, as a signer does not move the sensor between
words.

Ground truth: ``segments``, a list of ``{"sign", "kind", "start_frame", "end_frame"}`` with
``kind`` one of ``"sign"``, ``"oov"``, ``"idle"`` and **both frames inclusive**; frame k is
at time k / fps. A sign's segment runs from the frame where its script leaves rest to the
frame where it is back at rest (the extent of a training clip); at a direct transition
the boundary is the middle of the transition.

Random streams: the script comes from ``(seed, subject, sentence index)`` only, so the same
sentence is performed at every distance; the sentence's rendering seed
``(seed, subject, distance, index)`` drives the performance, depth noise and skeleton
noise as for a sign (:mod:`jsl.sim.sequence`).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import asdict, dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from .body import Anthropometry
from .camera import DepthSensor
from .noise import DepthNoise
from .perform import Variation
from .sequence import SimulatedSequence, render_performance, worker_cache
from .signs import (
    SIDES,
    HandKey,
    Handshape,
    Sign,
    frame_times,
    get_sign,
    key_rotation,
    load_vocabulary,
)
from .skeleton_noise import SkeletonNoise

__all__ = [
    "OOV_MOVEMENTS",
    "SEGMENT_KINDS",
    "ScriptItem",
    "SentenceScript",
    "SentenceSettings",
    "SentenceSpec",
    "compose_script",
    "draw_sentence",
    "script_seed",
    "sentence_spec",
    "simulate_sentence",
]

SEGMENT_KINDS = ("sign", "oov", "idle")
_NOMINAL_RANGES = Variation()


@dataclass(frozen=True)
class SentenceSettings:
    """How sentences are composed (see the module docstring); times in seconds.

    ``count`` sentences per subject, each rendered at every distance of the dataset.
    """

    count: int
    length: tuple[int, int] = (2, 4)
    p_direct: float = 0.35
    p_idle: float = 0.3
    p_oov: float = 0.3
    lead_s: tuple[float, float] = (0.6, 1.0)
    rest_hold_s: tuple[float, float] = (0.4, 1.2)
    transition_s: tuple[float, float] = (0.35, 0.55)

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"sentence count must be at least 1, got {self.count}")
        lo, hi = self.length
        if not 1 <= lo <= hi:
            raise ValueError(f"sentence length must be 1 <= MIN <= MAX, got {lo}-{hi}")
        for name in ("p_direct", "p_idle", "p_oov"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        for name in ("lead_s", "rest_hold_s", "transition_s"):
            a, b = getattr(self, name)
            if not 0 < a <= b:
                raise ValueError(f"{name} must be 0 < MIN <= MAX, got {a}-{b}")

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SentenceSettings:
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


@dataclass(frozen=True)
class ScriptItem:
    """One part of a sentence script: a word, an OOV movement or an idle fidget.

    ``start_s``/``end_s``: the labelled extent (see the module docstring).
    """

    name: str
    kind: str
    start_s: float
    end_s: float


@dataclass(frozen=True, eq=False)
class SentenceScript:
    """A composed sentence: its keyframe script, duration and labelled items."""

    sign: Sign
    duration_s: float
    items: tuple[ScriptItem, ...]

    @property
    def words(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.items if i.kind == "sign")

    def segments(self, fps: float) -> list[dict[str, Any]]:
        """Frame-accurate segments, both ends inclusive (frame k at time k / fps)."""
        n_frames = round(self.duration_s * fps) + 1
        out = []
        for item in self.items:
            start = min(max(math.ceil(item.start_s * fps - 1e-9), 0), n_frames - 1)
            end = min(max(math.floor(item.end_s * fps + 1e-9), start), n_frames - 1)
            out.append({"sign": item.name, "kind": item.kind, "start_frame": start,
                        "end_frame": end})
        return out


# ------------------------------------------------------------------ out-of-vocabulary moves

def _oov_wave() -> tuple[float, dict[str, list[tuple[float, list[float], list[float],
                                                         list[float], str]]]]:
    up = [0.30, 0.35, 0.05]
    keys = [(0.0, None, None, None, "REST")]
    for i, t in enumerate(np.linspace(0.25, 0.75, 6)):
        p = [up[0], up[1] + (0.10 if i % 2 else -0.06), up[2]]
        keys.append((float(t), p, [1, 0, 0], [0, 0, 1], "FLAT"))
    keys.append((1.0, None, None, None, "REST"))
    return 2.0, {"R": keys}


def _oov_scratch() -> tuple[float, dict[str, list]]:
    keys = [(0.0, None, None, None, "REST")]
    for i, t in enumerate(np.linspace(0.3, 0.7, 5)):
        p = [0.30 + (0.04 if i % 2 else 0.0), -0.15, 0.15 + (0.03 if i % 2 else 0.0)]
        keys.append((float(t), p, [0, -1, 0], [0, 0, 1], "CLAW"))
    keys.append((1.0, None, None, None, "REST"))
    return 2.0, {"R": keys}


#: Movements outside the 14 signs: name -> (duration_s, per-arm keys (t, p, n, f, handshape)).
#: p, n, f in the per-arm frame of :mod:`jsl.sim.signs`; None means the REST pose.
OOV_MOVEMENTS = MappingProxyType({"wave": _oov_wave(), "scratch_chin": _oov_scratch()})


def _rest_key(t: float) -> HandKey:
    rest = load_vocabulary().poses["REST"]
    return HandKey(t=t, p=rest.p, n=rest.n, f=rest.f, handshape=rest.handshape, pose="REST")


def _oov_sign(name: str) -> Sign:
    duration, arms = OOV_MOVEMENTS[name]
    vocab = load_vocabulary()
    keys = {}
    for side in SIDES:
        ks = []
        for t, p, n, f, hs in arms.get(side, [(0.0, None, None, None, "REST"),
                                              (1.0, None, None, None, "REST")]):
            if p is None:
                ks.append(_rest_key(t))
            else:
                r = key_rotation(n, f)
                ks.append(HandKey(t=t, p=np.asarray(p, float), n=r[:, 2].copy(),
                                  f=r[:, 0].copy(), handshape=vocab.handshapes[hs]))
        keys[side] = tuple(ks)
    return Sign(name=name, ja="", description=f"out-of-vocabulary movement: {name}", hands=1,
                duration_s=duration, confidence="n/a", pair=None, keys=keys)


# ------------------------------------------------------------------ composition

@dataclass
class _Arm:
    keys: list[HandKey] = field(default_factory=list)

    def add(self, key: HandKey, min_gap_s: float = 1e-3) -> None:
        if self.keys and key.t <= self.keys[-1].t + min_gap_s:
            if key.pose is not None and self.keys[-1].pose is not None:
                return                            # two rests at once: one is enough
            key = replace(key, t=self.keys[-1].t + min_gap_s)
        self.keys.append(key)


def _active(sign: Sign, side: str) -> bool:
    return any(k.pose is None for k in sign.keys[side])


def _varied_keys(sign: Sign, side: str, rng: np.random.Generator, variation: Variation,
                 amplitude: float, warp: float) -> list[HandKey]:
    """The sign's keys of one arm with the per-sign amplitude, offset and time warp."""
    keys = sign.keys[side]
    moving = [k for k in keys if k.pose is None]
    if not moving:
        return list(keys)
    centre = np.mean([k.p for k in moving], axis=0)
    offset = rng.normal(0.0, variation.position_jitter_L, 3) if variation.enabled else 0.0
    out = []
    for k in keys:
        t = k.t + warp * math.sin(math.pi * k.t) / math.pi
        if k.pose is None:
            p = centre + amplitude * (k.p - centre) + offset
            if np.linalg.norm(p) > 0.98:
                p = p * (0.98 / np.linalg.norm(p))
            k = replace(k, p=p)
        out.append(replace(k, t=t))
    return out


def _fidget(arms: dict[str, _Arm], t0: float, t1: float, rng: np.random.Generator) -> None:
    """Idle movement within a rest hold: one or both hands drift and come back."""
    rest = load_vocabulary().poses["REST"]
    sides = [s for s in SIDES if rng.random() < 0.6] or ["R"]
    mid = 0.5 * (t0 + t1)
    for side in sides:
        dp = rng.normal(0.0, [0.03, 0.03, 0.04])
        dp[2] = abs(dp[2]) + 0.03                  # a little up, never into the legs
        key = HandKey(t=mid, p=rest.p + dp, n=rest.n, f=rest.f,
                      handshape=Handshape.from_vector(rest.handshape.as_vector()))
        arms[side].add(_rest_key(t0))
        arms[side].add(key)
        arms[side].add(_rest_key(t1))


def compose_script(words: tuple[str, ...], settings: SentenceSettings, *,
                   rng: np.random.Generator, variation: Variation = _NOMINAL_RANGES,
                   oov: str | None = None, oov_slot: int = 0,
                   vocabulary: str | None = None) -> SentenceScript:
    """A sentence script from sign names (see the module docstring for what it adds).

    ``oov``: name of an :data:`OOV_MOVEMENTS` entry inserted before word ``oov_slot``
    (``len(words)`` = after the last); None for none. ``vocabulary``: where the words'
    scripts are (:func:`jsl.sim.signs.resolve_vocabulary`; None = the default).
    """
    items: list[tuple[str, str, Sign]] = [(w, "sign", get_sign(w, vocabulary)) for w in words]
    if oov is not None:
        items.insert(oov_slot, (oov, "oov", _oov_sign(oov)))
    arms = {s: _Arm() for s in SIDES}
    labelled: list[ScriptItem] = []
    for s in SIDES:
        arms[s].add(_rest_key(0.0))
    t = float(rng.uniform(*settings.lead_s))
    if rng.random() < settings.p_idle and t > 0.5:
        _fidget(arms, 0.05, t - 0.05, rng)
        labelled.append(ScriptItem("idle", "idle", 0.05, t - 0.05))
    prev_core_end: float | None = None            # absolute time of the last word's last key
    prev_end = t
    for i, (name, kind, sign) in enumerate(items):
        scale = float(rng.uniform(*variation.duration_scale)) if variation.enabled else 1.0
        warp = float(rng.uniform(-variation.time_warp, variation.time_warp)) \
            if variation.enabled else 0.0
        amp = float(rng.uniform(*variation.amplitude)) if variation.enabled else 1.0
        dur = sign.duration_s * scale
        varied = {s: _varied_keys(sign, s, rng, variation, amp, warp) for s in SIDES}
        core = [k.t for s in SIDES for k in varied[s] if k.pose is None]
        core0, core1 = min(core), max(core)
        direct = (i > 0 and prev_core_end is not None
                  and rng.random() < settings.p_direct)
        if direct:
            gap = float(rng.uniform(*settings.transition_s))
            origin = prev_core_end + gap - core0 * dur
            boundary = prev_core_end + 0.5 * gap
            labelled[-1] = replace(labelled[-1], end_s=boundary)
            start_s = boundary
            for s in SIDES:                       # the last word does not return to rest
                arm = arms[s].keys
                while len(arm) > 1 and arm[-1].pose is not None and arm[-1].t > prev_core_end:
                    arm.pop()
        else:
            if i > 0:
                hold = float(rng.uniform(*settings.rest_hold_s))
                if rng.random() < settings.p_idle and hold > 0.5:
                    _fidget(arms, prev_end + 0.05, prev_end + hold - 0.05, rng)
                    labelled.append(ScriptItem("idle", "idle", prev_end + 0.05,
                                               prev_end + hold - 0.05))
                t = prev_end + hold
            origin = t
            start_s = origin
        for s in SIDES:
            ks = varied[s]
            if not _active(sign, s):
                # an arm this sign does not use rests while the other one signs
                arms[s].add(_rest_key(origin + core0 * dur))
                arms[s].add(_rest_key(origin + core1 * dur))
                continue
            for k in ks:
                if direct and k.pose is not None and k.t < core0:
                    continue                      # no return to rest before this word
                arms[s].add(replace(k, t=origin + k.t * dur))
        end_s = origin + dur
        labelled.append(ScriptItem(name, kind, start_s, end_s))
        prev_core_end = origin + core1 * dur
        prev_end = end_s
    tail = float(rng.uniform(*settings.lead_s))
    total = prev_end + tail
    if rng.random() < settings.p_idle and tail > 0.5:
        _fidget(arms, prev_end + 0.05, total - 0.05, rng)
        labelled.append(ScriptItem("idle", "idle", prev_end + 0.05, total - 0.05))
    fps = 30.0
    total = math.ceil(total * fps - 1e-9) / fps
    for s in SIDES:
        arms[s].add(_rest_key(total))
    keys = {s: tuple(replace(k, t=min(k.t / total, 1.0)) for k in arms[s].keys) for s in SIDES}
    sentence = Sign(name="+".join(words), ja="", description="a composed sentence", hands=2,
                    duration_s=total, confidence="n/a", pair=None, keys=keys)
    return SentenceScript(sign=sentence, duration_s=total,
                          items=tuple(sorted(labelled, key=lambda it: it.start_s)))


# ------------------------------------------------------------------ rendering

@dataclass(frozen=True)
class SentenceSpec:
    """Everything that determines one simulated sentence (cf. :class:`jsl.sim.sequence.SequenceSpec`)."""

    words: tuple[str, ...]
    oov: str | None
    oov_slot: int
    index: int
    subject: Anthropometry
    distance_mm: float
    seed: int
    script_seed: int
    sensor: DepthSensor
    noise: DepthNoise
    skeleton_noise: SkeletonNoise
    settings: SentenceSettings
    variation: Variation = field(default_factory=Variation)
    vocabulary: str | None = None


def script_seed(seed: int, subject: str, index: int) -> int:
    """Seed of a sentence's script: the same words and timing at every distance."""
    key = [seed, 0x5E47E9CE, zlib.crc32(subject.encode()), index]
    return int(np.random.SeedSequence(key).generate_state(1, np.uint32)[0])


def _script_rngs(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """(words, composition) generators of a sentence's script seed."""
    words, compose = np.random.SeedSequence(seed).spawn(2)
    return np.random.default_rng(words), np.random.default_rng(compose)


def sentence_spec(signs: tuple[str, ...], settings: SentenceSettings, *, seed: int,
                  subject: Anthropometry, distance_mm: float, index: int, sensor: DepthSensor,
                  noise: DepthNoise, skeleton_noise: SkeletonNoise,
                  variation: Variation, vocabulary: str | None = None) -> SentenceSpec:
    """The spec of sentence ``index`` of ``subject`` at ``distance_mm`` in a dataset of ``seed``.

    Words and script come from :func:`script_seed` (distance-free); the rendering seed
    from ``(seed, subject, distance, index)``.
    """
    sseed = script_seed(seed, subject.name, index)
    words, oov, slot = draw_sentence(signs, settings, rng=_script_rngs(sseed)[0])
    key = [seed, 0x5E47E9CE, zlib.crc32(subject.name.encode()), round(distance_mm), index]
    render_seed = int(np.random.SeedSequence(key).generate_state(1, np.uint32)[0])
    return SentenceSpec(words=words, oov=oov, oov_slot=slot, index=index, subject=subject,
                        distance_mm=distance_mm, seed=render_seed, script_seed=sseed,
                        sensor=sensor, noise=noise, skeleton_noise=skeleton_noise,
                        settings=settings, variation=variation, vocabulary=vocabulary)


def simulate_sentence(spec: SentenceSpec, *, cache: Any = worker_cache) -> SimulatedSequence:
    """Compose, perform and render one sentence; ``meta["segments"]`` holds the labels."""
    script = compose_script(spec.words, spec.settings, rng=_script_rngs(spec.script_seed)[1],
                            variation=spec.variation, oov=spec.oov, oov_slot=spec.oov_slot,
                            vocabulary=spec.vocabulary)
    rng_perf, rng_depth, rng_skel = (np.random.default_rng(s)
                                     for s in np.random.SeedSequence(spec.seed).spawn(3))
    # one performance per sentence: per-word timing and amplitude are in the script
    perf = replace(spec.variation.sample(rng=rng_perf), duration_scale=1.0, time_warp=0.0,
                   amplitude=1.0)
    fps = spec.sensor.fps
    segments = script.segments(fps)
    meta = {"sign": " ".join(script.words), "kind": "sentence", "words": list(script.words),
            "segments": segments, "segment_end": "inclusive",
            "subject": spec.subject.name, "distance_mm": float(spec.distance_mm),
            "repetition": int(spec.index), "sentence": int(spec.index), "seed": int(spec.seed),
            "script_seed": int(spec.script_seed), "sentence_settings": spec.settings.to_dict()}
    return render_performance(spec, script.sign, perf, meta=meta, rng_depth=rng_depth,
                              rng_skel=rng_skel, t_norm=frame_times(script.duration_s, fps),
                              cache=cache, source=f"<simulated sentence {script.sign.name}>")


def draw_sentence(signs: tuple[str, ...], settings: SentenceSettings, *,
                  rng: np.random.Generator) -> tuple[tuple[str, ...], str | None, int]:
    """The words of one sentence (no word twice in a row) and its OOV movement and slot."""
    lo, hi = settings.length
    n = int(rng.integers(lo, hi + 1))
    words: list[str] = []
    for _ in range(n):
        choices = [s for s in signs if not words or s != words[-1]] or list(signs)
        words.append(str(choices[int(rng.integers(len(choices)))]))
    oov = None
    slot = 0
    if rng.random() < settings.p_oov:
        names = sorted(OOV_MOVEMENTS)
        oov = names[int(rng.integers(len(names)))]
        slot = int(rng.integers(n + 1))
    return tuple(words), oov, slot
