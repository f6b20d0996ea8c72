"""One left-right GMM-HMM per class (jsl.recognizer.hmm)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone

from jsl.recognizer import HmmSignClassifier
from jsl.recognizer.hmm import left_right_transmat

ML_PRIORS = dict(transmat_prior=1.0, weights_prior=1.0, means_weight=0.0, covars_prior=-1.5,
                 covars_weight=0.0)


def toy_sequences(n_per_class=6, seed=0, dim=3):
    """Two classes with different mean trajectories (circle vs. straight line) plus noise."""
    rs = np.random.RandomState(seed)    # fixed seed: sequence lengths and noise
    seqs, y = [], []
    for label in ("circle", "line"):
        for _ in range(n_per_class):
            n = rs.randint(15, 26)
            t = np.linspace(0, 1, n)
            if label == "circle":
                m = np.stack([np.cos(2 * np.pi * t), np.sin(2 * np.pi * t), t], 1)
            else:
                m = np.stack([1 - 2 * t, 0.5 * t, 1 - t], 1)
            seqs.append(m[:, :dim] + rs.normal(0, 0.1, (n, dim)))
            y.append(label)
    return seqs, np.array(y)


@pytest.fixture(scope="module")
def fitted():
    seqs, y = toy_sequences()
    clf = HmmSignClassifier(n_states=3, n_mix=2, n_restarts=2, random_state=0).fit(seqs, y)
    return clf, seqs, y


def test_separates_two_classes(fitted):
    clf, _, _ = fitted
    test, y_test = toy_sequences(n_per_class=5, seed=1)
    assert clf.score(test, y_test) == 1.0
    d = clf.decision_function(test)
    assert d.shape == (10, 2) and np.isfinite(d).all()
    # the vectorised forward pass is hmmlearn's own score, model by model
    z = clf.scaler_.transform(test[0])
    np.testing.assert_allclose(d[0], [m.score(z) for m in clf.models_], rtol=1e-9)
    assert list(clf.classes_) == ["circle", "line"]


def test_covar_scale_scores_with_widened_gaussians(fitted):
    clf, seqs, y = fitted
    test, _ = toy_sequences(n_per_class=3, seed=2)
    scale = np.array([2.0, 1.0, 3.0])
    wide = clone(clf).set_params(covar_scale=scale.tolist()).fit(seqs, y)
    for a, b in zip(clf.models_, wide.models_):        # training does not see the scale
        np.testing.assert_array_equal(a.covars_, b.covars_)
    d = wide.decision_function(test)
    z = wide.scaler_.transform(test[0])
    for k, m in enumerate(wide.models_):                # = hmmlearn with the variances scaled
        m.covars_ = m.covars_ * scale
        np.testing.assert_allclose(d[0, k], m.score(z), rtol=1e-9)
    assert not np.allclose(d, clf.decision_function(test))
    with pytest.raises(ValueError, match="covar_scale has 2 values for 3 features"):
        clone(clf).set_params(covar_scale=[1.0, 2.0]).fit(seqs, y)
    for bad in (0.0, -1.0, float("nan"), [[1.0, 1.0, 1.0]]):
        with pytest.raises(ValueError, match="covar_scale must be a positive number"):
            clone(clf).set_params(covar_scale=bad).fit(seqs, y)


def test_left_right_structure_kept_after_fit(fitted):
    clf, _, _ = fitted
    band = left_right_transmat(3) > 0
    for m in clf.models_:
        np.testing.assert_array_equal(m.startprob_, [1.0, 0.0, 0.0])
        assert (m.transmat_[~band] == 0).all()
        assert (m.transmat_[band] > 0).all()
        np.testing.assert_allclose(m.transmat_.sum(axis=1), 1.0)
        assert (m.covars_ >= clf.min_covar).all()


def test_em_log_likelihood_never_falls_without_priors():
    seqs, y = toy_sequences()
    clf = HmmSignClassifier(n_mix=2, n_restarts=1, n_iter=30, tol=1e-8, random_state=0,
                            **ML_PRIORS).fit(seqs, y)
    for hist in clf.fit_history_:
        h = np.asarray(hist)
        assert h.size >= 3
        assert np.all(np.diff(h) >= -1e-7 * np.abs(h).max()), np.diff(h)


def test_em_with_default_priors_dips_at_most_a_hair(fitted):
    clf, _, _ = fitted
    for rep, hist in zip(clf.fit_report_, clf.fit_history_):
        assert rep["ll_max_decrease"] <= 1e-3 * max(1.0, abs(hist[-1]))


def test_deterministic_and_global_rng_restored():
    seqs, y = toy_sequences()
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    a = HmmSignClassifier(n_mix=2, n_restarts=2, random_state=7).fit(seqs, y)
    after = np.random.get_state()[1]
    np.testing.assert_array_equal(before, after)
    b = HmmSignClassifier(n_mix=2, n_restarts=2, random_state=7).fit(seqs, y)
    np.testing.assert_array_equal(a.decision_function(seqs), b.decision_function(seqs))


def test_clone_and_get_params(fitted):
    clf, _, _ = fitted
    c = clone(clf)
    assert c.get_params() == clf.get_params()
    assert not hasattr(c, "models_")
    c.set_params(n_states=2, n_mix=1)
    assert c.get_params()["n_states"] == 2


def test_predict_log_proba_normalised(fitted):
    clf, seqs, y = fitted
    lp = clf.predict_log_proba(seqs[:4])
    np.testing.assert_allclose(np.exp(lp).sum(axis=1), 1.0)
    np.testing.assert_array_equal(clf.classes_[lp.argmax(axis=1)], clf.predict(seqs[:4]))


def test_one_frame_sequences(fitted):
    clf, seqs, y = fitted
    # scoring a single frame works
    assert np.isfinite(clf.decision_function([seqs[0][:1]])).all()
    # training with a one-frame sequence caps that class to one state (a GMM)
    seqs2 = list(seqs) + [seqs[0][:1]]
    y2 = np.append(y, y[0])
    c = HmmSignClassifier(n_mix=2, n_restarts=1).fit(seqs2, y2)
    k = list(c.classes_).index(y[0])
    assert c.n_states_[k] == 1 and c.n_states_[1 - k] == 3
    assert c.models_[k].transmat_.shape == (1, 1)


def test_n_states_capped_by_shortest_sequence():
    seqs, y = toy_sequences()
    seqs = [s[:2] if lab == "line" else s for s, lab in zip(seqs, y)]
    c = HmmSignClassifier(n_states=4, n_mix=1, n_restarts=1).fit(seqs, y)
    assert dict(zip(c.classes_, c.n_states_)) == {"circle": 4, "line": 2}


def test_constant_feature_dimension_does_not_break(fitted):
    seqs, y = toy_sequences()
    seqs = [np.hstack([s, np.zeros((len(s), 1))]) for s in seqs]   # e.g. a resting hand
    c = HmmSignClassifier(n_mix=2, n_restarts=1).fit(seqs, y)
    assert np.isfinite(c.decision_function(seqs)).all()
    assert c.score(seqs, y) == 1.0


def test_input_errors(fitted):
    clf, seqs, y = fitted
    bad = [s.copy() for s in seqs]
    bad[3][4, 1] = np.nan
    with pytest.raises(ValueError, match=r"sequences\[3\].*NaN.*frame 4"):
        HmmSignClassifier().fit(bad, y)
    with pytest.raises(ValueError, match=r"sequences\[0\].*NaN"):
        clf.predict([bad[3][3:6]])
    with pytest.raises(ValueError, match="no frames"):
        clf.predict([np.zeros((0, 3))])
    with pytest.raises(ValueError, match="features, expected 3"):
        clf.predict([np.zeros((4, 2))])
    with pytest.raises(ValueError, match="one label per sequence"):
        HmmSignClassifier().fit(seqs, y[:-1])
    with pytest.raises(ValueError, match=r"\['west'\] have no training sequences"):
        HmmSignClassifier(classes=["circle", "line", "west"]).fit(seqs, y)
    with pytest.raises(ValueError, match="not in classes"):
        HmmSignClassifier(classes=["circle"]).fit(seqs, y)
    with pytest.raises(ValueError, match="list of"):
        HmmSignClassifier().fit(np.zeros((5, 3)), ["a"])
    with pytest.raises(ValueError, match="covariance_type"):
        HmmSignClassifier(covariance_type="full").fit(seqs, y)


def test_classes_order_follows_parameter():
    seqs, y = toy_sequences(n_per_class=3)
    c = HmmSignClassifier(n_mix=1, n_restarts=1, classes=["line", "circle"]).fit(seqs, y)
    assert list(c.classes_) == ["line", "circle"]
    assert c.decision_function(seqs).shape == (6, 2)


def test_left_right_transmat():
    np.testing.assert_allclose(left_right_transmat(3), [[.5, .5, 0], [0, .5, .5], [0, 0, 1]])
    t = left_right_transmat(4, max_jump=2)
    assert t[0, 3] == 0 and t[0, 2] > 0 and t[3, 3] == 1


# ---------------------------------------------------------------- batched EM vs hmmlearn

def _params(clf):
    return [(m.transmat_, m.weights_, m.means_, m.covars_) for m in clf.models_]


@pytest.mark.parametrize("covariance_type", ["diag", "spherical"])
def test_one_em_iteration_equals_hmmlearn(covariance_type):
    """From hmmlearn's own start, one batched iteration gives GMMHMM.fit's parameters."""
    seqs, y = toy_sequences(n_per_class=4)
    kw = dict(n_mix=2, n_restarts=2, n_iter=1, covariance_type=covariance_type)
    fast = HmmSignClassifier(**kw).fit(seqs, y)
    ref = HmmSignClassifier(engine="hmmlearn", **kw).fit(seqs, y)
    for a, b in zip(_params(fast), _params(ref)):
        for pa, pb in zip(a, b):
            np.testing.assert_allclose(pa, pb, rtol=1e-9, atol=1e-12)
    assert [r["restart"] for r in fast.fit_report_] == [r["restart"] for r in ref.fit_report_]


@pytest.mark.parametrize("priors", [{}, ML_PRIORS], ids=["default-priors", "no-priors"])
def test_full_fit_equals_hmmlearn(priors):
    """Same iterations, same EM history and final log-likelihood to 1e-6 relative (also
    without priors, where a component collapses onto a few frames), same parameters."""
    seqs, y = toy_sequences(n_per_class=8)
    kw = dict(n_mix=2, n_restarts=2, n_iter=30, tol=1e-8, **priors)
    fast = HmmSignClassifier(**kw).fit(seqs, y)
    ref = HmmSignClassifier(engine="hmmlearn", **kw).fit(seqs, y)
    for ra, rb, ha, hb in zip(fast.fit_report_, ref.fit_report_, fast.fit_history_,
                              ref.fit_history_):
        assert (ra["n_iter"], ra["restart"]) == (rb["n_iter"], rb["restart"])
        np.testing.assert_allclose(ha, hb, rtol=1e-6)
        assert abs(ra["log_likelihood"] - rb["log_likelihood"]) <= \
            1e-6 * abs(rb["log_likelihood"])
    if not priors:     # the collapsed fits are chaotic in the last digits
        return
    for a, b in zip(_params(fast), _params(ref)):
        for pa, pb in zip(a, b):
            np.testing.assert_allclose(pa, pb, rtol=1e-6, atol=1e-9)


def test_models_of_different_sizes_train_together():
    """A one-state class (a 1-frame sequence) and a 3-state class in one batch: each
    model as hmmlearn trains it alone."""
    seqs, y = toy_sequences(n_per_class=4)
    seqs = list(seqs) + [seqs[0][:1]]
    y = np.append(y, y[0])
    kw = dict(n_mix=2, n_restarts=1, n_iter=5)
    fast = HmmSignClassifier(**kw).fit(seqs, y)
    ref = HmmSignClassifier(engine="hmmlearn", **kw).fit(seqs, y)
    assert list(fast.n_states_) == list(ref.n_states_) == [1, 3]
    for a, b in zip(_params(fast), _params(ref)):
        for pa, pb in zip(a, b):
            np.testing.assert_allclose(pa, pb, rtol=1e-8, atol=1e-12)


def test_engine_checked():
    seqs, y = toy_sequences(n_per_class=2)
    with pytest.raises(ValueError, match="engine must be one of"):
        HmmSignClassifier(engine="gpu").fit(seqs, y)


def test_fit_progress_counts_every_trained_model():
    from jsl.recognizer.hmm import fit_progress
    rng = np.random.default_rng(3)
    seqs = [rng.normal(c, 1.0, (int(rng.integers(12, 20)), 2)) for c in (0, 3) for _ in range(4)]
    y = ["a"] * 4 + ["b"] * 4
    clf = HmmSignClassifier(n_states=2, n_mix=1, n_iter=5, n_restarts=2, random_state=0)
    with fit_progress() as bar:
        clf.fit(seqs, y)
    assert bar.total == bar.n == 4                  # 2 classes x 2 restarts, each stopped
    clf.fit(seqs, y)                                # outside the block: nothing counted
    assert bar.n == 4
