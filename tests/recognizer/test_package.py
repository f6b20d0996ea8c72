"""The public API of the recognizer package and its import discipline."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import recognizer

PKG = Path(recognizer.__file__).resolve().parent


def test_public_names_resolve():
    for name in recognizer.__all__:
        assert getattr(recognizer, name) is not None, name
    assert set(recognizer.__all__) <= set(dir(recognizer))


def test_import_is_light_and_never_touches_sim():
    code = ("import sys, recognizer; "
            "heavy = [m for m in ('sim', 'mujoco', 'hmmlearn', 'sklearn', 'cv2') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PKG.parent)
    assert out.stdout.strip() == ""
    code = ("import sys, recognizer; recognizer.SignRecognizer; recognizer.load_model; "
            "print('sim' in sys.modules or 'mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PKG.parent)
    assert out.stdout.strip() == "False"


def test_no_module_imports_sim_or_mujoco():
    for path in PKG.glob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""] if node.level == 0 else []
            else:
                continue
            for n in names:
                assert n.split(".")[0] not in ("sim", "mujoco", "dm_control"), (path, n)
