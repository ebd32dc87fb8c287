"""The resampling of somrl, in one module: the percentile bootstrap over runs, used by the report's
intervals and the figures' bands, and the stratified bootstrap of any statistic, used by the
comparison; both read their intervals off the resamples with :func:`percentile_interval`. Also
the interquartile mean and the moving success rate of the comparison's curves.

>>> lo, hi = bootstrap_interval(np.array([[0.0], [1.0], [1.0], [1.0]]))
>>> bool(0.0 <= lo[0] <= 0.75 <= hi[0] <= 1.0)
True
>>> stratified_bootstrap([np.zeros(3), np.ones(3)], statistic=np.mean, reps=200)
(0.5, 0.5)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from somrl.thesis import ULTIMATE_TRIALS

THRESHOLD = 0.8
"""The moving success rate (over the last :data:`~somrl.thesis.ULTIMATE_TRIALS` trials) that counts as learned:
the comparison's headline on the truck, the trials to 80 % (ours; :mod:`somrl.report.comparison`)."""

__all__ = ["THRESHOLD", "percentile_interval", "bootstrap_interval", "bootstrap_ci", "iqm", "stratified_bootstrap",
           "moving_success_rate"]


def percentile_interval(resampled: np.ndarray, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """The percentile interval over the resamples (axis 0) of ``resampled`` (resamples, ...), for
    each of its other entries: the ``(1 - level) / 2`` and ``(1 + level) / 2`` quantiles, linear (as
    rliable's). An entry with ``inf`` or ``nan`` among its resamples (runs that never reach a
    threshold) takes the nearest order statistics outward instead, since interpolating towards
    ``inf`` is undefined.

    >>> percentile_interval(np.array([[1.0, 1.0], [2.0, 2.0], [3.0, np.inf]]), level=0.5)
    (array([1.5, 1. ]), array([2.5, inf]))
    """
    x = np.asarray(resampled, dtype=np.float64)
    cols = x.reshape(x.shape[0], -1)
    a = (1.0 - level) / 2.0
    lo, hi = np.empty(cols.shape[1]), np.empty(cols.shape[1])
    finite = np.isfinite(cols).all(axis=0)
    for part, lower, higher in ((finite, "linear", "linear"), (~finite, "lower", "higher")):
        if part.any():
            lo[part] = np.quantile(cols[:, part], a, axis=0, method=lower)
            hi[part] = np.quantile(cols[:, part], 1.0 - a, axis=0, method=higher)
    return lo.reshape(x.shape[1:])[()], hi.reshape(x.shape[1:])[()]


def bootstrap_interval(values: np.ndarray, level: float = 0.95, resamples: int = 2000, seed: int = 0
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Percentile bootstrap interval of the mean over runs, for each column of ``values``
    (runs, k). Each resample draws the runs with replacement (seeded), as one multinomial count
    vector applied to every column, so the columns are resampled together."""
    x = np.asarray(values, dtype=np.float64)
    runs = x.shape[0]
    if runs < 2:
        m = x.mean(axis=0) if runs else np.full(x.shape[1:], np.nan)
        return m, m
    rng = np.random.default_rng(seed)
    counts = rng.multinomial(runs, np.full(runs, 1.0 / runs), size=resamples).astype(np.float64)
    means = (counts @ x) / runs  # (resamples, k)
    return percentile_interval(means, level)


def bootstrap_ci(values: np.ndarray, level: float = 0.95, resamples: int = 2000, seed: int = 0) -> tuple[float, float]:
    """The interval of :func:`bootstrap_interval` for one vector of per-run values."""
    lo, hi = bootstrap_interval(np.asarray(values, dtype=np.float64).reshape(-1, 1), level, resamples, seed)
    return float(lo[0]), float(hi[0])


def iqm(x: np.ndarray, axis: int | None = None):
    """The interquartile mean: the mean of the middle 50 % (``inf`` where that includes ``inf``); of all
    of ``x`` (a float), or along ``axis`` (an array: each row's, in one call)."""
    from scipy.stats import trim_mean

    if axis is not None:
        return trim_mean(np.asarray(x, dtype=np.float64), 0.25, axis=axis)
    x = np.asarray(x, dtype=np.float64).ravel()
    return math.nan if x.size == 0 else float(trim_mean(x, 0.25))


def stratified_bootstrap(strata: Sequence[np.ndarray], statistic: Callable[[np.ndarray], float] = iqm,
                         reps: int = 2000, level: float = 0.95, seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval (:func:`percentile_interval`) of ``statistic`` over the runs of
    every stratum together, each stratum resampled with replacement within itself (seeded)."""
    rng = np.random.default_rng(seed)
    strata = [np.asarray(s, dtype=np.float64).ravel() for s in strata]
    samples = [np.concatenate([s[rng.integers(0, s.size, s.size)] for s in strata]) for _ in range(reps)]
    if statistic is iqm and samples and samples[0].size:
        # every resample's IQM in one call: row by row the same partition and the same sum as iqm's,
        # so the same values, 13 s faster on a comparison's 10 intervals (scipy's per-call overhead)
        stats = iqm(np.stack(samples), axis=1)
    else:
        stats = np.array([statistic(x) for x in samples], dtype=np.float64)
    lo, hi = percentile_interval(stats, level)
    return float(lo), float(hi)


def moving_success_rate(success: np.ndarray, window: int = ULTIMATE_TRIALS) -> np.ndarray:
    """The success rate (percent) over the last ``window`` trials at each trial (by default the
    ultimate rate's window, :data:`somrl.thesis.ULTIMATE_TRIALS`), mean over runs
    (``success[run, trial]``; the first ``window - 1`` trials over the trials so far)."""
    s = np.asarray(success, dtype=np.float64).mean(axis=0)
    c = np.concatenate([[0.0], np.cumsum(s)])
    k = np.arange(1, s.size + 1)
    lo = np.maximum(0, k - window)
    return 100.0 * (c[k] - c[lo]) / (k - lo)
