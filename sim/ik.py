"""Inverse kinematics of an arm: palm position and orientation by damped least squares.

Each iteration linearises the palm site's pose with MuJoCo's Jacobians
(``mj_jacSite``: translational and rotational, world frame) over the arm's seven
hinge DOFs and takes the damped least-squares step

    dq = J^T (J J^T + lambda^2 I)^-1 e,   e = [p* - p ; w * log(R* R^T)]

(Wampler 1986; Buss, "Introduction to inverse kinematics with Jacobian transpose,
pseudoinverse and damped least squares methods", 2004), clamped to the joint ranges.
Position comes first: the orientation step lives in the position task's null space
(task-priority IK), so a target orientation outside the joints' ranges costs a
little twist, never reach. Warm-started from the previous frame it converges in a few iterations.

The legs (:func:`solve_leg`) are two links in a plane, solved in closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from .build import SignerModel

__all__ = ["IKSettings", "IKResult", "solve_palm", "solve_leg"]


@dataclass(frozen=True, slots=True)
class IKSettings:
    max_iters: int = 60
    damping: float = 0.02            # lambda of the position task's damped pseudo-inverse (m)
    damping_rot: float = 0.3         # lambda of the orientation task's (rad): keeps it gentle
    tol_pos_m: float = 2e-4
    tol_rot_rad: float = 2e-3
    max_step_rad: float = 0.35       # per iteration and joint, keeps the linearisation honest


@dataclass(frozen=True, slots=True)
class IKResult:
    pos_error_m: float
    rot_error_rad: float
    iterations: int


def _rotation_error(target: NDArray[np.float64], current: NDArray[np.float64]) -> NDArray[np.float64]:
    """Axis-angle vector (world frame) of the rotation taking ``current`` to ``target``."""
    q_t = np.empty(4)
    q_c = np.empty(4)
    mujoco.mju_mat2Quat(q_t, target.reshape(9))
    mujoco.mju_mat2Quat(q_c, current.reshape(9))
    q_err = np.empty(4)
    q_inv = np.empty(4)
    mujoco.mju_negQuat(q_inv, q_c)
    mujoco.mju_mulQuat(q_err, q_t, q_inv)
    vel = np.empty(3)
    mujoco.mju_quat2Vel(vel, q_err, 1.0)
    return vel


def _damped_pinv(J: NDArray[np.float64], damping: NDArray[np.float64]) -> NDArray[np.float64]:
    """J^T (J J^T + damping)^-1, ``damping`` = lambda^2 I."""
    return J.T @ np.linalg.inv(J @ J.T + damping)


def _prioritised_step(jac_pos, jac_rot, err_pos, err_rot, damping_pos: NDArray[np.float64],
                      damping_rot: NDArray[np.float64], eye: NDArray[np.float64]
                      ) -> NDArray[np.float64]:
    """Position first; orientation only in the position task's null space.

    Siciliano & Slotine, "A general framework for managing multiple tasks in highly
    redundant robotic systems", ICAR 1991, with damped pseudo-inverses. ``damping_*``:
    lambda^2 I of each task; ``eye``: the identity over the joints.
    """
    jp_pinv = _damped_pinv(jac_pos, damping_pos)
    dq = jp_pinv @ err_pos
    null = eye - jp_pinv @ jac_pos
    jr_null = jac_rot @ null
    return dq + null @ (_damped_pinv(jr_null, damping_rot) @ (err_rot - jac_rot @ dq))


def _norm(v: NDArray[np.float64]) -> float:
    """``np.linalg.norm`` of a vector (the same sqrt of the same dot product), without
    its dispatch."""
    return math.sqrt(v.dot(v))


def solve_palm(sm: SignerModel, data: mujoco.MjData, side: str, target_pos_m: NDArray[np.float64],
               target_rot: NDArray[np.float64], settings: IKSettings = IKSettings()) -> IKResult:
    """Move ``side``'s arm joints in ``data.qpos`` so its palm site reaches the target.

    ``target_rot`` is the world rotation whose columns are the palm's finger
    direction, palm normal and their cross product (the palm site's axes).
    Leaves ``data`` with kinematics computed for the final pose.
    """
    m = sm.model
    site = sm.palm_sites[side]
    dofs = sm.arm_dofs[side]
    qadr = sm.arm_qpos[side]
    jnt = m.dof_jntid[dofs]
    lo, hi = m.jnt_range[jnt, 0], m.jnt_range[jnt, 1]
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    damping_pos = settings.damping ** 2 * np.eye(3)
    damping_rot = settings.damping_rot ** 2 * np.eye(3)
    eye = np.eye(len(dofs))
    e = np.zeros(6)
    prev_rot_err = np.inf
    for it in range(settings.max_iters + 1):
        mujoco.mj_kinematics(m, data)
        pos = data.site_xpos[site]
        e[:3] = target_pos_m - pos
        e[3:] = _rotation_error(target_rot, data.site_xmat[site].reshape(3, 3))
        pos_err = _norm(e[:3])
        rot_err = _norm(e[3:])
        # Done when the palm is there and its orientation is reached or stops improving
        # (an orientation beyond the joint ranges is approached, never reached).
        if pos_err < settings.tol_pos_m and (rot_err < settings.tol_rot_rad or
                                             prev_rot_err - rot_err < settings.tol_rot_rad):
            break
        if it == settings.max_iters:
            break
        prev_rot_err = rot_err
        mujoco.mj_comPos(m, data)
        mujoco.mj_jacSite(m, data, jacp, jacr, site)
        jp, jr = jacp[:, dofs].copy(), jacr[:, dofs].copy()
        q = data.qpos[qadr]
        for _ in range(3):   # joints pushed against a limit leave the step (active set)
            dq = _prioritised_step(jp, jr, e[:3], e[3:], damping_pos, damping_rot, eye)
            blocked = ((q <= lo + 1e-6) & (dq < 0)) | ((q >= hi - 1e-6) & (dq > 0))
            if not blocked.any():
                break
            jp[:, blocked] = 0.0
            jr[:, blocked] = 0.0
        peak = np.abs(dq).max()
        if peak > settings.max_step_rad:   # scale, not clip: keeps the step's direction
            dq *= settings.max_step_rad / peak
        data.qpos[qadr] = np.clip(data.qpos[qadr] + dq, lo, hi)
    return IKResult(pos_err, rot_err, it)


def solve_leg(thigh_m: float, shank_m: float, forward_m: float, up_m: float
              ) -> tuple[float, float]:
    """Hip flexion and knee flexion (rad) that put the ankle at (forward, up) from the hip.

    Two links in the sagittal plane of the pelvis, closed form (law of cosines), knee in
    front: the thigh's angle forward of the pelvis's down axis and the knee's bend. A
    target beyond reach is approached with the leg straight along it.
    """
    d = float(np.clip(np.hypot(forward_m, up_m), abs(thigh_m - shank_m) + 1e-9,
                      thigh_m + shank_m))
    towards = np.arctan2(forward_m, -up_m)
    cos_knee = (thigh_m ** 2 + shank_m ** 2 - d ** 2) / (2 * thigh_m * shank_m)
    cos_hip = (thigh_m ** 2 + d ** 2 - shank_m ** 2) / (2 * thigh_m * d)
    knee = np.pi - np.arccos(np.clip(cos_knee, -1.0, 1.0))
    hip = towards + np.arccos(np.clip(cos_hip, -1.0, 1.0))
    return float(hip), float(knee)
