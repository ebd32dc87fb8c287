"""The search space of a calibration study: the parameters and readings the thesis leaves open.

One study searches them *jointly* (never one at a time around a point tuned for another reading):
the numbers the thesis never states, the arithmetic (§4: integers) and every open reading of the
rules and of the task. ``suggest`` maps an Optuna trial to a learner configuration and task
changes; the same function rebuilds a point from stored parameters (``point_from_params``).

Every parameter is suggested on every trial, even where it is inert (``input_resolution`` in a
float system, ``schedule`` in an integer one), so that every trial has the same parameters and
the importances are computed over all of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from somrl.learner.config import (
    ARITHMETICS,
    FIRE_ONS,
    OVERFLOWS,
    SCHEDULES,
    SIGN_ZERO,
    SOM_INITS,
    SOM_UPDATES,
    WIDTH_SHAPES,
    WORD_SIZES,
)

__all__ = ["SPACE_VERSION", "SCOPES", "Point", "suggest", "point_from_params", "BASELINES"]

SPACE_VERSION = "somrl-space-4"
"""Name of this search space. A study made with another is refused, never mixed; change it
whenever a parameter, a range or a mapping below changes."""

SCOPES = {"one-trailer": (1, 2), "two-trailers": (3,)}
"""Which cases one parameter set serves: one set for the single-trailer cases, at most one more for
two trailers (the thesis gives sigma "for backing a truck with a single trailer", §4.1.3)."""

WIDTHS = ("0", "2", "4", "6", "8", "whole")

TASK_READINGS: dict[str, dict[str, dict]] = {
    "one-trailer": {
        "radius-3": {"target_radius": 3.0},
        "radius-2.25": {"target_radius": 2.25},
    },
    "two-trailers": {
        "hitch-45": {"hitch_limit": 45.0},
        "partition-45": {"partition_hitch": 45.0},
        "partition-45-goal-45": {"partition_hitch": 45.0, "partition_goal": 45.0},
    },
}
"""The task readings a study may draw (``task_reading``), by name: the combinations of
:data:`somrl.tasks.READINGS` under which no thesis cell of versions 1-2 lies above our ceiling on
the cells that decide it (benchmarks/ceiling_readings.py; docs/reproduction.md). Readings that
fail that test are not searched: no learner parameter can make up for them."""


@dataclass(frozen=True)
class Point:
    """One point of the space: LearnerConfig fields (all but version and units) and Task fields."""

    config: dict = field(default_factory=dict)
    task: dict = field(default_factory=dict)
    two_trailer_start_angle: float | None = None


def suggest(trial, scope: str = "one-trailer") -> Point:
    """Draw (or, for a ``FixedTrial``, read) one point. Ranges and their reasons:

    * ``arithmetic`` float | integer (§4: the thesis computes in integers).
    * ``input_resolution`` 0.5-64 units per degree, log (integer systems; the robot's 8-bit A/D
      over 180 deg gives 1.42; at 64 the integer maps move almost as float ones do).
    * ``word_size`` 16 | 32 and ``overflow`` saturate | wrap (integer systems: what a rewarded
      output weight does at the end of its word).
    * ``base_eligibility`` 1-1024, log (integer systems: the resolution of the eligibility; floats
      take base 1, as only the ratios below matter there).
    * ``saturation_ratio`` 1-64 x base and ``output_init_ratio`` 0.001-100 x base, log (initial
      weights far above the eligibility make individual learning slow to overturn them).
    * ``half_life`` L 5-1000 steps, log (the text's example is 6, §6.3.3; trials last up to 1000).
    * ``fire_on`` every-step | entry; ``sign_zero`` negative | zero | positive; ``schedule`` staircase | smooth
      (float systems; integer ones are the staircase).
    * ``som_init`` random | grid; ``som_width_start`` W(1) in 0, 2, 4, 6, 8 or the whole map
      (odd widths give the same radius floor(W/2) as the even one below); ``som_width_trials``
      2-500, log; ``som_width_shape`` linear | exponential; ``som_update`` (integer eq 4.6 forms).
    * ``success_test`` bumper | point (the task's reading of "the rear of the trailer reaches the
      goal"); ``task_reading``, one of :data:`TASK_READINGS` (the readings that pass the ceiling
      test); two trailers also ``two_trailer_start_angle`` 5 | 6 deg (captions | text),
      ``failure_hitches`` all | 1 (whether hitch 2 fails the trial) and ``rig_update``
      simultaneous | sequential (the A.2 update order).
    """
    if scope not in SCOPES:
        raise ValueError(f"scope: must be one of {', '.join(SCOPES)}, got {scope!r}")
    arithmetic = trial.suggest_categorical("arithmetic", list(ARITHMETICS))
    resolution = trial.suggest_float("input_resolution", 0.5, 64.0, log=True)
    word_size = trial.suggest_categorical("word_size", list(WORD_SIZES))
    overflow = trial.suggest_categorical("overflow", list(OVERFLOWS))
    base = trial.suggest_int("base_eligibility", 1, 1024, log=True)
    sat_ratio = trial.suggest_float("saturation_ratio", 1.0, 64.0, log=True)
    init_ratio = trial.suggest_float("output_init_ratio", 1e-3, 100.0, log=True)
    half_life = trial.suggest_int("half_life", 5, 1000, log=True)
    fire_on = trial.suggest_categorical("fire_on", list(FIRE_ONS))
    sign_zero = trial.suggest_categorical("sign_zero", list(SIGN_ZERO))
    schedule = trial.suggest_categorical("schedule", list(SCHEDULES))
    som_init = trial.suggest_categorical("som_init", list(SOM_INITS))
    width = trial.suggest_categorical("som_width_start", list(WIDTHS))
    width_trials = trial.suggest_int("som_width_trials", 2, 500, log=True)
    shape = trial.suggest_categorical("som_width_shape", list(WIDTH_SHAPES))
    som_update = trial.suggest_categorical("som_update", list(SOM_UPDATES))
    success_test = trial.suggest_categorical("success_test", ["bumper", "point"])
    reading = trial.suggest_categorical("task_reading", list(TASK_READINGS[scope]))
    start_angle = None
    task = {"success_test": success_test} | TASK_READINGS[scope][reading]
    if scope == "two-trailers":
        start_angle = float(trial.suggest_categorical("two_trailer_start_angle", [5, 6]))
        if trial.suggest_categorical("failure_hitches", ["all", "1"]) == "1":
            task["failure_hitches"] = 1
        task["rig_update"] = trial.suggest_categorical("rig_update", ["simultaneous", "sequential"])
    config = {
        "arithmetic": arithmetic,
        "half_life": half_life,
        "fire_on": fire_on,
        "sign_zero": sign_zero,
        "som_init": som_init,
        "som_width_start": None if width == "whole" else float(width),
        "som_width_trials": width_trials,
        "som_width_shape": shape,
    }
    if arithmetic == "integer":
        word_hi = (1 << (word_size - 1)) - 1
        config |= {
            "input_resolution": resolution,
            "word_size": word_size,
            "overflow": overflow,
            "base_eligibility": base,
            "saturation": min(word_hi, max(base, round(base * sat_ratio))),
            "output_init": min(word_hi, max(1, round(base * init_ratio))),
            "som_update": som_update,
            "schedule": "staircase",
        }
    else:
        config |= {
            "base_eligibility": 1.0,
            "saturation": float(sat_ratio),
            "output_init": float(init_ratio),
            "schedule": schedule,
        }
    return Point(config=config, task=task, two_trailer_start_angle=start_angle)


def point_from_params(params: dict, scope: str = "one-trailer") -> Point:
    """The point of stored trial parameters (the same mapping as ``suggest``)."""
    import optuna

    return suggest(optuna.trial.FixedTrial(params), scope)


def _baseline(**changes) -> dict:
    base = {
        "arithmetic": "float", "input_resolution": 1.4, "word_size": 32, "overflow": "saturate",
        "base_eligibility": 16, "saturation_ratio": 4.0, "output_init_ratio": 0.1, "half_life": 250,
        "fire_on": "every-step", "sign_zero": "negative", "schedule": "staircase", "som_init": "random",
        "som_width_start": "4", "som_width_trials": 50, "som_width_shape": "linear", "som_update": "joint",
        "success_test": "bumper", "task_reading": next(iter(TASK_READINGS["one-trailer"])),
    }
    return base | changes


_MECHANISMS = [
    # initial weights far above the eligibility: slow individual, fast cooperative learning
    _baseline(output_init_ratio=20.0),
    # 16-bit words that wrap: the units visited on every trial overturn their own action
    _baseline(arithmetic="integer", word_size=16, overflow="wrap", base_eligibility=512, saturation_ratio=4.0,
              output_init_ratio=0.125),
    _baseline(arithmetic="integer", word_size=16, overflow="wrap", base_eligibility=256, saturation_ratio=2.0,
              output_init_ratio=16.0),
    # coarse integer inputs and the literal sign(0) = 0
    _baseline(arithmetic="integer", base_eligibility=4, output_init_ratio=0.25, sign_zero="zero"),
]
# the defaults a study of this space starts from, as parameters of the space: the one-trailer point
# and the two-trailer set (LearnerConfig's defaults and somrl.tasks.truck.TWO_TRAILER_SET),
# and those of the calibration before them (search space somrl-space-3, on the tasks as first read)
_DEFAULTS = _baseline(saturation_ratio=16.058, output_init_ratio=0.375, half_life=212, som_width_start="6",
                      som_width_trials=163, sign_zero="positive", task_reading="radius-3")
_TWO_SET = _baseline(arithmetic="integer", input_resolution=1.5576805298848142, word_size=16, overflow="wrap",
                     base_eligibility=684, saturation_ratio=3405 / 684, output_init_ratio=4716 / 684, half_life=39,
                     som_width_start="4", som_width_trials=23)
_PREVIOUS = _baseline(saturation_ratio=9.225, output_init_ratio=0.176, half_life=271, som_width_start="6",
                      som_width_trials=49)
_PREVIOUS_TWO = _baseline(arithmetic="integer", input_resolution=3.6860272152435787, word_size=16,
                          base_eligibility=285, saturation_ratio=369 / 285, output_init_ratio=230 / 285, half_life=57,
                          fire_on="entry", som_width_start="4", som_width_trials=47)
_TWO = {"two_trailer_start_angle": 6, "failure_hitches": "all", "rig_update": "simultaneous",
        "task_reading": next(iter(TASK_READINGS["two-trailers"]))}
BASELINES = {
    "one-trailer": [_DEFAULTS, _PREVIOUS, _baseline(), _baseline(arithmetic="integer"), *_MECHANISMS],
    "two-trailers": [_TWO_SET | _TWO, _PREVIOUS_TWO | _TWO, _DEFAULTS | _TWO, _baseline(**_TWO),
                     _baseline(arithmetic="integer", **_TWO), *(p | _TWO for p in _MECHANISMS)],
}
"""Points every new study evaluates first: today's defaults (for two trailers, the two-trailer set
first), the defaults of the calibration before them, the float point before that calibration (the first
calibration's point with the staircase schedule), the same point in integers at 1.4 units per
degree (the robot's A/D), and one point for each mechanism that matched a signature of the
thesis in a quick test (docs/calibration.md). They seed the joint search; they are not tuned
per cell."""


def describe(point: Point) -> str:
    """A one-line summary of a point for reports."""
    c = point.config
    parts = [c["arithmetic"]]
    if c["arithmetic"] == "integer":
        parts.append(f"{c['input_resolution']:.3g} u/deg, int{c['word_size']} {c['overflow']}, "
                     f"{c['som_update']}, base {c['base_eligibility']}")
    parts.append(f"sat {c['saturation'] / c['base_eligibility']:.3g}x, init {c['output_init'] / c['base_eligibility']:.3g}x")
    parts.append(f"L {c['half_life']}")
    w1 = "whole map" if c["som_width_start"] is None else f"{c['som_width_start']:g}"
    parts.append(f"W(1) {w1} -> 0 at {c['som_width_trials']} ({c['som_width_shape']})")
    parts.append(f"{c['fire_on']}, sign(0) {c['sign_zero']}, {c.get('schedule', 'staircase')}, {c['som_init']} SOMs")
    parts.append(f"{point.task['success_test']} success")
    extra = {k: v for k, v in point.task.items() if k not in ("success_test", "failure_hitches", "rig_update")}
    if extra:
        parts.append(", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in extra.items()))
    if "failure_hitches" in point.task:
        parts.append("failure checks hitch 1 only")
    if point.task.get("rig_update") == "sequential":
        parts.append("sequential A.2")
    if point.two_trailer_start_angle is not None:
        parts.append(f"two-trailer start ±{point.two_trailer_start_angle:g}°")
    return "; ".join(parts)

