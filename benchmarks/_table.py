"""Shared output of the recognizer benchmarks: a Markdown table and, optionally, a JSON file."""

from __future__ import annotations

from typing import Any

from jsl.core.dataset import write_json_atomic


def report(out: dict[str, Any], json_path: str | None, *, digits: int = 1) -> None:
    """Print ``out`` as a two-column Markdown table (floats to ``digits``); write it as JSON
    to ``json_path`` (atomically) when given."""
    print("| measure | value |\n|---|---|")
    for key, value in out.items():
        print(f"| {key} | {value:.{digits}f} |" if isinstance(value, float)
              else f"| {key} | {value} |")
    if json_path:
        write_json_atomic(json_path, out)
