"""The `jsl` command line's own parsing (the subcommands are tested where they live)."""

import argparse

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
