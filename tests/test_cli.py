"""The command line: `somrl tasks` and one-line errors with exit code 2."""

import json
import subprocess
import sys

from somrl.cli import main


def test_tasks_lists_every_task(capsys):
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in ("small-angles", "large-angles", "two-trailers"):
        assert name in out
    assert "U(-45°, 45°)" in out and "1000 steps" in out


def test_tasks_json(capsys):
    assert main(["tasks", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["two-trailers"]["start"]["hitch_angle_deg"] == [[-6.0, 6.0], [-6.0, 6.0]]
    assert data["large-angles"]["failure"] == {"hitch_limit_deg": 90.0, "goal_limit_deg": None, "max_steps": 1000}


def test_bad_command_is_one_line_exit_2(capsys):
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error:") and "\n" not in err and "frobnicate" in err
    assert main(["tasks", "--nope"]) == 2


def test_console_script_runs():
    r = subprocess.run([sys.executable, "-m", "somrl", "tasks", "--bogus"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
