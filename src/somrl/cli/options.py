"""Options and parsers shared by the commands: task and config lookups, ``NAME=VALUE`` lists, store cells."""

from __future__ import annotations

import dataclasses
import json

import typer

from somrl.files import check_writable
from somrl.learner.config import LearnerConfig, checked_overrides
from somrl.plots import check_figure_path
from somrl.thesis import CASE_TASKS


def _task(name: str, sets: list[str] | None = None, option: str = "--task-set"):
    """The task ``name`` with ``option``'s ``FIELD=VALUE`` changes on top (JSON values), through
    :meth:`somrl.tasks.PlantTask.replace`, the one way to change a task; an unknown field is named
    with the flag."""
    from somrl.tasks import get_task

    return _changed(get_task(name), _assignments(sets, option, "FIELD"), option)


def _changed(task, changes: dict, option: str):
    """``task.replace(**changes)``, its unknown-field error said with the command line's ``option``."""
    from somrl.tasks import UnknownChange

    try:
        return task.replace(**changes)
    except UnknownChange as e:
        raise ValueError(e.message(option)) from None


def task_set_option() -> typer.models.OptionInfo:
    return typer.Option(None, "--task-set", metavar="FIELD=VALUE",
                        help="Override a task field (JSON values), e.g. --task-set trial_cap=300 on the cart-pole. "
                             "Repeatable; the fields are the task's (`somrl tasks --json`).")


def _config_fields() -> str:
    return ", ".join(f.name for f in dataclasses.fields(LearnerConfig) if f.name not in ("version", "units"))


_SET_FIELDS = f"Repeatable; FIELD is one of: {_config_fields()}."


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
    """A LearnerConfig from --learner-version/--units and --set FIELD=VALUE (JSON values), through the
    library's one path (:func:`somrl.learner.presets.configure`)."""
    from somrl.learner.presets import configure

    fields = checked_overrides(_assignments(overrides, "--set", "FIELD"))
    return configure(task, version, units, build=build, **fields)


def _override_keys(overrides: list[str] | None) -> set[str]:
    return {item.partition("=")[0] for item in overrides or []}


def _task_list(spec: str) -> list:
    names = list(CASE_TASKS.values()) if spec == "all" else [x.strip() for x in spec.split(",") if x.strip()]
    if not names:
        raise ValueError(f"task: expected a task name, a comma-separated list or 'all', got {spec!r}")
    return [_task(n) for n in names]


def _checked_overrides(overrides: list[str] | None) -> dict:
    return checked_overrides(_assignments(overrides, "--set", "FIELD"))


def _noise(items: list[str] | None, off: bool):
    """The robot's noise: its defaults, or none with --no-noise, and --noise SOURCE=VALUE on top."""
    from somrl.tasks import NO_NOISE, ROBOT_NOISE

    changes = _assignments(items, "--noise", "SOURCE")
    return (NO_NOISE if off else ROBOT_NOISE).replace(**changes)


def _per_method(items: list[str] | None, names: list[str], option: str, what: str,
                groups: dict[str, list[str]] | None = None) -> dict[str, int]:
    """``N`` (every method) or ``METHOD=N`` options as ``{method: N}``, later ones on top.
    ``groups``: other keys ``METHOD=N`` may name, each standing for some of ``names`` (a comparison's
    method for its entries, as published and tuned)."""
    from somrl.runner.batch import check_count

    groups = {n: [n] for n in names} | (groups or {})
    out: dict[str, int] = {}
    for item in items or []:
        key, sep, raw = item.rpartition("=")
        try:
            n = int(raw)
        except ValueError:
            raise ValueError(f"{option}: expected N or METHOD=N with N a whole number of {what}, got {item!r}") from None
        check_count(option, n)
        if sep and key not in groups:
            raise ValueError(f"{option}: {key!r} is not among the methods compared ({', '.join(groups)})")
        for m in (groups[key] if sep else names):
            out[m] = n
    return out


def _check_figure_path(out: str) -> None:
    """Bad figure file names and folders that cannot be written fail before any training starts."""
    check_figure_path(out)
    check_writable(out, "out")


def _store_cells(store_dir: str, **key) -> list:
    """The finished cells of a store at a grid position (:meth:`somrl.store.ResultStore.cells_at`)."""
    from somrl.store import ResultStore

    return ResultStore(store_dir, create=False).cells_at(**key)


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


# ---- the options every command shares, declared once: the same flags (with -v and -u alike) and the
# same meaning everywhere; a command may word its help for what the option does there.

def task_option(default: str | None = "small-angles", help: str = "Task name (see `somrl tasks`).") -> typer.models.OptionInfo:
    return typer.Option(default, "--task", help=help)


def version_option(default=6, help: str = "Learning-system version 1-6 (Table 5.1).") -> typer.models.OptionInfo:
    # "--learner-version": the Table 5.1 version of the learning system; ``somrl --version`` is the package's
    return typer.Option(default, "--learner-version", "-v", help=help)


def units_option(default=6, help: str = "Units per input dimension (>= 2).") -> typer.models.OptionInfo:
    return typer.Option(default, "--units", "-u", help=help)


def seed_option(default: int | None = 0, help: str = "Seed (run i uses SeedSequence(seed) child i).") -> typer.models.OptionInfo:
    return typer.Option(default, "--seed", help=help)


def threads_option(help: str = "Worker threads [default: all cores].") -> typer.models.OptionInfo:
    return typer.Option(None, "--threads", help=help)


def engine_option(help: str = "local or dask (the [cluster] extra).") -> typer.models.OptionInfo:
    return typer.Option("local", "--engine", help=help)


def scheduler_option(help: str = "With --engine dask: the scheduler's address.") -> typer.models.OptionInfo:
    return typer.Option(None, "--scheduler", help=help)


def set_option(help: str = "Override a config field: --set half_life=40.") -> typer.models.OptionInfo:
    return typer.Option(None, "--set", metavar="FIELD=VALUE", help=help + " " + _SET_FIELDS)


def json_option(help: str = "Print one JSON object.") -> typer.models.OptionInfo:
    return typer.Option(False, "--json", help=help)


def no_progress_option() -> typer.models.OptionInfo:
    return typer.Option(False, "--no-progress", help="Hide the progress bar.")
