"""Training of learned policies with stable-baselines3 (``python -m train``)."""
