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
from somrl.cli.output import _announcing, _fast_kernel_start, _progress, _tidy
from somrl.fields import show_number
from somrl.files import check_writable, write_atomic


def _fields(fields: dict) -> str:
    return ", ".join(f"{k} {show_number(v, 6)}" for k, v in fields.items())


@app.command(short_help="Tune a method for the comparison, or the learner on a Gymnasium environment (--env).")
def tune(
    method: str = typer.Option(None, "--method", help="v2, v6 (Hougen's versions), boxes, ase-ace or sarsa "
                                                      "(dqn and ppo are not tuned: stable-baselines3's defaults); "
                                                      "not with --env."),
    task: str = task_option(None, help="Task name (see `somrl tasks`) [default: small-angles]."),
    task_sets: list[str] = task_set_option(),
    env: str = typer.Option(None, "--env", help="Tune Hougen's learner on a Gymnasium environment instead, by its id."),
    bounds: str = typer.Option(None, "--bounds", metavar="LO:HI,...", help="With --env: as train --env's."),
    action_map: str = typer.Option(None, "--action-map", metavar="A,B", help="With --env: as train --env's."),
    success_on: str = typer.Option(None, "--success-on", metavar="truncation|termination|threshold",
                                   help="With --env: as train --env's [default: read from the environment]."),
    budget: int = typer.Option(20, "--budget", help="Settings to try in all (the first: the method as published; "
                                                    "with --env, the defaults the environment gives)."),
    runs: int = typer.Option(None, "--runs", help="Runs per setting [default: 10; 4 with --env]."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's; 500 episodes with --env]."),
    seed: int = seed_option(1, help="Tuning seed, of the runs and the sampler (not 0: the comparison's and the "
                                    "held-out scores')."),
    score_runs: int = typer.Option(10, "--score-runs", help="With --env: runs of the defaults and of the best "
                                                            "setting on the held-out seed 0."),
    study: str = typer.Option(None, "--study", help="Study file (Optuna journal; created, or resumed with only "
                                                    "the missing settings)."),
    out: str = typer.Option(None, "--out", help="Write the result (JSON; with --env the tuned set, which train --env "
                                                "--config loads) to this file (its folder is made, as the study's is)."),
    threads: int = threads_option(help="Worker threads [default: all cores]; with --env, worker processes."),
    engine: str = engine_option(help="local or dask (the [cluster] extra); not with --env."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    no_progress: bool = no_progress_option(),
    as_json: bool = json_option(help="Print the result as one JSON object."),
) -> None:
    """Search a method's open parameters (Optuna TPE) for the fewest trials to the task's headline (80 %; on the
    cart-pole the first balanced trial), on a budget shared by every method; or, with --env, the learner's on a
    Gymnasium environment, for the highest mean return, scored again on held-out seeds against the defaults."""
    _fast_kernel_start()
    if env is not None:
        _tune_env(env, task, task_sets, method, engine, bounds, action_map, success_on, budget, runs, trials, seed,
                  score_runs, study, out, threads, no_progress, as_json)
        return
    for flag, value in (("bounds", bounds), ("action-map", action_map), ("success-on", success_on)):
        if value is not None:
            raise ValueError(f"{flag}: is for a Gymnasium environment (--env)")
    from somrl.calibrate import tuning
    from somrl.calibrate.methods import check_method

    t = _task(task or "small-angles", task_sets)
    if method is None:
        raise ValueError("method: give --method (v2, v6, boxes, ase-ace or sarsa), or --env ID to tune on an environment")
    check_method(method)
    runs = 10 if runs is None else runs
    tuning.check_tune(method, t, budget, runs, trials, seed, threads, study)  # before the progress line
    if out is not None:  # made with its folders, as the study is (after the work; checked now)
        check_writable(out, "out", make_folders=True)
    from somrl.report.comparison import HEADLINES
    from somrl.runner.engines import make_engine

    label = HEADLINES[t.headline][0]
    runner = make_engine(engine, threads=threads, scheduler=scheduler)  # the cluster reached before any setting
    with runner, _progress(not no_progress) as bar, _announcing(not no_progress, repeats=budget):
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
    typer.echo(f"{result.entry} on {result.task}: {len(result.settings)} settings, {result.runs} runs of "
               f"{result.trials} trials each on seed {result.seed}; score: the median {result.headline_label} "
               f"(a run that never gets there: {result.trials + 1})")
    typer.echo(f"as published: {result.published_score:g}; " + _fields(result.published_fields))
    typer.echo(f"best: {result.best_score:g} (setting {result.best.number}); " + _fields(result.best_fields))
    if out is not None:
        typer.echo(f"result: {out}")


def _tune_env(env, task, task_sets, method, engine, bounds, action_map, success_on, budget, runs, trials, seed,
              score_runs, study, out, threads, no_progress, as_json) -> None:
    """``somrl tune --env``: :func:`somrl.calibrate.env_tuning.tune_env`, its settings as they are scored, and
    the defaults against the tuned set on the held-out seed."""
    from somrl.calibrate.env_tuning import DEFAULT_SCORE_SEED, check_tune_env, tune_env
    from somrl.runner.envs import check_env_arguments, env_spec

    for flag, value in (("method", method), ("task", task), ("engine", None if engine == "local" else engine)):
        if value is not None:
            raise ValueError(f"{flag}: is for tuning a method on a task; --env tunes Hougen's learner on the environment")
    if task_sets:
        raise ValueError("task-set: is for a task; --env tunes on the environment")
    runs = 4 if runs is None else runs
    trials = 500 if trials is None else trials
    check_env_arguments(runs, trials, seed, None, success_on)
    check_tune_env(budget, runs, trials, seed, DEFAULT_SCORE_SEED, score_runs)
    if out is not None:
        check_writable(out, "out", make_folders=True)
    if study is not None:
        from somrl.calibrate.journal import check_study_file

        check_study_file(study)
        check_writable(study, "study", make_folders=True)
    spec = env_spec(env, bounds, action_map)
    with _progress(not no_progress and not as_json) as bar, _announcing(not no_progress and not as_json):
        job = bar.add_task(f"tune the learner on {spec.env_id}", total=None)

        def setting_done(s):
            bar.console.print(f"setting {s.number}: mean return {s.score:.4g}, last {100} {s.final:.4g}; "
                              + _fields(s.fields), soft_wrap=True, highlight=False)

        result, data = tune_env(spec, budget, runs, trials, seed, DEFAULT_SCORE_SEED, score_runs, success_on, study,
                                threads, progress=lambda n, total: bar.update(job, completed=n, total=total),
                                on_setting=setting_done)
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        write_atomic(out, (json.dumps(data, indent=2) + "\n").encode())
    if as_json:
        typer.echo(json.dumps(_tidy(data)))
        return
    typer.echo(f"{spec.env_id}: {len(result.settings)} settings, {result.runs} runs of {result.trials} episodes each "
               f"on seed {result.seed}; score: the mean return over a run's episodes")
    typer.echo(f"defaults: {result.defaults.score:.4g} (setting {result.defaults.number}); "
               + _fields(result.defaults.fields))
    typer.echo(f"best: {result.best.score:.4g} (setting {result.best.number}); " + _fields(result.best.fields))
    typer.echo(f"held out (seed {result.score_seed}, {score_runs} runs each; mean over runs [95 % bootstrap interval]):")
    for name in ("defaults", "best"):
        h = result.held_out[name]
        typer.echo(f"  {name:8s}  mean return {h['mean_return']:.4g} [{h['mean_return_ci'][0]:.4g}, "
                   f"{h['mean_return_ci'][1]:.4g}]   last 100 episodes {h['last_100']:.4g} [{h['last_100_ci'][0]:.4g}, "
                   f"{h['last_100_ci'][1]:.4g}]")
    if out is not None:
        typer.echo(f"tuned set: {out} (somrl train --env {spec.env_id} --config {out})")
