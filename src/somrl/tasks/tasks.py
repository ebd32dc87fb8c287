"""The three simulated truck-backing tasks of thesis §5.1.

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

from somrl.codes import MEASURE_CODES
from somrl.fields import check_choice, check_fields, check_integer, check_number, check_range
from somrl.rig.rigs import ONE_TRAILER, ROBOT_RIG, TWO_TRAILERS, Rig
from somrl.tasks.cart_pole import CartPoleTask, cart_pole
from somrl.tasks.cart_pole_v1 import CartPoleV1Task, cart_pole_v1
from somrl.tasks.noise import NO_NOISE, ROBOT_NOISE, Noise
from somrl.thesis import case_of

__all__ = ["Task", "TASKS", "PLANT_TASKS", "READINGS", "TASK_READINGS", "Reading", "get_task", "literal_task", "small_angles", "large_angles", "two_trailers", "robot"]

FOOT = 12.0  # inches

GOAL_REFERENCES = ("rear", "middle", "hitch")

_NEW_FIELDS = {"start_from": "rear", "success_along": "step-end", "goal_reference": "rear",
               "partition_hitch": None, "partition_goal": None}
"""Task fields a result store's key leaves out at these values (:meth:`Task.to_dict`)."""


def _check_range(field_name: str, rng: tuple[float, float], lo: float, hi: float, unit: str) -> None:
    a, b = check_range(field_name, rng, f"a pair [low, high] of numbers ({unit})")
    if a < lo or b > hi:
        raise ValueError(f"{field_name}: must lie within [{lo:g}, {hi:g}] {unit}, got [{a:g}, {b:g}]")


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
    learner_set: ClassVar[dict] = {}
    """The learner fields this task sets on top of the defaults (:func:`somrl.configure`): none, so
    that the thesis's tasks keep the thesis's critic, f from success and failure."""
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
    def n_inputs(self) -> int:
        """Input dimension d: one hitch angle per trailer plus the goal angle."""
        return self.rig.n_trailers + 1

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

    def kernel_params(self):
        """The task as the compiled episode takes it (:class:`somrl.tasks.episode.Plant`)."""
        from somrl.tasks.episode import STEP_CAP, Plant, PlantParams

        lo, hi = self.start_low_high
        rig, nz = self.rig, self.noise
        rad = math.radians
        params = PlantParams(
            float(rig.front_travel), float(rig.steer), math.sin(rig.steer), math.cos(rig.steer), rig.sequential,
            rig.drive == "rear",
            self.hitch_limit_rad, self.goal_limit_rad, self.max_steps_int, STEP_CAP, float(self.target_radius),
            float(self.half_width), self.hitches_checked, self.start_from == "cab-front", nz.sensing, nz.motor,
            rad(nz.jitter), rad(nz.nonlinearity), rad(nz.quantisation), rad(nz.steering_slop),
            2.0 * rig.steer / nz.steering_delay if nz.steering_delay else 0.0, nz.wheel_slip, rad(nz.positioning),
            nz.hitch_dropout, float(self.goal_offset), self.success_along == "path",
            measure=MEASURE_CODES[self.measure],
        )
        return Plant(params, rig.lengths_array, lo, hi)

    def sample_start(self, rng: np.random.Generator) -> np.ndarray:
        """Draw ``[distance, goal, hitch_1..n]`` (inches, radians) uniformly from the start ranges.

        One uniform draw per entry, in that order, even where a range is a single value.
        """
        from somrl.tasks.kernels import sample_start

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

    def replace(self, **changes) -> Task:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def with_readings(self, success_test: str | None = None, failure_hitches: int | None = None,
                      rig_update: str | None = None, start_angle: float | None = None) -> Task:
        """This task under other readings of the text (``None`` keeps a reading as it is): the
        success test, the hitches the failure test checks, the rig's A.2 update order, and for
        ``two-trailers`` the start range ±``start_angle`` of every angle (5 or 6 deg).
        :meth:`with_reading` takes every reading of :data:`READINGS`."""
        given = {"success_test": success_test, "failure_hitches": failure_hitches, "rig_update": rig_update,
                 "start_angle": start_angle}
        return self.with_reading(**{k: v for k, v in given.items() if v is not None})

    def with_reading(self, **readings) -> Task:
        """This task under other readings of the text: each keyword one of :data:`READINGS`
        (``task.with_reading(success_test="point", partition_hitch=65)``), validated as any task.
        ``start_angle`` sets every start angle of ``two-trailers`` to ±that many degrees;
        ``rig_update`` the rig's A.2 update order; the others are :class:`Task` fields."""
        unknown = sorted(set(readings) - set(READINGS))
        if unknown:
            raise ValueError(f"reading: unknown reading(s) {unknown}; allowed: {', '.join(READINGS)}")
        task = self
        readings = dict(readings)
        if "start_angle" in readings:
            a = _number("start_angle", readings.pop("start_angle"), "a number of degrees > 0")
            if self.name != "two-trailers":
                raise ValueError("start_angle: only the two-trailers task starts every angle in one range")
            task = task.replace(goal_angle_range=(-a, a), hitch_angle_ranges=((-a, a),) * self.rig.n_trailers)
        if "rig_update" in readings:
            task = task.replace(rig=dataclasses.replace(task.rig, update=readings.pop("rig_update")))
        for name in ("target_radius", "hitch_limit", "partition_hitch", "partition_goal", "goal_limit"):
            if readings.get(name) is not None:
                readings[name] = _number(name, readings[name], READINGS[name].allowed)
        if "failure_hitches" in readings and readings["failure_hitches"] in ("all", None):
            readings["failure_hitches"] = None
        return task.replace(**readings) if readings else task

    def with_noise(self, **changes) -> Task:
        """A copy with some noise magnitudes changed (:meth:`somrl.tasks.noise.Noise.replace`)."""
        return self.replace(noise=self.noise.replace(**changes))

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
    def from_dict(cls, data: dict) -> Task | CartPoleTask:
        """The task of :meth:`to_dict` (validated as any task); a dict with ``"plant": "cart-pole"``
        gives a :class:`somrl.tasks.cart_pole.CartPoleTask` (a truck's dict has no ``plant`` key)."""
        if not isinstance(data, dict):
            raise ValueError(f"task: must be a mapping of Task fields, got {type(data).__name__}")
        data = dict(data)
        plant = data.pop("plant", "truck")
        others = {cls.plant: cls for cls in (CartPoleTask, CartPoleV1Task)}
        if plant in others:
            return others[plant].from_dict(data)
        if plant != "truck":
            raise ValueError(f"plant: must be one of 'truck', {', '.join(map(repr, others))}, got {plant!r}")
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


def _number(name: str, value, allowed: str) -> float:
    return check_number(name, value, allowed, lo=0, lo_open=True, plain=True)


@dataclass(frozen=True)
class Reading:
    """One open reading of a task's text: what it reads, where, the values allowed and somrl's
    default (:data:`READINGS`)."""

    name: str
    allowed: str
    default: str
    reads: str
    source: str


READINGS: dict[str, Reading] = {r.name: r for r in (
    Reading("success_test", "'bumper' or 'point'", "bumper",
            "\"the rear of the trailer reaches the goal\": the rear bumper, as wide as the trailer (4.4 in), touching "
            "the goal disc, or the rear point inside it", "§4.1, App. A, §B.1 (the bumper touches the light bulb)"),
    Reading("success_along", "'step-end' or 'path'", "step-end",
            "whether the goal is tested at step ends only or along the path between them", "§4.1, App. A"),
    Reading("target_radius", "a number of inches > 0", "1.5", "the goal disc's radius", "App. A (target radius 1.5 in)"),
    Reading("goal_reference", "'rear', 'middle' or 'hitch'", "rear",
            "the point of the last trailer the goal angle is seen from",
            "§5 (goal angle); App. B (the light tracker on the back of the trailer)"),
    Reading("start_from", "'rear' or 'cab-front'", "rear", "where the start distance is measured from",
            "§5.1 (the rear), §5.2 (the front of the cab)"),
    Reading("partition_hitch", "a number of degrees in (0, 180] or null (the failure bound)", "the hitch limit",
            "the half-range the fixed partition spreads over each hitch angle",
            "§4.1.1 (\"partitioned uniformly\"; range not stated)"),
    Reading("partition_goal", "a number of degrees in (0, 180] or null (the failure bound)",
            "the goal limit, 180 when it wraps", "the half-range the fixed partition spreads over the goal angle",
            "§4.1.1; §4.3.2 (case 2's goal partitions \"twice as far apart\" as case 1's)"),
    Reading("hitch_limit", "a number of degrees in (0, 180]", "90", "the failure bound of every hitch angle",
            "§5.1.1-5.1.2 (90 deg); §5.1.3 states none"),
    Reading("goal_limit", "a number of degrees in (0, 180] or null (no goal failure, the angle wraps)",
            "90 (none in case 2)", "the failure bound of the goal angle", "§5.1.1-5.1.2; §5.1.3 states none"),
    Reading("failure_hitches", "1 up to the number of trailers, or 'all'", "all",
            "which hitch angles the failure test checks", "§4.1 (\"either the hitch angle or the goal angle\")"),
    Reading("start_angle", "5 or 6 (two-trailers)", "6", "the two-trailer start range of every angle, ±degrees",
            "§5.1.3 text (6) and figure captions (5)"),
    Reading("rig_update", "'simultaneous' or 'sequential'", "simultaneous", "the order a program applies A.2 in",
            "App. A.2"),
)}
"""The open readings of the tasks' text (:meth:`Task.with_reading`; ``--reading NAME=VALUE``)."""


def _checked(name: str, value, rng: tuple[float, float], unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: must be a number in [{rng[0]:g}, {rng[1]:g}] {unit}, got {value!r}") from None
    if not math.isfinite(v) or v < rng[0] or v > rng[1]:
        raise ValueError(f"{name}: must be a finite number in [{rng[0]:g}, {rng[1]:g}] {unit}, got {value!r}")
    return v


TASK_READINGS: dict[str, dict] = {
    "small-angles": {"target_radius": 3.0},
    "large-angles": {"target_radius": 3.0},
    "two-trailers": {"hitch_limit": 45.0, "start_angle": 5.0},
}
"""somrl's readings of the simulated tasks' open text (:data:`READINGS`), where they differ from
the values the text states or from the first reading of it; ``small_angles(readings={})`` (and
alike) gives the task without them. Chosen in two steps (docs/reproduction.md, docs/calibration.md):

1. **The ceiling test.** No fixed-partition learner can beat the best sign policy over its
   partition (:mod:`somrl.runner.ceiling`). With the goal disc of Appendix A's 1.5 in that policy
   succeeds 71 % of the time on small-angles at 4 units, below the thesis's version 2 (78.0 %); with
   the hitch angles of two trailers failing and partitioned at ±90 deg it succeeds 9 % at 5 units
   and 53 % at 7, below the thesis's 62 % and 65 %. A search over readings (benchmarks/
   ceiling_readings.py) kept those under which no thesis cell of versions 1-2 lies above the
   ceiling: on one trailer a goal disc of 2.25 or 3 in (the bumper as wide as the trailer); on two
   a hitch range of ±45 deg or less, as the failure bound or as the partition's range.
2. **The calibration** (``somrl calibrate``) searched the learner's open parameters jointly with
   those readings and chose the 3 in disc for cases 1-2 and, for case 3, hitch angles failing
   (and so partitioned) past ±45 deg and the figure captions' ±5 deg start angles (the text:
   ±6 deg). §5.1.3 states no failure bound for two trailers; §4.3.2
   sees one trailer jack-knife past 65 deg, and two 16 in trailers behind an 8 in cab fold sooner.
   Appendix A states the 1.5 in radius; the 3 in disc is a reading of "the rear of the trailer
   reaches the goal" that the thesis's own results require of our plant, not a stated value.

The robot task keeps the 1.5 in disc (the light bulb, §B.1) and its ±90 deg."""


def _thesis_task(task: Task, readings: dict | None) -> Task:
    return task.with_reading(**(TASK_READINGS[task.name] if readings is None else readings))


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

PLANT_TASKS: dict[str, CartPoleTask] = {t.name: t for t in (cart_pole(), cart_pole_v1())}
"""The tasks of other plants than the thesis's truck, by name (:func:`get_task` finds them too): the
cart-pole of Barto, Sutton & Anderson (1983), :mod:`somrl.tasks.cart_pole`, and Gymnasium's
CartPole-v1, :mod:`somrl.tasks.cart_pole_v1`. Apart from :data:`TASKS`,
which lists the thesis's tasks (``somrl tasks``, the grids, the figures)."""


def literal_task(name: str) -> Task:
    """A simulated task without :data:`TASK_READINGS` (the text's stated values and somrl's first
    readings): the base a calibration study applies its own task readings to."""
    makers = {"small-angles": small_angles, "large-angles": large_angles, "two-trailers": two_trailers}
    if name not in makers:
        raise ValueError(f"task: unknown simulated task {name!r}; allowed: {', '.join(makers)}")
    return makers[name](readings={})


def get_task(task: str | Task | CartPoleTask) -> Task | CartPoleTask:
    """Look a task up by name, in :data:`TASKS` and :data:`PLANT_TASKS` (or pass a :class:`Task` or a
    :class:`CartPoleTask` through)."""
    if isinstance(task, (Task, CartPoleTask)):
        return task
    try:
        return TASKS[task] if task in TASKS else PLANT_TASKS[task]
    except (KeyError, TypeError):
        raise ValueError(f"task: unknown task {task!r}; allowed: {', '.join([*TASKS, *PLANT_TASKS])}") from None
