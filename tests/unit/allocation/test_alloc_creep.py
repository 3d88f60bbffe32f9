"""Creep-aware loss (``creep_w_per_n2``, ``sim.allocation_creep``): the tyres' creep k (x + y)^2 in
the objective of plm / ilplm / ilplm-exact, solved exactly (creep.py)."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from alloc_helpers import (
    check_feasible,
    daqp_coupled,
    deliverable_range,
    make_problem,
    objective,
    problems,
)
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from axlewise.control.allocation import AllocationProblem, allocate, build_problem
from axlewise.control.allocation.build import axle_creep_w_per_n2, creep_coefficient
from axlewise.errors import InputError
from axlewise.specs.loader import load_vehicle
from axlewise.vehicle.tyre import mf_slip_stiffness, pack_mf

SETTINGS = dict(
    deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
#: daqp's primal tolerance in its kN scaling (see test_alloc_safety.py)
DAQP_ABS_W = 1e-2


@st.composite
def creep_cases(draw):
    """A problem of ``alloc_helpers.problems`` with creep coefficients of a truck's size.

    k = v / 4 (1/K_l + 1/K_r) with K of 0.2-2 MN per wheel end (K_x/F_z ~ 10-20 at 10-100 kN).
    """
    p, topo, _ = draw(problems())
    n = p.n_axles
    stiff = np.array(draw(st.lists(st.floats(2e5, 2e6), min_size=n, max_size=n)))
    zero = np.array(draw(st.lists(st.sampled_from([False] * 4 + [True]), min_size=n, max_size=n)))
    k = np.where(zero, 0.0, 0.5 * p.axle_speed_mps / stiff)
    return dataclasses.replace(p, creep_w_per_n2=k), topo


def creep_w(p: AllocationProblem, x, y) -> float:
    return float(p.creep_w_per_n2 @ (np.asarray(x) + np.asarray(y)) ** 2)


def daqp_creep(p: AllocationProblem, em_on=None):
    """Optimum of loss + sum k (x + y)^2 by daqp (x, y, flag); machines off have zero bounds."""
    pytest.importorskip("daqp")
    return daqp_coupled(p, p.creep_w_per_n2, em_on=em_on)


def test_closed_form_two_machines_share_by_loss_plus_creep_curvature():
    # interior optimum: b + 2 (a_i + k_i) x_i = lam on both axles (no brake, no bound active)
    a = np.array([5e-6, 8e-6])
    b = np.array([0.05, 0.1])
    k = np.array([1e-5, 4e-6])
    p = make_problem(
        em_loss_a_w_per_n2=a, em_loss_b_w_per_n=b, force_request_n=12e3, creep_w_per_n2=k
    )
    r = allocate(p, "plm")
    w = 1.0 / (2.0 * (a + k))
    lam = (12e3 + float(np.sum(b * w))) / float(np.sum(w))
    x = (lam - b) * w
    np.testing.assert_allclose(r.em_force_n, x, rtol=1e-12)
    assert r.creep_loss_w == pytest.approx(float(k @ x**2), rel=1e-12)
    assert r.objective_w == pytest.approx(objective(p, x, np.zeros(2)) + float(k @ x**2), rel=1e-12)
    # without creep the split is the study's (eq 4.9)
    r0 = allocate(dataclasses.replace(p, creep_w_per_n2=None), "plm")
    assert r0.creep_loss_w == 0.0
    assert abs(r0.em_force_n[0] - x[0]) > 100.0  # creep moves force off the soft axle


@settings(max_examples=400, **SETTINGS)
@given(problems())
def test_zero_creep_is_the_study_objective_bit_for_bit(case):
    p, _, _ = case
    q = dataclasses.replace(p, creep_w_per_n2=np.zeros(p.n_axles))
    for s in ("plm", "ilplm", "ilplm-exact", "plm-weighted"):
        r, r0 = allocate(q, s), allocate(p, s)
        assert np.array_equal(r.em_force_n, r0.em_force_n), s
        assert np.array_equal(r.brake_force_n, r0.brake_force_n), s
        assert r.objective_w == r0.objective_w


@settings(max_examples=500, **SETTINGS)
@given(creep_cases())
def test_plm_with_creep_is_the_optimum_of_loss_plus_creep(case):
    p, _ = case
    lo, hi = deliverable_range(p)
    f = p.force_request_n
    assume(lo + 1e-6 * (hi - lo) < f < hi - 1e-6 * (hi - lo))
    r = allocate(p, "plm")
    check_feasible(p, r)
    assert abs(r.unmet_n) <= 1e-6 * max(abs(f), 1.0)
    x, y, flag = daqp_creep(p)
    assume(flag >= 1)
    j_ref = objective(p, x, y) + creep_w(p, x, y)
    j = objective(p, r.em_force_n, r.brake_force_n) + creep_w(p, r.em_force_n, r.brake_force_n)
    assert j <= j_ref + 1e-6 * max(abs(j_ref), 1.0) + DAQP_ABS_W
    assert r.creep_loss_w == pytest.approx(creep_w(p, r.em_force_n, r.brake_force_n), rel=1e-9)


@settings(max_examples=200, **SETTINGS)
@given(creep_cases())
def test_ilplm_exact_with_creep_is_the_best_on_set(case):
    # the global optimum over machine on/off sets of loss + idle + creep, against daqp per set
    p, _ = case
    lo, hi = deliverable_range(p)
    f = p.force_request_n
    assume(lo + 1e-6 * (hi - lo) < f < hi - 1e-6 * (hi - lo))
    r = allocate(p, "ilplm-exact")
    r_plm = allocate(p, "plm")
    r_il = allocate(p, "ilplm")
    assert r.objective_w <= r_plm.objective_w + 1e-9 * max(abs(r_plm.objective_w), 1.0)
    assert r_il.objective_w <= r_plm.objective_w + 1e-9 * max(abs(r_plm.objective_w), 1.0)
    best = np.inf
    n = p.n_axles
    for on in itertools.product([False, True], repeat=n):
        x, y, flag = daqp_creep(p, on)
        if flag < 1 or abs(float(np.sum(x + y)) - f) > 1e-3 * max(abs(f), 1.0):
            continue
        best = min(best, objective(p, x, y, on) + creep_w(p, x, y))
    assume(np.isfinite(best))
    j = objective(p, r.em_force_n, r.brake_force_n, r.em_on) + creep_w(
        p, r.em_force_n, r.brake_force_n
    )
    assert j <= best + 1e-6 * max(abs(best), 1.0) + DAQP_ABS_W
    assert r.objective_w == pytest.approx(j, rel=1e-9, abs=1e-9)


def test_creep_coefficient_closed_form_and_the_vehicle_builder():
    assert creep_coefficient(10.0, 4e5, 4e5) == pytest.approx(10.0 / 4 * 2 / 4e5)
    assert creep_coefficient(10.0, 4e5, 0.0) == pytest.approx(10.0 / 4 / 4e5)  # lifted wheel
    assert creep_coefficient(-1.0, 4e5, 4e5) == 0.0
    veh = load_vehicle("rigid-6x4")
    fz = np.array([86985.0, 86985.0, 74556.0])
    k = axle_creep_w_per_n2(veh, 11.0, fz)
    for i, axle in enumerate(veh.axles):
        nt = 2 if axle.dual_tyres else 1
        mf = pack_mf(axle.tyre).reshape(1, -1)
        k_end = nt * mf_slip_stiffness(mf, 0, fz[i] / 2 / nt)
        # K_x/F_z of the calibrated preset: 13-18 per unit slip at these loads
        assert 12.0 < k_end / (fz[i] / 2) < 19.0
        assert k[i] == pytest.approx(11.0 / 4 * 2 / k_end, rel=1e-12)
    p = build_problem(
        veh, axle_speed_mps=11.0, axle_fz_n=fz, mu=0.4, force_request_n=15e3, creep=True
    )
    np.testing.assert_allclose(p.creep_w_per_n2, k, rtol=1e-12)
    p0 = build_problem(veh, axle_speed_mps=11.0, axle_fz_n=fz, mu=0.4, force_request_n=15e3)
    assert not p0.creep_w_per_n2.any()
    # creep spreads plm's traction over the bogie: axle 2 (dual tyres, stiffer) takes more
    assert allocate(p, "plm").em_force_n[1] > allocate(p0, "plm").em_force_n[1] + 500.0


@pytest.mark.parametrize("bad", [[-1e-6, 0.0], [np.nan, 0.0], [1e-6]])
def test_bad_creep_coefficients_name_the_field(bad):
    with pytest.raises(InputError) as e:
        make_problem(creep_w_per_n2=bad)
    assert "creep_w_per_n2" in str(e.value)
