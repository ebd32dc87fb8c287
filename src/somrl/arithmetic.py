"""The learning system's two arithmetics: a few primitives chosen at compile time by type.

The thesis computes every quantity of the learning system in integers ("all learning-system
calculations are carried out using integer values", §4, second paragraph; §4.1.3, §6.3.3). somrl
writes each rule once, in terms of the primitives below, and numba compiles it twice: once for
float64 arrays (``arithmetic="float"``) and once for integer arrays (``arithmetic="integer"``).
A primitive's implementation is picked by the types of its arguments, so there is no branch at
run time and no second copy of any rule.

Integer semantics are those of C (C99 6.5.5): division truncates toward zero, and ``a % b`` has
the sign of ``a``. Intermediate products are 64-bit (numba computes integer arithmetic in int64),
as one would write them with ``long`` on a 16-bit machine; the *stored* quantities (inputs, SOM
weights, eligibilities, output weights) are words of ``LearnerConfig.word_size`` bits, and
``narrow_word`` is the only place where a value that can leave its word is narrowed to it.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.extending import intrinsic, overload

__all__ = ["tdiv", "halve", "scale_frac", "uniform_value", "schedule_divisor", "narrow_word", "quantize_inputs", "widen",
           "key_slack", "read_measure"]


def tdiv(a, b):  # pragma: no cover - replaced by the compiled overloads
    """``a / b``: exact for floats, truncated toward zero (C semantics) for two integers."""
    raise NotImplementedError("tdiv is compiled only (numba)")


@intrinsic
def _sdiv64(typingctx, a, b):
    """LLVM's ``sdiv`` on int64: C's integer division (truncation toward zero), one instruction."""
    sig = types.int64(types.int64, types.int64)

    def codegen(context, builder, signature, args):
        x = context.cast(builder, args[0], signature.args[0], types.int64)
        y = context.cast(builder, args[1], signature.args[1], types.int64)
        return builder.sdiv(x, y)
    return sig, codegen


@overload(tdiv, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _tdiv(a, b):
    if isinstance(a, types.Integer) and isinstance(b, types.Integer):
        def impl(a, b):
            return _sdiv64(a, b)
        return impl

    def impl(a, b):
        return a / b
    return impl


def halve(e, k):  # pragma: no cover
    """``e / 2**k`` (eq 6.2): exact for floats, a right shift for (non-negative) integers."""
    raise NotImplementedError("halve is compiled only (numba)")


@overload(halve, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _halve(e, k):
    if isinstance(e, types.Integer):
        def impl(e, k):
            if k >= 62:
                return e - e  # every bit shifted out (a zero of e's type)
            return e >> k
        return impl

    def impl(e, k):
        return e / 2.0**k
    return impl


def scale_frac(e, factor):  # pragma: no cover
    """``e * factor`` for a fraction ``factor`` (a float): exact for floats, truncated toward
    zero for integers."""
    raise NotImplementedError("scale_frac is compiled only (numba)")


@overload(scale_frac, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _scale_frac(e, factor):
    if isinstance(e, types.Integer):
        def impl(e, factor):
            return int(e * factor)
        return impl

    def impl(e, factor):
        return e * factor
    return impl


def uniform_value(u, lo, hi):  # pragma: no cover
    """A uniform draw on [lo, hi] from ``u = rng.random()`` in [0, 1): ``lo + (hi - lo) u`` for
    floats; for integers each of the ``hi - lo + 1`` values with probability 1 / (hi - lo + 1).
    One draw of ``u`` either way, so both arithmetics consume the random stream alike."""
    raise NotImplementedError("uniform_value is compiled only (numba)")


@overload(uniform_value, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _uniform_value(u, lo, hi):
    if isinstance(lo, types.Integer) and isinstance(hi, types.Integer):
        def impl(u, lo, hi):
            k = int(u * (hi - lo + 1))
            if k > hi - lo:  # u * n rounds up to n only for u within an ulp of 1
                k = hi - lo
            return lo + k
        return impl

    def impl(u, lo, hi):
        return lo + (hi - lo) * u
    return impl


def schedule_divisor(T, first, staircase, like):  # pragma: no cover
    """The divisor of a schedule that starts at ``first`` and grows by one every 10 trials.

    sigma(T) = 1 / (1 + (T-1)/10) (eq 4.4) is applied as ``e / schedule_divisor(T, 1, ...)``
    and beta(T) = 1 / (2 + (T-1)/10) (eq 4.11) as ``.../ schedule_divisor(T, 2, ...)``. For
    integers (``like`` an integer) the divisor is ``first + (T-1) div 10``: "dividing e by 1 for
    the first 10 trials, dividing e by 2 for the second 10 trials, ..." (§4.1.3). For floats it
    is that staircase when ``staircase`` is true, else the smooth ``first + (T-1)/10``.
    """
    raise NotImplementedError("schedule_divisor is compiled only (numba)")


@overload(schedule_divisor, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _schedule_divisor(T, first, staircase, like):
    if isinstance(like, types.Integer):
        def impl(T, first, staircase, like):
            return first + (T - 1) // 10
        return impl

    def impl(T, first, staircase, like):
        if staircase:
            return float(first + (T - 1) // 10)
        return first + (T - 1) / 10.0
    return impl


def narrow_word(value, lo, hi, wrap):  # pragma: no cover
    """``value`` as a word of range ``[lo, hi]``: floats pass unchanged; integers outside the range
    are clamped to it, or with ``wrap`` wrap around in two's complement as a C program's ``int``
    would."""
    raise NotImplementedError("narrow_word is compiled only (numba)")


@overload(narrow_word, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _narrow_word(value, lo, hi, wrap):
    if isinstance(value, types.Integer):
        def impl(value, lo, hi, wrap):
            if wrap:  # numba's % on int64 is Python's: the remainder is non-negative here
                return (value - lo) % (hi - lo + 1) + lo
            return min(max(value, lo), hi)
        return impl

    def impl(value, lo, hi, wrap):
        return value
    return impl


def widen(value):  # pragma: no cover
    """``value`` in the wide type of its arithmetic: int64 for integer words, float64 for floats
    (sums of words, e.g. the direct map's search keys, are taken in it)."""
    raise NotImplementedError("widen is compiled only (numba)")


@overload(widen, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _widen(value):
    if isinstance(value, types.Integer):
        def impl(value):
            return np.int64(value)
        return impl

    def impl(value):
        return value
    return impl


def key_slack(key):  # pragma: no cover
    """How far a bound computed from sums may exceed the sum it bounds through rounding: 0 for
    integers (exact), a margin many orders of magnitude above float64 rounding for floats."""
    raise NotImplementedError("key_slack is compiled only (numba)")


@overload(key_slack, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _key_slack(key):
    if isinstance(key, types.Integer):
        def impl(key):
            return 0
        return impl

    def impl(key):
        return 1e-9 * (1.0 + abs(key))
    return impl


def quantize_inputs(x, scale, out):  # pragma: no cover
    """Write the inputs ``x`` (radians) into ``out`` in the system's units.

    Float systems take them as they are. Integer systems read ``floor(x * scale)`` with
    ``scale = input_resolution * 180 / pi`` units per radian: what an A/D converter reports for
    an angle (``input_resolution`` units per degree, zero at the centre of the range).
    """
    raise NotImplementedError("quantize_inputs is compiled only (numba)")


@overload(quantize_inputs, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _quantize_inputs(x, scale, out):
    if isinstance(out.dtype, types.Integer):
        def impl(x, scale, out):
            for i in range(x.shape[0]):
                v = x[i] * scale
                q = int(v)  # truncation toward zero (one instruction), made the floor below:
                out[i] = q - (q > v)  # one less for negative non-integers
        return impl

    def impl(x, scale, out):
        for i in range(x.shape[0]):
            out[i] = x[i]
    return impl


def read_measure(measure, like, lo, hi):  # pragma: no cover
    """A trial's measure (a float) in the critic's arithmetic, that of the word ``like``: as it is
    for floats; for integers ``floor(measure)``, clamped to the word ``[lo, hi]`` (int64)."""
    raise NotImplementedError("read_measure is compiled only (numba)")


@overload(read_measure, jit_options={"forceinline": True, "no_cpython_wrapper": True, "no_cfunc_wrapper": True})
def _read_measure(measure, like, lo, hi):
    if isinstance(like, types.Integer):
        def impl(measure, like, lo, hi):
            if measure >= hi:
                return np.int64(hi)
            if measure <= lo:
                return np.int64(lo)
            q = int(measure)
            return np.int64(q - (q > measure))  # the floor of a negative non-integer
        return impl

    def impl(measure, like, lo, hi):
        return measure
    return impl
