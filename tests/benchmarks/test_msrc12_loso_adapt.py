"""The self-trained LOSO benchmark (benchmarks/msrc12_loso_adapt.py): its round 0 is the
plain leave-one-subject-out of ``evaluate_loso``, and a second call resumes."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from jsl.core.dataset import write_manifest
from jsl.core.recording import Recording, save_recording
from jsl.recognizer.skeleton_eval import evaluate_loso

_TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(_TESTS.parent / "benchmarks"))
sys.path.insert(0, str(_TESTS / "recognizer"))
import msrc12_loso_adapt as bench  # noqa: E402
from jsl_synth import sign_skeleton  # noqa: E402


def _dataset(root: Path) -> Path:
    """Three people, two toy gestures, three times each; p02's labels swapped, so that
    leave-one-out is wrong on part of the instances."""
    rng = np.random.RandomState(0)
    rows = []
    for subject in ("p01", "p02", "p03"):
        for kind in ("circle", "updown"):
            for r in range(3):
                p = sign_skeleton(kind, int(rng.randint(30, 45)), distance_m=2.5, rng=rng)
                sign = {"circle": "updown", "updown": "circle"}[kind] if subject == "p02" \
                    else kind
                file = f"sequences/{kind}_{subject}_{r}.npz"
                save_recording(root / file, Recording(
                    skeleton_m=p.astype(np.float32), fps=30.0,
                    tracking_state=np.full(p.shape[:2], 2, np.uint8),
                    meta={"sign": sign, "subject": subject}))
                rows.append({"file": file, "sign": sign, "subject": subject})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


def test_round_0_is_the_plain_loso_and_a_second_call_resumes(tmp_path, capsys):
    data = _dataset(tmp_path / "d")
    out = tmp_path / "runs.json"
    argv = [str(data), "--folds", "p01,p02,p03", "--seeds", "0", "--standardise", "false",
            "--fractions", "0.5", "--rounds", "1", "--json", str(out)]
    assert bench.main(argv) == 0
    doc = json.loads(out.read_text())
    assert len(doc["runs"]) == 3
    first, = [r for r in doc["summary"] if r["round"] == 0]
    plain = evaluate_loso(data, progress=False)
    assert 0.0 < plain["accuracy"] < 1.0
    assert first["together"] == pytest.approx(plain["accuracy"])
    assert first["forest"] == pytest.approx(plain["settings"]["accuracy_instances_alone"])
    capsys.readouterr()
    assert bench.main(argv) == 0
    assert "CPU s)" not in capsys.readouterr().out          # nothing run again
    assert json.loads(out.read_text())["runs"] == doc["runs"]
