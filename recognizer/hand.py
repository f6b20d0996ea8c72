"""The proposed method's per-frame hand path: stages 1, 2 and 4 for the hands of one frame.

Per frame and hand: stage 1 :func:`~jsl.recognizer.crop.crop_hand` (§III-B, eqs. 1-2),
stage 2 :func:`~jsl.recognizer.segment.segment_hand` (§III-B, Otsu), the orientation
(§III-C-2, Fig. 6, :func:`hand_angle_rad`) and stage 4
:func:`~jsl.recognizer.descriptor.hand_descriptor` (eqs. 8-11). :func:`hand_frame` runs them
for both hands of a frame; :func:`segmented_hands`, :func:`hand_angle_rad` and
:func:`hand_patch` are its steps, public so that a frame can be explained step by step.

Departures from the paper (each an option of :class:`~jsl.recognizer.config.FeatureConfig`,
off in the ``"paper"`` preset): a hand keypoint measured on the depth image
(``keypoint="tip"``, :func:`tip_keypoint_m`) instead of the skeleton's hand joint; the
orientation from the blob's principal axis (``orientation="blob"``, :func:`blob_axis`);
the segmentation gates and the connected component (``component``); the descriptor
resamples the exact 250 mm window around the sub-pixel joint projection (the integer
crop only bounds it); a forearm too short in the image keeps the previous orientation.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator

import cv2
import numpy as np
from numpy.typing import NDArray

from .config import FeatureConfig
from .crop import HandCrop, crop_hand, cut_window, hand_window
from .descriptor import (BOX_VALUES, box_patch, hand_box_px, hand_descriptor,
                         hand_orientation_rad, normalize_hand)
from .frames import ELBOW_JOINTS, HAND_JOINTS, HANDS
from .segment import at_most, nearest_component, segment_hand
from jsl.core.recording import Intrinsics

__all__ = ["segmented_hands", "hand_angle_rad", "hand_patch", "hand_frame", "blob_axis",
           "tip_keypoint_m", "mask_moments"]


def segmented_hands(depth_mm: NDArray[np.uint16], user: NDArray[np.bool_] | None,
                    skeleton_m: NDArray[np.float64], valid: NDArray[np.bool_],
                    intr: Intrinsics, cfg: FeatureConfig,
                    ) -> Iterator[tuple[int, HandCrop, NDArray[np.bool_], NDArray[np.float64]]]:
    """Stages 1-2 of one frame: yield ``(hand, crop, mask, point_m)`` for every hand that
    crops (§III-B, eqs. 1-2) and segments (§III-B, Otsu); ``point_m`` (3,) is the
    skeleton-space point the crop is centred on (the keypoint measured on the hand for
    ``keypoint="tip"``, else the hand joint).

    ``skeleton_m`` (20, 3) and ``valid`` (20,) are that frame's raw joints and validity;
    ``user`` the frame's user mask or None.

    Departures from the paper: ``keypoint="tip"`` (:func:`tip_keypoint_m`), the
    segmentation gates and ``component`` of :class:`~jsl.recognizer.config.FeatureConfig`.
    """
    tip = cfg.keypoint == "tip"
    for h, j in enumerate(HAND_JOINTS):
        if not valid[j]:
            continue
        point = skeleton_m[j]
        found = _crop_and_segment(depth_mm, point, intr, user, cfg,
                                  size_mm=cfg.tip_search_mm if tip else None)
        if found is None:
            continue
        crop, mask = found
        if tip:
            refined = tip_keypoint_m(crop, mask, skeleton_m[ELBOW_JOINTS[h]], intr, cfg)
            if refined is not None:
                point = refined
                found = (_cut_from_search(crop, mask, depth_mm, point, intr, user, cfg)
                         if cfg.tip_search_mm is not None
                         else _crop_and_segment(depth_mm, point, intr, user, cfg))
                if found is None:
                    continue
                crop, mask = found
        yield h, crop, mask, point


def _cut_from_search(search: HandCrop, search_mask: NDArray[np.bool_],
                     depth_mm: NDArray[np.uint16], point_m: NDArray[np.float64],
                     intr: Intrinsics, user: NDArray[np.bool_] | None, cfg: FeatureConfig,
                     ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """The ``hand_size_mm`` window at ``point_m`` with its mask cut out of the search
    window's segmentation (one Otsu per hand and frame instead of two); segmented anew
    only where the window reaches past the search window. Inside it, the window's depth
    and user mask are views of the search window's (which hold what the image holds
    there, 0 and False past its border)."""
    g = hand_window(point_m, intr, hand_size_mm=cfg.hand_size_mm)
    if g is None:
        return None
    s = search.geometry
    r, c, k = g.row0 - s.row0, g.col0 - s.col0, g.side_px
    if not (0 <= r and 0 <= c and r + k <= s.side_px and c + k <= s.side_px):
        return _segment(cut_window(depth_mm, g, user_mask=user), cfg)
    user_mask = search.user_mask
    crop = HandCrop(search.depth_mm[r:r + k, c:c + k],
                    None if user_mask is None else user_mask[r:r + k, c:c + k], g)
    mask = search_mask[r:r + k, c:c + k]
    if cfg.max_behind_joint_mm is not None:     # now behind the keypoint, not the joint
        mask = at_most(crop.depth_mm, g.joint_depth_mm + cfg.max_behind_joint_mm)
        mask &= search_mask[r:r + k, c:c + k]
    return _usable(crop, mask, cfg)


def _crop_and_segment(depth_mm: NDArray[np.uint16], joint_m: NDArray[np.float64],
                      intr: Intrinsics, user: NDArray[np.bool_] | None, cfg: FeatureConfig,
                      size_mm: float | None = None,
                      ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """Stages 1-2 for one hand: the crop (side ``size_mm``, default ``cfg.hand_size_mm``)
    and its segmentation, or None if unusable."""
    crop = crop_hand(depth_mm, joint_m, intr, user_mask=user,
                     hand_size_mm=cfg.hand_size_mm if size_mm is None else size_mm)
    return None if crop is None else _segment(crop, cfg)


def _segment(crop: HandCrop, cfg: FeatureConfig) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """Stage 2 of one crop: ``(crop, mask)``, or None with too few hand pixels."""
    mask = segment_hand(crop.depth_mm, user_mask=crop.user_mask, bin_mm=cfg.bin_mm,
                        joint_depth_mm=crop.geometry.joint_depth_mm,
                        gate_behind_joint_mm=cfg.gate_behind_joint_mm,
                        max_behind_joint_mm=cfg.max_behind_joint_mm,
                        min_gap_mm=cfg.min_gap_mm)
    if cfg.component == "nearest":
        mask = nearest_component(mask, crop.geometry.center_in_crop_px)
    return _usable(crop, mask, cfg)


def _usable(crop: HandCrop, mask: NDArray[np.bool_], cfg: FeatureConfig,
            ) -> tuple[HandCrop, NDArray[np.bool_]] | None:
    """``(crop, mask)``, or None with fewer than ``cfg.min_hand_px`` hand pixels."""
    return (crop, mask) if np.count_nonzero(mask) >= cfg.min_hand_px else None


def blob_axis(crop: HandCrop, mask: NDArray[np.bool_], elbow_px: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """Principal axis of a segmented hand blob (image moments), pointing away from the elbow.

    Returns the blob's centroid ``(u, v)`` in image coordinates and the unit axis, or
    None for a degenerate blob.
    """
    found = _blob_axis(crop, mask, elbow_px)
    return None if found is None else (np.array(found[:2]), np.array(found[2:]))


def _blob_axis(crop: HandCrop, mask: NDArray[np.bool_],
               elbow_px: NDArray[np.float64] | tuple[float, float],
               ) -> tuple[float, float, float, float] | None:
    """:func:`blob_axis` as floats ``(cu, cv, au, av)``."""
    m00, m10, m01, mu20, mu11, mu02 = mask_moments(mask)
    if m00 < 3:
        return None
    g = crop.geometry
    cu, cv = m10 / m00 + g.col0, m01 / m00 + g.row0
    theta = 0.5 * math.atan2(2 * mu11, mu20 - mu02)
    au, av = math.cos(theta), math.sin(theta)
    eu, ev = float(elbow_px[0]), float(elbow_px[1])
    if math.isfinite(eu) and math.isfinite(ev) and au * (cu - eu) + av * (cv - ev) < 0:
        au, av = -au, -av
    return cu, cv, au, av


def mask_moments(mask: NDArray[np.bool_]) -> tuple[float, float, float, float, float, float]:
    """``m00, m10, m01, mu20, mu11, mu02`` of a mask: ``cv2.moments(mask,
    binaryImage=True)``'s, bit for bit, at about half its cost.

    The raw moments are sums of pixel coordinates (exact in floating point), the same
    from the 0/1 image without the binary flag; the central ones are computed as
    OpenCV's ``cv::Moments`` computes them for binary images
    (``mu20 = m20 − m10 · (m10 · (1 / m00))`` and so on).
    """
    m = cv2.moments(mask.view(np.uint8))
    m00, m10, m01 = m["m00"], m["m10"], m["m01"]
    inv = 1.0 / m00 if abs(m00) > sys.float_info.epsilon else 0.0
    cx, cy = m10 * inv, m01 * inv
    return m00, m10, m01, m["m20"] - m10 * cx, m["m11"] - m10 * cy, m["m02"] - m01 * cy


def _project_px(point_m: NDArray[np.float64], intr: Intrinsics) -> tuple[float, float]:
    """:meth:`~jsl.core.recording.Intrinsics.project` of one point, in floats (the same
    arithmetic, without the arrays)."""
    x, y, z = point_m.tolist()
    if not z > 0:
        return math.nan, math.nan
    return intr.cx + intr.fx * x / z, intr.cy - intr.fy * y / z


def tip_keypoint_m(crop: HandCrop, mask: NDArray[np.bool_], elbow_m: NDArray[np.float64],
                   intr: Intrinsics, cfg: FeatureConfig) -> NDArray[np.float64] | None:
    """Departure (``keypoint="tip"``): a hand keypoint measured on the depth image.

    Kinect hand joints carry centimetres of bias and jitter, which shift the crop and
    (through the elbow) turn it. Here the segmented blob's principal axis (image
    moments), pointed away from the elbow, runs to the blob's far end (the 98th
    percentile along the axis, the fingertips); the keypoint is ``tip_offset_mm``
    back from there along the axis, at the blob's median depth. Back-projected to
    skeleton space so stage 1 can crop again around it.
    """
    found = _blob_axis(crop, mask, _project_px(np.asarray(elbow_m, dtype=np.float64), intr))
    if found is None:
        return None
    cu, cv, au, av = found
    g = crop.geometry
    points = cv2.findNonZero(mask.view(np.uint8)).reshape(-1, 2)   # (column, row), row-major
    along = (points[:, 0] + g.col0 - cu) * au + (points[:, 1] + g.row0 - cv) * av
    k = 0.98 * (along.size - 1)             # np.percentile(along, 98), linear, by partition
    lo = int(k)
    hi = min(lo + 1, along.size - 1)
    along.partition((lo, hi))
    reach = float(along[lo] + (along[hi] - along[lo]) * (k - lo))
    z_mm = _median(crop.depth_mm[mask])
    step = reach - cfg.tip_offset_mm * intr.fx / z_mm
    key_u, key_v = cu + au * step, cv + av * step
    z_m = z_mm / 1000.0
    return np.array([(key_u - intr.cx) * z_m / intr.fx, (intr.cy - key_v) * z_m / intr.fy, z_m])


def _median(values: NDArray[np.generic]) -> float:
    """``np.median`` of a non-empty 1-D array, by partition (a fraction of its cost);
    ``values`` is partitioned in place."""
    k = values.size // 2
    part = values
    if values.size % 2:
        part.partition(k)
        return float(part[k])
    part.partition((k - 1, k))
    return (float(part[k - 1]) + float(part[k])) / 2.0


def hand_frame(depth_mm: NDArray[np.uint16], user_mask: NDArray[np.bool_] | None,
               skeleton_m: NDArray[np.float64], valid: NDArray[np.bool_],
               elbow_px: NDArray[np.float64], elbow_known: NDArray[np.bool_],
               last_angle: list[float], intr: Intrinsics, cfg: FeatureConfig, *,
               out: NDArray[np.float32], points_out: NDArray[np.float64] | None = None,
               patches_out: NDArray[np.float32] | None = None,
               patched_out: NDArray[np.bool_] | None = None) -> NDArray[np.bool_]:
    """Stages 1, 2 and 4 for both hands of one frame (the proposed method's per-frame part).

    Writes each measured hand's raw descriptor into ``out`` (2, D) and returns which hands
    were measured, shape (2,). ``skeleton_m`` (20, 3) and ``valid`` (20,) are the frame's
    raw joints; ``elbow_px`` (2, 2) the elbows' pixels and ``elbow_known`` (2,) whether
    each elbow is usable at all (only for ``orientation="elbow"`` or a degenerate blob);
    ``last_angle`` (per hand, radians) is the orientation state carried between frames,
    updated in place. ``points_out`` (2, 3), if given, receives each measured hand's crop
    centre in skeleton space (:func:`segmented_hands`); the other rows are left alone.

    ``patches_out`` (2, out_size, out_size) and ``patched_out`` (2,), both or neither,
    only for ``descriptor="hog-box"`` without ``normalize``: the histogram step is left to
    the caller, so that the histograms of several frames are one
    :func:`~jsl.recognizer.descriptor.gradient_histograms` call. Each measured hand's
    descriptor in ``out`` then holds only its box values (the histograms' places 0),
    ``patches_out[h]`` its patch (:func:`~jsl.recognizer.descriptor.box_patch`) and
    ``patched_out[h]`` whether it has one (if not, its descriptor is all zeros).

    The one per-frame hand path: batch extraction
    (:func:`~jsl.recognizer.features.extract_frames`) and the stream
    (:class:`~jsl.recognizer.stream.StreamRecognizer`) both call it.
    """
    measured = np.zeros(len(HANDS), bool)
    for h, crop, mask, point in segmented_hands(depth_mm, user_mask, skeleton_m, valid, intr,
                                                cfg):
        if points_out is not None:
            points_out[h] = point
        angle = hand_angle_rad(crop, mask, elbow_px[h], bool(elbow_known[h]), last_angle[h],
                               cfg)
        last_angle[h] = angle
        measured[h] = True
        if patches_out is not None and patched_out is not None:
            g = crop.geometry
            found = box_patch(crop.depth_mm, angle, mask=mask, out_size=cfg.out_size,
                              center_px=g.center_in_crop_px, side_px=g.side_exact_px,
                              edge_step_mm=cfg.edge_step_mm, sigma_px=cfg.patch_sigma_px,
                              window_mm=cfg.hand_size_mm)
            out[h] = 0.0
            patched_out[h] = found is not None
            if found is not None:
                patches_out[h], out[h, -BOX_VALUES:] = found
            continue
        out[h] = hand_descriptor(crop.depth_mm, angle, mask=mask, out_size=cfg.out_size,
                                 n_blocks=cfg.n_blocks,
                                 center_px=crop.geometry.center_in_crop_px,
                                 side_px=crop.geometry.side_exact_px,
                                 gradient_on=cfg.gradient_on, normalize=cfg.normalize,
                                 edge_step_mm=cfg.edge_step_mm, sigma_px=cfg.patch_sigma_px,
                                 descriptor=cfg.descriptor, n_bins=cfg.n_bins,
                                 signed=cfg.signed_bins, window_mm=cfg.hand_size_mm)
    return measured


def hand_angle_rad(crop: HandCrop, mask: NDArray[np.bool_], elbow_px: NDArray[np.float64],
                   elbow_known: bool, previous_rad: float, cfg: FeatureConfig) -> float:
    """Stage 4's orientation of one segmented hand, in image radians (−π/2: up).

    The paper (§III-C-2, Fig. 6): the image angle of the elbow→hand vector
    (:func:`~jsl.recognizer.descriptor.hand_orientation_rad`) from the projected elbow
    ``elbow_px`` (2,) to the crop centre. Departures: ``orientation="blob"`` takes the
    segmented blob's principal axis pointed away from the elbow (:func:`blob_axis`), and
    the elbow→hand angle only where the blob is degenerate; a forearm shorter than
    ``min_forearm_px`` in the image (pointing at the camera), a non-finite elbow or an
    elbow never valid (``elbow_known`` False) defines no orientation, and
    ``previous_rad`` (the hand's orientation in the previous frame) is kept.
    """
    if cfg.orientation == "blob":
        blob = _blob_axis(crop, mask, elbow_px)
        if blob is not None:
            return float(np.arctan2(blob[3], blob[2]))
    if elbow_known:
        centre = crop.geometry.center_px
        du, dv = centre[0] - elbow_px[0], centre[1] - elbow_px[1]
        if np.isfinite(du) and np.isfinite(dv) and du * du + dv * dv >= cfg.min_forearm_px ** 2:
            return float(hand_orientation_rad(elbow_px, centre))
    return previous_rad


def hand_patch(crop: HandCrop, mask: NDArray[np.bool_], angle_rad: float, cfg: FeatureConfig,
               ) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """The rotated, normalised depth patch and its hand mask that stage 4's gradients are
    taken on (:func:`~jsl.recognizer.descriptor.normalize_hand` with ``cfg``'s settings,
    exactly as :func:`hand_frame` passes them to the descriptor; for
    ``descriptor="hog-box"`` the hand's box stretched to the patch)."""
    g = crop.geometry
    box = None
    if cfg.descriptor == "hog-box":
        box = hand_box_px(mask, angle_rad, out_size=cfg.out_size, center_px=g.center_in_crop_px,
                          side_px=g.side_exact_px)
    return normalize_hand(crop.depth_mm, angle_rad, mask=mask, out_size=cfg.out_size,
                          center_px=g.center_in_crop_px, side_px=g.side_exact_px,
                          edge_step_mm=cfg.edge_step_mm, sigma_px=cfg.patch_sigma_px,
                          box_px=box)
