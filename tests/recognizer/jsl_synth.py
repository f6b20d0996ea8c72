"""Hand-built synthetic inputs for the recognizer tests (no simulator, no files).

Skeletons follow the SDK conventions of ``jsl.core.recording``: metres, +x the
subject's right, +y up, +z away from the sensor; depth images are mirrored
(``u = cx + fx X / Z``) with planar z in millimetres, 0 = no reading.
"""

from __future__ import annotations

import numpy as np

from jsl.recognizer import JOINTS, Intrinsics, Recording
from jsl.core.recording import JOINT_INDEX, TRACKED

FX = 285.63
INTR = Intrinsics(320, 240, FX, FX, 159.5, 119.5)
J = JOINT_INDEX


def blob_crop(side: int = 36, near_mm: int = 1800, far_mm: int = 2300, radius: float = 9.0,
              center: tuple[float, float] | None = None) -> np.ndarray:
    """A square crop: a near disc (the hand) on a far background (the body)."""
    r, c = np.mgrid[0:side, 0:side]
    cy, cx = ((side - 1) / 2, (side - 1) / 2) if center is None else center
    crop = np.full((side, side), far_mm, np.uint16)
    crop[(r - cy) ** 2 + (c - cx) ** 2 <= radius ** 2] = near_mm
    return crop


def shaped_hand_crop(side: int = 40, base_mm: int = 1800) -> np.ndarray:
    """An asymmetric hand-like depth crop: a palm with a depth ramp and one 'finger'."""
    r, c = np.mgrid[0:side, 0:side].astype(float)
    crop = np.zeros((side, side), np.uint16)
    palm = ((r - 24) / 8) ** 2 + ((c - 19) / 7) ** 2 <= 1
    finger = (np.abs(c - 23) <= 2) & (r >= 6) & (r <= 18)
    crop[palm] = (base_mm + 2 * (c[palm] - 19) + 1.5 * (r[palm] - 24)).astype(np.uint16)
    crop[finger] = (base_mm - 15 + 0.8 * r[finger]).astype(np.uint16)
    return crop


def rest_skeleton(n_frames: int, distance_m: float = 2.0) -> np.ndarray:
    """(T, 20, 3) standing subject facing the sensor at ``distance_m`` (arms down)."""
    base = np.zeros((20, 3))
    z = distance_m
    spots = {
        "HIP_CENTER": (0, -0.1, z), "SPINE": (0, 0.1, z), "SHOULDER_CENTER": (0, 0.4, z),
        "HEAD": (0, 0.6, z),
        "SHOULDER_LEFT": (-0.18, 0.38, z), "ELBOW_LEFT": (-0.22, 0.12, z),
        "WRIST_LEFT": (-0.24, -0.1, z), "HAND_LEFT": (-0.25, -0.16, z),
        "SHOULDER_RIGHT": (0.18, 0.38, z), "ELBOW_RIGHT": (0.22, 0.12, z),
        "WRIST_RIGHT": (0.24, -0.1, z), "HAND_RIGHT": (0.25, -0.16, z),
        "HIP_LEFT": (-0.1, -0.15, z), "KNEE_LEFT": (-0.1, -0.55, z),
        "ANKLE_LEFT": (-0.1, -0.95, z), "FOOT_LEFT": (-0.1, -1.0, z - 0.08),
        "HIP_RIGHT": (0.1, -0.15, z), "KNEE_RIGHT": (0.1, -0.55, z),
        "ANKLE_RIGHT": (0.1, -0.95, z), "FOOT_RIGHT": (0.1, -1.0, z - 0.08),
    }
    for name, p in spots.items():
        base[J[name]] = p
    return np.repeat(base[None], n_frames, axis=0)


def sign_skeleton(kind: str, n_frames: int, *, distance_m: float = 2.0,
                  rng: np.random.RandomState | None = None, noise_m: float = 0.005) -> np.ndarray:
    """Skeleton of a two-handed toy sign. ``kind``: 'circle' (hands circle in front of the
    chest) or 'updown' (hands move up and down in front of the chest)."""
    sk = rest_skeleton(n_frames, distance_m)
    t = np.linspace(0, 1, n_frames)
    z = distance_m
    for side, sx in (("LEFT", -1.0), ("RIGHT", 1.0)):
        if kind == "circle":
            hx = sx * (0.15 + 0.08 * np.cos(2 * np.pi * t))
            hy = 0.15 + 0.08 * np.sin(2 * np.pi * t)
        elif kind == "updown":
            hx = sx * 0.15 * np.ones_like(t)
            hy = 0.05 + 0.2 * t
        else:
            raise ValueError(kind)
        hz = z - 0.35 * np.ones_like(t)
        sk[:, J[f"HAND_{side}"]] = np.stack([hx, hy, hz], 1)
        sk[:, J[f"WRIST_{side}"]] = np.stack([hx, hy - 0.06, hz + 0.03], 1)
        sk[:, J[f"ELBOW_{side}"]] = np.stack([sx * 0.24 + 0 * t, 0.1 + 0 * t, z - 0.15 + 0 * t], 1)
    if rng is not None and noise_m > 0:
        sk = sk + rng.normal(0, noise_m, sk.shape)
    return sk


def render_depth(skeleton_m: np.ndarray, *, hand_shape: str = "disc", wall_mm: int = 3500,
                 intr: Intrinsics = INTR) -> tuple[np.ndarray, np.ndarray]:
    """Depth (T, H, W) uint16 and user mask (T, H, W) of a box torso and two hands.

    ``hand_shape``: 'disc' (a flat disc, radius 70 mm) or 'bar' (a 160 x 50 mm bar along
    the forearm direction's perpendicular) — two hand shapes for the same arm motion.
    """
    n = skeleton_m.shape[0]
    v, u = np.mgrid[0:intr.height, 0:intr.width].astype(np.float64)
    depth = np.full((n, intr.height, intr.width), wall_mm, np.float64)
    user = np.zeros((n, intr.height, intr.width), bool)
    for t in range(n):
        sk = skeleton_m[t]
        # torso: a fronto-parallel box from the hips to the shoulders
        z = sk[J["SPINE"], 2]
        x = (u - intr.cx) * z / intr.fx
        y = (intr.cy - v) * z / intr.fy
        torso = (np.abs(x) < 0.22) & (y > -0.2) & (y < 0.45)
        head = (x ** 2 + (y - 0.6) ** 2) < 0.1 ** 2
        body = torso | head
        depth[t][body] = z * 1000
        user[t] |= body
        for side in ("LEFT", "RIGHT"):
            h = sk[J[f"HAND_{side}"]]
            xh = (u - intr.cx) * h[2] / intr.fx - h[0]
            yh = (intr.cy - v) * h[2] / intr.fy - h[1]
            if hand_shape == "disc":
                m = xh ** 2 + yh ** 2 < 0.07 ** 2
            elif hand_shape == "bar":
                m = (np.abs(xh) < 0.08) & (np.abs(yh) < 0.025)
            else:
                raise ValueError(hand_shape)
            d = h[2] * 1000 + 30 * (xh / 0.07)          # a slight tilt: depth ramp along x
            closer = m & (d < depth[t])
            depth[t][closer] = d[closer]
            user[t] |= m
    return np.round(depth).astype(np.uint16), user


def make_recording(kind: str = "circle", n_frames: int = 24, *, seed: int = 0,
                   distance_m: float = 2.0, hand_shape: str = "disc", with_depth: bool = True,
                   sign: str | None = None) -> Recording:
    """A complete synthetic recording (seeded by ``seed``)."""
    rng = np.random.RandomState(seed)
    sk = sign_skeleton(kind, n_frames, distance_m=distance_m, rng=rng).astype(np.float32)
    ts = np.full((n_frames, len(JOINTS)), TRACKED, np.uint8)
    depth = user = None
    if with_depth:
        depth, user = render_depth(sk.astype(np.float64), hand_shape=hand_shape)
    label = sign if sign is not None else f"{kind}_{hand_shape}"
    return Recording(sk, ts, 30.0, {"sign": label}, INTR, depth, user,
                     source=f"<synth {label} seed={seed}>")
