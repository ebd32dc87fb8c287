"""The two simulated rigs of Appendix A: dimensions and body geometry."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from somrl.fields import check_choice, check_fields, check_number

__all__ = ["Rig", "ONE_TRAILER", "TWO_TRAILERS", "ROBOT_RIG"]


@dataclass(frozen=True)
class Rig:
    """A truck cab pulling (backing) ``n_trailers`` trailers.

    Attributes
    ----------
    name:
        Short name.
    lengths:
        ``(l_c, l_1, ..., l_n)`` in inches: cab length (hitch to front axle), then each
        trailer's length (rear to the hitch in front of it). A.1: 7, 11; A.2: 8, 16, 16.
    r:
        Distance moved by the driven wheels per time step, inches (0.25, A.1/A.2; the robot's
        rear drive wheels, §5.2).
    steer:
        Magnitude of a hard turn, radians (30 deg, §5 "a hard turn as 30 deg").
    width:
        Trailer width, inches (4.4, A.1/A.2). It is the width of the rear bumper in the
        success test (see :mod:`somrl.tasks`) and of the drawn bodies.
    update:
        ``"simultaneous"`` (default): every body from the angles at time t, as Appendix A is
        written; ``"sequential"``: each body from the updated body in front (a reading of how
        a program may have applied A.2; see :mod:`somrl.rig.kinematics`).
    drive:
        Which wheels move ``r`` per step: ``"front"`` (default), the steered wheels, as the
        equations of Appendix A take r; ``"rear"``, the cab's rear axle at the hitch, as on the
        robot. The equations move the front wheels, and the rear axle then moves r cos u, so a
        rear-driven rig moves its front wheels r / cos u on a step steered by u.
    """

    name: str
    lengths: tuple[float, ...]
    r: float = 0.25
    steer: float = math.radians(30.0)
    width: float = 4.4
    update: str = "simultaneous"
    drive: str = "front"

    def __post_init__(self) -> None:
        check_choice("drive", self.drive, ("front", "rear"), "'front' or 'rear'")
        check_choice("update", self.update, ("simultaneous", "sequential"))
        if isinstance(self.lengths, (str, bytes)) or not hasattr(self.lengths, "__len__") or len(self.lengths) < 2:
            raise ValueError("lengths: need the cab length and at least one trailer length")
        for i, v in enumerate(self.lengths):
            check_number(f"lengths[{i}]", v, "a finite positive number of inches", lo=0, lo_open=True)
        check_number("r", self.r, f"in (0, {min(self.lengths)}) inches", lo=0, hi=min(self.lengths), lo_open=True,
                     hi_open=True)
        check_number("steer", self.steer, "in (0, pi/2) radians", lo=0, hi=math.pi / 2, lo_open=True, hi_open=True)
        check_number("width", self.width, "a finite number >= 0 inches", lo=0)

    @classmethod
    def from_dict(cls, data) -> Rig:
        """The rig of :meth:`to_dict` (validated as any rig)."""
        d = check_fields(cls, data, "rig")
        if "lengths" in d and isinstance(d["lengths"], list):
            d["lengths"] = tuple(d["lengths"])
        missing = [f.name for f in dataclasses.fields(cls)
                   if f.name not in d and f.default is dataclasses.MISSING]
        if missing:
            raise ValueError(f"rig: missing field(s) {missing}")
        return cls(**d)

    @property
    def n_trailers(self) -> int:
        return len(self.lengths) - 1

    @property
    def state_size(self) -> int:
        """Length of the state vector ``[x, y, theta_c, theta_1, ..., theta_n]``."""
        return len(self.lengths) + 2

    @property
    def sequential(self) -> bool:
        return self.update == "sequential"

    @property
    def front_travel(self) -> float:
        """The front wheels' travel per step under the hard lock (the ``r`` of Appendix A's
        equations): ``r``, or ``r / cos steer`` for a rear-driven rig."""
        return self.r if self.drive == "front" else self.r / math.cos(self.steer)

    def to_dict(self) -> dict:
        """Every field as plain data; ``drive`` only when it is not the default (a result store's
        key holds this, and keys stored before the field existed stay the same)."""
        d = dataclasses.asdict(self)
        d["lengths"] = list(self.lengths)
        if self.drive == "front":
            del d["drive"]
        return d

    @property
    def lengths_array(self) -> np.ndarray:
        return np.asarray(self.lengths, dtype=np.float64)

    def joints(self, state: np.ndarray) -> np.ndarray:
        """Points along the rig's spine, from the rear of the last trailer to the cab's front axle.

        Returns an array of shape ``(n_trailers + 2, 2)``: the rear of trailer n, the hitch in
        front of it, ..., the hitch at the cab's rear, the cab's front axle.
        """
        state = np.asarray(state, dtype=np.float64)
        pts = np.empty((self.n_trailers + 2, 2))
        pts[0] = state[0], state[1]
        # walk forward: trailer n, ..., trailer 1, cab
        angles = state[2:][::-1]  # theta_n, ..., theta_1, theta_c
        lengths = self.lengths[::-1]
        for i, (a, length) in enumerate(zip(angles, lengths)):
            pts[i + 1] = pts[i] + length * np.array([math.cos(a), math.sin(a)])
        return pts


ONE_TRAILER = Rig("one-trailer", (7.0, 11.0))
"""Appendix A.1: 7 in cab, 11 in trailer."""

TWO_TRAILERS = Rig("two-trailers", (8.0, 16.0, 16.0))
"""Appendix A.2: 8 in cab, two 16 in trailers."""

ROBOT_RIG = Rig("robot", (7.0, 11.0), r=0.25, drive="rear")
"""§5.2: the robot's rig. Its cab is 7 in and its trailer 11 in, as in A.1, and "the distance moved
by the rear (drive) wheels of the truck on each time step is 0.25 inches". The equations of
Appendix A move the front wheels; the cab's rear axle (at the hitch) then moves ``r cos u``, so the
front wheels move 0.25 / cos u: 0.2887 in under the hard lock, and the steering noise of the robot
task (:mod:`somrl.tasks.noise`) changes that, not the rear wheels' 0.25 in."""
