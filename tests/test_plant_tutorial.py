"""docs/plants.md, run as it stands: its plant written to a file outside the package, registered, trained on by
the batch runner and stepped in somrl/Task-v0, in a process of its own; and somrl's cache is left readable by
every other process."""

import re
import subprocess
import sys
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "plants.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.DOTALL)


def test_the_tutorials_plant_is_one_file_that_trains_and_steps(tmp_path):
    plant, use = _blocks()
    (tmp_path / "slide.py").write_text(plant)
    script = use + ("\nfrom somrl.tasks.episode import PLANT_LOOPS\n"
                    "assert result.success.shape == (4, 200) and result.lengths.min() >= 1\n"
                    "assert obs.shape == (2,) and info['push'] is None\n"
                    "obs, reward, terminated, truncated, info = env.step(1)\n"
                    "assert info['push'] == 1.0 and obs[1] == 0.1 * 1.0\n"
                    "from somrl.tasks import Task\n"
                    "assert type(Task.from_dict(get_task('slide').to_dict())).__name__ == 'SlideTask'\n"
                    "assert all(type(d._cache).__name__ == 'NullCache' for d in PLANT_LOOPS)\n"
                    "print('learned', result.success[:, -50:].mean() > result.success[:, :50].mean())\n")
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "learned True"
    # another process, without the file: somrl's own plants still load their loops from the cache
    other = subprocess.run([sys.executable, "-c", ("from somrl.runner import run_batch\n"
                            "print(run_batch('cart-pole', runs=1, trials=3, seed=0).lengths.shape)")],
                           cwd=tmp_path.parent, capture_output=True, text=True, timeout=600)
    assert other.returncode == 0, other.stderr
    assert other.stdout.strip() == "(1, 3)"
