"""The ``hopper-envs`` command: ``hopper-envs train ...`` and ``hopper-envs eval ...``
(with ``eval bench``, ``eval select`` and ``eval curves``), the same tools and flags as
``python -m hopper_envs.train`` and ``python -m hopper_envs.eval`` (and, from a source
checkout, ``python -m train`` and ``python -m eval``).

An installed console script runs the suite's own modules from any folder, so a user's own
``train.py`` or ``eval.py`` in the working directory is never run in their place.
"""

from __future__ import annotations

import argparse
import sys

from hopper_envs.tasks import load_reference

#: each command's words -> ``"module:function"`` of its parser (``build_parser()``)
PARSERS = {
    ("train",): "hopper_envs.train.cli:build_parser",
    ("eval",): "hopper_envs.eval.evaluate:build_parser",
    ("eval", "bench"): "hopper_envs.eval.bench.cli:build_parser",
    ("eval", "select"): "hopper_envs.eval.select:build_parser",
    ("eval", "curves"): "hopper_envs.eval.curves:build_parser",
    ("eval", "benchmark"): "hopper_envs.eval.benchmark:build_parser",
    ("eval", "sweep"): "hopper_envs.eval.sweep:build_parser",
}

USAGE = """usage: hopper-envs {train,eval} ...

  hopper-envs train --env ID --algo ppo|sac [--residual] ...   train a policy
  hopper-envs eval [--env ID] [--policy ...] ...                evaluate baselines and policies
  hopper-envs eval bench|select|curves|benchmark|sweep ...      speed benchmark, model
                                                                selection, learning curves,
                                                                the learning benchmark page,
                                                                a robustness sweep

Each takes --help."""


def command_parser(argv: list[str]) -> tuple[argparse.ArgumentParser, list[str]]:
    """The real parser of the command ``argv`` names (``["eval", "bench", ...]``) and the
    arguments it parses; ``ValueError`` names a first word that is no command."""
    words = tuple(argv[:2]) if tuple(argv[:2]) in PARSERS else tuple(argv[:1])
    if words not in PARSERS:
        raise ValueError(f"{' '.join(argv[:1])!r}: not a command; commands: "
                         f"{sorted(' '.join(w) for w in PARSERS)}")
    return load_reference(PARSERS[words])(), list(argv[len(words):])


def parse_command(argv: list[str]) -> argparse.Namespace:
    """Parse a command line as ``hopper-envs`` (or ``python -m train|eval``) would, with its
    real parser and exact flag names (argparse's prefix matching is off), without running
    it: what the docs' tests check every documented command with. An unknown command is a
    ``ValueError``; a bad flag or value exits as the parser does (``SystemExit``)."""
    parser, rest = command_parser(list(argv))
    parser.allow_abbrev = False
    return parser.parse_args(rest)


def main(argv: list[str] | None = None) -> int:
    """Run ``hopper-envs`` with ``argv`` (default: ``sys.argv[1:]``)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command, rest = (argv[0], argv[1:]) if argv else (None, [])
    if command == "train":
        from hopper_envs.train.cli import main as train

        train(rest)
        return 0
    if command == "eval":
        from hopper_envs.eval.__main__ import main as evaluate

        return evaluate(rest)
    print(USAGE, file=sys.stdout if command in ("-h", "--help") else sys.stderr)
    return 0 if command in ("-h", "--help") else 2


if __name__ == "__main__":
    sys.exit(main())
