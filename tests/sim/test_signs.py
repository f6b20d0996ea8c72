"""Tests for sim/signs.py and the sign data in assets/signs/."""

from __future__ import annotations

import dataclasses
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from jsl.sim import signs as S

SPEC_MD = Path("/work/shared/reference/jsl_signs.md")
PAIRS = [("meet", "marry"), ("size", "compare"), ("tanabata", "shougatsu")]
M = np.diag([1.0, -1.0, 1.0])


@pytest.fixture(scope="module")
def signs():
    return S.load_signs()


@pytest.fixture(scope="module")
def vocab():
    return S.load_vocabulary()


def _raw_files():
    d = S.default_directory()
    return {p.stem: yaml.safe_load(p.read_text(encoding="utf-8"))
            for p in sorted(d.glob("*.yaml")) if not p.name.startswith("_")}


def _raw_hands(raw):
    """(t, side, value) for every hand entry of a raw sign file, `both` expanded."""
    for key in raw["keys"]:
        for side in S.SIDES:
            v = key.get("both", key.get(side)) if "both" in key else key.get(side)
            if v is not None:
                yield key["t"], side, v


# --------------------------------------------------------------------------- data


def test_all_14_signs_load_in_order(signs):
    assert tuple(signs) == S.SIGN_NAMES
    assert len(signs) == 14
    for name, s in signs.items():
        assert s.name == name
        assert s.hands in (1, 2) and s.duration_s > 0 and s.ja and s.confidence
        assert Path(s.source).name == f"{name}.yaml"
    assert signs["come"].hands == 1 and signs["place"].hands == 1


def test_default_directory_holds_vocabulary_and_14_files():
    d = S.default_directory()
    assert (d / "_vocabulary.yaml").is_file()
    assert sorted(p.stem for p in d.glob("*.yaml") if not p.name.startswith("_")) \
        == sorted(S.SIGN_NAMES)


def test_descriptions_are_one_line(signs):
    for s in signs.values():
        assert isinstance(s.description, str) and s.description.strip() == s.description
        assert "\n" not in s.description and 20 < len(s.description) < 200


def test_frozen(signs):
    with pytest.raises(dataclasses.FrozenInstanceError):
        signs["meet"].name = "x"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        signs["meet"].keys["L"][1].handshape.spread = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        signs["meet"].keys["L"][1].p[0] = 9.0


@pytest.mark.parametrize("a,b", PAIRS)
def test_pairs_share_positions_and_differ_in_handshape(signs, a, b):
    sa, sb = signs[a], signs[b]
    assert sa.pair == b and sb.pair == a
    assert sa.duration_s == sb.duration_s
    for side in S.SIDES:
        ka, kb = sa.keys[side], sb.keys[side]
        assert [k.t for k in ka] == [k.t for k in kb]
        for x, y in zip(ka, kb):
            np.testing.assert_array_equal(x.p, y.p)
            if x.pose is None:
                assert x.handshape != y.handshape
    t = np.linspace(0, 1, 301)
    pa, pb = sa.sample(t), sb.sample(t)
    for side in S.SIDES:
        np.testing.assert_array_equal(pa[side].position, pb[side].position)
        assert np.abs(pa[side].handshape - pb[side].handshape).max() >= 0.45


def test_raw_pair_p_identical():
    raw = _raw_files()
    for a, b in PAIRS:
        ha = [(t, s, v if isinstance(v, str) else v["p"]) for t, s, v in _raw_hands(raw[a])]
        hb = [(t, s, v if isinstance(v, str) else v["p"]) for t, s, v in _raw_hands(raw[b])]
        assert sorted(ha, key=str) == sorted(hb, key=str)


def test_t_monotonic_from_0_to_1(signs):
    for name, raw in _raw_files().items():
        ts = [k["t"] for k in raw["keys"]]
        assert ts[0] == 0.0 and ts[-1] == 1.0 and all(b > a for a, b in zip(ts, ts[1:])), name
    for s in signs.values():
        for side in S.SIDES:
            ts = s.key_times(side)
            assert ts[0] == 0.0 and ts[-1] == 1.0 and np.all(np.diff(ts) > 0)


def test_raw_n_f_unit_and_orthogonal(vocab):
    raw = _raw_files()
    vals = [v for r in raw.values() for _, _, v in _raw_hands(r) if isinstance(v, dict)]
    vals += [yaml.safe_load((S.default_directory() / "_vocabulary.yaml").read_text())
             ["poses"]["REST"]]
    assert len(vals) > 100
    for v in vals:
        n, f = np.array(v["n"], float), np.array(v["f"], float)
        assert abs(np.linalg.norm(n) - 1) < 1e-3 and abs(np.linalg.norm(f) - 1) < 1e-3
        assert abs(n @ f) < 1e-3
        assert v["hs"] in vocab.handshapes


def test_target_norms(signs, vocab):
    rest = np.linalg.norm(vocab.poses["REST"].p)
    assert 0.91 < rest < 0.925
    for s in signs.values():
        for side in S.SIDES:
            for k in s.keys[side]:
                if k.pose is None:
                    assert np.linalg.norm(k.p) <= 0.82 + 1e-9, (s.name, side, k.t)
                else:
                    assert k.pose == "REST"


def test_rest_and_neutral_constants_match_vocabulary(vocab):
    rest = vocab.poses["REST"]
    np.testing.assert_array_equal(rest.p, S.REST_POSITION)
    np.testing.assert_array_equal(rest.n, S.REST_NORMAL)
    np.testing.assert_array_equal(rest.f, S.REST_FINGER)
    assert rest.handshape.name == S.REST_HANDSHAPE
    assert S.REST.p is not None and np.array_equal(S.REST.p, S.REST_POSITION)
    np.testing.assert_array_equal(vocab.landmarks["neutral_space"], S.NEUTRAL_SPACE)
    np.testing.assert_array_equal(S.NEUTRAL_SPACE, [0.50, -0.15, -0.25])


def test_handshape_vectors(vocab):
    hs = vocab.handshapes
    assert set(hs) == {"RELAXED", "FLAT", "FIST", "INDEX", "THUMB", "PINKY", "L", "SEVEN", "CLAW"}
    assert S.HANDSHAPE_DIM == len(S.HANDSHAPE_FIELDS) == 8
    np.testing.assert_allclose(hs["FIST"].as_vector(), [0.6, 1, 1, 1, 1, 0, 0, 1])
    np.testing.assert_allclose(hs["CLAW"].as_vector(), [0.35, .45, .45, .45, .45, .5, .5, 0])
    np.testing.assert_allclose(hs["L"].as_vector(), [0, 0, 1, 1, 1, 0.3, 1.0, 0])
    assert hs["FLAT"].thumb_abduction == 0 and hs["FLAT"].thumb_opposition == 0
    assert hs["PINKY"].thumb_opposition == 1 and hs["INDEX"].thumb_opposition == 1
    assert 0 < hs["THUMB"].thumb_abduction < 1 and hs["THUMB"].thumb_opposition == 0
    for h in hs.values():
        v = h.as_vector()
        assert v.shape == (8,) and np.all((v >= 0) & (v <= 1))
        assert S.Handshape.from_vector(v, h.name).as_vector().tolist() == v.tolist()
    ang = S.finger_joint_angles(np.stack([hs["FIST"].as_vector(), hs["FLAT"].as_vector()]))
    np.testing.assert_allclose(ang["index_mcp"], np.radians([90, 0]))
    np.testing.assert_allclose(ang["ring_pip"], np.radians([100, 0]))
    np.testing.assert_allclose(ang["thumb_cmc_opp"], np.radians([90, 0]))


@pytest.mark.skipif(not SPEC_MD.is_file(), reason="reference spec not available")
def test_files_transcribe_the_reference_spec(vocab):
    text = SPEC_MD.read_text(encoding="utf-8")
    block = re.search(r"### 3\.6.*?```yaml\n(.*?)```", text, re.S).group(1)
    spec = yaml.safe_load(block)
    raw = _raw_files()
    assert set(raw) == set(spec["signs"])
    for name, sd in spec["signs"].items():
        got = {k: v for k, v in raw[name].items() if k not in ("name", "description")}
        assert got == sd, name
    voc = yaml.safe_load((S.default_directory() / "_vocabulary.yaml").read_text())
    assert voc["meta"] == spec["meta"] and voc["poses"] == spec["poses"]
    for hname, h in spec["handshapes"].items():
        assert {k: voc["handshapes"][hname][k] for k in h} == h


# --------------------------------------------------------------------------- sampling


def test_sampling_hits_keyframes(signs):
    for s in signs.values():
        for side in S.SIDES:
            keys = s.keys[side]
            out = s.sample([k.t for k in keys])[side]
            for j, k in enumerate(keys):
                np.testing.assert_allclose(out.position[j], k.p, atol=1e-12)
                np.testing.assert_allclose(out.normal[j], k.n, atol=1e-9)
                np.testing.assert_allclose(out.finger[j], k.f, atol=1e-9)
                np.testing.assert_allclose(out.handshape[j], k.handshape.as_vector(), atol=1e-12)
                # body frame reproduces the spec's vectors (right arm: out component flipped)
                _, rb = S.to_body_frame(side, out.position[j], out.rotation[j])
                mir = M if side == "R" else np.eye(3)
                np.testing.assert_allclose(rb[:, 2], mir @ k.n, atol=1e-9)
                np.testing.assert_allclose(rb[:, 0], mir @ k.f, atol=1e-9)


def test_keys_orthonormalised_from_yaml():
    raw = _raw_files()["study"]
    k = S.get_sign("study").keys["L"][1]
    v = raw["keys"][1]["both"]
    np.testing.assert_allclose(k.n, np.array(v["n"]) / np.linalg.norm(v["n"]), atol=1e-12)
    np.testing.assert_allclose(k.n, v["n"], atol=1e-3)
    assert abs(k.n @ k.f) < 1e-15


def test_rotations_proper_everywhere(signs):
    t = np.linspace(0, 1, 401)
    for s in signs.values():
        out = s.sample(t)
        for side in S.SIDES:
            r = out[side].rotation
            np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-9)
            np.testing.assert_allclose(r.transpose(0, 2, 1) @ r, np.broadcast_to(np.eye(3), r.shape),
                                       atol=1e-9)
            _, rb = S.to_body_frame(side, out[side].position, r)
            np.testing.assert_allclose(np.linalg.det(rb), 1.0, atol=1e-9)
            # column 1 is n x f in both frames
            np.testing.assert_allclose(rb[:, :, 1], np.cross(rb[:, :, 2], rb[:, :, 0]), atol=1e-9)


def test_fingers_never_point_backward(signs):
    """180-degree REST <-> sign segments must swing the fingers up in front, not behind."""
    t = np.linspace(0, 1, 801)
    for s in signs.values():
        for side, h in s.sample(t).items():
            assert h.finger[:, 0].min() > -1e-9, (s.name, side)


def test_zero_velocity_at_holds_and_ends(signs):
    n_holds = 0
    for s in signs.values():
        for side in S.SIDES:
            keys = s.keys[side]
            out = s.sample([0.0, 1.0])[side]
            np.testing.assert_allclose(out.velocity, 0.0, atol=1e-12)
            for a, b in zip(keys, keys[1:]):
                if np.array_equal(a.p, b.p):
                    n_holds += 1
                    tt = np.linspace(a.t, b.t, 21)
                    h = s.sample(tt)[side]
                    np.testing.assert_allclose(h.velocity[[0, -1]], 0.0, atol=1e-12)
                    np.testing.assert_allclose(h.position, np.broadcast_to(a.p, h.position.shape),
                                               atol=1e-12)
    assert n_holds >= 20


def test_velocity_matches_finite_differences_and_is_continuous(signs):
    eps = 1e-6
    for s in signs.values():
        t = np.linspace(0.01, 0.99, 97)
        out = s.sample(t)
        plus, minus = s.sample(t + eps), s.sample(t - eps)
        for side in S.SIDES:
            fd = (plus[side].position - minus[side].position) / (2 * eps)
            np.testing.assert_allclose(out[side].velocity, fd, atol=1e-4)
            kt = s.key_times(side)[1:-1]
            left, right = s.sample(kt - 1e-9)[side], s.sample(kt + 1e-9)[side]
            np.testing.assert_allclose(left.velocity, right.velocity, atol=1e-5)  # C1


def test_no_overshoot_between_keys(signs):
    for s in signs.values():
        for side in S.SIDES:
            keys = s.keys[side]
            for a, b in zip(keys, keys[1:]):
                h = s.sample(np.linspace(a.t, b.t, 41))[side].position
                lo, hi = np.minimum(a.p, b.p) - 1e-12, np.maximum(a.p, b.p) + 1e-12
                assert np.all(h >= lo) and np.all(h <= hi), (s.name, side, a.t)


def test_cute_circle_is_smooth_and_near_the_keys(signs):
    s = signs["cute"]
    t = np.linspace(0.25, 0.65, 801)
    r = s.sample(t)["R"]
    centre = np.array([0.45, -0.46])
    rad = np.linalg.norm(r.position[:, :2] - centre, axis=1)
    assert rad.min() > 0.035 and rad.max() < 0.0501
    np.testing.assert_allclose(r.position[:, 2], -0.08, atol=1e-12)
    # no stop inside the circles (it only decelerates into the 0.65-0.80 hold)
    speed = np.linalg.norm(r.velocity[:, :2], axis=1)
    assert speed[t <= 0.60].min() > 0.5
    assert speed[-1] == pytest.approx(0.0, abs=1e-12)
    # the direction of travel goes round monotonically (no reversals)
    ang = np.unwrap(np.arctan2(*(r.position[:, 1::-1] - centre[::-1]).T))
    assert np.all(np.diff(ang) < 0) or np.all(np.diff(ang) > 0)
    assert abs(ang[-1] - ang[0]) == pytest.approx(4 * np.pi, abs=1e-6)  # two full circles
    assert np.abs(np.diff(r.position, axis=0)).max() < 0.002


def test_cute_left_hand_static_between_its_keys(signs):
    s = signs["cute"]
    assert [k.t for k in s.keys["L"]] == [0.0, 0.25, 0.80, 1.0]
    assert len(s.keys["R"]) == 12
    lk = s.keys["L"][1]
    h = s.sample(np.linspace(0.25, 0.80, 111))["L"]
    np.testing.assert_allclose(h.position, np.broadcast_to(lk.p, h.position.shape), atol=1e-12)
    np.testing.assert_allclose(h.rotation, np.broadcast_to(lk.rotation, h.rotation.shape), atol=1e-12)
    np.testing.assert_allclose(h.handshape, np.broadcast_to(lk.handshape.as_vector(), h.handshape.shape))
    assert lk.handshape.name == "PINKY"


@pytest.mark.parametrize("name", ["come", "place"])
def test_one_handed_signs_keep_left_at_rest(signs, vocab, name):
    s = signs[name]
    rest = vocab.poses["REST"]
    assert all(k.pose == "REST" for k in s.keys["L"])
    h = s.sample(np.linspace(0, 1, 201))["L"]
    np.testing.assert_allclose(h.position, np.broadcast_to(rest.p, h.position.shape), atol=1e-12)
    np.testing.assert_allclose(h.normal, np.broadcast_to(rest.n, h.normal.shape), atol=1e-12)
    np.testing.assert_allclose(h.finger, np.broadcast_to(rest.f, h.finger.shape), atol=1e-12)
    np.testing.assert_allclose(h.handshape, np.broadcast_to(rest.handshape.as_vector(), h.handshape.shape))


def test_handshape_linear_between_keys(signs):
    s = signs["meet"]
    k0, k1 = s.keys["R"][0], s.keys["R"][1]
    mid = s.sample([(k0.t + k1.t) / 2])["R"].handshape[0]
    np.testing.assert_allclose(mid, (k0.handshape.as_vector() + k1.handshape.as_vector()) / 2)


def test_sample_scalar_and_clipping(signs):
    s = signs["west"]
    a = s.sample(0.5)["R"]
    assert a.position.shape == (1, 3) and a.rotation.shape == (1, 3, 3) and a.handshape.shape == (1, 8)
    b = s.sample([-0.5, 1.5])
    np.testing.assert_allclose(b["L"].position, [S.REST_POSITION, S.REST_POSITION])
    assert len(s.frame_times(30)) == round(1.6 * 30) + 1


# --------------------------------------------------------------------------- frames


def test_body_frame_hand_computed_example():
    # right hand straight forward at the midline: per-arm out = -W_ref, palm medial, fingers fwd
    p = np.array([0.5, -0.32, 0.0])
    r = S.key_rotation([0, -1, 0], [1, 0, 0])
    for W in (0.32, 0.25, 0.40):
        pb, rb = S.to_body_frame("R", p, r, W=W)
        np.testing.assert_allclose(pb, [0.5, 0.0, 0.0], atol=1e-12)
        pl, _ = S.to_body_frame("L", p, r, W=W)
        np.testing.assert_allclose(pl, [0.5, 0.0, 0.0], atol=1e-12)
    pb, rb = S.to_body_frame("R", p, r)
    # body: f = +x, n = +y (right palm faces the signer's left = medial), column1 = n x f = -z
    np.testing.assert_allclose(rb, [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-12)
    _, rl = S.to_body_frame("L", p, r)
    np.testing.assert_allclose(rl, [[1, 0, 0], [0, 0, -1], [0, 1, 0]], atol=1e-12)  # n = -y
    ax = S.hand_axes("R", rb)
    np.testing.assert_allclose(ax["t"], [0, 0, -1], atol=1e-12)  # spec t = n x f
    # positive out is not rescaled; shoulders at y = -W / +W; L scales to metres
    pb, _ = S.to_body_frame("R", [0.0, 0.1, -0.9], W=0.25, L=0.6)
    np.testing.assert_allclose(pb, np.array([0.0, -0.35, -0.9]) * 0.6, atol=1e-12)
    pb, _ = S.to_body_frame("L", [[0.2, 0.0, 0.1], [0.2, -0.16, 0.1]], W=0.25)
    np.testing.assert_allclose(pb, [[0.2, 0.25, 0.1], [0.2, 0.125, 0.1]], atol=1e-12)


def test_hand_axes_thumb_side_is_anatomical():
    # palms down, fingers forward: right thumb points to the signer's left (+y), left thumb to -y
    r = S.key_rotation([0, 0, -1], [1, 0, 0])
    for side, thumb_y in (("R", 1.0), ("L", -1.0)):
        _, rb = S.to_body_frame(side, [0.5, 0.0, 0.0], r)
        ax = S.hand_axes(side, rb)
        np.testing.assert_allclose(ax["thumb"], [0, thumb_y, 0], atol=1e-12)
        np.testing.assert_allclose(ax["little"], -ax["thumb"])


def test_symmetric_sign_is_mirror_symmetric_in_body_frame(signs):
    s = signs["study"]
    t = np.linspace(0, 1, 101)
    out = s.sample(t)
    pl, rl = S.to_body_frame("L", out["L"].position, out["L"].rotation, W=0.3)
    pr, rr = S.to_body_frame("R", out["R"].position, out["R"].rotation, W=0.3)
    np.testing.assert_allclose(pr, pl * [1, -1, 1], atol=1e-12)
    np.testing.assert_allclose(rr, M @ rl @ M, atol=1e-12)
    # palm normals mirror exactly
    np.testing.assert_allclose(rr[:, :, 2], rl[:, :, 2] * [1, -1, 1], atol=1e-12)


def test_meet_hands_reach_the_midline(signs):
    k = signs["meet"].keys["R"][3]
    for W in (0.28, 0.32, 0.36):
        pr, _ = S.to_body_frame("R", k.p, W=W)
        pl, _ = S.to_body_frame("L", k.p, W=W)
        assert pr[1] == pytest.approx(-pl[1])
        assert abs(pr[1]) == pytest.approx(W * 0.06 / 0.32)


# --------------------------------------------------------------------------- errors


GOOD = """\
name: {name}
ja: テスト
description: "A test sign."
hands: 1
duration_s: 1.0
confidence: test
keys:
  - {{t: 0.00, L: REST, R: REST}}
  - {{t: 0.50, R: {{p: [0.5, -0.1, -0.2], n: {n}, f: [1, 0, 0], hs: {hs}}}}}
  - {{t: {t_last}, L: REST, R: REST}}
"""


def _write(tmp_path: Path, name="probe", n="[0, 0, 1]", hs="FLAT", t_last="1.00", text=None):
    shutil.copy(S.default_directory() / "_vocabulary.yaml", tmp_path / "_vocabulary.yaml")
    path = tmp_path / f"{name}.yaml"
    path.write_text(text if text is not None else GOOD.format(name=name, n=n, hs=hs, t_last=t_last),
                    encoding="utf-8")
    return path


def _error(tmp_path) -> str:
    with pytest.raises(S.SignSpecError) as e:
        S.load_signs(tmp_path)
    msg = str(e.value)
    assert "\n" not in msg and "probe.yaml" in msg
    return msg


def test_good_temp_file_loads(tmp_path):
    _write(tmp_path)
    got = S.load_signs(tmp_path)
    assert list(got) == ["probe"]
    assert [k.t for k in got["probe"].keys["L"]] == [0.0, 1.0]
    assert [k.t for k in got["probe"].keys["R"]] == [0.0, 0.5, 1.0]


def test_error_unknown_handshape(tmp_path):
    _write(tmp_path, hs="FLATT")
    msg = _error(tmp_path)
    assert "unknown handshape 'FLATT'" in msg and "CLAW" in msg and "t=0.5" in msg


@pytest.mark.parametrize("field, message", [
    ({"n": "[0, 0, 1.2]"}, "not a unit vector"),
    ({"n": "[0.6, 0, 0.8]"}, "not orthogonal"),
    ({"t_last": "0.90"}, "t=1"),
    ({"t_last": "0.40"}, "increase"),
], ids=["non-unit-normal", "non-orthogonal", "t-not-ending-at-1", "t-not-increasing"])
def test_error_bad_keyframe(tmp_path, field, message):
    _write(tmp_path, **field)
    assert message in _error(tmp_path)


def _good_with(old: str, new: str) -> str:
    """The good script with one piece of text replaced."""
    return GOOD.format(name="probe", n="[0, 0, 1]", hs="FLAT", t_last="1.0").replace(old, new)


@pytest.mark.parametrize("old, new, messages", [
    ("t: 0.00", "t: 0.10", ("t=0",)),
    ("duration_s: 1.0\n", "", ("missing field", "duration_s")),
    ('"A test sign."', '"two\\nlines"', ("one line",)),
    ("{t: 0.00, L: REST, R: REST}", "{t: 0.00, both: RESTT}", ("unknown pose 'RESTT'",)),
    ("{t: 0.00, L: REST, R: REST}", "{t: 0.00, both: REST, L: REST}", ("cannot be combined",)),
], ids=["t-not-starting-at-0", "missing-field", "multiline-description", "unknown-pose",
        "both-and-one-hand"])
def test_error_in_script_text(tmp_path, old, new, messages):
    _write(tmp_path, text=_good_with(old, new))
    msg = _error(tmp_path)
    assert all(m in msg for m in messages), msg


def test_error_name_mismatch_and_yaml_syntax(tmp_path):
    _write(tmp_path, text=GOOD.format(name="other", n="[0, 0, 1]", hs="FLAT", t_last="1.0"))
    assert "does not match the file name" in _error(tmp_path)
    _write(tmp_path, text="name: probe\nkeys: [\n")
    assert "invalid YAML" in _error(tmp_path)


def test_error_arm_without_end_key(tmp_path):
    text = _good_with(
        "{t: 1.0, L: REST, R: REST}", "{t: 1.0, R: REST}")
    _write(tmp_path, text=text)
    assert "arm L needs keys at t=0 and t=1" in _error(tmp_path)


def test_error_bad_vocabulary(tmp_path):
    _write(tmp_path)
    voc = tmp_path / "_vocabulary.yaml"
    voc.write_text(voc.read_text(encoding="utf-8").replace("thumb: over}", "thumb: sideways}", 1),
                   encoding="utf-8")
    with pytest.raises(S.SignSpecError) as e:
        S.load_signs(tmp_path)
    assert "_vocabulary.yaml" in str(e.value) and "unknown thumb mode 'sideways'" in str(e.value)
    voc.unlink()
    with pytest.raises(S.SignSpecError, match="vocabulary file missing"):
        S.load_signs(tmp_path)


def test_get_sign_unknown_name_lists_valid_names():
    assert S.get_sign("cute").name == "cute"
    with pytest.raises(ValueError) as e:
        S.get_sign("hello")
    msg = str(e.value)
    assert "'hello'" in msg and all(n in msg for n in S.SIGN_NAMES) and "\n" not in msg
