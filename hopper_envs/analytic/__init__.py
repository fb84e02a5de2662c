"""Analytic models from the source documents, corrected, each pinned to MuJoCo by a test."""

#: Gravity of the analytic models, m/s^2: the magnitude of MuJoCo's default
#: ``opt.gravity``, which every model in ``assets/`` keeps (``tests/test_models.py`` pins
#: it). Code that has a MuJoCo model reads the model's gravity through its physics
#: accessor (``gravity()``) instead.
GRAVITY = 9.81
