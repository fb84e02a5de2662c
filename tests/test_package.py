"""The package as an index shows and installs it: ``python -m build`` gives a wheel and an
sdist that ``twine check`` passes, the long description (the README) has only absolute
links, each to a file the repository has, and the wheel, installed in a fresh venv and run
from outside the checkout, makes every env, runs every baseline, reads its hyperparameter
files and evaluates a shipped policy (the package data: models, gaits, shipped policies,
hyperparameters)."""

import importlib.util
import os
import re
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from test_install import _see_running_site_packages

ROOT = Path(__file__).resolve().parents[1]
REPO = "https://github.com/hopper-envs/hopper_envs/blob/main/"
RAW = "https://raw.githubusercontent.com/hopper-envs/hopper_envs/main/"

CHECK = """
import gymnasium as gym, hopper_envs
from hopper_envs.baselines import make_baseline
from hopper_envs.train.train import load_hyperparams
from hopper_envs.eval.evaluate import main
assert "site-packages" in hopper_envs.__file__, hopper_envs.__file__
for env_id in hopper_envs.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    controller = make_baseline(env_id, env.unwrapped)
    env.step(controller.act(env.unwrapped))
    assert load_hyperparams("ppo", env_id) and load_hyperparams("ppo", env_id, residual=True)
assert main(["--env", "hopper_envs/TailReorient3D-v0", "--policy", "shipped",
             "--episodes", "1", "--no-progress"]) == 0
print("ok", len(hopper_envs.ENV_IDS))
"""


def test_readme_links_are_absolute_and_name_files_that_exist():
    """PyPI renders the README as the long description: a relative link would be broken
    there, so every link and image is absolute, and those into this repository name a file
    it has."""
    text = (ROOT / "README.md").read_text()
    targets = re.findall(r"\]\(([^)\s]+)\)", text) + re.findall(r'src="([^"]+)"', text)
    assert targets
    for target in targets:
        assert target.startswith("https://"), f"README.md: relative link {target!r}"
        for prefix in (REPO, RAW):
            if target.startswith(prefix):
                path = target[len(prefix):].split("#")[0]
                assert (ROOT / path).exists(), f"README.md: {target} names no file here"


@pytest.fixture(scope="module")
def dists(tmp_path_factory):
    for module in ("build", "twine", "hatchling"):
        if importlib.util.find_spec(module) is None:
            pytest.skip(f"{module} is not installed: the built package is not checked")
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out),
                    str(ROOT)], check=True, capture_output=True, timeout=900)
    return sorted(out.iterdir())


def test_build_gives_a_wheel_and_an_sdist_that_twine_passes(dists):
    names = [d.name for d in dists]
    assert any(n.endswith(".whl") for n in names) and any(n.endswith(".tar.gz") for n in names)
    check = subprocess.run([sys.executable, "-m", "twine", "check", "--strict",
                            *map(str, dists)], capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stdout + check.stderr


def test_the_wheel_runs_envs_baselines_and_a_shipped_policy(dists, tmp_path):
    wheel = next(d for d in dists if d.name.endswith(".whl"))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    _see_running_site_packages(python)
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
                   check=True, timeout=600)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    clean = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([str(python), "-c", CHECK], cwd=elsewhere, capture_output=True,
                          text=True, timeout=600, env={**clean, "MUJOCO_GL": "egl"})
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip().splitlines()[-1].startswith("ok")
