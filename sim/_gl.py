"""Choose MuJoCo's offscreen OpenGL backend before ``mujoco`` is imported.

MuJoCo reads ``MUJOCO_GL`` once, at import. When the user has not set it, try the
headless backends in order (EGL, then OSMesa) in a short-lived subprocess, so no GL
context ever exists in this process before it forks worker processes, and export the
first that works (children inherit it). Neither working is a one-line error.
"""

from __future__ import annotations

import os
import subprocess
import sys

__all__ = ["ensure_gl_backend", "GLBackendError"]

CANDIDATES = ("egl", "osmesa")

_PROBE = (
    "import mujoco\n"
    "ctx = mujoco.GLContext(16, 16)\n"
    "ctx.make_current()\n"
    "ctx.free()\n"
)


class GLBackendError(RuntimeError):
    """No offscreen OpenGL backend works on this machine."""


def _works(backend: str) -> bool:
    env = {**os.environ, "MUJOCO_GL": backend}
    if backend == "osmesa":
        env.setdefault("PYOPENGL_PLATFORM", "osmesa")
    elif backend == "egl":
        env.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], env=env, timeout=60,
                              capture_output=True)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return proc.returncode == 0


def ensure_gl_backend(candidates: tuple[str, ...] = CANDIDATES, *,
                      required: bool = True) -> str | None:
    """Return the backend in use, choosing and exporting one if ``MUJOCO_GL`` is unset.

    ``required=False`` (what importing :mod:`jsl.sim` does) returns None instead of
    raising when none works, so that the parts that never render (sign scripts, bodies)
    stay usable; :class:`~jsl.sim.render.DepthRenderer` raises the error then.
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip()
    if chosen:
        return chosen
    for backend in candidates:
        if _works(backend):
            os.environ["MUJOCO_GL"] = backend
            os.environ.setdefault("PYOPENGL_PLATFORM", backend)
            return backend
    if not required:
        return None
    raise GLBackendError(
        f"no offscreen OpenGL backend works (tried {', '.join(candidates)}): install Mesa's EGL "
        "(libegl1) or OSMesa (apt-get install libosmesa6), or set MUJOCO_GL yourself")
