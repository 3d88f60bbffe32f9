"""Metric functions against hand-computed values on small synthetic results."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from axlewise import metrics as m
from axlewise.results import SimulationResult


def test_wheel_limit_and_margins_eq_5_1_to_5_4():
    # mu Fz = 5000, Fx = 3000 -> F_ylim = 4000 (3-4-5 triangle)
    assert m.wheel_lateral_limit_n(0.5, 10000.0, 3000.0) == pytest.approx(4000.0)
    pos, neg = m.wheel_margins_n(0.5, 10000.0, 3000.0, 1000.0)
    assert pos == pytest.approx(3000.0) and neg == pytest.approx(5000.0)
    # outside the circle longitudinally: no lateral capacity left
    assert m.wheel_lateral_limit_n(0.5, 10000.0, 6000.0) == 0.0


def test_axle_margin_and_index_eq_5_5_to_5_12():
    fz = (np.array([10000.0]), np.array([20000.0]))
    fx = (np.array([3000.0]), np.array([0.0]))
    fy = (np.array([1000.0]), np.array([2000.0]))
    # pos: 3000 + 8000 = 11000; neg: 5000 + 12000 = 17000; min = 11000
    assert m.axle_margin_n(0.5, fz, fx, fy)[0] == pytest.approx(11000.0)
    assert m.axle_index(0.5, fz, fx, fy)[0] == pytest.approx(11000.0 / (0.5 * 30000.0))


def test_axle_index_nan_without_load():
    z = (np.array([0.0]), np.array([0.0]))
    assert np.isnan(m.axle_index(0.5, z, z, z)[0])


def test_study_index_as_written():
    i1, i2, i3 = np.array([0.6, 0.2]), np.array([0.5, 0.4]), np.array([0.3, 0.3])
    np.testing.assert_allclose(m.study_index([i1, i2]), [0.5, 0.2])  # eq 5.13
    np.testing.assert_allclose(m.study_index([i1, i2, i3]), [0.6, 0.2])  # eq 5.26: min(I1, I2 + I3)
    np.testing.assert_allclose(m.min_axle_index([i1, i2, i3]), [0.3, 0.2])


def test_axle_groups_from_load_group_names():
    assert m.axle_groups(["", "bogie", "bogie"]) == [[0], [1, 2]]  # 6x4 / 6x2
    assert m.axle_groups(["front", "front", "rear", "rear"]) == [[0, 1], [2, 3]]  # 8x4
    assert m.axle_groups(["", ""]) == [[0], [1]]  # 4x2 / 4x4


def test_tandem_index_closed_form():
    i1, i2, i3 = (
        np.array([0.6, 0.2, 0.9, 0.5]),
        np.array([0.5, 0.4, 0.3, 0.9]),
        np.array([0.3, 0.3, 0.7, 0.95]),
    )
    six = [[0], [1, 2]]
    # 6x4: min(I1, (I2 + I3)/2): [min(.6, .4), min(.2, .35), min(.9, .5), min(.5, .925)]
    np.testing.assert_allclose(m.tandem_index([i1, i2, i3], six), [0.4, 0.2, 0.5, 0.5])
    # the study's eq 5.26 sums the tandem: min(I1, I2 + I3) = I1 in every sample here
    np.testing.assert_allclose(m.study_index([i1, i2, i3]), [0.6, 0.2, 0.9, 0.5])
    np.testing.assert_allclose(m.min_axle_index([i1, i2, i3]), [0.3, 0.2, 0.3, 0.5])
    # ordering for indices >= 0: min_axle <= tandem <= study
    tan = m.tandem_index([i1, i2, i3], six)
    assert np.all(m.min_axle_index([i1, i2, i3]) <= tan) and np.all(
        tan <= m.study_index([i1, i2, i3])
    )
    # no groups: the weakest axle; two axles: eq 5.13
    np.testing.assert_allclose(m.tandem_index([i1, i2, i3]), m.min_axle_index([i1, i2, i3]))
    np.testing.assert_allclose(m.tandem_index([i1, i2], [[0], [1]]), m.study_index([i1, i2]))
    # 8x4: min((I1 + I2)/2, (I3 + I4)/2)
    i4 = np.array([0.1, 0.1, 0.1, 0.1])
    np.testing.assert_allclose(
        m.tandem_index([i1, i2, i3, i4], [[0, 1], [2, 3]]), [0.2, 0.2, 0.4, 0.525]
    )
    # a NaN axle makes its group NaN, as for the other variants
    nan = m.tandem_index([np.array([0.5]), np.array([np.nan]), np.array([0.4])], six)
    assert np.isnan(nan[0])
    with pytest.raises(ValueError, match="partition"):
        m.tandem_index([i1, i2, i3], [[0], [1]])


def _three_axle_result(axle_idx, load_groups=("", "bogie", "bogie"), spec=True):
    """A 3-axle run whose axle indices are ``axle_idx`` (per axle, per sample), by construction.

    Fx = 0 and the same Fy = (1 - I) mu Fz_wheel on both wheels gives the axle index I (eq 5.5-5.12).
    """
    mu, fz = 0.5, 30000.0
    n = len(axle_idx[0])
    d = {"time_s": np.arange(n, dtype=float), "distance_m": 10.0 * np.arange(n, dtype=float)}
    for c in (
        "slip_long",
        "slip_lat",
        "rolling",
        "aero",
        "brake",
        "em",
        "transmission",
        "conversion",
        "roll_damping",
        "kinetic",
        "potential",
        "battery",
    ):
        d[f"energy_{c}_j"] = np.linspace(0.0, 1e4, n)
    for a, idx in enumerate(axle_idx, start=1):
        for side in "LR":
            d[f"wheel{a}{side}_fz_n"] = np.full(n, fz)
            d[f"wheel{a}{side}_fx_n"] = np.zeros(n)
            d[f"wheel{a}{side}_fy_n"] = (1.0 - np.asarray(idx)) * mu * fz
    md = {"mu": mu, "n_axles": len(axle_idx), "stop_reason": "distance", "mass_kg": 26000.0}
    if spec:
        md["vehicle_spec"] = {"axles": [{"load_group": g} for g in load_groups]}
    return SimulationResult(pd.DataFrame(d), md)


def test_tandem_index_of_a_result_uses_the_recorded_load_groups():
    idx = [[0.6, 0.2, 0.9, 0.5], [0.5, 0.4, 0.3, 0.9], [0.3, 0.3, 0.7, 0.95]]
    r = _three_axle_result(idx)
    assert m.load_groups(r) == [[0], [1, 2]]
    ind = m.stability_indices(r)
    np.testing.assert_allclose(ind["axle2"], idx[1])
    np.testing.assert_allclose(ind["tandem"], [0.4, 0.2, 0.5, 0.5])
    np.testing.assert_allclose(ind["study"], [0.6, 0.2, 0.9, 0.5])
    np.testing.assert_allclose(ind["min_axle"], [0.3, 0.2, 0.3, 0.5])
    # no spec recorded (a hand-made result): every axle its own group -> the weakest axle
    bare = _three_axle_result(idx, spec=False)
    assert m.load_groups(bare) == [[0], [1], [2]]
    np.testing.assert_allclose(m.stability_indices(bare)["tandem"], [0.3, 0.2, 0.3, 0.5])
    row = m.summary(r)
    assert row["n_axles"] == 3
    # TWA with hold weights 1, 1, 1, 0: the mean of the first three samples
    assert row["index_tandem_twa"] == pytest.approx((0.4 + 0.2 + 0.5) / 3)
    assert row["index_study_twa"] == pytest.approx((0.6 + 0.2 + 0.9) / 3)
    for k in ("twa", "p5", "p20", "p50"):
        assert f"index_tandem_{k}" in row


def test_time_weighted_average():
    # hold weights [1, 2, 0]: (1*1 + 2*2) / 3
    assert m.time_weighted_average(
        np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 3.0])
    ) == pytest.approx(5 / 3)
    assert m.time_weighted_average(
        np.array([1.0, np.nan, 3.0, 0.0]), np.array([0.0, 1.0, 2.0, 3.0])
    ) == pytest.approx(2.0)


def test_time_weighted_percentile_curve_by_hand():
    x = np.array([3.0, 1.0, 2.0, 9.0])
    t = np.array([0.0, 1.0, 2.0, 4.0])  # weights 1, 1, 2, 0
    p, v = m.time_weighted_percentile_curve(x, t)
    np.testing.assert_allclose(v, [1.0, 2.0, 3.0])
    np.testing.assert_allclose(p, [12.5, 50.0, 87.5])
    assert m.time_weighted_percentile(x, t, 50) == pytest.approx(2.0)
    assert m.time_weighted_percentile(x, t, 20) == pytest.approx(1.0 + 7.5 / 37.5)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=2, max_size=50), st.floats(0.01, 5.0))
def test_uniform_time_percentile_equals_plotting_positions(vals, dt):
    x = np.asarray(vals + [0.0])  # the last sample has zero weight
    t = dt * np.arange(x.size)
    p, v = m.time_weighted_percentile_curve(x, t)
    n = x.size - 1
    np.testing.assert_allclose(v, np.sort(x[:-1]))
    np.testing.assert_allclose(p, 100 * (np.arange(n) + 0.5) / n)
    assert np.all(np.diff(p) > 0)


def test_switch_count():
    assert m.switch_count(np.array([0, 1, 1, 0, 1, 0, 0, 1])) == 3
    assert m.switch_count(np.array([1, 1, 1])) == 0


def _tiny_result():
    """Two samples of a 2-axle run with hand-chosen energies."""
    t = np.array([0.0, 100.0])
    d = {
        "time_s": t,
        "distance_m": np.array([0.0, 2000.0]),
        "energy_kinetic_j": np.array([0.0, 1.0e6]),
        "energy_potential_j": np.array([0.0, 2.0e6]),
        "energy_battery_j": np.array([0.0, 4.5e6]),
    }
    losses = {
        "slip_long": 0.1e6,
        "slip_lat": 0.05e6,
        "rolling": 0.6e6,
        "aero": 0.3e6,
        "brake": 0.05e6,
        "em": 0.25e6,
        "transmission": 0.1e6,
        "conversion": 0.04e6,
        "roll_damping": 0.01e6,
    }
    for k, v in losses.items():
        d[f"energy_{k}_j"] = np.array([0.0, v])
    for i in (1, 2):
        for side in "LR":
            d[f"wheel{i}{side}_fz_n"] = np.array([40000.0, 40000.0])
            d[f"wheel{i}{side}_fx_n"] = np.zeros(2)
            d[f"wheel{i}{side}_fy_n"] = np.zeros(2)
        d[f"axle{i}_em_on"] = np.array([1.0, 1.0])
    return SimulationResult(
        pd.DataFrame(d), {"mass_kg": 16000.0, "mu": 0.5, "n_axles": 2, "stop_reason": "distance"}
    ), losses


def test_normalised_energy_eq_6_1():
    r, losses = _tiny_result()
    study = sum(losses[k] for k in ("rolling", "slip_long", "em", "transmission", "brake"))
    assert m.normalised_energy(r) == pytest.approx(study / (2000.0 * 16000.0 * 9.81))


def test_energy_balance_closes_on_consistent_data():
    r, losses = _tiny_result()
    b = m.energy_balance(r)
    # 4.5 MJ = 1 + 2 + 1.5 MJ of losses: closes exactly
    assert b["residual_j"] == pytest.approx(0.0, abs=1e-6)
    assert b["closure_error"] == pytest.approx(0.0, abs=1e-12)
    e = m.energies_kwh(r)
    assert e["rolling"] == pytest.approx(0.6e6 / 3.6e6)


def test_summary_row_and_parquet_roundtrip(tmp_path):
    r, _ = _tiny_result()
    row = m.summary(r)
    assert row["stop_reason"] == "distance" and row["switch_count"] == 0
    # unloaded-by-force wheels: full margin, index 1
    assert row["index_study_twa"] == pytest.approx(1.0)
    # two axles: the three variants coincide (eq 5.13)
    for k in ("twa", "p5", "p20", "p50"):
        assert row[f"index_tandem_{k}"] == row[f"index_min_axle_{k}"] == row[f"index_study_{k}"]
    path = r.to_parquet(tmp_path / "run.parquet")
    back = SimulationResult.from_parquet(path)
    pd.testing.assert_frame_equal(back.table, r.table)
    assert back.metadata == r.metadata


def test_slip_energy_shares_set_each_phase_against_its_own_work():
    # 10 s driving at 100 kW with 1 kW of slip, then 10 s regenerating at -80 kW with 0.64 kW
    # of slip (creep ~ F^2: 0.8 of the force) and 5 kW of friction braking
    t = np.arange(0.0, 20.5, 0.5)
    drive = np.where(t < 10.0, 100e3, -80e3)
    drive[t == 10.0] = 0.0  # the switch-over sample: no power either way
    slip = np.where(t < 10.0, 1e3, 640.0)
    slip[t == 10.0] = 0.0
    brake = np.where(t > 10.0, 5e3, 0.0)

    def integral(p):
        return np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))])

    d = {
        "time_s": t,
        "power_drive_w": drive,
        "power_slip_long_w": slip,
        "energy_slip_long_j": integral(slip),
        "energy_drive_traction_j": integral(np.clip(drive, 0.0, None)),
        "energy_drive_regen_j": integral(np.clip(-drive, 0.0, None)),
        "energy_brake_j": integral(brake),
    }
    r = SimulationResult(pd.DataFrame(d), {"n_axles": 2})
    s = m.slip_energy_shares(r)
    e_trac, e_regen, e_brake = 100e3 * 9.75, 80e3 * 9.75, 5e3 * 9.75  # trapezoids to the edge
    e_slip_trac, e_slip_all = 1e3 * 9.75, 1e3 * 9.75 + 640.0 * 9.75
    assert s["slip_long_share_traction"] == pytest.approx(e_slip_trac / e_trac, rel=1e-12)
    assert s["slip_long_share_work"] == pytest.approx(
        e_slip_all / (e_trac + e_regen + e_brake), rel=1e-12
    )
    assert s["slip_long_per_traction"] == pytest.approx(e_slip_all / e_trac, rel=1e-12)
    # the first figure charges the regenerating phase's creep to the traction work
    assert s["slip_long_per_traction"] == pytest.approx(1.64 * s["slip_long_share_traction"])
    assert m.slip_energy_shares(SimulationResult(pd.DataFrame({"time_s": t}), {})) == {}
