"""Checking a mapping of dataclass fields before building the dataclass (``from_dict``)."""

from __future__ import annotations

import dataclasses

__all__ = ["check_fields"]


def check_fields(cls, data, what: str) -> dict:
    """``data`` as a dict, if it is a mapping whose keys are all fields of ``cls``; else a
    one-line error naming ``what`` and the allowed fields."""
    if not isinstance(data, dict):
        raise ValueError(f"{what}: must be a mapping of {cls.__name__} fields, got {type(data).__name__}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - names
    if unknown:
        raise ValueError(f"{what}: unknown field(s) {sorted(unknown)}; allowed: {', '.join(sorted(names))}")
    return dict(data)
