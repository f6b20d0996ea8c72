"""Body-normalised skeleton features, the skeleton recognizer, and its two experiments."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from jsl.cli import main
from jsl.core.dataset import write_manifest
from jsl.core.recording import JOINT_INDEX, Recording, save_recording
from jsl.recognizer.experiment import ExperimentError
from jsl.recognizer.model_io import ModelFileError, load_model, read_model_header, save_model
from jsl.recognizer.skeleton import (SkeletonFeatureConfig, SkeletonRecognizer, canonical_skeleton,
                                    hand_speed_log_ratio, mirror_skeleton, skeleton_features,
                                    smooth_within_person)
from jsl.recognizer.skeleton_eval import evaluate_loso, evaluate_transfer

J = JOINT_INDEX
#: A standing person facing the sensor, metres, person-centred; +x = the person's right
#: (the SDK's skeleton space), +y up, +z away from the sensor.
STAND = {
    "HIP_CENTER": (0, 0.95, 0), "SPINE": (0, 1.15, 0), "SHOULDER_CENTER": (0, 1.45, 0),
    "HEAD": (0, 1.65, 0), "SHOULDER_LEFT": (-0.18, 1.42, 0), "ELBOW_LEFT": (-0.2, 1.15, 0),
    "WRIST_LEFT": (-0.21, 0.92, 0), "HAND_LEFT": (-0.21, 0.85, 0),
    "SHOULDER_RIGHT": (0.18, 1.42, 0), "ELBOW_RIGHT": (0.2, 1.15, 0),
    "WRIST_RIGHT": (0.21, 0.92, 0), "HAND_RIGHT": (0.21, 0.85, 0),
    "HIP_LEFT": (-0.1, 0.9, 0), "KNEE_LEFT": (-0.1, 0.5, 0), "ANKLE_LEFT": (-0.1, 0.08, 0),
    "FOOT_LEFT": (-0.1, 0.03, -0.08), "HIP_RIGHT": (0.1, 0.9, 0), "KNEE_RIGHT": (0.1, 0.5, 0),
    "ANKLE_RIGHT": (0.1, 0.08, 0), "FOOT_RIGHT": (0.1, 0.03, -0.08),
}
BASE = np.array([STAND[n] for n in JOINT_INDEX], dtype=np.float64)


def _gesture(kind: str, n: int = 40) -> np.ndarray:
    """(n, 20, 3) person-centred motion: 'raise' (right hand up), 'raise_left' (the same
    with the left hand), 'duck', 'bow'."""
    s = np.sin(np.linspace(0, np.pi, n))[:, None]
    p = np.repeat(BASE[None], n, axis=0)
    if kind in ("raise", "raise_left"):
        side = "RIGHT" if kind == "raise" else "LEFT"
        for name in ("ELBOW", "WRIST", "HAND"):
            p[:, J[f"{name}_{side}"], 1] += s[:, 0] * (0.4 if name == "ELBOW" else 0.8)
    elif kind == "duck":
        upper = [J[k] for k in STAND if not k.startswith(("ANKLE", "FOOT", "KNEE"))]
        p[:, upper, 1] -= 0.35 * s
        p[:, [J["KNEE_LEFT"], J["KNEE_RIGHT"]], 1] -= 0.1 * s
        p[:, [J["KNEE_LEFT"], J["KNEE_RIGHT"]], 2] -= 0.2 * s
    elif kind == "bow":
        upper = [J[k] for k in ("SPINE", "SHOULDER_CENTER", "HEAD", "SHOULDER_LEFT",
                                "SHOULDER_RIGHT", "ELBOW_LEFT", "ELBOW_RIGHT", "WRIST_LEFT",
                                "WRIST_RIGHT", "HAND_LEFT", "HAND_RIGHT")]
        lever = p[:, upper, 1] - 0.95
        p[:, upper, 2] -= 0.8 * s * lever          # towards the sensor
        p[:, upper, 1] -= 0.3 * s * lever
    return p


def _place(p: np.ndarray, *, scale=1.0, yaw_rad=0.0, at=(0.0, -0.9, 2.5)) -> np.ndarray:
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return (p * scale) @ rot.T + np.asarray(at)


def test_features_ignore_position_heading_and_size():
    p = _gesture("raise")
    a = skeleton_features(_place(p), 30.0)
    b = skeleton_features(_place(p, scale=1.2, yaw_rad=0.5, at=(0.4, -1.1, 3.2)), 30.0)
    assert a.shape == (40, SkeletonFeatureConfig().n_features)
    np.testing.assert_allclose(a, b, atol=1e-9)
    # ... but see the gesture: the right hand rises by about 0.8 m / 0.5 m torso
    up = list(SkeletonFeatureConfig().posture_joints).index("HAND_RIGHT") * 3 + 1
    assert a[20, up] - a[0, up] == pytest.approx(0.8 / 0.5, rel=0.1)  # (5-frame smoothing)


def test_a_bow_moves_the_shoulders_forward_and_a_duck_moves_the_hips_down():
    cfg = SkeletonFeatureConfig(smooth_frames=1)
    sc = list(cfg.posture_joints).index("SHOULDER_CENTER") * 3
    bow = skeleton_features(_place(_gesture("bow"), yaw_rad=0.3), 30.0, cfg)
    assert bow[20, sc + 2] > 0.5 and abs(bow[0, sc + 2]) < 1e-9      # forward = to the sensor
    duck = skeleton_features(_place(_gesture("duck")), 30.0, cfg)
    hip_dy = 3 * (len(cfg.posture_joints) + len(cfg.relation_pairs)
                  + len(cfg.direction_bones)) + len(cfg.angle_joints) + 1
    assert duck[20, hip_dy] < duck[0, hip_dy] - 0.4


def test_bone_directions_and_angles_see_the_arm_not_its_length():
    cfg = SkeletonFeatureConfig(smooth_frames=1)
    raise_ = _gesture("raise")
    a = skeleton_features(_place(raise_), 30.0, cfg)
    longer = raise_.copy()                      # a longer right forearm, the same motion
    longer[:, J["WRIST_RIGHT"]] += 0.3 * (raise_[:, J["WRIST_RIGHT"]] - raise_[:, J["ELBOW_RIGHT"]])
    b = skeleton_features(_place(longer, yaw_rad=0.4), 30.0, cfg)
    bones = 3 * (len(cfg.posture_joints) + len(cfg.relation_pairs))
    angles = bones + 3 * len(cfg.direction_bones)
    span = slice(bones, angles + len(cfg.angle_joints))
    np.testing.assert_allclose(a[:, span], b[:, span], atol=1e-9)
    forearm = bones + 3 * cfg.direction_bones.index(("ELBOW_RIGHT", "WRIST_RIGHT"))
    assert a[0, forearm + 1] < -0.9                 # hanging down at rest (unit vector)
    knee = angles + [t[1] for t in cfg.angle_joints].index("KNEE_LEFT")
    assert a[0, knee] == pytest.approx(np.pi, abs=0.05)      # straight legs
    bent = raise_.copy()                        # forearm pointing to the sensor: 90 degrees
    bent[:, J["WRIST_RIGHT"]] = bent[:, J["ELBOW_RIGHT"]] + (0.0, 0.0, -0.25)
    c = skeleton_features(_place(bent, yaw_rad=-0.3), 30.0, cfg)
    elbow = angles + [t[1] for t in cfg.angle_joints].index("ELBOW_RIGHT")
    assert c[0, elbow] == pytest.approx(np.pi / 2, abs=0.1)
    assert c[0, forearm + 2] == pytest.approx(1.0, abs=0.02)  # forward = towards the sensor


def test_missing_joints_are_interpolated_and_bad_input_named():
    p = _place(_gesture("raise"))
    q = p.copy()
    q[10, J["HAND_RIGHT"]] = 0.0                 # the SDK's "not seen"
    q[11, J["HAND_RIGHT"]] = np.nan
    cfg = SkeletonFeatureConfig(smooth_frames=1)
    a, b = skeleton_features(p, 30.0, cfg), skeleton_features(q, 30.0, cfg)
    posture = slice(0, 3 * len(cfg.posture_joints))
    assert np.isfinite(b).all() and np.abs(a[:, posture] - b[:, posture]).max() < 0.02
    with pytest.raises(ValueError, match="clip.npz.*shape"):
        skeleton_features(p[:, :15], 30.0, source="clip.npz")
    with pytest.raises(ValueError, match="torso"):
        skeleton_features(np.ones((5, 20, 3)), 30.0)


def _write_dataset(root: Path, kinds, subjects, reps=3, seed=0, prefix="",
                   relabel: dict[str, dict[str, str]] | None = None,
                   left_handed: tuple[str, ...] = ()) -> Path:
    """A small dataset; ``relabel[subject]`` renames that subject's labels (same motions);
    ``left_handed`` subjects raise the left hand for "raise"."""
    rng = np.random.default_rng(seed)
    rows = []
    for si, subject in enumerate(subjects):
        for kind in kinds:
            for r in range(reps):
                motion = "raise_left" if kind == "raise" and subject in left_handed else kind
                p = _place(_gesture(motion, n=int(rng.integers(30, 45))), scale=rng.uniform(0.9, 1.1),
                           yaw_rad=rng.uniform(-0.3, 0.3), at=(rng.uniform(-0.3, 0.3), -0.9,
                                                              rng.uniform(2.2, 3.0)))
                p += rng.normal(0, 0.01, p.shape)
                name = (relabel or {}).get(subject, {}).get(kind, f"{prefix}{kind}")
                rec = Recording(skeleton_m=p.astype(np.float32),
                                tracking_state=np.full(p.shape[:2], 2, np.uint8), fps=30.0,
                                meta={"sign": name, "subject": subject, "repetition": r})
                file = f"sequences/{kind}_{subject}_{r}.npz"
                save_recording(root / file, rec)
                rows.append({"file": file, "sign": name, "subject": subject, "repetition": r})
    write_manifest(root, rows, generator={"name": "test"}, config={})
    return root


def _rec(p: np.ndarray, sign: str | None = None) -> Recording:
    return Recording(skeleton_m=p.astype(np.float32), fps=30.0, meta={"sign": sign} if sign else {},
                     tracking_state=np.full(p.shape[:2], 2, np.uint8))


@pytest.mark.parametrize("classifier", ["forest", "hmm"])
def test_recognizer_learns_whole_body_gestures(classifier):
    kinds = ("raise", "duck", "bow")
    train = [_rec(_place(_gesture(k, n=35 + i), yaw_rad=0.1 * i), k) for k in kinds
             for i in range(3)]
    est = SkeletonRecognizer(classifier, n_states=3, n_mix=1, n_iter=10).fit(train)
    assert list(est.classes_) == sorted(kinds)
    test = [_rec(_place(_gesture(k, n=38), scale=1.15, yaw_rad=-0.4)) for k in kinds]
    assert est.predict(test).tolist() == list(kinds)
    feats = est.transform(test)                    # precomputed features are accepted too
    np.testing.assert_array_equal(est.decision_function(feats), est.decision_function(test))


def test_loso_and_transfer_give_the_summary_keys(tmp_path):
    real = _write_dataset(tmp_path / "real", ("raise", "duck"), ("p01", "p02", "p03"))
    params = {"n_states": 3, "n_mix": 1, "n_iter": 10}
    out = evaluate_loso(real, held_out=["p01", "p03"], params=params, progress=False)
    assert out["accuracy"] == 1.0 and out["n_test"] == 12
    assert out["per_class"] == {"duck": 1.0, "raise": 1.0}
    assert set(out["per_fold"]) == {"subject=p01", "subject=p03"}
    assert np.trace(out["confusion"]) == 12
    synth = _write_dataset(tmp_path / "synth", ("raise", "duck", "bow"), ("s1", "s2"), seed=1,
                           prefix="x_")
    label_map = {"x_raise": "raise", "x_duck": "duck", "x_bow": "bow"}
    out = evaluate_transfer(synth, real, params=params, label_map=label_map)
    assert out["accuracy"] == 1.0 and out["n_test"] == 18 and out["classes"] == \
        ["bow", "duck", "raise"]
    with pytest.raises(ExperimentError, match="no class in common"):
        evaluate_transfer(synth, real, params=params)
    with pytest.raises(ExperimentError, match="'raise' is not among the training classes"):
        evaluate_transfer(synth, real, params=params, label_map={"x_duck": "duck"})
    out = evaluate_transfer(synth, real, params=params, label_map={"x_duck": "duck"},
                            shared_only=True)
    assert out["n_test"] == 9 and out["settings"]["left_out_classes"] == {"raise": 9}
    with pytest.raises(ExperimentError, match="no subject 'p09'"):
        evaluate_loso(real, held_out=["p09"], params=params)


def test_cli_evaluate_skeleton_and_test_on(tmp_path, capsys):
    real = _write_dataset(tmp_path / "real", ("raise", "duck"), ("p01", "p02"), reps=2)
    other = _write_dataset(tmp_path / "other", ("bow",), ("s1",), reps=2)
    js = tmp_path / "loso.json"
    assert main(["evaluate", str(real), "--features", "skeleton", "--json", str(js),
                 "--classifier", "forest", "--plots", str(tmp_path / "plots")]) == 0
    doc = json.loads(js.read_text())
    assert {"accuracy", "per_class", "n_test", "confusion"} <= set(doc) and doc["n_test"] == 8
    png = tmp_path / "plots" / "confusion_skeleton_loso.png"
    assert doc["plots"] == [str(png)] and png.read_bytes()[:4] == b"\x89PNG"
    out = capsys.readouterr().out
    assert "confusion" in out and "per subject: p01 " in out
    assert main(["evaluate", str(other), "--test-on", str(real), "--json",
                 str(tmp_path / "x.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no class in common" in err[0] and str(real) in err[0]
    assert not (tmp_path / "x.json").exists()


def test_cli_reproduce_msrc12_refuses_a_folder_that_is_no_dataset(tmp_path, capsys):
    assert main(["reproduce", "--msrc12", str(tmp_path), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("jsl: error: ") and "no manifest" in err and str(tmp_path) in err
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("classifier", ["forest", "hmm"])
def test_a_saved_skeleton_model_scores_as_the_fitted_one(tmp_path, classifier):
    kinds = ("raise", "duck", "bow")
    train = [_rec(_place(_gesture(k, n=35 + i), yaw_rad=0.1 * i), k) for k in kinds
             for i in range(3)]
    est = SkeletonRecognizer(classifier, n_trees=20, n_states=3, n_mix=1, n_iter=5).fit(train)
    path = save_model(tmp_path / "m.npz", est, extra={"note": "test"})
    with np.load(path, allow_pickle=False) as npz:         # arrays and JSON only
        assert all(npz[k].dtype != object for k in npz.files)
    back = load_model(path)
    assert isinstance(back, SkeletonRecognizer) and back.get_params() == est.get_params()
    test = [_rec(_place(_gesture(k, n=38), scale=1.15, yaw_rad=-0.4)) for k in kinds]
    np.testing.assert_allclose(back.decision_function(test), est.decision_function(test),
                               atol=1e-9)
    assert back.predict(test).tolist() == list(kinds)


def test_a_spoiled_skeleton_model_file_is_refused_in_one_line(tmp_path):
    train = [_rec(_place(_gesture(k, n=35 + i)), k) for k in ("raise", "duck") for i in range(2)]
    path = save_model(tmp_path / "m.npz", SkeletonRecognizer(n_trees=5).fit(train))
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    spoilt = {"forest.threshold": np.full_like(arrays["forest.threshold"], np.nan),
              "forest.value": arrays["forest.value"][:, :1],
              "forest.feature": arrays["forest.feature"] + 10 ** 6}
    for key, value in spoilt.items():
        bad = tmp_path / f"bad_{key}.npz"
        np.savez(bad, **{**arrays, key: value})
        with pytest.raises(ModelFileError) as info:
            load_model(bad)
        msg = str(info.value)
        assert msg.startswith(str(bad)) and "\n" not in msg and "forest" in msg
    del arrays["forest.offsets"]
    np.savez(tmp_path / "short.npz", **arrays)
    with pytest.raises(ModelFileError, match="short.npz"):
        load_model(tmp_path / "short.npz")


def test_cli_train_and_recognize_a_skeleton_model(tmp_path, capsys):
    data = _write_dataset(tmp_path / "real", ("raise", "duck", "bow"), ("p01", "p02"), reps=2)
    model = tmp_path / "skeleton.npz"
    assert main(["train", str(data), "--features", "skeleton", "--out", str(model)]) == 0
    assert read_model_header(model)["estimator"] == "SkeletonRecognizer"
    capsys.readouterr()
    seq = sorted((data / "sequences").glob("bow_p02_*.npz"))[0]
    assert main(["recognize", str(model), str(seq), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["sign"] == "bow" and set(doc["scores"]) == {"raise", "duck", "bow"}
    assert main(["recognize", str(model), str(seq), "--stream"]) == 2
    assert "isolated gestures only" in capsys.readouterr().err


def test_within_person_smoothing_pulls_an_outlier_to_its_neighbours():
    a = [[0.6, 0.3, 0.1], [0.62, 0.28, 0.1], [0.58, 0.3, 0.12], [0.6, 0.32, 0.08]]
    b = [[0.05, 0.15, 0.8], [0.1, 0.1, 0.8], [0.05, 0.2, 0.75], [0.08, 0.12, 0.8]]
    odd = [0.4, 0.45, 0.15]                      # alone: class 1; its neighbours: class 0
    p = np.array([*a, odd, *b])
    f = smooth_within_person(p)
    assert p.argmax(1).tolist() == [0] * 4 + [1] + [2] * 4
    assert f.argmax(1).tolist() == [0] * 5 + [2] * 4
    np.testing.assert_allclose(f.sum(axis=1), 1.0)
    perm = np.random.default_rng(0).permutation(len(p))          # order does not matter
    np.testing.assert_allclose(smooth_within_person(p[perm]), f[perm], atol=1e-12)
    for same in (smooth_within_person(p, n_neighbours=0), smooth_within_person(p[:1]),
                 smooth_within_person(p, self_weight=1.0)):
        np.testing.assert_allclose(same, p[:len(same)])
    with pytest.raises(ValueError, match="self_weight"):
        smooth_within_person(p, self_weight=0.0)


def test_loso_predictions_do_not_read_the_held_out_labels(tmp_path):
    """The held-out person is recognized jointly (transductive) but without their labels:
    swapping that person's labels swaps the rows of the confusion matrix, nothing else."""
    kinds, people = ("raise", "duck", "bow"), ("p01", "p02", "p03")
    params = {"n_trees": 20}
    a = evaluate_loso(_write_dataset(tmp_path / "a", kinds, people), held_out=["p01"],
                      params=params, progress=False)
    swap = {"p01": {"raise": "duck", "duck": "raise"}}
    b = evaluate_loso(_write_dataset(tmp_path / "b", kinds, people, relabel=swap),
                      held_out=["p01"], params=params, progress=False)
    assert a["classes"] == b["classes"] == ["bow", "duck", "raise"]
    np.testing.assert_array_equal(np.asarray(b["confusion"]), np.asarray(a["confusion"])[[0, 2, 1]])
    assert a["accuracy"] == 1.0 and b["accuracy"] == pytest.approx(1 / 3)
    assert a["settings"]["accuracy_instances_alone"] == 1.0
    assert a["settings"]["per_subject_instances_alone"] == {"p01": 1.0}


def test_a_left_handed_instance_is_read_in_its_mirror_image():
    right, left = _gesture("raise"), _gesture("raise_left")
    np.testing.assert_allclose(mirror_skeleton(left), right, atol=1e-12)   # STAND is symmetric
    np.testing.assert_allclose(mirror_skeleton(mirror_skeleton(left)), left)
    # facing away from the sensor's axis, elsewhere: the same features as the right-handed one
    placed = _place(left, scale=1.1, yaw_rad=0.6, at=(0.3, -1.0, 2.8))
    np.testing.assert_allclose(skeleton_features(mirror_skeleton(placed), 30.0),
                               skeleton_features(_place(right), 30.0), atol=1e-9)
    assert hand_speed_log_ratio(placed) > 3.0 > -3.0 > hand_speed_log_ratio(_place(right))
    for p, flips in ((placed, True), (_place(right), False), (_place(_gesture("bow")), False)):
        q, flipped = canonical_skeleton(p, 1.5)
        assert flipped is flips and (q is p) is not flips
    assert canonical_skeleton(placed, None)[1] is False
    kinds = ("raise", "duck", "bow")
    train = [_rec(_place(_gesture(k, n=35 + i), yaw_rad=0.1 * i), k) for k in kinds
             for i in range(3)]
    est = SkeletonRecognizer(n_trees=20, mirror_log_ratio=1.5).fit(train)
    assert est.predict([_rec(placed)]).tolist() == ["raise"]
    np.testing.assert_allclose(est.transform([_rec(placed)], canonical=True)[0],
                               est.transform([_rec(_place(right))])[0], atol=1e-5)
    # fit reads the instances as given: a left-handed training instance stays left-handed
    np.testing.assert_allclose(est.transform([_rec(placed)])[0],
                               skeleton_features(placed, 30.0, est.feature_config()), atol=1e-5)


def test_loso_mirrors_the_left_handed_held_out_person_only(tmp_path):
    data = _write_dataset(tmp_path / "d", ("raise", "duck", "bow"), ("p01", "p02", "p03"),
                          left_handed=("p01",))
    out = evaluate_loso(data, params={"n_trees": 20, "mirror_log_ratio": 1.5}, progress=False)
    assert out["settings"]["mirrored_instances"] == {"p01": 3, "p02": 0, "p03": 0}
    assert out["per_subject"]["p01"] == 1.0
    off = evaluate_loso(data, params={"n_trees": 20}, held_out=["p01"], progress=False)
    assert off["settings"]["mirrored_instances"] == {"p01": 0}


def test_a_skeleton_model_file_without_the_handedness_setting_loads_with_it_off(tmp_path):
    train = [_rec(_place(_gesture(k, n=35 + i)), k) for k in ("raise", "duck") for i in range(2)]
    path = save_model(tmp_path / "m.npz",
                      SkeletonRecognizer(n_trees=5, mirror_log_ratio=1.5).fit(train))
    assert load_model(path).mirror_log_ratio == 1.5
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(str(arrays["header"]))

    def write(name, **params):
        doc = json.loads(json.dumps(header))
        for key, value in params.items():
            if value is None:
                del doc["params"][key]
            else:
                doc["params"][key] = value
        np.savez(tmp_path / f"{name}.npz", **{**arrays, "header": np.array(json.dumps(doc))})
        return tmp_path / f"{name}.npz"

    old = load_model(write("old", mirror_log_ratio=None, max_features=None))
    assert old.mirror_log_ratio is None and old.max_features == "sqrt"   # as it was fitted
    for name, bad in (("ratio", {"mirror_log_ratio": "high"}), ("share", {"max_features": 2.0})):
        with pytest.raises(ModelFileError, match=f"{name}.npz.*{next(iter(bad))}"):
            load_model(write(name, **bad))


def test_the_forest_draws_a_tenth_of_the_pooled_values_per_split():
    train = [_rec(_place(_gesture(k, n=35 + i)), k) for k in ("raise", "duck") for i in range(2)]
    est = SkeletonRecognizer(n_trees=5).fit(train)
    assert est.classifier_.max_features == 0.1
    assert est.classifier_.estimators_[0].max_features_ == int(0.1 * 9 * 103)
