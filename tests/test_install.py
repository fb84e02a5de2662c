"""A non-editable install (a wheel in a fresh venv, outside the repo) can gym.make every env."""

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
from baselines.hzd.gait import load_gaits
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
