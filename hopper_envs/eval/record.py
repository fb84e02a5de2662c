"""Recordings: MP4 video (rgb_array, headless with MUJOCO_GL=egl), small GIF animations
(the docs' animations) and rerun ``.rrd`` files."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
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


@dataclass(frozen=True)
class GifShot:
    """What the GIF of one task shows: a window of the episode and a camera.

    The window opens at ``start`` (s of simulation), or ``lead`` s before ``info[key]``
    first exceeds ``level`` where ``trigger = (key, level)``, lasts ``duration`` s of
    simulation, is played ``slowdown`` times slower than real time, and its last frame is
    held ``hold`` s. The camera is the model's camera ``camera`` or, by default, a free
    camera looking at ``lookat`` (m) from ``distance`` (m), ``azimuth`` and ``elevation``
    (deg; azimuth 90 looks along +y, as the models' side cameras do; a positive elevation
    looks up, which keeps the far floor, costly in a GIF, to a strip). With ``track``,
    ``lookat``'s x and y are offsets from the subtree centre of mass of that body at the
    first frame, and the look-at x then follows it once it is more than ``margin`` (m)
    away (0: it tracks the body); the look-at height stays put, so hops read against a
    level horizon, unless ``follow_height`` (a flight: z is then an offset from the centre
    of mass too, and the robot turns in place).
    """

    duration: float
    start: float = 0.0
    trigger: tuple[str, float] | None = None
    lead: float = 0.0
    slowdown: float = 1.0
    hold: float = 0.0
    camera: str | None = None
    lookat: tuple[float, float, float] = (0.0, 0.0, 0.2)
    distance: float = 1.0
    azimuth: float = 90.0
    elevation: float = 0.0
    track: str | None = None
    margin: float = 0.0
    follow_height: bool = False


def shot_of(env) -> GifShot:
    """The GIF shot of ``env``'s task (its ``TaskSpec.gif``), or its first 3 s through the
    camera the env renders with."""
    from hopper_envs.tasks import TASKS

    spec = TASKS.get(getattr(getattr(env, "spec", None), "id", None))
    if spec is not None and spec.gif is not None:
        return GifShot(**spec.gif)
    return GifShot(duration=3.0, camera=getattr(env.unwrapped, "camera_name", None))


class GifRecorder:
    """Render a window of the episode with MuJoCo into a small, looping GIF.

    A hook like :class:`VideoRecorder`: called after reset and every step, then
    ``close()``. The window and camera are ``shot``, by default the task's (``shot_of``)
    (an env without one: its first 3 s through the camera it renders with). Frames are
    taken every ``1 / (fps * slowdown)`` s of simulation and played at ``fps``; until the
    window opens only the latest ``duration`` s are kept, so an episode that ends first, or
    never fires the trigger, gives its last ``duration`` s.

    The recorder renders with its own ``mujoco.Renderer`` at ``size`` (width, height; at
    most the model's offscreen buffer, 640 x 480) from the env's model and data, so the
    env's render mode and size do not matter (headless: MUJOCO_GL=egl). Every frame is
    mapped, without dithering, to one palette of ``colors`` colours (octree, which keeps
    small bright parts such as the orange tail mass) taken from the window's first, middle
    and last frame, so a still background stays identical from frame to frame and
    Pillow's GIF optimisation (through imageio) stores only the pixels that change.
    """

    def __init__(self, path: str | Path, shot: GifShot | None = None, fps: float = 20.0,
                 size: tuple[int, int] = (320, 240), colors: int = 64):
        self.path, self.shot, self.fps = Path(path), shot, float(fps)
        self.size, self.colors = size, int(colors)
        self._renderer = self._camera = self._track = self._look = None
        self._frames: deque = deque()
        self._next = 0.0
        self._open = self._end = None

    def __call__(self, env, observation, info) -> None:
        u = env.unwrapped
        if self._renderer is None:
            self._setup(env)
        shot, t = self.shot, float(u.data.time)
        if self._open is None and shot.trigger is not None:
            key, level = shot.trigger
            if key in info and float(info[key]) > level:
                self._open = max(0.0, t - shot.lead)
                self._end = self._open + shot.duration
        if (self._end is not None and t > self._end + 1e-9) or t + 1e-9 < self._next:
            return
        self._frames.append((t, self._render(u)))
        while self._next <= t + 1e-9:
            self._next += self._period

    @property
    def _period(self) -> float:
        """Simulation time between two frames, s."""
        return 1.0 / (self.fps * self.shot.slowdown)

    def _setup(self, env) -> None:
        import mujoco

        u = env.unwrapped
        if self.shot is None:
            self.shot = shot_of(env)
        shot = self.shot
        if shot.trigger is None:
            self._open, self._end = shot.start, shot.start + shot.duration
        width, height = self.size
        self._renderer = mujoco.Renderer(u.model, height=height, width=width)
        if shot.camera is not None:
            self._camera = shot.camera
        else:
            self._camera = mujoco.MjvCamera()
            self._camera.type = mujoco.mjtCamera.mjCAMERA_FREE
            self._camera.lookat[:] = shot.lookat
            self._camera.distance, self._camera.azimuth = shot.distance, shot.azimuth
            self._camera.elevation = shot.elevation
            if shot.track is not None:
                self._track = u.model.body(shot.track).id
        self._frames = deque(maxlen=math.ceil(shot.duration / self._period) + 1)

    def _render(self, u) -> np.ndarray:
        if self._track is not None:
            shot, com = self.shot, u.data.subtree_com[self._track]
            if self._look is None:
                self._look = com[:2] + shot.lookat[:2]
            x = float(com[0]) + shot.lookat[0]
            self._look[0] = min(max(self._look[0], x - shot.margin), x + shot.margin)
            self._camera.lookat[:2] = self._look
            if shot.follow_height:
                self._camera.lookat[2] = float(com[2]) + shot.lookat[2]
        self._renderer.update_scene(u.data, camera=self._camera)
        return self._renderer.render().copy()

    def window(self) -> list[np.ndarray]:
        """The frames of the window (the latest ``duration`` s if it never opened)."""
        frames = list(self._frames)
        if self._open is not None:
            inside = [f for t, f in frames if t >= self._open - 0.5 * self._period]
            if inside:
                return inside
        return [f for _, f in frames]

    def close(self, fps: float | None = None) -> None:
        """Write the GIF. ``fps``, which eval passes to every hook, is ignored: the GIF
        plays at the recorder's own ``fps``, the shot's ``slowdown`` times slower than real
        time."""
        import imageio.v3 as iio
        from PIL import Image

        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        frames = self.window()
        if not frames:
            return
        sample = np.concatenate([frames[0], frames[len(frames) // 2], frames[-1]], axis=1)
        palette = Image.fromarray(sample).quantize(self.colors,
                                                   method=Image.Quantize.FASTOCTREE)
        indexed = np.stack([np.asarray(Image.fromarray(f).quantize(
            palette=palette, dither=Image.Dither.NONE).convert("RGB")) for f in frames])
        step = round(1000.0 / self.fps)  # ms; GIF delays are whole centiseconds
        durations = [step] * (len(frames) - 1) + [step + round(1000.0 * self.shot.hold)]
        self.path.parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(self.path, indexed, plugin="pillow", duration=durations, loop=0,
                    optimize=True)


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
