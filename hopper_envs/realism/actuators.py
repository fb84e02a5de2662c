"""The action side of realism: DC motors, motor strength, servo gains and action latency,
all MuJoCo's own (``<dcmotor>``, actuator ``delay`` with ``nsample``), set on the model.

``ActuatorModel`` edits the model's spec once at load (a DC motor replaces an ideal
torque motor; every actuator gets the history that the longest delay needs) and then
draws, per episode, the factors and the latency that it writes to the model
(``apply``), always from the nominal values (never compounding). A native vector env
holds one model per sub-env for it, as for domain randomisation.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hopper_envs.realism.config import Realism, RealismError

_MOTOR, _DCMOTOR, _SERVO = "motor", "dcmotor", "servo"


def actuator_kind(model: mujoco.MjModel, i: int) -> str:
    """``"motor"`` (ideal torque), ``"dcmotor"`` or ``"servo"`` (a position servo: fixed
    gain and affine bias ``-kp q - kv qdot``); ``RealismError`` for any other actuator."""
    gain, bias = model.actuator_gaintype[i], model.actuator_biastype[i]
    if gain == mujoco.mjtGain.mjGAIN_DCMOTOR:
        return _DCMOTOR
    if gain == mujoco.mjtGain.mjGAIN_FIXED and bias == mujoco.mjtBias.mjBIAS_NONE:
        return _MOTOR
    if gain == mujoco.mjtGain.mjGAIN_FIXED and bias == mujoco.mjtBias.mjBIAS_AFFINE:
        return _SERVO
    raise RealismError(f"actuator {model.actuator(i).name!r}: realism models torque motors "
                       "and position servos only")


class ActuatorModel:
    """The actuators of one env under ``realism`` (see the module docstring).

    Args:
        realism: the env's ``Realism``.
    """

    def __init__(self, realism: Realism):
        self.realism = realism
        self.model: mujoco.MjModel | None = None

    # -- at load -----------------------------------------------------------------------
    def edit_spec(self, spec: mujoco.MjSpec, full: mujoco.MjModel) -> None:
        """Edit the spec before it compiles: ``full`` is the model as authored (its
        ``ctrlrange`` is each motor's peak, before any task limit)."""
        names = [full.actuator(i).name for i in range(full.nu)]
        unknown = sorted(set(self.realism.motors) - set(names))
        if unknown:
            raise RealismError(f"realism.motors: unknown actuator(s) {unknown}; the model's: "
                               f"{names}")
        present = {actuator.name for actuator in spec.actuators}
        for name, motor in self.realism.motors.items():
            if name not in present:
                continue  # its joint is locked in this task (the preset names the robot's)
            i = full.actuator(name).id
            if actuator_kind(full, i) != _MOTOR:
                raise RealismError(f"realism.motors[{name!r}]: a DC motor replaces an ideal "
                                   "torque motor, and this actuator is a servo")
            peak = float(min(-full.actuator_ctrlrange[i, 0], full.actuator_ctrlrange[i, 1]))
            stall = peak if motor.saturation_effort is None else motor.saturation_effort
            # tau = K / R (u - K omega): the stall torque at u = peak, the no-load speed at it
            k = peak / motor.velocity_limit
            resistance = k * peak / stall
            actuator = spec.actuator(name)
            ctrlrange, gear = list(actuator.ctrlrange), list(actuator.gear)
            actuator.set_to_dcmotor(
                motorconst=[k, k], resistance=resistance,
                saturation=[motor.effort_limit or 0.0, 0.0, 0.0])
            actuator.ctrlrange, actuator.gear = ctrlrange, gear
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        max_delay = self.realism.action_delay.max_delay
        if max_delay > 0:
            samples = math.ceil(max_delay / spec.option.timestep) + 2
            for actuator in spec.actuators:
                actuator.nsample, actuator.delay = samples, 0.0

    # -- per episode -------------------------------------------------------------------
    def bind(self, model: mujoco.MjModel, episode_seconds: float | None = None) -> None:
        """Remember ``model``'s nominal actuator parameters (after the load's edits);
        ``episode_seconds``: the episode's length, s, which no delay may reach (None:
        unchecked)."""
        delay = self.realism.action_delay.max_delay
        if episode_seconds is not None and delay >= episode_seconds:
            raise RealismError(f"realism.action_delay.max_delay={delay} s reaches the "
                               f"episode's end ({episode_seconds} s)")
        self.model = model
        self.kinds = [actuator_kind(model, i) for i in range(model.nu)]
        self.names = [model.actuator(i).name for i in range(model.nu)]
        self._servos = [i for i, kind in enumerate(self.kinds) if kind == _SERVO]
        self._nominal = (model.actuator_gainprm.copy(), model.actuator_biasprm.copy(),
                         model.actuator_forcerange.copy())
        r = self.realism
        if (r.stiffness_scale != (1.0, 1.0) or r.damping_scale != (1.0, 1.0)) \
                and not self._servos:
            raise RealismError("realism.stiffness_scale and damping_scale act on position "
                               "servos, and this robot has none")

    @property
    def draws(self) -> bool:
        """Whether episodes draw (and so change the model)."""
        r = self.realism
        return (r.motor_strength != (1.0, 1.0) or r.stiffness_scale != (1.0, 1.0)
                or r.damping_scale != (1.0, 1.0) or r.action_delay.enabled)

    def draw(self, rng: np.random.Generator) -> dict[str, np.ndarray | float]:
        """An episode's draw, in this order: the strength of each actuator, the stiffness
        and damping factors of each servo, the action delay (s); a range of (1, 1) (a
        zero delay) draws nothing."""
        r, nu, ns = self.realism, len(self.kinds), len(self._servos)
        out: dict[str, np.ndarray | float] = {
            "strength": rng.uniform(*r.motor_strength, size=nu)
            if r.motor_strength != (1.0, 1.0) else np.ones(nu),
            "stiffness": rng.uniform(*r.stiffness_scale, size=ns)
            if r.stiffness_scale != (1.0, 1.0) else np.ones(ns),
            "damping": rng.uniform(*r.damping_scale, size=ns)
            if r.damping_scale != (1.0, 1.0) else np.ones(ns),
        }
        delay = r.action_delay
        out["delay"] = float(rng.uniform(delay.min_delay, delay.max_delay)) \
            if delay.max_delay > delay.min_delay else float(delay.min_delay)
        return out

    def draw_names(self) -> set[str]:
        """The names of the draws ``info`` reports (and reset options can fix)."""
        servos = [self.names[i] for i in self._servos]
        return ({f"strength_{n}" for n in self.names} | {f"stiffness_{n}" for n in servos}
                | {f"damping_{n}" for n in servos} | {"action_delay"})

    def check_fixed(self, fixed: dict[str, float], dt: float) -> None:
        """``RealismError`` for a fixed ``action_delay`` beyond ``max_delay`` (the model's
        delay history holds no more), compared in control steps of ``dt``."""
        longest = self.realism.action_delay.max_delay
        if "action_delay" in fixed \
                and round(fixed["action_delay"] / dt, 9) > round(longest / dt, 9):
            raise RealismError(f"reset options: realism['action_delay']="
                               f"{fixed['action_delay']} is beyond the longest delay this "
                               f"realism allows ({longest} s)")

    def fix(self, draw: dict, fixed: dict[str, float]) -> dict:
        """``draw`` with the values ``fixed`` names (``info``'s names) in place of its own
        (``check_fixed`` checked them)."""
        draw = {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in draw.items()}
        for j, name in enumerate(self.names):
            draw["strength"][j] = fixed.get(f"strength_{name}", draw["strength"][j])
        for j, i in enumerate(self._servos):
            draw["stiffness"][j] = fixed.get(f"stiffness_{self.names[i]}", draw["stiffness"][j])
            draw["damping"][j] = fixed.get(f"damping_{self.names[i]}", draw["damping"][j])
        if "action_delay" in fixed:
            draw["delay"] = float(fixed["action_delay"])
        return draw

    def apply(self, draw: dict[str, np.ndarray | float]) -> None:
        """Set the model to its nominal actuators x ``draw``."""
        m = self.model
        gain, bias, force = (a.copy() for a in self._nominal)
        for i, (kind, s) in enumerate(zip(self.kinds, draw["strength"])):
            if kind == _MOTOR:
                gain[i, 0] *= s
            elif kind == _DCMOTOR:
                gain[i, 0] /= s  # the resistance: torque ~ 1 / R
            else:
                gain[i, 0] *= s
                bias[i, 1:3] *= s
                force[i] *= s
        for j, i in enumerate(self._servos):
            gain[i, 0] *= draw["stiffness"][j]
            bias[i, 1] *= draw["stiffness"][j]
            bias[i, 2] *= draw["damping"][j]
        m.actuator_gainprm[:], m.actuator_biasprm[:], m.actuator_forcerange[:] = gain, bias, \
            force
        if m.nhistory:
            m.actuator_delay[:] = draw["delay"]

    def info(self, draw: dict[str, np.ndarray | float]) -> dict[str, float]:
        """The draw for ``info["realism"]``: ``strength_<actuator>``, ``stiffness_<servo>``,
        ``damping_<servo>`` (factors) and ``action_delay`` (s)."""
        out = {f"strength_{n}": float(s) for n, s in zip(self.names, draw["strength"])}
        for j, i in enumerate(self._servos):
            out[f"stiffness_{self.names[i]}"] = float(draw["stiffness"][j])
            out[f"damping_{self.names[i]}"] = float(draw["damping"][j])
        out["action_delay"] = float(draw["delay"])
        return out
