"""Noise models of the real robot (thesis §6.3.2), for the episode's noise stream.

The thesis's simulations sense and move exactly. The robot of §5.2 and Appendix B did neither.
§6.3.2 lists its sources of noise but gives no magnitude for any of them. :class:`Noise` has one
model for each source that can be modelled on this plant, and each is off at 0. The
:data:`ROBOT_NOISE` defaults are this project's estimates; where each default comes from is
given beside its field below.

Where each source acts in an episode (:mod:`somrl.tasks.episode`):

* at the start of a trial (``begin``): **imperfect self-positioning**. The rig reaches the
  requested goal and hitch angles only roughly (§5.2: "the rig positions itself at roughly the
  angles chosen"; B.2.1 checks the result against "some tolerance");
* in stage 1, action -> steering: **steering slop** (the achieved steering angle scatters
  around the hard lock) and **steering delay** (the turning mechanism needs a few steps to
  swing from one lock to the other; §6.3.2: "slowness of the turning mechanism to respond");
* in stage 2, the plant: **wheel slip** (the rig moves less than the wheels turn);
* in stage 3, sensing, for every angle the learner reads, in this order: **jitter** (the
  light tracker's and the hitch's readings scatter), the **potentiometer non-linearity** of the
  hitch pot and the tracker's servo pot, **A/D quantisation** (off on the robot task: the
  integer learner's own input reading is the robot's A/D), and, for the hitch angles only,
  **failed hitch readings** at low battery, where the previous reading is kept.

The success and failure tests always use the true state. The robot's failure signal came
from its measured angles (B.1), but it stopped there because the rig had jack-knifed or the
light had been lost. Both are physical events, and the true state is what decides them.

All draws come from the run's noise stream (:func:`somrl.tasks.episode.sensing_generator`),
never from the learner's or the start stream. A source that is off draws nothing, so the
start states are the same with or without noise. Two settings that differ in one source
therefore see different draws for the others.

Sources of §6.3.2 that are not modelled: the data cord in front of the tracker and its
tension, accidental dislocation of the tracker's sensors, slippage of the hitch attachment,
bumps in the floor and the falling battery power. The first four are rare events of unknown
form and would be no more than guesses of ours. Falling power is covered by wheel slip (less
travel per step) and by the failed hitch readings.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from somrl.fields import check_fields, check_number

__all__ = ["Noise", "NO_NOISE", "ROBOT_NOISE", "REFERENCE", "NOISE_SOURCES", "NOISE_UNITS"]

# (field, lower bound, upper bound, unit): the values each source may take
_LIMITS = {
    "jitter": (0.0, 30.0, "degrees"),
    "nonlinearity": (0.0, 20.0, "degrees"),
    "quantisation": (0.0, 30.0, "degrees"),
    "steering_slop": (0.0, 30.0, "degrees"),
    "steering_delay": (0.0, 1000.0, "steps"),
    "wheel_slip": (0.0, 0.9, "(a fraction of each step)"),
    "positioning": (0.0, 30.0, "degrees"),
    "hitch_dropout": (0.0, 1.0, "(a probability per reading)"),
}


@dataclass(frozen=True)
class Noise:
    """Magnitudes of the robot's noise sources (§6.3.2). Every field is 0 (off) by default.

    Attributes
    ----------
    jitter:
        Standard deviation, degrees, of Gaussian jitter added to every angle reading (the light
        tracker's "jitter" and the hitch reading's). Robot default 1 deg: one or two counts of
        the A/D (see ``quantisation``) of electrical and tracking scatter. This is our estimate.
    nonlinearity:
        Peak deviation, degrees, of the potentiometers' curve. A reading θ becomes
        ``θ + nonlinearity · sin 2θ``, which is exact at 0 and ±90 deg and furthest off at
        ±45 deg. It applies to the hitch pot and to the pot in the tracker's servo. Robot
        default 2 deg: about 1 % of a pot's 270-deg travel, the linearity of common
        carbon-track single-turn pots.
    quantisation:
        A/D step, degrees; a reading is rounded to the nearest multiple. Robot default 0: the
        robot build is the integer learner, which reads its inputs as ``floor(angle ·
        input_resolution)``, and its 1.4 counts per degree are already the 68HC11's 8-bit A/D
        across the 180-deg arc the hitch and the tracker can take (Appendix B). This source adds
        a coarser converter, or one for a float learner. Its reference step, one count of that
        A/D, is 180/256 = 0.70 deg (:data:`REFERENCE`).
    steering_slop:
        Degrees. The steering angle achieved on a step is the mechanism's angle plus
        U(-steering_slop, steering_slop), drawn anew every step ("slop" in the turning
        mechanism). Robot default 3 deg, an estimate for a LEGO steering linkage.
    steering_delay:
        Steps the turning mechanism takes to swing from one hard lock to the other. The
        steering angle moves towards the command by at most ``2·30 deg / steering_delay`` per
        step, and at a trial's start it is at the first command. 0 makes the swing immediate.
        Robot default 4 steps (1 in of travel). This is our estimate.
    wheel_slip:
        The distance moved on a step is ``r · (1 - U(0, wheel_slip))``. Robot default 0.1, an
        estimate for LEGO tyres on a floor.
    positioning:
        Degrees. The start goal and hitch angles are the requested ones plus
        U(-positioning, positioning) each. The self-positioning of B.2 is accepted within
        "some tolerance"; the robot default of 3 deg is that tolerance as we estimate it.
    hitch_dropout:
        Probability per step that a hitch reading fails ("failure to read the hitch
        potentiometer due to low battery levels"), in which case the previous reading is
        kept. It never applies to the first reading of a trial. Robot default 0.01. This is
        our estimate.
    """

    jitter: float = 0.0
    nonlinearity: float = 0.0
    quantisation: float = 0.0
    steering_slop: float = 0.0
    steering_delay: float = 0.0
    wheel_slip: float = 0.0
    positioning: float = 0.0
    hitch_dropout: float = 0.0

    def __post_init__(self) -> None:
        for name, (lo, hi, unit) in _LIMITS.items():
            v = getattr(self, name)
            object.__setattr__(self, name, check_number(f"noise.{name}", v, f"a number in [{lo:g}, {hi:g}] {unit}",
                                                        lo=lo, hi=hi))

    @property
    def sensing(self) -> bool:
        """Whether any source acts in the sensing stage."""
        return bool(self.jitter or self.nonlinearity or self.quantisation or self.hitch_dropout)

    @property
    def motor(self) -> bool:
        """Whether any source acts on the steering or the travel of a step."""
        return bool(self.steering_slop or self.steering_delay or self.wheel_slip)

    @property
    def active(self) -> dict[str, float]:
        """The sources that are on, with their magnitudes."""
        return {k: v for k, v in self.to_dict().items() if v}

    def replace(self, **changes) -> Noise:
        """A copy with some magnitudes changed (validated again)."""
        unknown = set(changes) - set(_LIMITS)
        if unknown:
            raise ValueError(f"noise: unknown source(s) {sorted(unknown)}; allowed: {', '.join(_LIMITS)}")
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data) -> Noise:
        return cls(**check_fields(cls, data, "noise"))


NO_NOISE = Noise()
"""Exact sensing and motion, as in the thesis's simulations."""

ROBOT_NOISE = Noise(jitter=1.0, nonlinearity=2.0, quantisation=0.0, steering_slop=3.0,
                    steering_delay=4.0, wheel_slip=0.1, positioning=3.0, hitch_dropout=0.01)
"""The robot task's defaults (each field's docstring says where it comes from)."""

REFERENCE = ROBOT_NOISE.replace(quantisation=180.0 / 256.0)
"""A unit magnitude for each source, the scale of the sensitivity study: the robot default, and for
the quantisation (off by default) one count of the robot's 8-bit A/D."""

NOISE_SOURCES: tuple[str, ...] = tuple(_LIMITS)
"""The names of the sources, in the order of :class:`Noise`'s fields."""

NOISE_UNITS: dict[str, str] = {"jitter": "deg, s.d.", "nonlinearity": "deg, peak", "quantisation": "deg per count",
                               "steering_slop": "deg", "steering_delay": "steps, lock to lock",
                               "wheel_slip": "largest fraction of a step", "positioning": "deg",
                               "hitch_dropout": "probability per reading"}
"""Each source's unit, for tables and axis labels."""
