#!/usr/bin/env python
"""The simulator against a real Kinect v1: skeleton and depth statistics side by side.

Runs :mod:`fidelity_skeleton` (MSRC-12 skeletons: joint placement, still-joint jitter,
jumps) and :mod:`fidelity_depth` (raw Kinect v1 depth frames: edges, holes, noise texture,
incidence angle), prints both tables (real, simulated, the ratio and the target) and writes
one JSON. Without local copies of the real data each compares with the committed
statistics in ``assets/fidelity/``; the exit status is 1 when a target is missed.

    python benchmarks/fidelity.py [--msrc12 DIR] [--depth DIR] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import fidelity_depth  # noqa: E402
import fidelity_skeleton  # noqa: E402

from jsl.core.dataset import write_json_atomic  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--msrc12", help="folder of MSRC-12's csv files (default: committed stats)")
    ap.add_argument("--depth", help="folder of real Kinect v1 depth frames (default: committed "
                    "stats)")
    ap.add_argument("--json", help="write both benchmarks' numbers here")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        skeleton_json, depth_json = Path(tmp) / "skeleton.json", Path(tmp) / "depth.json"
        print("## Skeleton\n")
        status = fidelity_skeleton.main([*(["--real", args.msrc12] if args.msrc12 else []),
                                         "--json", str(skeleton_json)])
        print("\n## Depth\n")
        status |= fidelity_depth.main([*(["--real", args.depth] if args.depth else []),
                                       "--json", str(depth_json)])
        if args.json:
            write_json_atomic(args.json, {"skeleton": json.loads(skeleton_json.read_text()),
                                          "depth": json.loads(depth_json.read_text())})
    return status


if __name__ == "__main__":
    sys.exit(main())
