"""plm-margin / ilplm-margin with per-wheel grip data: every wheel end's utilisation
sqrt(Fx_w^2 + Fy_w^2) / D_w <= u_max (machine split equally, brakes split as the kernel splits
them at the margin's level), min-max over wheels when out of reach; no wheel data = the axle
formulation bit for bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from alloc_helpers import (
    capped_rows,
    check_feasible,
    daqp_coupled,
    daqp_plm,
    deliverable_range,
    objective,
    problems,
)
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_alloc_safety import margin_caps

from axlewise.control.allocation import allocate

SETTINGS = dict(
    deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
TOPOS = ("4x4", "6x4", "8x4")
DAQP_ABS_W = 1e-2  # as in test_alloc_safety


def wheel_rows(peak, fy, u):
    """Independent h_w(u) = sqrt(max((u D)^2 - Fy^2, 0))."""
    return np.sqrt(np.maximum((u * peak) ** 2 - fy**2, 0.0))


@st.composite
def wheel_cases(draw):
    """A problem of ``alloc_helpers.problems`` turned into the kernel's per-wheel form: wheel
    peaks D_w and lateral forces Fy_w, the axle row h_l + h_r and the machine bounds within
    +-2 min(h_l, h_r) (as ``apply_wheel_rows``); sometimes an axle without wheel data."""
    p, topo, _ = draw(problems(topology=draw(st.sampled_from(TOPOS))))
    n = p.n_axles
    base = np.maximum(p.friction_limit_n, 1.0)
    split = np.array(draw(st.lists(st.floats(0.2, 0.8), min_size=n, max_size=n)))
    dl = 1.05 * base * split
    dr = 1.05 * base * (1.0 - split)
    fyr = st.sampled_from([0.0, 0.3, 1.0]) | st.floats(0.0, 1.0)
    rl = np.array(draw(st.lists(fyr, min_size=n, max_size=n)))
    rr = np.array(draw(st.lists(fyr, min_size=n, max_size=n)))
    fyl, fyr_ = rl * dl, rr * dr
    no_wheels = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n))) & draw(
        st.booleans()
    )
    hl, hr = wheel_rows(dl, fyl, 1.0), wheel_rows(dr, fyr_, 1.0)
    h = np.where(no_wheels, p.friction_limit_n, hl + hr)
    box = np.where(no_wheels, np.inf, 2 * np.minimum(hl, hr))
    q = dataclasses.replace(
        p,
        friction_limit_n=h,
        em_force_max_n=np.minimum(p.em_force_max_n, box),
        em_force_min_n=np.maximum(p.em_force_min_n, -box),
        axle_fy_n=np.where(no_wheels, 0.3 * h, fyl + fyr_),
        wheel_peak_left_n=np.where(no_wheels, 0.0, dl),
        wheel_peak_right_n=np.where(no_wheels, 0.0, dr),
        wheel_fy_left_n=np.where(no_wheels, 0.0, fyl),
        wheel_fy_right_n=np.where(no_wheels, 0.0, fyr_),
    )
    u_max = draw(st.sampled_from([1.0, 0.9, 0.5, 0.2]) | st.floats(0.02, 1.0))
    return q, topo, u_max


def has_wheels(p):
    return p.wheel_peak_left_n + p.wheel_peak_right_n > 0


def axle_utilisation(p, s):
    """(S1) of an axle without wheel data (independent)."""
    g = np.hypot(p.friction_limit_n, p.axle_fy_n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(g > 0, np.hypot(s, p.axle_fy_n) / np.where(g > 0, g, 1.0), 0.0)


def wheel_utilisation(p, x, y, level):
    """Every wheel end's sqrt(Fx_w^2 + Fy_w^2) / D_w (n, 2): the machine's force split equally,
    the brake force in proportion to max(h_w(level) + x / 2, 0) (the kernel's split at the
    margin's level); an axle without wheel data gets its axle utilisation on both sides."""
    out = np.zeros((p.n_axles, 2))
    sides = ((p.wheel_peak_left_n, p.wheel_fy_left_n), (p.wheel_peak_right_n, p.wheel_fy_right_n))
    c = np.stack([np.maximum(wheel_rows(d, fy, level) + 0.5 * x, 0.0) for d, fy in sides], 1)
    tot = c.sum(1)
    share = np.where(tot > 0, c[:, 0] / np.where(tot > 0, tot, 1.0), 0.5)
    yw = np.stack([y * share, y - y * share], 1)
    for k, (d, fy) in enumerate(sides):
        fx = 0.5 * x + yw[:, k]
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, k] = np.where(d > 0, np.hypot(fx, fy) / np.where(d > 0, d, 1.0), 0.0)
    ax = axle_utilisation(p, x + y)
    out[~has_wheels(p)] = ax[~has_wheels(p), None]
    return out


def slack(p):
    """Utilisation tolerance per wheel (n, 2): relative 1e-8, plus the delivery tolerance
    (1e-9 of the request, REL_TOL) over the wheel's peak force - on a wheel with a tiny peak the
    reference bisection's force rounding is a visible utilisation."""
    f = 2e-9 * max(abs(p.force_request_n), 1.0)
    d = np.stack([p.wheel_peak_left_n, p.wheel_peak_right_n], 1)
    with np.errstate(divide="ignore"):
        return np.where(d > 0, f / np.where(d > 0, d, 1.0), 0.0)[:, :] + 1e-10


def rows_at(p, u, caps):
    """The problem at level u (independent): wheel axles row min(h_l(u) + h_r(u), h) and machine
    box 2 min(h_l(u), h_r(u)); other axles the axle margin row; all capped at ``caps``."""
    w = has_wheels(p)
    hl = wheel_rows(p.wheel_peak_left_n, p.wheel_fy_left_n, u)
    hr = wheel_rows(p.wheel_peak_right_n, p.wheel_fy_right_n, u)
    g2 = p.friction_limit_n**2 + p.axle_fy_n**2
    h_axle = np.sqrt(np.maximum(u * u * g2 - p.axle_fy_n**2, 0.0))
    h = np.minimum(np.where(w, hl + hr, h_axle), p.friction_limit_n)
    box = np.where(w, 2 * np.minimum(hl, hr), np.inf)
    return dataclasses.replace(
        p,
        friction_limit_n=np.minimum(h, caps),
        em_force_max_n=np.minimum(p.em_force_max_n, box),
        em_force_min_n=np.maximum(p.em_force_min_n, -box),
    )


def floor(p):
    """No allocation is below max_w Fy_w / D_w (wheel axles) or Fy / G (other axles)."""
    w = has_wheels(p)
    u = axle_utilisation(p, np.zeros(p.n_axles))[~w].tolist()
    for d, fy in (
        (p.wheel_peak_left_n, p.wheel_fy_left_n),
        (p.wheel_peak_right_n, p.wheel_fy_right_n),
    ):
        u += (fy[w & (d > 0)] / d[w & (d > 0)]).tolist()
    return max(u, default=0.0)


def reference_minmax(p, caps):
    """u* over wheels by bisection on the deliverable range at level u (inf: undeliverable)."""
    f = p.force_request_n
    tol = 1e-9 * max(abs(f), 1)
    lo, hi = deliverable_range(rows_at(p, 1.0, caps))
    if not (lo - tol <= f <= hi + tol):
        return np.inf
    rounding = 1e-12 * max(abs(f), 1)
    u0 = floor(p)
    a, b = 0.0, 1.0
    for _ in range(200):
        m = 0.5 * (a + b)
        lo, hi = deliverable_range(rows_at(p, m, caps))
        if m >= u0 and lo - rounding <= f <= hi + rounding:
            b = m
        else:
            a = m
        if b - a < 1e-13:
            break
    return b


@pytest.mark.slow
@settings(max_examples=5_000, **SETTINGS)
@given(wheel_cases())
def test_every_wheel_within_the_margin_whenever_it_can(case):
    p, _topo, u_max = case
    assume(floor(p) <= 1.0)
    caps = margin_caps(p, u_max)
    u_star = reference_minmax(p, caps)
    for s in ("plm-margin", "ilplm-margin"):
        r = allocate(p, s, u_max=u_max, cruise_axles=None)
        check_feasible(p, r)
        if not np.isfinite(u_star):
            continue
        assert r.status == "optimal", s
        if u_star <= u_max * (1 - 1e-9):
            u = wheel_utilisation(p, r.em_force_n, r.brake_force_n, u_max)
            assert np.all(u <= u_max * (1 + 1e-9) + 1e-12), (s, u, u_max, u_star)
        else:
            level = max(u_max, u_star)
            u = wheel_utilisation(p, r.em_force_n, r.brake_force_n, level)
            assert np.all(u <= level * (1 + 1e-8) + slack(p)), (s, u, u_max, u_star)
        assert np.all(np.abs(r.axle_force_n) <= caps * (1 + 1e-9) + 1e-6), (s, caps)
    # within the limit plm-margin is the loss optimum of the problem at u_max's rows (daqp)
    if np.isfinite(u_star) and u_star <= u_max * (1 - 1e-9) and u_max < 1.0:
        r = allocate(p, "plm-margin", u_max=u_max)
        q = rows_at(p, u_max, caps)
        x, y, flag = daqp_plm(q, p.force_request_n)
        if flag >= 1:
            j_ref = objective(q, x, y) + float(q.brake_loss_a_w_per_n2 @ y**2)
            assert r.objective_w <= j_ref + 1e-7 * max(abs(j_ref), 1.0) + DAQP_ABS_W


@pytest.mark.slow
# most random problems have no u* below 1 (filtered by assume): the filtering is the point here
@settings(
    max_examples=5_000,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(wheel_cases(), st.floats(1e-6, 1.0))
def test_every_wheel_within_u_max_on_feasible_problems(case, t):
    # u_max drawn inside the feasible range [u*, 1): every example is a feasible one
    p, _topo, _ = case
    caps = margin_caps(p, 0.5)  # the same for every u_max < 1
    u_star = reference_minmax(p, caps)
    assume(np.isfinite(u_star) and u_star < 0.999)
    u_max = u_star + t * (0.999 - u_star)
    assume(u_max >= u_star * (1 + 1e-6) + 1e-9)
    for s in ("plm-margin", "ilplm-margin"):
        r = allocate(p, s, u_max=u_max, cruise_axles=None)
        check_feasible(p, r)
        assert r.status == "optimal", s
        u = wheel_utilisation(p, r.em_force_n, r.brake_force_n, u_max)
        assert np.all(u <= u_max * (1 + 1e-9) + 1e-12), (s, u, u_max, u_star)
        assert np.all(np.abs(r.axle_force_n) <= caps * (1 + 1e-9) + 1e-6), (s, caps)


@pytest.mark.slow
@settings(max_examples=800, **SETTINGS)
@given(wheel_cases())
def test_infeasible_branch_is_the_minmax_over_wheels(case):
    daqp = pytest.importorskip("daqp")
    del daqp
    p, _topo, _ = case
    assume(floor(p) <= 1.0)
    caps = margin_caps(p, 0.5)
    u_star = reference_minmax(p, caps)
    assume(np.isfinite(u_star) and u_star > 0.05)
    u_max = 0.5 * u_star
    r = allocate(p, "plm-margin", u_max=u_max)
    assert r.status == "optimal"
    u = wheel_utilisation(p, r.em_force_n, r.brake_force_n, u_star)
    # the largest wheel utilisation is the independent min-max level (no split does better:
    # below u* the request is outside the deliverable range of every split's rows)
    assert np.all(u <= u_star * (1 + 1e-8) + slack(p)), (u, u_star)
    assert u.max() >= u_star * (1 - 1e-6) - 1e-9 or u_star <= floor(p) * (1 + 1e-9)
    # daqp: at u* the request is feasible and the loss is its optimum; just below, infeasible
    q = rows_at(p, u_star, caps)
    x, y, flag = daqp_plm(q, p.force_request_n)
    # at u* the feasible set is (nearly) one point: on a degenerate draw (rows of ~1 N, zero
    # request: seen on an 8x4) daqp's absolute tolerances call it infeasible (flag -1), which
    # says nothing about our solver; the assertions above already hold for it
    assume(flag >= 1)
    # at u* the feasible set is (nearly) one point, and daqp's absolute tolerances (kN
    # scaling) let its point sit a few hundredths of a newton outside the rows, which is worth
    # more than DAQP_ABS_W there (seen: 0.013 W below our exact point): compare only a
    # daqp point that is inside the rows to 1e-6 relative
    t = 1e-6 * max(1.0, float(np.max(q.friction_limit_n)))
    assume(np.all(np.abs(x + y) <= q.friction_limit_n + t))
    assume(np.all(x <= q.em_force_max_n + t) and np.all(x >= q.em_force_min_n - t))
    j_ref = objective(q, x, y) + float(q.brake_loss_a_w_per_n2 @ y**2)
    # a daqp point up to t outside a row can be cheaper by up to t times the loss gradient
    # (seen on CI: 0.0118 W on a 3-axle draw, 3e-5 W beyond the fixed allowance)
    grad_w_per_n = np.abs(2 * q.em_loss_a_w_per_n2 * x + q.em_loss_b_w_per_n) + np.abs(
        2 * q.brake_loss_a_w_per_n2 * y
    )
    allowed = 1e-6 * max(abs(j_ref), 1.0) + DAQP_ABS_W + t * float(np.sum(grad_w_per_n))
    assert r.objective_w <= j_ref + allowed
    if u_star > floor(p) * (1 + 1e-6):
        lo, hi = deliverable_range(rows_at(p, u_star * (1 - 1e-6), caps))
        assert not (lo <= p.force_request_n <= hi)
    ri = allocate(p, "ilplm-margin", u_max=u_max)
    ui = wheel_utilisation(p, ri.em_force_n, ri.brake_force_n, u_star)
    assert np.all(ui <= u_star * (1 + 1e-8) + slack(p)), (ui, u_star)


def test_worked_example_wheel_margin():
    # docs/allocation.md, worked example 4: a 4x4 whose front-right wheel carries a large
    # lateral force (Fy / D = 0.5): the per-wheel margin at u_max 0.4 is out of reach
    d = np.array([30e3, 40e3])
    fyl, fyr = np.array([5e3, 2e3]), np.array([15e3, 1e3])
    hl, hr = wheel_rows(d, fyl, 1.0), wheel_rows(d, fyr, 1.0)
    box = 2 * np.minimum(hl, hr)
    from axlewise.control.allocation import AllocationProblem

    p = AllocationProblem(
        em_force_min_n=np.maximum([-20e3, -20e3], -box),
        em_force_max_n=np.minimum([20e3, 20e3], box),
        em_loss_a_w_per_n2=[1e-4, 1e-4],
        em_loss_b_w_per_n=[0.05, 0.05],
        em_loss_c_w=[300, 300],
        em_loss_off_w=[0, 0],
        brake_force_min_n=[-50e3, -50e3],
        brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[15, 15],
        friction_limit_n=hl + hr,
        force_request_n=30e3,
        axle_fy_n=fyl + fyr,
        wheel_peak_left_n=d,
        wheel_peak_right_n=d,
        wheel_fy_left_n=fyl,
        wheel_fy_right_n=fyr,
    )
    r = allocate(p, "plm-margin", u_max=0.6)  # plm's equal split is within 0.6 on every wheel
    assert r.em_force_n == pytest.approx([15e3, 15e3], rel=1e-12)
    r = allocate(p, "plm-margin", u_max=0.4)
    # axle 2's machine at its 20 kN, axle 1 carries 10 kN: 5 kN per wheel, the right wheel at
    # sqrt(5^2 + 15^2) / 30 = 0.527 (the min-max level, above the floor 15 / 30 = 0.5)
    assert r.em_force_n == pytest.approx([10e3, 20e3], rel=1e-9)
    u = wheel_utilisation(p, r.em_force_n, r.brake_force_n, 0.527)
    assert u.max() == pytest.approx(np.hypot(5e3, 15e3) / 30e3, rel=1e-9)


# ---------------------------------------------------------------- plm-weighted per wheel


def wheel_weight(p, w):
    """q_i of plm-weighted (independent): with wheel data the mean of the two wheel ends'
    u_w^2 = ((s_i / 2)^2 + Fy_w^2) / D_w^2, i.e. w P_ref (1/D_l^2 + 1/D_r^2) / 8; else the
    axle's w P_ref / G_i^2."""
    with np.errstate(divide="ignore"):
        inv = sum(
            np.where(d > 0, 1.0 / np.where(d > 0, d, 1.0) ** 2, 0.0)
            for d in (p.wheel_peak_left_n, p.wheel_peak_right_n)
        )
    g2 = p.friction_limit_n**2 + p.axle_fy_n**2
    axle = np.where(g2 > 0, w * 10e3 / np.where(g2 > 0, g2, 1.0), 0.0)
    return np.where(has_wheels(p), w * 10e3 * inv / 8.0, axle)


@settings(max_examples=2_000, **SETTINGS)
@given(wheel_cases())
def test_weighted_per_wheel_weight_zero_is_plm(case):
    p, _topo, _ = case
    r = allocate(p, "plm-weighted", w=0.0)
    ref = allocate(p, "plm")
    check_feasible(p, r)
    # as test_alloc_safety's (the mapped-path solver at q = 0, not plm's own walk: to rounding)
    scale = max(
        1.0, float(np.max(np.abs(p.friction_limit_n))), float(np.max(np.abs(p.em_force_max_n)))
    )
    assert np.allclose(r.em_force_n, ref.em_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert np.allclose(r.brake_force_n, ref.brake_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert r.objective_w == pytest.approx(ref.objective_w, rel=1e-9, abs=1e-6)
    assert r.status == ref.status


@pytest.mark.slow
@settings(max_examples=800, **SETTINGS)
@given(wheel_cases(), st.sampled_from([0.01, 0.1, 1.0, 10.0, 100.0]) | st.floats(0.0, 1000.0))
def test_weighted_per_wheel_is_the_optimum_of_its_objective(case, w):
    # the path solver against daqp on loss + sum_i q_i s_i^2 with the per-wheel q_i (independent)
    pytest.importorskip("daqp")
    p, _topo, _ = case
    lo, hi = deliverable_range(p)
    f = p.force_request_n
    assume(lo + 1e-6 * (hi - lo) < f < hi - 1e-6 * (hi - lo))
    r = allocate(p, "plm-weighted", w=w)
    check_feasible(p, r)
    q = wheel_weight(p, w)
    h = capped_rows(p, w)
    x, y, flag = daqp_coupled(p, q, h)
    assume(flag >= 1)
    # daqp's tolerances are absolute (kN scaling): on rows of a few newtons its point can be
    # outside the bounds (a positive brake force of 0.5 N seen); compare only feasible points
    t = 1e-6 * max(1.0, float(np.max(p.friction_limit_n)))
    assume(np.all(y <= t) and np.all(y >= p.brake_force_min_n - t))
    assume(np.all(x <= p.em_force_max_n + t) and np.all(x >= p.em_force_min_n - t))
    # against the rows daqp was given: the caps too (a point braking 0.33 N on a capped axle of
    # an 8x4, row 0 N, seen: daqp kept two redundant equalities on that axle only loosely)
    assume(np.all(np.abs(x + y) <= h + t))

    def j(x, y):
        return objective(p, x, y) + float(q @ (x + y) ** 2)

    j_ref, j_ours = j(x, y), j(r.em_force_n, r.brake_force_n)
    assert j_ours <= j_ref + 1e-6 * max(abs(j_ref), 1.0) + DAQP_ABS_W


@st.composite
def equal_wheel_cases(draw):
    p, _topo, _ = draw(problems(topology=draw(st.sampled_from(TOPOS))))
    return p, draw(st.floats(0.0, 200.0))


@settings(max_examples=1_000, **SETTINGS)
@given(equal_wheel_cases())
def test_weighted_per_wheel_equals_axle_for_equal_wheels_without_fy(case):
    # D_l = D_r = D and Fy = 0: mean u_w^2 = (s / 2)^2 / D^2 = s^2 / G^2 with G = 2 D = h
    p, w = case
    d = 0.5 * p.friction_limit_n
    z = np.zeros(p.n_axles)
    axle = dataclasses.replace(
        p,
        axle_fy_n=z,
        em_force_max_n=np.minimum(p.em_force_max_n, 2 * d),
        em_force_min_n=np.maximum(p.em_force_min_n, -2 * d),
    )
    wheel = dataclasses.replace(
        axle, wheel_peak_left_n=d, wheel_peak_right_n=d, wheel_fy_left_n=z, wheel_fy_right_n=z
    )
    ra, rw = allocate(axle, "plm-weighted", w=w), allocate(wheel, "plm-weighted", w=w)
    scale = max(1.0, float(np.max(np.abs(p.friction_limit_n))))
    assert np.allclose(rw.em_force_n, ra.em_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert np.allclose(rw.brake_force_n, ra.brake_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert rw.status == ra.status


def test_weighted_per_wheel_sees_the_unloaded_wheel():
    # a 4x4 in a bend without lateral force data: the front axle's load moved to its right wheel
    # (D = 10 / 50 kN), the rear's not (30 / 30 kN). Both axles have the same row h = 60 kN,
    # so the axle weighting splits equally; the machine force is split equally between the
    # wheels, and the per-wheel weighting sees the front-left wheel's small grip
    from axlewise.control.allocation import AllocationProblem

    dl, dr = np.array([10e3, 30e3]), np.array([50e3, 30e3])
    box = 2 * np.minimum(dl, dr)
    kw = dict(
        em_force_min_n=-np.minimum(15e3, box),
        em_force_max_n=np.minimum(15e3, box),
        em_loss_a_w_per_n2=np.full(2, 1e-4),
        em_loss_b_w_per_n=np.full(2, 0.05),
        em_loss_c_w=np.full(2, 300.0),
        em_loss_off_w=np.zeros(2),
        brake_force_min_n=np.full(2, -1e5),
        brake_loss_a_w_per_n2=np.full(2, 1e-7),
        axle_speed_mps=np.full(2, 10.0),
        friction_limit_n=dl + dr,
        axle_fy_n=np.zeros(2),
        force_request_n=20e3,
    )
    axle = AllocationProblem(**kw)
    z = np.zeros(2)
    wheel = AllocationProblem(
        **kw, wheel_peak_left_n=dl, wheel_peak_right_n=dr, wheel_fy_left_n=z, wheel_fy_right_n=z
    )
    w = 10.0
    ra, rw = allocate(axle, "plm-weighted", w=w), allocate(wheel, "plm-weighted", w=w)
    # closed form (traction, no brakes, inside the bounds): 2 (a + q_i) x_i + b equal on both
    # axles and x_1 + x_2 = F, so x_1 = F k_1 / (k_1 + k_2) with k_i = 1 / (a + q_i);
    # q = w P_ref / h^2 = 2.78e-5 on both axles (axle), w P_ref (1/D_l^2 + 1/D_r^2) / 8 =
    # 1.30e-4 (front) and 2.78e-5 (rear) W/N^2 per wheel: x_1 = 10.0 kN and 7.14 kN
    for r, p, x1 in ((ra, axle, 10e3), (rw, wheel, 7142.9)):
        k = 1.0 / (1e-4 + wheel_weight(p, w))
        assert r.em_force_n[0] == pytest.approx(20e3 * k[0] / k.sum(), rel=1e-9)
        assert r.em_force_n[0] == pytest.approx(x1, abs=0.1)
        assert r.em_force_n.sum() == pytest.approx(20e3, rel=1e-12)
