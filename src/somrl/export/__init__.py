"""Exports of a trained or configured learner to other platforms: a C99 implementation for
microcontrollers (:func:`export_c`)."""

from somrl.export.c import C_VERSIONS, HANDYBOARD_VERSIONS, export_c, memory_check

__all__ = ["export_c", "memory_check", "C_VERSIONS", "HANDYBOARD_VERSIONS"]
