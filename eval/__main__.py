"""``python -m eval [bench|select] ...``: evaluation (default), the steps/s benchmark, or
model selection on the validation seeds."""

import os
import sys

# Evaluation renders off-screen (videos, filmstrips): default to EGL unless told otherwise.
os.environ.setdefault("MUJOCO_GL", "egl")

if __name__ == "__main__":
    if sys.argv[1:2] == ["bench"]:
        from eval.bench import main

        sys.exit(main(sys.argv[2:]))
    if sys.argv[1:2] == ["select"]:
        from eval.select import main

        sys.exit(main(sys.argv[2:]))
    from eval.evaluate import main

    sys.exit(main())
