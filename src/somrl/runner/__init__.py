"""Running the learning system: the compiled batch runner and per-run seeds."""

from somrl.runner.batch import STEP_CAP, BatchResult, evaluate_system, run_batch, run_many
from somrl.runner.seeds import generators, run_seeds

__all__ = ["run_batch", "run_many", "evaluate_system", "BatchResult", "run_seeds", "generators", "STEP_CAP"]
