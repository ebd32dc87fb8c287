"""The real-robot experiment of §5.2, emulated, and the robot's noise sensitivity.

:func:`robot_experiment` is §5.2's protocol. Versions 1, 2, 5 and 6 of the 16-bit robot build
(:data:`somrl.learner.presets.ROBOT_SET`: integers, 16-bit words, every 5th state logged), at 8
units per input, each learn on the ``robot`` task (the cab's front 8 ft out and the robot's
noise, :mod:`somrl.tasks.noise`) for 150 trials per run. Each run is drawn as 10-trial block
means against the per-trial average of 100 simulated runs of 500 trials of the same version on
case 1 (Figures 5.31-5.42). The background is the same build on ``small-angles``, sensed
exactly.

:func:`noise_sensitivity` measures how the ultimate success rate (the last 50 trials, §5.1)
falls as one noise source grows, with every other source off. The magnitudes are multiples of
the source's reference magnitude (its robot default; one A/D count for the quantisation), and the runs have 500 trials so that "ultimate" means what it
means in the simulations.

Every run is a run of the batch runner, seeded as any other (:mod:`somrl.seeds`): the
robot's runs, the background and each sensitivity point use the seed given, and results do not
depend on the number of threads. Given a :class:`somrl.store.ResultStore`, each batch is a cell
of it, so an interrupted experiment resumes where it stopped and a repeated one reuses its cells.

The results are data: the report writes them (:mod:`somrl.report.robot`: an experiment's block
means, outcomes and summary, a sensitivity's points) and the plots draw them
(:func:`somrl.plots.curves.robot_experiment_result_figure`,
:func:`somrl.plots.curves.sensitivity_result_figures`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from somrl.fields import is_number
from somrl.learner.config import LearnerConfig
from somrl.learner.memory import HANDYBOARD_VERSIONS, memory_check, robot_version_check
from somrl.learner.presets import configure
from somrl.runner.batch import BatchResult, check_count, check_run_arguments
from somrl.runner.grid import compute_batches
from somrl.stats import bootstrap_ci
from somrl.tasks import (
    NO_NOISE,
    NOISE_SOURCES,
    REFERENCE,
    ROBOT_NOISE,
    Noise,
    Task,
    get_task,
    robot,
)
from somrl.thesis import ROBOT_UNITS, ULTIMATE_TRIALS, VERSIONS, ultimate_rates

__all__ = ["ROBOT_VERSIONS", "ROBOT_UNITS", "SIM_RUNS", "SIM_TRIALS", "LEVELS", "robot_configs", "check_robot_experiment", "check_sensitivity", "RobotExperiment",
           "robot_experiment", "Sensitivity", "noise_sensitivity", "sensitivity_magnitudes"]

ROBOT_VERSIONS = HANDYBOARD_VERSIONS
"""The versions the thesis ran on the robot (§5.2, §6.3.3: there was not enough memory for versions 3 and 4)."""
SIM_RUNS, SIM_TRIALS = 100, 500
"""The background of Figures 5.31-5.42: "the average success rate of 100 runs of 500 trials each in simulation"."""
LEVELS = (0.0, 1.0, 2.0, 4.0, 8.0)
"""The sensitivity's magnitudes, as multiples of each source's reference magnitude
(:data:`somrl.tasks.noise.REFERENCE`: its robot default, or one A/D count for the quantisation)."""


def robot_configs(versions: Sequence[int] = ROBOT_VERSIONS, units: int = ROBOT_UNITS, fields: dict | None = None,
                  check_memory: bool = True, thesis_versions: bool = True) -> dict[int, LearnerConfig]:
    """The robot build of each version on the robot task (:func:`somrl.learner.presets.configure`
    with ``build="robot"``), ``fields`` on top, checked: ``thesis_versions`` refuses the versions the
    thesis did not run on the robot (:func:`~somrl.learner.memory.robot_version_check`),
    ``check_memory`` what would not fit its 32 KB (:func:`~somrl.learner.memory.memory_check`)."""
    versions = tuple(dict.fromkeys(int(v) for v in versions))
    if not versions:
        raise ValueError(f"version: give at least one of {VERSIONS[0]}-{VERSIONS[-1]}")
    out = {}
    for v in versions:
        config = configure("robot", v, units, build="robot", **(fields or {}))
        if thesis_versions:
            robot_version_check(v)
        if check_memory:
            memory_check(config, 2)
        out[v] = config
    return out


@dataclass
class RobotExperiment:
    """The robot's runs and the simulated background of each version."""

    task: Task
    background_task: Task
    configs: dict[int, LearnerConfig]
    robot: dict[int, BatchResult]
    simulation: dict[int, BatchResult]
    seed: int
    block: int = 10

    @property
    def name(self) -> str:
        """The stem of the experiment's files: ``robot-experiment-v`` and its versions
        (``robot-experiment-v1256``)."""
        return "robot-experiment-v" + "".join(str(v) for v in sorted(self.robot))

    def block_means(self) -> list[dict]:
        """One row per version, run and block of ``block`` trials: the run's success rate (percent)
        and the background's mean over the same trials."""
        rows = []
        for v, r in self.robot.items():
            bg = 100.0 * self.simulation[v].success.mean(axis=0)
            for run in range(r.runs):
                for start in range(0, r.trials - self.block + 1, self.block):
                    stop = start + self.block
                    rows.append({"version": v, "run": run + 1, "first_trial": start + 1, "last_trial": stop,
                                 "robot_percent": float(100.0 * r.success[run, start:stop].mean()),
                                 "simulation_percent": float(bg[start:stop].mean())})
        return rows

    def summary(self) -> dict:
        """Per version: each run's success over its last 50 trials and over all its trials, and the
        background's success over the same trials and its ultimate rate (its last 50)."""
        out = {}
        for v, r in self.robot.items():
            sim = self.simulation[v].success
            out[v] = {"robot_last50_percent": [float(x) for x in ultimate_rates(r.success)],
                      "robot_all_percent": [float(100.0 * x) for x in r.success.mean(axis=1)],
                      "simulation_first_trials_percent": float(100.0 * sim[:, : r.trials].mean()),
                      "simulation_same_trials_last50_percent": float(ultimate_rates(sim[:, :r.trials]).mean()),
                      "simulation_ultimate_percent": float(ultimate_rates(sim).mean())}
        return out

    @staticmethod
    def check_trials(trials: int | None, sim_trials: int, block: int = 10) -> None:
        """The robot's runs must have 50 trials (its last 50 are reported) and whole blocks, and
        the background must cover them. ``trials=None``: the robot task's own (150, §5.2)."""
        trials = robot().trials if trials is None else check_count("trials", trials)
        sim_trials = check_count("sim_trials", sim_trials)
        if trials < max(ULTIMATE_TRIALS, block):
            raise ValueError(f"trials: the robot's runs need at least {max(ULTIMATE_TRIALS, block)} trials (their "
                             f"last {ULTIMATE_TRIALS} are reported), got {trials}")
        if sim_trials < trials:
            raise ValueError(f"sim_trials: the simulated runs must cover the robot's {trials} trials, got {sim_trials}")


def check_robot_experiment(versions: Sequence[int] = ROBOT_VERSIONS, runs: int = 3, units: int = ROBOT_UNITS,
                           seed: int = 0, trials: int | None = None, sim_runs: int = SIM_RUNS,
                           sim_trials: int = SIM_TRIALS, fields: dict | None = None, check_memory: bool = True,
                           thesis_versions: bool = True) -> dict[int, LearnerConfig]:
    """The checks of :func:`robot_experiment` on its arguments, for callers that want them before
    any other work (a store, a figure path); returns the configs (:func:`robot_configs`)."""
    check_run_arguments(runs=runs, seed=seed)
    check_count("sim_runs", sim_runs)
    RobotExperiment.check_trials(trials, sim_trials)
    return robot_configs(versions, units, fields, check_memory, thesis_versions)


def robot_experiment(versions: Sequence[int] = ROBOT_VERSIONS, runs: int = 3, units: int = ROBOT_UNITS,
                     seed: int = 0, noise: Noise = ROBOT_NOISE, trials: int | None = None,
                     sim_runs: int = SIM_RUNS, sim_trials: int = SIM_TRIALS, fields: dict | None = None,
                     threads: int | None = None, progress: Callable[[int], None] | None = None,
                     engine=None, store=None, check_memory: bool = True,
                     thesis_versions: bool = True) -> RobotExperiment:
    """§5.2's experiment: ``runs`` runs of each version on the robot (``trials``, default 150),
    and ``sim_runs`` simulated runs of ``sim_trials`` on small-angles behind them. Every argument
    is checked (:func:`check_robot_experiment`) before anything runs."""
    task = robot(noise)
    configs = check_robot_experiment(versions, runs, units, seed, trials, sim_runs, sim_trials, fields, check_memory,
                                     thesis_versions)
    versions = tuple(configs)
    background = get_task("small-angles")
    batches = [(task, configs[v], runs, trials, seed) for v in versions] + \
              [(background, configs[v], sim_runs, sim_trials, seed) for v in versions]
    results = compute_batches(batches, store, threads, progress, engine)
    n = len(versions)
    return RobotExperiment(task, background, configs, dict(zip(versions, results[:n])),
                           dict(zip(versions, results[n:])), int(seed))


@dataclass
class Sensitivity:
    """Ultimate success rate (percent) of each version at each magnitude of each source.

    ``rates[source][v]`` and ``intervals[source][v]`` ((levels, 2), 95 % bootstrap over runs)
    hold one entry per entry of ``magnitudes[source]``.
    """

    versions: tuple[int, ...]
    magnitudes: dict[str, np.ndarray]
    rates: dict[str, dict[int, np.ndarray]] = field(default_factory=dict)
    intervals: dict[str, dict[int, np.ndarray]] = field(default_factory=dict)
    runs: int = 0
    trials: int = 0
    seed: int = 0

    def rows(self) -> list[dict]:
        return [{"source": s, "magnitude": float(m), "version": v, "ultimate_percent": float(self.rates[s][v][i]),
                 "ci_low": float(self.intervals[s][v][i, 0]), "ci_high": float(self.intervals[s][v][i, 1])}
                for s, mags in self.magnitudes.items() for v in self.versions for i, m in enumerate(mags)]


def sensitivity_magnitudes(sources: Sequence[str], levels: Sequence[float]) -> dict[str, np.ndarray]:
    """The magnitudes of each source: ``levels`` times its :data:`somrl.tasks.noise.REFERENCE`
    (each checked against the source's limits)."""
    unknown = [s for s in sources if s not in NOISE_SOURCES]
    if unknown:
        raise ValueError(f"source: unknown noise source(s) {unknown}; allowed: {', '.join(NOISE_SOURCES)}")
    if not sources:
        raise ValueError(f"source: give at least one of {', '.join(NOISE_SOURCES)}")
    if not levels or not all(is_number(x) and x >= 0 for x in levels):
        raise ValueError(f"levels: must be numbers >= 0, got {list(levels)}")
    levels = sorted({float(x) for x in levels})
    out = {s: np.array([lv * getattr(REFERENCE, s) for lv in levels]) for s in sources}
    for s, mags in out.items():
        for m in mags:
            NO_NOISE.replace(**{s: float(m)})  # validates the magnitude
    return out


def check_sensitivity(versions: Sequence[int] = ROBOT_VERSIONS, sources: Sequence[str] = NOISE_SOURCES,
                      levels: Sequence[float] = LEVELS, runs: int = 50, trials: int = SIM_TRIALS,
                      units: int = ROBOT_UNITS, seed: int = 0, fields: dict | None = None, check_memory: bool = True,
                      thesis_versions: bool = True) -> tuple[dict[int, LearnerConfig], dict[str, np.ndarray]]:
    """The checks of :func:`noise_sensitivity` on its arguments, for callers that want them before
    any other work; returns the configs and the magnitudes (:func:`sensitivity_magnitudes`)."""
    check_run_arguments(runs=runs, trials=trials, seed=seed)
    magnitudes = sensitivity_magnitudes(sources, levels)
    return robot_configs(versions, units, fields, check_memory, thesis_versions), magnitudes


def noise_sensitivity(versions: Sequence[int] = ROBOT_VERSIONS, sources: Sequence[str] = NOISE_SOURCES,
                      levels: Sequence[float] = LEVELS, runs: int = 50, trials: int = SIM_TRIALS,
                      units: int = ROBOT_UNITS, seed: int = 0, fields: dict | None = None,
                      threads: int | None = None, progress: Callable[[int], None] | None = None,
                      engine=None, store=None, check_memory: bool = True,
                      thesis_versions: bool = True) -> Sensitivity:
    """Each source alone, at ``levels`` times its reference magnitude, on the robot task: the ultimate
    success rate of each version's robot build. Level 0 (every source off) is computed once."""

    configs, magnitudes = check_sensitivity(versions, sources, levels, runs, trials, units, seed, fields,
                                            check_memory, thesis_versions)
    versions = tuple(configs)
    noises: dict[Noise, None] = {}
    for s, mags in magnitudes.items():
        for m in mags:
            noises[NO_NOISE.replace(**{s: float(m)})] = None  # level 0 (every source off) once
    keys = [(nz, v) for nz in noises for v in versions]
    results = compute_batches([(robot(nz), configs[v], runs, trials, seed) for nz, v in keys], store, threads,
                              progress, engine)
    by = dict(zip(keys, results))
    out = Sensitivity(versions, magnitudes, runs=runs, trials=trials, seed=seed)
    for s, mags in magnitudes.items():
        out.rates[s], out.intervals[s] = {}, {}
        for v in versions:
            per_run = [ultimate_rates(by[(NO_NOISE.replace(**{s: float(m)}), v)].success) for m in mags]
            out.rates[s][v] = np.array([float(x.mean()) for x in per_run])
            out.intervals[s][v] = np.array([bootstrap_ci(x) for x in per_run])
    return out
