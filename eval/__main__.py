"""``python -m eval [bench] ...``: evaluation (default) or the steps/s benchmark."""

import sys

if __name__ == "__main__":
    if sys.argv[1:2] == ["bench"]:
        from eval.bench import main

        sys.exit(main(sys.argv[2:]))
    from eval.evaluate import main

    sys.exit(main())
