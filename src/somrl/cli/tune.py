"""The ``tune`` command: one tuning budget for every method of the comparison (:mod:`somrl.calibrate.tuning`)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from somrl.cli.app import app
from somrl.cli.options import (
    _task,
    engine_option,
    json_option,
    no_progress_option,
    scheduler_option,
    seed_option,
    task_option,
    task_set_option,
    threads_option,
)
from somrl.cli.output import _fast_kernel_start, _progress, _tidy
from somrl.files import check_writable, write_atomic


def _fields(fields: dict) -> str:
    return ", ".join(f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}" for k, v in fields.items())


@app.command(short_help="Tune a method for the comparison, on the same budget as every other.")
def tune(
    method: str = typer.Option(..., "--method", help="v2, v6 (Hougen's versions), boxes, ase-ace or sarsa "
                                                     "(dqn and ppo are not tuned: stable-baselines3's defaults)."),
    task: str = task_option("small-angles", help="Task name (see `somrl tasks`)."),
    task_sets: list[str] = task_set_option(),
    budget: int = typer.Option(20, "--budget", help="Settings to try in all (the first: the method as published)."),
    runs: int = typer.Option(10, "--runs", help="Runs per setting."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's]."),
    seed: int = seed_option(1, help="Tuning seed, of the runs and the sampler (not 0: the comparison's)."),
    study: str = typer.Option(None, "--study", help="Study file (Optuna journal; created, or resumed with only "
                                                    "the missing settings)."),
    out: str = typer.Option(None, "--out", help="Write the result (JSON) to this file (its folder is made, as the study's is)."),
    threads: int = threads_option(help="Worker threads [default: all cores]."),
    engine: str = engine_option(help="local or dask (the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    no_progress: bool = no_progress_option(),
    as_json: bool = json_option(help="Print the result as one JSON object."),
) -> None:
    """Search a method's open parameters (Optuna TPE) for the fewest trials to the task's headline (80 %; on the cart-pole the first balanced trial), on a budget shared by every method."""
    from somrl.calibrate import tuning
    from somrl.calibrate.methods import check_method

    _fast_kernel_start()

    check_method(method)
    t = _task(task, task_sets)
    if out is not None:  # made with its folders, as the study is (after the work; checked now)
        check_writable(out, "out", make_folders=True)
    from somrl.report.comparison import HEADLINES
    from somrl.runner.engines import make_engine

    label = HEADLINES[t.headline][0]
    runner = make_engine(engine, threads=threads, scheduler=scheduler)  # the cluster reached before any setting
    with runner, _progress(not no_progress) as bar:
        job = bar.add_task(f"tune {method} on {t.name}", total=None)

        def setting_done(s):
            bar.console.print(f"setting {s.number}: {label} {s.score:g} ({s.reached} runs reached it); "
                              + _fields(s.fields), soft_wrap=True)

        result = tuning.tune(method, t, budget, runs, trials, seed, study, engine=runner, threads=threads,
                          progress=lambda n, total: bar.update(job, completed=n, total=total),
                          on_setting=setting_done)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        write_atomic(out, result.to_json().encode())
    if as_json:
        typer.echo(json.dumps(_tidy(result.to_dict())))
        return
    typer.echo(f"{result.method} on {result.task}: {len(result.settings)} settings, {result.runs} runs of "
               f"{result.trials} trials each on seed {result.seed}; score: the median {result.headline_label} "
               f"(a run that never gets there: {result.trials + 1})")
    typer.echo(f"as published: {result.published_score:g}; " + _fields(result.published_fields))
    typer.echo(f"best: {result.best_score:g} (setting {result.best.number}); " + _fields(result.best_fields))
    if out is not None:
        typer.echo(f"result: {out}")
