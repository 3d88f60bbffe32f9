"""The closed loop with the second tyre model (brush) on a built-in route: it runs to the
route's end, keeps the energy balance closed and drives like the PAC2002 truck it was
derived from (same stiffnesses and friction at nominal load)."""

from __future__ import annotations

import numpy as np
import pytest

import axlewise as aw
from axlewise import metrics
from axlewise.specs import load_vehicle
from axlewise.specs.loader import resolve_path


def _brush_truck(tmp_path, vehicle: str):
    text = resolve_path("vehicles", vehicle).read_text()
    for t in ("truck-315-80r22.5", "truck-385-65r22.5"):
        text = text.replace(f'tyre = "{t}"', 'tyre = "truck-315-80r22.5-brush"')
    p = tmp_path / f"{vehicle}-brush.toml"
    p.write_text(text)
    assert {a.tyre.model for a in load_vehicle(p).axles} == {"brush"}
    return p


@pytest.mark.parametrize("vehicle", ["rigid-4x4", "rigid-6x4"])
def test_brush_tyres_on_the_study_circle(tmp_path, vehicle):
    r = aw.simulate(_brush_truck(tmp_path, vehicle), "circle-200m", "plm", mu=0.4)
    assert r.stop_reason == "distance"
    df = r.to_pandas()
    assert np.isfinite(df.to_numpy()).all()
    assert abs(metrics.energy_balance(r)["closure_error"]) < 1e-3
    steady = df["distance_m"] > 100
    assert np.abs(df.loc[steady, "lateral_deviation_m"]).max() < 0.3
    # the same truck on PAC2002 tyres: same route, similar energy (the tyres agree at F_z0)
    ref = aw.simulate(vehicle, "circle-200m", "plm", mu=0.4)
    e_b, e_p = (metrics.energy_balance(x)["battery_j"] for x in (r, ref))
    assert e_b == pytest.approx(e_p, rel=0.02)  # measured: +0.33 % (4x4), +0.31 % (6x4)
