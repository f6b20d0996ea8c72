"""End to end on a tiny simulated dataset: generate -> evaluate -> train -> recognize."""

import json

import numpy as np
import pytest

from jsl.core.dataset import Dataset, write_manifest
from jsl.cli import main
from jsl.recognizer.config import HmmConfig
from jsl.sim.dataset import generate, preset_config

pytestmark = [pytest.mark.render, pytest.mark.slow]

FAST = HmmConfig(n_restarts=1, n_iter=15)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    config = preset_config("quick", signs=("meet", "come", "heavy"), subjects=("aiko", "daichi"),
                           distances_mm=(2000.0, 3000.0), repetitions=2, seed=3)
    return generate(tmp_path_factory.mktemp("e2e") / "data", config, workers=2, progress=False)


def test_evaluate_reports_both_cases_for_every_system(tiny, tmp_path):
    from jsl.recognizer.experiment import evaluate, format_table
    results = evaluate(tiny, features=("both", "arm"), hmm=FAST, plots_dir=tmp_path,
                       progress=False)
    for system in ("proposed", "proposed_paper", "conventional"):
        assert 0.0 <= results[system]["case1"] <= 1.0
        assert 0.0 <= results[system]["case2"] <= 1.0
        both = results[system]["by_features"]["both"]
        assert both["case1"]["n"] == 12 and both["case2"]["n"] == 12    # 3 x 2 x 2 each
        assert np.sum(both["case1"]["confusion"]) == 12
        assert set(both["case1"]["per_fold"]) == {"subject=aiko", "subject=daichi"}
        assert set(both["case2"]["per_distance"]) == {"3000"}
    assert results["paper"]["proposed"]["case1"] == pytest.approx(0.818)
    json.dumps(results)                                   # JSON-ready
    table = format_table(results)
    assert "Table IV" in table and "81.8" in table
    assert (tmp_path / "confusion_proposed_both_case1.png").stat().st_size > 1000


def test_train_then_recognize_a_sequence(tiny, tmp_path, capsys):
    model = tmp_path / "model.npz"
    assert main(["train", str(tiny), "--out", str(model), "--features", "arm",
                 "--distance", "2000"]) == 0
    row = Dataset.open(tiny).rows[0]
    capsys.readouterr()
    assert main(["recognize", str(model), str(tiny / row["file"])]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] in ("meet", "come", "heavy") and len(lines) == 4
    assert lines[1].split()[0] == lines[0]                # the winner is listed first
    scores = [float(line.split()[-1]) for line in lines[1:]]
    assert scores == sorted(scores, reverse=True)


def test_recognize_rejects_truncated_model_and_sequence(tiny, tmp_path, capsys):
    model = tmp_path / "model.npz"
    assert main(["train", str(tiny), "--out", str(model), "--features", "arm"]) == 0
    capsys.readouterr()
    broken = tmp_path / "broken.npz"
    broken.write_bytes(model.read_bytes()[:200])
    row = Dataset.open(tiny).rows[0]
    assert main(["recognize", str(broken), str(tiny / row["file"])]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "broken.npz" in err
    seq = tmp_path / "seq.npz"
    seq.write_bytes((tiny / row["file"]).read_bytes()[:1000])
    assert main(["recognize", str(model), str(seq)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "seq.npz" in err


def test_sign_missing_from_training_is_a_clear_error(tiny, tmp_path, capsys):
    import shutil
    copy = tmp_path / "data"
    shutil.copytree(tiny, copy)
    ds = Dataset.open(copy)
    rows = [r for r in ds.rows if not (r["sign"] == "heavy" and r["distance_mm"] == 2000.0)]
    write_manifest(copy, rows, generator=ds.generator, config=ds.config)
    assert main(["evaluate", str(copy), "--features", "arm", "--method", "proposed"]) == 2
    assert "'heavy' is in the test data but has no training sequence" in capsys.readouterr().err


def test_evaluate_rejects_missing_and_corrupt_datasets(tmp_path, capsys):
    assert main(["evaluate", str(tmp_path / "none")]) == 2
    assert "not a directory" in capsys.readouterr().err
    (tmp_path / "manifest.json").write_text("[]")
    assert main(["evaluate", str(tmp_path)]) == 2
    assert "not a jsl-dataset manifest" in capsys.readouterr().err


def test_evaluation_on_a_dask_cluster_matches_local(tiny):
    """Issue 6: evaluation tasks spread over a LocalCluster give the local results."""
    from functools import partial

    from jsl.recognizer.experiment import evaluate
    from jsl.sim.distributed import connect, map_on_cluster

    kwargs = dict(methods=("proposed",), features=("arm",), hmm=FAST, progress=False)
    local = evaluate(tiny, **kwargs)
    with connect(cluster="local:2") as client:
        remote = evaluate(tiny, mapper=partial(map_on_cluster, scheduler=client), **kwargs)
    for case in ("case1", "case2"):
        assert remote["proposed"]["by_features"]["arm"][case]["confusion"] == \
            local["proposed"]["by_features"]["arm"][case]["confusion"]
