"""A non-editable install (a wheel in a fresh venv, outside the repo) can gym.make every env."""

import json
import os
import site
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import sys, gymnasium as gym, hopper_envs
assert "site-packages" in hopper_envs.__file__, hopper_envs.__file__
from hopper_envs._assets import assets_root
assert "site-packages" in str(assets_root()), assets_root()
for env_id in hopper_envs.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
from hopper_envs.baselines.hzd.gait import load_gaits
assert len(load_gaits()) >= 3 and "site-packages" in str(load_gaits.__code__.co_filename)
print("ok", len(hopper_envs.ENV_IDS))
"""


def _running_site_packages() -> list[str]:
    """The site-packages folders of the interpreter running the tests (a venv's own, or the
    system's), where the dependencies were installed."""
    paths = [*site.getsitepackages(), sysconfig.get_paths()["purelib"],
             sysconfig.get_paths()["platlib"]]
    return list(dict.fromkeys(p for p in paths if Path(p).is_dir()))


def _see_running_site_packages(python: Path) -> None:
    """Let the fresh venv of ``python`` import the running interpreter's packages.

    ``system_site_packages=True`` is not that: inside a venv it points at the base
    interpreter, not at the venv the tests run in. A ``.pth`` file appends the folders after
    the new venv's own site-packages, so the wheel installed there wins; the ``.pth`` files
    of those folders (the source checkout's editable install among them) are not processed.
    """
    inner = subprocess.run([str(python), "-c", "import sysconfig; "
                            "print(sysconfig.get_paths()['purelib'])"],
                           check=True, capture_output=True, text=True).stdout.strip()
    Path(inner, "_running_site_packages.pth").write_text(
        "".join(f"{p}\n" for p in _running_site_packages()))


def test_wheel_ships_the_models(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist),
                    str(ROOT)], check=True, timeout=600)
    wheel = next(dist.glob("hopper_envs-*.whl"))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    _see_running_site_packages(python)
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
                   check=True, timeout=600)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # without PYTHONPATH: a source checkout on it would shadow the installed wheel
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([str(python), "-c", CHECK], cwd=elsewhere, capture_output=True,
                          text=True, timeout=300, env=clean)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.startswith("ok")


CORE_IMPORTS = """
import json, sys
import gymnasium as gym, hopper_envs
for env_id in hopper_envs.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()
print(json.dumps(sorted({name.split(".")[0] for name in sys.modules})))
"""


def _requirement_closure(dist: str, extras: frozenset = frozenset()) -> set[str]:
    """Normalised names of ``dist`` and everything it requires (with ``extras``), as
    installed here; markers evaluated for this interpreter."""
    from importlib import metadata

    from packaging.requirements import Requirement
    from packaging.utils import canonicalize_name

    seen: set[str] = set()
    todo = [(dist, extras)]
    while todo:
        name, wanted = todo.pop()
        key = canonicalize_name(name)
        if (key, wanted) in seen:
            continue
        seen.add((key, wanted))
        for text in metadata.requires(name) or []:
            req = Requirement(text)
            envs = [{"extra": e} for e in wanted] or [{"extra": ""}]
            if req.marker is None or any(req.marker.evaluate(e) for e in envs):
                todo.append((req.name, frozenset(req.extras)))
    return {key for key, _ in seen}


def test_the_env_core_runs_on_its_declared_dependencies():
    """Making every env imports only the core's dependencies (no extra): e.g. Gymnasium's
    MujocoEnv imports imageio, which only ``gymnasium[mujoco]`` declares."""
    from importlib import metadata

    from packaging.utils import canonicalize_name

    def imported(script: str) -> set[str]:
        done = subprocess.run([sys.executable, "-c", script], capture_output=True,
                              text=True, timeout=300, cwd=ROOT)
        assert done.returncode == 0, done.stderr[-3000:]
        return set(json.loads(done.stdout.strip().splitlines()[-1]))

    # what the interpreter imports before any code (site hooks such as setuptools') is not
    # the core's doing
    startup = imported("import json, sys; print(json.dumps(sorted({n.split('.')[0] "
                       "for n in sys.modules})))")
    modules = imported(CORE_IMPORTS) - startup
    owners = metadata.packages_distributions()
    used = {canonicalize_name(d) for m in modules for d in owners.get(m, ())}
    allowed = _requirement_closure("hopper_envs")
    assert used - allowed == set(), f"imported but not declared by the core: {used - allowed}"
