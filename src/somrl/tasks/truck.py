"""The truck-backing plant of thesis Appendix A and its task, :class:`Task` (the tasks of §5.1-5.2 are
in :mod:`somrl.tasks.catalogue`).

Each :class:`Task` fixes a rig (Appendix A), a start distribution, the learner's inputs
and their bounds, and the success and failure tests.

Readings of the text (where §5.1 and Appendix A are silent or disagree)
----------------------------------------------
* **Sign conventions** (not given in the thesis): hitch angle k is the angle of the body
  in front (the cab for k = 1) measured from trailer k, counterclockwise positive; the
  goal angle is the direction of the ray from the rear of the last trailer to the goal,
  measured from that trailer's spine pointing backwards, counterclockwise positive. All
  angles are in (-180 deg, 180 deg]. Inputs are ordered ``[hitch_1, ..., hitch_n, goal]``.
* **Success** ("the rear of the trailer reaches the goal", §4.1; the robot succeeds when
  "the trailer's bumper touches the light bulb", §B.1): with ``success_test="bumper"``
  (default) the goal is a disc of the target radius (1.5 in) and the trailer's rear
  bumper a segment as wide as the trailer (4.4 in) across the end of its spine; success
  is the bumper touching the disc, i.e. the distance from the goal to the bumper segment
  is at most the target radius. ``success_test="point"`` ignores the width: the rear
  centre point within the target radius. The rear moves at most r = 0.25 in per step,
  less than the radius, so no step can jump over the goal.
  ``success_along="path"`` tests the whole step, not only its end: the region the bumper (or
  the rear point) swept between two steps must touch the disc. With r = 0.25 in per step and a
  1.5 in radius the two differ by at most 0.005 in of lateral reach.
* **Goal-angle point** (``goal_reference``): the goal angle is seen from the rear of the last
  trailer (default; the robot's light tracker sits on the back of the trailer, Appendix B), or
  from the middle of its spine, or from its hitch. The start geometry places the rear as
  before; the start draw is the rear's goal angle.
* **Fixed-partition ranges** (``partition_hitch``, ``partition_goal``): the thesis says only
  that each input is "partitioned uniformly in each dimension" (§4.1.1). By default the
  ranges are the failure bounds (±90 deg; ±180 deg for a wrapping goal angle, which §4.3.2
  pins: "the goal angle partitions are now twice as far apart" in case 2). The hitch range is
  not pinned, nor are the two-trailer ranges (§5.1.3). An input beyond a narrower range falls
  in the outermost region.
* **Order of tests**: after each step success is tested first, then failure.
* **Failure**: a magnitude *exceeding* the limit, so exactly 90 deg is not yet a failure.
  For ``two-trailers`` we read §5.1.3 as "either hitch angle or the goal angle exceeds
  90 deg". For ``large-angles`` the step limit (§5.1.2, "a trial length in excess of 1000
  time steps") means a trial may take at most 1000 steps; if step 1000 does not reach the
  goal, the trial fails there.
* **Two-trailer start angles**: ±6 deg in the §5.1.3 text (the default), ±5 deg in the
  figure captions: :func:`two_trailers` takes the range as a parameter.
* **Start pose**: the rear of the last trailer is placed at ``(distance, 0)`` with the goal
  at the origin; the learner sees only angles, so the absolute orientation is irrelevant.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar, Literal

import numpy as np

from somrl.fields import check_choice, check_fields, check_integer, check_number, check_range, is_number
from somrl.package import ENV_ID
from somrl.rig.rigs import Rig
from somrl.tasks.noise import NO_NOISE, Noise
from somrl.tasks.plant import as_field_value, check_changes, plant_class, register_plant

__all__ = ["Task", "TWO_TRAILER_SET", "GOAL_REFERENCES"]

GOAL_REFERENCES = ("rear", "middle", "hitch")

_NEW_FIELDS = {"start_from": "rear", "success_along": "step-end", "goal_reference": "rear",
               "partition_hitch": None, "partition_goal": None}
"""Task fields a result store's key leaves out at these values (:meth:`Task.to_dict`)."""


def _check_range(field_name: str, rng: tuple[float, float], lo: float, hi: float, unit: str) -> None:
    a, b = check_range(field_name, rng, f"a pair [low, high] of numbers ({unit})")
    if a < lo or b > hi:
        raise ValueError(f"{field_name}: must lie within [{lo:g}, {hi:g}] {unit}, got [{a:g}, {b:g}]")


TWO_TRAILER_SET: dict = {
    "arithmetic": "integer", "input_resolution": 1.5576805298848142, "word_size": 16, "overflow": "wrap",
    "base_eligibility": 684, "saturation": 3405, "output_init": 4716, "half_life": 39, "sign_zero": "negative",
    "som_width_start": 4.0, "som_width_trials": 23, "som_update": "joint",
}
"""The two-trailer parameter set (**ours**): the fields in which the calibrated configuration for a
rig with two trailers differs from the defaults. The thesis gives sigma "for backing a truck with a
single trailer" (§4.1.3) and leaves the two-trailer parameters open; the rules allow one more set.

A joint study of case 3 alone (Table 5.4, 54 cells, on the task's current readings: hitches failing
past 45 deg; docs/calibration.md) chose this point (trial 105 of somrl-space-4): the integer build
at 1.56 input units per degree in 16-bit words whose output weights wrap, as the thesis's C ints
would, base eligibility 684, saturation 3405 (4.98 x base), initial output weights within +-4716
(6.9 x base), L = 39, sign(0) = -1, W(1) = 4 falling linearly to 0 at trial 23, the joint form of
eq 4.6. Re-scored with 30 runs per cell on a disjoint seed it misses Table 5.4 by a MAD of 13.26 pp.
Fields given explicitly (``configure(task, **fields)``, ``--set``) override these."""


def _number(name: str, value, allowed: str) -> float:
    return check_number(name, value, allowed, lo=0, lo_open=True, plain=True)


def _checked(name: str, value, rng: tuple[float, float], unit: str) -> float:
    return check_number(name, value, f"a finite number in [{rng[0]:g}, {rng[1]:g}] {unit}", lo=rng[0], hi=rng[1])


@register_plant
@dataclass(frozen=True)
class Task:
    """One simulated task: rig, start distribution, inputs, success and failure.

    Attributes
    ----------
    name:
        Registry name, e.g. ``"small-angles"``.
    section:
        Where the thesis defines it.
    rig:
        The simulated rig (Appendix A.1 or A.2).
    distance_range:
        Start distance of the rear of the last trailer from the goal, inches (uniform).
    goal_angle_range:
        Start goal angle, degrees (uniform).
    hitch_angle_ranges:
        Start range of each hitch angle, degrees (uniform), one pair per trailer.
    hitch_limit:
        Failure when ``|hitch| > hitch_limit`` degrees (90 in every task).
    goal_limit:
        Failure when ``|goal| > goal_limit`` degrees; ``None``: no goal-angle failure and
        the goal angle wraps at ±180 deg (``large-angles``).
    max_steps:
        Failure when this many steps end without success; ``None``: no step limit.
    failure_hitches:
        How many hitch angles the failure test checks, from the cab back; ``None`` (default):
        all of them. ``1`` reads "the magnitude of either the hitch angle or the goal angle
        exceeds 90 deg" (§4.1) literally for two trailers: only hitch 1 (a reading to probe).
    target_radius:
        Radius of the goal, inches (1.5, Appendix A).
    success_test:
        ``"bumper"`` (the rear bumper, as wide as the trailer, touches the goal disc) or
        ``"point"`` (the rear centre point is inside the goal disc); see the module notes.
    noise:
        The robot's noise sources (:class:`somrl.tasks.noise.Noise`, §6.3.2): self-positioning,
        steering slop and delay, wheel slip, and the sensing noise of what the learner reads
        (:mod:`somrl.tasks.episode`). The failure and success tests use the true state. Default:
        none, exact sensing and motion, as in the thesis's simulations.
    success_along:
        ``"step-end"`` (default): the success test at each step's end; ``"path"``: anywhere along
        the step (the swept bumper or rear point; see the module notes).
    goal_reference:
        The point of the last trailer's spine the goal angle is seen from: ``"rear"`` (default),
        ``"middle"`` or ``"hitch"`` (see the module notes).
    partition_hitch, partition_goal:
        Half-ranges (degrees) the fixed partition spreads its regions over, for every hitch
        angle and for the goal angle; ``None`` (default): the failure bounds (``hitch_limit``;
        ``goal_limit``, or 180 deg when the goal angle wraps). :attr:`input_bounds`.
    start_from:
        What the start distance measures: ``"rear"`` (default), the rear of the last trailer, as
        in §5.1; ``"cab-front"``, the front of the cab (its front axle), as on the robot (§5.2:
        "it is the front of the truck cab that starts at a predetermined distance from the goal").
    trials:
        Trials per run in the thesis's experiments (500 for §5.1.1-5.1.2, 1000 for §5.1.3).
    case:
        Case number in Tables 5.2-5.4 (1, 2, 3; 0, the default, for a task outside them): the thesis
        tasks take theirs from :data:`somrl.thesis.CASE_TASKS` (:func:`somrl.thesis.case_of`).
    """

    plant: ClassVar[str] = "truck"
    """The plant's name (a truck's :meth:`to_dict` has no ``plant`` key; the other plants' have theirs)."""
    headline: ClassVar[str] = "to-80"
    """What the comparison and the tuning rank methods by on this task
    (:data:`somrl.report.comparison.HEADLINES`): the trials until the last-50-trial success first
    reaches 80 %."""
    measure: ClassVar[str] = "nearness"
    """The task's measure of a trial, what the relative critic compares (``LearnerConfig.critic``;
    :func:`somrl.tasks.episode.trial_measure`): minus the distance (inches) from the rear -- the
    success test's bumper or point -- to the goal when the trial ends, nearer being better (**ours**:
    the thesis's critic is the task's success alone)."""
    env_id: ClassVar[str] = ENV_ID
    """Its Gymnasium environment, ``somrl/TruckBacking-v0`` (:class:`somrl.env.TruckBackingEnv`)."""
    box_table: ClassVar[None] = None
    """A truck task has no boxes of its own (the peers' ``boxes="task"`` is the cart-pole's)."""
    default_version: ClassVar[int] = 6
    """The version a request that names none gets (``somrl train``, :func:`somrl.configure`)."""
    default_units: ClassVar[int] = 6
    """The units per input a request that names none gets."""

    name: str
    section: str
    rig: Rig
    distance_range: tuple[float, float]
    goal_angle_range: tuple[float, float]
    hitch_angle_ranges: tuple[tuple[float, float], ...]
    hitch_limit: float = 90.0
    goal_limit: float | None = 90.0
    max_steps: int | None = None
    failure_hitches: int | None = None
    target_radius: float = 1.5
    success_test: Literal["bumper", "point"] = "bumper"
    noise: Noise = NO_NOISE
    start_from: Literal["rear", "cab-front"] = "rear"
    success_along: Literal["step-end", "path"] = "step-end"
    goal_reference: Literal["rear", "middle", "hitch"] = "rear"
    partition_hitch: float | None = None
    partition_goal: float | None = None
    trials: int = 500
    case: int = 0
    description: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.rig, Rig):
            raise ValueError(f"rig: must be a somrl.rig.Rig (on the command line, a JSON mapping of its fields), "
                             f"got {self.rig!r}")
        n = self.rig.n_trailers
        if not isinstance(self.hitch_angle_ranges, (tuple, list)) or len(self.hitch_angle_ranges) != n:
            raise ValueError(f"hitch_angle_ranges: need one range per trailer ({n}), got {self.hitch_angle_ranges!r}")
        check_number("hitch_limit", self.hitch_limit, "in (0, 180] degrees", lo=0, lo_open=True, hi=180)
        check_number("goal_limit", self.goal_limit, "in (0, 180] degrees or None", lo=0, lo_open=True, hi=180,
                     none=True)
        check_integer("max_steps", self.max_steps, "an integer >= 1 or None", lo=1, none=True)
        check_integer("failure_hitches", self.failure_hitches, f"an integer 1-{n} or None (all)", lo=1, hi=n,
                      none=True)
        check_number("target_radius", self.target_radius, "a finite positive number of inches", lo=0, lo_open=True)
        check_choice("success_test", self.success_test, ("bumper", "point"), "'bumper' or 'point'")
        if not isinstance(self.noise, Noise):
            raise ValueError(f"noise: must be a somrl.tasks.Noise, got {type(self.noise).__name__}")
        check_choice("start_from", self.start_from, ("rear", "cab-front"), "'rear' or 'cab-front'")
        check_choice("success_along", self.success_along, ("step-end", "path"), "'step-end' or 'path'")
        check_choice("goal_reference", self.goal_reference, GOAL_REFERENCES,
                     f"one of {', '.join(GOAL_REFERENCES)}")
        for name in ("partition_hitch", "partition_goal"):
            check_number(name, getattr(self, name), "a number of degrees in (0, 180] or None (the failure bounds)",
                         lo=0, lo_open=True, hi=180, none=True)
        check_integer("trials", self.trials, "an integer >= 1", lo=1)
        check_choice("case", self.case, (0, 1, 2, 3), "0 (a task outside Tables 5.2-5.4), 1, 2 or 3")
        # the rear must start beyond the goal: for a cab-front start, by the whole rig's length
        reach = sum(self.rig.lengths) if self.start_from == "cab-front" else 0.0
        _check_range("distance_range", self.distance_range, reach + self.target_radius + self.rig.front_travel, math.inf,
                     "inches")
        g = 180.0 if self.goal_limit is None else self.goal_limit
        _check_range("goal_angle_range", self.goal_angle_range, -g, g, "degrees")
        for k, rng in enumerate(self.hitch_angle_ranges, start=1):
            _check_range(f"hitch_angle_ranges[{k}]", rng, -self.hitch_limit, self.hitch_limit, "degrees")

    # ------------------------------------------------------------------ derived
    @property
    def learner_set(self) -> dict:
        """The learner fields this task sets on top of the defaults (:func:`somrl.configure`): on a
        rig with two trailers :data:`TWO_TRAILER_SET`; none on one trailer, and never a critic, so that
        the thesis's tasks keep the thesis's critic, f from success and failure."""
        return TWO_TRAILER_SET if self.rig.n_trailers == 2 else {}

    @property
    def n_inputs(self) -> int:
        """Input dimension d: one hitch angle per trailer plus the goal angle."""
        return self.rig.n_trailers + 1

    @property
    def state_size(self) -> int:
        """The plant's state ``[x, y, theta_c, theta_1, ..., theta_n]`` (:attr:`somrl.rig.Rig.state_size`)."""
        return self.rig.state_size

    @property
    def input_names(self) -> tuple[str, ...]:
        n = self.rig.n_trailers
        hitches = ("hitch",) if n == 1 else tuple(f"hitch_{k}" for k in range(1, n + 1))
        return hitches + ("goal",)

    @property
    def input_bounds(self) -> np.ndarray:
        """Bounds of each input for fixed partitioning, radians, shape ``(d, 2)``.

        ``partition_hitch`` and ``partition_goal`` where given; else the failure bounds (±90 deg),
        and ±180 deg for a wrapping goal angle ("the goal angle partitions are now twice as far
        apart", §4.3.2).
        """
        h = math.radians(self.hitch_limit if self.partition_hitch is None else self.partition_hitch)
        g = math.pi if self.goal_limit is None else math.radians(self.goal_limit)
        if self.partition_goal is not None:
            g = math.radians(self.partition_goal)
        rows = [(-h, h)] * self.rig.n_trailers + [(-g, g)]
        return np.array(rows, dtype=np.float64)

    @property
    def observation_bounds(self) -> np.ndarray:
        """The range the inputs can take before the trial fails, radians, shape ``(d, 2)``: the
        failure bounds (±180 deg for a wrapping goal angle). The environment's observation space;
        :attr:`input_bounds` differs from it only under the ``partition_*`` readings."""
        h = math.radians(self.hitch_limit)
        g = math.pi if self.goal_limit is None else math.radians(self.goal_limit)
        return np.array([(-h, h)] * self.rig.n_trailers + [(-g, g)], dtype=np.float64)

    @property
    def half_width(self) -> float:
        """Half the bumper width used by the success test, inches."""
        return self.rig.width / 2.0 if self.success_test == "bumper" else 0.0

    @property
    def goal_offset(self) -> float:
        """Inches from the rear along the last trailer's spine to the goal angle's point."""
        return {"rear": 0.0, "middle": 0.5, "hitch": 1.0}[self.goal_reference] * self.rig.lengths[-1]

    @property
    def hitch_limit_rad(self) -> float:
        return math.radians(self.hitch_limit)

    @property
    def goal_limit_rad(self) -> float:
        return math.inf if self.goal_limit is None else math.radians(self.goal_limit)

    @property
    def hitches_checked(self) -> int:
        """The number of hitch angles the failure test checks (from the cab back)."""
        return self.rig.n_trailers if self.failure_hitches is None else self.failure_hitches

    @property
    def max_steps_int(self) -> int:
        """``max_steps`` as the compiled kernels take it (0 = no limit)."""
        return 0 if self.max_steps is None else self.max_steps

    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper ends of the start draws ``[distance, goal, hitch_1..n]`` (inches, radians)."""
        rows = [self.distance_range, tuple(map(math.radians, self.goal_angle_range))]
        rows += [tuple(map(math.radians, r)) for r in self.hitch_angle_ranges]
        arr = np.array(rows, dtype=np.float64)
        return arr[:, 0].copy(), arr[:, 1].copy()

    @classmethod
    def named_tasks(cls) -> tuple:
        """None here: the truck's named tasks are the thesis's, :data:`somrl.tasks.catalogue.TASKS`."""
        return ()

    def kernel_params(self, run_cap: bool = True):
        """The task as the compiled episode takes it (:class:`somrl.tasks.episode.Plant`: the truck's record,
        :class:`somrl.tasks.truck_episode.TruckParams`, the rig's lengths and the start ranges). The truck has
        no run cap (``run_cap`` is the plant contract's)."""
        from somrl.tasks.episode import Plant
        from somrl.tasks.truck_episode import truck_params

        lo, hi = self.start_low_high
        return Plant(truck_params(self), self.rig.lengths_array, lo, hi)

    action_key: ClassVar[str] = "steering"
    """The environment's ``info`` key of what an action did (:meth:`action_value`)."""
    action_words: ClassVar[tuple[str, str]] = ("left", "right")
    """What the learner's actions 0 and 1 are, in a word each (the figures' legends)."""
    measure_text: ClassVar[str] = "its nearness to the goal (minus the rear's distance, in)"
    """The trial's measure (:func:`somrl.tasks.truck_episode.trial_measure`) as the output names it."""

    @property
    def display_units(self) -> tuple[tuple[float, str], ...]:
        """How the output shows each input: its factor from the inputs' radians and the unit, degrees."""
        return ((180.0 / math.pi, "deg"),) * self.n_inputs

    @property
    def success_text(self) -> str:
        """What a success is, as a clause ("a trial succeeds when ...")."""
        rear = "the rear bumper" if self.success_test == "bumper" else "the rear of the last trailer"
        return f"{rear} comes within {self.target_radius:g} in of the goal"

    def action_value(self, action: int, mem=None) -> float:
        """What ``action`` did (the environment's ``info["steering"]``): the steering angle u, radians (action 1
        hard right, -30 deg; action 0 hard left, +30 deg; §4.1.3); with motor noise, the steering mechanism's
        angle after the step, which lags the command (slop not included), from the episode's memory ``mem``."""
        if self.noise.motor and mem is not None:
            return float(mem[0])
        return (-1.0 if int(action) == 1 else 1.0) * self.rig.steer

    def episode_memory(self) -> np.ndarray:
        """The work array ``mem`` of an episode (:mod:`somrl.tasks.truck_episode`): the noise models' memory,
        NaN while nothing is read."""
        return np.full(self.rig.n_trailers + 1, np.nan)

    def sample_start(self, rng: np.random.Generator) -> np.ndarray:
        """Draw ``[distance, goal, hitch_1..n]`` (inches, radians) uniformly from the start ranges.

        One uniform draw per entry, in that order, even where a range is a single value.
        """
        from somrl.tasks.episode import sample_start

        lo, hi = self.start_low_high
        out = np.empty(lo.shape[0])
        sample_start(rng, lo, hi, out)
        return out

    START_OPTIONS = ("distance", "goal_angle", "hitch_angles")

    def start_from_options(self, options: dict, rng: np.random.Generator) -> np.ndarray:
        """Start values from an explicit ``options`` dict (inches and degrees), validated.

        Keys: ``distance`` (inches), ``goal_angle`` (degrees), ``hitch_angles`` (degrees; a
        sequence with one entry per trailer, or a number for one trailer). A missing key is
        drawn from the start distribution. Each value must be finite and lie in the task's
        start range (which the task's validation keeps inside the failure bounds).
        """
        unknown = set(options) - set(self.START_OPTIONS)
        if unknown:
            raise ValueError(
                f"options: unknown key(s) {sorted(unknown)}; allowed: {', '.join(self.START_OPTIONS)}"
            )
        values = self.sample_start(rng)
        if "distance" in options:
            values[0] = _checked("distance", options["distance"], self.distance_range, "inches")
        if "goal_angle" in options:
            values[1] = math.radians(_checked("goal_angle", options["goal_angle"], self.goal_angle_range, "degrees"))
        if "hitch_angles" in options:
            h = np.atleast_1d(np.asarray(options["hitch_angles"], dtype=object))
            n = self.rig.n_trailers
            if h.ndim != 1 or h.shape[0] != n:
                raise ValueError(f"hitch_angles: need {n} value(s) in degrees, got {options['hitch_angles']!r}")
            for k in range(n):
                rng_k = self.hitch_angle_ranges[k]
                values[2 + k] = math.radians(_checked(f"hitch_angles[{k + 1}]", h[k], rng_k, "degrees"))
        return values

    CHANGES: ClassVar[tuple[str, ...]] = ("start_angle", "rig_update")
    """The open readings :meth:`replace` takes that are not fields of their own (:data:`somrl.tasks.readings.READINGS`)."""

    def replace(self, **changes) -> Task:
        """This task with ``changes`` (validated as any task): the one way to change a task
        (:mod:`somrl.tasks.plant`; ``--task-set``, the ceiling's ``--reading``).

        A keyword is any field of the task or any open reading of the text (:data:`somrl.tasks.readings.READINGS`, e.g.
        ``task.replace(success_test="point", partition_hitch=65)``): ``start_angle`` sets every start
        angle of ``two-trailers`` to ±that many degrees, ``rig_update`` the rig's A.2 update order,
        ``failure_hitches="all"`` checks every hitch. Values may be JSON data: lists for tuples, a
        mapping of the rig's fields for ``rig`` (:meth:`somrl.rig.Rig.from_dict`), a mapping of noise
        sources for ``noise`` (the sources it changes, :meth:`somrl.tasks.noise.Noise.replace`).
        """
        check_changes(self, changes, self.CHANGES)
        if not changes:
            return self
        changes = {k: as_field_value(v) for k, v in changes.items()}
        task = self
        if "start_angle" in changes:
            a = _number("start_angle", changes.pop("start_angle"), "a number of degrees > 0")
            if self.name != "two-trailers":
                raise ValueError("start_angle: only the two-trailers task starts every angle in one range")
            task = dataclasses.replace(task, goal_angle_range=(-a, a), hitch_angle_ranges=((-a, a),) * self.rig.n_trailers)
        if "rig_update" in changes:
            task = dataclasses.replace(task, rig=dataclasses.replace(task.rig, update=changes.pop("rig_update")))
        if isinstance(changes.get("rig"), dict):  # a rig as JSON: its fields (somrl tasks --json)
            changes["rig"] = Rig.from_dict(changes["rig"])
        if isinstance(changes.get("noise"), dict):
            changes["noise"] = task.noise.replace(**changes["noise"])
        for name in ("target_radius", "hitch_limit", "partition_hitch", "partition_goal", "goal_limit"):
            if is_number(changes.get(name), plain=True):  # a whole number given for these is read as a float
                changes[name] = float(changes[name])  # (the rest, checked with the task, __post_init__)
        if "failure_hitches" in changes and changes["failure_hitches"] in ("all", None):
            changes["failure_hitches"] = None
        return dataclasses.replace(task, **changes) if changes else task

    def to_dict(self) -> dict:
        """Every field as plain data (JSON-ready, lossless): :meth:`from_dict` gives the task back.

        The dict is a result store's key (:class:`somrl.store.CellRequest`), so fields added after
        results were stored appear only when they differ from their defaults: ``start_from`` only
        for a cab-front start, and of the noise only its jitter, as ``sensor_noise`` (the name it
        had when it was the only source), unless another source is on.
        """
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        nz = d.pop("noise").to_dict()
        d["sensor_noise"] = nz.pop("jitter")
        if any(nz.values()):
            d["noise"] = nz
        for name, default in _NEW_FIELDS.items():  # fields added after results were stored: only when not their default
            if d[name] == default:
                del d[name]
        d["rig"] = self.rig.to_dict()
        d["distance_range"] = list(self.distance_range)
        d["goal_angle_range"] = list(self.goal_angle_range)
        d["hitch_angle_ranges"] = [list(r) for r in self.hitch_angle_ranges]
        return d

    @classmethod
    def from_dict(cls, data: dict):
        """The task of :meth:`to_dict` (validated as any task); a dict with another registered plant's
        ``"plant"`` (``"cart-pole"``: :class:`somrl.tasks.cart_pole.CartPoleTask`) gives that plant's
        task (a truck's dict has no ``plant`` key; :data:`somrl.tasks.plant.PLANTS`)."""
        if not isinstance(data, dict):
            raise ValueError(f"task: must be a mapping of Task fields, got {type(data).__name__}")
        data = dict(data)
        plant = data.pop("plant", cls.plant)
        if plant != cls.plant:
            return plant_class(plant).from_dict(data)
        jitter = data.pop("sensor_noise", None)
        noise = data.get("noise") or {}
        if not isinstance(noise, (dict, Noise)):
            raise ValueError(f"noise: must be a mapping of noise sources, got {type(noise).__name__}")
        noise = noise.to_dict() if isinstance(noise, Noise) else dict(noise)
        if jitter is not None:
            if noise.get("jitter", jitter) != jitter:
                raise ValueError(f"sensor_noise: {jitter!r} and noise.jitter {noise['jitter']!r} disagree "
                                 f"(sensor_noise is the jitter's stored name); give one")
            noise["jitter"] = jitter
        data["noise"] = Noise.from_dict(noise)
        d = check_fields(cls, data, "task")
        try:
            rig = dict(d["rig"])
            rig["lengths"] = tuple(float(x) for x in rig["lengths"])  # a stored rig's lengths, as floats
            d["rig"] = Rig.from_dict(rig)
            d["distance_range"] = tuple(d["distance_range"])
            d["goal_angle_range"] = tuple(d["goal_angle_range"])
            d["hitch_angle_ranges"] = tuple(tuple(r) for r in d["hitch_angle_ranges"])
        except (KeyError, TypeError) as e:
            raise ValueError(f"task: not a task description ({e})") from None
        return cls(**d)

    def summary(self) -> dict:
        """Plain-data description (degrees and inches), as printed by ``somrl tasks``."""
        return {
            "name": self.name,
            "case": self.case,
            "section": self.section,
            "rig": {"name": self.rig.name, "lengths_in": list(self.rig.lengths), "r_in": self.rig.r, **({"drive": "rear"} if self.rig.drive == "rear" else {}),
                    "steer_deg": math.degrees(self.rig.steer), "width_in": self.rig.width,
                    "update": self.rig.update},
            "inputs": list(self.input_names),
            "input_bounds_deg": [[math.degrees(a), math.degrees(b)] for a, b in self.input_bounds],
            "start": {
                "distance_in": list(self.distance_range),
                "goal_angle_deg": list(self.goal_angle_range),
                "hitch_angle_deg": [list(r) for r in self.hitch_angle_ranges],
            },
            "failure": {
                "hitch_limit_deg": self.hitch_limit,
                "hitches_checked": self.hitches_checked,
                "goal_limit_deg": self.goal_limit,
                "max_steps": self.max_steps,
            },
            "success": {"test": self.success_test, "target_radius_in": self.target_radius,
                        "bumper_width_in": 2 * self.half_width,
                        **({"along": "path"} if self.success_along == "path" else {})},
            "trials_per_run": self.trials,
        } | ({"noise": self.noise.active} if self.noise.active else {}) \
            | ({"start_from": self.start_from} if self.start_from != "rear" else {}) \
            | ({"goal_reference": self.goal_reference} if self.goal_reference != "rear" else {})
        # (exact tasks at the default readings add no key, so summaries stored before them still match)

