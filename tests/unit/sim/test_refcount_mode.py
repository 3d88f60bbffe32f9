"""axlewise's non-atomic reference counts free what they should, and the switch works."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import numpy as np
    import axlewise
    from axlewise import _numba
    from numba import njit
    from numba.core.runtime import rtsys

    @njit
    def churn(n):
        s = 0.0
        for k in range(n):
            a = np.ones(16 + k % 7)      # allocated and freed inside compiled code
            t = (a, a[1:], a.copy())     # tuples of arrays: incref/decref traffic
            s += t[0][0] + t[1].sum() + t[2][-1]
        return s

    churn(1)  # compile (starts numba's runtime)
    before = rtsys.get_allocation_stats()
    assert churn(20000) > 0
    after = rtsys.get_allocation_stats()
    print(_numba.NON_ATOMIC_REFCOUNT, after.alloc - before.alloc, after.free - before.free, after.mi_alloc - before.mi_alloc, after.mi_free - before.mi_free)
    """
)


def _run(env_extra):
    env = {**os.environ, "NUMBA_NRT_STATS": "1", **env_extra}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    mode, alloc, free, mi_alloc, mi_free = out.stdout.split()
    return mode == "True", int(alloc), int(free), int(mi_alloc), int(mi_free)


def test_non_atomic_counts_free_every_array():
    mode, alloc, free, mi_alloc, mi_free = _run({"AXLEWISE_ATOMIC_REFCOUNT": "0"})
    assert mode is True
    assert alloc >= 40000  # the churn really allocated
    assert (alloc, mi_alloc) == (free, mi_free)  # and every allocation was freed


def test_atomic_counts_on_request():
    mode, alloc, free, mi_alloc, mi_free = _run({"AXLEWISE_ATOMIC_REFCOUNT": "1"})
    assert mode is False
    assert (alloc, mi_alloc) == (free, mi_free)


INLINE_SCRIPT = textwrap.dedent(
    r"""
    import re
    import numpy as np
    import axlewise
    from numba import njit

    @njit
    def total(a):
        return a[1:].sum()

    assert total(np.ones(4)) == 3.0
    ir = total.inspect_llvm(total.signatures[0])  # the optimised module (function + wrapper)
    calls = len(re.findall(r"call [^@\n]*@NRT_(?:incref|decref)\(", ir))
    inlined = len(re.findall(r"NRT_(?:incref|decref)\.exit", ir))
    print(calls, inlined)
    """
)


def _counts(env_extra):
    env = {**os.environ, **env_extra}
    out = subprocess.run(
        [sys.executable, "-c", INLINE_SCRIPT], env=env, capture_output=True, text=True, check=True
    )
    calls, inlined = out.stdout.split()
    return int(calls), int(inlined)


def test_counts_inlined_in_non_atomic_mode():
    # numba marks its count helpers noinline (its pruning pass needs the calls; the full
    # optimisation runs after it); axlewise's mode lifts the mark, so the counts left are inlined
    calls, inlined = _counts({"AXLEWISE_ATOMIC_REFCOUNT": "1"})
    assert calls > 0 and inlined == 0
    calls, inlined = _counts({"AXLEWISE_ATOMIC_REFCOUNT": "0"})
    assert calls == 0 and inlined > 0


def test_noalias_guard():
    # run_loop is compiled with noalias array arguments: the builder's inputs keep that promise,
    # and a written array passed twice (or a view of it) is refused before the loop runs
    import numpy as np
    import pytest

    from axlewise.road import load_route
    from axlewise.sim.build import build_kernel_inputs
    from axlewise.sim.kernel import check_no_alias
    from axlewise.sim.run import resolve_specs

    veh, sim, drv = resolve_specs("rigid-4x4")
    k = build_kernel_inputs(veh, load_route("circle-200m"), sim, drv)
    args = [*k.head, 0, *k.tail, 0.0]
    check_no_alias(*args)
    bad = list(args)
    bad[11] = args[10]  # pout = inputs
    with pytest.raises(RuntimeError, match="share memory"):
        check_no_alias(*bad)
    bad = list(args)
    bad[9] = k.rec[0]  # the state a view of the recorder
    with pytest.raises(RuntimeError, match="share memory"):
        check_no_alias(*bad)
    bad = list(args)
    bad[4] = k.prob._replace(em_force_max_n=k.aout.em_force_n)  # inside tuples
    with pytest.raises(RuntimeError, match="share memory"):
        check_no_alias(*bad)
    # read-only arrays may be shared (the tyre rows are in two tuples)
    assert np.shares_memory(k.plant.mf, k.ctrl.mf)
