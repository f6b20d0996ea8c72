"""Shared test settings: offscreen GL is chosen (EGL, then OSMesa) before mujoco loads."""

import os

import numpy as np
import pytest

# Importing sim chooses MUJOCO_GL when it is unset; do it once, before any test imports mujoco.
import jsl.sim  # noqa: F401


@pytest.fixture(autouse=True)
def _seed_global_numpy():
    """hmmlearn falls back on numpy's global RNG in one place; keep it reproducible."""
    seed = int(os.environ.get("JSL_TEST_SEED", "0"))
    np.random.seed(seed)  # noqa: NPY002 - only for hmmlearn's legacy fallback
    yield
