"""One compiled episode of any plant: the contract between a plant and every learner.

An episode is the same for every plant: start a trial (from given values, or the next trial of a run
from the task's start draws), then step it -- an action in, the plant's step, what the learner is shown,
and the outcome (``SUCCESS``, ``FAILURE``, ``RUNNING``, or ``CUT`` where a run's steps are capped) -- and
at its end the task's measure of the trial (what a critic with a baseline compares). Every compiled
learner's trial loop (Hougen's :func:`somrl.learner.episodes.run_task`, the peers', the policy scorer)
and the Gymnasium environments (:class:`somrl.env.episode_env.EpisodeEnv`) go through the functions
here, and only these:

* :func:`episode_arrays` ``(tp, lengths, d)``: the work arrays of an episode (state, true inputs,
  inputs, start values, ``mem``);
* :func:`begin` and :func:`begin_random`: a trial from ``values``, or from the next start draw;
* :func:`advance`: one step; ``t`` counts the steps, this one included;
* :func:`run_over`: whether a run's step cap leaves no steps for trial ``trial``;
* :func:`trial_measure`: the task's measure of a trial that ended in ``state`` after ``t`` steps.

A plant is a compile-time parameter of all of them. ``tp`` is the plant's own record of plain numbers
(:class:`Plant`'s ``params``: the truck's :class:`~somrl.tasks.truck_episode.TruckParams`, the
cart-pole's :class:`~somrl.tasks.cart_pole_episode.CartPoleParams`, or a plug-in's), and the class of
that record carries the plant's compiled functions (:class:`PlantKernels`, attached by
:func:`plant_kernels`). The functions here are numba overloads resolved by the record's type when a
loop is compiled, so a loop compiled for one plant contains that plant's code only, inlined, and
neither branches on nor compiles any other plant; numba caches each plant's specialisation of a loop
apart. There is no shared record, no plant code and no branch on the plant outside a plant's module.

The Python side (the environments, the figures) calls the same functions through
:func:`start_trial`, :func:`step_trial` and :func:`measure_trial`, compiled once per plant.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

__all__ = ["RUNNING", "SUCCESS", "FAILURE", "CUT", "LEFT", "RIGHT", "STEP_CAP", "Plant", "PlantKernels",
           "plant_kernels", "kernels_of", "begin", "begin_random", "advance", "run_over", "trial_measure",
           "episode_arrays", "new_episode_arrays", "start_trial", "step_trial", "measure_trial",
           "sensing_generator", "status_reward", "sample_start", "plant_loop", "PLANT_LOOPS", "caching"]

RUNNING = 0
SUCCESS = 1
FAILURE = -1
CUT = 2
"""The run's step cap ended the trial: neither success nor failure. A trial loop ends on any status but
``RUNNING`` and records success only for ``SUCCESS``, so a cut trial is recorded as not successful, with
the steps it took (:func:`run_over`)."""

LEFT = 0
"""Action 0: the truck's hard left, u = +30 deg (counterclockwise); a cart-pole's push left."""
RIGHT = 1
"""Action 1: the truck's hard right, u = -30 deg (clockwise; the thesis turns right when the responding
output weight is positive, §4.1.3); a cart-pole's push right."""

STEP_CAP = 100_000
"""Safety cap for tasks without a step limit: a trial still running after this many steps is a failure.
The thesis's tasks end long before (the rear approaches the goal whenever the goal angle is within 90
deg); the cap only guards compiled loops against endless trials."""


class Plant(NamedTuple):
    """A task as the compiled episode takes it (:meth:`somrl.tasks.plant.PlantTask.kernel_params`)."""

    params: tuple  # the plant's own record of plain numbers, whose class carries its PlantKernels
    lengths: np.ndarray  # the truck's rig, l_c, l_1, ... (inches); empty where a plant has no such lengths
    start_lo: np.ndarray  # the start draws' lower and upper ends, one per start value
    start_hi: np.ndarray


class PlantKernels(NamedTuple):
    """A plant's compiled episode: numba functions with the signatures of this module's functions of the
    same names (``tp`` its own record). ``begin_random`` draws the next start and begins; ``None`` there is the
    common case, written once here: a uniform draw per value (:func:`sample_start`), then ``begin``. ``run_over``
    is ``False`` for a plant without a run cap."""

    episode_arrays: object
    begin: object
    begin_random: object
    advance: object
    run_over: object
    trial_measure: object


PLANT_LOOPS: list = []
"""The compiled functions whose arguments hold a plant's record (:func:`plant_loop`): the trial loops and the
environments' calls."""
_caching = [True]


def plant_loop(fn=None, **options):
    """``numba.njit(cache=True, **options)`` for a function whose arguments hold a plant's record (a trial loop),
    registered in :data:`PLANT_LOOPS`. Numba's cache keys each compiled loop by the classes of its arguments,
    found again by their module's name: a plant from outside somrl's package (a file of a user's, a test's)
    would leave keys in somrl's cache that no other process can read. Once such a plant is registered
    (:func:`plant_kernels`), these loops are compiled in that process alone and cached for none; somrl's own
    plants are cached as every other compiled function."""
    def wrap(f):
        d = njit(cache=_caching[0], **{"forceinline": False, **options})(f)
        PLANT_LOOPS.append(d)
        return d

    return wrap(fn) if fn is not None else wrap


def caching() -> bool:
    """Whether the trial loops are cached on disk in this process (off once a plant from outside somrl's package
    is registered: :func:`plant_loop`)."""
    return _caching[0]


def _stop_caching() -> None:
    from numba.core.caching import NullCache

    _caching[0] = False
    for d in PLANT_LOOPS:
        d._cache = NullCache()


def plant_kernels(params_class: type, kernels: PlantKernels) -> type:
    """Attach a plant's compiled functions to the class of its record (done once, in the plant's module,
    before any loop is compiled for it); returns the class. A record defined outside somrl's package turns
    the trial loops' cache off in this process (:func:`plant_loop`)."""
    if not isinstance(kernels, PlantKernels):
        raise TypeError(f"kernels: must be a PlantKernels, got {type(kernels).__name__}")
    params_class.kernels = kernels
    if params_class.__module__.split(".")[0] != "somrl":
        _stop_caching()
    return params_class


def kernels_of(tp) -> PlantKernels:
    """The compiled functions of the plant whose record has the numba type ``tp`` (at compile time)."""
    cls = getattr(tp, "instance_class", None)
    kernels = getattr(cls, "kernels", None)
    if not isinstance(kernels, PlantKernels):
        raise TypeError(f"{tp} is not the record of a plant (no PlantKernels attached: somrl.tasks.episode.plant_kernels)")
    return kernels


def _compiled_only(*_args):
    raise NotImplementedError("compiled only (numba): call it from a compiled function")


def episode_arrays(tp, lengths, d):
    """``(state, true_inputs, inputs, values, mem)``: the work arrays of an episode of ``tp``'s plant with ``d``
    inputs (a rig of ``lengths``); compiled only (:func:`new_episode_arrays` from Python)."""
    return _compiled_only()


def begin(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense):
    """Start a trial at the start ``values`` and sense it (the plant may overwrite ``values`` with the start
    reached); compiled only."""
    return _compiled_only()


def begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense):
    """Start the next trial of a run at a draw from the task's start ranges; compiled only."""
    return _compiled_only()


def advance(tp, lengths, state, true_inputs, inputs, mem, action, t, rng_sense):
    """One step (``t`` counts the steps taken, this one included): ``SUCCESS``, ``FAILURE``, ``RUNNING`` or
    ``CUT``; compiled only."""
    return _compiled_only()


def run_over(tp, mem, trial, success_out, length_out):
    """Whether the run's step cap leaves no steps for trial ``trial`` (0-based): then the trials from it on
    are recorded as not run (length 0, no success) and the loop stops. First thing in each trial of a run:
    ``if run_over(tp, mem, trial, success_out, length_out): break``; compiled only."""
    return _compiled_only()


def trial_measure(tp, state, t):
    """The task's measure of a trial that ended after ``t`` steps in ``state`` (larger is better); compiled
    only."""
    return _compiled_only()


# The overloads: numba resolves each by the plant record's type when it compiles a caller (its implementation
# keeps the names of the arguments, as numba requires). They and the plant's per-step functions are compiled with
# forceinline: numba compiles each once and LLVM inlines it into the loop (docs/architecture.md, "Compiling"); a
# plant's function that states no forceinline inherits it from these.
@overload(episode_arrays, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _episode_arrays(tp, lengths, d):
    fn = kernels_of(tp).episode_arrays
    return lambda tp, lengths, d: fn(tp, lengths, d)


@overload(begin, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _begin(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense):
    fn = kernels_of(tp).begin

    def impl(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense):
        fn(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense)

    return impl


@overload(begin_random, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense):
    kernels = kernels_of(tp)
    fn, begin_fn = kernels.begin_random, kernels.begin
    if fn is None:  # the uniform draw (PlantKernels)
        def impl(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense):
            sample_start(rng_start, start_lo, start_hi, values)
            begin_fn(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense)
    else:
        def impl(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense):
            fn(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)

    return impl


@overload(advance, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _advance(tp, lengths, state, true_inputs, inputs, mem, action, t, rng_sense):
    fn = kernels_of(tp).advance

    def impl(tp, lengths, state, true_inputs, inputs, mem, action, t, rng_sense):
        return fn(tp, lengths, state, true_inputs, inputs, mem, action, t, rng_sense)

    return impl


@overload(run_over, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _run_over(tp, mem, trial, success_out, length_out):
    fn = kernels_of(tp).run_over
    return lambda tp, mem, trial, success_out, length_out: fn(tp, mem, trial, success_out, length_out)


@overload(trial_measure, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _trial_measure(tp, state, t):
    fn = kernels_of(tp).trial_measure
    return lambda tp, state, t: fn(tp, state, t)


# ---------------------------------------------------------------- from Python
@plant_loop
def new_episode_arrays(tp, lengths, d: int):
    """:func:`episode_arrays`, from Python."""
    return episode_arrays(tp, lengths, d)


@plant_loop
def start_trial(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense) -> None:
    """:func:`begin`, from Python (the environments' reset)."""
    begin(tp, lengths, values, state, true_inputs, inputs, mem, rng_sense)


@plant_loop
def step_trial(tp, lengths, state, true_inputs, inputs, mem, action: int, t: int, rng_sense) -> int:
    """:func:`advance`, from Python (the environments' step)."""
    return advance(tp, lengths, state, true_inputs, inputs, mem, action, t, rng_sense)


@plant_loop
def measure_trial(tp, state, t: int) -> float:
    """:func:`trial_measure`, from Python (the environments' ``info["measure"]``)."""
    return trial_measure(tp, state, t)


@njit(cache=True, forceinline=False)
def sample_start(rng, lo: np.ndarray, hi: np.ndarray, out: np.ndarray) -> None:
    """Uniform start draws (§5.1: "uniform within the given range"): one ``rng.random()`` per entry, in
    order, even where a range is one value. ``rng`` is a ``numpy.random.Generator`` (numba draws the same
    stream as NumPy)."""
    for j in range(lo.shape[0]):
        out[j] = lo[j] + (hi[j] - lo[j]) * rng.random()


def sensing_generator(rng_start: np.random.Generator) -> np.random.Generator:
    """The sensing stream of a run: a child of the start stream's seed sequence, so that the environment
    (seeded through ``reset(seed=...)``) and the batch runner draw the same values, and the start draws
    never depend on whether anything is sensed with noise."""
    ss = rng_start.bit_generator.seed_seq
    return np.random.default_rng(np.random.SeedSequence(ss.entropy, spawn_key=(*ss.spawn_key, 0)))


def status_reward(status: int) -> float:
    """The environments' reward for a step that ended in ``status``: +1 on success, -1 on failure, 0
    otherwise (the learner is told nothing until the trial ends)."""
    return 1.0 if status == SUCCESS else (-1.0 if status == FAILURE else 0.0)


class _Retired(NamedTuple):
    """A class whose name numba's caches may hold from before the plants became plug-ins."""


def __getattr__(name: str):
    # ``PlantParams``, the one record every plant shared before: an index of numba's cache written then names
    # it, and numba reads the whole index before it finds the index stale. The name must still resolve (to a
    # class no kernel takes) for such a cache to be found stale and compiled afresh, not to fail.
    if name == "PlantParams":
        return _Retired
    raise AttributeError(f"module 'somrl.tasks.episode' has no attribute {name!r}")
