"""Continuous recognition without rendering: metrics, the HMM network, spotter settings."""

from __future__ import annotations

import numpy as np
import pytest

from jsl.recognizer.hmm import HmmSignClassifier
from jsl.recognizer.hmm import HmmNetwork
from jsl.recognizer.stream import SignEvent, SpotterConfig
from jsl.recognizer.stream_eval import (
    levenshtein,
    StreamEvaluationError,
    match_segments,
    pool_results,
    sentence_scores,
    summarize,
)


def seg(sign, a, b, kind="sign"):
    return {"sign": sign, "kind": kind, "start_frame": a, "end_frame": b}


def test_levenshtein():
    assert levenshtein([], []) == 0
    assert levenshtein(["a", "b", "c"], ["a", "b", "c"]) == 0
    assert levenshtein(["a", "b", "c"], ["a", "c"]) == 1              # deletion
    assert levenshtein(["a", "b"], ["x", "a", "b"]) == 1              # insertion
    assert levenshtein(["a", "b", "c"], ["a", "x", "c"]) == 1         # substitution
    assert levenshtein(["a", "b"], []) == 2 and levenshtein([], ["a"]) == 1


def test_hand_made_sentence_scores():
    truth = [seg("meet", 10, 49), seg("come", 60, 99), seg("wave", 110, 150, "oov"),
             seg("west", 160, 199), seg("idle", 200, 220, "idle")]
    dets = [
        SignEvent("meet", 12, 50, 54, -50.0, -2.0),    # match: overlap 38 >= 0.5 * 40
        SignEvent("heavy", 60, 99, 103, -60.0, -3.0),  # wrong label: substitution
        SignEvent("come", 112, 148, 152, -70.0, -9.0),  # on the OOV movement: false positive
        SignEvent("west", 185, 230, 234, -55.0, -4.0),  # right label, overlap 15 < 0.5 * 46
    ]
    pairs = match_segments(truth, dets)
    assert pairs == [(0, 0)]
    s = sentence_scores(truth, dets, fps=30.0)
    assert (s["n_true"], s["n_detected"], s["n_matched"]) == (3, 4, 1)
    # ref meet come west; hyp meet heavy come west: the labels alone differ by one
    # insertion (heavy), although only meet is a correct detection
    assert s["reference"] == ["meet", "come", "west"]
    assert s["hypothesis"] == ["meet", "heavy", "come", "west"]
    assert s["edits"] == 1
    assert s["latency_frames"] == [54 - 49]
    out = summarize([s])
    assert out["precision"] == pytest.approx(1 / 4) and out["recall"] == pytest.approx(1 / 3)
    assert out["f1"] == pytest.approx(2 * (1 / 4) * (1 / 3) / (1 / 4 + 1 / 3))
    assert out["wer"] == pytest.approx(1 / 3)
    assert out["latency_frames_median"] == 5 and out["latency_ms_median"] == pytest.approx(5000 / 30)
    # the detection on the wave covers 37 of its 41 frames: the OOV movement was accepted
    assert (s["n_oov"], s["n_oov_accepted"]) == (1, 1) and out["oov_rejected"] == 0.0
    short = [SignEvent("come", 112, 125, 130, -70.0, -9.0)]       # 14 of 41 frames: rejected
    assert summarize([sentence_scores(truth, short, fps=30.0)])["oov_rejected"] == 1.0


def test_one_detection_spanning_two_signs_matches_neither_and_matching_is_one_to_one():
    truth = [seg("meet", 0, 39), seg("meet", 40, 79)]
    assert match_segments(truth, [SignEvent("meet", 0, 84, 88, 0.0, 0.0)]) == []
    two = [SignEvent("meet", 0, 40, 44, 0.0, 0.0), SignEvent("meet", 2, 38, 44, 0.0, 0.0)]
    assert len(match_segments(truth[:1], two)) == 1          # one truth, at most one match
    empty = summarize([sentence_scores([], [], fps=30.0)])
    assert empty["precision"] == 1.0 and empty["recall"] == 1.0 and empty["wer"] is None


def _result(dataset, sentences, spotter=None):
    """A minimal ``evaluate_stream`` result of hand-made sentences (truth, detections)."""
    rows = []
    for dist, truth, dets in sentences:
        rows.append({"distance_mm": dist, "subject": "s0", "truth": truth,
                     "detections": [d.to_dict() for d in dets],
                     **sentence_scores(truth, dets, fps=30.0)})
    return {"sentences": rows,
            "settings": {"model": "M.npz", "dataset": dataset, "manifest_sha256": dataset,
                         "spotter": spotter or SpotterConfig().to_dict()}}


def test_pool_results_scores_all_sentences_as_one_set():
    # set A: a direct transition meet -> come (come starts on the frame after meet's end),
    # meet decided 12 frames late, come 0; set B at another distance: one miss, one late sign
    a = _result("A", [(2000.0, [seg("meet", 10, 49), seg("come", 50, 89)],
                       [SignEvent("meet", 10, 49, 61, 0.0, 0.0),
                        SignEvent("come", 50, 89, 89, 0.0, 0.0)])])
    b = _result("B", [(3000.0, [seg("west", 0, 39), seg("which", 60, 99)],
                       [SignEvent("west", 0, 39, 45, 0.0, 0.0)])])
    out = pool_results([a, b])
    assert out["all"]["sentences"] == 2 and out["all"]["true_signs"] == 4
    assert out["all"]["matched"] == 3 and out["all"]["wer"] == pytest.approx(1 / 4)
    # one latency distribution over both sets: 12, 0, 6 frames -> median 6 frames = 200 ms
    assert out["all"]["latency_ms_median"] == pytest.approx(200.0)
    assert out["all"]["direct_signs"] == 1
    assert out["all"]["direct_latency_ms_median"] == pytest.approx(400.0)
    assert set(out["per_distance"]) == {"2000", "3000"}
    assert out["per_distance"]["3000"]["recall"] == pytest.approx(0.5)
    assert [s["sentences"] for s in out["sets"]] == [1, 1]


def test_pool_results_refuses_mixed_settings_and_repeated_sets():
    a = _result("A", [(2000.0, [seg("meet", 10, 49)], [])])
    other = _result("B", [(2000.0, [seg("meet", 10, 49)], [])],
                    spotter=SpotterConfig(split_penalty=200.0).to_dict())
    with pytest.raises(StreamEvaluationError, match="b.json: model or spotter settings"):
        pool_results([a, other], names=["a.json", "b.json"])
    with pytest.raises(StreamEvaluationError, match="the same dataset"):
        pool_results([a, a])
    with pytest.raises(StreamEvaluationError, match="not an evaluate-stream result"):
        pool_results([{"all": {}}])
    with pytest.raises(StreamEvaluationError, match="nothing to pool"):
        pool_results([])


@pytest.fixture(scope="module")
def two_class_hmm():
    """Two left-right classes with different means; 6 training sequences each."""
    rng = np.random.default_rng(0)
    seqs, labels = [], []
    for label, offset in (("a", 0.0), ("b", 4.0)):
        for _ in range(6):
            n = 30
            ramp = np.linspace(0, 3, n)[:, None]
            x = np.hstack([ramp + offset, -ramp + offset]) + rng.normal(0, 0.3, (n, 2))
            seqs.append(x)
            labels.append(label)
    clf = HmmSignClassifier(n_states=3, n_mix=2, n_restarts=1, random_state=0).fit(seqs, labels)
    return clf, rng


def test_network_forward_equals_hmmlearn_score(two_class_hmm):
    clf, rng = two_class_hmm
    net = HmmNetwork(clf)
    x = np.hstack([np.linspace(0, 3, 25)[:, None], -np.linspace(0, 3, 25)[:, None]])
    x = x + rng.normal(0, 0.3, x.shape)
    E = net.log_emissions(net.standardize(x))
    np.testing.assert_allclose(net.class_loglik(E), clf.decision_function([x])[0], rtol=1e-9)
    # the ergodic threshold model explains a true sample less well than its own class
    assert net.threshold_loglik(E) < net.class_loglik(E).max()


def test_network_split_finds_the_boundary_of_two_signs(two_class_hmm):
    clf, rng = two_class_hmm
    net = HmmNetwork(clf)
    ramp = np.linspace(0, 3, 30)[:, None]
    a = np.hstack([ramp, -ramp])
    b = a + 4.0
    x = np.vstack([a, b]) + rng.normal(0, 0.3, (60, 2))
    E = net.log_emissions(net.standardize(x))
    pieces = net.split(E, penalty=20.0)
    assert len(pieces) == 2 and pieces[0][0] == 0 and pieces[-1][1] == 59
    assert abs(pieces[1][0] - 30) <= 2
    # a prohibitive penalty keeps it in one piece
    assert net.split(E, penalty=1e9) == [(0, 59)]


def test_spotter_config_is_checked():
    with pytest.raises(ValueError, match="off_activity < on_activity"):
        SpotterConfig(off_activity=0.5, on_activity=0.2)
    with pytest.raises(ValueError, match="close_frames"):
        SpotterConfig(close_frames=0)
    with pytest.raises(ValueError, match="max_frames"):
        SpotterConfig(min_frames=20, max_frames=10)
    with pytest.raises(ValueError, match="settle_checks"):
        SpotterConfig(settle_checks=0)


def test_two_stream_networks_score_as_the_recognizer():
    """StreamNetworks: the weighted arm + hand forward scores are the model's own scores."""
    from jsl_synth import make_recording
    from jsl.recognizer import SignRecognizer
    from jsl.recognizer.config import HmmConfig
    from jsl.recognizer.stream import StreamNetworks
    train = [make_recording(k, 14, seed=s, hand_shape=h)
             for k, h in (("circle", "disc"), ("updown", "bar")) for s in range(3)]
    rec = SignRecognizer.preset("paper", arm_weight=0.35,
                                hmm=HmmConfig(n_mix=2, n_iter=20)).fit(train)
    x = rec.transform_sequences([make_recording("updown", 14, seed=70, hand_shape="bar")])[0]
    nets = StreamNetworks(rec)
    assert len(nets.parts) == 2
    E = nets.log_emissions(x)
    np.testing.assert_allclose(nets.class_loglik(E), rec.score_sequences([x])[0], rtol=1e-9)
    pieces = nets.split(E, penalty=1e9)
    assert pieces == [(0, x.shape[0] - 1)]
