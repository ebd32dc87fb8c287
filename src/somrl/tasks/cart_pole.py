"""The cart-pole of Barto, Sutton and Anderson (1983): a second plant on the truck's episode contract.

A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike adaptive elements that can solve difficult
learning control problems", IEEE Trans. Systems, Man, and Cybernetics SMC-13(5):834-846, 1983. The
plant is the paper's appendix: a pole hinged on a cart that runs on a track of 4.8 m, pushed left or
right by 10 N at every step of 0.02 s. Every compiled learner of somrl runs on it unchanged: the task's
:meth:`CartPoleTask.kernel_params` gives the episode of :mod:`somrl.tasks.episode` the cart-pole's plant
code, which its ``begin``/``advance`` dispatch on.

Readings of the paper
---------------------
* **Dynamics** (:func:`somrl.tasks.cart_pole_episode.cart_pole_step`): m_c = 1.0 kg, m = 0.1 kg, l = 0.5 m
  (half the pole), mu_c = 0.0005, mu_p = 0.000002, F = ±10 N, Euler steps of tau = 0.02 s, with
  g = +9.8 m/s^2. The paper prints g = -9.8 m/s^2, a sign slip that every program of it corrects
  (with it the upright pole would be stable). sgn(x') in the friction terms is 0 at x' = 0. The Euler
  step takes every new value from the old state, as the authors' program does.
* **Actions**: action 1 pushes the cart right (+F), action 0 left (-F), as action 1 is the truck's
  right lock (:data:`somrl.tasks.episode.RIGHT`).
* **Inputs**: the four state variables ``[x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s),
  exact; theta is the pole's angle from the vertical, positive when it leans right (+x).
* **Failure**: ``|theta| > 12 deg`` or ``|x| > 2.4 m``, exceeding (a state exactly at a bound has
  not failed), tested after each step.
* **Success**: the paper has none (its learner was told only of failures). Here a trial that reaches
  the trial cap (``trial_cap``, default 100,000 steps, as in the authors' program) ends as a
  success: the pole balanced. The learner is told +1, as for a truck reaching the goal.
* **Start**: the zero state, as in the paper (the start ranges are fields; one uniform draw per
  state variable, even where a range is one value, so that the start stream is consumed as for the
  truck).
* **Runs** (``run_cap``): the paper's runs were 100 trials or 500,000 steps, whichever came first.
  With a run cap, a run stops when its steps reach it: the trial in progress ends there, recorded
  with the steps it took and no success, and the trials left are not run, recorded with length 0
  and no success (:func:`somrl.tasks.episode.run_over`). Default ``None``: no cap. The Gymnasium
  environment has no run cap: a run is its caller's loop over episodes.
* **Boxes** (:attr:`CartPoleTask.box_thresholds`): the paper's 3 x 3 x 6 x 3 = 162 boxes, for the
  peers' ``boxes="task"`` (:func:`somrl.partition.boxes.threshold_region`); a point on a
  threshold is in the lower box (the authors' program puts it in the upper one).
* **Input bounds** (:attr:`CartPoleTask.input_bounds`, the fixed grid's range and the SOM's initial
  range): x ±2.4 m and theta ±12 deg, the failure bounds; the paper bounds neither velocity, and
  ``velocity_bound`` (1.5 m/s) and ``angular_velocity_bound`` (150 deg/s) are ours. They are three
  times the thresholds of the paper's boxes (±0.5 m/s, ±50 deg/s), so that a grid of 6 units per
  input (the default) has boundaries at those thresholds, at 0 and at twice them (and, over x's
  ±2.4 m, at the boxes' ±0.8 m); and they cover what a learner visits: trials of random actions from
  the zero state (what an untrained learner does) reach |x'| of 1.17 and 1.56 m/s and |theta'| of 100
  and 128 deg/s at the 95th and 99th percentiles of their steps (300 trials, measured), while a
  balancing bang-bang controller stays within ±0.4 m/s and ±35 deg/s. A velocity beyond its bound
  falls in the grid's outermost interval.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from somrl.fields import check_fields, check_integer, check_number, check_range
from somrl.package import CART_POLE_ENV_ID
from somrl.tasks.noise import NO_NOISE, Noise
from somrl.tasks.plant import as_field_value, check_changes, register_plant
from somrl.thresholds import threshold_table

__all__ = ["CartPoleTask", "cart_pole", "PAPER", "PAPER_BOX_THRESHOLDS", "POLE_SET"]

PAPER = ('A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike adaptive elements that can solve difficult '
         'learning control problems", IEEE Trans. SMC-13(5):834-846, 1983')

PAPER_BOX_THRESHOLDS: tuple[tuple[float, ...], ...] = ((-0.8, 0.8), (-0.5, 0.5), (-6.0, -1.0, 0.0, 1.0, 6.0),
                                                      (-50.0, 50.0))
"""The paper's boxes: x ±0.8 m, x' ±0.5 m/s, theta 0, ±1, ±6 deg, theta' ±50 deg/s,
3 x 3 x 6 x 3 = 162 boxes (m, m/s, degrees, deg/s, as the task's fields)."""

POLE_SET: dict = {"half_life": 2, "saturation": 130_000, "output_init": 2, "coop_trials": 1}
"""A cart-pole's learner fields (**ours**; the thesis's calibration is the truck's,
:class:`somrl.learner.LearnerConfig`), on top of the defaults (base eligibility 1000, the thesis's
critic):
* L = 2 steps: a pole falls within a few dozen steps of 0.02 s, and eq 4.3 should blame the last few
  regions before the fall; the truck's L of 212 steps spreads one failure's blame over the whole trial,
  so that the unit of the start state, which fires in every trial, flips sign in most of them. With
  L = 2 a failure punishes only what the system did in the last steps before the fall, and the
  thesis's critic (f = -1 on every failure) learns from failure alone;
* initial output weights within ±2 (±0.002 of the base eligibility): a region's first blame sets its
  sign; the saturation, 130 x the base, is never reached at this L (60 x, 100 x and 130 x balance
  exactly the same runs on seeds 1 and 2);
* cooperation (eq 4.10) in the first trial only, with the thesis's width 2: it spreads the first
  signs over the lattice, then leaves the learned signs alone.

Chosen by a search (Optuna's TPE, a few hundred settings of 20-40 runs on the tuning seed, 1) of the
response rule's parameters, the critic (``LearnerConfig.critic``), the partition and the size on both
cart-poles. Checked on seeds 1 and 2 (``python benchmarks/pole_set.py --seed 2``): version 2 at
3 units per input balances the 1983 pole within 100 trials in 74 and 73 of 100 runs with the thesis's
critic, 22 and 21 with the relative one; it solves CartPole-v1 in every one of 20 runs on each seed.
The thesis's critic is therefore the cart-poles' default too; the relative critic is ``--set
critic=relative``. At 3 units per input the grid's boundaries are the 1983 paper's thresholds of x, x'
and theta' (±0.8 m, ±0.5 m/s, ±50 deg/s; theta at ±4 deg)."""

_START = ("x_range", "x_dot_range", "theta_range", "theta_dot_range")
_START_UNITS = {"x_range": "m", "x_dot_range": "m/s", "theta_range": "degrees", "theta_dot_range": "deg/s"}


def _positive(name: str, value, unit: str, allow_zero: bool = False) -> None:
    check_number(name, value, f"a finite number {'>= 0' if allow_zero else '> 0'} ({unit})", lo=0,
                 lo_open=not allow_zero)


def _cap(name: str, value, optional: bool) -> None:
    check_integer(name, value, f"an integer >= 1{' or None (no cap)' if optional else ''} (steps)", lo=1,
                  none=optional)


def _range(name: str, rng, bound: float | None, unit: str) -> None:
    a, b = check_range(name, rng, f"a pair (low, high) of numbers ({unit})")
    if bound is not None and (a < -bound or b > bound):
        raise ValueError(f"{name}: must lie within the failure bounds ±{bound:g} {unit}, got [{a:g}, {b:g}]")


@register_plant
@dataclass(frozen=True)
class CartPoleTask:
    """The cart-pole task (see the module docstring for the paper and its readings).

    The interface the runner, the peers, the store and the environment use from
    :class:`somrl.tasks.Task`: ``name``, ``n_inputs``, ``input_names``, ``input_bounds``,
    ``observation_bounds``, ``kernel_params()``, ``trials``, ``case``, ``noise``,
    ``to_dict``/``from_dict``, ``summary()``, ``replace``, ``sample_start``, ``start_from_options``.
    Lengths are in metres, angles in degrees (as the truck's task fields), the inputs in radians.

    Attributes
    ----------
    mass_cart, mass_pole, half_length:
        m_c = 1.0 kg, m = 0.1 kg and l = 0.5 m, half the pole's length.
    friction_cart, friction_pole:
        mu_c = 0.0005 (cart on track) and mu_p = 0.000002 (pole on cart).
    force:
        The push of either action, N (10).
    gravity:
        m/s^2, +9.8 (the paper's -9.8 is a sign slip).
    tau:
        The Euler step, s (0.02).
    x_limit, theta_limit:
        Failure when ``|x| > x_limit`` m (2.4) or ``|theta| > theta_limit`` degrees (12).
    x_range, x_dot_range, theta_range, theta_dot_range:
        Start ranges (uniform) of the four state variables, m, m/s, degrees, deg/s: the zero state by
        default, as in the paper. The position and the angle must lie within the failure bounds.
    velocity_bound, angular_velocity_bound:
        The input bounds of x' (m/s, 1.5) and theta' (deg/s, 150), which the paper does not bound;
        the module docstring says why these values.
    trial_cap:
        Steps after which a trial that has not failed ends as a success (100,000).
    run_cap:
        Steps per run, ``None`` (default) for no cap; the paper's runs ended at 500,000.
    trials:
        Trials per run (100, as the paper's runs).
    case:
        0: not a case of the thesis's Tables 5.2-5.4.
    box_thresholds:
        The boxes of the peers' ``boxes="task"`` (:class:`somrl.peers.base.BoxPeer`): for each input,
        its thresholds in increasing order, in m, m/s, degrees and deg/s (as the other fields; the
        decoder gets them in the inputs' units, :attr:`box_table`). Default the paper's 162 boxes,
        :data:`PAPER_BOX_THRESHOLDS`. Left out of :meth:`to_dict` at that default, so that the keys
        of results stored before the field existed stay what they were.
    """

    plant: ClassVar[str] = "cart-pole"
    """The plant's name in :meth:`to_dict` and the registry (:data:`somrl.tasks.plant.PLANTS`)."""
    env_id: ClassVar[str] = CART_POLE_ENV_ID
    """Its Gymnasium environment, ``somrl/CartPole1983-v0`` (:class:`somrl.env.CartPoleEnv`)."""
    headline: ClassVar[str] = "first-success"
    """The 1983 measure, what the comparison and the tuning rank methods by here
    (:data:`somrl.report.comparison.HEADLINES`): the first trial that balances the pole for
    ``trial_cap`` steps (a trial that succeeds). Trials to 80 % of balanced trials would be flat
    over the paper's 100 trials."""

    measure: ClassVar[str] = "length"
    """The task's measure of a trial, what the relative critic compares (``LearnerConfig.critic``):
    its length in steps, longer being better (a survival task)."""
    learner_set: ClassVar[dict] = POLE_SET
    """The learner fields a cart-pole task sets on top of the defaults (:func:`somrl.configure`):
    :data:`POLE_SET`."""
    default_version: ClassVar[int] = 2
    """The version a request that names none gets: version 2, fixed boxes with cooperation, the one
    that learns the pole (:data:`POLE_SET`)."""
    default_units: ClassVar[int] = 3
    """The units per input a request that names none gets (:data:`POLE_SET`)."""
    gymnasium_form: ClassVar[bool] = False
    """Whether the plant is stepped as Gymnasium's CartPole-v1 computes it
    (:class:`somrl.tasks.cart_pole_v1.CartPoleV1Task`); here the 1983 equations, with friction."""

    name: str = "cart-pole"
    section: str = "Barto, Sutton & Anderson (1983), appendix"
    mass_cart: float = 1.0
    mass_pole: float = 0.1
    half_length: float = 0.5
    friction_cart: float = 0.0005
    friction_pole: float = 0.000002
    force: float = 10.0
    gravity: float = 9.8
    tau: float = 0.02
    x_limit: float = 2.4
    theta_limit: float = 12.0
    x_range: tuple[float, float] = (0.0, 0.0)
    x_dot_range: tuple[float, float] = (0.0, 0.0)
    theta_range: tuple[float, float] = (0.0, 0.0)
    theta_dot_range: tuple[float, float] = (0.0, 0.0)
    velocity_bound: float = 1.5
    angular_velocity_bound: float = 150.0
    trial_cap: int = 100_000
    run_cap: int | None = None
    trials: int = 100
    case: int = 0
    box_thresholds: tuple[tuple[float, ...], ...] = PAPER_BOX_THRESHOLDS
    description: str = field(default="The cart-pole of Barto, Sutton & Anderson (1983): balance the pole, "
                                     "keep the cart on its track.", compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name: must be a non-empty string, got {self.name!r}")
        for name, unit in (("mass_cart", "kg"), ("mass_pole", "kg"), ("half_length", "m"), ("force", "N"),
                           ("gravity", "m/s^2"), ("tau", "s"), ("x_limit", "m"), ("velocity_bound", "m/s"),
                           ("angular_velocity_bound", "deg/s")):
            _positive(name, getattr(self, name), unit)
        for name in ("friction_cart", "friction_pole"):
            _positive(name, getattr(self, name), "a coefficient", allow_zero=True)
        check_number("theta_limit", self.theta_limit, "a number of degrees in (0, 90)", lo=0, hi=90, lo_open=True,
                     hi_open=True)
        _cap("trial_cap", self.trial_cap, optional=False)
        _cap("run_cap", self.run_cap, optional=True)
        check_integer("trials", self.trials, "an integer >= 1", lo=1)
        check_integer("case", self.case, "an integer (0: not a thesis case)")
        for name in _START:
            bound = {"x_range": self.x_limit, "theta_range": self.theta_limit}.get(name)
            _range(name, getattr(self, name), bound, _START_UNITS[name])
            object.__setattr__(self, name, tuple(float(x) for x in getattr(self, name)))
        object.__setattr__(self, "box_thresholds", self._checked_thresholds())
        for name in ("trial_cap", "run_cap"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, int(getattr(self, name)))

    def _checked_thresholds(self) -> tuple[tuple[float, ...], ...]:
        rows = self.box_thresholds
        if isinstance(rows, (str, bytes)) or not hasattr(rows, "__len__") or len(rows) != 4 \
                or any(isinstance(r, (str, bytes)) or not hasattr(r, "__iter__") for r in rows):
            raise ValueError(f"box_thresholds: must be one sequence of thresholds per input (4: "
                             f"{', '.join(self.input_names)}), got {rows!r}")

        threshold_table(rows, "box_thresholds", self.input_names)  # finite, strictly increasing (field units)
        rows = tuple(tuple(float(v) for v in r) for r in rows)
        self._input_thresholds(rows)  # and still strictly increasing in radians
        return rows

    def _input_thresholds(self, rows=None) -> tuple[np.ndarray, np.ndarray]:
        rows = self.box_thresholds if rows is None else rows
        inputs = [r if k < 2 else [math.radians(v) for v in r] for k, r in enumerate(rows)]
        return threshold_table(inputs, "box_thresholds", self.input_names)

    # ------------------------------------------------------------------ derived
    @property
    def theta_limit_rad(self) -> float:
        """The failure angle, radians."""
        return math.radians(self.theta_limit)

    @property
    def box_table(self) -> tuple[np.ndarray, np.ndarray]:
        """:attr:`box_thresholds` as :func:`somrl.partition.boxes.threshold_region` takes them, in
        the inputs' units (m, m/s, rad, rad/s): ``(thresholds, counts)``, a (4, kmax) float array padded
        with NaN and the count of each row (:func:`somrl.thresholds.threshold_table`)."""
        return self._input_thresholds()

    @property
    def noise(self) -> Noise:
        """None: the paper's plant is sensed and moved exactly."""
        return NO_NOISE

    @property
    def n_inputs(self) -> int:
        """Input dimension d = 4."""
        return 4

    @property
    def state_size(self) -> int:
        """The plant's state ``[x, x_dot, theta, theta_dot]``."""
        return 4

    @property
    def input_names(self) -> tuple[str, ...]:
        return ("x", "x_dot", "theta", "theta_dot")

    @property
    def input_bounds(self) -> np.ndarray:
        """Bounds of each input for the fixed grid and the SOM's initial weights, shape ``(4, 2)``:
        x ±``x_limit`` m, x' ±``velocity_bound`` m/s, theta ±``theta_limit`` and theta'
        ±``angular_velocity_bound`` in radians and rad/s (see the module docstring)."""
        rows = [(-self.x_limit, self.x_limit), (-self.velocity_bound, self.velocity_bound),
                (-self.theta_limit_rad, self.theta_limit_rad),
                (-math.radians(self.angular_velocity_bound), math.radians(self.angular_velocity_bound))]
        return np.array(rows, dtype=np.float64)

    @property
    def observation_bounds(self) -> np.ndarray:
        """The range the inputs can take before the trial fails, shape ``(4, 2)``: the failure bounds
        for x and theta, unbounded velocities (the environment's observation space)."""
        t = self.theta_limit_rad
        return np.array([(-self.x_limit, self.x_limit), (-math.inf, math.inf), (-t, t), (-math.inf, math.inf)],
                        dtype=np.float64)

    @property
    def start_low_high(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper ends of the start draws ``[x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s)."""
        rows = [self.x_range, self.x_dot_range, tuple(map(math.radians, self.theta_range)),
                tuple(map(math.radians, self.theta_dot_range))]
        arr = np.array(rows, dtype=np.float64)
        return arr[:, 0].copy(), arr[:, 1].copy()

    @classmethod
    def named_tasks(cls) -> tuple:
        """The catalogue's tasks of this plant (:func:`somrl.tasks.plant.register_plant`): the 1983 task."""
        return (cls(),)

    def kernel_params(self, run_cap: bool = True):
        """The task as the compiled episode takes it (:class:`somrl.tasks.episode.Plant`: the cart-pole's record,
        :class:`somrl.tasks.cart_pole_episode.CartPoleParams`, no rig lengths, and the start ranges); without
        ``run_cap``, the record of episodes outside a run (an environment's), whose steps no cap counts."""
        from somrl.tasks.cart_pole_episode import CartPoleParams
        from somrl.tasks.episode import Plant

        lo, hi = self.start_low_high
        params = CartPoleParams(
            mass_cart=float(self.mass_cart), mass_pole=float(self.mass_pole), half_length=float(self.half_length),
            friction_cart=float(self.friction_cart), friction_pole=float(self.friction_pole), force=float(self.force),
            gravity=float(self.gravity), tau=float(self.tau), x_limit=float(self.x_limit),
            theta_limit=self.theta_limit_rad, trial_cap=int(self.trial_cap),
            run_cap=0 if self.run_cap is None or not run_cap else int(self.run_cap),
            gymnasium_form=bool(self.gymnasium_form),
        )
        return Plant(params, np.zeros(0, dtype=np.float64), lo, hi)

    action_key: ClassVar[str] = "force"
    """The environment's ``info`` key of what an action did (:meth:`action_value`)."""
    action_words: ClassVar[tuple[str, str]] = ("push left", "push right")
    """What the learner's actions 0 and 1 are, in a word each (the figures' legends)."""
    measure_text: ClassVar[str] = "its length (steps)"
    """The trial's measure (:func:`somrl.tasks.cart_pole_episode.trial_measure`) as the output names it."""

    @property
    def display_units(self) -> tuple[tuple[float, str], ...]:
        """How the output shows each input: metres and m/s for the cart, degrees and deg/s for the pole."""
        deg = 180.0 / math.pi
        return ((1.0, "m"), (1.0, "m/s"), (deg, "deg"), (deg, "deg/s"))

    @property
    def success_text(self) -> str:
        """What a success is, as a clause ("a trial succeeds when ...")."""
        return f"it balances the pole for {self.trial_cap:,} steps (the task's trial_cap)"

    def action_value(self, action: int, mem=None) -> float:
        """What ``action`` does (the environment's ``info["force"]``): the push on the cart, N (+ right for
        action 1, - left for action 0)."""
        return self.force if int(action) == 1 else -self.force

    def episode_memory(self) -> np.ndarray:
        """The work array ``mem`` of an episode (:mod:`somrl.tasks.cart_pole_episode`): the run's step counts."""
        return np.zeros(self.n_inputs)

    def sample_start(self, rng: np.random.Generator) -> np.ndarray:
        """Draw ``[x, x_dot, theta, theta_dot]`` (m, m/s, rad, rad/s) uniformly from the start ranges:
        one uniform draw per entry, in that order, even where a range is a single value."""
        from somrl.tasks.episode import sample_start

        lo, hi = self.start_low_high
        out = np.empty(lo.shape[0])
        sample_start(rng, lo, hi, out)
        return out

    START_OPTIONS: ClassVar[tuple[str, ...]] = ("x", "x_dot", "theta", "theta_dot")

    def start_from_options(self, options: dict, rng: np.random.Generator) -> np.ndarray:
        """Start values from an explicit ``options`` dict: ``x`` (m), ``x_dot`` (m/s), ``theta``
        (degrees), ``theta_dot`` (deg/s). A missing key is drawn from the start distribution (the
        draws are made for every key, so the start stream moves on as without options). ``x`` and
        ``theta`` must lie within the failure bounds, the velocities be finite."""
        unknown = set(options) - set(self.START_OPTIONS)
        if unknown:
            raise ValueError(f"options: unknown key(s) {sorted(unknown)}; allowed: {', '.join(self.START_OPTIONS)}")
        values = self.sample_start(rng)
        bounds = {"x": (self.x_limit, "m"), "x_dot": (math.inf, "m/s"), "theta": (self.theta_limit, "degrees"),
                  "theta_dot": (math.inf, "deg/s")}
        for k, key in enumerate(self.START_OPTIONS):
            if key not in options:
                continue
            lim, unit = bounds[key]
            within = f" within ±{lim:g}" if math.isfinite(lim) else ""
            v = check_number(key, options[key], f"a finite number{within} ({unit})", lo=-lim, hi=lim)
            values[k] = math.radians(v) if key in ("theta", "theta_dot") else v
        return values

    def replace(self, **changes) -> CartPoleTask:
        """This task with ``changes`` to its fields (validated again): the one way to change a task
        (:mod:`somrl.tasks.plant`; ``--task-set``); lists are read as tuples."""
        check_changes(self, changes)
        return dataclasses.replace(self, **{k: as_field_value(v) for k, v in changes.items()})

    def to_dict(self) -> dict:
        """Every field as plain data (JSON-ready, lossless), with ``"plant": "cart-pole"`` so that
        :meth:`somrl.tasks.Task.from_dict` (the result store's key) gives a :class:`CartPoleTask` back."""
        d = {"plant": self.plant}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "box_thresholds":
                if v != PAPER_BOX_THRESHOLDS:  # at the default, left out (see the attribute)
                    d[f.name] = [list(r) for r in v]
                continue
            d[f.name] = list(v) if isinstance(v, tuple) else v
        return d

    @classmethod
    def from_dict(cls, data: dict) -> CartPoleTask:
        """The task of :meth:`to_dict` (validated as any task)."""
        if not isinstance(data, dict):
            raise ValueError(f"task: must be a mapping of CartPoleTask fields, got {type(data).__name__}")
        data = dict(data)
        plant = data.pop("plant", cls.plant)
        if plant != cls.plant:
            raise ValueError(f"plant: must be {cls.plant!r} for a CartPoleTask, got {plant!r}")
        d = check_fields(cls, data, "task")
        for name in _START:
            if name in d:
                v = d[name]
                d[name] = tuple(v) if isinstance(v, (list, tuple)) else v
        return cls(**d)

    def summary(self) -> dict:
        """Plain-data description (SI units and degrees)."""
        return {
            "name": self.name,
            "plant": self.plant,
            "case": self.case,
            "section": self.section,
            "source": PAPER,
            "dynamics": {"mass_cart_kg": self.mass_cart, "mass_pole_kg": self.mass_pole,
                         "half_length_m": self.half_length, "friction_cart": self.friction_cart,
                         "friction_pole": self.friction_pole, "force_n": self.force, "gravity_m_s2": self.gravity,
                         "tau_s": self.tau},
            "inputs": list(self.input_names),
            "input_bounds": {"x_m": [-self.x_limit, self.x_limit],
                             "x_dot_m_s": [-self.velocity_bound, self.velocity_bound],
                             "theta_deg": [-self.theta_limit, self.theta_limit],
                             "theta_dot_deg_s": [-self.angular_velocity_bound, self.angular_velocity_bound]},
            "start": {"x_m": list(self.x_range), "x_dot_m_s": list(self.x_dot_range),
                      "theta_deg": list(self.theta_range), "theta_dot_deg_s": list(self.theta_dot_range)},
            "failure": {"x_limit_m": self.x_limit, "theta_limit_deg": self.theta_limit},
            "success": {"trial_cap_steps": self.trial_cap},
            "run_cap_steps": self.run_cap,
            "trials_per_run": self.trials,
            "measure": self.measure,
            "default_learner": {"version": self.default_version, "units": self.default_units, **self.learner_set},
        }


def cart_pole(**fields) -> CartPoleTask:
    """The cart-pole task of Barto, Sutton & Anderson (1983), with ``fields`` changed (e.g.
    ``cart_pole(run_cap=500_000)``, the paper's runs)."""
    return CartPoleTask(**fields)
