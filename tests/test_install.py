"""A non-editable install (a wheel in a fresh venv, outside the repo) can gym.make every env."""

import os
import subprocess
import sys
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
print("ok", len(hopper_envs.ENV_IDS))
"""


def test_wheel_ships_the_models(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist),
                    str(ROOT)], check=True, timeout=600)
    wheel = next(dist.glob("hopper_envs-*.whl"))
    env_dir = tmp_path / "venv"
    # dependencies come from the running interpreter; the package itself from the wheel
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
                   check=True, timeout=600)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # a PYTHONPATH pointing at a checkout (as when the suite runs from one) would shadow
    # the installed wheel: the check runs without it
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([str(python), "-c", CHECK], cwd=elsewhere, capture_output=True,
                          text=True, timeout=300, env=clean)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.startswith("ok")
