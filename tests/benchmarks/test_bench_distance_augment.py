"""The distance-augmentation benchmark (benchmarks/bench_distance_augment.py) on synthetic
recordings."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "recognizer"))
import bench_distance_augment as bench  # noqa: E402
from jsl_synth import make_recording  # noqa: E402

from jsl.core.dataset import write_manifest  # noqa: E402
from jsl.core.recording import save_recording  # noqa: E402


def test_run_trains_at_the_nearest_distance_and_tests_the_others(tmp_path):
    root = tmp_path / "data"
    rows = []
    for k, (kind, distance_m) in enumerate([(s, d) for s in ("circle", "updown")
                                            for d in (2.0, 2.0, 2.0, 3.0)]):
        rec = make_recording(kind, 30, seed=k, distance_m=distance_m, sign=kind)
        file = f"sequences/{kind}_{k}.npz"
        save_recording(root / file, rec)
        rows.append({"file": file, "sign": kind, "subject": f"s{k % 4}",
                     "distance_mm": 1000 * distance_m, "repetition": 0,
                     "n_frames": rec.n_frames})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    out = tmp_path / "r.json"
    assert bench.main([str(root), "--subset", "both", "--factors", "1.5",
                       "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    assert (result["n_train"], result["n_test"], result["train_distance_mm"]) == (6, 2, 2000)
    for name in ("plain", "augmented"):
        assert set(result[name]["case2_per_distance"]) == {"3000"}
        assert 0 <= result[name]["case1"] <= 100 and 0 <= result[name]["case2"] <= 100
    rows = [dict(r, distance_mm=2000.0) for r in rows]
    write_manifest(root, rows, generator={"name": "test"}, config={})
    assert bench.main([str(root)]) == 2                       # nothing farther to test on
