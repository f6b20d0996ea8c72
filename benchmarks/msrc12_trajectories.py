"""MSRC-12 gestures, real against simulated: body-normalised trajectory statistics.

For each gesture it prints, for the real instances of the chosen people (by default the
development people p01-p10 only) and for the simulator's scripts, the median and the
interquartile range over instances of a few numbers a gesture is made of:

========  ======================================================================
name      meaning (per instance; lengths in shoulder widths, SW)
========  ======================================================================
Rup Lup   highest right / left hand above the shoulder centre
Rfwd Lfwd furthest right / left hand in front of the shoulder centre
Rout Lout furthest right / left hand out to its own side of the shoulder centre
Rel_up    highest right elbow above the shoulder centre
hands     closest approach of the two hands
Rrom      right hand's range of motion (the 5-95 % extent, summed over the axes)
drop      the hip centre's fall: highest minus lowest height
lean_deg  the trunk's largest forward lean (hip centre -> shoulder centre)
Rfoot     the right foot's largest height above the left foot
Rfoot_fwd the right foot's furthest reach in front of the hip centre
dur_s     the instance's length in seconds
========  ======================================================================

The body frame is one per recording: up is the sensor's vertical, left the mean of the
shoulders' and hips' left-right vectors made horizontal, forward their cross product;
the unit is the median shoulder separation. Real instances are the importer's cuts
(halfway to the neighbouring action points), so ``dur_s`` differs by construction;
the simulated ones are whole scripts from rest to rest.

Simulated instances come from performing each script (inverse kinematics only, the
tracker's joints without sensor noise; no rendering) for sampled signers with the
usual per-performance variation, or from a generated dataset (``--synth DIR``).

Usage::

    python benchmarks/msrc12_trajectories.py --real DIR                 # p01-p10 vs scripts
    python benchmarks/msrc12_trajectories.py --real DIR --synth SYNTH   # vs a dataset
    python benchmarks/msrc12_trajectories.py --real DIR --gestures bow,kick --signers 6
    python benchmarks/msrc12_trajectories.py --real DIR --cache real_p01-p10.json   # read once
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

from jsl.core.dataset import Dataset, write_json_atomic
from jsl.core.recording import JOINT_INDEX

METRICS = ("Rup", "Lup", "Rfwd", "Lfwd", "Rout", "Lout", "Rel_up", "hands", "Rrom", "drop",
           "lean_deg", "Rfoot", "Rfoot_fwd", "dur_s")
DEV_PEOPLE = tuple(f"p{i:02d}" for i in range(1, 11))


def _j(name: str) -> int:
    return JOINT_INDEX[name]


def instance_metrics(sk_m: np.ndarray, fps: float) -> dict[str, float]:
    """The :data:`METRICS` of one instance from its (T, 20, 3) SDK-space skeleton."""
    sk = np.asarray(sk_m, np.float64)
    up = np.array([0.0, 1.0, 0.0])
    side = (sk[:, _j("SHOULDER_LEFT")] - sk[:, _j("SHOULDER_RIGHT")]
            + sk[:, _j("HIP_LEFT")] - sk[:, _j("HIP_RIGHT")]).mean(axis=0)
    left = side - side @ up * up
    left /= np.linalg.norm(left)
    fwd = np.cross(left, up)
    basis = np.stack([fwd, left, up])                       # rows: x fwd, y left, z up
    sw = float(np.median(np.linalg.norm(sk[:, _j("SHOULDER_LEFT")]
                                        - sk[:, _j("SHOULDER_RIGHT")], axis=1)))
    b = sk @ basis.T / sw                                   # (T, 20, 3) body frame, SW
    sc, hc = b[:, _j("SHOULDER_CENTER")], b[:, _j("HIP_CENTER")]
    hr, hl = b[:, _j("HAND_RIGHT")] - sc, b[:, _j("HAND_LEFT")] - sc
    trunk = sc - hc
    lean = np.degrees(np.arctan2(trunk[:, 0], trunk[:, 2]))
    lo, hi = np.percentile(b[:, _j("HAND_RIGHT")], [5, 95], axis=0)
    foot_r, foot_l = b[:, _j("FOOT_RIGHT")], b[:, _j("FOOT_LEFT")]
    return _floats({
        "Rup": hr[:, 2].max(), "Lup": hl[:, 2].max(),
        "Rfwd": hr[:, 0].max(), "Lfwd": hl[:, 0].max(),
        "Rout": (-hr[:, 1]).max(), "Lout": hl[:, 1].max(),
        "Rel_up": (b[:, _j("ELBOW_RIGHT")] - sc)[:, 2].max(),
        "hands": np.linalg.norm(hr - hl, axis=1).min(),
        "Rrom": float((hi - lo).sum()),
        "drop": hc[:, 2].max() - hc[:, 2].min(),
        "lean_deg": lean.max(),
        "Rfoot": (foot_r[:, 2] - foot_l[:, 2]).max(),
        "Rfoot_fwd": (foot_r - hc)[:, 0].max(),
        "dur_s": len(sk) / fps,
    })


def real_metrics(root: Path, people: tuple[str, ...]) -> dict[str, list[dict[str, float]]]:
    ds = Dataset.open(root)
    out: dict[str, list[dict[str, float]]] = {}
    for row in ds:
        if row["subject"] not in people:
            continue
        rec = ds.load(row, with_depth=False)
        out.setdefault(row["sign"], []).append(instance_metrics(rec.skeleton_m, rec.fps))
    return out


def _floats(d: dict[str, float]) -> dict[str, float]:
    return {k: float(v) for k, v in d.items()}


def synth_metrics(root: Path, label_map: dict[str, str]) -> dict[str, list[dict[str, float]]]:
    ds = Dataset.open(root)
    out: dict[str, list[dict[str, float]]] = {}
    for row in ds:
        rec = ds.load(row, with_depth=False)
        out.setdefault(label_map.get(row["sign"], row["sign"]), []).append(
            instance_metrics(rec.skeleton_m, rec.fps))
    return out


def scripted_metrics(vocabulary: str, names: list[str], n_signers: int, seed: int,
                     label_map: dict[str, str]) -> dict[str, list[dict[str, float]]]:
    """Perform every script for ``n_signers`` sampled signers (IK only, clean joints)."""
    from jsl.sim.body import sample_subject
    from jsl.sim.build import build_model
    from jsl.sim.camera import sensor_preset
    from jsl.sim.perform import Variation, perform
    from jsl.sim.signs import load_signs

    signs = load_signs(vocabulary)
    rng = np.random.default_rng(seed)
    sensor = sensor_preset("kinect_v1")
    out: dict[str, list[dict[str, float]]] = {}
    for k in range(n_signers):
        sm = build_model(sample_subject(f"sampled{k:03d}", rng=rng), sensor)
        for name in names:
            perf = Variation().sample(rng=rng)
            qpos, _ = perform(sm, signs[name], perf, fps=sensor.fps)
            world = sm.joint_positions_m(qpos)
            sdk = np.stack([-world[..., 1], world[..., 2], -world[..., 0]], axis=-1)
            out.setdefault(label_map.get(name, name), []).append(
                instance_metrics(sdk, sensor.fps))
    return out


def _summary(rows: list[dict[str, float]], metric: str) -> str:
    if not rows:
        return "-"
    v = np.array([r[metric] for r in rows])
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return f"{med:6.2f} [{q1:5.2f},{q3:5.2f}]"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--real", type=Path, required=True, help="imported MSRC-12 dataset folder")
    ap.add_argument("--people", default=",".join(DEV_PEOPLE),
                    help="real people to use (default: the development people p01-p10)")
    ap.add_argument("--synth", type=Path, help="a generated dataset instead of the scripts")
    ap.add_argument("--vocabulary", default="msrc12")
    ap.add_argument("--gestures", help="comma-separated script names (default: all)")
    ap.add_argument("--signers", type=int, default=4, help="sampled signers per script")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache", type=Path, help="JSON file keeping the real statistics "
                    "between runs (read if it exists for the same people, else written)")
    args = ap.parse_args(argv)

    from jsl.sim.signs import resolve_vocabulary, sign_names
    vocab_dir = resolve_vocabulary(args.vocabulary)
    labels_file = vocab_dir / "_labels.yaml"
    label_map = yaml.safe_load(labels_file.read_text()) if labels_file.is_file() else {}
    names = args.gestures.split(",") if args.gestures else list(sign_names(args.vocabulary))
    people = tuple(args.people.split(","))
    cached = json.loads(args.cache.read_text()) if args.cache and args.cache.is_file() else {}
    if cached.get("people") == list(people):
        real = cached["metrics"]
    else:
        real = real_metrics(args.real, people)
        if args.cache:
            write_json_atomic(args.cache, {"people": list(people), "metrics": real})
    sim = (synth_metrics(args.synth, label_map) if args.synth else
           scripted_metrics(args.vocabulary, names, args.signers, args.seed, label_map))
    for name in names:
        label = label_map.get(name, name)
        print(f"\n## {name} ({label}): real n={len(real.get(label, []))}, "
              f"simulated n={len(sim.get(label, []))}; median [IQR]")
        print(f"{'metric':10s} {'real':>21s} {'simulated':>21s}")
        for metric in METRICS:
            print(f"{metric:10s} {_summary(real.get(label, []), metric):>21s} "
                  f"{_summary(sim.get(label, []), metric):>21s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
