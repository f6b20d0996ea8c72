"""Tests of jsl.fidelity.depth: each statistic on frames with a known answer, and the
calibrated noise against the committed real statistics (assets/fidelity)."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from jsl.fidelity.depth import (
    DepthDataError,
    depth_statistics,
    incidence_statistics,
    read_depth_frames,
    silhouette_masks,
    simulated_depth_statistics,
)
from jsl.sim.camera import KINECT_V1
from jsl.sim.noise import noise_preset

ASSET = Path(__file__).resolve().parents[2] / "assets" / "fidelity" / "kinect_v1_depth.json"
H, W = 240, 320


def person(depth_mm: float = 1000.0) -> tuple[np.ndarray, np.ndarray]:
    """A flat elliptical 'body' on no background, and its true silhouette."""
    v, u = np.mgrid[0:H, 0:W]
    body = ((u - W / 2) / 60) ** 2 + ((v - H / 2) / 90) ** 2 < 1
    return np.where(body, depth_mm, 0).astype(np.uint16), body


def test_committed_statistics_name_their_source() -> None:
    real = json.loads(ASSET.read_text())
    assert real["source"]["repository"] == "github.com/jonathantompson/KinectHands"
    assert all(len(f["commit"]) == 40 for f in real["source"]["files"])
    assert 0 < real["edge_zero_fraction"] < 0.2
    assert 0 < real["isolated_hole_rate"] < 1e-3


def test_clean_silhouette_scores_zero_and_fringe_scores_high() -> None:
    depth, body = person()
    clean = depth_statistics([depth], [silhouette_masks(depth)])
    assert clean["edge_zero_fraction"] == 0
    assert clean["isolated_hole_rate"] == 0 and clean["interior_hole_fraction"] == 0
    # Salt-and-pepper fringe: half the pixels of the outer ring of the body lost.
    ring = body & ~cv2.erode(body.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    frayed = depth.copy()
    lost = ring & (np.random.default_rng(0).random(ring.shape) < 0.5)
    frayed[lost] = 0
    stats = depth_statistics([frayed], [silhouette_masks(frayed)])
    assert stats["edge_zero_fraction"] > 0.2


def test_holes_split_into_sensor_holes_and_enclosed_background() -> None:
    """A hole where the noise-free frame has no reading either is background seen
    through a gap, which the silhouette fill encloses; it is not counted on the body."""
    depth, _ = person()
    clean = depth.copy()
    clean[100:110, 150:160] = 0                          # a 100-px gap in the body
    noisy = clean.copy()
    noisy[140:142, 160:162] = 0                          # a 4-px sensor hole
    mask = silhouette_masks(noisy)
    stats = depth_statistics([noisy], [mask], [clean])
    inner = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert stats["interior_holes_on_body"] * inner.sum() == pytest.approx(4)
    assert stats["enclosed_background"] * inner.sum() == pytest.approx(100)
    with pytest.raises(ValueError, match="clean frame"):
        depth_statistics([noisy], [mask], [])


def test_isolated_holes_and_clusters_are_counted() -> None:
    depth, _ = person()
    holey = depth.copy()
    for v, u in ((100, 150), (120, 170), (140, 160)):   # three lone pixels
        holey[v, u] = 0
    holey[110:113, 140:143] = 0                          # one 9-px cluster
    mask = silhouette_masks(holey)
    stats = depth_statistics([holey], [mask])
    n_valid = int((mask & (holey > 0)).sum())
    assert stats["isolated_hole_rate"] * n_valid == pytest.approx(3, abs=0.5)
    inner = cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert stats["hole_clusters"]["per_10k_body_px"] * inner.sum() / 1e4 == pytest.approx(4)
    assert stats["hole_clusters"]["p90_px"] > 5


def test_noise_correlation_and_sigma_in_raw_units() -> None:
    """White raw-unit noise gives lag-1 ~0 and its sigma; smoothed noise correlates."""
    _, body = person()
    rng = np.random.default_rng(0)
    k_mm = 8 * 0.075 * 575.8 * 1000.0
    z = 1000.0
    results = {}
    for name, blur in (("white", 0.0), ("smooth", 1.5)):
        n = rng.standard_normal((H, W)).astype(np.float32)
        if blur:
            n = cv2.GaussianBlur(n, (0, 0), blur)
            n /= n.std()
        raw = np.rint(k_mm / z + 0.5 * n)                 # sigma 0.5 raw units, quantized
        depth = np.where(body, k_mm / raw, 0).round().astype(np.uint16)
        results[name] = depth_statistics([depth], [body])["noise"]
    assert abs(results["white"]["lag1_correlation"]) < 0.1
    # rounding adds 1/12; the 5x5 mean takes away 1/25 of the variance
    expected = np.sqrt((0.25 + 1 / 12) * 24 / 25)
    assert results["white"]["sigma_raw"] == pytest.approx(expected, rel=0.1)
    assert results["smooth"]["lag1_correlation"] > 0.25   # rounding noise is white


def test_calibrated_sigma_against_angle_within_20_percent_of_nguyen() -> None:
    inc = incidence_statistics(noise_preset("kinect_v1"), KINECT_V1, seed=5, frames=3)
    for row in inc["angles"]:
        ratio = row["sigma_mm"] / row["nguyen_sigma_mm"]
        if row["angle_deg"] <= 60:
            assert 0.8 <= ratio <= 1.2, row
            assert row["hole_fraction"] < 0.01, row            # few holes before 70 deg
    legacy = incidence_statistics(noise_preset("kinect_v1_legacy"), KINECT_V1, seed=5,
                                  frames=3)
    at60 = next(r for r in legacy["angles"] if r["angle_deg"] == 60)
    assert at60["sigma_mm"] / at60["nguyen_sigma_mm"] > 1.2  # what the calibration fixed


def test_reader_rejects_bad_files(tmp_path: Path) -> None:
    (tmp_path / "short.bin").write_bytes(b"\0" * 100)
    with pytest.raises(DepthDataError, match="short.bin"):
        read_depth_frames(tmp_path)
    with pytest.raises(DepthDataError, match="no depth frames"):
        read_depth_frames(tmp_path / "missing")
    good = tmp_path / "good"
    good.mkdir()
    frame = np.full((480, 640), 2500, np.uint16)
    frame[100:200, 100:200] = 900
    frame.astype("<u2").tofile(good / "f.bin")
    (d,) = read_depth_frames(good)
    assert d.shape == (240, 320) and d.max() == 900       # decimated; beyond 2 m cleared


@pytest.mark.slow
def test_simulated_statistics_hit_the_committed_real_ones() -> None:
    """The calibrated chain on a rendered signer: edge zero fraction, isolated-hole
    rate and the share of holes on the person within 2x of the real frames, the noise
    on smooth patches and its lag-1 correlation within 20 % (seed 3: neither the tuning
    seed 1 nor the reported seed 2; the chain before Nguyen's depth law read 0.70x and
    0.75x)."""
    real = json.loads(ASSET.read_text())
    sim = simulated_depth_statistics(3, distance_mm=900.0, frames=4)
    for key in ("edge_zero_fraction", "isolated_hole_rate", "interior_holes_on_body"):
        assert 0.5 <= sim[key] / real[key] <= 2.0, (key, sim[key], real[key])
    for key in ("sigma_raw", "lag1_correlation"):
        assert 0.8 <= sim["noise"][key] / real["noise"][key] <= 1.2, (key, sim["noise"])
    # the rest of the holes is background seen between the limbs, present without noise
    total = sim["interior_holes_on_body"] + sim["enclosed_background"]
    assert total == pytest.approx(sim["interior_hole_fraction"])


def test_a_640x480_render_is_decimated_like_the_real_frames() -> None:
    """At 640x480 the simulated frames are analysed at 320x240, as the real ones are: the
    same silhouette within a few per cent (not four times the pixels)."""
    low = simulated_depth_statistics(3, distance_mm=900.0, frames=2)
    high = simulated_depth_statistics(3, distance_mm=900.0, frames=2, resolution=(640, 480))
    assert high["setup"]["resolution"] == "640x480"
    assert high["body_pixels"] == pytest.approx(low["body_pixels"], rel=0.05)
    with pytest.raises(ValueError, match="640x480"):
        simulated_depth_statistics(3, frames=2, resolution=(512, 424))
