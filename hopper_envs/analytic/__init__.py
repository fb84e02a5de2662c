"""Analytic models from the source documents, corrected, each pinned to MuJoCo by a test."""
