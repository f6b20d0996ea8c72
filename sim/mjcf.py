"""The signer as a standalone MJCF model, laid out like a MuJoCo Menagerie model.

:func:`write_signer_mjcf` writes, for any built-in or sampled subject::

    OUT_DIR/signer.xml     the humanoid alone (defaults, assets, the body tree, sites for
                           the 20 Kinect joints, a "home" keyframe), no gravity: the
                           signer is posed kinematically, it has no actuators
    OUT_DIR/scene.xml      <include file="signer.xml"/> plus floor, sky, light and the
                           depth sensor's camera "kinect" 3 m in front of the signer
    OUT_DIR/assets/...     every mesh of the model as a file (mesh files copied, meshes
                           given as vertices and faces written as OBJ)

``python -m mujoco.viewer --mjcf OUT_DIR/scene.xml`` opens it. :func:`write_mjcf` does
the same for any :class:`mujoco.MjSpec` (built with :func:`jsl.sim.build.build_spec`
or not): the room geoms, lights and cameras of its world body move to the scene file.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import mujoco
import numpy as np

from .body import Anthropometry
from .build import build_spec
from .camera import DepthSensor, sensor_preset
from .render import CAMERA_NAME

__all__ = ["write_mjcf", "write_signer_mjcf", "ASSETS_DIR", "SCENE_NAME"]

ASSETS_DIR = "assets"
SCENE_NAME = "scene.xml"

_SCENE = """<mujoco model="{model} scene">
  <include file="{body}"/>

  <statistic center="0 0 0.9" extent="2"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="180" elevation="-15"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512"
             height="3072"/>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane"/>
{cameras}  </worldbody>
</mujoco>
"""


def _reset_view_settings(spec: mujoco.MjSpec) -> None:
    """MuJoCo's defaults for what the depth renderer's template tunes (clip planes,
    tessellation, extent): a viewer should get the usual ones."""
    fresh = mujoco.MjSpec()
    for group in ("quality", "map", "global_", "headlight"):
        src, dst = getattr(fresh.visual, group, None), getattr(spec.visual, group, None)
        if src is None or dst is None:
            continue
        for name in dir(src):
            if name.startswith("_") or callable(getattr(src, name)):
                continue
            try:
                setattr(dst, name, getattr(src, name))
            except (AttributeError, TypeError):
                pass
    spec.stat.extent = fresh.stat.extent
    spec.stat.center = fresh.stat.center


def _write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces]
    path.write_text("".join(lines), encoding="ascii")


def _source_dir(spec: mujoco.MjSpec, subdir: str) -> Path:
    base = Path(spec.modelfiledir) if spec.modelfiledir else Path.cwd()
    return base / subdir if subdir else base


def _export_assets(spec: mujoco.MjSpec, assets: Path) -> list[str]:
    """Write each mesh (and file texture) of ``spec`` into ``assets``; point the spec at
    them (relative to ``assets``). Returns the written file names."""
    written: list[str] = []

    def unique(stem: str, suffix: str) -> str:
        name, n = f"{stem}{suffix}", 1
        while name in written:
            name, n = f"{stem}_{n}{suffix}", n + 1
        written.append(name)
        return name

    def copy(file: str, folder: Path) -> str:
        """Copy an asset file (relative to ``folder``) beside the model; its new name."""
        src = Path(file)
        src = src if src.is_absolute() else folder / src
        name = unique(Path(src.name).stem, src.suffix)
        assets.mkdir(exist_ok=True)
        shutil.copyfile(src, assets / name)
        return name

    mesh_src = _source_dir(spec, spec.meshdir)
    for i, mesh in enumerate(spec.meshes):
        stem = mesh.name or f"mesh{i}"
        if mesh.file:
            mesh.file = copy(mesh.file, mesh_src)
        elif len(mesh.uservert) and len(mesh.userface):
            # (vertices without faces, a convex hull, stay inline: OBJ needs faces)
            verts = np.asarray(mesh.uservert, np.float64).reshape(-1, 3)
            faces = np.asarray(mesh.userface, np.int64).reshape(-1, 3)
            name = unique(stem, ".obj")
            assets.mkdir(exist_ok=True)
            _write_obj(assets / name, verts, faces)
            mesh.uservert, mesh.userface = [], []
            mesh.usernormal, mesh.usertexcoord = [], []
            mesh.userfacenormal, mesh.userfacetexcoord = [], []
            mesh.file = name
    tex_src = _source_dir(spec, spec.texturedir)
    for texture in spec.textures:
        if texture.file:
            texture.file = copy(texture.file, tex_src)
    if written:
        spec.meshdir = spec.texturedir = ASSETS_DIR
    return written


def _camera_xml(spec: mujoco.MjSpec) -> str:
    """The world body's cameras as scene-file elements (positions and axes compiled)."""
    model = spec.compile()
    out = []
    for cam in spec.worldbody.cameras:
        cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, cam.name)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, model.cam_quat[cid])
        xy = mat.reshape(3, 3).T[:2].ravel()             # columns = camera x and y axes
        pos = " ".join(f"{v:.6g}" for v in model.cam_pos[cid])
        out.append(f'    <camera name="{cam.name}" pos="{pos}" xyaxes="'
                   + " ".join(f"{v:.6g}" for v in xy)
                   + f'" fovy="{float(model.cam_fovy[cid]):.6g}"/>\n')
    return "".join(out)


def write_mjcf(spec: mujoco.MjSpec, out: str | os.PathLike[str], *,
               home_qpos: np.ndarray | None = None) -> tuple[Path, Path]:
    """Write ``spec`` as ``out`` (the body) and ``scene.xml`` beside it (see the module
    docstring); ``spec`` is modified (room, lights and cameras removed, assets moved).

    ``home_qpos``: the "home" keyframe (default: the model's ``qpos0``). The folder of
    ``out`` must not hold a ``scene.xml`` or ``assets/`` already; ``out`` itself must not
    exist. Both files are written beside their final place and renamed there.
    """
    out = Path(out)
    scene = out.with_name(SCENE_NAME)
    if out.suffix.lower() != ".xml":
        raise ValueError(f"{out}: the model file must end in .xml")
    if out.name == SCENE_NAME:
        raise ValueError(f"{out}: {SCENE_NAME} is the scene file's name; name the body "
                         "file otherwise (e.g. signer.xml)")
    for path in (out, scene, out.with_name(ASSETS_DIR)):
        if path.exists():
            raise ValueError(f"{path}: already exists; choose a new folder")
    cameras = _camera_xml(spec)
    world = spec.worldbody
    for element in [*world.geoms, *world.lights, *world.cameras, *world.sites]:
        spec.delete(element)
    _reset_view_settings(spec)
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.timestep = mujoco.MjSpec().option.timestep
    qpos0 = spec.compile().qpos0.copy()
    home = qpos0 if home_qpos is None else np.asarray(home_qpos, np.float64)
    if home.shape != qpos0.shape:
        raise ValueError(f"home_qpos must have {qpos0.size} values, got {home.size}")
    for key in list(spec.keys):
        if key.name == "home":
            spec.delete(key)
    spec.add_key(name="home", qpos=home.tolist())

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.stem}.writing-", dir=out.parent))
    try:
        written = _export_assets(spec, tmp / ASSETS_DIR)
        spec.modelfiledir = str(tmp) + os.sep
        (tmp / out.name).write_text(spec.to_xml(), encoding="utf-8")
        (tmp / SCENE_NAME).write_text(_SCENE.format(model=spec.modelname, body=out.name,
                                                    cameras=cameras), encoding="utf-8")
        mujoco.MjModel.from_xml_path(str(tmp / SCENE_NAME))       # it must load as written
        if written:
            os.replace(tmp / ASSETS_DIR, out.with_name(ASSETS_DIR))
        os.replace(tmp / out.name, out)
        os.replace(tmp / SCENE_NAME, scene)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    spec.modelfiledir = str(out.parent.resolve()) + os.sep
    return out, scene


def write_signer_mjcf(subject: Anthropometry, out: str | os.PathLike[str], *,
                      sensor: DepthSensor | None = None) -> tuple[Path, Path]:
    """The signer of ``subject`` (:func:`jsl.sim.build.build_spec`) as ``out`` and
    ``scene.xml`` beside it, with the ``kinect`` camera of ``sensor`` (default Kinect v1)
    in the scene. Returns (body file, scene file)."""
    spec = build_spec(subject, sensor or sensor_preset("kinect_v1"))
    assert any(c.name == CAMERA_NAME for c in spec.worldbody.cameras)
    room = spec.find_default("room")           # the template's class of the removed room geoms
    if room is not None:
        spec.delete(room)
    return write_mjcf(spec, out)
