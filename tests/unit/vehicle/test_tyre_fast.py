"""The fast Magic Formula (``sim.tyre_mf = "fast"``): its functions, its error, its wiring.

Closed forms and cross-checks: the polynomials against libm, the fast forces against the exact
formula on a grid, the fast dF_x/dkappa against a finite difference of the fast F_x, the
vectorised lanes against the scalar fast path, the exact path unchanged by the flag.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from axlewise.errors import InputError
from axlewise.specs import load_tyre
from axlewise.vehicle._fastmath import atan_fast, cos_fast, exp_fast, sin_fast
from axlewise.vehicle.tyre import (
    C_CX,
    C_FAST,
    L_ALPHA,
    L_DFX,
    L_FX,
    L_FY,
    L_FZ,
    L_KAPPA,
    L_MU,
    LANES,
    fast_shape_violations,
    mf_forces,
    mf_forces_exact,
    mf_forces_fast,
    mf_forces_lanes,
    mf_slip_stiffness,
    pack_lanes,
    pack_mf,
)

TYRES = ["truck-315-80r22.5", "truck-385-65r22.5"]


def _row(name, shifts=False, fast=False):
    row = pack_mf(load_tyre(name).model_copy(update={"mf_include_shifts": shifts}))
    row[C_FAST] = 1.0 if fast else 0.0
    return row[None, :]


def test_atan_fast_against_libm():
    x = np.concatenate([np.linspace(-3, 3, 20001), np.geomspace(1e-12, 1e12, 2001)])
    x = np.concatenate([x, -x])
    err = max(abs(atan_fast(v) - math.atan(v)) for v in x)
    assert err < 2e-10
    # odd, and the two branches meet at |x| = 1 (P(1) = pi/4 is imposed)
    assert all(atan_fast(-v) == -atan_fast(v) for v in x[:500])
    assert atan_fast(1.0) == pytest.approx(math.pi / 4, abs=1e-15)
    assert atan_fast(0.0) == 0.0
    assert atan_fast(1e300) == pytest.approx(math.pi / 2, abs=1e-15)


def test_sin_cos_exp_fast_against_libm():
    y = np.linspace(-math.pi, math.pi, 20001)
    assert max(abs(sin_fast(v) - math.sin(v)) for v in y) < 2e-11
    assert max(abs(cos_fast(v) - math.cos(v)) for v in y) < 2e-10
    assert cos_fast(0.0) == 1.0 and sin_fast(0.0) == 0.0
    a = np.linspace(-4, 4, 4001)
    assert max(abs(exp_fast(v) / math.exp(v) - 1) for v in a) < 1e-11


@pytest.mark.parametrize("name", TYRES)
@pytest.mark.parametrize("shifts", [False, True])
def test_fast_forces_close_to_exact(name, shifts):
    mf = _row(name, shifts)
    fz0 = mf[0, 0]
    kappas = np.concatenate([-np.geomspace(1, 1e-5, 25), [0.0], np.geomspace(1e-5, 1, 25)])
    alphas = np.concatenate([-np.geomspace(0.5, 1e-5, 15), [0.0], np.geomspace(1e-5, 0.5, 15)])
    worst = np.zeros(3)
    for fz in fz0 * np.array([0.1, 0.5, 1.0, 1.6, 2.5]):
        for mu in (0.3, 1.0):
            scale = mu * fz
            for k in kappas:
                for a in alphas:
                    ex = mf_forces_exact(mf, 0, fz, k, a, mu)
                    fa = mf_forces_fast(mf, 0, fz, k, a, mu)
                    worst = np.maximum(worst, np.abs(np.subtract(fa, ex)) / scale)
    # forces within 1e-8 of the friction force mu F_z (measured ~1e-9), dF_x/dkappa too
    assert worst[0] < 1e-8 and worst[1] < 1e-8 and worst[2] < 1e-7, worst


@pytest.mark.parametrize("name", TYRES)
def test_fast_dfx_dkappa_matches_its_own_finite_difference(name):
    # the wheel update's Jacobian must belong to the force it integrates
    mf = _row(name)
    for fz in mf[0, 0] * np.array([0.3, 1.0, 2.0]):
        k0 = mf_slip_stiffness(mf, 0, fz)
        for k in np.linspace(-0.8, 0.8, 33):
            h = 1e-6
            fd = (
                mf_forces_fast(mf, 0, fz, k + h, 0.0, 0.7)[0]
                - mf_forces_fast(mf, 0, fz, k - h, 0.0, 0.7)[0]
            ) / (2 * h)
            d = mf_forces_fast(mf, 0, fz, k, 0.0, 0.7)[2]
            assert d == pytest.approx(fd, rel=1e-5, abs=1e-6 * k0)
        # at zero slip: the slip stiffness K_x (atan'(0) = 1 - 3.5e-9)
        assert mf_forces_fast(mf, 0, fz, 0.0, 0.0, 0.7)[2] == pytest.approx(k0, rel=1e-8)


def test_flag_selects_the_path_and_exact_is_unchanged():
    exact, fast = _row(TYRES[0]), _row(TYRES[0], fast=True)
    rng = np.random.default_rng(3)
    for fz, k, a in zip(
        rng.uniform(-1e3, 8e4, 300),
        rng.uniform(-1, 1, 300),
        rng.uniform(-0.4, 0.4, 300),
        strict=True,
    ):
        assert mf_forces(exact, 0, fz, k, a, 0.6) == mf_forces_exact(exact, 0, fz, k, a, 0.6)
        assert mf_forces(fast, 0, fz, k, a, 0.6) == mf_forces_fast(fast, 0, fz, k, a, 0.6)


@pytest.mark.parametrize("shifts", [False, True])
def test_lanes_equal_the_scalar_fast_path(shifts):
    mf = np.vstack([_row(TYRES[1], shifts, True), _row(TYRES[0], shifts, True)])
    rows = np.array([0, 0, 1, 1, 1, 1])
    lanes = pack_lanes(mf, rows)
    rng = np.random.default_rng(5)
    for _ in range(200):
        fz = rng.uniform(-2e3, 8e4, rows.size)
        fz[rng.integers(rows.size)] = 0.0  # an unloaded wheel gives zero force
        k = rng.uniform(-1, 1, rows.size) * rng.choice([1e-3, 1.0], rows.size)
        a = rng.uniform(-0.5, 0.5, rows.size)
        mu = rng.uniform(0.2, 1.3, rows.size)
        for w in range(rows.size):
            lanes[L_FZ * LANES + w], lanes[L_KAPPA * LANES + w] = fz[w], k[w]
            lanes[L_ALPHA * LANES + w], lanes[L_MU * LANES + w] = a[w], mu[w]
        mf_forces_lanes(lanes, LANES)
        for w in range(rows.size):
            got = [lanes[c * LANES + w] for c in (L_FX, L_FY, L_DFX)]
            ref = mf_forces_fast(mf, rows[w], fz[w], k[w], a[w], mu[w])
            assert got == pytest.approx(ref, rel=1e-14, abs=1e-9)


@pytest.mark.skipif(
    __import__("platform").machine() not in ("x86_64", "AMD64"), reason="x86 instruction names"
)
def test_lanes_are_vectorised():
    # the fast path's speed is LLVM vectorising the lane loop (docs/model.md §4.13): packed
    # double divisions (divpd, any SIMD width) must be in its machine code
    # (a fresh compile: a function loaded from numba's disk cache has no assembly to inspect)
    from numba import njit

    fresh = njit(error_model="numpy", cache=False)(mf_forces_lanes.py_func)
    lanes = pack_lanes(_row(TYRES[0], fast=True), np.array([0, 0]))
    fresh(lanes, LANES)
    asm = fresh.inspect_asm(fresh.signatures[0])
    assert "divpd" in asm


def test_shape_factor_check():
    row = pack_mf(load_tyre(TYRES[0]))
    assert fast_shape_violations(row) == []
    row[C_CX] = 2.2
    assert fast_shape_violations(row) == ["pcx1*lcx = 2.2"]


def test_build_wires_the_option():
    from axlewise.specs import SimSpec, load_vehicle
    from axlewise.vehicle.params import build_plant_params

    veh = load_vehicle("rigid-6x4")
    exact = build_plant_params(veh, SimSpec(tyre_mf="exact"))
    fast = build_plant_params(veh, SimSpec(tyre_mf="fast"))
    assert exact.tyre_lanes.size == 0 and not exact.mf[:, C_FAST].any()
    assert fast.tyre_lanes.size > 0 and fast.mf[:, C_FAST].all()
    np.testing.assert_array_equal(np.delete(exact.mf, C_FAST, 1), np.delete(fast.mf, C_FAST, 1))
    t0 = veh.axles[0].tyre
    t_bad = t0.model_copy(update={"mf": t0.mf.model_copy(update={"pcx1": 2.5})})
    axles = [veh.axles[0].model_copy(update={"tyre": t_bad}), *veh.axles[1:]]
    bad = veh.model_copy(update={"axles": type(veh.axles)(axles)})
    with pytest.raises(InputError, match="tyre_mf"):
        build_plant_params(bad, SimSpec(tyre_mf="fast"))
    with pytest.raises(ValueError):
        SimSpec(tyre_mf="approximate")
    assert SimSpec().tyre_mf == "fast"  # the default (docs/model.md §4.5)


def test_lanes_cover_eight_wheel_ends_and_fall_back_otherwise():
    from axlewise.specs import SimSpec, load_vehicle
    from axlewise.vehicle.params import build_plant_params

    fast = SimSpec(tyre_mf="fast")
    p8 = build_plant_params(load_vehicle("rigid-8x4"), fast)
    assert p8.n_wheels == LANES and p8.tyre_lanes.size > 0
    # a brush tyre on one axle: no lanes, the PAC2002 rows still flagged for the scalar fast path
    veh = load_vehicle("rigid-4x4")
    brush = load_tyre("truck-315-80r22.5-brush")
    axles = [veh.axles[0].model_copy(update={"tyre": brush}), *veh.axles[1:]]
    mixed = build_plant_params(veh.model_copy(update={"axles": type(veh.axles)(axles)}), fast)
    assert mixed.tyre_lanes.size == 0
    assert mixed.mf[0, C_FAST] == 0.0 and mixed.mf[1, C_FAST] == 1.0


@pytest.mark.slow
def test_closed_loop_fast_close_to_exact():
    import axlewise as aw

    s = {
        mode: aw.metrics.summary(
            aw.simulate("rigid-4x4", "circle-200m", "plm", mu=0.8, overrides={"sim.tyre_mf": mode})
        )
        for mode in ("exact", "fast")
    }
    assert s["fast"]["stop_reason"] == s["exact"]["stop_reason"]
    for key in ("energy_battery_kwh", "energy_slip_long_kwh", "energy_slip_lat_kwh"):
        assert s["fast"][key] == pytest.approx(s["exact"][key], rel=1e-6)
    assert s["fast"]["index_study_p20"] == pytest.approx(s["exact"]["index_study_p20"], abs=1e-6)
