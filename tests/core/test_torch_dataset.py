"""The map-style dataset: items, labels, selection, transform, batching, a real DataLoader."""

import numpy as np
import pytest

from jsl.core.dataset import DatasetError, write_manifest
from jsl.core.recording import Intrinsics, Recording, save_recording
from jsl.core.torch_dataset import SequenceDataset, pad_collate

INTR = Intrinsics(8, 6, 7.0, 7.0, 3.5, 2.5)
#: (sign, subject, distance_mm, frames)
ROWS = [("meet", "aiko", 2000.0, 5), ("come", "aiko", 3000.0, 7),
        ("meet", "ken", 2000.0, 4), ("thanks", "ken", 3000.0, 6)]


def _recording(k: int, n: int, rng: np.random.Generator) -> Recording:
    depth = rng.integers(1500, 2500, (n, 6, 8)).astype(np.uint16)
    return Recording(skeleton_m=rng.normal(0, 0.3, (n, 20, 3)).astype(np.float32) + [0, 0, 2],
                     tracking_state=np.full((n, 20), 2, np.uint8), fps=30.0,
                     meta={"sign": ROWS[k][0]}, intrinsics=INTR, depth_mm=depth,
                     user_mask=depth < 2000)


@pytest.fixture()
def dataset(tmp_path):
    rng = np.random.default_rng(0)
    rows = []
    for k, (sign, subject, distance, n) in enumerate(ROWS):
        file = f"sequences/{k}.npz"
        save_recording(tmp_path / file, _recording(k, n, rng))
        rows.append({"file": file, "sign": sign, "subject": subject, "distance_mm": distance,
                     "n_frames": n})
    write_manifest(tmp_path, rows, generator={"name": "test"}, config={})
    return tmp_path


def test_items_are_the_stored_arrays_with_class_labels(dataset):
    data = SequenceDataset(dataset)
    assert len(data) == 4
    assert data.classes == ("come", "meet", "thanks")
    from jsl.core.recording import load_recording
    for i, (sign, _, _, n) in enumerate(ROWS):
        sample, label = data[i]
        rec = load_recording(dataset / f"sequences/{i}.npz")
        assert data.classes[label] == sign
        assert sample["n_frames"] == n
        np.testing.assert_array_equal(sample["skeleton_m"], rec.skeleton_m)
        np.testing.assert_array_equal(sample["depth_mm"], rec.depth_mm)
        np.testing.assert_array_equal(sample["user_mask"], rec.user_mask)
    assert data[-1][1] == data[3][1]
    with pytest.raises(IndexError):
        data[4]


def test_selection_keeps_the_labels_of_the_whole_dataset(dataset):
    ken = SequenceDataset(dataset, subjects="ken", with_depth=False)
    assert [ken.row(i)["subject"] for i in range(len(ken))] == ["ken", "ken"]
    assert ken.classes == ("come", "meet", "thanks")          # not just ken's two signs
    assert "depth_mm" not in ken[0][0]
    far = SequenceDataset(dataset, distances_mm=[3000], signs=["come", "thanks"])
    assert [(r["sign"], r["distance_mm"]) for r in far.dataset.rows] == \
        [("come", 3000.0), ("thanks", 3000.0)]
    with pytest.raises(DatasetError, match="no recordings match"):
        SequenceDataset(dataset, subjects="nobody")


def test_transform_replaces_the_sample(dataset):
    data = SequenceDataset(dataset, transform=lambda s: s["skeleton_m"].mean(axis=0))
    x, label = data[1]
    assert x.shape == (20, 3) and label == 0


def test_pad_collate_pads_time_with_zeros(dataset):
    data = SequenceDataset(dataset)
    batch, labels = pad_collate([data[0], data[1]])
    assert batch["skeleton_m"].shape == (2, 7, 20, 3)
    assert batch["depth_mm"].shape == (2, 7, 6, 8) and batch["depth_mm"].dtype == np.uint16
    np.testing.assert_array_equal(batch["n_frames"], [5, 7])
    assert not batch["skeleton_m"][0, 5:].any() and batch["skeleton_m"][1, 6].any()
    np.testing.assert_array_equal(labels, [data[0][1], data[1][1]])


def test_sentence_datasets_are_refused(dataset):
    import json
    doc = json.loads((dataset / "manifest.json").read_text())
    doc["sequences"][0]["kind"] = "sentence"
    (dataset / "manifest.json").write_text(json.dumps(doc))
    with pytest.raises(DatasetError, match="sentences"):
        SequenceDataset(dataset)


def test_a_pytorch_dataloader_batches_it(dataset):
    torch = pytest.importorskip("torch")
    from torch.utils.data import DataLoader
    data = SequenceDataset(dataset, with_depth=False)
    seen = []
    for batch, labels in DataLoader(data, batch_size=2, shuffle=False, collate_fn=pad_collate):
        seen += labels.tolist()
        assert torch.from_numpy(batch["skeleton_m"]).dtype == torch.float32
    assert seen == [data[i][1] for i in range(len(data))]
    # the default collate works on fixed-length samples (a transform that cuts them)
    cut = SequenceDataset(dataset, transform=lambda s: {k: v[:4] for k, v in s.items()
                                                        if k != "n_frames"})
    batch, labels = next(iter(DataLoader(cut, batch_size=4)))
    assert tuple(batch["depth_mm"].shape) == (4, 4, 6, 8) and labels.shape == (4,)
