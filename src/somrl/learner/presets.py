"""The calibrated parameter sets and the one path from a request to a configuration, :func:`configure`:
the defaults of :class:`somrl.learner.config.LearnerConfig`, then the task's own set
(``task.learner_set``: :data:`somrl.tasks.truck.TWO_TRAILER_SET`, :data:`somrl.tasks.cart_pole.POLE_SET`),
then a build's (:data:`BUILDS`: :data:`ROBOT_SET`), then the fields given; and for other plants the
rescaling of the step- and trial-valued defaults (:func:`plant_scale`). A user's own Gymnasium
environment gets its defaults from the environment itself (:mod:`somrl.learner.env_defaults`)."""

from __future__ import annotations

from somrl.fields import check_integer
from somrl.learner.config import LearnerConfig

__all__ = ["ROBOT_SET", "BUILDS", "configure", "plant_scale", "TRUCK_TRIAL_STEPS", "TRUCK_TRIALS"]


ROBOT_SET: dict = {"arithmetic": "integer", "word_size": 16, "log_every": 5, "log_length": 200}
"""The robot build's settings (§6.2, §6.3.3): integers in 16-bit words, and a state log of every
fifth state, one-fifth as long as in simulation (200 states)."""

BUILDS: dict[str, dict] = {"simulation": {}, "robot": ROBOT_SET}
"""What a build sets on top of a task's calibrated configuration (:func:`configure`):
``"simulation"`` nothing; ``"robot"`` :data:`ROBOT_SET`, the Handyboard build of §5.2."""


def configure(task=None, version: int | None = None, units: int | None = None, *, build: str = "simulation",
              **fields) -> LearnerConfig:
    """The configuration for a request: the one way the library, the CLI, the grid, the comparison,
    the robot commands and the benchmarks turn a request into a :class:`LearnerConfig`.

    >>> configure("two-trailers", version=6, units=6).arithmetic
    'integer'
    >>> configure("small-angles", version=2, units=8, half_life=40).half_life
    40

    Parameters
    ----------
    task:
        A task name (``somrl tasks``) or a :class:`somrl.tasks.Task`, or ``None`` for a plant that
        is not one of the thesis's tasks (the defaults, calibrated to the truck: see
        :class:`LearnerConfig`); a task of another plant (``"cart-pole"``) gets those defaults too.
    version, units:
        Table 5.1's version (1-6) and the units per input dimension (eta >= 2); ``None``: the task's
        (``task.default_version``, ``task.default_units``: 6 and 6 on the truck, 2 and 3 on a
        cart-pole), 6 and 6 without a task.
    build:
        ``"simulation"`` (default) or ``"robot"``: the Handyboard build (:data:`ROBOT_SET`).
    **fields:
        Any other :class:`LearnerConfig` field, on top of everything else.

    The fields are layered, later ones winning: the :class:`LearnerConfig` defaults (calibrated on
    the one-trailer tasks), then the task's own set (``task.learner_set``: none on the one-trailer
    tasks; :data:`somrl.tasks.truck.TWO_TRAILER_SET` on a rig with two trailers; the pole's response rule on a cart-pole,
    :data:`somrl.tasks.cart_pole.POLE_SET`), then the build's fields (:data:`BUILDS`), then ``fields``.
    """
    if build not in BUILDS:
        raise ValueError(f"build: must be one of {', '.join(repr(b) for b in BUILDS)}, got {build!r}")
    if isinstance(task, str):
        from somrl.tasks import get_task

        task = get_task(task)
    return LearnerConfig.for_task(task, version, units, **(BUILDS[build] | fields))


TRUCK_TRIAL_STEPS = 330
"""The trial length the step-valued defaults are calibrated at: the mean trial of version 6 at 6
units on ``small-angles`` with the defaults (329 steps over 10 runs of 500 trials, seed 0)."""
TRUCK_TRIALS = 500
"""The run length the trial-valued defaults are calibrated at (§5.1: 500 trials per run)."""


def plant_scale(trial_steps: int, trials: int) -> dict:
    """A starting point for a plant that is not one of the thesis's tasks: the defaults that are
    counted in steps or in trials, scaled from the truck's (:data:`TRUCK_TRIAL_STEPS`,
    :data:`TRUCK_TRIALS`) to a plant whose trials last about ``trial_steps`` steps, in runs of
    ``trials`` trials. Not tuned: a first point to search from.

    * in steps: the half-life L (212 on the truck, about two thirds of a trial) and the state log
      ``log_length`` (1000, about three trials);
    * in trials: the end of the SOM width schedule W(T) (``som_width_trials``, 163 of 500) and of
      cooperation (``coop_trials``, 250 of 500, §4.3.1);
    * unchanged: the ratios of saturation and initial weights to the base eligibility, W(1), and
      sigma's and beta's schedules (eq 4.4, 4.11: the thesis's own, in tens of trials).

    >>> plant_scale(trial_steps=660, trials=1000)["half_life"]
    424
    >>> configure(None, 6, 6, **plant_scale(100, 200)).coop_trials
    100
    """
    check_integer("trial_steps", trial_steps, "an integer >= 1 (steps)", lo=1, plain=True)
    check_integer("trials", trials, "an integer >= 1", lo=1, plain=True)
    d = LearnerConfig()
    steps, runs = trial_steps / TRUCK_TRIAL_STEPS, trials / TRUCK_TRIALS
    return {"half_life": max(1, round(d.half_life * steps)), "log_length": max(1, round(d.log_length * steps)),
            "som_width_trials": max(1, round(d.som_width_trials * runs)),
            "coop_trials": max(0, round(d.coop_trials * runs))}
