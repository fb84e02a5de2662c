"""The realism configuration, its sensors and its actuators on their own
(``hopper_envs.realism``): every bad argument is refused by name, the sensors' noise, bias
and latency do what they say, and the DC motor follows its torque-speed line."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from hopper_envs._assets import load_model
from hopper_envs.envs.base import ObservationLayout, ObsField
from hopper_envs.realism import (DCMotor, Delay, Noise, Realism, RealismError, Sensor,
                                 hardware, parse_realism, presets)
from hopper_envs.realism.actuators import ActuatorModel
from hopper_envs.realism.sensors import SensorModel

PRESETS = presets("tailed_hopper")


@pytest.mark.parametrize("value, named", [
    ("lab", "unknown preset"),
    ({"latency": 0.01}, "unknown field(s) ['latency']"),
    ({"action_delay": {"min_delay": -0.001}}, "min_delay must be a finite number >= 0"),
    ({"action_delay": {"min_delay": 0.003, "max_delay": 0.001}}, "min_delay 0.003 > max_delay"),
    ({"action_delay": {"max_delay": 0.01, "delay_hold_prob": 0.5}}, "delay_hold_prob must be 1"),
    ({"sensors": {"imu_rate": {"noise": {"std": -1.0}}}}, "noise std must be"),
    ({"sensors": {"imu_rate": {"bias": float("nan")}}}, "bias must be a finite number"),
    ({"sensors": {"imu_rate": {"delay": {"delay_hold_prob": 1.5}}}}, "delay_hold_prob must be"),
    ({"motor_strength": (1.1, 0.9)}, "motor_strength: low 1.1 > high 0.9"),
    ({"motor_strength": 1.0}, "motor_strength must be a pair"),
    ({"noise_level": -1}, "noise_level must be a finite number >= 0"),
    ({"motors": {"hip": {"velocity_limit": 0.0}}}, "velocity_limit must be > 0"),
    (3, "realism must be a preset name"),
])
def test_a_bad_realism_is_refused_by_name(value, named):
    with pytest.raises(RealismError) as info:
        parse_realism(value, PRESETS)
    assert named in str(info.value)
    assert isinstance(info.value, ValueError)


def test_presets_and_mappings():
    assert parse_realism(None, PRESETS) == Realism() and Realism().is_ideal
    assert parse_realism("ideal", PRESETS).is_ideal
    assert parse_realism("hardware", PRESETS) == hardware("tailed_hopper")
    assert not hardware("tailed_hopper").is_ideal
    louder = parse_realism({"preset": "hardware", "noise_level": 2.0}, PRESETS)
    assert louder == hardware("tailed_hopper").replace(noise_level=2.0)
    built = parse_realism({"action_delay": {"min_delay": 0.001, "max_delay": 0.002},
                           "sensors": {"encoder": {"noise": {"std": 0.1}}}}, PRESETS)
    assert built.action_delay == Delay(0.001, 0.002)
    assert built.sensors["encoder"] == Sensor(Noise.gaussian(0.1))
    with pytest.raises(ValueError, match="robot='dog'"):
        hardware("dog")


_LAYOUT = ObservationLayout(("angle", "rad"), ObsField("rates", "rad/s", ("a", "b")),
                            ("command", "m/s"))
_CLASSES = {"angle": "encoder", "rates": "imu_rate"}
_DT = 0.002


def _sensors(**sensors) -> SensorModel:
    return SensorModel(Realism(sensors=sensors), _LAYOUT, _CLASSES, _DT, episode_seconds=1.0)


def _run(model: SensorModel, trues: np.ndarray, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    state = model.reset(rng)
    return np.array([model.measure(state, t, rng, first=(k == 0))
                     for k, t in enumerate(trues)])


_TRUES = np.cumsum(np.ones((50, 4)), axis=0) * np.array([1.0, 2.0, 3.0, 4.0])


def test_a_delay_returns_the_value_of_so_many_steps_back():
    model = _sensors(encoder=Sensor(delay=Delay(0.006, 0.006)))  # 3 control steps
    measured = _run(model, _TRUES)
    np.testing.assert_array_equal(measured[3:, 0], _TRUES[:-3, 0])
    np.testing.assert_array_equal(measured[:3, 0], _TRUES[0, 0])  # the line starts full
    np.testing.assert_array_equal(measured[:, 1:], _TRUES[:, 1:])  # the others exact


def test_redrawn_delays_stay_in_their_range():
    model = _sensors(imu_rate=Sensor(delay=Delay(0.0, 0.004, delay_hold_prob=0.5)))
    measured = _run(model, _TRUES)
    lags = (_TRUES[:, 1][:, None] == measured[:, 1][None, :]).argmax(axis=0)
    steps_back = np.arange(len(_TRUES)) - lags
    assert set(steps_back[5:]) <= {0, 1, 2} and len(set(steps_back[5:])) > 1


def test_bias_is_drawn_once_and_noise_every_step():
    model = _sensors(encoder=Sensor(bias=0.5), imu_rate=Sensor(Noise.gaussian(0.1)))
    error = _run(model, _TRUES) - _TRUES
    assert np.ptp(error[:, 0]) < 1e-12 and 0 < abs(error[0, 0]) <= 0.5
    assert 0.07 < error[:, 1:3].std() < 0.13
    np.testing.assert_array_equal(error[:, 3], 0.0)  # the command is exact


def test_noise_level_scales_and_a_walk_wanders():
    quiet = _sensors(imu_rate=Sensor(Noise.gaussian(0.1)))
    loud = SensorModel(Realism(sensors={"imu_rate": Sensor(Noise.gaussian(0.1))},
                               noise_level=3.0), _LAYOUT, _CLASSES, _DT)
    ratio = (_run(loud, _TRUES) - _TRUES)[:, 1].std() / (_run(quiet, _TRUES) - _TRUES)[:, 1].std()
    assert ratio == pytest.approx(3.0)
    walk = _sensors(encoder=Sensor(bias_walk=1.0))
    drift = (_run(walk, _TRUES) - _TRUES)[:, 0]
    assert drift[0] == 0.0 and np.ptp(drift) > 0


def test_the_same_generator_state_gives_the_same_measurements():
    model = _sensors(encoder=Sensor(Noise.uniform(-0.1, 0.2), bias=0.1),
                     imu_rate=Sensor(Noise.gaussian(0.1, operation="scale"),
                                     delay=Delay(0.0, 0.004, 0.7)))
    np.testing.assert_array_equal(_run(model, _TRUES, 3), _run(model, _TRUES, 3))
    assert not np.array_equal(_run(model, _TRUES, 3), _run(model, _TRUES, 4))


def test_sensor_keys_and_delays_are_checked():
    with pytest.raises(RealismError, match="unknown key"):
        _sensors(gyro=Sensor(bias=0.1))
    with pytest.raises(RealismError, match="reaches the episode's end"):
        _sensors(encoder=Sensor(delay=Delay(0.0, 1.0)))


def _hopper(realism: Realism) -> tuple[mujoco.MjModel, ActuatorModel]:
    actuators = ActuatorModel(realism)
    model = load_model("tailed_hopper/scene.xml", edit=actuators.edit_spec)
    actuators.bind(model)
    return model, actuators


def test_the_dc_motor_follows_its_torque_speed_line():
    model, _ = _hopper(Realism(motors={"tail": DCMotor(velocity_limit=50.0)}))
    data = mujoco.MjData(model)
    tail, dof = model.actuator("tail").id, model.joint("tail").dofadr[0]
    for speed in (0.0, 10.0, 25.0, -20.0):
        data.ctrl[tail] = 10.0  # full command
        data.qvel[:] = 0.0
        data.qvel[dof] = speed
        mujoco.mj_forward(model, data)
        assert data.actuator_force[tail] == pytest.approx(10.0 * (1 - speed / 50.0))


def test_strength_and_delay_are_written_to_the_model():
    model, actuators = _hopper(Realism(motor_strength=(0.5, 0.5),
                                       action_delay=Delay(0.001, 0.001)))
    actuators.apply(actuators.draw(np.random.default_rng(0)))
    data = mujoco.MjData(model)
    tail = model.actuator("tail").id
    forces = []
    for _ in range(8):
        data.ctrl[tail] = 4.0
        mujoco.mj_step(model, data)
        forces.append(data.actuator_force[tail])
    # 1 ms = 4 physics steps of 0.25 ms: nothing, then half the command
    assert forces[:4] == [0.0] * 4 and forces[-1] == pytest.approx(2.0)
    with pytest.raises(RealismError, match="unknown actuator"):
        _hopper(Realism(motors={"knee": DCMotor(velocity_limit=1.0)}))
