"""Across-seed statistics of the learning benchmarks: interquartile mean and bootstrap intervals.

The interquartile mean (IQM) is the mean of the middle 50 % of the values (as
``scipy.stats.trim_mean(values, 0.25)``: ``floor(n / 4)`` values cut from each end; for 5 seeds,
the mean of the middle 3), robust to one outlying seed
and less coarse than the median (Agarwal et al., 2021, "Deep RL at the edge of the statistical
precipice"). Intervals are percentile bootstrap intervals over seeds.

>>> iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0]))
2.0
>>> low, high = bootstrap_ci(np.array([1.0, 1.0, 1.0]), np.mean)
>>> (low, high)
(1.0, 1.0)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def iqm(values: np.ndarray, axis: int = 0) -> np.ndarray | float:
    """Interquartile mean along ``axis`` (NaNs are not allowed: a missing seed is an error)."""
    values = np.asarray(values, dtype=float)
    if np.isnan(values).any():
        raise ValueError("iqm got NaN values")
    n_cut = values.shape[axis] // 4
    ordered = np.sort(values, axis=axis)
    kept = np.take(ordered, np.arange(n_cut, values.shape[axis] - n_cut), axis=axis)
    result = kept.mean(axis=axis)
    return float(result) if np.ndim(result) == 0 else result


def bootstrap_ci(
    values: np.ndarray,
    statistic: Callable[..., np.ndarray | float] = iqm,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Percentile bootstrap interval of ``statistic`` over the first axis (the seeds).

    ``values`` has shape ``(n_seeds,)`` or ``(n_seeds, n_points)``; the interval has the shape of
    one statistic. Seeds are resampled with replacement ``n_resamples`` times.
    """
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    indices = rng.integers(0, len(values), size=(n_resamples, len(values)))
    samples = np.stack([np.asarray(statistic(values[i], axis=0)) for i in indices])
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(samples, [tail, 100 - tail], axis=0)
    if np.ndim(low) == 0:
        return float(low), float(high)
    return low, high
