"""benchmarks/stream_pool.py: pooled evaluate-stream results, and its one-line errors."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from jsl.recognizer.stream import SignEvent, SpotterConfig
from jsl.recognizer.stream_eval import sentence_scores

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import stream_pool  # noqa: E402


def _write(path, dataset, truth, dets):
    row = {"distance_mm": 2000.0, "subject": "s0", "truth": truth,
           "detections": [d.to_dict() for d in dets], **sentence_scores(truth, dets, fps=30.0)}
    path.write_text(json.dumps({"sentences": [row], "settings": {
        "model": "M.npz", "dataset": dataset, "manifest_sha256": dataset,
        "spotter": SpotterConfig().to_dict()}}))
    return str(path)


def test_pools_two_files_and_writes_json(tmp_path, capsys):
    t = [{"sign": "meet", "kind": "sign", "start_frame": 0, "end_frame": 39}]
    a = _write(tmp_path / "a.json", "A", t, [SignEvent("meet", 0, 39, 42, 0.0, 0.0)])
    b = _write(tmp_path / "b.json", "B", t, [])
    out = tmp_path / "pooled.json"
    assert stream_pool.main([a, b, "--json", str(out)]) == 0
    pooled = json.loads(out.read_text())
    assert pooled["all"]["true_signs"] == 2 and pooled["all"]["recall"] == 0.5
    assert pooled["all"]["latency_ms_median"] == 100.0
    assert "| all | 2 | 2 | 1 |" in capsys.readouterr().out


def test_a_bad_file_is_one_line_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert stream_pool.main([str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("stream_pool: error: ") and str(bad) in err and "\n" not in err
