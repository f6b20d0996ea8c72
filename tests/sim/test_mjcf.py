"""`jsl model`: the signer as standalone MJCF compiles to the model the simulator uses."""

import mujoco
import numpy as np
import pytest

from jsl.cli import main
from jsl.sim.body import get_subject
from jsl.sim.build import build_model, build_spec
from jsl.sim.camera import sensor_preset
from jsl.sim.dataset import resolve_subjects
from jsl.sim.mjcf import SCENE_NAME, write_mjcf, write_signer_mjcf
from jsl.sim.render import CAMERA_NAME


def _names(model, kind, n):
    return [mujoco.mj_id2name(model, kind, i) for i in range(n)]


def _assert_same_signer(written, memory):
    assert written.nq == memory.nq and written.nv == memory.nv and written.nbody == memory.nbody
    bodies = _names(memory, mujoco.mjtObj.mjOBJ_BODY, memory.nbody)
    assert _names(written, mujoco.mjtObj.mjOBJ_BODY, written.nbody) == bodies
    np.testing.assert_allclose(written.body_pos, memory.body_pos, atol=1e-5)
    np.testing.assert_allclose(written.body_quat, memory.body_quat, atol=1e-5)
    np.testing.assert_allclose(written.qpos0, memory.qpos0, atol=1e-5)
    np.testing.assert_allclose(written.jnt_range, memory.jnt_range, atol=1e-5)   # 6 digits
    for gid in range(memory.ngeom):
        name = mujoco.mj_id2name(memory, mujoco.mjtObj.mjOBJ_GEOM, gid)
        if memory.geom_bodyid[gid] == 0:          # the room: in the scene, not the body
            continue
        wid = mujoco.mj_name2id(written, mujoco.mjtObj.mjOBJ_GEOM, name)
        assert wid >= 0, name
        np.testing.assert_allclose(written.geom_size[wid], memory.geom_size[gid], atol=1e-5)
        np.testing.assert_allclose(written.geom_pos[wid], memory.geom_pos[gid], atol=1e-5)
    for sid in range(memory.nsite):
        name = mujoco.mj_id2name(memory, mujoco.mjtObj.mjOBJ_SITE, sid)
        wid = mujoco.mj_name2id(written, mujoco.mjtObj.mjOBJ_SITE, name)
        np.testing.assert_allclose(written.site_pos[wid], memory.site_pos[sid], atol=1e-5)


@pytest.mark.parametrize("subject", ["aiko", "sampled"])
def test_written_signer_compiles_to_the_in_memory_model(subject, tmp_path):
    a = get_subject(subject) if subject != "sampled" else resolve_subjects("random:2", seed=5)[1]
    sensor = sensor_preset("kinect_v1")
    body, scene = write_signer_mjcf(a, tmp_path / "signer" / "signer.xml", sensor=sensor)
    assert scene == tmp_path / "signer" / SCENE_NAME
    memory = build_model(a, sensor).model
    alone = mujoco.MjModel.from_xml_path(str(body))
    in_scene = mujoco.MjModel.from_xml_path(str(scene))
    _assert_same_signer(alone, memory)
    _assert_same_signer(in_scene, memory)
    home = mujoco.mj_name2id(in_scene, mujoco.mjtObj.mjOBJ_KEY, "home")
    assert home >= 0
    np.testing.assert_allclose(in_scene.key_qpos[home], memory.qpos0, atol=1e-5)
    cam = mujoco.mj_name2id(in_scene, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
    mem_cam = mujoco.mj_name2id(memory, mujoco.mjtObj.mjOBJ_CAMERA, CAMERA_NAME)
    np.testing.assert_allclose(in_scene.cam_pos[cam], memory.cam_pos[mem_cam], atol=1e-5)
    np.testing.assert_allclose(in_scene.cam_quat[cam], memory.cam_quat[mem_cam], atol=1e-5)
    assert in_scene.cam_fovy[cam] == pytest.approx(memory.cam_fovy[mem_cam], abs=1e-4)
    assert alone.ncam == 0 and alone.nlight == 0 and np.all(alone.opt.gravity == 0)


def test_meshes_are_written_as_files_beside_the_model(tmp_path):
    spec = build_spec(get_subject("ken"), sensor_preset("kinect_v1"))
    verts = np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]], float)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    spec.add_mesh(name="badge", uservert=verts.ravel().tolist(), userface=faces.ravel().tolist())
    src = tmp_path / "src" / "cap.obj"           # a mesh from a file elsewhere
    src.parent.mkdir()
    src.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in verts * 2)
                   + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces))
    spec.add_mesh(name="cap", file=str(src))
    torso = spec.body("torso")
    for name, z in (("badge", 0.3), ("cap", 0.5)):
        torso.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name,
                       pos=[0.1, 0, z], group=1, contype=0, conaffinity=0)
    memory = spec.compile()
    body, scene = write_mjcf(spec, tmp_path / "out" / "ken.xml")
    xml = body.read_text()
    assert 'file="badge.obj"' in xml and 'file="cap.obj"' in xml and "vertex=" not in xml
    written_files = sorted(p.name for p in (tmp_path / "out" / "assets").iterdir())
    assert written_files == sorted(f"{m.name}.obj" for m in spec.meshes)   # the body's own too
    assert {"badge.obj", "cap.obj"} <= set(written_files)
    written = mujoco.MjModel.from_xml_path(str(scene))
    mid = mujoco.mj_name2id(written, mujoco.mjtObj.mjOBJ_MESH, "badge")
    assert written.mesh_vertnum[mid] == 4 and written.mesh_facenum[mid] == 4
    for name in ("badge", "cap"):
        gw = mujoco.mj_name2id(written, mujoco.mjtObj.mjOBJ_GEOM, name)
        gm = mujoco.mj_name2id(memory, mujoco.mjtObj.mjOBJ_GEOM, name)
        np.testing.assert_allclose(written.geom_pos[gw], memory.geom_pos[gm], atol=1e-6)
        np.testing.assert_allclose(written.geom_rbound[gw], memory.geom_rbound[gm], atol=1e-6)


def test_model_command_and_its_errors(tmp_path, capsys):
    out = tmp_path / "m" / "signer.xml"
    assert main(["model", "sampled001", "--seed", "5", "--out", str(out)]) == 0
    expected = resolve_subjects("random:2", seed=5)[1]
    assert f'model="jsl_signer_{expected.name}"' in out.read_text()
    _assert_same_signer(mujoco.MjModel.from_xml_path(str(out)),
                        build_model(expected, sensor_preset("kinect_v1")).model)
    assert main(["model", "ken", "--out", str(out)]) == 2            # exists
    assert "already exists" in capsys.readouterr().err
    assert main(["model", "bob", "--out", str(tmp_path / "b.xml")]) == 2
    assert "unknown subject 'bob'" in capsys.readouterr().err
    assert main(["model", "ken", "--out", str(tmp_path / "scene.xml")]) == 2
    assert main(["model", "ken", "--out", str(tmp_path / "ken.mjb")]) == 2
    assert not list(tmp_path.glob("*.xml"))


@pytest.mark.render
def test_scene_camera_sees_the_signer_the_simulator_renders(tmp_path):
    """The written scene, rendered from its "kinect" camera at the home keyframe, shows
    the signer on the same pixels as the simulator's own model."""
    a = get_subject("daichi")
    sensor = sensor_preset("kinect_v1")
    _, scene = write_signer_mjcf(a, tmp_path / "signer.xml", sensor=sensor)

    def signer_pixels(model):
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        with mujoco.Renderer(model, 120, 160) as r:
            r.enable_segmentation_rendering()
            r.update_scene(data, camera=CAMERA_NAME)
            seg = r.render()
        ids, types = seg[..., 0], seg[..., 1]
        geom = (types == int(mujoco.mjtObj.mjOBJ_GEOM)) & (ids >= 0)
        body = np.where(geom, model.geom_bodyid[np.clip(ids, 0, None)], 0)
        return body > 0

    written = signer_pixels(mujoco.MjModel.from_xml_path(str(scene)))
    memory = signer_pixels(build_model(a, sensor).model)
    assert memory.sum() > 500
    assert (written & memory).sum() / (written | memory).sum() > 0.99
