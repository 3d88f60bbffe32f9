"""Longitudinal slip power at ordinary traction: the closed form of tyre creep.

A wheel end transmitting F_x creeps at kappa = F_x / K_x (K_x the Magic Formula slip stiffness
at its load, linear range), so its slip power F_x (r_e omega - v_x) is v_x F_x^2 / K_x; a free
rolling wheel has none. The plant must give both (the allocation's creep-aware loss, creep.py,
rests on the same formula), with one rolling radius for the slip ratio and the slip power.
"""

from __future__ import annotations

import numpy as np
import pytest

from axlewise.specs import load_vehicle
from axlewise.vehicle import build_plant_params, initial_state
from axlewise.vehicle import layout as L
from axlewise.vehicle.scenario import make_inputs, simulate
from axlewise.vehicle.tyre import mf_slip_stiffness


def _wheel(out: np.ndarray, field: int, nw: int) -> np.ndarray:
    i0 = L.out_wheel(field, 0, nw)
    return out[i0 : i0 + nw]


@pytest.mark.parametrize("name", ["rigid-4x2", "rigid-6x4"])
@pytest.mark.parametrize("force_n", [4e3, 12e3])
def test_slip_power_is_the_tyres_creep_at_steady_traction(name, force_n):
    v = load_vehicle(name)
    p = build_plant_params(v)
    n, nw = p.n_axles, p.n_wheels
    driven = [i for i, a in enumerate(v.axles) if a.drive is not None]
    u = make_inputs(p, mu=0.8)
    for i in driven:  # the force shared equally by the driven axles, as wheel torque
        u[L.IN_AXLE0 + i] = force_n / len(driven) * p.rolling_radius_m[i]
    # a grade the force nearly holds: the speed stays close to 15 m/s
    u[L.IN_GRADE] = max(force_n / (v.mass_kg * 9.81) - 0.006, 0.0)
    _, outs = simulate(p, initial_state(p, 15.0), 0.002, 1500, inputs=u, record_every=1500)
    out = outs[-1]
    fx = _wheel(out, L.W_FX, nw)
    fz = _wheel(out, L.W_FZ, nw)
    kappa = _wheel(out, L.W_KAPPA, nw)
    vx = _wheel(out, L.W_VX, nw)
    p_slip = _wheel(out, L.W_P_SLIP_X, nw)
    for w in range(nw):
        i = w // 2
        nt = p.n_tyres[i]
        k = nt * mf_slip_stiffness(p.mf, i, fz[w] / nt)
        assert 10.0 < k / fz[w] < 20.0  # K_x/F_z of the calibrated preset (truck tyres: 10-20)
        if i in driven:
            f_end = force_n / len(driven) / 2
            assert fx[w] == pytest.approx(f_end, rel=0.02)  # steady: the tyre carries the torque
            # slip ratio = F/K (the MF's curvature at F/(mu Fz) <= 0.1 adds < 1 %)
            assert kappa[w] == pytest.approx(fx[w] / k, rel=0.015)
            # slip power = v F^2 / K, with the slip ratio's own radius (no power at zero force)
            assert p_slip[w] == pytest.approx(vx[w] * fx[w] ** 2 / k, rel=0.015)
            assert p_slip[w] == pytest.approx(
                fx[w] * kappa[w] * vx[w], rel=5e-3
            )  # step-mid kinematics
        else:  # free rolling: only the force that spins the wheel with the truck's speed change
            assert abs(fx[w]) < 10.0
            assert abs(p_slip[w]) < 0.01  # W (v F^2 / K at 10 N: 4e-3 W)
    assert out[L.OUT_P_SLIP_X] == pytest.approx(p_slip.sum(), rel=1e-12)
    assert n == len(v.axles)
