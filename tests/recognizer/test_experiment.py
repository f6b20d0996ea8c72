"""The experiment's fitting tasks (jsl.recognizer.experiment)."""

from __future__ import annotations

import numpy as np

from jsl.recognizer.config import HmmConfig
from jsl.recognizer.experiment import _fit_groups, _fit_predict, system_recognizer
from jsl.recognizer.features import FrameFeatures

FAST = HmmConfig(n_mix=2, n_iter=5)


def _frames(n_per_class: int, seed: int, noise: float = 0.1, hand_shift: int = 0
            ) -> tuple[list[FrameFeatures], list[str]]:
    """Hand-made per-frame features of three classes (arm and hand descriptors); with a
    ``hand_shift`` the hand descriptors look like another class's, so the two streams
    disagree."""
    rng = np.random.default_rng(seed)
    config = system_recognizer("proposed", FAST).features.to_dict()
    frames, labels = [], []
    for c, sign in enumerate(("a", "b", "c")):
        for _ in range(n_per_class):
            n = int(rng.integers(12, 18))
            t = np.linspace(0, 1, n)[:, None]
            arm = np.hstack([np.sin(2 * np.pi * (t + c / 3)), t * c, np.cos(t * (c + 1))])
            hand = rng.normal((c + hand_shift) % 3, 10 * noise, (n, 2, 256)).astype(np.float32)
            frames.append(FrameFeatures(arm=arm + rng.normal(0, noise, arm.shape), hand=hand,
                                        hand_valid=np.ones((n, 2), bool),
                                        arm_valid=np.ones((n, 2), bool), label=sign,
                                        config=config))
            labels.append(sign)
    return frames, labels


def test_two_stream_fit_answers_the_arm_and_hand_ablations():
    """One two-stream fit gives the predictions of separate arm-only and hand-only fits."""
    train, y = _frames(4, seed=0)
    test, _ = _frames(6, seed=1, hand_shift=1)
    groups = _fit_groups("proposed", ("both", "arm", "hand"))
    assert groups == [("both", "arm", "hand")]
    shared = _fit_predict(("proposed", groups[0], FAST, train, y, {"test": test}, 0))
    for f in ("both", "arm", "hand"):
        alone = _fit_predict(("proposed", f, FAST, train, y, {"test": test}, 0))
        assert shared[f] == alone[f]
    assert shared["arm"] != shared["hand"]          # the comparison can tell them apart
    # without a second stream (the paper's pipeline) every subset is its own fit
    assert _fit_groups("proposed_paper", ("both", "arm")) == [("both",), ("arm",)]
