"""The MSRC-12 sim-to-real benchmark (benchmarks/msrc12_transfer.py): its real-feature
cache and its quick estimate that performs the scripts without rendering."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.core.readers import import_dataset
from jsl.core.recording import JOINT_INDEX
from jsl.recognizer.skeleton import SkeletonRecognizer
from jsl.sim.dataset import preset_config

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import msrc12_transfer as bench  # noqa: E402

FIX = Path(__file__).resolve().parents[1] / "fixtures" / "realdata" / "msrc12"


def test_the_real_feature_cache_is_remade_when_the_feature_settings_change(tmp_path):
    ds = Dataset.open(import_dataset(FIX, tmp_path / "ds", format="msrc12",
                                     missing_tags="whole"))
    cache = tmp_path / "real.npz"
    with_velocity = bench._real_features(ds, SkeletonRecognizer(), cache)
    assert cache.is_file() and len(with_velocity) == len(ds)
    again = bench._real_features(ds, SkeletonRecognizer(), cache)
    assert all(np.array_equal(a, b) for a, b in zip(with_velocity, again))
    without = bench._real_features(ds, SkeletonRecognizer(velocity=False), cache)
    assert without[0].shape[1] < with_velocity[0].shape[1]      # not the stale cache


def _one_kick():
    return preset_config("quick", vocabulary="msrc12", signs=("kick",), subjects="random:1",
                         distances_mm=(2500.0,), repetitions=1)


def test_performed_skeletons_follow_the_script_and_carry_tracker_noise():
    (spec, clean), = bench.performed_skeletons(_one_kick(), clean=True)
    (_, noisy), = bench.performed_skeletons(_one_kick())
    assert clean.shape == noisy.shape and clean.shape[1:] == (20, 3)
    hips_m = clean[:, JOINT_INDEX["HIP_CENTER"], 2]
    assert spec.sign == "kick" and 2.4 < hips_m.mean() < 3.2          # at the set distance
    error_m = np.linalg.norm(noisy - clean, axis=2)
    assert 0.0 < np.median(error_m) < 0.03                # a tracker's noise, not a new pose
    lift_m = clean[:, JOINT_INDEX["FOOT_RIGHT"], 1] - clean[:, JOINT_INDEX["FOOT_LEFT"], 1]
    assert lift_m.max() > 0.2 and abs(lift_m[0]) < 0.05   # the kick lifts the right foot


@pytest.mark.render
@pytest.mark.slow
def test_performed_skeletons_are_the_generators_clean_skeletons():
    from jsl.sim.sequence import simulate
    (spec, clean), = bench.performed_skeletons(_one_kick(), clean=True)
    rendered = simulate(spec).recording.skeleton_clean_m
    np.testing.assert_allclose(clean, rendered, atol=1e-5)


def test_every_msrc12_script_trains_under_its_gestures_label():
    """Performance styles: several scripts of one gesture share the gesture's label."""
    import yaml

    from jsl.sim.signs import resolve_vocabulary, sign_names
    names = sign_names("msrc12")
    labels = yaml.safe_load((resolve_vocabulary("msrc12") / "_labels.yaml").read_text())
    assert set(names) == set(labels)
    assert {labels[n] for n in names} == {f"G{i}" for i in range(1, 13)}
    base = {g: n for n, g in labels.items() if n in names and not any(
        n.startswith(m + "_") for m in names)}
    assert len(base) == 12                                     # one main script a gesture
    styles = [n for n in names if n not in base.values()]
    assert styles and all(n.startswith(base[labels[n]] + "_") for n in styles)


def _right_hand_reach(sign):
    """The right hand's highest point above the shoulder centre and furthest reach to the
    left of it (m), performed without noise."""
    config = preset_config("quick", vocabulary="msrc12", signs=(sign,), subjects="random:1",
                           distances_mm=(2500.0,), repetitions=1)
    (_, sk), = bench.performed_skeletons(config, clean=True)
    rel = sk[:, JOINT_INDEX["HAND_RIGHT"]] - sk[:, JOINT_INDEX["SHOULDER_CENTER"]]
    return rel[:, 1].max(), -rel[:, 0].min()        # SDK: +y up, +x the subject's right


def test_change_weapon_over_reaches_higher_and_further_across_than_change_weapon():
    up_m, across_m = _right_hand_reach("change_weapon")
    over_up_m, over_across_m = _right_hand_reach("change_weapon_over")
    assert over_up_m > up_m + 0.1 and over_across_m > across_m + 0.05
    assert over_across_m > 0.1                    # past the midline, towards the left shoulder


def test_adapt_options_change_fields_of_the_settings_and_bad_ones_are_named():
    from jsl.recognizer.adapt import AdaptSettings
    assert bench._adapt_settings("") == AdaptSettings()
    got = bench._adapt_settings("standardise=false,self_train_fraction=0.8")
    assert got == AdaptSettings(standardise=False, self_train_fraction=0.8)
    with pytest.raises(SystemExit, match="--adapt: .*colour"):
        bench._adapt_settings("colour=red")
    with pytest.raises(SystemExit, match="self_train_fraction"):
        bench._adapt_settings("self_train_fraction=2")
    with pytest.raises(SystemExit, match="KEY=VALUE"):
        bench._adapt_settings("standardise")
