"""BOXES (D. Michie and R. A. Chambers, "BOXES: An experiment in adaptive control", Machine
Intelligence 2, 1968) on boxes: version 1's regions by default, or with ``boxes="task"`` the
task's own thresholds, on the cart-pole the 162 boxes of Barto, Sutton and Anderson (1983), who
ran BOXES on them (:class:`somrl.peers.base.BoxPeer`).

On the grid (``boxes="grid"``) its boxes are version 1's regions: the same function classifies
both (:func:`somrl.partition.boxes.fixed_region`, eq 4.1-4.2 on the grid of ``units`` equal
intervals per input), so an input exactly on a boundary between two boxes is in the lower one, as
it is version 1's, and an input beyond a bound is in the end box. The task's thresholds
(:func:`somrl.partition.boxes.threshold_region`) put a point on a threshold in the lower box too.

Each box keeps, for each action, a decayed count of its uses N and a decayed sum V of the values
of those uses; it takes the action of higher merit, the mean value shrunk towards the global mean
by a trust weight K (the original's "target" and K):

    merit(a) = (V_a + K * target) / (N_a + K),   target = V_global / N_global

What a use is worth (``merit``):

* ``"life"``, the original's measure: the time from the use to the end of the trial, the
  "life" that followed it, because the original task was to put off failure. A successful trial is
  worth ``success_life`` steps for every use (ours: 1000, longer than the tasks' trials), and the
  global value is the trial's length, or ``success_life``;
* ``"outcome"``: 1 for a use in a successful trial, 0 in a failed one, so the merit is an estimate of
  the chance of success after the action. A run learns nothing until its first success.

After each trial every count and sum decays by ``dk``, as in the original's ageing, and then the
trial's uses are added. Every decision counts as a use. Ties (an untried box) are broken by the
run's learner stream.

Where the rules differ from the original's
------------------------------------------
Measured on the 1983 cart-pole in docs/comparison.md ("The peers on the task they were published
on"; tests/test_peer_validation.py).

* **A use per step.** The original counts a use per entry into a box (the decision is made on
  entry and held until the state leaves it), its life from the entry to the failure; here every
  step is a decision and a use, so a box the state dwells in for n steps counts n uses, with the
  lives of each. Not forced by the truck (its steps could be grouped into entries alike).
* **Ties drawn afresh each step** from the learner stream (equal merits: an untried box, or equal
  counts), rather than once per entry. Not forced by the truck.
* **A success is worth ``success_life`` (1000) steps per use.** The original's trials ended only
  in failure; the truck's end at the goal, which must be worth something, so the truck forces a
  value. On the cart-pole a success is a trial that reached the trial cap (100,000 steps), so a
  use in it is worth less than one early in a long failed trial; this matters only after the
  first balanced trial, which the measures of docs/comparison.md end at.
* **The target** is the decayed mean life of the trials (or ``success_life``), the global merit
  itself; the original weights a global merit into its target with constants of its own, which
  the code does not have.
* **A run cap** (the task's ``run_cap``) cuts the trial in progress; the update counts it as a
  failed trial of that length, which changes nothing measured: the run ends there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

# fixed_region: the grid's boxes, which box_region calls (tests/test_regions.py follows the kernel to it)
from somrl.partition.boxes import box_count, box_region, fixed_centres, fixed_region  # noqa: F401
from somrl.peers.base import FRACTION, POSITIVE, POSITIVE_INTEGER, BoxPeer, one_of
from somrl.tasks.episode import RUNNING, SUCCESS, advance, begin_random, episode_arrays, plant_loop, run_over

__all__ = ["BoxesConfig", "run_boxes"]


@dataclass(frozen=True)
class BoxesConfig(BoxPeer):
    """BOXES's parameters.

    Attributes
    ----------
    units:
        Intervals per input with ``boxes="grid"``: the boxes are the ``units ** d`` regions of
        version 1 with as many units (:func:`somrl.partition.boxes.fixed_region`), boundaries
        included.
    boxes:
        The boxes: ``"grid"`` (default, ``units`` per input) or ``"task"``, the task's thresholds
        (the cart-pole's: the 1983 paper's 162 boxes; a truck task has none), see
        :class:`somrl.peers.base.BoxPeer`.
    trust:
        K, the weight of the global success rate in each box's merit (ours: 5 uses; the comparison's
        "as published" setting is the 1983 paper's 20, :attr:`published_fields`).
    decay:
        dk, the ageing of every count after each trial (0.99, the 1983 paper's DK).
    merit, success_life:
        What a use is worth (see the module docstring): ``"life"`` (default) or ``"outcome"``.
    learn:
        False freezes the counts (the "update disabled" control of the tests).
    """

    method: ClassVar[str] = "boxes"
    label: ClassVar[str] = "BOXES"
    published_fields: ClassVar[dict] = {"trust": 20.0, "decay": 0.99}
    """K 20 and DK 0.99, the values Barto, Sutton and Anderson (1983) ran BOXES with on the cart-pole (its
    defaults, K 5, are ours). ASE/ACE's defaults are the 1983 paper's; SARSA(lambda)'s are ours, as the
    method has no published setting for these tasks."""

    units: int = 6
    trust: float = 5.0
    decay: float = 0.99
    merit: str = "life"
    success_life: float = 1000.0
    boxes: str = "grid"
    learn: bool = True

    field_checks: ClassVar[dict] = BoxPeer.field_checks | {
        "merit": one_of(("life", "outcome"), "'life' or 'outcome'"),
        "success_life": POSITIVE, "units": POSITIVE_INTEGER, "trust": POSITIVE, "decay": FRACTION}

    def kernel_args(self) -> tuple:
        return (self.units, float(self.trust), float(self.decay), self.merit == "life", float(self.success_life))


@plant_loop(nogil=True)
def run_boxes(plant, lo, hi, thresholds, counts, eta, trust, dk, life, success_life, learn, rng_agent, rng_start,
              rng_sense, trials, success_out, length_out):
    """``trials`` trials of BOXES on ``plant`` (see the module docstring)."""
    tp, lengths, start_lo, start_hi = plant
    d = lo.shape[0]
    centres = np.empty((d, eta))  # version 1's weights: its regions are the grid's boxes
    fixed_centres(lo, hi, eta, centres)
    nb = box_count(centres, counts)
    uses_n = np.zeros((nb, 2))
    uses_v = np.zeros((nb, 2))
    used = np.zeros((nb, 2))
    used_t = np.zeros((nb, 2))  # the sum of the steps at which each box-action was used this trial
    g_n = 0.0
    g_s = 0.0
    state, true_inputs, inputs, values, mem = episode_arrays(tp, lengths, d)
    for trial in range(trials):
        if run_over(tp, mem, trial, success_out, length_out):
            break
        begin_random(tp, lengths, start_lo, start_hi, rng_start, values, state, true_inputs, inputs, mem, rng_sense)
        used[:] = 0.0
        used_t[:] = 0.0
        target = g_s / g_n if g_n > 0 else 0.0
        t = 0
        status = RUNNING
        while status == RUNNING:
            b = box_region(centres, thresholds, counts, inputs)
            m0 = (uses_v[b, 0] + trust * target) / (uses_n[b, 0] + trust)
            m1 = (uses_v[b, 1] + trust * target) / (uses_n[b, 1] + trust)
            if m1 > m0:
                a = 1
            elif m0 > m1:
                a = 0
            else:
                a = 1 if rng_agent.random() < 0.5 else 0
            used[b, a] += 1.0
            used_t[b, a] += t
            t += 1
            status = advance(tp, lengths, state, true_inputs, inputs, mem, a, t, rng_sense)
        ok = status == SUCCESS
        success_out[trial] = ok
        length_out[trial] = t
        if learn:
            for b in range(nb):
                for a in range(2):
                    if life:  # each use at step k (0-based) was followed by t - k steps, or a success
                        value = used[b, a] * success_life if ok else used[b, a] * t - used_t[b, a]
                    else:
                        value = used[b, a] if ok else 0.0
                    uses_n[b, a] = dk * uses_n[b, a] + used[b, a]
                    uses_v[b, a] = dk * uses_v[b, a] + value
            g_n = dk * g_n + 1.0
            g_s = dk * g_s + ((success_life if ok else t) if life else (1.0 if ok else 0.0))


BoxesConfig.kernel = staticmethod(run_boxes)
