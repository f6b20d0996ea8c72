"""Skeleton-tracking noise: ground-truth joints to what a Kinect v1 tracker reports.

The model's structure is that of ``shared/reference/kinect_models.md`` §4.5 (an
estimate built on Livingston et al. 2012, Wang et al. 2015, Obdržálek et al. 2012,
the SDK's INFERRED behaviour and left/right swaps); its defaults are calibrated on
real Kinect v1 SDK skeletons, MSRC-12 (30 people, 591 recordings; the statistics
are in ``assets/fidelity/kinect_v1_skeleton.json``, see :mod:`jsl.fidelity.skeleton`),
so that **level 1 is a real Kinect v1**. Components, in the order they are applied:

1. **Bias**: per sequence and joint, N(0, s_b) per axis; s_b = 4 mm for the torso,
   hips, head, shoulders, ankles and feet, 6 mm for elbows, knees, wrists and
   hands (real hip separations vary by ~1 % between recordings). The
   three hip joints also get the constant offset ``hip_offset_mm`` (0 by default:
   the joint sites already sit where the tracker puts them).
2. **Jitter**: AR(1) per joint and axis, e_t = a·e_{t−1} + sqrt(1 − a²)·ε_t,
   stationary (e_0 is drawn at the stationary spread), scaled by σ_j·(z/2 m)^p
   (z = the joint's true depth, p = 2 for structured light) and by 1.2 on the depth
   axis. a = 0.98 at 30 Hz (a correlation time of 1.6 s: the tracker's error
   wanders slowly; at another rate a = 0.98^(30/fps)). The innovations ε are a
   Gaussian scale mixture: 10 % of joint-frames 5 times wider (rescaled to unit
   variance), which gives the real heavy tail (95th percentile of a still joint's
   step 4.4x its median). σ_j at 2 m: HIP_CENTER 0.95 mm, SPINE and hips 1.05,
   SHOULDER_CENTER 1.45, shoulders 1.55, HEAD 2.0, knees 1.15 mm (in the ratios of
   each joint's real median step while the torso is at rest); ankles 1.9 and feet
   2.35 mm (below their real steps at rest, which include kicks); elbows 1.9, wrists
   2.8, hands 3.5 mm (arms move in every real recording: the ratios of §4.5 to the
   torso are kept). Real still-torso steps (HIP_CENTER, SPINE, SHOULDER_CENTER at
   2.9 m): median 0.45 mm, 95th percentile 2.0 mm.
   **Pose-dependent arm error**: the real tracker's error depends on the pose, so
   bone lengths vary within a sequence while a still joint stays still. Each arm
   joint's error is a smooth random function of how far that side's hand has
   travelled (metres of path since the first frame; it decorrelates over
   ``pose_error_travel_m`` = 0.5 m), so it changes only while the arm moves. Along
   the arm the errors form a chain: the shoulder's error u_s, the elbow's u_s + u_e,
   the wrist's u_s + u_e + u_w, the hand's that plus u_h, each u an independent
   function of per-axis spread ``pose_error_mm`` = (S, E, W, H) at 2 m (growing with
   depth squared like the jitter), so that each bone gets its own length wobble
   (shoulder separation from u_s of both sides, upper arm from u_e, forearm from
   u_w). Each function is centred on the sequence (its constant part would be a
   second per-sequence bias, and real bone lengths vary little between recordings).
   Fitted to MSRC-12's bone-length spread within a sequence (seed 100).
3. **Outliers**: each tracked joint-frame, with probability 0.17 %, is replaced by
   the true position plus a spike in a uniform direction, 10-30 cm long
   (single-frame spikes; real torso joints jump > 10 cm in 0.33 % of frames).
4. **Inferred joints**: where ``visible`` is False (occluded or out of view) or
   during a short random dropout (rate 0.05 per joint per second, 0.1-0.3 s),
   the state is INFERRED and the position is held at the last tracked report
   plus a decaying trend: after k frames, p = p_last + g·v·(ρ + ρ² + … + ρ^k),
   v = the last tracked per-frame velocity, g = 0.5, ρ = 0.8 at 30 Hz (adapted
   like a). A joint never tracked yet reports its noisy position (the tracker's
   body-model guess). A frame where no joint is visible is NOT_TRACKED for all
   joints (the skeleton is lost), positions held likewise.
5. **Left/right swaps**: with probability 5 % per sequence, the elbows, wrists
   and hands (positions and states) swap sides for 0.07-0.2 s at a random time.

MSRC-12 stores no tracking states, so the dropout and swap rates keep the
estimates of §4.5. Not modelled: latency, hands snapping onto the torso surface.

``level`` scales every magnitude (bias, jitter, hip offset, spike length) and
every probability or rate (outliers, dropouts, swaps; capped at 1). The error of
an inferred joint, held position minus truth, is faded in by min(level, 1).
``level = 0`` is a perfect tracker: positions equal the input (bit-identical as
float32), states still say which joints are not visible (INFERRED) and which
frames have no visible joint (NOT_TRACKED). Random numbers for the Gaussian
components are drawn the same way whatever ``level`` is, so with one seed the
bias and jitter scale exactly linearly (the jitter's tail shape,
``jitter_tail_prob`` and ``jitter_tail_factor``, does not depend on ``level``).

The model used before the calibration (the §4.5 estimates: jitter 4-15 mm, a = 0.6,
2 % spikes, hip offset 30 mm up and forward) is the preset ``"legacy"``
(:meth:`SkeletonNoise.preset`); no level of the calibrated model reproduces it (its
still-joint steps are ~20x the real ones, its positions wander ~4x as far).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import INFERRED, JOINTS, NOT_TRACKED, TRACKED
from jsl.core.sensors import SKELETON_NOISE_PRESETS  # names accepted by SkeletonNoise.preset

__all__ = ["SkeletonNoise", "SWAP_PAIRS", "SKELETON_NOISE_PRESETS"]

_N_JOINTS = len(JOINTS)

#: Joint groups for the per-joint bias defaults.
_GROUP: dict[str, str] = {
    "HIP_CENTER": "torso", "SPINE": "torso", "SHOULDER_CENTER": "torso",
    "HIP_LEFT": "torso", "HIP_RIGHT": "torso",
    "HEAD": "head", "SHOULDER_LEFT": "head", "SHOULDER_RIGHT": "head",
    "ELBOW_LEFT": "elbow", "ELBOW_RIGHT": "elbow",
    "WRIST_LEFT": "wrist", "WRIST_RIGHT": "wrist",
    "HAND_LEFT": "hand", "HAND_RIGHT": "hand",
    "KNEE_LEFT": "knee", "KNEE_RIGHT": "knee",
    "ANKLE_LEFT": "foot", "ANKLE_RIGHT": "foot", "FOOT_LEFT": "foot", "FOOT_RIGHT": "foot",
}
_BIAS_MM = {"torso": 4.0, "head": 4.0, "elbow": 6.0, "knee": 6.0,
            "wrist": 6.0, "hand": 6.0, "foot": 4.0}
#: Calibrated jitter sigma at 2 m per joint, mm (module docstring, component 2).
_JITTER_MM = {"HIP_CENTER": 0.95, "SPINE": 1.05, "SHOULDER_CENTER": 1.45, "HEAD": 2.0,
              "SHOULDER_LEFT": 1.55, "SHOULDER_RIGHT": 1.55, "HIP_LEFT": 1.05, "HIP_RIGHT": 1.05,
              "ELBOW_LEFT": 1.9, "ELBOW_RIGHT": 1.9, "WRIST_LEFT": 2.8, "WRIST_RIGHT": 2.8,
              "HAND_LEFT": 3.5, "HAND_RIGHT": 3.5, "KNEE_LEFT": 1.15, "KNEE_RIGHT": 1.15,
              "ANKLE_LEFT": 1.9, "ANKLE_RIGHT": 1.9, "FOOT_LEFT": 2.35, "FOOT_RIGHT": 2.35}
#: The §4.5 estimates (the ``"legacy"`` preset), by group, mm.
_LEGACY_BIAS_MM = {"torso": 20.0, "head": 20.0, "elbow": 30.0, "knee": 30.0,
                   "wrist": 40.0, "hand": 40.0, "foot": 40.0}
_LEGACY_JITTER_MM = {"torso": 4.0, "head": 5.0, "elbow": 8.0, "wrist": 12.0, "hand": 15.0,
                     "knee": 10.0, "foot": 15.0}
_HIPS = ("HIP_CENTER", "HIP_LEFT", "HIP_RIGHT")
#: Per side: the arm chain (shoulder, elbow, wrist, hand) whose pose-dependent error
#: is driven by the hand's travel (component 2, pose-dependent arm error).
_ARM_CHAINS: tuple[tuple[int, ...], ...] = tuple(
    tuple(JOINTS.index(f"{part}_{side}") for part in ("SHOULDER", "ELBOW", "WRIST", "HAND"))
    for side in ("LEFT", "RIGHT"))
#: Knots of the pose-error function per decorrelation travel, and its smoothing width
#: in knots (a Gaussian kernel of unit gain on white noise).
_POSE_KNOTS_PER_TRAVEL = 4
_POSE_KERNEL_KNOTS = 2.0

#: Joints exchanged by a left/right swap, as (left, right) index pairs.
SWAP_PAIRS: tuple[tuple[int, int], ...] = tuple(
    (JOINTS.index(f"{part}_LEFT"), JOINTS.index(f"{part}_RIGHT"))
    for part in ("ELBOW", "WRIST", "HAND"))


def _per_joint(values: dict[str, float]) -> tuple[float, ...]:
    """Per-joint tuple from a table keyed by joint name or by :data:`_GROUP` group."""
    return tuple(values[name] if name in values else values[_GROUP[name]] for name in JOINTS)


def _check_range(name: str, pair: tuple[float, float]) -> None:
    if len(pair) != 2 or not 0 <= pair[0] <= pair[1]:
        raise ValueError(f"{name} must be (low, high) with 0 <= low <= high, got {pair}")


@dataclass(frozen=True, slots=True)
class SkeletonNoise:
    """Kinect v1 skeleton-tracking error model (see the module docstring).

    Per-joint tuples have 20 entries in the order of
    :data:`jsl.core.recording.JOINTS`.

    Parameters
    ----------
    level
        Overall severity: multiplies every magnitude and probability; 0 = perfect.
    bias_sigma_mm
        Per-sequence bias, standard deviation per axis, mm (§4.5 s_b).
    hip_offset_mm
        Constant (X, Y, Z) skeleton-space offset of the three hip joints, mm
        (§4.5 "hips +30 mm up/forward"; forward = towards the sensor, −Z).
    jitter_sigma_mm
        Stationary jitter per axis at ``jitter_ref_depth_m``, mm.
    jitter_ref_depth_m, jitter_depth_power
        Jitter grows as (z / ref)^power; power 2 for Kinect v1, 1 for v2 (§4.5).
    jitter_depth_axis_factor
        Extra factor on the Z (depth) axis.
    jitter_ar_coeff
        Lag-one autocorrelation of the jitter at ``ref_fps``.
    jitter_tail_prob, jitter_tail_factor
        Fraction of joint-frames whose jitter innovation is ``jitter_tail_factor``
        times wider (heavy tails; 0 = Gaussian).
    ref_fps
        Frame rate at which ``jitter_ar_coeff`` and ``hold_decay`` hold.
    outlier_prob
        Per joint and frame probability of a spike.
    outlier_range_mm
        (shortest, longest) spike length, mm; uniform in between.
    dropout_rate_hz
        Short INFERRED dropouts of visible joints, per joint per second.
    dropout_duration_s
        (shortest, longest) dropout, seconds.
    swap_prob
        Probability per sequence of one left/right arm swap.
    swap_duration_s
        (shortest, longest) swap, seconds.
    hold_trend_gain, hold_decay
        Extrapolation of held (inferred) joints: g and ρ of the module docstring.
    pose_error_mm
        Per-axis spread at ``jitter_ref_depth_m`` of the pose-dependent arm error's
        links (shoulder, elbow, wrist, hand), mm; (0, 0, 0, 0) = none (the legacy
        model).
    pose_error_travel_m
        Hand travel over which the pose-dependent error decorrelates, metres.
    """

    level: float = 1.0
    bias_sigma_mm: tuple[float, ...] = _per_joint(_BIAS_MM)
    hip_offset_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    jitter_sigma_mm: tuple[float, ...] = _per_joint(_JITTER_MM)
    jitter_ref_depth_m: float = 2.0
    jitter_depth_power: float = 2.0
    jitter_depth_axis_factor: float = 1.2
    jitter_ar_coeff: float = 0.98
    jitter_tail_prob: float = 0.1
    jitter_tail_factor: float = 5.0
    ref_fps: float = 30.0
    outlier_prob: float = 0.0017
    outlier_range_mm: tuple[float, float] = (100.0, 300.0)
    dropout_rate_hz: float = 0.05
    dropout_duration_s: tuple[float, float] = (0.1, 0.3)
    swap_prob: float = 0.05
    swap_duration_s: tuple[float, float] = (0.07, 0.2)
    hold_trend_gain: float = 0.5
    hold_decay: float = 0.8
    pose_error_mm: tuple[float, float, float, float] = (12.0, 7.0, 20.0, 0.0)
    pose_error_travel_m: float = 0.5

    def __post_init__(self) -> None:
        for name in ("bias_sigma_mm", "jitter_sigma_mm", "hip_offset_mm", "outlier_range_mm",
                     "dropout_duration_s", "swap_duration_s", "pose_error_mm"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        if not self.level >= 0:
            raise ValueError(f"level must be >= 0, got {self.level}")
        for name in ("bias_sigma_mm", "jitter_sigma_mm"):
            values = getattr(self, name)
            if len(values) != _N_JOINTS or min(values) < 0:
                raise ValueError(f"{name} needs {_N_JOINTS} non-negative values, got {values}")
        if len(self.pose_error_mm) != 4 or min(self.pose_error_mm) < 0:
            raise ValueError(f"pose_error_mm needs 4 non-negative values (shoulder, elbow, "
                             f"wrist, hand), got {self.pose_error_mm}")
        if len(self.hip_offset_mm) != 3:
            raise ValueError(f"hip_offset_mm needs 3 values, got {self.hip_offset_mm}")
        for name in ("outlier_prob", "swap_prob", "jitter_tail_prob"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        for name in ("jitter_ar_coeff", "hold_decay"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(f"{name} must be in [0, 1), got {getattr(self, name)}")
        for name in ("jitter_ref_depth_m", "ref_fps", "jitter_tail_factor",
                     "pose_error_travel_m"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        for name in ("jitter_depth_power", "jitter_depth_axis_factor", "dropout_rate_hz",
                     "hold_trend_gain"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("outlier_range_mm", "dropout_duration_s", "swap_duration_s"):
            _check_range(name, getattr(self, name))

    # ------------------------------------------------------------------ public

    @classmethod
    def preset(cls, name: str = "kinect_v1", level: float = 1.0) -> SkeletonNoise:
        """A named model at ``level``: ``"kinect_v1"`` (the calibrated defaults) or
        ``"legacy"`` (the estimates used before the calibration; module docstring).

        Raises
        ------
        ValueError
            For an unknown name; the message lists :data:`SKELETON_NOISE_PRESETS`.
        """
        if name == "kinect_v1":
            return cls(level=level)
        if name == "legacy":
            return cls(level=level, bias_sigma_mm=_per_joint(_LEGACY_BIAS_MM),
                       hip_offset_mm=(0.0, 30.0, -30.0),
                       jitter_sigma_mm=_per_joint(_LEGACY_JITTER_MM),
                       jitter_depth_axis_factor=1.5, jitter_ar_coeff=0.6,
                       jitter_tail_prob=0.0, jitter_tail_factor=1.0, outlier_prob=0.02,
                       pose_error_mm=(0.0, 0.0, 0.0, 0.0))
        raise ValueError(f"unknown skeleton-noise preset {name!r}; presets: "
                         f"{', '.join(SKELETON_NOISE_PRESETS)}")

    def apply(self, joints_m: NDArray[np.floating], visible: NDArray[np.bool_], *,
              fps: float, rng: np.random.Generator
              ) -> tuple[NDArray[np.float32], NDArray[np.uint8]]:
        """Corrupt a ground-truth joint sequence the way a Kinect v1 tracker would.

        Parameters
        ----------
        joints_m
            (T, 20, 3) true joint positions, SDK skeleton space, metres.
        visible
            (T, 20) bool, False where the joint is occluded or outside the image.
        fps
            Frame rate of the sequence (adapts the temporal correlations).
        rng
            Source of all randomness.

        Returns
        -------
        noisy_joints_m : numpy.ndarray
            (T, 20, 3) float32 reported positions.
        tracking_state : numpy.ndarray
            (T, 20) uint8: 0 not tracked, 1 inferred, 2 tracked.
        """
        truth, vis = self._check_inputs(joints_m, visible, fps)
        frame_seen = vis.any(axis=1)
        if self.level == 0:
            return truth.astype(np.float32), self._states(vis, frame_seen)

        lvl = float(self.level)
        hold_weight = min(lvl, 1.0)
        a = self.jitter_ar_coeff ** (self.ref_fps / fps)
        rho = self.hold_decay ** (self.ref_fps / fps)
        n_frames = truth.shape[0]

        # 1-2. bias, hip offset, AR(1) jitter and the pose-dependent arm error: drawn
        # identically at every level.
        bias_m = rng.standard_normal((_N_JOINTS, 3)) * (
            np.asarray(self.bias_sigma_mm)[:, None] * 1e-3)
        bias_m[[JOINTS.index(h) for h in _HIPS]] += np.asarray(self.hip_offset_mm) * 1e-3
        jitter_m = self._unit_ar1(rng, n_frames, a) * self._jitter_scale_m(truth)
        noisy = truth + lvl * (bias_m + jitter_m + self._pose_error_m(rng, truth))

        # 3. single-frame spikes.
        spike = rng.random((n_frames, _N_JOINTS)) < min(1.0, lvl * self.outlier_prob)
        direction = rng.standard_normal((n_frames, _N_JOINTS, 3))
        direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
        length_m = rng.uniform(*self.outlier_range_mm, (n_frames, _N_JOINTS)) * 1e-3
        noisy = np.where(spike[..., None], truth + lvl * length_m[..., None] * direction, noisy)

        # 4. inferred joints: occluded (lost frames included) and random dropouts.
        tracked = vis & ~self._dropouts(rng, n_frames, fps, lvl)
        held = self._hold(noisy, tracked, rho)
        report = np.where(tracked[..., None], noisy, truth + hold_weight * (held - truth))
        states = self._states(tracked, frame_seen)

        # 5. left/right arm swap (drawn at every level, like the rest).
        swap_u = rng.random(2)
        swap_len_s = rng.uniform(*self.swap_duration_s)
        if swap_u[0] < min(1.0, lvl * self.swap_prob):
            t0 = int(swap_u[1] * n_frames)
            t1 = min(n_frames, t0 + max(1, round(swap_len_s * fps)))
            left, right = (list(side) for side in zip(*SWAP_PAIRS))
            report[t0:t1, left + right] = report[t0:t1, right + left]
            states[t0:t1, left + right] = states[t0:t1, right + left]
        return report.astype(np.float32), states

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready parameters; per-joint tuples become ``{joint name: value}``."""
        out: dict[str, Any] = {"model": type(self).__name__}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ("bias_sigma_mm", "jitter_sigma_mm"):
                value = dict(zip(JOINTS, value))
            elif isinstance(value, tuple):
                value = list(value)
            out[f.name] = value
        return out

    # ------------------------------------------------------------------ parts

    @staticmethod
    def _check_inputs(joints_m: NDArray[np.floating], visible: NDArray[np.bool_], fps: float
                      ) -> tuple[NDArray[np.floating], NDArray[np.bool_]]:
        truth = np.asarray(joints_m)
        if truth.ndim != 3 or truth.shape[1:] != (_N_JOINTS, 3) or truth.shape[0] < 1:
            raise ValueError(f"joints_m must have shape (T, {_N_JOINTS}, 3), got {truth.shape}")
        if not np.issubdtype(truth.dtype, np.floating) or not np.isfinite(truth).all():
            raise ValueError("joints_m must be finite floating-point metres")
        vis = np.asarray(visible)
        if vis.shape != truth.shape[:2] or vis.dtype != np.bool_:
            raise ValueError(f"visible must be bool of shape {truth.shape[:2]}, got "
                             f"{vis.dtype} {vis.shape}")
        if not (np.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be positive, got {fps}")
        return truth, vis

    @staticmethod
    def _states(tracked: NDArray[np.bool_], frame_seen: NDArray[np.bool_]) -> NDArray[np.uint8]:
        """TRACKED / INFERRED per joint; NOT_TRACKED for frames with no visible joint."""
        states = np.where(tracked, TRACKED, INFERRED).astype(np.uint8)
        states[~frame_seen] = NOT_TRACKED
        return states

    def _unit_ar1(self, rng: np.random.Generator, n_frames: int, a: float) -> NDArray[np.float64]:
        """Stationary unit-variance AR(1) noise (T, 20, 3) with lag-one correlation ``a``.

        With ``jitter_tail_prob`` > 0 the innovations are a Gaussian scale mixture: each
        joint-frame's is ``jitter_tail_factor`` times wider with that probability,
        rescaled to unit variance overall.
        """
        innovations = rng.standard_normal((n_frames, _N_JOINTS, 3))
        q, k = self.jitter_tail_prob, self.jitter_tail_factor
        if q > 0:
            wide = rng.random((n_frames, _N_JOINTS)) < q
            innovations *= np.where(wide, k, 1.0)[..., None] / np.sqrt(1.0 - q + q * k * k)
        c = np.sqrt(1.0 - a * a)
        # y_t = a·y_{t−1} + c·w_t with y_0 = w_0 (stationary start): zi = (1 − c)·w_0.
        zi = ((1.0 - c) * innovations[0])[None]
        from scipy.signal import lfilter   # here: importing scipy.signal costs ~0.7 s per worker
        out, _ = lfilter([c], [1.0, -a], innovations, axis=0, zi=zi)
        return out

    def _jitter_scale_m(self, truth: NDArray[np.floating]) -> NDArray[np.float64]:
        """Per-axis jitter standard deviation (T, 20, 3), metres."""
        depth_ratio = np.clip(truth[..., 2], 0.0, None) / self.jitter_ref_depth_m
        sigma_m = np.asarray(self.jitter_sigma_mm) * 1e-3 * depth_ratio ** self.jitter_depth_power
        axis = np.array([1.0, 1.0, self.jitter_depth_axis_factor])
        return sigma_m[..., None] * axis

    def _pose_error_m(self, rng: np.random.Generator, truth: NDArray[np.floating]
                      ) -> NDArray[np.float64]:
        """The pose-dependent arm error (T, 20, 3), metres (module docstring, component 2).

        Per side and link, a unit-variance random function of the hand's travel:
        white noise on knots ``pose_error_travel_m / 4`` apart, smoothed by a Gaussian
        of unit gain, read by linear interpolation; the links are summed along the
        chain shoulder -> hand and scaled like the jitter with depth. Each link's
        function is centred on the sequence.
        """
        out = np.zeros(truth.shape, np.float64)
        if not any(self.pose_error_mm):
            return out
        spacing_m = self.pose_error_travel_m / _POSE_KNOTS_PER_TRAVEL
        half = int(np.ceil(3 * _POSE_KERNEL_KNOTS))
        kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / _POSE_KERNEL_KNOTS) ** 2)
        kernel /= np.sqrt(np.sum(kernel ** 2))
        link_m = np.asarray(self.pose_error_mm)[:, None] * 1e-3
        for chain in _ARM_CHAINS:
            hand = truth[:, chain[-1]]
            travel = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(hand, axis=0),
                                                                     axis=1))]) / spacing_m
            n_knots = int(travel[-1]) + 2
            white = rng.standard_normal((n_knots + 2 * half, len(chain), 3))
            knots = np.stack([np.convolve(white[:, j, k], kernel, mode="valid")
                              for j in range(len(chain)) for k in range(3)], axis=-1)
            knots = knots.reshape(n_knots, len(chain), 3)
            i = np.minimum(travel.astype(int), n_knots - 2)
            f = (travel - i)[:, None, None]
            links = (1.0 - f) * knots[i] + f * knots[i + 1]
            links -= links.mean(axis=0)      # the per-sequence part is the bias's
            depth_ratio = np.clip(truth[:, chain, 2], 0.0, None) / self.jitter_ref_depth_m
            out[:, chain] = (np.cumsum(links * link_m, axis=1)
                             * (depth_ratio ** self.jitter_depth_power)[..., None])
        return out

    def _dropouts(self, rng: np.random.Generator, n_frames: int, fps: float, lvl: float
                  ) -> NDArray[np.bool_]:
        """(T, 20) mask of short random dropouts (Poisson events per joint)."""
        rate = lvl * self.dropout_rate_hz * n_frames / fps
        counts = rng.poisson(rate, _N_JOINTS)
        joint = np.repeat(np.arange(_N_JOINTS), counts)
        start = rng.integers(0, n_frames, joint.size)
        length = np.maximum(1, np.rint(rng.uniform(*self.dropout_duration_s, joint.size) * fps))
        edges = np.zeros((n_frames + 1, _N_JOINTS), np.int32)
        np.add.at(edges, (start, joint), 1)
        np.add.at(edges, (np.minimum(start + length.astype(int), n_frames), joint), -1)
        return np.cumsum(edges[:-1], axis=0) > 0

    def _hold(self, noisy: NDArray[np.float64], tracked: NDArray[np.bool_], rho: float
              ) -> NDArray[np.float64]:
        """Positions a tracker reports for untracked joints: last tracked + decaying trend."""
        held = noisy.copy()
        position = noisy[0].copy()
        step = np.zeros((_N_JOINTS, 3))
        seen = np.zeros(_N_JOINTS, bool)
        was_tracked = np.zeros(_N_JOINTS, bool)
        for t in range(noisy.shape[0]):  # vectorised over joints; T is a few hundred
            tr = tracked[t]
            if not tr.all():
                lost = ~tr
                step[lost] *= rho
                position[lost] += step[lost]
                held[t, lost & seen] = position[lost & seen]
            if tr.any():
                velocity = noisy[t] - noisy[t - 1] if t else np.zeros((_N_JOINTS, 3))
                step[tr] = np.where((was_tracked[tr])[:, None],
                                    self.hold_trend_gain * velocity[tr], 0.0)
                position[tr] = noisy[t, tr]
                seen |= tr
            was_tracked = tr
        return held
