"""The ``somrl plot`` commands: trajectories, animations, partitions, learning curves, size curves, single runs."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from somrl.cli.app import plot_app
from somrl.cli.options import (
    _check_figure_path,
    _config,
    _start_options,
    _store_cells,
    _task,
    seed_option,
    set_option,
    task_option,
    units_option,
    version_option,
)
from somrl.cli.output import _fast_kernel_start
from somrl.files import check_writable
from somrl.thesis import thesis_values


def _trained_agent(system: str | None, task: str, version: int, units: int, trials: int | None, seed: int,
                   overrides: list[str] | None):
    """The agent to plot: a saved system, or the first run of a fresh `train` with these options."""
    _fast_kernel_start()
    from somrl.learner import Agent
    from somrl.learner.agent import load_for_task

    if system is not None:
        return load_for_task(system, task)
    from rich.console import Console

    from somrl.runner import run_batch
    from somrl.runner.batch import kernels_cached

    t = _task(task or "small-angles")
    config = _config(version, units, overrides, t)
    n = t.trials if trials is None else trials
    what = f"training version {config.version}, {config.units} units/input, one run of {n} trials on {t.name}"
    with Console(stderr=True).status(what if kernels_cached() else "compiling (first run only), then " + what):
        result = run_batch(t, config, runs=1, trials=trials, seed=seed, keep_first=True)
    return Agent.from_system(config, t.input_bounds, result.first_system), t


def _trial(system: str | None, task: str, version: int, units: int, trials: int | None, seed: int,
           overrides: list[str] | None, trial_seed: int, distance, goal_angle, hitch_angles, **frames):
    """The trial to draw: the agent of :func:`_trained_agent` from the start of ``trial_seed``, or the
    explicit start (``--distance``, ``--goal-angle``, ``--hitch-angles``); ``frames``: the rollout's
    rendering arguments."""
    from somrl.plots.trajectory import rollout

    agent, t = _trained_agent(system, task, version, units, trials, seed, overrides)
    return rollout(t, agent, seed=trial_seed, options=_start_options(distance, goal_angle, hitch_angles), **frames)


_SYSTEM = typer.Option(None, "--system", help="A system saved by `somrl train --save` [default: train one now].")


_TASK = task_option(None, help="Task [default: the system's, or small-angles].")


_VERSION = version_option(6, help="Version to train when no --system is given.")


_UNITS = units_option(6, help="Units per input to train when no --system is given.")


_TRIALS = typer.Option(None, "--trials", help="Training trials [default: the task's].")


_SEED = seed_option(0, help="Training seed.")


_SET = set_option("Override a config field for training.")


_TRIAL_SEED = typer.Option(0, "--trial-seed", help="Seed of the plotted trial's start.")


_DIST = typer.Option(None, "--distance", help="Explicit start distance (inches).")


_GOAL = typer.Option(None, "--goal-angle", help="Explicit start goal angle (degrees).")


_HITCH = typer.Option(None, "--hitch-angles", help="Explicit start hitch angle(s), degrees, comma-separated.")


@plot_app.command("trajectory", short_help="A trained system's trial, drawn.")
def plot_trajectory(
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
    system: str = _SYSTEM, task: str = _TASK, version: int = _VERSION, units: int = _UNITS,
    trials: int = _TRIALS, seed: int = _SEED, overrides: list[str] = _SET, trial_seed: int = _TRIAL_SEED,
    distance: float = _DIST, goal_angle: float = _GOAL, hitch_angles: str = _HITCH,
    every: int = typer.Option(None, "--every", help="Draw the rig every k steps [default: 10; 15 for two trailers]."),
) -> None:
    """One trial of a trained system: the rig every k-th step from start to end (Figures 4.6, 5.21)."""
    from somrl.plots.trajectory import check_trajectory, trajectory_figure

    check_trajectory(out, every)  # before any training
    check_writable(out, "out")
    trial = _trial(system, task, version, units, trials, seed, overrides, trial_seed, distance, goal_angle, hitch_angles)
    typer.echo(str(trajectory_figure(trial, out, every=every)))


@plot_app.command("animate", short_help="A trained system's trial, animated.")
def plot_animate(
    out: str = typer.Option(..., "--out", help="Output file (.gif)."),
    system: str = _SYSTEM, task: str = _TASK, version: int = _VERSION, units: int = _UNITS,
    trials: int = _TRIALS, seed: int = _SEED, overrides: list[str] = _SET, trial_seed: int = _TRIAL_SEED,
    distance: float = _DIST, goal_angle: float = _GOAL, hitch_angles: str = _HITCH,
    fps: int = typer.Option(30, "--fps", help="GIF frames per second (1-50); each frame shows every k-th step."),
    every: int = typer.Option(2, "--every", help="Keep every k-th step's frame."),
) -> None:
    """One trial of a trained system as a GIF, from the environment's rgb_array frames."""
    from somrl.plots.trajectory import animate_trial, check_animation

    check_animation(out, fps, every)  # before any training
    check_writable(out, "out")
    trial = _trial(system, task, version, units, trials, seed, overrides, trial_seed, distance, goal_angle, hitch_angles,
                   frames=True, render_size=(400, 400), frame_every=every)
    typer.echo(str(animate_trial(trial, out, fps=fps, every=every)))


@plot_app.command("partitions", short_help="A system's regions and their actions.")
def plot_partitions(
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
    task: str = task_option("small-angles", help="Task name."),
    version: int = version_option(6, help="Version 1-6."),
    units: int = units_option(6, help="Units per input."),
    after: str = typer.Option("0,50,500", "--after", help="Snapshots after these trial counts."),
    seed: int = seed_option(0, help="Seed of the run (run 0 of this seed)."),
    slice_at: float = typer.Option(None, "--slice",
                                   help="Two trailers: the hitch-2 angle of the slice (degrees) [0]."),
    overrides: list[str] = set_option("Override a config field."),
) -> None:
    """The partition of the input space after chosen trials, coloured by the learned action."""
    from somrl.plots.partitions import panel_points, partition_figure
    from somrl.runner import run_snapshots
    from somrl.runner.grid import parse_int_set

    _check_figure_path(out)
    t = _task(task)
    config = _config(version, units, overrides, t)
    panel_points(t, 2, slice_at)  # a bad --slice fails before training
    snaps = run_snapshots(t, config, parse_int_set(after, "after", 0, 10**6), seed=seed)
    typer.echo(str(partition_figure(t, config, snaps, out, slice_at=slice_at)))


@plot_app.command("curves", short_help="Learning curves from a store or --json.")
def plot_curves(
    source: str = typer.Argument(..., help="A result store (`somrl reproduce`) or a JSON file (`somrl train --json`)."),
    case: int = typer.Option(None, "--case", help="With a store: case 1, 2 or 3."),
    units: int = units_option(None, help="With a store: units per input."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """Learning curves with 95 % bootstrap bands: a store's six-panel page, or one `train` result."""

    from somrl.plots.curves import learning_curve_pages, single_curve_figure

    _check_figure_path(out)
    src = Path(source)
    if src.is_file():
        from somrl.runner.batch import BatchResult

        try:
            data = json.loads(src.read_text())
            success = BatchResult.success_from_json(data)
            title = (f"{data['task']}, version {data['version']}, {data['units']} units/input: "
                     f"mean of {success.shape[0]} runs, 95 % bootstrap band")
        except (ValueError, KeyError, TypeError):
            raise ValueError(f"source: {source} is not the JSON output of `somrl train --json`") from None
        typer.echo(str(single_curve_figure(success, Path(out), title)))
        return
    if case is None or units is None:
        raise ValueError("case, units: give --case and --units to plot from a result store")
    cells = _store_cells(source, case=case, units=units)
    if not cells:
        raise ValueError(f"case, units: {source} holds no cell of case {case} with {units} units")
    pages = learning_curve_pages(cells, Path(out).parent, only=(case, units), path=Path(out))
    typer.echo(str(pages[0]))


@plot_app.command("sizes", short_help="Ultimate success against network size.")
def plot_sizes(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    case: int = typer.Option(..., "--case", help="Case 1, 2 or 3."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """Ultimate success rate against size for each version, next to the thesis (Tables 5.2-5.4 as curves)."""

    from somrl.plots.curves import sizes_figure
    from somrl.report.tables import summarise

    _check_figure_path(out)
    cells = _store_cells(store_dir, case=case)
    if not cells:
        raise ValueError(f"case: {store_dir} holds no cell of case {case}")
    thesis = thesis_values()
    typer.echo(str(sizes_figure(summarise(cells, thesis), case, Path(out), thesis)))


@plot_app.command("run", short_help="One run's success in blocks.")
def plot_run(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    case: int = typer.Option(..., "--case", help="Case 1, 2 or 3."),
    units: int = units_option(..., help="Units per input."),
    version: int = version_option(..., help="Version 1-6."),
    run: int = typer.Option(0, "--run", help="Which run of the cell to draw."),
    block: int = typer.Option(10, "--block", help="Trials per block."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """One run over blocks of trials, on the background of its cell's average (as Figures 5.31-5.42)."""

    from somrl.plots.curves import robot_run_figure

    _check_figure_path(out)
    cells = _store_cells(store_dir, case=case, units=units, version=version)
    if not cells:
        raise ValueError(f"case, units, version: {store_dir} holds no such cell")
    cell = cells[0]
    if not 0 <= run < cell.success.shape[0]:
        raise ValueError(f"run: must be in 0-{cell.success.shape[0] - 1}, got {run}")
    title = f"case {case}, version {version}, {units} units/input: run {run}"
    typer.echo(str(robot_run_figure(cell.success[run], cell.success, Path(out), block=block, title=title)))
