"""A plain ``pip install .`` (the README's first command, no extras) passes Gymnasium's check_env."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import gymnasium as gym, somrl
from gymnasium.utils.env_checker import check_env
for task in ("small-angles", "large-angles", "two-trailers"):
    check_env(gym.make("somrl/TruckBacking-v0", task=task).unwrapped)
print("check_env passed")
"""


@pytest.mark.slow
def test_check_env_after_a_plain_install(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    pip = subprocess.run([str(py), "-m", "pip", "install", "-q", str(ROOT)], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr[-2000:]
    r = subprocess.run([str(py), "-c", CHECK], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0 and "check_env passed" in r.stdout, r.stderr[-2000:]
