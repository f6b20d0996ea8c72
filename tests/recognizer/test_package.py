"""The public API of the recognizer package (its import discipline: tests/test_layers.py)."""

from __future__ import annotations

import jsl.recognizer as recognizer


def test_public_names_resolve():
    for name in recognizer.__all__:
        assert getattr(recognizer, name) is not None, name
    assert set(recognizer.__all__) <= set(dir(recognizer))
