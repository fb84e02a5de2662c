"""Domain randomisation of the models' dynamics, always drawn around the nominal model
(never compounding across episodes): ``ModelRandomizer`` and its two task variants,
``DynamicsRandomizer`` (tailed hopper) and ``LinkMassFrictionRandomizer`` (RABBIT)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from hopper_envs.envs.base import check_range


@dataclass(frozen=True)
class DynamicsRanges:
    """Ranges of the per-episode draws; ``(1, 1)`` (or ``friction`` None) disables one.

    Attributes:
        leg_stiffness_scale: factor on the leg spring stiffness k.
        body_mass_scale: factor on the torso's mass and inertia.
        tail_mass_scale: factor on the tail end mass m2 (and its inertia).
        friction: absolute sliding friction coefficient of the foot and the floor, or None
            to keep the model's.
    """

    leg_stiffness_scale: tuple[float, float] = (1.0, 1.0)
    body_mass_scale: tuple[float, float] = (1.0, 1.0)
    tail_mass_scale: tuple[float, float] = (1.0, 1.0)
    friction: tuple[float, float] | None = None

    @classmethod
    def checked(cls, **ranges) -> "DynamicsRanges":
        """Build from constructor arguments, raising ``ValueError`` naming a bad one."""
        out = {}
        for name, value in ranges.items():
            if value is None and name == "friction_range":
                out["friction"] = None
                continue
            low, high = check_range(name, value, lower=1e-6)
            out[name.removesuffix("_range")] = (low, high)
        return cls(**out)

    @property
    def enabled(self) -> bool:
        scales = (self.leg_stiffness_scale, self.body_mass_scale, self.tail_mass_scale)
        return self.friction is not None or any(r != (1.0, 1.0) for r in scales)


class Scale(NamedTuple):
    """One drawn factor of a ``ModelRandomizer``."""

    key: str  # its key in a draw, e.g. ``"leg_stiffness_scale"``
    info_key: str  # its key in ``info``, e.g. ``"dr_leg_stiffness"`` (the drawn value)
    target: str  # "joint_stiffness" (a joint's stiffness) or "body_mass" (mass and inertia)
    index: int  # the joint or body id
    range: tuple[float, float]  # (low, high) of the factor; (1, 1) disables it


class ModelRandomizer:
    """Per-episode draws of model parameters, always around the nominal model (never
    compounding): scale factors, each on a joint's stiffness or on a body's mass and
    inertia together, and one sliding-friction coefficient for a set of contact geoms.

    ``draw(rng)`` draws the factors in their declared order, then the friction;
    ``apply(data, draw)`` sets the model to nominal x draw; ``info(draw)`` reports the
    drawn physical values. The subclasses declare what is drawn.

    Args:
        model: the model to modify in place (its nominal values are remembered here).
        scales: the drawn factors (``Scale``), in draw order.
        contact_geoms: names of the geoms whose sliding friction is drawn (one value).
        friction: ``(low, high)`` of the friction coefficient, or None to keep the model's.
    """

    def __init__(self, model: mujoco.MjModel, scales: tuple[Scale, ...],
                 contact_geoms: tuple[str, ...], friction: tuple[float, float] | None):
        self.model, self.friction = model, friction
        self._scales = tuple(scales)
        self._geoms = [model.geom(n).id for n in contact_geoms]
        self.nominal = {
            "stiffness": model.jnt_stiffness.copy(), "mass": model.body_mass.copy(),
            "inertia": model.body_inertia.copy(), "friction": model.geom_friction.copy(),
        }

    @property
    def enabled(self) -> bool:
        """Whether any parameter is drawn (a factor range other than (1, 1), or friction)."""
        return self.friction is not None or any(s.range != (1.0, 1.0) for s in self._scales)

    def _nominal_friction(self) -> float:
        return float(self.nominal["friction"][self._geoms[0], 0])

    def draw_nominal(self) -> dict[str, float]:
        """The draw that leaves the model nominal."""
        out = {s.key: 1.0 for s in self._scales}
        out["friction"] = self._nominal_friction()
        return out

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """One episode's draw: the factors in order, then the friction coefficient."""
        out = {s.key: float(rng.uniform(*s.range)) for s in self._scales}
        out["friction"] = float(rng.uniform(*self.friction)) if self.friction is not None \
            else self._nominal_friction()
        return out

    def apply(self, data: mujoco.MjData, draw: dict[str, float]) -> None:
        """Set the model to nominal x ``draw`` and recompute MuJoCo's derived constants."""
        m, n = self.model, self.nominal
        # on copies of the nominal arrays, written to the model once each (each read of
        # a model field builds a new array view)
        stiffness, mass, inertia = n["stiffness"].copy(), n["mass"].copy(), n["inertia"].copy()
        for s in self._scales:
            if s.target == "joint_stiffness":
                stiffness[s.index] *= draw[s.key]
            else:
                mass[s.index] *= draw[s.key]
                inertia[s.index] *= draw[s.key]
        friction = n["friction"].copy()
        friction[self._geoms, 0] = draw["friction"]
        m.jnt_stiffness[:], m.body_mass[:], m.body_inertia[:] = stiffness, mass, inertia
        m.geom_friction[:] = friction
        set_const_keeping_state(m, data)

    def info(self, draw: dict[str, float]) -> dict[str, float]:
        """The drawn physical values, for ``info``: one per factor (N/m or kg), then
        ``dr_friction``."""
        out = {}
        for s in self._scales:
            nominal = self.nominal["stiffness" if s.target == "joint_stiffness" else "mass"]
            out[s.info_key] = float(nominal[s.index] * draw[s.key])
        out["dr_friction"] = draw["friction"]
        return out


class DynamicsRandomizer(ModelRandomizer):
    """The tailed hopper's draws (``DynamicsRanges``): leg stiffness, torso mass, tail mass
    and foot-floor friction; ``info`` reports ``dr_leg_stiffness`` (N/m),
    ``dr_body_mass``, ``dr_tail_mass`` (kg) and ``dr_friction``."""

    def __init__(self, model: mujoco.MjModel, ranges: DynamicsRanges):
        self.ranges = ranges
        super().__init__(model, (
            Scale("leg_stiffness_scale", "dr_leg_stiffness", "joint_stiffness",
                  model.joint("leg").id, ranges.leg_stiffness_scale),
            Scale("body_mass_scale", "dr_body_mass", "body_mass", model.body("torso").id,
                  ranges.body_mass_scale),
            Scale("tail_mass_scale", "dr_tail_mass", "body_mass", model.body("tail_mass").id,
                  ranges.tail_mass_scale),
        ), ("foot", "floor"), ranges.friction)


class LinkMassFrictionRandomizer(ModelRandomizer):
    """Per-episode draws of independent mass factors for named links (mass and inertia
    scaled together) and of the contact friction; ``info`` reports ``dr_<link>_mass`` (kg)
    and ``dr_friction``.

    Args:
        model: the model to modify in place (its nominal values are remembered here).
        links: names of the bodies whose masses are drawn.
        contact_geoms: names of the geoms whose sliding friction is drawn (one value).
        mass_scale: ``(low, high)`` of each link's factor; ``(1, 1)`` disables.
        friction: ``(low, high)`` of the friction coefficient, or None to keep the model's.
    """

    def __init__(self, model: mujoco.MjModel, links: tuple[str, ...],
                 contact_geoms: tuple[str, ...], mass_scale: tuple[float, float],
                 friction: tuple[float, float] | None):
        self.links, self.mass_scale = tuple(links), mass_scale
        super().__init__(model, tuple(
            Scale(f"{name}_mass_scale", f"dr_{name}_mass", "body_mass", model.body(name).id,
                  mass_scale) for name in self.links), contact_geoms, friction)


def set_const_keeping_state(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """``mj_setConst`` after a model change, keeping the state: it evaluates the model at
    ``qpos0`` and leaves ``data`` there."""
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    mujoco.mj_setConst(model, data)
    data.qpos[:], data.qvel[:] = qpos, qvel
