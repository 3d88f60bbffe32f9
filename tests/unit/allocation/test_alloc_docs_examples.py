"""The hand-worked examples of docs/allocation.md, computed by the code."""

from __future__ import annotations

import numpy as np
import pytest

from axlewise.control.allocation import AllocationProblem, allocate

G = 9.81


def _ex1():
    fz = np.array([7300.0, 10259.0]) * G
    return AllocationProblem(
        em_force_min_n=[-40e3, -50e3], em_force_max_n=[40e3, 50e3],
        em_loss_a_w_per_n2=[5e-6, 8e-6], em_loss_b_w_per_n=[0.05, 0.1],
        em_loss_c_w=[800, 1200], em_loss_off_w=[700, 0],
        brake_force_min_n=[-95e3, -95e3], brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[19.44, 19.44], friction_limit_n=0.5 * fz, force_request_n=12e3, axle_fz_n=fz,
    )  # fmt: skip


def _ex2():
    fz = np.array([8867.0, 8867.0, 7600.0]) * G
    return AllocationProblem(
        em_force_min_n=[0, -15e3, -15e3], em_force_max_n=[0, 15e3, 15e3],
        em_loss_a_w_per_n2=[0, 8e-6, 5e-6], em_loss_b_w_per_n=[0, 0.1, 0.05],
        em_loss_c_w=[0, 1200, 800], em_loss_off_w=[0, 0, 700],
        brake_force_min_n=[-95e3] * 3, brake_loss_a_w_per_n2=[1e-5] * 3, axle_speed_mps=[20.0] * 3,
        friction_limit_n=0.5 * fz, force_request_n=-100e3, axle_fz_n=fz,
    )  # fmt: skip


def test_example_1_4x4_traction():
    p = _ex1()
    plm = allocate(p, "plm")
    np.testing.assert_allclose(plm.em_force_n, [9307.7, 2692.3], atol=0.05)
    assert plm.total_loss_w == pytest.approx(3225.8, abs=0.05)
    efu = allocate(p, "efu")
    np.testing.assert_allclose(efu.em_force_n, [4988.9, 7011.1], atol=0.05)
    assert efu.total_loss_w == pytest.approx(3468.2, abs=0.05)
    for s in ("ilplm", "ilplm-exact"):
        r = allocate(p, s, cruise_axles=(0,))
        np.testing.assert_allclose(r.em_force_n, [12e3, 0.0])
        assert list(r.em_on) == [True, False] and r.total_loss_w == pytest.approx(2120.0)


def test_example_2_6x4_braking():
    p = _ex2()
    for s in ("plm", "ilplm", "ilplm-exact"):
        r = allocate(p, s, cruise_axles=(2,))
        np.testing.assert_allclose(r.em_force_n, [0.0, -15e3, -15e3], atol=1e-9)
        np.testing.assert_allclose(r.brake_force_n, [-23861.0, -23861.0, -22278.0], atol=0.5)
        assert r.total_loss_w == pytest.approx(1_402_675.0, abs=0.5)
        assert "axle 3: friction limit -h" in r.active_constraints
    efu = allocate(p, "efu")
    np.testing.assert_allclose(efu.brake_force_n, [-43492.6, -26507.4, 0.0], atol=0.05)
    assert efu.objective_w - efu.total_loss_w == pytest.approx(25942.5, abs=1.0)
