"""Coast-down and constant-grade equilibrium speed against the analytic solutions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from axlewise.specs import SimSpec, load_vehicle
from axlewise.vehicle import build_plant_params, initial_state, run_fixed_inputs
from axlewise.vehicle import layout as L
from axlewise.vehicle.reference import coast_down_speed, equivalent_mass_kg
from axlewise.vehicle.scenario import make_inputs, simulate

DT = 0.002


def _resistances(name: str) -> tuple[float, float, float]:
    v = load_vehicle(name)
    sim = SimSpec()
    crr = v.axles[0].tyre.rolling_resistance_coefficient
    assert all(a.tyre.rolling_resistance_coefficient == crr for a in v.axles)
    return (
        crr * v.mass_kg * sim.gravity_mps2,
        0.5 * sim.air_density_kgpm3 * v.drag_coefficient * v.frontal_area_m2,
        equivalent_mass_kg(v),
    )


@pytest.mark.parametrize("name", ["rigid-4x4", "rigid-6x4", "rigid-8x4"])
def test_coast_down_matches_analytic(name: str) -> None:
    p = build_plant_params(load_vehicle(name))
    v0 = 25.0
    states, _ = simulate(p, initial_state(p, v0), DT, 30000, record_every=2500)
    f_r, c, m_eff = _resistances(name)
    t = np.arange(states.shape[0]) * 2500 * DT
    v_ref = coast_down_speed(t, v0, m_eff, f_r, c)
    v_sim = states[:, L.S_VX]
    assert abs(v_sim[-1] / v_ref[-1] - 1.0) < 0.005  # the bound; measured ~1e-5
    np.testing.assert_allclose(v_sim, v_ref, rtol=5e-4)
    # the wheels roll with the body (free-rolling slip only)
    om = states[-1, L.S_WHEEL0 : L.S_WHEEL0 + p.n_wheels]
    np.testing.assert_allclose(om * np.repeat(p.rolling_radius_m, 2), v_sim[-1], rtol=1e-3)


@pytest.mark.parametrize("name", ["rigid-4x4", "rigid-6x4"])
def test_downhill_equilibrium_speed(name: str) -> None:
    """Rolling freely down a constant grade the truck settles where m g sin = C_rr m g cos + c v^2."""
    grade = -0.03
    f_r, c, _ = _resistances(name)
    v = load_vehicle(name)
    g = 9.81
    v_eq = math.sqrt((v.mass_kg * g * math.sin(-grade) - f_r * math.cos(grade)) / c)
    p = build_plant_params(v)
    u = make_inputs(p)
    u[L.IN_GRADE] = grade
    out = np.zeros(L.output_size(p.n_axles))
    st = initial_state(p, 0.8 * v_eq)
    run_fixed_inputs(st, u, p, DT, 400_000, out)  # 800 s, ~9 time constants
    assert abs(st[L.S_VX] / v_eq - 1.0) < 1e-3
    st2 = initial_state(p, 1.2 * v_eq)
    run_fixed_inputs(st2, u, p, DT, 400_000, out)
    assert abs(st2[L.S_VX] / v_eq - 1.0) < 1e-3
