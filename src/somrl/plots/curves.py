"""Learning curves: success rate against trial, averaged over runs (Figures 5.3-5.30).

The ``*_result_figure(s)`` functions draw the runner's results as they are (a comparison, the robot
experiment, the noise sensitivity: :mod:`somrl.runner.compare`, :mod:`somrl.runner.robot`) into a
folder, named as the result names its files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from somrl.fields import check_integer
from somrl.plots import save_figure
from somrl.stats import THRESHOLD, bootstrap_interval, moving_success_rate
from somrl.tasks import NOISE_UNITS, ROBOT_NOISE
from somrl.thesis import (
    CASE_NAMES,
    ROBOT_UNITS,
    ULTIMATE_TRIALS,
    VERSION_NAMES,
    VERSIONS,
    cell_position,
    thesis_values,
    ultimate_rates,
)

__all__ = ["learning_curve_pages", "six_panel_page", "single_curve_figure", "bootstrap_band", "robot_run_figure",
           "robot_experiment_figure", "sensitivity_figure", "comparison_figure", "sizes_figure",
           "comparison_result_figure", "robot_experiment_result_figure", "sensitivity_result_figures"]

LAYOUT = {v: ((v - 1) // 2, (v - 1) % 2) for v in VERSIONS}
"""The panel (row, column) of each version: Table 5.1's layout, a row per partitioning, a column per response."""
NAMES = VERSION_NAMES


def bootstrap_band(success: np.ndarray, level: float = 0.95, resamples: int = 1000, seed: int = 0):
    """Per-trial bootstrap band (percent) of the mean over runs of ``success`` (runs, trials)."""
    lo, hi = bootstrap_interval(100.0 * np.asarray(success, dtype=np.float64), level, resamples, seed)
    return lo, hi


def six_panel_page(curves: dict[int, np.ndarray], title: str, path: Path, thesis: dict[int, float] | None = None) -> Path:
    """One page of six panels in the layout of Table 5.1; ``curves[v]`` is (runs, trials) success."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.5, 10.0), dpi=100)
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 2, sharex=True, sharey=True)
    for v, (r, c) in LAYOUT.items():
        ax = axes[r, c]
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
        if r == 2:  # every panel of the bottom row and the left column, computed or not
            ax.set_xlabel("trial")
        if c == 0:
            ax.set_ylabel("success rate (%)")
        if v not in curves:
            ax.text(0.5, 0.5, "not computed", ha="center", va="center", transform=ax.transAxes, color="grey")
            ax.set_title(f"{v}. {NAMES[v]}", fontsize=9)
            continue
        s = np.asarray(curves[v], dtype=np.float64)
        trials = np.arange(1, s.shape[1] + 1)
        lo, hi = bootstrap_band(s)
        ax.fill_between(trials, lo, hi, color="#1f5fa8", alpha=0.25, lw=0)
        ax.plot(trials, 100 * s.mean(axis=0), lw=0.8, color="#1f5fa8")
        ult = float(ultimate_rates(s).mean())
        label = f"{v}. {NAMES[v]}  ({ult:.1f} %"
        if thesis and v in thesis:
            label += f"; thesis {thesis[v]:.1f} %"
            ax.axhline(thesis[v], color="#c0392b", lw=0.8, ls="--")
        ax.set_title(label + ")", fontsize=9)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return save_figure(fig, path)


def learning_curve_pages(cells, out_dir: Path, fmt: str = "png", only: tuple[int, int] | None = None,
                         path: Path | None = None) -> list[Path]:
    """One page per experiment set (case, units) found among ``cells`` (or just ``only``, to ``path``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    thesis = thesis_values()
    sets: dict[tuple[int, int], dict[int, np.ndarray]] = {}
    runs: dict[tuple[int, int], int] = {}
    for c in cells:
        case, units, version = cell_position(c)
        sets.setdefault((case, units), {})[version] = c.success
        runs[(case, units)] = c.request.runs
    pages = []
    for (case, units), curves in sorted(sets.items()):
        if only is not None and (case, units) != only:
            continue
        th = {v: thesis[(case, units, v)] for v in VERSIONS if (case, units, v) in thesis}
        title = (f"Case {case} ({CASE_NAMES.get(case, '')}), {units} units per dimension\n"
                 f"success rate vs trial: mean of {runs[(case, units)]} runs, 95 % bootstrap band; "
                 f"dashed: the thesis's ultimate success rate")
        target = path if path is not None else out_dir / f"case{case}-u{units:02d}.{fmt}"
        pages.append(six_panel_page(curves, title, Path(target), th))
    return pages


def _run_panel(ax, run: np.ndarray, bg: np.ndarray, block: int, legend: bool = True) -> None:
    """One run's success rate over blocks of ``block`` trials (stairs) over the per-trial mean of
    the simulated runs ``bg`` (grey), as in each of Figures 5.31-5.42."""
    check_integer("block", block, "an integer >= 1", lo=1)
    n_blocks = run.shape[0] // block
    if n_blocks < 1:
        raise ValueError(f"run: needs at least {block} trials, got {run.shape[0]}")
    shown = max(run.shape[0], 1)
    trials = np.arange(1, min(bg.shape[1], shown) + 1)
    ax.plot(trials, 100 * bg.mean(axis=0)[: trials.shape[0]], color="#999999", lw=0.8,
            label=f"simulation, mean of {bg.shape[0]} runs")
    rates = 100 * run[: n_blocks * block].reshape(n_blocks, block).mean(axis=1)
    edges = np.arange(n_blocks + 1) * block + 0.5
    ax.stairs(rates, edges, baseline=None, color="#1f5fa8", lw=1.5,  # no drop to 0 at the ends
              label=f"this run, blocks of {block} trials")
    ax.set_ylim(-2, 102)  # a block at 0 or 100 % stays visible
    ax.set_xlim(0.5, shown + 0.5)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=7, loc="lower right")


def robot_run_figure(run_success: np.ndarray, background: np.ndarray, path: Path, block: int = 10,
                     title: str = "") -> Path:
    """One run's success rate over blocks of ``block`` trials, over the per-trial average of many
    simulated runs (``background``: (runs, trials) success), as Figures 5.31-5.42."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    run = np.asarray(run_success, dtype=np.float64).ravel()
    bg = np.asarray(background, dtype=np.float64)
    fig = Figure(figsize=(6.5, 3.8), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    _run_panel(ax, run, bg, block)
    ax.set_xlim(0.5, max(run.shape[0], bg.shape[1]) + 0.5)
    ax.set_xlabel("trial")
    ax.set_ylabel("success rate (%)")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def robot_experiment_figure(robot: dict[int, np.ndarray], simulation: dict[int, np.ndarray], path: Path,
                            block: int = 10, title: str = "") -> Path:
    """Figures 5.31-5.42 on one page: a row per version, a panel per run. ``robot[v]`` is the
    (runs, trials) success of version ``v``'s runs on the robot; ``simulation[v]`` that of the runs
    drawn behind them (the thesis: 100 runs of case 1)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    versions = sorted(robot)
    n_runs = max(np.asarray(robot[v]).shape[0] for v in versions)
    fig = Figure(figsize=(3.2 * n_runs + 0.6, 2.4 * len(versions) + 0.9), dpi=100)
    FigureCanvasAgg(fig)
    axes = np.asarray(fig.subplots(len(versions), n_runs, sharex=True, sharey=True, squeeze=False))
    for i, v in enumerate(versions):
        runs = np.asarray(robot[v], dtype=np.float64)
        bg = np.asarray(simulation[v], dtype=np.float64)
        for j in range(n_runs):
            ax = axes[i, j]
            if j >= runs.shape[0]:
                ax.set_visible(False)
                continue
            _run_panel(ax, runs[j], bg, block, legend=(i == 0 and j == 0))
            ax.set_title(f"version {v} ({NAMES[v]}): run {j + 1}", fontsize=8)
            if i == len(versions) - 1:
                ax.set_xlabel("trial")
            if j == 0:
                ax.set_ylabel("success rate (%)")
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97 if title else 1))
    return save_figure(fig, path)


def sensitivity_figure(source: str, unit: str, levels: np.ndarray, rates: dict[int, np.ndarray],
                       intervals: dict[int, np.ndarray], default: float, path: Path, title: str = "") -> Path:
    """Ultimate success rate against the magnitude of one noise source, a line per version
    (``rates[v]``: one rate per level, percent; ``intervals[v]``: (levels, 2) 95 % intervals), the
    source's default magnitude marked."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.2, 3.6), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    x = np.asarray(levels, dtype=np.float64)
    colours = dict(zip(VERSIONS, ("#7f7f7f", "#2ca02c", "#9467bd", "#8c564b", "#ff7f0e", "#1f5fa8"), strict=True))
    for v in sorted(rates):
        ci = np.asarray(intervals[v])
        ax.fill_between(x, ci[:, 0], ci[:, 1], color=colours[v], alpha=0.15, lw=0)
        ax.plot(x, rates[v], "o-", ms=3.5, lw=1.0, color=colours[v], label=f"version {v}")
    ax.axvline(default, color="#c0392b", lw=0.8, ls="--", label="robot default")
    ax.set_ylim(0, 100)
    ax.set_xlabel(f"{source.replace('_', ' ')} ({unit})")
    ax.set_ylabel("ultimate success rate (%)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def single_curve_figure(success: np.ndarray, path: Path, title: str = "") -> Path:
    """One learning curve (runs, trials) with its 95 % bootstrap band."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s = np.asarray(success, dtype=np.float64)
    fig = Figure(figsize=(6.5, 3.8), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    trials = np.arange(1, s.shape[1] + 1)
    lo, hi = bootstrap_band(s)
    ax.fill_between(trials, lo, hi, color="#1f5fa8", alpha=0.25, lw=0)
    ax.plot(trials, 100 * s.mean(axis=0), lw=0.8, color="#1f5fa8")
    ax.set_ylim(0, 100)
    ax.set_xlabel("trial")
    ax.set_ylabel("success rate (%)")
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def sizes_figure(summary: dict, case: int, path: Path, thesis: dict | None = None) -> Path:
    """Ultimate success rate against units per dimension, one panel per version (Table 5.1
    layout): ours with its 95 % bootstrap interval over runs, the thesis's value dashed.

    ``summary`` maps ``(case, units, version)`` to a :class:`somrl.report.tables.CellSummary`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.5, 9.0), dpi=100)
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 2, sharex=True, sharey=True)
    legend_ax = None  # the first panel with something drawn (an empty legend box warns and shows nothing)
    for v, (r, c) in LAYOUT.items():
        ax = axes[r, c]
        ax.set_ylim(-2, 102)
        ax.grid(alpha=0.3)
        ax.set_title(f"{v}. {NAMES[v]}", fontsize=9)
        cells = sorted((k[1], s) for k, s in summary.items() if k[0] == case and k[2] == v)
        if not cells:
            ax.text(0.5, 0.5, "not computed", ha="center", va="center", transform=ax.transAxes, color="grey")
            continue
        units = np.array([u for u, _ in cells])
        ours = np.array([s.ours for _, s in cells])
        lo = np.array([s.ci[0] for _, s in cells])
        hi = np.array([s.ci[1] for _, s in cells])
        ax.fill_between(units, lo, hi, color="#1f5fa8", alpha=0.25, lw=0)
        ax.plot(units, ours, "o-", ms=3.5, lw=1.0, color="#1f5fa8", label="somrl")
        if thesis:
            th = [(u, thesis[(case, u, v)]) for u in units if (case, u, v) in thesis]
            if th:
                ax.plot(*zip(*th), "s--", ms=3.5, lw=1.0, color="#c0392b", label="thesis")
        legend_ax = ax if legend_ax is None else legend_ax
        ax.set_xticks(units)
        if r == 2:
            ax.set_xlabel("units per input dimension")
        if c == 0:
            ax.set_ylabel("ultimate success rate (%)")
    if legend_ax is not None:
        legend_ax.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"Case {case} ({CASE_NAMES.get(case, '')}): ultimate success rate by size "
                 f"(last {ULTIMATE_TRIALS} trials, mean over runs; band: 95 % bootstrap interval)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    return save_figure(fig, path)


def comparison_figure(curves: dict[str, np.ndarray], path: Path, title: str = "", threshold: float | None = 80.0,
                      log_x: bool = False, styles: dict[str, tuple[str, str]] | None = None) -> Path:
    """Success rate over the last trials (:func:`somrl.stats.moving_success_rate`: the last
    :data:`~somrl.thesis.ULTIMATE_TRIALS`) against trial, mean over runs, one line per method
    (``curves[label]``), with the ``threshold`` dashed (``None``: no line). ``styles[label]``: a line's ``(colour,
    linestyle)`` (default: the colour cycle, solid). More than 8 lines put the legend beside the axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    styles = styles or {}
    beside = len(curves) > 8
    fig = Figure(figsize=(9.0 if beside else 7.0, 4.2), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for label, y in curves.items():
        y = np.asarray(y, dtype=np.float64)
        colour, ls = styles.get(label, (None, "-"))
        ax.plot(np.arange(1, y.size + 1), y, lw=1.2, label=label, color=colour, ls=ls)
    if threshold is not None:
        ax.axhline(threshold, color="#c0392b", lw=0.8, ls="--")
    if log_x:
        ax.set_xscale("log")
    ax.set_ylim(-2, 102)
    ax.set_xlabel("trial")
    ax.set_ylabel(f"success rate, last {ULTIMATE_TRIALS} trials (%)")
    ax.grid(alpha=0.3)
    if beside:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    else:
        ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def comparison_result_figure(comparison, out_dir: str | Path, fmt: str = "png") -> Path:
    """The curves of a :class:`~somrl.runner.compare.Comparison` (:func:`comparison_figure`: each
    method's success over the last :data:`~somrl.thesis.ULTIMATE_TRIALS` trials, mean of its runs),
    ``<name>.<fmt>`` in ``out_dir``."""
    c = comparison
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    title = f"{c.task.name}: success rate over the last {ULTIMATE_TRIALS} trials, mean of the runs; seed {c.seed}"
    longest = max(r.trials for r in c.results.values())
    labels = {n: f"{n} ({c.results[n].runs} run{'s' if c.results[n].runs > 1 else ''})" for n in c.names}
    # one colour per method, its tuned entry dashed and its entry with the other critic dotted beside its
    # published one
    methods = list(dict.fromkeys(n.partition(":")[0] for n in c.names))
    palette = [f"C{i}" for i in range(10)] + ["#7f3c8d", "#11a579", "#3969ac", "#f2b701", "#e73f74"]
    dashes = {"": "-", "tuned": "--", "task-critic": ":", "relative-critic": ":"}
    styles = {labels[n]: (palette[methods.index(n.partition(":")[0]) % len(palette)],
                          dashes.get(n.partition(":")[2], "-.")) for n in c.names}
    # the 80 % line is the headline's threshold only where the headline is the trials to 80 % (the truck); on a
    # pole the headline is the first success or Gymnasium's "solved", which a success rate does not show
    threshold = 100.0 * THRESHOLD if c.task.headline == "to-80" else None
    return comparison_figure({labels[n]: moving_success_rate(c.results[n].success) for n in c.names},
                             out / f"{c.name}.{fmt}", title, threshold=threshold, log_x=longest > 2000, styles=styles)


def robot_experiment_result_figure(experiment, out_dir: str | Path, fmt: str = "png") -> Path:
    """A :class:`~somrl.runner.robot.RobotExperiment` as Figures 5.31-5.42 on one page
    (:func:`robot_experiment_figure`), ``<name>.<fmt>`` in ``out_dir``."""
    exp = experiment
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    units = next(iter(exp.configs.values())).units
    title = (f"{exp.task.name}: {units} units/input, 16-bit build, blocks of {exp.block} trials; "
             f"grey: {exp.background_task.name}, mean of {next(iter(exp.simulation.values())).runs} runs")
    return robot_experiment_figure({v: r.success for v, r in exp.robot.items()},
                                   {v: r.success for v, r in exp.simulation.items()},
                                   out / f"{exp.name}.{fmt}", exp.block, title)


def sensitivity_result_figures(sensitivity, out_dir: str | Path, fmt: str = "png") -> list[Path]:
    """One figure per noise source of a :class:`~somrl.runner.robot.Sensitivity`
    (:func:`sensitivity_figure`), ``sensitivity-<source>.<fmt>`` in ``out_dir``."""

    sens = sensitivity
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for s, mags in sens.magnitudes.items():
        title = (f"robot task, 16-bit build, {ROBOT_UNITS} units/input: {s.replace('_', ' ')} alone\n"
                 f"ultimate success rate, {sens.runs} runs of {sens.trials} trials; band: 95 % bootstrap")
        paths.append(sensitivity_figure(s, NOISE_UNITS[s], mags, sens.rates[s], sens.intervals[s],
                                        getattr(ROBOT_NOISE, s), out / f"sensitivity-{s}.{fmt}", title))
    return paths
