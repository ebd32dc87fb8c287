"""The integer codes by which the compiled kernels and the C export take the configuration's readings.

The names (``LearnerConfig.sign_zero``, ``LearnerConfig.som_update``) are what users write; each
maps to one code here, by name, never by its position in a tuple. No numba: the configuration
imports this module.
"""

from __future__ import annotations

from typing import NamedTuple

from somrl.thesis import DIRECT, FIXED, INDEXED

__all__ = ["SIGN_NEGATIVE", "SIGN_ZERO", "SIGN_POSITIVE", "SIGN_ZERO_CODES",
           "SOM_JOINT", "SOM_ALPHA_FIRST", "SOM_GAMMA_FIRST", "SOM_UPDATE_CODES",
           "THRESHOLDS", "Fixed", "Direct", "Indexed", "Thresholds", "KINDS", "kind_of", "word_range",
           "CRITIC_TASK", "CRITIC_RELATIVE", "CRITIC_MEASURE", "CRITIC_CODES", "BASELINE_MEAN", "BASELINE_EXPONENTIAL", "BASELINE_CODES"]

SIGN_NEGATIVE, SIGN_ZERO, SIGN_POSITIVE = 0, 1, 2
"""sign(0) in eq 4.3 (``LearnerConfig.sign_zero``): -1, the literal 0, or +1."""

SIGN_ZERO_CODES: dict[str, int] = {"negative": SIGN_NEGATIVE, "zero": SIGN_ZERO, "positive": SIGN_POSITIVE}

SOM_JOINT, SOM_ALPHA_FIRST, SOM_GAMMA_FIRST = 0, 1, 2
"""The integer forms of eq 4.6's step alpha(T) gamma(t_final) (x - v) (``LearnerConfig.som_update``):
``2(x - v) div (T t_final)``, ``2((x - v) div T) div t_final`` and ``2((x - v) div t_final) div T``."""

SOM_UPDATE_CODES: dict[str, int] = {"joint": SOM_JOINT, "alpha-first": SOM_ALPHA_FIRST,
                                    "gamma-first": SOM_GAMMA_FIRST}

THRESHOLDS = 3
"""The kernels' code of the fixed partition on a task's own thresholds (a ``LearnerConfig`` of
versions 1-2 with ``boxes="task"``), beside Table 5.1's partitions 0-2 (:data:`somrl.thesis.FIXED`,
``DIRECT``, ``INDEXED``): the input weights are the thresholds (d, kmax) in the system's units,
classified by :func:`somrl.partition.boxes.threshold_region`, and never learned.

A partition's code is also a *kind*, a class of its own (:data:`KINDS`), which ``KernelParams.partition``
holds: the compiled kernels resolve their partition by its class (:mod:`somrl.partition.som`)."""


class Fixed(NamedTuple):
    """The fixed uniform regions (§4.1.1, versions 1 and 2)."""

    code: int


class Direct(NamedTuple):
    """One d-dimensional SOM (§4.2.1, versions 3 and 4)."""

    code: int


class Indexed(NamedTuple):
    """d one-dimensional SOMs (§4.2.3, versions 5 and 6)."""

    code: int


class Thresholds(NamedTuple):
    """A task's own thresholds, fixed (versions 1 and 2 with ``boxes="task"``)."""

    code: int


KINDS = {FIXED: Fixed(FIXED), DIRECT: Direct(DIRECT), INDEXED: Indexed(INDEXED), THRESHOLDS: Thresholds(THRESHOLDS)}
"""The partition kinds by their code (:data:`somrl.thesis.PARTITIONS`' index, :data:`THRESHOLDS`)."""


def kind_of(code: int):
    """The partition kind of a code."""
    return KINDS[int(code)]

CRITIC_TASK, CRITIC_RELATIVE, CRITIC_MEASURE = 0, 1, 2
"""Where eq 4.3's feedback f comes from (``LearnerConfig.critic``): the task's success or failure
(the thesis's rule); a success, or the trial's measure against a baseline of recent trials (ours);
or the measure against the baseline alone, a success included (ours)."""

CRITIC_CODES: dict[str, int] = {"task": CRITIC_TASK, "relative": CRITIC_RELATIVE, "measure": CRITIC_MEASURE}

BASELINE_MEAN, BASELINE_EXPONENTIAL = 0, 1
"""The relative critic's baseline (``LearnerConfig.critic_baseline``): the mean of the last K trials'
measures, or their exponential average with a half-life in trials."""

BASELINE_CODES: dict[str, int] = {"mean": BASELINE_MEAN, "exponential": BASELINE_EXPONENTIAL}


def word_range(bits: int) -> tuple[int, int]:
    """The range of a signed two's-complement word of ``bits`` bits."""
    return -(1 << (bits - 1)), (1 << (bits - 1)) - 1
