"""``python -m hopper_envs.eval [bench|select|curves|benchmark|sweep] ...``
(``hopper-envs eval ...``; ``python -m eval ...`` from a checkout): evaluation (default), the steps/s benchmark, model
selection on the validation seeds, training runs' learning curves, the generated
learning benchmark page, or a robustness sweep over one realism parameter."""

import os
import sys

# Evaluation renders off-screen (videos, filmstrips): default to EGL unless told otherwise.
os.environ.setdefault("MUJOCO_GL", "egl")
# A learned policy infers one small batch per step: torch's intra-op threads give nothing at
# these sizes (the actions are the same, bit for bit) and, with the cores busy, made
# evaluation several times slower. One thread unless told otherwise (read when torch loads).
os.environ.setdefault("OMP_NUM_THREADS", "1")

SUBCOMMANDS = {"bench": "hopper_envs.eval.bench", "select": "hopper_envs.eval.select",
               "curves": "hopper_envs.eval.curves", "benchmark": "hopper_envs.eval.benchmark",
               "sweep": "hopper_envs.eval.sweep"}


def main(argv=None) -> int:
    """Run ``python -m eval`` with ``argv`` (default: ``sys.argv[1:]``)."""
    import importlib

    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] and argv[0] in SUBCOMMANDS:
        return importlib.import_module(SUBCOMMANDS[argv[0]]).main(argv[1:])
    from hopper_envs.eval.evaluate import main as evaluate

    return evaluate(argv)


if __name__ == "__main__":
    sys.exit(main())
