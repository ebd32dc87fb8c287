"""The percentile bootstrap over runs, used by the report's intervals and the figures' bands, and
the moving success rate of the comparison's curves.

>>> lo, hi = bootstrap_interval(np.array([[0.0], [1.0], [1.0], [1.0]]))
>>> bool(0.0 <= lo[0] <= 0.75 <= hi[0] <= 1.0)
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["bootstrap_interval", "bootstrap_ci", "moving_success_rate"]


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
    a = (1.0 - level) / 2.0
    return np.quantile(means, a, axis=0), np.quantile(means, 1.0 - a, axis=0)


def bootstrap_ci(values: np.ndarray, level: float = 0.95, resamples: int = 2000, seed: int = 0) -> tuple[float, float]:
    """The interval of :func:`bootstrap_interval` for one vector of per-run values."""
    lo, hi = bootstrap_interval(np.asarray(values, dtype=np.float64).reshape(-1, 1), level, resamples, seed)
    return float(lo[0]), float(hi[0])


def moving_success_rate(success: np.ndarray, window: int = 50) -> np.ndarray:
    """The success rate (percent) over the last ``window`` trials at each trial, mean over runs
    (``success[run, trial]``; the first ``window - 1`` trials over the trials so far)."""
    s = np.asarray(success, dtype=np.float64).mean(axis=0)
    c = np.concatenate([[0.0], np.cumsum(s)])
    k = np.arange(1, s.size + 1)
    lo = np.maximum(0, k - window)
    return 100.0 * (c[k] - c[lo]) / (k - lo)
