#!/usr/bin/env python
"""Throughput of dataset generation: frames/s of ``jsl.sim.dataset.generate``, end to end.

What is measured
----------------
1. **Throughput.** For every resolution (default 320x240 and 640x480) and every
   worker count (default 1 and all cores), :func:`jsl.sim.dataset.generate` renders a
   fixed set of sequences (signs x subjects x distances x repetitions) into a
   fresh temporary directory, which is removed afterwards. That is the whole path:
   performance/IK, rendering, depth noise, skeleton noise, compression and the
   write to disk, plus the manifest. Frames are counted from the manifest's
   ``n_frames``. Each configuration runs in its own fresh Python process, so model
   caches and GL contexts are cold and never shared between configurations; the
   clock starts right before ``generate()`` (after ``import sim``) and stops when it
   returns, so it includes the pool start-up (spawning the workers, their imports,
   one model build and GL context per worker).

   Two rates are reported:

   - ``fps total``: all frames / wall time (with start-up);
   - ``fps steady``: sequences ordered by completion time (t_1 <= ... <= t_N), W
     workers: frames of sequences W+1..N divided by t_N - t_W. It drops each
     worker's first sequence (start-up, imports, model build, GL context, first-call
     tables) on the assumption that every worker finishes its first sequence before
     any worker finishes its second; it still includes the tail where one worker
     may idle while the other finishes. Completion times come from the
     ``progress`` callback, which lists the sequence files present at each call.
   - ``start-up s`` = wall - frames / fps steady: the time the run spends beyond
     steady-state production.

   ``CPU cores (ours)`` is (user + system CPU time of the process and its
   workers) / wall: how many cores the run kept busy on average. llvmpipe (Mesa's
   software rasteriser) runs its own rasteriser threads (``LP_NUM_THREADS``,
   default: one per core), so a single process can use more than one core.
   ``CPU cores (others)`` is what every other process on the machine used meanwhile
   (from ``/proc/stat``): on a shared machine, anything well above 0 means the
   numbers are low. ``--wait-idle`` (default 120 s) waits before each run for the
   machine to go quiet.

2. **Stage breakdown** of one process's per-frame cost, on one sequence (after an
   untimed warm-up run of the same sequence, ``--stage-repeats`` timed passes, each
   stage's minimum over the passes, so the total is a best case), in CPU time (this
   process and its threads, Mesa's rasteriser threads included: fair on a shared
   machine, where wall time mostly measures the other jobs): the steps of
   :func:`jsl.sim.sequence.simulate` replicated here with timers (nothing in ``sim/``
   is modified), then :func:`jsl.core.recording.save_recording`. The replicated
   run is checked to produce exactly the arrays ``simulate()`` produces, so the
   breakdown cannot drift silently from the real code.

3. **Render only vs the whole path**, side by side in the same process on the same
   sequence, passes alternating: the poses' kinematics and depth renders alone (the
   raw render rate) against ``simulate()`` + ``save_recording()``; CPU and wall, best
   pass each. The ratio (whole-path frames/s over render-only frames/s) is the share
   of the raw render rate generation keeps. With ``--baseline-noise FILE`` (a module
   defining ``noise_preset``, such as an earlier ``sim/noise.py``) the whole path
   with that chain joins the alternating passes: before and after in one run.

Every run records the load average (1 min) at its start and end.

Usage
-----
::

    .venv/bin/python benchmarks/bench_generate.py            # full run (several minutes)
    .venv/bin/python benchmarks/bench_generate.py --quick    # about a minute
    .venv/bin/python benchmarks/bench_generate.py --json results.json
    .venv/bin/python benchmarks/bench_generate.py --resolutions 320x240 --workers 1,2 \\
        --min-frames 4000 --repeat 3

Prints Markdown tables (throughput, scaling 2-proc/1-proc, targets, stages, render only vs
the whole path).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any
from _table import machine_busy_s  # beside this script

_REPO = Path(__file__).resolve().parents[1]
if str(_REPO) not in sys.path:
    sys.path.insert(0, str(_REPO))

_RESULT_TAG = "@@BENCH_RESULT@@ "
#: Targets from the issue.
TARGET_FPS_PER_PROC_320 = 100.0
TARGET_SCALING = 1.8
TARGET_RENDER_RATIO = 0.9
#: Mean of Variation.duration_scale's U(0.85, 1.2): used only to pick a repetition count.
_MEAN_DURATION_SCALE = 1.025


# --------------------------------------------------------------------------- child: throughput


def _rusage_cpu_s() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)   # reaped pool workers
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _config(p: dict[str, Any]):
    from jsl.sim.dataset import preset_config
    return preset_config("paper", signs=tuple(p["signs"]), subjects=tuple(p["subjects"]),
                         distances_mm=tuple(p["distances_mm"]), repetitions=p["repetitions"],
                         resolution=p["resolution"], seed=p["seed"])


def child_generate(p: dict[str, Any]) -> dict[str, Any]:
    """One ``generate()`` run in a fresh directory; returns timings and the completion log."""
    import jsl.sim  # noqa: F401  (chooses the GL backend; exported to the workers)
    from jsl.core.dataset import read_manifest
    from jsl.sim.dataset import generate

    config = _config(p)
    tmp = Path(tempfile.mkdtemp(prefix=f"jsl-bench-{p['resolution']}-w{p['workers']}-",
                                dir=p.get("tmpdir")))
    root = tmp / "dataset"
    seqdir = root / "sequences"
    seen: set[str] = set()
    events: list[tuple[float, str]] = []
    t0 = 0.0

    def progress(done: int, total: int) -> None:
        t = time.perf_counter() - t0
        with os.scandir(seqdir) as it:
            for entry in it:      # finished files only: temporaries start with "."
                if entry.name.endswith(".npz") and not entry.name.startswith(".") \
                        and entry.name not in seen:
                    seen.add(entry.name)
                    events.append((t, f"sequences/{entry.name}"))

    try:
        cpu0, busy0, load0 = _rusage_cpu_s(), machine_busy_s(), os.getloadavg()[0]
        t0 = time.perf_counter()
        generate(root, config, workers=p["workers"], progress=progress)
        wall = time.perf_counter() - t0
        cpu, busy = _rusage_cpu_s() - cpu0, machine_busy_s() - busy0
        rows = read_manifest(root)["sequences"]
        n_frames = {r["file"]: int(r["n_frames"]) for r in rows}
        disk = sum(f.stat().st_size for f in seqdir.glob("*.npz"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    for file in n_frames:          # (never expected) a file the callback did not see
        if file.split("/", 1)[1] not in seen:
            events.append((wall, file))
    events.sort()
    return {"wall_s": wall, "cpu_s": cpu, "other_cpu_s": max(0.0, busy - cpu),
            "load_avg": [load0, os.getloadavg()[0]],
            "disk_bytes": disk, "n_sequences": len(rows),
            "frames": sum(n_frames.values()),
            "completions": [(t, n_frames[f]) for t, f in events]}


def summarize_generate(run: dict[str, Any], workers: int) -> dict[str, Any]:
    """Rates from one child_generate result (see the module docstring)."""
    comp = run["completions"]
    w = min(workers, len(comp))
    out = {"wall_s": run["wall_s"], "frames": run["frames"], "n_sequences": run["n_sequences"],
           "fps_total": run["frames"] / run["wall_s"], "cpu_cores": run["cpu_s"] / run["wall_s"],
           "other_cores": run["other_cpu_s"] / run["wall_s"],
           "cpu_s": run["cpu_s"], "cpu_ms_per_frame": 1000 * run["cpu_s"] / run["frames"],
           "load_avg": run["load_avg"],
           "first_sequence_s": comp[0][0] if comp else math.nan,
           "disk_mb": run["disk_bytes"] / 1e6, "fps_steady": math.nan, "startup_s": math.nan}
    if len(comp) > w:
        span = comp[-1][0] - comp[w - 1][0]
        frames = sum(n for _, n in comp[w:])
        if span > 0:
            out["fps_steady"] = frames / span
            out["startup_s"] = run["wall_s"] - run["frames"] / out["fps_steady"]
    return out


# --------------------------------------------------------------------------- child: stages


class _OneModelCache:
    """Stands in for jsl.sim.sequence's worker cache: hands ``simulate`` our model/renderer."""

    def __init__(self, sm, renderer) -> None:
        self._entry = (sm, renderer)

    def get(self, subject, sensor):
        return self._entry


def _gl_info() -> dict[str, str]:
    try:
        from OpenGL import GL
        return {"renderer": GL.glGetString(GL.GL_RENDERER).decode(),
                "version": GL.glGetString(GL.GL_VERSION).decode()}
    except Exception as exc:        # informational only
        return {"renderer": f"unknown ({type(exc).__name__})", "version": ""}


#: Summary groups of the stage breakdown: group -> predicate on the detailed stage name.
STAGE_GROUPS: tuple[tuple[str, Any], ...] = (
    ("IK / perform", lambda k: k == "perform (IK)"),
    ("render (incl. kinematics, camera, background)",
     lambda k: k in ("setup (camera, background)", "kinematics", "render")),
    ("depth noise (incl. to_depth_mm)", lambda k: k.startswith("noise: ")),
    ("skeleton noise (incl. SDK transform, visibility)", lambda k: k.startswith("skeleton: ")),
    ("user mask, joint sites, Recording", lambda k: k in ("user mask + joint sites",
                                                          "assemble recording")),
    ("save (npz, deflate level 1)", lambda k: k.startswith("save")),
)


def _stage_order(names: list[str]) -> list[str]:
    """Detailed stage names in pipeline order (noise steps where they ran)."""
    fixed = ["perform (IK)", "setup (camera, background)", "kinematics", "render"]
    tail = ["noise: to_depth_mm", "user mask + joint sites", "skeleton: transform + visibility",
            "skeleton: noise", "assemble recording", "save (npz, deflate level 1)"]
    steps = [n for n in names if n not in fixed and n not in tail]
    return [n for n in fixed + steps + tail if n in names]


def child_stages(p: dict[str, Any]) -> dict[str, Any]:
    """Per-frame stage costs of one sequence, replicating jsl.sim.sequence.simulate with timers."""
    import jsl.sim  # noqa: F401  (first: it picks MUJOCO_GL, which mujoco reads at import)

    import mujoco
    import numpy as np
    from jsl.core.recording import Recording, save_recording
    from jsl.sim.build import build_model
    from jsl.sim.dataset import spec_from_row
    from jsl.sim.noise import DepthNoise, WindowFill, to_depth_mm
    from jsl.sim.perform import perform
    from jsl.sim.render import DepthRenderer
    from jsl.sim.sequence import _USER_MARGIN_M, GENERATOR_VERSION, frame_buffers, place_camera, simulate
    from jsl.sim.signs import get_sign
    from jsl.sim.skeleton import joint_visibility, world_to_sdk

    pc = time.process_time           # stage costs in CPU time (fair on a shared machine)
    config = _config(p)
    spec = spec_from_row(config, {"sign": p["signs"][0], "subject": p["subjects"][0],
                                  "distance_mm": p["distances_mm"][0], "repetition": 0})
    one_time: dict[str, float] = {}
    t = pc()
    sm = build_model(spec.subject, spec.sensor)
    one_time["build_model_s"] = pc() - t
    t = pc()
    renderer = DepthRenderer(sm.model, spec.sensor)
    one_time["renderer_init_s"] = pc() - t
    gl = _gl_info()

    def staged(T: dict[str, float], noise: Any = None) -> dict[str, Any]:
        """jsl.sim.sequence.simulate, step for step, with a timer around each step
        (with ``noise``, another implementation of the chain, in place of the spec's)."""
        chain = spec.noise if noise is None else noise
        m = sm.model
        sensor = spec.sensor
        intr = sensor.intrinsics
        t = pc()
        rng_perf, rng_depth, rng_skel = (np.random.default_rng(s)
                                         for s in np.random.SeedSequence(spec.seed).spawn(3))
        perf = spec.variation.sample(rng=rng_perf)
        sign = get_sign(spec.sign)
        qpos, ik_err = perform(sm, sign, perf, fps=sensor.fps)
        T["perform (IK)"] += pc() - t

        t = pc()
        data, background_m, cam_pos, cam_axes = place_camera(sm, renderer, spec, perf, qpos[0])
        n = len(qpos)
        depth_mm, clean_m, user, joints_world = frame_buffers(n, sensor)
        T["setup (camera, background)"] += pc() - t

        for k in range(n):
            t0 = pc()
            data.qpos[:] = qpos[k]
            mujoco.mj_kinematics(m, data)
            mujoco.mj_camlight(m, data)
            t1 = pc()
            clean = renderer.render_m(data, background_m=background_m)
            clean_m[k] = clean
            t2 = pc()
            # simulate()'s depth path step by step: the seen depth (the window fill),
            # then the rest of the chain (the input check falls in its first step).
            seen = chain.seen_depth(clean, sensor=sensor)
            ts = pc()
            if chain.steps and isinstance(chain.steps[0], WindowFill):
                T["noise: WindowFill"] += ts - t2
            out = seen
            for step, out in chain.stages(seen, sensor=sensor, rng=rng_depth, from_seen=True):
                T[f"noise: {type(step).__name__}"] += pc() - ts
                ts = pc()
            t4 = pc()
            depth_mm[k] = to_depth_mm(out)
            t5 = pc()
            user[k] = (seen < background_m - _USER_MARGIN_M) & (depth_mm[k] > 0)
            joints_world[k] = data.site_xpos[sm.joint_sites]
            t6 = pc()
            T["kinematics"] += t1 - t0
            T["render"] += t2 - t1
            T["noise: to_depth_mm"] += t5 - t4
            T["user mask + joint sites"] += t6 - t5

        t = pc()
        joints_m = world_to_sdk(joints_world, cam_pos, cam_axes)
        visible = joint_visibility(joints_m, clean_m, intr, sensor)
        t1 = pc()
        noisy_m, tracking = spec.skeleton_noise.apply(joints_m, visible, fps=sensor.fps,
                                                      rng=rng_skel)
        t2 = pc()
        meta = {
            "sign": spec.sign, "subject": spec.subject.name,
            "distance_mm": float(spec.distance_mm), "repetition": int(spec.repetition),
            "seed": int(spec.seed), "source": "simulator",
            "generator_version": GENERATOR_VERSION, "subject_dims": spec.subject.to_dict(),
            "sensor": {"name": sensor.name, "width": sensor.width, "height": sensor.height,
                       "focal_px": sensor.focal_px, "height_m": sensor.height_m,
                       "tilt_deg": sensor.tilt_deg},
            "noise": spec.noise.to_dict(), "skeleton_noise": spec.skeleton_noise.to_dict(),
            "variation": spec.variation.to_dict(), "performance": perf.to_dict(),
            "camera_pos_m": cam_pos.tolist(), "ik_error_max_mm": float(ik_err.max() * 1000),
        }
        rec = Recording(
            skeleton_m=noisy_m.astype(np.float32), tracking_state=tracking.astype(np.uint8),
            fps=sensor.fps, meta=meta, intrinsics=intr, depth_mm=depth_mm, user_mask=user,
            skeleton_clean_m=joints_m.astype(np.float32), source=f"<simulated {spec.sign}>")
        skeleton_px = intr.project(noisy_m).astype(np.float32)
        skeleton_clean_px = intr.project(joints_m).astype(np.float32)
        t3 = pc()
        T["skeleton: transform + visibility"] += t1 - t
        T["skeleton: noise"] += t2 - t1
        T["assemble recording"] += t3 - t2

        t = pc()
        save_recording(Path(p["save_dir"]) / "stage.npz", rec, skeleton_px=skeleton_px,
                       skeleton_clean_px=skeleton_clean_px)
        T["save (npz, deflate level 1)"] += pc() - t
        return {"rec": rec, "skeleton_px": skeleton_px, "qpos": qpos, "n": n}

    baseline_spec = None
    if p.get("baseline_noise"):
        # Another implementation of the same noise chain (a module file defining
        # noise_preset), timed in the same passes: before/after on the same machine.
        import dataclasses
        import importlib.util

        # Named inside jsl.sim, so that a copy of sim/noise.py finds its relative imports.
        spec_mod = importlib.util.spec_from_file_location("jsl.sim._baseline_noise",
                                                          p["baseline_noise"])
        mod = importlib.util.module_from_spec(spec_mod)
        sys.modules[spec_mod.name] = mod          # dataclasses look their module up
        spec_mod.loader.exec_module(mod)
        baseline_chain = mod.noise_preset(config.noise)
        if config.noise_scale != 1.0:
            baseline_chain = baseline_chain.scaled(config.noise_scale)
        # Its steps in this version's chain, which labels the user image as simulate()
        # does (a chain without a window fill labels it on the render itself).
        baseline_chain = DepthNoise(baseline_chain.name, baseline_chain.steps)
        baseline_spec = dataclasses.replace(spec, noise=baseline_chain)
    warm: dict[str, float] = defaultdict(float)
    t = pc()
    staged(warm)
    if baseline_spec is not None:
        staged(defaultdict(float), baseline_spec.noise)
    one_time["warmup_sequence_s"] = pc() - t
    # Timed passes: each stage's minimum over the passes (robust to interference from
    # other processes; every pass does identical work).
    passes, base_passes = [], []
    cpu0, busy0, t_all = time.process_time(), machine_busy_s(), time.perf_counter()
    load0 = os.getloadavg()[0]
    for _ in range(max(1, p.get("stage_repeats", 3))):
        T_pass: dict[str, float] = defaultdict(float)
        t = time.perf_counter()
        res = staged(T_pass)
        passes.append((time.perf_counter() - t, T_pass))
        if baseline_spec is not None:
            T_base = defaultdict(float)
            staged(T_base, baseline_spec.noise)
            base_passes.append(T_base)
    wall_all = time.perf_counter() - t_all
    own_cpu = time.process_time() - cpu0
    other_cores = max(0.0, machine_busy_s() - busy0 - own_cpu) / wall_all
    T = {k: min(tp[k] for _, tp in passes) for k in passes[0][1]}
    T_baseline = ({k: min(tp[k] for tp in base_passes) for k in base_passes[0] if
                   k.startswith("noise: ")} if base_passes else {})
    timed_total = min(w for w, _ in passes)
    n = res["n"]
    file_bytes = (Path(p["save_dir"]) / "stage.npz").stat().st_size

    # Render only vs the whole path, side by side: passes alternate over the same
    # sequence, (a) the poses' kinematics and depth renders alone (the raw render rate),
    # (b) simulate() and save_recording() (everything generation does for a sequence).
    # CPU (this process and its threads, llvmpipe's included) and wall, best pass each.
    data = mujoco.MjData(sm.model)
    side: dict[str, float] = {}

    def whole_path(key: str, spec_: Any) -> None:
        """One timed simulate() + save_recording() pass; keeps the best under ``key``."""
        c, w = time.process_time(), time.perf_counter()
        out = simulate(spec_, cache=_OneModelCache(sm, renderer))
        save_recording(Path(p["save_dir"]) / "side.npz", out.recording,
                       skeleton_px=out.skeleton_px, skeleton_clean_px=out.skeleton_clean_px)
        c, w = time.process_time() - c, time.perf_counter() - w
        side[f"{key}_cpu_s"] = min(c, side.get(f"{key}_cpu_s", math.inf))
        side[f"{key}_wall_s"] = min(w, side.get(f"{key}_wall_s", math.inf))

    for _ in range(max(1, p.get("stage_repeats", 3))):
        if baseline_spec is not None:
            whole_path("baseline", baseline_spec)
        c, w = time.process_time(), time.perf_counter()
        for q in res["qpos"]:
            data.qpos[:] = q
            mujoco.mj_kinematics(sm.model, data)
            mujoco.mj_camlight(sm.model, data)
            renderer.render_m(data)
        c, w = time.process_time() - c, time.perf_counter() - w
        side["render_cpu_s"] = min(c, side.get("render_cpu_s", math.inf))
        side["render_wall_s"] = min(w, side.get("render_wall_s", math.inf))
        whole_path("whole", spec)
    side = {k: 1000 * v / n for k, v in side.items()}          # ms per frame

    # The replicated run must be the real one: same arrays as simulate().
    simulate_s = math.inf
    for _ in range(max(1, p.get("stage_repeats", 3))):
        t = pc()
        ref = simulate(spec, cache=_OneModelCache(sm, renderer))
        simulate_s = min(simulate_s, pc() - t)
    rec = res["rec"]
    same = (np.array_equal(rec.depth_mm, ref.recording.depth_mm)
            and np.array_equal(rec.user_mask, ref.recording.user_mask)
            and np.array_equal(rec.skeleton_m, ref.recording.skeleton_m)
            and np.array_equal(rec.tracking_state, ref.recording.tracking_state)
            and np.array_equal(res["skeleton_px"], ref.skeleton_px, equal_nan=True))
    renderer.close()
    return {"sign": spec.sign, "subject": spec.subject.name, "distance_mm": spec.distance_mm,
            "resolution": p["resolution"], "n_frames": n,
            "stages_ms_per_frame": {k: 1000 * T[k] / n for k in _stage_order(list(T))},
            "baseline_noise_ms_per_frame": {k: 1000 * v / n for k, v in T_baseline.items()},
            "render_vs_whole_ms_per_frame": side, "timed_total_s": timed_total,
            "cpu_cores": own_cpu / wall_all, "other_cores": other_cores,
            "load_avg": [load0, os.getloadavg()[0]],
            "simulate_ms_per_frame": 1000 * simulate_s / n, "matches_simulate": bool(same),
            "file_mb": file_bytes / 1e6, "one_time": one_time, "gl": gl}


# --------------------------------------------------------------------------- parent


def wait_idle(max_wait_s: float, threshold_cores: float = 0.3, sample_s: float = 2.0) -> float:
    """Wait (up to ``max_wait_s``) until other processes use < ``threshold_cores``.

    Returns the busy cores of the last sample. On a shared machine, a benchmark run
    next to someone's test suite measures the test suite.
    """
    deadline = time.monotonic() + max_wait_s
    while True:
        b0 = machine_busy_s()
        time.sleep(sample_s)
        busy = (machine_busy_s() - b0) / sample_s
        if not busy >= threshold_cores or time.monotonic() >= deadline:   # NaN: no /proc
            return busy
        print(f"    machine busy ({busy:.2f} cores used by other processes), waiting ...",
              file=sys.stderr, flush=True)


def _run_child(mode: str, params: dict[str, Any], env: dict[str, str]) -> dict[str, Any]:
    cmd = [sys.executable, str(Path(__file__).resolve()), f"--_child-{mode}", json.dumps(params)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith(_RESULT_TAG):
            return json.loads(line[len(_RESULT_TAG):])
    sys.stderr.write(proc.stdout[-4000:] + proc.stderr[-4000:])
    raise SystemExit(f"benchmark child ({mode}, {params.get('resolution')}, "
                     f"workers={params.get('workers')}) failed with exit code {proc.returncode}")


def _expected_frames_per_rep(signs, n_subjects: int, n_distances: int, fps: float = 30.0) -> int:
    from jsl.sim.signs import get_sign
    per = sum(max(int(round(get_sign(s).duration_s * _MEAN_DURATION_SCALE * fps)), 1) + 1
              for s in signs)
    return per * n_subjects * n_distances


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _f(x: float, nd: int = 1) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def render_markdown(res: dict[str, Any]) -> str:
    env, cfg = res["environment"], res["config"]
    lines = [f"## Generation throughput ({res['date']})", "",
             f"- Machine: {env['cores']} cores ({env['cpu']}), MUJOCO_GL={env['mujoco_gl']}"
             f", GL renderer: {env['gl_renderer']}; LP_NUM_THREADS="
             f"{env['lp_num_threads'] or 'unset'}",
             f"- Python {env['python']}, numpy {env['numpy']}, MuJoCo {env['mujoco']}",
             f"- Workload per configuration: {len(cfg['signs'])} signs x {len(cfg['subjects'])} "
             f"subject(s) ({', '.join(cfg['subjects'])}) x {len(cfg['distances_mm'])} distance(s) "
             f"({', '.join(f'{d:g}' for d in cfg['distances_mm'])} mm) x {cfg['repetitions']} "
             f"repetition(s), seed {cfg['seed']}; {'quick' if res['quick'] else 'full'} run, "
             f"{cfg['repeat']} round(s) of runs (median shown; with several rounds, fps total also "
             f"shows min-max, and the ratios are medians of per-round ratios)", ""]
    lines += ["| resolution | procs | sequences | frames | wall s | fps total | fps steady "
              "| fps/proc (steady) | start-up s | CPU cores (ours) | CPU cores (others) "
              "| x vs 1 proc (total) | x vs 1 proc (steady) | CPU s | CPU ms/frame "
              "| load avg (start, end) |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    def spread(row: dict[str, Any]) -> str:
        lo, hi = row.get("fps_total_range", (None, None))
        return "" if len(row.get("runs", ())) < 2 else f" ({_f(lo)}-{_f(hi)})"

    for row in res["throughput"]:
        lines.append(
            f"| {row['resolution']} | {row['workers']} | {row['n_sequences']} | {row['frames']} "
            f"| {_f(row['wall_s'])} | {_f(row['fps_total'])}{spread(row)} "
            f"| {_f(row['fps_steady'])} "
            f"| {_f(row['fps_steady'] / row['workers'])} | {_f(row['startup_s'])} "
            f"| {_f(row['cpu_cores'], 2)} | {_f(row['other_cores'], 2)} "
            f"| {_f(row.get('scaling_total'), 2)} "
            f"| {_f(row.get('scaling_steady'), 2)} | {_f(row['cpu_s'])} "
            f"| {_f(row['cpu_ms_per_frame'], 2)} "
            f"| {', '.join(_f(x, 1) for x in row['load_avg'])} |")
    busy = [r for r in res["throughput"] if r["other_cores"] > 0.2]
    if busy:
        lines += ["", "Warning: other processes used > 0.2 cores during "
                  + ", ".join(f"{r['resolution']}/{r['workers']} proc" for r in busy)
                  + "; those rows under-state the throughput."]
    lines.append("")
    lines.append("Targets: the whole path >= 0.9 of the render-only rate, >= 1.8x with 2 processes "
                 "(start-up included), >= 100 frames/s per process at 320x240.")
    lines.append("")
    for t in res["targets"]:
        lines.append(f"- {t['name']}: {_f(t['value'], 2)} vs {t['target']:g} -> "
                     f"{'PASS' if t['ok'] else 'FAIL'}")
    if res["stages"]:
        lines += ["", "## Per-frame CPU cost by stage (1 process, one sequence after a warm-up; "
                  "each stage's minimum over the timed passes; CPU ms per frame)", ""]
        st = res["stages"]
        totals = [sum(s["stages_ms_per_frame"].values()) for s in st]
        head = " | ".join(f"{s['resolution']} ms/frame | %" for s in st)
        lines += [f"| stage | {head} |", "|---|" + "---:|---:|" * len(st)]
        for group, member in STAGE_GROUPS:
            cells = []
            for s, tot in zip(st, totals):
                v = sum(x for k, x in s["stages_ms_per_frame"].items() if member(k))
                cells.append(f"{_f(v, 2)} | {_f(100 * v / tot, 1)}")
            lines.append(f"| {group} | {' | '.join(cells)} |")
        lines.append("| **total** | " + " | ".join(f"**{_f(t, 2)}** | 100" for t in totals) + " |")
        lines.append("| implied frames/s (1 process) | "
                     + " | ".join(f"{_f(1000 / t)} | " for t in totals) + " |")
        lines += ["", "Detail:", ""]
        names: list[str] = []
        for s in st:
            names += [k for k in s["stages_ms_per_frame"] if k not in names]
        lines += [f"| stage | {head} |", "|---|" + "---:|---:|" * len(st)]
        for name in names:
            cells = []
            for s, tot in zip(st, totals):
                v = s["stages_ms_per_frame"].get(name, math.nan)
                cells.append(f"{_f(v, 2)} | {_f(100 * v / tot, 1)}")
            lines.append(f"| {name} | {' | '.join(cells)} |")
        lines.append("")
        for s in st:
            lines.append(
                f"- {s['resolution']}: sign {s['sign']}, {s['subject']}, {s['distance_mm']:g} mm, "
                f"{s['n_frames']} frames; simulate() itself {_f(s['simulate_ms_per_frame'], 2)} "
                f"ms/frame (without save); replicated stages match simulate(): "
                f"{'yes' if s['matches_simulate'] else 'NO'}; file {_f(s['file_mb'], 2)} MB; "
                f"one-time per worker and subject: build_model "
                f"{_f(1000 * s['one_time']['build_model_s'], 0)} ms, renderer/GL init "
                f"{_f(1000 * s['one_time']['renderer_init_s'], 0)} ms; first (warm-up) run of "
                f"the sequence {_f(s['one_time']['warmup_sequence_s'], 2)} s vs "
                f"{_f(s['timed_total_s'], 2)} s timed (best pass); CPU cores during the timed "
                f"passes: ours "
                f"{_f(s['cpu_cores'], 2)}, other processes {_f(s['other_cores'], 2)}; load "
                f"average {', '.join(_f(x, 1) for x in s['load_avg'])} (start, end)")
        for s in st:
            base = s.get("baseline_noise_ms_per_frame") or {}
            if base:
                cur = s["stages_ms_per_frame"]
                lines += ["", f"Noise steps at {s['resolution']}, the current chain against the "
                          "baseline (--baseline-noise), the same frames and timed passes "
                          "alternating (CPU ms per frame):", "",
                          "| step | baseline | current | x |", "|---|---:|---:|---:|"]
                for k in [k for k in cur if k in base]:
                    lines.append(f"| {k[len('noise: '):]} | {_f(base[k], 2)} | {_f(cur[k], 2)} "
                                 f"| {_f(base[k] / cur[k], 2)} |")
                b = sum(base[k] for k in cur if k in base)
                c = sum(cur[k] for k in cur if k in base)
                lines.append(f"| **all** | **{_f(b, 2)}** | **{_f(c, 2)}** | **{_f(b / c, 2)}** |")
        lines += ["", "Render only vs the whole path (one process, the same sequence, passes "
                  "alternating; best pass; ms per frame):", "",
                  "| resolution | render only CPU | whole path CPU | ratio (CPU) "
                  "| render only wall | whole path wall | ratio (wall) |",
                  "|---|---:|---:|---:|---:|---:|---:|"]
        for s in st:
            v = s["render_vs_whole_ms_per_frame"]
            rows = [("", "whole")] + ([(" (baseline noise)", "baseline")]
                                       if "baseline_cpu_s" in v else [])
            for label, key in rows:
                lines.append(f"| {s['resolution']}{label} | {_f(v['render_cpu_s'], 2)} "
                             f"| {_f(v[key + '_cpu_s'], 2)} "
                             f"| {_f(v['render_cpu_s'] / v[key + '_cpu_s'], 2)} "
                             f"| {_f(v['render_wall_s'], 2)} | {_f(v[key + '_wall_s'], 2)} "
                             f"| {_f(v['render_wall_s'] / v[key + '_wall_s'], 2)} |")
        lines.append("")
        lines.append("Ratio = whole-path frames/s over render-only frames/s (target >= "
                     f"{TARGET_RENDER_RATIO:g}). Whole path: simulate() (IK, renders, depth "
                     "noise, skeleton noise) and save_recording().")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="short run: 6 signs, 1 distance, >= 300 frames per configuration")
    ap.add_argument("--json", metavar="PATH", help="also write all results as JSON")
    ap.add_argument("--resolutions", default="320x240,640x480")
    ap.add_argument("--workers", default=None,
                    help="comma-separated worker counts (default: 1 and all cores)")
    ap.add_argument("--signs", default=None, help="comma-separated (default: all 14; quick: 6)")
    ap.add_argument("--subjects", default="aiko", help="comma-separated built-in subjects")
    ap.add_argument("--distances", default=None,
                    help="comma-separated mm (default 2000,2500,3000; quick 2000)")
    ap.add_argument("--min-frames", type=int, default=None,
                    help="repetitions are chosen so each configuration renders at least about "
                         "this many frames (default 2000; quick 300)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=1,
                    help="rounds of runs (each round runs every worker count once); medians "
                         "are reported, ratios are medians of per-round ratios (default 1)")
    ap.add_argument("--no-stages", action="store_true", help="skip the stage breakdown")
    ap.add_argument("--stage-sign", default="size", help="sign of the stage breakdown")
    ap.add_argument("--stage-repeats", type=int, default=3,
                    help="timed passes over the stage sequence; each stage's minimum is "
                         "reported (default 3)")
    ap.add_argument("--baseline-noise", metavar="FILE", default=None,
                    help="a Python file defining noise_preset() (e.g. an earlier version of "
                         "jsl/sim/noise.py): its chain is timed beside the current one in the "
                         "render-only vs whole-path passes")
    ap.add_argument("--tmpdir", default=None, help="where the temporary datasets go")
    ap.add_argument("--lp-threads", default=None,
                    help="set LP_NUM_THREADS (llvmpipe rasteriser threads) for the runs")
    ap.add_argument("--wait-idle", type=float, default=120.0, metavar="S",
                    help="before each run, wait up to S seconds for other processes to use "
                         "< 0.3 cores (default 120; 0 = do not wait)")
    ap.add_argument("--retries", type=int, default=2,
                    help="rerun a configuration up to this many times when other processes "
                         "used > 0.2 cores during it; the quietest run is kept (default 2)")
    ap.add_argument("--_child-generate", dest="child_generate", help=argparse.SUPPRESS)
    ap.add_argument("--_child-stages", dest="child_stages", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.child_generate or args.child_stages:
        fn, raw = (child_generate, args.child_generate) if args.child_generate else \
            (child_stages, args.child_stages)
        print(_RESULT_TAG + json.dumps(fn(json.loads(raw))), flush=True)
        return 0

    import numpy as np

    import jsl.sim  # noqa: F401  (chooses MUJOCO_GL in the environment the children inherit)
    from jsl.sim.signs import SIGN_NAMES

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    workers = [int(w) for w in args.workers.split(",")] if args.workers else \
        sorted({1, cores or 1})
    signs = args.signs.split(",") if args.signs else \
        list(SIGN_NAMES[:6] if args.quick else SIGN_NAMES)
    subjects = args.subjects.split(",")
    distances = [float(d) for d in args.distances.split(",")] if args.distances else \
        ([2000.0] if args.quick else [2000.0, 2500.0, 3000.0])
    min_frames = args.min_frames if args.min_frames is not None else (300 if args.quick else 2000)
    per_rep = _expected_frames_per_rep(signs, len(subjects), len(distances))
    repetitions = max(1, math.ceil(min_frames / per_rep))
    resolutions = args.resolutions.split(",")

    env = dict(os.environ)
    if args.lp_threads is not None:
        env["LP_NUM_THREADS"] = str(args.lp_threads)
    base = {"signs": signs, "subjects": subjects, "distances_mm": distances,
            "repetitions": repetitions, "seed": args.seed, "tmpdir": args.tmpdir}

    import mujoco
    result: dict[str, Any] = {
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "quick": args.quick,
        "config": {**base, "repeat": args.repeat, "resolutions": resolutions,
                   "workers": workers, "min_frames": min_frames},
        "environment": {"cores": cores, "cpu": _cpu_model(), "python": platform.python_version(),
                        "numpy": np.__version__, "mujoco": mujoco.__version__,
                        "mujoco_gl": env.get("MUJOCO_GL"), "gl_renderer": "n/a",
                        "lp_num_threads": env.get("LP_NUM_THREADS"),
                        "platform": platform.platform()},
        "throughput": [], "stages": [], "targets": [],
    }

    def quiet(run):
        """``run()`` after waiting for a quiet machine; redone while others were busy."""
        best = None
        for attempt in range(1 + max(0, args.retries)):
            if args.wait_idle > 0:
                wait_idle(args.wait_idle)
            out = run()
            out["attempts"] = attempt + 1
            if best is None or out["other_cores"] < best["other_cores"]:
                best = out
            if not out["other_cores"] > 0.2:
                break
            print(f"    other processes used {out['other_cores']:.2f} cores meanwhile; "
                  "running it again", file=sys.stderr, flush=True)
        return best

    if not args.no_stages:
        for res in resolutions:
            with tempfile.TemporaryDirectory(prefix="jsl-bench-stage-", dir=args.tmpdir) as d:
                print(f"[stages] {res} ...", file=sys.stderr, flush=True)
                st = quiet(lambda: _run_child("stages", {
                    **base, "signs": [args.stage_sign], "resolution": res, "save_dir": d,
                    "stage_repeats": args.stage_repeats,
                    "baseline_noise": args.baseline_noise and str(Path(args.baseline_noise)
                                                                   .resolve())}, env))
            result["stages"].append(st)
            result["environment"]["gl_renderer"] = st["gl"]["renderer"]

    for res in resolutions:
        # Rounds: every worker count once per round, so 1-proc and N-proc runs are close
        # in time and drift on a shared machine affects both; ratios are per round.
        runs: dict[int, list[dict[str, Any]]] = {w: [] for w in workers}
        for i in range(args.repeat):
            for w in workers:
                print(f"[generate] {res} workers={w} round {i + 1}/{args.repeat} ...",
                      file=sys.stderr, flush=True)
                runs[w].append(quiet(lambda: summarize_generate(
                    _run_child("generate", {**base, "resolution": res, "workers": w}, env), w)))
                r = runs[w][-1]
                print(f"    {r['frames']} frames in {r['wall_s']:.1f} s: {r['fps_total']:.1f} fps "
                      f"total, {r['fps_steady']:.1f} steady; other processes used "
                      f"{r['other_cores']:.2f} cores", file=sys.stderr, flush=True)
        for w in workers:
            rs = runs[w]
            row = {k: (statistics.median(r[k] for r in rs) if isinstance(rs[0][k], float)
                       else rs[0][k]) for k in rs[0]}
            row.update(resolution=res, workers=w, runs=rs,
                       fps_total_range=[min(r["fps_total"] for r in rs),
                                        max(r["fps_total"] for r in rs)])
            if 1 in runs:
                for key in ("total", "steady"):
                    ratios = [r[f"fps_{key}"] / o[f"fps_{key}"] for r, o in zip(rs, runs[1])]
                    row[f"scaling_{key}"] = statistics.median(ratios)
                    row[f"scaling_{key}_runs"] = ratios
            result["throughput"].append(row)
            if row["frames"] < min_frames:
                print(f"warning: {res} workers={w} rendered {row['frames']} frames, fewer than "
                      f"--min-frames {min_frames}", file=sys.stderr)

    for st in result["stages"]:
        v = st["render_vs_whole_ms_per_frame"]
        for key in ("cpu", "wall"):
            ratio = v[f"render_{key}_s"] / v[f"whole_{key}_s"]
            result["targets"].append({
                "name": f"whole path / render only at {st['resolution']}, {key.upper()}",
                "value": ratio, "target": TARGET_RENDER_RATIO,
                "ok": ratio >= TARGET_RENDER_RATIO})
    for row in result["throughput"]:
        if row["resolution"] == "320x240" and row["workers"] == 1:
            for key, label in (("fps_total", "fps per process at 320x240, 1 proc, total"),
                               ("fps_steady", "fps per process at 320x240, 1 proc, steady")):
                result["targets"].append({"name": label, "value": row[key],
                                          "target": TARGET_FPS_PER_PROC_320,
                                          "ok": row[key] >= TARGET_FPS_PER_PROC_320})
        if row["workers"] > 1 and "scaling_total" in row:
            for key in ("scaling_total", "scaling_steady"):
                result["targets"].append({
                    "name": f"scaling {row['workers']}/1 procs at {row['resolution']}, "
                            f"{key.split('_')[1]}",
                    "value": row[key], "target": TARGET_SCALING,
                    "ok": row[key] >= TARGET_SCALING})

    print(render_markdown(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
