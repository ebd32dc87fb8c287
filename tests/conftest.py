import os
import sys

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, os.path.dirname(__file__))

# Slow tests (the `slow` marker, pyproject.toml) in files that are being reworked are marked here,
# by file and function name, until the mark can move onto the test itself as @pytest.mark.slow.
SLOW_ELSEWHERE = {
    ("test_peers.py", "test_sb3_learns_the_easy_task_and_not_without_its_update"),  # SB3's DQN and PPO learning
    ("test_peers.py", "test_compare_command_end_to_end_on_a_tiny_budget"),  # includes SB3's DQN and PPO
    ("test_new_user.py", "test_a_scheduler_that_is_not_dask_is_one_line_within_the_timeout"),  # waits it out
}


def pytest_collection_modifyitems(items):
    for item in items:
        if (item.path.name, getattr(item, "originalname", item.name)) in SLOW_ELSEWHERE:
            item.add_marker(pytest.mark.slow)
