"""``python -m hopper_envs.train --env ID --algo ppo|sac [--residual] --seed S --timesteps N``
(``hopper-envs train ...``; ``python -m train ...`` from a checkout)."""

from hopper_envs.train.cli import main

if __name__ == "__main__":
    main()
