"""Commands that look inside the tasks and compare methods: probe, ceiling, compare."""

from __future__ import annotations

import json

import typer

from somrl.cli.app import app
from somrl.cli.options import (
    _assignments,
    _changed,
    _checked_overrides,
    _per_method,
    _task,
    _task_list,
    engine_option,
    json_option,
    no_progress_option,
    scheduler_option,
    seed_option,
    set_option,
    task_option,
    task_set_option,
    threads_option,
    units_option,
    version_option,
)
from somrl.cli.output import _fast_kernel_start, _progress, _rows_in_order, _tidy, _with_store
from somrl.files import check_folder, check_writable, write_atomic
from somrl.plots import check_format
from somrl.thesis import thesis_values


@app.command(short_help="Score every sign policy at 2 units.")
def probe(
    task: str = task_option("two-trailers", help="Task name."),
    start_angle: float = typer.Option(None, "--start-angle", help="Two trailers: start angles ±this many degrees."),
    success: str = typer.Option(None, "--success", help="Success test: bumper or point."),
    failure_hitches: int = typer.Option(None, "--failure-hitches", help="Hitch angles the failure test checks."),
    update: str = typer.Option(None, "--update", help="Rig update order: simultaneous or sequential."),
    trials: int = typer.Option(1000, "--trials", help="Start positions each sign policy is scored on."),
    runs: int = typer.Option(30, "--runs", help="Runs of the 2- and 3-unit fixed learners."),
    seed: int = seed_option(1, help="Seed of the policy scores and of the learners' runs."),
    overrides: list[str] = set_option("Override a learner config field."),
    as_json: bool = json_option(help="Print one JSON object."),
) -> None:
    """Score every sign policy (2 units per input) on a task, and where the fixed learners settle."""
    _fast_kernel_start()
    from somrl.runner.probe import probe_task

    given = {"success_test": success, "failure_hitches": failure_hitches, "rig_update": update,
             "start_angle": start_angle}
    t = _task(task).replace(**{k: v for k, v in given.items() if v is not None})
    data = probe_task(t, trials, runs, seed, _checked_overrides(overrides))
    ref, learners = data["thesis"], data["learners_ultimate"]
    if as_json:
        typer.echo(json.dumps(_tidy(data)))
        return
    typer.echo(f"{t.name} (case {t.case}): {data['policies']} sign policies scored on {trials} starts; "
               f"{data['policies_above_5_percent']} succeed more than 5 % of the time")
    typer.echo(f"policies as letters: {data['policy_key']}")
    typer.echo("best: " + ", ".join(f"{b['policy']} {b['percent']:.1f} %" for b in data["best"]))
    typer.echo("fixed learners, ultimate success rate (thesis): " + ", ".join(
        f"{k} {x:.1f} %" + (f" ({ref[k]:.2f})" if ref.get(k) is not None else "") for k, x in learners.items()))
    for v, rows in data["settled"].items():
        typer.echo(f"{v} at 2 units settles on: " + ", ".join(f"{r['policy']} x{r['runs']} ({r['percent']:.1f} %)"
                                                            for r in rows))


@app.command(short_help="The best sign policy on a fixed partition.")
def ceiling(
    task: str = task_option("small-angles", help="Task name, a comma-separated list, or 'all' "
                                                           "(the three simulated tasks)."),
    units: str = units_option("4", help="Units per input: one size, a range like 2-10 or a list."),
    version: int = version_option(1, help="The fixed partition's version: 1 or 2 (the same "
                                                          "regions; versions 3-6 learn theirs)."),
    readings: list[str] = typer.Option(None, "--reading", metavar="NAME=VALUE",
        help="A reading of the task's text (or any task field), repeatable; see `somrl ceiling --list-readings`."),
    list_readings: bool = typer.Option(False, "--list-readings", help="List the task readings and exit."),
    seed: int = seed_option(0, help="Seed of the search's starts and draws."),
    fresh: int = typer.Option(None, "--fresh", help="Fresh starts the answer is re-scored on [5000]."),
    search_fields: list[str] = typer.Option(None, "--search", metavar="FIELD=VALUE",
        help="A number of the search (somrl.runner.ceiling.CeilingSearch), repeatable."),
    overrides: list[str] = set_option("Override a learner config field (the arithmetic the partition is read in)."),
    out: str = typer.Option(None, "--out", help="Folder of found ceilings (created; re-running resumes)."),
    ours: list[str] = typer.Option(None, "--ours", help="A CSV of our ultimate success rates in the thesis "
                                                        "layout (somrl report's table-5.x.csv), for the table; "
                                                        "repeatable."),
    quick: bool = typer.Option(False, "--quick", help="The quick search (CeilingSearch.quick: about 8x cheaper)."),
    markdown: str = typer.Option(None, "--markdown", help="Write the ceiling table as markdown to this file."),
    threads: int = threads_option(help="Worker threads [default: all cores]."),
    engine: str = engine_option(help="local or dask (the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    as_json: bool = json_option(help="Print one JSON object."),
    no_progress: bool = no_progress_option(),
) -> None:
    """The best sign policy over the fixed partition: what no version 1 or 2 can exceed on a task."""
    if list_readings:
        from somrl.tasks import READINGS, TASK_READINGS

        for r in READINGS.values():
            shipped = [f"{task} {value:g}" for task, readings in TASK_READINGS.items()
                       for name, value in readings.items() if name == r.name]
            ours = f"; the shipped tasks: {', '.join(shipped)}" if shipped else ""
            typer.echo(f"{r.name}: {r.allowed} [the text's first reading: {r.default}{ours}] -- {r.reads} "
                       f"({r.source})")
        return
    _fast_kernel_start()
    from somrl.report.ceilings import thesis_margin
    from somrl.runner.ceiling import CeilingSearch, find_ceilings, policy_table
    from somrl.runner.engines import make_engine
    from somrl.runner.grid import parse_int_set

    if version not in (1, 2):
        raise ValueError(f"version: the ceiling is defined for the fixed partition of versions 1-2, got {version}"
                         f" (versions 3-6 learn their partitions)")
    unit_list = parse_int_set(units, "units", 2, 1000)
    reading = _assignments(readings, "--reading", "NAME")
    tasks = [_changed(t, reading, "--reading") for t in _task_list(task)]
    fields = _assignments(search_fields, "--search", "FIELD")
    if fresh is not None:
        fields["fresh"] = fresh
    search = CeilingSearch.from_dict(fields, CeilingSearch.quick() if quick else None)
    over = _checked_overrides(overrides)
    ours_values = None
    if ours:
        ours_values = {}
        for path in ours:
            try:
                ours_values |= thesis_values(path)
            except (OSError, KeyError, ValueError) as e:
                raise ValueError(f"ours: cannot read {path} as a table in the thesis layout ({e})") from None
    if markdown is not None:
        check_writable(markdown, "markdown")
    if out is not None:
        check_folder(out, "out")
    runner = make_engine(engine, threads=threads, scheduler=scheduler)
    with runner, _progress(not no_progress) as bar:
        job = bar.add_task("ceilings", total=len(tasks) * len(unit_list))

        def on_cell(t, u):
            bar.update(job, completed=len(found_so_far), description=f"{t.name}, {u} units")
            found_so_far.append((t, u))

        found_so_far: list = []
        found = find_ceilings(tasks, unit_list, search, seed, over, out, engine=runner, on_cell=on_cell)
        bar.update(job, completed=len(found))
    from somrl.report.ceilings import ceiling_markdown, ceiling_rows

    rows = ceiling_rows(found, ours_values)
    if markdown is not None:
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


def _method_sets(items: list[str] | None) -> dict[str, dict]:
    """``--set METHOD.FIELD=VALUE`` options as ``{method: {field: value}}`` (JSON values)."""
    out: dict[str, dict] = {}
    for key, value in _assignments(items, "--set", "METHOD.FIELD").items():
        method, dot, field = key.partition(".")
        if not dot or not field:
            raise ValueError(f"set: expected METHOD.FIELD=VALUE, e.g. ase-ace.gamma=1, got {key!r}")
        out.setdefault(method, {})[field] = value
    return out


@app.command(short_help="Learning speed against the peer methods.")
def compare(
    task: str = task_option("large-angles", help="Task name (see `somrl tasks`)."),
    task_sets: list[str] = task_set_option(),
    runs: list[str] = typer.Option(None, "--runs", metavar="N|METHOD=N",
                                   help="Runs per method: N for every method, or METHOD=N (repeatable) [30]."),
    methods: str = typer.Option(None, "--methods",
                                help="Comma-separated: v1-v6 (Hougen's versions at the thesis's best size), boxes, "
                                     "ase-ace, sarsa, dqn, ppo (dqn and ppo need the [baselines] extra); METHOD:tuned, "
                                     "METHOD:published, or for v1-v6 METHOD:task-critic or METHOD:relative-critic, "
                                     "for one setting only "
                                     "[default: v2,v6,boxes,ase-ace,sarsa,dqn,ppo, those this install can run]."),
    method_sets: list[str] = typer.Option(None, "--set", metavar="METHOD.FIELD=VALUE",
                                          help="Override a field of a method's configuration, as published and tuned "
                                               "(JSON values): --set ase-ace.gamma=1. Repeatable."),
    settings: str = typer.Option("all", "--settings",
                                 help="published (the thesis's calibration, the peers' published values), tuned "
                                      "(the shared tuning budget's best, shipped with somrl), both, critic (Hougen's "
                                      "versions with the other critic than the task's own: the relative critic on "
                                      "every shipped task) or all three."),
    budget: list[str] = typer.Option(None, "--budget", metavar="N|METHOD=N",
                                     help="Trials per run: N for every method, or METHOD=N (repeatable) "
                                          "[default: the task's trials]."),
    seed: int = seed_option(0, help="Seed (run i of every method starts from the same states)."),
    out: str = typer.Option("comparison", "--out", help="Output folder (created; re-running resumes)."),
    fmt: str = typer.Option("png", "--format", help="Figure format: png, svg or pdf."),
    threads: int = threads_option(help="Worker threads [default: all cores]."),
    engine: str = engine_option(help="local or dask (the [cluster] extra)."),
    scheduler: str = scheduler_option(help="With --engine dask: the scheduler's address."),
    no_progress: bool = no_progress_option(),
    as_json: bool = json_option(help="Print the table as one JSON object."),
) -> None:
    """Learning speed from a bare success/failure signal: Hougen's versions against BOXES, ASE/ACE, SARSA(λ), DQN, PPO."""
    _fast_kernel_start()
    from somrl.runner.batch import check_run_arguments
    from somrl.runner.compare import (
        DEEP,
        check_methods,
        check_settings,
        comparison_configs,
        runnable_defaults,
        split_entry,
    )
    from somrl.runner.compare import compare as run_compare

    t = _task(task, task_sets)
    check_format(fmt)
    if methods is None:
        names, left_out = runnable_defaults()
        if left_out:
            typer.echo(f"left out {', '.join(left_out)}: they need stable-baselines3 "
                       f"(pip install 'somrl[baselines]')", err=True)
    else:
        names = check_methods([m.strip() for m in methods.split(",") if m.strip()])
    chosen = check_settings(settings)
    changes = _method_sets(method_sets)
    entries, _, untuned = comparison_configs(t, names, chosen, changes)  # every check before the store
    groups: dict[str, list[str]] = {}
    for e in entries:
        groups.setdefault(split_entry(e)[0], []).append(e)
    budgets = _per_method(budget, entries, "budget", "trials", groups)
    run_counts = _per_method(runs, entries, "runs", "runs", groups)  # the library's default for the others
    check_run_arguments(seed=seed)
    if untuned:
        typer.echo(f"as published only: {', '.join(untuned)} (no tuned setting on {t.name})", err=True)
    if any(split_entry(e)[0] in DEEP for e in entries):
        from somrl.peers.deep import torch_build

        typer.echo(f"stable-baselines3's DQN and PPO on {torch_build()}", err=True)
    result = _with_store(out, threads, engine, scheduler, no_progress, f"compare on {t.name}",
                         lambda **kw: run_compare(t, names, run_counts, budgets, seed, settings=chosen,
                                                   changes=changes, **kw))
    from somrl.plots.curves import comparison_result_figure
    from somrl.report.comparison import comparison_table, summarise_comparison, write_comparison

    summaries = summarise_comparison(result)
    paths = [comparison_result_figure(result, out, fmt), *write_comparison(result, out, summaries)]
    if as_json:
        typer.echo(json.dumps(_tidy({"task": t.name, "methods": {
            n: summaries[n].to_dict() for n in result.names}, "files": [str(p) for p in paths]})))
        return
    typer.echo(comparison_table(result, summaries))
    for p in paths:
        typer.echo(str(p))
