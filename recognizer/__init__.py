"""Depth-based Japanese Sign Language recognizer (Takimoto, Lee & Kanagawa, IJMLC 2013).

Stages (one module each): :mod:`~jsl.recognizer.crop` (1, hand crop),
:mod:`~jsl.recognizer.segment` (2, Otsu segmentation), :mod:`~jsl.recognizer.arm` (3, arm
angles), :mod:`~jsl.recognizer.descriptor` (4, gradient descriptor),
:mod:`~jsl.recognizer.hand` (the per-frame hand path), :mod:`~jsl.recognizer.missing`
(missing joints and hands), :mod:`~jsl.recognizer.features` (per-recording extraction),
:mod:`~jsl.recognizer.reduce` (the hand PCA), :mod:`~jsl.recognizer.config` (settings,
presets and lists),
:mod:`~jsl.recognizer.conventional` (the Sato et al. baseline), :mod:`~jsl.recognizer.hmm`
(one left-right GMM-HMM per sign), :mod:`~jsl.recognizer.pipeline` (the whole recognizer),
:mod:`~jsl.recognizer.model_io` (pickle-free model files), :mod:`~jsl.recognizer.stream` and
:mod:`~jsl.recognizer.stream_eval` (continuous recognition in a stream, and its evaluation).

Only :mod:`~jsl.core.recording` and :mod:`~jsl.core.dataset` are imported eagerly;
the other names load their module (OpenCV, scikit-learn, hmmlearn) on first use.
This package never imports ``sim`` or ``mujoco``.
"""

from __future__ import annotations

import importlib
from typing import Any

from jsl.core.dataset import Dataset, DatasetError
from jsl.core.recording import JOINTS, Intrinsics, Recording, RecordingError, load_recording

__all__ = [
    "Recording", "load_recording", "Intrinsics", "JOINTS", "RecordingError",
    "Dataset", "DatasetError",
    "SignRecognizer", "HmmSignClassifier", "save_model", "load_model", "ModelFileError",
    "FeatureConfig", "HmmConfig", "PRESETS",
    "extract_features", "extract_frames", "FrameFeatures", "HandPCA",
    "crop_hand", "hand_window", "segment_hand", "otsu_threshold_mm", "arm_angles_rad",
    "arm_features", "angular_velocity", "hand_orientation_rad", "hand_descriptor",
    "hand_shape_features", "conventional_frames",
]

_LAZY = {
    "SignRecognizer": "pipeline", "HmmSignClassifier": "hmm",
    "save_model": "model_io", "load_model": "model_io", "ModelFileError": "model_io",
    "extract_features": "features", "extract_frames": "features",
    "FeatureConfig": "config", "HmmConfig": "config", "PRESETS": "config",
    "FrameFeatures": "frames", "HandPCA": "reduce",
    "crop_hand": "crop", "hand_window": "crop",
    "segment_hand": "segment", "otsu_threshold_mm": "segment",
    "arm_angles_rad": "arm", "arm_features": "arm", "angular_velocity": "arm",
    "hand_orientation_rad": "descriptor", "hand_descriptor": "descriptor",
    "hand_shape_features": "conventional", "conventional_frames": "conventional",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'recognizer' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
