"""``python -m train --env ID --algo ppo|sac [--residual] --seed S --timesteps N``."""

from train.train import main

if __name__ == "__main__":
    main()
