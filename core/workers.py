"""Local worker processes that stop when their parent is stopped.

:func:`process_pool` is the one ``spawn`` process pool of the simulator and the
recognizer. The standard ``with ProcessPoolExecutor(...)`` waits for the running tasks on
any exit, so a Ctrl-C or SIGTERM to the parent either hangs until they finish or, when
the parent dies of the signal, leaves them running as orphans with their semaphores
leaked. Here the workers ignore SIGINT (a Ctrl-C reaches every process of the terminal's
group; only the parent decides), and when the body of the ``with`` raises anything
(an interrupt, a failed task) the workers are terminated and joined before the
exception goes on. :func:`stop_on_sigterm` turns SIGTERM into
:class:`Terminated`, a ``KeyboardInterrupt``, so that the same clean-up runs for it.
"""

from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager

from .threads import limit_worker_threads, threads_per_worker

__all__ = ["Terminated", "process_pool", "stop_on_sigterm"]

#: How long terminated workers get to exit before they are killed.
_JOIN_TIMEOUT_S = 5.0


class Terminated(KeyboardInterrupt):
    """SIGTERM received: handled like Ctrl-C (a ``KeyboardInterrupt``)."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(f"signal {signum}")


@contextmanager
def stop_on_sigterm() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` in the main thread.

    Outside the main thread (where no handler can be set) it does nothing.
    """
    try:
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:                    # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _worker_init(threads: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    limit_worker_threads(threads)


@contextmanager
def process_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    """A ``spawn`` :class:`~concurrent.futures.ProcessPoolExecutor` of ``workers``
    processes whose workers are terminated when the block raises. Each worker limits its
    libraries' threads to its share of the cores (:func:`jsl.core.threads.threads_per_worker`).

    On a normal exit it shuts down as usual (waiting for submitted tasks). On an
    exception (``KeyboardInterrupt``, :class:`Terminated`, a task's error) pending tasks
    are cancelled, the workers get SIGTERM (SIGKILL after a few seconds) and are
    joined, and the exception propagates.
    """
    ctx = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init,
                               initargs=(threads_per_worker(workers),))
    try:
        yield pool
    except BaseException:
        _terminate(pool)
        raise
    pool.shutdown(wait=True)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop ``pool`` now: cancel what is queued, end its processes, and wait until its
    manager thread has failed the running tasks' futures and released the queues."""
    # ``shutdown`` drops the pool's references to both; the thread keeps using them
    processes = getattr(pool, "_processes", None) or {}
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    workers = list(processes.values())    # including one started meanwhile
    for proc in workers:
        if proc.is_alive():
            proc.terminate()
    for proc in workers:
        proc.join(_JOIN_TIMEOUT_S)
        if proc.is_alive():
            proc.kill()
            proc.join()
    if manager is not None:               # it sees the dead workers and ends
        manager.join(_JOIN_TIMEOUT_S)
