"""The named tasks: the simulated tasks of thesis §5.1 and the robot's of §5.2 (:data:`TASKS`), the
other plants' tasks (:data:`PLANT_TASKS`), and :func:`get_task`, which finds a task by name."""

from __future__ import annotations

from collections.abc import Mapping

from somrl.rig.rigs import ONE_TRAILER, ROBOT_RIG, TWO_TRAILERS
from somrl.tasks.cart_pole import CartPoleTask
from somrl.tasks.cart_pole_v1 import CartPoleV1Task
from somrl.tasks.noise import ROBOT_NOISE, Noise
from somrl.tasks.plant import NAMED_TASKS, PLANTS, PlantTask, discover_plants
from somrl.tasks.readings import TASK_READINGS
from somrl.tasks.truck import Task
from somrl.thesis import case_of

__all__ = ["TASKS", "PLANT_TASKS", "get_task", "literal_task", "small_angles", "large_angles", "two_trailers",
           "robot", "FOOT"]

FOOT = 12.0  # inches


def _thesis_task(task: Task, readings: dict | None) -> Task:
    return task.replace(**(TASK_READINGS[task.name] if readings is None else readings))


def small_angles(readings: dict | None = None) -> Task:
    """§5.1.1: one trailer, 6 ft out, goal angle U(-45, 45) deg, hitch U(-15, 15) deg; ``readings``
    (default :data:`TASK_READINGS`) on top, ``{}`` for none."""
    return _thesis_task(Task(
        name="small-angles",
        section="5.1.1",
        rig=ONE_TRAILER,
        distance_range=(6 * FOOT, 6 * FOOT),
        goal_angle_range=(-45.0, 45.0),
        hitch_angle_ranges=((-15.0, 15.0),),
        goal_limit=90.0,
        max_steps=None,
        trials=500,
        case=case_of("small-angles"),
        description="One trailer from small angles; fails past 90 deg of hitch or goal angle.",
    ), readings)


def large_angles(readings: dict | None = None) -> Task:
    """§5.1.2: one trailer, 6 ft out, goal angle U(-180, 180) deg (wrapping), hitch U(-65, 65) deg;
    ``readings`` as for :func:`small_angles`."""
    return _thesis_task(Task(
        name="large-angles",
        section="5.1.2",
        rig=ONE_TRAILER,
        distance_range=(6 * FOOT, 6 * FOOT),
        goal_angle_range=(-180.0, 180.0),
        hitch_angle_ranges=((-65.0, 65.0),),
        goal_limit=None,
        max_steps=1000,
        trials=500,
        case=case_of("large-angles"),
        description="One trailer from any heading; fails past 90 deg of hitch or after 1000 steps.",
    ), readings)


def two_trailers(start_angle: float | None = None, readings: dict | None = None) -> Task:
    """§5.1.3: two trailers, 2-5 ft out, all three angles U(-start_angle, start_angle) deg;
    ``readings`` as for :func:`small_angles` (by default the hitch angles fail past ±45 deg and the
    start angles are ±5 deg).

    The text gives ±6 deg, the figure captions ±5 deg (somrl's reading, :data:`TASK_READINGS`);
    ``start_angle`` sets it explicitly, over the readings.
    """
    readings = dict(TASK_READINGS["two-trailers"] if readings is None else readings)
    if start_angle is not None:
        readings.pop("start_angle", None)
    a = 6.0 if start_angle is None else float(start_angle)
    task = _thesis_task(Task(
        name="two-trailers",
        section="5.1.3",
        rig=TWO_TRAILERS,
        distance_range=(2 * FOOT, 5 * FOOT),
        goal_angle_range=(-a, a),
        hitch_angle_ranges=((-a, a), (-a, a)),
        goal_limit=90.0,
        max_steps=None,
        trials=1000,
        case=case_of("two-trailers"),
        description="Two trailers from small angles; fails past 90 deg of either hitch or the goal angle.",
    ), readings)
    if task.hitch_limit != 90.0:
        task = task.replace(description=f"Two trailers from small angles; fails past {task.hitch_limit:g} deg of "
                                        f"either hitch or 90 deg of the goal angle.")
    return task


def robot(noise: Noise = ROBOT_NOISE) -> Task:
    """§5.2: the real robot, emulated. The cab's front starts 8 ft from the goal, goal angle
    U(-45, 45) deg, hitch U(-15, 15) deg, 150 trials per run; the robot's rig (7 in cab, 11 in
    trailer, 0.25 in of the rear drive wheels per step) and its noise (``noise``: the
    :data:`somrl.tasks.noise.ROBOT_NOISE` defaults; :data:`somrl.tasks.noise.NO_NOISE` gives the
    same task sensed and moved exactly).

    The start distance is 8 ft, as in §5.2 and B.2.1, where the arena is 8 ft in radius. §B.1
    gives the arena a 6 ft radius, but the cab's front starts at its edge either way, and we
    follow the two sources that agree. Failure and success are as in §5.1.1; B.1 gives the
    robot the same ±90 deg limits, and success is the trailer's bumper touching the light bulb.
    """
    return Task(
        name="robot",
        section="5.2",
        rig=ROBOT_RIG,
        distance_range=(8 * FOOT, 8 * FOOT),
        goal_angle_range=(-45.0, 45.0),
        hitch_angle_ranges=((-15.0, 15.0),),
        goal_limit=90.0,
        max_steps=None,
        noise=noise,
        start_from="cab-front",
        trials=150,
        description="The real robot of §5.2, emulated: one trailer, the cab's front 8 ft out, the robot's noise.",
    )


TASKS: dict[str, Task] = {t.name: t for t in (small_angles(), large_angles(), two_trailers(), robot())}

class _PlantTasks(Mapping):
    """The registered plants' named tasks (:data:`somrl.tasks.plant.NAMED_TASKS`), the plug-ins found first
    (:func:`somrl.tasks.plant.discover_plants`) when it is read."""

    def _all(self) -> dict:
        discover_plants()
        return NAMED_TASKS

    def __getitem__(self, name):
        return NAMED_TASKS[name] if name in NAMED_TASKS else self._all()[name]

    def __iter__(self):
        return iter(dict(self._all()))

    def __len__(self) -> int:
        return len(self._all())

    def __or__(self, other):
        return dict(self) | dict(other)

    def __ror__(self, other):
        return dict(other) | dict(self)


BUILT_IN_PLANTS = (Task, CartPoleTask, CartPoleV1Task)
"""The plants whose task definitions are plain Python and load with the catalogue (they register on import);
the plug-ins of :mod:`somrl.tasks.plants` load when first looked up."""

PLANT_TASKS: Mapping[str, PlantTask] = _PlantTasks()
"""The tasks of other plants than the thesis's truck, by name (:func:`get_task` finds them too), as each
plant's registration gives them: the cart-pole of Barto, Sutton & Anderson (1983),
:mod:`somrl.tasks.cart_pole`, Gymnasium's CartPole-v1, :mod:`somrl.tasks.cart_pole_v1`, and the plug-ins
of :mod:`somrl.tasks.plants` (Gymnasium's Acrobot-v1 and MountainCar-v0). Apart from :data:`TASKS`,
which lists the thesis's tasks (``somrl tasks``, the grids, the figures)."""


def literal_task(name: str) -> Task:
    """A simulated task without :data:`TASK_READINGS` (the text's stated values and somrl's first
    readings): the base a calibration study applies its own task readings to."""
    makers = {"small-angles": small_angles, "large-angles": large_angles, "two-trailers": two_trailers}
    if name not in makers:
        raise ValueError(f"task: unknown simulated task {name!r}; allowed: {', '.join(makers)}")
    return makers[name](readings={})


def get_task(task):
    """Look a task up by name, in :data:`TASKS` and :data:`PLANT_TASKS` (or pass the task of a registered
    plant through, :data:`somrl.tasks.plant.PLANTS`)."""
    if isinstance(task, tuple(PLANTS.values())):
        return task
    try:
        return TASKS[task] if task in TASKS else PLANT_TASKS[task]
    except (KeyError, TypeError):
        raise ValueError(f"task: unknown task {task!r}; allowed: {', '.join([*TASKS, *PLANT_TASKS])}") from None

