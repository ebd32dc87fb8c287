"""The tasks: the truck-backing plant of thesis Appendix A with the tasks of §5.1 and the robot's of
§5.2 (and its noise), the cart-poles (Barto, Sutton & Anderson 1983; Gymnasium's CartPole-v1), and
their compiled kernels.

The layout follows the plant contract (:mod:`somrl.tasks.plant`): one module per plant
(:mod:`somrl.tasks.truck`, :mod:`somrl.tasks.cart_pole`, :mod:`somrl.tasks.cart_pole_v1`), the
truck's open readings of the text (:mod:`somrl.tasks.readings`), the named tasks
(:mod:`somrl.tasks.catalogue`), the compiled episode every plant runs through
(:mod:`somrl.tasks.episode`), and each plant's compiled part (:mod:`somrl.tasks.truck_episode` with the
truck's geometry, :mod:`somrl.tasks.kernels`; :mod:`somrl.tasks.cart_pole_episode`). The task definitions are plain Python; the
compiled kernels load numba and are imported on first use (``somrl.tasks.observe``), not with the
package.
"""

from somrl.tasks.cart_pole import CartPoleTask, cart_pole
from somrl.tasks.catalogue import (
    PLANT_TASKS,
    TASKS,
    get_task,
    large_angles,
    literal_task,
    robot,
    small_angles,
    two_trailers,
)
from somrl.tasks.noise import NO_NOISE, NOISE_SOURCES, NOISE_UNITS, REFERENCE, ROBOT_NOISE, Noise
from somrl.tasks.plant import PLANTS, PlantTask, UnknownChange, register_plant
from somrl.tasks.readings import READINGS, TASK_READINGS, Reading
from somrl.tasks.truck import Task

__all__ = [
    "Task", "TASKS", "PLANT_TASKS", "PLANTS", "PlantTask", "UnknownChange", "register_plant", "CartPoleTask",
    "cart_pole", "READINGS", "TASK_READINGS", "Reading", "get_task", "literal_task", "small_angles", "large_angles",
    "two_trailers", "robot", "Noise", "NO_NOISE", "ROBOT_NOISE", "REFERENCE", "NOISE_SOURCES", "NOISE_UNITS",
    "observe", "outcome", "start_state", "bumper_distance", "RUNNING", "SUCCESS", "FAILURE", "CUT",
]

_KERNELS = ("observe", "outcome", "start_state", "bumper_distance")
_STATUSES = ("RUNNING", "SUCCESS", "FAILURE", "CUT")


def __getattr__(name: str):
    if name in _KERNELS:
        from somrl.tasks import kernels

        return getattr(kernels, name)
    if name in _STATUSES:
        from somrl.tasks import episode

        return getattr(episode, name)
    raise AttributeError(f"module 'somrl.tasks' has no attribute {name!r}")
