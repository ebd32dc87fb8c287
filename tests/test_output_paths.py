"""Every command that writes a file or a folder refuses one it cannot create, in one line and exit 2, before any
work: a folder under a regular file (anywhere), and a folder under a read-only system folder (``/proc``, where
root's permission check says yes and every write fails)."""

import inspect
from pathlib import Path

import pytest

from somrl.cli import main
from somrl.cli.app import app

OUTPUT_PARAMETERS = ("out", "save", "markdown", "report_out", "study")

# each command with an output path, as {bad} (a folder) or {bad}/name (a file); {store} is a tiny store
COMMANDS = {
    "train": ["train", "--runs", "1", "--trials", "2", "--save", "{bad}/s.npz"],
    "train --env": ["train", "--env", "CartPole-v1", "--bounds=_,-3:3,_,-3.5:3.5", "--runs", "1", "--trials", "2",
                    "--save", "{bad}/s.npz"],
    "reproduce": ["reproduce", "--out", "{bad}", "--case", "1", "--units", "4", "--versions", "2", "--runs", "1"],
    "report": ["report", "{store}", "--out", "{bad}"],
    "calibrate --study": ["calibrate", "--study", "{bad}/s.journal", "--trials", "1"],
    "calibrate --report": ["calibrate", "--study", "{tmp}/s.journal", "--trials", "1", "--report", "{bad}/r.md"],
    "ceiling --out": ["ceiling", "--task", "small-angles", "--units", "2", "--out", "{bad}"],
    "ceiling --markdown": ["ceiling", "--task", "small-angles", "--units", "2", "--markdown", "{bad}/c.md"],
    "compare": ["compare", "--task", "small-angles", "--methods", "v6", "--runs", "2", "--out", "{bad}"],
    "tune --out": ["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--out", "{bad}/t.json"],
    "tune --study": ["tune", "--method", "boxes", "--budget", "1", "--runs", "1", "--study", "{bad}/t.journal"],
    "tune --env": ["tune", "--env", "CartPole-v1", "--bounds=_,-3:3,_,-3.5:3.5", "--budget", "1", "--runs", "1",
                   "--out", "{bad}/t.json"],
    "export-c": ["export-c", "{bad}", "--learner-version", "6", "--units", "4", "--task", "robot"],
    "robot-experiment": ["robot-experiment", "--runs", "1", "--out", "{bad}"],
    "robot-sensitivity": ["robot-sensitivity", "--runs", "1", "--out", "{bad}"],
    "plot trajectory": ["plot", "trajectory", "--trials", "2", "--out", "{bad}/t.png"],
    "plot animate": ["plot", "animate", "--trials", "2", "--out", "{bad}/a.gif"],
    "plot partitions": ["plot", "partitions", "--after", "0", "--out", "{bad}/p.png"],
    "plot curves": ["plot", "curves", "{store}", "--case", "1", "--units", "4", "--out", "{bad}/c.png"],
    "plot sizes": ["plot", "sizes", "{store}", "--case", "1", "--out", "{bad}/s.png"],
    "plot run": ["plot", "run", "{store}", "--case", "1", "--units", "4", "--learner-version", "2", "--run", "0",
                 "--out", "{bad}/r.png"],
}


def _commands_with_outputs(typer_app, prefix=""):
    for command in typer_app.registered_commands:
        name = prefix + (command.name or command.callback.__name__.replace("_", "-"))
        if any(p in OUTPUT_PARAMETERS for p in inspect.signature(command.callback).parameters):
            yield name
    for group in typer_app.registered_groups:
        yield from _commands_with_outputs(group.typer_instance, f"{prefix}{group.name} ")


def test_every_command_with_an_output_is_driven_here():
    covered = {key.split(" --")[0] for key in COMMANDS}
    assert set(_commands_with_outputs(app)) <= covered


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("store") / "g"
    assert main(["reproduce", "--out", str(root), "--case", "1", "--units", "4", "--versions", "2", "--runs", "2",
                 "--no-progress"]) == 0
    return root


def _proc_folder():
    proc = Path("/proc")
    if not proc.is_dir():
        return None
    try:
        (proc / "somrl-test").mkdir()
    except OSError:
        return proc / "somrl-test" / "out"
    (proc / "somrl-test").rmdir()  # a writable /proc: not this check's machine
    return None


@pytest.mark.parametrize("kind", ["under a file", "under /proc"])
@pytest.mark.parametrize("name", list(COMMANDS))
def test_an_uncreatable_output_is_one_line_before_any_work(name, kind, tmp_path, store, capsys):
    (tmp_path / "afile").write_text("")
    bad = tmp_path / "afile" / "out" if kind == "under a file" else _proc_folder()
    if bad is None:
        pytest.skip("no read-only /proc on this machine")
    before = sorted(tmp_path.rglob("*"))
    argv = [a.replace("{bad}", str(bad)).replace("{store}", str(store)).replace("{tmp}", str(tmp_path))
            for a in COMMANDS[name]]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""  # nothing trained, nothing printed
    err = err.strip()
    assert err.startswith("somrl: error:") and "\n" not in err, err
    assert str(bad.parent if bad.name == "out" else bad) in err or "cannot create" in err or "not writable" in err
    assert sorted(tmp_path.rglob("*")) == before
