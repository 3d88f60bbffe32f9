"""Process-wide numba settings, applied once when :mod:`axlewise` is imported.

Non-atomic reference counting
    Every array (also inside a NamedTuple of arrays) handed to a compiled call is reference
    counted with an atomic increment and decrement; in the closed loop that traffic cost
    25-33 % of the time (issue 10, measured). numba keeps the counter update in one
    LLVM-generated helper (``numba.core.runtime.nrtdynmod``), compiled when its runtime starts;
    we replace it with a plain load/add/store before that happens. This is safe for axlewise's
    process model: its compiled functions hold the GIL (none is ``nogil`` or ``parallel``), so
    no two threads ever update a count at once; parallel runs are processes (spawn pool, Dask
    workers), each with its own counters. It applies to all numba code in the process, so
    code of your own that runs numba in parallel threads (``nogil=True``, ``parallel=True``)
    beside axlewise should set ``AXLEWISE_ATOMIC_REFCOUNT=1`` in the environment, which keeps
    numba's atomic counters. Nothing changes if numba's runtime had already started before
    axlewise was imported (then the counters stay atomic); :data:`NON_ATOMIC_REFCOUNT` tells
    which mode is active.
"""

from __future__ import annotations

import os

#: True when numba's reference counts are plain (non-atomic) updates in this process
NON_ATOMIC_REFCOUNT = False


def _non_atomic_inc_dec(module, op, ordering):
    # same contract as numba's _define_atomic_inc_dec: returns the *new* count (numba's own
    # debugging switch _disable_atomicity returns the old one, which would skip destructors)
    from llvmlite import ir
    from numba.core.runtime import nrtdynmod

    word = nrtdynmod._word_type
    fn = ir.Function(module, ir.FunctionType(word, [word.as_pointer()]), name=f"nrt_atomic_{op}")
    [ptr] = fn.args
    builder = ir.IRBuilder(fn.append_basic_block())
    new = getattr(builder, op)(builder.load(ptr), ir.Constant(word, 1))
    builder.store(new, ptr)
    builder.ret(new)
    return fn


def configure() -> bool:
    """Switch numba to non-atomic reference counts unless disabled or too late; returns the mode."""
    global NON_ATOMIC_REFCOUNT
    if os.environ.get("AXLEWISE_ATOMIC_REFCOUNT", "0") not in ("", "0"):
        return NON_ATOMIC_REFCOUNT
    try:
        from numba.core.runtime import nrt, nrtdynmod
    except ImportError:  # pragma: no cover - numba layout changed: keep its defaults
        return NON_ATOMIC_REFCOUNT
    if getattr(nrt.rtsys, "_init", True) or not hasattr(nrtdynmod, "_define_atomic_inc_dec"):
        return NON_ATOMIC_REFCOUNT  # the runtime already compiled its helpers
    nrtdynmod._define_atomic_inc_dec = _non_atomic_inc_dec
    NON_ATOMIC_REFCOUNT = True
    return NON_ATOMIC_REFCOUNT


configure()
