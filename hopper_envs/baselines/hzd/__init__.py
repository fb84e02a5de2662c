"""Hybrid zero dynamics for RABBIT: the symbolic model (``derive``, ``model``), virtual
constraints and zero dynamics (``gait``), the gait optimisation (``design``), the Poincaré
return map (``poincare``) and the baseline controller (``controller``)."""
