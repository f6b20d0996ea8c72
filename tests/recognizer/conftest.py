"""Recognizer test settings: make the hand-built input helpers (jsl_synth) importable.

The suite runs with ``--import-mode=importlib`` (pyproject), which does not put test
folders on ``sys.path``; the helpers live beside the tests, so add this folder once.
"""

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)
