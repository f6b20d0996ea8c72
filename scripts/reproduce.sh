#!/usr/bin/env bash
# The main job: simulate the paper's dataset, train and evaluate, print Table IV.
# Extra arguments go to `jsl reproduce` (e.g. --quick, --out DIR, --workers N).
source "$(dirname "$0")/_setup.sh"
exec .venv/bin/jsl reproduce "$@"
