"""The trial-end critic: the feedback f of eq 4.3 from a trial's outcome and its measure.

The thesis's critic is the task itself: f = +1 when the task signals success, -1 on failure
(§4.1.3). On a task whose early trials all fail -- a pole to balance, where "the critic [only
provides] feedback (signal failure) when the pole falls" (§2.1.3) -- that f is always -1 and eq
4.3 only ever punishes. The *relative* critic (``LearnerConfig.critic = "relative"``, ours) also
says +1 when a trial did better than the recent ones: its *measure* (a survival task's length, the
truck's nearness to the goal; :func:`somrl.tasks.episode.trial_measure`) beats a baseline of the trials
before it. The *measure* critic (``critic = "measure"``, ours) says +1 only then: a success of
itself earns nothing, so that on a goal task whose trials all reach the goal a sooner arrival (a
higher return) still tells good trials from bad ones. The parameters, their sources and the rules
for the first trial and for ties are documented on :class:`somrl.learner.LearnerConfig` (``critic*``).

The critic's memory is one array of the system's words, ``baseline``: the last K measures (a
ring, the mean baseline) or the one baseline value (the exponential one), plus a count of the
measures seen in the system's counters. It is written once, for both arithmetics
(:mod:`somrl.arithmetic`): integer systems compare with the mean exactly (K m > the sum) and move the
exponential baseline by a truncating division.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from somrl.arithmetic import narrow_word, read_measure, tdiv, widen
from somrl.codes import CRITIC_MEASURE, CRITIC_TASK

__all__ = ["feedback"]


@njit(cache=True, forceinline=False)
def feedback(critic: int, exponential: bool, divisor, graded: bool, scale, word_lo: int, word_hi: int,
             baseline: np.ndarray, n_measured: int, success: bool, measure: float):
    """``(f, f_scale)``: eq 4.3's feedback is ``f / f_scale``, in [-1, 1], for a trial that ended in
    ``success`` (or not) with ``measure`` (the task's measure of it), after ``n_measured`` earlier
    trials entered the relative critic's ``baseline``.

    ``critic == CRITIC_TASK``: (+1 or -1, 1), the task's outcome, and ``baseline`` is untouched.
    Otherwise the trial is compared with the baseline of the trials before it and then joins it;
    the caller adds one to its count of measured trials. Binary: ``(+1, 1)`` on success or when
    better, else ``(-1, 1)``. Graded: ``(scale, scale)`` on success, else ``(clip(m - b, -scale,
    scale), scale)``. ``critic == CRITIC_MEASURE``: the same with every trial read as not
    successful, so that only the measure counts. The first trial (no baseline) gets the task's f.
    """
    task_f = 1 if success else -1
    if critic == CRITIC_TASK:
        return task_f, 1
    if critic == CRITIC_MEASURE and n_measured > 0:  # a success earns nothing of itself: its measure shows it
        success = False
    m = read_measure(measure, baseline[0], word_lo, word_hi)
    k = baseline.shape[0]
    better = False
    diff = m - m  # a zero of the measure's wide type
    if n_measured > 0:
        if exponential:
            b = widen(baseline[0])
            better = m > b
            diff = m - b
        else:
            count = min(k, n_measured)
            oldest = 0 if n_measured < k else n_measured % k
            total = widen(baseline[0]) - widen(baseline[0])
            for j in range(count):  # oldest first: the sum of the measures in the order they came
                total += baseline[(oldest + j) % k]
            better = m * count > total  # m > the mean, exactly in integers
            diff = tdiv(m * count - total, count)
    # the trial joins the baseline
    if exponential:
        if n_measured == 0:
            baseline[0] = m
        else:
            b = widen(baseline[0])
            baseline[0] = narrow_word(b + tdiv(m - b, divisor), word_lo, word_hi, False)
    else:
        baseline[n_measured % k] = m
    if not graded:
        if success or better:
            return 1, 1
        return -1, 1
    if success:
        return scale, scale
    if n_measured == 0:
        return -scale, scale
    if diff > scale:
        diff = scale
    elif diff < -scale:
        diff = -scale
    return diff, scale
