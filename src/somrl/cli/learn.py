"""Commands that list tasks, train a learner and evaluate a saved one."""

from __future__ import annotations

import json
import time

import typer

from somrl.cli.app import app
from somrl.cli.options import (
    _checked_overrides,
    _config,
    _task,
    json_option,
    no_progress_option,
    seed_option,
    set_option,
    task_option,
    task_set_option,
    threads_option,
    units_option,
    version_option,
)
from somrl.cli.output import _announcing, _fast_kernel_start, _progress, _tidy
from somrl.files import check_writable
from somrl.thesis import TABLES, CellPosition, case_of, thesis_values


@app.command(short_help="List the tasks and their parameters.")
def tasks(
    as_json: bool = json_option(help="Print the tasks as one JSON object."),
) -> None:
    """List the tasks (the simulations of thesis §5.1, the robot of §5.2, the 1983 cart-pole) with their parameters."""
    from somrl.tasks import PLANT_TASKS, TASKS

    data = {name: t.summary() for name, t in (TASKS | PLANT_TASKS).items()}
    if as_json:
        typer.echo(json.dumps(_tidy(data), indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for name, s in data.items():
        if name in PLANT_TASKS:  # another plant: its summary's fields as they are
            table = Table(title=f"{name}  ({s['section']})", show_header=False, title_justify="left")
            table.add_column("parameter", style="bold")
            table.add_column("value")
            for key, value in s.items():
                if key not in ("name", "section", "case", "plant"):
                    table.add_row(key.replace("_", " "), ", ".join(f"{k} {v}" for k, v in value.items())
                                  if isinstance(value, dict) else str(value))
            console.print(table)
            continue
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
        if "noise" in s:  # every source, with its unit, the ones that are off too
            from somrl.tasks import NOISE_UNITS

            noise = TASKS[name].noise.to_dict()
            table.add_row("noise", "; ".join(f"{k} {v:.3g} {NOISE_UNITS[k]}" + ("" if v else " (off)")
                                             for k, v in noise.items()))
        console.print(table)


ENV_MEASURE = "its return (the sum of the rewards)"
"""How the output names the measure a critic with a baseline compares on a user's environment."""


def lattice_text(config, task=None) -> str:
    """The partition's size as a user reads it: units per input on the grid, and on a task's own
    boxes (``boxes="task"``) their lattice, which has another number of units along each input."""
    if config.boxes != "task" or task is None:
        return f"{config.units} units/input"
    p = config.task_params(task)
    return f"the task's boxes, {' x '.join(str(int(n)) for n in p.sizes)} = {p.n_units} units"


def critic_line(config, measure: str) -> str:
    """One line saying which critic tells the learner how a trial went; ``measure`` is the task's own words
    for its measure (``task.measure_text``)."""
    if config.critic == "task":
        return "critic: the task's (f = +1 on success, -1 on failure: the thesis's rule)"
    if config.critic_baseline == "mean":
        base = f"the mean of the last {config.critic_trials} trials'"
    else:
        base = f"their exponential average (half-life {config.critic_half_life:g} trials)"
    graded = f", graded by {config.critic_scale:g}" if config.critic_signal == "graded" else ""
    return (f"critic: relative, a trial's {measure.removeprefix('its ')} against {base}{graded} "
            f"(--set critic=task: the thesis's rule)")


@app.command(short_help="Train a learner: many runs, in parallel.")
def train(
    task: str = task_option(None, help="Task name (see `somrl tasks`) [default: small-angles]."),
    task_sets: list[str] = task_set_option(),
    env: str = typer.Option(None, "--env", help="Train on a Gymnasium environment instead of a task, by its id "
                                                "(e.g. CartPole-v1): a 1-D Box observation, discrete actions."),
    bounds: str = typer.Option(None, "--bounds", metavar="LO:HI,...",
                               help="With --env: each input's range, LO:HI or _ for the observation space's; "
                                    "needed where the space is unbounded (--bounds=_,-3:3,_,-3.5:3.5)."),
    action_map: str = typer.Option(None, "--action-map", metavar="A,B",
                                   help="With --env: the environment's actions for the learner's 0 and 1, "
                                        "needed with more than two actions (--action-map 0,2)."),
    max_steps: int = typer.Option(None, "--max-steps", help="With --env: end an episode after this many steps "
                                                            "(as a time limit would)."),
    success_on: str = typer.Option(None, "--success-on", metavar="truncation|termination|threshold",
                                   help="With --env: which episodes are successes [default: read from the environment; "
                                        "truncation: a survival task's time limit; termination: a goal task's goal; "
                                        "threshold: a return that reaches the environment's reward_threshold]."),
    config_file: str = typer.Option(None, "--config", metavar="FILE",
                                    help="With --env: a tuned set (somrl tune --env) instead of the defaults the "
                                         "environment gives."),
    version: int = version_option(None, help="Learning-system version 1-6 (Table 5.1) [default: the task's: 6 "
                                             "on the truck, 2 on a cart-pole; with --env, the environment's rule]."),
    units: int = units_option(None, help="Units per input dimension (>= 2) [default: the task's: 6 on the truck, "
                                         "3 on a cart-pole; with --env, the environment's rule]."),
    trials: int = typer.Option(None, "--trials", help="Trials per run [default: the task's, 500 or 1000; "
                                                      "500 episodes with --env]."),
    runs: int = typer.Option(20, "--runs", help="Independent runs."),
    seed: int = seed_option(0, help="Seed of the batch (run i uses SeedSequence(seed) child i)."),
    threads: int = threads_option(help="Worker threads, for a task [default: all cores]."),
    overrides: list[str] = set_option("Override a config field: --set half_life=40."),
    as_json: bool = json_option(help="Print one JSON object instead of a table."),
    save: str = typer.Option(None, "--save", help="Write the first run's trained system to this .npz file."),
    no_progress: bool = no_progress_option(),
) -> None:
    """Train the learning system on a task (many independent runs, compiled and in parallel), or on a
    Gymnasium environment (--env: the step-by-step Agent, one run after another)."""
    _fast_kernel_start()

    setup = None
    if env is not None:
        if task is not None or task_sets:
            raise ValueError("env: give a task (--task) or a Gymnasium environment (--env), not both")
        if threads is not None:
            raise ValueError("threads: is for a task; a Gymnasium environment's runs go one after another "
                             "(the step-by-step Agent)")
        from somrl.runner.envs import check_env_arguments, env_spec, setup_env

        trials = 500 if trials is None else trials
        check_env_arguments(runs, trials, seed, max_steps, success_on)  # before the environment is made
        fields = _checked_overrides(overrides) | {k: v for k, v in (("version", version), ("units", units))
                                                  if v is not None}
        spec = env_spec(env, bounds, action_map)
        if save is not None:
            check_writable(save, "save")
        setup = setup_env(spec, trials, seed, config_file, success_on, fields)
        config = setup.config
        name, measure, input_bounds = spec.env_id, ENV_MEASURE, setup.bounds
    else:
        for flag, value in (("bounds", bounds), ("action-map", action_map), ("max-steps", max_steps),
                            ("success-on", success_on), ("config", config_file)):
            if value is not None:
                raise ValueError(f"{flag}: is for a Gymnasium environment (--env); a task has its own")
        from somrl.runner.batch import batch_job

        t = _task(task or "small-angles", task_sets)
        config = _config(version, units, overrides, t)
        name, measure, input_bounds = t.name, t.measure_text, t.input_bounds
        job = batch_job(t, config, runs=runs, trials=trials, seed=seed, threads=threads,  # checked once, here
                        keep_first=save is not None)
    if save is not None:
        check_writable(save, "save")
    if setup is not None and not as_json:  # what the environment gave, before the runs
        for line in setup.lines():
            typer.echo(line)
    start = time.perf_counter()
    with _progress(not no_progress and not as_json) as bar, _announcing(not no_progress and not as_json):
        label = f"{name}, version {config.version}, {lattice_text(config, None if env is not None else t)}"
        if env is not None:
            from somrl.runner.envs import run_env

            job = bar.add_task(label + ": episodes", total=runs * trials)
            result = run_env(spec, runs=runs, trials=trials, seed=seed, max_steps=max_steps,
                             progress=lambda n: bar.update(job, completed=n), keep_first=save is not None,
                             setup=setup, on_warning=lambda line: bar.console.print(line, highlight=False,
                                                                                     soft_wrap=True))
        else:
            from somrl.runner.batch import kernels_cached, run_job

            label += ": runs"
            bar_job = bar.add_task(label if kernels_cached() else "compiling (first run only), then " + label,
                                   total=runs)
            result = run_job(job, threads, progress=lambda n: bar.update(bar_job, completed=n, description=label))
    wall = time.perf_counter() - start
    if save is not None:
        from somrl.learner.agent import save_system, task_record

        where = ({k: v for k, v in spec.to_dict().items() if k != "bounds"}
                 | {"success_on": setup.success_on, "success_threshold": setup.success.threshold}
                 if env is not None else task_record(t))
        save_system(save, config, input_bounds, result.first_system, **where, seed=seed, run=0)
    usr = result.ultimate_success_rate()
    critic = critic_line(config, measure)
    if as_json:
        extra = (spec.to_dict() | {"bounds": setup.bounds.tolist(), "defaults": setup.to_dict()}
                 if env is not None else {})
        data = result.to_json(wall_seconds=wall, **extra)
        data["critic"] = critic.removeprefix("critic: ")
        typer.echo(json.dumps(_tidy(data) | {"config": data["config"]}))  # the config exactly: it rebuilds the learner
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    what = f"{result.runs} runs of {result.trials} {'episodes' if env is not None else 'trials'}"
    console.print(f"[bold]{name}[/bold], version {config.version} ({config.partition} partitioning, "
                  f"{config.response} response learning), {lattice_text(config, None if env is not None else t)}, "
                  f"{what}, seed {seed}", soft_wrap=True)
    if env is None:
        console.print(f"the task: {t.description}", highlight=False, soft_wrap=True)
        console.print(_settings_line(t, config), highlight=False, soft_wrap=True)
    console.print(critic, highlight=False)
    table = Table()
    table.add_column("trials", justify="right")
    table.add_column("success %", justify="right")
    table.add_column("mean length", justify="right")
    if result.returns is not None:
        table.add_column("mean return", justify="right")
    for a, b, r in result.block_rates():
        row = [f"{a}-{b}", f"{r:.1f}", f"{result.lengths[:, a - 1:b].mean():.1f}"]
        if result.returns is not None:
            row.append(f"{result.returns[:, a - 1:b].mean():.1f}")
        table.add_row(*row)
    console.print(table)
    console.print(f"ultimate success rate (last 50 trials, mean over runs): [bold]{usr:.2f} %[/bold]"
                  f"   ({wall:.1f} s)" + ("" if env is not None else _thesis_beside(t, config)), soft_wrap=True)
    for line in result.warnings:  # said while the runs went on; repeated with the table
        console.print(line, highlight=False, soft_wrap=True)
    if env is None:  # what a success is, in the plant's words
        reached = int(result.success.any(axis=1).sum())
        rare = t.headline == "first-success"  # a pole: a trial succeeds only at the trial cap
        console.print(f"a trial succeeds when {t.success_text}; "
                      f"{reached} of {result.runs} runs had a success within {result.trials} trials" +
                      (". The thesis's rule learns here from failure alone (critic: the task's), so the mean length "
                       "above is its progress" if rare and config.critic == "task" else ""), highlight=False,
                      soft_wrap=True)
    if env is None:
        cap = f" (at most {t.trial_cap:,} steps)" if getattr(t, "trial_cap", None) else ""
        console.print(f"a trial is one attempt from a random start until it succeeds or fails{cap}; success % is "
                      "the share of a block's trials that succeeded, mean length their steps", highlight=False,
                      soft_wrap=True)
    if save is not None:
        console.print(f"saved the first run's system to {save}")
    if env is None:
        console.print(_next_step(t, save), highlight=False, soft_wrap=True)


@app.command(short_help="Run a saved system without learning.")
def evaluate(
    file: str = typer.Argument(..., help="A system saved by `somrl train --save`."),
    task: str = task_option(None, help="Task name [default: the task it was trained on]."),
    trials: int = typer.Option(100, "--trials", help="Trials to run."),
    seed: int = seed_option(0, help="Seed of the start draws."),
    as_json: bool = json_option(help="Print one JSON object."),
) -> None:
    """Run a saved system on a task (or on the Gymnasium environment it was trained on) without
    learning and report its success rate."""
    _fast_kernel_start()
    from somrl.learner.agent import Agent, load_for_task

    saved = Agent.load(file) if task is None else None
    if saved is not None and "env" in saved.metadata:  # trained on a Gymnasium environment (train --env)
        from somrl.runner.envs import evaluate_env

        agent, name, t = saved, saved.metadata["env"], None
        result = evaluate_env(agent, trials, seed)
    else:
        from somrl.runner import evaluate_system

        agent, t = load_for_task(file, task)
        name = t.name
        result = evaluate_system(t, agent.config, agent.system, trials, seed)
    config = agent.config
    rate = 100.0 * float(result.success.mean())
    if as_json:
        typer.echo(json.dumps({"task": name, "version": config.version, "units": config.units,
                               "trials": trials, "seed": seed, "success_rate": rate,
                               "mean_trial_length": float(result.lengths.mean())}))
    else:
        typer.echo(f"{name}: {rate:.1f} % success over {trials} trials (version {config.version}, "
                   f"{lattice_text(config, t)}, no learning)")



def _settings_line(task, config) -> str:
    """The settings that differ from the task's calibrated set (its version and size included), or that
    there are none."""
    from somrl.learner.presets import configure

    base = configure(task)
    ours, theirs = config.to_dict(), base.to_dict()
    changed = [f"{k}={ours[k]:g}" if isinstance(ours[k], float) else f"{k}={ours[k]}"
               for k in ours if ours[k] != theirs.get(k)]
    if not changed:
        return "settings: the task's calibrated set (docs/learner.md; --set FIELD=VALUE changes a field)"
    return "settings changed from the task's calibrated set: " + ", ".join(changed)


def _thesis_beside(task, config) -> str:
    """The thesis's ultimate success rate for this case, version and size, where Tables 5.2-5.4 give one and the
    task is the thesis's as somrl reads it (unchanged)."""
    from somrl.tasks import get_task

    case = case_of(task.name)
    if not case or task != get_task(task.name):
        return ""
    value = thesis_values().get(CellPosition(case, config.units, config.version))
    if value is None:
        return ""
    return f"; the thesis (Table {TABLES[case]}, version {config.version}, {config.units} units): {value:.2f} %"


def _next_step(task, save) -> str:
    """One command to try next."""
    if save is not None:
        return f"next: somrl evaluate {save} --trials 200 (the saved system, without learning)"
    if task.name == "small-angles":
        return ("next: somrl train --task large-angles (Table 5.3's task), somrl tasks (every task), or "
                "somrl reproduce --out results/grid (all of Chapter 5)")
    return (f"next: somrl compare --task {task.name} --methods v2,v6,boxes (against BOXES on this task), or "
            "somrl tasks (every task)")
