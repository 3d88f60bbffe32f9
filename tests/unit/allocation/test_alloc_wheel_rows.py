"""Friction rows per wheel end: with the machine inside twice the weaker wheel and the brake
split by what each wheel has left, no wheel's longitudinal force leaves its own circle."""

from __future__ import annotations

import numpy as np
import pytest
from alloc_helpers import problems
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from axlewise.control.allocation import AllocationProblem, allocate
from axlewise.control.allocation.build import apply_wheel_rows, split_axle_brake
from axlewise.control.allocation.problem import ProblemArrays

SETTINGS = dict(
    deadline=None, database=None, derandomize=True, suppress_health_check=list(HealthCheck)
)
FIELDS = [f for f in ProblemArrays._fields if f not in ("axle_fz_n", "wheel_grip_n")]


def _with_wheel_rows(p: AllocationProblem, h_l: np.ndarray, h_r: np.ndarray) -> AllocationProblem:
    arr = p.to_arrays()
    for i in range(p.n_axles):
        apply_wheel_rows(arr, i, float(h_l[i]), float(h_r[i]))
    return AllocationProblem(
        **{f: getattr(arr, f) for f in FIELDS},
        force_request_n=p.force_request_n,
        axle_fz_n=p.axle_fz_n,
    )


@st.composite
def wheel_cases(draw):
    p, topo, _ = draw(problems())
    n = p.n_axles
    # the axle's friction over its two ends: lateral load transfer makes one end the weaker
    split = np.array(draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n)))
    h = p.friction_limit_n
    return p, h * split, h * (1.0 - split)


@settings(max_examples=3000, **SETTINGS)
@given(wheel_cases())
def test_no_wheel_leaves_its_friction_circle(case):
    p, h_l, h_r = case
    q = _with_wheel_rows(p, h_l, h_r)
    for strategy in ("efu", "plm", "ilplm", "ilplm-exact", "ilplm-study"):
        r = allocate(q, strategy)
        for i in range(q.n_axles):
            x = float(r.em_force_n[i])
            y_l, y_r = split_axle_brake(x, float(r.brake_force_n[i]), float(h_l[i]), float(h_r[i]))
            assert y_l <= 0.0 and y_r <= 0.0
            assert y_l + y_r == pytest.approx(
                min(float(r.brake_force_n[i]), 0.0), rel=1e-12, abs=1e-9
            )
            for f_w, h_w in ((0.5 * x + y_l, h_l[i]), (0.5 * x + y_r, h_r[i])):
                assert abs(f_w) <= h_w * (1 + 1e-9) + 1e-6, (
                    strategy,
                    i,
                    x,
                    y_l,
                    y_r,
                    h_l[i],
                    h_r[i],
                )


def test_the_open_differential_bound_is_twice_the_weaker_wheel():
    # axle 2 of a 4x4 in a left turn: the inner (left) wheel has 8 kN left, the outer 20 kN
    p = AllocationProblem(
        em_force_min_n=[-40e3, -40e3],
        em_force_max_n=[40e3, 40e3],
        em_loss_a_w_per_n2=[1e-6, 1e-6],
        em_loss_b_w_per_n=[0.1, 0.1],
        em_loss_c_w=[500.0, 500.0],
        em_loss_off_w=[0.0, 0.0],
        brake_force_min_n=[-95e3, -95e3],
        brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[10.0, 10.0],
        friction_limit_n=[30e3, 28e3],
        force_request_n=-50e3,
    )
    q = _with_wheel_rows(p, np.array([15e3, 8e3]), np.array([15e3, 20e3]))
    assert q.em_force_max_n[1] == 16e3 and q.em_force_min_n[1] == -16e3  # 2 x 8 kN
    assert q.friction_limit_n[1] == 28e3  # 8 + 20 kN
    # the study's per-axle row alone would let the machine regenerate 28 kN: 14 kN on the inner
    # wheel, which has 8 kN
    r = allocate(q, "plm")
    assert r.em_force_n[1] >= -16e3 - 1e-6
    y_l, y_r = split_axle_brake(float(r.em_force_n[1]), float(r.brake_force_n[1]), 8e3, 20e3)
    assert 0.5 * r.em_force_n[1] + y_l >= -8e3 - 1e-6
    assert 0.5 * r.em_force_n[1] + y_r >= -20e3 - 1e-6
