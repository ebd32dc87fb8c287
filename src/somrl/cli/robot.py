"""Commands of the robot build (§5.2, §6.3.3): memory, the C export, the emulated experiment, noise sensitivity."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from somrl.cli.app import app
from somrl.cli.options import (
    _checked_overrides,
    _config,
    _noise,
    _task,
    engine_option,
    json_option,
    no_progress_option,
    scheduler_option,
    seed_option,
    set_option,
    task_option,
    threads_option,
    units_option,
    version_option,
)
from somrl.cli.output import _fast_kernel_start, _tidy, _with_store
from somrl.files import check_folder, write_atomic
from somrl.plots import check_format


def _no_memory_check_option(verb: str) -> typer.models.OptionInfo:
    return typer.Option(False, "--no-memory-check", help=f"{verb} even what would not fit the Handyboard's 32 KB.")


def _any_version_option(verb: str) -> typer.models.OptionInfo:
    return typer.Option(False, "--any-version",
                        help=f"{verb} versions 3 and 4 too, which the thesis did not run on the robot.")


@app.command(short_help="The robot build's bytes and work (Table 6.1).")
def memory(
    version: int = version_option(6, help="Learning-system version, 1-6."),
    units: int = units_option(8, help="Units per input dimension."),
    task: str = task_option("small-angles", help="Task name (sets the number of inputs)."),
    reserved: int = typer.Option(None, "--reserved", help="Bytes of the 32 KB set aside for code, run-time "
                                                          "and stack [16384]."),
    overrides: list[str] = set_option("Override a field of the robot build (integer, 16-bit words, every 5th state logged)."),
    mcu: str = typer.Option(None, "--mcu", help="Also build it for this AVR (atmega328p, atmega2560, atmega1284p) "
                                                "and run it in simavr: flash, RAM with the stack, cycles per step."),
    as_json: bool = json_option(help="Print one JSON object."),
) -> None:
    """The robot build's memory (bytes, from its arrays) and work (operations) for one version (Table 6.1); with
    --mcu, the real build's flash and RAM on that chip (avr-size, and the stack's depth in simavr) and its cycles."""
    from somrl.learner.memory import CODE_AND_STACK, HANDYBOARD_RAM, footprint

    t = _task(task)
    config = _config(version, units, overrides, task=t, build="robot")
    f = footprint(config, t.n_inputs, CODE_AND_STACK if reserved is None else reserved)
    fit = None
    if mcu is not None:
        from somrl.export import avr

        avr.chip(mcu)  # an unknown chip: one line, before any build
        missing = avr.toolchain_missing(emulator=False)
        if missing:
            raise ValueError(f"mcu: {missing}")
        fit = avr.measure_chip(config, t, mcu)
        if not fit.fits:
            raise ValueError(f"mcu: version {version} at {units} units does not fit the {fit.chip.name}: "
                             f"{fit.shortfall()}")
    if as_json:
        typer.echo(json.dumps({"task": t.name, "config": config.to_dict(), **f.to_dict()}
                              | ({"chip": fit.to_dict()} if fit is not None else {})))
        return
    from rich.console import Console
    from rich.table import Table

    title = f"version {version}, {units} units/dim, {t.name} ({t.n_inputs} inputs), {config.word_size}-bit words"
    table = Table()  # the title on a line of its own: a table's title wraps at the table's width
    table.add_column("array")
    table.add_column("elements", justify="right")
    table.add_column("bytes", justify="right")
    for name, (n, b) in f.arrays.items():
        table.add_row(name, f"{n:,}", f"{b:,}")
    table.add_row("[bold]data[/bold]", "", f"[bold]{f.data_bytes:,}[/bold]")
    console = Console()
    console.print(title, soft_wrap=True, highlight=False)
    console.print(table)
    verdict = "fits" if f.fits else "does NOT fit"
    console.print(f"{f.data_bytes:,} B of data + {f.reserved:,} B reserved for code, run-time and stack "
                  f"= {f.data_bytes + f.reserved:,} of {HANDYBOARD_RAM:,} B: {verdict}")
    for name, n in (f.per_step | f.per_trial).items():
        console.print(f"  {name}: {n:,}" + (" per step" if name in f.per_step else " per trial"))
    if fit is not None:
        console.print(_chip_lines(fit, f.data_bytes), highlight=False, soft_wrap=True)


def _chip_lines(fit, table_bytes: int) -> str:
    """What the chip's build measured, against Table 6.1's count."""
    from somrl.export.avr import CLOCK_HZ

    c = fit.chip
    lines = [f"on the {c.name} ({c.board}): flash {fit.flash:,} of {c.flash:,} B; RAM {fit.ram:,} of {c.ram:,} B "
             f"({fit.data:,} B of the program's data, against {table_bytes:,} B of the learner's arrays counted above"
             + (f", and {fit.stack:,} B of stack, the deepest in a 10-trial run in simavr" if fit.stack is not None
                else "; the stack not measured: simavr is not installed") + "): fits"]
    if fit.act_cycles is not None:
        mhz = CLOCK_HZ / 1e6
        lines.append(f"  a step: {fit.act_cycles[0]:,.0f} cycles on average, {fit.act_cycles[1]:,} at most "
                     f"({fit.rate_hz():,.0f} steps a second at {mhz:g} MHz); a trial's end: {fit.end_cycles[0]:,.0f} "
                     f"on average, {fit.end_cycles[1]:,} at most ({1e3 * fit.end_cycles[1] / CLOCK_HZ:,.1f} ms)")
    return "\n".join(lines)


@app.command("export-c", short_help="Write the 16-bit learner as C99.")
def export_c_command(
    out: str = typer.Argument(..., help="Folder for somrl_learner.h and somrl_learner.c (created)."),
    version: int = version_option(6, help="Learning-system version 1-6 (3 and 4 only with "
                                                     "--any-version)."),
    units: int = units_option(8, help="Units per input dimension."),
    task: str = task_option("small-angles", help="Task name (sets the inputs and their bounds)."),
    overrides: list[str] = set_option("Override a field of the robot build (integer, 16-bit words, every 5th state logged)."),
    no_memory_check: bool = _no_memory_check_option("Export"),
    any_version: bool = _any_version_option("Export"),
    avr: bool = typer.Option(False, "--avr", help="Also write avr_harness.c, the program for an AVR board "
                                                  "(docs/robot.md: build with -DSOMRL_BOARD)."),
) -> None:
    """Write a dependency-free C99 implementation of the 16-bit learner (no malloc; init, act, end_trial)."""
    from somrl.export import export_c
    from somrl.learner.memory import footprint

    t = _task(task)
    config = _config(version, units, overrides, task=t, build="robot")
    f = footprint(config, t.n_inputs)
    check_folder(out, "out")
    paths = export_c(out, config, t.input_bounds, check_memory=not no_memory_check, thesis_versions=not any_version)
    if avr:
        from somrl.export.avr import HERE

        harness = Path(out) / "avr_harness.c"
        write_atomic(harness, (HERE / "avr_harness.c").read_bytes())
        paths.append(harness)
    for p in paths:
        typer.echo(str(p))
    typer.echo(f"version {version}, {units} units/dim, {t.name}: {f.data_bytes:,} bytes of state "
               f"(static arrays); compile with any C99 compiler, e.g. cc -std=c99 -O2 -c {paths[1].name}")


_ROBOT_VERSIONS_HELP = "Version 1, 2, 5 or 6 (repeatable) [default: all four]."


def _robot_arguments(version, overrides, fmt: str, no_memory_check: bool, any_version: bool):
    """The versions, the robot build's --set fields and the figure format of a robot command
    (the library checks the rest before anything runs), and the keywords of the build's checks
    (``check_memory``, ``thesis_versions``)."""
    from somrl.runner.robot import ROBOT_VERSIONS

    check_format(fmt)
    build = {"check_memory": not no_memory_check, "thesis_versions": not any_version}
    return tuple(version) if version else ROBOT_VERSIONS, _checked_overrides(overrides), build


@app.command("robot-experiment", short_help="§5.2's robot experiment, emulated.")
def robot_experiment_command(
    version: list[int] = version_option(None, help=_ROBOT_VERSIONS_HELP),
    runs: int = typer.Option(3, "--runs", help="Runs per version on the robot (the thesis: 3)."),
    trials: int = typer.Option(None, "--trials", help="Trials per run on the robot [150]."),
    units: int = units_option(8, help="Units per input dimension (the thesis: 8)."),
    seed: int = seed_option(0, help="Seed (run i uses child i)."),
    noise: list[str] = typer.Option(None, "--noise", metavar="SOURCE=VALUE",
        help="Set a noise source's magnitude (repeatable); SOURCE is one of: jitter, nonlinearity, quantisation, "
             "steering_slop, steering_delay, wheel_slip, positioning, hitch_dropout."),
    no_noise: bool = typer.Option(False, "--no-noise", help="Start from no noise instead of the robot's defaults."),
    sim_runs: int = typer.Option(100, "--sim-runs", help="Simulated runs drawn behind each version (the thesis: 100)."),
    sim_trials: int = typer.Option(500, "--sim-trials", help="Trials of each simulated run (the thesis: 500)."),
    overrides: list[str] = set_option("Override a field of the robot build (integer, 16-bit words, every 5th state logged)."),
    out: str = typer.Option("robot-experiment", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = threads_option(help="Worker threads [default: all cores]."),
    engine: str = engine_option(help="local or dask (the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    no_progress: bool = no_progress_option(),
    as_json: bool = json_option(help="Print the summary as one JSON object."),
    no_memory_check: bool = _no_memory_check_option("Run"),
    any_version: bool = _any_version_option("Run"),
) -> None:
    """§5.2 emulated: the 16-bit build learns on the noisy robot; its runs in 10-trial blocks over the simulation average (Figures 5.31-5.42)."""
    _fast_kernel_start()
    from somrl.runner.robot import check_robot_experiment, robot_experiment

    versions, fields, build = _robot_arguments(version, overrides, fmt, no_memory_check, any_version)
    nz = _noise(noise, no_noise)
    # before the store is made
    check_robot_experiment(versions, runs, units, seed, trials, sim_runs, sim_trials, fields, **build)
    exp = _with_store(out, threads, engine, scheduler, no_progress, "robot experiment", lambda **kw: robot_experiment(
        versions, runs, units, seed, nz, trials, sim_runs, sim_trials, fields, **build, **kw))
    from somrl.plots.curves import robot_experiment_result_figure
    from somrl.report.robot import write_robot_experiment

    paths = [robot_experiment_result_figure(exp, out, fmt), *write_robot_experiment(exp, out)]
    summary = exp.summary()
    if as_json:
        typer.echo(json.dumps(_tidy({"noise": nz.active, "versions": {str(v): s for v, s in summary.items()},
                                     "files": [str(p) for p in paths]})))
        return
    for v, sm in summary.items():
        runs_text = ", ".join(f"{x:.0f} %" for x in sm["robot_last50_percent"])
        typer.echo(f"version {v}: robot runs, last 50 trials: {runs_text}; simulation over the same trials "
                   f"{sm['simulation_same_trials_last50_percent']:.1f} %, after {sim_trials} trials "
                   f"{sm['simulation_ultimate_percent']:.1f} %")
    for p in paths:
        typer.echo(str(p))


@app.command("robot-sensitivity", short_help="Success against each robot noise source.")
def robot_sensitivity_command(
    version: list[int] = version_option(None, help=_ROBOT_VERSIONS_HELP),
    source: list[str] = typer.Option(None, "--source", help="A noise source (repeatable) [default: all eight]."),
    levels: str = typer.Option("0,1,2,4,8", "--levels", help="Magnitudes as multiples of each source's reference "
                                                            "(its robot default; one 8-bit A/D count for the "
                                                            "quantisation), comma-separated."),
    runs: int = typer.Option(50, "--runs", help="Runs per point."),
    trials: int = typer.Option(500, "--trials", help="Trials per run (the ultimate rate is over the last 50)."),
    units: int = units_option(8, help="Units per input dimension."),
    seed: int = seed_option(0, help="Seed of every point (run i uses child i)."),
    overrides: list[str] = set_option("Override a field of the robot build."),
    out: str = typer.Option("robot-sensitivity", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = threads_option(help="Worker threads [default: all cores]."),
    engine: str = engine_option(help="local or dask (the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    no_progress: bool = no_progress_option(),
    no_memory_check: bool = _no_memory_check_option("Run"),
    any_version: bool = _any_version_option("Run"),
) -> None:
    """How the robot build's ultimate success rate falls as each noise source grows alone: one plot per source."""
    _fast_kernel_start()
    from somrl.runner.robot import check_sensitivity, noise_sensitivity
    from somrl.tasks import NOISE_SOURCES

    versions, fields, build = _robot_arguments(version, overrides, fmt, no_memory_check, any_version)
    try:  # parsed here; checked by the library (check_sensitivity)
        level_list = [float(x) for x in levels.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"levels: must be comma-separated numbers >= 0, got {levels!r}") from None
    sources = tuple(source) if source else NOISE_SOURCES
    check_sensitivity(versions, sources, level_list, runs, trials, units, seed, fields, **build)  # before anything is written
    result = _with_store(out, threads, engine, scheduler, no_progress, "noise sensitivity", lambda **kw: noise_sensitivity(
        versions, sources, level_list, runs, trials, units, seed, fields, **build, **kw))
    from somrl.plots.curves import sensitivity_result_figures
    from somrl.report.robot import write_sensitivity

    for p in [*sensitivity_result_figures(result, out, fmt), write_sensitivity(result, out)]:
        typer.echo(str(p))
