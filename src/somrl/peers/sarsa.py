"""SARSA(lambda) with tile coding (R. S. Sutton and A. G. Barto, *Reinforcement Learning: An
Introduction*, 2nd ed., 2018: tile coding §9.5.4; SARSA(lambda) with binary features and
replacing traces, §12.7).

The inputs are covered by ``tilings`` grids of ``tiles`` tiles per input, each grid shifted by the
asymmetric displacement (1, 3, 5, ...) of §9.5.4: tiling k is shifted along input i by
``((k (2i + 1)) mod tilings) / tilings`` of a tile. Each grid has ``tiles + 1`` tiles per input, so
that every shifted grid covers the bounds. A state's features are one tile per tiling; Q(s, a) is
the sum of their weights for action a. The reward is 0 on every step and +1 or -1 at the end (the
terminal-only signal every method gets); gamma = 1 (episodic). Actions are epsilon-greedy, with
ties broken at random. The traces are replacing: the current tiles' trace is set to 1 for the
action taken and 0 for the other.

    delta = r + gamma Q(s', a') - Q(s, a)   (Q(s', .) = 0 at the end)
    theta += (alpha / tilings) delta e,   e <- gamma lambda e

The traces are kept sparse: a tile leaves the active list once its trace falls below 1e-6, which
changes no weight by more than alpha * 1e-6 per step.

The tile coder is ours (compiled, :func:`tile_features`), not a package's: the learner's whole
trial loop is compiled, and a Python tile coder called on every step would cost more than the
rest of the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from somrl.peers.base import FRACTION, NON_NEGATIVE, POSITIVE_INTEGER, CompiledPeer
from somrl.tasks.episode import RUNNING, SUCCESS, advance, begin_random, episode_arrays, plant_loop, run_over

__all__ = ["SarsaConfig", "run_sarsa", "tile_features", "n_features"]

TRACE_FLOOR = 1e-6


@dataclass(frozen=True)
class SarsaConfig(CompiledPeer):
    """SARSA(lambda)'s parameters (ours: the "as published" setting of the comparison; its tuned
    settings per task come from the shared tuning budget, :mod:`somrl.calibrate.tuning`).

    Attributes
    ----------
    tilings, tiles:
        Number of tilings, and tiles per input in each (8 and 8).
    alpha:
        Step size, divided among the tilings (0.5: each tile's weight moves by 0.5/8 of the error).
    lam:
        Trace decay lambda (0.9).
    epsilon:
        Exploration rate (0.05).
    gamma:
        Discount (1.0: episodic).
    learn:
        False freezes the weights (the "update disabled" control of the tests).
    """

    method: ClassVar[str] = "sarsa"
    label: ClassVar[str] = "SARSA(λ), tile coding"

    tilings: int = 8
    tiles: int = 8
    alpha: float = 0.5
    lam: float = 0.9
    epsilon: float = 0.05
    gamma: float = 1.0
    learn: bool = True

    field_checks: ClassVar[dict] = {"tilings": POSITIVE_INTEGER, "tiles": POSITIVE_INTEGER, "alpha": NON_NEGATIVE,
                                    "lam": FRACTION, "epsilon": FRACTION, "gamma": FRACTION}

    def kernel_args(self) -> tuple:
        return (self.tilings, self.tiles, float(self.alpha), float(self.lam), float(self.epsilon), float(self.gamma))


@njit(cache=True, forceinline=False)
def n_features(d: int, tilings: int, tiles: int) -> int:
    """Features of the tile coder: ``tilings * (tiles + 1) ** d``."""
    return tilings * (tiles + 1) ** d


@njit(cache=True, forceinline=True)
def tile_features(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, tilings: int, tiles: int, out: np.ndarray) -> None:
    """The active tile of each tiling for input ``x`` into ``out`` (flat feature indices)."""
    d = x.shape[0]
    per = (tiles + 1) ** d
    for k in range(tilings):
        idx = 0
        for i in range(d):
            width = (hi[i] - lo[i]) / tiles
            shift = ((k * (2 * i + 1)) % tilings) / tilings * width
            j = math.floor((x[i] - lo[i] + shift) / width)
            if j < 0:
                j = 0
            elif j > tiles:
                j = tiles
            idx = idx * (tiles + 1) + j
        out[k] = k * per + idx


@njit(cache=True, forceinline=True)
def _q(theta: np.ndarray, feats: np.ndarray, a: int) -> float:
    q = 0.0
    for k in range(feats.shape[0]):
        q += theta[feats[k], a]
    return q


@njit(cache=True, forceinline=True)
def _choose(theta: np.ndarray, feats: np.ndarray, epsilon: float, rng) -> int:
    if epsilon > 0.0 and rng.random() < epsilon:
        return 1 if rng.random() < 0.5 else 0
    q0 = _q(theta, feats, 0)
    q1 = _q(theta, feats, 1)
    if q1 > q0:
        return 1
    if q0 > q1:
        return 0
    return 1 if rng.random() < 0.5 else 0


@plant_loop(nogil=True)
def run_sarsa(plant, lo, hi, tilings, tiles, alpha, lam, epsilon, gamma, learn, rng_agent, rng_start, rng_sense,
              trials, success_out, length_out):
    """``trials`` trials of SARSA(lambda) on ``plant`` (see the module docstring)."""
    tp, lengths, start_lo, start_hi = plant
    d = lo.shape[0]
    nf = n_features(d, tilings, tiles)
    theta = np.zeros((nf, 2))
    trace = np.zeros((nf, 2))
    active = np.zeros(nf, dtype=np.int64)
    is_active = np.zeros(nf, dtype=np.bool_)
    feats = np.zeros(tilings, dtype=np.int64)
    feats_next = np.zeros(tilings, dtype=np.int64)
    step = alpha / tilings
    state, true_inputs, inputs, values, mem = episode_arrays(tp, lengths, d)
    for trial in range(trials):
        if run_over(tp, mem, trial, success_out, length_out):
            break
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        n_active = 0
        tile_features(inputs, lo, hi, tilings, tiles, feats)
        a = _choose(theta, feats, epsilon, rng_agent)
        t = 0
        status = RUNNING
        while status == RUNNING:
            for k in range(tilings):  # replacing traces, the other action's cleared
                f = feats[k]
                trace[f, a] = 1.0
                trace[f, 1 - a] = 0.0
                if not is_active[f]:
                    is_active[f] = True
                    active[n_active] = f
                    n_active += 1
            q_sa = _q(theta, feats, a)
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, a, t, rng_sense)
            if status == RUNNING:
                tile_features(inputs, lo, hi, tilings, tiles, feats_next)
                a_next = _choose(theta, feats_next, epsilon, rng_agent)
                delta = gamma * _q(theta, feats_next, a_next) - q_sa
            else:
                delta = (1.0 if status == SUCCESS else -1.0) - q_sa
                a_next = 0
            if learn:
                for j in range(n_active):
                    f = active[j]
                    theta[f, 0] += step * delta * trace[f, 0]
                    theta[f, 1] += step * delta * trace[f, 1]
            keep = 0
            for j in range(n_active):
                f = active[j]
                trace[f, 0] *= gamma * lam
                trace[f, 1] *= gamma * lam
                if trace[f, 0] < TRACE_FLOOR and trace[f, 1] < TRACE_FLOOR:
                    trace[f, 0] = 0.0
                    trace[f, 1] = 0.0
                    is_active[f] = False
                else:
                    active[keep] = f
                    keep += 1
            n_active = keep
            for k in range(tilings):
                feats[k] = feats_next[k]
            a = a_next
        for j in range(n_active):  # the trial is over: clear the traces
            f = active[j]
            trace[f, 0] = 0.0
            trace[f, 1] = 0.0
            is_active[f] = False
        success_out[trial] = status == SUCCESS
        length_out[trial] = t


SarsaConfig.kernel = staticmethod(run_sarsa)
