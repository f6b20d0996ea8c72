"""Ablation sweeps on a tiny configuration: points, error bars, cache reuse, resume, errors."""

import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.ablate import (
    LINES,
    AblationError,
    data_key,
    plan,
    run_sweep,
    subject_of_stature,
)
from jsl.sim.body import SUBJECTS
from jsl.cli import main
from jsl.sim.dataset import preset_config

from .conftest import FAST, LEVELS, METHODS, QUIET, TINY


@pytest.fixture(scope="module")
def base(tiny_base):
    return tiny_base


# ---------------------------------------------------------------------------- no rendering

def test_cache_key_changes_with_any_parameter_and_only_then(base):
    assert data_key(base) == data_key(preset_config("quick", **TINY))
    for change in ({"skeleton_noise": 2.0}, {"noise": "ideal"}, {"noise_scale": 2.0},
                   {"resolution": "640x480"}, {"seed": 4}, {"repetitions": 3},
                   {"distances_mm": (2000.0, 2500.0)}, {"variation": False}):
        assert data_key(replace(base, **change)) != data_key(base), change


def test_plan_makes_one_dataset_per_level_and_the_default_level_is_the_default_dataset(base):
    runs = plan("skeleton-noise", ["0", "0.5", "1"], base, seeds=[3])
    assert [r.config.skeleton_noise for r in runs] == [0.0, 0.5, 1.0]
    assert data_key(runs[2].config) == data_key(base)          # level 1 = the default data
    depth = plan("depth-noise", ["ideal", "kinect_v1x2", "kinect_v2"], base)
    assert [(r.config.noise, r.config.noise_scale) for r in depth] == \
        [("ideal", 1.0), ("kinect_v1", 2.0), ("kinect_v2", 1.0)]
    assert [r.config.resolution for r in plan("resolution", ["640x480"], base)] == ["640x480"]
    dist = plan("distance", ["1000", "2000", "3500"], base)
    assert len(dist) == 1 and dist[0].config.distances_mm == (2000.0, 1000.0, 3500.0)
    two_seeds = plan("skeleton-noise", ["0"], base, seeds=[0, 1])
    assert [r.config.seed for r in two_seeds] == [0, 1]
    assert len({data_key(r.config) for r in two_seeds}) == 2


def test_evaluation_key_names_everything_that_changes_the_results(base):
    (run,) = plan("skeleton-noise", ["1"], base)
    (same,) = plan("distance", ["2000", "3000"], base)     # the same dataset and evaluation
    assert run.eval_key(FAST) == same.eval_key(FAST)
    assert run.eval_key(FAST) != run.eval_key(replace(FAST, n_iter=9))
    assert run.eval_key() != plan("skeleton-noise", ["1"], base, methods=["arm"])[0].eval_key()
    assert run.eval_key() != plan("skeleton-noise", ["1"], base, train_distance_mm=3000.0)[0].eval_key()
    assert run.eval_key() != plan("skeleton-noise", ["1"], base, seeds=[4])[0].eval_key()


def test_body_size_plan_trains_on_built_ins_and_tests_unseen_signers_of_each_stature(base):
    (run,) = plan("body-size", ["1.5", "2.0"], base, train_subjects=("ken", "haruto"), per_level=2)
    names = [s.name for s in run.config.subjects]
    assert names[:2] == ["ken", "haruto"] and run.train_subjects == ("ken", "haruto")
    statures = {s.name: s.stature_m for s in run.config.subjects}
    for level, who in run.level_subjects:
        assert len(who) == 2 and all(statures[n] == pytest.approx(float(level)) for n in who)
        assert not set(who) & set(SUBJECTS)
    a = subject_of_stature("x", 1.8, rng=np.random.default_rng(0))
    b = subject_of_stature("x", 1.8, rng=np.random.default_rng(0))
    c = subject_of_stature("x", 1.8, rng=np.random.default_rng(1))
    assert a == b and a != c and a.stature_m == pytest.approx(1.8)
    assert a.forearm_m / a.stature_m == pytest.approx(0.146, rel=0.15)


@pytest.mark.parametrize("sweep, levels, message", [
    ("loudness", ["1"], "unknown sweep 'loudness'"),
    ("skeleton-noise", ["-1"], "must be a non-negative number"),
    ("skeleton-noise", ["a"], "is not a number"),
    ("skeleton-noise", ["1", "1.0"], "repeat"),
    ("skeleton-noise", [], "no levels"),
    ("depth-noise", ["kinect_v3"], "not a noise preset"),
    ("resolution", ["100x100"], "not one of"),
    ("body-size", ["3.0"], "outside 1.0-2.4 m"),
    ("distance", ["5000"], "outside the sensor's range"),
])
def test_plan_rejects_bad_levels(base, sweep, levels, message):
    with pytest.raises(AblationError, match=message):
        plan(sweep, levels, base)


def test_plan_rejects_unknown_methods_and_a_missing_training_distance(base):
    with pytest.raises(AblationError, match="unknown method 'svm'"):
        plan("skeleton-noise", ["0"], base, methods=["svm"])
    with pytest.raises(AblationError, match="training distance 2500 mm is not among"):
        plan("skeleton-noise", ["0"], base, train_distance_mm=2500.0)
    with pytest.raises(AblationError, match="needs at least two subjects"):
        plan("skeleton-noise", ["0"], replace(base, subjects=base.subjects[:1]))


@pytest.mark.parametrize("argv, message", [
    (["ablate", "loudness", "--out", "{tmp}/x"], "unknown sweep 'loudness'"),
    (["ablate", "skeleton-noise", "--levels", "0,x", "--out", "{tmp}/x"], "is not a number"),
    (["ablate", "skeleton-noise", "--skeleton-noise", "2", "--out", "{tmp}/x"],
     "--skeleton-noise is what the skeleton-noise sweep varies"),
    (["ablate", "body-size", "--train-subjects", "nobody", "--out", "{tmp}/x"],
     "training subjects must be built-in"),
    (["report", "{tmp}"], "nothing to report"),
    (["report", "{tmp}/missing"], "not a directory"),
])
def test_cli_errors_are_one_line_with_exit_2(tmp_path, capsys, argv, message):
    assert main([a.replace("{tmp}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jsl: error: ") and "\n" not in err and message in err
    assert not (tmp_path / "x").exists()                  # nothing written


# ---------------------------------------------------------------------------- real sweeps


@pytest.mark.render
@pytest.mark.slow
def test_sweep_writes_one_point_per_level_line_and_case_with_error_bars(swept):
    root, runs, done = swept
    assert done["rendered"] == 2 * 16 and len(done["computed"]) == 2 and not done["reused"]
    doc = json.loads((root / "out" / "skeleton_noise.json").read_text())
    points = doc["points"]
    assert len(points) == len(LEVELS) * len(METHODS) * 2
    keys = {(p["level"], p["method"], p["features"], p["case"]) for p in points}
    assert len(keys) == len(points)
    for p in points:
        assert 0.0 <= p["mean"] <= 1.0 and p["std"] >= 0.0 and p["n_groups"] == 2
        assert set(p["values"]) == {"subject=aiko", "subject=daichi"}
        assert p["mean"] == pytest.approx(np.mean(list(p["values"].values())))
        assert p["std"] == pytest.approx(np.std(list(p["values"].values()), ddof=1))
        assert p["generation"]["skeleton_noise"] == float(p["level"])
        assert set(p["per_class"]) == set(TINY["signs"])
    clean = next(p for p in points if p["level"] == "0" and p["method"] == "proposed"
                 and p["features"] == "both" and p["case"] == "case1")
    assert clean["accuracy"] >= 0.8                       # clean skeleton; chance is 0.5
    with open(root / "out" / "skeleton_noise.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(points)
    assert sorted({float(r["x"]) for r in rows}) == [float(v) for v in LEVELS]
    assert {r["line"] for r in rows} == {LINES[("proposed", "both")],
                                         LINES[("conventional", "both")]}
    assert all(r["acc_meet"] != "" and r["std"] != "" for r in rows)
    png = (root / "out" / "skeleton_noise.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    for run in runs:                                      # each dataset is a real one
        assert len(Dataset.open(root / "cache" / data_key(run.config))) == 16


@pytest.mark.render
@pytest.mark.slow
def test_rerun_reuses_everything_and_resume_recomputes_only_the_missing_point(swept):
    root, runs, _ = swept
    out = root / "out"
    before = {p: p.read_bytes() for p in (out / "skeleton_noise.json", out / "skeleton_noise.csv")}
    again = run_sweep("skeleton-noise", runs, out, data_cache=root / "cache", **QUIET)
    assert again["computed"] == [] and again["rendered"] == 0 and len(again["reused"]) == 2

    points = {json.loads(p.read_text())["run"]: p for p in (out / "points").glob("*.json")}
    assert sorted(points) == ["0_seed3", "1_seed3"]
    kept_mtime = points["1_seed3"].stat().st_mtime_ns
    points["0_seed3"].unlink()                            # as if killed during this point
    resumed = run_sweep("skeleton-noise", runs, out, data_cache=root / "cache", **QUIET)
    assert resumed["computed"] == ["0_seed3"] and resumed["rendered"] == 0
    assert points["1_seed3"].stat().st_mtime_ns == kept_mtime and points["0_seed3"].exists()
    for path, content in before.items():                 # the same files as the first run
        assert path.read_bytes() == content, path.name


@pytest.mark.render
@pytest.mark.slow
def test_distance_sweep_reuses_the_data_and_evaluation_of_another_sweep(swept, base):
    root, _, _ = swept
    runs = plan("distance", ["2000", "3000"], base, methods=METHODS)
    done = run_sweep("distance", runs, root / "out", data_cache=root / "cache", **QUIET)
    assert done["rendered"] == 0 and done["computed"] == []   # = skeleton-noise level 1
    doc = json.loads((root / "out" / "distance.json").read_text())
    assert {(p["x"], p["case"]) for p in doc["points"]} == {(2000.0, "case1"), (3000.0, "case2")}
    assert all(p["n_groups"] == 2 for p in doc["points"])
    level1 = json.loads((root / "out" / "skeleton_noise.json").read_text())["points"]
    same = {(p["method"], p["case"]): p["values"] for p in level1 if p["level"] == "1"}
    for p in doc["points"]:
        assert p["values"] == same[(p["method"], p["case"])]


@pytest.mark.render
@pytest.mark.slow
def test_body_size_sweep_tests_only_unseen_signers(tmp_path):
    config = preset_config("quick", signs=("meet", "come"), distances_mm=(2000.0,),
                           repetitions=2, seed=5)
    (run,) = plan("body-size", ["1.95"], config, train_subjects=("ken",), per_level=1,
                  methods=["proposed"])
    done = run_sweep("body-size", [run], tmp_path / "out", data_cache=tmp_path / "cache", **QUIET)
    assert done["rendered"] == 2 * 2 * 2
    doc = json.loads((tmp_path / "out" / "body_size.json").read_text())
    (point,) = doc["points"]                               # one distance: no Case 2
    assert point["case"] == "case1" and point["x"] == 1.95
    assert list(point["values"]) == ["subject=h195a"]
    results = json.loads(next((tmp_path / "out" / "points").glob("*.json")).read_text())["results"]
    c1 = results["proposed"]["by_features"]["both"]["case1"]
    assert c1["n"] == 4 and set(c1["per_subject"]) == {"h195a"}      # ken is never tested
    assert results["settings"]["train_subjects"] == ["ken"]
