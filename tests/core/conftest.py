"""Core test settings: the hand-built recordings of ``tests/recognizer/jsl_synth.py``
(a synthetic skeleton, depth and mask) are shared with these tests; put that folder on
``sys.path`` once (the suite runs with ``--import-mode=importlib``)."""

import sys
from pathlib import Path

_SYNTH = str(Path(__file__).resolve().parents[1] / "recognizer")
if _SYNTH not in sys.path:
    sys.path.insert(0, _SYNTH)
