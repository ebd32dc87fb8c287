"""The plant contract: what a task gives the compiled episode and every layer above it.

A *plant* is a kind of task: the truck backing trailers of thesis Appendix A
(:class:`somrl.tasks.truck.Task`), the cart-pole of Barto, Sutton & Anderson (1983)
(:class:`somrl.tasks.cart_pole.CartPoleTask`) and Gymnasium's CartPole-v1
(:class:`somrl.tasks.cart_pole_v1.CartPoleV1Task`). The learners, the runner, the peers, the
environments, the store and the reports take a task only through :class:`PlantTask`: they read its
compiled parameters, bounds, start draws and headline, and never ask which plant it is.

Adding a plant
--------------
One module with a frozen dataclass that implements :class:`PlantTask` and is decorated with
:func:`register_plant` (its ``plant`` name is the key a stored task carries, :meth:`PlantTask.to_dict`),
plus its named tasks in :data:`somrl.tasks.catalogue.PLANT_TASKS`. :mod:`somrl.tasks.cart_pole_v1` is
one: Gymnasium's CartPole-v1, about 100 lines, with nothing edited elsewhere but the catalogue's line.
A plant with dynamics of its own adds its compiled step to :mod:`somrl.tasks.kernels` and its code
(:mod:`somrl.codes`) to the one branch of :func:`somrl.tasks.episode.begin` and
:func:`somrl.tasks.episode.advance`; its :meth:`PlantTask.kernel_params` names only its own fields
of :class:`somrl.tasks.episode.PlantParams`, by keyword.

Changing a task
---------------
:meth:`PlantTask.replace` is the one way to change a task, for the library and the command line alike
(``--task-set FIELD=VALUE``, the ceiling's ``--reading NAME=VALUE``, the probe's flags): its keywords
are the task's fields and, on the truck, the open readings of the text
(:data:`somrl.tasks.readings.READINGS`), given as values or as JSON data (lists for tuples, a mapping
for a rig or for the noise); the result is validated as any task. An unknown name raises
:class:`UnknownChange`, which says the names allowed.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

if TYPE_CHECKING:  # annotations only: the episode module loads numba
    import numpy as np

    from somrl.tasks.episode import Plant
    from somrl.tasks.noise import Noise

__all__ = ["PlantTask", "PLANTS", "register_plant", "plant_class", "UnknownChange", "check_changes", "as_field_value"]


@runtime_checkable
class PlantTask(Protocol):
    """What every plant's task gives (the truck's :class:`somrl.tasks.truck.Task` documents each).

    Class attributes: ``plant`` (the registry's and a stored task's name of the plant), ``env_id``
    (its Gymnasium environment), ``headline`` (what the comparison ranks by,
    :data:`somrl.report.comparison.HEADLINES`), ``measure`` (the trial measure the relative critic
    compares, :data:`somrl.codes.MEASURE_CODES`), ``learner_set`` (the learner fields it sets on top of
    the defaults), ``default_version`` and ``default_units``.
    """

    plant: ClassVar[str]
    env_id: ClassVar[str]
    headline: ClassVar[str]
    measure: ClassVar[str]
    default_version: ClassVar[int]
    default_units: ClassVar[int]

    name: str
    section: str
    trials: int
    case: int

    @property
    def learner_set(self) -> dict: ...
    @property
    def noise(self) -> Noise: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def state_size(self) -> int: ...
    @property
    def input_names(self) -> tuple[str, ...]: ...
    @property
    def input_bounds(self) -> np.ndarray:
        """``(d, 2)`` radians or SI units: the fixed grid's range and the SOM's initial range."""
    @property
    def observation_bounds(self) -> np.ndarray:
        """``(d, 2)``: the sensors' range, what an observation is clipped to."""
    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]: ...
    @property
    def box_table(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The task's own boxes (the peers' ``boxes="task"``), or None where it has none."""

    def kernel_params(self) -> Plant:
        """The task as the compiled episode takes it (:class:`somrl.tasks.episode.Plant`)."""
    def sample_start(self, rng: np.random.Generator) -> np.ndarray: ...
    def start_from_options(self, options: dict, rng: np.random.Generator) -> np.ndarray: ...
    def replace(self, **changes) -> PlantTask: ...
    def to_dict(self) -> dict: ...
    def summary(self) -> dict: ...


PLANTS: dict[str, type] = {}
"""The registered plants by name (:func:`register_plant`): the truck's ``"truck"`` and the others'."""


def register_plant(cls: type) -> type:
    """Class decorator: register a plant's task class under its ``plant`` name, the key a stored task
    carries (:meth:`somrl.tasks.truck.Task.from_dict` reads it). A name taken by another class is refused."""
    name = cls.plant
    if PLANTS.get(name, cls) is not cls:
        raise ValueError(f"plant: {name!r} is registered already, by {PLANTS[name].__name__}")
    PLANTS[name] = cls
    return cls


def plant_class(name: str) -> type:
    """The task class of a registered plant name."""
    if name not in PLANTS:
        raise ValueError(f"plant: must be one of {', '.join(map(repr, PLANTS))}, got {name!r}")
    return PLANTS[name]


class UnknownChange(ValueError):
    """A change names no field of the task (:meth:`PlantTask.replace`). ``names`` are the unknown
    names, ``allowed`` those the task takes; the message is the library's, and the command line
    says its own flag (``--task-set``, ``--reading``)."""

    def __init__(self, task_name: str, names: list[str], allowed: list[str]) -> None:
        self.task_name, self.names, self.allowed = task_name, names, allowed
        super().__init__(self.message("task"))

    def message(self, what: str) -> str:
        return f"{what}: unknown field(s) {self.names} of {self.task_name}; allowed: {', '.join(self.allowed)}"


def check_changes(task, changes: dict, extra: tuple[str, ...] = ()) -> None:
    """Refuse the names of ``changes`` that are neither fields of ``task`` nor ``extra`` names."""
    allowed = [f.name for f in dataclasses.fields(task)] + list(extra)
    unknown = sorted(set(changes) - set(allowed))
    if unknown:
        raise UnknownChange(task.name, unknown, allowed)


def as_field_value(value: Any) -> Any:
    """A field's value from JSON data: lists become tuples, at every depth (a task's ranges are tuples)."""
    return tuple(as_field_value(x) for x in value) if isinstance(value, list) else value
