"""Pictures of a recording a person can check: animated GIF, contact sheet, point cloud.

Depth is drawn with a perceptual colour map (near = warm) over the body's own depth
range (:func:`body_depth_range_mm`: percentiles of the user mask's depths over the
whole recording), so the relief of the arms and hands in front of the torso shows; the
rest of the scene in grey by its depth over 0.8-4 m, no reading in black, a colour
bar in millimetres on the right. The skeleton on top, joints coloured by tracking
state (green tracked, yellow inferred, red not tracked), the clean skeleton (when the
recording has one) as thin grey lines.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from jsl.core.atomic import atomic_path
from jsl.core.recording import BONES, INFERRED, TRACKED, Recording

__all__ = ["COLOUR_BAR_PX", "depth_image", "relief_image", "body_depth_range_mm", "colour_bar",
           "draw_skeleton", "render_frame", "write_animation", "write_contact_sheet",
           "export_point_cloud"]

#: Width of the colour bar beside each drawn frame.
COLOUR_BAR_PX = 64
_STATE_BGR = {TRACKED: (60, 200, 60), INFERRED: (0, 220, 255)}
_NOT_TRACKED_BGR = (40, 40, 230)


def depth_image(depth_mm: NDArray[np.uint16], *, near_mm: float = 800.0,
                far_mm: float = 4000.0) -> NDArray[np.uint8]:
    """(H, W) depth to an (H, W, 3) BGR image; 0 (no reading) is black."""
    scaled = np.clip((far_mm - depth_mm.astype(np.float32)) / (far_mm - near_mm), 0, 1)
    img = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    img[depth_mm == 0] = 0
    return img


def body_depth_range_mm(rec: Recording, *, low_pct: float = 1.0, high_pct: float = 99.0,
                        pad_mm: float = 40.0) -> tuple[float, float]:
    """The depth range (near, far) in mm that the body fills, for :func:`relief_image`.

    Percentiles ``low_pct`` and ``high_pct`` of the user mask's depths over every frame,
    widened by ``pad_mm`` on each side. Without a user mask, the tracked joints' depths
    (skeleton z) widened by 300 mm; without either, the sensor's 800-4000 mm.
    """
    if rec.depth_mm is not None and rec.user_mask is not None:
        body = rec.depth_mm[rec.user_mask & (rec.depth_mm > 0)]
        if body.size:
            near, far = np.percentile(body, [low_pct, high_pct])
            return float(near) - pad_mm, max(float(far), float(near) + 1.0) + pad_mm
    z_mm = 1000.0 * rec.skeleton_m[..., 2][rec.tracking_state > 0]
    z_mm = z_mm[z_mm > 0]
    if z_mm.size:
        return float(z_mm.min()) - 300.0, float(z_mm.max()) + 300.0
    return 800.0, 4000.0


def relief_image(depth_mm: NDArray[np.uint16], near_mm: float, far_mm: float,
                 user_mask: NDArray[np.bool_] | None = None) -> NDArray[np.uint8]:
    """(H, W) depth to (H, W, 3) BGR: the body in colour over ``[near_mm, far_mm]``.

    Coloured are the ``user_mask`` pixels (without a mask: every pixel inside the
    range); the rest is grey by depth over 0.8-4 m, darker further away; 0 is black.
    """
    grey = np.clip((4000.0 - depth_mm.astype(np.float32)) / 3200.0, 0, 1) * 110 + 30
    img = cv2.cvtColor(grey.astype(np.uint8), cv2.COLOR_GRAY2BGR)
    body = (depth_mm >= near_mm) & (depth_mm <= far_mm) if user_mask is None else user_mask
    body = body & (depth_mm > 0)
    colour = depth_image(depth_mm, near_mm=near_mm, far_mm=far_mm)
    img[body] = colour[body]
    img[depth_mm == 0] = 0
    return img


def colour_bar(height_px: int, near_mm: float, far_mm: float, *,
               width_px: int = COLOUR_BAR_PX) -> NDArray[np.uint8]:
    """A (height_px, width_px, 3) BGR strip: the colour map, near at the top, mm labels."""
    bar = np.zeros((height_px, width_px, 3), np.uint8)
    top, bottom = 10, height_px - 10
    depths = np.linspace(near_mm, far_mm, max(bottom - top, 2))[:, None].astype(np.float32)
    strip = depth_image(np.repeat(depths, 12, axis=1), near_mm=near_mm, far_mm=far_mm)
    bar[top:top + len(strip), 4:16] = strip
    for frac in (0.0, 0.5, 1.0):
        y = int(round(top + frac * (len(strip) - 1)))
        cv2.line(bar, (16, y), (20, y), (255, 255, 255), 1)
        cv2.putText(bar, f"{near_mm + frac * (far_mm - near_mm):.0f}", (22, y + 4),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.33, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(bar, "mm", (22, top + 18), cv2.FONT_HERSHEY_SIMPLEX, 0.33, (200, 200, 200),
                1, cv2.LINE_AA)
    return bar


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


def render_frame(rec: Recording, k: int, *, scale: int = 1,
                 depth_range_mm: tuple[float, float] | None = None) -> NDArray[np.uint8]:
    """Frame ``k`` as BGR: :func:`relief_image`, the skeleton(s), the label, a colour bar.

    ``depth_range_mm``: the colour map's (near, far), default :func:`body_depth_range_mm`
    (give it once per recording when drawing many frames).
    """
    if rec.depth_mm is None or rec.intrinsics is None:
        raise ValueError(f"{rec.source}: has no depth frames to draw")
    if not 0 <= k < rec.n_frames:
        raise ValueError(f"{rec.source}: frame {k} is outside 0-{rec.n_frames - 1}")
    near, far = depth_range_mm or body_depth_range_mm(rec)
    img = relief_image(rec.depth_mm[k], near, far,
                       None if rec.user_mask is None else rec.user_mask[k])
    img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    if rec.skeleton_clean_m is not None:
        draw_skeleton(img, rec.intrinsics.project(rec.skeleton_clean_m[k]), scale=scale,
                      colour=(150, 150, 150))
    draw_skeleton(img, rec.intrinsics.project(rec.skeleton_m[k]), rec.tracking_state[k],
                  scale=scale, thickness=2)
    cv2.putText(img, f"{rec.meta.get('sign', '')} {k + 1}/{rec.n_frames}", (6, 18),
                cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return np.hstack([img, colour_bar(img.shape[0], near, far)])


def write_animation(rec: Recording, path: str | os.PathLike[str], *, scale: int = 2) -> Path:
    """An animated GIF (or MP4 when imageio's ffmpeg plugin is installed) of every frame."""
    import imageio.v3 as iio

    path = Path(path)
    if path.suffix.lower() not in (".gif", ".mp4"):
        raise ValueError(f"{path}: preview must be a .gif or .mp4 file")
    span = body_depth_range_mm(rec) if rec.depth_mm is not None else None
    frames = [cv2.cvtColor(render_frame(rec, k, scale=scale, depth_range_mm=span),
                           cv2.COLOR_BGR2RGB) for k in range(rec.n_frames)]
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
    span = body_depth_range_mm(rec) if rec.depth_mm is not None else None
    tiles = [render_frame(rec, k, scale=scale, depth_range_mm=span) for k in picks]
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
