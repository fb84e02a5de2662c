"""Realism for sim-to-real: actuator models, latency, sensor noise and bias
(``docs/guides/realism.md``).

Every env takes ``realism=``: ``"ideal"`` (the default: today's physics, bit for bit),
``"hardware"`` (the robot's estimated hardware levels, ``presets``), a ``Realism``, or a
mapping of its fields, e.g. ``{"preset": "hardware", "noise_level": 2.0}``.
"""

from hopper_envs.realism.config import (SENSOR_CLASSES, DCMotor, Delay, Noise, Realism,
                                        RealismError, Sensor, parse_realism)
from hopper_envs.realism.presets import hardware, presets

__all__ = ["SENSOR_CLASSES", "DCMotor", "Delay", "Noise", "Realism", "RealismError",
           "Sensor", "hardware", "parse_realism", "presets"]
