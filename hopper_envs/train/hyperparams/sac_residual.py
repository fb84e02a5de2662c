"""rl-baselines3-zoo config: SAC as a residual on each env's analytic baseline.

    python -m rl_zoo3.train --algo sac --env hopper_envs/VerticalHop-v0 \
        --gym-packages hopper_envs -conf train/hyperparams/sac_residual.py

The numbers live in sac.yml (the env's block and its ``residual:`` entry); zoo ``exec``s
this file and reads ``hyperparams``.
"""

from hopper_envs.train.zoo import zoo_hyperparams

hyperparams = zoo_hyperparams("sac")
