"""Sentences: composition, frame-accurate labels, determinism, dataset and CLI."""

from __future__ import annotations

import json
from dataclasses import replace
from itertools import pairwise

import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.core.recording import JOINT_INDEX as J
from jsl.sim.body import SUBJECTS
from jsl.sim.camera import sensor_preset
from jsl.cli import main
from jsl.sim.noise import noise_preset
from jsl.sim.perform import Variation
from jsl.sim.sentence import (
    SentenceSettings,
    compose_script,
    sentence_spec,
    simulate_sentence,
)
from jsl.sim.skeleton_noise import SkeletonNoise

WORDS = ("meet", "come", "heavy", "west")


def test_compose_is_deterministic_and_labels_are_ordered_frames():
    settings = SentenceSettings(count=1, p_direct=0.5, p_idle=0.5)
    a = compose_script(WORDS, settings, rng=np.random.default_rng(5), oov="wave", oov_slot=2)
    b = compose_script(WORDS, settings, rng=np.random.default_rng(5), oov="wave", oov_slot=2)
    c = compose_script(WORDS, settings, rng=np.random.default_rng(6), oov="wave", oov_slot=2)
    assert a.segments(30) == b.segments(30) and a.segments(30) != c.segments(30)
    for side in ("L", "R"):
        np.testing.assert_array_equal([k.t for k in a.sign.keys[side]],
                                      [k.t for k in b.sign.keys[side]])
        times = [k.t for k in a.sign.keys[side]]
        assert times[0] == 0.0 and times[-1] == 1.0 and np.all(np.diff(times) > 0)
    segs = a.segments(30)
    n_frames = round(a.duration_s * 30) + 1
    assert a.words == WORDS
    assert [s["sign"] for s in segs if s["kind"] == "sign"] == list(WORDS)
    assert [s["sign"] for s in segs if s["kind"] == "oov"] == ["wave"]
    main_segs = [s for s in segs if s["kind"] != "idle"]
    for s, nxt in pairwise(main_segs):
        assert 0 <= s["start_frame"] <= s["end_frame"] < nxt["start_frame"] < n_frames
    # the OOV movement sits between the second and the third word
    assert [s["sign"] for s in main_segs][2] == "wave"


def _spec(words, settings, *, seed=1, noise="ideal", skeleton_noise=0.0, variation=True):
    return sentence_spec(tuple(words), settings, seed=seed, subject=SUBJECTS["aiko"],
                         distance_mm=2000.0, index=0, sensor=sensor_preset("kinect_v1", "320x240"),
                         noise=noise_preset(noise), skeleton_noise=SkeletonNoise(level=skeleton_noise),
                         variation=Variation(enabled=variation))


@pytest.mark.render
def test_labels_match_what_was_rendered():
    """Hands are raised in every sign and OOV segment, and at rest outside every segment."""
    settings = SentenceSettings(count=1, length=(3, 3), p_direct=0.0, p_idle=0.0, p_oov=1.0)
    spec = replace(_spec(WORDS, settings), words=WORDS[:3], oov="wave", oov_slot=1)
    rec = simulate_sentence(spec).recording
    segs = rec.meta["segments"]
    assert rec.meta["segment_end"] == "inclusive" and rec.meta["words"] == list(WORDS[:3])
    sk = rec.skeleton_clean_m.astype(float)
    width = np.linalg.norm(sk[:, J["SHOULDER_LEFT"]] - sk[:, J["SHOULDER_RIGHT"]], axis=1).mean()
    height = (np.maximum(sk[:, J["HAND_LEFT"], 1], sk[:, J["HAND_RIGHT"], 1])
              - sk[:, J["HIP_CENTER"], 1]) / width
    inside = np.zeros(rec.n_frames, bool)
    for s in segs:
        a, b = s["start_frame"], s["end_frame"]
        inside[a:b + 1] = True
        assert height[a:b + 1].max() > 0.4, s                  # raised in front of the body
        assert height[a] < 0.0 and height[b] < 0.0, s          # starts and ends at rest
    assert inside.any() and (~inside).sum() > 20
    assert height[~inside].max() < -0.1                        # at rest between segments
    # labels are sorted, disjoint and name the kinds
    assert [s["kind"] for s in segs] == ["sign", "oov", "sign", "sign"]


@pytest.mark.render
def test_simulation_is_deterministic():
    settings = SentenceSettings(count=1, length=(1, 1), p_direct=0.0, p_idle=1.0, p_oov=0.0,
                                lead_s=(0.6, 0.7))
    spec = _spec(("come",), settings, noise="kinect_v1", skeleton_noise=1.0)
    a = simulate_sentence(spec).recording
    b = simulate_sentence(spec).recording
    np.testing.assert_array_equal(a.depth_mm, b.depth_mm)
    np.testing.assert_array_equal(a.skeleton_m, b.skeleton_m)
    assert a.meta["segments"] == b.meta["segments"]
    # the script does not depend on the distance, the rendering seed does
    far = sentence_spec(("come",), settings, seed=1, subject=SUBJECTS["aiko"], distance_mm=3000.0,
                        index=0, sensor=spec.sensor, noise=spec.noise,
                        skeleton_noise=spec.skeleton_noise, variation=spec.variation)
    assert far.script_seed == spec.script_seed and far.seed != spec.seed


@pytest.mark.render
def test_generate_sentences_dataset_and_resume(tmp_path, capsys):
    out = tmp_path / "sent"
    args = ["generate", "--out", str(out), "--sentences", "1", "--sentence-length", "2-2",
            "--subjects", "aiko", "--distances", "2000", "--seed", "4", "--p-oov", "0"]
    assert main(args) == 0
    ds = Dataset.open(out)
    assert len(ds) == 1 and ds.config["sentences"]["count"] == 1
    row = ds.rows[0]
    assert row["kind"] == "sentence" and row["file"] == "sequences/sentence_aiko_2000mm_s000.npz"
    rec = ds.load(row)
    assert row["segments"] == rec.meta["segments"] and len(row["words"]) == 2
    assert row["sign"] == " ".join(row["words"]) and row["n_frames"] == rec.n_frames
    before = (out / row["file"]).stat().st_mtime_ns
    assert main(args) == 0                                 # complete: nothing re-rendered
    assert (out / row["file"]).stat().st_mtime_ns == before
    assert json.loads((out / "manifest.json").read_text())["sequences"] == [row]
    capsys.readouterr()
    assert main(args[:-2] + ["--p-oov", "0.5"]) == 2       # other settings: refused
    assert "other settings" in capsys.readouterr().err


@pytest.mark.parametrize("extra, message", [
    (["--sentences", "0"], "at least 1"),
    (["--sentences", "2", "--sentence-length", "4-2"], "MIN <= MAX"),
    (["--sentences", "2", "--sentence-length", "two"], "MIN-MAX"),
    (["--sentences", "2", "--p-direct", "1.5"], "p_direct"),
])
def test_bad_sentence_options_are_one_line_errors(tmp_path, capsys, extra, message):
    assert main(["generate", "--out", str(tmp_path / "x"), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jsl: error:") and message in err and "\n" not in err
    assert not (tmp_path / "x").exists()
