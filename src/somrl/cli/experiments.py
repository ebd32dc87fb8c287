"""Commands that run the Chapter 5 grid into a result store, report it, upgrade it, and calibrate."""

from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from somrl.cli.app import app
from somrl.cli.options import (
    _assignments,
    _config,
    _override_keys,
    engine_option,
    no_progress_option,
    scheduler_option,
    seed_option,
    set_option,
    threads_option,
    units_option,
)
from somrl.cli.output import _announcing, _fast_kernel_start, _progress
from somrl.files import check_folder, write_atomic
from somrl.thesis import thesis_values


@app.command(short_help="Run the Chapter 5 grid into a store.")
def reproduce(
    out: str = typer.Option(..., "--out", help="Result store folder (created; re-running resumes)."),
    case: str = typer.Option("all", "--case", help="Cases: 1, 2, 3, a list like 1,3, or 'all'."),
    runs: int = typer.Option(100, "--runs", help="Runs per cell (the thesis: 100)."),
    units: str = units_option("2-10", help="Units per dimension: a range like 2-10 or a list."),
    versions: str = typer.Option("1-6", "--versions", help="Versions: a range like 1-6 or a list."),
    seed: int = seed_option(0, help="Seed of every cell (run i of each cell uses child i)."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's, 500 or 1000]."),
    threads: int = threads_option(help="Worker threads, or with --engine dask and no "
                                                        "--scheduler the LocalCluster's workers [default: all cores]."),
    overrides: list[str] = set_option("Override a config field in every cell."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Recompute the requested cells even if finished."),
    engine: str = engine_option(help="Where the runs are computed: local (this machine's "
                                                         "cores) or dask (a Dask cluster; the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address, "
                                                            "e.g. tcp://host:8786 [default: start a LocalCluster]."),
    no_progress: bool = no_progress_option(),
) -> None:
    """Run the Chapter 5 grid (cases x units x versions) into a resumable result store."""
    _fast_kernel_start()

    from somrl.runner.grid import grid_requests, parse_int_set, run_grid
    from somrl.runner.session import stored_session

    cases = parse_int_set(case, "case", 1, 3)
    unit_list = parse_int_set(units, "units", 2, 1000)
    version_list = parse_int_set(versions, "versions", 1, 6)
    extra = _config(1, 2, overrides).to_dict()
    extra = {k: v for k, v in extra.items() if k not in ("version", "units") and k in _override_keys(overrides)}
    requests = grid_requests(cases, unit_list, version_list, runs, seed, trials, extra)
    start = time.perf_counter()
    with stored_session(out, engine, threads, scheduler, requests) as (store, runner), \
            _progress(not no_progress) as bar, _announcing(not no_progress):
        state = {"cells": 0}

        def on_start(todo):
            state["todo"] = len(todo)
            if todo:  # nothing to run: no bar (the line after says what was reused)
                state["total"] = bar.add_task(f"{len(todo)} cell{'s' if len(todo) > 1 else ''} to run",
                                              total=sum(r.runs for r in todo))

        def on_runs(n):
            if "total" in state:
                bar.update(state["total"], completed=n)

        def on_cell(req):
            state["cells"] += 1
            if "total" in state:
                bar.update(state["total"], description=f"{state['cells']} of {state['todo']} cells")

        def on_damaged(cells):
            for key, reason in cells:
                typer.echo(f"recomputing cell {key}: {reason}", err=True)

        computed, reused = run_grid(store, requests, overwrite=overwrite, on_start=on_start, on_runs=on_runs,
                                    on_damaged=on_damaged, on_cell=on_cell, engine=runner)
    wall = time.perf_counter() - start
    typer.echo(f"{len(computed)} cells computed, {len(reused)} reused from {out} ({wall:.1f} s, engine {engine}); "
               f"`somrl report {out}` writes the tables and figures")


@app.command("upgrade-store", short_help="Convert a store of the first format in place.")
def upgrade_store(
    store_dir: str = typer.Argument(..., help="A result store of the first format (format 1: cells named "
                                              "caseN-uUU-vV)."),
) -> None:
    """Convert a result store of the first format (cells named by their grid position) in place to cells keyed by
    their whole request; a store in today's format needs nothing, and says so."""
    from somrl.store.store import upgrade

    done = upgrade(store_dir)
    if not done:
        typer.echo(f"nothing to convert: {store_dir} is in today's format already (cells keyed by their request)")
        return
    typer.echo(f"{len(done)} cell{'s' if len(done) > 1 else ''} of {store_dir} keyed by their request "
               f"(e.g. {done[0][0]} -> {done[0][1]})")


@app.command(short_help="Tables 5.2-5.4 and a report from a store.")
def report(
    store_dir: str = typer.Argument(..., help="A result store written by `somrl reproduce`."),
    out: str = typer.Option(None, "--out", help="Where to write [default: the store folder]."),
    thesis: str = typer.Option(None, "--thesis", help="Thesis CSV [default: the copy shipped with somrl]."),
    no_curves: bool = typer.Option(False, "--no-curves", help="Skip the learning-curve pages."),
    allow_damaged: bool = typer.Option(False, "--allow-damaged", "--allow-missing",
                                       help="Report the finished cells even if some cells are damaged."),
) -> None:
    """Tables 5.2-5.4 (CSV), a markdown report against the thesis, and learning-curve pages."""

    from somrl.report import write_report

    if thesis is not None:
        if not Path(thesis).is_file():
            raise ValueError(f"thesis: {thesis} is not a file")

        try:
            thesis_values(thesis)  # before anything is written: a report is never overwritten with less
        except ValueError as e:
            raise ValueError(f"thesis: {e}") from None

    check_folder(store_dir if out is None else out, "out")  # before the report is computed
    pages = None
    if not no_curves:
        from somrl.plots.curves import learning_curve_pages as pages
    headline: list[str] = []
    paths = write_report(store_dir, out, thesis, curves=pages, allow_damaged=allow_damaged, on_headline=headline.extend)
    for line in headline:
        typer.echo(line)
    typer.echo(f"written ({len(paths)} files; every cell with its interval in {Path(paths[-1])}):")
    for p in paths:
        typer.echo(f"  {p}")


@app.command(short_help="Fit what the thesis leaves open (Optuna).")
def calibrate(
    study: str = typer.Option(..., "--study", help="Study file (Optuna journal; created, or resumed)."),
    trials: int = typer.Option(0, "--trials", min=0, help="Trials to add to the study (each scores one point)."),
    case: str = typer.Option(None, "--case", help="New study: cases, 1,2 (one trailer) or 3 (two trailers) [1,2]."),
    units: str = units_option(None, help="New study: units per dimension [2-10]."),
    versions: str = typer.Option(None, "--versions", help="New study: versions [1-6]."),
    runs: int = typer.Option(None, "--runs", help="New study: screening runs per cell [4]."),
    seed: int = seed_option(None, help="New study: screening seed [10000]."),
    target: str = typer.Option(None, "--target", help="New study: a CSV of target rates in the thesis layout "
                                                      "[the thesis's Tables 5.2-5.4]."),
    fix: list[str] = typer.Option(None, "--fix", help="New study: hold a search parameter at a value, "
                                                      "e.g. --fix arithmetic=integer."),
    start_from: str = typer.Option(None, "--start-from", help="Queue the best point of this other study first."),
    rescore_top: int = typer.Option(0, "--rescore", min=0, help="Re-score the best K points with --rescore-runs runs."),
    rescore_runs: int = typer.Option(30, "--rescore-runs", help="Runs per cell when re-scoring."),
    rescore_seed: int = typer.Option(20_000, "--rescore-seed", help="Seed when re-scoring (not the screen's, not 0)."),
    report_out: str = typer.Option(None, "--report", help="Write the study's report (markdown) to this file."),
    threads: int = threads_option(help="Worker threads, or with --engine dask and no "
                                                        "--scheduler the LocalCluster's workers [default: all cores]."),
    engine: str = engine_option(help="Where each trial's runs are computed: local or dask "
                                                         "(a Dask cluster; the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address "
                                                            "[default: start a LocalCluster]."),
    no_progress: bool = no_progress_option(),
) -> None:
    """Search the parameters and readings the thesis leaves open, jointly, against its tables (Optuna TPE)."""
    from somrl.calibrate.study import (
        best_point,
        open_study,
        report_markdown,
        rescore,
        resolve_spec,
        run_study,
        start_points,
    )

    _fast_kernel_start()

    from somrl.runner.grid import parse_int_set

    if target is not None and not Path(target).is_file():
        raise ValueError(f"target: {target} is not a file")
    if start_from is not None and not Path(start_from).is_file():
        raise ValueError(f"start-from: {start_from} is not a file")
    if report_out is not None and not Path(report_out).resolve().parent.is_dir():
        raise ValueError(f"report: folder {Path(report_out).resolve().parent} does not exist")
    from somrl.runner.batch import check_count, check_run_arguments

    check_count("rescore_runs", rescore_runs)  # before any work (rescore checks it, as its runs, after the study)
    check_run_arguments(threads=threads)
    spec = resolve_spec(study, parse_int_set(case, "case", 1, 3) if case is not None else None,
                        parse_int_set(units, "units", 2, 1000) if units is not None else None,
                        parse_int_set(versions, "versions", 1, 6) if versions is not None else None,
                        runs, seed, target, _assignments(fix, "fix", "PARAMETER"))
    from somrl.runner.engines import make_engine

    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner, _progress(not no_progress) as bar, \
            _announcing(not no_progress, repeats=trials):  # the cluster reached first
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
        write_atomic(report_out, report_markdown(st, spec).encode())
        typer.echo(f"report: {report_out}")
