"""Closed loop: the plm-margin sweep over its utilisation limit u_max is an energy-safety trade-off
(issue 14): on r180 and mountain at mu 0.4, both trucks, as u_max falls (safer), the normalised
energy (eq 6.1), the P20 of the weakest axle's lateral index and the P20 of the study's index
(eq 5.13 / 5.26) do not fall, within the tolerances below.

One case is known not to hold and is marked as a strict xfail: the 6x4 on `mountain`, study
index (eq 5.26 = min(I_1, I_2 + I_3), decided by the steered front axle). The front axle is never
braked there (it has no machine and the margin's cap rows keep it at plm's force), but relieving
the rearmost tandem axle longitudinally raises its share of the lateral force, and the yaw
balance then loads the front axle laterally: its P80 |Fy|/(mu Fz) rises 0.535 -> 0.543 and its
P20 index falls 0.463 -> 0.454 at u_max = 0.8, while the weakest axle's rises 0.148 -> 0.257
(docs/allocation.md, "Closed-loop check")."""

from __future__ import annotations

import functools

import pytest

import axlewise as aw

U_MAX = (1.0, 0.6, 0.4, 0.3, 0.2, 0.15)
CASES = [(v, r) for v in ("rigid-4x4", "rigid-6x4") for r in ("r180", "mountain")]

#: Tolerances, established on this model (docs/allocation.md "Closed-loop check"): a run is
#: deterministic (the same inputs give bit-identical results), so they cover the measurement:
#: the P20 is a percentile of the recorded index, and changing only the record rate (10 -> 12.5
#: Hz, same physics) moved it by at most 3.4e-4 over the 36 runs of the four sweeps (both
#: indices). A step of the sweep compares two runs, so its measurement error is up to twice
#: that, 6.8e-4; P20_TOL is twice the step's error. The energy is integrated at every plant step
#: and did not move at all with the record rate: ENERGY_REL_TOL is rounding only.
P20_TOL = 1.5e-3
ENERGY_REL_TOL = 1e-9


@functools.cache
def _sweep(vehicle, route):
    rows = []
    for u in U_MAX:
        r = aw.simulate(vehicle, route, "plm-margin", mu=0.4, overrides={"strategy.u_max": u})
        assert r.stop_reason == "distance"
        assert r.metadata["strategy_params"]["u_max"] == u
        s = aw.metrics.summary(r)
        rows.append((u, s["normalised_energy"], s["index_min_axle_p20"], s["index_study_p20"]))
        if vehicle == "rigid-4x4":
            assert s["index_study_p20"] == s["index_min_axle_p20"]
    return rows


def _non_decreasing(rows, col, tol_abs, tol_rel):
    for a, b in zip(rows, rows[1:], strict=False):
        assert b[col] >= a[col] * (1 - tol_rel) - tol_abs, (a[0], a[col], b[0], b[col], rows)


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "route"), CASES)
def test_energy_and_weakest_axle_p20_do_not_fall_as_the_margin_grows(vehicle, route):
    rows = _sweep(vehicle, route)
    _non_decreasing(rows, 1, 0.0, ENERGY_REL_TOL)
    _non_decreasing(rows, 2, P20_TOL, 0.0)
    # and the sweep spans a trade-off: the safest setting costs energy and buys index
    assert rows[-1][1] > rows[0][1]
    assert rows[-1][2] >= rows[0][2]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("vehicle", "route"),
    [
        pytest.param(
            v,
            r,
            marks=pytest.mark.xfail(
                strict=True,
                reason="6x4 mountain: eq 5.26 falls by 0.009 at u_max 0.8 (yaw balance loads the "
                "front axle laterally when the rear tandem axle is relieved; module docstring)",
            ),
        )
        if (v, r) == ("rigid-6x4", "mountain")
        else (v, r)
        for v, r in CASES
    ],
)
def test_study_index_p20_does_not_fall_as_the_margin_grows(vehicle, route):
    _non_decreasing(_sweep(vehicle, route), 3, P20_TOL, 0.0)


@pytest.mark.slow
def test_u_max_one_is_plm_in_closed_loop():
    a = aw.simulate("rigid-4x4", "r180", "plm", mu=0.4)
    b = aw.simulate("rigid-4x4", "r180", "plm-margin", mu=0.4, overrides={"strategy.u_max": 1.0})
    sa, sb = aw.metrics.summary(a), aw.metrics.summary(b)
    assert sb["normalised_energy"] == pytest.approx(sa["normalised_energy"], rel=1e-12)
    assert sb["index_study_p20"] == pytest.approx(sa["index_study_p20"], rel=1e-12)


@pytest.mark.slow
def test_margin_per_wheel_is_one_option_away():
    # sim.margin_per_wheel: u_max on every wheel end, not only on each axle (tighter, so it costs
    # energy; measured 6x4 r180 mu 0.4 u_max 0.3: 21.660 -> 21.681 kWh); off: the axle rows
    ov = {"strategy.u_max": 0.3}
    off = aw.metrics.summary(aw.simulate("rigid-6x4", "r180", "plm-margin", mu=0.4, overrides=ov))
    on = aw.metrics.summary(
        aw.simulate(
            "rigid-6x4",
            "r180",
            "plm-margin",
            mu=0.4,
            overrides={**ov, "sim.margin_per_wheel": True},
        )
    )
    assert on["stop_reason"] == off["stop_reason"] == "distance"
    assert on["energy_battery_kwh"] > off["energy_battery_kwh"]
    assert abs(on["closure_error"]) < 1e-4
