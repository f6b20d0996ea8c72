"""The per-frame feature arrays of one recording and their layout (hand order, joints).

:class:`FrameFeatures` is what :func:`~jsl.recognizer.features.extract_frames` returns,
what the stream computes for a piece of a stream, and what
:class:`~jsl.recognizer.pipeline.SignRecognizer` accepts instead of recordings.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .arm import ARMS
from jsl.core.recording import JOINT_INDEX

__all__ = ["FrameFeatures", "HANDS", "HAND_JOINTS", "ELBOW_JOINTS"]

#: Hand order of every (T, 2, ...) array (same as :data:`jsl.recognizer.arm.ARMS`).
HANDS: tuple[str, ...] = ARMS
#: Joint index of each hand, and of its elbow, in :data:`HANDS` order.
HAND_JOINTS: tuple[int, ...] = tuple(JOINT_INDEX[f"HAND_{s.upper()}"] for s in HANDS)
ELBOW_JOINTS: tuple[int, ...] = tuple(JOINT_INDEX[f"ELBOW_{s.upper()}"] for s in HANDS)


@dataclass(frozen=True)
class FrameFeatures:
    """Per-frame features of one recording.

    Attributes
    ----------
    arm : ndarray of shape (T, D_arm), float64
        Proposed: arm angles and angular velocities (16 for ``"paper"``/``"atan2"``,
        24 for ``"unit"``). Conventional: hand centroids (u, v) in pixels and, with
        ``centroid_velocity``, their differences (8; 4 without velocity).
    hand : ndarray of shape (T, 2, D_hand), or None
        Proposed: raw descriptors (D_hand = 256). Conventional: 2-D shape features
        (D_hand = 6). Invalid frames already filled. None without depth.
    hand_valid : ndarray of shape (T, 2), bool
        Frames where the hand was really measured (``[:, 0]`` left, ``[:, 1]`` right).
    arm_valid : ndarray of shape (T, 2), bool
        Frames where shoulder, elbow and hand of the arm were all valid.
    label : str or None
        ``recording.meta["sign"]``.
    source : str
        The recording's source (file name).
    config : dict
        :class:`FeatureConfig` as a dict (checked when features are reused).
    """

    arm: NDArray[np.float64]
    hand: NDArray[np.float32] | None
    hand_valid: NDArray[np.bool_]
    arm_valid: NDArray[np.bool_]
    label: Any = None
    source: str = "<memory>"
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        return int(self.arm.shape[0])

    @property
    def method(self) -> str:
        return str(self.config.get("method", "proposed"))
