"""The engines: one local pool over every job's runs, and a Dask cluster (2-worker LocalCluster)."""

import importlib.util
import os
import signal
import sys
import time

import numpy as np
import pytest

from somrl.cli import main
from somrl.learner import LearnerConfig
from somrl.learner.presets import configure
from somrl.runner import run_batch, run_many
from somrl.runner.engines import DaskEngine, Job, LocalEngine, make_engine
from somrl.runner.grid import grid_requests, run_grid
from somrl.store import ResultStore

# only the Dask cases need dask.distributed (the [cluster] extra); the local engine's run without it
needs_dask = pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                                reason="dask.distributed is not installed (pip install 'somrl[cluster]')")


def _jobs():
    return [Job.make("small-angles", LearnerConfig(version=3, units=3), 3, 15, 7),
            Job.make("two-trailers", configure("two-trailers", 4, 3), 2, 12, 7),
            Job.make("large-angles", LearnerConfig(version=6, units=4), 4, 10, 3)]


def _alone(job):
    return run_batch(job.task, job.config, runs=job.runs, trials=job.trials, seed=job.seed, threads=1)


def test_local_engine_runs_every_job_as_run_batch_does_and_hands_each_over_once():
    jobs = _jobs()
    seen, progress = [], []
    results = LocalEngine(threads=2).run(jobs, on_job=lambda b, r: seen.append(b), on_runs=progress.append)
    assert sorted(seen) == [0, 1, 2] and progress[-1] == sum(j.runs for j in jobs)
    assert progress == sorted(progress)
    for job, r in zip(jobs, results):
        ref = _alone(job)
        np.testing.assert_array_equal(r.success, ref.success)
        np.testing.assert_array_equal(r.lengths, ref.lengths)
        assert r.compute_seconds > 0 and r.wall_seconds > 0


def test_local_engine_starts_the_most_expensive_runs_first():
    cheap = Job.make("small-angles", LearnerConfig(version=1, units=2), 2, 5, 0)
    dear = Job.make("two-trailers", LearnerConfig(version=3, units=6), 2, 5, 0)
    assert dear.cost() > cheap.cost()
    order = []
    LocalEngine(threads=1).run([cheap, dear], on_job=lambda b, r: order.append(b))
    assert order == [1, 0]  # one thread: the dear job's runs ran first, so it was finished first


def test_run_many_is_the_local_engine():
    jobs = _jobs()
    batches = [(j.task, j.config, j.runs, j.trials, j.seed) for j in jobs]
    for job, r in zip(jobs, run_many(batches, threads=2)):
        np.testing.assert_array_equal(r.success, _alone(job).success)


@pytest.mark.slow
@needs_dask
def test_dask_engine_on_a_local_cluster_equals_the_local_engine_bitwise():
    jobs = _jobs()
    local = LocalEngine(threads=2).run(jobs)
    with DaskEngine(workers=2, chunk=1) as engine:
        assert engine.n_workers() == 2
        seen = []
        remote = engine.run(jobs, on_job=lambda b, r: seen.append(b))
    assert sorted(seen) == [0, 1, 2]
    for a, b in zip(local, remote):
        np.testing.assert_array_equal(a.success, b.success)
        np.testing.assert_array_equal(a.lengths, b.lengths)


@pytest.mark.slow
@needs_dask
def test_dask_engine_recomputes_the_runs_of_a_lost_worker():
    """Kill one worker process in the middle: Dask starts another and reruns its chunks; every
    job still arrives whole and equal to the local result."""
    jobs = [Job.make("small-angles", LearnerConfig(version=3, units=5), 8, 60, 1)]
    local = LocalEngine(threads=2).run(jobs)
    with DaskEngine(workers=2, chunk=1) as engine:
        pids = list(engine.client.run(os.getpid).values())
        killed = []

        def on_runs(n):
            if not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(n)

        remote = engine.run(jobs, on_runs=on_runs)
    assert killed
    np.testing.assert_array_equal(remote[0].success, local[0].success)
    np.testing.assert_array_equal(remote[0].lengths, local[0].lengths)


@pytest.mark.slow
@needs_dask
def test_reproduce_on_dask_writes_the_same_store_as_local(tmp_path):
    args = ["--case", "1,3", "--units", "2,3", "--versions", "1,4", "--runs", "2", "--trials", "12", "--no-progress"]
    assert main(["reproduce", "--out", str(tmp_path / "local"), *args]) == 0
    assert main(["reproduce", "--out", str(tmp_path / "dask"), "--engine", "dask", "--threads", "2", *args]) == 0
    a = {c.request.key: c for c in ResultStore(tmp_path / "local").cells()}
    b = {c.request.key: c for c in ResultStore(tmp_path / "dask").cells()}
    assert a.keys() == b.keys() and len(a) == 8
    for k, cell in a.items():
        np.testing.assert_array_equal(cell.success, b[k].success)
        np.testing.assert_array_equal(cell.lengths, b[k].lengths)
        assert b[k].meta["compute_seconds"] > 0


@pytest.mark.slow
@needs_dask
def test_run_grid_on_dask_resumes_like_local(tmp_path):
    requests = grid_requests([1], [2, 3], [1, 3], runs=2, seed=0, trials=10)
    store = ResultStore(tmp_path / "s")
    run_grid(store, requests[:2], threads=1)
    with DaskEngine(workers=2) as engine:
        computed, reused = run_grid(store, requests, engine=engine)
    assert sorted(reused) == sorted(r.key for r in requests[:2]) and len(computed) == 2


@pytest.mark.slow
@needs_dask
def test_unreachable_scheduler_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    t0 = time.perf_counter()
    code = main(["reproduce", "--out", str(out), "--case", "1", "--units", "2", "--versions", "1", "--runs", "1",
                 "--engine", "dask", "--scheduler", "tcp://127.0.0.1:9", "--no-progress"])
    assert code == 2 and time.perf_counter() - t0 < 30
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error: scheduler: cannot reach a Dask scheduler at tcp://127.0.0.1:9") \
        and "\n" not in err
    assert not out.exists()


@pytest.mark.parametrize("args, message", [
    (["--engine", "spark"], "engine: must be one of local, dask, got 'spark'"),
    (["--scheduler", "tcp://127.0.0.1:9"], "scheduler: only with the dask engine"),
])
def test_engine_options_bad_input(tmp_path, capsys, args, message):
    for command in (["reproduce", "--out", str(tmp_path / "s")], ["calibrate", "--study", str(tmp_path / "st")]):
        assert main([*command, "--no-progress", *args]) == 2
        err = capsys.readouterr().err.strip()
        assert err == f"somrl: error: {message}"
    assert not (tmp_path / "s").exists() and not (tmp_path / "st").exists()


def test_without_distributed_the_dask_engine_names_the_extra_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if the [cluster] extra were not installed
    with pytest.raises(ValueError, match=r"engine: 'dask' needs dask.distributed; install the cluster extra"), \
            DaskEngine(workers=1):
        pass


def test_make_engine():
    local = make_engine("local", threads=2)
    assert isinstance(local, LocalEngine) and local.threads == 2
    remote = make_engine("dask", scheduler="tcp://127.0.0.1:9")
    assert isinstance(remote, DaskEngine) and (remote.scheduler, remote.workers) == ("tcp://127.0.0.1:9", None)
    assert make_engine("dask", threads=3).workers == 3  # the workers of the LocalCluster it starts
    with pytest.raises(ValueError, match="scheduler: only with the dask engine"):
        make_engine("local", scheduler="tcp://127.0.0.1:9")
    with pytest.raises(ValueError, match="threads"):
        make_engine("local", threads=0)


@pytest.mark.slow
@needs_dask
def test_calibrate_on_dask_scores_trials_as_local(tmp_path, capsys):
    """A tiny study's trials, scored on a 2-worker LocalCluster, get the local scores exactly."""
    from somrl.calibrate.study import open_study

    tiny = ["--trials", "2", "--case", "1", "--units", "3", "--versions", "1,4", "--runs", "2", "--no-progress"]
    assert main(["calibrate", "--study", str(tmp_path / "local.journal"), *tiny]) == 0
    assert main(["calibrate", "--study", str(tmp_path / "dask.journal"), "--engine", "dask", "--threads", "2",
                 *tiny]) == 0
    a, _ = open_study(tmp_path / "local.journal")
    b, _ = open_study(tmp_path / "dask.journal")
    assert [t.params for t in a.trials] == [t.params for t in b.trials]  # the baselines come first
    assert [t.value for t in a.trials] == [t.value for t in b.trials]
    assert [t.user_attrs.get("screen") for t in a.trials] == [t.user_attrs.get("screen") for t in b.trials]


def test_a_compiled_runs_cost_is_its_threads_cpu_time():
    """compute_seconds is a run's own CPU time for a compiled method (a busy machine does not inflate the cost that
    bench_grid.py extrapolate and the estimates read), the wall clock for SB3's runs, which work in another process."""
    import time

    from somrl.learner import LearnerConfig
    from somrl.peers import method_config
    from somrl.runner.engines import run_clock

    assert run_clock(LearnerConfig()) is time.thread_time
    assert run_clock(method_config("boxes")) is time.thread_time
    assert run_clock(method_config("ppo")) is time.perf_counter
