"""The control step's shared pieces (``hopper_envs.envs.step``): one action check, one
divergence check and one finish for the single env's floats and the vector env's arrays,
with the same answers on both."""

import math

import mujoco
import numpy as np
import pytest

from hopper_envs.envs.step import (BAD_STATE, bad_state_warnings, clip_action, diverged,
                                   divergence_message, finish_step, reward_keys, step_info)


# -- the action check ----------------------------------------------------------------------
def test_one_env_action_is_clipped_to_a_tuple_of_floats():
    for action in (np.array([-3.0, 0.25, 2.0]), np.array([-3.0, 0.25, 2.0], np.float32),
                   [-3, 0.25, 2]):
        clipped = clip_action(action, (3,))
        assert clipped == (-1.0, 0.25, 1.0)
        assert type(clipped) is tuple and all(type(v) is float for v in clipped)


def test_vector_actions_are_clipped_to_a_float64_array_row_by_row_as_one_env():
    rows = np.random.default_rng(0).uniform(-2.0, 2.0, size=(5, 3))
    for actions in (rows, rows.astype(np.float32), rows.tolist()):
        clipped = clip_action(actions, (5, 3))
        assert type(clipped) is np.ndarray and clipped.dtype == np.float64
        assert clipped.shape == (5, 3) and np.abs(clipped).max() <= 1.0
        for row, one in zip(clipped, np.asarray(actions, dtype=np.float64)):
            assert tuple(row.tolist()) == clip_action(one, (3,))
    # a clipped action is its own clip (the looped vector env passes its rows on)
    assert clip_action(clip_action(rows, (5, 3))[2], (3,)) == clip_action(rows[2], (3,))


@pytest.mark.parametrize("action, match", [
    (np.zeros(4), r"action has shape \(4,\), expected \(3,\)"),
    (np.zeros((1, 3)), r"action has shape \(1, 3\), expected \(3,\)"),
    (0.5, r"action has shape \(\), expected \(3,\)"),
    (["a", "b", "c"], "action must be numeric with shape"),
    ({"x": 1.0}, "action must be numeric with shape"),
    (np.array([0.0, np.nan, 0.0]), "action must be finite"),
    ([0.0, 0.0, -np.inf], "action must be finite"),
])
def test_a_bad_one_env_action_raises_value_error(action, match):
    with pytest.raises(ValueError, match=match):
        clip_action(action, (3,))


@pytest.mark.parametrize("actions, error, match", [
    (0.5, TypeError, r"actions must be an array of shape \(2, 3\), one row per sub-env"),
    (np.float32(0.5), TypeError, "got the scalar"),
    (np.zeros((3, 3)), ValueError, r"actions have shape \(3, 3\), expected \(2, 3\)"),
    (np.zeros(3), ValueError, r"actions have shape \(3,\), expected \(2, 3\)"),
    ([["a"] * 3] * 2, ValueError, "actions must be numeric with shape"),
    (np.array([[0.0, 0.0, 0.0], [0.0, np.inf, np.nan]]), ValueError,
     r"actions must be finite; sub-envs \[1\] are not"),
])
def test_bad_vector_actions_raise_sync_vector_envs_types(actions, error, match):
    with pytest.raises(error, match=match):
        clip_action(actions, (2, 3))


# -- the divergence check ------------------------------------------------------------------
DT, MIN_ADVANCE = 0.001, 7.5 * 0.001  # frame_skip 8
#: (time after, time before, warnings before, warnings after, diverged)
CASES = [
    (0.108, 0.1, 0, 0, False),  # advanced by frame_skip steps
    (0.0, 0.1, 0, 0, True),  # reset mid-episode: the clock went back
    (0.105, 0.1, 0, 0, True),  # did not advance enough
    (0.008, 0.0, 0, 0, False),  # the first step, no warning
    (0.008, 0.0, 2, 3, True),  # the first step: MuJoCo reset in it, the clock cannot tell
    (0.108, 0.1, 2, 3, False),  # later, only the clock counts (the counts are not read)
    (math.nan, 0.1, 0, 0, True),  # a clock that is not a number did not advance
]


@pytest.mark.parametrize("time, before, warned_before, warned, expected", CASES)
def test_divergence_on_floats(time, before, warned_before, warned, expected):
    assert diverged(time, before, MIN_ADVANCE, warned_before, warned) is expected


def test_divergence_on_arrays_answers_as_on_floats_row_by_row():
    time, before, warned_before, warned, expected = (np.array(c) for c in zip(*CASES))
    late = diverged(time, before, MIN_ADVANCE, warned_before, warned)
    assert late.dtype == bool and late.tolist() == expected.tolist()
    floats = [diverged(*row[:2], MIN_ADVANCE, *row[2:4]) for row in CASES]
    assert late.tolist() == floats
    # the counts unread (no sub-env in its first step): the defaults, equal
    assert diverged(time[:3], before[:3], MIN_ADVANCE).tolist() == expected[:3].tolist()


def test_bad_state_warnings_of_one_simulation_and_of_a_batch_agree():
    numbers = np.zeros((3, mujoco.mjtWarning.mjNWARNING.value), dtype=np.int32)
    numbers[1, BAD_STATE[0]] = 2
    numbers[1, BAD_STATE[2]] = 1
    numbers[2, int(mujoco.mjtWarning.mjWARN_CONTACTFULL)] = 5  # not a bad state
    batch = bad_state_warnings(numbers.T)
    assert batch.tolist() == [0, 3, 0]
    assert [int(bad_state_warnings(row)) for row in numbers] == batch.tolist()
    assert "mjWARN_BADQACC" in divergence_message(numbers[1])


# -- the finish ----------------------------------------------------------------------------
class _Task:
    """Hooks that record their calls, on floats or (num_envs,) arrays."""

    def __init__(self, value, ended):
        self.value, self.ended, self.calls = value, ended, []

    def observe(self):
        self.calls.append("observe")
        return np.array([self.value])

    def reward_terms(self, action, healthy):
        self.calls.append("reward_terms")
        return {"alive": 1.0 * healthy, "ctrl": -0.5 * action}

    def is_terminated(self):
        self.calls.append("is_terminated")
        return self.ended

    def task_info(self):
        self.calls.append("task_info")
        return {"height": self.value}


KEYS = reward_keys(["alive", "ctrl"])


def test_finish_on_floats():
    task = _Task(0.3, False)
    obs, reward, terminated, info = finish_step(task, 0.4, True, None, KEYS)
    assert task.calls == ["observe", "reward_terms", "is_terminated", "task_info"]
    assert obs.tolist() == [0.3] and reward == 1.0 - 0.2 and terminated is False
    assert list(info.items()) == [("height", 0.3), ("reward_alive", 1.0),
                                  ("reward_ctrl", -0.2), ("physics_error", None)]
    assert reward == sum(v for k, v in info.items() if k.startswith("reward_"))


def test_a_faulted_step_on_floats_terminates_without_observing():
    task = _Task(0.3, False)
    obs, reward, terminated, info = finish_step(task, 0.4, False, "diverged", KEYS, False)
    assert obs is None and "observe" not in task.calls
    assert terminated is True and reward == -0.2
    assert info["reward_alive"] == 0.0 and info["physics_error"] == "diverged"


def test_finish_on_arrays_agrees_with_floats_row_by_row():
    value = np.array([0.1, 0.2, 0.3])
    ended, healthy = np.array([False, True, False]), np.array([True, True, False])
    action = np.array([0.4, -1.0, 0.6])
    errors = np.array([None, None, "diverged"], dtype=object)
    obs, reward, terminated, info = finish_step(_Task(value, ended), action, healthy,
                                                errors, KEYS)
    assert terminated.tolist() == [False, True, True]
    for i in range(3):
        one = finish_step(_Task(float(value[i]), bool(ended[i])), float(action[i]),
                          bool(healthy[i]), errors[i], KEYS)
        assert obs[0, i] == one[0][0] and reward[i] == one[1]
        assert terminated[i] == one[2]
        assert {k: v[i] for k, v in info.items()} == one[3]


def test_finish_reports_the_terms_as_rows_gives_them():
    stepping = np.array([True, False])

    def rows(terms):
        return {k: np.where(stepping, v, 0.0) for k, v in terms.items()}

    _, reward, _, info = finish_step(_Task(np.zeros(2), False), np.array([0.4, 0.4]),
                                     np.array([True, True]), None, KEYS, True, rows)
    assert reward.tolist() == [0.8, 0.0]
    assert info["reward_alive"].tolist() == [1.0, 0.0]


def test_a_reset_info_has_the_step_keys_in_order():
    info = step_info({"height": 0.1}, KEYS, (0.0,) * len(KEYS), None)
    assert list(info) == ["height", "reward_alive", "reward_ctrl", "physics_error"]
    assert info["reward_ctrl"] == 0.0 and info["physics_error"] is None
