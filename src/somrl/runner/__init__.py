"""Running the learning system: the compiled batch runner and per-run seeds."""

from somrl.runner.batch import STEP_CAP, BatchResult, evaluate_system, run_batch, run_many, run_snapshots
from somrl.runner.seeds import generators, run_seeds

__all__ = ["run_batch", "run_many", "run_snapshots", "evaluate_system", "BatchResult", "run_seeds", "generators",
           "STEP_CAP"]
