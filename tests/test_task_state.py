"""The task protocol (``hopper_envs/envs/task.py``): one ``TaskState`` dataclass per task,
moved whole by snapshots and vector envs, and the hooks a task implements, abstract where
the env cannot do without them and documented in the protocol's table."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs
from hopper_envs.envs import task as task_module
from hopper_envs.envs.task import Task, TaskState
from hopper_envs.envs.batch_state import stack
from hopper_envs.envs.tailed_hopper import DEFAULT_XML, TailedHopperEnv


def _leaves(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)
    elif isinstance(value, tuple) and hasattr(value, "_fields"):
        for v in value:
            yield from _leaves(v)
    elif dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            yield from _leaves(getattr(value, f.name))
    else:
        yield value


@pytest.mark.parametrize("env_id", hopper_envs.ENV_IDS)
def test_the_episode_state_is_one_dataclass_that_snapshots_and_stacks_whole(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    env.reset(seed=3)
    for _ in range(5):
        env.step(env.action_space.sample())
    state = u.task_state
    assert isinstance(state, TaskState) and dataclasses.is_dataclass(state)
    assert u.command is state.command
    snapshot = u.snapshot()
    assert type(snapshot["task"]) is type(state) and snapshot["task"] is not state
    # a vector env stacks it field by field: every leaf becomes one row per sub-env
    stacked = stack([u.batch_state(), u.batch_state()])
    assert type(stacked) is type(state)
    assert all(np.shape(leaf)[:1] == (2,) for leaf in _leaves(stacked))
    env.close()


def test_a_task_without_a_required_hook_is_refused():
    # the tailed hopper's shared base leaves the observation, reward, termination and info
    # to its tasks
    with pytest.raises(TypeError, match="is_terminated, observe, reward_terms, task_info"):
        TailedHopperEnv(command_range=None, xml_file=DEFAULT_XML, frame_skip=8,
                        reset_noise_scale=0.0)
    assert Task.__abstractmethods__ == {
        "setup_task", "init_task", "update_task", "observe", "reward_terms",
        "is_terminated", "task_info", "sample_command", "command_from_options"}


def test_the_protocol_table_names_every_hook():
    doc = task_module.__doc__
    optional = ("start_state", "randomize_dynamics", "apply_reset_noise", "snapshot_extra",
                "after_restore", "batch_view", "after_batch_rows")
    for hook in (*Task.__abstractmethods__, *optional):
        assert f"``{hook}(" in doc, hook
