"""Spread simulator work over a dask.distributed cluster, or over a local process pool.

Two ways to name a cluster, shared by :func:`jsl.sim.dataset.generate` and
:func:`map_on_cluster`:

``scheduler="tcp://HOST:8786"``
    a running ``dask scheduler`` with workers started by hand (``dask worker
    tcp://HOST:8786 --nworkers N --nthreads 1``), or a ``distributed.Client``
    already connected to one (it is used and left open).
``cluster="local:N"``
    a ``distributed.LocalCluster`` of N worker processes with one thread each,
    started for the call and closed after it (``"local"``: one per CPU core).

Neither given: ``workers`` > 1 is a ``spawn`` process pool, 1 runs in this process.

GL contexts. The client never renders: it only submits tasks and gathers their small
results. Worker processes are started by dask's nannies with the multiprocessing
method ``spawn`` (dask's default; :func:`connect` enforces it for the local clusters it
starts, for their whole life, so restarted workers are spawned too), so no worker is
forked from a process that holds a GL context.

Per-worker models. A worker process keeps its signer models and renderers in
:data:`jsl.sim.sequence.worker_cache` and reuses them for every task it runs (built on the
first task of each subject; a restarted worker builds them again). A worker started
with several threads gives each further thread a cache of its own
(:func:`thread_cache`), as a GL context must not be used by two threads at once;
``--nthreads 1`` with ``--nworkers N`` is the recommended layout.

Faults. Tasks are submitted with ``retries`` (a task that raises is run again,
possibly elsewhere), and a task whose worker process dies is rescheduled by the
scheduler on another worker (up to ``distributed.scheduler.allowed-failures`` deaths,
default 3), while the nanny restarts the dead process. Tasks must therefore be safe to
run twice; the dataset tasks are (deterministic content, atomic temp+rename writes).

Test-only hook: when the environment variable :data:`KILL_ONCE_ENV` names a file
path, the first dataset task in any dask worker process that manages to create that file (it is
created exclusively, so exactly one task ever does) writes its pid there, leaves a
partial temporary file beside its output, as a process dying half-way through
writing would, and kills its own process with SIGKILL. Worker processes inherit the
variable from the environment they are started in. Never set it outside tests.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, wait
from contextlib import closing, contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from jsl.core.workers import process_pool

if TYPE_CHECKING:  # pragma: no cover
    from distributed import Client

__all__ = ["ClusterError", "parse_cluster", "connect", "map_on_cluster", "imap_unordered",
           "thread_cache", "worker_info", "KILL_ONCE_ENV", "WORKER_WAIT_S"]

T = TypeVar("T")
R = TypeVar("R")

#: Test-only fault injection (see the module docstring).
KILL_ONCE_ENV = "JSL_TEST_KILL_ONCE"
#: How long a client waits for a first worker to join a scheduler that has none.
WORKER_WAIT_S = 120.0
#: How long a client tries to reach a scheduler.
CONNECT_TIMEOUT_S = 30.0


class ClusterError(ValueError):
    """A bad cluster setting, an unreachable scheduler, or work the cluster lost."""


def parse_cluster(spec: str) -> int:
    """The worker count of a ``local:N`` cluster spec (``local``: one per CPU core)."""
    text = str(spec).strip()
    if text == "local":
        return os.cpu_count() or 1
    kind, _, count = text.partition(":")
    if kind != "local" or not count.strip().isdigit() or int(count) < 1:
        raise ClusterError(f"cluster must be local:N with N >= 1 worker processes, got {spec!r}")
    return int(count)


def _distributed():
    try:
        import distributed
    except ImportError:
        raise ClusterError("a dask cluster needs dask.distributed: "
                           "pip install 'jsl-depth[dask]'") from None
    return distributed


@contextmanager
def connect(*, scheduler: str | Client | None = None,
            cluster: str | None = None) -> Iterator[Client]:
    """A ``distributed.Client`` for ``scheduler`` or a new ``cluster`` (see the module doc).

    A client passed as ``scheduler`` is yielded as is and left open; a client this
    opens, and a local cluster this starts, are closed on exit.
    """
    if (scheduler is None) == (cluster is None):
        raise ClusterError("give a scheduler address or a local:N cluster"
                           + (", not both" if scheduler is not None else ""))
    distributed = _distributed()
    import dask

    if isinstance(scheduler, distributed.Client):
        yield scheduler
        return
    if scheduler is not None:
        address = str(scheduler).strip()
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S,
                                        set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ClusterError(f"cannot reach the dask scheduler at {address}: "
                               f"{' '.join(str(exc).split())}") from None
        try:
            yield client
        finally:
            client.close()
        return

    n = parse_cluster(cluster)           # type: ignore[arg-type]
    method = dask.config.get("distributed.worker.multiprocessing-method", "spawn")
    # Nannies export their pre-spawn environment (and PYTHONHASHSEED, __DASK_PARENT_PID)
    # into this process: undo that on exit.
    saved = dict(os.environ)
    # Held for the cluster's whole life: nannies read it at every (re)start of a worker.
    with dask.config.set({
            "distributed.worker.multiprocessing-method":
                method if method in ("spawn", "forkserver") else "spawn",
            # An explicit trim threshold turns glibc's dynamic mmap threshold off, and
            # each frame's arrays are then mmapped and faulted in afresh: twice the CPU.
            "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        try:
            local = distributed.LocalCluster(n_workers=n, threads_per_worker=1,
                                             processes=True, dashboard_address=":0",
                                             silence_logs=logging.ERROR)
            try:
                client = distributed.Client(local, set_as_default=False)
                try:
                    yield client
                finally:
                    client.close()
            finally:
                local.close()
        finally:
            for k in set(os.environ) - set(saved):
                del os.environ[k]
            os.environ.update(saved)


def _wait_for_workers(client: Client) -> None:
    address = client.scheduler.address
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except TimeoutError:
        raise ClusterError(f"no dask worker joined the scheduler at {address} within "
                           f"{WORKER_WAIT_S:g} s; start some with `dask worker {address} "
                           "--nworkers N --nthreads 1`") from None


def _call(func: Callable[..., R], args: tuple) -> R:
    """Every cluster task: prepare the worker process once, then ``func(*args)``."""
    _prepare_worker_process()
    return func(*args)


def imap_unordered(func: Callable[..., R], args: Sequence[tuple], *,
                   scheduler: str | Client | None = None, cluster: str | None = None,
                   workers: int = 1, retries: int = 2,
                   keys: Sequence[str] | None = None) -> Iterator[tuple[int, R]]:
    """Run ``func(*args[i])`` for every i; yield ``(i, result)`` as each finishes.

    On a cluster (``scheduler`` or ``cluster``) each call is one task submitted with
    ``retries``, under ``keys[i]`` if given (keys must then be unique and name the
    computation: equal keys are computed once). Otherwise ``workers`` > 1 is a
    ``spawn`` process pool and 1 runs the calls here, in order. ``func`` and its
    arguments must pickle (module-level functions). The first failure is raised (as
    :class:`ClusterError` where the cluster lost the task) and the rest are cancelled.
    """
    args = list(args)
    if scheduler is not None or cluster is not None:
        yield from _imap_cluster(func, args, scheduler=scheduler, cluster=cluster,
                                 retries=retries, keys=keys)
        return
    if workers < 1:
        raise ClusterError(f"workers must be at least 1, got {workers}")
    if workers == 1 or len(args) <= 1:
        for i, a in enumerate(args):
            yield i, func(*a)
        return
    with process_pool(min(workers, len(args))) as pool:
        pending = {pool.submit(func, *a): i for i, a in enumerate(args)}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = pending.pop(fut)
                    yield i, fut.result()
        finally:
            for fut in pending:
                fut.cancel()


def _imap_cluster(func, args, *, scheduler, cluster, retries, keys):
    distributed = _distributed()
    from distributed.scheduler import KilledWorker

    if keys is not None and len(keys) != len(args):
        raise ClusterError(f"{len(keys)} keys for {len(args)} tasks")
    if not args:
        return
    with connect(scheduler=scheduler, cluster=cluster) as client:
        _wait_for_workers(client)
        futures = {}
        for i, a in enumerate(args):
            options = {"key": keys[i]} if keys is not None else {"pure": False}
            futures[client.submit(_call, func, a, retries=retries, **options)] = i
        try:
            for fut in distributed.as_completed(list(futures), loop=client.loop):
                i = futures.pop(fut)
                try:
                    result = fut.result()
                except KilledWorker as exc:
                    raise ClusterError(f"task {fut.key} killed every worker that ran it "
                                       f"({' '.join(str(exc).split())}); out of memory?") from None
                except CancelledError:
                    raise ClusterError(f"task {fut.key} was cancelled: the scheduler was lost "
                                       "or restarted; run again to complete what is "
                                       "missing") from None
                fut.release()
                yield i, result
        finally:
            if futures:
                client.cancel(list(futures))


def map_on_cluster(func: Callable[[T], R], items: Iterable[T], *,
                   scheduler: str | Client | None = None, cluster: str | None = None,
                   workers: int = 1, retries: int = 2,
                   progress: Callable[[int, int], None] | bool = False,
                   desc: str | None = None) -> list[R]:
    """``[func(item) for item in items]``, spread like :func:`imap_unordered`; in order.

    For evaluation folds and ablation sweeps: ``func`` must be a module-level function
    and must not need the caller's state beyond its item. It may run twice for one
    item (retries, lost workers), so it should write files only atomically, if at all.
    Every item travels with its task: keep items small (paths, indices, settings) and
    let the workers read bulky inputs from shared storage.
    ``progress``: True for a tqdm bar (labelled ``desc``), or a callback ``(done, total)``.
    """
    args = [(item,) for item in items]
    results: list[Any] = [None] * len(args)
    bar = None
    if progress is True:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(args), unit="task", desc=desc or getattr(func, "__name__", "map"))
    try:
        with closing(imap_unordered(func, args, scheduler=scheduler, cluster=cluster,
                                    workers=workers, retries=retries)) as it:
            for done, (i, result) in enumerate(it, start=1):
                results[i] = result
                if bar is not None:
                    bar.update(1)
                elif callable(progress):
                    progress(done, len(args))
    finally:
        if bar is not None:
            bar.close()
    return results


# ------------------------------------------------------------------ worker side

def worker_info(_item: Any = None) -> dict[str, Any]:
    """Facts about the calling worker process, to check a cluster's set-up.

    ``client.run(worker_info)`` (or ``map_on_cluster(worker_info, range(n), ...)``):
    host, pid, whether the process was spawned (not forked), its ``MUJOCO_GL`` and how
    many signer models it holds in :data:`jsl.sim.sequence.worker_cache`.
    """
    import socket
    from .sequence import worker_cache
    try:
        cmdline = Path("/proc/self/cmdline").read_bytes()
    except OSError:
        cmdline = b""
    return {"host": socket.gethostname(), "pid": os.getpid(),
            "start_method": multiprocessing.get_start_method(allow_none=True),
            "spawned": b"multiprocessing.spawn" in cmdline or b"multiprocessing.forkserver"
            in cmdline, "mujoco_gl": os.environ.get("MUJOCO_GL"),
            "cached_models": len(worker_cache._entries)}


_prepared = False


def _prepare_worker_process() -> None:
    """Once per worker process: undo dask's malloc trimming where the nanny set it.

    Nannies start workers with ``MALLOC_TRIM_THRESHOLD_=65536`` (dask's default
    ``distributed.nanny.pre-spawn-environ``). Setting it disables glibc's dynamic mmap
    threshold, so every array over 128 KiB (a 320x240 depth frame) is mmapped and
    faulted in afresh, which doubles the CPU time of a sequence. Raising the mmap and
    trim thresholds again (``mallopt``) restores the usual speed; memory is still
    returned to the system beyond 64 MiB of free heap.
    """
    global _prepared
    if _prepared:
        return
    _prepared = True
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ:
        return
    try:
        import ctypes
        libc = ctypes.CDLL("libc.so.6")
        m_trim_threshold, m_mmap_threshold = -1, -3
        libc.mallopt(m_mmap_threshold, 32 * 1024 * 1024)
        libc.mallopt(m_trim_threshold, 64 * 1024 * 1024)
    except (OSError, AttributeError):      # not glibc: nothing to undo
        pass


def _in_dask_worker() -> bool:
    try:
        from distributed import get_worker
        get_worker()
    except (ImportError, ValueError):
        return False
    return True


_owner_thread: int | None = None
_owner_lock = threading.Lock()
_thread_local = threading.local()


def thread_cache():
    """The model/renderer cache for the calling thread of a worker process.

    The first thread to ask gets the process-wide :data:`jsl.sim.sequence.worker_cache`
    (the only one with ``--nthreads 1``); any other thread gets a cache of its own.
    """
    global _owner_thread
    from .sequence import _WorkerCache, worker_cache
    me = threading.get_ident()
    with _owner_lock:
        if _owner_thread is None:
            _owner_thread = me
    if _owner_thread == me:
        return worker_cache
    cache = getattr(_thread_local, "cache", None)
    if cache is None:
        cache = _thread_local.cache = _WorkerCache()
    return cache


def _fault_point(target: Path) -> None:
    """Test-only: a dask worker dies here once, mid-write of ``target`` (module docstring)."""
    token = os.environ.get(KILL_ONCE_ENV)
    if not token or not _in_dask_worker():
        return
    try:
        fd = os.open(token, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return
    os.write(fd, f"{os.getpid()} {target.name}\n".encode())
    os.close(fd)
    from jsl.core.atomic import atomic_path
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"PK\x03\x04" + bytes(4096))     # a zip cut off after its header
        os.kill(os.getpid(), signal.SIGKILL)
        while True:                                      # pragma: no cover - never reached
            time.sleep(1)
