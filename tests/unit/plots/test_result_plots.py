"""Result figures draw what they claim, from a small synthetic result."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from axlewise.plots import results as rp
from axlewise.results import SimulationResult


def _result(strategy: str, scale: float = 1.0) -> SimulationResult:
    n = 200
    t = np.linspace(0, 100, n)
    d = {
        "time_s": t,
        "distance_m": 14.0 * t,
        "speed_mps": np.full(n, 14.0),
        "yaw_rate_radps": np.full(n, 0.07),
        "steering_wheel_angle_rad": np.full(n, 0.45),
        "lateral_deviation_m": 0.1 * np.sin(t / 10),
        "force_request_limited_n": np.full(n, 9e3),
        "force_resistance_n": np.full(n, 8.5e3),
    }
    for a in (1, 2):
        for side, fz in (("L", 30e3), ("R", 50e3)):
            d[f"wheel{a}{side}_fz_n"] = np.full(n, fz)
            d[f"wheel{a}{side}_fx_n"] = np.full(n, 2e3 * scale)
            d[f"wheel{a}{side}_fy_n"] = np.full(n, 0.1 * fz)
        d[f"axle{a}_em_loss_w"] = np.full(n, 3e3 * scale)
        d[f"axle{a}_em_on"] = (np.arange(n) % 50 < 25).astype(float)
    for c in ("slip_long", "slip_lat", "rolling", "aero", "brake", "roll_damping", "em", "transmission", "conversion", "battery", "kinetic", "potential"):
        d[f"energy_{c}_j"] = np.linspace(0, 1e6 * scale, n)
    md = {"strategy": strategy, "mu": 0.4, "vehicle": "rigid-4x4", "route": "circle-200m", "mass_kg": 17559.0, "n_axles": 2}
    return SimulationResult(pd.DataFrame(d), md)


RESULTS = [_result("efu"), _result("plm", 0.9), _result("ilplm", 0.8)]


@pytest.mark.parametrize(
    "fn",
    [rp.distance_time, rp.force_request, rp.yaw_rate_and_swa, rp.lateral_deviation, rp.indices_vs_distance, rp.percentile_curves, rp.energy_bars, rp.axle_losses],
)
def test_multi_result_figures(fn, tmp_path):
    fig = fn(RESULTS)
    assert len(fig.axes) >= 1
    out = rp.save(fig, tmp_path / f"{fn.__name__}.png")
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_friction_circle_radius_is_mu_fz(tmp_path):
    fig = rp.friction_circles(RESULTS[0], 300.0)
    ax = fig.axes[1]  # axle 1, right wheel
    x, y = ax.lines[0].get_data()
    assert np.hypot(x, y).max() == pytest.approx(0.4 * 50e3 / 1e3)
    rp.save(fig, tmp_path / "fc.png")


def test_lateral_forces_limits(tmp_path):
    fig = rp.lateral_forces(RESULTS[0])
    lim = fig.axes[0].lines[1].get_ydata()
    assert lim[0] == pytest.approx(np.sqrt((0.4 * 30e3) ** 2 - 2e3**2) / 1e3)
    rp.save(fig, tmp_path / "lf.png")


def test_tradeoff_points(tmp_path):
    rows = [{"strategy": s, "normalised_energy": e, "index_study_p20": p} for s, e, p in (("efu", 0.012, 0.8), ("plm", 0.011, 0.75))]
    fig = rp.tradeoff(rows)
    pts = np.vstack([c.get_offsets() for c in fig.axes[0].collections])
    np.testing.assert_allclose(pts, [[0.012, 0.8], [0.011, 0.75]])
    rp.save(fig, tmp_path / "t.png")
