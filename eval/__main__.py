"""``python -m eval [bench] ...``: evaluation (default) or the steps/s benchmark."""

import os
import sys

# Evaluation renders off-screen (videos, filmstrips): default to EGL unless told otherwise.
os.environ.setdefault("MUJOCO_GL", "egl")

if __name__ == "__main__":
    if sys.argv[1:2] == ["bench"]:
        from eval.bench import main

        sys.exit(main(sys.argv[2:]))
    from eval.evaluate import main

    sys.exit(main())
