"""ILPLM-study (Fig 4.2 branches, literally), ILPLM (the same plus full PLM as a candidate) and
ILPLM-exact (enumeration, hysteresis)."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from alloc_helpers import daqp_plm, deliverable_range, make_problem, objective, problems
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from axlewise.control.allocation import allocate, make_params, new_state
from axlewise.control.allocation.problem import STATE_MASK, STATE_SWITCH_TIME0

# axle 1: cruise PMSM (off-loss 700 W: magnets, no clutch); axle 2: startability IM (off-loss 0)


def test_cruise_axle_alone_when_it_can():
    r = allocate(make_problem(force_request_n=12e3), "ilplm-study")
    np.testing.assert_allclose(r.em_force_n, [12e3, 0.0])
    assert list(r.em_on) == [True, False]
    assert r.em_idle_loss_w == pytest.approx(800.0 + 0.0)  # c of the PMSM + off-loss of the IM
    assert "axle 2: machine switched off" in r.active_constraints
    # braking within the cruise machine's regeneration: also alone (the IM-axle brake costs v|y|)
    r = allocate(make_problem(force_request_n=-20e3), "ilplm-study")
    np.testing.assert_allclose(r.em_force_n, [-20e3, 0.0])
    assert np.all(r.brake_force_n == 0.0)
    # ... where both machines on (plm) are cheaper: ilplm takes that, the study does not
    il = allocate(make_problem(force_request_n=-20e3), "ilplm")
    pl = allocate(make_problem(force_request_n=-20e3), "plm")
    assert list(il.em_on) == [True, True] and il.objective_w == pytest.approx(
        pl.objective_w, rel=1e-12
    )
    assert il.objective_w < r.objective_w
    # at 12 kN the study's choice (IM off) is the cheaper one: ilplm keeps it
    il = allocate(make_problem(force_request_n=12e3), "ilplm")
    np.testing.assert_allclose(il.em_force_n, [12e3, 0.0])
    assert list(il.em_on) == [True, False]


def test_beyond_the_cruise_axle_compares_brakes_and_startability_machine():
    # traction beyond the PMSM: brakes cannot help, so PMSM + IM
    r = allocate(make_problem(force_request_n=60e3), "ilplm-study")
    assert list(r.em_on) == [True, True] and r.delivered_n == pytest.approx(60e3)
    # braking beyond the PMSM with an IM that can regenerate: PMSM + IM is cheaper than braking
    r = allocate(make_problem(force_request_n=-70e3), "ilplm-study")
    assert list(r.em_on) == [True, True] and np.all(r.brake_force_n == 0.0)
    # IM regen too weak to reach -70 kN: PMSM + startability-axle brake
    r = allocate(make_problem(em_force_min_n=[-40e3, -10e3], force_request_n=-70e3), "ilplm-study")
    assert list(r.em_on) == [True, False]
    np.testing.assert_allclose(r.em_force_n, [-40e3, 0.0])
    np.testing.assert_allclose(r.brake_force_n, [0.0, -30e3])


def test_falls_back_to_plm_when_no_configuration_delivers():
    p = make_problem(
        em_force_min_n=[-40e3, -10e3], friction_limit_n=[1e6, 40e3], force_request_n=-100e3
    )
    r = allocate(p, "ilplm-study")
    rp = allocate(p, "plm")
    np.testing.assert_allclose(r.em_force_n, rp.em_force_n)
    np.testing.assert_allclose(r.brake_force_n, rp.brake_force_n)
    assert r.delivered_n == pytest.approx(-100e3) and r.brake_force_n[0] < 0.0


def test_cruise_role_from_params_changes_the_choice():
    p = make_problem(force_request_n=12e3)
    # with the IM declared the cruise machine, the IM drives alone and the PMSM idles (700 W)
    r = allocate(p, "ilplm-study", cruise_axles=(1,))
    assert list(r.em_on) == [False, True]
    assert r.em_idle_loss_w == pytest.approx(700.0 + 1200.0)
    # that choice (4252 W) is dearer than both on (3225.8 W): ilplm falls back on plm
    il = allocate(p, "ilplm", cruise_axles=(1,))
    assert list(il.em_on) == [True, True]
    assert il.objective_w == pytest.approx(allocate(p, "plm").objective_w, rel=1e-12)


def test_exact_takes_the_global_minimum_including_idle_losses():
    p = make_problem(force_request_n=-20e3)
    ex = allocate(p, "ilplm-exact")
    # the IM costs 1200 W on and 0 W off; both on saves load loss here: exact (and ilplm, via
    # its plm candidate) see it, the study's flowchart not
    assert list(ex.em_on) == [True, True]
    assert ex.objective_w < allocate(p, "ilplm-study").objective_w
    assert ex.objective_w == pytest.approx(
        allocate(p, "ilplm").objective_w, rel=1e-12
    )  # plm = both on
    # light cruise: IM off wins
    assert list(allocate(p.with_request(12e3), "ilplm-exact").em_on) == [True, False]


def test_hysteresis_dwell_margin_and_safety_switch():
    p = make_problem()
    params = make_params(min_dwell_s=5.0)
    state = new_state()
    r = allocate(p.with_request(12e3), "ilplm-exact", params=params, state=state, time_s=0.0)
    assert list(r.em_on) == [True, False] and state[STATE_MASK] == 1.0
    # 60 kN needs both machines: switched at once although the dwell has not passed
    r = allocate(p.with_request(60e3), "ilplm-exact", params=params, state=state, time_s=0.1)
    assert list(r.em_on) == [True, True] and r.status == "optimal"
    assert state[STATE_SWITCH_TIME0 + 1] == 0.1
    # back to 12 kN within the dwell: the IM stays on
    r = allocate(p.with_request(12e3), "ilplm-exact", params=params, state=state, time_s=0.2)
    assert list(r.em_on) == [True, True] and r.delivered_n == pytest.approx(12e3)
    # after the dwell it switches off
    r = allocate(p.with_request(12e3), "ilplm-exact", params=params, state=state, time_s=5.2)
    assert list(r.em_on) == [True, False] and state[STATE_SWITCH_TIME0 + 1] == 5.2
    # a loss margin larger than the saving keeps the current set
    big_margin = make_params(loss_margin_w=1e6)
    st = new_state()
    allocate(p.with_request(60e3), "ilplm-exact", params=big_margin, state=st, time_s=0.0)
    r = allocate(p.with_request(12e3), "ilplm-exact", params=big_margin, state=st, time_s=1.0)
    assert list(r.em_on) == [True, True]
    # without hysteresis the result does not depend on the state
    free = allocate(p.with_request(12e3), "ilplm-exact")
    assert list(free.em_on) == [True, False]


@settings(max_examples=600, deadline=None, database=None, derandomize=True)
@given(problems(), st.sampled_from([None, 0.3, 1.0]))
def test_exact_is_the_minimum_over_on_sets_despite_skipped_sets(case, first):
    # ilplm-exact skips the solve of an on/off set that provably cannot win (its reach falls
    # short of the request, or its Lagrangian bound is above the best loss so far); the result
    # must still be no worse than any set's optimum (daqp, every set), also with a held set from
    # a previous call (hysteresis off: it may only win ties). (That the skipping changes no
    # result at all was checked against the enumeration without it: bit-identical on 12 000
    # problems of benchmarks/bench_allocation.py, 4x4 to 6x6, each with and without hysteresis.)
    pytest.importorskip("daqp")
    p, _topo, _ = case
    f = p.force_request_n
    lo, hi = deliverable_range(p)
    assume(lo < f < hi)
    has = (p.em_force_max_n > p.em_force_min_n) | (p.em_loss_c_w != 0) | (p.em_loss_off_w != 0)
    machines = np.flatnonzero(has)
    best = np.inf
    for bits in itertools.product([False, True], repeat=machines.size):
        on = np.zeros(p.n_axles, bool)
        on[machines[list(bits)]] = True
        q = dataclasses.replace(p, em_force_min_n=np.where(on | ~has, p.em_force_min_n, 0.0))
        q = dataclasses.replace(q, em_force_max_n=np.where(on | ~has, p.em_force_max_n, 0.0))
        x, y, flag = daqp_plm(q, f, em_on=on | ~has)
        if flag >= 1 and abs(x.sum() + y.sum() - f) <= 1e-6 * max(abs(f), 1.0):
            best = min(best, objective(p, x, y, on | ~has) + float(p.brake_loss_a_w_per_n2 @ y**2))
    assume(np.isfinite(best))
    state = new_state()
    if first is not None:
        allocate(p.with_request(first * f), "ilplm-exact", state=state, time_s=0.0)
    r = allocate(p, "ilplm-exact", state=state, time_s=0.01)
    assert r.status == "optimal"
    tol = 1e-7 * max(abs(best), 1.0) + 1e-2  # daqp's primal tolerance (see test_alloc_safety)
    assert r.objective_w <= best + tol, (r.objective_w, best)
