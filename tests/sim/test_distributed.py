"""Generation on a dask cluster: same output as a local run, faults, resume, map helper."""

import json
import operator
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")

import jsl.sim.dataset as sim_dataset  # noqa: E402
from jsl.core.dataset import Dataset  # noqa: E402
from jsl.sim import distributed as simdist  # noqa: E402
from jsl.sim.dataset import GenerationError, generate, preset_config  # noqa: E402
from jsl.sim.distributed import ClusterError, connect, map_on_cluster, parse_cluster  # noqa: E402

TINY = dict(signs=("meet", "place"), subjects=("aiko",), distances_mm=(2000.0,),
            repetitions=2, seed=5)
cluster_test = [pytest.mark.render, pytest.mark.slow]


@pytest.fixture(scope="module")
def config():
    return preset_config("quick", **TINY)


@pytest.fixture(scope="module")
def reference(config, tmp_path_factory):
    """The tiny dataset made here, in this process."""
    return generate(tmp_path_factory.mktemp("local") / "data", config, workers=1,
                    progress=False)


@pytest.fixture(scope="module")
def scheduler():
    """The address of a running 2-worker LocalCluster (as a `dask scheduler` would be)."""
    with connect(cluster="local:2") as client:
        yield client.scheduler.address


def assert_same_dataset(a_root, b_root):
    a, b = Dataset.open(a_root), Dataset.open(b_root)
    assert a.rows == b.rows and a.generator == b.generator and a.config == b.config
    for row in a:
        with np.load(a.path(row)) as x, np.load(b.path(row)) as y:
            assert sorted(x.files) == sorted(y.files)
            for key in x.files:
                np.testing.assert_array_equal(x[key], y[key], err_msg=f"{row['file']}:{key}")
    # Nothing else in sequences/: no duplicate, partial or temporary file.
    assert sorted(p.name for p in (Path(b_root) / "sequences").iterdir()) == \
        sorted(Path(r["file"]).name for r in b)


def test_parse_cluster():
    assert parse_cluster("local:2") == 2 and parse_cluster(" local:1 ") == 1
    assert parse_cluster("local") == (os.cpu_count() or 1)
    for bad in ("local:0", "local:x", "remote:2", "2", ""):
        with pytest.raises(ClusterError, match="local:N"):
            parse_cluster(bad)


def test_bad_cluster_settings_write_nothing(config, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(ClusterError, match="local:N"):
        generate(out, config, cluster="local:0", progress=False)
    with pytest.raises(GenerationError, match="not both"):
        generate(out, config, cluster="local:1", scheduler="tcp://127.0.0.1:1", progress=False)
    assert not out.exists()


def test_unreachable_scheduler_is_one_line_and_writes_nothing(config, tmp_path, monkeypatch):
    monkeypatch.setattr(simdist, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "out"
    with pytest.raises(ClusterError, match="cannot reach the dask scheduler at tcp://127.0.0.1:1"):
        generate(out, config, scheduler="tcp://127.0.0.1:1", progress=False)
    assert not out.exists()


def test_worker_refuses_an_output_directory_it_cannot_see(config, tmp_path):
    file, spec = sim_dataset._specs(config)[0]
    with pytest.raises(FileNotFoundError, match="same path"):
        sim_dataset._run_on_worker(str(tmp_path / "elsewhere"), file, spec)
    assert not (tmp_path / "elsewhere").exists()


def test_map_on_cluster_local_fallback_keeps_order():
    items = list(range(7))
    assert map_on_cluster(operator.neg, items) == [-i for i in items]
    assert map_on_cluster(operator.neg, items, workers=2) == [-i for i in items]
    assert map_on_cluster(operator.neg, []) == []


@pytest.mark.render
@pytest.mark.slow
def test_map_on_cluster_order_errors_and_spawned_workers(scheduler):
    items = list(range(12))
    done = []
    assert map_on_cluster(operator.neg, items, scheduler=scheduler,
                          progress=lambda d, n: done.append((d, n))) == [-i for i in items]
    assert done[-1] == (12, 12)
    with pytest.raises(ValueError, match="invalid literal"):
        map_on_cluster(int, ["1", "x"], scheduler=scheduler, retries=0)
    # Worker processes are spawned (never forked from a process with a GL context).
    infos = map_on_cluster(simdist.worker_info, range(8), scheduler=scheduler)
    assert all(i["spawned"] and i["mujoco_gl"] for i in infos)
    assert len({i["pid"] for i in infos}) <= 2 and os.getpid() not in {i["pid"] for i in infos}


@pytest.mark.render
@pytest.mark.slow
def test_cluster_equals_local(config, reference, scheduler, tmp_path, monkeypatch):
    def no_rendering_in_the_client(*args, **kwargs):
        raise AssertionError("the client rendered")
    monkeypatch.setattr(sim_dataset, "simulate", no_rendering_in_the_client)
    out = generate(tmp_path / "data", config, scheduler=scheduler, progress=False)
    assert_same_dataset(reference, out)
    # Each worker process kept its model for the next task.
    from distributed import Client
    with Client(scheduler, set_as_default=False) as client:
        infos = client.run(simdist.worker_info)
    assert len(infos) == 2 and all(i["cached_models"] == 1 for i in infos.values())


@pytest.mark.render
@pytest.mark.slow
def test_worker_killed_mid_task_is_retried(config, reference, tmp_path, monkeypatch):
    token = tmp_path / "kill-token"
    monkeypatch.setenv(simdist.KILL_ONCE_ENV, str(token))   # inherited by the new workers
    before = dict(os.environ)
    out = generate(tmp_path / "data", config, cluster="local:2", progress=False)
    assert dict(os.environ) == before            # the nannies' exports into this process undone
    killed_pid, victim = token.read_text().split()
    assert int(killed_pid) != os.getpid()
    assert victim.endswith(".npz")
    assert_same_dataset(reference, out)                     # complete, no partial file left


@pytest.mark.render
@pytest.mark.slow
def test_client_killed_then_rerun_completes_only_what_is_missing(config, reference, scheduler,
                                                                  tmp_path):
    out = tmp_path / "data"
    script = textwrap.dedent(f"""
        import json, os, signal, sys
        from jsl.sim.dataset import DatasetConfig, generate
        config = DatasetConfig.from_dict(json.loads(sys.argv[1]))
        def die(done, total):
            os.kill(os.getpid(), signal.SIGKILL)          # the client dies after one sequence
        generate({str(out)!r}, config, cluster="local:2", progress=die)
    """)
    proc = subprocess.run([sys.executable, "-c", script, json.dumps(config.to_dict())],
                          capture_output=True, timeout=120)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()[-2000:]
    assert not (out / "manifest.json").exists()
    present = {p.name: p.stat().st_mtime_ns for p in (out / "sequences").glob("[!.]*.npz")}
    assert 1 <= len(present) <= 4
    made = []
    generate(out, config, scheduler=scheduler, progress=lambda done, total: made.append(done))
    assert len(made) == 4 - len(present)                    # only the missing ones rendered
    for name, mtime in present.items():
        assert (out / "sequences" / name).stat().st_mtime_ns == mtime
    assert_same_dataset(reference, out)        # and no temporary file of the dead run left


def test_scheduler_without_workers_is_a_one_line_error(monkeypatch):
    from distributed import Scheduler
    import asyncio

    monkeypatch.setattr(simdist, "WORKER_WAIT_S", 0.5)

    async def main():
        async with Scheduler(port=0, dashboard_address=":0") as s:
            return await asyncio.to_thread(_map_expecting_error, s.address)

    message = asyncio.run(main())
    assert "no dask worker joined the scheduler" in message and "--nthreads 1" in message


def _map_expecting_error(address):
    with pytest.raises(ClusterError) as exc:
        map_on_cluster(operator.neg, [1], scheduler=address)
    return str(exc.value)
