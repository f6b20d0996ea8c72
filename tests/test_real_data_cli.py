"""Real-data path through the CLI: simulated recordings written as Kinect captures,
imported with `jsl import`, then trained and evaluated skeleton-only (`--features arm`)."""

import json
import shutil

import pytest

from jsl.core.readers import write_capture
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
    assert "imported 8 recordings from 8 of 8 inputs; skipped 0" in capsys.readouterr().err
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
    # each fold is reported as it finishes, with the accuracy the results record
    err = capsys.readouterr().err
    for fold, acc in case1["per_fold"].items():
        assert f"proposed (arm), Case 1, held out {fold}: {100 * acc:.1f} % of 4" in err
    assert not results.with_suffix(".partial.json").exists()      # removed once complete
    assert doc["settings"]["dataset"] == str(data.resolve())

    # one fold alone: the same fold, the same accuracy
    alone = tmp_path / "alone.json"
    assert main(["evaluate", str(data), "--features", "arm", "--method", "proposed",
                 "--folds", "daichi", "--json", str(alone)]) == 0
    one = json.loads(alone.read_text())["proposed"]["by_features"]["arm"]["case1"]
    assert one["per_fold"] == {"subject=daichi": case1["per_fold"]["subject=daichi"]}
    capsys.readouterr()
    assert main(["evaluate", str(data), "--features", "arm", "--folds", "ken"]) == 2
    assert "no fold holds out ken; folds hold out aiko, daichi" in capsys.readouterr().err

    # a model, and its answer as JSON
    model = tmp_path / "arm.npz"
    assert main(["train", str(data), "--features", "arm", "--out", str(model)]) == 0
    sequence = data / ds.rows[0]["file"]
    capsys.readouterr()
    assert main(["recognize", str(model), str(sequence), "--json"]) == 0
    answer = json.loads(capsys.readouterr().out)
    assert set(answer["scores"]) == {"come", "heavy"}
    assert answer["sign"] == max(answer["scores"], key=answer["scores"].get)


def test_import_counts_what_it_skips_and_why(captures, tmp_path, capsys):
    source = tmp_path / "src"
    shutil.copytree(captures, source)
    for take in ("take01", "take05"):
        (source / take / "skeleton.csv").unlink()
    data = tmp_path / "imported"
    assert main(["import", str(source), "--format", "capture", "--out", str(data),
                 "--skip-bad", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "imported 6 recordings from 6 of 8 inputs; skipped 2" in err
    skipped = [line for line in err.splitlines() if line.strip().startswith("skipped 2:")]
    assert len(skipped) == 1 and "take01 and 1 more" in skipped[0]
    assert len(Dataset.open(data)) == 6


def test_import_refuses_a_foreign_folder_and_bad_options(captures, tmp_path, capsys):
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "mine.txt").write_text("x")
    assert main(["import", str(captures), "--format", "capture", "--out", str(foreign)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["import", str(captures), "--format", "text", "--out", str(tmp_path / "t")]) == 2
    assert "--joints" in capsys.readouterr().err
