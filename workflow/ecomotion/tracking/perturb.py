"""The perturbed arms a tracked motion is simulated on: payload, friction, rotor inertia and a delay.

The planned motions use the nominal model (the station file's tool, the drive model's friction and
rotor inertia). The real arm differs; each :class:`Perturbation` is one such arm, relative to the
nominal one, within the ranges of settings.tracking.ranges (defaults :data:`DEFAULT_RANGES`):

* payload mass +-20 %: a stud gun's data-sheet mass against the gun with its dress pack (cable,
  feeder hose, stud supply) as mounted; the rotational inertia scales with it;
* payload centre of mass +-2 cm along each flange axis: a CAD estimate against the mounted gun;
* friction +-30 % (viscous and Coulomb together): what an identified friction model of a large
  arm misses with temperature and load (Bittencourt et al., IROS 2010, on ABB robots); the
  IRB 6640's own friction figures are estimates to about +-50 % (its README), which is the
  uncertainty of this model, not of an arm whose friction was identified, and can be set;
* rotor inertia +-10 %: catalogue values of motor and gearbox input inertia;
* a sampling delay of one controller period in the feedback (measurement to torque).

The sets (settings.tracking.perturbations): ``extremes`` (the default: the nominal arm, and the heavy
and the light corner: every parameter at its upper, or every one at its lower end, with the delay),
``corners`` (the nominal arm and all 2^6 corners of mass, the three centre-of-mass axes, friction and
rotor inertia, with the delay), or ``montecarlo`` (the nominal arm and ``samples`` draws uniform in
the ranges, with the delay, from a generator seeded with ``seed``). The nominal arm with a delay
alone is no case: without a model error the error stays zero and so does the feedback.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .plant import Payload, Plant, nominal_plant, with_payload

#: relative (mass, friction, rotor inertia) and absolute (centre of mass [m]) half-ranges of the perturbations
DEFAULT_RANGES = {"payload_mass": 0.2, "payload_com_m": 0.02, "friction": 0.3, "rotor_inertia": 0.1}
SETS = ("extremes", "corners", "montecarlo")


@dataclass(frozen=True)
class Perturbation:
    """One arm relative to the nominal one: factors on the payload mass, the friction and the rotor inertia,
    a shift of the payload's centre of mass [m] in the flange frame, and the feedback's delay [periods]."""

    name: str
    payload_mass: float = 1.0
    com_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)
    friction: float = 1.0
    rotor_inertia: float = 1.0
    delay: int = 0

    @property
    def is_nominal(self) -> bool:
        return (self.payload_mass, self.friction, self.rotor_inertia, self.delay) == (1.0, 1.0, 1.0, 0) and \
            not any(self.com_shift)

    def plant(self, robot, payload: Payload) -> Plant:
        """The perturbed arm as a :class:`Plant`."""
        nom = nominal_plant(robot)
        model = with_payload(nom.model, robot, payload, self.payload_mass, self.com_shift)
        model.armature = np.asarray(nom.model.armature, float) * self.rotor_inertia
        return Plant(model, nom.viscous * self.friction, nom.coulomb * self.friction, nom.eps)

    def key(self) -> dict:
        return {"name": self.name, "payload_mass": self.payload_mass, "com_shift_m": list(self.com_shift),
                "friction": self.friction, "rotor_inertia": self.rotor_inertia, "delay": self.delay}


NOMINAL = Perturbation("nominal")


def _corner(name: str, signs, r: dict) -> Perturbation:
    m, cx, cy, cz, f, j = signs
    c = r["payload_com_m"]
    return Perturbation(name, 1.0 + m * r["payload_mass"], (cx * c, cy * c, cz * c), 1.0 + f * r["friction"],
                        1.0 + j * r["rotor_inertia"], 1)


def perturbations(kind: str = "extremes", ranges: dict | None = None, samples: int = 0,
                  seed: int = 0) -> list[Perturbation]:
    """The perturbed arms of one set (see the module doc); the first is always the nominal arm."""
    r = DEFAULT_RANGES | dict(ranges or {})
    out = [NOMINAL]
    if kind == "extremes":
        return out + [_corner("heavy", (1,) * 6, r), _corner("light", (-1,) * 6, r)]
    if kind == "corners":
        for signs in itertools.product((1, -1), repeat=6):
            label = "".join("+" if s > 0 else "-" for s in signs)
            out.append(_corner(f"corner{label}", signs, r))
        return out
    if kind == "montecarlo":
        rng = np.random.default_rng(seed)
        for i in range(samples):
            out.append(_corner(f"mc{i:03d}", tuple(rng.uniform(-1.0, 1.0, 6)), r))
        return out
    raise ValueError(f"settings.tracking.perturbations: unknown set '{kind}' (one of {', '.join(SETS)})")
