"""Per-recording extraction, missing-data handling and the hand PCA (jsl.recognizer.features)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from jsl_synth import INTR, J, make_recording
from jsl.recognizer import FeatureConfig, HandPCA, Recording, extract_features, extract_frames
from jsl.recognizer.features import fill_invalid, fill_joints, joint_validity
from jsl.core.recording import NOT_TRACKED


def with_changes(rec: Recording, **kw) -> Recording:
    return dataclasses.replace(rec, **kw)


@pytest.fixture(scope="module")
def rec():
    return make_recording("circle", 16, seed=1)


def test_shapes_and_validity(rec):
    ff = extract_frames(rec)
    assert ff.arm.shape == (16, 16) and ff.hand.shape == (16, 2, 256)
    assert ff.hand_valid.shape == (16, 2) and ff.hand_valid.all()
    assert ff.arm_valid.all() and ff.label == "circle_disc"
    assert np.isfinite(ff.arm).all() and np.isfinite(ff.hand).all()
    assert ff.config == FeatureConfig().to_dict()


def test_skeleton_only_gives_arm_features_only(rec):
    sk_only = with_changes(rec, depth_mm=None, user_mask=None)
    ff = extract_frames(sk_only)
    assert ff.hand is None and not ff.hand_valid.any()
    np.testing.assert_array_equal(ff.arm, extract_frames(rec).arm)


def test_untracked_and_zero_joints_are_interpolated(rec):
    sk = rec.skeleton_m.copy()
    ts = rec.tracking_state.copy()
    ts[5:8, J["HAND_RIGHT"]] = NOT_TRACKED
    sk[10, J["ELBOW_RIGHT"]] = 0.0                      # SDK "no data"
    bad = with_changes(rec, skeleton_m=sk, tracking_state=ts)
    ff = extract_frames(bad)
    assert not ff.hand_valid[5:8, 1].any() and ff.hand_valid[5:8, 0].all()
    assert not ff.arm_valid[5:8, 1].any() and not ff.arm_valid[10, 1]
    assert np.isfinite(ff.arm).all()
    # hold-last-valid fill of the descriptor
    for t in (5, 6, 7):
        np.testing.assert_array_equal(ff.hand[t, 1], ff.hand[4, 1])
    # the filled joint lies on the segment between its valid neighbours
    filled, valid = fill_joints(sk, ts)
    np.testing.assert_allclose(filled[6, J["HAND_RIGHT"]],
                               sk[4, J["HAND_RIGHT"]] + (sk[8, J["HAND_RIGHT"]]
                                                         - sk[4, J["HAND_RIGHT"]]) / 2,
                               rtol=1e-6)
    assert not valid[10, J["ELBOW_RIGHT"]]


def test_joint_never_valid_zeroes_its_arm(rec):
    ts = rec.tracking_state.copy()
    ts[:, J["ELBOW_LEFT"]] = NOT_TRACKED
    ff = extract_frames(with_changes(rec, tracking_state=ts))
    np.testing.assert_array_equal(ff.arm[:, :8], 0.0)
    assert np.abs(ff.arm[:, 8:]).sum() > 0
    assert ff.hand_valid[:, 0].all()      # the hand is still seen; orientation falls back


def test_hand_outside_image_is_marked_and_held(rec):
    sk = rec.skeleton_m.copy()
    sk[3:6, J["HAND_LEFT"], 0] = -3.0                 # far outside the field of view
    ff = extract_frames(with_changes(rec, skeleton_m=sk))
    assert not ff.hand_valid[3:6, 0].any() and ff.hand_valid[:3, 0].all()
    np.testing.assert_array_equal(ff.hand[4, 0], ff.hand[2, 0])


def test_all_zero_depth_is_all_invalid(rec):
    zero = with_changes(rec, depth_mm=np.zeros_like(rec.depth_mm))
    ff = extract_frames(zero)
    assert not ff.hand_valid.any()
    np.testing.assert_array_equal(ff.hand, 0.0)
    assert np.isfinite(ff.arm).all()


def test_nan_joint_is_invalid_not_a_crash(rec):
    sk = rec.skeleton_m.copy()
    sk[2, J["HAND_RIGHT"]] = np.nan
    ff = extract_frames(with_changes(rec, skeleton_m=sk))
    assert not ff.hand_valid[2, 1] and np.isfinite(ff.arm).all()


def test_fill_invalid_modes():
    v = np.array([[0.0], [1.0], [2.0], [3.0], [4.0]])
    valid = np.array([False, True, False, False, True])
    np.testing.assert_array_equal(fill_invalid(v, valid, mode="hold")[:, 0], [1, 1, 1, 1, 4])
    np.testing.assert_allclose(fill_invalid(v, valid, mode="interpolate")[:, 0],
                               [1, 1, 2, 3, 4])
    np.testing.assert_array_equal(fill_invalid(v, valid, mode="zero")[:, 0], [0, 1, 0, 0, 4])
    np.testing.assert_array_equal(fill_invalid(v, np.zeros(5, bool))[:, 0], 0.0)
    with pytest.raises(ValueError, match="mode"):
        fill_invalid(v, valid, mode="nope")


def test_joint_validity_rules():
    sk = np.ones((2, 20, 3))
    ts = np.full((2, 20), 2)
    ts[0, 0] = 0
    ts[0, 1] = 1
    sk[1, 2] = 0.0
    sk[1, 3, 0] = np.inf
    v = joint_validity(sk, ts)
    assert not v[0, 0] and v[0, 1] and not v[1, 2] and not v[1, 3]
    assert not joint_validity(sk, ts, min_state=2)[0, 1]


def test_unknown_option_is_a_type_error(rec):
    with pytest.raises(TypeError, match="unknown feature option"):
        extract_frames(rec, bogus=1)


def test_extract_features_list_and_options(rec):
    out = extract_features([rec, rec], arm_variant="unit")
    assert len(out) == 2 and out[0].arm.shape == (16, 24)
    assert out[0].config["arm_variant"] == "unit"


def test_arm_features_do_not_depend_on_distance():
    """The proposed arm features are angles: the same motion at 2 m and 3 m agrees."""
    near = extract_frames(make_recording("circle", 12, seed=4, distance_m=2.0, with_depth=False))
    far = extract_frames(make_recording("circle", 12, seed=4, distance_m=3.0, with_depth=False))
    np.testing.assert_allclose(near.arm, far.arm, atol=1e-5)


def test_hand_pca_uses_valid_training_frames_only():
    rs = np.random.RandomState(0)   # fixed seed: random descriptor-like rows
    X = rs.normal(size=(50, 2 * 256))
    valid = np.ones((50, 2), bool)
    valid[:10, 1] = False
    pca = HandPCA(n_components=8).fit(X, valid=valid)
    np.testing.assert_allclose(pca.pcas_[1].mean_, X[10:, 256:].mean(axis=0))
    np.testing.assert_allclose(pca.pcas_[0].mean_, X[:, :256].mean(axis=0))
    X2 = X.copy()
    X2[:10, 256:] = 1e6                 # junk in the invalid frames changes nothing
    pca2 = HandPCA(n_components=8).fit(X2, valid=valid)
    np.testing.assert_allclose(pca2.transform(X), pca.transform(X))
    assert pca.transform(X).shape == (50, 16)
    shared = HandPCA(n_components=8, shared=True).fit(X, valid=valid)
    assert len(shared.pcas_) == 1 and shared.transform(X).shape == (50, 16)


def test_hand_pca_edge_cases():
    X = np.arange(3 * 8, dtype=float).reshape(3, 8) ** 1.5
    pca = HandPCA(n_components=5, n_hands=2).fit(X)      # 3 frames < 5 components
    out = pca.transform(X)
    assert out.shape == (3, 10)
    np.testing.assert_array_equal(out[:, 3:5], 0.0)      # surplus components are 0
    with pytest.raises(ValueError, match="no valid training frames"):
        HandPCA(n_components=2).fit(X, valid=np.array([[True, False]] * 3))
    with pytest.raises(ValueError, match="NaN"):
        HandPCA().fit(np.full((3, 8), np.nan))


def test_hand_lda_keeps_what_separates_the_labels():
    """Two handshapes that differ along a direction of small variance, with a nuisance
    (pose, size) of large variance along another: one PCA component keeps the nuisance and
    cannot tell the shapes apart, one LDA component keeps the shape difference."""
    rng = np.random.default_rng(3)
    n, d = 400, 20
    y = np.repeat(["fist", "flat"], n // 2)
    X = rng.normal(scale=0.1, size=(n, d))
    X[:, 0] += rng.normal(scale=5.0, size=n)            # nuisance: large variance
    X[:, 1] += np.where(y == "fist", -0.5, 0.5)         # shape: small variance
    X2 = np.concatenate([X, X[::-1]], axis=1)           # two hands
    valid = np.ones((n, 2), bool)

    def separation(z):
        a, b = z[y == "fist"], z[y == "flat"]
        return abs(a.mean() - b.mean()) / np.sqrt(0.5 * (a.var() + b.var()))

    pca = HandPCA(n_components=1).fit(X2, valid=valid).transform(X2)
    lda = HandPCA(n_components=1, method="lda").fit(X2, y, valid=valid)
    out = lda.transform(X2)
    assert out.shape == (n, 2)
    assert separation(pca[:, 0]) < 0.5 and separation(out[:, 0]) > 5
    wide = HandPCA(n_components=4, method="lda").fit(X2, y, valid=valid).transform(X2)
    np.testing.assert_array_equal(wide.reshape(n, 2, 4)[:, :, 1:], 0.0)   # 2 labels: 1 axis
    with pytest.raises(ValueError, match="needs frame labels"):
        HandPCA(method="lda").fit(X2, valid=valid)
    with pytest.raises(ValueError, match="method must be"):
        HandPCA(method="ica").fit(X2)


def test_hand_pca_lda_is_the_discriminant_of_the_principal_components():
    """method="pca-lda" with more columns than kept principal directions: one stored
    projection of the descriptor equal to the LDA of the PCA's scores, which on new frames
    still tells apart two shapes that differ along a small-variance direction."""
    from sklearn.decomposition import PCA

    from jsl.recognizer.reduce import LDA_PRIOR_COMPONENTS, _lda_projection
    rng = np.random.default_rng(5)
    n, d = 100, LDA_PRIOR_COMPONENTS + 72

    def frames(m):
        y = np.repeat(["fist", "flat"], m // 2)
        X = rng.normal(scale=0.1, size=(m, d))
        X[:, :10] += rng.normal(scale=3.0, size=(m, 10))        # nuisance: large variance
        X[:, 10] += np.where(y == "fist", -0.6, 0.6)            # shape: small variance
        return X, y

    X, y = frames(n)
    red = HandPCA(n_components=1, n_hands=1, method="pca-lda").fit(X, y)
    proj = red.pcas_[0]
    assert proj.components_.shape == (1, d) and proj.whiten is False
    k = min(LDA_PRIOR_COMPONENTS, n - 1)
    pca = PCA(n_components=k, svd_solver="full").fit(X)
    ref = _lda_projection(pca.transform(X), y, 1).transform(pca.transform(X))
    np.testing.assert_allclose(abs(np.corrcoef(red.transform(X)[:, 0], ref[:, 0])[0, 1]), 1.0,
                               atol=1e-3)
    Xn, yn = frames(400)
    z = red.transform(Xn)[:, 0]
    a, b = z[yn == "fist"], z[yn == "flat"]
    assert abs(a.mean() - b.mean()) / np.sqrt(0.5 * (a.var() + b.var())) > 2
    with pytest.raises(ValueError, match="needs frame labels"):
        HandPCA(method="pca-lda").fit(np.concatenate([X, X], axis=1))


@pytest.mark.parametrize("n", [30, 40, 400])   # fewer, as many, and more frames than values
def test_principal_directions_are_the_pca_components(n):
    """The top-k eigenvectors of the covariance (many frames) or the SVD (few frames):
    the PCA's components, largest variance first, up to sign."""
    from sklearn.decomposition import PCA

    from jsl.recognizer.reduce import _principal_directions
    rng = np.random.default_rng(6)
    d, k = 40, 7
    X = rng.normal(size=(n, d)) * np.geomspace(10.0, 0.1, d) + 3.0
    mean, directions = _principal_directions(X, k)
    ref = PCA(n_components=k, svd_solver="full").fit(X)
    np.testing.assert_allclose(mean, ref.mean_, atol=1e-12)
    assert directions.shape == (k, d)
    np.testing.assert_allclose(np.abs((directions * ref.components_).sum(axis=1)), 1.0,
                               atol=1e-9)


def test_intrinsics_used_for_projection(rec):
    """Changing the focal length changes the crops (features), not the arm angles."""
    from jsl.recognizer import Intrinsics
    other = Intrinsics(320, 240, INTR.fx * 1.2, INTR.fy * 1.2, INTR.cx, INTR.cy)
    ff = extract_frames(with_changes(rec, intrinsics=other))
    np.testing.assert_array_equal(ff.arm, extract_frames(rec).arm)


def _hands_offset(rec: Recording, offsets_m: dict[str, tuple[float, float, float]]) -> Recording:
    """``rec`` with a constant offset on each hand joint (a Kinect tracker's bias)."""
    sk = rec.skeleton_m.copy()
    for side, offset in offsets_m.items():
        sk[:, J[f"HAND_{side}"]] += np.asarray(offset, np.float32)
    return with_changes(rec, skeleton_m=sk)


def test_measured_hand_point_removes_the_hand_joints_bias(rec):
    """With ``hand_point="measured"`` the arm features and descriptors come from the hand
    seen in depth: centimetres of constant hand-joint bias barely move them, where the
    paper's joint-based arm angles change by radians; the 400 mm search window keeps the
    fingertips in view when the joint is off, so the keypoint moves less than with 250 mm."""
    biased = _hands_offset(rec, {"LEFT": (0.04, -0.03, 0.04), "RIGHT": (-0.03, 0.05, -0.04)})
    common = {"keypoint": "tip", "orientation": "blob", "arm_variant": "atan2",
              "hand_position": True, "component": "nearest"}

    def change(**kw):
        """Largest arm-feature change; median relative change of the hand descriptors."""
        cfg = FeatureConfig(**{**common, **kw})
        a, b = extract_frames(rec, cfg), extract_frames(biased, cfg)
        rel = np.linalg.norm(b.hand - a.hand, axis=-1) / np.linalg.norm(a.hand, axis=-1)
        return np.abs(b.arm - a.arm).max(), np.median(rel)

    paper_arm, paper_hand = change(keypoint="joint", orientation="elbow")
    joint_arm, _ = change(hand_point="joint")
    small_arm, _ = change(hand_point="measured")
    big_arm, big_hand = change(hand_point="measured", tip_search_mm=400.0)
    assert paper_arm > 0.3 and joint_arm > 0.3 and paper_hand > 0.5
    assert big_arm < 0.05 and big_hand < 0.05
    assert big_arm < small_arm


def test_measured_hand_point_needs_the_tip_keypoint_and_falls_back_without_depth(rec):
    with pytest.raises(ValueError, match="keypoint='tip'"):
        FeatureConfig(hand_point="measured")
    with pytest.raises(ValueError, match="tip_search_mm"):
        FeatureConfig(keypoint="tip", tip_search_mm=0.0)
    cfg = FeatureConfig(keypoint="tip", hand_point="measured")
    sk_only = with_changes(rec, depth_mm=None, user_mask=None)
    np.testing.assert_array_equal(extract_frames(sk_only, cfg).arm,
                                  extract_frames(sk_only, dataclasses.replace(
                                      cfg, hand_point="joint")).arm)
    # a hand never seen in depth keeps its joint; one seen sometimes is interpolated
    blank = with_changes(rec, depth_mm=np.zeros_like(rec.depth_mm))
    np.testing.assert_allclose(extract_frames(blank, cfg).arm, extract_frames(
        blank, dataclasses.replace(cfg, hand_point="joint")).arm)


def test_search_window_segments_once_and_agrees_with_segmenting_twice(rec):
    """With ``tip_search_mm`` the final mask is cut out of the search window's
    segmentation; on a clean frame it is the mask a second segmentation at the keypoint
    finds."""
    from jsl.recognizer.hand import _crop_and_segment, segmented_hands
    cfg = FeatureConfig(keypoint="tip", orientation="blob", component="nearest",
                        max_behind_joint_mm=150.0, gate_behind_joint_mm=400.0,
                        tip_search_mm=400.0)
    sk, valid = fill_joints(rec.skeleton_m, rec.tracking_state)
    for t in (0, 7, 15):
        found = list(segmented_hands(rec.depth_mm[t], rec.user_mask[t], sk[t], valid[t],
                                      rec.intrinsics, cfg))
        assert [h for h, *_ in found] == [0, 1]
        for _, crop, mask, point in found:
            again, mask2 = _crop_and_segment(rec.depth_mm[t], point, rec.intrinsics,
                                             rec.user_mask[t], cfg)
            assert crop.geometry == again.geometry
            assert np.count_nonzero(mask & mask2) / np.count_nonzero(mask | mask2) > 0.9


def test_hand_positions_split_moving_together_from_moving_against():
    """Mean and half difference of the hands: hands lowered together move only the mean,
    hands moved like the pans of a balance only the half difference; in shoulder widths."""
    from jsl.recognizer.features import hand_positions
    t = np.linspace(0, 2 * np.pi, 30)
    sk = np.zeros((30, 20, 3))
    sk[:, J["SHOULDER_LEFT"], 0], sk[:, J["SHOULDER_RIGHT"], 0] = -0.2, 0.2   # width 0.4 m
    sk[:, J["HAND_LEFT"], 0], sk[:, J["HAND_RIGHT"], 0] = -0.15, 0.15
    together, against = sk.copy(), sk.copy()
    together[:, J["HAND_LEFT"], 1] = together[:, J["HAND_RIGHT"], 1] = -0.1 * t
    against[:, J["HAND_LEFT"], 1], against[:, J["HAND_RIGHT"], 1] = 0.1 * np.sin(t), \
        -0.1 * np.sin(t)
    pt, pa = hand_positions(together), hand_positions(against)
    assert pt.shape == (30, 12)
    np.testing.assert_allclose(pt[:, 1], -0.1 * t / 0.4)              # mean y
    np.testing.assert_allclose(pt[:, 4], 0.0, atol=1e-12)             # half difference y
    np.testing.assert_allclose(pa[:, 1], 0.0, atol=1e-12)
    np.testing.assert_allclose(pa[:, 4], 0.1 * np.sin(t) / 0.4)
    np.testing.assert_allclose(pt[:, 3], -0.15 / 0.4)                 # half difference x
    np.testing.assert_allclose(pa[1:, 10], np.diff(pa[:, 4]))         # its frame difference
    np.testing.assert_allclose(hand_positions(2 * against), pa)        # scale-free


def test_orientation_is_the_elbow_to_hand_angle_or_else_the_previous_one(rec):
    """One orientation rule (jsl.recognizer.hand.hand_angle_rad) for batch, stream and report:
    the paper's elbow→hand angle; the previous orientation where the forearm is too short
    in the image or the elbow was never seen."""
    from jsl.recognizer.descriptor import hand_orientation_rad
    from jsl.recognizer.hand import hand_angle_rad, segmented_hands
    cfg = FeatureConfig()
    sk, valid = fill_joints(rec.skeleton_m, rec.tracking_state)
    _, crop, mask, _ = next(segmented_hands(rec.depth_mm[0], rec.user_mask[0], sk[0], valid[0],
                                            rec.intrinsics, cfg))
    centre = np.asarray(crop.geometry.center_px, float)
    elbow = centre + np.array([-30.0, 40.0])
    assert hand_angle_rad(crop, mask, elbow, True, 0.7, cfg) == hand_orientation_rad(elbow, centre)
    assert hand_angle_rad(crop, mask, centre + 0.5, True, 0.7, cfg) == 0.7
    assert hand_angle_rad(crop, mask, elbow, False, 0.7, cfg) == 0.7
