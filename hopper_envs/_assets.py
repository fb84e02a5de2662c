"""The one place that resolves paths into ``assets/`` and builds MuJoCo models from them.

In a source checkout (editable install or plain ``sys.path``) the models live in the
repository's top-level ``assets/`` folder; a wheel ships the same folder as
``hopper_envs/_assets_data/``. Paths never depend on the current working directory.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from pathlib import Path

import mujoco
import numpy as np

_PACKAGE_DIR = Path(__file__).resolve().parent
_CANDIDATE_ROOTS = (_PACKAGE_DIR / "_assets_data", _PACKAGE_DIR.parent / "assets")


def assets_root() -> Path:
    """Return the folder that holds one sub-folder per robot model."""
    for root in _CANDIDATE_ROOTS:
        if root.is_dir():
            return root
    raise FileNotFoundError(
        "hopper_envs model folder not found; looked in "
        + ", ".join(str(r) for r in _CANDIDATE_ROOTS)
    )


def model_path(xml_file: str | Path) -> Path:
    """Resolve ``xml_file`` to an existing MJCF file.

    Args:
        xml_file: an absolute path, or a path relative to the assets root such as
            ``"tailed_hopper/scene.xml"``.

    Raises:
        FileNotFoundError: naming ``xml_file`` when no such file exists.
    """
    path = Path(xml_file)
    if not path.is_absolute():
        path = assets_root() / path
    if not path.is_file():
        raise FileNotFoundError(f"xml_file={str(xml_file)!r}: no such model file ({path})")
    return path


def load_model(xml_file: str | Path, locked_joints: Iterable[str] = (),
               actuator_limits: Mapping[str, float] | None = None,
               edit: Callable[[mujoco.MjSpec, mujoco.MjModel], None] | None = None,
               ) -> mujoco.MjModel:
    """Compile ``xml_file``, welding the joints named in ``locked_joints`` at position 0.

    ``actuator_limits`` maps actuator names to a task limit ``L``: the actuator's
    ``ctrlrange`` becomes ``[-L, L]``, which must lie within the model's own range (a task
    may use less of a motor than its peak, never more).

    A locked joint is removed from the model (its body is rigidly attached to its parent at
    the joint's reference position), together with the actuators that drive it. Keyframes
    are rewritten for the remaining joints, so ``model.key("stand")`` keeps its meaning.

    ``edit(spec, authored)``, if given, edits the spec last, before it compiles
    (``authored``: the model as the file gives it): realism's actuator models.

    Raises:
        FileNotFoundError: the model file does not exist.
        ValueError: ``locked_joints`` names a joint the model does not have, or
            ``actuator_limits`` an unknown actuator or a limit outside its range.
    """
    path = model_path(xml_file)
    locked = tuple(locked_joints)
    limits = dict(actuator_limits or {})
    if not locked and not limits and edit is None:
        return mujoco.MjModel.from_xml_path(str(path))

    spec = mujoco.MjSpec.from_file(str(path))
    full = spec.compile()
    _set_actuator_limits(spec, full, limits)
    if not locked:
        if edit is not None:
            edit(spec, full)
        return spec.compile()
    names = [full.joint(j).name for j in range(full.njnt)]
    unknown = sorted(set(locked) - set(names))
    if unknown:
        raise ValueError(f"locked_joints: {unknown} not in the model's joints {names}")
    for joint in locked:
        if full.jnt_type[full.joint(joint).id] in (mujoco.mjtJoint.mjJNT_FREE,
                                                   mujoco.mjtJoint.mjJNT_BALL):
            raise ValueError(f"locked_joints: {joint!r} is not a hinge or slide joint")

    kept = [n for n in names if n not in locked]
    kept_qpos = np.concatenate([
        np.arange(full.jnt_qposadr[full.joint(n).id],
                  full.jnt_qposadr[full.joint(n).id] + 1) for n in kept
    ]) if kept else np.zeros(0, dtype=int)
    kept_dof = np.array([full.jnt_dofadr[full.joint(n).id] for n in kept], dtype=int)
    key_qpos = {spec.keys[k].name: np.asarray(full.key_qpos[k])[kept_qpos].copy()
                for k in range(full.nkey)}
    key_qvel = {spec.keys[k].name: np.asarray(full.key_qvel[k])[kept_dof].copy()
                for k in range(full.nkey)}

    for actuator in list(spec.actuators):
        if actuator.target in locked:
            spec.delete(actuator)
    for joint in locked:
        spec.delete(spec.joint(joint))
    for key in spec.keys:
        key.qpos = key_qpos[key.name]
        key.qvel = key_qvel[key.name]
    if edit is not None:
        edit(spec, full)
    return spec.compile()


def _set_actuator_limits(spec: mujoco.MjSpec, full: mujoco.MjModel,
                         limits: Mapping[str, float]) -> None:
    names = [full.actuator(i).name for i in range(full.nu)]
    for name, limit in limits.items():
        if name not in names:
            raise ValueError(f"actuator_limits: {name!r} not in the model's actuators {names}")
        low, high = full.actuator(name).ctrlrange
        if isinstance(limit, bool) or not (isinstance(limit, (int, float, np.number))
                                            and 0 < limit <= min(-low, high)):
            raise ValueError(f"actuator_limits: {name}={limit!r} must be in (0, "
                             f"{min(-low, high)}] (the model's ctrlrange {[low, high]})")
        spec.actuator(name).ctrlrange = [-float(limit), float(limit)]
