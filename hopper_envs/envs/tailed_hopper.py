"""What the tasks of the planar tailed hopper (``assets/tailed_hopper``) share.

``TailedHopperEnv`` holds the physics accessors, the hop tracker, the task command and the
per-step hop state; each task is a subclass in its own module that names its locked
joints, observation, reward terms, termination and episode metrics:
``vertical_hop.VerticalHopEnv``, ``forward_hop.ForwardHopEnv``,
``front_flip.FrontFlipEnv``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hopper_envs.envs.base import HopperEnvBase, ScalarCommandMixin
from hopper_envs.envs.hop_tracker import HopTracker
from hopper_envs.envs.vector import batch_view
from hopper_envs.physics.tailed_hopper import (BatchTailedHopperPhysics, HopState,
                                               TailedHopperPhysics)

DEFAULT_XML = "tailed_hopper/scene.xml"


class TailedHopperEnv(ScalarCommandMixin, HopperEnvBase):
    """Shared base of the tailed-hopper tasks; not registered by itself.

    Per step it reads the hop state (``physics.hop_state()``, a ``HopState``), advances
    the hop tracker (``hops``) and updates the energy apex estimate (``apex_estimate()``).
    """

    def __init__(self, command_range: tuple[float, float] | None, **kwargs):
        self._command_range = command_range
        super().__init__(**kwargs)

    # -- task state ----------------------------------------------------------------------
    def _setup_task(self) -> None:
        self.physics = TailedHopperPhysics(self.model, self.data)

    def _init_task(self, command: dict[str, float] | None = None) -> None:
        if command is None:
            command = ({self.command_name: float(np.mean(self._command_range))}
                       if self.command_name else {})
        self.command = dict(command)
        p = self.physics
        self._hops = HopTracker(standing_height=p.standing_height(), gravity=p.gravity())
        self._hops.start(p)
        self._hop: HopState = p.hop_state()
        self._apex = p.energy_apex_estimate() - self._hops.standing_height
        self._refresh_nominal_stance()

    def _refresh_nominal_stance(self) -> None:
        """The stance time pi / omega of the sprung mass on the leg spring, s (re-read
        after the model's mass or stiffness changed)."""
        p = self.physics
        self._nominal_stance = math.pi * math.sqrt(p.sprung_mass() / p.leg_stiffness())

    @property
    def hops(self) -> HopTracker:
        """The hop tracker as of the latest step: phase, hop count, latest apex, stance
        duration and the step's events (``HopTracker``). Read-only: controllers and tests
        read it, only the env advances it."""
        return self._hops

    @property
    def stance_estimate(self) -> float:
        """Duration of the latest stance, s (pi / omega before the first one)."""
        stance = self._hops.stance_duration
        return self._ops.where(stance != stance, self._nominal_stance, stance)  # nan: none yet

    def apex_estimate(self) -> float:
        """Energy apex estimate above the standing height, m (as of the latest step)."""
        return self._apex

    def _task_state(self) -> dict[str, Any]:
        return {"command": self.command, "hops": self._hops, "obs": self._obs,
                "last_action": self._last_action, "hop": self._hop, "apex": self._apex}

    def _restore_task_state(self, state: dict[str, Any]) -> None:
        self.command = dict(state["command"])
        self._hops = dataclasses.replace(state["hops"])
        self._obs = state["obs"].copy()
        self._last_action = tuple(state["last_action"])
        self._hop = state["hop"]
        self._apex = state["apex"]

    # -- batch (hopper_envs.envs.vector) -------------------------------------------------
    def _batch_view(self, bound: dict[str, np.ndarray], batch, envs: list):
        physics = BatchTailedHopperPhysics(batch.model, bound["qpos"], bound["qvel"],
                                           bound["sensordata"], batch.bind("subtree_com"),
                                           batch.bind("xpos"), batch.bind("subtree_angmom"))
        return batch_view(self, physics, bound["time"])

    def _batch_state(self) -> dict[str, Any]:
        """The task state a vector env holds as arrays (with the physics constant that
        domain randomisation changes)."""
        return {"command": self.command, "_hops": self._hops, "_hop": self._hop,
                "_apex": self._apex, "_nominal_stance": self._nominal_stance,
                "_spring_scale": self.physics._spring_scale}

    def _set_batch_state(self, state: dict[str, Any], ids: list[int] | None = None) -> None:
        """Hold ``state`` (``_batch_state``'s structure, as arrays) on a batch view; ``ids``
        are the sub-envs that changed (None: all)."""
        state = dict(state)
        self.physics.set_spring_scales(state.pop("_spring_scale"))
        self.__dict__.update(state)

    def _update_task(self) -> None:
        p = self.physics
        s = self._hop = p.hop_state()
        self._hops.update(s.torso_height, s.torso_z_velocity, s.leg_deflection, s.leg_rate,
                          s.foot_contact, self.data.time, self._ops)
        self._apex = (p.energy_apex(s.torso_height, s.torso_z_velocity, s.leg_deflection,
                                    s.foot_contact, self._ops)
                      - self._hops.standing_height)
