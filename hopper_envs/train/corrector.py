"""The expert of a residual's DAgger on a task graded at the end of its episode: a
closed-loop Gauss-Newton corrector of the final error.

    python -m train --env hopper_envs/TailReorient3D-v0 --algo ppo --residual --imitate

On ``TailReorient3D-v0`` the metric is one vector, the attitude error at the flight's last
step (``info["attitude_error_vec"]``), and the flight is deterministic given its reset
seed and options. ``--residual --imitate`` fits the residual policy's actor (its mean) to
labels from this module instead of to the baseline (which a residual already contains):

1. The current policy, the baseline plus ``scale`` times the learned residual, flies one
   training episode; the env's ``snapshot()`` and the baseline controller's state are
   kept at every step.
2. The *closed-loop* Jacobian of the final error vector ``e`` with respect to the action
   of every step ``j``: from the snapshot of step ``j``, the action with one component
   moved by ``h`` (forward, or backward at the top of the box), then the policy itself to
   the end; ``(e_moved - e) / h``. A component at the edge of the action box (the tail
   extension, held fully out) has no column: its moves would be clipped.
3. The least-norm correction of all the actions that cancels ``e`` to first order,
   ``delta = J^T (J J^T + ridge I)^-1 (-e)`` (one Gauss-Newton step of the whole flight),
   and each step's label, the learned residual that step took plus its share,
   ``clip(r_k + delta_k / scale, -1, 1)``.

Labels from one plan of the whole flight (not re-planned from each step, which asks for
ever larger corrections near the end) are small and smooth. A policy that gives them on
its own flights ends them much nearer the target, and DAgger's rounds (``train.imitate``)
relabel the flights of each new policy. Each episode costs about ``3 x steps`` partial
rollouts; ``workers`` processes label the episodes of a round in parallel, each episode
from its own reset seed, so the labels do not depend on the number of workers.

The corrector knows the episode (it rolls the simulation back); the policy it trains sees
only the observation.
"""

from __future__ import annotations

import copy
import multiprocessing
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch

from hopper_envs import baselines
from hopper_envs.protocol import SPLITS
from hopper_envs.train.actor import actor_mean
from hopper_envs.wrappers import residual_action

#: the info key of the final error vector that the corrector cancels, by env id
TERMINAL_ERROR = {"hopper_envs/TailReorient3D-v0": "attitude_error_vec"}
#: finite-difference step of the Jacobian, in action units (well above float32's
#: resolution of the actions, about 6e-8)
STEP = 1e-4
#: ridge of the least-norm solve, (error units per action unit)^2: negligible next to a
#: flight's J J^T, it only keeps a nearly singular one solvable
RIDGE = 1e-6


def terminal_error_key(env_id: str) -> str:
    """The final-error info key of ``env_id``; ``ValueError`` naming the env and the ones
    with a corrector for another."""
    try:
        return TERMINAL_ERROR[env_id]
    except KeyError:
        raise ValueError(f"{env_id} has no final-error corrector for a residual's "
                         f"--imitate (envs with one: {sorted(TERMINAL_ERROR)})") from None


@dataclass(frozen=True)
class LabelledEpisode:
    """One episode of the policy and the corrector's labels.

    Attributes:
        seed: the reset seed.
        observations: ``(steps, obs_dim)``, what the policy saw at each step.
        labels: ``(steps, act_dim)``, the residual the corrector asks for at each step.
        error: the final error's norm of the policy's own episode.
        ended: whether the episode reached its time limit (one that terminated, a physics
            fault, has no labels).
    """

    seed: int
    observations: np.ndarray
    labels: np.ndarray
    error: float
    ended: bool


class ActorMean:
    """``act(observation) -> learned residual``: an SB3 actor's mean on the observation
    normalised as ``vec_normalize`` (None for none) normalises it now, clipped to [-1, 1]
    as ``predict`` clips it; float32 ``(act_dim,)``. It keeps copies of the statistics,
    not the ``VecNormalize`` (which holds its envs), so it pickles to the workers."""

    def __init__(self, policy, vec_normalize=None):
        self._mean = actor_mean
        self.policy = policy
        self.obs_rms = None if vec_normalize is None else (
            vec_normalize.obs_rms.mean.copy(),
            np.sqrt(vec_normalize.obs_rms.var + vec_normalize.epsilon))
        self.clip_obs = None if vec_normalize is None else vec_normalize.clip_obs

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        x = np.asarray(observation, dtype=np.float64)
        if self.obs_rms is not None:
            x = np.clip((x - self.obs_rms[0]) / self.obs_rms[1], -self.clip_obs,
                        self.clip_obs)
        with torch.no_grad():
            mean = self._mean(self.policy, torch.as_tensor(x[None], dtype=torch.float32))
        return np.clip(mean.numpy()[0], -1.0, 1.0)


def label_episode(env: gym.Env, controller, act, scale: float, seed: int,
                  options: dict | None = None, step: float = STEP,
                  ridge: float = RIDGE) -> LabelledEpisode:
    """Fly one episode with the residual policy and label every step (module docstring).

    Args:
        env: an env of ``TERMINAL_ERROR`` made by ``gym.make`` (its time limit ends the
            episode).
        controller: the env's baseline, bound to ``env.unwrapped``.
        act: ``act(observation) -> learned`` (float32, in [-1, 1]), or None for a zero
            residual (the baseline alone).
        scale: the residual scale, > 0.
        seed, options: the episode's reset seed and options.
        step, ridge: the Jacobian's finite-difference step and the solve's ridge.
    """
    if not scale > 0:
        raise ValueError(f"scale={scale!r}: the corrector's labels need a residual scale > 0")
    key = terminal_error_key(env.spec.id)
    u = env.unwrapped
    steps = env.spec.max_episode_steps

    def policy(observation, ctrl):
        learned = (np.zeros(u.action_space.shape, dtype=np.float32) if act is None
                   else act(observation))
        return learned, residual_action(ctrl.act(u), learned, scale)

    observation, _ = u.reset(seed=seed, options=options)
    controller.reset()
    snapshots, controllers, observations, learned, actions = [], [], [], [], []
    terminated, info = False, {}
    for _ in range(steps):
        snapshots.append(u.snapshot())
        observations.append(observation)
        r, action = policy(observation, controller)
        controllers.append(copy.deepcopy(controller))  # after its act: the state it goes on from
        learned.append(r)
        actions.append(np.asarray(action, dtype=np.float64))
        observation, _, terminated, _, info = u.step(action)
        if terminated:
            break
    error = float(np.linalg.norm(info[key]))
    if terminated:
        return LabelledEpisode(seed, np.empty((0, u.observation_space.shape[0])),
                               np.empty((0, u.action_space.shape[0])), error, False)
    final = np.asarray(info[key], dtype=np.float64)
    actions = np.array(actions)

    def final_error(j: int, action: np.ndarray) -> np.ndarray:
        u.restore(snapshots[j])
        ctrl = copy.deepcopy(controllers[j])
        obs, _, _, _, inf = u.step(action)
        for _ in range(j + 1, steps):
            obs, _, _, _, inf = u.step(policy(obs, ctrl)[1])
        return np.asarray(inf[key], dtype=np.float64)

    jacobian = np.zeros((final.size, *actions.shape))
    for j in range(steps):
        for i in range(actions.shape[1]):
            if not -1.0 + 1e-9 < actions[j, i] < 1.0 - 1e-9:
                continue  # at the box's edge: a move would be clipped
            h = -step if actions[j, i] > 1.0 - 2.0 * step else step
            moved = actions[j].copy()
            moved[i] += h
            jacobian[:, j, i] = (final_error(j, moved) - final) / h
    flat = jacobian.reshape(final.size, -1)
    delta = flat.T @ np.linalg.solve(flat @ flat.T + ridge * np.eye(final.size), -final)
    labels = np.clip(np.array(learned, dtype=np.float64) + delta.reshape(actions.shape) / scale,
                     -1.0, 1.0)
    return LabelledEpisode(seed, np.array(observations), labels, error, True)


def training_seeds(seed: int, count: int) -> np.ndarray:
    """``count`` distinct reset seeds of the training split (below 5000), drawn by
    ``seed``: the episodes of a run's rounds, in order."""
    low, end = SPLITS["train"]
    if count > end - low:
        raise ValueError(f"{count} corrector episodes: the training split has only "
                         f"{end - low} seeds")
    return np.random.default_rng(seed).choice(np.arange(low, end), size=count,
                                              replace=False)


_WORKER: dict = {}


def _worker_init(env_id: str, env_kwargs: dict, threads: int | None = None) -> None:
    if threads is not None:  # a pool's process (the training process keeps --threads)
        torch.set_num_threads(threads)
    env = gym.make(env_id, **env_kwargs)
    _WORKER.update(env=env, controller=baselines.make_baseline(env_id, env.unwrapped))


def _worker_label(job) -> LabelledEpisode:
    act, scale, seed = job
    return label_episode(_WORKER["env"], _WORKER["controller"], act, scale, int(seed))


class CorrectorCollector:
    """The episodes of a residual's DAgger rounds, labelled by ``label_episode`` in
    ``workers`` processes (1: in this process). Episode ``k`` of the run resets with
    ``training_seeds(seed, ...)[k]`` and its command is the env's own draw."""

    def __init__(self, env_id: str, env_kwargs: dict, scale: float, seed: int,
                 episodes: int, workers: int = 1):
        terminal_error_key(env_id)
        self.env_id, self.env_kwargs, self.scale = env_id, dict(env_kwargs), float(scale)
        self.seeds = training_seeds(seed, episodes)
        self.steps_per_episode = gym.spec(env_id).max_episode_steps
        self.used = 0
        probe = gym.make(env_id, **self.env_kwargs)
        self._dims = (probe.observation_space.shape[0], probe.action_space.shape[0])
        probe.close()
        self._pool = None
        if workers > 1:
            context = multiprocessing.get_context("fork")
            self._pool = context.Pool(workers, _worker_init, (env_id, self.env_kwargs, 1))
        else:
            _worker_init(env_id, self.env_kwargs)

    def run(self, episodes: int, act) -> dict:
        """Label ``episodes`` episodes of the policy ``act`` (None: the zero residual);
        the observations, labels and figures of the round."""
        seeds = self.seeds[self.used:self.used + episodes]
        self.used += len(seeds)
        jobs = [(act, self.scale, s) for s in seeds]
        done = (self._pool.map(_worker_label, jobs) if self._pool is not None
                else [_worker_label(j) for j in jobs])
        kept = [d for d in done if d.ended]
        width = self._dims
        return {
            "observations": (np.concatenate([d.observations for d in kept]) if kept
                             else np.empty((0, width[0]))),
            "labels": (np.concatenate([d.labels for d in kept]) if kept
                       else np.empty((0, width[1]))),
            "episodes_ended": len(done), "terminated": len(done) - len(kept),
            "env_steps": sum(len(d.observations) for d in done),
            "final_error_mean": float(np.mean([d.error for d in done])),
        }

    def close(self) -> None:
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None
