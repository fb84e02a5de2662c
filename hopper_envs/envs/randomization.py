"""Domain randomisation of the tailed hopper's dynamics, always drawn around the nominal
model (never compounding across episodes)."""

from __future__ import annotations

from dataclasses import dataclass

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


class DynamicsRandomizer:
    """Remembers the nominal model; ``apply(draw)`` sets one episode's parameters."""

    def __init__(self, model: mujoco.MjModel, ranges: DynamicsRanges):
        self.model, self.ranges = model, ranges
        self._leg = model.joint("leg").id
        self._torso = model.body("torso").id
        self._tail = model.body("tail_mass").id
        self._contact_geoms = [model.geom("foot").id, model.geom("floor").id]
        self.nominal = {
            "stiffness": model.jnt_stiffness.copy(), "mass": model.body_mass.copy(),
            "inertia": model.body_inertia.copy(), "friction": model.geom_friction.copy(),
        }

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """One episode's draw: the scale factors and the friction coefficient."""
        r = self.ranges
        draw = {name: float(rng.uniform(*getattr(r, name)))
                for name in ("leg_stiffness_scale", "body_mass_scale", "tail_mass_scale")}
        draw["friction"] = float(rng.uniform(*r.friction)) if r.friction is not None \
            else float(self.nominal["friction"][self._contact_geoms[0], 0])
        return draw

    def draw_nominal(self) -> dict[str, float]:
        """The draw that leaves the model nominal."""
        return {"leg_stiffness_scale": 1.0, "body_mass_scale": 1.0, "tail_mass_scale": 1.0,
                "friction": float(self.nominal["friction"][self._contact_geoms[0], 0])}

    def apply(self, data: mujoco.MjData, draw: dict[str, float]) -> None:
        """Set the model to nominal x ``draw`` and recompute MuJoCo's derived constants."""
        m, n = self.model, self.nominal
        m.jnt_stiffness[:] = n["stiffness"]
        m.jnt_stiffness[self._leg] *= draw["leg_stiffness_scale"]
        m.body_mass[:] = n["mass"]
        m.body_inertia[:] = n["inertia"]
        for body, scale in ((self._torso, draw["body_mass_scale"]),
                            (self._tail, draw["tail_mass_scale"])):
            m.body_mass[body] *= scale
            m.body_inertia[body] *= scale
        m.geom_friction[:] = n["friction"]
        m.geom_friction[self._contact_geoms, 0] = draw["friction"]
        set_const_keeping_state(m, data)

    def info(self, draw: dict[str, float]) -> dict[str, float]:
        """The drawn physical values, for ``info``."""
        n = self.nominal
        return {
            "dr_leg_stiffness": float(n["stiffness"][self._leg] * draw["leg_stiffness_scale"]),
            "dr_body_mass": float(n["mass"][self._torso] * draw["body_mass_scale"]),
            "dr_tail_mass": float(n["mass"][self._tail] * draw["tail_mass_scale"]),
            "dr_friction": draw["friction"],
        }


def set_const_keeping_state(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """``mj_setConst`` after a model change, keeping the state: it evaluates the model at
    ``qpos0`` and leaves ``data`` there."""
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    mujoco.mj_setConst(model, data)
    data.qpos[:], data.qvel[:] = qpos, qvel


class LinkMassFrictionRandomizer:
    """Per-episode draws of independent mass factors for named links (mass and inertia
    scaled together) and of the contact friction, always around the nominal model.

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
        self.model, self.links = model, tuple(links)
        self.mass_scale, self.friction = mass_scale, friction
        self._bodies = [model.body(n).id for n in self.links]
        self._geoms = [model.geom(n).id for n in contact_geoms]
        self.nominal = {"mass": model.body_mass.copy(), "inertia": model.body_inertia.copy(),
                        "friction": model.geom_friction.copy()}

    @property
    def enabled(self) -> bool:
        return self.friction is not None or self.mass_scale != (1.0, 1.0)

    def draw_nominal(self) -> dict[str, float]:
        """The draw that leaves the model nominal."""
        out = {f"{n}_mass_scale": 1.0 for n in self.links}
        out["friction"] = float(self.nominal["friction"][self._geoms[0], 0])
        return out

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """One episode's draw: a factor per link, then the friction coefficient."""
        out = {f"{n}_mass_scale": float(rng.uniform(*self.mass_scale)) for n in self.links}
        out["friction"] = float(rng.uniform(*self.friction)) if self.friction is not None \
            else float(self.nominal["friction"][self._geoms[0], 0])
        return out

    def apply(self, data: mujoco.MjData, draw: dict[str, float]) -> None:
        """Set the model to nominal x ``draw`` and recompute MuJoCo's derived constants."""
        m, n = self.model, self.nominal
        m.body_mass[:] = n["mass"]
        m.body_inertia[:] = n["inertia"]
        for name, body in zip(self.links, self._bodies):
            m.body_mass[body] *= draw[f"{name}_mass_scale"]
            m.body_inertia[body] *= draw[f"{name}_mass_scale"]
        m.geom_friction[:] = n["friction"]
        m.geom_friction[self._geoms, 0] = draw["friction"]
        set_const_keeping_state(m, data)

    def info(self, draw: dict[str, float]) -> dict[str, float]:
        """The drawn physical values, for ``info``: ``dr_<link>_mass`` (kg), ``dr_friction``."""
        out = {f"dr_{name}_mass": float(self.nominal["mass"][body]
                                        * draw[f"{name}_mass_scale"])
               for name, body in zip(self.links, self._bodies)}
        out["dr_friction"] = draw["friction"]
        return out
