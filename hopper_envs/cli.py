"""The ``hopper-envs`` command: ``hopper-envs train ...`` and ``hopper-envs eval ...``
(with ``eval bench``, ``eval select`` and ``eval curves``), the same tools and flags as
``python -m hopper_envs.train`` and ``python -m hopper_envs.eval`` (and, from a source
checkout, ``python -m train`` and ``python -m eval``).

An installed console script runs the suite's own modules from any folder, so a user's own
``train.py`` or ``eval.py`` in the working directory is never run in their place.
"""

from __future__ import annotations

import sys

USAGE = """usage: hopper-envs {train,eval} ...

  hopper-envs train --env ID --algo ppo|sac [--residual] ...   train a policy
  hopper-envs eval [--env ID] [--policy ...] ...                evaluate baselines and policies
  hopper-envs eval bench|select|curves ...                      benchmark, model selection,
                                                                learning curves

Each takes --help."""


def main(argv: list[str] | None = None) -> int:
    """Run ``hopper-envs`` with ``argv`` (default: ``sys.argv[1:]``)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command, rest = (argv[0], argv[1:]) if argv else (None, [])
    if command == "train":
        from hopper_envs.train.train import main as train

        train(rest)
        return 0
    if command == "eval":
        from hopper_envs.eval.__main__ import main as evaluate

        return evaluate(rest)
    print(USAGE, file=sys.stdout if command in ("-h", "--help") else sys.stderr)
    return 0 if command in ("-h", "--help") else 2


if __name__ == "__main__":
    sys.exit(main())
