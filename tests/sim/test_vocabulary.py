"""Vocabularies as data: a folder of gesture scripts is a class list (jsl.sim.signs, the CLI)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from jsl.cli import main
from jsl.sim import signs as S
from jsl.sim.dataset import GenerationError, preset_config

WAVE = """name: wave
description: "The right hand, fingers up, moves out to the side and back twice."
ja: 手を振る
hands: 1
duration_s: 1.5
confidence: test gesture
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.30, R: {p: [0.40, 0.30, 0.10], n: [-1, 0, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 0.50, R: {p: [0.40, 0.00, 0.12], n: [-1, 0, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 0.70, R: {p: [0.40, 0.30, 0.10], n: [-1, 0, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
"""


def _vocabulary(tmp_path: Path, *names: str) -> Path:
    d = tmp_path / "voc"
    d.mkdir(parents=True)
    shutil.copy(S.default_directory() / "_vocabulary.yaml", d)
    for n in names:
        shutil.copy(S.default_directory() / f"{n}.yaml", d)
    return d


def test_builtin_vocabularies_are_the_asset_folders():
    found = S.builtin_vocabularies()
    assert "signs" in found and S.resolve_vocabulary("signs") == found["signs"]
    assert S.resolve_vocabulary(None) == S.default_directory() == found["signs"]
    # the 14 names come from the folder (one file each), in the file's own order
    files = sorted(p.stem for p in found["signs"].glob("*.yaml") if not p.stem.startswith("_"))
    assert sorted(S.sign_names()) == files and len(files) == 14
    assert S.sign_names()[:3] == ("meet", "marry", "study")


def test_a_new_script_is_a_new_class(tmp_path):
    d = _vocabulary(tmp_path, "come", "heavy")
    assert S.sign_names(d) == ("come", "heavy")
    (d / "wave.yaml").write_text(WAVE, encoding="utf-8")
    assert S.sign_names(d) == ("come", "heavy", "wave")
    assert preset_config("quick", vocabulary=str(d)).signs == ("come", "heavy", "wave")


def _one_line_error(d: Path, file_name: str) -> str:
    with pytest.raises(S.SignSpecError) as e:
        S.load_signs(d)
    msg = str(e.value)
    assert "\n" not in msg and file_name in msg, msg
    return msg


def test_broken_script_names_the_file(tmp_path):
    d = _vocabulary(tmp_path, "come")
    (d / "wave.yaml").write_text(WAVE.replace("  - {t: 1.00", "  - {t: 1.00 ]"), "utf-8")
    assert "invalid YAML" in _one_line_error(d, "wave.yaml")


def test_duplicate_names_name_both_files(tmp_path):
    d = _vocabulary(tmp_path, "come")
    (d / "wave.yaml").write_text(WAVE, encoding="utf-8")
    (d / "Wave.yml").write_text(WAVE.replace("name: wave", "name: Wave"), encoding="utf-8")
    msg = _one_line_error(d, "wave.yaml")
    assert "duplicate" in msg and "Wave.yml" in msg


def test_unknown_handshape_names_the_file(tmp_path):
    d = _vocabulary(tmp_path, "come")
    (d / "wave.yaml").write_text(WAVE.replace("hs: FLAT}}\n  - {t: 0.50", "hs: SPOON}}\n  - "
                                              "{t: 0.50"), encoding="utf-8")
    assert "unknown handshape 'SPOON'" in _one_line_error(d, "wave.yaml")


def test_empty_folder_and_unknown_name(tmp_path):
    d = _vocabulary(tmp_path)
    assert "no gesture script" in _one_line_error(d, str(d))
    with pytest.raises(S.SignSpecError, match="unknown vocabulary.*built-in"):
        S.resolve_vocabulary("klingon")
    with pytest.raises(GenerationError, match="wave"):
        preset_config("quick", signs=("wave",), vocabulary=str(_vocabulary(tmp_path / "x", "come")))


def test_cli_signs_lists_a_folder_and_reports_a_bad_one(tmp_path, capsys):
    d = _vocabulary(tmp_path, "come")
    (d / "wave.yaml").write_text(WAVE, encoding="utf-8")
    assert main(["signs", "--vocabulary", str(d)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == ["come", "wave"]
    (d / "wave.yaml").write_text(WAVE.replace("hands: 1", "hands: 3"), encoding="utf-8")
    assert main(["signs", "--vocabulary", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("jsl: error: ") and "wave.yaml" in err[0]


@pytest.mark.slow
def test_new_class_end_to_end_generate_train_recognize(tmp_path, capsys):
    """A script dropped into a folder is generated, learnt and recognised as its own class."""
    d = _vocabulary(tmp_path, "come")
    (d / "wave.yaml").write_text(WAVE, encoding="utf-8")
    data, model = tmp_path / "data", tmp_path / "model.npz"
    assert main(["generate", "--vocabulary", str(d), "--out", str(data), "--subjects", "1",
                 "--distances", "2000", "--reps", "3", "--skeleton-noise", "0"]) == 0
    assert main(["train", str(data), "--out", str(model), "--features", "arm"]) == 0
    capsys.readouterr()
    for sign in ("come", "wave"):
        seq = next((data / "sequences").glob(f"{sign}_*_r0.npz"))
        assert main(["recognize", str(model), str(seq)]) == 0
        out = capsys.readouterr().out.split()
        assert out[0] == sign and set(out[1::2]) == {"come", "wave"}


def test_msrc12_vocabulary_maps_onto_the_imported_labels():
    names = S.sign_names("msrc12")
    labels = yaml.safe_load((S.resolve_vocabulary("msrc12") / "_labels.yaml").read_text())
    assert set(names) <= set(labels)
    assert sorted(set(labels.values()), key=lambda g: int(g[1:])) == [f"G{i}" for i in range(1, 13)]
    assert {"lift_outstretched_arms", "goggles", "had_enough", "beat_both"} <= set(names)
    assert preset_config("quick", vocabulary="msrc12").signs == names
