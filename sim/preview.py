"""Pictures of a recording a person can check: animated GIF, contact sheet, point cloud.

Depth is drawn with a perceptual colour map (near = warm) over ``[near, far]``
millimetres, no reading in black; the skeleton on top, joints coloured by tracking
state (green tracked, yellow inferred, red not tracked), the clean skeleton (when
the recording has one) as thin grey lines.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from jsl.core.atomic import atomic_path
from jsl.core.recording import BONES, INFERRED, TRACKED, Recording

__all__ = ["depth_image", "draw_skeleton", "write_animation", "write_contact_sheet",
           "export_point_cloud"]

_STATE_BGR = {TRACKED: (60, 200, 60), INFERRED: (0, 220, 255)}
_NOT_TRACKED_BGR = (40, 40, 230)


def depth_image(depth_mm: NDArray[np.uint16], *, near_mm: float = 800.0,
                far_mm: float = 4000.0) -> NDArray[np.uint8]:
    """(H, W) depth to an (H, W, 3) BGR image; 0 (no reading) is black."""
    scaled = np.clip((far_mm - depth_mm.astype(np.float32)) / (far_mm - near_mm), 0, 1)
    img = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    img[depth_mm == 0] = 0
    return img


def draw_skeleton(img: NDArray[np.uint8], joints_px: NDArray[np.floating],
                  tracking: NDArray[np.integer] | None = None, *, scale: float = 1.0,
                  colour: tuple[int, int, int] | None = None, thickness: int = 1) -> None:
    """Draw bones and joints (pixel coordinates (20, 2)) onto ``img`` in place."""
    pts = np.asarray(joints_px, np.float64) * scale
    ok = np.isfinite(pts).all(axis=1)
    for a, b in BONES:
        if ok[a] and ok[b]:
            cv2.line(img, tuple(np.rint(pts[a]).astype(int)), tuple(np.rint(pts[b]).astype(int)),
                     colour or (255, 255, 255), thickness, cv2.LINE_AA)
    if colour is not None:
        return
    for j in np.flatnonzero(ok):
        state = TRACKED if tracking is None else int(tracking[j])
        cv2.circle(img, tuple(np.rint(pts[j]).astype(int)), max(2, int(round(1.5 * scale))),
                   _STATE_BGR.get(state, _NOT_TRACKED_BGR), -1, cv2.LINE_AA)


def _frame(rec: Recording, k: int, scale: int) -> NDArray[np.uint8]:
    if rec.depth_mm is None or rec.intrinsics is None:
        raise ValueError(f"{rec.source}: has no depth frames to preview")
    img = depth_image(rec.depth_mm[k])
    img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    if rec.skeleton_clean_m is not None:
        draw_skeleton(img, rec.intrinsics.project(rec.skeleton_clean_m[k]), scale=scale,
                      colour=(150, 150, 150))
    draw_skeleton(img, rec.intrinsics.project(rec.skeleton_m[k]), rec.tracking_state[k],
                  scale=scale, thickness=2)
    cv2.putText(img, f"{rec.meta.get('sign', '')} {k + 1}/{rec.n_frames}", (6, 18),
                cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def write_animation(rec: Recording, path: str | os.PathLike[str], *, scale: int = 2) -> Path:
    """An animated GIF (or MP4 when imageio's ffmpeg plugin is installed) of every frame."""
    import imageio.v3 as iio

    path = Path(path)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"{path}: preview must be a .gif or .mp4 file")
    frames = [cv2.cvtColor(_frame(rec, k, scale), cv2.COLOR_BGR2RGB) for k in range(rec.n_frames)]
    try:
        with atomic_path(path) as tmp:
            if path.suffix.lower() == ".gif":
                iio.imwrite(tmp, np.stack(frames), duration=1000 / rec.fps, loop=0)
            else:
                iio.imwrite(tmp, np.stack(frames), fps=rec.fps, codec="libx264")
    except Exception as exc:
        if path.suffix.lower() == ".mp4":
            raise ValueError(f"{path}: cannot write MP4 ({exc}); install imageio-ffmpeg or "
                             "write a .gif") from None
        raise
    return path


def write_contact_sheet(rec: Recording, path: str | os.PathLike[str], *, n: int = 8,
                        columns: int = 4, scale: int = 1) -> Path:
    """A PNG grid of ``n`` evenly spaced frames."""
    path = Path(path)
    picks = np.linspace(0, rec.n_frames - 1, min(n, rec.n_frames)).round().astype(int)
    tiles = [_frame(rec, k, scale) for k in picks]
    while len(tiles) % columns:
        tiles.append(np.zeros_like(tiles[0]))
    rows = [np.hstack(tiles[i:i + columns]) for i in range(0, len(tiles), columns)]
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp), np.vstack(rows)):
            raise ValueError(f"{path}: cannot write PNG")
    return path


def export_point_cloud(rec: Recording, frame: int, path: str | os.PathLike[str]) -> Path:
    """One depth frame back-projected to SDK skeleton space as a coloured PLY (trimesh).

    The user's pixels are orange, the rest grey, the skeleton's joints green.
    """
    import trimesh

    if rec.depth_mm is None or rec.intrinsics is None:
        raise ValueError(f"{rec.source}: has no depth frames to export")
    if not 0 <= frame < rec.n_frames:
        raise ValueError(f"frame {frame} is outside 0-{rec.n_frames - 1}")
    intr = rec.intrinsics
    depth_m = rec.depth_mm[frame].astype(np.float64) / 1000
    v, u = np.nonzero(depth_m > 0)
    z = depth_m[v, u]
    points = np.column_stack([(u - intr.cx) * z / intr.fx, (intr.cy - v) * z / intr.fy, z])
    colours = np.tile([150, 150, 150, 255], (len(points), 1))
    if rec.user_mask is not None:
        colours[rec.user_mask[frame][v, u]] = [255, 140, 30, 255]
    joints = np.asarray(rec.skeleton_m[frame], np.float64)
    points = np.vstack([points, joints])
    colours = np.vstack([colours, np.tile([40, 220, 40, 255], (len(joints), 1))])
    path = Path(path)
    with atomic_path(path) as tmp:
        trimesh.PointCloud(points, colors=colours.astype(np.uint8)).export(tmp)
    return path
