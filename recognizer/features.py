"""Per-recording feature extraction: the stages wired per frame and per recording.

:func:`extract_frames` turns one :class:`~jsl.core.recording.Recording` into
:class:`~jsl.recognizer.frames.FrameFeatures`: per-frame arm features, raw per-hand
features and per-frame validity. :func:`extract_features` does it for a list (extract
once, reuse across folds). The steps live in their own modules: the per-frame hand path
in :mod:`~jsl.recognizer.hand`, missing data in :mod:`~jsl.recognizer.missing`, the PCA
in :mod:`~jsl.recognizer.reduce`, the settings in :mod:`~jsl.recognizer.config`; here
are the arm block (stage 3 and the hand positions) and the recording-level assembly
:func:`proposed_frames`, shared by batch extraction and the stream.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .arm import ARM_JOINTS, ARMS, arm_features
from .config import FeatureConfig
from .conventional import conventional_frames
from .descriptor import BOX_VALUES, UP_RAD, gradient_histograms, n_descriptor_features
from .frames import HAND_JOINTS, HANDS, ELBOW_JOINTS, FrameFeatures
from .hand import hand_frame
from .missing import arm_validity, fill_invalid, fill_joints, joint_validity
from .reduce import HandPCA, n_proposed_features
from jsl.core.recording import JOINT_INDEX, Recording

__all__ = ["extract_frames", "extract_features", "proposed_frames", "arm_block",
           "hand_positions", "moving_average",
           # defined in the stage modules, importable from here too
           "FeatureConfig", "FrameFeatures", "HandPCA", "HANDS", "joint_validity",
           "fill_invalid", "fill_joints", "hand_frame", "n_proposed_features"]


def _config(config: FeatureConfig | None, options: dict[str, Any]) -> FeatureConfig:
    unknown = set(options) - set(FeatureConfig.names())
    if unknown:
        raise TypeError(f"unknown feature option(s): {', '.join(sorted(unknown))}; "
                        f"expected some of {', '.join(FeatureConfig.names())}")
    base = config if config is not None else FeatureConfig()
    return replace(base, **options) if options else base


def moving_average(values: NDArray[np.floating], frames: int) -> NDArray[np.float64]:
    """Centred moving average over ``frames`` (odd) frames along axis 0, edges padded by
    repetition; ``frames=1`` returns the input."""
    if frames <= 1:
        return values
    half = frames // 2
    padded = np.concatenate([np.repeat(values[:1], half, axis=0), values,
                             np.repeat(values[-1:], half, axis=0)])
    csum = np.cumsum(padded, axis=0, dtype=np.float64)
    csum = np.concatenate([np.zeros_like(csum[:1]), csum])
    return (csum[frames:] - csum[:-frames]) / frames


def hand_positions(skeleton_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """Where the two hands are, relative to SHOULDER_CENTER in shoulder widths: their mean
    and their half difference, and the frame differences of both.

    Returns (T, 12): (left + right) / 2 as (x, y, z), (left − right) / 2 as (x, y, z),
    then their frame differences (0 at the first frame). A departure from the paper
    (see :class:`FeatureConfig`). Mean and half difference rather than left and right:
    the HMMs' Gaussians are diagonal, so they cannot hold a correlation between two
    coordinates, and the two hands' correlation is what tells hands that move together
    (heavy: both lowered) from hands that move against each other (compare, size:
    like the pans of a balance). In this basis it becomes which coordinate varies.
    """
    sc = skeleton_m[:, JOINT_INDEX["SHOULDER_CENTER"]]
    width = np.median(np.linalg.norm(skeleton_m[:, JOINT_INDEX["SHOULDER_LEFT"]]
                                     - skeleton_m[:, JOINT_INDEX["SHOULDER_RIGHT"]], axis=1))
    width = width if np.isfinite(width) and width > 1e-3 else 1.0
    left = (skeleton_m[:, JOINT_INDEX["HAND_LEFT"]] - sc) / width
    right = (skeleton_m[:, JOINT_INDEX["HAND_RIGHT"]] - sc) / width
    rel = np.concatenate([(left + right) / 2, (left - right) / 2], axis=1)
    return np.concatenate([rel, np.diff(rel, axis=0, prepend=rel[:1])], axis=1)


def arm_block(skeleton_f: NDArray[np.float64], valid: NDArray[np.bool_], cfg: FeatureConfig,
              hand_points_m: NDArray[np.float64] | None = None,
              ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Stage 3 (and the hand positions) of a filled skeleton (T, 20, 3) with validity (T, 20).

    ``hand_points_m`` (T, 2, 3), NaN where not measured: the hands' measured keypoints,
    used instead of the hand joints when ``cfg.hand_point == "measured"``.
    Returns ``(arm, arm_valid)`` as in :class:`FrameFeatures`.
    """
    if cfg.hand_point == "measured" and hand_points_m is not None:
        skeleton_f = skeleton_f.copy()
        for h, j in enumerate(HAND_JOINTS):
            seen = np.isfinite(hand_points_m[:, h, 0])
            if seen.any():
                skeleton_f[:, j] = fill_invalid(hand_points_m[:, h], seen, mode="interpolate")
    smoothed = moving_average(skeleton_f, cfg.smooth_frames)
    arm = arm_features(smoothed, variant=cfg.arm_variant)
    per = arm.shape[1] // len(ARMS)
    for a, side in enumerate(ARMS):
        if not valid[:, list(ARM_JOINTS[side])].any(axis=0).all():   # a joint never valid
            arm[:, a * per:(a + 1) * per] = 0.0
    arm_valid = arm_validity(valid)
    if cfg.hand_position:
        arm = np.concatenate([arm, hand_positions(smoothed)], axis=1)
    return arm, arm_valid


def proposed_frames(skeleton_m: NDArray[np.floating], tracking_state: NDArray[np.integer],
                    hand_raw: NDArray[np.float32] | None, hand_valid: NDArray[np.bool_],
                    hand_points_m: NDArray[np.float64] | None, cfg: FeatureConfig, *,
                    label: Any = None, source: str = "<memory>") -> FrameFeatures:
    """The proposed method's recording-level assembly, from the per-frame hand results.

    Fills the joints (:func:`~jsl.recognizer.missing.fill_joints`), computes stage 3 and
    the hand positions (:func:`arm_block`), fills each hand's raw descriptors over the
    frames it was not measured in and smooths them (``hand_smooth_frames``). The one
    recording-level path: :func:`extract_frames` and the stream's pieces
    (:meth:`~jsl.recognizer.stream.StreamRecognizer.clip_features`) both end here.

    Parameters
    ----------
    skeleton_m : ndarray of shape (T, 20, 3)
        Raw joints, metres.
    tracking_state : ndarray of shape (T, 20)
    hand_raw : ndarray of shape (T, 2, D), float32, or None
        :func:`~jsl.recognizer.hand.hand_frame`'s descriptors (rows of unmeasured hands
        arbitrary), or None for arm features only; filled in place.
    hand_valid : ndarray of shape (T, 2), bool
        Which hands were measured.
    hand_points_m : ndarray of shape (T, 2, 3) or None
        Measured hand keypoints, NaN where not measured (``hand_point="measured"``).
    cfg : FeatureConfig
    label, source
        Copied into the result.
    """
    skf, valid = fill_joints(np.asarray(skeleton_m, dtype=np.float64), tracking_state,
                             min_state=cfg.min_state, mode=cfg.joint_fill)
    if hand_raw is not None:
        for h in range(len(HANDS)):
            hand_raw[:, h] = moving_average(
                fill_invalid(hand_raw[:, h], hand_valid[:, h], mode=cfg.hand_fill),
                cfg.hand_smooth_frames)
    arm, arm_valid = arm_block(skf, valid, cfg, hand_points_m)
    return FrameFeatures(arm, hand_raw, hand_valid, arm_valid, label, source, cfg.to_dict())


#: Frames whose ``"hog-box"`` histograms batch extraction computes in one call (at most 8
#: patches: with larger stacks the temporaries outgrow the memory the allocator reuses,
#: and each patch costs more).
_CHUNK = 4


def _proposed_recording(rec: Recording, cfg: FeatureConfig) -> FrameFeatures:
    """Stages 1-4 of a whole recording: :func:`~jsl.recognizer.hand.hand_frame` per frame
    (elbows from the filled skeleton; for ``"hog-box"`` the histograms of :data:`_CHUNK`
    frames' patches at a time, the same values as one hand at a time), then
    :func:`proposed_frames`."""
    n = rec.n_frames
    hand_valid = np.zeros((n, len(HANDS)), bool)
    hand = None
    points = np.full((n, len(HANDS), 3), np.nan)
    if rec.depth_mm is not None:
        intr = rec.intrinsics
        assert intr is not None
        sk = np.asarray(rec.skeleton_m, dtype=np.float64)
        skf, valid = fill_joints(sk, rec.tracking_state, min_state=cfg.min_state,
                                 mode=cfg.joint_fill)
        hand = np.zeros((n, len(HANDS), n_descriptor_features(cfg.n_blocks, cfg.descriptor, cfg.n_bins)), np.float32)
        elbow_px = intr.project(skf[:, list(ELBOW_JOINTS)])        # (T, 2, 2)
        elbow_known = valid[:, list(ELBOW_JOINTS)].any(axis=0)    # elbow valid somewhere
        last_angle = [UP_RAD] * len(HANDS)
        user = rec.user_mask if cfg.use_user_mask else None
        # "hog-box": the histograms of up to _CHUNK frames' patches in one call
        deferred = cfg.descriptor == "hog-box" and cfg.normalize is None
        chunk = min(n, _CHUNK)
        patches = np.empty((chunk, len(HANDS), cfg.out_size, cfg.out_size), np.float32)
        patched = np.zeros((chunk, len(HANDS)), bool)
        for t in range(n):
            j = t % chunk
            hand_valid[t] = hand_frame(rec.depth_mm[t], None if user is None else user[t],
                                       sk[t], valid[t], elbow_px[t], elbow_known, last_angle,
                                       intr, cfg, out=hand[t], points_out=points[t],
                                       patches_out=patches[j] if deferred else None,
                                       patched_out=patched[j] if deferred else None)
            if deferred and (j == chunk - 1 or t == n - 1) and patched[:j + 1].any():
                done = patched[:j + 1]
                hand[t - j:t + 1][done, :-BOX_VALUES] = gradient_histograms(
                    patches[:j + 1][done], None, n_cells=cfg.n_blocks, n_bins=cfg.n_bins,
                    signed=cfg.signed_bins).reshape(int(done.sum()), -1)
                patched[:] = False
    return proposed_frames(rec.skeleton_m, rec.tracking_state, hand, hand_valid, points, cfg,
                           label=rec.label, source=rec.source)


def extract_frames(recording: Recording, config: FeatureConfig | None = None,
                   **options: Any) -> FrameFeatures:
    """Per-frame features of one recording (stages 1-4 of §III, per frame).

    Parameters
    ----------
    recording : Recording
    config : FeatureConfig, optional
        All extraction choices; default :class:`FeatureConfig` ().
    **options
        Overrides of single :class:`FeatureConfig` fields, e.g. ``method="conventional"``,
        ``arm_variant="atan2"``.

    Returns
    -------
    FrameFeatures
        Proposed: ``arm`` (T, 16) (``"unit"``: (T, 24)), ``hand`` (T, 2, 256) raw
        descriptors or None without depth, validity masks. Conventional: see
        :func:`jsl.recognizer.conventional.conventional_frames`.

    Notes
    -----
    Per frame and hand: stage 1 :func:`~jsl.recognizer.crop.crop_hand` (§III-B, eqs. 1-2),
    stage 2 :func:`~jsl.recognizer.segment.segment_hand` (§III-B), orientation from the
    projected elbow and hand joints (§III-C-2, Fig. 6), stage 4
    :func:`~jsl.recognizer.descriptor.hand_descriptor` (eqs. 8-11); per recording, stage 3
    :func:`~jsl.recognizer.arm.arm_features` (eqs. 3-7). Missing data never raises: see
    :mod:`jsl.recognizer.missing` for what each case gives.

    Departures from the paper: (I) missing joints and hands are filled over time and
    flagged (the paper does not discuss them); (II) the descriptor resamples the exact
    250 mm window around the sub-pixel joint projection (the integer crop only bounds
    it); (III) a forearm shorter than ``min_forearm_px`` in the image (pointing at the
    camera) has no defined orientation, so the hand's previous orientation is kept.
    """
    cfg = _config(config, options)
    if cfg.method == "conventional":
        return conventional_frames(recording, cfg)
    return _proposed_recording(recording, cfg)


def extract_features(recordings: Sequence[Recording], config: FeatureConfig | None = None,
                     **options: Any) -> list[FrameFeatures]:
    """:func:`extract_frames` for each recording, in order (extract once, reuse across folds).

    ``method`` is one of the ``options`` (``"proposed"`` or ``"conventional"``).
    """
    cfg = _config(config, options)
    return [extract_frames(rec, cfg) for rec in recordings]
