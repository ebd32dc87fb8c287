"""The Kohonen SOM of the input partition: its weights (initial, Figure 4.9), its winners
(classification, eq 4.1-4.2; indexed: §4.2.3) and its learning (eq 4.5-4.8).

Three partitionings share one weight array ``in_w`` (2-D; float64, or integer words in the
system's input units for ``arithmetic="integer"``, see :mod:`somrl.arithmetic`):

* fixed (§4.1.1): ``in_w`` is (d, eta), the centres of equal intervals, never learned; the
  winner is :func:`somrl.partition.boxes.fixed_region` (or, on a task's own thresholds,
  :func:`somrl.partition.boxes.threshold_region`).
* direct (§4.2.1): ``in_w`` is (eta**d, d): one d-dimensional SOM; the winner is found by the
  certified search of :mod:`somrl.partition.search`.
* indexed (§4.2.3): ``in_w`` is (d, eta): d one-dimensional SOMs; their winners' coordinates
  index the eta**d output network.

The partition is a compile-time parameter, as a plant is: a system's ``KernelParams.partition`` is a
:class:`Fixed`, :class:`Direct`, :class:`Indexed` or :class:`Thresholds` (the kinds of :data:`KINDS`, one
class each), and :func:`init_input_weights`, :func:`classify` and :func:`learn_partition` resolve by its
class when a caller is compiled. A system compiles its own partition's code only (a version 6 learner
never compiles the direct map's certified search); a grid that runs every version compiles each once.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.extending import overload

from somrl.arithmetic import quantize_inputs, tdiv, uniform_value, widen
from somrl.codes import (
    KINDS,
    SOM_ALPHA_FIRST,
    SOM_GAMMA_FIRST,
    SOM_JOINT,
    THRESHOLDS,
    Direct,
    Fixed,
    Indexed,
    Thresholds,
    kind_of,
)
from somrl.lattice import neighbourhood, radius_of_width
from somrl.partition.boxes import _centre, fixed_centres, fixed_region, threshold_region
from somrl.partition.search import (
    _add_motion,
    _reposition,
    index_units,
    nearest_unit,
    nearest_unit_certified,
    uncertify,
)

__all__ = ["init_input_weights", "THRESHOLDS", "classify", "classify_many", "som_width", "som_step",
           "learn_partition", "SOM_JOINT", "SOM_ALPHA_FIRST", "SOM_GAMMA_FIRST", "Fixed", "Direct", "Indexed",
           "Thresholds", "KINDS", "kind_of", "learns_partition", "lattice_of", "is_direct", "learn_partition_now", "reindex_partition",
           "classify_point"]


def _kind(kind) -> type:
    # the Python class of a kind's numba type, at compile time
    cls = getattr(kind, "instance_class", None)
    if cls not in (Fixed, Direct, Indexed, Thresholds):
        raise TypeError(f"{kind} is not a partition kind (somrl.partition.som.KINDS)")
    return cls


def learns_partition(kind) -> bool:
    """Whether the SOM learns the partition (direct, indexed), whose inputs are logged for it; a constant
    for each kind (compiled only)."""
    raise NotImplementedError("compiled only (numba)")


@overload(learns_partition, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _learns_partition(kind):
    value = _kind(kind) in (Direct, Indexed)
    return lambda kind: value


def lattice_of(kind, eta: int, sizes: np.ndarray):
    """The output lattice as :func:`somrl.lattice.neighbourhood` takes it: ``sizes`` (units along each
    input) for a task's own boxes (``Thresholds``), the integer ``eta`` for every other kind, whose lattice is
    eta along every input (its neighbourhoods then read no size from memory); compiled only."""
    raise NotImplementedError("compiled only (numba)")


@overload(lattice_of, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _lattice_of(kind, eta, sizes):
    if _kind(kind) is Thresholds:
        return lambda kind, eta, sizes: sizes
    return lambda kind, eta, sizes: eta


def is_direct(kind) -> bool:
    """Whether the partition is a direct map (compiled only): a constant for each kind."""
    raise NotImplementedError("compiled only (numba)")


@overload(is_direct, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _is_direct(kind):
    value = _kind(kind) is Direct
    return lambda kind: value


def reindex_partition(partition, in_w, order, keys, rank, cert) -> None:
    """Rebuild a direct map's search index from its input weights; nothing for the other kinds (compiled
    only)."""
    raise NotImplementedError("compiled only (numba)")


@overload(reindex_partition, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _reindex_partition(partition, in_w, order, keys, rank, cert):
    if _kind(partition) is Direct:
        def direct(partition, in_w, order, keys, rank, cert):
            index_units(in_w, order, keys, rank)
            uncertify(cert)

        return direct
    return lambda partition, in_w, order, keys, rank, cert: None


# SOM_JOINT, SOM_ALPHA_FIRST, SOM_GAMMA_FIRST (defined in somrl.codes) are eq 4.6's integer forms:
# 2(x - v) div (T t_final), 2((x - v) div T) div t_final and 2((x - v) div t_final) div T. Nested
# truncating divisions compose, (a div b) div c == a div (b c), so (2(x - v) div t_final) div T is the
# joint form; the forms differ only where the factor 2 comes after a truncation, and agree for floats.


@njit(cache=True, forceinline=False)
def init_input_weights(rng, partition, eta: int, lo: np.ndarray, hi: np.ndarray, in_w: np.ndarray,
                       grid: bool = False) -> None:
    """Fixed (or ``grid``): the centres of eta equal regions per input,
    ``lo + (2j + 1)(hi - lo) / (2 eta)`` (integer division for integer systems). Direct/indexed:
    uniformly random within the bounds (Figure 4.9), one ``rng.random()`` per component, unit by
    unit, component by component, in label order. ``lo``, ``hi`` are in the system's units.
    ``partition`` is a kind of :data:`KINDS` (the thresholds' weights are set with the system's arrays,
    ``init_system``)."""
    _init_weights(partition, rng, eta, lo, hi, in_w, grid)


def _init_weights(partition, rng, eta, lo, hi, in_w, grid):
    raise NotImplementedError("compiled only (numba)")


@njit(cache=True, forceinline=False)
def _init_fixed(eta, lo, hi, in_w):
    fixed_centres(lo, hi, eta, in_w)


@njit(cache=True, forceinline=False)
def _init_direct(rng, eta, lo, hi, in_w, grid):
    d = lo.shape[0]
    if grid:  # direct map on the grid of region centres
        for u in range(in_w.shape[0]):
            rest = u
            for i in range(d - 1, -1, -1):
                c = rest % eta
                rest //= eta
                in_w[u, i] = _centre(lo[i], hi[i], c, eta)
        return
    for u in range(in_w.shape[0]):
        for i in range(d):
            in_w[u, i] = uniform_value(rng.random(), lo[i], hi[i])


@njit(cache=True, forceinline=False)
def _init_indexed(rng, eta, lo, hi, in_w, grid):
    d = lo.shape[0]
    if grid:
        fixed_centres(lo, hi, eta, in_w)
        return
    for i in range(d):
        for j in range(eta):
            in_w[i, j] = uniform_value(rng.random(), lo[i], hi[i])


@overload(_init_weights, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _init_weights_kind(partition, rng, eta, lo, hi, in_w, grid):
    cls = _kind(partition)
    if cls is Thresholds:
        return lambda partition, rng, eta, lo, hi, in_w, grid: None
    if cls is Fixed:
        return lambda partition, rng, eta, lo, hi, in_w, grid: _init_fixed(eta, lo, hi, in_w)
    if cls is Direct:
        return lambda partition, rng, eta, lo, hi, in_w, grid: _init_direct(rng, eta, lo, hi, in_w, grid)
    return lambda partition, rng, eta, lo, hi, in_w, grid: _init_indexed(rng, eta, lo, hi, in_w, grid)


@njit(cache=True, forceinline=True)
def _nearest_1d(w_row: np.ndarray, x) -> int:
    best = abs(w_row[0] - x)
    c = 0
    for j in range(1, w_row.shape[0]):
        dist = abs(w_row[j] - x)
        if dist < best:  # strict: ties keep the lowest index (eq 4.2)
            best = dist
            c = j
    return c


@njit(cache=True, forceinline=True)
def _classify_indexed(in_w: np.ndarray, x: np.ndarray) -> int:
    d = x.shape[0]  # indexed: the 1-D SOMs' weights are in no order, so each is scanned
    s = 0
    eta = in_w.shape[1]
    for i in range(d):
        s = s * eta + _nearest_1d(in_w[i], x[i])
    return s


@njit(cache=True, forceinline=True)
def _classify_direct(in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray, keys: np.ndarray,
                     cert: np.ndarray) -> int:
    if cert.shape[0] == 0:
        return nearest_unit(in_w, x, guess, order, keys)
    return nearest_unit_certified(in_w, x, guess, order, keys, cert)


def classify(partition, in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray,
             keys: np.ndarray, cert: np.ndarray, counts: np.ndarray) -> int:
    """The winning unit's flat label for input ``x`` (eq 4.1-4.2; indexed: §4.2.3); compiled only
    (:func:`classify_many` from Python).

    ``partition`` is a kind of :data:`KINDS`; ``x`` is in the system's units (see ``quantize_inputs``).
    Direct maps: ``guess`` is a likely winner (e.g. the previous step's), ``order``, ``keys`` the map's
    index (:func:`~somrl.partition.search.index_units`) and ``cert`` the certificate of
    :func:`nearest_unit_certified` (or an empty array: search every time); none of them changes the
    result. The other partitions ignore them. ``counts``: the thresholds per input of
    :class:`Thresholds` (whose ``in_w`` are the thresholds); ignored by the others.
    """
    raise NotImplementedError("compiled only (numba)")


@overload(classify, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _classify_kind(partition, in_w, x, guess, order, keys, cert, counts):
    cls = _kind(partition)
    if cls is Direct:
        return lambda partition, in_w, x, guess, order, keys, cert, counts: _classify_direct(in_w, x, guess, order,
                                                                                             keys, cert)
    if cls is Fixed:
        return lambda partition, in_w, x, guess, order, keys, cert, counts: fixed_region(in_w, x)
    if cls is Thresholds:
        return lambda partition, in_w, x, guess, order, keys, cert, counts: threshold_region(in_w, counts, x)
    return lambda partition, in_w, x, guess, order, keys, cert, counts: _classify_indexed(in_w, x)


@njit(cache=True, forceinline=False)
def classify_point(partition, in_w: np.ndarray, x: np.ndarray, guess: int, order: np.ndarray, keys: np.ndarray,
                   cert: np.ndarray, counts: np.ndarray) -> int:
    """:func:`classify`, from Python."""
    return classify(partition, in_w, x, guess, order, keys, cert, counts)


@njit(cache=True, forceinline=False)
def classify_many(partition, in_w: np.ndarray, points: np.ndarray, scale: float, xq: np.ndarray,
                  order: np.ndarray, keys: np.ndarray, cert: np.ndarray, counts: np.ndarray, out: np.ndarray) -> None:
    """``classify`` for each row of ``points`` (n, d; radians, quantized into the system's
    units through the scratch row ``xq``), into ``out`` (n,) (for figures and analysis).
    ``order``, ``keys``, ``cert``: the system's search index (direct maps; see ``classify``);
    ``counts``: the thresholds per input (:data:`THRESHOLDS`)."""
    guess = -1
    for k in range(points.shape[0]):
        quantize_inputs(points[k], scale, xq)
        guess = classify(partition, in_w, xq, guess, order, keys, cert, counts)
        out[k] = guess


@njit(cache=True, forceinline=True)
def som_width(T: int, w_start: float, w_trials: int, exponential: bool = False) -> float:
    """W(T) from ``w_start`` at T = 1 to 0 at T = ``w_trials`` (ours; see LearnerConfig):
    linear, or exponential (halving every (w_trials - 1)/5 trials) and 0 from ``w_trials`` on.
    A function of the trial number only; its radius floor(W/2) (eq 4.5) is an integer."""
    if w_trials <= 1 or T >= w_trials:
        return 0.0
    frac = (T - 1) / (w_trials - 1)
    if exponential:
        return w_start * 2.0 ** (-5.0 * frac)
    return w_start * (1.0 - frac)


@njit(cache=True, forceinline=True)
def som_step(diff, T: int, t_final: int, form: int):
    """Eq 4.6's step alpha(T) gamma(t_final) (x - v) for f' = 1, with alpha = 1/T (eq 4.7) and
    gamma = min(1, 2/t_final) (eq 4.8; the text bounds gamma by 1, so trials of 1-2 steps give
    (x - v)/T). Integer systems: the divisions truncate toward zero in the order ``form`` names."""
    if t_final <= 2:
        return tdiv(diff, T)
    if form == SOM_JOINT:
        return tdiv(2 * diff, T * t_final)
    if form == SOM_ALPHA_FIRST:
        return tdiv(2 * tdiv(diff, T), t_final)
    return tdiv(2 * tdiv(diff, t_final), T)


@njit(cache=True, forceinline=False)
def _learn_direct(eta, in_w, log, n_log, T, t_final, radius, form, ibuf, units_buf, order, keys, rank, cert) -> None:
    d = log.shape[1]
    s = -1
    uncertify(cert)
    for k in range(n_log):
        x = log[k]
        s = nearest_unit_certified(in_w, x, s, order, keys, cert)
        m = neighbourhood(s, radius, eta, d, ibuf, units_buf)
        for j in range(m):
            u = units_buf[j]
            old = in_w[u, 0]
            in_w[u, 0] += som_step(x[0] - in_w[u, 0], T, t_final, form)
            moved = abs(widen(in_w[u, 0]) - widen(old))
            for i in range(1, d):
                old = in_w[u, i]
                in_w[u, i] += som_step(x[i] - in_w[u, i], T, t_final, form)
                moved += abs(widen(in_w[u, i]) - widen(old))
            _reposition(in_w, u, order, keys, rank)
            _add_motion(cert, u, moved)
    uncertify(cert)


@njit(cache=True, forceinline=False)
def _learn_indexed(eta, in_w, log, n_log, T, t_final, radius, form, cert) -> None:
    d = log.shape[1]
    uncertify(cert)
    for k in range(n_log):
        x = log[k]
        for i in range(d):
            c = _nearest_1d(in_w[i], x[i])
            for j in range(max(c - radius, 0), min(c + radius, eta - 1) + 1):
                in_w[i, j] += som_step(x[i] - in_w[i, j], T, t_final, form)
    uncertify(cert)


def learn_partition(partition, eta: int, in_w: np.ndarray, log: np.ndarray, n_log: int, T: int, t_final: int,
                    failure: bool, w_start: float, w_trials: int, w_exponential: bool, form: int, ibuf: np.ndarray,
                    units_buf: np.ndarray, order: np.ndarray, keys: np.ndarray, rank: np.ndarray,
                    cert: np.ndarray) -> None:
    """Replay the trial's logged inputs through eq 4.6 (direct and indexed SOMs; nothing for the fixed
    partitions); compiled only (:func:`learn_partition_now` from Python).

    v_new = v_old + alpha(T) gamma(t_final) (x - v_old) f'   for every unit in N_s(T) (eq 4.5)

    (the step: ``som_step``). f' = 1 on failure and 0 on success: a successful trial changes
    nothing, so it is not replayed. Each step moves v toward x and never past it, so the
    weights stay within the range of the inputs. A direct map's index (``order``, ``keys``,
    ``rank``; :func:`~somrl.partition.search.index_units`) is kept up to date unit by unit, and its
    certificate (``cert``, :func:`nearest_unit_certified`) is charged with every move, so each
    replayed input finds the winner of the weights as they stand; the certificate is left invalid.
    """
    raise NotImplementedError("compiled only (numba)")


@overload(learn_partition, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _learn_partition_kind(partition, eta, in_w, log, n_log, T, t_final, failure, w_start, w_trials, w_exponential,
                          form, ibuf, units_buf, order, keys, rank, cert):
    cls = _kind(partition)
    if cls in (Fixed, Thresholds):
        def nothing(partition, eta, in_w, log, n_log, T, t_final, failure, w_start, w_trials, w_exponential, form,
                    ibuf, units_buf, order, keys, rank, cert):
            return None

        return nothing
    if cls is Direct:
        def direct(partition, eta, in_w, log, n_log, T, t_final, failure, w_start, w_trials, w_exponential, form,
                   ibuf, units_buf, order, keys, rank, cert):
            if not failure or t_final <= 0:
                return
            radius = radius_of_width(som_width(T, w_start, w_trials, w_exponential))
            _learn_direct(eta, in_w, log, n_log, T, t_final, radius, form, ibuf, units_buf, order, keys, rank, cert)

        return direct

    def indexed(partition, eta, in_w, log, n_log, T, t_final, failure, w_start, w_trials, w_exponential, form, ibuf,
                units_buf, order, keys, rank, cert):
        if not failure or t_final <= 0:
            return
        radius = radius_of_width(som_width(T, w_start, w_trials, w_exponential))
        _learn_indexed(eta, in_w, log, n_log, T, t_final, radius, form, cert)

    return indexed


@njit(cache=True, forceinline=False)
def learn_partition_now(partition, eta: int, in_w: np.ndarray, log: np.ndarray, n_log: int, T: int, t_final: int,
                        failure: bool, w_start: float, w_trials: int, w_exponential: bool, form: int, ibuf: np.ndarray,
                        units_buf: np.ndarray, order: np.ndarray, keys: np.ndarray, rank: np.ndarray,
                        cert: np.ndarray) -> None:
    """:func:`learn_partition`, from Python."""
    learn_partition(partition, eta, in_w, log, n_log, T, t_final, failure, w_start, w_trials, w_exponential, form,
                    ibuf, units_buf, order, keys, rank, cert)
