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
