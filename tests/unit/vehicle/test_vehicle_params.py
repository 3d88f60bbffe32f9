"""Specs -> plant parameters: load-transfer coefficients, steering gains, inertias, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from axlewise.errors import InputError
from axlewise.specs import load_vehicle, preset_names
from axlewise.vehicle import build_plant_params
from axlewise.vehicle import layout as L
from axlewise.vehicle.params import longitudinal_transfer_coefficients

PRESETS = preset_names("vehicles")


@pytest.mark.parametrize("name", PRESETS)
def test_preset_parameters_are_consistent(name: str) -> None:
    v = load_vehicle(name)
    p = build_plant_params(v)
    assert p.n_axles == v.n_axles and p.n_wheels == 2 * v.n_axles
    assert p.fz_static_n.sum() == pytest.approx(v.mass_kg * 9.81, rel=1e-12)
    # a pitch moment moves load without changing the total, and produces exactly that moment
    x = np.array([a.x_m for a in v.axles])
    x_cg = float(np.sum(p.fz_static_n * x) / p.fz_static_n.sum())
    assert abs(p.long_transfer_1pm.sum()) < 1e-12
    assert np.sum(p.long_transfer_1pm * (x - x_cg)) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(p.axle_a_m, x_cg - x)
    assert p.sprung_arm_m > 0.3 and p.roll_inertia_axis_kgm2 > v.roll_inertia_kgm2
    assert np.all(p.roll_stiffness_nm_per_rad < [a.roll_stiffness_nm_per_rad for a in v.axles])
    # steer: the first steered axle has gain 1, unsteered axles 0
    steered = np.array([a.steered for a in v.axles])
    assert p.steer_gain[np.argmax(steered)] == 1.0 and np.all(p.steer_gain[~steered] == 0.0)
    # spin inertia: tyres (x2 for duals) plus the reflected rotor, half per wheel end
    for i, a in enumerate(v.axles):
        j = a.tyre.inertia_kgm2 * (2 if a.dual_tyres else 1)
        if a.drive is not None:
            j += 0.5 * a.drive.machine.rotor_inertia_kgm2 * a.drive.gear_ratio**2
        assert p.wheel_inertia_kgm2[i] == pytest.approx(j)
    assert len(L.output_names(p.n_axles)) == L.output_size(p.n_axles)
    assert len(L.state_names(p.n_axles)) == L.state_size(p.n_axles)


def test_two_group_transfer_is_moment_over_wheelbase() -> None:
    v = load_vehicle("rigid-6x4")
    p = build_plant_params(v)
    bogie = [1, 2]
    xb = np.sum(p.fz_static_n[bogie] * np.array([3.915, 5.285])) / p.fz_static_n[bogie].sum()
    assert p.long_transfer_1pm[0] == pytest.approx(-1.0 / xb, rel=1e-12)
    assert p.long_transfer_1pm[bogie].sum() == pytest.approx(1.0 / xb, rel=1e-12)


def test_tandem_steer_gain_from_geometry() -> None:
    v = load_vehicle("rigid-8x4")
    p = build_plant_params(v)
    x_rear = (5.5 + 6.87) / 2  # equal loads on the rear bogie
    assert p.steer_gain[1] == pytest.approx((x_rear - 1.95) / x_rear)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.floats(0.5, 10.0), min_size=1, max_size=4),
    st.lists(st.floats(2e4, 1e5), min_size=5, max_size=5),
)
def test_transfer_coefficients_for_any_layout(gaps, loads) -> None:
    """Any number of groups: total unchanged, unit moment, rear groups gain under nose-up moment."""
    x = np.concatenate([[0.0], np.cumsum(gaps)])
    fz = np.array(loads[: len(x)])
    groups = [[i] for i in range(len(x))]
    c = longitudinal_transfer_coefficients(x, fz, groups)
    x_cg = np.sum(fz * x) / fz.sum()
    assert abs(c.sum()) < 1e-12 * np.abs(c).max()
    assert np.sum(c * (x - x_cg)) == pytest.approx(1.0, rel=1e-9)
    assert np.all(np.sign(c) == np.sign(x - x_cg))


def test_cog_below_roll_axis_is_an_input_error() -> None:
    v = load_vehicle("rigid-4x4", ["cog_height_m=0.6"])
    with pytest.raises(InputError, match="above the roll axis") as exc:
        build_plant_params(v)
    assert "rigid-4x4" in str(exc.value) and "cog_height_m" in str(exc.value)


def test_tyre_presets_still_load_with_new_fields() -> None:
    from axlewise.specs import load_tyre

    for name in preset_names("tyres"):
        t = load_tyre(name)
        assert t.mf_include_shifts is False and t.low_speed_mps == 1.0
