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


#: env id -> (metric function, the info keys it needs, headline metrics for tables)
METRICS = {
    "hopper_envs/VerticalHop-v0": (
        vertical_hop,
        ("target_height", "last_apex_height", "apex_event", "time", "hop_count"),
        ("apex_error_m", "apex_error_rel", "falls"),
    ),
}
