"""ASE/ACE (A. G. Barto, R. S. Sutton and C. W. Anderson, "Neuronlike adaptive elements that can
solve difficult learning control problems", IEEE Trans. SMC 13(5), 1983) on boxes: version 1's
regions by default (:func:`somrl.partition.boxes.fixed_region`, as BOXES's), or with
``boxes="task"`` the task's own thresholds, on the cart-pole the paper's 162 boxes
(:func:`somrl.partition.boxes.threshold_region`; :class:`somrl.peers.base.BoxPeer`).

The associative search element (ASE) chooses the action from its weight in the current box plus
Gaussian noise; the adaptive critic element (ACE) learns a prediction p of the outcome and turns
the terminal signal into an internal reinforcement at every step. With x the current box's
indicator, y = +1 (hard right) or -1 (hard left), and the paper's parameters:

    y(t)    = +1 if w . x(t) + noise(t) >= 0 else -1,  noise ~ N(0, sigma^2)
    p(t)    = v . x(t)  (0 once the trial has ended)
    r^(t)   = r(t) + gamma p(t) - p(t - 1)        r = +1 on success, -1 on failure, else 0
    w      += alpha r^ e,      e <- delta e + (1 - delta) y x
    v      += beta r^ xbar,    xbar <- lambda xbar + (1 - lambda) x

(alpha = 1000, beta = 0.5, gamma = 0.95, delta = 0.9, lambda = 0.8, sigma = 0.01, as published;
the paper's task signalled only failure, and here success gives +1.) Every box's traces decay
on every step, which is the cost the thesis avoided (§6.3.3). The traces are cleared at each
trial's start; the weights carry over. Each step follows the order of the authors' published
pole-balancing program: act, update the traces of the current box, step the plant, compute r^
and update every weight, then decay every trace.

Where the rules differ from the paper's and its program's
-------------------------------------------------------------
Measured on the paper's cart-pole with its boxes and parameters in docs/comparison.md ("The
peers on the task they were published on"; tests/test_peer_validation.py).

* **Success gives r = +1** (and p = 0), ending the trial. The paper's task had no success: its
  program stopped a run once a trial balanced for 100,000 steps, with no update. The truck forces
  it (its trials end at the goal and the learner must be told); on the cart-pole it happens only
  at the trial cap, after the first balanced trial, which the paper's measures end at.
* **p(t - 1) is the prediction as it was computed at t - 1**, before that step's update of v, as
  eqs (4)-(5) read (p(t) = sum_i v_i(t) x_i(t)). The program, in the translation that circulates,
  reads v of the previous box afresh after the update, so that both predictions in r^ use one v.
  Not forced by the truck; the two differ by beta r^ xbar of that box, one step's change.
* **The noise** is the paper's Gaussian of sigma = 0.01 on a hard threshold. The circulating
  translation of the program draws the action from a logistic of w instead (push right with
  probability 1 / (1 + exp(-w))), and adds (1 - delta)(y - 1/2) to e with y in {0, 1}, half of the
  paper's (1 - delta) y with y = ±1. Ours is the paper's.
* **A point on a threshold** is in the lower box (:func:`somrl.partition.boxes.threshold_region`,
  as the grid's boundary points); the program's tests (``x < t``) put it in the upper one. The
  zero start state has theta on the 0 deg threshold, so its box is (-1, 0] deg, not [0, 1) deg: the
  plant is symmetric under mirroring, so the runs' statistics are the same.
* **A run cap** (the task's ``run_cap``) cuts the trial in progress; the update counts the cut as a
  failure (r = -1), which changes nothing measured: the run ends there.
* **Friction**: the task has the paper's mu_c and mu_p, which the program leaves out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

# fixed_region: the grid's boxes, which box_region calls (tests/test_regions.py follows the kernel to it)
from somrl.partition.boxes import box_count, box_region, fixed_centres, fixed_region  # noqa: F401
from somrl.peers.base import FRACTION, NON_NEGATIVE, POSITIVE_INTEGER, BoxPeer
from somrl.tasks.episode import RUNNING, SUCCESS, advance, begin_random, episode_arrays, plant_loop, run_over

__all__ = ["AseAceConfig", "run_ase_ace"]


@dataclass(frozen=True)
class AseAceConfig(BoxPeer):
    """ASE/ACE's parameters (the 1983 paper's values by default).

    Attributes
    ----------
    units:
        Intervals per input (``units ** d`` boxes, version 1's regions with as many units), with
        ``boxes="grid"``.
    boxes:
        The boxes: ``"grid"`` (default, ``units`` per input) or ``"task"``, the task's thresholds
        (the cart-pole's: the paper's 162 boxes; a truck task has none), see
        :class:`somrl.peers.base.BoxPeer`.
    alpha, beta:
        The ASE's and the ACE's learning rates (1000 and 0.5).
    gamma:
        The ACE's discount (0.95).
    delta, lam:
        The decay of the ASE's eligibility and of the ACE's trace (0.9 and 0.8).
    sigma:
        Standard deviation of the ASE's noise (0.01).
    learn:
        False freezes both weight vectors (the "update disabled" control of the tests).
    """

    method: ClassVar[str] = "ase-ace"
    label: ClassVar[str] = "ASE/ACE"

    units: int = 6
    alpha: float = 1000.0
    beta: float = 0.5
    gamma: float = 0.95
    delta: float = 0.9
    lam: float = 0.8
    sigma: float = 0.01
    boxes: str = "grid"
    learn: bool = True

    field_checks: ClassVar[dict] = BoxPeer.field_checks | {
        "units": POSITIVE_INTEGER, "alpha": NON_NEGATIVE, "beta": NON_NEGATIVE, "sigma": NON_NEGATIVE,
        "gamma": FRACTION, "delta": FRACTION, "lam": FRACTION}

    def kernel_args(self) -> tuple:
        return (self.units, float(self.alpha), float(self.beta), float(self.gamma), float(self.delta),
                float(self.lam), float(self.sigma))


@plant_loop(nogil=True)
def run_ase_ace(plant, lo, hi, thresholds, counts, eta, alpha, beta, gamma, delta, lam, sigma, learn, rng_agent,
                rng_start, rng_sense, trials, success_out, length_out):
    """``trials`` trials of ASE/ACE on ``plant`` (see the module docstring)."""
    tp, lengths, start_lo, start_hi = plant
    d = lo.shape[0]
    centres = np.empty((d, eta))  # version 1's weights: its regions are the grid's boxes
    fixed_centres(lo, hi, eta, centres)
    nb = box_count(centres, counts)
    w = np.zeros(nb)
    v = np.zeros(nb)
    e = np.zeros(nb)
    xbar = np.zeros(nb)
    state, true_inputs, inputs, values, mem = episode_arrays(tp, lengths, d)
    for trial in range(trials):
        if run_over(tp, mem, trial, success_out, length_out):
            break
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        e[:] = 0.0
        xbar[:] = 0.0
        b = box_region(centres, thresholds, counts, inputs)
        p_old = v[b]
        t = 0
        status = RUNNING
        while status == RUNNING:
            y = 1.0 if w[b] + sigma * rng_agent.standard_normal() >= 0.0 else -1.0
            e[b] += (1.0 - delta) * y
            xbar[b] += 1.0 - lam
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, 1 if y > 0 else 0, t, rng_sense)
            if status == RUNNING:
                r = 0.0
                b = box_region(centres, thresholds, counts, inputs)
                p = v[b]
            else:
                r = 1.0 if status == SUCCESS else -1.0
                p = 0.0
            rhat = r + gamma * p - p_old
            if learn:
                for i in range(nb):
                    w[i] += alpha * rhat * e[i]
                    v[i] += beta * rhat * xbar[i]
            for i in range(nb):
                e[i] *= delta
                xbar[i] *= lam
            p_old = p
        success_out[trial] = status == SUCCESS
        length_out[trial] = t


AseAceConfig.kernel = staticmethod(run_ase_ace)
