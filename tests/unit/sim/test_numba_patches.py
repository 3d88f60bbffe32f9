"""axlewise's compile-time patches of numba (``axlewise._numba``) change nothing numba produces.

The patches make the closed loop's cold compile ~4x faster (issue 10). Each is checked
against numba's own code here; the golden regressions (tests/regression) check that the
compiled kernel still computes the same figures to 1e-9.
"""

from __future__ import annotations

import copy

import pytest
from numba import njit
from numba.core import ssa
from numba.core.compiler import Flags
from numba.core.targetconfig import TargetConfig

from axlewise import _numba


def test_every_patch_is_active_on_this_numba():
    # a numba whose sources no longer match keeps its own code (the patch is skipped): then
    # this test says so, and the cold compile is slow again
    assert _numba.SHARED_INLINE_MEMO
    assert _numba.REUSED_INLINE_FRONT_END
    assert _numba.SPARSE_SSA


def _flag_sets():
    a, b, c, d = Flags(), Flags(), Flags(), Flags()
    b.nrt = True
    c.nrt = True
    c.error_model = "numpy"
    d.nrt = False  # set explicitly to its default: equal to an unset one
    return [a, b, c, d]


def test_flags_equality_and_hash_are_numba_s():
    full_eq = TargetConfig.__eq__.__wrapped__
    full_hash = TargetConfig.__hash__.__wrapped__
    sets = _flag_sets()
    for x in sets:
        assert hash(x) == full_hash(x)
        for y in sets:
            assert (x == y) == full_eq(x, y), (x, y)
    assert sets[0] == sets[3] and sets[0] != sets[1] and sets[1] != sets[2]


def _dump(blocks) -> list[str]:
    return [f"{label}: {stmt}" for label, blk in blocks.items() for stmt in blk.body]


@pytest.mark.slow
def test_sparse_ssa_gives_numba_s_ir_on_the_kernel_s_own_functions(monkeypatch):
    # every SSA reconstruction of a real compile (inlined helpers included) is run again with
    # numba's own algorithm on a copy of its input, and the two IRs must print the same
    from axlewise.control.allocation.ilplm import ilplm
    from axlewise.control.allocation.margin import plm_margin
    from axlewise.sim.run import _tiny_run, strategy_arg_types

    captured = []
    patched = ssa._run_ssa

    def capture(blocks):
        before = copy.deepcopy(blocks)
        after = patched(blocks)
        captured.append((before, _dump(after)))
        return after

    monkeypatch.setattr(ssa, "_run_ssa", capture)
    _, k = _tiny_run()
    for fn in (plm_margin, ilplm):  # fresh, uncached dispatchers: compiled here
        njit(fn.py_func).compile(strategy_arg_types(k))
    assert len(captured) >= 2
    phis = stmts = 0
    for before, after in captured:
        assert _dump(patched.__wrapped__(before)) == after
        stmts += len(after)
        phis += sum(" = phi(" in line for line in after)
    assert stmts > 1000 and phis > 10  # real functions with real SSA work, not a toy
