#!/usr/bin/env python
"""The signer's body before and after the meshes: a depth preview and the rendering cost.

Renders the same pose (mid-sign of ``--sign``, subject ``haruto``, the sensor 2 m from
the right palm, 320x240) with two bodies:

- *before*: ``benchmarks/data/signer_1.0.0_haruto.xml``, the capsule-and-ellipsoid
  signer of model version 1.0.0, saved as MJCF (``MjSpec.to_xml``) so that it can be
  rendered without old code;
- *after*: :func:`jsl.sim.build.build_model` as it is now.

The pose is solved once on the current model and copied joint by joint (by name)
into the old one, so both bodies take the same joint angles. Each body is shown from
the front and turned by ``--yaw-deg`` (relief of chest and shoulders), depth coloured
over the body's own range, and a crop of the right hand at the sensor's pixels.

Speed: ``--frames`` depth renders of each model, alternating in blocks of 20, in one
process; prints frames/s of each and the ratio.

Usage::

    .venv/bin/python benchmarks/body_preview.py                     # writes docs/img/body_before_after.png
    .venv/bin/python benchmarks/body_preview.py --out /tmp/p.png --frames 0
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import jsl.sim  # noqa: F401  (chooses the headless GL backend before mujoco is imported)

import cv2
import mujoco
import numpy as np

from jsl.core.atomic import atomic_path
from jsl.sim.body import get_subject
from jsl.sim.build import build_model
from jsl.sim.camera import KINECT_V1
from jsl.sim.perform import Performance, neutral_point_world, perform
from jsl.sim.render import DepthRenderer
from jsl.sim.signs import get_sign
from jsl.sim.skeleton import camera_pose, set_camera, world_to_sdk

ROOT = Path(__file__).resolve().parent.parent
SCALE, HAND_PX, HAND_SCALE = 2, 48, 10      # panel magnification, hand crop size and its zoom
BEFORE_XML = ROOT / "benchmarks" / "data" / "signer_1.0.0_haruto.xml"


def copy_pose(src: mujoco.MjModel, qpos: np.ndarray, dst: mujoco.MjModel) -> np.ndarray:
    """``qpos`` of ``src`` as a qpos of ``dst``, joint by joint (matched by name)."""
    out = dst.qpos0.copy()
    for j in range(dst.njnt):
        name = mujoco.mj_id2name(dst, mujoco.mjtObj.mjOBJ_JOINT, j)
        k = mujoco.mj_name2id(src, mujoco.mjtObj.mjOBJ_JOINT, name)
        if k < 0:
            continue
        n = 7 if dst.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE else 1
        out[dst.jnt_qposadr[j]:dst.jnt_qposadr[j] + n] = qpos[src.jnt_qposadr[k]:src.jnt_qposadr[k] + n]
    return out


def colour(depth_m: np.ndarray, signer: np.ndarray, near_m: float, far_m: float) -> np.ndarray:
    """Depth to BGR over [near_m, far_m] (near warm) where ``signer``, else dark grey."""
    scaled = np.clip((far_m - np.where(signer, depth_m, far_m)) / (far_m - near_m), 0, 1)
    img = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    img[~signer] = 40
    return img


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sign", default="size")
    ap.add_argument("--distance-m", type=float, default=2.0)
    ap.add_argument("--yaw-deg", type=float, default=55.0)
    ap.add_argument("--frames", type=int, default=400, help="renders per body for the timing")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "img" / "body_before_after.png")
    args = ap.parse_args(argv)

    sensor = KINECT_V1
    subject = get_subject("haruto")
    after = build_model(subject, sensor)
    before = mujoco.MjModel.from_xml_path(str(BEFORE_XML))
    sign = get_sign(args.sign)
    qpos, _ = perform(after, sign, Performance(), fps=sensor.fps, t_norm=np.array([0.5]))
    target = neutral_point_world(after, Performance())
    cam_pos, cam_axes = camera_pose(target, args.distance_m, height_m=sensor.height_m, tilt_deg=0.0)

    rows, renders = [], {}
    for label, model in (("before", before), ("after", after.model)):
        set_camera(model, cam_pos, cam_axes)
        data = mujoco.MjData(model)
        q = copy_pose(after.model, qpos[0], model)
        renderer = DepthRenderer(model, sensor)
        views = []
        for yaw_deg in (0.0, args.yaw_deg):
            data.qpos[:] = q
            data.qpos[3:7] = [np.cos(np.radians(yaw_deg) / 2), 0, 0, np.sin(np.radians(yaw_deg) / 2)]
            mujoco.mj_kinematics(model, data)
            mujoco.mj_camlight(model, data)
            depth = renderer.render_m(data)
            views.append((depth, depth < renderer.render_m(data, signer=False) - 0.01))
        renders[label] = (renderer, data, q)
        body = np.concatenate([d[m] for d, m in views])
        near, far = np.percentile(body, [0.5, 99.5])
        panels = [colour(d, m, near, far) for d, m in views]
        # The right hand of the front view at the sensor's own pixels, magnified.
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        hand = data.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "HAND_RIGHT")]
        u, v = np.rint(sensor.intrinsics.project(world_to_sdk(hand, cam_pos, cam_axes))).astype(int)
        d, m = views[0]
        h = HAND_PX // 2
        window = (slice(v - h, v + h), slice(u - h, u + h))
        hand_near, hand_far = np.percentile(d[window][m[window]], [1, 99])
        crop = colour(d, m, hand_near, hand_far + 0.05)[window]
        panels = [cv2.resize(p, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
                  for p in panels]
        panels.append(cv2.resize(crop, (SCALE * sensor.height,) * 2, interpolation=cv2.INTER_NEAREST))
        rows.append(np.hstack(panels))
    img = np.vstack(rows)
    labels = ("before: 1.0.0, capsules and ellipsoids", "after: tapered limbs, lofted trunk, palms")
    for k, label in enumerate(labels):
        y = 24 + k * SCALE * sensor.height
        cv2.putText(img, label, (8, y), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(img, f"front, {args.distance_m:g} m from the right hand", (8, img.shape[0] - 12),
                cv2.FONT_HERSHEY_SIMPLEX, 0.6, (220, 220, 220), 1, cv2.LINE_AA)
    cv2.putText(img, f"turned {args.yaw_deg:g} deg", (SCALE * sensor.width + 8, img.shape[0] - 12),
                cv2.FONT_HERSHEY_SIMPLEX, 0.6, (220, 220, 220), 1, cv2.LINE_AA)
    cv2.putText(img, f"right hand, {HAND_PX}x{HAND_PX} px of {sensor.width}x{sensor.height}",
                (2 * SCALE * sensor.width + 8, img.shape[0] - 12),
                cv2.FONT_HERSHEY_SIMPLEX, 0.6, (220, 220, 220), 1, cv2.LINE_AA)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(args.out) as tmp:
        if not cv2.imwrite(str(tmp), img):
            raise OSError(f"{args.out}: could not write the image")
    print(f"wrote {args.out} ({img.shape[1]}x{img.shape[0]})")

    if args.frames > 0:
        times = {label: 0.0 for label in renders}
        done = 0
        while done < args.frames:
            for label, (renderer, data, q) in renders.items():
                t0 = time.perf_counter()
                for _ in range(20):
                    renderer.render_m(data)
                times[label] += time.perf_counter() - t0
            done += 20
        fps = {label: done / t for label, t in times.items()}
        print(f"depth renders at {sensor.width}x{sensor.height}, {done} per body, one process:")
        for label, value in fps.items():
            print(f"  {label:7s} {value:7.1f} frames/s")
        print(f"  after / before: {fps['after'] / fps['before']:.3f}")
    for renderer, _, _ in renders.values():
        renderer.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
