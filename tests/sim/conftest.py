"""A tiny skeleton-noise sweep, run once per session, shared by the ablation and report tests."""

import pytest

from jsl.ablate import plan, run_sweep
from jsl.recognizer.config import HmmConfig
from jsl.sim.dataset import preset_config

#: 2 signs x 2 subjects x 2 distances x 2 repetitions = 16 sequences per level.
TINY = {"signs": ("meet", "come"), "subjects": ("aiko", "daichi"),
        "distances_mm": (2000.0, 3000.0), "repetitions": 2, "seed": 3}
FAST = HmmConfig(n_restarts=1, n_iter=8)
LEVELS = ("0", "1")
#: Two of the four lines keep the evaluations short (each line is 3 fits here).
METHODS = ("proposed", "conventional")
QUIET = {"hmm": FAST, "progress": False, "log": lambda msg: None}


@pytest.fixture(scope="session")
def tiny_base():
    return preset_config("quick", **TINY)


@pytest.fixture(scope="session")
def swept(tiny_base, tmp_path_factory):
    """(root, runs, result of run_sweep): out/ and cache/ under root."""
    root = tmp_path_factory.mktemp("ablate")
    runs = plan("skeleton-noise", LEVELS, tiny_base, methods=METHODS)
    done = run_sweep("skeleton-noise", runs, root / "out", data_cache=root / "cache", **QUIET)
    return root, runs, done
