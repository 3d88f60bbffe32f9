"""Grip at every wheel on adversarial roads (issue: per-wheel friction, ABS, traction control,
hill hold): the mountain route at low friction, full braking, grades beyond the truck."""

from __future__ import annotations

import numpy as np
import pytest

import axlewise as aw
from axlewise.errors import InputError
from axlewise.road import Route

STRATEGIES = ("efu", "plm", "ilplm", "ilplm-exact")


@pytest.mark.slow
@pytest.mark.parametrize("mu", [0.4, 0.3])
@pytest.mark.parametrize("vehicle", ["rigid-4x4", "rigid-6x4"])
@pytest.mark.parametrize("strategy", STRATEGIES)
def test_mountain_at_low_friction_stays_on_the_road_without_wheel_spin(vehicle, strategy, mu):
    r = aw.simulate(vehicle, "mountain", strategy, mu=mu)
    s = aw.metrics.summary(r)
    assert s["stop_reason"] == "distance"
    assert s["lateral_deviation_max_m"] <= 1.0
    assert s["slip_spell_max_s"] <= 0.5  # no wheel beyond |slip| 0.15 for more than 0.5 s
    assert s["lock_spell_max_s"] <= 0.3
    assert abs(s["closure_error"]) < 1e-4  # the slip controllers keep the energy balance closed
    # issue 11's slip criterion, stated per phase (docs/model.md, "Slip energy"): what is left
    # is the tyres' creep inside their stable range. Measured 0.81-1.82 % while driving and
    # 0.78-1.90 % of all wheel work; the first figure, all slip over the traction work
    # only, charges the regenerating descent's creep to the climb (1.41-3.36 %)
    assert s["slip_long_share_traction"] <= 0.02
    assert s["slip_long_share_work"] <= 0.02
    assert s["slip_long_per_traction"] <= 0.04


@pytest.mark.slow
@pytest.mark.parametrize("vehicle", ["rigid-4x4", "rigid-6x4"])
def test_mountain_creep_aware_allocation_keeps_the_grip_figures(vehicle):
    # sim.allocation_creep: plm trades machine loss for tyre creep; safety figures unchanged
    base = aw.metrics.summary(aw.simulate(vehicle, "mountain", "plm", mu=0.3))
    s = aw.metrics.summary(
        aw.simulate(vehicle, "mountain", "plm", mu=0.3, overrides={"sim.allocation_creep": True})
    )
    assert s["stop_reason"] == "distance"
    assert s["lateral_deviation_max_m"] <= 1.0
    assert s["slip_spell_max_s"] <= 0.5 and s["lock_spell_max_s"] <= 0.3
    assert abs(s["closure_error"]) < 1e-4
    assert s["energy_slip_long_kwh"] < base["energy_slip_long_kwh"]  # less creep
    assert s["slip_long_share_traction"] < base["slip_long_share_traction"]


def _braking_road(v0: float) -> Route:
    s = np.linspace(0.0, 600.0, 601)
    z = np.zeros(s.size)
    return Route(
        "full-braking",
        s,
        z,
        z,
        z,
        np.full(s.size, v0),
        stops_s_m=np.array([250.0]),
        stops_duration_s=np.array([5.0]),
        start_speed_mps=v0,
    )


def _full_stop(vehicle: str, mu: float, overrides: dict | None = None):
    """A stop at 80 km/h demanded at 8 m/s^2 (beyond the tyres): distance from the moment the
    request first exceeds the friction to standstill, and the speed then."""
    v0 = 80 / 3.6
    ov = {
        "driver.deceleration_max_mps2": 8.0,
        "driver.speed_preview_s": 0.3,
        "sim.record_rate_hz": 500.0,
    }
    r = aw.simulate(vehicle, _braking_road(v0), "plm", mu=mu, overrides={**ov, **(overrides or {})})
    t = r.table
    fr = t["force_request_n"].to_numpy()
    fs = t["force_request_limited_n"].to_numpy()
    v = t["speed_mps"].to_numpy()
    s = t["distance_m"].to_numpy()
    i0 = int(np.argmax((fr < fs - 1.0) & (fr < 0.0)))
    i1 = i0 + int(np.argmax(v[i0:] < 0.05))
    return r, s[i1] - s[i0], v[i0]


@pytest.mark.parametrize("mu", [0.4, 0.8])
@pytest.mark.parametrize("vehicle", ["rigid-4x4", "rigid-6x4"])
def test_full_braking_stops_near_the_friction_limit_without_locking(vehicle, mu):
    r, dist, v0 = _full_stop(vehicle, mu)
    assert v0 > 0.85 * 80 / 3.6  # the full braking starts near 80 km/h
    tau = 0.12  # the presets' pneumatic lag
    ideal = v0**2 / (2 * mu * 9.81) + v0 * tau
    assert dist <= 1.15 * ideal, (dist, ideal)
    assert dist >= 0.95 * ideal  # nothing brakes better than the friction allows
    s = aw.metrics.summary(r)
    assert s["lock_spell_max_s"] <= 0.3
    # the hard stop's O(dt) residual (1.1-1.2e-4 at 2 ms, half that at 1 ms, the same with the
    # slip controllers off): the controllers add nothing to it
    assert abs(s["closure_error"]) < 3e-4
    assert r.stop_reason == "distance"


def test_abs_keeps_the_wheels_turning_when_the_rows_would_lock_them():
    # the study's per-axle rows ask the 6x4's undriven front axle for more than its wheels hold
    axle = {"sim.allocation_friction": "axle"}
    r_off, d_off, _ = _full_stop("rigid-6x4", 0.4, {**axle, "chassis_control.abs_enabled": False})
    r_on, d_on, _ = _full_stop("rigid-6x4", 0.4, axle)
    s_off = aw.metrics.summary(r_off)
    s_on = aw.metrics.summary(r_on)
    assert s_off["lock_spell_max_s"] > 1.0
    assert s_on["lock_spell_max_s"] <= 0.3
    assert s_on["abs_time_max_s"] > 0.5
    assert d_on <= 1.02 * d_off  # a rolling wheel brakes at least as well as a sliding one
    assert abs(s_on["closure_error"]) < 3e-4


@pytest.mark.slow
def test_traction_control_stops_the_wheel_spin_of_the_study_rows():
    axle = ["sim.allocation_friction=axle", "chassis_control.abs_enabled=false"]
    off = aw.metrics.summary(
        aw.simulate(
            "rigid-4x4",
            "mountain",
            "plm",
            mu=0.3,
            overrides=[*axle, "chassis_control.tcs_enabled=false"],
        )
    )
    on = aw.metrics.summary(aw.simulate("rigid-4x4", "mountain", "plm", mu=0.3, overrides=axle))
    assert off["slip_spell_max_s"] > 5.0 and off["slip_time_max_s"] > 60.0
    assert on["slip_spell_max_s"] <= 0.5 and on["tcs_time_max_s"] > 10.0
    assert on["energy_slip_long_kwh"] < 0.2 * off["energy_slip_long_kwh"]


def _grade_road(grade: float, length_m: float = 2000.0) -> Route:
    s = np.linspace(0.0, length_m, 201)
    return Route(
        "grade", s, np.zeros(s.size), grade * s, np.full(s.size, grade), np.full(s.size, 15.0)
    )


def test_hill_hold_keeps_a_truck_that_cannot_climb_from_rolling_back():
    r = aw.simulate("rigid-4x4", _grade_road(0.30), "plm", mu=0.8)
    s = aw.metrics.summary(r)
    assert r.stop_reason == "stall"
    assert r.metadata["stop_time_s"] <= 60.0
    assert r.table["speed_mps"].min() >= -0.1  # held, not rolling back
    assert s["hill_hold_time_s"] >= 20.0
    r_free = aw.simulate(
        "rigid-4x4",
        _grade_road(0.30),
        "plm",
        mu=0.8,
        overrides={"chassis_control.hill_hold": False},
    )
    assert r_free.stop_reason == "rollback"


def test_hill_hold_lets_go_when_the_drive_can_climb():
    r = aw.simulate("rigid-6x4", _grade_road(0.10, 600.0), "plm", mu=0.8)
    assert r.stop_reason == "distance"
    assert aw.metrics.summary(r)["hill_hold_time_s"] <= 3.0
    assert r.table["speed_mps"].min() >= -0.05


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("chassis_control.slip_target", 1.5),
        ("chassis_control.slip_target", 0.0),
        ("chassis_control.abs_release_gain", -1.0),
        ("sim.slip_report_threshold", 1.0),
        ("sim.allocation_friction", "tyre"),
        ("sim.allocation_creep", "sometimes"),
    ],
)
def test_bad_slip_settings_name_the_field(field, value):
    with pytest.raises(InputError) as e:
        aw.simulate("rigid-4x4", "circle-200m", "plm", overrides={field: value})
    assert field.split(".")[-1] in str(e.value)
