"""The looped path of a native vector env: each sub-env's own single env runs its task
logic (a task without a batch view, or ``looped=True``), its physics stepped in the batch
between the single env's ``begin_step`` and ``end_step``."""

from __future__ import annotations

from typing import Any

import mujoco.batch
import numpy as np

#: the inputs a looped sub-env's single env sets before the physics (controls, pushes)
INPUT_FIELDS = ("ctrl", "qfrc_applied", "xfrc_applied")


def info_column(values: list) -> np.ndarray:
    """One info key's values by sub-env as the array ``VectorEnv._add_info`` builds:
    numbers as a number array, arrays stacked, anything else (strings, None) in an object
    array (never a fixed-width string array, which would cut a longer string)."""
    first = values[0]
    if isinstance(first, (int, float, np.number, np.ndarray)):
        return np.array(values)
    column = np.empty(len(values), dtype=object)
    for i, value in enumerate(values):
        column[i] = value
    return column


def nested_info(infos: list[dict]) -> dict[str, Any]:
    """The sub-envs' dicts of one info key (``info["realism"]``) as ``VectorEnv._add_info``
    nests a dict: each entry a column, with its ``_<entry>`` mask of the sub-envs that
    have it (a sub-env not reset yet has none: its entry is 0)."""
    out: dict[str, Any] = {}
    for key in dict.fromkeys(k for info in infos for k in info):
        mask = np.array([key in info for info in infos])
        fill = next(info[key] for info in infos if key in info)
        out[key] = info_column([info.get(key, 0 * fill) for info in infos])
        out["_" + key] = mask
    return out


class LoopedSteps:
    """``BatchedVectorEnv``'s step when looped, and the stacking of its sub-envs' infos."""

    def _step_looped(self, actions: np.ndarray):
        """One step with each sub-env's task logic run by its own single env: the single
        env's ``begin_step`` (its action check and controls; ``actions`` are clipped
        already, which leaves them as they are), one batch call, then a copy of the
        simulation back into the single env and its ``end_step``."""
        n, bound = self.num_envs, self._bound
        resetting = self._autoreset & self._active
        stepping = np.flatnonzero(~self._autoreset & self._active)
        begun = {}
        for i in stepping:
            env = self.envs[i]
            begun[i] = env.begin_step(actions[i])
            for name in INPUT_FIELDS:
                bound[name][i] = getattr(env.data, name)
        failed: dict[int, str] = {}
        if len(stepping):
            try:
                self.batch.step(stepping if len(stepping) < n else None,
                                nstep=self.frame_skip)
            except mujoco.batch.SimulationError as exc:
                failed = {int(i): f"MuJoCo error: {self.batch.error(int(i))}" for i in exc.ids}
        obs = self._obs.copy()
        reward = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        for i in stepping:
            env = self.envs[i]
            self.batch.get_data(int(i), env.data)
            obs[i], reward[i], terminated[i], _, self._infos[i] = env.end_step(*begun[i])
            if i in failed:
                terminated[i] = True
                self._infos[i] = {**self._infos[i], "physics_error": failed[i]}
        if resetting.any():
            for i, (first, info) in self._reset_ids(np.flatnonzero(resetting),
                                                    [None] * n, None).items():
                obs[i], self._infos[i] = first, info
        mask = np.zeros(n, dtype=bool)
        mask[stepping] = True
        terminated, truncated = self._end_flags(terminated, mask)
        self._obs = obs
        return obs.copy(), reward, terminated, truncated, self._stack_infos(self._infos)

    def _stack_infos(self, infos: list[dict | None]) -> dict[str, Any]:
        """The sub-envs' info dicts as one dict of arrays, each with its ``_key`` mask (a
        sub-env not reset yet has no info: its mask is False and its entry a copy of
        another's)."""
        present = [i for i, info in enumerate(infos) if info]
        if not present:
            return {}
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[present] = True
        fill = infos[present[0]]
        rows = [info if info else fill for info in infos]
        out: dict[str, Any] = {}
        for key in fill:
            values = [info[key] for info in rows]
            out[key] = nested_info(values) if isinstance(values[0], dict) \
                else info_column(values)
            out[f"_{key}"] = mask
        return out
