"""The learning system's configuration: every parameter, with its thesis source.

The six versions of Table 5.1 are two switches on one system::

                       individual    cooperative      (response learning, §4.1.3 / §4.3)
    fixed   (§4.1.1)       1              2
    direct  (§4.2.1)       3              4
    indexed (§4.2.3)       5              6

Parameters the thesis does not state (thesis README, gap 1) are marked **ours**. Their
defaults (saturation 4 x base, L = 250, output weights U(-0.1, 0.1), W(1) = 4 falling to 0 at
trial 50) come from a first search against Tables 5.2-5.3: a random search and one-at-a-time
refinement over these five parameters, one set for all versions and sizes, scored by the mean
absolute deviation (MAD) from the thesis over cases 1-2 at 4, 6, 8 and 10 units (48 cells,
10 runs per cell, seeds 1000+). It reached a MAD of 13.0 points (10.4 case 1, 15.7 case 2);
the previous guesses (L = 20, U(-1, 1), whole-map W(1) over 100 trials) scored 32.9. The
half-life mattered most (longer was better up to the 300 tried), then a small initial
output range and a small initial SOM width. The full calibration is documented in
docs/calibration.md once done.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

__all__ = ["LearnerConfig", "PARTITIONS", "FIXED", "DIRECT", "INDEXED", "KernelParams", "version_number"]

FIXED, DIRECT, INDEXED = 0, 1, 2
PARTITIONS = ("fixed", "direct", "indexed")
RESPONSES = ("individual", "cooperative")


def version_number(partition: str, response: str) -> int:
    """Table 5.1 numbering: ``version_number("indexed", "cooperative") == 6``."""
    return 2 * PARTITIONS.index(partition) + RESPONSES.index(response) + 1


class KernelParams(NamedTuple):
    """The configuration as the compiled kernels take it (plain numbers only)."""

    d: int
    eta: int
    n_units: int
    partition: int
    cooperative: bool
    base: float
    saturation: float
    half_life: int
    exact_decay: bool
    fire_on_entry: bool
    output_init: float
    som_grid_init: bool
    som_width_exponential: bool
    som_width_start: float
    som_width_trials: int
    coop_width: int
    coop_trials: int
    staircase: bool
    log_length: int


def _int(name: str, value, lo: int, allowed: str) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ValueError(f"{name}: must be {allowed}, got {value!r}")


def _pos(name: str, value, allowed: str = "a finite number > 0") -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{name}: must be {allowed}, got {value!r}")


@dataclass(frozen=True)
class LearnerConfig:
    """Every parameter of the learning system.

    Attributes
    ----------
    version:
        1-6, Table 5.1 (see the module docstring). Partitioning = ``("fixed", "direct",
        "indexed")[(version - 1) // 2]``; cooperative response learning for even versions.
    units:
        eta, units per input dimension (§5.1: 2-10). The output network has eta**d units;
        a direct SOM has eta**d units, the indexed SOMs d maps of eta units.
    base_eligibility:
        **Ours.** Eligibility added when an output unit fires (§4.1.3 "base eligibility value").
    saturation:
        **Ours.** Cap of the saturating trace (§4.1.3 "saturation value"), >= base.
    half_life:
        **Ours.** L, steps for the eligibility to fall by half (§6.3.3). Integer, as eq 6.3
        takes ``n mod L``.
    decay:
        ``"half-life"``: the thesis's lazy approximation, eq 6.2-6.3 (only the firing unit is
        touched per step); ``"exact"``: the exponential decay 2**(-n/L) it approximates.
    fire_on:
        When a firing adds eligibility (the text says a unit fires when "selected by the
        winning unit"; it does not say whether staying in a region fires again):
        ``"every-step"`` (default, **ours**): each step the unit is selected;
        ``"entry"``: only on the step the selection moves to it from another unit.
    output_init:
        **Ours.** Initial output weights are U(-output_init, output_init) (§4.1.3 "a random value").
    som_width_start:
        **Ours.** W(1), the SOM neighbourhood width on trial 1 (eq 4.5); ``None``: 2(eta - 1),
        the whole map (the largest width the text names, §4.2).
    som_width_trials:
        **Ours.** W(T) falls from ``som_width_start`` at T = 1 to 0 at T = ``som_width_trials``
        and stays 0 ("starts large and subsequently decreasing", §4.2); the neighbourhood holds
        the units within floor(W(T)/2) in lattice distance.
    som_width_shape:
        **Ours.** ``"linear"`` (default): W(T) = W(1) (1 - (T-1)/(som_width_trials-1));
        ``"exponential"``: W(T) = W(1) 2^(-5 (T-1)/(som_width_trials-1)) (W(1)/32 at the end), then 0.
    som_init:
        ``"random"`` (default): SOM weights uniformly random within the input bounds (Figure 4.9);
        ``"grid"``: the fixed partition's region centres (an ordered start, for comparison).
    coop_width:
        Neighbourhood width of cooperative response learning, 2 (§4.3.1).
    coop_trials:
        Cooperation runs for trials T <= coop_trials, 250 (§4.3.1, §6.2.9), width 0 after.
    schedule:
        ``"smooth"``: sigma(T) = 1/(1 + (T-1)/10) (eq 4.4), beta(T) = 1/(2 + (T-1)/10) (eq 4.11);
        ``"staircase"``: the integer implementation of §4.1.3 ("dividing e by 1 for the first 10
        trials, by 2 for the second 10, ..."), i.e. (T-1)//10, for both.
    log_length:
        States logged per trial for partition learning, 1000 (§6.2). Longer trials replay
        their first ``log_length`` states; gamma still uses the trial's length (eq 4.8).

    Fixed readings, not parameters: alpha(T) = 1/T (eq 4.7); gamma = min(1, 2/t_final) (eq 4.8,
    with the text's 0 <= gamma <= 1); f' = 1 on failure, 0 on success (§4.2.1), so a successful
    trial leaves the partition unchanged; f = +1/-1 (eq 4.3); sign(0) = -1 in eq 4.3, so a zero
    weight (which acts "left", §4.1.3) keeps learning; the SOM weights start uniformly random
    within the input bounds (Figure 4.9); eq 4.10 updates all units at once from the weights
    after eq 4.3; winners by Manhattan distance, ties to the lowest label (eq 4.1-4.2).
    """

    version: int = 6
    units: int = 6
    base_eligibility: float = 1.0
    saturation: float = 4.0
    half_life: int = 250
    decay: Literal["half-life", "exact"] = "half-life"
    fire_on: Literal["every-step", "entry"] = "every-step"
    output_init: float = 0.1
    som_width_start: float | None = 4.0
    som_width_trials: int = 50
    som_width_shape: Literal["linear", "exponential"] = "linear"
    som_init: Literal["random", "grid"] = "random"
    coop_width: int = 2
    coop_trials: int = 250
    schedule: Literal["smooth", "staircase"] = "smooth"
    log_length: int = 1000

    def __post_init__(self) -> None:
        if isinstance(self.version, bool) or self.version not in (1, 2, 3, 4, 5, 6):
            raise ValueError(f"version: must be an integer 1-6 (Table 5.1), got {self.version!r}")
        _int("units", self.units, 2, "an integer >= 2")
        _pos("base_eligibility", self.base_eligibility)
        _pos("saturation", self.saturation)
        if self.saturation < self.base_eligibility:
            raise ValueError(
                f"saturation: must be >= base_eligibility ({self.base_eligibility}), got {self.saturation!r}"
            )
        _int("half_life", self.half_life, 1, "an integer >= 1 (steps)")
        if self.decay not in ("half-life", "exact"):
            raise ValueError(f"decay: must be 'half-life' or 'exact', got {self.decay!r}")
        if self.fire_on not in ("every-step", "entry"):
            raise ValueError(f"fire_on: must be 'every-step' or 'entry', got {self.fire_on!r}")
        _pos("output_init", self.output_init)
        if self.som_width_start is not None:
            if isinstance(self.som_width_start, bool) or not isinstance(self.som_width_start, (int, float)) \
                    or not math.isfinite(self.som_width_start) or self.som_width_start < 0:
                raise ValueError(f"som_width_start: must be a finite number >= 0 or None, got {self.som_width_start!r}")
        _int("som_width_trials", self.som_width_trials, 1, "an integer >= 1 (trials)")
        if self.som_width_shape not in ("linear", "exponential"):
            raise ValueError(f"som_width_shape: must be 'linear' or 'exponential', got {self.som_width_shape!r}")
        if self.som_init not in ("random", "grid"):
            raise ValueError(f"som_init: must be 'random' or 'grid', got {self.som_init!r}")
        _int("coop_width", self.coop_width, 0, "an integer >= 0")
        _int("coop_trials", self.coop_trials, 0, "an integer >= 0 (trials)")
        if self.schedule not in ("smooth", "staircase"):
            raise ValueError(f"schedule: must be 'smooth' or 'staircase', got {self.schedule!r}")
        _int("log_length", self.log_length, 1, "an integer >= 1 (states)")

    @property
    def partition(self) -> str:
        return PARTITIONS[(self.version - 1) // 2]

    @property
    def response(self) -> str:
        return RESPONSES[(self.version - 1) % 2]

    @property
    def cooperative(self) -> bool:
        return self.version % 2 == 0

    def replace(self, **changes) -> LearnerConfig:
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> LearnerConfig:
        if not isinstance(data, dict):
            raise ValueError(f"config: must be a mapping of LearnerConfig fields, got {type(data).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(data) - names
        if unknown:
            raise ValueError(f"config: unknown field(s) {sorted(unknown)}; allowed: {', '.join(sorted(names))}")
        return cls(**data)

    def kernel_params(self, d: int) -> KernelParams:
        """The configuration for input dimension ``d`` as the compiled kernels take it."""
        _int("d", d, 1, "an integer >= 1 (input dimension)")
        eta = self.units
        w0 = 2.0 * (eta - 1) if self.som_width_start is None else float(self.som_width_start)
        return KernelParams(
            d=d,
            eta=eta,
            n_units=eta**d,
            partition=PARTITIONS.index(self.partition),
            cooperative=self.cooperative,
            base=float(self.base_eligibility),
            saturation=float(self.saturation),
            half_life=int(self.half_life),
            exact_decay=self.decay == "exact",
            fire_on_entry=self.fire_on == "entry",
            output_init=float(self.output_init),
            som_grid_init=self.som_init == "grid",
            som_width_exponential=self.som_width_shape == "exponential",
            som_width_start=w0,
            som_width_trials=int(self.som_width_trials),
            coop_width=int(self.coop_width),
            coop_trials=int(self.coop_trials),
            staircase=self.schedule == "staircase",
            log_length=int(self.log_length),
        )
