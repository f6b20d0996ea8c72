"""Evaluation of continuous recognition on sentence datasets (``jsl generate --sentences``).

Definitions (segments are frame ranges with both ends inclusive):

- **Match**: a detection matches a true sign segment when the labels are equal and their
  intersection covers at least half of *each* of them:
  ``|D ∩ G| >= 0.5 * max(|D|, |G|)`` (so one detection spanning two signs matches
  neither). Matching is one-to-one, greedy by the largest intersection.
- **Precision** = matched detections / detections; **recall** = matched true signs / true
  signs; **F1** their harmonic mean. Only segments of kind ``"sign"`` are true signs;
  detections on out-of-vocabulary or idle movement are false positives.
- **WER**: Levenshtein distance (substitutions, insertions, deletions, each 1) between the
  detected sign sequence and the true one (in time order), summed over sentences and
  divided by the number of true signs.
- **Out-of-vocabulary rejection**: an out-of-vocabulary segment is *accepted* when some
  detection covers at least half of it, else rejected; the share rejected is reported.
- **Latency**: for each matched detection, ``decided_at_frame - true end_frame`` in frames
  (and in ms at the recording's frame rate): how long after the sign really ended it was
  reported. Signs followed by a *direct transition* (the next sign starts on the frame
  after, no rest between) are also summarized on their own (``direct_*`` keys of
  :func:`pool_results`): they are the ones decided inside a running movement.
- **Pooling** (:func:`pool_results`): several ``evaluate_stream`` results of the same
  model and spotter settings on different datasets are scored as one set: counts summed,
  every latency in one distribution (not an average of per-set numbers).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from jsl.core.dataset import Dataset, DatasetError
from .stream import SignEvent, SpotterConfig, StreamRecognizer

__all__ = [
    "StreamEvaluationError",
    "evaluate_stream",
    "format_stream_table",
    "levenshtein",
    "match_segments",
    "pool_results",
    "sentence_scores",
    "summarize",
]


class StreamEvaluationError(ValueError):
    """The dataset or model cannot be evaluated; one line naming it."""


def _overlap(a: tuple[int, int], b: tuple[int, int]) -> int:
    return max(0, min(a[1], b[1]) - max(a[0], b[0]) + 1)


def match_segments(truth: Sequence[dict[str, Any]], detections: Sequence[SignEvent | dict],
                   ) -> list[tuple[int, int]]:
    """One-to-one matches ``(truth index, detection index)`` (see the module docstring).

    ``truth``: segments ``{"sign", "start_frame", "end_frame"[, "kind"]}``; entries whose
    kind is not ``"sign"`` are never matched.
    """
    dets = [d.to_dict() if isinstance(d, SignEvent) else d for d in detections]
    pairs = []
    for i, g in enumerate(truth):
        if g.get("kind", "sign") != "sign":
            continue
        gs = (g["start_frame"], g["end_frame"])
        for j, d in enumerate(dets):
            ds = (d["start_frame"], d["end_frame"])
            inter = _overlap(gs, ds)
            need = 0.5 * max(gs[1] - gs[0] + 1, ds[1] - ds[0] + 1)
            if d["sign"] == g["sign"] and inter >= need:
                pairs.append((inter, i, j))
    used_t, used_d, out = set(), set(), []
    for _, i, j in sorted(pairs, key=lambda p: (-p[0], p[1], p[2])):
        if i not in used_t and j not in used_d:
            used_t.add(i)
            used_d.add(j)
            out.append((i, j))
    return sorted(out)


def levenshtein(a: Sequence[str], b: Sequence[str]) -> int:
    """Edit distance between two sequences (unit costs)."""
    prev = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        cur = [i]
        for j, y in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (x != y)))
        prev = cur
    return prev[-1]


def sentence_scores(truth: Sequence[dict[str, Any]], detections: Sequence[SignEvent | dict],
                    *, fps: float) -> dict[str, Any]:
    """Counts of one sentence: matches, detections, true signs, edits, latencies."""
    dets = [d.to_dict() if isinstance(d, SignEvent) else d for d in detections]
    signs = [g for g in truth if g.get("kind", "sign") == "sign"]
    matches = match_segments(truth, dets)
    ref = [g["sign"] for g in sorted(signs, key=lambda g: g["start_frame"])]
    hyp = [d["sign"] for d in sorted(dets, key=lambda d: d["start_frame"])]
    latency = [dets[j]["decided_at_frame"] - truth[i]["end_frame"] for i, j in matches]
    oov = [(g["start_frame"], g["end_frame"]) for g in truth if g.get("kind") == "oov"]
    accepted = sum(any(_overlap(o, (d["start_frame"], d["end_frame"])) >= 0.5 * (o[1] - o[0] + 1)
                       for d in dets) for o in oov)
    return {"n_true": len(signs), "n_detected": len(dets), "n_matched": len(matches),
            "edits": levenshtein(ref, hyp), "latency_frames": latency, "fps": fps,
            "n_oov": len(oov), "n_oov_accepted": accepted,
            "reference": ref, "hypothesis": hyp}


def summarize(scores: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """P, R, F1, WER and latency statistics over sentences' :func:`sentence_scores`."""
    n_true = sum(s["n_true"] for s in scores)
    n_det = sum(s["n_detected"] for s in scores)
    n_match = sum(s["n_matched"] for s in scores)
    edits = sum(s["edits"] for s in scores)
    n_oov = sum(s.get("n_oov", 0) for s in scores)
    n_oov_acc = sum(s.get("n_oov_accepted", 0) for s in scores)
    precision = n_match / n_det if n_det else (1.0 if n_true == 0 else 0.0)
    recall = n_match / n_true if n_true else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    lat = np.array([x for s in scores for x in s["latency_frames"]], float)
    ms = np.array([x * 1000.0 / s["fps"] for s in scores for x in s["latency_frames"]], float)

    def stat(a: np.ndarray, f: Any) -> float | None:
        return float(f(a)) if a.size else None

    return {"sentences": len(scores), "true_signs": n_true, "detections": n_det,
            "matched": n_match, "precision": precision, "recall": recall, "f1": f1,
            "wer": edits / n_true if n_true else None,
            "oov": n_oov, "oov_rejected": 1.0 - n_oov_acc / n_oov if n_oov else None,
            "latency_frames_median": stat(lat, np.median),
            "latency_frames_mean": stat(lat, np.mean),
            "latency_ms_median": stat(ms, np.median), "latency_ms_mean": stat(ms, np.mean),
            "latency_ms_p95": stat(ms, lambda a: np.percentile(a, 95)),
            "latency_ms_max": stat(ms, np.max)}


def evaluate_stream(model_path: str | os.PathLike[str], dataset_dir: str | os.PathLike[str], *,
                    config: SpotterConfig | None = None, progress: bool = True,
                    ) -> dict[str, Any]:
    """Spot every sentence of a sentence dataset frame by frame and score it, per distance.

    Returns a JSON-ready dict: ``per_distance`` (summaries keyed by the distance in mm),
    ``all``, ``sentences`` (per-sentence truth, detections and counts) and ``settings``.
    """
    from .model_io import load_model
    from .pipeline import SignRecognizer

    model = load_model(model_path)
    if not isinstance(model, SignRecognizer):
        raise StreamEvaluationError(f"{model_path}: a bare HMM classifier cannot read "
                                    "recordings; train a model with `jsl train`")
    try:
        ds = Dataset.open(dataset_dir)
    except DatasetError as exc:
        raise StreamEvaluationError(str(exc)) from None
    rows = [r for r in ds.rows if r.get("kind") == "sentence"]
    if not rows:
        raise StreamEvaluationError(f"{ds.root}: no sentence recordings (make them with "
                                    "`jsl generate --sentences N`)")
    config = config if config is not None else SpotterConfig()
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(rows), desc="stream", unit="sentence")
    per_sentence = []
    try:
        for row in rows:
            rec = ds.load(row)
            spotter = StreamRecognizer(model, config, intrinsics=rec.intrinsics)
            events = spotter.run(rec)
            truth = row.get("segments") or rec.meta.get("segments") or []
            score = sentence_scores(truth, events, fps=rec.fps)
            per_sentence.append({"file": row["file"], "distance_mm": row.get("distance_mm"),
                                 "subject": row.get("subject"), "truth": truth,
                                 "detections": [e.to_dict() for e in events], **score})
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return {"per_distance": _per_distance(per_sentence),
            "all": summarize(per_sentence), "sentences": per_sentence,
            "settings": {"model": str(Path(model_path)), "dataset": str(ds.root),
                         "spotter": config.to_dict(),
                         "manifest_sha256": ds.manifest_hash(),
                         "match": "same label and |D ∩ G| >= 0.5 max(|D|, |G|)"}}


def _per_distance(sentences: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """:func:`summarize` of the scored sentences at each distance, keyed ``"2000"`` etc."""
    distances = sorted({s["distance_mm"] for s in sentences if s["distance_mm"] is not None})
    return {f"{d:g}": summarize([s for s in sentences if s["distance_mm"] == d])
            for d in distances}


def _direct_latencies_ms(sentence: dict[str, Any]) -> list[float]:
    """Latencies (ms) of the matched signs of one scored sentence that a direct transition
    follows (the next segment starts on the frame after the sign's end)."""
    truth, dets = sentence["truth"], sentence["detections"]
    starts = {g["start_frame"] for g in truth}
    return [(dets[j]["decided_at_frame"] - truth[i]["end_frame"]) * 1000.0 / sentence["fps"]
            for i, j in match_segments(truth, dets) if truth[i]["end_frame"] + 1 in starts]


def pool_results(results: Sequence[dict[str, Any]], *,
                 names: Sequence[str] | None = None) -> dict[str, Any]:
    """Score several :func:`evaluate_stream` results as one benchmark.

    Parameters
    ----------
    results : sequence of dict
        ``evaluate_stream`` outputs (as written by ``jsl evaluate-stream --json``) of one
        model and one spotter configuration on different sentence datasets.
    names : sequence of str, optional
        One name per result for error messages (e.g. the JSON files), default its dataset.

    Returns
    -------
    dict
        ``per_distance`` and ``all`` as in :func:`evaluate_stream`, over every sentence;
        ``all`` adds ``direct_signs``, ``direct_latency_ms_median`` and
        ``direct_latency_ms_p95`` (matched signs followed by a direct transition);
        ``sets`` (per input: dataset, manifest hash, sentences, subjects) and ``settings``
        (the common model and spotter settings).

    Raises
    ------
    StreamEvaluationError
        When ``results`` is empty, a result lacks the keys ``evaluate_stream`` writes, the
        model or spotter settings differ, or one dataset (manifest hash) comes twice.
    """
    if not results:
        raise StreamEvaluationError("nothing to pool: give one or more evaluate-stream results")
    names = list(names) if names is not None else [str(r.get("settings", {}).get("dataset"))
                                                   for r in results]
    sentences, sets, seen = [], [], {}
    ref = None
    for name, res in zip(names, results):
        try:
            settings, rows = res["settings"], res["sentences"]
            key = (settings["model"], settings["spotter"])
            digest = settings["manifest_sha256"]
        except (KeyError, TypeError):
            raise StreamEvaluationError(f"{name}: not an evaluate-stream result (needs "
                                        "'settings' and 'sentences')") from None
        if ref is None:
            ref = (name, key)
        elif key != ref[1]:
            raise StreamEvaluationError(f"{name}: model or spotter settings differ from "
                                        f"{ref[0]}'s; pool runs of one configuration")
        if digest in seen:
            raise StreamEvaluationError(f"{name}: the same dataset as {seen[digest]}")
        seen[digest] = name
        sentences += rows
        sets.append({"name": name, "dataset": settings.get("dataset"),
                     "manifest_sha256": digest, "sentences": len(rows),
                     "subjects": sorted({str(s.get("subject")) for s in rows})})
    direct = np.array([x for s in sentences for x in _direct_latencies_ms(s)], float)
    overall = summarize(sentences)
    overall.update({"direct_signs": int(direct.size),
                    "direct_latency_ms_median": float(np.median(direct)) if direct.size else None,
                    "direct_latency_ms_p95": (float(np.percentile(direct, 95))
                                              if direct.size else None)})
    return {"per_distance": _per_distance(sentences), "all": overall, "sets": sets,
            "settings": {"model": ref[1][0], "spotter": ref[1][1],
                         "match": results[0]["settings"].get("match")}}


def format_stream_table(results: dict[str, Any]) -> str:
    """The per-distance table of P, R, F1, WER and latency (Markdown)."""
    lines = [("| distance | sentences | true signs | detections | precision | recall | F1 | "
             "WER | OOV rejected | latency median (ms) | latency p95 (ms) |"),
             "|---|---|---|---|---|---|---|---|---|---|---|"]

    def pct(x: float | None) -> str:
        return "-" if x is None else f"{100 * x:.1f}"

    def ms(x: float | None) -> str:
        return "-" if x is None else f"{x:.0f}"

    rows = [(f"{d} mm", s) for d, s in results["per_distance"].items()]
    rows.append(("all", results["all"]))
    for name, s in rows:
        lines.append(f"| {name} | {s['sentences']} | {s['true_signs']} | {s['detections']} | "
                     f"{pct(s['precision'])} | {pct(s['recall'])} | {pct(s['f1'])} | "
                     f"{pct(s['wer'])} | {pct(s['oov_rejected'])} | "
                     f"{ms(s['latency_ms_median'])} | "
                     f"{ms(s['latency_ms_p95'])} |")
    return "\n".join(lines)
