"""The ``somrl`` application: the typer app, its ``plot`` group and the entry point that turns bad input into one line and exit code 2."""

from __future__ import annotations

import functools
import sys
import warnings

import typer

from somrl.errors import Interrupted, Repaired
from somrl.package import version as package_version


def _saying_what_was_kept(command):
    """``command``, with Ctrl-C turned into one line and exit code 130: on what was kept, for
    :class:`somrl.errors.Interrupted` (Ctrl-C in a resumable computation); ``somrl: interrupted``
    otherwise (typer would turn it into exit code 130 with nothing said)."""

    @functools.wraps(command)  # typer reads the options from the wrapped signature
    def run(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except Interrupted as e:
            typer.echo(f"\ninterrupted: {e.kept}; the same command {e.then}", err=True)
            raise typer.Exit(130) from None
        except KeyboardInterrupt:
            typer.echo("\nsomrl: interrupted", err=True)
            raise typer.Exit(130) from None

    return run


class _App(typer.Typer):
    """A typer app whose every command reports Ctrl-C as :func:`_saying_what_was_kept` does."""

    def command(self, *args, **kwargs):
        register = super().command(*args, **kwargs)

        def decorator(f):
            register(_saying_what_was_kept(f))
            return f

        return decorator


app = _App(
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
        typer.echo(f"somrl {package_version()}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="Print the version and exit."),
) -> None:
    """Hougen's connectionist reinforcement learning system and its truck-backing tasks."""


plot_app = _App(help="Figures: trajectories, animations, partitions, learning curves, size curves, "
                                    "single runs.", no_args_is_help=True)


app.add_typer(plot_app, name="plot", short_help="Figures for a paper (trajectories, curves...).")


FLAGS = {
    "version": "-v/--learner-version",
    "success_on": "--success-on",
    "sim_runs": "--sim-runs",
    "sim_trials": "--sim-trials",
    "rescore_runs": "--rescore-runs",
    "goal_angle": "--goal-angle",
    "hitch_angles": "--hitch-angles",
    "check_memory=False": "--no-memory-check",
    "thesis_versions=False": "--any-version",
    "allow_damaged=True": "--allow-damaged",
}
"""The library's names of an argument, as its messages give them, and the CLI's flag for each: the
library's words stay neutral and the CLI says what to type. ``"version"`` is a message's field prefix
(``version: must be an integer 1-6``), the others are words within a message. A name is listed only where
every message that starts with it comes from that flag (``max_steps`` is not: it is also a task's field, set by
``--task-set``)."""


def say_flags(message: str) -> str:
    """A library message with the library's argument names (:data:`FLAGS`) turned into the CLI's flags."""
    field, sep, rest = message.partition(": ")
    name, bracket, index = field.partition("[")  # hitch_angles[1]: one of the values a flag gives
    if sep and name in FLAGS:
        message = f"{FLAGS[name]}{bracket}{index}: {rest}"
    for word, flag in FLAGS.items():
        if "=" in word:
            message = message.replace(word, flag)
    return message


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point: usage errors and bad input become one line and exit code 2;
    Ctrl-C exits with code 130, saying what a resumable computation kept; a file somrl mended
    (:class:`somrl.errors.Repaired`) is one line on stderr."""

    show = warnings.showwarning

    def one_line(message, category, *args, **kwargs):
        if issubclass(category, Repaired):
            print(f"somrl: repaired: {message}", file=sys.stderr)
        else:
            show(message, category, *args, **kwargs)

    warnings.showwarning = one_line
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
        if getattr(e, "option_name", None) == "--version":  # a command's --version: which version is meant
            msg = ("--version: a command's learning-system version (Table 5.1) is -v/--learner-version; "
                   "somrl's own version is `somrl --version`")
        print(f"somrl: error: {msg}", file=sys.stderr)
        return 2
    except _ClickException as e:
        print(f"somrl: error: {e.format_message()}", file=sys.stderr)
        return e.exit_code
    except ValueError as e:
        print(f"somrl: error: {say_flags(str(e))}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = show
    return 0
