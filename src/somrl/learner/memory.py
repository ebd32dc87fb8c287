"""What a learning system needs on a microcontroller: its memory in bytes and its work in operations
(Table 6.1, §6.2, §6.3.3).

The memory is counted from the arrays the system actually allocates (:func:`somrl.learner.system.allocate`),
at the sizes the robot build stores them: weights, eligibilities and logged inputs in words of
``word_size`` bits (16 on the Handyboard, whose Interactive C ``int`` is 16 bits), last-firing times and
unit labels in 16-bit words (a trial is far shorter than 65,536 steps and no network here has more than
32,767 units). Only what the learner must keep is counted:

* input weights: d eta for fixed and indexed partitions (the thesis's rectangular regions, Table 6.1),
  eta^d d for a direct map;
* output weights, eligibilities and last-firing times: eta^d each;
* the list of units fired this trial (eq 4.3 updates only those): eta^d;
* the state log (direct and indexed partitions only): ``log_length`` rows of d inputs;
* cooperation's copy of the output weights (eq 4.10 updates every unit from the old weights): eta^d;
* the relative critic's baseline (``LearnerConfig.critic``, :mod:`somrl.response.critic`): one word for
  the exponential baseline, K for the mean of the last K trials; none with the task's critic.

Not counted, because a microcontroller build does without them: the direct map's search index
(:mod:`somrl.partition.kernels`; a plain scan finds the same winner) and the neighbourhood scratch of
the compiled kernels (a C loop walks a neighbourhood without storing it).

The work is counted in the operations the thesis's Table 6.1 orders: per time step, the distance
terms of classification (eq 4.1: one |w - x| per input weight visited by a plain scan) and the
constant work of firing (eq 6.2-6.3); at the end of a trial, the weight updates of partition learning
(eq 4.6: per logged state, one classification plus d per unit in the neighbourhood), of response
learning (eq 4.3: one per unit fired) and of cooperation (eq 4.10: one neighbourhood sum per unit).
"""

from __future__ import annotations

from dataclasses import dataclass

from somrl.learner.config import DIRECT, FIXED, LearnerConfig
from somrl.learner.presets import ROBOT_SET
from somrl.thesis import VERSIONS

__all__ = ["HANDYBOARD_RAM", "HANDYBOARD_VERSIONS", "CODE_AND_STACK", "memory_check", "robot_version_check", "ROBOT_SET", "Footprint", "footprint"]

HANDYBOARD_RAM = 32 * 1024
"""The Handyboard's RAM, bytes (§6.3.3: "The 32 kilobytes of random access memory")."""

HANDYBOARD_VERSIONS = (1, 2, 5, 6)
"""The versions that ran on the Handyboard (§5.2: versions 3 and 4 did not fit it, code and data together)."""

CODE_AND_STACK = 16 * 1024
"""The share of that RAM we set aside for everything but the learner's data: Interactive C's run-time
(its p-code interpreter and libraries), the program's code, the stack and the robot's other tasks. The
thesis gives no figure; this is our assumption, exposed as ``footprint(..., reserved=...)`` and
``somrl memory --reserved``."""

_LABEL_BYTES = 2  # last-firing times, fired-unit labels


@dataclass(frozen=True)
class Footprint:
    """Bytes per array, and operations per step and per trial, of one configuration."""

    version: int
    units: int
    d: int
    arrays: dict[str, tuple[int, int]]  # name -> (elements, bytes)
    per_step: dict[str, int]
    per_trial: dict[str, int]
    reserved: int

    @property
    def data_bytes(self) -> int:
        return sum(b for _, b in self.arrays.values())

    @property
    def fits(self) -> bool:
        """Whether the data fits the Handyboard's RAM beside the ``reserved`` code-and-stack share."""
        return self.data_bytes + self.reserved <= HANDYBOARD_RAM

    def to_dict(self) -> dict:
        return {"version": self.version, "units": self.units, "d": self.d,
                "arrays": {k: {"elements": n, "bytes": b} for k, (n, b) in self.arrays.items()},
                "data_bytes": self.data_bytes, "reserved_bytes": self.reserved, "ram_bytes": HANDYBOARD_RAM,
                "fits": self.fits, "per_step": self.per_step, "per_trial": self.per_trial}


def footprint(config: LearnerConfig, d: int, reserved: int = CODE_AND_STACK, mean_steps: int = 200) -> Footprint:
    """The memory and work of ``config`` on ``d`` inputs (see the module docstring).

    ``mean_steps``: trial length used for the per-trial counts (the robot's trials: about 200 steps).
    """
    from somrl.lattice import radius_of_width
    from somrl.learner.system import allocate

    if reserved < 0 or reserved > HANDYBOARD_RAM:
        raise ValueError(f"reserved: must be 0-{HANDYBOARD_RAM} bytes, got {reserved}")
    p = config.kernel_params(d)
    s = allocate(p)
    word = config.word_size // 8 if config.integer else 8
    n, eta = p.n_units, p.eta
    arrays = {
        "input weights": (s.in_w.size, s.in_w.size * word),
        "output weights": (s.out_w.size, s.out_w.size * word),
        "eligibilities": (s.elig.size, s.elig.size * word),
        "last-firing times": (s.last_t.size, s.last_t.size * _LABEL_BYTES),
        "fired-unit list": (s.fired.size, s.fired.size * _LABEL_BYTES),
        "state log": (0, 0) if p.partition.code == FIXED else (s.log.size, s.log.size * word),
        "cooperation copy": (s.tmp.size, s.tmp.size * word) if p.cooperative else (0, 0),
        "critic baseline": (s.baseline.size, s.baseline.size * word) if config.has_baseline else (0, 0),
    }
    classify = n * d if p.partition.code == DIRECT else d * eta
    per_step = {"classification distance terms": classify, "firing (eq 6.2-6.3) operations": 6,
                "state-log writes": 0 if p.partition.code == FIXED else d}
    logged = 0 if p.partition.code == FIXED else min(p.log_length, -(-mean_steps // p.log_every))
    r0 = radius_of_width(p.som_width_start)
    hood = min(2 * r0 + 1, eta) ** (d if p.partition.code == DIRECT else 1)
    partition_updates = logged * (classify + hood * d)  # direct: hood units of d weights; indexed: d maps of hood
    coop_hood = min(2 * radius_of_width(float(p.coop_width)) + 1, eta) ** d
    per_trial = {
        "partition learning (eq 4.6) operations, widest neighbourhood": partition_updates,
        "response learning (eq 4.3) updates, at most": n,
        "cooperation (eq 4.10) neighbourhood terms": n * coop_hood if p.cooperative else 0,
        "critic operations": (s.baseline.size + 2 if config.has_baseline else 0),
    }
    return Footprint(config.version, config.units, d, arrays, per_step, per_trial, int(reserved))


def table_markdown(d: int, sizes, reserved: int = CODE_AND_STACK, **fields) -> str:
    """Table 6.1 in bytes: the data of each version at each size (``ROBOT_SET`` plus ``fields``), and
    whether it fits the Handyboard beside ``reserved`` bytes of code and stack."""
    head = "| units/dim | " + " | ".join(f"v{v}" for v in VERSIONS) + " |"
    rows = [head, "|---" * 7 + "|"]
    for eta in sizes:
        cells = []
        for v in VERSIONS:
            f = footprint(LearnerConfig(**(ROBOT_SET | fields | {"version": v, "units": eta})), d, reserved)
            cells.append(f"{f.data_bytes:,} B" + ("" if f.fits else " (does not fit)"))
        rows.append(f"| {eta} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def memory_check(config: LearnerConfig, d: int, reserved: int | None = None) -> None:
    """Refuse a configuration whose data with ``reserved`` bytes of code and stack
    (:data:`CODE_AND_STACK`) exceeds the Handyboard's 32 KB: a measurement of our build. The
    message gives the numbers."""
    f = footprint(config, d, CODE_AND_STACK if reserved is None else reserved)
    if not f.fits:
        raise ValueError(f"units: version {config.version} at {config.units} units does not fit the Handyboard "
                         f"({f.data_bytes:,} B of data + {f.reserved:,} B for code, run-time and stack = "
                         f"{f.data_bytes + f.reserved:,} of {HANDYBOARD_RAM:,} B); check_memory=False skips "
                         f"this check")


def robot_version_check(version: int) -> None:
    """Refuse a version the thesis did not run on the robot: a fact about the thesis (§5.2, §6.3.3:
    "there was not enough memory available to run learning system versions 3 and 4", with the
    thesis's own code), not a measurement of ours (:func:`memory_check` is that)."""
    if version not in HANDYBOARD_VERSIONS:
        raise ValueError(f"version: the thesis ran versions {', '.join(map(str, HANDYBOARD_VERSIONS))} on the robot "
                         f"(§5.2, §6.3.3), not {version}; thesis_versions=False runs it "
                         f"anyway")