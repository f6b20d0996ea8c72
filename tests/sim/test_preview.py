"""Pictures of stored recordings: the body-relief colour map, its colour bar, `jsl show`."""

from dataclasses import replace
from pathlib import Path

import cv2
import imageio.v3 as iio
import numpy as np
import pytest

from jsl.cli import main
from jsl.core.readers.capture import read_capture
from jsl.core.recording import save_recording
from jsl.sim.preview import (COLOUR_BAR_PX, body_depth_range_mm, colour_bar, depth_image,
                             relief_image, render_frame)

CAPTURE = Path(__file__).parents[1] / "fixtures" / "realdata" / "capture" / "kinect_v1_packed"


@pytest.fixture(scope="module")
def capture():
    return read_capture(CAPTURE)


def test_range_spans_the_users_depths(capture):
    near, far = body_depth_range_mm(capture, pad_mm=0.0, low_pct=0.0, high_pct=100.0)
    body = capture.depth_mm[capture.user_mask]
    assert (near, far) == (body.min(), body.max())
    # without a mask: the tracked joints' depths, widened
    bare = replace(capture, user_mask=None)
    z_mm = 1000 * capture.skeleton_m[..., 2][capture.tracking_state > 0]
    assert body_depth_range_mm(bare) == (z_mm.min() - 300, z_mm.max() + 300)


def test_colour_bar_runs_from_near_to_far():
    bar = colour_bar(200, 1900.0, 2400.0)
    assert bar.shape == (200, COLOUR_BAR_PX, 3)
    ramp = depth_image(np.array([[1900, 2400]], np.uint16), near_mm=1900, far_mm=2400)[0]
    np.testing.assert_array_equal(bar[10, 8], ramp[0])          # top: near (warm)
    np.testing.assert_array_equal(bar[189, 8], ramp[1])         # bottom: far


def test_relief_paints_only_the_body_and_leaves_no_reading_black(capture):
    d, m = capture.depth_mm[0], capture.user_mask[0]
    img = relief_image(d, *body_depth_range_mm(capture), m)
    grey = (img[..., 0] == img[..., 1]) & (img[..., 1] == img[..., 2])
    assert grey[~m].all() and not grey[m & (d > 0)].all()
    assert not img[d == 0].any()
    frame = render_frame(capture, 0, scale=2)
    assert frame.shape == (2 * d.shape[0], 2 * d.shape[1] + COLOUR_BAR_PX, 3)


@pytest.mark.render
@pytest.mark.slow
def test_relief_shows_the_arms_in_front_of_the_body():
    """The 0.8-4 m map gives the body a few dozen colours; the body's own range
    a few hundred, so the arms read apart from the torso."""
    from jsl.sim.body import get_subject
    from jsl.sim.camera import sensor_preset
    from jsl.sim.noise import noise_preset
    from jsl.sim.sequence import SequenceSpec, simulate
    from jsl.sim.skeleton_noise import SkeletonNoise
    spec = SequenceSpec(sign="meet", subject=get_subject("ken"), distance_mm=2500.0,
                        repetition=0, seed=1, sensor=sensor_preset("kinect_v1"),
                        noise=noise_preset("ideal"), skeleton_noise=SkeletonNoise(level=0))
    rec = simulate(spec).recording
    k = rec.n_frames // 2
    d, m = rec.depth_mm[k], rec.user_mask[k]
    near, far = body_depth_range_mm(rec)
    assert far - near < 800 and near <= np.percentile(d[m], 1) and far >= np.percentile(d[m], 99)
    colours = lambda img: len(np.unique(img[m].reshape(-1, 3), axis=0))  # noqa: E731
    assert colours(relief_image(d, near, far, m)) > 4 * colours(depth_image(d))


def test_show_writes_a_gif_a_sheet_and_a_frame(capture, tmp_path, capsys):
    seq = save_recording(tmp_path / "rec.npz", capture)
    gif, sheet, one = tmp_path / "a.gif", tmp_path / "s.png", tmp_path / "f.png"
    assert main(["show", str(seq), "--out", str(gif)]) == 0
    frames = iio.imread(gif, index=None)
    assert frames.shape[0] == capture.n_frames
    assert main(["show", str(seq), "--out", str(sheet)]) == 0
    assert main(["show", str(seq), "--out", str(one), "--frame", "2"]) == 0
    np.testing.assert_array_equal(cv2.imread(str(one)), render_frame(capture, 2, scale=2))
    assert main(["show", str(seq), "--out", str(tmp_path / "x.jpg")]) == 2
    assert main(["show", str(seq), "--out", str(one), "--frame", "99"]) == 2
    assert "outside" in capsys.readouterr().err
    skeleton_only = save_recording(tmp_path / "sk.npz", replace(capture, depth_mm=None,
                                                                user_mask=None))
    assert main(["show", str(skeleton_only), "--out", str(gif)]) == 2
    assert "no depth frames" in capsys.readouterr().err
