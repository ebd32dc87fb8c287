"""The field checks every record of somrl uses: numbers, integers, ranges, pairs, choices, mappings.

A record (the learner's config, a task, a peer's config, the noise, a ceiling's request) checks each
field when it is built, and the CLI passes what it parsed straight to the record, so a check is written
once, here, and a value is checked once, where it is used. Each check raises ``ValueError`` with one
line, ``"{name}: must be {allowed}, got {value!r}"``, that names the field and what is allowed: the
CLI prints it, with a field whose flag has another name said as the flag (:data:`somrl.cli.app.FLAGS`),
and exits 2.

Booleans are refused wherever a number is asked for: JSON's ``true`` and Python's ``True`` are ints to
``isinstance``, but ``--set eta=true`` is a mistake, not 1. NumPy's scalars count as numbers (they
register as :class:`numbers.Real` and :class:`numbers.Integral`), so this module needs no NumPy.
"""

from __future__ import annotations

import dataclasses
import math
import numbers

__all__ = ["show_number", "is_number", "is_integer", "check_number", "check_integer", "check_choice", "check_pair", "check_range",
           "describe_fields", "check_fields"]


def is_number(value, plain: bool = False, finite: bool = True) -> bool:
    """A finite real number that is not a bool (any real number with ``finite=False``: a caller that words
    an infinity's error itself); with ``plain``, only Python's ``int`` and ``float`` (a record that is
    stored as JSON as it was given)."""
    kind = (int, float) if plain else numbers.Real
    return isinstance(value, kind) and not isinstance(value, bool) and (not finite or math.isfinite(value))


def is_integer(value, plain: bool = False) -> bool:
    """An integer (Python's, or NumPy's unless ``plain``) that is not a bool."""
    return isinstance(value, int if plain else numbers.Integral) and not isinstance(value, bool)


def _within(value, lo, hi, lo_open: bool, hi_open: bool) -> bool:
    if lo is not None and (value <= lo if lo_open else value < lo):
        return False
    return hi is None or not (value >= hi if hi_open else value > hi)


def _refuse(name: str, value, allowed: str):
    raise ValueError(f"{name}: must be {allowed}, got {value!r}")


def check_number(name: str, value, allowed: str, *, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, hi_open: bool = False, none: bool = False,
                 plain: bool = False) -> float | None:
    """``value`` as a float, if it is a finite number (:func:`is_number`) in the range (``lo``/``hi``,
    each closed unless ``*_open``); ``None`` if it is ``None`` and ``none`` allows it; else the error."""
    if none and value is None:
        return None
    if not is_number(value, plain) or not _within(value, lo, hi, lo_open, hi_open):
        _refuse(name, value, allowed)
    return float(value)


def check_integer(name: str, value, allowed: str, *, lo: int | None = None, hi: int | None = None,
                  none: bool = False, plain: bool = False) -> int | None:
    """``value`` as an int, if it is an integer (:func:`is_integer`) in ``[lo, hi]``; ``None`` if
    ``none`` allows it; else the error."""
    if none and value is None:
        return None
    if not is_integer(value, plain) or not _within(value, lo, hi, False, False):
        _refuse(name, value, allowed)
    return int(value)


def check_choice(name: str, value, choices, allowed: str | None = None):
    """``value``, if it is one of ``choices`` (a bool never is, though ``True == 1``); else the error,
    which lists the choices unless ``allowed`` says it otherwise."""
    try:
        ok = value in choices and (not isinstance(value, bool) or any(isinstance(c, bool) for c in choices))
    except TypeError:  # an unhashable value asked of a set or a dict
        ok = False
    if not ok:
        _refuse(name, value, allowed or f"one of {', '.join(repr(c) for c in choices)}")
    return value


def check_pair(name: str, value, allowed: str, finite: bool = True) -> tuple[float, float]:
    """``value`` as ``(low, high)`` floats, if it is a pair of numbers, finite unless ``finite`` is
    false (in any order: the record that asks checks the order it needs); else the error."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2 \
            or not all(is_number(v, finite=finite) for v in value):
        _refuse(name, value, allowed)
    return float(value[0]), float(value[1])


def check_range(name: str, value, allowed: str) -> tuple[float, float]:
    """``value`` as ``(low, high)`` floats, if it is a pair of numbers (else ``allowed`` is what the
    error names), both finite and in order; the record that asks checks the bounds it needs."""
    a, b = check_pair(name, value, allowed, finite=False)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{name}: bounds must be finite, got {value!r}")
    if a > b:
        raise ValueError(f"{name}: lower bound {a} exceeds upper bound {b}")
    return a, b


def show_number(value, digits: int = 4) -> str:
    """A number as every output of somrl prints it: a whole number in full (``130000``, never
    ``1.3e+05``), any other to ``digits`` significant digits; anything else as ``str``."""
    if isinstance(value, float):
        if value.is_integer() and abs(value) < 1e15:
            return str(int(value))
        return f"{value:.{digits}g}"
    return str(value)


def describe_fields(fields: dict) -> str:
    """The fields a record's one-line description names (``describe``): ``k=v, ...``, numbers as
    :func:`show_number` prints them; an empty string for none."""
    return ", ".join(f"{k}={show_number(v)}" for k, v in fields.items())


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
