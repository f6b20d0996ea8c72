"""Generation gives the same files as the recorded ones, bit for bit: every array of
every sequence file and the manifest's rows.

The digests below are SHA-256 of the arrays of a small dataset (one signer, two signs, one
distance) made by generator 1.5.0. They depend on the software that
renders and computes (MuJoCo, Mesa's rasteriser, NumPy, OpenCV): on another stack the
last bits of a render may differ, so the test runs only with the versions it was recorded
with. A deliberate change of the output changes the digests (and the generator version):
regenerate them with ``python tests/sim/test_generate_digest.py`` from the code whose
output is the reference.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.render

#: 2 signs x 1 subject x 1 distance x 1 repetition: two sequences, one model and renderer.
TINY = dict(signs=("meet", "size"), subjects=("aiko",), distances_mm=(2500.0,),
            repetitions=1, seed=5)
#: Manifest fields that name the software, not the data.
_SOFTWARE = ("numpy", "mujoco")


def _versions() -> dict[str, str]:
    import cv2
    import mujoco
    return {"numpy": np.__version__, "mujoco": mujoco.__version__, "opencv": cv2.__version__}


def _digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()[:24]


def dataset_digests(root: Path) -> dict[str, str]:
    """Digest of every array of every sequence file (``meta`` as its JSON text) and of
    the manifest without the software versions."""
    manifest = json.loads((root / "manifest.json").read_text())
    for key in _SOFTWARE:
        manifest["generator"].pop(key, None)
    out = {"manifest": hashlib.sha256(json.dumps(manifest, sort_keys=True).encode()
                                      ).hexdigest()[:24]}
    for row in manifest["sequences"]:
        with np.load(root / row["file"]) as z:
            for key in sorted(z.files):
                out[f"{Path(row['file']).stem}:{key}"] = _digest(z[key])
    return out


def generate_tiny(root: Path, workers: int = 1) -> Path:
    from jsl.sim.dataset import generate, preset_config
    return generate(root, preset_config("paper", **TINY), workers=workers, progress=False)


RECORDED_WITH = {'numpy': '2.4.6', 'mujoco': '4.1.0', 'opencv': '5.1.0'}
REFERENCE: dict[str, str] = {
    'manifest': '5855cdd296db33f2ce514157',
    'meet_aiko_2500mm_r0:depth_mm': '2039986b42cdf99a46aa74c7',
    'meet_aiko_2500mm_r0:fps': 'a6eb657cf3aab7d4083b6f0e',
    'meet_aiko_2500mm_r0:intrinsics': '7696663dfd60f7a07dd76957',
    'meet_aiko_2500mm_r0:meta': '6d7eab2be5f61936fb67cedc',
    'meet_aiko_2500mm_r0:skeleton_clean_m': 'bbd5060d4d2b471f3149685c',
    'meet_aiko_2500mm_r0:skeleton_clean_px': 'de4a71cba259a4d12eefa28d',
    'meet_aiko_2500mm_r0:skeleton_m': '6a432e29fb1e5acd05a95069',
    'meet_aiko_2500mm_r0:skeleton_px': 'e1e11bd49198d2b628620bdf',
    'meet_aiko_2500mm_r0:tracking_state': 'ca2283540fc011c7982163b0',
    'meet_aiko_2500mm_r0:user_mask': '2566a394e657f247aa9e5beb',
    'size_aiko_2500mm_r0:depth_mm': '41552c3ebd085ef03c87223a',
    'size_aiko_2500mm_r0:fps': 'a6eb657cf3aab7d4083b6f0e',
    'size_aiko_2500mm_r0:intrinsics': '7696663dfd60f7a07dd76957',
    'size_aiko_2500mm_r0:meta': '522e5a7c655b68a14d52dc26',
    'size_aiko_2500mm_r0:skeleton_clean_m': '27aa69f424abd4309492de05',
    'size_aiko_2500mm_r0:skeleton_clean_px': '396b4288c9325bf3c0ea7bd8',
    'size_aiko_2500mm_r0:skeleton_m': 'd48da4019b9e8409a29c2ef4',
    'size_aiko_2500mm_r0:skeleton_px': '3b0bfe1ccfc2bd368ade6893',
    'size_aiko_2500mm_r0:tracking_state': '2155a3fbdd0012cb3b804d28',
    'size_aiko_2500mm_r0:user_mask': 'c4be8ee1845d2a92f21f24a0',
}


@pytest.fixture(scope="module")
def digests(tmp_path_factory):
    if _versions() != RECORDED_WITH:
        pytest.skip(f"digests recorded with {RECORDED_WITH}, running {_versions()}")
    return dataset_digests(generate_tiny(tmp_path_factory.mktemp("digest") / "data"))


def test_every_array_and_the_manifest_are_unchanged(digests):
    assert set(digests) == set(REFERENCE)
    changed = sorted(k for k in REFERENCE if digests[k] != REFERENCE[k])
    assert not changed, f"changed: {', '.join(changed)}"


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        got = dataset_digests(generate_tiny(Path(d) / "data"))
    print(f"RECORDED_WITH = {_versions()!r}")
    print("REFERENCE = {")
    for key, value in got.items():
        print(f"    {key!r}: {value!r},")
    print("}")
