"""``jsl``: the project's one command line program.

Subcommands: ``signs``, ``generate``, ``preview`` (simulator); ``train``,
``evaluate``, ``recognize`` (recognizer); ``evaluate-stream`` (continuous recognition);
``reproduce`` (the paper's experiment end to end); ``ablate`` (sweeps of one nuisance) and
``report`` (one HTML page). Errors are one line on stderr and exit status 2; nothing is
written half-way.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from jsl.core.sensors import NOISE_PRESETS, RESOLUTIONS, SENSORS, SKELETON_NOISE_PRESETS
from jsl.recognizer.config import PROTOCOLS, SUBSETS, SYSTEMS

__all__ = ["main"]


class CLIError(Exception):
    """A usage problem reported as ``jsl: error: ...``."""


class _HelpFormatter(argparse.HelpFormatter):
    """Adds ``(default: X)`` to an option's help when it has a default and its help does
    not already say it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if ("default" in text or default is None or default is False
                or default is argparse.SUPPRESS or not action.option_strings):
            return text
        return f"{text} (default: %(default)s)"


def _print_json(obj) -> None:
    import json
    print(json.dumps(obj, indent=2, ensure_ascii=False))


def _check_outputs(*files: str | None, folders: tuple[str | None, ...] = ()) -> None:
    """Refuse, before any work, outputs that could not be written at the end (a folder,
    device or unwritable place given as a file; a file given as a folder)."""
    from jsl.core.atomic import check_output_path
    for file in files:
        if file:
            check_output_path(file)
    for folder in folders:
        if folder:
            check_output_path(folder, folder=True)


def _csv(value: str) -> list[str]:
    return [v.strip() for v in value.split(",") if v.strip()]


def _non_negative_int(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {value!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {n}")
    return n


# Option types (argparse ``type=``): a bad value is refused while parsing, and argparse's
# message names the option, e.g. "argument --margin: expected a finite number, got 'nan'".

def _finite(value: str) -> float:
    """A finite number: NaN and infinities are refused."""
    try:
        x = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {value!r}")
    return x


def _non_negative(value: str) -> float:
    x = _finite(value)
    if x < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {value!r}")
    return x


def _positive(value: str) -> float:
    x = _finite(value)
    if x <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {value!r}")
    return x


def _list_of(item):
    """Comma-separated values each checked by ``item``; an empty list is refused."""
    def parse(value: str) -> list:
        items = _csv(value)
        if not items:
            raise argparse.ArgumentTypeError(f"expected values separated by commas, got "
                                             f"{value!r}")
        return [item(v) for v in items]
    parse.__name__ = f"list of {item.__name__}"
    return parse


#: The largest ``jsl preview --rep``.
MAX_REPETITION = 9999


def _repetition(value: str) -> int:
    """A repetition index, at most :data:`MAX_REPETITION`: ``jsl preview`` builds the
    settings of every repetition before it to reach it."""
    n = _non_negative_int(value)
    if n > MAX_REPETITION:
        raise argparse.ArgumentTypeError(f"must be 0-{MAX_REPETITION}, got {n}")
    return n


def _farther_factor(value: str) -> float:
    """A distance factor of a training copy (``--farther``): finite and at least 1."""
    x = _finite(value)
    if x < 1:
        raise argparse.ArgumentTypeError(f"each factor must be at least 1, got {value!r}")
    return x


def _farther_factors(value: str) -> list[float]:
    """``--farther``: distance factors separated by commas, or ``none`` (no copies)."""
    return [] if value.strip().lower() == "none" else _list_of(_farther_factor)(value)


def _names(value: str) -> str:
    """Comma-separated names, returned as given; a list without a name is refused."""
    _list_of(str)(value)
    return value


#: The recognizer's systems and feature subsets (``--method``, ``--features``).
METHODS: tuple[str, ...] = tuple(SYSTEMS)
FEATURES: tuple[str, ...] = SUBSETS


def _workers(value: str) -> int:
    n = _non_negative_int(value)
    return n or (os.cpu_count() or 1)


# ---------------------------------------------------------------------------- simulator

def _vocabulary(value: str | None) -> str:
    """``--vocabulary``: a built-in name as given, a folder as an absolute path."""
    from jsl.sim.signs import DEFAULT_VOCABULARY, builtin_vocabularies, resolve_vocabulary
    if value is None:
        return DEFAULT_VOCABULARY
    path = resolve_vocabulary(value)
    return value if value in builtin_vocabularies() and not Path(value).is_dir() \
        else str(path.resolve())


def _add_vocabulary_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vocabulary", help="gesture scripts: a built-in vocabulary (signs = the "
                   "14 JSL signs, the default; msrc12 = the 12 MSRC-12 gestures) or a folder "
                   "of <name>.yaml scripts with a _vocabulary.yaml")


def _cmd_signs(args: argparse.Namespace) -> None:
    from jsl.sim.signs import load_signs
    signs = load_signs(_vocabulary(args.vocabulary))
    if args.json:
        _print_json([{"name": name, "ja": sign.ja, "hands": sign.hands,
                      "duration_s": sign.duration_s, "description": sign.description}
                     for name, sign in signs.items()])
        return
    width = max(map(len, signs))
    for name, sign in signs.items():
        hands = "2 hands" if sign.hands == 2 else "1 hand "
        print(f"{name:<{width}}  {sign.ja}  {hands}  {sign.description}")


def _check_distances(option: str, distances_mm) -> None:
    """The range check of ``jsl generate`` (one function,
    :func:`~jsl.sim.dataset.check_distance_mm`), reported with the option and value."""
    from jsl.sim.dataset import check_distance_mm
    for d in distances_mm:
        try:
            check_distance_mm(d)
        except ValueError as exc:
            raise CLIError(f"{option} {d:g}: {exc}") from None


def _dataset_config(args: argparse.Namespace, **fixed):
    """The :class:`~jsl.sim.dataset.DatasetConfig` of the generation options; ``fixed``
    values (e.g. one sign for ``jsl preview``) replace the dataset-size options."""
    from jsl.sim.dataset import preset_config, resolve_subjects
    if "distances_mm" in fixed:
        _check_distances("--distance", fixed["distances_mm"])
    if getattr(args, "distances", None):
        _check_distances("--distances", args.distances)
    overrides = {
        "seed": args.seed,
        "sensor": args.sensor,
        "resolution": args.resolution,
        "noise": args.noise,
        "noise_scale": args.noise_scale,
        "skeleton_noise": args.skeleton_noise,
        "skeleton_model": args.skeleton_model,
        "variation": False if args.no_variation else None,
        "vocabulary": _vocabulary(args.vocabulary),
    }
    if fixed:
        return preset_config("quick", **overrides, **fixed)
    overrides.update({
        "signs": tuple(_csv(args.signs)) if args.signs else None,
        "distances_mm": tuple(args.distances) if args.distances else None,
        "repetitions": args.reps,
    })
    if args.subjects:
        overrides["subjects"] = resolve_subjects(_csv(args.subjects), seed=args.seed or 0)
    return preset_config(args.preset, **overrides)


def _add_dataset_options(p: argparse.ArgumentParser) -> None:
    """What a dataset holds: a preset and the options that override its values."""
    p.add_argument("--preset", default="quick", help="paper: 14 signs x 4 subjects x 3 "
                   "distances x 3 repetitions = 504 sequences; quick: 14 x 4 x 2 (2000, 3000 "
                   "mm) x 1 = 112 (default: %(default)s); the options below override its "
                   "values")
    p.add_argument("--signs", type=_names, help="comma-separated sign names (see `jsl "
                   "signs`; default: all 14)")
    p.add_argument("--subjects", type=_names, help="built-in names, a count N (first N), "
                   "or random:K (K sampled signers) (default: the four built-in subjects)")
    p.add_argument("--distances", type=_list_of(_finite), help="sensor-to-hand "
                   "distances in mm, e.g. 2000,2500,3000 (default: the preset's)")
    p.add_argument("--reps", type=_non_negative_int, help="repetitions per sign, subject and "
                   "distance (default: the preset's)")
    _add_rendering_options(p)


def _add_rendering_options(p: argparse.ArgumentParser) -> None:
    """How each sequence is rendered: shared by ``generate``, ``ablate`` and ``preview``.
    (Choices come from :mod:`jsl.core.sensors`: building the parser must not import
    the simulator.)"""
    p.add_argument("--seed", type=_non_negative_int, help="dataset seed; each sequence's "
                   "seed derives from it and the sequence's identity (default 0)")
    p.add_argument("--sensor", choices=SENSORS, help="sensor model (default kinect_v1)")
    p.add_argument("--resolution", choices=tuple(RESOLUTIONS),
                   help="depth resolution (default 320x240)")
    p.add_argument("--noise", choices=NOISE_PRESETS, help="depth noise preset: ideal, "
                   "kinect_v1 (calibrated on real Kinect v1 depth), kinect_v1_legacy (the "
                   "model before that calibration) or kinect_v2 (default kinect_v1)")
    p.add_argument("--noise-scale", type=float, help="multiply the depth noise's random "
                   "parts (default 1)")
    p.add_argument("--skeleton-noise", type=float, help="skeleton noise level (0 = clean, "
                   "1 = Kinect v1; default 1)")
    p.add_argument("--skeleton-model", choices=SKELETON_NOISE_PRESETS, help="skeleton noise "
                   "model the level scales: kinect_v1 (calibrated on real Kinect v1 skeletons) "
                   "or legacy (the model before that calibration) (default kinect_v1)")
    p.add_argument("--no-variation", action="store_true", help="perform every sign "
                   "nominally (no per-performance variation)")
    _add_vocabulary_option(p)


def _add_cluster_options(p: argparse.ArgumentParser) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--scheduler", help="address of a running dask.distributed scheduler, "
                       "e.g. tcp://HOST:8786 (every worker must see --out at the same path)")
    group.add_argument("--cluster", help="local:N starts a dask LocalCluster of N workers")


def _add_sentence_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("sentences (continuous signing, jsl.sim.sentence)")
    g.add_argument("--sentences", type=_non_negative_int, help="render N sentences per subject "
                   "(each at every distance) instead of single signs")
    g.add_argument("--sentence-length", default="2-4", help="words per sentence, MIN-MAX "
                   "(default %(default)s)")
    g.add_argument("--p-direct", type=_finite, default=0.35, help="probability of a direct "
                   "sign-to-sign transition without rest (default %(default)s)")
    g.add_argument("--p-idle", type=_finite, default=0.3, help="probability of an "
                   "idle fidget in a rest (default %(default)s)")
    g.add_argument("--p-oov", type=_finite, default=0.3, help="probability of one "
                   "out-of-vocabulary movement per sentence (default %(default)s)")


def _sentence_settings(args: argparse.Namespace):
    from jsl.sim.sentence import SentenceSettings
    lo, _, hi = args.sentence_length.partition("-")
    try:
        length = (int(lo), int(hi or lo))
    except ValueError:
        raise CLIError(f"--sentence-length must be MIN-MAX or N, got {args.sentence_length!r}") \
            from None
    if args.sentences == 0:
        raise CLIError("--sentences must be at least 1")
    return SentenceSettings(count=args.sentences, length=length, p_direct=args.p_direct,
                            p_idle=args.p_idle, p_oov=args.p_oov)


def _cmd_generate(args: argparse.Namespace) -> None:
    import time
    from dataclasses import replace

    from jsl.core.dataset import Dataset
    from jsl.sim.dataset import generate
    config = _dataset_config(args)
    if args.sentences is not None:
        config = replace(config, sentences=_sentence_settings(args))
    print(f"generating {config.n_sequences()} sequences into {args.out}", file=sys.stderr)
    t0 = time.perf_counter()
    out = generate(args.out, config, workers=args.workers, scheduler=args.scheduler,
                   cluster=args.cluster)
    elapsed_s = time.perf_counter() - t0
    ds = Dataset.open(out)
    n_frames = sum(int(r.get("n_frames", 0)) for r in ds.rows)
    print(f"{len(ds)} sequences, {n_frames} frames ({len(config.subjects)} subjects, "
          f"{len(config.distances_mm)} distances) in {_duration(elapsed_s)}", file=sys.stderr)
    print(f"wrote {Path(out) / 'manifest.json'}")


def _duration(seconds: float) -> str:
    minutes, seconds = divmod(seconds, 60)
    return f"{int(minutes)} min {seconds:.0f} s" if minutes else f"{seconds:.1f} s"


def _cmd_preview(args: argparse.Namespace) -> None:
    from jsl.sim.body import get_subject
    from jsl.sim.dataset import sequence_specs
    from jsl.sim.preview import export_point_cloud, write_animation, write_contact_sheet
    from jsl.sim.sequence import simulate

    out = Path(args.out)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise CLIError(f"{out}: --out must end in .gif or .mp4")
    _check_outputs(str(out), str(out.with_suffix(".png")), args.ply)
    # The sequence `jsl generate` would render with the same options: the last
    # repetition of a one-sign, one-subject, one-distance dataset.
    config = _dataset_config(args, signs=(args.sign,), subjects=(get_subject(args.subject),),
                             distances_mm=(args.distance,), repetitions=args.rep + 1)
    rec = simulate(sequence_specs(config)[-1]).recording
    write_animation(rec, out)
    sheet = write_contact_sheet(rec, out.with_suffix(".png"))
    print(f"wrote {out} and {sheet}")
    if args.ply:
        frame = rec.n_frames // 2 if args.frame is None else args.frame
        print(f"wrote {export_point_cloud(rec, frame, args.ply)} (frame {frame})")


# ---------------------------------------------------------------------------- real data

def _cmd_import(args: argparse.Namespace) -> None:
    from jsl.core.readers import import_dataset
    options = {}
    if args.format == "text":
        if not args.joints:
            raise CLIError("--format text needs --joints NAME,NAME,... (the column order)")
        options = {"joints": _csv(args.joints), "units": args.units,
                   "timestamp_column": args.timestamp_column, "pattern": args.pattern,
                   "fps": args.fps, "flip_x": args.flip_x}
    elif any([args.joints, args.pattern, args.timestamp_column, args.flip_x]):
        raise CLIError("--joints, --pattern, --timestamp-column and --flip-x are for --format text")
    if args.format == "ntu" and args.body:
        options["body"] = args.body
    if args.format == "msrc12" and args.missing_tags:
        options["missing_tags"] = args.missing_tags
    from tqdm.auto import tqdm

    from jsl.core.dataset import Dataset
    bars = []                              # opened once the inputs are found and checked

    def advance(done: int, total: int) -> None:
        if not bars:
            bars.append(tqdm(total=total, desc=f"import {args.format}", unit="input",
                             disable=args.quiet))
        bars[0].update(done - bars[0].n)

    try:
        out = import_dataset(args.source, args.out, format=args.format,
                             on_error="skip" if args.skip_bad else "raise",
                             overwrite=args.overwrite, progress=advance, **options)
    finally:
        for bar in bars:
            bar.close()
    ds = Dataset.open(out)
    skipped = ds.config.get("skipped", [])
    n_inputs = ds.config.get("n_inputs", len(skipped))
    print(f"imported {len(ds)} recordings from {n_inputs - len(skipped)} of {n_inputs} "
          f"inputs; skipped {len(skipped)}", file=sys.stderr)
    groups = _group_skips(skipped)
    for message, sources in groups[:10]:
        where = sources[0] if len(sources) == 1 else f"{sources[0]} and {len(sources) - 1} more"
        print(f"  skipped {len(sources)}: {message} ({where})", file=sys.stderr)
    if len(groups) > 10:
        print("  ... (every skipped input and its reason: config.skipped in the manifest)",
              file=sys.stderr)
    print(f"wrote {Path(out) / 'manifest.json'}")


def _group_skips(skipped: list[dict[str, str]]) -> list[tuple[str, list[str]]]:
    """Skipped inputs grouped by their reason (the message without the file and line it
    names, numbers aside), largest group first: ``[(first message, [sources])]``."""
    import re
    groups: dict[str, tuple[str, list[str]]] = {}
    for item in skipped:
        message = re.sub(r"^\S*?(:\d+)?: ", "", item["error"], count=1)
        key = re.sub(r"\d+", "N", message)
        groups.setdefault(key, (message, []))[1].append(item["source"])
    return sorted(groups.values(), key=lambda g: -len(g[1]))


# ---------------------------------------------------------------------------- recognizer

def _cmd_train(args: argparse.Namespace) -> None:
    if args.farther and (args.context or args.features == "skeleton"):
        raise CLIError("--farther is for the depth recognizers (not --context or --features "
                       "skeleton)")
    if args.context:                 # isolated clips plus segments of training sentences
        from jsl.recognizer.context import train_in_context
        path = train_in_context(args.dataset, args.context, args.out, method=args.method,
                                features=args.features, distance_mm=args.distance,
                                seed=args.seed, garbage=not args.no_garbage)
        print(f"wrote {path}")
        return
    from jsl.recognizer.experiment import train_model
    _check_outputs(args.out)
    if args.features == "skeleton":
        from jsl.recognizer.skeleton_eval import train_skeleton
        path = train_skeleton(args.dataset, args.out, seed=args.seed, distance_mm=args.distance,
                              params={"classifier": args.classifier or "forest"})
        print(f"wrote {path}")
        return
    if args.classifier:
        raise CLIError("--classifier is for --features skeleton")
    path = train_model(args.dataset, args.out, method=args.method, features=args.features,
                       distance_mm=args.distance, seed=args.seed,
                       farther_factors=args.farther)
    print(f"wrote {path}")


def _cmd_evaluate_skeleton(args: argparse.Namespace) -> None:
    """``jsl evaluate --features skeleton`` (LOSO) and ``jsl evaluate A --test-on B``."""
    from jsl.core.dataset import write_json_atomic
    from jsl.recognizer import skeleton_eval as se
    from jsl.recognizer.adapt import AdaptSettings
    if args.method or (args.features and args.features != ["skeleton"]):
        raise CLIError("--features skeleton and --test-on use the skeleton recognizer; "
                       "leave out --method and other --features")
    params = {"classifier": args.classifier or "forest"}
    if args.test_on:
        label_map = se.read_label_map(args.label_map) if args.label_map else None
        result = se.evaluate_transfer(args.dataset, args.test_on, label_map=label_map,
                                      seed=args.seed, params=params,
                                      shared_only=args.shared_classes_only,
                                      adapt=AdaptSettings() if args.adapt else None)
    else:
        if args.label_map or args.shared_classes_only or args.adapt:
            raise CLIError("--label-map, --shared-classes-only and --adapt are for --test-on")
        result = se.evaluate_loso(args.dataset, held_out=_csv(args.folds or ""),
                                  seed=args.seed, workers=args.workers, params=params,
                                  plots_dir=args.plots)
    print(se.format_summary(result))
    if args.json:
        write_json_atomic(args.json, result)
        print(f"wrote {args.json}")


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from tqdm.auto import tqdm

    from jsl.core.dataset import write_json_atomic
    from jsl.recognizer.experiment import evaluate, format_table
    _check_outputs(args.json, folders=(args.plots,))
    if args.test_on or args.features == ["skeleton"]:
        if args.farther:
            raise CLIError("--farther is for the depth recognizers (not --test-on or "
                           "--features skeleton)")
        _cmd_evaluate_skeleton(args)
        return
    if args.label_map or args.classifier or args.shared_classes_only or args.adapt:
        raise CLIError("--label-map, --shared-classes-only, --adapt and --classifier are for "
                       "--features skeleton / --test-on")
    finished: list[dict] = []
    partial = Path(args.json).with_suffix(".partial.json") if args.json else None

    def report(fold: dict) -> None:
        finished.append(fold)
        case = "Case 1, held out " + fold["fold"] if fold["case"] == "case1" else "Case 2"
        tqdm.write(f"{fold['method']} ({fold['features']}), {case}: "
                   f"{100 * fold['accuracy']:.1f} % of {fold['n']}", file=sys.stderr)
        if partial is not None:
            write_json_atomic(partial, {"dataset": str(Path(args.dataset).resolve()),
                                        "finished": finished})

    try:
        results = evaluate(args.dataset, methods=args.method, features=args.features,
                           protocol=args.protocol, train_distance_mm=args.distance,
                           seed=args.seed, plots_dir=args.plots, workers=args.workers,
                           held_out=_csv(args.folds) if args.folds else None, on_fold=report,
                           farther_factors=args.farther)
    except KeyboardInterrupt:
        if partial is not None and finished:
            print(f"jsl: kept the {len(finished)} finished folds in {partial}", file=sys.stderr)
        raise
    print(format_table(results))
    if args.json:
        write_json_atomic(args.json, results)
        if partial is not None:
            partial.unlink(missing_ok=True)
        print(f"wrote {args.json}")


#: The shortest clip ``jsl recognize`` labels: the shortest sign movements last about half a
#: second; a few frames are a glitch or a cut, never a sign (a model would still name one).
MIN_CLIP_S = 0.2


def _cmd_recognize(args: argparse.Namespace) -> None:
    from jsl.recognizer.model_io import load_model
    from jsl.core.recording import FrameReader, load_recording
    from jsl.core.live import CaptureFolder
    model = load_model(args.model)
    live = Path(args.sequence).is_dir()
    if live and not args.stream:
        raise CLIError(f"{args.sequence}: a capture folder is read with --stream")
    if args.stream:
        with (CaptureFolder(args.sequence) if live else FrameReader(args.sequence)) as frames:
            _recognize_stream(model, frames, args)
        return
    _check_fits_in_memory(args.sequence, _available_memory_bytes())
    rec = load_recording(args.sequence)
    if rec.n_frames < MIN_CLIP_S * rec.fps:
        raise CLIError(f"{args.sequence}: {rec.n_frames} frame(s) ({rec.n_frames / rec.fps:.2f} s) "
                       f"is too short to be a sign (at least {MIN_CLIP_S:g} s)")
    scores = model.decision_function([rec])[0]
    if not all(s < math.inf for s in scores) or not any(s > -math.inf for s in scores):
        raise CLIError(f"{args.sequence}: no sign's model gives the recording a finite "
                       f"likelihood (scores {', '.join(f'{s:g}' for s in scores[:4])}"
                       f"{', ...' if len(scores) > 4 else ''}); {args.model} names no sign")
    order = sorted(zip(model.classes_, scores), key=lambda kv: -kv[1])
    if args.json:
        _print_json({"sequence": str(args.sequence), "sign": str(order[0][0]),
                     "scores": {str(name): float(score) for name, score in order}})
        return
    print(order[0][0])
    for name, score in order:
        print(f"  {name:<10} {score:12.2f}")


#: Memory one clip takes while it is recognised, per byte of its arrays: the arrays and
#: the features' copies (an arm-feature model took 0.95 over the process's baseline on
#: 2,000 frames of 320x240, benchmarks/bench_stream_memory.py); 1.5 leaves room for the
#: hand path's crops.
_CLIP_MEMORY_FACTOR = 1.5


def _available_memory_bytes() -> int:
    """Memory the system can give this process now (``MemAvailable``), else the total."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def _check_fits_in_memory(path: str, available_bytes: int) -> None:
    """Refuse, before reading it, a clip that would take more than half of
    ``available_bytes`` when recognised as one isolated sign (``jsl recognize`` without
    ``--stream``): the machine is left room for what else runs on it."""
    from jsl.core.recording import recording_nbytes
    need = int(recording_nbytes(path) * _CLIP_MEMORY_FACTOR)
    if need > available_bytes / 2:
        raise CLIError(f"{path}: recognising it as one clip needs about {need / 2**30:.1f} GiB "
                       f"of memory, more than half of the {available_bytes / 2**30:.1f} GiB "
                       "available; --stream reads it frame by frame in a few MiB")


# ---------------------------------------------------------------------------- continuous

def _spotter_config(args: argparse.Namespace):
    from jsl.recognizer.stream import SpotterConfig
    overrides = {"split": not args.no_split, "margin_per_frame": args.margin,
                 "split_penalty": args.split_penalty, "early_frames": args.early_frames}
    return SpotterConfig(**{k: v for k, v in overrides.items() if v is not None})


def _add_spotter_options(p: argparse.ArgumentParser) -> None:
    from jsl.recognizer.stream import SpotterConfig
    g = p.add_argument_group("spotting (jsl.recognizer.stream)")
    g.add_argument("--margin", type=_finite, help="accept a sign when its HMM beats the "
                   "threshold model by this much log-likelihood per frame (default -10)")
    g.add_argument("--split-penalty", type=_non_negative, help="log-likelihood cost of a new sign "
                   f"inside one movement (default {SpotterConfig.split_penalty:g})")
    g.add_argument("--no-split", action="store_true", help="one sign per movement between "
                   "rests (no Viterbi split of direct transitions)")
    g.add_argument("--early-frames", type=_non_negative_int, help="decide a sign inside a "
                   "running movement once the boundary after it is this many frames old "
                   f"(default {SpotterConfig.early_frames}; 0: at the movement's end)")


def _recognize_stream(model, frames, args: argparse.Namespace) -> None:
    """``jsl recognize --stream``: push the frames one at a time (read lazily from
    ``frames``, a :class:`~jsl.core.recording.FrameReader` or, live, a
    :class:`~jsl.core.live.CaptureFolder`), print each decided sign."""
    from jsl.recognizer.pipeline import SignRecognizer
    from jsl.recognizer.stream import StreamRecognizer
    if not isinstance(model, SignRecognizer):
        what = ("a skeleton model recognizes isolated gestures only (no --stream)"
                if type(model).__name__ == "SkeletonRecognizer"
                else "a bare HMM classifier cannot read recordings")
        raise CLIError(f"{args.model}: {what}")
    if model.subset != "arm" and not frames.has_depth:
        raise CLIError(f"{args.sequence}: the recording has no depth frames and the model "
                       "uses hand features")
    spotter = StreamRecognizer(model, _spotter_config(args),
                               intrinsics=frames.intrinsics)
    if not args.json:
        print("sign\tstart_frame\tend_frame\tdecided_at_frame\tscore\tmargin", flush=True)
    n = 0
    with _one_thread():
        for event in spotter.iter_frames(frames):
            if args.json:                     # one JSON object per line, as decided
                import json
                print(json.dumps({"sign": str(event.sign), "start_frame": int(event.start_frame),
                                  "end_frame": int(event.end_frame),
                                  "decided_at_frame": int(event.decided_at_frame),
                                  "score": float(event.score), "margin": float(event.margin)}),
                      flush=True)
            else:
                print(f"{event.sign}\t{event.start_frame}\t{event.end_frame}\t"
                      f"{event.decided_at_frame}\t{event.score:.2f}\t{event.margin:.2f}",
                      flush=True)
            n += 1
    print(f"{n} sign(s) in {frames.n_frames} frames", file=sys.stderr)


@contextmanager
def _one_thread() -> Iterator[None]:
    """BLAS and OpenCV on one thread: per frame the matrices and images are small, and
    thread hand-offs cost more than they save (measured: p95 1.4 instead of 2.1 ms/frame);
    one core per stream, as a live sensor would get."""
    import cv2
    from threadpoolctl import threadpool_limits
    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        with threadpool_limits(1):
            yield
    finally:
        cv2.setNumThreads(before)


def _cmd_evaluate_stream(args: argparse.Namespace) -> None:
    from jsl.core.dataset import write_json_atomic
    from jsl.recognizer.stream_eval import evaluate_stream, format_stream_table
    _check_outputs(args.json)
    with _one_thread():
        results = evaluate_stream(args.model, args.dataset, config=_spotter_config(args))
    print(format_stream_table(results))
    if args.json:
        write_json_atomic(args.json, results)
        print(f"wrote {args.json}")


def _cmd_reproduce_msrc12(args: argparse.Namespace) -> None:
    """``jsl reproduce --msrc12 DIR``: real-trained LOSO, then simulator-trained, real-tested."""
    from jsl.core.dataset import write_json_atomic
    from jsl.recognizer import skeleton_eval as se
    from jsl.recognizer.adapt import AdaptSettings
    from jsl.sim.dataset import generate, preset_config, resolve_subjects
    from jsl.sim.signs import resolve_vocabulary

    out = Path(args.out)
    print("[1/3] real-trained: leave one person out", file=sys.stderr)
    loso = se.evaluate_loso(args.msrc12, seed=args.seed, workers=args.workers)
    write_json_atomic(out / "msrc12_loso.json", loso)
    config = preset_config("quick", vocabulary="msrc12", seed=args.seed,
                           subjects=resolve_subjects("random:4" if args.quick else "random:12",
                                                     seed=args.seed),
                           distances_mm=(2500.0,) if args.quick else (2500.0, 3000.0))
    data = out / "data-msrc12-sim"
    print(f"[2/3] generating {config.n_sequences()} sequences into {data}", file=sys.stderr)
    generate(data, config, workers=args.workers)
    print("[3/3] simulator-trained, real-tested", file=sys.stderr)
    labels = se.read_label_map(resolve_vocabulary("msrc12") / "_labels.yaml")
    transfer = se.evaluate_transfer(data, args.msrc12, label_map=labels, seed=args.seed,
                                    shared_only=True, adapt=AdaptSettings())
    write_json_atomic(out / "msrc12_transfer.json", transfer)
    print(se.format_summary(loso))
    print(se.format_summary(transfer))
    print(f"wrote {out / 'msrc12_loso.json'} and {out / 'msrc12_transfer.json'}")


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from contextlib import nullcontext
    if args.msrc12:
        _cmd_reproduce_msrc12(args)
        return
    from functools import partial

    from jsl.core.dataset import write_json_atomic
    from jsl.recognizer.experiment import evaluate, format_table
    from jsl.sim.dataset import generate, preset_config

    out = Path(args.out)
    config = preset_config("quick" if args.quick else "paper", seed=args.seed)
    data = out / ("data-quick" if args.quick else "data-paper")
    on_cluster = bool(args.scheduler or args.cluster)
    if on_cluster:
        from jsl.sim.distributed import connect, map_on_cluster
        session = connect(scheduler=args.scheduler, cluster=args.cluster)
    else:
        session = nullcontext()
    with session as client:
        mapper = partial(map_on_cluster, scheduler=client) if on_cluster else None
        print(f"[1/2] generating {config.n_sequences()} sequences into {data}", file=sys.stderr)
        generate(data, config, workers=args.workers, scheduler=client)
        print("[2/2] training and evaluating (Case 1 and Case 2)", file=sys.stderr)
        results = evaluate(data, methods=tuple(SYSTEMS),
                           protocol="loso", train_distance_mm=2000.0, seed=args.seed,
                           plots_dir=out / "plots", workers=args.workers, mapper=mapper)
    write_json_atomic(out / "results.json", results)
    print(format_table(results))
    if args.quick:
        def per_sign(c) -> int:               # training sequences per sign in a Case 1 fold
            return (len(c.subjects) - 1) * c.repetitions
        print(f"(quick preset: {config.n_sequences()} sequences; each Case 1 fold trains on "
              f"{per_sign(config)} sequences per sign, the paper preset's on "
              f"{per_sign(preset_config('paper'))}, so expect lower accuracies than the "
              "full run)")
    print(f"wrote {out / 'results.json'} and plots in {out / 'plots'}")


# ---------------------------------------------------------------------------- ablations, report

def _cmd_ablate(args: argparse.Namespace) -> None:
    from jsl.ablate import DEFAULT_LEVELS, SWEEPS, SWEPT_FIELD, plan, run_sweep
    if args.sweep not in SWEEPS:
        raise CLIError(f"unknown sweep {args.sweep!r}; choose from {', '.join(SWEEPS)}")
    option = {"skeleton_noise": "skeleton_noise", "noise": "noise", "resolution": "resolution",
              "distances_mm": "distances", "subjects": "subjects"}[SWEPT_FIELD[args.sweep]]
    if getattr(args, option) is not None:
        raise CLIError(f"--{option.replace('_', '-')} is what the {args.sweep} sweep varies; "
                       "give its values with --levels")
    if args.sweep == "depth-noise" and args.noise_scale is not None:
        raise CLIError("--noise-scale is what the depth-noise sweep varies (levels NAMExK)")
    base = _dataset_config(args)
    _check_distances("--train-distance", [args.train_distance])
    seeds = args.seeds if args.seeds else [base.seed]
    runs = plan(args.sweep, _csv(args.levels or DEFAULT_LEVELS[args.sweep]), base, seeds=seeds,
                train_distance_mm=args.train_distance,
                train_subjects=tuple(_csv(args.train_subjects)), per_level=args.per_level,
                methods=_csv(args.methods))
    import time
    t0 = time.perf_counter()
    done = run_sweep(args.sweep, runs, args.out, data_cache=args.data_cache,
                     workers=args.workers)
    minutes, seconds = divmod(time.perf_counter() - t0, 60)
    print(f"{args.sweep}: {len(done['computed'])} runs computed, {len(done['reused'])} reused, "
          f"{done['rendered']} sequences rendered, {int(minutes)} min {seconds:.0f} s",
          file=sys.stderr)
    print(f"wrote {done['json']}, {done['csv']} and {done['png']}")


def _cmd_report(args: argparse.Namespace) -> None:
    from jsl.report import build_report
    _check_outputs(args.out or str(Path(args.results_dir) / "report.html"))
    path = build_report(args.results_dir, dataset=args.dataset, out=args.out)
    print(f"wrote {path}")


def _add_ablation_commands(sub: argparse._SubParsersAction) -> None:
    from jsl.ablate import DEFAULT_LEVELS, SWEEPS

    p = sub.add_parser("ablate", help="sweep one nuisance, train and test at each level, plot",
                       formatter_class=_HelpFormatter,
                       description="Sweeps: " + "; ".join(f"{k} (default levels {v})"
                                                          for k, v in DEFAULT_LEVELS.items()))
    p.add_argument("sweep", metavar="SWEEP", help=", ".join(SWEEPS))
    p.add_argument("--levels", type=_names, help="comma-separated levels (default: see above)")
    p.add_argument("--out", required=True, help="results directory (SWEEP.json/.csv/.png, "
                   "points/ for resuming)")
    p.add_argument("--data-cache", help="where datasets are generated, one folder per "
                   "config hash, shared between sweeps (default OUT/data)")
    _add_dataset_options(p)
    p.add_argument("--seeds", type=_list_of(_non_negative_int),
                   help="dataset seeds, comma-separated; each is its own dataset and the error "
                   "bars pool them (default: --seed)")
    p.add_argument("--methods", type=_names, default="proposed,arm,hand,conventional",
                   help="lines to plot: proposed (arm + hand), arm, hand (proposed with arm "
                   "or hand features only), conventional (default: all four)")
    p.add_argument("--train-distance", type=_finite, default=2000.0,
                   help="training distance in mm (default %(default)s)")
    p.add_argument("--train-subjects", type=_names, default="ken,haruto",
                   help="body-size: the built-in subjects to train on (default %(default)s)")
    p.add_argument("--per-level", type=_non_negative_int, default=2,
                   help="body-size: unseen test signers per stature (default %(default)s)")
    p.add_argument("--workers", type=_workers, default="1", help="processes; 0 = all cores")
    p.set_defaults(func=_cmd_ablate)

    p = sub.add_parser("report", help="one self-contained HTML page of results, sweeps and "
                       "example frames", formatter_class=_HelpFormatter)
    p.add_argument("results_dir", metavar="RESULTS_DIR", help="holds results.json (jsl "
                   "reproduce or jsl evaluate --json), plots/ and/or sweep outputs")
    p.add_argument("--dataset", help="dataset for the example frames (default: the one "
                   "results.json names)")
    p.add_argument("--out", help="HTML file (default RESULTS_DIR/report.html)")
    p.set_defaults(func=_cmd_report)


# ---------------------------------------------------------------------------- export, show, model

def _cmd_export(args: argparse.Namespace) -> None:
    from tqdm import tqdm

    from jsl.export import export_dataset
    with tqdm(desc=f"export {args.format}", unit="rec", file=sys.stderr, disable=None) as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)
        out = export_dataset(args.dataset, args.out, format=args.format, progress=progress)
    print(f"wrote {out}")


def _cmd_show(args: argparse.Namespace) -> None:
    from jsl.core.recording import load_recording
    from jsl.sim.preview import render_frame, write_animation, write_contact_sheet
    rec = load_recording(args.file)
    if rec.depth_mm is None or rec.intrinsics is None:
        raise CLIError(f"{args.file}: has no depth frames to show")
    out = Path(args.out) if args.out else Path(Path(args.file).stem + ".gif")
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".mp4", ".png"):
        raise CLIError(f"{out}: --out must end in .gif, .mp4 or .png")
    if args.frame is not None and suffix != ".png":
        raise CLIError("--frame is for a .png picture of one frame")
    if suffix != ".png":
        write_animation(rec, out)
    elif args.frame is None:
        write_contact_sheet(rec, out, scale=2)
    else:
        import cv2

        from jsl.core.atomic import atomic_path
        img = render_frame(rec, args.frame, scale=2)
        with atomic_path(out) as tmp:
            if not cv2.imwrite(str(tmp), img):
                raise CLIError(f"{out}: cannot write PNG")
    print(f"wrote {out}")


def _model_subject(name: str, seed: int):
    import re

    from jsl.sim.body import get_subject
    from jsl.sim.dataset import resolve_subjects
    sampled = re.fullmatch(r"sampled(\d+)", name)
    if sampled:
        return resolve_subjects(f"random:{int(sampled[1]) + 1}", seed=seed)[-1]
    try:
        return get_subject(name)
    except ValueError as exc:
        raise CLIError(f"{exc} (or sampledNNN, a signer of --subjects random:K)") from None


def _cmd_model(args: argparse.Namespace) -> None:
    from jsl.sim.camera import sensor_preset
    from jsl.sim.mjcf import write_signer_mjcf
    subject = _model_subject(args.subject, args.seed)
    body, scene = write_signer_mjcf(subject, args.out, sensor=sensor_preset(args.sensor))
    print(f"wrote {body} and {scene} (python -m mujoco.viewer --mjcf {scene})")


def _add_export_commands(sub: argparse._SubParsersAction) -> None:
    from jsl.export import FORMATS

    p = sub.add_parser("export", help="write a dataset for other tools: pyskl / mmaction2 "
                       "skeleton annotations, COCO keypoints, 16-bit PNG capture folders")
    p.add_argument("dataset", help="dataset directory (jsl generate or jsl import)")
    p.add_argument("--format", required=True, choices=FORMATS,
                   help="pyskl (mmaction2 skeleton pickles), coco (keypoints on 16-bit depth PNGs) "
                   "or png16 (capture folders that jsl import --format capture reads back)")
    p.add_argument("--out", required=True, help="output folder (new or empty)")
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("show", help="draw a stored recording: depth over the body's own "
                       "range with a colour bar, skeleton on top")
    p.add_argument("file", metavar="FILE.npz", help="a sequence file")
    p.add_argument("--out", help=".gif or .mp4 (every frame) or .png (a contact sheet, or "
                   "one frame with --frame); default FILE.gif in the current folder")
    p.add_argument("--frame", type=_non_negative_int, help="with a .png --out: this frame only")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("model", help="write a signer as standalone MJCF (body file, "
                       "scene.xml, assets/) for MuJoCo's viewer and tools")
    p.add_argument("subject", help="a built-in subject (aiko, ken, haruto, daichi) or "
                   "sampledNNN (the signers of --subjects random:K with --seed)")
    p.add_argument("--out", required=True, help="body file, e.g. signer/signer.xml; "
                   "scene.xml is written beside it")
    p.add_argument("--seed", type=_non_negative_int, default=0, help="dataset seed of a "
                   "sampled subject (default %(default)s)")
    p.add_argument("--sensor", choices=SENSORS, default="kinect_v1",
                   help="the scene camera's field of view (default %(default)s)")
    p.set_defaults(func=_cmd_model)


# ---------------------------------------------------------------------------- parser

def build_parser() -> argparse.ArgumentParser:
    from jsl import __version__
    from jsl.core.readers import READERS

    parser = argparse.ArgumentParser(
        prog="jsl", formatter_class=_HelpFormatter,
        description="Simulate a Kinect v1 depth sensor and a signing humanoid, and recognise "
        "14 Japanese Sign Language words from depth frames and skeletons (Takimoto, Lee & "
        "Kanagawa 2013, reproduced).",
        epilog="`jsl COMMAND --help` shows a command's options and their defaults.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, help: str, **kwargs) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help, description=kwargs.pop("description", help),
                              formatter_class=_HelpFormatter, **kwargs)

    p = command("signs", "list the gestures of a vocabulary (default: the 14 JSL "
                "signs): name, Japanese, hands, description")
    p.add_argument("--json", action="store_true", help="print them as JSON")
    _add_vocabulary_option(p)
    p.set_defaults(func=_cmd_signs)

    p = command("generate", "render a simulated dataset")
    p.add_argument("--out", required=True, help="dataset directory (new, empty, or a "
                   "dataset to complete)")
    _add_dataset_options(p)
    _add_sentence_options(p)
    p.add_argument("--workers", type=_workers, default="1", help="processes; 0 = all cores")
    _add_cluster_options(p)
    p.set_defaults(func=_cmd_generate)

    p = command("preview", "GIF/MP4 + PNG contact sheet of one simulated sign",
                description="Renders one sequence exactly as `jsl generate` would with the "
                "same options (sign, subject, distance, repetition, seed, sensor, noise).")
    p.add_argument("sign", help="a sign name (see `jsl signs`)")
    p.add_argument("--subject", default="ken", help="a built-in subject")
    p.add_argument("--distance", type=_finite, default=2000.0, help="sensor-to-hand distance "
                   "in mm")
    p.add_argument("--rep", type=_repetition, default=0, help="repetition index "
                   "(each has its own seed and performance variation)")
    p.add_argument("--out", required=True, help="animation file, .gif or .mp4 (the contact "
                   "sheet goes beside it as .png)")
    p.add_argument("--ply", help="also export one frame as a coloured point cloud (.ply)")
    p.add_argument("--frame", type=_non_negative_int, help="frame for --ply (default: the "
                   "middle one)")
    _add_rendering_options(p)
    p.set_defaults(func=_cmd_preview)

    p = command("import", "convert real Kinect recordings into a dataset")
    p.add_argument("source", help="a file or a folder of recordings (searched recursively)")
    p.add_argument("--format", required=True, choices=tuple(READERS),
                   help="; ".join(f"{name}: {r.summary}" for name, r in READERS.items()))
    p.add_argument("--out", required=True, help="dataset directory to create")
    p.add_argument("--joints", help="text: joint names in column order (Kinect v1 or v2 "
                   "names, comma-separated)")
    p.add_argument("--units", default="m", choices=("m", "mm", "cm"),
                   help="text: unit of the coordinates")
    p.add_argument("--timestamp-column", action="store_true",
                   help="text: the first column is a timestamp or frame number")
    p.add_argument("--pattern", help="text: file-name regex with named groups sign, subject, "
                   "repetition")
    p.add_argument("--fps", type=_positive, default=30.0, help="text: frame rate")
    p.add_argument("--flip-x", action="store_true", help="text: the skeleton is mirrored")
    p.add_argument("--body", choices=("most_tracked", "most_motion", "all"),
                   help="ntu: which body to keep (default most_tracked)")
    p.add_argument("--missing-tags", choices=("error", "whole"),
                   help="msrc12: a csv without .tagstream is an error (default), or one "
                   "whole instance")
    p.add_argument("--skip-bad", action="store_true", help="leave out unreadable inputs "
                   "(listed with their reasons at the end and in the manifest) instead of "
                   "stopping at the first")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier import in --out")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_import)

    p = command("train", "train one recognizer on a dataset")
    p.add_argument("dataset", help="dataset directory (jsl generate or jsl import)")
    p.add_argument("--out", required=True, help="model file (.npz)")
    p.add_argument("--method", choices=METHODS, default="proposed",
                   help="proposed: the paper's method with this project's improvements; "
                   "proposed_paper: exactly the paper's; conventional: the 2-D baseline")
    p.add_argument("--features", choices=(*FEATURES, "skeleton"), default="both",
                   help="arm and hand features, or one of them; skeleton: the body-normalised "
                   "skeleton recognizer (jsl.recognizer.skeleton; --method does not apply)")
    p.add_argument("--classifier", choices=("forest", "hmm"), help="--features skeleton: "
                   "extremely randomised trees on time-pooled features (default) or one "
                   "left-right HMM per class")
    p.add_argument("--distance", type=_positive, default=None,
                   help="train only on this distance in mm (default: every sequence)")
    p.add_argument("--seed", type=_non_negative_int, default=0, help="HMM initialisation seed")
    p.add_argument("--context", action="append", metavar="SENTENCES",
                   help="also train on the signs cut from this sentence dataset (jsl generate "
                   "--sentences, training signers only) and a garbage model on its "
                   "out-of-vocabulary movements, for continuous recognition; repeatable")
    p.add_argument("--no-garbage", action="store_true",
                   help="with --context: no garbage model")
    p.add_argument("--farther", type=_farther_factors, metavar="K,...|none",
                   help="also train the hand stream on a copy of each training recording per "
                   "factor K (>= 1), on the pixel grid of a sensor K times as far away; none: "
                   "no copies (default: the method's own, 1.25,1.5 for proposed)")
    p.set_defaults(func=_cmd_train)

    p = command("evaluate", "Case 1 (cross-validation) and Case 2 (distance); skeleton-only "
                "leave-one-subject-out; train on one dataset and test on another",
                description="Case 1 (cross-validation at the training distance) and Case 2 "
                "(train at the training distance, test at the others). Each fold's accuracy "
                "is printed as it finishes.")
    p.add_argument("dataset", help="dataset directory (jsl generate or jsl import)")
    p.add_argument("--json", help="write the results here (and, while running, the "
                   "finished folds to NAME.partial.json)")
    p.add_argument("--test-on", metavar="DIR", help="train on DATASET (every sequence), test on "
                   "every sequence of DIR, with the skeleton recognizer (classes must overlap)")
    p.add_argument("--label-map", help="--test-on: YAML/JSON file renaming DATASET's classes "
                   "to DIR's labels")
    p.add_argument("--shared-classes-only", action="store_true", help="--test-on: test only "
                   "DIR's sequences of classes that DATASET has (default: all must be)")
    p.add_argument("--adapt", action="store_true", help="--test-on: adapt the forest to "
                   "DIR's people without their labels (per-person standardisation, "
                   "self-training on its surest predictions; reads DIR's subjects)")
    p.add_argument("--classifier", choices=("forest", "hmm"), help="skeleton recognizer: "
                   "extremely randomised trees on time-pooled features (default) or one "
                   "left-right HMM per class")
    p.add_argument("--method", choices=METHODS, action="append",
                   help="repeatable (default: all three; proposed_paper is the paper's exact "
                   "pipeline, proposed adds this project's documented improvements)")
    p.add_argument("--features", choices=(*FEATURES, "skeleton"), action="append",
                   help="repeatable (default: both; for proposed also the arm and hand "
                   "ablations); skeleton: the body-normalised skeleton recognizer alone, "
                   "leave-one-subject-out (jsl.recognizer.skeleton)")
    p.add_argument("--protocol", choices=PROTOCOLS, default="loso",
                   help="Case 1 cross-validation: leave one subject out, or k-fold over "
                   "repetitions (the paper's reading)")
    p.add_argument("--folds", type=_names, help="run only the Case 1 folds that hold out "
                   "these subjects (loso) or repetitions (kfold), comma-separated; skips Case "
                   "2 (default: every fold and Case 2); with --features skeleton: the "
                   "held-out subjects")
    p.add_argument("--distance", type=_positive, default=2000.0, help="training distance in mm")
    p.add_argument("--farther", type=_farther_factors, metavar="K,...|none",
                   help="also train every fit's hand stream on a copy of each training "
                   "recording per factor K (>= 1), on the pixel grid of a sensor K times as "
                   "far away; test sets unchanged; none: no copies (default: each method's "
                   "own, 1.25,1.5 for proposed, none for the others)")
    p.add_argument("--plots", help="directory for confusion-matrix PNGs (default: none)")
    p.add_argument("--seed", type=_non_negative_int, default=0, help="HMM initialisation seed")
    p.add_argument("--workers", type=_workers, default="0", help="processes for feature "
                   "extraction and the folds; 0 = all cores")
    p.set_defaults(func=_cmd_evaluate)

    p = command("recognize", "print the sign a model sees in a sequence file")
    p.add_argument("model", help="model file of jsl train")
    p.add_argument("sequence", help="a recording (.npz, e.g. DATASET/sequences/...), or "
                   "with --stream a capture folder being written (jsl.core.live)")
    p.add_argument("--stream", action="store_true", help="continuous recognition: feed the "
                   "frames one at a time and print each sign with its start and end frame "
                   "as soon as it is decided")
    p.add_argument("--json", action="store_true", help="print JSON: the sign and every "
                   "sign's score; with --stream one object per decided sign and line")
    _add_spotter_options(p)
    p.set_defaults(func=_cmd_recognize)

    p = command("evaluate-stream", "continuous recognition on a sentence dataset: "
                "segment P/R/F1, WER and latency per distance")
    p.add_argument("model", help="model file of jsl train")
    p.add_argument("dataset", help="made with `jsl generate --sentences N`")
    p.add_argument("--json", help="write the results (per sentence too) here")
    _add_spotter_options(p)
    p.set_defaults(func=_cmd_evaluate_stream)

    p = command("reproduce", "generate -> train -> evaluate: the paper's Table IV")
    p.add_argument("--quick", action="store_true", help="the quick preset (112 sequences: "
                   "4 signers, 2000 and 3000 mm, one repetition) instead of the paper's (504)")
    p.add_argument("--out", default="results", help="output directory")
    p.add_argument("--workers", type=_workers, default="0", help="processes; 0 = all cores")
    p.add_argument("--seed", type=_non_negative_int, default=0, help="dataset and HMM seed")
    p.add_argument("--msrc12", metavar="DIR", help="instead: the MSRC-12 experiments on DIR "
                   "(made by `jsl import --format msrc12`): leave-one-person-out, then train "
                   "on simulated msrc12 gestures and test on DIR (adapted to DIR's people "
                   "as `jsl evaluate --adapt` does)")
    _add_cluster_options(p)
    p.set_defaults(func=_cmd_reproduce)

    _add_ablation_commands(sub)
    _add_export_commands(sub)
    return parser


_python_showwarning = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning of this project (about the input, e.g.
    :class:`~jsl.core.readers.RealDataWarning`, or a stale temporary folder removed) as
    one line ``jsl: warning: ...``; any other as Python shows it."""
    if category.__module__.split(".")[0] == "jsl":
        print(f"jsl: warning: {' '.join(str(message).split())}", file=file or sys.stderr)
    else:
        _python_showwarning(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    from jsl.core.workers import Terminated, stop_on_sigterm
    args = build_parser().parse_args(argv)
    try:
        with stop_on_sigterm(), warnings.catch_warnings():
            warnings.showwarning = _show_warning
            args.func(args)
    except KeyboardInterrupt as exc:
        print("jsl: interrupted", file=sys.stderr)
        return 143 if isinstance(exc, Terminated) else 130
    except (CLIError, ValueError, OSError, KeyError, RuntimeError) as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
        print(f"jsl: error: {' '.join(str(message).split())}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
