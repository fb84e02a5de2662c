"""``python -m eval [bench|select|curves] ...``: evaluation (default), the steps/s
benchmark, model selection on the validation seeds, or training runs' learning curves."""

import os
import sys

# Evaluation renders off-screen (videos, filmstrips): default to EGL unless told otherwise.
os.environ.setdefault("MUJOCO_GL", "egl")
# A learned policy infers one small batch per step: torch's intra-op threads give nothing at
# these sizes (the actions are the same, bit for bit) and, with the cores busy, made
# evaluation several times slower. One thread unless told otherwise (read when torch loads).
os.environ.setdefault("OMP_NUM_THREADS", "1")

if __name__ == "__main__":
    if sys.argv[1:2] == ["bench"]:
        from eval.bench import main

        sys.exit(main(sys.argv[2:]))
    if sys.argv[1:2] == ["select"]:
        from eval.select import main

        sys.exit(main(sys.argv[2:]))
    if sys.argv[1:2] == ["curves"]:
        from eval.curves import main

        sys.exit(main(sys.argv[2:]))
    from eval.evaluate import main

    sys.exit(main())
