"""Thread budgets of worker processes: a pool of W processes on C cores gives each
process C // W threads (at least one) for BLAS/OpenMP, OpenCV and Mesa's software
rasteriser, instead of letting each start one thread per core (W x C threads fighting
for C cores: with 2 workers on 2 cores, 4 threads where 2 can run, and OpenMP threads
that spin while they wait). Results do not depend on the thread count.
"""

from __future__ import annotations

import os

__all__ = ["limit_worker_threads", "threads_per_worker"]

#: What :func:`limit_worker_threads` keeps alive (threadpoolctl's limits hold while it does).
_limits: list[object] = []


def threads_per_worker(workers: int) -> int:
    """Threads each of ``workers`` processes may use on this machine's cores."""
    return max(1, (os.cpu_count() or 1) // max(1, int(workers)))


def limit_worker_threads(n_threads: int) -> None:
    """Limit this process to ``n_threads`` threads per library: a process pool's
    ``initializer``, run before the worker imports any of them.

    Sets the variables the libraries read when they start (``OMP_NUM_THREADS``,
    ``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS``, Mesa's ``LP_NUM_THREADS``) unless the
    user set them, and the limits of the libraries already loaded (threadpoolctl,
    OpenCV). With one thread, Mesa's llvmpipe rasterises in the rendering thread itself
    (``LP_NUM_THREADS=0``) instead of handing each frame to a thread of its own: the same
    pixels, 10-20 % less CPU per depth render at 320x240.
    """
    n = str(max(1, int(n_threads)))
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, n)
    os.environ.setdefault("LP_NUM_THREADS", "0" if n == "1" else n)
    from threadpoolctl import threadpool_limits
    _limits.append(threadpool_limits(int(n)))
    try:
        import cv2
    except ImportError:          # pragma: no cover - a dependency of the package
        return
    cv2.setNumThreads(int(n))
