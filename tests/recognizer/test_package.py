"""The public API of the recognizer package."""

from __future__ import annotations

import subprocess
import sys

import jsl.recognizer as recognizer


def test_public_names_resolve():
    for name in recognizer.__all__:
        assert getattr(recognizer, name) is not None, name
    assert set(recognizer.__all__) <= set(dir(recognizer))


def test_import_is_light():
    code = ("import sys, jsl.recognizer; "
            "heavy = [m for m in ('jsl.sim', 'mujoco', 'hmmlearn', 'sklearn', 'cv2') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
    code = ("import sys, jsl.recognizer as r; r.SignRecognizer; r.load_model; "
            "print('jsl.sim' in sys.modules or 'mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
