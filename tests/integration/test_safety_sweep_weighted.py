"""Closed loop: the plm-weighted sweep over its weight w is an energy-safety trade-off (issue 14)
on r180 and mountain at mu 0.4, both trucks, for both indices (the weakest axle's and the
study's eq 5.13 / 5.26): as w grows the normalised energy (eq 6.1) does not fall and neither P20
falls by more than the sweep check's tolerance (test_safety_sweep.py) from one setting to the
next.

Unlike plm-margin, whose sweep lowers the 6x4's eq 5.26 on `mountain` by 0.009 at its first
step (test_safety_sweep.py, strict xfail), the weighted term spreads the tandem's force instead
of putting the rearmost axle at its cap and the rest on axle 2; with the cap rows (S2a) it never
brakes the unpowered front axle harder than plm (docs/allocation.md, "Closed-loop check").
"""

from __future__ import annotations

import functools

import pytest
from test_safety_sweep import ENERGY_REL_TOL, P20_TOL

import axlewise as aw

WEIGHTS = (0.0, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0)
CASES = [(v, r) for v in ("rigid-4x4", "rigid-6x4") for r in ("r180", "mountain")]


@functools.cache
def _sweep(vehicle, route):
    rows = []
    for w in WEIGHTS:
        r = aw.simulate(vehicle, route, "plm-weighted", mu=0.4, overrides={"strategy.w": w})
        assert r.stop_reason == "distance"
        s = aw.metrics.summary(r)
        rows.append((w, s["normalised_energy"], s["index_min_axle_p20"], s["index_study_p20"], s))
    return rows


@pytest.mark.slow
@pytest.mark.parametrize(("vehicle", "route"), CASES)
def test_weighted_sweep_trades_energy_for_both_indices(vehicle, route):
    rows = _sweep(vehicle, route)
    for a, b in zip(rows, rows[1:], strict=False):
        assert b[1] >= a[1] * (1 - ENERGY_REL_TOL), (a[0], b[0], rows)
        for col in (2, 3):
            assert b[col] >= a[col] - P20_TOL, (col, a[0], a[col], b[0], b[col])
    # a real trade-off: the largest weight costs energy and buys the weakest axle's index
    assert rows[-1][1] > rows[0][1]
    assert rows[-1][2] > rows[0][2] + 5e-3
    if vehicle == "rigid-6x4":
        # the cap rows (S2a): the front axle is never braked beyond plm, so the friction-brake
        # heat stays small (measured 0.013-0.16 kWh at w = 300; without the caps 6.3 kWh at
        # w = 100 on the mountain, where eq 5.26 then fell by 0.039)
        assert rows[-1][4]["energy_brake_kwh"] < 0.5
