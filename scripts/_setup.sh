# Sourced by the other scripts: a virtual environment with the project installed, and a
# working headless OpenGL (Mesa EGL, else OSMesa) for MuJoCo's offscreen renderer.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

PYTHON=${PYTHON:-python3}
EXTRAS=${EXTRAS:-test,dask}

gl_works() {
  .venv/bin/python - "$1" <<'PY' >/dev/null 2>&1
import os, sys
os.environ["MUJOCO_GL"] = sys.argv[1]
os.environ["PYOPENGL_PLATFORM"] = sys.argv[1]
import mujoco
ctx = mujoco.GLContext(16, 16)
ctx.make_current()
PY
}

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $($PYTHON --version)" >&2
  "$PYTHON" -m venv .venv
fi
stamp=.venv/.jsl-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing the project and its dependencies into .venv" >&2
  .venv/bin/python -m pip install --quiet --upgrade pip
  # Editable, so the checkout is what runs; a plain `pip install .` works as well.
  .venv/bin/python -m pip install --quiet -e ".[${EXTRAS}]"
  touch "$stamp"
fi

if ! gl_works egl && ! gl_works osmesa; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "setup: no headless OpenGL; installing Mesa (EGL and OSMesa) from Debian" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libegl1 libgl1-mesa-dri libosmesa6 >/dev/null
  fi
  if ! gl_works egl && ! gl_works osmesa; then
    echo "setup: neither EGL nor OSMesa works; install libegl1 + libgl1-mesa-dri or libosmesa6" >&2
    exit 1
  fi
fi

# Headless Chromium for the test that opens `jsl report`'s page in a browser (the test is
# skipped without one). Optional: a failed install only skips that test; JSL_NO_BROWSER=1
# leaves it out.
if [ -z "${JSL_NO_BROWSER:-}" ] && ! command -v chromium >/dev/null 2>&1 \
    && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
  echo "setup: installing Debian's chromium for the report's browser test" >&2
  { timeout 300 apt-get update -qq && DEBIAN_FRONTEND=noninteractive timeout 600 \
      apt-get install -y -qq chromium >/dev/null; } \
    || echo "setup: chromium not installed; the browser test will be skipped" >&2
fi
