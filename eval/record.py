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
    """Log the robot in 3D and the task's scalars to a rerun recording file.

    Every geom of the model with a box, sphere or capsule shape is logged as a box, a point
    or a line at its pose (any robot, 3D attitude included), and the body chain as a line
    through the body centres; scalars are the task's info entries in ``_SCALARS``.
    """

    _BODIES = ("tail_mass", "torso", "foot", "body", "tail")
    _SCALARS = ("apex_estimate", "target_height", "leg_compression", "attitude_error",
                "twist_error", "tail_pitch", "tail_yaw", "tail_ext")

    def __init__(self, path: str | Path, env_id: str, every: int = 2):
        import rerun as rr

        self.rr, self.every, self._n = rr, every, 0
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.stream = rr.RecordingStream(application_id=env_id)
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
        self._log_geoms(u.model, u.data)
        for key in self._SCALARS:
            if key in info:
                s.log(f"task/{key}", rr.Scalars(float(info[key])))
        for i, name in enumerate(u.actuator_names):
            s.log(f"ctrl/{name}", rr.Scalars(float(u.data.ctrl[i])))

    def _log_geoms(self, model, data) -> None:
        import mujoco

        rr, s = self.rr, self.stream
        for g in range(model.ngeom):
            if model.geom_bodyid[g] == 0:
                continue  # the world's geoms (floor)
            name = model.geom(g).name or f"geom{g}"
            kind, size = model.geom_type[g], model.geom_size[g]
            pos, mat = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3)
            if kind == mujoco.mjtGeom.mjGEOM_BOX:
                quat = np.empty(4)
                mujoco.mju_mat2Quat(quat, mat.ravel())
                s.log(f"robot/geoms/{name}", rr.Boxes3D(
                    centers=[pos], half_sizes=[size],
                    quaternions=[rr.Quaternion(xyzw=[*quat[1:], quat[0]])]))
            elif kind == mujoco.mjtGeom.mjGEOM_SPHERE:
                s.log(f"robot/geoms/{name}", rr.Points3D([pos], radii=float(size[0])))
            elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
                half = mat[:, 2] * size[1]
                s.log(f"robot/geoms/{name}", rr.LineStrips3D(
                    [[pos - half, pos + half]], radii=float(size[0])))

    def close(self, fps: float = 0.0) -> None:
        self.stream.flush()


def _has_body(model, name: str) -> bool:
    try:
        model.body(name)
        return True
    except KeyError:
        return False
