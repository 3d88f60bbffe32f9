"""The kernel's plumbing: cached built-in path, plugin path, recorder flushing."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from numba import njit

import axlewise as aw
from axlewise.control.allocation import plm, register_strategy
from axlewise.control.allocation.dispatch import BUILTIN, NO_BUILTIN_ID, builtin_id
from axlewise.control.allocation.registry import STRATEGIES


def test_builtin_ids_follow_identity():
    assert [builtin_id(f) for f in BUILTIN] == list(range(len(BUILTIN)))
    assert builtin_id(STRATEGIES["plm"]) == 1
    assert builtin_id(njit(lambda *a: 0)) == NO_BUILTIN_ID


@njit(cache=True)
def _plm_copy(prob, request_n, time_s, params, state, out):
    # a third-party strategy: not one of the built-in functions; the cached loop calls it
    # through its address like any built-in
    return plm(prob, request_n, time_s, params, state, out)


@njit
def _returns_float(prob, request_n, time_s, params, state, out):
    return 0.5


@njit
def _does_not_type(prob, request_n, time_s, params, state, out):
    return prob.no_such_field[0]


@njit
def _raises(prob, request_n, time_s, params, state, out):
    if time_s >= 0.0:
        raise ValueError("raised inside the strategy")
    return 0


def _python_strategy(prob, request_n, time_s, params, state, out):
    return 0


@pytest.mark.slow
def test_plugin_strategy_runs_and_equals_the_builtin():
    register_strategy("plm-plugin-test", _plm_copy)
    try:
        a = aw.simulate("rigid-4x4", "circle-200m", "plm", mu=0.8)
        b = aw.simulate("rigid-4x4", "circle-200m", "plm-plugin-test", mu=0.8)
    finally:
        STRATEGIES.pop("plm-plugin-test")
    assert b.metadata["strategy"] == "plm-plugin-test"
    assert b.stop_reason == a.stop_reason == "distance"
    # same compiled arithmetic through another address: the same table, bit for bit
    assert a.table.equals(b.table)


@pytest.mark.parametrize(
    "fn, words",
    [
        (_returns_float, "returns an integer status code, this one float64"),
        (_does_not_type, "does not compile for the shared signature"),
        (_python_strategy, "must be a numba @njit function"),
    ],
)
def test_a_strategy_that_cannot_serve_is_one_input_error(fn, words):
    from axlewise.errors import InputError

    register_strategy("bad-plugin-test", fn)
    try:
        with pytest.raises(InputError, match=words) as err:
            aw.simulate("rigid-4x4", "circle-200m", "bad-plugin-test", mu=0.8)
    finally:
        STRATEGIES.pop("bad-plugin-test")
    assert "bad-plugin-test" in str(err.value)


def test_an_exception_inside_the_strategy_reaches_the_caller():
    # the indirect call propagates numba's exception status like a direct call
    register_strategy("raising-plugin-test", _raises)
    try:
        with pytest.raises(ValueError, match="raised inside the strategy"):
            aw.simulate("rigid-4x4", "circle-200m", "raising-plugin-test", mu=0.8)
    finally:
        STRATEGIES.pop("raising-plugin-test")


def test_compile_jobs_are_shared_by_cost():
    from axlewise.sim.run import COMPILE_COST_S, _share

    jobs = ["loop", "efu", "plm", "ilplm"]
    groups = _share(jobs, 2)
    assert sorted(j for g in groups for j in g) == sorted(jobs)
    assert groups[0] == ["loop"]  # the dearest alone, the three strategies together
    cost = [sum(COMPILE_COST_S[j] for j in g) for g in groups]
    assert max(cost) == COMPILE_COST_S["loop"]
    assert _share(jobs, 1) == [sorted(jobs, key=lambda j: -COMPILE_COST_S[j])]
    assert len(_share(["efu"], 2)) == 1  # no empty group


def test_recorder_flushes_keep_every_row(monkeypatch):
    from axlewise.sim import run

    ref = aw.simulate("rigid-6x4", "circle-200m", "efu", mu=0.8)
    monkeypatch.setattr(run, "RECORDER_ROWS", 7)  # flushes every 7 rows, mid-chunk
    small = aw.simulate("rigid-6x4", "circle-200m", "efu", mu=0.8)
    assert len(ref.table) > 300
    assert ref.table.equals(small.table)
    t = small.table["time_s"].to_numpy()
    assert np.all(np.diff(t) > 0)


def test_table_dtypes_and_exact_figures_against_float64():
    r = aw.simulate("rigid-4x4", "circle-200m", "plm", mu=0.8)
    exact = aw.simulate(
        "rigid-4x4", "circle-200m", "plm", mu=0.8, overrides={"sim.record_precision": "float64"}
    )
    dt = r.table.dtypes
    assert dt["time_s"] == np.float64 and dt["soc"] == np.float64
    assert dt["energy_battery_j"] == np.float32 and dt["energy_axle1_em_loss_j"] == np.float32
    assert dt["wheel1L_fx_n"] == np.float32 and dt["speed_mps"] == np.float32
    assert dt["axle1_em_on"] == np.int8 and dt["allocation_status"] == np.int8
    assert (exact.table.dtypes == np.float64).all()
    for c in r.table.columns:
        a, b = r.table[c].to_numpy(), exact.table[c].to_numpy()
        if a.dtype == np.int8:  # flags and enumerations: exact
            np.testing.assert_array_equal(a, b, err_msg=c)
        else:
            np.testing.assert_array_equal(a, b.astype(a.dtype), err_msg=c)
    # the loop's float64 integrals at the ends: every energy figure equals the float64 run's
    ends = r.metadata["integral_ends"]
    assert ends["rows"] == len(r.table)
    for c, (first, last) in ends["columns"].items():
        x = exact.table[c].to_numpy()
        assert (first, last) == (x[0], x[-1]), c
    s, s64 = aw.metrics.summary(r), aw.metrics.summary(exact)
    for k in s:
        if k.startswith(("energy_", "loss_share_", "battery_kwh", "efficiency", "regen")) or k in (
            "normalised_energy",
            "closure_error",
            "slip_long_share_work",
            "slip_long_per_traction",
            "switch_count",
        ):
            assert s[k] == s64[k] or (s[k] != s[k] and s64[k] != s64[k]), k


def test_result_table_bytes_per_row():
    r = aw.simulate("rigid-6x4", "circle-200m", "efu", mu=0.8)
    per_row = r.table.memory_usage(index=False).sum() / len(r.table)
    assert per_row == sum(d.itemsize for d in r.table.dtypes)
    # 3 float64 columns, int8 flags, float32 for the rest: under half of all-float64
    assert per_row < 0.5 * 8 * r.table.shape[1]


FRESH = textwrap.dedent(
    """
    import time
    from numba.core import event
    import axlewise as aw
    seconds = []
    class Listener(event.Listener):
        def on_start(self, ev):
            self.t = time.perf_counter()
        def on_end(self, ev):
            seconds.append(time.perf_counter() - self.t)
    event.register("numba:compile", Listener())
    for s in ("efu", "plm", "ilplm", "ilplm-exact", "ilplm-study"):
        r = aw.simulate("rigid-6x4", "circle-200m", s, mu=0.8)
        assert r.stop_reason == "distance"
    print(len(seconds), sum(seconds))
    """
)


@pytest.mark.slow
def test_a_fresh_process_compiles_nothing_after_the_first_run():
    # the first process fills numba's disk cache (if a test before it has not); the second
    # must load everything: no compilation at all for the built-in strategies
    subprocess.run([sys.executable, "-c", FRESH], check=True, capture_output=True, text=True)
    out = subprocess.run([sys.executable, "-c", FRESH], check=True, capture_output=True, text=True)
    n, seconds = out.stdout.split()
    assert int(n) == 0, f"{n} functions compiled in {float(seconds):.2f} s in a fresh process"
