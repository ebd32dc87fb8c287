"""What a batch of runs gives back (:class:`BatchResult`) and the checks of its counts and seed,
shared by the batch runner (:mod:`somrl.runner.batch`) and the engines (:mod:`somrl.runner.engines`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from somrl.fields import check_integer
from somrl.learner.config import LearnerConfig
from somrl.learner.system import SystemArrays
from somrl.seeds import run_seeds
from somrl.thesis import ULTIMATE_TRIALS, ultimate_rates

__all__ = ["BatchResult", "check_count", "check_run_arguments"]


@dataclass
class BatchResult:
    """Outcomes of a batch: ``success[run, trial]`` (bool) and ``lengths[run, trial]`` (steps)."""

    task: str
    config: LearnerConfig
    seed: int
    success: np.ndarray
    lengths: np.ndarray
    first_system: SystemArrays | None = None
    compute_seconds: float | None = None  # the runs' compute time, summed (from an engine or a store)
    returns: np.ndarray | None = None  # returns[run, trial]: the sum of an environment's rewards (run_env)
    warnings: list[str] = field(default_factory=list)  # what the runs said while they went on (run_env)

    @property
    def runs(self) -> int:
        return self.success.shape[0]

    @property
    def trials(self) -> int:
        return self.success.shape[1]

    def success_rate_by_trial(self) -> np.ndarray:
        """Percent success on each trial, averaged over runs."""
        return 100.0 * self.success.mean(axis=0)

    def ultimate_success_rate(self, last: int = ULTIMATE_TRIALS) -> float:
        """Mean success over the last ``last`` trials of each run, averaged over runs, percent (§5.1)."""
        return float(ultimate_rates(self.success, last).mean())

    def block_rates(self, block: int = ULTIMATE_TRIALS) -> list[tuple[int, int, float]]:
        """``(first_trial, last_trial, percent)`` for consecutive blocks of trials (1-based); by default
        blocks of the ultimate rate's trials (§5.1), so that the last block of a run of a multiple of
        that many trials is its ultimate rate."""
        out = []
        for start in range(0, self.trials, block):
            stop = min(start + block, self.trials)
            out.append((start + 1, stop, float(100.0 * self.success[:, start:stop].mean())))
        return out

    def to_json(self, **extra) -> dict:
        """The batch as plain data, ``somrl train --json``'s schema: the summary (ultimate rate, the
        rates over blocks of :meth:`block_rates`, per-trial rate) and every run's outcomes (success as a string of 0/1 per run, trial
        lengths), with the config exactly (it rebuilds the same learner). ``extra`` fields go first."""
        return {**extra, "task": self.task, "version": self.config.version, "units": self.config.units,
                "runs": self.runs, "trials": self.trials, "seed": self.seed,
                "ultimate_success_rate": self.ultimate_success_rate(),
                "success_rate_by_block": [{"first": a, "last": b, "percent": r} for a, b, r in self.block_rates()],
                "success_rate_by_trial": self.success_rate_by_trial().tolist(),
                "success_by_run": ["".join("1" if b else "0" for b in row) for row in self.success],
                "lengths_by_run": self.lengths.tolist(), "mean_trial_length": float(self.lengths.mean()),
                **({} if self.returns is None else {"returns_by_run": self.returns.tolist()}),
                **({"warnings": list(self.warnings)} if self.warnings else {}),
                "config": self.config.to_dict()}

    @staticmethod
    def success_from_json(data: dict) -> np.ndarray:
        """``success[run, trial]`` from :meth:`to_json`'s data; ``ValueError`` if it is not that."""
        try:
            rows = data["success_by_run"]
            success = np.array([[c == "1" for c in r] for r in rows], dtype=bool)
        except (KeyError, TypeError):
            raise ValueError("not the JSON of a batch (BatchResult.to_json)") from None
        if success.ndim != 2 or success.size == 0:
            raise ValueError("not the JSON of a batch (BatchResult.to_json)")
        return success


def check_count(name: str, value) -> int:
    return check_integer(name, value, "an integer >= 1", lo=1)


def check_run_arguments(runs=None, trials=None, threads=None, seed=None) -> None:
    """The checks of :func:`run_batch` on its counts and seed (``None``: not given), for callers
    that want them before any other work, e.g. before they train anything."""
    for name, value in (("runs", runs), ("trials", trials), ("threads", threads)):
        if value is not None:
            check_count(name, value)
    if seed is not None:
        run_seeds(seed, 0)
