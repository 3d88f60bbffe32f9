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
    # a third-party strategy: not one of the built-in functions, so it takes the plugin loop
    return plm(prob, request_n, time_s, params, state, out)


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
    # same compiled arithmetic through the other loop: the same table, bit for bit
    assert a.table.equals(b.table)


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
