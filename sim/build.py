"""The signer: a MuJoCo humanoid with fingered hands, generated from anthropometry.

:func:`build_spec` loads ``models/jsl_signer/signer_template.xml`` (room, floor,
wall, light, clip planes) with :class:`mujoco.MjSpec` and adds:

- ``root`` free joint on the pelvis (placement and yaw in the room; kinematic only),
- spine (3 hinges), neck (2 hinges), head,
- per arm (prefix ``r_`` / ``l_``, menagerie style): shoulder (3 hinges: flexion,
  abduction, rotation), elbow, forearm pronation, wrist (flexion, deviation),
- per hand 20 joints: four fingers with MCP flexion + abduction, PIP and DIP, and a
  thumb with CMC abduction + opposition, MCP and IP,
- per leg (prefix ``r_`` / ``l_``): hip flexion, knee, ankle (3 hinges, sagittal:
  crouch, bow and kick; :data:`LEG_JOINTS`), hanging from the hip joint centres,
- a site per Kinect v1 skeleton joint, named as in :data:`jsl.core.recording.JOINTS`,
  where the SDK's tracker reports it (not the anatomical joint centre; see
  :data:`KINECT_TORSO_SITES`), and a ``{r,l}_palm`` site per hand, the
  inverse-kinematics target,
- the sensor camera :data:`jsl.sim.render.CAMERA_NAME` with the sensor's field of view.

Body frame (zero pose): x forward, y to the signer's left, z up; arms hang down with
the palms facing the thighs. All signer geoms are in geom group 1, the room in group
0, so a renderer can show either alone.

Geometry (``docs/body.md``): the trunk is two lofted meshes (pelvis, and chest with
rounded shoulders) through super-elliptic cross-sections at anthropometric widths and
depths; arms and legs are tapered capsules (convex hulls of two spheres) from
:mod:`jsl.sim.meshes`; the palm is the hull of spheres at its corners and thenar
eminence; fingers, neck, deltoids, head and feet are capsules and ellipsoids. Every
geom is visual only (no contacts: the playback is kinematic).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from jsl.core.recording import JOINTS

from ._paths import data_path
from .body import Anthropometry
from .camera import DepthSensor
from .meshes import Section, add_mesh_geom, loft, rounded_hull, tapered_capsule
from .render import CAMERA_NAME, SIGNER_GROUP

__all__ = ["build_spec", "build_model", "SignerModel", "ARM_JOINTS", "FINGERS", "HAND_JOINTS",
           "LEG_JOINTS", "template_path", "N_HINGES", "THUMB_TILT_RAD"]

_SKIN = (0.87, 0.72, 0.62, 1.0)
_CLOTH = (0.25, 0.35, 0.55, 1.0)
_DEG = np.pi / 180

#: Arm joints in kinematic order (prefix with ``r_`` or ``l_``), with ranges in degrees.
ARM_JOINTS: dict[str, tuple[float, float]] = {
    "shoulder_flex": (-60, 180),
    "shoulder_abd": (-45, 170),
    "shoulder_rot": (-95, 95),
    "elbow": (0, 150),
    "forearm_pro": (-95, 95),
    "wrist_flex": (-75, 80),
    "wrist_dev": (-30, 40),
}
FINGERS = ("index", "middle", "ring", "little")
#: Hand joints (prefix with ``r_`` or ``l_``).
HAND_JOINTS: tuple[str, ...] = tuple(
    [f"{f}_{j}" for f in FINGERS for j in ("mcp", "abd", "pip", "dip")]
    + ["thumb_cmc_abd", "thumb_cmc_opp", "thumb_mcp", "thumb_ip"])
#: The thumb's outward angle from alongside the index at zero joint angles.
THUMB_TILT_RAD = 20 * np.pi / 180
#: Leg joints in kinematic order (prefix with ``r_`` or ``l_``), with ranges in degrees.
#: All three turn about the body's lateral axis, positive = flexion: ``hip_flex`` swings
#: the thigh forward, ``knee`` bends the shank back, ``ankle`` lifts the toes
#: (dorsiflexion). Zero = standing straight (the JSL signer's only pose).
LEG_JOINTS: dict[str, tuple[float, float]] = {
    "hip_flex": (-30, 125),
    "knee": (0, 150),
    "ankle": (-50, 40),
}
#: The joints' axes in the parent frame (x forward, y to the signer's left, z up).
_LEG_AXES = {"hip_flex": (0, -1, 0), "knee": (0, 1, 0), "ankle": (0, -1, 0)}
#: Hinge joints of the whole signer (excluding the root free joint).
N_HINGES = 3 + 2 + 2 * (len(ARM_JOINTS) + len(HAND_JOINTS) + len(LEG_JOINTS))

# Finger segment lengths as fractions of the finger length (middle finger = 1).
_PHALANGES = (0.45, 0.30, 0.25)
_FINGER_SCALE = {"index": 0.94, "middle": 1.0, "ring": 0.95, "little": 0.78}
_FINGER_X = {"index": 0.375, "middle": 0.125, "ring": -0.125, "little": -0.375}
# Finger radius at the base as a fraction of hand breadth; each phalanx 9 % thinner.
_FINGER_RADIUS = {"index": 0.110, "middle": 0.112, "ring": 0.104, "little": 0.094}
# Limb radii (fractions of stature) at the proximal and distal end of each tapered
# segment, clothing included: upper-arm, forearm, wrist, thigh, knee, calf and ankle
# girths of adult surveys divided by 2 pi (a 1.76 m adult: 4.8 cm at the upper arm,
# 2.7 cm at the wrist, 8.3 cm at the top of the thigh, 3.0 cm above the ankle).
_LIMB_RADIUS = {
    "upper_arm": (0.027, 0.021),
    "forearm": (0.024, 0.0155),
    "thigh": (0.047, 0.030),
    "knee_calf": (0.029, 0.031),
    "calf_ankle": (0.031, 0.017),
}


def template_path() -> Path:
    """The MJCF template ``models/jsl_signer/signer_template.xml``."""
    return data_path("models", "jsl_signer", "signer_template.xml")


def _quat_from_matrix(mat: NDArray[np.float64]) -> NDArray[np.float64]:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(mat, np.float64).reshape(9))
    return quat


def _capsule(body: mujoco.MjsBody, name: str, start, end, radius: float, rgba=_SKIN) -> None:
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[radius, 0, 0],
                  fromto=[*start, *end], group=SIGNER_GROUP, contype=0, conaffinity=0,
                  rgba=list(rgba))


def _ellipsoid(body: mujoco.MjsBody, name: str, pos, radii, rgba=_SKIN) -> None:
    body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_ELLIPSOID, size=list(radii), pos=list(pos),
                  group=SIGNER_GROUP, contype=0, conaffinity=0, rgba=list(rgba))


def _tapered(spec: mujoco.MjSpec, body: mujoco.MjsBody, name: str, start, end,
             radii: tuple[float, float], stature_m: float, rgba=_CLOTH) -> None:
    """A tapered capsule with radii given as fractions of stature."""
    mesh = tapered_capsule(start, end, radii[0] * stature_m, radii[1] * stature_m)
    add_mesh_geom(spec, body, name, mesh, rgba, SIGNER_GROUP)


def _hinge(body: mujoco.MjsBody, name: str, axis, range_deg: tuple[float, float]) -> None:
    body.add_joint(name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=list(axis),
                   range=[range_deg[0] * _DEG, range_deg[1] * _DEG], limited=True)


def _site(body: mujoco.MjsBody, name: str, pos, quat=None) -> None:
    kwargs = {} if quat is None else {"quat": list(quat)}
    body.add_site(name=name, pos=list(pos), size=[0.01, 0, 0], group=4, **kwargs)


def _add_hand(spec: mujoco.MjSpec, forearm: mujoco.MjsBody, side: str, a: Anthropometry) -> None:
    """Wrist, palm, four fingers and a thumb, hanging down (fingers along -z)."""
    s = 1.0 if side == "l" else -1.0              # +y is the signer's left
    f = np.array([0.0, 0.0, -1.0])                # finger direction
    n = np.array([0.0, -s, 0.0])                  # palm normal: medial
    flex_axis = np.cross(f, n)                    # positive flexion curls towards the palm
    palm_len, breadth = a.palm_length_m, a.hand_breadth_m
    thick = 0.32 * breadth
    finger_len = a.hand_length_m - palm_len

    hand = forearm.add_body(name=f"{side}_hand", pos=[0, 0, -a.forearm_m])
    _hinge(hand, f"{side}_wrist_flex", flex_axis, ARM_JOINTS["wrist_flex"])
    _hinge(hand, f"{side}_wrist_dev", n, ARM_JOINTS["wrist_dev"])
    # Palm: a rounded slab over the knuckles, narrowing to the wrist, with the thenar
    # eminence (the thumb's ball) bulging on the palm side.
    r = 0.5 * thick
    knuckle_x, wrist_x = 0.5 * breadth - r, 0.36 * breadth - r
    corners = [[knuckle_x, 0, -palm_len + 0.6 * r], [-knuckle_x, 0, -palm_len + 0.6 * r],
               [wrist_x, 0, -0.6 * r], [-wrist_x, 0, -0.6 * r],
               [0.22 * breadth, 0.25 * r * -s, -0.35 * palm_len]]
    add_mesh_geom(spec, hand, f"{side}_palm",
                  rounded_hull(corners, [r, r, r, r, 1.05 * r], n_around=12), _SKIN, SIGNER_GROUP)
    # The palm site's axes are (f, n, f x n): what the IK orientation target refers to.
    palm_frame = np.column_stack([f, n, np.cross(f, n)])
    _site(hand, f"{side}_palm", [0, 0, -a.palm_centre_m], _quat_from_matrix(palm_frame))

    radius = 0.105 * breadth          # the thumb's scale
    spread_axis = np.cross(f, [1.0, 0.0, 0.0])    # positive abduction: towards the thumb (+x)
    for finger in FINGERS:
        segments = [frac * finger_len * _FINGER_SCALE[finger] for frac in _PHALANGES]
        body = hand.add_body(name=f"{side}_{finger}_1",
                             pos=[_FINGER_X[finger] * breadth, 0, -palm_len])
        _hinge(body, f"{side}_{finger}_mcp", flex_axis, (-20, 95))
        _hinge(body, f"{side}_{finger}_abd", spread_axis, (-25, 25))
        for k, seg in enumerate(segments):
            if k > 0:      # PIP, then DIP, at the end of the previous phalanx
                body = body.add_body(name=f"{side}_{finger}_{k + 1}", pos=[0, 0, -segments[k - 1]])
                _hinge(body, f"{side}_{finger}_{('pip', 'dip')[k - 1]}", flex_axis, (0, 110))
            _capsule(body, f"{side}_{finger}_{k + 1}", [0, 0, 0], [0, 0, -seg],
                     _FINGER_RADIUS[finger] * breadth * (1.0 - 0.09 * k))

    # Thumb: from the base of the palm on the thumb side (+x), alongside the index.
    tilt = THUMB_TILT_RAD
    d = np.array([np.sin(tilt), 0.0, -np.cos(tilt)])          # thumb direction at zero pose
    abd_axis = np.cross(d, [1.0, 0.0, 0.0])                    # swings the thumb out to +x
    abd_axis /= np.linalg.norm(abd_axis)
    opp_axis = np.cross(d, n)                                  # folds it over the palm
    opp_axis /= np.linalg.norm(opp_axis)
    cmc = hand.add_body(name=f"{side}_thumb_1",
                        pos=[0.38 * breadth, 0.15 * thick * -s, -0.12 * palm_len])
    _hinge(cmc, f"{side}_thumb_cmc_abd", abd_axis, (-30, 95))
    _hinge(cmc, f"{side}_thumb_cmc_opp", opp_axis, (-10, 95))
    lengths = (0.25 * a.hand_length_m, 0.17 * a.hand_length_m, 0.14 * a.hand_length_m)
    _capsule(cmc, f"{side}_thumb_1", [0, 0, 0], d * lengths[0], 1.25 * radius)
    mcp = cmc.add_body(name=f"{side}_thumb_2", pos=list(d * lengths[0]))
    _hinge(mcp, f"{side}_thumb_mcp", opp_axis, (-10, 90))
    _capsule(mcp, f"{side}_thumb_2", [0, 0, 0], d * lengths[1], 1.05 * radius)
    ip = mcp.add_body(name=f"{side}_thumb_3", pos=list(d * lengths[1]))
    _hinge(ip, f"{side}_thumb_ip", opp_axis, (-10, 100))
    _capsule(ip, f"{side}_thumb_3", [0, 0, 0], d * lengths[2], 0.95 * radius)


def _add_arm(spec: mujoco.MjSpec, torso: mujoco.MjsBody, side: str, a: Anthropometry,
             shoulder_z: float) -> None:
    s = 1.0 if side == "l" else -1.0
    half_w = 0.5 * a.shoulder_width_m
    upper = torso.add_body(name=f"{side}_upper_arm", pos=[0, s * half_w, shoulder_z])
    _hinge(upper, f"{side}_shoulder_flex", [0, -1, 0], ARM_JOINTS["shoulder_flex"])
    _hinge(upper, f"{side}_shoulder_abd", [s, 0, 0], ARM_JOINTS["shoulder_abd"])
    _hinge(upper, f"{side}_shoulder_rot", [0, 0, s], ARM_JOINTS["shoulder_rot"])
    H = a.stature_m
    # The deltoid rounds the shoulder over the joint; the arm tapers to the elbow.
    _ellipsoid(upper, f"{side}_deltoid", [0, 0, -0.1 * a.upper_arm_m],
               [0.031 * H, 0.029 * H, 0.045 * H], _CLOTH)
    _tapered(spec, upper, f"{side}_upper_arm", [0, 0, -0.15 * a.upper_arm_m],
             [0, 0, -a.upper_arm_m], _LIMB_RADIUS["upper_arm"], H)

    fore = upper.add_body(name=f"{side}_forearm", pos=[0, 0, -a.upper_arm_m])
    _hinge(fore, f"{side}_elbow", [0, -1, 0], ARM_JOINTS["elbow"])
    _hinge(fore, f"{side}_forearm_pro", [0, 0, s], ARM_JOINTS["forearm_pro"])
    _tapered(spec, fore, f"{side}_forearm", [0, 0, 0], [0, 0, -0.97 * a.forearm_m],
             _LIMB_RADIUS["forearm"], H)
    _add_hand(spec, fore, side, a)


def _add_leg(spec: mujoco.MjSpec, pelvis: mujoco.MjsBody, side: str, a: Anthropometry) -> None:
    """Thigh (``{side}_leg``, hip joint), shank (``{side}_shank``, knee) and foot
    (``{side}_foot``, ankle); the joints of :data:`LEG_JOINTS`."""
    s = 1.0 if side == "l" else -1.0
    H = a.stature_m
    hip_y = s * 0.5 * a.hip_joint_spacing_m
    hip_to_knee = a.hip_height_m - a.knee_height_m
    knee_to_ankle = a.knee_height_m - a.ankle_height_m
    leg = pelvis.add_body(name=f"{side}_leg", pos=[0, hip_y, 0])
    _hinge(leg, f"{side}_hip_flex", _LEG_AXES["hip_flex"], LEG_JOINTS["hip_flex"])
    _tapered(spec, leg, f"{side}_thigh", [0, 0, -0.01 * H], [0, 0, -hip_to_knee],
             _LIMB_RADIUS["thigh"], H)
    shank = leg.add_body(name=f"{side}_shank", pos=[0, 0, -hip_to_knee])
    _hinge(shank, f"{side}_knee", _LEG_AXES["knee"], LEG_JOINTS["knee"])
    calf_z = -0.3 * knee_to_ankle
    _tapered(spec, shank, f"{side}_knee", [0, 0, 0], [0, 0, calf_z],
             _LIMB_RADIUS["knee_calf"], H)
    _tapered(spec, shank, f"{side}_shank", [0, 0, calf_z], [0, 0, -knee_to_ankle],
             _LIMB_RADIUS["calf_ankle"], H)
    foot = shank.add_body(name=f"{side}_foot", pos=[0, 0, -knee_to_ankle])
    _hinge(foot, f"{side}_ankle", _LEG_AXES["ankle"], LEG_JOINTS["ankle"])
    _ellipsoid(foot, f"{side}_foot", [0.055 * a.stature_m, 0, -a.ankle_height_m + 0.035],
               [0.075 * a.stature_m, 0.03 * a.stature_m, 0.02 * a.stature_m], (0.2, 0.2, 0.2, 1))


def _pelvis_sections(a: Anthropometry) -> list[Section]:
    """The pelvis from below the crotch to above the iliac crest (z from the hip joints)."""
    H, d = a.stature_m, a.torso_depth_m
    hip, waist = 0.5 * a.hip_breadth_m, 0.085 * H
    return [Section(-0.075 * H, 0.82 * hip, 0.34 * d, 0.40 * d),
            Section(-0.03 * H, hip, 0.42 * d, 0.52 * d),
            Section(0.015 * H, 0.97 * hip, 0.43 * d, 0.50 * d),
            Section(0.06 * H, 1.03 * waist, 0.45 * d, 0.44 * d),
            Section(0.095 * H, waist, 0.45 * d, 0.42 * d)]


def _chest_sections(a: Anthropometry, shoulder_z: float) -> list[Section]:
    """Waist, chest and shoulders up to the base of the neck (z from the torso origin).

    Widest over the shoulder joints, deepest at nipple height (chest depth
    ``torso_depth_m``, more of it in front), sloping like the trapezius (about 20 degrees)
    from the shoulders up to the neck.
    """
    H, d = a.stature_m, a.torso_depth_m
    chest, shoulder, waist = 0.5 * a.chest_breadth_m, 0.5 * a.shoulder_width_m, 0.085 * H
    return [Section(-0.02 * H, waist, 0.45 * d, 0.42 * d),
            Section(0.04 * H, 0.98 * waist, 0.46 * d, 0.42 * d),
            Section(0.09 * H, 0.97 * chest, 0.52 * d, 0.45 * d, exponent=2.3),
            Section(0.13 * H, chest, 0.56 * d, 0.45 * d, exponent=2.3),
            Section(shoulder_z - 0.055 * H, 1.03 * chest, 0.52 * d, 0.45 * d, exponent=2.3),
            Section(shoulder_z - 0.02 * H, 0.97 * shoulder, 0.40 * d, 0.38 * d),
            Section(shoulder_z, 0.96 * shoulder, 0.30 * d, 0.32 * d, exponent=2.2),
            Section(shoulder_z + 0.015 * H, 0.82 * shoulder, 0.24 * d, 0.27 * d, exponent=2.2),
            Section(shoulder_z + 0.028 * H, 0.58 * shoulder, 0.20 * d, 0.24 * d, exponent=2.0),
            Section(shoulder_z + 0.04 * H, 0.36 * shoulder, 0.16 * d, 0.20 * d, exponent=2.0),
            Section(shoulder_z + 0.05 * H, 0.032 * H, 0.14 * d, 0.17 * d, exponent=2.0)]


#: Kinect v1 tracker joints on the torso and legs, standing in the zero pose: (body,
#: forward, lateral (+ = the body's own side), height above the floor), fractions of
#: stature. Measured on MSRC-12 (``assets/fidelity/kinect_v1_skeleton.json``): joint
#: offsets as ratios to the shoulder-joint separation, placed with that separation
#: = 0.19 H, which puts HEAD at the head's centre and ANKLE at the ankle.
#: The tracker's joints are not anatomical centres: its hips sit 0.085 H apart, just
#: above the hip joints; SPINE 0.044 H above HIP_CENTER; SHOULDER_CENTER at
#: the base of the neck; the shoulders (lateral: :data:`KINECT_SHOULDER_FRACTION`) 0.065 H
#: below and inside the shoulder joint centres, fixed to the torso (a steady shoulder
#: separation; the upper arm then lengthens as the arm rises, where the real tracker's
#: shortens by ~10 %); knees and ankles a little below and inside the anatomical ones.
KINECT_TORSO_SITES: dict[str, tuple[str, float, float, float]] = {
    "HIP_CENTER": ("pelvis", 0.0, 0.0, 0.579),
    "SPINE": ("torso", 0.0, 0.0, 0.623),
    "SHOULDER_CENTER": ("torso", 0.0, 0.0, 0.8275),
    "HEAD": ("neck", 0.012, 0.0, 0.934),
    "SHOULDER": ("torso", 0.0, float("nan"), 0.7525),
    "HIP": ("{s}_leg", 0.0, 0.04275, 0.5363),
    "KNEE": ("{s}_shank", 0.0, 0.059, 0.2493),
    "ANKLE": ("{s}_shank", 0.0, 0.067, 0.0315),
    "FOOT": ("{s}_foot", 0.045, 0.074, 0.0097),
}
#: Kinect shoulder-joint separation / the body's shoulder width (0.19 H / 0.23 H).
KINECT_SHOULDER_FRACTION = 0.19 / 0.23
#: Kinect ELBOW and WRIST down the forearm from the elbow joint, as fractions of the
#: forearm (the tracker's elbow sits below the joint when the arm hangs, its wrist at
#: the wrist crease), and HAND beyond the crease, as a fraction of the hand length
#: (at the knuckles: about the centre of an open hand).
KINECT_ELBOW_FRACTION = 0.14
KINECT_WRIST_FRACTION = 1.03
KINECT_HAND_FRACTION = 0.44


def _add_kinect_sites(spec: mujoco.MjSpec, a: Anthropometry) -> None:
    """The 20 Kinect v1 joint sites, where the SDK's tracker reports them.

    Arm sites ride on their limb (ELBOW, WRIST and HAND by the fractions above);
    torso and leg sites are placed at :data:`KINECT_TORSO_SITES` in the zero
    pose, in the frame of the body that carries them.
    """
    H = a.stature_m
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    for side, up in (("l", "LEFT"), ("r", "RIGHT")):
        _site(spec.body(f"{side}_forearm"), f"ELBOW_{up}",
              [0, 0, -KINECT_ELBOW_FRACTION * a.forearm_m])
        _site(spec.body(f"{side}_forearm"), f"WRIST_{up}",
              [0, 0, -KINECT_WRIST_FRACTION * a.forearm_m])
        _site(spec.body(f"{side}_hand"), f"HAND_{up}",
              [0, 0, -KINECT_HAND_FRACTION * a.hand_length_m])
    for joint, (body, fwd, lat, height) in KINECT_TORSO_SITES.items():
        for side, up in ((("l", "LEFT"), ("r", "RIGHT")) if "{s}" in body or np.isnan(lat)
                         else (("", ""),)):
            s = 1.0 if side != "r" else -1.0
            y = (0.5 * KINECT_SHOULDER_FRACTION * a.shoulder_width_m if np.isnan(lat)
                 else lat * H)
            target = np.array([fwd * H, s * y, height * H])
            bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body.format(s=side))
            local = data.xmat[bid].reshape(3, 3).T @ (target - data.xpos[bid])
            _site(spec.body(body.format(s=side)), f"{joint}_{up}" if up else joint, local)


def build_spec(subject: Anthropometry, sensor: DepthSensor) -> mujoco.MjSpec:
    """The scene with ``subject`` standing at the origin, facing +x, and the sensor camera."""
    spec = mujoco.MjSpec.from_file(str(template_path()))
    spec.modelname = f"jsl_signer_{subject.name}"
    a = subject
    H = a.stature_m
    pelvis = spec.worldbody.add_body(name="pelvis", pos=[0, 0, a.hip_height_m])
    pelvis.add_freejoint(name="root")
    add_mesh_geom(spec, pelvis, "pelvis", loft(_pelvis_sections(a)), _CLOTH, SIGNER_GROUP)
    for side in ("l", "r"):
        _add_leg(spec, pelvis, side, a)

    shoulder_z = a.shoulder_height_m - a.hip_height_m - 0.06 * H   # relative to the torso origin
    torso = pelvis.add_body(name="torso", pos=[0, 0, 0.06 * H])
    _hinge(torso, "spine_bend", [0, 1, 0], (-20, 30))
    _hinge(torso, "spine_side", [1, 0, 0], (-15, 15))
    _hinge(torso, "spine_twist", [0, 0, 1], (-30, 30))
    add_mesh_geom(spec, torso, "chest", loft(_chest_sections(a, shoulder_z)), _CLOTH,
                  SIGNER_GROUP)
    for side in ("l", "r"):
        _add_arm(spec, torso, side, a, shoulder_z)

    neck = torso.add_body(name="neck", pos=[0, 0, shoulder_z + 0.01 * H])
    _hinge(neck, "neck_nod", [0, 1, 0], (-30, 40))
    _hinge(neck, "neck_turn", [0, 0, 1], (-60, 60))
    _capsule(neck, "neck", [0, 0, 0], [0.01 * H, 0, 0.06 * H], 0.033 * H)
    hh = a.head_height_m
    _ellipsoid(neck, "head", [0.012 * H, 0, 0.06 * H + 0.5 * hh],
               [0.5 * 0.75 * hh, 0.5 * 0.66 * hh, 0.5 * hh])

    _add_kinect_sites(spec, a)
    spec.worldbody.add_camera(name=CAMERA_NAME, pos=[3, 0, sensor.height_m],
                              xyaxes=[0, 1, 0, 0, 0, 1], fovy=sensor.fovy_deg)
    return spec


@dataclass(frozen=True)
class SignerModel:
    """A compiled signer with the indices the simulator needs, looked up by name once."""

    model: mujoco.MjModel
    subject: Anthropometry
    sensor: DepthSensor
    joint_sites: NDArray[np.int64]          # (20,) site ids in JOINTS order
    palm_sites: dict[str, int]              # side -> site id
    arm_dofs: dict[str, NDArray[np.int64]]  # side -> (7,) dof addresses
    arm_qpos: dict[str, NDArray[np.int64]]  # side -> (7,) qpos addresses
    hand_qpos: dict[str, NDArray[np.int64]]  # side -> (20,) qpos addresses, HAND_JOINTS order
    leg_qpos: dict[str, NDArray[np.int64]]  # side -> (3,) qpos addresses, LEG_JOINTS order

    def joint_positions_m(self, qpos: NDArray[np.floating]) -> NDArray[np.float64]:
        """(T, 20, 3) world positions of the Kinect joint sites (JOINTS order, metres)
        for a (T, nq) pose trajectory; forward kinematics only."""
        data = mujoco.MjData(self.model)
        out = np.empty((len(qpos), len(self.joint_sites), 3))
        for k, q in enumerate(qpos):
            data.qpos[:] = q
            mujoco.mj_kinematics(self.model, data)
            out[k] = data.site_xpos[self.joint_sites]
        return out

    def qpos_addr(self, joint: str) -> int:
        jid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        if jid < 0:
            raise KeyError(f"no joint {joint!r} in the signer")
        return int(self.model.jnt_qposadr[jid])


def build_model(subject: Anthropometry, sensor: DepthSensor) -> SignerModel:
    """Compile :func:`build_spec` and index its sites and joints."""
    model = build_spec(subject, sensor).compile()

    def site(name: str) -> int:
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
        if sid < 0:
            raise KeyError(f"no site {name!r} in the signer")
        return sid

    def joint_ids(side: str, names) -> NDArray[np.int64]:
        return np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_{j}")
                         for j in names])

    arm_ids = {side: joint_ids(side, ARM_JOINTS) for side in ("l", "r")}
    hand_ids = {side: joint_ids(side, HAND_JOINTS) for side in ("l", "r")}
    leg_ids = {side: joint_ids(side, LEG_JOINTS) for side in ("l", "r")}
    return SignerModel(
        model=model, subject=subject, sensor=sensor,
        joint_sites=np.array([site(j) for j in JOINTS]),
        palm_sites={side: site(f"{side}_palm") for side in ("l", "r")},
        arm_dofs={s: model.jnt_dofadr[ids].astype(np.int64) for s, ids in arm_ids.items()},
        arm_qpos={s: model.jnt_qposadr[ids].astype(np.int64) for s, ids in arm_ids.items()},
        hand_qpos={s: model.jnt_qposadr[ids].astype(np.int64) for s, ids in hand_ids.items()},
        leg_qpos={s: model.jnt_qposadr[ids].astype(np.int64) for s, ids in leg_ids.items()},
    )
