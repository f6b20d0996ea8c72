"""Anthropometry of the simulated signers: named subjects and a seeded sampler.

Segment lengths are fractions of stature from Drillis & Contini's proportions
(as tabulated in Winter, *Biomechanics and Motor Control of Human Movement*,
4th ed., Fig. 4.1): upper arm 0.186 H, forearm 0.146 H, hand 0.108 H, shoulder
(biacromial) width 0.245 H (here 0.23 H: joint centres, not the bony edges),
shoulder height 0.818 H, hip height 0.530 H, knee 0.285 H, ankle 0.039 H,
head height 0.130 H. Hand breadth 0.046 H and torso depth 0.12 H follow adult
anthropometric surveys (a 1.75 m adult: 8.1 cm and 21 cm).

The body's outline (:mod:`jsl.sim.build`) adds derived widths from the same figure:
hip breadth 0.191 H and chest breadth 0.174 H (the latter scaled with the subject's own
shoulder width), and the hip joint centres 0.10 H apart (Bell, Pedersen & Brand 1990:
each 14 % of the pelvic width medial of the anterior superior iliac spine; a pelvic
width of 0.14 H).

A sampled subject draws its stature from N(1.70 m, 0.09 m) clipped to
[1.45 m, 2.05 m] and then every proportion independently from N(ratio, 3 % of it),
all from the caller's ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

__all__ = ["Anthropometry", "SUBJECTS", "get_subject", "sample_subject", "PROPORTIONS"]

#: Segment dimension / stature, the means the sampler draws around.
PROPORTIONS: dict[str, float] = {
    "shoulder_width_m": 0.230,
    "upper_arm_m": 0.186,
    "forearm_m": 0.146,
    "hand_length_m": 0.108,
    "hand_breadth_m": 0.046,
    "torso_depth_m": 0.120,
    "head_height_m": 0.130,
}

_STATURE_MEAN_M, _STATURE_SD_M = 1.70, 0.09
_STATURE_RANGE_M = (1.45, 2.05)
_PROPORTION_CV = 0.03


@dataclass(frozen=True, slots=True)
class Anthropometry:
    """Body dimensions of one signer, in metres.

    ``upper_arm_m`` is shoulder-to-elbow joint centre, ``forearm_m`` elbow-to-wrist,
    ``hand_length_m`` wrist crease to the tip of the middle finger,
    ``shoulder_width_m`` the distance between the two shoulder joint centres.
    """

    name: str
    stature_m: float
    shoulder_width_m: float
    upper_arm_m: float
    forearm_m: float
    hand_length_m: float
    hand_breadth_m: float
    torso_depth_m: float
    head_height_m: float

    def __post_init__(self) -> None:
        for key, value in asdict(self).items():
            if key != "name" and not (np.isfinite(value) and value > 0):
                raise ValueError(f"subject {self.name!r}: {key} must be positive, got {value}")
        if not 1.0 <= self.stature_m <= 2.4:
            raise ValueError(f"subject {self.name!r}: stature {self.stature_m} m is not human")

    @classmethod
    def from_stature(cls, name: str, stature_m: float, **overrides: float) -> Anthropometry:
        """A subject with the mean proportions of ``stature_m``; keywords override any field."""
        dims = {key: ratio * stature_m for key, ratio in PROPORTIONS.items()}
        dims.update(overrides)
        return cls(name=name, stature_m=stature_m, **dims)

    # Derived landmarks (metres above the floor, standing upright).
    @property
    def shoulder_height_m(self) -> float:
        return 0.818 * self.stature_m

    @property
    def hip_height_m(self) -> float:
        return 0.530 * self.stature_m

    @property
    def knee_height_m(self) -> float:
        return 0.285 * self.stature_m

    @property
    def ankle_height_m(self) -> float:
        return 0.039 * self.stature_m

    @property
    def hip_breadth_m(self) -> float:
        """Maximum breadth across the hips (the outline, not the joints)."""
        return 0.191 * self.stature_m

    @property
    def chest_breadth_m(self) -> float:
        """Breadth of the chest at nipple height, in proportion to the shoulders."""
        return 0.174 / PROPORTIONS["shoulder_width_m"] * self.shoulder_width_m

    @property
    def hip_joint_spacing_m(self) -> float:
        """Distance between the two hip joint centres, where the legs hinge."""
        return 0.10 * self.stature_m

    @property
    def palm_length_m(self) -> float:
        """Wrist to the metacarpophalangeal joints (the palm proper)."""
        return 0.45 * self.hand_length_m

    @property
    def palm_centre_m(self) -> float:
        """Wrist to the palm centre, where sign targets and the Kinect HAND joint sit."""
        return 0.5 * self.palm_length_m

    @property
    def arm_reach_m(self) -> float:
        """L of the sign scripts: shoulder to palm centre with the arm straight."""
        return self.upper_arm_m + self.forearm_m + self.palm_centre_m

    def to_dict(self) -> dict[str, float | str]:
        return asdict(self)


#: The built-in subjects (the paper had four), spanning 1.55 m to 1.90 m.
SUBJECTS: dict[str, Anthropometry] = {
    s.name: s for s in (
        Anthropometry.from_stature("aiko", 1.55, shoulder_width_m=0.215 * 1.55,
                                   hand_breadth_m=0.044 * 1.55),
        Anthropometry.from_stature("ken", 1.66),
        Anthropometry.from_stature("haruto", 1.76, torso_depth_m=0.125 * 1.76),
        Anthropometry.from_stature("daichi", 1.90, shoulder_width_m=0.235 * 1.90),
    )
}


def get_subject(name: str) -> Anthropometry:
    """A built-in subject by name; a ValueError lists the valid names."""
    try:
        return SUBJECTS[name]
    except KeyError:
        raise ValueError(f"unknown subject {name!r}; built-in subjects: "
                         f"{', '.join(SUBJECTS)}") from None


def sample_subject(name: str, *, rng: np.random.Generator) -> Anthropometry:
    """A new subject drawn from the distributions in the module docstring."""
    stature = float(np.clip(rng.normal(_STATURE_MEAN_M, _STATURE_SD_M), *_STATURE_RANGE_M))
    base = Anthropometry.from_stature(name, stature)
    dims = {key: ratio * stature * (1 + _PROPORTION_CV * rng.standard_normal())
            for key, ratio in PROPORTIONS.items()}
    return replace(base, **dims)
