"""The plant contract: what a task gives the compiled episode and every layer above it.

A *plant* is a kind of task: the truck backing trailers of thesis Appendix A
(:class:`somrl.tasks.truck.Task`), the cart-pole of Barto, Sutton & Anderson (1983)
(:class:`somrl.tasks.cart_pole.CartPoleTask`), Gymnasium's CartPole-v1
(:class:`somrl.tasks.cart_pole_v1.CartPoleV1Task`), and the plug-ins of :mod:`somrl.tasks.plants`
(Gymnasium's Acrobot-v1 and MountainCar-v0). The learners, the runner, the peers, the environments, the
store and the reports take a task only through :class:`PlantTask`: they read its compiled record, bounds,
start draws and headline, and never ask which plant it is.

Adding a plant
--------------
One file (docs/plants.md walks through one): a record of plain numbers (a ``NamedTuple``) whose class
carries the plant's six compiled functions (:func:`somrl.tasks.episode.plant_kernels`), and a frozen
dataclass of its task, decorated with :func:`register_plant` -- usually on :class:`PlantTaskBase`, which
gives what a plant need not write. The registration is the only one: the plant's name is the key a
stored task carries (:meth:`PlantTask.to_dict`), its ``named_tasks()`` are the catalogue's
(:data:`somrl.tasks.catalogue.PLANT_TASKS`, ``get_task``), and its tasks run in the environment
``somrl/Task-v0``. A file in :mod:`somrl.tasks.plants`, or a module behind an entry point of the
:data:`ENTRY_POINT_GROUP` group, is found the first time a plant or a task is looked up that is not
registered yet (:func:`discover_plants`).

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
import importlib
import pkgutil
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, runtime_checkable

from somrl.fields import check_fields, check_number

if TYPE_CHECKING:  # annotations only: the episode module loads numba
    import numpy as np

    from somrl.tasks.episode import Plant
    from somrl.tasks.noise import Noise

__all__ = ["PlantTask", "PLANTS", "NAMED_TASKS", "register_plant", "discover_plants", "plant_class", "UnknownChange",
           "check_changes", "as_field_value", "PLUGIN_PACKAGE", "ENTRY_POINT_GROUP", "PlantTaskBase"]


@runtime_checkable
class PlantTask(Protocol):
    """What every plant's task gives; each member in its own words."""

    plant: ClassVar[str]
    """The plant's name: its key in the registry (:data:`PLANTS`) and in a stored task (:meth:`to_dict`)."""
    env_id: ClassVar[str]
    """The Gymnasium environment its tasks run in, one step at a time (``somrl/Task-v0`` for a plant without
    one of its own)."""
    headline: ClassVar[str]
    """What the comparison and the tuning rank methods by on its tasks: a key of
    :data:`somrl.report.comparison.HEADLINES` (trials to 80 %, the first success, episodes to solve)."""
    measure: ClassVar[str]
    """What its measure of a trial is (:func:`somrl.tasks.episode.trial_measure`), in a word for the output:
    ``"length"``, ``"nearness"``, ``"return"``."""
    default_version: ClassVar[int]
    """The Table 5.1 version a request that names none gets on its tasks."""
    default_units: ClassVar[int]
    """The units per input a request that names none gets."""
    action_key: ClassVar[str]
    """The environment's ``info`` key of what an action did (:meth:`action_value`)."""
    action_words: ClassVar[tuple[str, str]]
    """What the learner's actions 0 and 1 are, a word or two each (the figures' legends)."""
    measure_text: ClassVar[str]
    """Its measure of a trial as the output names it ("its length (steps)")."""

    name: str
    """The task's name in the catalogue (``somrl tasks``, ``--task``)."""
    section: str
    """Where the task comes from (a section of the thesis, a paper, a library)."""
    trials: int
    """Trials per run, a request's default."""
    case: int
    """Its case of the thesis's Tables 5.2-5.4, 0 for none."""

    @property
    def learner_set(self) -> dict:
        """The learner fields its tasks set on top of the defaults (:func:`somrl.learner.presets.configure`)."""
    @property
    def noise(self) -> Noise:
        """Its sensing and motor noise (:class:`somrl.tasks.noise.Noise`; none but on the truck's robot)."""
    @property
    def n_inputs(self) -> int:
        """The learner's inputs, d."""
    @property
    def state_size(self) -> int:
        """The length of the plant's state array."""
    @property
    def input_names(self) -> tuple[str, ...]:
        """The inputs' names, in the order the learner sees them."""
    @property
    def input_bounds(self) -> np.ndarray:
        """``(d, 2)``, the inputs' units: the fixed grid's range and the SOMs' initial range."""
    @property
    def observation_bounds(self) -> np.ndarray:
        """``(d, 2)``: the sensors' range, what an environment's observation is clipped to."""
    @property
    def display_units(self) -> tuple[tuple[float, str], ...]:
        """How the output (tables, figures) shows each input: the factor from its units and the unit's name
        (the truck's radians in degrees)."""
    @property
    def success_text(self) -> str:
        """What a success is, as a clause the output completes: "a trial succeeds when ..."."""
    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]:
        """The lower and upper ends of the start draws, one per start value."""
    @property
    def box_table(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The task's own boxes (thresholds and their counts per input, the peers' ``boxes="task"``), or
        None where it has none."""

    @classmethod
    def named_tasks(cls) -> tuple:
        """The tasks of this plant the catalogue names (:func:`register_plant`)."""
    def kernel_params(self, run_cap: bool = True) -> Plant:
        """The task as the compiled episode takes it (:class:`somrl.tasks.episode.Plant`): its record, whose
        class carries its compiled functions, the rig's lengths (if any) and the start ranges; without
        ``run_cap``, for episodes outside a run (an environment's), whose steps no run cap counts."""
    def episode_memory(self) -> np.ndarray:
        """A fresh work array ``mem`` of the plant's episode, as :func:`somrl.tasks.episode.episode_arrays`
        makes it (for the environment, which keeps its own)."""
    def action_value(self, action: int, mem: np.ndarray | None = None) -> float:
        """What the learner's ``action`` (1 or 0) did, in the plant's units (the truck's steering angle, a
        push, a torque), for the environment's ``info[action_key]``; ``mem`` the episode's memory after the
        step."""
    def sample_start(self, rng: np.random.Generator) -> np.ndarray:
        """One start draw: uniform within :attr:`start_low_high`, one ``rng.random()`` per value, in order."""
    def start_from_options(self, options: dict, rng: np.random.Generator) -> np.ndarray:
        """Start values from an environment's ``reset(options=...)``: the keys given, the rest drawn."""
    def replace(self, **changes) -> PlantTask:
        """This task with ``changes`` to its fields, validated as any task (the one way to change a task)."""
    def to_dict(self) -> dict:
        """Every field as plain data with ``"plant"``, lossless: a result store's key."""
    @classmethod
    def from_dict(cls, data: dict) -> PlantTask:
        """The task of :meth:`to_dict`'s data, validated; a refusal names the field. The truck's
        :meth:`somrl.tasks.truck.Task.from_dict` reads any plant's by its ``"plant"`` (:func:`plant_class`)."""
    def summary(self) -> dict:
        """Plain data for ``somrl tasks``: the task's fields in its units, and where it comes from."""


PLANTS: dict[str, type] = {}
"""The registered plants by name (:func:`register_plant`): the truck's ``"truck"`` and the others'."""

NAMED_TASKS: dict[str, Any] = {}
"""The named tasks of the plants other than the thesis's truck (:func:`register_plant` adds each plant's
``named_tasks()``): what :data:`somrl.tasks.catalogue.PLANT_TASKS` lists and ``get_task`` finds."""

PLUGIN_PACKAGE = "somrl.tasks.plants"
"""The package whose every module is a plant of its own (one file each): imported when a plant or a task
is looked up that is not registered yet (:func:`discover_plants`)."""
ENTRY_POINT_GROUP = "somrl.plants"
"""The entry-point group through which another installed package adds its plants (each entry a module)."""

_discovered = False


def register_plant(cls: type) -> type:
    """Class decorator: register a plant's task class under its ``plant`` name, the key a stored task
    carries (:meth:`somrl.tasks.truck.Task.from_dict` reads it), and its named tasks (``cls.named_tasks()``,
    by default none: the truck's are the thesis's catalogue) for the catalogue and ``get_task``. A plant
    name or a task name taken by another class is refused. This is the one registration a plant needs:
    its tasks then run in every learner, peer, runner, store and environment (the generic environment
    ``somrl/Task-v0`` for a plant without one of its own)."""
    name = cls.plant
    if PLANTS.get(name, cls) is not cls:
        raise ValueError(f"plant: {name!r} is registered already, by {PLANTS[name].__name__}")
    named = {t.name: t for t in cls.named_tasks()} if "named_tasks" in vars(cls) else {}  # its own, not inherited
    for task_name in named:
        other = NAMED_TASKS.get(task_name)
        if other is not None and type(other) is not cls:
            raise ValueError(f"task: {task_name!r} is a task of {type(other).__name__} already")
    PLANTS[name] = cls
    NAMED_TASKS.update(named)
    return cls


def discover_plants() -> None:
    """Import every plant module of :data:`PLUGIN_PACKAGE` and of the :data:`ENTRY_POINT_GROUP` entry points
    (once): their :func:`register_plant` decorators register them. A plug-in loads numba (its compiled
    episode is in its one file), so this runs only when a lookup needs it."""
    global _discovered
    if _discovered:
        return
    _discovered = True
    from importlib.metadata import entry_points

    package = importlib.import_module(PLUGIN_PACKAGE)
    for info in pkgutil.iter_modules(package.__path__):
        importlib.import_module(f"{PLUGIN_PACKAGE}.{info.name}")
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        entry.load()


def plant_class(name: str) -> type:
    """The task class of a registered plant name (the plug-ins are looked for first, :func:`discover_plants`)."""
    if name not in PLANTS:
        discover_plants()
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


class PlantTaskBase:
    """A base for a plant's task, a frozen dataclass whose fields are the plant's constants and ranges: the
    members of :class:`PlantTask` that a plant need not write itself (Gymnasium's Acrobot-v1 and
    MountainCar-v0, :mod:`somrl.tasks.plants`, are one file each on it).

    A plant on it gives, besides its fields (``name``, ``section``, ``trials``, ``case`` among them):
    ``plant``, ``input_names`` (and ``input_units``), ``start_names`` (one per start value), ``state_size``,
    ``input_bounds``, ``start_low_high``, ``kernel_params(run_cap=True)`` (its compiled record, whose class
    carries its episode: :func:`somrl.tasks.episode.plant_kernels`), ``action_value(action, mem)`` and
    ``action_key`` (what an action did, for the environment's ``info``), and ``named_tasks()`` (its catalogue entries). What this base gives: the
    environment ``somrl/Task-v0``, the headline (trials to 80 %), no noise and no boxes of its own, the
    observation bounds (the input bounds), uniform start draws and their options, ``replace``,
    ``to_dict``/``from_dict`` (the store's key) and ``summary``, and a small episode memory."""

    env_id: ClassVar[str] = "somrl/Task-v0"
    headline: ClassVar[str] = "to-80"
    measure: ClassVar[str] = "return"
    default_version: ClassVar[int] = 2
    default_units: ClassVar[int] = 3
    learner_set: ClassVar[dict] = {}
    box_table: ClassVar[None] = None
    action_key: ClassVar[str] = "action"
    action_words: ClassVar[tuple[str, str]] = ("action 0", "action 1")
    input_units: ClassVar[tuple[str, ...]] = ()
    success_words: ClassVar[tuple[str, str]] = ("it succeeds", "")
    measure_text: ClassVar[str] = "its return (the sum of the rewards)"
    episode_memory_size: ClassVar[int] = 20

    @property
    def display_units(self) -> tuple[tuple[float, str], ...]:
        """How the output shows each input: as it is, in ``input_units``."""
        units = tuple(self.input_units) or ("",) * self.n_inputs
        return tuple((1.0, u) for u in units)

    @property
    def success_text(self) -> str:
        """What a success is, as a clause ("a trial succeeds when ...")."""
        return self.success_words[0]

    @property
    def noise(self):
        from somrl.tasks.noise import NO_NOISE

        return NO_NOISE

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def observation_bounds(self):
        return self.input_bounds

    def episode_memory(self):
        import numpy as np

        return np.zeros(self.episode_memory_size)

    def sample_start(self, rng):
        """One uniform draw per start value (:func:`somrl.tasks.episode.sample_start`)."""
        import numpy as np

        from somrl.tasks.episode import sample_start

        lo, hi = self.start_low_high
        out = np.empty(lo.shape[0])
        sample_start(rng, lo, hi, out)
        return out

    def start_from_options(self, options: dict, rng):
        """Start values from ``options`` (keys: ``start_names``, in the kernel's units); the others drawn."""
        unknown = set(options) - set(self.start_names)
        if unknown:
            raise ValueError(f"options: unknown key(s) {sorted(unknown)}; allowed: {', '.join(self.start_names)}")
        values = self.sample_start(rng)
        for k, key in enumerate(self.start_names):
            if key in options:
                values[k] = check_number(key, options[key], "a finite number")
        return values

    def replace(self, **changes):
        """This task with ``changes`` to its fields (validated again); lists are read as tuples."""
        check_changes(self, changes)
        return dataclasses.replace(self, **{k: as_field_value(v) for k, v in changes.items()})

    def to_dict(self) -> dict:
        """Every field as plain data, with the plant's name (the result store's key)."""
        d = {"plant": self.plant}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            d[f.name] = list(v) if isinstance(v, tuple) else v
        return d

    @classmethod
    def from_dict(cls, data: dict):
        """The task of :meth:`to_dict` (validated as any task)."""
        if not isinstance(data, dict):
            raise ValueError(f"task: must be a mapping of {cls.__name__} fields, got {type(data).__name__}")
        data = dict(data)
        plant = data.pop("plant", cls.plant)
        if plant != cls.plant:
            raise ValueError(f"plant: must be {cls.plant!r} for a {cls.__name__}, got {plant!r}")
        return cls(**{k: as_field_value(v) for k, v in check_fields(cls, data, "task").items()})

    def summary(self) -> dict:
        """Plain-data description: the plant, its inputs, and its fields."""
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                  if f.name not in ("name", "section", "description")}
        return {"name": self.name, "plant": self.plant, "case": getattr(self, "case", 0), "section": self.section,
                "inputs": list(self.input_names), "fields": {k: list(v) if isinstance(v, tuple) else v
                                                            for k, v in fields.items()},
                "trials_per_run": self.trials}
