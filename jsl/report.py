"""``jsl report``: one self-contained HTML page of a results directory.

The page holds, each where the directory has it:

- Table IV beside the paper's and the feature-subset table, from ``results.json``
  (written by ``jsl reproduce`` or ``jsl evaluate --json``);
- the confusion matrices (the PNGs in ``plots/``, or redrawn from the JSON with
  :func:`jsl.recognizer.experiment.plot_confusions`);
- every sweep found (``*.json`` of format ``jsl-ablation`` written by ``jsl ablate``):
  its plot (redrawn with :func:`jsl.ablate.plot_sweep` when the PNG is missing) and a
  table of its points;
- example frames from a dataset (``--dataset``, else the one ``results.json`` names,
  else a sweep's):
  the depth with the skeleton drawn, and per hand the crop, its Otsu segmentation and
  its rotated, normalised patch, made by the recognizer's own stage functions with the
  ``proposed`` system's settings (:func:`example_panels`), so they show what the
  pipeline sees.

Images are PNGs embedded as base64 data URIs; there is no external CSS, script or
image, so the file can be mailed or archived alone.
"""

from __future__ import annotations

import base64
import html
import json
import os
import tempfile
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from jsl.core.atomic import atomic_path
from jsl.core.dataset import Dataset, DatasetError
from jsl.core.recording import Recording

from jsl.sim.preview import depth_image, draw_skeleton

__all__ = ["EXAMPLE_SIGNS", "ReportError", "build_report", "example_panels"]

#: Signs shown as examples: two handshape pairs that share their arm movement.
EXAMPLE_SIGNS: tuple[str, ...] = ("meet", "marry", "tanabata", "shougatsu")
EXAMPLE_DISTANCES_MM: tuple[float, ...] = (2000.0, 3000.0)


class ReportError(ValueError):
    """The results directory cannot be reported; one line naming it."""


# ---------------------------------------------------------------------------- images

def png_data_uri(image: NDArray[np.uint8]) -> str:
    """A BGR or grey uint8 image as a ``data:image/png;base64,...`` URI."""
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ValueError("could not encode an image as PNG")
    return "data:image/png;base64," + base64.b64encode(buf.tobytes()).decode("ascii")


def _file_uri(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _upscale(img: NDArray[np.uint8], side_px: int) -> NDArray[np.uint8]:
    h, w = img.shape[:2]
    k = max(1, side_px // max(h, w))
    return cv2.resize(img, (w * k, h * k), interpolation=cv2.INTER_NEAREST)


def example_panels(rec: Recording, frame: int, *, scale: int = 1, tile_px: int = 112
                   ) -> dict[str, NDArray[np.uint8]]:
    """Pictures of one frame as the ``proposed`` pipeline sees it (BGR uint8 images).

    Keys: ``"depth"`` (depth with the reported skeleton, the clean one in grey), and
    for each hand ``h`` in ``left``/``right`` where stages 1-2 succeed:
    ``"<h>_crop"`` (the 250 mm crop, stage 1), ``"<h>_segmentation"`` (Otsu's hand
    pixels in colour over the crop in grey, stage 2) and ``"<h>_patch"`` (the rotated,
    normalised depth patch the descriptor's gradients are taken on, stage 4).
    Every step is the pipeline's own public per-frame function
    (:func:`jsl.recognizer.hand.segmented_hands`, :func:`~jsl.recognizer.hand.hand_angle_rad`,
    :func:`~jsl.recognizer.hand.hand_patch`); one difference: where the frame defines no
    orientation (degenerate blob and too short a forearm), the pipeline keeps the previous
    frame's, this single frame takes the upright one.
    """
    from jsl.recognizer.descriptor import UP_RAD
    from jsl.recognizer.frames import ELBOW_JOINTS, HANDS
    from jsl.recognizer.hand import hand_angle_rad, hand_patch, segmented_hands
    from jsl.recognizer.missing import fill_joints
    from jsl.recognizer.pipeline import SignRecognizer

    if rec.depth_mm is None or rec.intrinsics is None:
        raise ValueError(f"{rec.source}: has no depth frames to draw")
    if not 0 <= frame < rec.n_frames:
        raise ValueError(f"{rec.source}: frame {frame} is outside 0-{rec.n_frames - 1}")
    cfg = SignRecognizer.preset("proposed").features
    intr = rec.intrinsics

    img = _upscale(depth_image(rec.depth_mm[frame]), rec.depth_mm.shape[2] * scale)
    if rec.skeleton_clean_m is not None:
        draw_skeleton(img, intr.project(rec.skeleton_clean_m[frame]), scale=scale,
                      colour=(150, 150, 150))
    draw_skeleton(img, intr.project(rec.skeleton_m[frame]), rec.tracking_state[frame],
                  scale=scale, thickness=2)
    panels = {"depth": img}

    sk = np.asarray(rec.skeleton_m, dtype=np.float64)
    skf, valid = fill_joints(sk, rec.tracking_state, min_state=cfg.min_state, mode=cfg.joint_fill)
    elbow_known = valid[:, list(ELBOW_JOINTS)].any(axis=0)
    user = None if rec.user_mask is None or not cfg.use_user_mask else rec.user_mask[frame]
    for h, crop, mask, _ in segmented_hands(rec.depth_mm[frame], user, sk[frame], valid[frame],
                                            intr, cfg):
        name = HANDS[h]
        elbow_px = intr.project(skf[frame, ELBOW_JOINTS[h]])
        angle = hand_angle_rad(crop, mask, elbow_px, bool(elbow_known[h]), UP_RAD, cfg)
        depth = crop.depth_mm
        hand_mm = depth[mask]
        near = float(hand_mm.min()) - 20.0 if hand_mm.size else 800.0
        panels[f"{name}_crop"] = _upscale(depth_image(depth, near_mm=near, far_mm=near + 600.0),
                                          tile_px)
        grey = cv2.cvtColor(np.where(depth > 0, 90, 0).astype(np.uint8), cv2.COLOR_GRAY2BGR)
        grey[mask] = (60, 200, 255)
        panels[f"{name}_segmentation"] = _upscale(grey, tile_px)
        patch, pmask = hand_patch(crop, mask, angle, cfg)
        relief = -patch[pmask] if pmask.any() else np.zeros(1, np.float32)
        span = max(float(relief.max()), 1.0)
        grey_patch = np.where(pmask, 60 + 195 * np.clip(-patch / span, 0, 1), 0).astype(np.uint8)
        panels[f"{name}_patch"] = _upscale(cv2.cvtColor(grey_patch, cv2.COLOR_GRAY2BGR), tile_px)
    return panels


def _example_frame(rec: Recording) -> int:
    """The frame where the hands are furthest from the hips: mid-sign, both hands up."""
    from jsl.core.recording import JOINT_INDEX
    sk = np.asarray(rec.skeleton_m, np.float64)
    hip = sk[:, JOINT_INDEX["HIP_CENTER"], 1]
    lift = np.maximum(sk[:, JOINT_INDEX["HAND_LEFT"], 1], sk[:, JOINT_INDEX["HAND_RIGHT"], 1]) - hip
    lift = np.where(np.isfinite(lift), lift, -np.inf)
    return int(np.argmax(lift))


# ---------------------------------------------------------------------------- page parts

_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1250px;color:#222;padding:0 1em}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.8em}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #bbb;padding:.25em .6em;
text-align:right}th{background:#eef}td:first-child,th:first-child{text-align:left}
.grid{display:flex;flex-wrap:wrap;gap:12px}.grid figure{margin:0}figcaption{font-size:.8em;
color:#555;max-width:520px}img{border:1px solid #ddd;max-width:100%;height:auto}.note{color:#555;font-size:.9em}
.frames td{text-align:center;vertical-align:middle}
"""


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f}"


def _img(uri: str, alt: str, width: int | None = None) -> str:
    w = f' width="{width}"' if width else ""
    return f'<img src="{uri}" alt="{_esc(alt)}"{w}>'


def _table_iv(results: dict[str, Any]) -> str:
    from jsl.recognizer.experiment import METHODS, PAPER_TABLE_IV
    rows = [("<table><tr><th>method</th><th>Case 1</th><th>Case 2</th>"
            "<th>paper Case 1</th><th>paper Case 2</th></tr>")]
    for m in METHODS:
        if m not in results:
            continue
        p = PAPER_TABLE_IV["conventional" if m == "conventional" else "proposed"]
        rows.append(f'<tr class="table-iv" data-method="{_esc(m)}"><td>{_esc(m)}</td>'
                    f'<td class="case1">{_pct(results[m]["case1"])}</td>'
                    f'<td class="case2">{_pct(results[m]["case2"])}</td>'
                    f"<td>{_pct(p['case1'])}</td><td>{_pct(p['case2'])}</td></tr>")
    rows.append("</table>")
    rows.append("<table><tr><th>method</th><th>features</th><th>Case 1</th><th>Case 2</th>"
                "<th>per test distance</th></tr>")
    for m in METHODS:
        for f, d in results.get(m, {}).get("by_features", {}).items():
            c2 = d.get("case2")
            per = ", ".join(f"{k} mm: {_pct(v)}" for k, v in (c2 or {}).get("per_distance",
                                                                             {}).items())
            rows.append(f"<tr><td>{_esc(m)}</td><td>{_esc(f)}</td>"
                        f"<td>{_pct(d['case1']['accuracy'])}</td>"
                        f"<td>{_pct(c2['accuracy'] if c2 else None)}</td><td>{_esc(per)}</td></tr>")
    rows.append("</table>")
    s = results.get("settings", {})
    rows.append(f'<p class="note">Case 1: {_esc(s.get("protocol"))} cross-validation at '
                f'{_esc(s.get("train_distance_mm"))} mm; Case 2: train at '
                f'{_esc(s.get("train_distance_mm"))} mm, test at '
                f'{_esc(", ".join(f"{d:g}" for d in s.get("test_distances_mm", [])))} mm; '
                f'{_esc(s.get("n_sequences"))} sequences; dataset {_esc(s.get("dataset"))}.</p>')
    return "\n".join(rows)


def _confusions(results: dict[str, Any], root: Path) -> str:
    pngs = sorted((root / "plots").glob("confusion_*.png")) if (root / "plots").is_dir() else []
    figures = []
    with tempfile.TemporaryDirectory() as tmp:
        if not pngs:
            from jsl.recognizer.experiment import plot_confusions
            pngs = [Path(p) for p in plot_confusions(results, tmp)]
        for path in pngs:
            figures.append(f"<figure>{_img(_file_uri(path), path.stem, 390)}"
                           f"<figcaption>{_esc(path.stem)}</figcaption></figure>")
    return '<div class="grid">' + "\n".join(figures) + "</div>"


def _find_sweeps(root: Path) -> list[tuple[Path, dict[str, Any]]]:
    found = []
    for path in sorted(list(root.glob("*.json")) + list(root.glob("*/*.json"))):
        if path.name == "results.json" or "points" in path.parts[len(root.parts):]:
            continue
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            continue
        if isinstance(doc, dict) and doc.get("format") == "jsl-ablation":
            found.append((path, doc))
    return found


def _sweep_section(path: Path, doc: dict[str, Any]) -> str:
    from jsl.ablate import LINES, plot_sweep
    png = path.with_suffix(".png")
    with tempfile.TemporaryDirectory() as tmp:
        if not png.is_file():
            png = plot_sweep(doc, Path(tmp) / "sweep.png")
        img = _img(_file_uri(png), f"{doc['sweep']} sweep plot")
    cases = [c for c in ("case1", "case2") if any(p["case"] == c for p in doc["points"])]
    lines = [k for k in LINES if LINES[k] in doc.get("lines", LINES.values())]
    head = "".join(f"<th>{_esc(label)}<br>{c.replace('case', 'Case ')}</th>"
                   for c in cases for label in (LINES[k] for k in lines))
    rows = [f"<table><tr><th>{_esc(doc['sweep'])}</th>{head}</tr>"]
    for level in doc["levels"]:
        cells = []
        for c in cases:
            for key in lines:
                p = next((p for p in doc["points"] if p["level"] == level and p["case"] == c
                          and (p["method"], p["features"]) == key), None)
                cells.append("<td>–</td>" if p is None else
                             f"<td>{100 * p['mean']:.1f} ± {100 * p['std']:.1f}</td>")
        rows.append(f"<tr><td>{_esc(level)}</td>{''.join(cells)}</tr>")
    rows.append("</table>")
    return (f"<h3>{_esc(doc['sweep'])}</h3><p>{img}</p>"
            f'<p class="note">Accuracy (%), mean ± standard deviation: {_esc(doc["error_bars"])}. '
            f"Seeds {_esc(', '.join(map(str, doc['seeds'])))}; from {_esc(path.name)}.</p>"
            + "\n".join(rows))


def _examples(dataset_dir: Path, signs: Sequence[str], distances_mm: Sequence[float]) -> str:
    ds = Dataset.open(dataset_dir)
    subjects = sorted({r.get("subject") for r in ds.rows}, key=str)
    subject = "ken" if "ken" in subjects else (subjects[0] if subjects else None)
    picked = []
    for d in distances_mm:
        for sign in signs:
            rows = [r for r in ds.rows if r["sign"] == sign and r.get("distance_mm") == d
                    and r.get("subject") == subject]
            if rows:
                picked.append(min(rows, key=lambda r: r.get("repetition", 0)))
    if not picked:
        return (f'<p class="note">{_esc(dataset_dir)} has none of the example signs at '
                f"{', '.join(f'{d:g}' for d in distances_mm)} mm.</p>")
    kinds = ["crop", "segmentation", "patch"]
    head = "".join(f"<th>{h} hand<br>{k}</th>" for h in ("left", "right") for k in kinds)
    out = [('<table class="frames"><tr><th>sequence</th><th>depth and skeleton</th>'
           f"{head}</tr>")]
    for row in picked:
        rec = ds.load(row)
        frame = _example_frame(rec)
        panels = example_panels(rec, frame)
        cells = [f"<td>{_img(png_data_uri(panels['depth']), 'depth with skeleton')}</td>"]
        for h in ("left", "right"):
            for k in kinds:
                key = f"{h}_{k}"
                cells.append(f"<td>{_img(png_data_uri(panels[key]), key)}</td>" if key in panels
                             else "<td>not cropped or segmented in this frame</td>")
        out.append(f"<tr><td>{_esc(row['sign'])}<br>{_esc(row.get('subject'))}<br>"
                   f"{row.get('distance_mm', 0):g} mm<br>frame {frame + 1}/{rec.n_frames}</td>"
                   + "".join(cells) + "</tr>")
    out.append("</table>")
    out.append('<p class="note">Depth: near = warm, no reading = black; joints green = '
               "tracked, yellow = inferred, red = not tracked; grey lines: the true skeleton. "
               "Crop: the 250 mm window of stage 1 around the hand keypoint (the proposed "
               "system measures it on the depth blob). Segmentation: Otsu's hand class in "
               "colour. Patch: the crop rotated so the forearm points up and resampled to "
               "the descriptor's size; brighter = nearer the sensor.</p>")
    return "\n".join(out)


# ---------------------------------------------------------------------------- page

def _locate(recorded: str, root: Path) -> Path:
    """A dataset path a results file records: absolute as written; a relative one (older
    results) as seen from the working directory, else from the results folder or its
    parent, whichever holds a dataset (so the report works from any directory)."""
    path = Path(recorded)
    if path.is_absolute():
        return path
    for candidate in (path, root / path, root.parent / path):
        if (candidate / "manifest.json").is_file():
            return candidate
    return path


def _default_dataset(results: dict[str, Any] | None,
                     sweeps: list[tuple[Path, dict[str, Any]]], root: Path) -> Path | None:
    """The dataset results.json names, else the first sweep's first dataset still there."""
    if results and results["settings"].get("dataset"):
        return _locate(results["settings"]["dataset"], root)
    for _, doc in sweeps:
        for run in doc.get("runs", []):
            data_dir = _locate(run["data_dir"], root)
            if (data_dir / "manifest.json").is_file():
                return data_dir
    return None


def build_report(results_dir: str | os.PathLike[str], *, dataset: str | os.PathLike[str] | None = None,
                 out: str | os.PathLike[str] | None = None,
                 signs: Sequence[str] = EXAMPLE_SIGNS,
                 distances_mm: Sequence[float] = EXAMPLE_DISTANCES_MM) -> Path:
    """Write ``results_dir/report.html`` (or ``out``) and return its path."""
    root = Path(results_dir)
    if not root.is_dir():
        raise ReportError(f"{root}: not a directory")
    results = None
    results_path = root / "results.json"
    if results_path.is_file():
        try:
            results = json.loads(results_path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ReportError(f"{results_path}: not valid JSON ({exc})") from None
        if not isinstance(results, dict) or "settings" not in results:
            raise ReportError(f"{results_path}: not a results file of jsl evaluate/reproduce")
    sweeps = _find_sweeps(root)
    if results is None and not sweeps:
        raise ReportError(f"{root}: nothing to report (no results.json and no sweep results "
                          "of jsl ablate)")
    data_dir = Path(dataset) if dataset is not None else _default_dataset(results, sweeps, root)

    parts = [(f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>jsl report: {_esc(root.name)}</title><style>{_CSS}</style></head><body>"),
             f"<h1>Kinect sign-language recognition: report of {_esc(root.resolve())}</h1>",
             (f'<p class="note">Made {datetime.now(UTC):%Y-%m-%d %H:%M} UTC by '
             "<code>jsl report</code>. Reproduces Takimoto, Lee &amp; Kanagawa, "
             "<i>A Robust Gesture Recognition Using Depth Data</i> (IJMLC 2013).</p>")]
    if results is not None:
        parts += ["<h2>Table IV: recognition accuracy (%), ours beside the paper's</h2>",
                  _table_iv(results),
                  "<h2>Confusion matrices</h2>", _confusions(results, root)]
    if sweeps:
        parts.append("<h2>Ablation sweeps</h2>")
        parts += [_sweep_section(p, d) for p, d in sweeps]
    parts.append("<h2>Example frames: what the pipeline sees</h2>")
    if data_dir is None:
        parts.append('<p class="note">No dataset given (use --dataset DIR).</p>')
    else:
        try:
            parts.append(_examples(data_dir, signs, distances_mm))
        except DatasetError as exc:
            raise ReportError(str(exc)) from None
    parts.append("</body></html>")
    path = Path(out) if out is not None else root / "report.html"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return path
