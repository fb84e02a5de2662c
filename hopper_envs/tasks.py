"""The suite's tasks: one ``TaskSpec`` row per env id, read by everything else.

Registration (``hopper_envs/__init__.py``), the baselines (``baselines.make_baseline``),
training (``python -m train``), evaluation (``python -m eval``), the benchmark and the tests
all take what they know of a task from its row, so that a new task is its env file, its
baseline, its row, its hyperparameter blocks and its tests::

    TaskSpec(
        env_id="hopper_envs/NewTask-v0",
        entry_point="hopper_envs.envs.new_task:NewTaskEnv",
        max_episode_steps=1000,
        baseline="hopper_envs.baselines.new_controller:NewController",
        metrics="hopper_envs.envs.new_task:episode_metrics",
        metric_info_keys=("time", ...),
        table_metrics=("some_error", "falls"),
        headline=("some_error", "lower"),
    )

References to code are ``"module:attribute"`` strings, imported on first use: importing
``hopper_envs`` stays as light as Gymnasium's registry, and the env core never imports the
baselines, training or evaluation packages.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["TASKS", "TaskSpec", "load_reference", "task"]


def load_reference(reference: str) -> Any:
    """The attribute ``"module:attribute"`` names."""
    module, _, attribute = reference.partition(":")
    return getattr(importlib.import_module(module), attribute)


@dataclass(frozen=True)
class TaskSpec:
    """What the suite knows of one env id.

    Attributes:
        env_id: the Gymnasium id, ``"hopper_envs/<Name>-v<N>"``.
        entry_point: ``"module:Class"`` of the env.
        max_episode_steps: the registration's time limit (the env itself never truncates).
        baseline: ``"module:Class"`` of the analytic controller, built as ``Class(env)``
            on the unwrapped env (see ``baselines.Controller``); None for a task without.
        metrics: ``"module:function"``: ``function(steps, truncated_or_full) -> dict`` of
            episode metrics (``success`` and ``falls`` among them) from the per-step
            ``info`` records of ``metric_info_keys``.
        metric_info_keys: the ``info`` keys the metrics (and the plots) read at each step.
        table_metrics: the metrics of the comparison table, in column order; the first is
            the one the learning-curve plot shows.
        headline: (summary key, ``"lower"`` or ``"higher"``): the figure a policy is
            judged by, and which way is better.
        plots: ``"module:function"`` writing the task's PNG plots, or None.
        gif: keyword arguments of ``eval.record.GifShot``: the window and camera of the
            task's animation in docs/media/ (None: the first 3 s through the env's camera).
        unshipped: why the task has no shipped learned policy (None: it has some).
        eval_episodes: the number of episodes of a default ``python -m eval``.
        vector_entry_point: ``"module:Class"`` of the native vector env
            (``gym.make_vec``, ``hopper_envs.envs.vector``), or None: ``gym.make_vec`` then
            falls back to Gymnasium's ``SyncVectorEnv``.
    """

    env_id: str
    entry_point: str
    max_episode_steps: int
    baseline: str | None
    metrics: str
    metric_info_keys: tuple[str, ...]
    table_metrics: tuple[str, ...]
    headline: tuple[str, str]
    plots: str | None = None
    gif: dict[str, Any] | None = field(default=None, hash=False)
    unshipped: str | None = None
    eval_episodes: int = 20
    vector_entry_point: str | None = None

    def __post_init__(self):
        if self.headline[1] not in ("lower", "higher"):
            raise ValueError(f"{self.env_id}: headline direction must be 'lower' or "
                             f"'higher', got {self.headline[1]!r}")

    @property
    def name(self) -> str:
        """The id without its namespace, ``"<Name>-v<N>"`` (folder and file names)."""
        return self.env_id.split("/")[-1]

    def make_baseline(self, env):
        """The task's baseline controller bound to the unwrapped ``env``."""
        if self.baseline is None:
            raise ValueError(f"env_id={self.env_id!r} has no baseline")
        return load_reference(self.baseline)(env)

    @property
    def observation_layout(self):
        """The env's ``ObservationLayout`` (its class's; imports the env module)."""
        return load_reference(self.entry_point).observation_layout

    @property
    def episode_metrics(self) -> Callable[[list[dict], bool], dict[str, float]]:
        """The episode-metric function (see ``metrics``)."""
        return load_reference(self.metrics)

    def plot(self, results: dict, out_dir, env) -> list:
        """Write the task's plots of ``results`` (policy name -> episodes); their paths."""
        return load_reference(self.plots)(results, out_dir, env) if self.plots else []

    def better(self, a: float, b: float) -> bool:
        """Whether headline figure ``a`` is better than ``b``."""
        return a < b if self.headline[1] == "lower" else a > b


def task(env_id: str) -> TaskSpec:
    """The row of ``env_id``; ``ValueError`` naming the known ids if there is none."""
    try:
        return TASKS[env_id]
    except KeyError:
        raise ValueError(f"env_id={env_id!r}: unknown; known: {sorted(TASKS)}") from None


_BIPED = dict(
    max_episode_steps=5000,
    baseline="hopper_envs.baselines.hzd.controller:HZDController",
    metrics="hopper_envs.envs.biped_walk:episode_metrics",
    metric_info_keys=("target_speed", "x_position", "time", "joint_power", "total_mass",
                      "step_count", "torso_pitch", "forward_speed", "phase", "stance_leg",
                      "push_force", "gravity", "stalled"),
    table_metrics=("speed_mps", "speed_error_rel", "distance_m", "cost_of_transport",
                   "stalled", "falls"),
    plots="hopper_envs.eval.plots:biped_walk",
)
_BIPED_CAMERA = dict(lookat=(0.0, 0.0, 0.75), distance=2.4, elevation=8.0, track="torso")

#: env id -> its row, in registration order
TASKS: dict[str, TaskSpec] = {spec.env_id: spec for spec in (
    TaskSpec(
        env_id="hopper_envs/VerticalHop-v0",
        entry_point="hopper_envs.envs.vertical_hop:VerticalHopEnv",
        vector_entry_point="hopper_envs.envs.vertical_hop:VerticalHopVectorEnv",
        max_episode_steps=5000,
        baseline="hopper_envs.baselines.energy_pumping:EnergyPumpingController",
        metrics="hopper_envs.envs.vertical_hop:episode_metrics",
        metric_info_keys=("target_height", "last_apex_height", "apex_event", "time",
                          "hop_count"),
        table_metrics=("apex_error_m", "apex_error_rel", "falls"),
        headline=("apex_error_m", "lower"),
        plots="hopper_envs.eval.plots:vertical_hop",
        gif=dict(duration=1.5, start=3.0, slowdown=2.0, lookat=(0.0, 0.0, 0.22),
                 distance=0.75, elevation=-3.0, track="torso", margin=0.2),
    ),
    TaskSpec(
        env_id="hopper_envs/ForwardHop-v0",
        entry_point="hopper_envs.envs.forward_hop:ForwardHopEnv",
        vector_entry_point="hopper_envs.envs.forward_hop:ForwardHopVectorEnv",
        max_episode_steps=5000,
        baseline="hopper_envs.baselines.raibert:RaibertController",
        metrics="hopper_envs.envs.forward_hop:episode_metrics",
        metric_info_keys=("target_speed", "x_position", "time", "body_pitch", "hop_count",
                          "forward_speed"),
        table_metrics=("speed_error_mps", "pitch_rms_rad", "falls"),
        headline=("speed_error_mps", "lower"),
        plots="hopper_envs.eval.plots:forward_hop",
        gif=dict(duration=2.0, start=3.0, slowdown=1.5, lookat=(0.0, 0.0, 0.22),
                 distance=1.1, elevation=8.0, track="torso"),
    ),
    TaskSpec(
        env_id="hopper_envs/FrontFlip-v0",
        entry_point="hopper_envs.envs.front_flip:FrontFlipEnv",
        vector_entry_point="hopper_envs.envs.front_flip:FrontFlipVectorEnv",
        max_episode_steps=2500,
        baseline="hopper_envs.baselines.flip:FlipController",
        metrics="hopper_envs.envs.front_flip:episode_metrics",
        metric_info_keys=("max_flip_angle", "landing_state", "peak_pitch_rate",
                          "hops_after_landing", "fallen", "success", "time", "body_pitch",
                          "flip_angle", "phase", "apex_event", "last_apex_height",
                          "tail_retraction", "x_position"),
        table_metrics=("flip_angle_rad", "landed_rate", "peak_pitch_rate", "falls"),
        headline=("success_rate", "higher"),
        plots="hopper_envs.eval.plots:front_flip",
        gif=dict(duration=1.4, trigger=("flip_angle", 0.5), lead=0.45, slowdown=2.5,
                 hold=0.8, lookat=(0.0, 0.0, 0.28), distance=1.2, elevation=-3.0,
                 track="torso", margin=0.2),
    ),
    TaskSpec(
        env_id="hopper_envs/TailReorient3D-v0",
        entry_point="hopper_envs.envs.tail_reorient:TailReorient3DEnv",
        vector_entry_point="hopper_envs.envs.tail_reorient:TailReorient3DVectorEnv",
        max_episode_steps=50,
        baseline="hopper_envs.baselines.tail3d:Tail3DController",
        metrics="hopper_envs.envs.tail_reorient:episode_metrics",
        metric_info_keys=("attitude_error", "twist_error", "target_angle", "time",
                          "tail_pitch", "tail_yaw", "tail_ext"),
        table_metrics=("attitude_error_deg", "time_to_5deg_s", "falls"),
        headline=("attitude_error_deg", "lower"),
        plots="hopper_envs.eval.plots:tail_reorient_3d",
        gif=dict(duration=0.5, slowdown=5.0, hold=0.8, lookat=(0.0, 0.0, 0.0),
                 distance=0.9, azimuth=135.0, elevation=12.0, track="body",
                 follow_height=True),
    ),
    TaskSpec(
        env_id="hopper_envs/BipedWalkHZD-v0",
        entry_point="hopper_envs.envs.biped_walk:BipedWalkHZDEnv",
        vector_entry_point="hopper_envs.envs.biped_walk:BipedWalkHZDVectorEnv",
        headline=("speed_error_rel", "lower"),
        gif=dict(duration=2.8, start=4.0, **_BIPED_CAMERA),
        **_BIPED,
    ),
    TaskSpec(
        env_id="hopper_envs/BipedWalkHZDPerturbed-v0",
        entry_point="hopper_envs.envs.biped_walk:BipedWalkHZDPerturbedEnv",
        vector_entry_point="hopper_envs.envs.biped_walk:BipedWalkHZDPerturbedVectorEnv",
        headline=("success_rate", "higher"),
        gif=dict(duration=3.0, trigger=("push_count", 0.5), lead=1.0, **_BIPED_CAMERA),
        **_BIPED,
    ),
)}
