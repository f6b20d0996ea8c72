"""The experiment's fitting tasks (jsl.recognizer.experiment)."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from sklearn.base import clone

from jsl_synth import make_recording
from jsl.cli import main
from jsl.core.dataset import Dataset, write_manifest
from jsl.core.recording import save_recording
from jsl.recognizer.augment import farther
from jsl.recognizer.config import HmmConfig
from jsl.recognizer import experiment
from jsl.recognizer.experiment import (ExperimentError, _fit_groups, _fit_predict,
                                       _hands_on_disk, evaluate, system_recognizer,
                                       train_model)
from jsl.recognizer.features import FrameFeatures, extract_frames
from jsl.recognizer.model_io import load_model, read_model_header

FAST = HmmConfig(n_mix=2, n_iter=5)


def _frames(n_per_class: int, seed: int, noise: float = 0.1, hand_shift: int = 0
            ) -> tuple[list[FrameFeatures], list[str]]:
    """Hand-made per-frame features of three classes (arm and hand descriptors); with a
    ``hand_shift`` the hand descriptors look like another class's, so the two streams
    disagree."""
    rng = np.random.default_rng(seed)
    config = system_recognizer("proposed", FAST).features.to_dict()
    frames, labels = [], []
    for c, sign in enumerate(("a", "b", "c")):
        for _ in range(n_per_class):
            n = int(rng.integers(12, 18))
            t = np.linspace(0, 1, n)[:, None]
            arm = np.hstack([np.sin(2 * np.pi * (t + c / 3)), t * c, np.cos(t * (c + 1))])
            hand = rng.normal((c + hand_shift) % 3, 10 * noise, (n, 2, 256)).astype(np.float32)
            frames.append(FrameFeatures(arm=arm + rng.normal(0, noise, arm.shape), hand=hand,
                                        hand_valid=np.ones((n, 2), bool),
                                        arm_valid=np.ones((n, 2), bool), label=sign,
                                        config=config))
            labels.append(sign)
    return frames, labels


def test_two_stream_fit_answers_the_arm_and_hand_ablations():
    """One two-stream fit gives the predictions of separate arm-only and hand-only fits."""
    train, y = _frames(4, seed=0)
    test, _ = _frames(6, seed=1, hand_shift=1)
    groups = _fit_groups("proposed", ("both", "arm", "hand"))
    assert groups == [("both", "arm", "hand")]
    shared = _fit_predict(("proposed", groups[0], FAST, train, y, None, {"test": test}, 0))
    for f in ("both", "arm", "hand"):
        alone = _fit_predict(("proposed", f, FAST, train, y, None, {"test": test}, 0))
        assert shared[f] == alone[f]
    assert shared["arm"] != shared["hand"]          # the comparison can tell them apart
    # without a second stream (the paper's pipeline) every subset is its own fit
    assert _fit_groups("proposed_paper", ("both", "arm")) == [("both",), ("arm",)]


def test_tasks_for_the_pool_carry_hand_files_and_give_the_same_predictions(tmp_path,
                                                                           monkeypatch):
    """A fit task for the local pool pickles with file names instead of hand arrays
    (each written once, also when two tasks share it), unpickles as the same features
    with memory-mapped hands, and predicts what the task itself predicts; a folder that
    cannot take the files leaves the tasks as they are."""
    monkeypatch.setattr(experiment, "_ON_DISK_BYTES", 0)
    train, y = _frames(4, seed=0)
    test, _ = _frames(6, seed=1, hand_shift=1)
    task = ("proposed", ("both", "arm", "hand"), FAST, train, y, None, {"test": test}, 0)
    other = ("proposed", ("both", "arm", "hand"), FAST, train[:6], y[:6], None,
             {"test": test[:3]}, 0)
    stored, _ = _hands_on_disk([task, other], tmp_path)
    assert len(list(tmp_path.glob("*.npy"))) == len(train) + len(test)
    blob = pickle.dumps(stored)
    assert len(blob) < len(pickle.dumps(task)) / 5
    back = pickle.loads(blob)
    assert type(back[3]) is list and isinstance(back[3][0].hand, np.memmap)
    for got, want in zip(back[3] + back[6]["test"], train + test):
        np.testing.assert_array_equal(got.hand, want.hand)
        np.testing.assert_array_equal(got.arm, want.arm)
        assert got.label == want.label
    assert _fit_predict(back) == _fit_predict(task)
    assert _hands_on_disk([task], tmp_path / "missing")[0] is task


# ------------------------------------------------- training copies from farther away

def _write_dataset(root: Path, *, with_depth: bool = True) -> Path:
    """Two signs by two subjects at 2000 mm (two repetitions) and at 3000 mm (one)."""
    rows = []
    for s, subject in enumerate(("p1", "p2")):
        for distance_mm, reps in ((2000.0, 2), (3000.0, 1)):
            for rep in range(reps):
                for kind in ("circle", "updown"):
                    rec = make_recording(kind, 10, seed=10 * s + rep, sign=kind,
                                         distance_m=distance_mm / 1000, with_depth=with_depth)
                    file = f"sequences/{subject}_{kind}_{distance_mm:g}_{rep}.npz"
                    save_recording(root / file, rec)
                    rows.append({"file": file, "sign": kind, "subject": subject,
                                 "distance_mm": distance_mm, "repetition": rep,
                                 "n_frames": rec.n_frames})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


@pytest.fixture(scope="module")
def depth_dataset(tmp_path_factory) -> Path:
    return _write_dataset(tmp_path_factory.mktemp("farther") / "data")


def _case2_by_hand(ds: Dataset, factors: tuple[float, ...]) -> list[list[int]]:
    """Case 2's confusion of the hand stream fitted on subject p1's 2000 mm recordings and
    their :func:`farther` copies, tested on p2 at 3000 mm, built here without the
    experiment's bookkeeping."""
    config = system_recognizer("proposed").features
    near = [r for r in ds.rows if r["distance_mm"] == 2000.0 and r["subject"] == "p1"]
    recs = [ds.load(r) for r in near]
    train = [extract_frames(r, config) for r in recs]
    train += [extract_frames(farther(r, k), config) for k in factors for r in recs]
    labels = [r["sign"] for r in near] * (1 + len(factors))
    far = [r for r in ds.rows if r["distance_mm"] == 3000.0 and r["subject"] == "p2"]
    test = [extract_frames(ds.load(r), config) for r in far]
    pred = _fit_predict(("proposed", "hand", FAST, train, labels, None, {"3000": test}, 0))["hand"]
    truth = [r["sign"] for r in far]
    classes = sorted({r["sign"] for r in ds.rows})
    cm = np.zeros((2, 2), int)
    for t, p in zip(truth, pred["3000"]):
        cm[classes.index(t), classes.index(p)] += 1
    return cm.tolist()


def test_farther_copies_enter_every_fit_and_leave_the_tests_alone(depth_dataset):
    """With one factor every fit (Case 1 and Case 2, trained on subject p1) trains on
    twice the sequences, the tests are the same, Case 2 is the fit on the recordings plus
    their farther copies, and without factors the fit on the recordings alone (today's
    behaviour)."""
    runs = {}
    for factors in ((), (1.5,)):
        folds: list[dict] = []
        res = evaluate(depth_dataset, methods=["proposed"], features=["hand"], hmm=FAST,
                       progress=False, on_fold=folds.append, train_subjects=["p1"],
                       farther_factors=factors)
        runs[factors] = (res, {(f["case"], f["fold"]): f for f in folds})
    (plain, plain_folds), (more, more_folds) = runs[()], runs[(1.5,)]
    assert plain_folds.keys() == more_folds.keys() and len(plain_folds) == 2
    for key, fold in plain_folds.items():
        assert more_folds[key]["n_train"] == 2 * fold["n_train"] > 0
        assert more_folds[key]["n"] == fold["n"]
    assert plain["settings"]["farther_factors"] == {"proposed": []}
    assert more["settings"]["farther_factors"] == {"proposed": [1.5]}
    ds = Dataset.open(depth_dataset)
    for res, factors in ((plain, ()), (more, (1.5,))):
        case2 = res["proposed"]["by_features"]["hand"]["case2"]
        assert case2["per_distance_detail"]["3000"]["confusion"] == _case2_by_hand(ds, factors)


def test_each_system_has_its_own_copies_by_default(depth_dataset):
    """``farther_factors=None``: the proposed system trains on its preset's copies (1.25
    and 1.5), the paper's pipeline on none; ``--farther none`` parses to no copies."""
    from jsl.cli import _farther_factors
    folds: list[dict] = []
    res = evaluate(depth_dataset, methods=["proposed", "proposed_paper"], features=["hand"],
                   hmm=FAST, progress=False, on_fold=folds.append, train_subjects=["p1"])
    assert res["settings"]["farther_factors"] == {"proposed": [1.25, 1.5], "proposed_paper": []}
    n_train = {(f["method"], f["case"]): f["n_train"] for f in folds}
    for case in ("case1", "case2"):
        assert n_train["proposed", case] == 3 * n_train["proposed_paper", case] > 0
    assert res["settings"]["params"]["proposed"]["farther_factors"] == (1.25, 1.5)
    assert _farther_factors("none") == _farther_factors(" None ") == []
    assert _farther_factors("1.25,2") == [1.25, 2.0]


def test_the_proposed_defaults_train_on_the_copies_and_record_them(depth_dataset, tmp_path):
    """``jsl train``'s default (the preset's 1.25 and 1.5), ``SignRecognizer.fit`` on the
    recordings, and ``fit_features`` on the recordings' and copies' features given by
    hand are one model; the model file records the factors."""
    path = train_model(depth_dataset, tmp_path / "m.npz", features="hand", distance_mm=2000,
                       hmm=FAST)
    assert read_model_header(path)["params"]["farther_factors"] == [1.25, 1.5]
    assert load_model(path).farther_factors == (1.25, 1.5)
    ds = Dataset.open(depth_dataset).select(distance_mm=2000.0)
    recs = [ds.load(r) for r in ds.rows]
    est = system_recognizer("proposed", FAST).set_params(subset="hand", random_state=0)
    by_hand = clone(est).set_params(farther_factors=())
    frames = [extract_frames(r, est.features) for r in recs]
    frames += [extract_frames(farther(r, k), est.features) for k in (1.25, 1.5) for r in recs]
    signs = [r["sign"] for r in ds.rows]
    by_hand.fit_features(frames, signs * 3,
                         hand_only=[False] * len(recs) + [True] * 2 * len(recs))
    est.fit(recs)
    for other in (by_hand, load_model(path)):
        np.testing.assert_allclose(other.decision_function(recs[:2]),
                                   est.decision_function(recs[:2]))
    plain = train_model(depth_dataset, tmp_path / "p.npz", features="hand", distance_mm=2000,
                        hmm=FAST, farther_factors=())
    assert read_model_header(plain)["params"]["farther_factors"] == []
    assert not np.allclose(load_model(plain).decision_function(recs[:2]),
                           est.decision_function(recs[:2]))
    with pytest.raises(ExperimentError, match="at least 1"):
        train_model(depth_dataset, tmp_path / "n.npz", farther_factors=(0.8,))
    assert not (tmp_path / "n.npz").exists()


def test_farther_on_recordings_without_depth_is_one_line_naming_the_file(tmp_path, capsys):
    """Recordings without depth get no copies; the hand stream then names the file."""
    data = _write_dataset(tmp_path / "skel", with_depth=False)
    code = main(["evaluate", str(data), "--method", "proposed", "--features", "hand",
                 "--workers", "1", "--farther", "1.5"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and err[-1].startswith("jsl: error: ")
    assert str(data / "sequences") in err[-1] and "no depth" in err[-1]
    for argv in (["evaluate", str(data), "--features", "skeleton"],
                 ["train", str(data), "--out", str(tmp_path / "m.npz"), "--features", "skeleton"]):
        assert main([*argv, "--farther", "1.5"]) == 2
        assert "--farther is for the depth recognizers" in capsys.readouterr().err
    assert not (tmp_path / "m.npz").exists()
