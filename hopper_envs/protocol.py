"""The evaluation protocol: which seeds serve which purpose, and how figures are reported.

Every episode seed belongs to one split, and each command checks that its seeds stay in
the split it serves:

* ``train`` (0-4999): training runs (``python -m train --seed``, with the seeds of its
  sub-envs, ``seed + i``);
* ``validation`` (5000-9999): the evaluations during training and model selection
  (``python -m train.select``), which never look at test seeds;
* ``test`` (10000 up): the reported figures (``python -m eval``, its default split).

A figure is reported with its 95 % bootstrap confidence interval over episodes
(``bootstrap_ci``), and model selection ranks by ``rank_key``: success rate first, then
falls, then the task's headline metric.
"""

from __future__ import annotations

import math

import numpy as np

#: each split's seeds, ``[first, end)``
SPLITS = {"train": (0, 5000), "validation": (5000, 10_000), "test": (10_000, 2**32)}
#: resamples of the bootstrap (percentile method; the generator is seeded, so the intervals
#: are the same on every run)
BOOTSTRAP_RESAMPLES = 2000
CONFIDENCE = 0.95


def first_seed(split: str) -> int:
    return SPLITS[check_split(split)][0]


def check_split(split: str) -> str:
    if split not in SPLITS:
        raise ValueError(f"split={split!r}: unknown; known: {list(SPLITS)}")
    return split


def check_seeds(split: str, first: int, count: int, name: str = "seed") -> None:
    """``ValueError`` naming ``name`` unless seeds ``first .. first + count - 1`` all lie in
    ``split``."""
    lo, end = SPLITS[check_split(split)]
    if not (lo <= first and first + count <= end):
        last = first + count - 1
        raise ValueError(
            f"{name}={first}: seeds {first}..{last} leave the {split} seeds {lo}..{end - 1} "
            "(training below 5000, validation 5000-9999, test from 10000)")


def bootstrap_ci(values, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``values`` (NaNs dropped;
    ``(nan, nan)`` for fewer than two values), from a generator seeded with 0."""
    from scipy.stats import bootstrap

    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size < 2:
        return (math.nan, math.nan)
    if np.all(x == x[0]):
        return (float(x[0]), float(x[0]))
    result = bootstrap((x,), np.mean, confidence_level=confidence,
                       n_resamples=BOOTSTRAP_RESAMPLES, method="percentile",
                       random_state=np.random.default_rng(0))
    return (float(result.confidence_interval.low), float(result.confidence_interval.high))


def rank_key(summary: dict, headline: tuple[str, str]) -> tuple:
    """Sort key of model selection (smallest first): the highest success rate, then the
    fewest falls, then the best headline metric (``TaskSpec.headline``: key and
    ``"lower"``/``"higher"``; a NaN metric ranks last)."""
    key, direction = headline
    value = summary.get(key, math.nan)
    value = math.inf if value is None or math.isnan(value) else \
        (value if direction == "lower" else -value)
    return (-summary["success_rate"], summary.get("falls", 0.0), value)
