"""Safety-aware strategies: plm-margin, ilplm-margin (tyre-utilisation limit, min-max fallback) and
plm-weighted (loss + w P_ref sum u^2); their parameters as validated inputs."""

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

from axlewise.control.allocation import AllocationProblem, allocate, new_state
from axlewise.control.allocation.params import resolve_strategy_params
from axlewise.control.allocation.problem import make_params
from axlewise.errors import InputError

SETTINGS = dict(
    deadline=None, database=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
TOPOS = ("4x4", "6x4", "8x4")
#: daqp works to a primal tolerance (1e-6 in its kN scaling); its solutions may violate a row by ~0.01 N,
#: which with marginal losses below 1 W/N is below 0.01 W (real losses are >= hundreds of W)
DAQP_ABS_W = 1e-2


@st.composite
def safety_cases(draw, topology=None):
    """A problem of ``alloc_helpers.problems`` with lateral forces, and a utilisation limit."""
    p, topo, _ = draw(problems(topology=topology or draw(st.sampled_from(TOPOS))))
    n = p.n_axles
    ratio = np.array(
        draw(
            st.lists(st.sampled_from([0.0, 0.3, 1.0]) | st.floats(0.0, 2.0), min_size=n, max_size=n)
        )
    )
    fy = ratio * p.friction_limit_n  # any Fy >= 0 gives a consistent circle G = sqrt(h^2 + Fy^2)
    p = dataclasses.replace(p, axle_fy_n=fy)
    u_max = draw(st.sampled_from([1.0, 0.9, 0.5, 0.2]) | st.floats(0.02, 1.0))
    return p, topo, u_max


def utilisation(p: AllocationProblem, s: np.ndarray) -> np.ndarray:
    """Independent: sqrt(s^2 + Fy^2) / sqrt(h^2 + Fy^2), 0 on an unloaded axle."""
    g = np.hypot(p.friction_limit_n, p.axle_fy_n)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(g > 0, np.hypot(s, p.axle_fy_n) / np.where(g > 0, g, 1.0), 0.0)


def unpowered(p: AllocationProblem) -> np.ndarray:
    """Axles without a machine (no force range, no idle losses)."""
    return (p.em_force_max_n <= p.em_force_min_n) & (p.em_loss_c_w == 0) & (p.em_loss_off_w == 0)


def margin_caps(p: AllocationProblem, u_max: float) -> np.ndarray:
    """The margin strategies' cap rows: in braking (u_max < 1) an axle without a machine keeps
    at most the force plm gives it; inf elsewhere."""
    caps = np.full(p.n_axles, np.inf)
    if u_max < 1.0 and p.force_request_n < 0.0:
        s = allocate(p, "plm").axle_force_n
        caps[unpowered(p)] = np.abs(s[unpowered(p)])
    return caps


def rows_at(p: AllocationProblem, u: float, caps=None) -> AllocationProblem:
    """The problem with every row tightened to utilisation ``u`` (independent formula), and
    capped at ``caps`` (G stays the original problem's circle)."""
    g2 = p.friction_limit_n**2 + p.axle_fy_n**2
    h = np.minimum(np.sqrt(np.maximum(u * u * g2 - p.axle_fy_n**2, 0.0)), p.friction_limit_n)
    if caps is not None:
        h = np.minimum(h, caps)
    return dataclasses.replace(p, friction_limit_n=h)


def reference_minmax(p: AllocationProblem, caps=None) -> float:
    """u* by bisection on the deliverable range of the tightened problem (inf if undeliverable)."""
    f = p.force_request_n
    tol = 1e-9 * max(abs(f), 1)  # the strategies' delivery tolerance (REL_TOL)
    lo, hi = deliverable_range(rows_at(p, 1.0, caps))
    if not (lo - tol <= f <= hi + tol):
        return np.inf
    # within the bisection only the rounding of the sums (a request exactly at capability may
    # exceed the summed capability by an ulp); the delivery tolerance would let the reference
    # level sit below the exact one by tol / G
    rounding = 1e-12 * max(abs(f), 1)
    # no axle's utilisation is below its lateral part Fy / G, whatever its longitudinal force
    u0 = float(utilisation(p, np.zeros(p.n_axles)).max())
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


@settings(max_examples=2_000, **SETTINGS)
@given(safety_cases(), st.sampled_from([0.0]))
def test_weight_zero_is_plm(case, w):
    p, _topo, _ = case
    r = allocate(p, "plm-weighted", w=w)
    ref = allocate(p, "plm")
    check_feasible(p, r)
    scale = max(
        1.0, float(np.max(np.abs(p.friction_limit_n))), float(np.max(np.abs(p.em_force_max_n)))
    )
    assert np.allclose(r.em_force_n, ref.em_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert np.allclose(r.brake_force_n, ref.brake_force_n, rtol=1e-9, atol=1e-7 * scale)
    assert r.objective_w == pytest.approx(ref.objective_w, rel=1e-9, abs=1e-6)
    assert r.status == ref.status


@settings(max_examples=500, **SETTINGS)
@given(safety_cases(), st.sampled_from([0.01, 0.1, 1.0, 10.0, 100.0]) | st.floats(0.0, 1000.0))
def test_weighted_is_the_optimum_of_its_objective(case, w):
    # the exact path solver against daqp on the same QP (the utilisation term is a coupled quadratic)
    pytest.importorskip("daqp")
    p, _topo, _ = case
    lo, hi = deliverable_range(p)
    f = p.force_request_n
    assume(lo + 1e-6 * (hi - lo) < f < hi - 1e-6 * (hi - lo))
    r = allocate(p, "plm-weighted", w=w)
    g2 = p.friction_limit_n**2 + p.axle_fy_n**2
    # rows: the tyre's, and in braking (w > 0) an unpowered axle's cap at plm's force (S2a)
    h = capped_rows(p, w)
    q = np.where(g2 > 0, w * 10e3 / np.where(g2 > 0, g2, 1.0), 0.0)

    def j(x, y):
        return objective(p, x, y) + float(q @ (x + y) ** 2)

    x, y, flag = daqp_coupled(p, q, h)
    assume(flag >= 1)
    # only a daqp point inside the rows it was given (caps included) is a reference
    t = 1e-6 * max(1.0, float(np.max(p.friction_limit_n)))
    assume(np.all(np.abs(x + y) <= h + t))
    j_ref = j(x, y)
    j_ours = j(r.em_force_n, r.brake_force_n)
    assert j_ours <= j_ref + 1e-6 * max(abs(j_ref), 1.0) + DAQP_ABS_W


@pytest.mark.slow
@settings(max_examples=5_000, **SETTINGS)
@given(safety_cases())
def test_margin_holds_whenever_it_can(case):
    p, _topo, u_max = case
    caps = margin_caps(p, u_max)
    u_star = reference_minmax(p, caps)
    for s in ("plm-margin", "ilplm-margin"):
        r = allocate(p, s, u_max=u_max, cruise_axles=None)
        check_feasible(p, r)
        u = utilisation(p, r.axle_force_n)
        if np.isfinite(u_star):
            assert r.status == "optimal", s
            level = max(u_max, u_star)
            assert u.max() <= level * (1 + 1e-9) + 1e-12, (s, u, u_max, u_star)
            if u_star <= u_max * (1 - 1e-9):
                assert u.max() <= u_max * (1 + 1e-9) + 1e-12, (s, u, u_max)
            # never more braking on an axle without a machine than plm puts there
            assert np.all(np.abs(r.axle_force_n) <= caps * (1 + 1e-9) + 1e-6), (s, caps)
    # within the limit, plm-margin is the loss optimum of the tightened problem (daqp)
    if np.isfinite(u_star) and u_max < 1.0:
        # the reference rows at the level the allocation reached (near u_0 = max Fy/G the row
        # h(u) has an infinite slope: a level above ours by 1e-12 would give the reference room)
        r = allocate(p, "plm-margin", u_max=u_max)
        q = rows_at(p, max(u_max, float(utilisation(p, r.axle_force_n).max())), caps)
        lo, hi = deliverable_range(q)
        f = min(max(p.force_request_n, lo), hi)
        x, y, flag = daqp_plm(q, f)
        if flag >= 1:
            j_ref = objective(q, x, y) + float(q.brake_loss_a_w_per_n2 @ y**2)
            assert r.objective_w <= j_ref + 1e-7 * max(abs(j_ref), 1.0) + DAQP_ABS_W


@pytest.mark.slow
@settings(max_examples=600, **SETTINGS)
@given(safety_cases())
def test_infeasible_branch_is_the_minmax_allocation(case):
    p, _topo, _ = case
    caps = margin_caps(p, 0.5)  # the same for every u_max < 1
    u_star = reference_minmax(p, caps)
    assume(np.isfinite(u_star) and u_star > 0.05)
    u_max = 0.5 * u_star  # out of reach: the min-max branch
    r = allocate(p, "plm-margin", u_max=u_max)
    assert r.status == "optimal"
    u = utilisation(p, r.axle_force_n)
    # the largest utilisation is the independent min-max value ...
    assert u.max() == pytest.approx(u_star, rel=1e-8, abs=1e-10)
    # ... and the loss is daqp's optimum among the allocations at that level
    q = rows_at(
        p, float(u.max()), caps
    )  # the level reached (see test_margin_holds_whenever_it_can)
    lo, hi = deliverable_range(q)
    x, y, flag = daqp_plm(q, min(max(p.force_request_n, lo), hi))
    if flag >= 1:
        j_ref = objective(q, x, y) + float(q.brake_loss_a_w_per_n2 @ y**2)
        assert r.objective_w <= j_ref + 1e-6 * max(abs(j_ref), 1.0) + DAQP_ABS_W
    # idle-aware: the same level (a machine is switched off only if the min-max level holds)
    ri = allocate(p, "ilplm-margin", u_max=u_max)
    assert utilisation(p, ri.axle_force_n).max() <= u_star * (1 + 1e-8) + 1e-10
    assert ri.objective_w <= r.objective_w + 1e-9 * max(abs(r.objective_w), 1.0)


@settings(max_examples=1_500, **SETTINGS)
@given(safety_cases(), st.floats(0.0, 2.0), st.floats(0.0, 500.0))
def test_idle_aware_never_switches_off_beyond_the_margin(case, dwell, margin):
    p, _topo, u_max = case
    u_star = reference_minmax(p, margin_caps(p, u_max))
    assume(np.isfinite(u_star))
    level = max(u_max, u_star)
    params = make_params(u_max=u_max, min_dwell_s=dwell, loss_margin_w=margin)
    state = new_state()
    # a sequence: a first request holds some on-set, then this problem's request
    first = p.with_request(0.2 * p.force_request_n)
    allocate(first, "ilplm-margin", params=params, state=state, time_s=0.0)
    r = allocate(p, "ilplm-margin", params=params, state=state, time_s=0.01)
    check_feasible(p, r)
    assert r.status == "optimal"
    assert utilisation(p, r.axle_force_n).max() <= level * (1 + 1e-9) + 1e-12
    # never worse than ILPLM-exact's own choice where that one is safe, never above PLM-margin's loss
    pm = allocate(p, "plm-margin", u_max=u_max)
    if dwell == 0.0 and margin == 0.0:
        assert r.objective_w <= pm.objective_w + 1e-9 * max(abs(pm.objective_w), 1.0)


def test_worked_4x4_example():
    # docs/allocation.md, worked example 3
    p = AllocationProblem(
        em_force_min_n=[-40e3, -50e3],
        em_force_max_n=[40e3, 50e3],
        em_loss_a_w_per_n2=[5e-6, 8e-6],
        em_loss_b_w_per_n=[0.05, 0.1],
        em_loss_c_w=[800, 1200],
        em_loss_off_w=[700, 0],
        brake_force_min_n=[-95e3, -95e3],
        brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[19.44, 19.44],
        friction_limit_n=[35806.5, 50320.4],
        force_request_n=12e3,
        axle_fz_n=[71613.0, 100640.8],
    )
    r = allocate(p, "plm-margin", u_max=0.2)  # PLM's axle 1 is at 9307.7 / 35806.5 = 0.26
    assert r.em_force_n[0] == pytest.approx(0.2 * 35806.5, rel=1e-12)
    assert r.em_force_n[1] == pytest.approx(12e3 - 0.2 * 35806.5, rel=1e-12)
    r = allocate(p, "plm-margin", u_max=0.1)  # out of reach: equal utilisation 12 000 / 86 126.9
    u = r.em_force_n / p.friction_limit_n
    assert u[0] == pytest.approx(u[1], rel=1e-12)
    assert u[0] == pytest.approx(12e3 / (35806.5 + 50320.4), rel=1e-12)
    r = allocate(p, "ilplm-margin", u_max=0.3, cruise_axles=(0,))  # PMSM alone would be at 0.335
    assert r.em_on.all()
    r = allocate(p, "ilplm-margin", u_max=0.4, cruise_axles=(0,))
    assert list(r.em_on) == [True, False]


@pytest.mark.parametrize(
    ("strategy", "values", "field"),
    [
        ("plm-margin", {"u_max": 0.0}, "strategy.u_max"),
        ("plm-margin", {"u_max": 1.2}, "strategy.u_max"),
        ("ilplm-margin", {"u_max": float("nan")}, "strategy.u_max"),
        ("plm-weighted", {"w": -1.0}, "strategy.w"),
        ("ilplm-exact", {"min_dwell_s": -0.1}, "strategy.min_dwell_s"),
        ("ilplm-margin", {"loss_margin_w": "a lot"}, "strategy.loss_margin_w"),
        ("plm", {"u_max": 2.0}, "strategy.u_max"),  # another strategy's field: still checked
        ("plm", {"umax": 0.5}, "strategy.umax"),  # unknown everywhere
    ],
)
def test_bad_parameter_names_the_field(strategy, values, field):
    with pytest.raises(InputError) as ei:
        resolve_strategy_params(strategy, values)
    assert ei.value.location == field


def test_compiled_defaults_are_the_specs_defaults():
    from axlewise.control.allocation.params import MarginParams, WeightedParams
    from axlewise.control.allocation.problem import PARAM_U_MAX, PARAM_WEIGHT

    p = make_params()
    assert p[PARAM_U_MAX] == MarginParams().u_max
    assert p[PARAM_WEIGHT] == WeightedParams().w


def test_parameters_resolve_per_strategy():
    assert resolve_strategy_params("plm-margin", {"u_max": 0.6, "w": 3.0}).model_dump() == {
        "limiter_study_form": False,
        "u_max": 0.6,
    }
    assert resolve_strategy_params("plm", {"u_max": 0.6}).model_dump() == {
        "limiter_study_form": False
    }
    d = resolve_strategy_params("ilplm-margin", {"u_max": 0.6, "min_dwell_s": 1.0}).model_dump()
    assert d == {
        "limiter_study_form": False,
        "min_dwell_s": 1.0,
        "loss_margin_w": 0.0,
        "u_max": 0.6,
    }


def test_run_key_follows_the_strategy_parameters():
    from axlewise.experiments.hashing import resolved_inputs, run_key

    def key(strategy, ov):
        return run_key(resolved_inputs("rigid-4x4", "r180", strategy, 0.4, ov))

    assert key("plm-margin", {"strategy.u_max": 0.6}) != key("plm-margin", {"strategy.u_max": 0.7})
    assert key("plm-margin", {}) == key("plm-margin", {"strategy.u_max": 0.5})  # the default
    assert key("plm", {"strategy.u_max": 0.6}) == key("plm", {})  # not a parameter of plm
    with pytest.raises(InputError) as ei:
        resolved_inputs("rigid-4x4", "r180", "plm-margin", 0.4, {"strategy.u_max": 3})
    assert ei.value.location == "strategy.u_max"


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (
            [
                "allocate",
                "--vehicle",
                "rigid-4x4",
                "-s",
                "plm-margin",
                "--set",
                "strategy.u_max=1.5",
            ],
            "strategy.u_max",
        ),
        (
            ["allocate", "--vehicle", "rigid-4x4", "-s", "plm-weighted", "--set", "strategy.w=-2"],
            "strategy.w",
        ),
        (["allocate", "--vehicle", "rigid-4x4", "--set", "strategy.umax=0.5"], "strategy.umax"),
        (
            [
                "run",
                "--vehicle",
                "rigid-4x4",
                "--route",
                "r180",
                "-s",
                "plm-margin",
                "--set",
                "strategy.u_max=0",
            ],
            "strategy.u_max",
        ),
    ],
)
def test_cli_bad_strategy_parameter_exits_2(args, words, capsys):
    from axlewise.cli import main

    code = main(args)
    err = capsys.readouterr().err
    assert code == 2
    assert words in err
    assert "Traceback" not in err


def test_cli_allocate_margin_and_utilisation_line(capsys):
    from axlewise.cli import main

    code = main(
        [
            "allocate",
            "--vehicle",
            "rigid-4x4",
            "--force-kn",
            "12",
            "--mu",
            "0.4",
            "--lat-acc",
            "2",
            "-s",
            "plm",
            "-s",
            "plm-margin",
            "--set",
            "strategy.u_max=0.55",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    lines = [ln for ln in out.splitlines() if "tyre utilisation" in ln]
    assert len(lines) == 2
    largest = [float(ln.rsplit("largest ", 1)[1].rstrip(")")) for ln in lines]
    assert (
        largest[0] > 0.55 >= largest[1] - 1e-3
    )  # plm above the limit, plm-margin at it (3 decimals)


def test_builtin_ids_of_the_safety_strategies():
    from axlewise.control.allocation.dispatch import BUILTIN, allocate_builtin, builtin_id
    from axlewise.control.allocation.margin import ilplm_margin, plm_margin
    from axlewise.control.allocation.problem import new_output
    from axlewise.control.allocation.weighted import plm_weighted

    assert [builtin_id(f) for f in (plm_margin, plm_weighted, ilplm_margin)] == [5, 6, 7]
    assert len(BUILTIN) == 8
    p = AllocationProblem(
        em_force_min_n=[-40e3, -50e3],
        em_force_max_n=[40e3, 50e3],
        em_loss_a_w_per_n2=[5e-6, 8e-6],
        em_loss_b_w_per_n=[0.05, 0.1],
        em_loss_c_w=[800, 1200],
        em_loss_off_w=[700, 0],
        brake_force_min_n=[-95e3, -95e3],
        brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[19.44, 19.44],
        friction_limit_n=[35806.5, 50320.4],
        force_request_n=12e3,
        axle_fy_n=[9e3, 12e3],
    )
    params = make_params(u_max=0.25, weight=3.0)
    for sid, name in ((5, "plm-margin"), (6, "plm-weighted"), (7, "ilplm-margin")):
        out = new_output(2)
        allocate_builtin(sid, p.to_arrays(), p.force_request_n, 0.0, params, new_state(), out)
        ref = allocate(p, name, params=params)
        np.testing.assert_array_equal(out.em_force_n, ref.em_force_n)
        np.testing.assert_array_equal(out.brake_force_n, ref.brake_force_n)


def test_unpowered_axle_keeps_plm_braking():
    # 6x4 braking: plm regenerates on the tandem (axles 2, 3) and leaves the unpowered front
    # axle unbraked (u = 0.778, 0.728 on the tandem). The margin must not relieve the tandem
    # with the front brake (it spends the steer axle's reserve, eq 5.26): the front stays at
    # plm's 0 N and the tandem takes the 40 kN at equal utilisation (its min-max).
    p = AllocationProblem(
        em_force_min_n=[0.0, -30e3, -30e3],
        em_force_max_n=[0.0, 30e3, 30e3],
        em_loss_a_w_per_n2=[0.0, 5e-6, 6e-6],
        em_loss_b_w_per_n=[0.0, 0.05, 0.06],
        em_loss_c_w=[0.0, 500.0, 600.0],
        em_loss_off_w=[0.0, 0.0, 0.0],
        brake_force_min_n=[-90e3] * 3,
        brake_loss_a_w_per_n2=[1e-5] * 3,
        axle_speed_mps=[20.0] * 3,
        friction_limit_n=[25e3, 30e3, 28e3],
        force_request_n=-40e3,
        axle_fy_n=[5e3, 15e3, 12e3],
    )
    plm = allocate(p, "plm")
    assert plm.axle_force_n[0] == 0.0
    g = np.hypot(p.friction_limit_n, p.axle_fy_n)
    # closed form: s2 + s3 = -40 kN with s_i^2 + Fy_i^2 = u^2 G_i^2 (i = 2, 3), by bisection on u
    lo, hi = 0.5, 1.0
    for _ in range(200):
        u = 0.5 * (lo + hi)
        s = np.sqrt(np.maximum(u**2 * g[1:] ** 2 - p.axle_fy_n[1:] ** 2, 0.0)).sum()
        lo, hi = (u, hi) if s < 40e3 else (lo, u)
    for name in ("plm-margin", "ilplm-margin"):
        r = allocate(p, name, u_max=0.5)  # out of reach on the tandem alone: its min-max level
        assert r.status == "optimal"
        assert r.axle_force_n[0] == 0.0, name
        uu = utilisation(p, r.axle_force_n)
        assert uu[1] == pytest.approx(hi, rel=1e-9) and uu[2] == pytest.approx(hi, rel=1e-9)
        assert r.axle_force_n.sum() == pytest.approx(-40e3, rel=1e-12)
    # plm-weighted keeps the front at plm's 0 N at any weight (without the cap, min sum u^2 would
    # give it s_1 = F G_1^2 / sum G^2, -9.6 kN here) and tends to the tandem's closed form: with
    # the front fixed, min sum (s_i^2 + Fy_i^2) / G_i^2 over s_2 + s_3 = F gives s_i ~ G_i^2
    closed = -40e3 * g[1:] ** 2 / np.sum(g[1:] ** 2)
    gaps = []
    for w in (1.0, 10.0, 100.0, 1e4):
        r = allocate(p, "plm-weighted", w=w)
        assert r.axle_force_n[0] == 0.0, w
        assert r.axle_force_n.sum() == pytest.approx(-40e3, rel=1e-12)
        gaps.append(float(np.max(np.abs(r.axle_force_n[1:] - closed))))
    assert gaps == sorted(gaps, reverse=True) and gaps[-1] < 1e-3 * 40e3
    # a limit plm meets: plm itself
    r = allocate(p, "plm-margin", u_max=0.8)
    np.testing.assert_array_equal(r.axle_force_n, plm.axle_force_n)
