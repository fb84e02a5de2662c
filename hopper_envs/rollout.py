"""One loop for every policy: seeded episodes, per-step records, episode metrics.

A policy here is anything with ``reset(env, seed)`` and ``act(env, observation) ->
action`` (``train.policies``: the baseline, zero, random and learned policies). Evaluation
(``python -m eval``) and the evaluations during training both run their episodes through
``run_episode``, on the commands of ``command_grid``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hopper_envs.protocol import bootstrap_ci
from hopper_envs.tasks import task


@dataclass
class Episode:
    seed: int
    options: dict
    steps: list[dict] = field(default_factory=list)
    observations: list[np.ndarray] = field(default_factory=list)
    episode_return: float = 0.0
    terminated: bool = False
    physics_error: str | None = None
    metrics: dict = field(default_factory=dict)
    policy: object = None

    def record(self) -> dict:
        """The JSON record of this episode."""
        return {"seed": self.seed, "options": self.options, "return": self.episode_return,
                "length": len(self.steps), "terminated": self.terminated,
                "physics_error": self.physics_error, **self.metrics}


def command_fractions(episodes: int) -> list[float]:
    """Where episode i's command lies in the command range, from 0 (low end) to 1 (high
    end): ``np.linspace(0, 1, N)``, i.e. i / (N - 1) up to rounding in the last bit; the
    middle for a single episode."""
    return np.linspace(0.0, 1.0, episodes).tolist() if episodes > 1 else [0.5]


def command_grid(env, episodes: int) -> list[dict]:
    """Reset options spreading the episodes' commands evenly over the command range
    (``command_fractions``); empty options for a task without a command."""
    unwrapped = env.unwrapped
    if not hasattr(unwrapped, "command_options"):
        return [{} for _ in range(episodes)]
    return [unwrapped.command_options(f) for f in command_fractions(episodes)]


def run_episode(env, policy, env_id: str, seed: int, options: dict,
                on_step=None) -> Episode:
    """Run one episode; ``on_step(env, obs, info)`` is called after reset and each step."""
    spec = task(env_id)
    metric_fn, keys = spec.episode_metrics, spec.metric_info_keys
    episode = Episode(seed=seed, options=options)
    observation, info = env.reset(seed=seed, options=options or None)
    if not options:  # record the command the env drew
        episode.options = {k: info[k] for k in getattr(env.unwrapped, "command", {})
                           if k in info}
    policy.reset(env, seed)
    if on_step is not None:
        on_step(env, observation, info)
    while True:
        action = policy.act(env, observation)
        observation, reward, terminated, truncated, info = env.step(action)
        episode.episode_return += float(reward)
        episode.steps.append({k: info[k] for k in keys})
        episode.observations.append(observation)
        if on_step is not None:
            on_step(env, observation, info)
        if terminated or truncated:
            episode.terminated = bool(terminated)
            episode.physics_error = info.get("physics_error")
            break
    episode.metrics = metric_fn(episode.steps, not episode.terminated)
    episode.policy = policy
    return episode


#: episodes per native vector env of ``run_seeded``
BATCH_EPISODES = 64


def batched(env_id: str, policy) -> bool:
    """Whether ``run_seeded`` runs ``policy``'s episodes in batch: a policy that says so
    (``policy.batched``: a learned one, whose batched inference is what pays, and a
    baseline that acts on a batch view's arrays, ``baselines.batch``) on a task with a
    native vector env. The other analytic policies run one episode at a time: a looped
    vector env copies every simulation back to its single env at each step, for no gain.
    Short episodes (TailReorient3D's 50 steps) batch too: a batch builds one baseline,
    where one-by-one episodes build one each (docs/guides/vector-envs.md)."""
    spec = task(env_id)
    return getattr(policy, "batched", False) and spec.vector_entry_point is not None


def run_seeded(policy, env_id: str, seeds: list[int], options: list[dict], env=None,
               progress=None) -> list[Episode]:
    """The episodes of ``seeds[i]`` and ``options[i]``: in batches of ``BATCH_EPISODES``
    (``run_episodes``) where ``batched(env_id, policy)`` and there are several, else one by one
    (``run_episode``) on ``env`` (``policy.make_env()`` when None). Both give the same
    episodes, to the last bit. ``progress`` wraps the iterable of batches or episodes (a
    progress bar)."""
    progress = progress or (lambda iterable, batches: iterable)
    if batched(env_id, policy) and len(seeds) > 1:  # (one episode: the single env is faster)
        results = []
        for start in progress(range(0, len(seeds), BATCH_EPISODES), True):
            count = min(BATCH_EPISODES, len(seeds) - start)
            venv = policy.make_vector_env(count)
            results += run_episodes(venv, policy, env_id, seeds[start:start + count],
                                    options[start:start + count])
            venv.close()
        return results
    own = env is None
    env = policy.make_env() if own else env
    results = [run_episode(env, policy, env_id, seeds[i], options[i])
               for i in progress(range(len(seeds)), False)]
    if own:
        env.close()
    return results


def run_episodes(venv, policy, env_id: str, seeds: list[int],
                 options: list[dict]) -> list[Episode]:
    """``run_episode`` for ``len(seeds)`` episodes at once, one per sub-env of the native
    vector env ``venv`` (``policy.make_vector_env(len(seeds))``), with batched actions
    (``policy.act_batch``): episode ``i`` is the one ``run_episode(env, policy, env_id,
    seeds[i], options[i])`` gives, to the last bit (``tests/test_vector.py``)."""
    spec = task(env_id)
    metric_fn, keys = spec.episode_metrics, spec.metric_info_keys
    n = len(seeds)
    if venv.num_envs != n or len(options) != n:
        raise ValueError(f"{n} seeds and {len(options)} options for {venv.num_envs} sub-envs")
    episodes = [Episode(seed=s, options=o) for s, o in zip(seeds, options)]
    observations = np.zeros(venv.observation_space.shape)
    for i in range(n):  # each sub-env with its own seed and command
        mask = np.arange(n) == i
        obs, info = venv.reset(seed=[seeds[i] if j == i else None for j in range(n)],
                               options={"reset_mask": mask, **(options[i] or {})})
        observations[i] = obs[i]
        if not options[i]:  # record the command the env drew
            episodes[i].options = {k: _item(info[k][i]) for k in
                                   getattr(venv.unwrapped.envs[i], "command", {})
                                   if k in info}
    policy.reset_batch(venv, seeds)
    active = np.ones(n, dtype=bool)
    while active.any():
        actions = policy.act_batch(venv, observations)
        observations, reward, terminated, truncated, info = venv.step(actions)
        columns = [_entries(info[k]) for k in keys]
        for i in np.flatnonzero(active):
            episode = episodes[i]
            episode.episode_return += float(reward[i])
            episode.steps.append(dict(zip(keys, [c[i] for c in columns])))
            episode.observations.append(observations[i])
            if terminated[i] or truncated[i]:
                episode.terminated = bool(terminated[i])
                episode.physics_error = info["physics_error"][i]
                active[i] = False
                venv.unwrapped.set_active(active)  # a finished sub-env stands still
    venv.unwrapped.set_active(np.ones(n, dtype=bool))
    for episode in episodes:
        episode.metrics = metric_fn(episode.steps, not episode.terminated)
        episode.policy = policy
    return episodes


def _entries(values: np.ndarray) -> list:
    """One info key's entries by sub-env, each as the single env reports it: the Python
    scalars of a ``(num_envs,)`` array (``tolist``, as ``_item`` of each, for all at
    once), else the rows."""
    if values.ndim == 1 and values.dtype != object:
        return values.tolist()
    return [_item(v) for v in values]


def _item(value):
    """A numpy scalar as the Python value the single env reports."""
    return value.item() if isinstance(value, np.generic) else value


def summarize(episodes: list[Episode], env_id: str) -> dict:
    """``return_mean/std``, ``success_rate``, mean/std of every metric, the total of
    ``falls``, and each mean's 95 % bootstrap interval over the episodes as
    ``<key>_ci95`` (``hopper_envs.protocol.bootstrap_ci``)."""
    returns = np.array([e.episode_return for e in episodes])
    success = [float(e.metrics["success"]) for e in episodes]
    out = {"episodes": len(episodes), "return_mean": float(returns.mean()),
           "return_std": float(returns.std()), "return_ci95": bootstrap_ci(returns),
           "success_rate": float(np.mean(success)), "success_rate_ci95": bootstrap_ci(success)}
    for key in episodes[0].metrics:
        if key in ("success", "falls"):
            continue
        values = np.array([e.metrics[key] for e in episodes], dtype=float)
        finite = values[np.isfinite(values)]
        out[key] = float(finite.mean()) if finite.size else math.nan
        out[f"{key}_std"] = float(finite.std()) if finite.size else math.nan
        out[f"{key}_ci95"] = bootstrap_ci(finite)
    out["falls"] = float(sum(e.metrics.get("falls", 0.0) for e in episodes))
    return out
