"""The `jsl` command line's own parsing (the subcommands are tested where they live)."""

import argparse

import pytest

from jsl.cli import build_parser


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_worker_defaults_mean_at_least_one_process():
    """A ``--workers`` default goes through the same conversion as a typed value
    ("0 = all cores"): an int default would skip it and reach the pool as 0."""
    assert build_parser().parse_args(["reproduce"]).workers >= 1
    for name, sub in _subparsers(build_parser()).items():
        for action in sub._actions:
            if action.dest == "workers":
                assert isinstance(action.default, str) or action.default >= 1, name


def test_every_option_has_help_and_the_version_prints(capsys):
    from jsl import __version__
    for name, sub in _subparsers(build_parser()).items():
        for action in sub._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"jsl {name} {action.option_strings or action.dest}: no help"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--version"])
    assert capsys.readouterr().out.strip() == f"jsl {__version__}"


def test_help_shows_defaults_once():
    text = _subparsers(build_parser())["evaluate"].format_help()
    assert "(default: loso)" in " ".join(text.split())
    assert "%(default)" not in text
    # an option whose help already names its default gets no second one
    reproduce = " ".join(_subparsers(build_parser())["reproduce"].format_help().split())
    assert reproduce.count("(default: results)") == 1


def test_choices_come_from_their_one_source():
    from jsl.cli import FEATURES, METHODS
    from jsl.core.readers import READERS
    from jsl.recognizer import experiment
    assert METHODS == experiment.METHODS and FEATURES == experiment.FEATURES
    formats = next(a for a in _subparsers(build_parser())["import"]._actions
                   if a.dest == "format")
    assert tuple(formats.choices) == tuple(READERS)


def test_signs_as_json(capsys):
    import json

    from jsl.cli import main
    from jsl.sim.signs import load_signs
    assert main(["signs", "--json"]) == 0
    signs = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in signs] == list(load_signs())
    assert all(s["hands"] in (1, 2) and s["ja"] and s["description"] for s in signs)


@pytest.mark.render
def test_generate_ends_with_a_summary(tmp_path, capsys):
    from jsl.cli import main
    from jsl.core.dataset import Dataset
    out = tmp_path / "data"
    assert main(["generate", "--out", str(out), "--signs", "come", "--subjects", "aiko",
                 "--distances", "2000", "--reps", "1"]) == 0
    captured = capsys.readouterr()
    n_frames = Dataset.open(out).rows[0]["n_frames"]
    assert f"1 sequences, {n_frames} frames (1 subjects, 1 distances) in " in captured.err
    assert captured.out.strip() == f"wrote {out / 'manifest.json'}"
