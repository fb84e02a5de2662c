"""Recordings: MP4 video (rgb_array, headless with MUJOCO_GL=egl) and rerun ``.rrd`` files."""

from __future__ import annotations

from pathlib import Path

import numpy as np


class VideoRecorder:
    """Collect ``env.render()`` frames every ``every`` control steps; write an MP4."""

    def __init__(self, path: str | Path, every: int = 10):
        self.path, self.every, self.frames, self._n = Path(path), every, [], 0

    def __call__(self, env, observation, info) -> None:
        if self._n % self.every == 0:
            self.frames.append(env.render())
        self._n += 1

    def close(self, fps: float) -> None:
        import imageio.v2 as imageio

        self.path.parent.mkdir(parents=True, exist_ok=True)
        imageio.mimwrite(self.path, self.frames, fps=fps, macro_block_size=1)


class RerunRecorder:
    """Log the robot's bodies in 3D and the task's scalars to a rerun recording file."""

    _BODIES = ("tail_mass", "torso", "foot")

    def __init__(self, path: str | Path, env_id: str, every: int = 2):
        import rerun as rr

        self.rr, self.every, self._n = rr, every, 0
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.stream = rr.RecordingStream(application_id=f"hopper_envs/{env_id}")
        self.stream.save(str(self.path))

    def __call__(self, env, observation, info) -> None:
        if self._n % self.every:
            self._n += 1
            return
        self._n += 1
        rr, s = self.rr, self.stream
        u = env.unwrapped
        s.set_time("time", duration=float(u.data.time))
        bodies = [name for name in self._BODIES if _has_body(u.model, name)]
        points = np.array([u.data.body(name).xpos for name in bodies])
        s.log("robot/links", rr.LineStrips3D([points]))
        s.log("robot/bodies", rr.Points3D(points, radii=0.02, labels=bodies))
        for key in ("apex_estimate", "target_height", "leg_compression"):
            if key in info:
                s.log(f"task/{key}", rr.Scalars(float(info[key])))
        for i, name in enumerate(u.actuator_names):
            s.log(f"ctrl/{name}", rr.Scalars(float(u.data.ctrl[i])))

    def close(self, fps: float = 0.0) -> None:
        self.stream.flush()


def _has_body(model, name: str) -> bool:
    try:
        model.body(name)
        return True
    except KeyError:
        return False
