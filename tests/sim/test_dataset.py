"""Dataset generation: deterministic across worker counts, atomic, resumable, strict input."""


import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.core.recording import load_recording
from jsl.cli import main
from jsl.sim.dataset import GenerationError, generate, preset_config, sequence_seed, spec_from_row
from jsl.sim.sequence import simulate

pytestmark = pytest.mark.render

TINY = dict(signs=("meet", "place"), subjects=("aiko",), distances_mm=(2000.0, 3000.0),
            repetitions=1, seed=11)


@pytest.fixture(scope="module")
def tiny_pair(tmp_path_factory):
    """The same tiny dataset made with 1 and with 2 worker processes."""
    config = preset_config("quick", **TINY)
    one = generate(tmp_path_factory.mktemp("w1") / "data", config, workers=1, progress=False)
    two = generate(tmp_path_factory.mktemp("w2") / "data", config, workers=2, progress=False)
    return config, one, two


def test_one_worker_equals_two(tiny_pair):
    _, one, two = tiny_pair
    a, b = Dataset.open(one), Dataset.open(two)
    assert [r["file"] for r in a] == [r["file"] for r in b] and len(a) == 4
    for row in a:
        with np.load(a.path(row)) as x, np.load(b.path(row)) as y:
            assert sorted(x.files) == sorted(y.files)
            for key in x.files:
                np.testing.assert_array_equal(x[key], y[key], err_msg=f"{row['file']}:{key}")


def test_manifest_and_sequence_contents(tiny_pair):
    config, one, _ = tiny_pair
    ds = Dataset.open(one)
    assert ds.config["seed"] == 11 and ds.generator["version"]
    row = ds.rows[0]
    assert set(row) >= {"file", "sign", "subject", "distance_mm", "repetition", "seed"}
    assert row["seed"] == sequence_seed(11, row["sign"], row["subject"], row["distance_mm"], 0)
    rec = ds.load(row)
    T = rec.n_frames
    assert rec.depth_mm.shape == (T, 240, 320) and rec.depth_mm.dtype == np.uint16
    assert rec.user_mask.shape == rec.depth_mm.shape and rec.user_mask.any()
    assert rec.skeleton_m.shape == rec.skeleton_clean_m.shape == (T, 20, 3)
    assert rec.fps == 30.0 and rec.intrinsics.fx == pytest.approx(285.63)
    # The user mask covers the user's depth; the hand joint's pixel lies on the user.
    u, v = np.rint(rec.intrinsics.project(rec.skeleton_clean_m[T // 2, 11])).astype(int)
    assert rec.user_mask[T // 2, v - 2:v + 3, u - 2:u + 3].any()
    # The hand is at about the requested distance at the neutral point.
    assert 1.7 < np.median(rec.skeleton_clean_m[:, 11, 2]) < 2.4
    with np.load(ds.path(row)) as raw:
        assert raw["skeleton_px"].shape == (T, 20, 2)


def test_any_sequence_regenerates_alone(tiny_pair):
    config, one, _ = tiny_pair
    ds = Dataset.open(one)
    row = ds.rows[-1]
    again = simulate(spec_from_row(config, row)).recording
    saved = ds.load(row)
    np.testing.assert_array_equal(again.depth_mm, saved.depth_mm)
    np.testing.assert_array_equal(again.skeleton_m, saved.skeleton_m)


def test_resume_completes_only_what_is_missing(tiny_pair, tmp_path):
    config, one, _ = tiny_pair
    import shutil
    target = tmp_path / "data"
    shutil.copytree(one, target)
    victim = target / Dataset.open(target).rows[1]["file"]
    victim.unlink()
    (target / "manifest.json").unlink()                  # killed before the manifest
    (target / "sequences" / ".stale.tmp.npz").write_bytes(b"half")   # a dead temp file
    keep = {p.name: p.stat().st_mtime_ns for p in (target / "sequences").glob("*.npz")}
    made = []
    generate(target, config, workers=1, progress=lambda done, total: made.append(done))
    assert made == [4]                                   # exactly one sequence rendered
    for name, mtime in keep.items():
        assert (target / "sequences" / name).stat().st_mtime_ns == mtime
    np.testing.assert_array_equal(load_recording(victim).depth_mm,
                                  load_recording(one / victim.relative_to(target)).depth_mm)


def test_other_settings_in_same_folder_refused(tiny_pair):
    config, one, _ = tiny_pair
    other = preset_config("quick", **{**TINY, "seed": 12})
    with pytest.raises(GenerationError, match="other settings"):
        generate(one, other, progress=False)


def test_unknown_noise_preset_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["generate", "--out", str(tmp_path / "out"), "--noise", "loud"])
    assert exit_.value.code == 2 and "invalid choice: 'loud'" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, message", [
    (["--signs", "hello"], "unknown sign 'hello'"),
    (["--subjects", "nobody"], "unknown subject 'nobody'"),
    (["--distances", "500"], "outside the sensor's range"),
    (["--distances", "4500"], "outside the sensor's range"),
    (["--reps", "0"], "repetitions must be at least 1"),
    (["--subjects", "9"], "subject count must be 1-4"),
    (["--signs", "meet,meet"], "'meet' is given twice"),
    (["--distances", "2000,2000"], "2000.0 is given twice"),
    (["--skeleton-noise", "nan"], "non-negative numbers"),
])
def test_bad_generate_arguments(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    code = main(["generate", "--out", str(out), "--signs", "meet", "--subjects", "1",
                 "--distances", "2000", "--reps", "1", *args][:8] + args
                if False else ["generate", "--out", str(out), *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and err.startswith("jsl: error:")
    assert any(m in err for m in message.split("|"))
    assert not out.exists()


def test_negative_count_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["generate", "--out", str(tmp_path / "o"), "--reps", "-1"])
    assert exc.value.code == 2
    assert "must not be negative" in capsys.readouterr().err


def test_foreign_or_corrupt_output_directory(tmp_path, capsys):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    assert main(["generate", "--out", str(foreign), "--signs", "meet"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in foreign.iterdir()) == ["notes.txt"]

    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    (corrupt / "manifest.json").write_text("{not json")
    assert main(["generate", "--out", str(corrupt), "--signs", "meet"]) == 2
    assert "corrupt manifest" in capsys.readouterr().err

    blocked = tmp_path / "file"
    blocked.write_text("x")
    assert main(["generate", "--out", str(blocked), "--signs", "meet"]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_unwritable_output_directory(tmp_path, capsys):
    import os
    if os.geteuid() == 0:
        target = "/proc/jsl-cannot-write-here"     # root ignores permission bits
    else:
        ro = tmp_path / "ro"
        ro.mkdir(mode=0o500)
        target = str(ro / "data")
    assert main(["generate", "--out", target, "--signs", "meet", "--subjects", "1",
                 "--distances", "2000", "--reps", "1"]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_preview_writes_gif_sheet_and_point_cloud(tmp_path):
    import imageio.v3 as iio
    import trimesh
    out = tmp_path / "meet.gif"
    assert main(["preview", "meet", "--subject", "aiko", "--distance", "2000", "--out", str(out),
                 "--ply", str(tmp_path / "meet.ply")]) == 0
    frames = iio.imread(out)
    from jsl.sim.preview import COLOUR_BAR_PX
    assert frames.ndim == 4 and frames.shape[1:3] == (480, 640 + COLOUR_BAR_PX)
    assert len(frames) > 30
    assert iio.imread(tmp_path / "meet.png").shape[1] == 4 * (320 + COLOUR_BAR_PX)
    cloud = trimesh.load(tmp_path / "meet.ply")
    assert len(cloud.vertices) > 1000
    assert 1.5 < float(cloud.vertices[:, 2].min()) < 2.2    # the nearest points: the hands


def test_gl_backend_error_is_clear(monkeypatch):
    from jsl.sim import _gl
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    with pytest.raises(_gl.GLBackendError, match="no offscreen OpenGL backend works"):
        _gl.ensure_gl_backend(candidates=("no-such-backend",))
    monkeypatch.setenv("MUJOCO_GL", "egl")
    assert _gl.ensure_gl_backend(candidates=("no-such-backend",)) == "egl"


def test_skeleton_model_selects_the_tracker_noise_and_keeps_default_configs():
    from jsl.cli import _dataset_config, build_parser
    from jsl.sim.dataset import DatasetConfig, sequence_specs
    from jsl.sim.skeleton_noise import SkeletonNoise
    default = preset_config("quick", **TINY)
    legacy = preset_config("quick", **TINY, skeleton_model="legacy", skeleton_noise=0.5)
    assert "skeleton_model" not in default.to_dict()         # old manifests hash the same
    assert DatasetConfig.from_dict(legacy.to_dict()) == legacy
    assert all(s.skeleton_noise == SkeletonNoise() for s in sequence_specs(default))
    assert all(s.skeleton_noise == SkeletonNoise.preset("legacy", 0.5)
               for s in sequence_specs(legacy))
    args = build_parser().parse_args(["generate", "--out", "x", "--skeleton-model", "legacy"])
    assert _dataset_config(args).skeleton_model == "legacy"
    with pytest.raises(GenerationError, match="unknown skeleton-noise model 'loud'"):
        preset_config("quick", **TINY, skeleton_model="loud")
