"""``jsl``: the project's one command line program.

Subcommands: ``signs``, ``generate``, ``preview`` (simulator); ``train``,
``evaluate``, ``recognize`` (recognizer); ``evaluate-stream`` (continuous recognition);
``reproduce`` (the paper's experiment end to end); ``ablate`` (sweeps of one nuisance) and
``report`` (one HTML page). Errors are one line on stderr and exit status 2; nothing is
written half-way.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["main"]


class CLIError(Exception):
    """A usage problem reported as ``jsl: error: ...``."""


def _csv(value: str) -> list[str]:
    return [v.strip() for v in value.split(",") if v.strip()]


def _floats(value: str) -> list[float]:
    try:
        return [float(v) for v in _csv(value)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, got {value!r}")


def _non_negative_int(value: str) -> int:
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {value!r}") from None
    if n < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {n}")
    return n


def _workers(value: str) -> int:
    n = _non_negative_int(value)
    return n or (os.cpu_count() or 1)


# ---------------------------------------------------------------------------- simulator

def _cmd_signs(args: argparse.Namespace) -> None:
    from jsl.sim.signs import load_signs
    signs = load_signs()
    width = max(map(len, signs))
    for name, sign in signs.items():
        hands = "2 hands" if sign.hands == 2 else "1 hand "
        print(f"{name:<{width}}  {sign.ja}  {hands}  {sign.description}")


def _dataset_config(args: argparse.Namespace):
    from jsl.sim.dataset import preset_config, resolve_subjects
    overrides = {
        "signs": tuple(_csv(args.signs)) if args.signs else None,
        "distances_mm": tuple(args.distances) if args.distances else None,
        "repetitions": args.reps,
        "seed": args.seed,
        "sensor": args.sensor,
        "resolution": args.resolution,
        "noise": args.noise,
        "noise_scale": args.noise_scale,
        "skeleton_noise": args.skeleton_noise,
        "variation": False if args.no_variation else None,
    }
    if args.subjects:
        overrides["subjects"] = resolve_subjects(_csv(args.subjects), seed=args.seed or 0)
    return preset_config(args.preset, **overrides)


def _add_generation_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="quick", help="paper (504 sequences) or quick "
                   "(default: %(default)s); the options below override its values")
    p.add_argument("--signs", help="comma-separated sign names (see `jsl signs`)")
    p.add_argument("--subjects", help="built-in names, a count N (first N), or random:K")
    p.add_argument("--distances", type=_floats, help="sensor-to-hand distances in mm, e.g. "
                   "2000,2500,3000")
    p.add_argument("--reps", type=_non_negative_int, help="repetitions per sign, subject and "
                   "distance")
    p.add_argument("--seed", type=_non_negative_int, help="dataset seed (default 0)")
    p.add_argument("--sensor", choices=("kinect_v1", "kinect_v2"), help="default kinect_v1")
    p.add_argument("--resolution", choices=("320x240", "640x480", "512x424"),
                   help="depth resolution (default 320x240)")
    p.add_argument("--noise", help="depth noise preset: ideal, kinect_v1 (default), kinect_v2")
    p.add_argument("--noise-scale", type=float, help="multiply the depth noise's random parts")
    p.add_argument("--skeleton-noise", type=float, help="skeleton noise level (0 = clean, "
                   "1 = Kinect v1 default)")
    p.add_argument("--no-variation", action="store_true", help="perform every sign nominally")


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
    g.add_argument("--p-direct", type=float, default=0.35, help="probability of a direct "
                   "sign-to-sign transition without rest (default %(default)s)")
    g.add_argument("--p-idle", type=float, default=0.3, help="probability of an idle fidget "
                   "in a rest (default %(default)s)")
    g.add_argument("--p-oov", type=float, default=0.3, help="probability of one "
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
    from dataclasses import replace

    from jsl.sim.dataset import generate
    config = _dataset_config(args)
    if args.sentences is not None:
        config = replace(config, sentences=_sentence_settings(args))
    print(f"generating {config.n_sequences()} sequences into {args.out}", file=sys.stderr)
    generate(args.out, config, workers=args.workers, scheduler=args.scheduler,
             cluster=args.cluster)
    print(f"wrote {Path(args.out) / 'manifest.json'}")


def _cmd_preview(args: argparse.Namespace) -> None:
    from jsl.sim.body import get_subject
    from jsl.sim.camera import sensor_preset
    from jsl.sim.dataset import sequence_seed
    from jsl.sim.noise import noise_preset
    from jsl.sim.perform import Variation
    from jsl.sim.preview import export_point_cloud, write_animation, write_contact_sheet
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.signs import get_sign
    from jsl.sim.skeleton_noise import SkeletonNoise

    get_sign(args.sign)
    subject = get_subject(args.subject)
    out = Path(args.out)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise CLIError(f"{out}: --out must end in .gif or .mp4")
    spec = SequenceSpec(
        sign=args.sign, subject=subject, distance_mm=args.distance, repetition=args.rep,
        seed=sequence_seed(args.seed, args.sign, subject.name, args.distance, args.rep),
        sensor=sensor_preset("kinect_v1", args.resolution), noise=noise_preset(args.noise),
        skeleton_noise=SkeletonNoise(level=args.skeleton_noise),
        variation=Variation(enabled=not args.no_variation))
    rec = simulate(spec).recording
    write_animation(rec, out)
    sheet = write_contact_sheet(rec, out.with_suffix(".png"))
    print(f"wrote {out} and {sheet}")
    if args.ply:
        frame = rec.n_frames // 2 if args.frame is None else args.frame
        print(f"wrote {export_point_cloud(rec, frame, args.ply)} (frame {frame})")


# ---------------------------------------------------------------------------- real data

def _cmd_import(args: argparse.Namespace) -> None:
    from jsl.core.readers.importers import import_dataset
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
    out = import_dataset(args.source, args.out, format=args.format,
                         on_error="skip" if args.skip_bad else "raise",
                         overwrite=args.overwrite, **options)
    print(f"wrote {Path(out) / 'manifest.json'}")


# ---------------------------------------------------------------------------- recognizer

def _cmd_train(args: argparse.Namespace) -> None:
    from jsl.recognizer.experiment import train_model
    path = train_model(args.dataset, args.out, method=args.method, features=args.features,
                       distance_mm=args.distance, seed=args.seed)
    print(f"wrote {path}")


def _cmd_evaluate(args: argparse.Namespace) -> None:
    from jsl.recognizer.experiment import evaluate, format_table
    results = evaluate(args.dataset, methods=args.method, features=args.features,
                       protocol=args.protocol, train_distance_mm=args.distance, seed=args.seed,
                       plots_dir=args.plots, workers=args.workers)
    print(format_table(results))
    if args.json:
        from jsl.core.dataset import write_json_atomic
        write_json_atomic(args.json, results)
        print(f"wrote {args.json}")


def _cmd_recognize(args: argparse.Namespace) -> None:
    from jsl.recognizer.model_io import load_model
    from jsl.core.recording import load_recording
    model = load_model(args.model)
    rec = load_recording(args.sequence)
    if args.stream:
        _recognize_stream(model, rec, args)
        return
    scores = model.decision_function([rec])[0]
    order = sorted(zip(model.classes_, scores), key=lambda kv: -kv[1])
    print(order[0][0])
    for name, score in order:
        print(f"  {name:<10} {score:12.2f}")


# ---------------------------------------------------------------------------- continuous

def _spotter_config(args: argparse.Namespace):
    from jsl.recognizer.stream import SpotterConfig
    overrides = {"split": not args.no_split, "margin_per_frame": args.margin,
                 "split_penalty": args.split_penalty, "early_frames": args.early_frames}
    return SpotterConfig(**{k: v for k, v in overrides.items() if v is not None})


def _add_spotter_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("spotting (jsl.recognizer.stream)")
    g.add_argument("--margin", type=float, help="accept a sign when its HMM beats the "
                   "threshold model by this much log-likelihood per frame (default -10)")
    g.add_argument("--split-penalty", type=float, help="log-likelihood cost of a new sign "
                   "inside one movement (default 400)")
    g.add_argument("--no-split", action="store_true", help="one sign per movement between "
                   "rests (no Viterbi split of direct transitions)")
    g.add_argument("--early-frames", type=_non_negative_int, help="decide a sign inside a "
                   "running movement once the boundary after it is this many frames old "
                   "(default 0: at the movement's end; lower latency, lower accuracy)")


def _recognize_stream(model, rec, args: argparse.Namespace) -> None:
    """``jsl recognize --stream``: push the frames one at a time, print each decided sign."""
    from jsl.recognizer.pipeline import SignRecognizer
    from jsl.recognizer.stream import StreamRecognizer
    if not isinstance(model, SignRecognizer):
        raise CLIError(f"{args.model}: a bare HMM classifier cannot read recordings")
    if model.features != "arm" and rec.depth_mm is None:
        raise CLIError(f"{args.sequence}: the recording has no depth frames and the model "
                       "uses hand features")
    spotter = StreamRecognizer(model, _spotter_config(args), intrinsics=rec.intrinsics)
    print("sign\tstart_frame\tend_frame\tdecided_at_frame\tscore\tmargin", flush=True)
    n = 0
    with _one_thread():
        for event in spotter.iter_events(rec):
            print(f"{event.sign}\t{event.start_frame}\t{event.end_frame}\t"
                  f"{event.decided_at_frame}\t{event.score:.2f}\t{event.margin:.2f}",
                  flush=True)
            n += 1
    print(f"{n} sign(s) in {rec.n_frames} frames", file=sys.stderr)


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
    with _one_thread():
        results = evaluate_stream(args.model, args.dataset, config=_spotter_config(args))
    print(format_stream_table(results))
    if args.json:
        write_json_atomic(args.json, results)
        print(f"wrote {args.json}")


def _cmd_reproduce(args: argparse.Namespace) -> None:
    from contextlib import nullcontext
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
        results = evaluate(data, methods=("proposed", "proposed_paper", "conventional"),
                           protocol="loso", train_distance_mm=2000.0, seed=args.seed,
                           plots_dir=out / "plots", workers=args.workers, mapper=mapper)
    write_json_atomic(out / "results.json", results)
    print(format_table(results))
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
    path = build_report(args.results_dir, dataset=args.dataset, out=args.out)
    print(f"wrote {path}")


def _add_ablation_commands(sub: argparse._SubParsersAction) -> None:
    from jsl.ablate import DEFAULT_LEVELS, SWEEPS

    p = sub.add_parser("ablate", help="sweep one nuisance, train and test at each level, plot",
                       description="Sweeps: " + "; ".join(f"{k} (default levels {v})"
                                                          for k, v in DEFAULT_LEVELS.items()))
    p.add_argument("sweep", metavar="SWEEP", help=", ".join(SWEEPS))
    p.add_argument("--levels", help="comma-separated levels (default: see above)")
    p.add_argument("--out", required=True, help="results directory (SWEEP.json/.csv/.png, "
                   "points/ for resuming)")
    p.add_argument("--data-cache", help="where datasets are generated, one folder per "
                   "config hash, shared between sweeps (default OUT/data)")
    _add_generation_options(p)
    p.add_argument("--seeds", type=lambda v: [_non_negative_int(x) for x in _csv(v)],
                   help="dataset seeds, comma-separated; each is its own dataset and the error "
                   "bars pool them (default: --seed)")
    p.add_argument("--methods", default="proposed,arm,hand,conventional",
                   help="lines to plot: proposed (arm + hand), arm, hand (proposed with arm "
                   "or hand features only), conventional (default: all four)")
    p.add_argument("--train-distance", type=float, default=2000.0,
                   help="training distance in mm (default %(default)s)")
    p.add_argument("--train-subjects", default="ken,haruto",
                   help="body-size: the built-in subjects to train on (default %(default)s)")
    p.add_argument("--per-level", type=_non_negative_int, default=2,
                   help="body-size: unseen test signers per stature (default %(default)s)")
    p.add_argument("--workers", type=_workers, default=1, help="processes; 0 = all cores")
    p.set_defaults(func=_cmd_ablate)

    p = sub.add_parser("report", help="one self-contained HTML page of results, sweeps and "
                       "example frames")
    p.add_argument("results_dir", metavar="RESULTS_DIR", help="holds results.json (jsl "
                   "reproduce or jsl evaluate --json), plots/ and/or sweep outputs")
    p.add_argument("--dataset", help="dataset for the example frames (default: the one "
                   "results.json names)")
    p.add_argument("--out", help="HTML file (default RESULTS_DIR/report.html)")
    p.set_defaults(func=_cmd_report)


# ---------------------------------------------------------------------------- parser

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jsl", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("signs", help="list the 14 signs")
    p.set_defaults(func=_cmd_signs)

    p = sub.add_parser("generate", help="render a simulated dataset")
    p.add_argument("--out", required=True, help="dataset directory (new, empty, or a "
                   "dataset to complete)")
    _add_generation_options(p)
    _add_sentence_options(p)
    p.add_argument("--workers", type=_workers, default=1, help="processes; 0 = all cores")
    _add_cluster_options(p)
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser("preview", help="GIF/MP4 + PNG contact sheet of one simulated sign")
    p.add_argument("sign")
    p.add_argument("--subject", default="ken")
    p.add_argument("--distance", type=float, default=2000.0, help="mm (default %(default)s)")
    p.add_argument("--out", required=True, help="animation file, .gif or .mp4")
    p.add_argument("--ply", help="also export one frame as a coloured point cloud")
    p.add_argument("--frame", type=_non_negative_int, help="frame for --ply (default: middle)")
    p.add_argument("--rep", type=_non_negative_int, default=0)
    p.add_argument("--seed", type=_non_negative_int, default=0)
    p.add_argument("--resolution", default="320x240", choices=("320x240", "640x480"))
    p.add_argument("--noise", default="kinect_v1")
    p.add_argument("--skeleton-noise", type=float, default=1.0)
    p.add_argument("--no-variation", action="store_true")
    p.set_defaults(func=_cmd_preview)

    p = sub.add_parser("import", help="convert real Kinect recordings into a dataset")
    p.add_argument("source", help="a file or a folder of recordings")
    p.add_argument("--format", required=True, choices=("capture", "msrc12", "ntu", "text"))
    p.add_argument("--out", required=True, help="dataset directory to create")
    p.add_argument("--joints", help="text: joint names in column order (Kinect v1 or v2 names)")
    p.add_argument("--units", default="m", choices=("m", "mm", "cm"), help="text: coordinates")
    p.add_argument("--timestamp-column", action="store_true",
                   help="text: the first column is a timestamp or frame number")
    p.add_argument("--pattern", help="text: file-name regex with named groups sign, subject, "
                   "repetition")
    p.add_argument("--fps", type=float, default=30.0, help="text: frame rate (default 30)")
    p.add_argument("--flip-x", action="store_true", help="text: the skeleton is mirrored")
    p.add_argument("--body", choices=("most_tracked", "most_motion", "all"),
                   help="ntu: which body to keep (default most_tracked)")
    p.add_argument("--missing-tags", choices=("error", "whole"),
                   help="msrc12: a csv without .tagstream is an error, or one whole instance")
    p.add_argument("--skip-bad", action="store_true", help="leave out unreadable inputs "
                   "(listed in the manifest) instead of stopping")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier import in --out")
    p.set_defaults(func=_cmd_import)

    methods = ("proposed", "proposed_paper", "conventional")
    feats = ("both", "arm", "hand")
    p = sub.add_parser("train", help="train one recognizer on a dataset")
    p.add_argument("dataset")
    p.add_argument("--out", required=True, help="model file (.npz)")
    p.add_argument("--method", choices=methods, default="proposed")
    p.add_argument("--features", choices=feats, default="both")
    p.add_argument("--distance", type=float, default=None,
                   help="train only on this distance in mm (default: every sequence)")
    p.add_argument("--seed", type=_non_negative_int, default=0)
    p.set_defaults(func=_cmd_train)

    p = sub.add_parser("evaluate", help="Case 1 (cross-validation) and Case 2 (distance)")
    p.add_argument("dataset")
    p.add_argument("--json", help="write the results here")
    p.add_argument("--method", choices=methods, action="append",
                   help="repeatable (default: all three; proposed_paper is the paper's exact "
                   "pipeline, proposed adds this project's documented improvements)")
    p.add_argument("--features", choices=feats, action="append",
                   help="repeatable (default: both; for proposed also the arm and hand "
                   "ablations)")
    p.add_argument("--protocol", choices=("loso", "kfold"), default="loso",
                   help="Case 1 cross-validation: leave one subject out, or k-fold over "
                   "repetitions (the paper's reading)")
    p.add_argument("--distance", type=float, default=2000.0, help="training distance in mm")
    p.add_argument("--plots", help="directory for confusion-matrix PNGs")
    p.add_argument("--seed", type=_non_negative_int, default=0)
    p.add_argument("--workers", type=_workers, default="0",
                   help="processes for feature extraction and the folds (default 0 = all "
                   "cores)")
    p.set_defaults(func=_cmd_evaluate)

    p = sub.add_parser("recognize", help="print the sign a model sees in a sequence file")
    p.add_argument("model")
    p.add_argument("sequence")
    p.add_argument("--stream", action="store_true", help="continuous recognition: feed the "
                   "frames one at a time and print each sign with its start and end frame "
                   "as soon as it is decided")
    _add_spotter_options(p)
    p.set_defaults(func=_cmd_recognize)

    p = sub.add_parser("evaluate-stream", help="continuous recognition on a sentence dataset: "
                       "segment P/R/F1, WER and latency per distance")
    p.add_argument("model")
    p.add_argument("dataset", help="made with `jsl generate --sentences N`")
    p.add_argument("--json", help="write the results (per sentence too) here")
    _add_spotter_options(p)
    p.set_defaults(func=_cmd_evaluate_stream)

    p = sub.add_parser("reproduce", help="generate -> train -> evaluate: the paper's Table IV")
    p.add_argument("--quick", action="store_true", help="a small version (for CI)")
    p.add_argument("--out", default="results", help="output directory (default %(default)s)")
    p.add_argument("--workers", type=_workers, default="0", help="processes (0 = all cores)")
    p.add_argument("--seed", type=_non_negative_int, default=0)
    _add_cluster_options(p)
    p.set_defaults(func=_cmd_reproduce)

    _add_ablation_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except KeyboardInterrupt:
        print("jsl: interrupted", file=sys.stderr)
        return 130
    except (CLIError, ValueError, OSError, KeyError, RuntimeError) as exc:
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else str(exc)
        print(f"jsl: error: {' '.join(str(message).split())}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
