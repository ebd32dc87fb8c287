"""The plant: the truck-and-trailer rig of Appendix A."""

from somrl.rig.kinematics import step, step_inplace, wrap_angle
from somrl.rig.rigs import ONE_TRAILER, TWO_TRAILERS, Rig

__all__ = ["Rig", "ONE_TRAILER", "TWO_TRAILERS", "step", "step_inplace", "wrap_angle"]
