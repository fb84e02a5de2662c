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

import numpy as np

from hopper_envs.envs.base import HopperEnvBase, ScalarCommandMixin
from hopper_envs.envs.hop_tracker import HopTracker
from hopper_envs.envs.task import TaskState
from hopper_envs.envs.batch_state import batch_copy
from hopper_envs.physics.tailed_hopper import (BatchTailedHopperPhysics, HopState,
                                               TailedHopperPhysics)

DEFAULT_XML = "tailed_hopper/scene.xml"


@dataclasses.dataclass
class TailedHopperState(TaskState):
    """The episode state of a tailed-hopper task (``TailedHopperEnv.task_state``); a task
    that tracks more subclasses it.

    Hops (advanced every step):
        hops: the hop tracker: phase, hop count, latest apex, stance duration, events.
        hop: the step's hop state (``physics.hop_state()``).
        apex: the energy apex estimate above the standing height, m.

    Episode constants (from the episode's model, which domain randomisation changes):
        nominal_stance: pi / omega of the sprung mass on the leg spring, s.
        spring_scale: the energy apex's spring factor k / (2 m g), 1/m (the batch's
            physics reads each row's).
    """

    hops: HopTracker
    hop: HopState
    apex: float
    nominal_stance: float
    spring_scale: float


class TailedHopperEnv(ScalarCommandMixin, HopperEnvBase):
    """Shared base of the tailed-hopper tasks; not registered by itself.

    Per step it reads the hop state (``physics.hop_state()``, a ``HopState``), advances
    the hop tracker (``hops``) and updates the energy apex estimate (``apex_estimate()``),
    all in ``task_state`` (a ``TailedHopperState``; a task with more state sets
    ``state_type`` to its subclass, whose added fields have defaults that its
    ``init_task`` fills in).
    """

    #: the robot, for its realism presets (``hopper_envs.realism.presets``)
    robot = "tailed_hopper"

    #: the class of ``task_state``
    state_type: type[TailedHopperState] = TailedHopperState

    def __init__(self, command_range: tuple[float, float] | None, **kwargs):
        self._command_range = command_range
        super().__init__(**kwargs)

    # -- task state ----------------------------------------------------------------------
    def setup_task(self) -> None:
        self.physics = TailedHopperPhysics(self.model, self.data)

    def init_task(self, command: dict[str, float] | None = None) -> None:
        if command is None:
            command = ({self.command_name: float(np.mean(self._command_range))}
                       if self.command_name else {})
        p = self.physics
        hops = HopTracker(standing_height=p.standing_height(), gravity=p.gravity())
        hops.start(p)
        self.task_state = self.state_type(
            command=dict(command), hops=hops, hop=p.hop_state(),
            apex=p.energy_apex_estimate() - hops.standing_height,
            nominal_stance=math.pi * math.sqrt(p.sprung_mass() / p.leg_stiffness()),
            spring_scale=p.spring_scale())

    @property
    def hops(self) -> HopTracker:
        """The hop tracker as of the latest step: phase, hop count, latest apex, stance
        duration and the step's events (``HopTracker``). Read-only: controllers and tests
        read it, only the env advances it."""
        return self.task_state.hops

    @property
    def stance_estimate(self) -> float:
        """Duration of the latest stance, s (pi / omega before the first one)."""
        s = self.task_state
        stance = s.hops.stance_duration
        return self._ops.where(stance != stance, s.nominal_stance, stance)  # nan: none yet

    def apex_estimate(self) -> float:
        """Energy apex estimate above the standing height, m (as of the latest step)."""
        return self.task_state.apex

    # -- batch (hopper_envs.envs.vector) -------------------------------------------------
    def batch_view(self, bound: dict[str, np.ndarray], batch, envs: list):
        physics = BatchTailedHopperPhysics(batch.model, bound["qpos"], bound["qvel"],
                                           bound["sensordata"], batch.bind("subtree_com"),
                                           batch.bind("xpos"), batch.bind("subtree_angmom"))
        return batch_copy(self, physics, bound["time"])

    def after_batch_rows(self, ids: list[int] | None) -> None:
        self.physics.set_spring_scales(self.task_state.spring_scale)

    def update_task(self) -> None:
        p, s = self.physics, self.task_state
        h = s.hop = p.hop_state()
        s.hops.update(h.torso_height, h.torso_z_velocity, h.leg_deflection, h.leg_rate,
                      h.foot_contact, self.data.time, self._ops)
        s.apex = (p.energy_apex(h.torso_height, h.torso_z_velocity, h.leg_deflection,
                                h.foot_contact, self._ops)
                  - s.hops.standing_height)
