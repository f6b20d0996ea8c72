"""Thread budgets of worker processes (jsl.core.threads)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from jsl.core.threads import threads_per_worker


def test_threads_per_worker_splits_the_cores():
    cores = os.cpu_count() or 1
    assert threads_per_worker(1) == cores
    assert threads_per_worker(cores) == 1
    assert threads_per_worker(4 * cores) == 1          # never 0
    assert threads_per_worker(0) == cores


def test_limit_worker_threads_limits_blas_and_opencv_keeps_user_settings():
    script = (
        "import json, os\n"
        "os.environ['LP_NUM_THREADS'] = '3'\n"
        "import numpy, cv2\n"
        "from threadpoolctl import threadpool_info\n"
        "from jsl.core.threads import limit_worker_threads\n"
        "limit_worker_threads(1)\n"
        "print(json.dumps({'blas': [p['num_threads'] for p in threadpool_info()],\n"
        "                  'cv2': cv2.getNumThreads(), 'lp': os.environ['LP_NUM_THREADS'],\n"
        "                  'omp': os.environ['OMP_NUM_THREADS']}))\n")
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                         text=True, check=True, timeout=60)
    got = json.loads(out.stdout)
    assert set(got["blas"]) == {1}
    assert got["cv2"] == 1
    assert got["lp"] == "3" and got["omp"] == "1"


def test_one_thread_rasterises_in_the_rendering_thread():
    script = ("import os\n"
              "from jsl.core.threads import limit_worker_threads\n"
              "limit_worker_threads({n})\n"
              "print(os.environ['LP_NUM_THREADS'])\n")
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    for n, want in ((1, "0"), (2, "2")):
        out = subprocess.run([sys.executable, "-c", script.format(n=n)], env=env,
                             capture_output=True, text=True, check=True, timeout=60)
        assert out.stdout.strip() == want
