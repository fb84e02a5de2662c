"""Plots (PNG) of evaluated episodes, one function per env."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def vertical_hop(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Apex height per hop against the command; spring phase portrait with the predicted
    limit cycle (the document's fig. 13)."""
    from baselines.energy_pumping import EnergyPumpingController

    plt = _pyplot()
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
    fig.tight_layout()
    path = out_dir / "apex_per_hop.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)

    u = env.unwrapped
    controller = EnergyPumpingController(u)
    idx = u.observation_structure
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
    fig.tight_layout()
    path = out_dir / "phase_portrait.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    return written


def forward_hop(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Forward speed (0.5 s moving average) against the command, body pitch over time,
    and a filmstrip of the first policy's mid-range episode."""
    plt = _pyplot()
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
    fig.tight_layout()
    path = out_dir / "speed_and_pitch.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    strip = filmstrip(results, out_dir / "filmstrip.png")
    if strip is not None:
        written.append(strip)
    return written


def filmstrip(results: dict[str, list], path: Path, frames: int = 8,
              seconds: float = 1.6) -> Path | None:
    """Re-run the first policy's middle episode with rendering; tile ``frames`` frames
    from its last ``seconds`` (needs headless rendering: MUJOCO_GL=egl)."""
    from eval.rollout import run_episode

    name, episodes = next(iter(results.items()))
    policy = getattr(episodes[0], "policy", None)
    if policy is None:
        return None
    ep = episodes[len(episodes) // 2]
    env = policy.make_env(render_mode="rgb_array", width=320, height=240)
    images = []
    total = len(ep.steps)
    start = max(0, total - int(round(seconds / env.unwrapped.dt)))
    marks = set(np.linspace(start, total - 1, frames).astype(int).tolist())
    counter = {"n": 0}

    def on_step(e, o, info):
        if counter["n"] in marks:
            images.append(e.render())
        counter["n"] += 1

    run_episode(env, policy, env.spec.id, ep.seed, ep.options, on_step)
    env.close()
    if not images:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(images), figsize=(2.2 * len(images), 2.0))
    for ax, image in zip(np.atleast_1d(axes), images):
        ax.imshow(image)
        ax.axis("off")
    fig.suptitle(f"{name}: command {ep.options}, last {seconds:g} s", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def learning_curves(curves: dict[str, Path], metric: str, out_path: Path) -> Path | None:
    """Evaluation return and the task metric ``metric`` against environment steps, one
    line per run (``learning_curve.json`` of each run), with the analytic baseline on the
    same evaluation episodes as a dashed line."""
    if not curves:
        return None
    import json

    plt = _pyplot()
    fig, (ax_ret, ax_met) = plt.subplots(1, 2, figsize=(11, 4))
    baseline = None
    for name, path in curves.items():
        data = json.loads(Path(path).read_text())
        steps = data["timesteps"]
        ax_ret.plot(steps, data["return"], ".-", label=name)
        ax_met.plot(steps, [m[metric] for m in data["metrics"]], ".-", label=name)
        baseline = data.get("baseline") or baseline
    if baseline is not None:
        ax_ret.axhline(baseline["return"], color="k", ls="--", lw=1, label="baseline")
        ax_met.axhline(baseline[metric], color="k", ls="--", lw=1, label="baseline")
    ax_ret.set(xlabel="environment steps", ylabel="evaluation return",
               title="learning curves: return")
    ax_met.set(xlabel="environment steps", ylabel=metric, title=f"learning curves: {metric}",
               yscale="log")
    ax_ret.legend()
    ax_met.legend()
    fig.tight_layout()
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    return out_path


def tail_reorient_3d(results: dict[str, list], out_dir: Path, env) -> list[Path]:
    """Attitude error over the flight for every episode of each policy (log scale, the 5
    degree success line), and the tail joint trajectories of three episodes (smallest,
    middle and largest command)."""
    plt = _pyplot()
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
    fig.tight_layout()
    path = out_dir / "attitude_error.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)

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
    fig.tight_layout()
    path = out_dir / "tail_joints.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    return written


PLOTS = {"hopper_envs/VerticalHop-v0": vertical_hop, "hopper_envs/ForwardHop-v0": forward_hop,
         "hopper_envs/TailReorient3D-v0": tail_reorient_3d}
