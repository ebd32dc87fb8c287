import os
import sys
import tempfile

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
# the commands' measured rates (somrl.runner.estimate) go to a folder of the test process, not the user's cache
os.environ["SOMRL_CACHE_DIR"] = tempfile.mkdtemp(prefix="somrl-rates-")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
sys.path.insert(0, os.path.dirname(__file__))


def pytest_configure(config):
    """Before the test processes start (pytest-xdist's controller only), compile the kernels that
    nearly every test runs: ``somrl train``'s float build and its integer build, in two processes at
    once. On an empty numba cache (a fresh install, as in CI) each test process would otherwise
    compile them itself, at the same time as the other; with the cache filled they load in about a
    second. ``SOMRL_TEST_WARMUP=0`` leaves it out."""
    import subprocess

    if hasattr(config, "workerinput") or os.environ.get("SOMRL_TEST_WARMUP", "1") == "0":
        return
    n = config.getoption("numprocesses", None)
    if n in (None, 0, "0") or getattr(config.option, "collectonly", False):
        return
    train = [sys.executable, "-m", "somrl", "train", "--runs", "1", "--trials", "2", "--no-progress"]
    jobs = [train, [*train, "--set", "arithmetic=integer"]]
    procs = [subprocess.Popen(j, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for j in jobs]
    for job, proc in zip(jobs, procs):
        _, err = proc.communicate()
        if proc.returncode != 0:  # the tests will say what is wrong; the warm-up only saves time
            print(f"conftest: warm-up {' '.join(job[2:])} exited {proc.returncode}: {err.strip()[-300:]}",
                  file=sys.stderr)
