#!/usr/bin/env bash
# The test suite (CPU only). Extra arguments go to pytest.
source "$(dirname "$0")/_setup.sh"
exec .venv/bin/python -m pytest "$@"
