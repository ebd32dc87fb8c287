"""Gymnasium environment ``somrl/TruckBacking-v0``."""

from somrl.env.truck_backing import LEFT, RIGHT, TruckBackingEnv

from somrl import ENV_ID

__all__ = ["TruckBackingEnv", "ENV_ID", "LEFT", "RIGHT"]
