"""Plots (PNG) of evaluated episodes, one function per env."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hopper_envs.physics.rabbit import swap_legs
from hopper_envs.rollout import run_episode


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(plt, fig, path: Path) -> Path:
    """Lay out, write (PNG, 110 dpi) and close ``fig``; return ``path``."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def vertical_hop(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Apex height per hop against the command; spring phase portrait with the predicted
    limit cycle (the document's fig. 13)."""
    from hopper_envs.baselines.energy_pumping import EnergyPumpingController

    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []

    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4), squeeze=False,
                             sharey=True)
    for ax, (name, episodes) in zip(axes[0], results.items()):
        cmap = plt.get_cmap("viridis")
        for i, ep in enumerate(episodes):
            color = cmap(i / max(1, len(episodes) - 1))
            times = [s["time"] for s in ep.steps if s["apex_event"]]
            apexes = [s["last_apex_height"] for s in ep.steps if s["apex_event"]]
            command = ep.steps[0]["target_height"]
            ax.plot(times, apexes, ".-", color=color, lw=0.8, ms=3)
            ax.axhline(command, color=color, lw=0.6, ls="--")
        ax.axvline(2.0, color="k", lw=0.6, ls=":")
        ax.set(title=f"{name}: apex per hop (dashed: command)", xlabel="time (s)",
               ylabel="apex above standing (m)")
    written.append(save(plt, fig, out_dir / "apex_per_hop.png"))

    u = env.unwrapped
    controller = EnergyPumpingController(u)
    idx = u.observation_index
    fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 4.6), squeeze=False)
    for ax, (name, episodes) in zip(axes[0], results.items()):
        for ep in (episodes[0], episodes[len(episodes) // 2], episodes[-1]):
            obs = np.array(ep.observations)
            stance = obs[:, idx["foot_contact"]] > 0.5
            t = np.array([s["time"] for s in ep.steps])
            late = stance & (t > 2.0)
            x1 = obs[:, idx["leg_deflection"]] + controller.static_compression
            x2 = obs[:, idx["leg_rate"]] / controller.omega
            line, = ax.plot(x1[late], x2[late], ".", ms=1.5, alpha=0.6)
            radius = controller.feedforward_cycle(ep.steps[0]["target_height"],
                                                  u.hops.standing_height)
            phi = np.linspace(0, 2 * math.pi, 200)
            ax.plot(radius * np.cos(phi), radius * np.sin(phi), color=line.get_color(), lw=1,
                    label=f"command {ep.steps[0]['target_height']:.3f} m")
        ax.axvline(controller.static_compression, color="k", lw=0.6, ls=":",
                   label="natural length")
        ax.set_aspect("equal")
        ax.set(title=f"{name}: stance phase portrait", xlabel="x1 = l - l0 + mg/k (m)",
               ylabel="x2 = l_dot / omega (m)")
        ax.legend(fontsize=7, loc="upper right")
    written.append(save(plt, fig, out_dir / "phase_portrait.png"))
    return written


def forward_hop(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Forward speed (0.5 s moving average) against the command, body pitch over time,
    and a filmstrip of the first policy's mid-range episode."""
    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    window = max(1, int(round(0.5 / env.unwrapped.dt)))
    fig, axes = plt.subplots(2, len(results), figsize=(5.5 * len(results), 6.5),
                             squeeze=False, sharex=True)
    cmap = plt.get_cmap("viridis")
    for col, (name, episodes) in enumerate(results.items()):
        for i, ep in enumerate(episodes):
            color = cmap(i / max(1, len(episodes) - 1))
            t = np.array([s["time"] for s in ep.steps])
            v = np.array([s["forward_speed"] for s in ep.steps])
            smooth = np.convolve(v, np.ones(window) / window, mode="valid")
            axes[0, col].plot(t[window - 1:], smooth, color=color, lw=0.8)
            axes[0, col].axhline(ep.steps[0]["target_speed"], color=color, lw=0.5, ls="--")
            axes[1, col].plot(t, [s["body_pitch"] for s in ep.steps], color=color, lw=0.6)
        axes[0, col].set(title=f"{name}: forward speed, 0.5 s average (dashed: command)",
                         ylabel="m/s")
        axes[1, col].set(title=f"{name}: body pitch", xlabel="time (s)", ylabel="rad")
    written.append(save(plt, fig, out_dir / "speed_and_pitch.png"))
    strip = filmstrip(results, out_dir / "filmstrip.png")
    if strip is not None:
        written.append(strip)
    return written


def filmstrip(results: dict[str, list], path: Path, frames: int = 8,
              seconds: float = 1.6, span=None, episode=None,
              size: tuple[int, int] = (320, 240), every_policy: bool = False) -> Path | None:
    """Re-run an episode of the first policy (of every policy, one row each, with
    ``every_policy``) with rendering (its middle one, or ``episode(episodes)``); tile
    ``frames`` frames of ``size`` (width, height) from its last ``seconds``, or from the
    step range ``span(episode) -> (first, last)``, through the env's own camera (needs
    headless rendering: MUJOCO_GL=egl)."""
    policies = list(results.items()) if every_policy else list(results.items())[:1]
    rows = [row for name, episodes in policies
            if (row := _filmstrip_row(name, episodes, frames, seconds, span, episode, size))]
    if not rows:
        return None
    plt = pyplot()
    columns = max(len(images) for _, images in rows)
    fig = plt.figure(figsize=(2.2 * size[0] / 320 * columns, 2.0 * size[1] / 240 * len(rows)))
    for (caption, images), sub in zip(rows, np.atleast_1d(fig.subfigures(len(rows), 1))):
        axes = np.atleast_1d(sub.subplots(1, columns))
        for ax, image in zip(axes, images):
            ax.imshow(image)
        for ax in axes:
            ax.axis("off")
        sub.suptitle(caption, fontsize=8)
    return save(plt, fig, path)


def _filmstrip_row(name: str, episodes: list, frames: int, seconds: float, span, episode,
                   size: tuple[int, int]) -> tuple[str, list[np.ndarray]] | None:
    """(caption, frames) of one policy's filmstrip, or None (no policy or episode)."""
    policy = getattr(episodes[0], "policy", None)
    if policy is None:
        return None
    ep = episodes[len(episodes) // 2] if episode is None else episode(episodes)
    if ep is None:
        return None
    env = policy.make_env(render_mode="rgb_array", width=size[0], height=size[1])
    images = []
    total = len(ep.steps)
    if span is None:
        start, stop = max(0, total - int(round(seconds / env.unwrapped.dt))), total - 1
        caption = f"last {seconds:g} s"
    else:
        start, stop = span(ep)
        caption = f"t = {ep.steps[start]['time']:.2f}-{ep.steps[stop]['time']:.2f} s"
    marks = set(np.linspace(start, stop, frames).astype(int).tolist())
    counter = {"n": 0}

    def on_step(e, o, info):
        if counter["n"] in marks:
            images.append(e.render())
        counter["n"] += 1

    run_episode(env, policy, env.spec.id, ep.seed, ep.options, on_step)
    env.close()
    if not images:
        return None
    return f"{name}: seed {ep.seed}, command {ep.options}, {caption}", images


def selection_curves(record: dict, out_path: Path, baseline: dict | None = None) -> Path:
    """A selection's validation scores (``eval.select.select``'s record) against the
    training step of each candidate: success rate and falls, one line per training seed,
    over its checkpoints and ``final``, with ``best`` marked at its step where known, the
    selected model circled; ``baseline`` (a summary on the same episodes) as a dashed
    line. Where the learning curves score a few evaluation episodes, this scores the
    selection's own (50 or more)."""
    plt = pyplot()
    fig, (ax_s, ax_f) = plt.subplots(1, 2, figsize=(11, 4))
    for run in record["runs"]:
        placed = [c for c in run["candidates"] if c.get("step") is not None]
        if not placed:
            continue
        line_points = sorted((c for c in placed if c["model"] != "best"),
                             key=lambda c: c["step"])
        label = f"{Path(run['run']).name} (seed {run['training_seed']})"
        color = None
        for ax, key in ((ax_s, "success_rate"), (ax_f, "falls")):
            line, = ax.plot([c["step"] for c in line_points],
                            [c["summary"][key] for c in line_points], ".-", color=color,
                            label=label if ax is ax_s else None)
            color = line.get_color()
            for c in placed:
                if c["model"] == "best":
                    ax.plot(c["step"], c["summary"][key], "*", ms=9, color=color)
                if c["model"] == run["selected"]:
                    ax.plot(c["step"], c["summary"][key], "o", ms=11, mfc="none",
                            color=color)
    if baseline is not None:
        ax_s.axhline(baseline["success_rate"], color="k", ls="--", lw=1, label="baseline")
        ax_f.axhline(baseline["falls"], color="k", ls="--", lw=1, label="baseline")
    episodes = record["episodes"]
    ax_s.set(xlabel="training step", ylabel="success rate", ylim=(-0.02, 1.02),
             title=f"validation success ({episodes} episodes; *: best, circled: selected)")
    ax_f.set(xlabel="training step", ylabel=f"falls in {episodes} episodes",
             title="validation falls")
    ax_s.legend(fontsize=8)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    return save(plt, fig, out_path)


def _flip_flight(ep) -> tuple[int, int] | None:
    """(first, last) step index of the flight with the episode's largest rotation."""
    angles = np.array([s["flip_angle"] for s in ep.steps])
    flight = np.array([s["phase"] == "flight" for s in ep.steps])
    peak = int(np.argmax(angles))
    if not flight[peak] or angles[peak] < 1.0:
        return None
    first = peak
    while first > 0 and flight[first - 1]:
        first -= 1
    return first, peak


def front_flip(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Body pitch through the flip flight (the document's fig. 16) with the tail
    retraction; apex height per hop; a filmstrip of the first policy's flip."""
    from hopper_envs.envs.flip_tracker import TWO_PI

    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    fig, axes = plt.subplots(2, len(results), figsize=(5.5 * len(results), 6.5),
                             squeeze=False, sharex=True)
    for col, (name, episodes) in enumerate(results.items()):
        ax, ax_r = axes[0, col], axes[1, col]
        for ep in episodes:
            flight = _flip_flight(ep)
            if flight is None:
                continue
            first, last = flight
            lo, hi = max(0, first - 40), min(len(ep.steps), last + 60)
            t0 = ep.steps[first]["time"]
            t = np.array([s["time"] for s in ep.steps[lo:hi]]) - t0
            pitch = np.array([s["body_pitch"] for s in ep.steps[lo:hi]])
            pitch -= ep.steps[first]["body_pitch"]
            color = "tab:green" if any(s["success"] for s in ep.steps) else "tab:red"
            ax.plot(t, np.degrees(pitch), color=color, lw=0.8)
            ax_r.plot(t, [1e3 * s["tail_retraction"] for s in ep.steps[lo:hi]],
                      color=color, lw=0.8)
        ax.axhline(360, color="k", lw=0.6, ls="--")
        ax.axhline(np.degrees(TWO_PI - 0.35), color="k", lw=0.6, ls=":")
        ax.axvline(0, color="k", lw=0.6)
        ax.set(title=f"{name}: pitch from take-off (green: success)",
               ylabel="pitch change (deg)")
        ax_r.set(title="tail retraction", xlabel="time from the flip take-off (s)",
                 ylabel="mm")
    written.append(save(plt, fig, out_dir / "pitch_through_flip.png"))

    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 3.8),
                             squeeze=False, sharey=True)
    for ax, (name, episodes) in zip(axes[0], results.items()):
        cmap = plt.get_cmap("viridis")
        for i, ep in enumerate(episodes):
            apex = [(s["time"], s["last_apex_height"]) for s in ep.steps if s["apex_event"]]
            if apex:
                t, h = zip(*apex)
                ax.plot(t, h, ".-", color=cmap(i / max(1, len(episodes) - 1)), lw=0.6, ms=3)
        ax.set(title=f"{name}: apex per hop", xlabel="time (s)",
               ylabel="apex above standing (m)")
    written.append(save(plt, fig, out_dir / "hop_height_per_hop.png"))

    def flipped(episodes):
        return next((e for e in episodes if _flip_flight(e) is not None), None)

    def span(ep):
        first, last = _flip_flight(ep)
        return max(0, first - 10), min(len(ep.steps) - 1, last + 10)

    strip = filmstrip(results, out_dir / "filmstrip.png", frames=9, span=span,
                      episode=flipped)
    if strip is not None:
        written.append(strip)
    return written


def _stance_theta(obs: np.ndarray, idx: dict) -> tuple[np.ndarray, np.ndarray]:
    """The phase variable theta = pitch + hip_s + knee_s / 2 and its rate, per step."""
    leg = np.where(obs[:, idx["stance_leg"]] > 0.5, 2, 1)
    pick = lambda name: np.where(leg == 1, obs[:, idx[name.format(1)]],  # noqa: E731
                                 obs[:, idx[name.format(2)]])
    theta = obs[:, idx["torso_pitch"]] + pick("hip{}") + 0.5 * pick("knee{}")
    rate = obs[:, idx["torso_pitch_rate"]] + pick("hip{}_rate") + 0.5 * pick("knee{}_rate")
    return theta, rate


def biped_walk(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """A filmstrip of a walk (MuJoCo frames through the env's tracking side camera), the
    zero-dynamics limit cycle (theta against theta_dot, with the designed orbit) and the
    joint angles against their Bezier references, for each policy's mid-range episode."""
    from hopper_envs.baselines.hzd.gait import gait_for_speed
    from hopper_envs.baselines.hzd.model import RabbitModel

    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    idx = env.unwrapped.observation_index
    dt = env.unwrapped.dt
    written = []
    names = list(results)

    def walk(ep):  # 2 s (about three steps) from t = 4 s; early ends: the last 2 s
        width = int(round(2.0 / dt))
        first = max(0, min(int(round(4.0 / dt)), len(ep.steps) - 1 - width))
        return first, min(len(ep.steps) - 1, first + width)

    strip = filmstrip(results, out_dir / "filmstrip.png", frames=8, span=walk,
                      size=(240, 320), every_policy=True)
    if strip is not None:
        written.append(strip)

    model = RabbitModel()
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4.2), squeeze=False)
    for ax, name in zip(axes[0], names):
        ep = results[name][len(results[name]) // 2]
        obs = np.array(ep.observations)
        theta, rate = _stance_theta(obs, idx)
        late = np.arange(len(obs)) * dt > 2.0
        ax.plot(theta[late], rate[late], ".", ms=1.0, alpha=0.5, label="MuJoCo, t > 2 s")
        gait = gait_for_speed(ep.options["target_speed"])
        fixed = gait.restricted_fixed_point(model)
        ax.plot(fixed["thetas"], fixed["theta_dot"], "k-", lw=1.5,
                label="designed zero dynamics")
        ax.set(title=f"{name}: limit cycle, command {ep.options['target_speed']:.2f} m/s",
               xlabel="theta (rad)", ylabel="theta_dot (rad/s)")
        ax.legend(fontsize=7)
    written.append(save(plt, fig, out_dir / "limit_cycle.png"))

    labels = ("hip_s", "knee_s", "hip_w", "knee_w")
    fig, axes = plt.subplots(len(names), 4, figsize=(16, 2.8 * len(names)), squeeze=False)
    for row, name in enumerate(names):
        ep = results[name][len(results[name]) // 2]
        obs = np.array(ep.observations)
        first = max(0, min(int(round(4.0 / dt)), len(obs) - int(round(2.0 / dt))))
        obs = obs[first:first + int(round(2.0 / dt))]
        t = (np.arange(len(obs)) + first + 1) * dt
        theta, _ = _stance_theta(obs, idx)
        gait = gait_for_speed(ep.options["target_speed"])
        reference = np.array([gait.desired(th)[0] for th in theta])
        stance2 = obs[:, idx["stance_leg"]] > 0.5
        joints = np.column_stack([obs[:, idx[n]] for n in ("hip1", "knee1", "hip2", "knee2")])
        actual = np.where(stance2[:, None], swap_legs(joints), joints)
        for col in range(4):
            ax = axes[row, col]
            ax.plot(t, actual[:, col], lw=1.0, label="joint")
            ax.plot(t, reference[:, col], "k--", lw=0.8, label="Bezier reference")
            ax.set(title=f"{name}: {labels[col]} (H0 q row {col})", xlabel="time (s)",
                   ylabel="rad")
        axes[row, 0].legend(fontsize=7)
    written.append(save(plt, fig, out_dir / "bezier_tracking.png"))
    return written


def tail_reorient_3d(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Attitude error over the flight for every episode of each policy (log scale, the 5
    degree success line), and the tail joint trajectories of three episodes (smallest,
    middle and largest command)."""
    plt = pyplot()
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    cmap = plt.get_cmap("viridis")
    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4), squeeze=False,
                             sharey=True)
    for ax, (name, episodes) in zip(axes[0], results.items()):
        for i, ep in enumerate(episodes):
            t = [s["time"] for s in ep.steps]
            error = [max(math.degrees(s["attitude_error"]), 1e-2) for s in ep.steps]
            ax.plot(t, error, color=cmap(i / max(1, len(episodes) - 1)), lw=0.8)
        ax.axhline(5.0, color="k", lw=0.6, ls="--")
        ax.set(title=f"{name}: attitude error (colour: command angle)", xlabel="time (s)",
               ylabel="geodesic error (deg)", yscale="log")
    written.append(save(plt, fig, out_dir / "attitude_error.png"))

    fig, axes = plt.subplots(3, len(results), figsize=(5.5 * len(results), 7), squeeze=False,
                             sharex=True)
    for col, (name, episodes) in enumerate(results.items()):
        for ep in (episodes[0], episodes[len(episodes) // 2], episodes[-1]):
            t = [s["time"] for s in ep.steps]
            label = f"{math.degrees(ep.steps[0]['target_angle']):.0f} deg"
            for row, key in enumerate(("tail_pitch", "tail_yaw", "tail_ext")):
                axes[row, col].plot(t, [s[key] for s in ep.steps], lw=0.9, label=label)
        axes[0, col].set(title=f"{name}: tail pitch", ylabel="rad")
        axes[1, col].set(title=f"{name}: tail yaw", ylabel="rad")
        axes[2, col].set(title=f"{name}: tail extension", ylabel="m", xlabel="time (s)")
        axes[0, col].legend(fontsize=7)
    written.append(save(plt, fig, out_dir / "tail_joints.png"))
    return written
