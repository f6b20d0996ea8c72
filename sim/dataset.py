"""Datasets: many simulated sequences, deterministic, atomic, resumable and parallel.

A :class:`DatasetConfig` names the signs, subjects, distances and repetitions and
the sensor/noise settings. :func:`generate` renders every sequence it lacks into
``DIR/sequences/`` (one ``.npz`` each, written to a temporary name and renamed) and
writes ``DIR/manifest.json`` last (the format: :mod:`jsl.core.dataset`).

Determinism: sequence seeds derive from ``(seed, sign, subject, distance,
repetition)`` through ``numpy.random.SeedSequence``, so the arrays do not depend
on the worker count or on the order of work, and one sequence can be regenerated
from its manifest row alone (:func:`spec_from_row`).

Resuming: ``DIR/.jsl-dataset.json`` records the config when generation starts. A
re-run with the same config skips the sequences whose files exist (a file exists
only once complete); another config, or a non-empty folder that is no dataset, is
refused with a one-line error. Once every sequence is written, the temporary files that
dead writers (a killed worker or client) left for this dataset's sequences are deleted
and the manifest is written (by this process only).

Parallel work: ``workers`` processes on this machine, or one task per sequence on a
dask.distributed cluster (``scheduler=`` / ``cluster=``, :mod:`jsl.sim.distributed`). A task
may run twice (retries, lost workers); that is harmless, as each file's content is
deterministic and files are replaced atomically, so a dataset never holds a corrupt
or duplicate sequence.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
import zipfile
import zlib
from collections.abc import Callable, Sequence
from contextlib import ExitStack, closing
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from jsl.core.dataset import MANIFEST_NAME, DatasetError, read_manifest, write_json_atomic, \
    write_manifest
from jsl.core.recording import RecordingError, load_recording, save_recording

from .body import SUBJECTS, Anthropometry, sample_subject
from .camera import DepthSensor, sensor_preset
from .distributed import _fault_point, connect, imap_unordered, thread_cache
from .noise import noise_preset
from .perform import Variation
from .sentence import SentenceSettings, SentenceSpec, sentence_spec, simulate_sentence
from .sequence import GENERATOR_VERSION, SequenceSpec, simulate
from .signs import DEFAULT_VOCABULARY, SignSpecError, load_signs
from .skeleton_noise import SKELETON_NOISE_PRESETS, SkeletonNoise

__all__ = ["DatasetConfig", "PRESETS", "preset_config", "generate", "sequence_seed",
           "sequence_specs", "spec_from_row", "resolve_subjects", "GenerationError",
           "GenerationWarning", "MIN_DISTANCE_MM", "MAX_DISTANCE_MM", "check_distance_mm"]

MIN_DISTANCE_MM, MAX_DISTANCE_MM = 800.0, 4000.0
_MARKER = ".jsl-dataset.json"


class GenerationError(ValueError):
    """Bad generation settings or output folder; the message is one line."""


class GenerationWarning(UserWarning):
    """A kept sequence file of an interrupted run failed its check and is rendered again."""


def check_distance_mm(distance_mm: float) -> float:
    """``distance_mm`` if a sequence can be rendered there (the sensor's range,
    :data:`MIN_DISTANCE_MM`-:data:`MAX_DISTANCE_MM`; NaN is refused), else
    :class:`GenerationError`. The one range check of ``jsl generate`` and ``jsl preview``."""
    if not MIN_DISTANCE_MM <= distance_mm <= MAX_DISTANCE_MM:
        raise GenerationError(f"distance {distance_mm:g} mm is outside the sensor's range "
                              f"{MIN_DISTANCE_MM:g}-{MAX_DISTANCE_MM:g} mm")
    return distance_mm


@dataclass(frozen=True)
class DatasetConfig:
    """What to generate. ``subjects`` holds full anthropometry, so sampled ones are kept.

    ``vocabulary``: the gesture scripts (a built-in name or a folder,
    :func:`jsl.sim.signs.resolve_vocabulary`); ``signs`` are names of its scripts.
    """

    signs: tuple[str, ...]
    subjects: tuple[Anthropometry, ...]
    distances_mm: tuple[float, ...]
    repetitions: int
    seed: int = 0
    sensor: str = "kinect_v1"
    resolution: str = "320x240"
    noise: str = "kinect_v1"
    noise_scale: float = 1.0
    skeleton_noise: float = 1.0
    #: The tracker noise model that ``skeleton_noise`` scales
    #: (:meth:`~jsl.sim.skeleton_noise.SkeletonNoise.preset`): ``"kinect_v1"`` (calibrated)
    #: or ``"legacy"`` (the model before the calibration).
    skeleton_model: str = "kinect_v1"
    variation: bool = True
    #: Sentences instead of single signs (:mod:`jsl.sim.sentence`): ``count`` per subject,
    #: each rendered at every distance; ``repetitions`` is then unused.
    sentences: SentenceSettings | None = None
    vocabulary: str = DEFAULT_VOCABULARY

    def __post_init__(self) -> None:
        if not self.signs:
            raise GenerationError("no signs selected")
        try:
            known = load_signs(self.vocabulary)
        except SignSpecError as exc:
            raise GenerationError(str(exc)) from None
        unknown = [s for s in self.signs if s not in known]
        if unknown:
            raise GenerationError(f"unknown sign {unknown[0]!r} in vocabulary "
                                  f"{self.vocabulary}; signs: {', '.join(known)}")
        if not self.subjects:
            raise GenerationError("no subjects selected")
        names = [s.name for s in self.subjects]
        if len(set(names)) != len(names):
            raise GenerationError(f"subject names must be unique, got {', '.join(names)}")
        for what, values in (("sign", self.signs), ("distance", self.distances_mm)):
            repeated = sorted({v for v in values if list(values).count(v) > 1}, key=str)
            if repeated:
                raise GenerationError(f"{what} {repeated[0]!r} is given twice (each "
                                      "recording would be listed twice)")
        if not self.distances_mm:
            raise GenerationError("no distances selected")
        for d in self.distances_mm:
            check_distance_mm(d)
        if self.repetitions < 1:
            raise GenerationError(f"repetitions must be at least 1, got {self.repetitions}")
        if self.seed < 0:
            raise GenerationError(f"seed must be non-negative, got {self.seed}")
        if not (self.noise_scale >= 0 and self.skeleton_noise >= 0):     # also NaN
            raise GenerationError(f"noise levels must be non-negative numbers, got "
                                  f"--noise-scale {self.noise_scale}, --skeleton-noise "
                                  f"{self.skeleton_noise}")
        if self.skeleton_model not in SKELETON_NOISE_PRESETS:
            raise GenerationError(f"unknown skeleton-noise model {self.skeleton_model!r}; "
                                  f"models: {', '.join(SKELETON_NOISE_PRESETS)}")
        self.sensor_model()          # validates sensor and resolution
        noise_preset(self.noise)     # validates the noise preset

    def sensor_model(self) -> DepthSensor:
        try:
            return sensor_preset(self.sensor, self.resolution)
        except ValueError as exc:
            raise GenerationError(str(exc)) from None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["subjects"] = [s.to_dict() for s in self.subjects]
        d["signs"] = list(self.signs)
        d["distances_mm"] = [float(x) for x in self.distances_mm]
        if self.sentences is None:
            del d["sentences"]                 # single-sign configs read as before
        else:
            d["sentences"] = self.sentences.to_dict()
        if self.vocabulary == DEFAULT_VOCABULARY:
            del d["vocabulary"]                # JSL configs read as before
        if self.skeleton_model == "kinect_v1":
            del d["skeleton_model"]            # configs (and their hashes) read as before
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> DatasetConfig:
        d = dict(d)
        d["subjects"] = tuple(Anthropometry(**s) for s in d["subjects"])
        d["signs"] = tuple(d["signs"])
        d["distances_mm"] = tuple(float(x) for x in d["distances_mm"])
        if d.get("sentences") is not None:
            d["sentences"] = SentenceSettings.from_dict(d["sentences"])
        return cls(**d)

    def n_sequences(self) -> int:
        if self.sentences is not None:
            return self.sentences.count * len(self.subjects) * len(self.distances_mm)
        return len(self.signs) * len(self.subjects) * len(self.distances_mm) * self.repetitions


#: Named dataset sizes. ``paper``: the paper's protocol (14 x 4 x 3 x 3 = 504 sequences).
#: ``quick``: 14 signs x 4 subjects x 2 distances x 1 repetition = 112 sequences: all four
#: signers, so that leave-one-subject-out trains on three bodies (with two, each fold
#: trained on one body and the accuracies said little), one repetition to stay small.
#: ``signs: None`` means every gesture of the vocabulary.
PRESETS: dict[str, dict[str, Any]] = {
    "paper": {"signs": None, "subjects": tuple(SUBJECTS),
              "distances_mm": (2000.0, 2500.0, 3000.0), "repetitions": 3},
    "quick": {"signs": None, "subjects": tuple(SUBJECTS),
              "distances_mm": (2000.0, 3000.0), "repetitions": 1},
}


def resolve_subjects(spec: str | Sequence[str], *, seed: int) -> tuple[Anthropometry, ...]:
    """Subjects from built-in names, a count N (the first N built-ins) or ``random:K``.

    ``random:K`` draws K new subjects (:func:`jsl.sim.body.sample_subject`) from ``seed``.
    """
    items = [spec] if isinstance(spec, str) else list(spec)
    out: list[Anthropometry] = []
    for item in items:
        item = item.strip()
        if item.isdigit():
            n = int(item)
            if not 1 <= n <= len(SUBJECTS):
                raise GenerationError(f"subject count must be 1-{len(SUBJECTS)}, got {n}")
            out += list(SUBJECTS.values())[:n]
        elif item.startswith("random:"):
            k = item.split(":", 1)[1]
            if not k.isdigit() or int(k) < 1:
                raise GenerationError(f"random subjects need a positive count, got {item!r}")
            for i in range(int(k)):
                rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5B1EC7, i]))
                out.append(sample_subject(f"sampled{i:03d}", rng=rng))
        elif item in SUBJECTS:
            out.append(SUBJECTS[item])
        else:
            raise GenerationError(f"unknown subject {item!r}; built-in subjects: "
                                  f"{', '.join(SUBJECTS)} (or a count, or random:K)")
    return tuple(out)


def preset_config(name: str, **overrides: Any) -> DatasetConfig:
    """A :data:`PRESETS` entry with ``overrides`` (None values are ignored)."""
    if name not in PRESETS:
        raise GenerationError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")
    values = dict(PRESETS[name])
    values.update({k: v for k, v in overrides.items() if v is not None})
    seed = int(values.get("seed", 0))
    if not all(isinstance(s, Anthropometry) for s in values["subjects"]):
        values["subjects"] = resolve_subjects(values["subjects"], seed=seed)
    if values["signs"] is None:
        try:
            values["signs"] = tuple(load_signs(values.get("vocabulary")))
        except SignSpecError as exc:
            raise GenerationError(str(exc)) from None
    values["signs"] = tuple(values["signs"])
    values["distances_mm"] = tuple(float(d) for d in values["distances_mm"])
    try:
        return DatasetConfig(**values)
    except TypeError as exc:
        raise GenerationError(str(exc)) from None


def sequence_seed(seed: int, sign: str, subject: str, distance_mm: float, repetition: int) -> int:
    """The seed of one sequence, from the dataset seed and the sequence's identity."""
    key = [seed, zlib.crc32(sign.encode()), zlib.crc32(subject.encode()),
           int(round(distance_mm)), repetition]
    return int(np.random.SeedSequence(key).generate_state(1, np.uint32)[0])


def _file_name(sign: str, subject: str, distance_mm: float, repetition: int) -> str:
    return f"sequences/{sign}_{subject}_{int(round(distance_mm)):04d}mm_r{repetition}.npz"


def _sentence_file_name(subject: str, distance_mm: float, index: int) -> str:
    return f"sequences/sentence_{subject}_{round(distance_mm):04d}mm_s{index:03d}.npz"


Spec = SequenceSpec | SentenceSpec


def _specs(config: DatasetConfig) -> list[tuple[str, Spec]]:
    sensor = config.sensor_model()
    noise = noise_preset(config.noise)
    if config.noise_scale != 1.0:
        noise = noise.scaled(config.noise_scale)
    skel = SkeletonNoise.preset(config.skeleton_model, level=config.skeleton_noise)
    variation = Variation(enabled=config.variation)
    jobs: list[tuple[str, Spec]] = []
    if config.sentences is not None:
        for subject in config.subjects:
            for distance in config.distances_mm:
                for index in range(config.sentences.count):
                    spec = sentence_spec(config.signs, config.sentences, seed=config.seed,
                                         subject=subject, distance_mm=distance, index=index,
                                         sensor=sensor, noise=noise, skeleton_noise=skel,
                                         variation=variation, vocabulary=config.vocabulary)
                    jobs.append((_sentence_file_name(subject.name, distance, index), spec))
        return jobs
    for subject in config.subjects:
        for distance in config.distances_mm:
            for sign in config.signs:
                for rep in range(config.repetitions):
                    spec = SequenceSpec(sign=sign, subject=subject, distance_mm=distance,
                                        repetition=rep, sensor=sensor, noise=noise,
                                        skeleton_noise=skel, variation=variation,
                                        vocabulary=config.vocabulary,
                                        seed=sequence_seed(config.seed, sign, subject.name,
                                                           distance, rep))
                    jobs.append((_file_name(sign, subject.name, distance, rep), spec))
    return jobs


def sequence_specs(config: DatasetConfig) -> list[SequenceSpec | SentenceSpec]:
    """What :func:`generate` renders for ``config``, one spec per sequence, in file order
    (e.g. to render one of them alone, as ``jsl preview`` does)."""
    return [spec for _, spec in _specs(config)]


def _row(file: str, spec: Spec, n_frames: int, ik_error_mm: float,
         meta: dict[str, Any]) -> dict[str, Any]:
    if isinstance(spec, SentenceSpec):
        return {"file": file, "sign": meta["sign"], "kind": "sentence",
                "subject": spec.subject.name, "distance_mm": float(spec.distance_mm),
                "repetition": spec.index, "sentence": spec.index, "seed": spec.seed,
                "n_frames": int(n_frames), "ik_error_max_mm": round(float(ik_error_mm), 3),
                "words": meta["words"], "segments": meta["segments"]}
    return {"file": file, "sign": spec.sign, "subject": spec.subject.name,
            "distance_mm": float(spec.distance_mm), "repetition": spec.repetition,
            "seed": spec.seed, "n_frames": int(n_frames),
            "ik_error_max_mm": round(float(ik_error_mm), 3)}


def _run(root: str, file: str, spec: Spec, cache: Any = None) -> dict[str, Any]:
    """Worker task: simulate one sequence and write it atomically; returns its row.

    ``cache``: the model/renderer cache to use (default :data:`jsl.sim.sequence.worker_cache`).
    Safe to run twice for one sequence: the file's content is deterministic and it is
    replaced atomically.
    """
    render = simulate_sentence if isinstance(spec, SentenceSpec) else simulate
    out = render(spec) if cache is None else render(spec, cache=cache)
    path = Path(root) / file
    _fault_point(path)                  # test-only fault injection; a no-op otherwise
    save_recording(path, out.recording, skeleton_px=out.skeleton_px,
                   skeleton_clean_px=out.skeleton_clean_px)
    return _row(file, spec, out.recording.n_frames, out.ik_error_max_m * 1000,
                out.recording.meta)


def _run_on_worker(root: str, file: str, spec: Spec) -> dict[str, Any]:
    """Cluster task: :func:`_run` on a dask worker, which must see ``root`` itself."""
    if not (Path(root) / _MARKER).is_file():
        import socket
        raise FileNotFoundError(f"{root}: not visible on worker host {socket.gethostname()}; "
                                "every worker must see the output directory at the same "
                                "path (shared storage)")
    return _run(root, file, spec, cache=thread_cache())


def _task_key(root: Path, file: str, spec: Spec) -> str:
    """A dask key naming the computation (equal keys on one scheduler are computed once)."""
    digest = hashlib.sha1(f"{root.resolve()}\0{file}\0{spec!r}\0{GENERATOR_VERSION}".encode())
    return f"jsl-sequence-{Path(file).stem}-{digest.hexdigest()[:16]}"


def _remove_dead_temporaries(root: Path, files: Sequence[str]) -> None:
    """Delete temporary files that dead writers left for ``files`` (all written by now).

    Only temporaries named after one of ``files`` (``.STEM.XXXX.tmp.npz``, see
    :func:`jsl.core.atomic.atomic_path`) are touched; anything else is left alone.
    """
    stems = {"." + Path(f).stem + "." for f in files}
    try:
        entries = list(os.scandir(root / "sequences"))
    except FileNotFoundError:
        return
    for entry in entries:
        name = entry.name
        if name.startswith(".") and name.endswith(".tmp.npz") and \
                any(name.startswith(stem) for stem in stems):
            Path(entry.path).unlink(missing_ok=True)


def _existing_row(root: Path, file: str, spec: Spec) -> dict[str, Any] | None:
    """The row of an already written sequence, or None if it must be (re)made.

    A kept file is verified: every zip member's CRC, and the recording loads (shapes,
    ranges). A file that fails is rendered again (it is replaced atomically), with a
    :class:`GenerationWarning` naming it.
    """
    path = root / file
    if not path.exists():
        return None
    try:
        with zipfile.ZipFile(path) as zf:
            bad = zf.testzip()
        if bad is not None:
            raise RecordingError(f"{path}: member {bad} fails its CRC check")
        rec = load_recording(path, with_depth=False)
    except (RecordingError, zipfile.BadZipFile, zlib.error, OSError, EOFError) as exc:
        warnings.warn(f"{' '.join(str(exc).split())}; rendering it again", GenerationWarning,
                      stacklevel=3)
        return None
    meta = rec.meta
    if meta.get("seed") != spec.seed:
        return None
    return _row(file, spec, rec.n_frames, meta.get("ik_error_max_mm", float("nan")), meta)


def _holds_sequences(root: Path) -> bool:
    """Whether a stamped folder holds anything rendered (else a run that failed before
    its first sequence stamped it, and another configuration may take it over)."""
    if (root / MANIFEST_NAME).exists():
        return True
    try:
        return any(not e.name.startswith(".") for e in os.scandir(root / "sequences"))
    except FileNotFoundError:
        return False


def _prepare_root(root: Path, config: DatasetConfig) -> None:
    marker = root / _MARKER
    if root.exists() and not root.is_dir():
        raise GenerationError(f"{root}: exists and is not a directory")
    if root.is_dir() and any(root.iterdir()):
        if not marker.exists():
            if (root / MANIFEST_NAME).exists():
                try:
                    read_manifest(root)
                except DatasetError as exc:
                    raise GenerationError(str(exc)) from None
            raise GenerationError(f"{root}: directory is not empty and holds no dataset of "
                                  "this generator; choose an empty or new --out")
        try:
            previous = json.loads(marker.read_text())
        except (OSError, json.JSONDecodeError):
            raise GenerationError(f"{marker}: corrupt generation record") from None
        if previous.get("config") != config.to_dict() and _holds_sequences(root):
            raise GenerationError(f"{root}: holds a dataset made with other settings; "
                                  "choose another --out")
        if (root / MANIFEST_NAME).exists():
            try:
                read_manifest(root)
            except DatasetError as exc:
                raise GenerationError(f"{exc} (delete it to regenerate)") from None
    try:
        (root / "sequences").mkdir(parents=True, exist_ok=True)
        write_json_atomic(marker, {"config": config.to_dict(),
                                   "generator_version": GENERATOR_VERSION})
    except OSError as exc:
        raise GenerationError(f"{root}: cannot write there ({exc.strerror})") from None


def generate(root: str | os.PathLike[str], config: DatasetConfig, *, workers: int = 1,
             progress: Callable[[int, int], None] | bool = True,
             scheduler: str | Any | None = None, cluster: str | None = None) -> Path:
    """Render every missing sequence of ``config`` into ``root`` and write its manifest.

    ``workers`` > 1 uses a ``spawn`` process pool (a GL context must not exist before a
    fork); each worker process keeps one signer model and renderer per subject.
    ``scheduler`` (``"tcp://HOST:8786"`` or a ``distributed.Client``) or ``cluster``
    (``"local:N"``) runs one task per sequence on a dask cluster instead (``workers`` is
    then ignored; see :mod:`jsl.sim.distributed`): every worker must see ``root`` at the same
    path, and this process renders nothing. The output is the same in every case.
    ``progress``: True for a tqdm bar, False for none, or a callback ``(done, total)``.
    """
    root = Path(root)
    on_cluster = scheduler is not None or cluster is not None
    if scheduler is not None and cluster is not None:
        raise GenerationError("give either a scheduler address or a local:N cluster, not both")
    if workers < 1 and not on_cluster:
        raise GenerationError(f"workers must be at least 1, got {workers}")
    with ExitStack() as stack:
        # Reach the cluster first: an unreachable one fails before anything is written.
        client = stack.enter_context(connect(scheduler=scheduler, cluster=cluster)) \
            if on_cluster else None
        jobs = _specs(config)              # every setting checked before anything is written
        _prepare_root(root, config)
        rows: dict[str, dict[str, Any]] = {}
        todo = []
        for file, spec in jobs:
            row = _existing_row(root, file, spec)
            if row is None:
                todo.append((file, spec))
            else:
                rows[file] = row

        bar = None
        if progress is True:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(jobs), initial=len(rows), unit="seq", desc="generate")
            stack.callback(bar.close)

        def advance(row: dict[str, Any]) -> None:
            rows[row["file"]] = row
            if bar is not None:
                bar.update(1)
            elif callable(progress):
                progress(len(rows), len(jobs))

        args = [(str(root), file, spec) for file, spec in todo]
        if client is not None:
            results = imap_unordered(_run_on_worker, args, scheduler=client,
                                     keys=[_task_key(root, file, spec) for file, spec in todo])
        else:
            results = imap_unordered(_run, args, workers=min(workers, max(len(todo), 1)))
        for _, row in stack.enter_context(closing(results)):
            advance(row)

    missing = [file for file, _ in jobs if not (root / file).is_file()]
    if missing:
        raise GenerationError(f"{root / missing[0]}: reported written but not found here "
                              f"({len(missing)} such); every worker must see the output "
                              "directory at the same path (shared storage)")
    _remove_dead_temporaries(root, [file for file, _ in jobs])
    ordered = [rows[file] for file, _ in jobs]
    generator = {"name": "jsl-sim", "version": GENERATOR_VERSION,
                 "numpy": np.__version__, "mujoco": _mujoco_version()}
    write_manifest(root, ordered, generator=generator, config=config.to_dict())
    return root


def _mujoco_version() -> str:
    import mujoco
    return mujoco.__version__


def spec_from_row(config: DatasetConfig, row: dict[str, Any]) -> Spec:
    """The spec that regenerates one manifest row (with its dataset's config)."""
    if config.sentences is not None:
        for file, spec in _specs(config):
            if file == row.get("file"):
                return spec
        raise GenerationError(f"row {row.get('file')} does not belong to this config")
    for file, spec in _specs(replace(config, signs=(row["sign"],), distances_mm=(row["distance_mm"],),
                                     subjects=tuple(s for s in config.subjects
                                                    if s.name == row["subject"]))):
        if spec.repetition == row["repetition"]:
            return spec
    raise GenerationError(f"row {row.get('file')} does not belong to this config")
