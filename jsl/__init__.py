"""jsl-depth: simulated Kinect depth data and a depth-based recognizer for Japanese Sign
Language (Takimoto, Lee & Kanagawa 2013, reproduced and extended).

The layers, each a sub-package, import only those below them:

- :mod:`jsl.cli`, :mod:`jsl.ablate`, :mod:`jsl.report`: the program (``jsl`` command,
  sweeps, the HTML report);
- :mod:`jsl.sim` (the simulator) and :mod:`jsl.recognizer` (the recognizer), which never
  import each other;
- :mod:`jsl.core`: the data contract they share (recordings, datasets, atomic files and
  the readers of real Kinect recordings).

Importing ``jsl`` imports none of them.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("jsl-depth")
except PackageNotFoundError:          # pragma: no cover - a source tree without install
    __version__ = "0+unknown"

__all__ = ["__version__"]
