"""Exports of a trained or configured learner to other platforms: a C99 implementation for
microcontrollers (:func:`export_c`)."""

from somrl.export.c import C_VERSIONS, export_c

__all__ = ["export_c", "C_VERSIONS"]
