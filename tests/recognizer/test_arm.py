"""Stage 3: arm angles and angular velocities (jsl.recognizer.arm)."""

from __future__ import annotations

import numpy as np
import pytest

from jsl_synth import J, rest_skeleton
from jsl.recognizer import angular_velocity, arm_angles_rad, arm_features
from jsl.recognizer.arm import arm_feature_names, n_arm_features


def one_arm(shoulder, elbow, hand):
    return (np.array([shoulder], float), np.array([elbow], float), np.array([hand], float))


def test_known_pose_paper_equations():
    # right arm, SDK metres: upper arm straight out to the subject's right (+x),
    # forearm rising 45 deg in the x-y plane and 30 deg towards the sensor in x-z
    s, e = np.array([0.2, 0.4, 2.0]), np.array([0.5, 0.4, 2.0])
    d = 0.25
    h = e + np.array([d, d, -d * np.tan(np.radians(30))])
    th = arm_angles_rad(*one_arm(s, e, h), variant="paper")[0]
    np.testing.assert_allclose(th, [np.pi / 4, -np.pi / 6, 0.0, 0.0], atol=1e-12)
    th2 = arm_angles_rad(*one_arm(s, e, h), variant="atan2")[0]
    np.testing.assert_allclose(th2, th, atol=1e-12)   # same where x3 - x2 > 0


def test_paper_variant_folds_and_atan2_does_not():
    s, e = np.array([0.0, 0.4, 2.0]), np.array([-0.3, 0.4, 2.0])   # upper arm along -x
    h = e + np.array([-0.2, 0.2, 0.0])                              # forearm up-left
    p = arm_angles_rad(*one_arm(s, e, h), variant="paper")[0]
    a = arm_angles_rad(*one_arm(s, e, h), variant="atan2")[0]
    assert p[0] == pytest.approx(-np.pi / 4)        # atan(0.2 / -0.2): folded
    assert a[0] == pytest.approx(3 * np.pi / 4)     # the real direction
    assert a[2] == pytest.approx(np.pi)              # upper arm pointing along -x
    assert p[2] == pytest.approx(0.0)


def test_vertical_segment_is_finite():
    """x2 == x1 (upper arm hanging straight down): the paper's ratio divides by zero."""
    s, e = np.array([0.2, 0.4, 2.0]), np.array([0.2, 0.1, 2.0])
    h = np.array([0.2, -0.2, 2.0])                  # forearm straight down as well
    for variant in ("paper", "atan2"):
        th = arm_angles_rad(*one_arm(s, e, h), variant=variant)[0]
        assert np.isfinite(th).all()
        assert th[0] == pytest.approx(-np.pi / 2) and th[2] == pytest.approx(-np.pi / 2)
    # coincident joints: 0, not NaN
    th = arm_angles_rad(*one_arm(s, s, s), variant="paper")[0]
    np.testing.assert_array_equal(th, 0.0)


def test_unit_variant_is_direction():
    s, e, h = [0.2, 0.4, 2.0], [0.2, 0.1, 2.0], [0.5, 0.1, 1.6]
    u = arm_angles_rad(*one_arm(s, e, h), variant="unit")[0]
    np.testing.assert_allclose(u, [0.6, 0.0, -0.8, 0.0, -1.0, 0.0], atol=1e-12)


def test_angular_velocity_eq7():
    a = np.array([[0.0], [0.1], [0.3], [0.2]])
    np.testing.assert_allclose(angular_velocity(a)[:, 0], [0.0, 0.1, 0.2, -0.1])


def test_atan2_velocity_wraps_across_branch_cut():
    a = np.array([[np.pi - 0.05], [-np.pi + 0.05]])      # a 0.1 rad turn through ±pi
    assert angular_velocity(a, wrap=True)[1, 0] == pytest.approx(0.1)
    assert angular_velocity(a)[1, 0] == pytest.approx(-2 * np.pi + 0.1)
    d = angular_velocity(np.array([[0.0], [np.pi]]), wrap=True)[1, 0]
    assert d == pytest.approx(np.pi)      # (-pi, pi]


@pytest.mark.parametrize("variant, dim", [("paper", 16), ("atan2", 16), ("unit", 24)])
def test_arm_features_layout(variant, dim):
    sk = rest_skeleton(5)
    sk[:, J["HAND_RIGHT"], 1] += np.linspace(0, 0.2, 5)   # right hand rises
    f = arm_features(sk, variant=variant)
    assert f.shape == (5, dim) == (5, n_arm_features(variant))
    assert len(arm_feature_names(variant)) == dim
    per = dim // 2
    left, right = f[:, :per], f[:, per:]
    half = per // 2
    np.testing.assert_array_equal(f[0, half:per], 0.0)        # velocity of frame 0
    np.testing.assert_allclose(left[:, half:], 0.0)           # left arm does not move
    assert np.abs(right[1:, half:]).sum() > 0


def test_left_right_mirror_symmetry():
    """Mirroring the subject (x -> -x, swapping sides) flips the sign of x-ratio angles."""
    sk = rest_skeleton(3)
    sk[:, J["HAND_RIGHT"]] += [0.05, 0.1, -0.2]
    sk[:, J["HAND_LEFT"]] += [-0.05, 0.1, -0.2]
    f = arm_features(sk, variant="paper")
    np.testing.assert_allclose(f[:, :4], -f[:, 8:12], atol=1e-12)


def test_bad_shape_raises():
    with pytest.raises(ValueError, match=r"\(T, 20, 3\)"):
        arm_features(np.zeros((5, 19, 3)))
    with pytest.raises(ValueError, match="variant"):
        arm_features(rest_skeleton(2), variant="nope")
