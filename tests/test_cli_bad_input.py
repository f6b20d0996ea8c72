"""Hostile and clumsy command lines: option values refused while parsing, with the option
and the value named; untrusted model files refused by the commands that read them."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from jsl.cli import build_parser, main
from jsl.core.recording import JOINTS, Recording, save_recording
from jsl.recognizer.model_io import load_model, save_model

MODEL_FIXTURE = Path(__file__).parent / "fixtures" / "models" / "v2_arm.npz"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("argv,option,value", [
    (["preview", "meet", "--distance", "0"], "--distance", "0"),
    (["preview", "meet", "--distance", "10000"], "--distance", "10000"),
    (["preview", "meet", "--distance", "-2000"], "--distance", "-2000"),
    (["preview", "meet", "--distance", "nan"], "--distance", "'nan'"),
    (["preview", "meet", "--rep", "1000000000"], "--rep", "1000000000"),
    (["generate", "--distances", ","], "--distances", "','"),
    (["generate", "--distances", "2000,inf"], "--distances", "'inf'"),
    (["generate", "--distances", "2000,9000"], "--distances", "9000"),
    (["generate", "--signs", ","], "--signs", "','"),
    (["generate", "--noise-scale", "nan"], "--noise-scale", "nan"),
    (["generate", "--skeleton-noise", "-1"], "--skeleton-noise", "-1"),
    (["generate", "--p-oov", "nan"], "--p-oov", "'nan'"),
    (["recognize", "m", "s", "--margin", "nan"], "--margin", "'nan'"),
    (["recognize", "m", "s", "--split-penalty=-1"], "--split-penalty", "'-1'"),
    (["evaluate-stream", "m", "d", "--margin=-inf"], "--margin", "'-inf'"),
    (["import", "x", "--format", "text", "--fps", "0"], "--fps", "'0'"),
    (["train", "d", "--distance", "nan"], "--distance", "'nan'"),
    (["evaluate", "d", "--distance", "-5"], "--distance", "'-5'"),
    (["evaluate", "d", "--folds", ","], "--folds", "','"),
    (["evaluate", "d", "--farther", "0.8"], "--farther", "'0.8'"),
    (["evaluate", "d", "--farther", "1.25,nan"], "--farther", "'nan'"),
    (["evaluate", "d", "--farther", ","], "--farther", "','"),
    (["train", "d", "--farther", "1.5,x"], "--farther", "'x'"),
    (["ablate", "skeleton-noise", "--train-distance", "0"], "--train-distance", "0"),
    (["ablate", "skeleton-noise", "--seeds", ","], "--seeds", "','"),
])
def test_bad_option_values_name_the_option_and_the_value(tmp_path, capsys, argv, option,
                                                         value):
    """Values that are no number (NaN, infinite, empty lists) are refused while parsing,
    numbers out of range by the command, before any work; both name option and value."""
    out = [] if argv[0] in ("recognize", "evaluate-stream", "evaluate") else \
        ["--out", str(tmp_path / ("x.gif" if argv[0] == "preview" else "x"))]
    try:
        code = main([*argv, *out])
    except SystemExit as stop:
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert option in err and value in err, err
    assert list(tmp_path.iterdir()) == []


def test_preview_and_generate_share_one_range_check(tmp_path, capsys):
    from jsl.sim.dataset import GenerationError, check_distance_mm
    with pytest.raises(GenerationError) as one:
        check_distance_mm(10000.0)
    for argv in (["preview", "meet", "--distance", "10000", "--out", str(tmp_path / "x.gif")],
                 ["generate", "--distances", "10000", "--out", str(tmp_path / "x")]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.endswith(str(one.value)) and "\n" not in err


#: Float options whose command refuses NaN itself, before any work, with a one-line error
#: naming the option (the dataset settings' own check; see the parametrised test above).
REFUSED_BY_THE_COMMAND = {"noise_scale", "skeleton_noise"}


def test_no_number_option_accepts_nan():
    """Plain ``type=float`` takes "nan" and "inf"; every other option whose values are
    numbers has a checking type that refuses them."""
    def numbers(value) -> bool:
        items = value if isinstance(value, list) else [value]
        return all(isinstance(v, (int, float)) for v in items)

    checked = 0
    for name, sub in _subparsers(build_parser()).items():
        for a in sub._actions:
            if a.dest in REFUSED_BY_THE_COMMAND:
                continue
            assert a.type is not float, f"jsl {name} {a.option_strings}: plain float"
            if not callable(a.type) or a.type in (str, int):
                continue
            try:
                if not numbers(a.type("2000")):
                    continue
            except argparse.ArgumentTypeError:
                pass
            for bad in ("nan", "inf", "2000,nan"):
                with pytest.raises(argparse.ArgumentTypeError):
                    a.type(bad)
            checked += 1
    assert checked >= 15


# ------------------------------------------------------------------ model files

def _recording(path: Path, n: int = 20) -> Path:
    rng = np.random.default_rng(3)
    sk = (rng.normal(0, 0.2, (n, len(JOINTS), 3)) + [0, 0, 2.0]).astype(np.float32)
    save_recording(path, Recording(skeleton_m=sk, tracking_state=np.full((n, len(JOINTS)), 2,
                                                                          np.uint8),
                                   fps=30.0, meta={"sign": "circle_disc"}))
    return path


def _model_with(tmp_path: Path, name: str, **members) -> Path:
    good = save_model(tmp_path / "good.npz", load_model(MODEL_FIXTURE))
    with np.load(good, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    for key, change in members.items():
        arrays[key] = change(arrays[key].copy())
    np.savez(tmp_path / name, **arrays)
    return tmp_path / name


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_recognize_names_no_sign_from_all_minus_inf_scores(tmp_path, capsys):
    """Means of 1e300 pass every check (finite) but give every sign a log-likelihood of
    -inf: no label is printed."""
    seq = _recording(tmp_path / "seq.npz")
    assert main(["recognize", str(MODEL_FIXTURE), str(seq)]) == 0
    assert capsys.readouterr().out.split()[0] in ("circle_disc", "updown_bar")
    narrow = _model_with(tmp_path, "narrow.npz",
                         **{f"hmm.{c}.means": (lambda a: a * 0 + 1e300) for c in (0, 1)})
    assert main(["recognize", str(narrow), str(seq)]) == 2
    out = capsys.readouterr()
    assert out.out == "" and "no sign's model gives the recording a finite likelihood" in out.err
    assert main(["recognize", str(narrow), str(seq), "--json"]) == 2
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("n_frames", [1, 5])
def test_recognize_names_no_sign_for_a_clip_of_a_few_frames(tmp_path, capsys, n_frames):
    """One frame (or 5, 0.17 s) is a glitch or a cut, never a sign: no label, one line."""
    seq = _recording(tmp_path / "short.npz", n=n_frames)
    assert main(["recognize", str(MODEL_FIXTURE), str(seq)]) == 2
    out = capsys.readouterr()
    assert out.out == "" and f"{seq}: {n_frames} frame(s)" in out.err
    assert "too short to be a sign" in out.err and len(out.err.strip().splitlines()) == 1
    seq = _recording(tmp_path / "ok.npz", n=6)
    assert main(["recognize", str(MODEL_FIXTURE), str(seq)]) == 0


@pytest.mark.parametrize("command", ["recognize", "evaluate-stream"])
def test_commands_refuse_a_model_with_nan_means(tmp_path, capsys, command):
    bad = _model_with(tmp_path, "nan.npz", **{"hmm.0.means": lambda a: a * np.nan})
    seq = _recording(tmp_path / "seq.npz")
    assert main([command, str(bad), str(seq if command == "recognize" else tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"jsl: error: {bad}: array hmm.0.means has non-finite") and \
        "\n" not in err


def test_a_crafted_header_is_refused_before_any_work(tmp_path, capsys):
    good = save_model(tmp_path / "good.npz", load_model(MODEL_FIXTURE))
    with np.load(good, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    header = json.loads(str(arrays["header"][()]))
    header["params"]["features"]["out_size"] = 200000
    np.savez(tmp_path / "huge.npz", **{**arrays, "header": np.asarray(json.dumps(header))})
    seq = _recording(tmp_path / "seq.npz")
    assert main(["recognize", str(tmp_path / "huge.npz"), str(seq)]) == 2
    assert "params.features.out_size must be a whole number in 2-512, got 200000" in \
        capsys.readouterr().err
