"""The ``somrl`` command line."""

from __future__ import annotations

import json
import re
import sys

import typer

from somrl.files import check_writable

app = typer.Typer(
    name="somrl",
    help="Hougen's connectionist reinforcement learning system and its truck-backing tasks.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _click_class(name: str) -> type[Exception]:
    """typer's (vendored or external) click exception class of this name."""
    for cls in typer.BadParameter.__mro__:
        if cls.__name__ == name:
            return cls
    raise ImportError(name)  # pragma: no cover


_UsageError = _click_class("UsageError")
_ClickException = _click_class("ClickException")


def _version(value: bool) -> None:
    if value:
        from somrl import __version__

        typer.echo(f"somrl {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Hougen's connectionist reinforcement learning system and its truck-backing tasks."""


@app.command()
def tasks(
    as_json: bool = typer.Option(False, "--json", help="Print the tasks as one JSON object."),
) -> None:
    """List the tasks (the simulations of thesis §5.1 and the robot of §5.2) with their parameters."""
    from somrl.tasks import TASKS

    data = {name: t.summary() for name, t in TASKS.items()}
    if as_json:
        typer.echo(json.dumps(_tidy(data), indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for name, s in data.items():
        case = f"case {s['case']}, " if s["case"] else ""
        table = Table(title=f"{name}  ({case}thesis §{s['section']})", show_header=False,
                      title_justify="left")
        table.add_column("parameter", style="bold")
        table.add_column("value")
        rig = s["rig"]
        table.add_row("rig", f"{rig['name']}: lengths {rig['lengths_in']} in (cab first), "
                             f"r = {rig['r_in']:.4g} in/step, steering ±{rig['steer_deg']:g}°, width {rig['width_in']} in")
        table.add_row("inputs", ", ".join(s["inputs"]))
        table.add_row("input bounds", ", ".join(f"[{a:g}°, {b:g}°]" for a, b in s["input_bounds_deg"]))
        st = s["start"]
        d0, d1 = st["distance_in"]
        where = " (the cab's front)" if s.get("start_from") == "cab-front" else ""
        table.add_row("start distance" + where, f"{d0:g} in" if d0 == d1 else f"U({d0:g}, {d1:g}) in")
        table.add_row("start goal angle", "U({:g}°, {:g}°)".format(*st["goal_angle_deg"]))
        for k, r in enumerate(st["hitch_angle_deg"], start=1):
            label = "start hitch angle" if len(st["hitch_angle_deg"]) == 1 else f"start hitch angle {k}"
            table.add_row(label, "U({:g}°, {:g}°)".format(*r))
        f = s["failure"]
        fail = [f"|hitch| > {f['hitch_limit_deg']:g}°"]
        fail.append(f"|goal| > {f['goal_limit_deg']:g}°" if f["goal_limit_deg"] is not None
                    else "no goal-angle limit (wraps at ±180°)")
        if f["max_steps"] is not None:
            fail.append(f"{f['max_steps']} steps without success")
        table.add_row("failure", "; ".join(fail))
        sc = s["success"]
        along = " (along the path)" if sc.get("along") == "path" else ""
        table.add_row("success", (f"rear bumper ({sc['bumper_width_in']:g} in) within {sc['target_radius_in']:g} in "
                                  f"of the goal" if sc["test"] == "bumper"
                                  else f"rear point within {sc['target_radius_in']:g} in of the goal") + along)
        if "goal_reference" in s:
            table.add_row("goal angle seen from", f"the last trailer's {s['goal_reference']}")
        table.add_row("trials per run", str(s["trials_per_run"]))
        if "noise" in s:
            table.add_row("noise", ", ".join(f"{k} {v:.3g}" for k, v in s["noise"].items()))
        console.print(table)


def _task(name: str):
    from somrl.tasks import get_task

    return get_task(name)


def _config_fields() -> str:
    import dataclasses

    from somrl.learner.config import LearnerConfig

    return ", ".join(f.name for f in dataclasses.fields(LearnerConfig) if f.name not in ("version", "units"))


_SET_FIELDS = f"Repeatable; FIELD is one of: {_config_fields()}."


def _tidy(obj, digits: int = 10):
    """Floats rounded for printing (``66.10000000000001`` -> ``66.1``), recursively."""
    if isinstance(obj, float):
        return round(obj, digits)
    if isinstance(obj, dict):
        return {k: _tidy(v, digits) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_tidy(v, digits) for v in obj]
    return obj


def _assignments(items: list[str] | None, option: str, what: str) -> dict:
    """``NAME=VALUE`` options as a dict; a value is JSON where it parses, else the bare string
    (``decay=exact``)."""
    out: dict = {}
    for item in items or []:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ValueError(f"{option}: expected {what}=VALUE, got {item!r}")
        try:
            out[key] = json.loads(raw)
        except json.JSONDecodeError:
            out[key] = raw
    return out


def _config(version: int, units: int, overrides: list[str] | None, task=None, build: str = "simulation"):
    """A LearnerConfig from --version/--units and --set FIELD=VALUE (JSON values), through the
    library's one path (:func:`somrl.learner.config.configure`)."""
    from somrl.learner.config import checked_overrides, configure

    fields = checked_overrides(_assignments(overrides, "--set", "FIELD"))
    return configure(task, version, units, build=build, **fields)


class _LineProgress:
    """Progress for a log file: a line on stderr at most every ``every`` seconds (the
    interface of the part of ``rich.progress.Progress`` the commands use)."""

    def __init__(self, every: float = 30.0) -> None:
        import time

        from rich.console import Console

        self.console = Console(stderr=True, highlight=False)
        self._clock = time.monotonic
        self._every = every
        self._start = self._last = self._clock()
        self._tasks: dict[int, list] = {}

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def add_task(self, description: str, total=None) -> int:
        self._tasks[len(self._tasks)] = [description, 0, total]
        return len(self._tasks) - 1

    def remove_task(self, task_id: int) -> None:
        self._tasks.pop(task_id, None)

    def update(self, task_id: int, completed=None, total=None, description=None) -> None:
        task = self._tasks[task_id]
        for i, value in ((0, description), (1, completed), (2, total)):
            if value is not None:
                task[i] = value
        now = self._clock()
        if now - self._last >= self._every:
            self._last = now
            done = f"{task[1]}/{task[2]}" if task[2] else f"{task[1]}"
            self.console.print(f"{task[0]}: {done} ({now - self._start:.0f} s)")


def _fast_kernel_start() -> None:
    """Before a command's first compiled kernel: numba, when it first sets up its compiler (also to
    load kernels from its cache), imports scipy's BLAS wrappers only to note whether np.convolve-
    style helpers may call BLAS (``numba.np.arraymath._HAVE_BLAS``). somrl's kernels use no linear
    algebra, and that import is a third of a warm command's start-up (0.13 s of 0.9, measured), so
    the CLI's process hides scipy from that one probe; linear algebra still works (numba imports
    BLAS when a kernel needs it) and scipy imports normally afterwards."""
    import sys

    if "numba.np.arraymath" in sys.modules or "scipy.linalg.cython_blas" in sys.modules:
        return
    sys.modules["scipy.linalg.cython_blas"] = None  # type: ignore[assignment]  (import -> ImportError)
    try:
        import numba.np.arraymath  # noqa: F401  (runs the probe once)
    finally:
        del sys.modules["scipy.linalg.cython_blas"]


def _progress(enabled: bool):
    """Progress on stderr (stdout stays clean for --json): a rich bar on a terminal, and a
    line every 30 s when stderr goes to a file or a pipe."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    if enabled and not sys.stderr.isatty():
        return _LineProgress()
    return Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        TimeRemainingColumn(), transient=True, disable=not enabled, console=Console(stderr=True),
    )


@app.command()
def train(
    task: str = typer.Option("small-angles", "--task", help="Task name (see `somrl tasks`)."),
    version: int = typer.Option(6, "--version", "-v", help="Learning-system version 1-6 (Table 5.1)."),
    units: int = typer.Option(6, "--units", "-u", help="Units per input dimension (>= 2)."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's, 500 or 1000]."),
    runs: int = typer.Option(20, "--runs", help="Independent runs."),
    seed: int = typer.Option(0, "--seed", help="Seed of the batch (run i uses SeedSequence(seed) child i)."),
    threads: int = typer.Option(None, "--threads", help="Worker threads [default: all cores]."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a config field: --set half_life=40. " + _SET_FIELDS),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object instead of a table."),
    save: str = typer.Option(None, "--save", help="Write the first run's trained system to this .npz file."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
) -> None:
    """Train the learning system on a task: many independent runs, compiled and in parallel."""
    _fast_kernel_start()
    import time

    t = _task(task)
    config = _config(version, units, overrides, t)
    from somrl.runner.batch import check_run_arguments

    check_run_arguments(runs, trials, threads, seed)  # before anything is trained
    if save is not None:
        check_writable(save, "save")
    from somrl.runner import run_batch

    start = time.perf_counter()
    with _progress(not no_progress and not as_json) as bar:
        job = bar.add_task(f"{t.name} v{config.version} η={config.units}", total=runs)
        result = run_batch(t, config, runs=runs, trials=trials, seed=seed, threads=threads,
                           progress=lambda n: bar.update(job, completed=n), keep_first=save is not None)
    wall = time.perf_counter() - start
    if save is not None:
        from somrl.learner.agent import save_system

        save_system(save, config, t.input_bounds, result.first_system, task=t.name, seed=seed, run=0)
    usr = result.ultimate_success_rate()
    if as_json:
        typer.echo(json.dumps(_tidy({
            "task": t.name, "version": config.version, "units": config.units, "runs": result.runs,
            "trials": result.trials, "seed": seed, "ultimate_success_rate": usr,
            "success_rate_by_block": [{"first": a, "last": b, "percent": r} for a, b, r in result.block_rates()],
            "success_rate_by_trial": result.success_rate_by_trial().tolist(),
            "success_by_run": ["".join("1" if b else "0" for b in row) for row in result.success],
            "lengths_by_run": result.lengths.tolist(),
            "mean_trial_length": float(result.lengths.mean()), "wall_seconds": wall,
        }) | {"config": config.to_dict()}))  # the config exactly, so that it rebuilds the same learner
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    console.print(f"[bold]{t.name}[/bold], version {config.version} ({config.partition} partitioning, "
                  f"{config.response} response learning), {config.units} units/dim, {result.runs} runs of "
                  f"{result.trials} trials, seed {seed}")
    table = Table()
    table.add_column("trials", justify="right")
    table.add_column("success %", justify="right")
    for a, b, r in result.block_rates():
        table.add_row(f"{a}-{b}", f"{r:.1f}")
    console.print(table)
    console.print(f"ultimate success rate (last 50 trials, mean over runs): [bold]{usr:.2f} %[/bold]"
                  f"   ({wall:.1f} s)")
    if save is not None:
        console.print(f"saved the first run's system to {save}")


@app.command()
def evaluate(
    file: str = typer.Argument(..., help="A system saved by `somrl train --save`."),
    task: str = typer.Option(None, "--task", help="Task name [default: the task it was trained on]."),
    trials: int = typer.Option(100, "--trials", help="Trials to run."),
    seed: int = typer.Option(0, "--seed", help="Seed of the start draws."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Run a saved system on a task without learning and report its success rate."""
    _fast_kernel_start()
    from somrl.learner.agent import check_fits, load_system
    from somrl.runner import evaluate_system

    config, bounds, system, meta = load_system(file)
    name = task if task is not None else meta.get("task")
    if name is None:
        raise ValueError("task: the file names no task; give --task")
    t = _task(name)
    check_fits(bounds, t, file)
    result = evaluate_system(t, config, system, trials, seed)
    rate = 100.0 * float(result.success.mean())
    if as_json:
        typer.echo(json.dumps({"task": t.name, "version": config.version, "units": config.units,
                               "trials": trials, "seed": seed, "success_rate": rate,
                               "mean_trial_length": float(result.lengths.mean())}))
    else:
        typer.echo(f"{t.name}: {rate:.1f} % success over {trials} trials (version {config.version}, "
                   f"{config.units} units/dim, no learning)")


@app.command()
def reproduce(
    out: str = typer.Option(..., "--out", help="Result store folder (created; re-running resumes)."),
    case: str = typer.Option("all", "--case", help="Cases: 1, 2, 3, a list like 1,3, or 'all'."),
    runs: int = typer.Option(100, "--runs", help="Runs per cell (the thesis: 100)."),
    units: str = typer.Option("2-10", "--units", help="Units per dimension: a range like 2-10 or a list."),
    versions: str = typer.Option("1-6", "--versions", help="Versions: a range like 1-6 or a list."),
    seed: int = typer.Option(0, "--seed", help="Seed of every cell (run i of each cell uses child i)."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's, 500 or 1000]."),
    threads: int = typer.Option(None, "--threads", help="Worker threads, or with --engine dask and no "
                                                        "--scheduler the LocalCluster's workers [default: all cores]."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a config field in every cell. " + _SET_FIELDS),
    overwrite: bool = typer.Option(False, "--overwrite", help="Recompute the requested cells even if finished."),
    engine: str = typer.Option("local", "--engine", help="Where the runs are computed: local (this machine's "
                                                         "cores) or dask (a Dask cluster; the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address, "
                                                            "e.g. tcp://host:8786 [default: start a LocalCluster]."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
) -> None:
    """Run the Chapter 5 grid (cases x units x versions) into a resumable result store."""
    _fast_kernel_start()
    import time

    from somrl.runner.engines import make_engine
    from somrl.runner.grid import grid_requests, parse_int_set, run_grid
    from somrl.store import ResultStore

    cases = parse_int_set(case, "case", 1, 3)
    unit_list = parse_int_set(units, "units", 2, 1000)
    version_list = parse_int_set(versions, "versions", 1, 6)
    from somrl.runner.batch import check_run_arguments

    check_run_arguments(threads=threads)
    extra = _config(1, 2, overrides).to_dict()
    extra = {k: v for k, v in extra.items() if k not in ("version", "units") and k in _override_keys(overrides)}
    requests = grid_requests(cases, unit_list, version_list, runs, seed, trials, extra)
    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    start = time.perf_counter()
    with runner, _progress(not no_progress) as bar:  # reach the cluster before anything is written
        store = ResultStore(out)
        state = {"cells": 0}

        def on_start(todo):
            state["todo"] = len(todo)
            state["total"] = bar.add_task(f"{len(todo)} cells to run", total=sum(r.runs for r in todo) or 1)

        def on_runs(n):
            bar.update(state["total"], completed=n)

        def on_cell(req):
            state["cells"] += 1
            bar.update(state["total"], description=f"{state['cells']} of {state['todo']} cells")

        def on_damaged(cells):
            for key, reason in cells:
                typer.echo(f"recomputing cell {key}: {reason}", err=True)

        try:
            computed, reused = run_grid(store, requests, overwrite=overwrite, on_start=on_start, on_runs=on_runs,
                                        on_damaged=on_damaged, on_cell=on_cell, engine=runner)
        except KeyboardInterrupt:
            kept = sum(store.diagnose(r.key)[0] == "finished" for r in requests)
            typer.echo(f"\ninterrupted: {kept} of {len(requests)} cells are kept in {out}; the same command "
                       f"resumes with the others", err=True)
            raise typer.Exit(130) from None
    wall = time.perf_counter() - start
    typer.echo(f"{len(computed)} cells computed, {len(reused)} reused from {out} ({wall:.1f} s, engine {engine}); "
               f"`somrl report {out}` writes the tables and figures")


def _override_keys(overrides: list[str] | None) -> set[str]:
    return {item.partition("=")[0] for item in overrides or []}


@app.command("upgrade-store")
def upgrade_store(
    store_dir: str = typer.Argument(..., help="A result store written by somrl 0.1 (cells named caseN-uUU-vV)."),
) -> None:
    """Convert a somrl 0.1 result store in place to cells keyed by their whole request."""
    from somrl.store.store import upgrade
    from somrl.tasks import get_task
    from somrl.thesis import CASE_TASKS

    tasks = {case: (get_task(name).to_dict(), get_task(name).summary()) for case, name in CASE_TASKS.items()}
    done = upgrade(store_dir, tasks)
    typer.echo(f"{len(done)} cells of {store_dir} keyed by their request" + (f" (e.g. {done[0][0]} -> {done[0][1]})"
                                                                             if done else ""))


@app.command()
def report(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    out: str = typer.Option(None, "--out", help="Where to write [default: the store folder]."),
    thesis: str = typer.Option(None, "--thesis", help="Thesis CSV [default: the copy shipped with somrl]."),
    no_curves: bool = typer.Option(False, "--no-curves", help="Skip the learning-curve pages."),
    allow_missing: bool = typer.Option(False, "--allow-missing",
                                       help="Report the finished cells even if some cells are damaged."),
) -> None:
    """Tables 5.2-5.4 (CSV), a markdown report against the thesis, and learning-curve pages."""
    from pathlib import Path

    from somrl.report import write_report

    if thesis is not None and not Path(thesis).is_file():
        raise ValueError(f"thesis: {thesis} is not a file")
    pages = None
    if not no_curves:
        from somrl.plots.curves import learning_curve_pages as pages
    paths = write_report(store_dir, out, thesis, curves=pages, allow_damaged=allow_missing)
    for p in paths:
        typer.echo(str(p))


@app.command()
def calibrate(
    study: str = typer.Option(..., "--study", help="Study file (Optuna journal; created, or resumed)."),
    trials: int = typer.Option(0, "--trials", help="Trials to add to the study (each scores one point)."),
    case: str = typer.Option(None, "--case", help="New study: cases, 1,2 (one trailer) or 3 (two trailers) [1,2]."),
    units: str = typer.Option(None, "--units", help="New study: units per dimension [2-10]."),
    versions: str = typer.Option(None, "--versions", help="New study: versions [1-6]."),
    runs: int = typer.Option(None, "--runs", help="New study: screening runs per cell [4]."),
    seed: int = typer.Option(None, "--seed", help="New study: screening seed [10000]."),
    target: str = typer.Option(None, "--target", help="New study: a CSV of target rates in the thesis layout "
                                                      "[the thesis's Tables 5.2-5.4]."),
    fix: list[str] = typer.Option(None, "--fix", help="New study: hold a search parameter at a value, "
                                                      "e.g. --fix arithmetic=integer."),
    start_from: str = typer.Option(None, "--start-from", help="Queue the best point of this other study first."),
    rescore_top: int = typer.Option(0, "--rescore", help="Re-score the best K points with --rescore-runs runs."),
    rescore_runs: int = typer.Option(30, "--rescore-runs", help="Runs per cell when re-scoring."),
    rescore_seed: int = typer.Option(20_000, "--rescore-seed", help="Seed when re-scoring (not the screen's, not 0)."),
    report_out: str = typer.Option(None, "--report", help="Write the study's report (markdown) to this file."),
    threads: int = typer.Option(None, "--threads", help="Worker threads, or with --engine dask and no "
                                                        "--scheduler the LocalCluster's workers [default: all cores]."),
    engine: str = typer.Option("local", "--engine", help="Where each trial's runs are computed: local or dask "
                                                         "(a Dask cluster; the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address "
                                                            "[default: start a LocalCluster]."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
) -> None:
    """Search the parameters and readings the thesis leaves open, jointly, against its tables (Optuna TPE)."""
    _fast_kernel_start()
    import dataclasses
    from pathlib import Path

    from somrl.runner.grid import parse_int_set

    if trials < 0:
        raise ValueError(f"trials: must be an integer >= 0, got {trials}")
    if rescore_top < 0 or rescore_runs < 1:
        raise ValueError("rescore, rescore-runs: must be >= 0 and >= 1")
    if threads is not None and threads < 1:
        raise ValueError(f"threads: must be an integer >= 1, got {threads}")
    if target is not None and not Path(target).is_file():
        raise ValueError(f"target: {target} is not a file")
    if start_from is not None and not Path(start_from).is_file():
        raise ValueError(f"start-from: {start_from} is not a file")
    if report_out is not None and not Path(report_out).resolve().parent.is_dir():
        raise ValueError(f"report: folder {Path(report_out).resolve().parent} does not exist")
    from somrl.calibrate import StudySpec
    from somrl.calibrate.study import best_point, open_study, report_markdown, rescore, run_study, start_points

    fixed = _assignments(fix, "fix", "PARAMETER")
    given = [v is not None for v in (case, units, versions, runs, seed, target)] + [bool(fixed)]
    spec = None
    if not Path(study).exists() or any(given):
        # options left out of a resumed study are the stored ones; those given must match them
        stored = open_study(study, None)[1] if Path(study).exists() else StudySpec()
        spec = StudySpec.make(
            parse_int_set(case, "case", 1, 3) if case is not None else stored.cases,
            parse_int_set(units, "units", 2, 1000) if units is not None else stored.units,
            parse_int_set(versions, "versions", 1, 6) if versions is not None else stored.versions,
            stored.runs if runs is None else runs, stored.seed if seed is None else seed, target,
            fixed if fix else dict(stored.fixed))
        if target is None and Path(study).exists():  # keep the stored target (maybe from a user's CSV)
            spec = dataclasses.replace(spec, target=stored.target, target_name=stored.target_name)
    from somrl.runner.engines import make_engine

    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner, _progress(not no_progress) as bar:  # reach the cluster before the study is touched
        job = {}

        def start(number, what="trial"):
            if "id" in job:
                bar.remove_task(job["id"])
            job["id"] = bar.add_task(f"{what} {number}", total=None)

        def runs_done(n, total):
            bar.update(job["id"], completed=n, total=total)

        def end(number, score):
            bar.console.print(f"trial {number}: MAD {score.mad:.2f} ("
                              + ", ".join(f"case {c} {m:.2f}" for c, m in score.mad_by_case.items())
                              + f"), claims {len(score.claims_held)}/{score.claims_decided}")

        scope = spec.scope if spec is not None else open_study(study, None)[1].scope
        first = start_points(start_from, scope) if start_from else None
        st, spec = run_study(study, spec, trials, threads, start, runs_done, end, first, engine=runner)
        if rescore_top:
            for number, score in rescore(study, rescore_top, rescore_runs, rescore_seed, threads,
                                         lambda n: start(n, "re-scoring trial"), runs_done, engine=runner):
                bar.console.print(f"trial {number} re-scored ({rescore_runs} runs, seed {rescore_seed}): "
                                  f"MAD {score.mad:.2f}, claims {len(score.claims_held)}/{score.claims_decided}")
    st, spec = open_study(study, None)
    best = best_point(st, spec)
    if best is not None:
        number, point, score = best
        typer.echo(f"best: trial {number}, MAD {score.mad:.2f}; config " + json.dumps(point.config)
                   + (f"; task {json.dumps(point.task)}" if point.task else ""))
    if report_out is not None:
        from somrl.files import write_atomic

        write_atomic(report_out, report_markdown(st, spec).encode())
        typer.echo(f"report: {report_out}")


@app.command()
def probe(
    task: str = typer.Option("two-trailers", "--task", help="Task name."),
    start_angle: float = typer.Option(None, "--start-angle", help="Two trailers: start angles ±this many degrees."),
    success: str = typer.Option(None, "--success", help="Success test: bumper or point."),
    failure_hitches: int = typer.Option(None, "--failure-hitches", help="Hitch angles the failure test checks."),
    update: str = typer.Option(None, "--update", help="Rig update order: simultaneous or sequential."),
    trials: int = typer.Option(1000, "--trials", help="Start positions each sign policy is scored on."),
    runs: int = typer.Option(30, "--runs", help="Runs of the 2- and 3-unit fixed learners."),
    seed: int = typer.Option(1, "--seed", help="Seed of the policy scores and of the learners' runs."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a learner config field. " + _SET_FIELDS),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Score every sign policy (2 units per input) on a task, and where the fixed learners settle."""
    _fast_kernel_start()
    import numpy as np

    from somrl.thesis import thesis_values
    from somrl.runner import run_batch
    from somrl.runner.probe import policy_label, settled_policies, sign_policy_rates

    from somrl.runner.batch import check_run_arguments

    check_run_arguments(runs, trials, seed=seed)
    t = _task(task).with_readings(success, failure_hitches, update, start_angle)
    d = t.n_inputs
    rates = sign_policy_rates(t, trials, seed)
    order = np.argsort(-rates, kind="stable")
    learners = {}
    for units in (2, 3):
        for version in (1, 2):
            cfg = _config(version, units, overrides, t)
            learners[f"v{version}@{units}"] = run_batch(t, cfg, runs=runs, seed=seed).ultimate_success_rate()
    settled = {f"v{v}": settled_policies(t, _config(v, 2, overrides, t), runs=min(runs, 20), seed=seed) for v in (1, 2)}
    thesis = thesis_values()
    ref = {f"v{v}@{u}": thesis.get((t.case, u, v)) for u in (2, 3) for v in (1, 2)}
    data = {
        "task": t.summary(),
        "policies": len(rates), "best": [{"policy": policy_label(int(k), d), "percent": float(rates[k])}
                                         for k in order[:5]],
        "policies_above_5_percent": int((rates > 5).sum()),
        "learners_ultimate": learners, "thesis": ref,
        "settled": {v: [{"policy": policy_label(k, d), "runs": n, "percent": float(rates[k])}
                        for k, n in c.most_common(5)] for v, c in settled.items()},
    }
    if as_json:
        typer.echo(json.dumps(_tidy(data)))
        return
    typer.echo(f"{t.name} (case {t.case}): {len(rates)} sign policies scored on {trials} starts; "
               f"{data['policies_above_5_percent']} succeed more than 5 % of the time")
    typer.echo("best: " + ", ".join(f"{b['policy']} {b['percent']:.1f} %" for b in data["best"]))
    typer.echo("fixed learners, ultimate success rate (thesis): " + ", ".join(
        f"{k} {x:.1f} %" + (f" ({ref[k]:.2f})" if ref.get(k) is not None else "") for k, x in learners.items()))
    for v, rows in data["settled"].items():
        typer.echo(f"{v} at 2 units settles on: " + ", ".join(f"{r['policy']} x{r['runs']} ({r['percent']:.1f} %)"
                                                            for r in rows))


def _readings(items: list[str] | None) -> dict:
    """``--reading NAME=VALUE`` options (JSON values, else the bare string), checked by name."""
    from somrl.tasks import READINGS

    out = _assignments(items, "--reading", "NAME")
    unknown = sorted(set(out) - set(READINGS))
    if unknown:
        raise ValueError(f"reading: unknown reading(s) {unknown}; allowed: {', '.join(READINGS)}")
    return out


def _task_list(spec: str) -> list:
    from somrl.thesis import CASE_TASKS

    names = list(CASE_TASKS.values()) if spec == "all" else [x.strip() for x in spec.split(",") if x.strip()]
    if not names:
        raise ValueError(f"task: expected a task name, a comma-separated list or 'all', got {spec!r}")
    return [_task(n) for n in names]


@app.command()
def ceiling(
    task: str = typer.Option("small-angles", "--task", help="Task name, a comma-separated list, or 'all' "
                                                           "(the three simulated tasks)."),
    units: str = typer.Option("4", "--units", help="Units per input: one size, a range like 2-10 or a list."),
    version: int = typer.Option(1, "--version", "-v", help="The fixed partition's version: 1 or 2 (the same "
                                                          "regions; versions 3-6 learn theirs)."),
    readings: list[str] = typer.Option(None, "--reading", metavar="NAME=VALUE",
        help="A reading of the task's text, repeatable; see `somrl ceiling --list-readings`."),
    list_readings: bool = typer.Option(False, "--list-readings", help="List the task readings and exit."),
    seed: int = typer.Option(0, "--seed", help="Seed of the search's starts and draws."),
    fresh: int = typer.Option(None, "--fresh", help="Fresh starts the answer is re-scored on [5000]."),
    search_fields: list[str] = typer.Option(None, "--search", metavar="FIELD=VALUE",
        help="A number of the search (somrl.runner.ceiling.CeilingSearch), repeatable."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a learner config field (the arithmetic the partition is read in). " + _SET_FIELDS),
    out: str = typer.Option(None, "--out", help="Folder of found ceilings (created; re-running resumes)."),
    ours: list[str] = typer.Option(None, "--ours", help="A CSV of our ultimate success rates in the thesis "
                                                        "layout (somrl report's table-5.x.csv), for the table; "
                                                        "repeatable."),
    quick: bool = typer.Option(False, "--quick", help="The quick search (CeilingSearch.quick: about 8x cheaper)."),
    markdown: str = typer.Option(None, "--markdown", help="Write the ceiling table as markdown to this file."),
    threads: int = typer.Option(None, "--threads", help="Worker threads [default: all cores]."),
    engine: str = typer.Option("local", "--engine", help="local or dask (the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
) -> None:
    """The best sign policy over the fixed partition: what no version 1 or 2 can exceed on a task."""
    if list_readings:
        from somrl.tasks import READINGS

        for r in READINGS.values():
            typer.echo(f"{r.name}: {r.allowed} [default {r.default}] -- {r.reads} ({r.source})")
        return
    _fast_kernel_start()
    from somrl.runner.batch import check_run_arguments
    from somrl.report.ceilings import thesis_margin
    from somrl.runner.ceiling import CeilingSearch, CeilingTable, ceiling_config, find_ceiling, policy_table
    from somrl.runner.engines import make_engine
    from somrl.runner.grid import parse_int_set

    if version not in (1, 2):
        raise ValueError(f"version: the ceiling is defined for the fixed partition of versions 1-2, got {version}"
                         f" (versions 3-6 learn their partitions)")
    check_run_arguments(threads=threads, seed=seed)
    unit_list = parse_int_set(units, "units", 2, 1000)
    reading = _readings(readings)
    tasks = [t.with_reading(**reading) for t in _task_list(task)]
    fields = _assignments(search_fields, "--search", "FIELD")
    if fresh is not None:
        fields["fresh"] = fresh
    search = CeilingSearch.from_dict(fields, CeilingSearch.quick() if quick else None)
    over = _checked_overrides(overrides)
    for t in tasks:  # every request checked before any work
        ceiling_config(t, unit_list[0], over)
    ours_values = None
    if ours:
        from somrl.thesis import thesis_values

        ours_values = {}
        for path in ours:
            try:
                ours_values |= thesis_values(path)
            except (OSError, KeyError, ValueError) as e:
                raise ValueError(f"ours: cannot read {path} as a table in the thesis layout ({e})") from None
    if markdown is not None:
        check_writable(markdown, "markdown")
    table = CeilingTable(out) if out is not None else None
    found = []
    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner, _progress(not no_progress) as bar:
        job = bar.add_task("ceilings", total=len(tasks) * len(unit_list))
        for t in tasks:
            for u in unit_list:
                bar.update(job, description=f"{t.name}, {u} units")
                if table is not None:
                    c, _ = table.get(t, u, search, seed, over, engine=runner)
                else:
                    c = find_ceiling(t, u, search, seed, engine=runner, overrides=over)
                found.append(c)
                bar.advance(job)
    from somrl.report.ceilings import ceiling_markdown, ceiling_rows

    rows = ceiling_rows(found, ours_values)
    if markdown is not None:
        from somrl.files import write_atomic

        write_atomic(markdown, ceiling_markdown(rows).encode())
    if as_json:
        typer.echo(json.dumps(_tidy({"ceilings": [c.to_dict() | {"table": policy_table(c)} for c in found],
                                     "rows": rows})))
        return
    for c, r in zip(found, _rows_in_order(found, rows)):
        lo, hi = c.interval
        how = (f"every one of the {2 ** (c.units ** c.task.n_inputs)} policies" if c.exhaustive
               else "a lower bound: cross-entropy search and greedy flips")
        typer.echo(f"{c.task.name}, {c.units} units per input: ceiling {c.percent:.1f} % [{lo:.1f}, {hi:.1f}] on "
                   f"{c.starts} fresh starts ({how}; {c.seconds:.0f} s)")
        th = [f"v{v} {value:.2f} %" + (" (above the ceiling)" if above else "")
              for v in (1, 2) for value, above in [thesis_margin(c, v)] if value is not None]
        if th:
            typer.echo("  thesis: " + ", ".join(th))
        typer.echo(policy_table(c))
        typer.echo("")
    if markdown is not None:
        typer.echo(f"table: {markdown}")


def _rows_in_order(found, rows):
    """``rows`` (sorted by case and size) in the order of ``found``."""
    by = {(r["task"], r["units"]): r for r in rows}
    return [by[(c.task.name, c.units)] for c in found]


def _checked_overrides(overrides: list[str] | None) -> dict:
    from somrl.learner.config import checked_overrides

    return checked_overrides(_assignments(overrides, "--set", "FIELD"))


plot_app = typer.Typer(help="Figures: trajectories, animations, partitions, learning curves, size curves, "
                                    "single runs.", no_args_is_help=True)
app.add_typer(plot_app, name="plot")


@app.command()
def memory(
    version: int = typer.Option(6, "--version", help="Learning-system version, 1-6."),
    units: int = typer.Option(8, "--units", help="Units per input dimension."),
    task: str = typer.Option("small-angles", "--task", help="Task name (sets the number of inputs)."),
    reserved: int = typer.Option(None, "--reserved", help="Bytes of the 32 KB set aside for code, run-time "
                                                          "and stack [16384]."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a field of the robot build (integer, 16-bit words, every 5th state logged). " + _SET_FIELDS),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """The robot build's memory (bytes, from its arrays) and work (operations) for one version (Table 6.1)."""
    from somrl.learner.memory import CODE_AND_STACK, HANDYBOARD_RAM, footprint

    t = _task(task)
    config = _config(version, units, overrides, task=t, build="robot")
    f = footprint(config, t.n_inputs, CODE_AND_STACK if reserved is None else reserved)
    if as_json:
        typer.echo(json.dumps({"task": t.name, "config": config.to_dict(), **f.to_dict()}))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"version {version}, {units} units/dim, {t.name} ({t.n_inputs} inputs), "
                        f"{config.word_size}-bit words")
    table.add_column("array")
    table.add_column("elements", justify="right")
    table.add_column("bytes", justify="right")
    for name, (n, b) in f.arrays.items():
        table.add_row(name, f"{n:,}", f"{b:,}")
    table.add_row("[bold]data[/bold]", "", f"[bold]{f.data_bytes:,}[/bold]")
    console = Console()
    console.print(table)
    verdict = "fits" if f.fits else "does NOT fit"
    console.print(f"{f.data_bytes:,} B of data + {f.reserved:,} B reserved for code, run-time and stack "
                  f"= {f.data_bytes + f.reserved:,} of {HANDYBOARD_RAM:,} B: {verdict}")
    for name, n in (f.per_step | f.per_trial).items():
        console.print(f"  {name}: {n:,}" + (" per step" if name in f.per_step else " per trial"))


@app.command("export-c")
def export_c_command(
    out: str = typer.Argument(..., help="Folder for somrl_learner.h and somrl_learner.c (created)."),
    version: int = typer.Option(6, "--version", help="Learning-system version 1-6 (3 and 4 only with "
                                                     "--any-version)."),
    units: int = typer.Option(8, "--units", help="Units per input dimension."),
    task: str = typer.Option("small-angles", "--task", help="Task name (sets the inputs and their bounds)."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a field of the robot build (integer, 16-bit words, every 5th state logged). " + _SET_FIELDS),
    no_memory_check: bool = typer.Option(False, "--no-memory-check",
                                         help="Export even what would not fit the Handyboard's 32 KB."),
    any_version: bool = typer.Option(False, "--any-version",
                                     help="Export versions 3 and 4 too, which the thesis did not run on the robot."),
) -> None:
    """Write a dependency-free C99 implementation of the 16-bit learner (no malloc; init, act, end_trial)."""
    from pathlib import Path

    from somrl.export import export_c
    from somrl.learner.memory import footprint

    t = _task(task)
    config = _config(version, units, overrides, task=t, build="robot")
    f = footprint(config, t.n_inputs)
    if Path(out).exists() and not Path(out).is_dir():
        raise ValueError(f"out: {out} exists and is not a folder")
    paths = export_c(out, config, t.input_bounds, check_memory=not no_memory_check, thesis_versions=not any_version)
    for p in paths:
        typer.echo(str(p))
    typer.echo(f"version {version}, {units} units/dim, {t.name}: {f.data_bytes:,} bytes of state "
               f"(static arrays); compile with any C99 compiler, e.g. cc -std=c99 -O2 -c {paths[1].name}")


def _noise(items: list[str] | None, off: bool):
    """The robot's noise: its defaults, or none with --no-noise, and --noise SOURCE=VALUE on top."""
    from somrl.tasks import NO_NOISE, ROBOT_NOISE

    changes = _assignments(items, "--noise", "SOURCE")
    return (NO_NOISE if off else ROBOT_NOISE).replace(**changes)


def _with_store(out: str, threads, engine: str, scheduler, no_progress: bool, what: str, compute):
    """Run ``compute(store=, threads=, engine=, progress=)`` on the engine asked for, its batches
    kept as cells of the result store ``out/store`` (an interrupted run resumes)."""
    from pathlib import Path

    from somrl.runner.batch import check_run_arguments
    from somrl.runner.engines import make_engine
    from somrl.store import ResultStore

    check_run_arguments(threads=threads)
    if Path(out).exists() and not Path(out).is_dir():
        raise ValueError(f"out: {out} exists and is not a folder")
    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner, _progress(not no_progress) as bar:
        store = ResultStore(Path(out) / "store")
        task_id = bar.add_task(what, total=None)
        try:
            return compute(store=store, threads=threads, engine=runner,
                           progress=lambda n: bar.update(task_id, completed=n))
        except KeyboardInterrupt:
            typer.echo(f"\ninterrupted: the finished batches are kept in {out}/store; the same command resumes",
                       err=True)
            raise typer.Exit(130) from None


_ROBOT_VERSIONS_HELP = "Version 1, 2, 5 or 6 (repeatable) [default: all four]."


def _robot_arguments(version, units: int, overrides, fmt: str, runs: int, trials, seed: int, check_memory: bool,
                     thesis_versions: bool):
    """The versions and the robot build's --set fields of a robot command, checked (with the figure
    format and the run counts) before anything runs (:func:`somrl.runner.robot.robot_configs`)."""
    from somrl.learner.config import checked_overrides
    from somrl.plots import FORMATS
    from somrl.runner.batch import check_run_arguments
    from somrl.runner.robot import ROBOT_VERSIONS, robot_configs

    if fmt not in FORMATS:
        raise ValueError(f"format: must be one of {', '.join(FORMATS)}, got {fmt!r}")
    versions = tuple(version) if version else ROBOT_VERSIONS
    fields = checked_overrides(_assignments(overrides, "--set", "FIELD"))
    check_run_arguments(runs=runs, trials=trials, seed=seed)
    robot_configs(versions, units, fields, check_memory, thesis_versions)
    return versions, fields


@app.command("robot-experiment")
def robot_experiment_command(
    version: list[int] = typer.Option(None, "--version", "-v", help=_ROBOT_VERSIONS_HELP),
    runs: int = typer.Option(3, "--runs", help="Runs per version on the robot (the thesis: 3)."),
    trials: int = typer.Option(None, "--trials", help="Trials per run on the robot [150]."),
    units: int = typer.Option(8, "--units", help="Units per input dimension (the thesis: 8)."),
    seed: int = typer.Option(0, "--seed", help="Seed (run i uses child i)."),
    noise: list[str] = typer.Option(None, "--noise", metavar="SOURCE=VALUE",
        help="Set a noise source's magnitude (repeatable); SOURCE is one of: jitter, nonlinearity, quantisation, "
             "steering_slop, steering_delay, wheel_slip, positioning, hitch_dropout."),
    no_noise: bool = typer.Option(False, "--no-noise", help="Start from no noise instead of the robot's defaults."),
    sim_runs: int = typer.Option(100, "--sim-runs", help="Simulated runs drawn behind each version (the thesis: 100)."),
    sim_trials: int = typer.Option(500, "--sim-trials", help="Trials of each simulated run (the thesis: 500)."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a field of the robot build (integer, 16-bit words, every 5th state logged). " + _SET_FIELDS),
    out: str = typer.Option("robot-experiment", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = typer.Option(None, "--threads", help="Worker threads [default: all cores]."),
    engine: str = typer.Option("local", "--engine", help="local or dask (the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    no_memory_check: bool = typer.Option(False, "--no-memory-check",
                                         help="Run even what would not fit the Handyboard's 32 KB."),
    any_version: bool = typer.Option(False, "--any-version",
                                     help="Run versions 3 and 4 too, which the thesis did not run on the robot."),
) -> None:
    """§5.2 emulated: the 16-bit build learns on the noisy robot; its runs in 10-trial blocks over the simulation average (Figures 5.31-5.42)."""
    _fast_kernel_start()
    from somrl.runner.batch import check_run_arguments
    from somrl.runner.robot import robot_experiment

    from somrl.runner.robot import RobotExperiment

    versions, fields = _robot_arguments(version, units, overrides, fmt, runs, trials, seed, not no_memory_check,
                                        not any_version)
    nz = _noise(noise, no_noise)
    check_run_arguments(runs=sim_runs, trials=sim_trials)
    RobotExperiment.check_trials(150 if trials is None else trials, sim_trials)
    exp = _with_store(out, threads, engine, scheduler, no_progress, "robot experiment", lambda **kw: robot_experiment(
        versions, runs, units, seed, nz, trials, sim_runs, sim_trials, fields, check_memory=not no_memory_check,
        thesis_versions=not any_version, **kw))
    paths = exp.write(out, fmt)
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


@app.command("robot-sensitivity")
def robot_sensitivity_command(
    version: list[int] = typer.Option(None, "--version", "-v", help=_ROBOT_VERSIONS_HELP),
    source: list[str] = typer.Option(None, "--source", help="A noise source (repeatable) [default: all eight]."),
    levels: str = typer.Option("0,1,2,4,8", "--levels", help="Magnitudes as multiples of each source's reference "
                                                            "(its robot default; one 8-bit A/D count for the "
                                                            "quantisation), comma-separated."),
    runs: int = typer.Option(50, "--runs", help="Runs per point."),
    trials: int = typer.Option(500, "--trials", help="Trials per run (the ultimate rate is over the last 50)."),
    units: int = typer.Option(8, "--units", help="Units per input dimension."),
    seed: int = typer.Option(0, "--seed", help="Seed of every point (run i uses child i)."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a field of the robot build. " + _SET_FIELDS),
    out: str = typer.Option("robot-sensitivity", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = typer.Option(None, "--threads", help="Worker threads [default: all cores]."),
    engine: str = typer.Option("local", "--engine", help="local or dask (the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
    no_memory_check: bool = typer.Option(False, "--no-memory-check",
                                         help="Run even what would not fit the Handyboard's 32 KB."),
    any_version: bool = typer.Option(False, "--any-version",
                                     help="Run versions 3 and 4 too, which the thesis did not run on the robot."),
) -> None:
    """How the robot build's ultimate success rate falls as each noise source grows alone: one plot per source."""
    _fast_kernel_start()
    from somrl.runner.robot import noise_sensitivity, sensitivity_magnitudes
    from somrl.tasks import NOISE_SOURCES

    versions, fields = _robot_arguments(version, units, overrides, fmt, runs, trials, seed, not no_memory_check,
                                        not any_version)
    try:
        level_list = [float(x) for x in levels.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"levels: must be comma-separated numbers >= 0, got {levels!r}") from None
    if not level_list or any(not (x >= 0) for x in level_list):
        raise ValueError(f"levels: must be comma-separated numbers >= 0, got {levels!r}")
    sources = tuple(source) if source else NOISE_SOURCES
    for s in sources:
        if s not in NOISE_SOURCES:
            raise ValueError(f"source: must be one of {', '.join(NOISE_SOURCES)}, got {s!r}")
    sensitivity_magnitudes(sources, level_list)  # every magnitude checked before anything is written
    result = _with_store(out, threads, engine, scheduler, no_progress, "noise sensitivity",
                               lambda **kw: noise_sensitivity(versions, sources, level_list, runs, trials, units, seed,
                                                              fields, check_memory=not no_memory_check,
        thesis_versions=not any_version, **kw))
    for p in result.write(out, fmt):
        typer.echo(str(p))


def _per_method(items: list[str] | None, names: list[str], option: str, what: str) -> dict[str, int]:
    """``N`` (every method) or ``METHOD=N`` options as ``{method: N}``, later ones on top."""
    from somrl.runner.batch import check_count

    out: dict[str, int] = {}
    for item in items or []:
        key, sep, raw = item.rpartition("=")
        try:
            n = int(raw)
        except ValueError:
            raise ValueError(f"{option}: expected N or METHOD=N with N a whole number of {what}, got {item!r}") from None
        check_count(option, n)
        for m in ([key] if sep else names):
            if m not in names:
                raise ValueError(f"{option}: {m!r} is not among the methods compared ({', '.join(names)})")
            out[m] = n
    return out


@app.command()
def compare(
    task: str = typer.Option("large-angles", "--task", help="Task name (see `somrl tasks`)."),
    runs: list[str] = typer.Option(None, "--runs", metavar="N|METHOD=N",
                                   help="Runs per method: N for every method, or METHOD=N (repeatable) [30]."),
    methods: str = typer.Option(",".join(("v2", "v6", "boxes", "ase-ace", "sarsa", "dqn", "ppo")), "--methods",
                                help="Comma-separated: v1-v6 (Hougen's versions at the thesis's best size), boxes, "
                                     "ase-ace, sarsa, dqn, ppo (dqn and ppo need the [baselines] extra)."),
    budget: list[str] = typer.Option(None, "--budget", metavar="N|METHOD=N",
                                     help="Trials per run: N for every method, or METHOD=N (repeatable) "
                                          "[default: the task's trials]."),
    seed: int = typer.Option(0, "--seed", help="Seed (run i of every method starts from the same states)."),
    out: str = typer.Option("comparison", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = typer.Option(None, "--threads", help="Worker threads [default: all cores]."),
    engine: str = typer.Option("local", "--engine", help="local or dask (the [cluster] extra)."),
    scheduler: str = typer.Option(None, "--scheduler", help="With --engine dask: the scheduler's address."),
    no_progress: bool = typer.Option(False, "--no-progress", help="Hide the progress bar."),
    as_json: bool = typer.Option(False, "--json", help="Print the table as one JSON object."),
) -> None:
    """Learning speed from a bare success/failure signal: Hougen's versions against BOXES, ASE/ACE, SARSA(λ), DQN, PPO."""
    _fast_kernel_start()
    from somrl.plots import FORMATS
    from somrl.runner.batch import check_run_arguments
    from somrl.runner.compare import COMPARE_METHODS, compare as run_compare

    t = _task(task)
    if fmt not in FORMATS:
        raise ValueError(f"format: must be one of {', '.join(FORMATS)}, got {fmt!r}")
    names = [m.strip() for m in methods.split(",") if m.strip()]
    for m in names:
        if m not in COMPARE_METHODS:
            raise ValueError(f"methods: must be among {', '.join(COMPARE_METHODS)}, got {m!r}")
    if not names:
        raise ValueError(f"methods: give at least one of {', '.join(COMPARE_METHODS)}")
    budgets = _per_method(budget, names, "budget", "trials")
    run_counts = {m: 30 for m in names} | _per_method(runs, names, "runs", "runs")
    check_run_arguments(seed=seed)
    if any(m in ("dqn", "ppo") for m in names):
        from somrl.peers.deep import baselines_available

        if not baselines_available():
            raise ValueError("methods: dqn and ppo need stable-baselines3; install the baselines extra "
                             "(pip install 'somrl[baselines]') or leave them out of --methods")
    result = _with_store(out, threads, engine, scheduler, no_progress, f"compare on {t.name}",
                               lambda **kw: run_compare(t, names, run_counts, budgets, seed, **kw))
    paths = result.write(out, fmt)
    if as_json:
        typer.echo(json.dumps(_tidy({"task": t.name, "methods": {
            n: result.summaries[n].to_dict() for n in names}, "files": [str(p) for p in paths]})))
        return
    typer.echo(result.table_markdown())
    for p in paths:
        typer.echo(str(p))


def _trained_agent(system: str | None, task: str, version: int, units: int, trials: int | None, seed: int,
                   overrides: list[str] | None):
    """The agent to plot: a saved system, or the first run of a fresh `train` with these options."""
    _fast_kernel_start()
    from somrl.learner import Agent
    from somrl.learner.agent import check_fits

    if system is not None:
        agent = Agent.load(system)
        name = task or agent.metadata.get("task")
        if name is None:
            raise ValueError("task: the file names no task; give --task")
        t = _task(name)
        check_fits(agent.bounds, t, system)
        return agent, t
    from somrl.runner import run_batch

    t = _task(task or "small-angles")
    config = _config(version, units, overrides, t)
    result = run_batch(t, config, runs=1, trials=trials, seed=seed, keep_first=True)
    return Agent.from_system(config, t.input_bounds, result.first_system), t


def _check_figure_path(out: str) -> None:
    """Bad figure file names fail before any training starts."""
    from pathlib import Path

    from somrl.plots import FORMATS

    if Path(out).suffix.lower().lstrip(".") not in FORMATS:
        raise ValueError(f"out: the file name must end in .png, .svg or .pdf, got {out!r}")
    check_writable(out, "out")


def _store_cells(store_dir: str, **key) -> list:
    """The finished cells of a store whose request matches ``key`` (case, units, version)."""
    from somrl.store import CellRequest, ResultStore
    from somrl.thesis import CASE_TASKS

    store = ResultStore(store_dir, create=False)
    cases = {name: case for case, name in CASE_TASKS.items()}
    for k, reason in store.damaged():
        pos = CellRequest.position(k)
        if pos is None:
            continue
        where = {"case": cases.get(pos[0], 0), "version": pos[1], "units": pos[2]}
        if all(where[f] == v for f, v in key.items()):
            raise ValueError(f"store: cell {k} is damaged ({reason}); `somrl reproduce` recomputes it")
    return [c for c in store.cells() if all(getattr(c.request, k) == v for k, v in key.items())]


def _start_options(distance, goal_angle, hitch_angles) -> dict:
    opts = {}
    if distance is not None:
        opts["distance"] = distance
    if goal_angle is not None:
        opts["goal_angle"] = goal_angle
    if hitch_angles is not None:
        try:
            opts["hitch_angles"] = [float(x) for x in hitch_angles.split(",")]
        except ValueError:
            raise ValueError(f"hitch-angles: expected degrees separated by commas, got {hitch_angles!r}") from None
    return opts


_SYSTEM = typer.Option(None, "--system", help="A system saved by `somrl train --save` [default: train one now].")
_TASK = typer.Option(None, "--task", help="Task [default: the system's, or small-angles].")
_VERSION = typer.Option(6, "--version", "-v", help="Version to train when no --system is given.")
_UNITS = typer.Option(6, "--units", "-u", help="Units per input to train when no --system is given.")
_TRIALS = typer.Option(None, "--trials", help="Training trials [default: the task's].")
_SEED = typer.Option(0, "--seed", help="Training seed.")
_SET = typer.Option(None, "--set", metavar="FIELD=VALUE",
    help="Override a config field for training. " + _SET_FIELDS)
_TRIAL_SEED = typer.Option(0, "--trial-seed", help="Seed of the plotted trial's start.")
_DIST = typer.Option(None, "--distance", help="Explicit start distance (inches).")
_GOAL = typer.Option(None, "--goal-angle", help="Explicit start goal angle (degrees).")
_HITCH = typer.Option(None, "--hitch-angles", help="Explicit start hitch angle(s), degrees, comma-separated.")


@plot_app.command("trajectory")
def plot_trajectory(
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
    system: str = _SYSTEM, task: str = _TASK, version: int = _VERSION, units: int = _UNITS,
    trials: int = _TRIALS, seed: int = _SEED, overrides: list[str] = _SET, trial_seed: int = _TRIAL_SEED,
    distance: float = _DIST, goal_angle: float = _GOAL, hitch_angles: str = _HITCH,
    every: int = typer.Option(None, "--every", help="Draw the rig every k steps [default: 10; 15 for two trailers]."),
) -> None:
    """One trial of a trained system: the rig every k-th step from start to end (Figures 4.6, 5.21)."""
    from somrl.plots.trajectory import rollout, trajectory_figure

    _check_figure_path(out)
    if every is not None and every < 1:
        raise ValueError(f"every: must be an integer >= 1, got {every}")
    agent, t = _trained_agent(system, task, version, units, trials, seed, overrides)
    trial = rollout(t, agent, seed=trial_seed, options=_start_options(distance, goal_angle, hitch_angles))
    typer.echo(str(trajectory_figure(trial, out, every=every)))


@plot_app.command("animate")
def plot_animate(
    out: str = typer.Option(..., "--out", help="Output file (.gif)."),
    system: str = _SYSTEM, task: str = _TASK, version: int = _VERSION, units: int = _UNITS,
    trials: int = _TRIALS, seed: int = _SEED, overrides: list[str] = _SET, trial_seed: int = _TRIAL_SEED,
    distance: float = _DIST, goal_angle: float = _GOAL, hitch_angles: str = _HITCH,
    fps: int = typer.Option(30, "--fps", help="GIF frames per second (1-50); each frame shows every k-th step."),
    every: int = typer.Option(2, "--every", help="Keep every k-th step's frame."),
) -> None:
    """One trial of a trained system as a GIF, from the environment's rgb_array frames."""
    from somrl.plots.trajectory import animate_trial, check_animation, rollout

    check_animation(out, fps, every)  # before any training
    check_writable(out, "out")
    agent, t = _trained_agent(system, task, version, units, trials, seed, overrides)
    trial = rollout(t, agent, seed=trial_seed, options=_start_options(distance, goal_angle, hitch_angles),
                    frames=True, render_size=(400, 400))
    typer.echo(str(animate_trial(trial, out, fps=fps, every=every)))


@plot_app.command("partitions")
def plot_partitions(
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
    task: str = typer.Option("small-angles", "--task", help="Task name."),
    version: int = typer.Option(6, "--version", "-v", help="Version 1-6."),
    units: int = typer.Option(6, "--units", "-u", help="Units per input."),
    after: str = typer.Option("0,50,500", "--after", help="Snapshots after these trial counts."),
    seed: int = typer.Option(0, "--seed", help="Seed of the run (run 0 of this seed)."),
    slice_at: float = typer.Option(None, "--slice",
                                   help="Two trailers: the hitch-2 angle of the slice (degrees) [0]."),
    overrides: list[str] = typer.Option(None, "--set", metavar="FIELD=VALUE",
        help="Override a config field. " + _SET_FIELDS),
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


@plot_app.command("curves")
def plot_curves(
    source: str = typer.Argument(..., help="A result store (`somrl reproduce`) or a JSON file (`somrl train --json`)."),
    case: int = typer.Option(None, "--case", help="With a store: case 1, 2 or 3."),
    units: int = typer.Option(None, "--units", help="With a store: units per input."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """Learning curves with 95 % bootstrap bands: a store's six-panel page, or one `train` result."""
    from pathlib import Path

    from somrl.plots.curves import learning_curve_pages, single_curve_figure

    _check_figure_path(out)
    src = Path(source)
    if src.is_file():
        try:
            data = json.loads(src.read_text())
            rows = data["success_by_run"]
            import numpy as np

            success = np.array([[c == "1" for c in r] for r in rows], dtype=bool)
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


@plot_app.command("sizes")
def plot_sizes(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    case: int = typer.Option(..., "--case", help="Case 1, 2 or 3."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """Ultimate success rate against size for each version, next to the thesis (Tables 5.2-5.4 as curves)."""
    from pathlib import Path

    from somrl.plots.curves import sizes_figure
    from somrl.report.tables import summarise
    from somrl.thesis import thesis_values

    _check_figure_path(out)
    cells = _store_cells(store_dir, case=case)
    if not cells:
        raise ValueError(f"case: {store_dir} holds no cell of case {case}")
    thesis = thesis_values()
    typer.echo(str(sizes_figure(summarise(cells, thesis), case, Path(out), thesis)))


@plot_app.command("run")
def plot_run(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    case: int = typer.Option(..., "--case", help="Case 1, 2 or 3."),
    units: int = typer.Option(..., "--units", help="Units per input."),
    version: int = typer.Option(..., "--version", "-v", help="Version 1-6."),
    run: int = typer.Option(0, "--run", help="Which run of the cell to draw."),
    block: int = typer.Option(10, "--block", help="Trials per block."),
    out: str = typer.Option(..., "--out", help="Output file (.png, .svg or .pdf)."),
) -> None:
    """One run over blocks of trials, on the background of its cell's average (as Figures 5.31-5.42)."""
    from pathlib import Path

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


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: usage errors and bad input become one line and exit code 2."""
    try:
        rc = app(args=argv, standalone_mode=False)
        if isinstance(rc, int):
            return rc
    except typer.Exit as e:
        return e.exit_code
    except typer.Abort:  # Ctrl-C (click turns KeyboardInterrupt into Abort)
        print("somrl: interrupted", file=sys.stderr)
        return 130
    except _UsageError as e:
        if type(e).__name__ == "NoArgsIsHelpError":  # bare `somrl`: show the help
            print(e.format_message())
            return 0
        msg = " ".join(e.format_message().split())
        print(f"somrl: error: {msg}", file=sys.stderr)
        return 2
    except _ClickException as e:
        print(f"somrl: error: {e.format_message()}", file=sys.stderr)
        return e.exit_code
    except ValueError as e:
        print(f"somrl: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
