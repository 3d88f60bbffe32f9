"""Problem builders: Python (from VehicleSpec via the powertrain contract) and compiled (in place)."""

from __future__ import annotations

import numpy as np
import pytest
from alloc_helpers import FakeDriveUnit, fake_drive_coefficients, install_fake_powertrain

from axlewise.control.allocation import (
    allocate,
    build_problem,
    fill_problem,
    ilplm_params,
    new_problem_arrays,
    static_axle_loads,
)
from axlewise.control.allocation import build as build_mod
from axlewise.control.allocation.problem import PARAM_CRUISE_MASK
from axlewise.errors import InputError
from axlewise.specs import GRAVITY_MPS2, load_vehicle


@pytest.mark.parametrize("name", ["rigid-4x4", "rigid-6x4", "rigid-8x4"])
def test_static_loads_balance_force_and_pitch_moment(name):
    v = load_vehicle(name)
    fz0 = static_axle_loads(v)
    np.testing.assert_allclose(fz0, [a.static_load_kg * GRAVITY_MPS2 for a in v.axles])
    acc = 1.5
    fz = static_axle_loads(v, accel_mps2=acc)
    x = np.array([a.x_m for a in v.axles])
    assert fz.sum() == pytest.approx(fz0.sum(), rel=1e-12)  # vertical balance
    # pitch moment about the CoG: sum dFz (x - x_cg) = m a h
    assert np.sum((fz - fz0) * (x - v.cog_x_m)) == pytest.approx(
        v.mass_kg * acc * v.cog_height_m, rel=1e-9
    )
    assert fz[-1] > fz0[-1] and fz[0] < fz0[0]


def test_two_axle_load_transfer_is_m_a_h_over_l():
    v = load_vehicle("rigid-4x4")
    fz = static_axle_loads(v, accel_mps2=2.0)
    dfz = v.mass_kg * 2.0 * v.cog_height_m / v.axles[1].x_m
    assert fz[1] - v.axles[1].static_load_kg * GRAVITY_MPS2 == pytest.approx(dfz, rel=1e-12)


def test_build_problem_against_the_powertrain_contract(monkeypatch):
    install_fake_powertrain(monkeypatch)
    v = load_vehicle("rigid-6x4")
    fz = static_axle_loads(v)
    fy = np.array([10e3, 20e3, 0.0])
    p = build_problem(
        v, axle_speed_mps=15.0, axle_fz_n=fz, axle_fy_n=fy, mu=0.4, force_request_n=20e3
    )
    assert p.n_axles == 3
    # front axle not driven: zero machine; driven axles from the DriveUnit
    assert p.em_force_max_n[0] == 0.0 and p.em_loss_c_w[0] == 0.0
    du = FakeDriveUnit(v.axles[2].drive, v.axles[2].tyre.rolling_radius_m)
    assert p.em_force_max_n[2] == pytest.approx(du.force_max_n(15.0))
    assert p.em_loss_off_w[2] > 0 and p.em_loss_off_w[1] == 0.0  # PMSM without clutch vs IM
    np.testing.assert_allclose(p.friction_limit_n, np.sqrt(np.maximum((0.4 * fz) ** 2 - fy**2, 0)))
    np.testing.assert_allclose(p.brake_force_min_n, [-a.brake.force_max_n for a in v.axles])
    np.testing.assert_allclose(p.axle_fz_n, fz)
    r = allocate(p, "ilplm", params=ilplm_params(v))
    assert r.status == "optimal"
    # lateral force beyond the friction circle leaves nothing
    p2 = build_problem(
        v, axle_speed_mps=15.0, axle_fz_n=fz, axle_fy_n=[1e6, 0, 0], mu=0.4, force_request_n=0.0
    )
    assert p2.friction_limit_n[0] == 0.0


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        (dict(mu=0.0), "mu"),
        (dict(mu=float("nan")), "mu"),
        (dict(axle_speed_mps=-1.0), "axle_speed_mps"),
        (dict(axle_fz_n=[1.0, 2.0, 3.0]), "axle_fz_n"),
        (dict(axle_fz_n=[1.0, -2.0]), "axle_fz_n"),
        (dict(axle_fy_n=[0.0, float("inf")]), "axle_fy_n"),
        (dict(force_request_n=float("nan")), "force_request_n"),
    ],
)
def test_build_problem_bad_inputs(monkeypatch, kw, field):
    install_fake_powertrain(monkeypatch)
    v = load_vehicle("rigid-4x4")
    args = dict(
        axle_speed_mps=10.0,
        axle_fz_n=static_axle_loads(v),
        axle_fy_n=0.0,
        mu=0.5,
        force_request_n=1e3,
    )
    args.update(kw)
    with pytest.raises(InputError, match=field):
        build_problem(v, **args)


def test_fill_problem_in_place_matches_build_problem(monkeypatch):
    """The compiled filler's logic (run as Python with a fake drive table) equals the builder."""
    install_fake_powertrain(monkeypatch)
    monkeypatch.setattr(build_mod, "_drive_coefficients", fake_drive_coefficients)
    v = load_vehicle("rigid-4x4")
    fz = static_axle_loads(v, accel_mps2=0.5)
    fy = np.array([5e3, 8e3])
    p = build_problem(
        v, axle_speed_mps=[20.0, 20.0], axle_fz_n=fz, axle_fy_n=fy, mu=0.6, force_request_n=0.0
    )
    tables = [FakeDriveUnit(a.drive, a.tyre.rolling_radius_m) if a.drive else None for a in v.axles]
    arrays = new_problem_arrays(2)
    getattr(fill_problem, "py_func", fill_problem)(
        arrays,
        tables,
        np.array([1, 1]),
        np.array([a.brake.force_max_n for a in v.axles]),
        np.full(2, 1e-5),
        np.full(2, 20.0),
        fz,
        fy,
        0.6,
    )
    pa = p.to_arrays()
    for f in arrays._fields:
        np.testing.assert_allclose(getattr(arrays, f), getattr(pa, f), rtol=1e-12, err_msg=f)


def test_ilplm_params_take_the_cruise_role():
    p = ilplm_params(load_vehicle("rigid-6x4"))
    assert int(p[PARAM_CRUISE_MASK]) == 0b100  # axle 3 is the cruise PMSM
    p = ilplm_params(load_vehicle("rigid-4x4"))
    assert int(p[PARAM_CRUISE_MASK]) == 0b01


def test_real_powertrain_if_present():
    """With the real powertrain package, the builder's problem is valid and solvable."""
    try:
        from axlewise.powertrain import DriveUnit  # noqa: F401
    except ImportError:
        pytest.skip("axlewise.powertrain.DriveUnit not available yet")
    v = load_vehicle("rigid-4x4")
    p = build_problem(
        v, axle_speed_mps=19.4, axle_fz_n=static_axle_loads(v), mu=0.5, force_request_n=12e3
    )
    for s in ("efu", "plm", "ilplm", "ilplm-exact"):
        r = allocate(p, s, params=ilplm_params(v))
        assert r.status == "optimal" and r.delivered_n == pytest.approx(12e3)


def test_compiled_fill_problem_with_real_drive_tables():
    """Compiled filler on the powertrain's tables agrees with the Python builder (interpolation)."""
    try:
        from axlewise.powertrain import DriveUnit, build_drive_tables  # noqa: F401
    except ImportError:
        pytest.skip("axlewise.powertrain tables not available yet")
    v = load_vehicle("rigid-6x4")
    tables = build_drive_tables(v)
    fz = static_axle_loads(v)
    fy = np.array([5e3, 8e3, 6e3])
    speeds = np.full(3, 17.0)
    p = build_problem(
        v, axle_speed_mps=speeds, axle_fz_n=fz, axle_fy_n=fy, mu=0.45, force_request_n=0.0
    )
    arrays = new_problem_arrays(3)
    fill_problem(
        arrays,
        tables,
        np.array([1 if a.drive else 0 for a in v.axles]),
        np.array([a.brake.force_max_n for a in v.axles]),
        np.full(3, 1e-5),
        speeds,
        fz,
        fy,
        0.45,
    )
    for f in (
        "brake_force_min_n",
        "brake_loss_a_w_per_n2",
        "axle_speed_mps",
        "friction_limit_n",
        "axle_fz_n",
    ):
        np.testing.assert_allclose(getattr(arrays, f), getattr(p, f), rtol=1e-12, err_msg=f)
    for f in ("em_force_min_n", "em_force_max_n", "em_loss_c_w", "em_loss_off_w"):
        np.testing.assert_allclose(
            getattr(arrays, f), getattr(p, f), rtol=2e-2, atol=1.0, err_msg=f
        )
