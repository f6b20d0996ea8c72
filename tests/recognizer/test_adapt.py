"""Label-free adaptation of the skeleton forest to its test people (jsl.recognizer.adapt)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from sklearn.ensemble import ExtraTreesClassifier

from jsl.cli import main
from jsl.core.dataset import Dataset, write_manifest
from jsl.recognizer.adapt import (AdaptSettings, adapt_rounds, adapt_transfer,
                                  balanced_weights, most_confident_per_class,
                                  standardise_per_person)
from jsl.recognizer.experiment import ExperimentError
from jsl.recognizer.skeleton_eval import evaluate_transfer


def _forest():
    return ExtraTreesClassifier(n_estimators=50, random_state=0, n_jobs=1)


def _population(rng, people, reps, *, gain=1.0, offset=0.0, person_spread=0.0):
    """Pooled vectors of 3 classes (6 columns; class c centred at 2c in the first three),
    each person with their own per-column offset and gain on top of ``gain``/``offset``."""
    xs, ys, who = [], [], []
    for person in people:
        p_gain = gain * rng.uniform(1 - person_spread / 4, 1 + person_spread / 4, 6)
        p_offset = offset + rng.normal(0, person_spread, 6)
        for c in range(3):
            centre = np.r_[np.full(3, 2.0 * c), np.zeros(3)]
            x = centre + rng.normal(0, 0.3, (reps, 6))
            xs.append(x * p_gain + p_offset)
            ys += [f"g{c}"] * reps
            who += [person] * reps
    return np.vstack(xs), np.array(ys), np.array(who)


def test_balanced_weights_give_every_label_of_a_person_the_same_weight():
    labels = ["a", "a", "b", "a", "b", "b", "b"]
    people = ["s1", "s1", "s1", "s2", "s2", "s2", "s2"]
    w = balanced_weights(labels, people)
    for person in ("s1", "s2"):
        for label in ("a", "b"):
            rows = [i for i in range(7) if people[i] == person and labels[i] == label]
            assert w[rows].sum() == pytest.approx(1.0)


def test_per_person_standardisation_cancels_each_persons_offset_and_gain():
    rng = np.random.default_rng(0)
    base = rng.normal(0, 1, (20, 4))
    x = np.vstack([base, 3.0 * base + 7.0])          # the second person: same moves, scaled
    out = standardise_per_person(x, ["a"] * 20 + ["b"] * 20)
    np.testing.assert_allclose(out[:20], out[20:], atol=1e-9)
    np.testing.assert_allclose(out[:20].mean(axis=0), 0.0, atol=1e-9)
    np.testing.assert_allclose(out[:20].std(axis=0), 1.0, atol=1e-9)
    # weights: a duplicated row counts once, so the mean is that of the distinct rows
    dup = np.array([[0.0], [0.0], [3.0]])
    w = balanced_weights(["x", "x", "y"], ["p"] * 3)
    assert standardise_per_person(dup, ["p"] * 3, w)[2, 0] == pytest.approx(1.0)
    # a constant column, and a person with one instance, are centred only
    np.testing.assert_array_equal(standardise_per_person(np.ones((3, 2)), ["p"] * 3), 0.0)
    assert np.isfinite(standardise_per_person(np.ones((1, 2)), ["p"])).all()
    with pytest.raises(ValueError, match="one person a row"):
        standardise_per_person(np.ones((3, 2)), ["p", "q"])


def test_most_confident_per_class_takes_the_surest_share_of_each_predicted_class():
    proba = np.array([[0.9, 0.1], [0.6, 0.4], [0.7, 0.3], [0.8, 0.2], [0.45, 0.55],
                      [0.2, 0.8]])
    keep = most_confident_per_class(proba, 0.5)
    # class 0 predicted for rows 0-3: the surest two (0.9, 0.8); class 1 for rows 4, 5: one
    assert keep.tolist() == [True, False, False, True, False, True]
    assert most_confident_per_class(proba, 1.0).all()


def test_adaptation_recognises_people_the_training_population_never_resembled():
    """Test people whose every value is shifted and scaled (as a tracker and a body can
    do) are lost to the plain forest and recognised after per-person standardisation."""
    rng = np.random.default_rng(1)
    xs, ys, ws = _population(rng, ["s1", "s2"], 8, person_spread=0.3)
    xt, yt, wt = _population(rng, ["p1", "p2", "p3"], 10, gain=2.5, offset=6.0,
                             person_spread=1.0)
    plain = _forest().fit(xs, ys).predict(xt)
    assert np.mean(plain == yt) < 0.5
    classes, proba = adapt_transfer(_forest, xs, ys, ws, xt, wt)
    assert classes.tolist() == ["g0", "g1", "g2"] and proba.shape == (len(xt), 3)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    assert np.mean(classes[proba.argmax(axis=1)] == yt) > 0.95
    off = AdaptSettings(standardise=False, self_train_rounds=0)
    classes, proba = adapt_transfer(_forest, xs, ys, ws, xt, wt, off)
    assert np.mean(classes[proba.argmax(axis=1)] == yt) < 0.5


def test_self_training_refits_on_the_surest_test_instances():
    rng = np.random.default_rng(2)
    xs, ys, ws = _population(rng, ["s1"], 6)
    xt, _, wt = _population(rng, ["p1", "p2"], 10)
    sizes = []

    class Counting(ExtraTreesClassifier):
        def fit(self, X, y, sample_weight=None):
            sizes.append(len(X))
            return super().fit(X, y, sample_weight)

    settings = AdaptSettings(self_train_fraction=0.5, self_train_rounds=2)
    adapt_transfer(lambda: Counting(n_estimators=20, random_state=0), xs, ys, ws, xt, wt,
                   settings)
    # one plain fit, then two with half of each predicted class's 20 instances added
    assert sizes[0] == len(xs) and len(sizes) == 3
    assert all(len(xs) + 30 <= n <= len(xs) + 33 for n in sizes[1:])
    with pytest.raises(ValueError, match="self_train_fraction"):
        AdaptSettings(self_train_fraction=0.0)


def test_every_round_is_yielded_from_the_plain_forest_to_the_last_refit():
    rng = np.random.default_rng(3)
    xs, ys, ws = _population(rng, ["s1", "s2"], 6)
    xt, _, wt = _population(rng, ["p1"], 8, offset=0.5)
    settings = AdaptSettings(standardise=False, self_train_fraction=0.5, self_train_rounds=2)
    rounds = list(adapt_rounds(_forest, xs, ys, ws, xt, wt, settings))
    assert [r.round for r in rounds] == [0, 1, 2]
    classes, proba = adapt_transfer(_forest, xs, ys, ws, xt, wt, settings)
    np.testing.assert_array_equal(classes, rounds[-1].classes)
    np.testing.assert_array_equal(proba, rounds[-1].proba)
    # round 0 is the forest on the training rows alone; its smoothing changes the shares
    np.testing.assert_array_equal(rounds[0].forest_proba, _forest().fit(xs, ys).predict_proba(xt))
    assert not np.array_equal(rounds[0].proba, rounds[0].forest_proba)
    unsmoothed = AdaptSettings(standardise=False, smooth=False, self_train_rounds=0)
    only, = adapt_rounds(_forest, xs, ys, ws, xt, wt, unsmoothed)
    np.testing.assert_array_equal(only.proba, only.forest_proba)


# --- end to end: jsl evaluate SYNTH --test-on REAL --adapt ---------------------------------

def _skeleton_dataset(root: Path, relabel: dict[str, str] | None = None) -> Path:
    """Two people performing jsl_synth's 'circle' and 'updown' three times each."""
    from jsl_synth import sign_skeleton

    from jsl.core.recording import Recording, save_recording
    rng = np.random.RandomState(0)
    rows = []
    for subject in ("p01", "p02"):
        for kind in ("circle", "updown"):
            for r in range(3):
                p = sign_skeleton(kind, int(rng.randint(30, 45)), distance_m=2.5, rng=rng)
                sign = (relabel or {}).get(kind, kind)
                rec = Recording(skeleton_m=p.astype(np.float32), fps=30.0,
                                tracking_state=np.full(p.shape[:2], 2, np.uint8),
                                meta={"sign": sign, "subject": subject})
                file = f"sequences/{kind}_{subject}_{r}.npz"
                save_recording(root / file, rec)
                rows.append({"file": file, "sign": sign, "subject": subject})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


def test_evaluate_transfer_adapts_without_reading_the_test_labels(tmp_path):
    synth = _skeleton_dataset(tmp_path / "synth")
    real = _skeleton_dataset(tmp_path / "real")
    swapped = _skeleton_dataset(tmp_path / "swapped", relabel={"circle": "updown",
                                                               "updown": "circle"})
    settings = AdaptSettings(self_train_rounds=1)
    out = evaluate_transfer(synth, real, adapt=settings)
    assert out["accuracy"] == 1.0 and out["n_test"] == 12
    assert out["settings"]["adapt"] == settings.to_dict()
    assert out["settings"]["accuracy_without_adaptation"] == 1.0
    # the same instances with the labels swapped: the same predictions, so none is right
    assert evaluate_transfer(synth, swapped, adapt=settings)["accuracy"] == 0.0
    assert len(Dataset.open(swapped)) == 12
    with pytest.raises(ExperimentError, match="needs the forest"):
        evaluate_transfer(synth, real, adapt=settings, params={"classifier": "hmm"})


def test_cli_evaluate_test_on_adapt(tmp_path, capsys):
    synth = _skeleton_dataset(tmp_path / "synth")
    real = _skeleton_dataset(tmp_path / "real")
    js = tmp_path / "t.json"
    assert main(["evaluate", str(synth), "--test-on", str(real), "--adapt",
                 "--json", str(js)]) == 0
    doc = json.loads(js.read_text())
    assert doc["accuracy"] == 1.0 and "accuracy_without_adaptation" in doc["settings"]
    capsys.readouterr()
    assert main(["evaluate", str(real), "--features", "skeleton", "--adapt"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--adapt" in err[0] and "--test-on" in err[0]
