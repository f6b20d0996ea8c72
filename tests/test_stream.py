"""Continuous recognition end to end: a model trained on single signs spots them in sentences."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from jsl.recognizer.features import extract_frames
from jsl.recognizer.model_io import load_model
from jsl.core.recording import load_recording, save_recording
from jsl.recognizer.stream import SpotterConfig, StreamRecognizer
from jsl.recognizer.stream_eval import sentence_scores
from jsl.sim.body import SUBJECTS
from jsl.sim.camera import sensor_preset
from jsl.cli import main
from jsl.sim.dataset import generate, preset_config
from jsl.sim.noise import noise_preset
from jsl.sim.perform import Variation
from jsl.sim.sentence import SentenceSettings, sentence_spec, simulate_sentence
from jsl.sim.skeleton_noise import SkeletonNoise

pytestmark = [pytest.mark.render, pytest.mark.slow]

WORDS = ("meet", "come", "heavy", "west")
#: Rejection off: these tests check segmentation, splitting and classification, each sign
#: scored against the others only; rejection by the threshold model is measured in
#: docs/continuous.md (and by the garbage model in the last test).
ACCEPT_ALL = SpotterConfig(margin_per_frame=-np.inf)


@pytest.fixture(scope="module")
def aiko_model(tmp_path_factory):
    """The proposed recognizer trained on single signs of one signer (aiko, 2000 mm, 6
    repetitions) with the default Kinect v1 depth and skeleton noise.

    Not noise-free clips: without sensor noise a hand held still is the same image in
    every frame of a clip, so the hand reduction, which measures each direction against
    its spread within a sign, finds the resting hand's exact pose a sharp cue of a sign;
    a sentence that rests that hand a little differently then loses the sign (the last
    *come* of the sentence below was read as *west*, its hand stream 12,000 below the
    others in log-likelihood). A real sensor's noise gives that spread.
    """
    from jsl.recognizer.experiment import train_model
    root = tmp_path_factory.mktemp("stream")
    config = preset_config("quick", signs=WORDS, subjects=("aiko",), distances_mm=(2000.0,),
                           repetitions=6, seed=2, noise="kinect_v1", skeleton_noise=1.0)
    data = generate(root / "signs", config, workers=1, progress=False)
    # Without the training copies from farther away, as `jsl train --context` trains: the
    # stream's boundary search was tuned on such models (with the copies, this small
    # model splits the sentence's *heavy* in two).
    path = train_model(data, root / "model.npz", farther_factors=())
    return path, data


def _sentence(words, *, seed, p_direct=0.0, p_idle=0.0, lead_s=(0.6, 1.0), noise="ideal",
              variation=True, skeleton_noise=0.0, oov=None):
    settings = SentenceSettings(count=1, length=(1, 4), p_direct=p_direct, p_idle=p_idle,
                                p_oov=0.0, lead_s=lead_s)
    spec = sentence_spec(WORDS, settings, seed=seed, subject=SUBJECTS["aiko"], distance_mm=2000.0,
                         index=0, sensor=sensor_preset("kinect_v1", "320x240"),
                         noise=noise_preset(noise), skeleton_noise=SkeletonNoise(level=skeleton_noise),
                         variation=Variation(enabled=variation))
    spec = dataclasses.replace(spec, words=tuple(words), oov=oov, oov_slot=0)
    return simulate_sentence(spec).recording


@pytest.fixture(scope="module")
def clean_sentence():
    return _sentence(("west", "meet", "heavy", "come"), seed=9)


def test_known_sentence_is_recognised_in_order(aiko_model, clean_sentence):
    model = load_model(aiko_model[0])
    rec = clean_sentence
    events = StreamRecognizer(model, ACCEPT_ALL, intrinsics=rec.intrinsics).run(rec)
    assert [e.sign for e in events] == ["west", "meet", "heavy", "come"]
    score = sentence_scores(rec.meta["segments"], events, fps=rec.fps)
    assert score["n_matched"] == 4 and score["edits"] == 0
    for e in events:
        assert e.start_frame <= e.end_frame <= e.decided_at_frame
    # reported about when the hands are back at rest: within a second after the true end,
    # or a few frames before it (the hand's approach to rest is slow at the very end, and
    # an early decision may place the sign's end on the way down)
    assert all(-10 <= lat <= 30 for lat in score["latency_frames"]), score["latency_frames"]


def test_frames_one_at_a_time_equal_the_whole_recording(aiko_model, clean_sentence):
    model = load_model(aiko_model[0])
    rec = clean_sentence
    whole = StreamRecognizer(model, ACCEPT_ALL, intrinsics=rec.intrinsics).run(rec)
    live = StreamRecognizer(model, ACCEPT_ALL, intrinsics=rec.intrinsics)
    events = []
    cfg = model.features
    for t in range(rec.n_frames):
        # fresh copies, as a sensor would hand over new buffers every frame
        new = live.push(rec.skeleton_m[t].copy(), rec.tracking_state[t].copy(),
                        rec.depth_mm[t].copy(), rec.user_mask[t].copy())
        for e in new:
            # the features the stream scored are those of the piece cut out as a recording
            a, b = e.start_frame, e.end_frame
            cut = dataclasses.replace(rec, skeleton_m=rec.skeleton_m[a:b + 1],
                                      tracking_state=rec.tracking_state[a:b + 1],
                                      depth_mm=rec.depth_mm[a:b + 1],
                                      user_mask=rec.user_mask[a:b + 1], skeleton_clean_m=None)
            want = extract_frames(cut, cfg)
            got = live.clip_features(a, b)
            np.testing.assert_array_equal(got.arm, want.arm)
            np.testing.assert_array_equal(got.hand, want.hand)
            np.testing.assert_array_equal(got.hand_valid, want.hand_valid)
            assert e.decided_at_frame == t
        events += new
    events += live.flush()
    assert events == whole and len(events) >= 3


def test_idle_stream_yields_no_signs(aiko_model):
    """Rest with fidgets, Kinect depth and skeleton noise: nothing is a sign."""
    model = load_model(aiko_model[0])
    rec = _sentence((), seed=3, p_idle=1.0, lead_s=(2.0, 2.2), noise="kinect_v1",
                    skeleton_noise=1.0)
    assert rec.meta["words"] == [] and [s["kind"] for s in rec.meta["segments"]] == ["idle", "idle"]
    assert StreamRecognizer(model, ACCEPT_ALL, intrinsics=rec.intrinsics).run(rec) == []
    assert StreamRecognizer(model, intrinsics=rec.intrinsics).run(rec) == []
    # the same frames at a lower activity threshold would open candidates: the rest is real
    loose = SpotterConfig(off_activity=-1.5, on_activity=-1.0, min_frames=5,
                          margin_per_frame=-np.inf)
    assert StreamRecognizer(model, loose, intrinsics=rec.intrinsics).run(rec) != []


def test_cli_stream_prints_each_sign_and_rejects_bad_input(aiko_model, clean_sentence,
                                                          tmp_path, capsys):
    model_path, data = aiko_model
    path = save_recording(tmp_path / "sentence.npz", clean_sentence)
    capsys.readouterr()
    assert main(["recognize", str(model_path), str(path), "--stream", "--margin=-1e9"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split("\t")[:3] == ["sign", "start_frame", "end_frame"]
    rows = [line.split("\t") for line in lines[1:]]
    assert [r[0] for r in rows] == ["west", "meet", "heavy", "come"]
    starts = [int(r[1]) for r in rows]
    assert starts == sorted(starts) and all(int(r[1]) <= int(r[2]) for r in rows)
    # the non-stream behaviour is unchanged: the best sign, then every score
    assert main(["recognize", str(model_path), str(path)]) == 0
    assert capsys.readouterr().out.splitlines()[0] in WORDS
    # a recording without depth for a model that uses the hands
    no_depth = save_recording(tmp_path / "nodepth.npz", dataclasses.replace(
        load_recording(path), depth_mm=None, user_mask=None))
    assert main(["recognize", str(model_path), str(no_depth), "--stream"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jsl: error:") and "no depth" in err and "\n" not in err
    assert main(["recognize", str(model_path), str(tmp_path / "missing.npz"), "--stream"]) == 2
    assert "no such file" in capsys.readouterr().err
    # evaluation needs a sentence dataset
    assert main(["evaluate-stream", str(model_path), str(data)]) == 2
    assert "no sentence recordings" in capsys.readouterr().err


def test_cli_stream_reads_a_capture_folder_as_it_is_written(aiko_model, clean_sentence,
                                                            tmp_path, capsys):
    """A live source: the same signs from a capture folder that a writer fills frame by
    frame while ``jsl recognize --stream`` reads it, as from the whole recording."""
    import threading
    import time

    from jsl.core.live import CaptureWriter
    model_path, _ = aiko_model
    rec = clean_sentence
    path = save_recording(tmp_path / "sentence.npz", rec)
    capsys.readouterr()
    assert main(["recognize", str(model_path), str(path), "--stream", "--margin=-1e9"]) == 0
    from_file = capsys.readouterr().out
    folder = tmp_path / "capture"
    writer = CaptureWriter(folder, fps=rec.fps, intrinsics=rec.intrinsics)

    def capture():
        for t in range(rec.n_frames):
            writer.write(rec.skeleton_m[t], rec.tracking_state[t], rec.depth_mm[t],
                         rec.user_mask[t])
            time.sleep(0.002)
        writer.close()

    thread = threading.Thread(target=capture)
    thread.start()
    assert main(["recognize", str(model_path), str(folder), "--stream", "--margin=-1e9"]) == 0
    thread.join()
    assert capsys.readouterr().out == from_file
    assert main(["recognize", str(model_path), str(folder)]) == 2
    assert "a capture folder is read with --stream" in capsys.readouterr().err


def test_evaluate_stream_on_a_generated_sentence(aiko_model, tmp_path, capsys):
    model_path, _ = aiko_model
    out = tmp_path / "sent"
    assert main(["generate", "--out", str(out), "--sentences", "1", "--sentence-length", "2-2",
                 "--signs", ",".join(WORDS), "--subjects", "aiko", "--distances", "2000",
                 "--seed", "8", "--p-oov", "0", "--p-direct", "0", "--noise", "ideal",
                 "--skeleton-noise", "0"]) == 0
    capsys.readouterr()
    assert main(["evaluate-stream", str(model_path), str(out), "--json",
                 str(tmp_path / "r.json"), "--margin=-1e9"]) == 0
    table = capsys.readouterr().out
    assert "| 2000 mm | 1 | 2 |" in table and "WER" in table
    results = json.loads((tmp_path / "r.json").read_text())
    s = results["per_distance"]["2000"]
    assert s["true_signs"] == 2 and s["recall"] == 1.0 and s["precision"] == 1.0
    assert s["wer"] == 0.0 and s["latency_ms_median"] is not None
    sent = results["sentences"][0]
    assert [d["sign"] for d in sent["detections"]] == sent["reference"]


def test_direct_transitions_are_split_and_early_decisions_come_sooner(aiko_model):
    model = load_model(aiko_model[0])
    rec = _sentence(("meet", "heavy", "west"), seed=4, p_direct=1.0)
    segs = rec.meta["segments"]
    assert segs[0]["end_frame"] + 1 == segs[1]["start_frame"]      # no rest in between
    at_end_cfg = SpotterConfig(margin_per_frame=-np.inf, early_frames=0)
    at_end = StreamRecognizer(model, at_end_cfg, intrinsics=rec.intrinsics).run(rec)
    assert len(at_end) >= 2 and len({e.decided_at_frame for e in at_end}) == 1
    early_cfg = SpotterConfig(margin_per_frame=-np.inf, early_frames=15)
    early = StreamRecognizer(model, early_cfg, intrinsics=rec.intrinsics).run(rec)
    assert len(early) >= 2
    assert early[0].decided_at_frame < at_end[0].decided_at_frame
    assert early[0].decided_at_frame < early[-1].decided_at_frame
    # pushing frame by frame gives the same early decisions
    live = StreamRecognizer(model, early_cfg, intrinsics=rec.intrinsics)
    pushed = [e for t in range(rec.n_frames)
              for e in live.push(rec.skeleton_m[t], rec.tracking_state[t], rec.depth_mm[t],
                                 rec.user_mask[t])] + live.flush()
    assert pushed == early
    # the defaults decide at the first check that finds the boundary: no later than when
    # three consecutive checks must agree on it, and the same signs
    fast = StreamRecognizer(model, ACCEPT_ALL, intrinsics=rec.intrinsics).run(rec)
    slow = StreamRecognizer(model, dataclasses.replace(ACCEPT_ALL, settle_checks=3),
                            intrinsics=rec.intrinsics).run(rec)
    assert [e.sign for e in fast] == [e.sign for e in slow]
    assert fast[0].decided_at_frame < slow[0].decided_at_frame < at_end[0].decided_at_frame



def test_training_in_context_adds_a_garbage_model_that_rejects_oov(aiko_model, tmp_path,
                                                                  capsys):
    """``jsl train --context``: the out-of-vocabulary movements of training sentences give
    the garbage class; a stream of only such movements then yields no sign, while a
    sentence of signs is still recognised in order."""
    from jsl.recognizer.context import GARBAGE
    _, data = aiko_model
    ctx = tmp_path / "ctx"
    assert main(["generate", "--out", str(ctx), "--sentences", "3", "--sentence-length", "1-1",
                 "--signs", ",".join(WORDS), "--subjects", "aiko", "--distances", "2000",
                 "--seed", "5", "--p-oov", "1", "--noise", "ideal",
                 "--skeleton-noise", "0"]) == 0
    kinds = {s["sign"] for r in json.loads((ctx / "manifest.json").read_text())["sequences"]
             for s in r["segments"] if s["kind"] == "oov"}
    assert kinds == {"wave", "scratch_chin"}
    model_path = tmp_path / "ctx_model.npz"
    assert main(["train", str(data), "--context", str(ctx), "--out", str(model_path)]) == 0
    model = load_model(model_path)
    assert GARBAGE in model.classes_
    no_threshold = SpotterConfig(margin_per_frame=-np.inf)    # the garbage model alone
    from jsl.core.dataset import Dataset
    ds = Dataset.open(ctx)
    for row in ds.rows:                  # the garbage model takes its own movements
        rec = ds.load(row)
        events = StreamRecognizer(model, no_threshold, intrinsics=rec.intrinsics).run(rec)
        assert [e.sign for e in events] == row["words"]
    for oov, seed in (("wave", 11), ("scratch_chin", 12)):   # unseen ones, with the margin
        rec = _sentence((), seed=seed, oov=oov)
        assert [s["kind"] for s in rec.meta["segments"]] == ["oov"]
        assert StreamRecognizer(model, intrinsics=rec.intrinsics).run(rec) == []
    rec = _sentence(("west", "meet", "heavy", "come"), seed=9)
    events = StreamRecognizer(model, no_threshold, intrinsics=rec.intrinsics).run(rec)
    assert [e.sign for e in events] == ["west", "meet", "heavy", "come"]
    # a sentence dataset with signs the clips lack is refused in one line
    capsys.readouterr()
    other = tmp_path / "other"
    assert main(["generate", "--out", str(other), "--sentences", "1", "--sentence-length",
                 "1-1", "--signs", "place", "--subjects", "aiko", "--distances", "2000",
                 "--p-oov", "0", "--noise", "ideal", "--skeleton-noise", "0"]) == 0
    capsys.readouterr()
    assert main(["train", str(data), "--context", str(other), "--out",
                 str(tmp_path / "x.npz")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jsl: error:") and "place" in err and "\n" not in err
    assert not (tmp_path / "x.npz").exists()
