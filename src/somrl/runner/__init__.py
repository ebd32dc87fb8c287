"""Running the learning system: the compiled batch runner, many batches on an engine, runs on any Gymnasium
environment (:func:`run_env`), and per-run seeds (:mod:`somrl.seeds`, re-exported here)."""

from somrl.runner.batch import STEP_CAP, BatchResult, evaluate_system, run_batch, run_snapshots
from somrl.runner.engines import run_many
from somrl.runner.envs import evaluate_env, run_env
from somrl.seeds import generators, run_seeds

__all__ = ["run_batch", "run_many", "run_snapshots", "evaluate_system", "BatchResult", "run_seeds", "generators",
           "STEP_CAP", "run_env", "evaluate_env"]
