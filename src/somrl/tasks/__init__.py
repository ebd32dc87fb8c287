"""The simulated tasks of thesis §5.1 and their compiled kernels."""

from somrl.tasks.kernels import FAILURE, RUNNING, SUCCESS, bumper_distance, observe, outcome, start_state
from somrl.tasks.tasks import TASKS, Task, get_task, large_angles, small_angles, two_trailers

__all__ = [
    "Task", "TASKS", "get_task", "small_angles", "large_angles", "two_trailers",
    "observe", "outcome", "start_state", "bumper_distance", "RUNNING", "SUCCESS", "FAILURE",
]
