"""Training in context: sign and garbage models from segments of training sentences.

A model trained on isolated clips only has never seen a sign entered from another sign
(a direct transition), nor the co-articulation and shorter rests of signing in a row, nor
any movement that is not a sign. Sentence datasets (``jsl generate --sentences``) record
the extent of every segment (``segments``: sign, out-of-vocabulary and idle movement with
inclusive frame bounds), so these can be cut out and added to the training clips:

- every ``"sign"`` segment becomes a training clip of its sign, cut exactly as the
  spotter cuts a piece (rest to rest, or from the middle of a direct transition);
- every ``"oov"`` segment (a wave, a chin scratch; the movements a signer makes between
  signs that are not signs) becomes a clip of the *garbage* class :data:`GARBAGE`, an HMM
  of the same topology trained like a sign. In the stream it competes with the signs in
  the Viterbi split and in classification; a piece it wins is rejected
  (:class:`~jsl.recognizer.stream.StreamRecognizer`). It is the filler / garbage model of
  keyword spotting (Wilpon et al., IEEE TASSP 38(11), 1990), learned from data, next to
  Lee & Kim's threshold model built from the sign models.

Idle fidgets at rest never open a movement in the spotter, so they are not used.

Departures: the paper trains on isolated signs only; embedded re-estimation over whole
sentences (one HMM chain per sentence, the boundaries re-estimated) is not done, since the
simulator gives the boundaries exactly.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from .features import extract_frames
from .frames import FrameFeatures
from jsl.core.dataset import Dataset, DatasetError
from jsl.core.recording import Recording

__all__ = ["GARBAGE", "ContextError", "context_features", "cut_segment", "sentence_segments"]

#: The class label of the garbage model (never reported as a sign).
GARBAGE = "_garbage"


class ContextError(ValueError):
    """A sentence dataset cannot be used for training in context; one line naming it."""


def cut_segment(rec: Recording, start_frame: int, end_frame: int, label: str) -> Recording:
    """Frames ``start_frame .. end_frame`` (inclusive) of ``rec`` as a recording of ``label``."""
    if not 0 <= start_frame <= end_frame < rec.n_frames:
        raise ContextError(f"{rec.source}: segment {start_frame}-{end_frame} outside the "
                           f"recording's {rec.n_frames} frames")
    cut = slice(start_frame, end_frame + 1)

    def part(a: Any) -> Any:
        return None if a is None else a[cut]

    meta = {k: v for k, v in rec.meta.items() if k not in ("segments", "words")}
    return dataclasses.replace(rec, skeleton_m=rec.skeleton_m[cut],
                               tracking_state=rec.tracking_state[cut],
                               depth_mm=part(rec.depth_mm), user_mask=part(rec.user_mask),
                               skeleton_clean_m=part(rec.skeleton_clean_m),
                               meta={**meta, "sign": label},
                               source=f"{rec.source}[{start_frame}:{end_frame + 1}]")


def sentence_segments(ds: Dataset) -> Iterator[tuple[dict[str, Any], list[dict[str, Any]]]]:
    """``(row, segments)`` of every sentence of a dataset."""
    for row in ds.rows:
        if row.get("kind") != "sentence":
            continue
        yield row, list(row.get("segments") or [])


def context_features(sentence_dirs: Sequence[str | os.PathLike[str]], features: Any, *,
                     garbage: bool = True, min_frames: int = 10
                     ) -> tuple[list[FrameFeatures], list[str]]:
    """Per-frame features and labels of the segments of sentence datasets.

    Parameters
    ----------
    sentence_dirs : paths of ``jsl generate --sentences`` datasets (training signers only)
    features : FeatureConfig
        The recognizer's (``SignRecognizer.features``).
    garbage : bool
        Also return the out-of-vocabulary segments, labelled :data:`GARBAGE`.
    min_frames : int
        Shorter segments are skipped.

    Returns
    -------
    frames, labels
        One :class:`~jsl.recognizer.frames.FrameFeatures` per segment and its label.
    """
    frames: list[FrameFeatures] = []
    labels: list[str] = []
    for d in sentence_dirs:
        try:
            ds = Dataset.open(d)
        except DatasetError as exc:
            raise ContextError(str(exc)) from None
        rows = list(sentence_segments(ds))
        if not rows:
            raise ContextError(f"{Path(d)}: no sentence recordings (make them with "
                               "`jsl generate --sentences N`)")
        for row, segments in rows:
            rec = ds.load(row)
            for seg in segments:
                kind = seg.get("kind", "sign")
                if kind == "sign":
                    label = str(seg["sign"])
                elif kind == "oov" and garbage:
                    label = GARBAGE
                else:
                    continue
                a, b = int(seg["start_frame"]), int(seg["end_frame"])
                if b - a + 1 < min_frames:
                    continue
                frames.append(extract_frames(cut_segment(rec, a, b, label), features))
                labels.append(label)
    return frames, labels


def train_in_context(dataset_dir: str | os.PathLike[str],
                     sentence_dirs: Sequence[str | os.PathLike[str]],
                     out: str | os.PathLike[str], *, method: str = "proposed",
                     features: str = "both", distance_mm: float | None = None, seed: int = 0,
                     garbage: bool = True, workers: int = 1) -> Path:
    """:func:`~jsl.recognizer.experiment.train_model` on isolated clips plus sentence segments.

    The isolated clips of ``dataset_dir`` (optionally one distance) and the segments of
    every sentence in ``sentence_dirs`` (:func:`context_features`) train one recognizer;
    with ``garbage`` it has the extra class :data:`GARBAGE`.
    """
    from .experiment import extract_dataset, system_recognizer, training_dataset
    from .hmm import fit_progress
    from .model_io import save_model

    if method != "proposed":
        raise ContextError(f"training in context is for the proposed method (streaming), "
                           f"not {method!r}")
    ds = training_dataset(dataset_dir, distance_mm)
    # no copies from farther away: the continuous recognizer's settings were chosen without
    est = system_recognizer(method, farther_factors=()).set_params(subset=features,
                                                                   random_state=seed)
    labels = [str(r["sign"]) for r in ds.rows]
    extra_frames, extra_labels = context_features(sentence_dirs, est.features, garbage=garbage)
    unknown = sorted(set(extra_labels) - set(labels) - {GARBAGE})
    if unknown:
        raise ContextError(f"{sentence_dirs[0]}: sentences use signs the clips lack "
                           f"({', '.join(unknown)})")
    frames = extract_dataset(ds, (method,), workers=workers, progress=True)[method]
    with fit_progress(f"training {method} ({features}) in context"):
        est.fit_features(frames + extra_frames, labels + extra_labels)
    return Path(save_model(out, est, manifest_hash=ds.manifest_hash(),
                           extra={"dataset": str(ds.root), "distance_mm": distance_mm,
                                  "n_sequences": len(ds),
                                  "context": [str(Path(d)) for d in sentence_dirs],
                                  "n_context_segments": len(extra_labels),
                                  "garbage": bool(garbage)}))
