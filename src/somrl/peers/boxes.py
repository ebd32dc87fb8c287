"""BOXES (D. Michie and R. A. Chambers, "BOXES: An experiment in adaptive control", Machine
Intelligence 2, 1968) on the fixed partition.

Each box keeps, for each action, a decayed count of its uses and a decayed measure of how the
trials that used it went; it takes the action of higher merit. In the original, the measure is
the "life" after a use, the time until the pole fell, because the task was to avoid failure. Here
a trial ends in success or failure, so the measure is the trial's outcome. The merit of action a in
a box is the estimated probability of success after using it, shrunk towards the global success
rate by a trust weight K (the original's "target" and K, ours here):

    merit(a) = (S_a + K * target) / (N_a + K),   target = S_global / N_global

After each trial every count decays by ``dk``, as in the original's ageing, and then each box-action
used u times during the trial adds u to N and u * success to S. Every decision counts as a use.
Ties (an untried box) are broken by the run's learner stream.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from somrl.peers.base import PeerConfig, box_index, check_fraction, check_positive
from somrl.tasks.episode import advance, begin_random
from somrl.tasks.kernels import RUNNING, SUCCESS

__all__ = ["BoxesConfig", "run_boxes"]


@dataclass(frozen=True)
class BoxesConfig(PeerConfig):
    """BOXES's parameters.

    Attributes
    ----------
    units:
        Intervals per input (the boxes are ``units ** d``; the same grid as version 1's).
    trust:
        K, the weight of the global success rate in each box's merit (ours: 5 uses).
    decay:
        dk, the ageing of every count after each trial (ours: 0.99).
    learn:
        False freezes the counts (the "update disabled" control of the tests).
    """

    method: ClassVar[str] = "boxes"
    label: ClassVar[str] = "BOXES"

    units: int = 6
    trust: float = 5.0
    decay: float = 0.99
    learn: bool = True

    def __post_init__(self) -> None:
        check_positive("units", self.units, integer=True)
        check_positive("trust", self.trust)
        check_fraction("decay", self.decay)

    def prepare(self, task):
        b = task.input_bounds
        return task.kernel_params(), b[:, 0].copy(), b[:, 1].copy()

    def run_one(self, prepared, seed: int, run: int, trials: int, success_row, length_row) -> None:
        from somrl.runner.seeds import generators

        plant, lo, hi = prepared
        rng_agent, rng_start, rng_sense = generators(seed, run)
        run_boxes(plant, lo, hi, self.units, float(self.trust), float(self.decay), bool(self.learn), rng_agent,
                  rng_start, rng_sense, trials, success_row, length_row)


@njit(cache=True, nogil=True)
def run_boxes(plant, lo, hi, eta, trust, dk, learn, rng_agent, rng_start, rng_sense, trials, success_out,
              length_out):
    """``trials`` trials of BOXES on ``plant`` (see the module docstring)."""
    tp, lengths, start_lo, start_hi = plant
    d = start_lo.shape[0] - 1
    nb = eta ** d
    uses_n = np.zeros((nb, 2))
    uses_s = np.zeros((nb, 2))
    used = np.zeros((nb, 2))
    g_n = 0.0
    g_s = 0.0
    state = np.zeros(lengths.shape[0] + 2)
    true_inputs = np.zeros(d)
    inputs = np.zeros(d)
    values = np.zeros(d + 1)
    mem = np.zeros(d)
    for trial in range(trials):
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        used[:] = 0.0
        target = g_s / g_n if g_n > 0 else 0.5
        t = 0
        status = RUNNING
        while status == RUNNING:
            b = box_index(inputs, lo, hi, eta)
            m0 = (uses_s[b, 0] + trust * target) / (uses_n[b, 0] + trust)
            m1 = (uses_s[b, 1] + trust * target) / (uses_n[b, 1] + trust)
            if m1 > m0:
                a = 1
            elif m0 > m1:
                a = 0
            else:
                a = 1 if rng_agent.random() < 0.5 else 0
            used[b, a] += 1.0
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, a, t, rng_sense)
        ok = status == SUCCESS
        success_out[trial] = ok
        length_out[trial] = t
        if learn:
            s = 1.0 if ok else 0.0
            for b in range(nb):
                for a in range(2):
                    uses_n[b, a] = dk * uses_n[b, a] + used[b, a]
                    uses_s[b, a] = dk * uses_s[b, a] + used[b, a] * s
            g_n = dk * g_n + 1.0
            g_s = dk * g_s + s
