"""Borrowed array views for the compiled per-step loops.

numba reference-counts every array a compiled function handles: each time an array is bound
to a name -- and every argument of a per-step helper is such a binding -- it emits an atomic
increment and, at the end of the name's life, a decrement. Its pruning pass removes most of
these pairs, but not in a loop body as branchy as one step of a trial (classify, fire,
steer, move, sense, test), where they cost more than the step's arithmetic: about 14 calls
per step, which made the batch runner 2.2x slower than the same loop written out by hand.

:func:`borrowed` returns a view of an array that shares its data, shape and strides (or of a
NumPy ``Generator``, sharing its bit generator) but owns no reference (its ``meminfo`` is null),
so the counting on it does nothing. The view is
valid only while its owner is alive; somrl takes borrowed views only of a compiled
function's *arguments*, which the caller keeps alive for the whole call, and never returns
or stores them.

:func:`borrowed_record` does the same for every array of a record (a named tuple, nested ones
included): the learner's :class:`~somrl.learner.system.SystemArrays` and
:class:`~somrl.learner.config.KernelParams`, a task's :class:`~somrl.tasks.episode.Plant`.

**The rule.** A compiled loop that receives a record holding arrays borrows it, once, before
its loop: ``p = borrowed_record(p)``. A record is handed on to the inlined per-step helpers
(``act_arrays``, ``classify``, ``advance``), and each of those bindings would otherwise count
the record's every array on every step. ``tests/test_views.py`` checks that the batch runner's
compiled trial loop has no reference-count calls left in its LLVM IR.
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["borrowed", "borrowed_record"]


@intrinsic
def borrowed(typingctx, arr):
    """A view of ``arr`` that is not reference-counted (see the module docstring); ``arr`` is an
    array or a NumPy ``Generator`` (the view draws from the same bit generator)."""
    if not isinstance(arr, (types.Array, types.NumPyRandomGeneratorType)):
        return None

    def codegen(context, builder, signature, args):
        return _borrow_value(context, builder, arr, args[0])

    return arr(arr), codegen


@intrinsic
def borrowed_record(typingctx, rec):
    """``rec`` (a named tuple) with every array in it, at any depth, a borrowed view (see the
    module docstring); its other members as they are."""
    if not isinstance(rec, types.BaseTuple):
        return None

    def codegen(context, builder, signature, args):
        return _borrow_value(context, builder, rec, args[0])

    return rec(rec), codegen


def _borrow_array(context, builder, typ, value):
    src = context.make_array(typ)(context, builder, value=value)
    view = context.make_array(typ)(context, builder)  # zero-initialised: null meminfo and parent
    view.nitems = src.nitems
    view.itemsize = src.itemsize
    view.data = src.data
    view.shape = src.shape
    view.strides = src.strides
    return view._getvalue()


def _borrow_generator(context, builder, typ, value):
    src = cgutils.create_struct_proxy(typ)(context, builder, value=value)
    view = cgutils.create_struct_proxy(typ)(context, builder)  # zero-initialised: null meminfo and parent
    view.bit_generator = src.bit_generator
    return view._getvalue()


def _borrow_value(context, builder, typ, value):
    if isinstance(typ, types.Array):
        return _borrow_array(context, builder, typ, value)
    if isinstance(typ, types.NumPyRandomGeneratorType):
        return _borrow_generator(context, builder, typ, value)
    if isinstance(typ, types.BaseTuple):
        items = [_borrow_value(context, builder, t, builder.extract_value(value, i)) for i, t in enumerate(typ)]
        return context.make_tuple(builder, typ, items)
    if context.enable_nrt:
        context.nrt.incref(builder, typ, value)  # the result is a new reference (a no-op for plain numbers)
    return value

