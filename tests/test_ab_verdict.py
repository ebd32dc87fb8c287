"""The speed guard's verdict (benchmarks/ab.py): faster or slower only beyond the machine's own noise."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import ab


def test_a_verdict_needs_every_round_beyond_the_noise():
    quiet = [1.0, 1.005, 0.996]  # the tree against itself: within 1 %
    assert ab.verdict([1.10, 1.08, 1.12], quiet) == "faster"
    assert ab.verdict([0.90, 0.92, 0.91], quiet) == "slower"
    assert ab.verdict([1.004, 0.998, 1.0], quiet) == "no difference (within ±1 %)"
    assert ab.verdict([1.10, 0.99, 1.12], quiet) == "not decided"  # one round within the noise
    noisy = [1.0, 1.15, 0.9]  # a busy machine: 15 % between two runs of the same code
    assert ab.verdict([1.10, 1.08, 1.12], noisy) == "no difference (within ±15 %)"
    assert ab.verdict([0.70, 0.66, 0.63], noisy) == "slower"  # beyond even that noise
    assert ab.verdict([1.02, 1.02, 1.02], [1.0, 1.0, 1.0]) == "faster"  # the floor: 1 %
    assert ab.verdict([1.009, 1.0, 0.995], [1.0, 1.0, 1.0]) == "no difference (within ±1 %)"


def test_the_busy_reading_is_the_load_beyond_the_guard(monkeypatch):
    monkeypatch.setattr(ab.os, "getloadavg", lambda: (2.5, 0.0, 0.0))
    assert ab.busy() == 1.5
    monkeypatch.setattr(ab.os, "getloadavg", lambda: (0.3, 0.0, 0.0))
    assert ab.busy() == 0.0
