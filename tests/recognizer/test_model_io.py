"""Pickle-free model files (jsl.recognizer.model_io)."""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from jsl_synth import make_recording
from jsl.recognizer import HmmSignClassifier, SignRecognizer, load_model, save_model
from jsl.recognizer.config import HmmConfig
from jsl.recognizer.model_io import ModelFileError, convert_flat_params, read_model_header

FAST = HmmConfig(n_mix=2, n_restarts=1, n_iter=20)
FIXTURES = Path(__file__).parent.parent / "fixtures" / "models"


def paper(**params):
    return SignRecognizer.preset("paper", hmm=FAST, **params)


@pytest.fixture(scope="module")
def recordings():
    train = [make_recording(k, 12, seed=s, hand_shape=h)
             for k, h in (("circle", "disc"), ("updown", "bar")) for s in range(3)]
    test = [make_recording("circle", 12, seed=90), make_recording("updown", 12, seed=91,
                                                                  hand_shape="bar")]
    return train, test


@pytest.mark.parametrize("method, arm_weight", [("proposed", None), ("conventional", None),
                                                ("proposed", 0.5)])
def test_round_trip_identical_decisions(tmp_path, recordings, method, arm_weight):
    train, test = recordings
    preset = "paper" if method == "proposed" else "conventional"
    rec = SignRecognizer.preset(preset, arm_weight=arm_weight, hmm=FAST).fit(train)
    assert (rec.hand_classifier_ is None) == (arm_weight is None)
    path = save_model(tmp_path / "model.npz", rec, manifest_hash="abc123",
                      extra={"fold": 2, "seed": np.int64(5)})
    loaded = load_model(path)
    assert isinstance(loaded, SignRecognizer)
    assert loaded.get_params() == rec.get_params()
    np.testing.assert_array_equal(loaded.classes_, rec.classes_)
    np.testing.assert_array_equal(loaded.decision_function(test), rec.decision_function(test))
    np.testing.assert_array_equal(loaded.predict(train), rec.predict(train))
    h = loaded.model_header_
    assert h["manifest_hash"] == "abc123" and h["extra"] == {"fold": 2, "seed": 5}
    assert set(h["versions"]) >= {"numpy", "scikit-learn", "hmmlearn"}
    assert h["params"]["features"]["method"] == method and h["classes"] == list(rec.classes_)


@pytest.mark.parametrize("reduction, descriptor", [("lda", "hog"), ("pca-lda", "hog"),
                                                   ("pca-lda", "hog-box")])
def test_round_trip_with_hog_and_lda(tmp_path, recordings, reduction, descriptor):
    """The oriented-gradient descriptors and the discriminant reductions save and load like
    the paper's: the same decisions, the reduction's method kept."""
    train, test = recordings
    feats = replace(SignRecognizer.preset("paper").features, descriptor=descriptor)
    rec = paper(features=feats, reduction=reduction, n_pca=3).fit(train)
    assert rec.pca_.method == reduction and rec.pca_.pcas_[0].n_components_ == 1  # 2 signs
    loaded = load_model(save_model(tmp_path / "model.npz", rec))
    assert loaded.get_params() == rec.get_params() and loaded.pca_.method == reduction
    np.testing.assert_array_equal(loaded.decision_function(test), rec.decision_function(test))


def test_file_needs_no_pickle(tmp_path, recordings):
    train, _ = recordings
    path = save_model(tmp_path / "m.npz", paper(subset="arm").fit(train))
    with np.load(path, allow_pickle=False) as npz:
        assert "header" in npz.files and "hmm.0.transmat" in npz.files
        header = json.loads(str(npz["header"][()]))
    assert header["format"] == "jsl-sign-recognizer" and header["format_version"] == 3
    assert header["hand_classifier"] is None and not any(k.startswith("hand.") for k in npz.files)
    assert read_model_header(path)["estimator"] == "SignRecognizer"


def test_bare_classifier_round_trip(tmp_path):
    rs = np.random.RandomState(0)     # fixed seed: toy sequences
    seqs = [rs.normal(i % 2, 0.3, (10, 2)) for i in range(8)]
    y = np.array([i % 2 for i in range(8)])             # integer labels
    clf = HmmSignClassifier(n_mix=1, n_restarts=1).fit(seqs, y)
    loaded = load_model(save_model(tmp_path / "clf.npz", clf))
    assert isinstance(loaded, HmmSignClassifier)
    np.testing.assert_array_equal(loaded.classes_, clf.classes_)
    assert loaded.classes_.dtype.kind == "i"
    np.testing.assert_array_equal(loaded.decision_function(seqs), clf.decision_function(seqs))


def test_truncated_file_raises_naming_the_file(tmp_path, recordings):
    train, _ = recordings
    path = save_model(tmp_path / "good.npz", paper(subset="arm").fit(train))
    data = path.read_bytes()
    for cut in (10, len(data) // 2, len(data) - 30):
        bad = tmp_path / f"cut{cut}.npz"
        bad.write_bytes(data[:cut])
        with pytest.raises(ModelFileError) as info:
            load_model(bad)
        msg = str(info.value)
        assert str(bad) in msg and "\n" not in msg
        assert isinstance(info.value, ValueError)


def test_foreign_files_raise(tmp_path):
    other = tmp_path / "other.npz"
    np.savez(other, x=np.arange(3))
    with pytest.raises(ModelFileError, match="no header"):
        load_model(other)
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, header=np.asarray(json.dumps({"format": "something-else"})))
    with pytest.raises(ModelFileError, match="not a jsl-sign-recognizer"):
        load_model(wrong)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ModelFileError, match="text.npz"):
        load_model(text)
    with pytest.raises(ModelFileError, match="no such model file"):
        load_model(tmp_path / "missing.npz")


def test_newer_format_and_inconsistent_arrays_raise(tmp_path, recordings):
    train, _ = recordings
    path = save_model(tmp_path / "m.npz", paper(subset="arm").fit(train))
    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(str(arrays["header"][()]))
    newer = dict(arrays, header=np.asarray(json.dumps({**header, "format_version": 99})))
    np.savez(tmp_path / "newer.npz", **newer)
    with pytest.raises(ModelFileError, match="newer"):
        load_model(tmp_path / "newer.npz")
    broken = dict(arrays)
    broken["hmm.0.means"] = broken["hmm.0.means"][:, :, :3]
    np.savez(tmp_path / "broken.npz", **broken)
    with pytest.raises(ModelFileError, match="broken.npz"):
        load_model(tmp_path / "broken.npz")
    missing = {k: v for k, v in arrays.items() if k != "hmm.1.covars"}
    np.savez(tmp_path / "missing.npz", **missing)
    with pytest.raises(ModelFileError, match="missing.npz"):
        load_model(tmp_path / "missing.npz")


def test_unfitted_or_wrong_object(tmp_path):
    with pytest.raises(ValueError, match="not fitted"):
        save_model(tmp_path / "x.npz", SignRecognizer())
    with pytest.raises(TypeError):
        save_model(tmp_path / "x.npz", object())
    assert not list(tmp_path.iterdir())          # nothing half-written left behind


def test_zip_member_corruption(tmp_path, recordings):
    train, _ = recordings
    path = save_model(tmp_path / "m.npz", paper(subset="arm").fit(train))
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as zf:
        info = zf.getinfo("hmm.0.means.npy")
    start = info.header_offset + 30 + len(info.filename) + 80
    data[start:start + 16] = b"\xff" * 16            # garbage inside one array
    bad = tmp_path / "flipped.npz"
    bad.write_bytes(bytes(data))
    try:
        load_model(bad)           # uncompressed .npz: flipped bytes may still parse
    except ModelFileError as exc:
        assert "flipped.npz" in str(exc)


def test_version_2_files_load_with_their_settings(tmp_path):
    """A model written by the format-2 writer (43 flat parameters) loads with the same
    settings as configs and scores as it was saved to (the file stores its test scores)."""
    path = FIXTURES / "v2_arm.npz"
    assert read_model_header(path)["format_version"] == 2
    model = load_model(path)
    assert model.subset == "arm" and model.arm_weight == 0.35
    assert model.features.arm_variant == "atan2" and model.features.smooth_frames == 5
    assert model.hmm.n_states == 2 and model.hmm.n_restarts == 1
    expect = read_model_header(path)["extra"]
    x = [np.asarray(s, np.float64) for s in expect["sequences"]]
    np.testing.assert_allclose(model.score_sequences(x), expect["scores"], rtol=1e-12)
    again = load_model(save_model(tmp_path / "v3.npz", model))
    assert again.get_params() == model.get_params()
    assert again.model_header_["format_version"] == 3


def test_flat_conventional_params_get_the_features_they_really_used():
    new = convert_flat_params({"method": "conventional", "features": "both",
                               "hand_position": True, "smooth_frames": 5,
                               "descriptor_size": 32})
    assert new["features"]["hand_position"] is False and new["features"]["smooth_frames"] == 1
    assert new["features"]["out_size"] == 32 and new["subset"] == "both"


# ------------------------------------------------------------------ untrusted files

@pytest.fixture(scope="module")
def good_arrays(tmp_path_factory) -> dict:
    """Every member of a valid version 3 file (the v2 fixture written again: no fitting)."""
    path = save_model(tmp_path_factory.mktemp("good") / "m.npz", load_model(FIXTURES / "v2_arm.npz"))
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _edited(tmp_path: Path, arrays: dict, header: dict | None = None, **members) -> Path:
    """A copy of ``arrays`` with header entries and members replaced (dotted member names
    as ``hmm_0_means`` keyword arguments)."""
    out = dict(arrays)
    if header is not None:
        h = json.loads(str(out["header"][()]))
        for key, value in header.items():
            node = h
            *parents, last = key.split(".")
            for p in parents:
                node = node[p]
            node[last] = value
        out["header"] = np.asarray(json.dumps(h))
    out.update({k.replace("_", "."): v for k, v in members.items()})
    path = tmp_path / "bad.npz"
    np.savez(path, **out)
    return path


def _refused(path: Path, *fragments: str) -> str:
    with pytest.raises(ModelFileError) as err:
        load_model(path)
    msg = str(err.value)
    assert msg.startswith(str(path)) and "\n" not in msg, msg
    for f in fragments:
        assert f in msg, msg
    return msg


def test_a_valid_file_passes_every_check(tmp_path, good_arrays):
    model = load_model(_edited(tmp_path, good_arrays))
    assert model.model_header_["format_version"] == 3 and model.n_arm_features_ == 28
    assert model.farther_factors == ()          # written before the copies: none
    edited = load_model(_edited(tmp_path, good_arrays, {"params.farther_factors": [1.25, 2]}))
    assert edited.farther_factors == (1.25, 2.0)


@pytest.mark.parametrize("version", [None, "3", 2.5, True, [3], 0])
def test_header_format_version_must_be_a_whole_number(tmp_path, good_arrays, version):
    path = _edited(tmp_path, good_arrays, {"format_version": version})
    _refused(path, "format_version must be a whole number in 1-3")
    with pytest.raises(ModelFileError, match="format_version"):
        read_model_header(path)


@pytest.mark.parametrize("edit,fragments", [
    ({"params.features.hand_position": False}, ("n_arm_features is 28", "give 16")),
    ({"params.subset": "both", "params.arm_weight": None}, ("n_features is 28", "give 44")),
    ({"params.subset": "both"}, ("hand_classifier must be an object",)),
    ({"params.features.method": "conventional", "params.features.arm_variant": "paper",
      "params.features.hand_position": False, "params.features.smooth_frames": 1},
     ("n_arm_features is 28", "give 8")),
    ({"n_features": 30, "n_arm_features": 30}, ("n_arm_features is 30",)),
    ({"n_features": 30}, ("n_features is 30", "give 28")),
])
def test_params_features_must_match_the_stored_streams(tmp_path, good_arrays, edit, fragments):
    _refused(_edited(tmp_path, good_arrays, edit), *fragments)


@pytest.mark.parametrize("edit,fragments", [
    ({"params.features.out_size": 200000}, ("params.features.out_size", "2-512", "200000")),
    ({"params.features.n_blocks": 10 ** 6}, ("params.features.n_blocks",)),
    ({"params.features.bin_mm": 1e-12}, ("params.features.bin_mm",)),
    ({"params.features.hand_size_mm": float("nan")}, ("params.features.hand_size_mm",)),
    ({"params.features.smooth_frames": "5"}, ("params.features.smooth_frames",)),
    ({"params.features.arm_variant": ["atan2"]}, ("params.features.arm_variant",)),
    ({"params.features.warp": 1}, ("params.features has unknown setting 'warp'",)),
    ({"params.hmm.n_mix": 10 ** 9}, ("params.hmm.n_mix",)),
    ({"params.n_pca": -1}, ("params.n_pca",)),
    ({"params.arm_weight": float("nan")}, ("params.arm_weight must be a finite number",)),
    ({"params.arm_weight": float("inf")}, ("params.arm_weight",)),
    ({"params.arm_covar_scale": 0}, ("params.arm_covar_scale must be a positive",)),
    ({"params.farther_factors": [1.25, 0.8]},
     ("params.farther_factors[1] must be a finite number in 1-inf", "0.8")),
    ({"params.farther_factors": ["1.5"]}, ("params.farther_factors[0]",)),
    ({"params.farther_factors": 1.5}, ("params.farther_factors must be a list",)),
    ({"params": [1, 2]}, ("params must be an object",)),
    ({"n_states": [2, 2, 2]}, ("n_states must list one state count per class (2)",)),
    ({"n_states": [2, 10 ** 9]}, ("n_states must be a whole number in 1-100",)),
    ({"classifier_params.n_mix": "1"}, ("classifier_params.n_mix",)),
    ({"classifier_params.covar_scale": [1.0]}, ("classifier_params.covar_scale has 1 values",)),
    ({"classifier_params.covar_scale": float("nan")}, ("classifier_params.covar_scale",)),
    ({"classes": ["a", "a"]}, ("classes are not unique",)),
    ({"classes": ["a", 3]}, ("classes of kind 'U' must be str labels",)),
    ({"classes": []}, ("classes must be a list",)),
    ({"classes_kind": "O"}, ("classes_kind must be one of",)),
    ({"estimator": "os.system"}, ("estimator must be one of",)),
    ({"standardized": "yes"}, ("standardized must be true or false",)),
])
def test_header_types_and_sizes_are_checked(tmp_path, good_arrays, edit, fragments):
    _refused(_edited(tmp_path, good_arrays, edit), *fragments)


def test_version_2_descriptor_size_is_bounded(tmp_path):
    """The issue's case: a flat (version 2) ``descriptor_size`` of 200000 would make OpenCV
    allocate a 200000² patch per hand and frame."""
    with np.load(FIXTURES / "v2_arm.npz", allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    _refused(_edited(tmp_path, arrays, {"params.descriptor_size": 200000}),
             "params.features.out_size", "200000")


def _with(arrays: dict, key: str, change) -> np.ndarray:
    a = arrays[key].copy()
    change(a)
    return a


@pytest.mark.parametrize("key,change,fragment", [
    ("hmm.0.means", lambda a: a.__setitem__((0, 0, 0), np.nan), "has non-finite values"),
    ("hmm.1.means", lambda a: a.__setitem__((0, 0, 0), np.inf), "has non-finite values"),
    ("hmm.0.covars", lambda a: a.__setitem__(Ellipsis, 0.0), "must be positive"),
    ("hmm.0.covars", lambda a: a.__setitem__((0, 0, 1), -1.0), "must be positive"),
    ("hmm.0.weights", lambda a: a.__setitem__(Ellipsis, 0.5), "probabilities summing to 1"),
    ("hmm.0.weights", lambda a: a.__setitem__(Ellipsis, np.nan), "non-finite"),
    ("hmm.1.transmat", lambda a: a.__setitem__((0, 0), 0.2), "probabilities summing to 1"),
    ("hmm.0.startprob", lambda a: a.__setitem__(Ellipsis, [2.0, -1.0]), "probabilities"),
    ("scaler.scale", lambda a: a.__setitem__(0, 0.0), "must be positive"),
    ("scaler.mean", lambda a: a.__setitem__(3, np.nan), "non-finite"),
    ("scaler.var", lambda a: a.__setitem__(3, -1.0), "must not be negative"),
])
def test_arrays_are_finite_positive_and_stochastic(tmp_path, good_arrays, key, change, fragment):
    path = _edited(tmp_path, good_arrays, **{key.replace(".", "_"): _with(good_arrays, key,
                                                                        change)})
    _refused(path, f"array {key}", fragment)


@pytest.mark.parametrize("key,value,fragment", [
    ("hmm.0.means", np.zeros((2, 1, 27)), "has shape (2, 1, 27), expected (2, 1, 28)"),
    ("hmm.0.covars", np.asarray("wide"), "must hold numbers"),
    ("hmm.0.transmat", np.zeros((2, 2), complex), "must hold numbers"),
])
def test_array_shapes_and_types_are_checked(tmp_path, good_arrays, key, value, fragment):
    _refused(_edited(tmp_path, good_arrays, **{key.replace(".", "_"): value}), key, fragment)


def test_declared_array_size_is_checked_before_reading(tmp_path, good_arrays):
    """A member whose .npy header claims 10^12 values (8 TB) in 64 bytes is refused from
    its header, before numpy allocates it."""
    path = tmp_path / "forged.npz"
    np.savez(path, **{k: v for k, v in good_arrays.items() if k != "hmm.0.means"})
    head = io.BytesIO()
    np.lib.format.write_array_header_1_0(head, {"descr": "<f8", "fortran_order": False,
                                                "shape": (10 ** 6, 10 ** 6)})
    with zipfile.ZipFile(path, "a") as zf:
        zf.writestr("hmm.0.means.npy", head.getvalue() + b"\0" * 64)
    _refused(path, "array hmm.0.means", "more than the file holds")


def test_total_array_size_is_bounded(tmp_path, good_arrays, monkeypatch):
    from jsl.recognizer import model_io
    monkeypatch.setattr(model_io, "MAX_ARRAY_BYTES", 1000)
    _refused(_edited(tmp_path, good_arrays), "bytes, more than a model file may (1000)")


def test_a_header_that_is_not_text_is_refused(tmp_path, good_arrays):
    _refused(_edited(tmp_path, {**good_arrays, "header": np.zeros(3)}), "header is not text")
