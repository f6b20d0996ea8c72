"""Shared helpers of the benchmarks: a Markdown table and optional JSON file, the machine's load."""

from __future__ import annotations

import math
import os
from pathlib import Path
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


def machine_busy_s() -> float:
    """CPU-seconds all processes on the machine have used so far (from /proc/stat)."""
    try:
        f = Path("/proc/stat").read_text().split("\n", 1)[0].split()
        user, nice, system, _idle, _iowait, irq, softirq, steal = map(int, f[1:9])
        return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return math.nan
