"""The named realism presets: ``"ideal"`` (the default: nothing changes) and
``"hardware"``, per robot.

The hardware levels are estimates, not measurements of the robots (the models' motors
are themselves design choices: ``assets/*/README.md``). How each was chosen:

* **DC motors** (tailed hopper, RABBIT): the stall torque at full command is each
  motor's modelled peak (its ``ctrlrange``), and the no-load speed about three times the
  largest joint speed the baselines use (the 99th percentile over three validation
  episodes of every task of the robot, ``docs/guides/realism.md``): at that speed a full
  command still gives two thirds of the peak. The 3D tail keeps its position servos, with
  stiffness and damping drawn +-10 % as MuJoCo Playground's joysticks draw kp.
* **motor strength** +-10 % per actuator and episode (Isaac Lab's and Playground's order).
* **action latency** 1-3 ms per episode: a 1 kHz bus and driver.
* **sensors**: the noise of a MEMS IMU's attitude estimate (0.3 deg) and gyroscope
  (0.02 rad/s), 12-14 bit joint encoders, and a state estimator's height and velocity
  (3 mm, 0.02 m/s); biases of a few times the noise drawn at reset, the IMU attitude's
  walking at 0.002 rad per sqrt(s); 0-2 ms of latency on every measured field.
"""

from __future__ import annotations

from hopper_envs.realism.config import DCMotor, Delay, Noise, Realism, Sensor

#: one latency for every measured field: 0-2 ms, drawn per episode
_SENSOR_DELAY = Delay(0.0, 0.002)

#: the sensor classes' hardware levels
HARDWARE_SENSORS = {
    "imu_attitude": Sensor(Noise.gaussian(0.005), bias=0.01, bias_walk=0.002,
                           delay=_SENSOR_DELAY),
    "imu_rate": Sensor(Noise.gaussian(0.02), bias=0.005, delay=_SENSOR_DELAY),
    "encoder": Sensor(Noise.gaussian(0.0005), bias=0.001, delay=_SENSOR_DELAY),
    "encoder_rate": Sensor(Noise.gaussian(0.02), delay=_SENSOR_DELAY),
    "position_estimate": Sensor(Noise.gaussian(0.003), bias=0.002, delay=_SENSOR_DELAY),
    "velocity_estimate": Sensor(Noise.gaussian(0.02), bias=0.01, delay=_SENSOR_DELAY),
    "contact": Sensor(delay=_SENSOR_DELAY),
}

#: each robot's DC motors (actuator -> motor): no-load speeds from the baselines' speeds
HARDWARE_MOTORS = {
    # baselines' 99th-percentile speeds: hip 25 rad/s (the flip), tail 16 rad/s, slide 4 m/s
    "tailed_hopper": {"hip": DCMotor(velocity_limit=75.0),
                      "tail": DCMotor(velocity_limit=50.0),
                      "tail_slide": DCMotor(velocity_limit=12.0)},
    # the walking gaits' 99th-percentile joint speeds: 3.2 rad/s
    "rabbit": {name: DCMotor(velocity_limit=10.0)
               for name in ("hip1", "knee1", "hip2", "knee2")},
    "tail3d": {},  # position servos
}

_SERVO_GAINS = {"tail3d": ((0.9, 1.1), (0.9, 1.1))}


def hardware(robot: str) -> Realism:
    """The ``"hardware"`` preset of ``robot`` (``"tailed_hopper"``, ``"tail3d"`` or
    ``"rabbit"``; see the module docstring)."""
    if robot not in HARDWARE_MOTORS:
        raise ValueError(f"robot={robot!r}: no hardware preset; robots: "
                         f"{sorted(HARDWARE_MOTORS)}")
    stiffness, damping = _SERVO_GAINS.get(robot, ((1.0, 1.0), (1.0, 1.0)))
    return Realism(motors=HARDWARE_MOTORS[robot], motor_strength=(0.9, 1.1),
                   stiffness_scale=stiffness, damping_scale=damping,
                   action_delay=Delay(0.001, 0.003), sensors=HARDWARE_SENSORS)


def presets(robot: str) -> dict[str, Realism]:
    """The named presets of ``robot``: ``"ideal"`` and ``"hardware"``."""
    return {"ideal": Realism(), "hardware": hardware(robot)}
