"""Rendering a native vector env: each sub-env's frame, as ``SyncVectorEnv`` gives them."""

from __future__ import annotations

import mujoco
from gymnasium import logger


class BatchRendering:
    """``render`` of ``BatchedVectorEnv``: the sub-envs drawn in turn by one off-screen
    renderer (``_renderer``, made on the first call; ``close_extras`` closes it)."""

    def render(self) -> tuple | None:
        """Each sub-env's frame of ``render_mode``, as a tuple (``SyncVectorEnv``'s form):
        ``(height, width, 3)`` uint8 images, ``(height, width)`` float32 depth maps, or
        ``(rgb, depth)`` pairs. A sub-env is drawn at its current state (``mj_forward`` on
        a copy of it: the batch and the episodes are untouched), through the single env's
        camera (``camera_name``/``camera_id``, ``default_camera_config``) at its
        ``width`` x ``height``. The single env draws MuJoCo's kinematics as its last
        physics step left them, computed before that step's integration: one physics step
        (``model.opt.timestep``) earlier, so its frame may differ from this one at an edge."""
        if self.render_mode is None:
            logger.warn("render() without a render_mode: give one to gym.make_vec, e.g. "
                        "render_mode='rgb_array'")
            return None
        if self._renderer is None:
            self._renderer = self._make_renderer()
        elif self._renderer.viewer is not None:
            # its GL context, which another renderer in this process may have replaced
            self._renderer.viewer.make_context_current()
        data, frames = self._render_data, []
        for i, env in enumerate(self.envs):
            self.batch.get_data(i, data)
            mujoco.mj_forward(env.model, data)  # its own model, under domain randomisation
            frames.append(self._renderer.render(self.render_mode))
        return tuple(frames)

    def _make_renderer(self):
        """One off-screen renderer for every sub-env (a copy of the first sub-env's,
        drawing ``_render_data``, into which ``render`` copies each sub-env in turn)."""
        from gymnasium.envs.mujoco.mujoco_rendering import MujocoRenderer

        first = self.envs[0].mujoco_renderer
        self._render_data = mujoco.MjData(self.envs[0].model)
        renderer = MujocoRenderer(
            self.envs[0].model, self._render_data, first.default_cam_config, first.width,
            first.height, first.max_geom, camera_id=first.camera_id,
            visual_options=first._vopt)
        # a GL context's first frame differs from its later ones (MuJoCo's renderer): draw
        # one and drop it, so that every sub-env's frame is drawn alike
        mujoco.mj_forward(self.envs[0].model, self._render_data)
        renderer.render(self.render_mode)
        return renderer
