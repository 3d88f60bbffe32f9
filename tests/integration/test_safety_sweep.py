"""Closed loop: the plm-margin sweep over its utilisation limit u_max is an energy-safety trade-off
(issue 14): on r180 and mountain at mu 0.4, both trucks, as u_max falls (safer), the normalised
energy (eq 6.1), the P20 of the weakest axle's lateral index and the P20 of the study's index
(eq 5.13 / 5.26) do not fall, within the tolerances below; with the axle's margin rows (the
default) and with ``sim.margin_per_wheel`` (every wheel end's).

Two cases are known not to hold and are marked as strict xfails:

* the 6x4 on `mountain`, study index (eq 5.26 = min(I_1, I_2 + I_3), decided by the steered front
  axle), both row options. The front axle is never braked there (it has no machine and the
  margin's cap rows keep it at plm's force), but relieving the rearmost tandem axle
  longitudinally raises its share of the lateral force, and the yaw balance then loads the front
  axle laterally: its P80 |Fy|/(mu Fz) rises 0.535 -> 0.543 and its P20 index falls 0.463 ->
  0.454 at u_max = 0.8, while the weakest axle's rises 0.148 -> 0.257 (docs/allocation.md,
  "Closed-loop check"); per wheel it falls 0.4627 -> 0.4469;
* the 4x4 on `mountain` with ``sim.margin_per_wheel``: P20 (both indices are min(I_1, I_2))
  0.4753 at u_max 0.6, 0.4735 at 0.4: a fall of 1.82e-3, just beyond P20_TOL. It is real, not
  measurement: in all 12 runs of the perturbation ensemble (benchmarks/study_sweep_tolerance.py)
  this step falls, by 1.6e-3 to 2.9e-3. Tightening the wheels' limit moves force onto the rear
  axle, whose index falls (P20 0.5051 -> 0.4974) more than the front's rises (0.5021 -> 0.5053),
  while the wheels' and axles' utilisation do improve (P80 of the largest wheel's 0.698 -> 0.686).
"""

from __future__ import annotations

import functools

import pytest

import axlewise as aw

U_MAX = (1.0, 0.6, 0.4, 0.3, 0.2, 0.15)
ROWS = ("axle", "wheel")  # sim.margin_per_wheel false / true
CASES = [
    (v, r, rows) for v in ("rigid-4x4", "rigid-6x4") for r in ("r180", "mountain") for rows in ROWS
]

#: Tolerances, established on this model (docs/allocation.md "Closed-loop check",
#: benchmarks/study_sweep_tolerance.py). A run is deterministic (the same inputs give
#: bit-identical results), so the tolerance covers what changes that do not matter physically do
#: to the figures: every point of the eight sweeps below was re-run with the record rate 8 / 12.5
#: / 20 Hz (instead of 10), u_max -+ 0.001 (not at u_max = 1, where 0.999 starts to bind), mu
#: 0.4 -1e-4 / +1e-4 / +2e-4 and the route started 1 / 5 / 20 cm later. Each perturbed run
#: against the unperturbed one at the same u_max is a pair of runs without a physical
#: difference, the same comparison a sweep step makes: over 768 such P20 differences (both
#: indices, 4x4 counted once) the largest is 1.63e-3 (4x4 mountain, u_max 0.6, at the knee,
#: 8 Hz record), the next 8.7e-4, the 99th percentile 8.0e-4, the RMS 2.2e-4. P20_TOL is the
#: largest, rounded up. The energy is integrated at every plant step (the record rate changes
#: it by 0 exactly): ENERGY_REL_TOL is rounding only, and every sweep meets it, although mu and
#: the start offset move the energy by up to 7.9e-4 relative.
P20_TOL = 1.7e-3
ENERGY_REL_TOL = 1e-9

_EQ526_XFAIL = pytest.mark.xfail(
    strict=True,
    reason="6x4 mountain: eq 5.26 falls by 0.009 (axle rows) / 0.016 (per wheel) at the first "
    "step (yaw balance loads the front axle laterally when the rear tandem axle is relieved; "
    "module docstring)",
)
_WHEEL_4X4_XFAIL = pytest.mark.xfail(
    strict=True,
    reason="4x4 mountain per wheel: P20 falls 1.82e-3 from u_max 0.6 to 0.4, a real fall (every "
    "run of the perturbation ensemble shows it; module docstring)",
)


@functools.cache
def _sweep(vehicle, route, rows):
    out = []
    for u in U_MAX:
        r = aw.simulate(
            vehicle,
            route,
            "plm-margin",
            mu=0.4,
            overrides={"strategy.u_max": u, "sim.margin_per_wheel": rows == "wheel"},
        )
        assert r.stop_reason == "distance"
        assert r.metadata["strategy_params"]["u_max"] == u
        s = aw.metrics.summary(r)
        out.append((u, s["normalised_energy"], s["index_min_axle_p20"], s["index_study_p20"]))
        if vehicle == "rigid-4x4":
            assert s["index_study_p20"] == s["index_min_axle_p20"]
    return out


def _non_decreasing(rows, col, tol_abs, tol_rel):
    for a, b in zip(rows, rows[1:], strict=False):
        assert b[col] >= a[col] * (1 - tol_rel) - tol_abs, (a[0], a[col], b[0], b[col], rows)


def _marked(mark, which):
    return [pytest.param(*c, marks=mark) if c in which else c for c in CASES]


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "route", "rows"), CASES)
def test_energy_does_not_fall_as_the_margin_grows(vehicle, route, rows):
    out = _sweep(vehicle, route, rows)
    _non_decreasing(out, 1, 0.0, ENERGY_REL_TOL)
    # and the sweep spans a trade-off: the safest setting costs energy and buys index
    assert out[-1][1] > out[0][1]
    assert out[-1][2] >= out[0][2]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("vehicle", "route", "rows"),
    _marked(_WHEEL_4X4_XFAIL, {("rigid-4x4", "mountain", "wheel")}),
)
def test_weakest_axle_p20_does_not_fall_as_the_margin_grows(vehicle, route, rows):
    _non_decreasing(_sweep(vehicle, route, rows), 2, P20_TOL, 0.0)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("vehicle", "route", "rows"),
    [
        pytest.param(*c, marks=_EQ526_XFAIL)
        if c[:2] == ("rigid-6x4", "mountain")
        else pytest.param(*c, marks=_WHEEL_4X4_XFAIL)
        if c == ("rigid-4x4", "mountain", "wheel")
        else c
        for c in CASES
    ],
)
def test_study_index_p20_does_not_fall_as_the_margin_grows(vehicle, route, rows):
    _non_decreasing(_sweep(vehicle, route, rows), 3, P20_TOL, 0.0)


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


@pytest.mark.slow
def test_weighted_per_wheel_is_one_option_away():
    # plm-weighted with sim.margin_per_wheel weights the wheels' utilisation (docs/allocation.md
    # (S4w)); measured 4x4 mountain mu 0.4 w = 5: normalised energy 0.019663 -> 0.019635, P20
    # 0.4587 -> 0.4546
    ov = {"strategy.w": 5.0}
    runs = [
        aw.metrics.summary(
            aw.simulate(
                "rigid-4x4",
                "mountain",
                "plm-weighted",
                mu=0.4,
                overrides={**ov, "sim.margin_per_wheel": pw},
            )
        )
        for pw in (False, True)
    ]
    off, on = runs
    assert on["stop_reason"] == off["stop_reason"] == "distance"
    assert on["normalised_energy"] != off["normalised_energy"]
    assert abs(on["closure_error"]) < 1e-4
    # both between plm and the strongest weighting: the term still buys index for energy
    plm = aw.metrics.summary(aw.simulate("rigid-4x4", "mountain", "plm", mu=0.4))
    for s in runs:
        assert s["normalised_energy"] > plm["normalised_energy"]
        assert s["index_study_p20"] > plm["index_study_p20"] + 0.02
