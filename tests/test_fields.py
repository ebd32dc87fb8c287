"""The field checks every record uses (somrl.fields): what passes, what is refused, and the message."""

import math

import numpy as np
import pytest

from somrl.fields import check_choice, check_integer, check_number, check_pair, is_integer, is_number


@pytest.mark.parametrize("value, number, integer", [
    (1, True, True), (1.5, True, False), (np.float32(2), True, False), (np.int16(3), True, True),
    (True, False, False), (np.bool_(True), False, False), ("1", False, False), (None, False, False),
    (math.inf, False, False), (math.nan, False, False), ([1], False, False), (1 + 0j, False, False),
])
def test_numbers_and_integers_refuse_bools_strings_and_non_finite_values(value, number, integer):
    assert is_number(value) is number
    assert is_integer(value) is integer


def test_plain_accepts_only_pythons_own_numbers():
    assert is_number(2.0, plain=True) and is_integer(2, plain=True)
    assert not is_number(np.float32(2), plain=True) and not is_integer(np.int64(2), plain=True)
    assert is_number(np.float64(2), plain=True)  # a subclass of float, stored as JSON as a float


@pytest.mark.parametrize("kw, ok, bad", [
    ({"lo": 0, "lo_open": True}, [1e-300, 5], [0, -1]),
    ({"lo": 0}, [0, 5], [-1e-300]),
    ({"lo": 0, "hi": 1, "hi_open": True}, [0, 0.999], [1, 1.5]),
    ({"lo": 0, "hi": 1}, [0, 1], [1.0000001, -0.1]),
])
def test_check_number_honours_each_bounds_openness(kw, ok, bad):
    for v in ok:
        assert check_number("x", v, "ALLOWED", **kw) == float(v)
    for v in bad:
        with pytest.raises(ValueError, match=rf"^x: must be ALLOWED, got {v!r}$"):
            check_number("x", v, "ALLOWED", **kw)


def test_none_passes_only_where_it_is_allowed():
    assert check_number("x", None, "A", none=True) is None and check_integer("n", None, "A", none=True) is None
    with pytest.raises(ValueError, match="^x: must be A, got None$"):
        check_number("x", None, "A")
    with pytest.raises(ValueError, match="^n: must be A, got None$"):
        check_integer("n", None, "A")


def test_check_integer_bounds_are_closed_and_floats_are_refused():
    assert check_integer("n", 1, "A", lo=1, hi=3) == 1 and check_integer("n", 3, "A", lo=1, hi=3) == 3
    assert type(check_integer("n", np.int8(2), "A")) is int
    for v in (0, 4, 2.0, True):
        with pytest.raises(ValueError, match=f"^n: must be A, got {v!r}$"):
            check_integer("n", v, "A", lo=1, hi=3)


def test_check_choice_refuses_a_bool_that_equals_a_choice_and_unhashable_values():
    assert check_choice("c", 1, (0, 1, 2)) == 1
    with pytest.raises(ValueError, match=r"^c: must be one of 0, 1, 2, got True$"):
        check_choice("c", True, (0, 1, 2))
    assert check_choice("b", True, (True, False)) is True
    with pytest.raises(ValueError, match=r"^c: must be 'a' or 'b', got \['a'\]$"):
        check_choice("c", ["a"], {"a", "b"}, "'a' or 'b'")


def test_check_pair_takes_two_numbers_and_nothing_else():
    assert check_pair("r", [2, 1], "A") == (2.0, 1.0)
    assert check_pair("r", (0, math.inf), "A", finite=False) == (0.0, math.inf)
    for v in ("ab", [1], [1, 2, 3], [1, "a"], [True, 1], 5, (0, math.inf)):
        with pytest.raises(ValueError, match=r"^r: must be A, got "):
            check_pair("r", v, "A")
