"""Continuous recognition: spotting signs in an unsegmented stream, one frame at a time.

:class:`StreamRecognizer` is fed frames as a sensor delivers them (:meth:`~StreamRecognizer.push`)
and returns a :class:`SignEvent` as soon as a sign is decided; :meth:`~StreamRecognizer.run`
does the same for a whole :class:`~jsl.core.recording.Recording` (it pushes every frame,
so the output is identical by construction, and a test checks it).

Method (gesture spotting in three steps):

1. **Movement segmentation from the skeleton.** Per frame, the *activity* is the height of
   the higher hand above HIP_CENTER in shoulder widths (the running mean of the shoulder
   width so far), averaged causally over ``smooth_frames``. At the rest pose the hands
   hang beside the hips (activity about -0.3); every sign is made in front of the chest
   (0.3-1.5). Hysteresis: a candidate opens at the first frame above ``off_activity``,
   must reach ``on_activity`` somewhere, and closes after ``close_frames`` frames at or
   below ``off_activity``; it is widened by ``pad_frames`` of rest before and after (the
   training clips run rest to rest). Idle movement at rest never opens a candidate.
2. **Splitting direct transitions.** Signs signed without a rest between them are one
   candidate. It is decoded with a one-pass Viterbi over the network of all sign HMMs
   (the end state of any sign may enter the first state of any sign, at a cost of
   ``split_penalty`` in log-likelihood), which gives the sign boundaries (connected-word
   recognition; e.g. Rabiner & Juang, *Fundamentals of Speech Recognition*, 1993, ch. 7).
3. **Classification and rejection.** Every piece is classified by the trained per-sign
   HMMs exactly as an isolated clip is (its features computed on the piece alone, the
   highest forward log-likelihood wins). Two models reject:

   - a *garbage* class (:data:`~jsl.recognizer.context.GARBAGE`), present when the model
     was trained in context (:mod:`jsl.recognizer.context`, ``jsl train --context``): an
     HMM of the out-of-vocabulary movements of training sentences, taking part in the
     split and the classification like a sign; a piece it wins is dropped. This is the
     learned rejection, and on the development sentences it alone rejected every
     out-of-vocabulary movement;
   - the *threshold model* of Lee & Kim (H.-K. Lee, J. H. Kim, "An HMM-based threshold
     model approach for gesture recognition", IEEE TPAMI 21(10), 1999): an ergodic HMM
     made of all states of all models with their emission densities, each state keeping
     its self-transition probability and spreading the rest uniformly over all other
     states. A piece is accepted only if the best sign beats it by
     ``margin_per_frame`` per frame. Departures: Lee & Kim accept when the sign model
     wins (``margin_per_frame = 0``); with 60-dimensional GMM emissions the threshold
     model, free to hop between the best states of all signs, beats even correct single
     signs by 1-6 per frame, so the margin is -10. On its own it does not reject the
     out-of-vocabulary movements of the calibrated simulator (on the development
     sentences it accepted all six at -10 and still four of six at -2, where it
     already lost two thirds of the signs); with the garbage model it only guards
     against movements neither explains. Lee & Kim's final states are absorbing in a
     left-right model; here they take the mean self-transition of the other states.
     ``split_penalty`` = 100 was chosen on the development sentences with early
     decisions: the lower the penalty, the sooner the Viterbi finds the boundary after
     a sign (the next sign's frames must outweigh it), and 70 already split a sign
     there (WER 0 -> 2.8 %); 100-200 split none.

Features: a piece's features are those :func:`~jsl.recognizer.features.extract_frames`
gives for the piece cut out as its own recording (what the HMMs were trained on), so
spotting on clean, rest-delimited signs reproduces isolated recognition; both go through
the same per-frame hand path and the same recording-level assembly
(:func:`~jsl.recognizer.features.proposed_frames`). The expensive
per-frame part (hand crop, segmentation, descriptor: :func:`~jsl.recognizer.hand.hand_frame`)
is computed once per frame as it arrives; the arm features, fills, PCA and HMM scores
are computed when a candidate closes. Where the causal stream differs from
``extract_frames`` on the cut-out piece: in a frame whose elbow joint is invalid (not
tracked), the elbow's image position, which points the blob's axis away from the elbow
(``orientation="blob"``) or is the orientation (``orientation="elbow"``, the paper's), is
the last valid one instead of one interpolated from later frames; and with
``orientation="elbow"`` the orientation carried over when the forearm is too short in the
image comes from before the piece. With every elbow valid the features are identical
(tested). Only the proposed method's models can stream (the conventional baseline's hand
features are not computed per frame here).

Scoring: :class:`HmmNetwork` evaluates the fitted hmmlearn models itself (Gaussian
mixture densities as matrix products, one log-domain forward pass over the block-diagonal
chain of all sign models), which gives hmmlearn's ``score`` to rounding (tested) at a
fraction of the per-call cost, so that a frame that closes a movement stays within the
sensor's frame time.

Latency: a sign followed by rest is reported ``close_frames`` frames after the hands drop
to rest (plus the smoothing delay), or earlier when the Viterbi already places its end on
the way down; a sign followed by a direct transition as soon as the boundary after it is
found (``early_frames``, ``settle_checks``; with ``early_frames=0``, when the whole run of
signs ends). What remains is the time the next sign's frames need to outweigh the split
penalty.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .context import GARBAGE
from .descriptor import UP_RAD, n_descriptor_features
from .features import proposed_frames
from .frames import ELBOW_JOINTS, HAND_JOINTS, HANDS, FrameFeatures
from .hand import hand_frame
from .hmm import HmmNetwork
from .missing import joint_validity
from .pipeline import SignRecognizer
from jsl.core.recording import JOINT_INDEX, Intrinsics, Recording

__all__ = ["SignEvent", "SpotterConfig", "StreamNetworks", "StreamRecognizer"]

_HIP = JOINT_INDEX["HIP_CENTER"]
_SHOULDERS = (JOINT_INDEX["SHOULDER_LEFT"], JOINT_INDEX["SHOULDER_RIGHT"])


@dataclass(frozen=True)
class SpotterConfig:
    """Settings of the spotter (see the module docstring); activities in shoulder widths.

    Attributes
    ----------
    off_activity, on_activity : float
        Hysteresis levels of the hand height above the hip (shoulder widths).
    smooth_frames : int
        Causal moving average of the activity.
    close_frames : int
        Frames at rest that close a candidate (the main part of the latency).
    pad_frames : int
        Rest frames added before a candidate (and up to ``close_frames`` after it).
    min_frames : int
        Shorter candidates and pieces are dropped (noise, not a sign).
    max_frames : int
        A candidate this long is closed and decoded even without rest.
    split : bool
        Split candidates by the connected Viterbi (step 2); False: one sign per candidate.
    split_penalty : float
        Log-likelihood cost of starting another sign inside a candidate.
    margin_per_frame : float
        Accept a piece when (best sign log-likelihood - threshold model's) / frames >= this.
    early_frames, check_every, settle_checks : int
        Early decisions inside a running movement (:meth:`StreamRecognizer._commit_early`):
        the open movement is decoded every ``check_every`` frames; the sign before the
        first boundary is decided once ``settle_checks`` consecutive checks have placed
        that boundary at the same frame (within 2) and it is ``early_frames`` old;
        ``early_frames=0`` decides all signs of a movement at its end. The defaults
        (2, 1, 1), with ``split_penalty`` 100, were chosen on the development sentences
        (docs/continuous.md): against (4, 2, 2) at penalty 200 the 95th percentile of
        the latency of signs followed by a direct transition fell from 11 to 6 frames
        there, at no cost in F1 or WER. Once found, a boundary hardly moved on later
        checks, so waiting for a second check only added its delay.
    """

    off_activity: float = 0.0
    on_activity: float = 0.35
    smooth_frames: int = 3
    close_frames: int = 4
    pad_frames: int = 5
    min_frames: int = 15
    max_frames: int = 450
    split: bool = True
    split_penalty: float = 100.0
    margin_per_frame: float = -10.0
    early_frames: int = 2
    check_every: int = 1
    settle_checks: int = 1

    def __post_init__(self) -> None:
        if not self.off_activity < self.on_activity:
            raise ValueError(f"need off_activity < on_activity, got {self.off_activity}, "
                             f"{self.on_activity}")
        if self.early_frames < 0:
            raise ValueError(f"early_frames must be >= 0, got {self.early_frames}")
        for name in ("smooth_frames", "close_frames", "min_frames", "check_every",
                     "settle_checks"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        if self.pad_frames < 0:
            raise ValueError(f"pad_frames must be >= 0, got {self.pad_frames}")
        if self.max_frames < self.min_frames:
            raise ValueError(f"max_frames ({self.max_frames}) must be >= min_frames "
                             f"({self.min_frames})")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class SignEvent:
    """One recognised sign: frames are stream frame indices, ``end_frame`` inclusive.

    ``decided_at_frame`` is the frame whose arrival decided it; ``score`` the winning
    sign's log-likelihood per frame, ``margin`` its lead over the threshold model per
    frame (>= ``margin_per_frame``).
    """

    sign: str
    start_frame: int
    end_frame: int
    decided_at_frame: int
    score: float
    margin: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)



class StreamNetworks:
    """A recognizer's HMM streams as :class:`HmmNetwork` objects, scored as the model is.

    One stream (the paper's single HMM per sign) or two (``arm_weight``: arm and hand
    HMMs, each on its columns of the per-frame vector). Class and threshold-model
    log-likelihoods are the streams' forward scores summed with the model's weights,
    exactly :meth:`~jsl.recognizer.pipeline.SignRecognizer.score_sequences`. The Viterbi split
    needs one state space: there the streams' states are paired by index (both are
    left-right with the same number of states per sign, trained on the same clips), the
    weighted emissions summed and the first stream's transitions used; a departure that
    only places the boundaries.
    """

    def __init__(self, recognizer: Any):
        k = getattr(recognizer, "n_arm_features_", 0)
        hand = getattr(recognizer, "hand_classifier_", None)
        if hand is None:
            self.parts = [(HmmNetwork(recognizer.classifier_), 1.0, slice(None))]
        else:
            self.parts = [(HmmNetwork(recognizer.classifier_), float(recognizer.arm_weight),
                           slice(0, k)), (HmmNetwork(hand), 1.0, slice(k, None))]
        self.classes = self.parts[0][0].classes

    def log_emissions(self, X: NDArray[np.float64]) -> list[NDArray[np.float64]]:
        """Per stream, the log density of every frame (T, D) under every state: (T, N_s)."""
        return [net.log_emissions(net.standardize(X[:, cols])) for net, _, cols in self.parts]

    def class_loglik(self, E: list[NDArray[np.float64]]) -> NDArray[np.float64]:
        return sum(w * net.class_loglik(e) for (net, w, _), e in zip(self.parts, E))

    def threshold_loglik(self, E: list[NDArray[np.float64]]) -> float:
        return float(sum(w * net.threshold_loglik(e) for (net, w, _), e in zip(self.parts, E)))

    def split(self, E: list[NDArray[np.float64]], penalty: float) -> list[tuple[int, int]]:
        first = self.parts[0][0]
        if len(self.parts) > 1 and any(not np.array_equal(net.offsets, first.offsets)
                                       for net, _, _ in self.parts):
            raise ValueError("the streams' sign models have different state counts")
        return first.split(sum(w * e for (_, w, _), e in zip(self.parts, E)), penalty)


# ---------------------------------------------------------------------------- the spotter

class _Candidate:
    __slots__ = ("below", "boundary", "first", "last_active", "peak", "seen", "start")

    def __init__(self, start: int):
        self.start = start
        self.last_active = start
        self.peak = -np.inf
        self.below = 0
        self.first: int | None = None        # first frame to decode (None: start - pad)
        self.boundary: int | None = None     # the sign boundary the last check found
        self.seen = 0                        # consecutive checks that found it there


class StreamRecognizer:
    """Spots signs in a stream of frames with a fitted :class:`SignRecognizer`.

    Parameters
    ----------
    recognizer : SignRecognizer
        Fitted, ``method="proposed"`` (any ``subset``).
    config : SpotterConfig, optional
    intrinsics : Intrinsics, optional
        The depth camera's; needed when the recognizer uses hand features or measures
        the hand point in depth (``hand_point="measured"``).

    Feed frames with :meth:`push` and call :meth:`flush` at the end of the stream; or
    :meth:`run` a whole recording. Both return lists of :class:`SignEvent`.
    """

    def __init__(self, recognizer: SignRecognizer, config: SpotterConfig | None = None, *,
                 intrinsics: Intrinsics | None = None):
        if not hasattr(recognizer, "classifier_"):
            raise ValueError("StreamRecognizer needs a fitted SignRecognizer")
        if recognizer.method != "proposed":
            raise ValueError(f"streaming supports the proposed method's models, not "
                             f"{recognizer.method!r}")
        self.recognizer = recognizer
        self.config = config if config is not None else SpotterConfig()
        self.intrinsics = intrinsics
        self.feature_config = recognizer.features
        self.uses_hand = recognizer.subset in ("both", "hand")
        #: Depth frames are needed for the hand features or the measured hand points.
        self.uses_depth = self.uses_hand or self.feature_config.hand_point == "measured"
        if self.uses_depth and intrinsics is None:
            raise ValueError("this model measures the hands in depth: give the depth "
                             "camera's intrinsics")
        self.network = StreamNetworks(recognizer)
        self.reset()

    def reset(self) -> None:
        """Forget the stream (the next frame is frame 0)."""
        self.frame = 0
        self._base = 0                       # stream index of the buffer's first frame
        self._skeleton: list[NDArray[np.float32]] = []
        self._tracking: list[NDArray[np.uint8]] = []
        self._hand: list[NDArray[np.float32]] = []
        self._hand_valid: list[NDArray[np.bool_]] = []
        self._points: list[NDArray[np.float64]] = []
        self._activity: list[float] = []
        self._last_joint = np.zeros((20, 3))
        self._seen = np.zeros(20, bool)
        self._width_sum = 0.0
        self._width_n = 0
        self._last_angle = [UP_RAD] * len(HANDS)
        self._candidate: _Candidate | None = None

    @property
    def in_movement(self) -> bool:
        """True while a candidate movement is open (its signs are not decided yet)."""
        return self._candidate is not None

    # ------------------------------------------------------------------ per frame
    def _activity_of(self, skeleton_m: NDArray[np.floating], valid: NDArray[np.bool_]) -> float:
        self._last_joint[valid] = skeleton_m[valid]
        self._seen |= valid
        if valid[list(_SHOULDERS)].all():
            self._width_sum += float(np.linalg.norm(skeleton_m[_SHOULDERS[0]]
                                                    - skeleton_m[_SHOULDERS[1]]))
            self._width_n += 1
        needed = [_HIP, *HAND_JOINTS]
        if self._width_n == 0 or not self._seen[needed].all():
            return -np.inf
        width = max(self._width_sum / self._width_n, 1e-3)
        hip_y = self._last_joint[_HIP, 1]
        return float(max(self._last_joint[j, 1] - hip_y for j in HAND_JOINTS) / width)

    def push(self, skeleton_m: NDArray[np.floating], tracking_state: NDArray[np.integer],
             depth_mm: NDArray[np.uint16] | None = None,
             user_mask: NDArray[np.bool_] | None = None) -> list[SignEvent]:
        """Process one frame; return the signs it decides (usually none).

        ``skeleton_m`` (20, 3) metres and ``tracking_state`` (20,) of the frame;
        ``depth_mm`` (H, W) uint16 and ``user_mask`` (H, W) bool when the model uses
        hand features.
        """
        sk = np.asarray(skeleton_m, dtype=np.float32)
        ts = np.asarray(tracking_state, dtype=np.uint8)
        if sk.shape != (20, 3) or ts.shape != (20,):
            raise ValueError(f"frame {self.frame}: expected skeleton (20, 3) and tracking "
                             f"(20,), got {sk.shape} and {ts.shape}")
        cfg = self.feature_config
        valid = joint_validity(sk[None], ts[None], min_state=cfg.min_state)[0]
        self._trim()
        self._skeleton.append(sk)
        self._tracking.append(ts)
        if self.uses_depth:
            if depth_mm is None:
                raise ValueError(f"frame {self.frame}: this model needs the depth frame")
            self._hand_valid.append(self._hand_descriptors(depth_mm, user_mask, sk, valid))
        a = self._activity_of(sk.astype(np.float64), valid)
        self._activity.append(a)
        window = self._activity[-self.config.smooth_frames:]
        smoothed = float(np.mean(window)) if np.isfinite(window).all() else -np.inf
        events = self._step(smoothed)
        self.frame += 1
        return events

    def _hand_descriptors(self, depth_mm: NDArray[np.uint16], user_mask: NDArray[np.bool_] | None,
                          sk: NDArray[np.float32], valid: NDArray[np.bool_]) -> NDArray[np.bool_]:
        cfg = self.feature_config
        intr = self.intrinsics
        out = np.zeros((len(HANDS), n_descriptor_features(cfg.n_blocks, cfg.descriptor, cfg.n_bins)), np.float32)
        points = np.full((len(HANDS), 3), np.nan)
        elbows = self._last_joint[list(ELBOW_JOINTS)].copy()
        now = valid[list(ELBOW_JOINTS)]
        elbows[now] = sk[list(ELBOW_JOINTS)][now]
        known = self._seen[list(ELBOW_JOINTS)] | now
        measured = hand_frame(np.asarray(depth_mm), user_mask if cfg.use_user_mask else None,
                              sk.astype(np.float64), valid, intr.project(elbows), known,
                              self._last_angle, intr, cfg, out=out, points_out=points)
        self._hand.append(out)
        self._points.append(points)
        return measured

    def _trim(self) -> None:
        """Drop buffered frames no candidate can reach any more."""
        keep_from = self.frame - self.config.pad_frames
        if self._candidate is not None:
            keep_from = min(keep_from, self._candidate.start - self.config.pad_frames)
        drop = keep_from - self._base
        if drop > 64:                       # in chunks: list slicing is O(n)
            for buf in (self._skeleton, self._tracking, self._hand, self._hand_valid,
                        self._points):
                del buf[:drop]
            self._activity = self._activity[drop:]
            self._base += drop

    def _step(self, a: float) -> list[SignEvent]:
        cfg = self.config
        t = self.frame
        cand = self._candidate
        if cand is None:
            if a > cfg.off_activity:
                cand = self._candidate = _Candidate(t)
                cand.peak = a
            return []
        if a > cfg.off_activity:
            cand.last_active = t
            cand.below = 0
            cand.peak = max(cand.peak, a)
        else:
            cand.below += 1
        if cand.below >= cfg.close_frames or t - cand.start + 1 >= cfg.max_frames:
            self._candidate = None
            if cand.peak < cfg.on_activity or cand.last_active - cand.start + 1 < cfg.min_frames:
                return []
            end = min(cand.last_active + cfg.pad_frames, t)
            return self._decode(self._first(cand), end, decided_at=t)
        if cand.below == 0 and cfg.split and cfg.early_frames:
            return self._commit_early(cand, t)
        return []

    def _first(self, cand: _Candidate) -> int:
        if cand.first is not None:
            return cand.first
        return max(cand.start - self.config.pad_frames, self._base, 0)

    def _commit_early(self, cand: _Candidate, t: int) -> list[SignEvent]:
        """Report the first sign of a running movement once its end is settled.

        Every ``check_every`` frames the open movement is decoded (step 2); when two
        consecutive checks place the first sign boundary at the same frame (within 2) and
        at least ``early_frames`` before now, the sign before it is decided and the
        movement continues from the boundary.
        """
        cfg = self.config
        first = self._first(cand)
        if t - first + 1 < 2 * cfg.min_frames + cfg.early_frames or (t - first) % cfg.check_every:
            return []
        pieces = self.network.split(self._emissions(first, t), cfg.split_penalty)
        # a boundary nearer the start than a sign's shortest length ends no sign (it cuts
        # off the leading rest): the first boundary after it counts
        cuts = [a for a, _ in pieces[1:] if a >= cfg.min_frames]
        if not cuts:
            cand.boundary, cand.seen = None, 0
            return []
        b = first + cuts[0]
        same = cand.boundary is not None and abs(b - cand.boundary) <= 2
        cand.seen = cand.seen + 1 if same else 1
        cand.boundary = b
        if cand.seen < cfg.settle_checks or t - b < cfg.early_frames:
            return []
        cand.first, cand.boundary, cand.seen = b, None, 0
        return self._decode_piece(first, b - 1, decided_at=t)

    def flush(self) -> list[SignEvent]:
        """End of stream: decide an open candidate with the frames there are."""
        cand = self._candidate
        if cand is None or self.frame == 0:
            return []
        self._candidate = None
        cfg = self.config
        if cand.peak < cfg.on_activity or cand.last_active - cand.start + 1 < cfg.min_frames:
            return []
        return self._decode(self._first(cand), self.frame - 1, decided_at=self.frame - 1)

    def run(self, recording: Recording) -> list[SignEvent]:
        """Every frame of ``recording`` through :meth:`push`, then :meth:`flush`."""
        self.reset()
        return list(self.iter_events(recording))

    def iter_events(self, recording: Recording) -> Iterator[SignEvent]:
        """Like :meth:`run`, yielding each event as soon as its frame is pushed."""
        if self.uses_depth and recording.depth_mm is None:
            raise ValueError(f"{recording.source}: this model measures the hands in depth "
                             "and the recording has no depth")
        depth, mask = recording.depth_mm, recording.user_mask
        yield from self.iter_frames(
            (recording.skeleton_m[t], recording.tracking_state[t],
             None if depth is None else depth[t], None if mask is None else mask[t])
            for t in range(recording.n_frames))

    def iter_frames(self, frames: Iterable[tuple[Any, ...]]) -> Iterator[SignEvent]:
        """Push every frame of ``frames`` (the arguments of :meth:`push`: skeleton,
        tracking state, depth, mask), then :meth:`flush`; yield each event as decided.

        ``frames`` may be lazy, e.g. a :class:`jsl.core.recording.FrameReader`, so a
        recording of any length streams in bounded memory.
        """
        for frame in frames:
            yield from self.push(*frame)
        yield from self.flush()

    # ------------------------------------------------------------------ decoding
    def clip_features(self, start: int, end: int) -> FrameFeatures:
        """Features of stream frames ``start .. end`` (inclusive) cut out as one recording.

        Equal to ``extract_frames`` on that cut (see the module docstring for the
        exceptions). The frames must still be buffered (true right after the
        :meth:`push` that decided an event covering them).
        """
        a, b = start - self._base, end - self._base + 1
        if a < 0 or b > len(self._skeleton) or a >= b:
            raise ValueError(f"frames {start}-{end} are not buffered (have {self._base}-"
                             f"{self._base + len(self._skeleton) - 1})")
        n = b - a
        hand = np.stack(self._hand[a:b]) if self.uses_hand else None
        hand_valid = (np.stack(self._hand_valid[a:b]) if self.uses_hand
                      else np.zeros((n, len(HANDS)), bool))
        points = np.stack(self._points[a:b]) if self.uses_depth else None
        return proposed_frames(np.stack(self._skeleton[a:b]), np.stack(self._tracking[a:b]),
                               hand, hand_valid, points, self.feature_config,
                               source=f"<stream {start}-{end}>")

    def _emissions(self, start: int, end: int) -> list[NDArray[np.float64]]:
        ff = self.clip_features(start, end)
        return self.network.log_emissions(self.recognizer.transform_sequences([ff])[0])

    def _decode(self, start: int, end: int, *, decided_at: int) -> list[SignEvent]:
        cfg = self.config
        pieces = [(start, end)]
        whole = None
        if cfg.split and end - start + 1 >= 2 * cfg.min_frames:
            whole = self._emissions(start, end)
            pieces = [(start + a, start + b)
                      for a, b in self.network.split(whole, cfg.split_penalty)]
        events = []
        for a, b in pieces:
            E = whole if whole is not None and (a, b) == (start, end) else None
            events += self._decode_piece(a, b, decided_at=decided_at, emissions=E)
        return events

    def _decode_piece(self, a: int, b: int, *, decided_at: int,
                      emissions: list[NDArray[np.float64]] | None = None) -> list[SignEvent]:
        """Step 3 for frames ``a .. b``: the best sign, if it passes the threshold model."""
        n = b - a + 1
        if n < self.config.min_frames:
            return []
        E = self._emissions(a, b) if emissions is None else emissions
        ll = self.network.class_loglik(E)
        k = int(np.argmax(ll))
        if self.network.classes[k] == GARBAGE:       # the garbage model explains it best
            return []
        margin = (ll[k] - self.network.threshold_loglik(E)) / n
        if margin < self.config.margin_per_frame:
            return []
        return [SignEvent(str(self.network.classes[k]), a, b, decided_at, float(ll[k] / n),
                          float(margin))]
