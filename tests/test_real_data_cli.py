"""Real-data path through the CLI: simulated recordings written as Kinect captures,
imported with `jsl import`, then trained and evaluated skeleton-only (`--features arm`)."""

import json

import pytest

from jsl.core.readers.capture import write_capture
from jsl.core.dataset import Dataset
from jsl.cli import main
from jsl.sim.dataset import generate, preset_config

pytestmark = [pytest.mark.render, pytest.mark.slow]


@pytest.fixture(scope="module")
def captures(tmp_path_factory):
    config = preset_config("quick", signs=("come", "heavy"), subjects=("aiko", "daichi"),
                           distances_mm=(2000.0,), repetitions=2, seed=5)
    sim_root = generate(tmp_path_factory.mktemp("sim") / "data", config, progress=False)
    ds = Dataset.open(sim_root)
    out = tmp_path_factory.mktemp("captures")
    for i, row in enumerate(ds.rows):
        write_capture(out / f"take{i:02d}", ds.load(row), sensor="kinect_v1")
    return out


def test_import_then_evaluate_skeleton_only(captures, tmp_path, capsys):
    data = tmp_path / "imported"
    assert main(["import", str(captures), "--format", "capture", "--out", str(data)]) == 0
    ds = Dataset.open(data)
    assert len(ds) == 8 and {r["subject"] for r in ds.rows} == {"aiko", "daichi"}
    results = tmp_path / "results.json"
    assert main(["evaluate", str(data), "--features", "arm", "--method", "proposed",
                 "--json", str(results), "--plots", str(tmp_path / "plots")]) == 0
    doc = json.loads(results.read_text())
    case1 = doc["proposed"]["by_features"]["arm"]["case1"]
    assert set(case1["per_fold"]) == {"subject=aiko", "subject=daichi"}
    assert 0.0 <= doc["proposed"]["case1"] <= 1.0
    assert (tmp_path / "plots" / "confusion_proposed_arm_case1.png").exists()


def test_import_refuses_a_foreign_folder_and_bad_options(captures, tmp_path, capsys):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "mine.txt").write_text("x")
    assert main(["import", str(captures), "--format", "capture", "--out", str(foreign)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["import", str(captures), "--format", "text", "--out", str(tmp_path / "t")]) == 2
    assert "--joints" in capsys.readouterr().err
