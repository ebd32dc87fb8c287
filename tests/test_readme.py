"""The README's opening commands are what CI runs."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ci_runs_the_readme_test_command():
    readme = ROOT / "README.md"
    ci = ROOT / ".ci" / "run"
    if not readme.exists() or not ci.exists():
        pytest.skip("not running from a source checkout")
    lines = [ln.strip() for ln in readme.read_text().splitlines()[:8]]
    test_cmd = next(ln for ln in lines if ln.endswith("python -m pytest"))
    assert test_cmd in ci.read_text().splitlines()


def test_the_task_tables_are_what_the_tasks_say():
    """The README's and the environment docstring's task tables are Task.summary()'s (docs/task_docs.py)."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, str(root / "docs" / "task_docs.py"), "--check"], capture_output=True,
                         text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_the_task_table_follows_a_changed_task():
    from somrl.tasks import TASKS
    from somrl.tasks.describe import task_table

    two = TASKS["two-trailers"]
    assert "either hitch past 45°" in task_table([two]) and "±5°, ±5°" in task_table([two])
    changed = two.replace(hitch_limit=90, start_angle=6)
    assert "either hitch past 90°" in task_table([changed]) and "±6°, ±6°" in task_table([changed])
    assert "a 1.5 in disc" in task_table([TASKS["small-angles"].replace(target_radius=1.5)])
