"""Where the data folders ``models/`` and ``assets/`` are, in a checkout or an install.

A checkout has them beside ``sim/``; a wheel installs them as the data packages
``models`` and ``assets`` next to it in site-packages, so both cases are the
parent folder of this package.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["data_path"]

_ROOT = Path(__file__).resolve().parents[1]


def data_path(*parts: str) -> Path:
    """``models/...`` or ``assets/...``; FileNotFoundError names what is missing."""
    path = _ROOT.joinpath(*parts)
    if not path.exists():
        raise FileNotFoundError(f"{path}: data file missing (is the package installed with "
                                "its models/ and assets/ folders?)")
    return path
