"""A non-editable install (a wheel in a fresh venv, outside the repo) can gym.make every env."""

import json
import os
import site
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import sys, gymnasium as gym, hopper_envs
assert "site-packages" in hopper_envs.__file__, hopper_envs.__file__
from hopper_envs._assets import assets_root
assert "site-packages" in str(assets_root()), assets_root()
from hopper_envs.baselines import make_baseline
for env_id in hopper_envs.ENV_IDS:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    if hopper_envs.tasks.task(env_id).baseline:
        controller = make_baseline(env_id, env.unwrapped)
        controller.reset()
        env.step(controller.act(env.unwrapped))
from hopper_envs.baselines.hzd.gait import load_gaits
assert len(load_gaits()) >= 3 and "site-packages" in str(load_gaits.__code__.co_filename)
print("ok", len(hopper_envs.ENV_IDS))
"""

#: a user's project folder: its own ``train.py``, ``eval.py`` and ``baselines/`` package,
#: each of which says so if it is ever run
USER_FILES = {"train.py": "print('the user own train.py ran')\n",
              "eval.py": "print('the user own eval.py ran')\n",
              "baselines/__init__.py": "print('the user own baselines ran')\n"}
#: a run folder shipped before 0.2, whose model.zip pickles ``train.features``
OLD_RUN = "hopper_envs/eval/policies/TailReorient3D-v0/dagger_residual/seed_0"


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


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The wheel and sdist of the checkout (``python -m build``), and the wheel installed in
    a fresh venv that sees this interpreter's dependencies: ``(dist, python, bin)``."""
    tmp = tmp_path_factory.mktemp("install")
    dist = tmp / "dist"
    done = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir",
                           str(dist), str(ROOT)], capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-3000:]
    wheel = next(dist.glob("hopper_envs-*.whl"))
    env_dir = tmp / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    _see_running_site_packages(python)
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", str(wheel)],
                   check=True, timeout=600)
    return dist, python, env_dir / "bin"


def _clean_env() -> dict:
    """The environment without PYTHONPATH: a source checkout on it would shadow the wheel."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}


def test_the_distributions_pass_twine_check(built):
    dist, _, _ = built
    files = sorted(str(p) for p in dist.iterdir())
    assert any(f.endswith(".whl") for f in files) and any(f.endswith(".tar.gz") for f in files)
    done = subprocess.run([sys.executable, "-m", "twine", "check", "--strict", *files],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]


def test_the_wheel_installs_the_package_name_alone(built):
    """No top-level ``train``, ``eval`` or ``baselines``: only ``hopper_envs`` and its
    metadata, so nothing of the wheel collides with a user's own files."""
    dist, _, _ = built
    wheel = next(dist.glob("hopper_envs-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    tops = {name.split("/")[0] for name in names}
    assert {t for t in tops if not t.endswith(".dist-info")} == {"hopper_envs"}, tops
    for must in ("hopper_envs/baselines/__init__.py", "hopper_envs/train/cli.py",
                 "hopper_envs/eval/__main__.py", "hopper_envs/train/hyperparams/ppo.yml",
                 f"{OLD_RUN}/model.zip", "hopper_envs/_assets_data/rabbit/rabbit.xml"):
        assert must in names, must
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    assert "hopper-envs = hopper_envs.cli:main" in zipfile.ZipFile(wheel).read(
        entry_points).decode()


def test_the_wheel_makes_every_env_and_runs_its_baseline(built, tmp_path):
    _, python, _ = built
    done = subprocess.run([str(python), "-c", CHECK], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, env=_clean_env())
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.startswith("ok")


def test_the_commands_run_the_suite_beside_a_users_own_files(built, tmp_path):
    """In a folder with its own ``train.py``, ``eval.py`` and ``baselines/``, the
    ``hopper-envs`` command and ``python -m hopper_envs.train|eval`` run the suite's tools,
    and an evaluation of a run shipped before 0.2 loads it under its new names."""
    _, python, bin_dir = built
    for name, text in USER_FILES.items():
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text(text)
    site = subprocess.run([str(python), "-c", "import hopper_envs, pathlib; "
                           "print(pathlib.Path(hopper_envs.__file__).parents[1])"],
                          cwd=tmp_path, capture_output=True, text=True, env=_clean_env(),
                          check=True).stdout.strip()
    commands = [[str(bin_dir / "hopper-envs"), "train", "--help"],
                [str(bin_dir / "hopper-envs"), "eval", "bench", "--help"],
                [str(python), "-m", "hopper_envs.train", "--help"],
                [str(bin_dir / "hopper-envs"), "eval", "--env", "hopper_envs/TailReorient3D-v0",
                 "--policy", str(Path(site, OLD_RUN)), "--episodes", "1", "--no-progress",
                 "--json", str(tmp_path / "old.json")]]
    for command in commands:
        done = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True,
                              timeout=600, env=_clean_env())
        out = done.stdout + done.stderr
        assert done.returncode == 0, (command, out[-3000:])
        assert "the user own" not in out, (command, out[-3000:])
        assert "usage:" in out or "old.json" in " ".join(command), (command, out[-2000:])
    record = json.loads((tmp_path / "old.json").read_text())
    assert len(record[0]["episodes"]) == 1 and record[0]["policy"], record


def test_the_old_names_are_a_last_resort(built, tmp_path):
    """Beside the wheel, ``baselines.residual`` (an rl-zoo ``config.yml`` of 0.1) imports
    the suite's module where the user has no ``baselines`` of their own, and the user's
    own where they do."""
    _, python, _ = built
    old = ("import hopper_envs, baselines.residual as old, hopper_envs.baselines.residual as "
           "new; assert old is new and old.BaselineResidual is new.BaselineResidual; "
           "print('aliased')")
    done = subprocess.run([str(python), "-c", old], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, env=_clean_env())
    assert done.returncode == 0 and "aliased" in done.stdout, done.stderr[-3000:]
    (tmp_path / "baselines").mkdir()
    (tmp_path / "baselines" / "__init__.py").write_text(USER_FILES["baselines/__init__.py"])
    mine = "import hopper_envs, baselines; print(baselines.__file__)"
    done = subprocess.run([str(python), "-c", mine], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, env=_clean_env())
    assert done.returncode == 0, done.stderr[-3000:]
    assert "the user own baselines ran" in done.stdout
    assert str(tmp_path / "baselines") in done.stdout, done.stdout


def test_an_old_run_folder_loads_beside_a_users_own_train_module(monkeypatch):
    """``train.features`` in a model.zip of before 0.2 resolves to
    ``hopper_envs.train.features`` while it loads, even where the user has a module called
    ``train`` of their own, which is back in place afterwards."""
    import types

    from hopper_envs.train.features import ObservationSubset
    from hopper_envs.train.loading import load_policy

    users = types.ModuleType("train")
    monkeypatch.setitem(sys.modules, "train", users)
    monkeypatch.delitem(sys.modules, "train.features", raising=False)
    policy = load_policy(ROOT / OLD_RUN)
    assert isinstance(policy.model.policy.pi_features_extractor, ObservationSubset)
    assert sys.modules["train"] is users and "train.features" not in sys.modules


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


#: distributions a declared dependency imports when they happen to be installed, and runs
#: without: glfw (mujoco's) takes cffi (and its pycparser) if present, which the dev
#: extra's twine brings in through cryptography
OPTIONAL_IMPORTS = {"cffi", "pycparser"}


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
    allowed = _requirement_closure("hopper_envs") | OPTIONAL_IMPORTS
    assert used - allowed == set(), f"imported but not declared by the core: {used - allowed}"
