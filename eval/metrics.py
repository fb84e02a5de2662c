"""Task metrics computed from an episode's per-step info records, one function per env."""

from __future__ import annotations

import math

import numpy as np

SETTLE_TIME = 2.0  # s, VerticalHop: apexes before this are the pump-up transient
APEX_SUCCESS_FRACTION = 0.10  # VerticalHop success: mean |apex - command| <= 10 % of command


def vertical_hop(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``apex_error_m``: mean |apex - command| over the apexes after ``SETTLE_TIME``; an
    episode with no apex after it (the robot stopped hopping) scores an apex of 0, i.e. an
    error equal to the command. ``apex_error_rel``: the same divided by the command;
    ``falls``: 1 if the episode ended early (terminated); ``success``: no early end and
    ``apex_error_rel <= 10 %``."""
    command = steps[0]["target_height"] if steps else math.nan
    apexes = [s["last_apex_height"] for s in steps
              if s["apex_event"] and s["time"] > SETTLE_TIME] or [0.0]
    error = float(np.mean(np.abs(np.asarray(apexes) - command)))
    falls = 0.0 if truncated_or_full else 1.0
    relative = error / command
    success = float(falls == 0.0 and relative <= APEX_SUCCESS_FRACTION)
    return {"apex_error_m": error, "apex_error_rel": relative, "falls": falls,
            "hops": float(steps[-1]["hop_count"]) if steps else 0.0, "success": success}


SPEED_SUCCESS = 0.1  # m/s, ForwardHop success: speed error at most this, and no fall


def forward_hop(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``speed_error_mps``: |mean forward speed over the second half of the episode -
    command| (the torso's displacement over that half divided by its duration);
    ``pitch_rms_rad``: RMS body pitch over the episode; ``falls``: 1 if it ended early;
    ``success``: no fall and ``speed_error_mps <= 0.1``."""
    command = steps[0]["target_speed"]
    half = len(steps) // 2
    first, last = steps[half], steps[-1]
    duration = last["time"] - first["time"]
    speed = (last["x_position"] - first["x_position"]) / duration if duration > 0 else 0.0
    error = abs(speed - command)
    pitch = float(np.sqrt(np.mean(np.square([s["body_pitch"] for s in steps]))))
    falls = 0.0 if truncated_or_full else 1.0
    return {"speed_error_mps": float(error), "mean_speed_mps": float(speed),
            "pitch_rms_rad": pitch, "falls": falls,
            "hops": float(steps[-1]["hop_count"]),
            "success": float(falls == 0.0 and error <= SPEED_SUCCESS)}


def front_flip(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``success`` (the env's predicate: a single flight turning >= 2 pi - 0.35 rad, an
    upright landing, three hops with no fall, all before the episode ends);
    ``flip_angle_rad``: the largest rotation within one flight; ``landed_rate``: 1 if a flip
    flight ended in an upright landing; ``peak_pitch_rate``: largest |pitch rate|, rad/s;
    ``falls``: 1 if the robot fell (at any time, also after a success)."""
    last = steps[-1]
    return {"flip_angle_rad": float(last["max_flip_angle"]),
            "landed_rate": float(last["landing_state"] == "upright"),
            "peak_pitch_rate": float(last["peak_pitch_rate"]),
            "hops_after_landing": float(last["hops_after_landing"]),
            "falls": float(last["fallen"]),
            "success": float(any(s["success"] for s in steps))}


SPEED_TOLERANCE_REL = 0.10  # BipedWalkHZD: the baseline's target, speed within 10 %


def biped_walk(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``distance_m``: hip displacement over the episode; ``speed_mps``: that divided by
    the episode's duration; ``speed_error_rel``: |speed - command| / command;
    ``cost_of_transport``: the joints' absolute mechanical work, sum |tau q_dot| dt, over
    m g distance (nan when the robot did not advance); ``falls``: 1 if the episode ended
    early (a fall, a stall, i.e. no step for the env's ``stall_time``, or a physics fault);
    ``success``: no early end, i.e. walking through the whole episode."""
    command = steps[0]["target_speed"]
    times = np.array([s["time"] for s in steps])
    dts = np.diff(np.concatenate([[times[0] - (times[1] - times[0]) if len(times) > 1
                                   else 0.0], times]))
    distance = steps[-1]["x_position"] - steps[0]["x_position"]
    duration = times[-1] - times[0]
    speed = distance / duration if duration > 0 else 0.0
    work = float(np.sum(np.array([s["joint_power"] for s in steps]) * dts))
    weight = steps[0]["total_mass"] * 9.81
    cot = work / (weight * distance) if distance > 0.05 else math.nan
    falls = 0.0 if truncated_or_full else 1.0
    return {"distance_m": float(distance), "speed_mps": float(speed),
            "speed_error_rel": float(abs(speed - command) / command),
            "cost_of_transport": float(cot), "falls": falls,
            "steps": float(steps[-1]["step_count"]), "success": float(falls == 0.0)}


_BIPED = (biped_walk,
          ("target_speed", "x_position", "time", "joint_power", "total_mass", "step_count",
           "torso_pitch", "forward_speed", "phase", "stance_leg", "push_force"),
          ("speed_mps", "speed_error_rel", "distance_m", "cost_of_transport", "falls"))

ATTITUDE_SUCCESS_DEG = 5.0  # deg, TailReorient3D success: error at the end of the flight


def tail_reorient_3d(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``attitude_error_deg``: geodesic attitude error at the end of the flight (the last
    step); ``time_to_5deg_s``: the first time the error is at most 5 degrees (NaN if never,
    so that the table's mean covers the episodes that get there); ``twist_error_deg``: the
    final error's component about the tail axis z_b; ``falls``: 1 if the episode ended
    early (a physics fault); ``success``: no early end and the final error <= 5 degrees."""
    final = math.degrees(steps[-1]["attitude_error"])
    reached = [s["time"] for s in steps if math.degrees(s["attitude_error"])
               <= ATTITUDE_SUCCESS_DEG]
    falls = 0.0 if truncated_or_full else 1.0
    return {"attitude_error_deg": final,
            "time_to_5deg_s": reached[0] if reached else math.nan,
            "twist_error_deg": abs(math.degrees(steps[-1]["twist_error"])),
            "target_angle_deg": math.degrees(steps[0]["target_angle"]),
            "falls": falls,
            "success": float(falls == 0.0 and final <= ATTITUDE_SUCCESS_DEG)}


#: env id -> (metric function, the info keys it needs, headline metrics for tables)
METRICS = {
    "hopper_envs/VerticalHop-v0": (
        vertical_hop,
        ("target_height", "last_apex_height", "apex_event", "time", "hop_count"),
        ("apex_error_m", "apex_error_rel", "falls"),
    ),
    "hopper_envs/ForwardHop-v0": (
        forward_hop,
        ("target_speed", "x_position", "time", "body_pitch", "hop_count", "forward_speed"),
        ("speed_error_mps", "pitch_rms_rad", "falls"),
    ),
    "hopper_envs/FrontFlip-v0": (
        front_flip,
        ("max_flip_angle", "landing_state", "peak_pitch_rate", "hops_after_landing",
         "fallen", "success", "time", "body_pitch", "flip_angle", "phase", "apex_event",
         "last_apex_height", "tail_retraction", "x_position"),
        ("flip_angle_rad", "landed_rate", "peak_pitch_rate", "falls"),
    ),
    "hopper_envs/BipedWalkHZD-v0": _BIPED,
    "hopper_envs/BipedWalkHZDPerturbed-v0": _BIPED,
    "hopper_envs/TailReorient3D-v0": (
        tail_reorient_3d,
        ("attitude_error", "twist_error", "target_angle", "time", "tail_pitch", "tail_yaw",
         "tail_ext"),
        ("attitude_error_deg", "time_to_5deg_s", "falls"),
    ),
}
