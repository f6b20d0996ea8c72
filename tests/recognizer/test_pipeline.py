"""The whole recognizer (jsl.recognizer.pipeline)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from sklearn.base import clone

from jsl_synth import make_recording
from jsl.recognizer import SignRecognizer, extract_features
from jsl.recognizer.config import PRESETS, FeatureConfig, HmmConfig

KINDS = [("circle", "disc"), ("circle", "bar"), ("updown", "disc"), ("updown", "bar")]
FAST = HmmConfig(n_mix=2, n_restarts=1, n_iter=30)


def paper(**params):
    """The paper's pipeline (the toy recordings are made for it), with fast HMM training."""
    return SignRecognizer.preset("paper", hmm=FAST, **params)


@pytest.fixture(scope="module")
def data():
    """Four toy signs: two arm motions x two hand shapes (same motion, different shape is
    the paper's meet/marry situation). 3 training and 2 test recordings each."""
    train = [make_recording(k, 16, seed=s, hand_shape=h) for k, h in KINDS for s in range(3)]
    test = [make_recording(k, 16, seed=50 + s, hand_shape=h) for k, h in KINDS
            for s in range(2)]
    return train, test


@pytest.fixture(scope="module")
def proposed(data):
    train, _ = data
    return paper().fit(train)


def test_proposed_recognises_shape_and_motion(data, proposed):
    _, test = data
    assert proposed.n_features_ == 32
    assert proposed.score(test) == 1.0
    assert set(proposed.classes_) == {f"{k}_{h}" for k, h in KINDS}


@pytest.mark.parametrize("method, features, dim", [
    ("proposed", "arm", 16), ("proposed", "hand", 16),
    ("conventional", "both", 20), ("conventional", "arm", 8), ("conventional", "hand", 12)])
def test_feature_dimensions(data, method, features, dim):
    train, test = data
    preset = "paper" if method == "proposed" else "conventional"
    r = SignRecognizer.preset(preset, subset=features, hmm=FAST).fit(train)
    assert r.n_features_ == dim
    assert r.decision_function(test).shape == (len(test), 4)
    if features != "arm":      # arm motion alone cannot tell disc from bar
        assert r.score(test) >= 0.75


def test_arm_variants_dimensions(data):
    train, _ = data
    for variant, dim in (("unit", 24), ("atan2", 16)):
        r = paper(subset="arm", features=FeatureConfig(arm_variant=variant)).fit(train)
        assert r.n_features_ == dim


def test_pre_extracted_features_give_the_same_model(data, proposed):
    train, test = data
    r = clone(proposed)
    f_train = extract_features(train, r.features)
    f_test = r.extract(test)
    r.fit_features(f_train)
    np.testing.assert_array_equal(r.decision_function_features(f_test),
                                  proposed.decision_function(test))
    np.testing.assert_array_equal(r.predict(f_test), proposed.predict(test))
    # mixed lists work too
    assert len(r.predict([f_test[0], test[1]])) == 2


def test_mismatched_pre_extracted_features_are_rejected(data, proposed):
    _, test = data
    other = extract_features(test[:1], method="proposed", arm_variant="atan2")
    with pytest.raises(ValueError, match="arm_variant"):
        proposed.predict(other)


def test_pca_fitted_on_training_frames_only(data, proposed):
    train, test = data
    frames = proposed.extract(train)
    hand = np.concatenate([f.hand for f in frames])          # (n_frames, 2, 256)
    valid = np.concatenate([f.hand_valid for f in frames])
    np.testing.assert_allclose(proposed.pca_.pcas_[1].mean_, hand[valid[:, 1], 1].mean(axis=0),
                               rtol=1e-5, atol=1e-6)
    before = proposed.pca_.pcas_[0].components_.copy()
    proposed.predict(test)                                   # prediction does not refit
    np.testing.assert_array_equal(proposed.pca_.pcas_[0].components_, before)


def test_labels_default_to_meta_and_can_be_given(data):
    train, _ = data
    labels = [f"L{i // 3}" for i in range(len(train))]
    r = paper(subset="arm").fit(train, labels)
    assert set(r.classes_) == {"L0", "L1", "L2", "L3"}
    unlabeled = [dataclasses.replace(train[0], meta={})] + train[1:]
    with pytest.raises(ValueError, match="no label"):
        paper(subset="arm").fit(unlabeled)


def test_skeleton_only_recordings(data):
    train, test = data
    sk_train = [dataclasses.replace(r, depth_mm=None, user_mask=None) for r in train]
    with pytest.raises(ValueError, match="no depth"):
        paper().fit(sk_train)
    r = paper(subset="arm").fit(sk_train)
    assert r.predict([dataclasses.replace(test[0], depth_mm=None, user_mask=None)]).shape == (1,)


def test_sklearn_conventions(proposed):
    c = clone(proposed)
    assert c.get_params() == proposed.get_params()
    assert not hasattr(c, "classifier_")
    with pytest.raises(ValueError, match="subset"):
        paper(subset="legs").fit([make_recording("circle", 4)])
    with pytest.raises(TypeError, match="features"):
        SignRecognizer(features={"method": "proposed"}).fit([make_recording("circle", 4)])
    with pytest.raises(ValueError, match="single one"):
        proposed.predict(make_recording("circle", 4))


def test_two_streams_are_the_weighted_sum_of_the_arm_and_hand_recognizers(data):
    """arm_weight: the score is w log p(arm) + log p(hand) of two separately fitted
    streams, exactly what the arm-only and hand-only recognizers give."""
    train, test = data
    fused = paper(arm_weight=0.5).fit(train)
    arm = paper(subset="arm").fit(train)
    hand = paper(subset="hand").fit(train)
    assert fused.n_features_ == 32 and fused.n_arm_features_ == 16
    np.testing.assert_allclose(fused.decision_function(test),
                               0.5 * arm.decision_function(test) + hand.decision_function(test))
    assert fused.score(test) == 1.0
    proba = np.exp(fused.predict_log_proba(test))
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    alone = paper(subset="arm", arm_weight=0.5).fit(train)   # ignored
    assert alone.hand_classifier_ is None
    np.testing.assert_array_equal(alone.decision_function(test), arm.decision_function(test))


def test_covar_scales_reach_each_streams_columns(data):
    """arm_covar_scale / hand_covar_scale widen the arm and the hand columns' Gaussians, in
    the two streams and in the one HMM on both, and mean the same in each."""
    train, test = data
    scales = dict(arm_covar_scale=2.0, hand_covar_scale=3.0)
    fused = paper(arm_weight=0.5, **scales).fit(train)
    assert fused.classifier_.covar_scale == [2.0] * 16
    assert fused.hand_classifier_.covar_scale == [3.0] * 16
    arm = paper(subset="arm", **scales).fit(train)
    hand = paper(subset="hand", **scales).fit(train)
    np.testing.assert_allclose(fused.decision_function(test),
                               0.5 * arm.decision_function(test) + hand.decision_function(test))
    one = paper(**scales).fit(train)
    assert one.classifier_.covar_scale == [2.0] * 16 + [3.0] * 16
    plain = paper().fit(train)
    assert not np.allclose(one.decision_function(test), plain.decision_function(test))


def test_configs_are_parameters_not_copies(proposed):
    """Every feature setting is reached through one FeatureConfig; clone and set_params work
    on the nested configs; a preset is the same recognizer as its parameters."""
    params = proposed.get_params()
    assert set(params) == {"features", "subset", "hmm", "n_pca", "pca_shared", "reduction",
                           "arm_weight", "arm_covar_scale", "hand_covar_scale",
                           "farther_factors", "random_state"}
    other = clone(proposed).set_params(features=FeatureConfig(min_hand_px=50))
    assert other.features.min_hand_px == 50 and proposed.features.min_hand_px == 10
    assert SignRecognizer().get_params() == SignRecognizer.preset("proposed").get_params()
    assert SignRecognizer().features == PRESETS["proposed"]["features"]
    assert SignRecognizer.preset("paper").features == FeatureConfig()
    with pytest.raises(ValueError, match="unknown preset"):
        SignRecognizer.preset("best")
    assert SignRecognizer.from_json(proposed.to_json()).get_params() == params


def test_unfitted_and_proba(data, proposed):
    from sklearn.exceptions import NotFittedError
    _, test = data
    with pytest.raises(NotFittedError):
        paper().predict(test)
    proba = proposed.predict_proba(test)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    np.testing.assert_array_equal(proposed.classes_[proba.argmax(axis=1)], proposed.predict(test))


def test_conventional_rejects_proposed_only_options():
    with pytest.raises(ValueError, match="hand_position"):
        FeatureConfig(method="conventional", hand_position=True)


def test_hand_only_items_train_the_hand_stream_and_not_the_arm_stream(data):
    """Two streams: the arm stream is the one fitted without the hand-only items, the
    hand stream (and its reduction) the one fitted with all of them."""
    train, test = data
    extra = [make_recording(k, 16, seed=20 + s, hand_shape=h) for k, h in KINDS
             for s in range(2)]
    flags = [False] * len(train) + [True] * len(extra)

    def two_streams():
        return SignRecognizer.preset("proposed", hmm=FAST, farther_factors=())

    mixed = two_streams().fit(train + extra, hand_only=flags)
    arm_alone = two_streams().fit(train)
    everything = two_streams().fit(train + extra)

    def streams(est):
        return est._split_streams(est.transform_sequences(test))

    np.testing.assert_allclose(mixed.classifier_.decision_function(streams(mixed)[0]),
                               arm_alone.classifier_.decision_function(streams(arm_alone)[0]))
    np.testing.assert_allclose(mixed.hand_classifier_.decision_function(streams(mixed)[1]),
                               everything.hand_classifier_.decision_function(
                                   streams(everything)[1]))
    assert not np.allclose(everything.classifier_.decision_function(streams(everything)[0]),
                           arm_alone.classifier_.decision_function(streams(arm_alone)[0]))
    arm = SignRecognizer.preset("proposed", hmm=FAST, subset="arm", farther_factors=())
    np.testing.assert_allclose(
        arm.fit(train + extra, hand_only=flags).decision_function(test),
        clone(arm).fit(train).decision_function(test))
    with pytest.raises(ValueError, match="one entry per recording"):
        two_streams().fit(train, hand_only=[True])
    with pytest.raises(ValueError, match="the arm needs some"):
        two_streams().fit(train, hand_only=[True] * len(train))


def test_fit_adds_the_farther_copies_of_recordings_as_hand_only_items(data):
    """``farther_factors``: fitting recordings is fitting them plus their
    :func:`~jsl.recognizer.augment.farther` copies (factor by factor, in order) flagged
    hand-only; an arm-only model makes none, and pre-extracted features get none."""
    from jsl.recognizer.augment import farther
    train, test = data
    factors = (1.25, 1.5)
    auto = SignRecognizer.preset("proposed", hmm=FAST, farther_factors=factors).fit(train)
    copies = [farther(r, k) for k in factors for r in train]
    by_hand = SignRecognizer.preset("proposed", hmm=FAST, farther_factors=()).fit(
        train + copies, hand_only=[False] * len(train) + [True] * len(copies))
    np.testing.assert_allclose(auto.decision_function(test), by_hand.decision_function(test))
    plain = SignRecognizer.preset("proposed", hmm=FAST, farther_factors=()).fit(train)
    assert not np.allclose(auto.decision_function(test), plain.decision_function(test))
    features = auto.extract(train)
    np.testing.assert_allclose(clone(auto).fit_features(features).decision_function(test),
                               plain.decision_function(test))
    arm = SignRecognizer.preset("proposed", hmm=FAST, subset="arm")
    np.testing.assert_allclose(arm.fit(train).decision_function(test),
                               clone(arm).set_params(farther_factors=()).fit(train)
                               .decision_function(test))
    listed = SignRecognizer.preset("proposed", hmm=FAST, farther_factors=list(factors))
    np.testing.assert_allclose(listed.fit(train).decision_function(test),
                               auto.decision_function(test))
    with pytest.raises(ValueError, match="at least 1"):
        clone(auto).set_params(farther_factors=(0.5,)).fit(train)
