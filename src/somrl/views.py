"""Borrowed array views for the compiled per-step loops.

numba reference-counts every array a compiled function handles: each time an array is bound
to a name -- and every argument of an inlined helper is such a binding -- it emits an atomic
increment and, at the end of the name's life, a decrement. Its pruning pass removes most of
these pairs, but not in a loop body as branchy as one step of a trial (classify, fire,
steer, move, sense, test), where they cost more than the step's arithmetic: about 14 calls
per step, which made the batch runner 2.2x slower than the same loop written out by hand.

:func:`borrowed` returns a view of an array that shares its data, shape and strides but
owns no reference (its ``meminfo`` is null), so the counting on it does nothing. The view is
valid only while its owner is alive; somrl takes borrowed views only of a compiled
function's *arguments*, which the caller keeps alive for the whole call, and never returns
or stores them.
"""

from __future__ import annotations

from numba import types
from numba.extending import intrinsic

__all__ = ["borrowed"]


@intrinsic
def borrowed(typingctx, arr):
    """A view of ``arr`` that is not reference-counted (see the module docstring)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        view = context.make_array(arr)(context, builder)  # zero-initialised: null meminfo and parent
        view.nitems = src.nitems
        view.itemsize = src.itemsize
        view.data = src.data
        view.shape = src.shape
        view.strides = src.strides
        return view._getvalue()

    return arr(arr), codegen

