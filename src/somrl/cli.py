"""The ``somrl`` command line."""

from __future__ import annotations

import json
import sys

import typer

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
    """List the simulated tasks of thesis §5.1 with their parameters."""
    from somrl.tasks import TASKS

    data = {name: t.summary() for name, t in TASKS.items()}
    if as_json:
        typer.echo(json.dumps(data, indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    for name, s in data.items():
        table = Table(title=f"{name}  (case {s['case']}, thesis §{s['section']})", show_header=False,
                      title_justify="left")
        table.add_column("parameter", style="bold")
        table.add_column("value")
        rig = s["rig"]
        table.add_row("rig", f"{rig['name']}: lengths {rig['lengths_in']} in (cab first), "
                             f"r = {rig['r_in']} in/step, steering ±{rig['steer_deg']:g}°, width {rig['width_in']} in")
        table.add_row("inputs", ", ".join(s["inputs"]))
        table.add_row("input bounds", ", ".join(f"[{a:g}°, {b:g}°]" for a, b in s["input_bounds_deg"]))
        st = s["start"]
        d0, d1 = st["distance_in"]
        table.add_row("start distance", f"{d0:g} in" if d0 == d1 else f"U({d0:g}, {d1:g}) in")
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
        table.add_row("success", f"rear bumper ({sc['bumper_width_in']:g} in) within {sc['target_radius_in']:g} in "
                                 f"of the goal" if sc["test"] == "bumper"
                      else f"rear point within {sc['target_radius_in']:g} in of the goal")
        table.add_row("trials per run", str(s["trials_per_run"]))
        console.print(table)


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: usage errors and bad input become one line and exit code 2."""
    try:
        rc = app(args=argv, standalone_mode=False)
        if isinstance(rc, int):
            return rc
    except typer.Exit as e:
        return e.exit_code
    except typer.Abort:
        print("somrl: aborted", file=sys.stderr)
        return 1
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
