"""Across-seed statistics of the learning benchmarks: interquartile mean and bootstrap intervals, from scipy.

The interquartile mean (IQM) is the mean of the middle 50 % of the values,
``scipy.stats.trim_mean(values, 0.25)`` (``floor(n / 4)`` values cut from each end; for 5
seeds, the mean of the middle 3): robust to one outlying seed and less coarse than the median
(Agarwal et al., 2021, "Deep RL at the edge of the statistical precipice"). Intervals are
``scipy.stats.bootstrap`` percentile intervals over seeds.

>>> iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0]))
2.0
>>> low, high = bootstrap_ci(np.array([1.0, 1.0, 1.0]), np.mean)
>>> (low, high)
(1.0, 1.0)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import stats


def iqm(values: np.ndarray, axis: int = 0) -> np.ndarray | float:
    """Interquartile mean along ``axis`` (NaNs are not allowed: a missing seed is an error).

    :param values: one value per seed along ``axis``
    :param axis: the seeds' axis
    :return: a float for 1-d input, else an array
    """
    values = np.asarray(values, dtype=float)
    if np.isnan(values).any():
        raise ValueError("iqm got NaN values")
    result = stats.trim_mean(values, 0.25, axis=axis)
    return float(result) if np.ndim(result) == 0 else np.asarray(result)


def bootstrap_ci(
    values: np.ndarray,
    statistic: Callable[..., np.ndarray | float] = iqm,
    confidence: float = 0.95,
    n_resamples: int = 2000,
    seed: int = 0,
) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Percentile bootstrap interval of ``statistic`` over the first axis (the seeds).

    :param values: shape ``(n_seeds,)`` or ``(n_seeds, n_points)``
    :param statistic: called as ``statistic(sample, axis=...)``
    :param confidence: confidence level
    :param n_resamples: bootstrap resamples of the seeds
    :param seed: seeds the resampling
    :return: the interval's ends, each of the shape of one statistic
    """
    values = np.asarray(values, dtype=float)
    if np.ptp(values, axis=0).max() == 0:  # every seed equal: scipy warns of a degenerate distribution
        point = np.asarray(statistic(values, axis=0))
        return (float(point), float(point)) if point.ndim == 0 else (point, point)
    result = stats.bootstrap(
        (values,),
        lambda sample, axis: statistic(sample, axis=axis),
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        vectorized=True,
        axis=0,
        rng=np.random.default_rng(seed),
    )
    low, high = result.confidence_interval
    if np.ndim(low) == 0:
        return float(low), float(high)
    return np.asarray(low), np.asarray(high)
