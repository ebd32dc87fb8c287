"""The plant: the truck-and-trailer rig of Appendix A.

The rigs (:mod:`somrl.rig.rigs`) are plain Python; the compiled equations of motion
(:mod:`somrl.rig.kinematics`) load numba and are imported on first use.
"""

from somrl.rig.rigs import ONE_TRAILER, TWO_TRAILERS, Rig

__all__ = ["Rig", "ONE_TRAILER", "TWO_TRAILERS", "step", "step_inplace", "wrap_angle"]


def __getattr__(name: str):
    if name in ("step", "step_inplace", "wrap_angle"):
        from somrl.rig import kinematics

        return getattr(kinematics, name)
    raise AttributeError(f"module 'somrl.rig' has no attribute {name!r}")
