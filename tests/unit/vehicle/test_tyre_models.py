"""Tyre models behind one kernel contract (issue 13 item 2).

* the CONTRIBUTING.md recipe "Add a tyre model": the registry's models are exactly the model
  modules of ``vehicle/tyres/``, each fulfils the contract, and the kernel's integer dispatch
  is generated from the registry (a model without its branch fails here);
* PAC2002 through the dispatch is bit for bit the Magic Formula of ``vehicle/tyre.py``;
* the brush model against its closed forms (linear range, saturation at mu F_z, friction
  circle, dFx/dkappa against finite differences, peak slip), its preset against the PAC2002
  preset it was derived from;
* bad input: an unknown model, a model with the wrong parameter table.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from axlewise.errors import InputError
from axlewise.specs import load_tyre, load_vehicle
from axlewise.specs.loader import resolve_path
from axlewise.vehicle import tyres
from axlewise.vehicle.tyre import mf_forces, mf_peak_x, mf_slip_stiffness, pack_mf
from axlewise.vehicle.tyres import brush

ROOT = Path(__file__).resolve().parents[3]
PACKAGE = ROOT / "src" / "axlewise" / "vehicle" / "tyres"
NOT_MODELS = {"__init__", "__main__", "_dispatch"}
BRUSH = "truck-315-80r22.5-brush"
PAC = ["truck-315-80r22.5", "truck-385-65r22.5"]


# --------------------------------------------------------------------------- the recipe
def test_the_registry_is_the_model_modules():
    """Every module of vehicle/tyres/ (but the registry's own files) is registered, once."""
    modules = {p.stem for p in PACKAGE.glob("*.py")} - NOT_MODELS
    registered = [m.module.__name__.rsplit(".", 1)[1] for m in tyres.MODELS]
    assert sorted(registered) == sorted(modules)
    assert [m.id for m in tyres.MODELS] == list(range(len(tyres.MODELS)))
    assert tyres.model_names()[0] == "pac2002"  # the default of TyreSpec.model
    for m in tyres.MODELS:
        for attr in tyres.CONTRACT:
            assert hasattr(m.module, attr), (m.name, attr)
        assert 0 < m.module.WIDTH <= tyres.C_MODEL


def test_the_kernel_dispatch_is_generated_from_the_registry():
    """_dispatch.py is what the generator writes for MODELS (run `python -m axlewise.vehicle.tyres`
    after adding a model), and a registry with one more model gives another file."""
    assert tyres.DISPATCH_FILE.read_text() == tyres.generate_dispatch()
    text = tyres.generate_dispatch()
    for m in tyres.MODELS:
        for fn in tyres.KERNEL_FUNCTIONS:
            assert f"return _m{m.id}.{fn}(" in text
    extra = tyres.TyreModel("brush-copy", len(tyres.MODELS), brush)
    saved = tyres.MODELS
    try:
        tyres.MODELS = (*saved, extra)
        assert tyres.generate_dispatch() != text
        assert f"if model == {float(extra.id)!r}:" in tyres.generate_dispatch()
    finally:
        tyres.MODELS = saved


def _one_row(name: str) -> np.ndarray:
    return tyres.pack_tyre(load_tyre(name))[None, :]


@pytest.mark.parametrize("name", [*PAC, BRUSH])
def test_the_dispatch_reaches_each_model(name):
    """tyre_forces / tyre_peak_x give what the model's own functions give (a missing or
    misrouted branch returns zeros or the other model's forces)."""
    rows = _one_row(name)
    mod = tyres.get_model(load_tyre(name).model).module
    assert rows[0, tyres.C_MODEL] == tyres.get_model(load_tyre(name).model).id
    rng = np.random.default_rng(1)
    for _ in range(50):
        fz, kappa, alpha = rng.uniform(1e3, 6e4), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5)
        assert tyres.tyre_forces(rows, 0, fz, kappa, alpha, 0.9) == mod.forces(
            rows, 0, fz, kappa, alpha, 0.9
        )
        for side in (1.0, -1.0):
            assert tyres.tyre_peak_x(rows, 0, fz, 0.9, side) == mod.peak_x(rows, 0, fz, 0.9, side)
        assert tyres.tyre_slip_stiffness(rows, 0, fz) == mod.slip_stiffness_at(rows, 0, fz)
        assert tyres.tyre_slip_stiffness(rows, 0, fz) == pytest.approx(
            tyres.slip_stiffness(rows[0], fz), rel=1e-12
        )
    assert tyres.tyre_peak_x_asymmetric(rows, 0) == mod.peak_x_asymmetric(rows, 0)
    assert tyres.tyre_slip_stiffness(rows, 0, 0.0) == 0.0
    assert tyres.tyre_forces(rows, 0, 3e4, 0.05, 0.0, 1.0)[0] > 1e3


def test_contributing_states_the_recipe():
    text = (ROOT / "CONTRIBUTING.md").read_text()
    assert "### Add a tyre model — 1 module + 1 registration" in text
    assert "tests/unit/vehicle/test_tyre_models.py" in text
    assert "python -m axlewise.vehicle.tyres" in text


# --------------------------------------------------------------------------- PAC2002 unchanged
@pytest.mark.parametrize("name", PAC)
def test_pac2002_through_the_dispatch_is_bit_identical(name):
    spec = load_tyre(name)
    mf = pack_mf(spec)[None, :]
    rows = _one_row(name)
    np.testing.assert_array_equal(rows[0, : mf.shape[1]], mf[0])
    rng = np.random.default_rng(7)
    for _ in range(200):
        fz, kappa, alpha = rng.uniform(-1e3, 8e4), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)
        mu = rng.uniform(0.2, 1.3)
        assert tyres.tyre_forces(rows, 0, fz, kappa, alpha, mu) == mf_forces(
            mf, 0, fz, kappa, alpha, mu
        )
        assert tyres.tyre_peak_x(rows, 0, fz, mu, -1.0) == mf_peak_x(mf, 0, fz, mu, -1.0)
        assert tyres.tyre_slip_stiffness(rows, 0, fz) == mf_slip_stiffness(mf, 0, fz)
    assert not tyres.tyre_peak_x_asymmetric(rows, 0)  # PEX4 3e-6 (the kernel's old test)


def test_reference_cornering_stiffness_unchanged_for_pac2002():
    from axlewise.specs import SimSpec
    from axlewise.vehicle.reference import _static, axle_cornering_stiffness

    v = load_vehicle("rigid-6x4")
    _, fz = _static(v, SimSpec().gravity_mps2)
    for i, a in enumerate(v.axles):  # the closed form the reference model used before
        nt = 2 if a.dual_tyres else 1
        m = a.tyre.mf
        fz0 = m.fnomin_n * m.lfzo
        want = (
            2 * nt * abs(m.pky1 * fz0 * math.sin(2 * math.atan(fz[i] / (2 * nt) / (m.pky2 * fz0))))
        )
        assert axle_cornering_stiffness(v)[i] == pytest.approx(want * m.lky, rel=1e-12)


# --------------------------------------------------------------------------- brush model
def _brush(**kw):
    spec = load_tyre(BRUSH, kw) if kw else load_tyre(BRUSH)
    return spec, tyres.pack_tyre(spec)[None, :]


def test_brush_linear_range_and_stiffnesses():
    spec, rows = _brush()
    b = spec.params
    for f in (0.5, 1.0, 1.5):
        fz = f * b.fnomin_n
        ck = b.slip_stiffness_n * f**b.slip_stiffness_load_exponent
        ca = b.cornering_stiffness_n_per_rad * f**b.cornering_stiffness_load_exponent
        assert tyres.slip_stiffness(rows[0], fz) == pytest.approx(ck, rel=1e-12)
        assert tyres.cornering_stiffness(rows[0], fz) == pytest.approx(ca, rel=1e-12)
        fx, fy, dfx = brush.forces(rows, 0, fz, 1e-7, 0.0, 1.0)
        assert fx == pytest.approx(ck * 1e-7, rel=1e-5) and fy == 0.0
        assert dfx == pytest.approx(ck, rel=1e-5)
        fx, fy, _ = brush.forces(rows, 0, fz, 0.0, 1e-7, 1.0)
        assert fy == pytest.approx(ca * 1e-7, rel=1e-5) and fx == 0.0
        # pure slip in closed form: F = mu Fz (1 - (1 - l)^3), dF/dkappa = C (1 - l)^2,
        # l = C kappa / (3 mu Fz)
        mu = b.mu + b.mu_load_slope * (f - 1.0)
        for s in (1e-3, 0.02, 0.1):
            lam = ck * s / (3 * mu * fz)
            fx, _, dfx = brush.forces(rows, 0, fz, s, 0.0, 1.0)
            assert fx == pytest.approx(mu * fz * (1 - (1 - lam) ** 3), rel=1e-12)
            assert dfx == pytest.approx(ck * (1 - lam) ** 2, rel=1e-12)


def test_brush_saturates_at_mu_fz_at_the_full_sliding_slip():
    spec, rows = _brush()
    b = spec.params
    for f, mus in ((0.5, 1.0), (1.0, 0.4), (1.5, 1.3)):
        fz = f * b.fnomin_n
        mu = (b.mu + b.mu_load_slope * (f - 1.0)) * mus
        d, k = brush.peak_x(rows, 0, fz, mus, 1.0)
        assert d == pytest.approx(mu * fz, rel=1e-12)
        assert k == pytest.approx(3 * mu * fz / tyres.slip_stiffness(rows[0], fz), rel=1e-12)
        assert brush.peak_x(rows, 0, fz, mus, -1.0) == (d, k)
        assert brush.forces(rows, 0, fz, k, 0.0, mus)[0] == pytest.approx(d, rel=1e-12)
        assert brush.forces(rows, 0, fz, -k, 0.0, mus)[0] == pytest.approx(-d, rel=1e-12)
        for kk in (1.5 * k, 0.9, -1.0):  # full sliding: the whole contact slides
            assert abs(brush.forces(rows, 0, fz, kk, 0.0, mus)[0]) == pytest.approx(d, rel=1e-12)
        ks = np.linspace(0, k, 50)
        fx = [brush.forces(rows, 0, fz, x, 0.0, mus)[0] for x in ks]
        assert np.all(np.diff(fx) > 0)  # rises to the peak
    assert brush.forces(rows, 0, 0.0, 0.1, 0.1, 1.0) == (0.0, 0.0, 0.0)
    assert brush.peak_x(rows, 0, -1.0, 1.0, 1.0)[0] == 0.0


slip = st.floats(-1.0, 1.0, allow_nan=False)
angle = st.floats(-1.2, 1.2, allow_nan=False)
load = st.floats(2e3, 8e4)
muscale = st.floats(0.2, 1.4)


@settings(max_examples=300, deadline=None)
@given(kappa=slip, alpha=angle, fz=load, mus=muscale)
def test_brush_friction_circle_and_direction(kappa, alpha, fz, mus):
    """|F| = mu Fz (1 - (1 - lambda)^3) up to full sliding, mu Fz beyond; F along the
    normalised slip (C_kappa kappa, C_alpha tan alpha); slip powers never negative."""
    spec, rows = _brush()
    fx, fy, _ = brush.forces(rows, 0, fz, kappa, alpha, mus)
    b = spec.params
    dfz = (fz - b.fnomin_n) / b.fnomin_n
    mu = (b.mu + b.mu_load_slope * dfz) * mus
    mu = max(mu, 1e-6)
    ck = tyres.slip_stiffness(rows[0], fz)
    ca = tyres.cornering_stiffness(rows[0], fz)
    tx, ty = ck * kappa / (3 * mu * fz), ca * math.tan(alpha) / (3 * mu * fz)
    lam = math.hypot(tx, ty)
    mag = mu * fz * (1 - (1 - lam) ** 3 if lam < 1 else 1.0)
    assert math.hypot(fx, fy) == pytest.approx(mag, rel=1e-9, abs=1e-9)
    assert math.hypot(fx, fy) <= mu * fz * (1 + 1e-12)
    assert fx * ty == pytest.approx(fy * tx, rel=1e-9, abs=1e-6 * mu * fz)  # parallel to t
    assert fx * kappa >= 0.0 and fy * alpha >= 0.0


@settings(max_examples=300, deadline=None)
@given(kappa=slip, alpha=angle, fz=load, mus=muscale)
def test_brush_slope_is_the_derivative(kappa, alpha, fz, mus):
    """dFx/dkappa (what the wheel update uses) against a central difference."""
    _, rows = _brush()
    h = 1e-8  # (the curvature jumps at kappa = 0: a central difference is off by ~h C/(mu Fz))
    fp = brush.forces(rows, 0, fz, kappa + h, alpha, mus)[0]
    fm = brush.forces(rows, 0, fz, kappa - h, alpha, mus)[0]
    dfx = brush.forces(rows, 0, fz, kappa, alpha, mus)[2]
    fd = (fp - fm) / (2 * h)
    scale = tyres.slip_stiffness(rows[0], fz)
    assert dfx == pytest.approx(fd, abs=1e-6 * scale)


def test_brush_preset_matches_the_pac2002_preset_it_was_derived_from():
    """At F_z0 the brush preset has the PAC2002 preset's slip and cornering stiffness and
    longitudinal peak friction; its load exponents are the least-squares fit of the header."""
    from axlewise.vehicle.tyre import cornering_stiffness, slip_stiffness

    pac = load_tyre("truck-315-80r22.5")
    row = pack_mf(pac)
    spec, rows = _brush()
    b = spec.params
    fz0 = pac.mf.fnomin_n
    assert b.fnomin_n == fz0
    assert b.slip_stiffness_n == pytest.approx(slip_stiffness(row, fz0), rel=1e-5)
    assert b.cornering_stiffness_n_per_rad == pytest.approx(cornering_stiffness(row, fz0), rel=1e-5)
    assert b.mu == pac.mf.pdx1 * pac.mf.lmux and b.mu_load_slope == pac.mf.pdx2
    assert spec.mf_reference_mu == pac.mf_reference_mu
    d_pac = mf_peak_x(row[None, :], 0, fz0, 1.0, 1.0)[0]
    assert brush.peak_x(rows, 0, fz0, 1.0, 1.0)[0] == pytest.approx(d_pac, rel=1e-12)
    x = np.linspace(0.5, 1.5, 11)
    for fn, p in (
        (slip_stiffness, b.slip_stiffness_load_exponent),
        (cornering_stiffness, b.cornering_stiffness_load_exponent),
    ):
        c = np.array([fn(row, f * fz0) for f in x])
        fit = np.log(c / fn(row, fz0)) @ np.log(x) / (np.log(x) @ np.log(x))
        assert p == pytest.approx(fit, abs=5e-4)
    for field in ("rolling_radius_m", "inertia_kgm2", "load_max_n", "unloaded_radius_m"):
        assert getattr(spec, field) == getattr(pac, field)


# --------------------------------------------------------------------------- bad input
def test_unknown_model_is_one_input_error_naming_the_field_and_the_models():
    with pytest.raises(InputError) as e:
        load_tyre("truck-315-80r22.5", {"model": "fiala"})
    msg = str(e.value)
    assert "model" in msg and "pac2002" in msg and "brush" in msg and "fiala" in msg
    assert e.value.location == "model"


def test_a_model_with_the_wrong_table():
    with pytest.raises(InputError, match=r"needs its parameters in \[params\]"):
        load_tyre("truck-315-80r22.5", {"model": "brush"})  # has [mf], no [params]
    with pytest.raises(InputError, match="greater than 0") as e:
        load_tyre(BRUSH, {"params.mu": -0.1})
    assert e.value.location == "params.mu"
    assert load_tyre(BRUSH, {"params.mu": 0.5}).params.mu == 0.5
    with pytest.raises(InputError, match="did you mean 'mu'"):
        load_tyre(BRUSH, {"params.mux": 0.5})  # the --set path knows the model's table
    bad = resolve_path("tyres", BRUSH).read_text().replace("mu_load_slope", "mu_load_slop")
    with pytest.raises(InputError, match="unknown key 'mu_load_slop'") as e:
        load_tyre(_write(bad))
    assert e.value.location == "params.mu_load_slop"
    with pytest.raises(InputError, match=r"takes \[mf\], not \[params\]"):
        load_tyre(BRUSH, {"model": "pac2002"})
    with pytest.raises(InputError, match=r"needs its coefficients in \[mf\]"):
        load_tyre(BRUSH, {"model": "pac2002", "params": None})


def _write(text: str) -> Path:
    import tempfile

    p = Path(tempfile.mkdtemp()) / "tyre.toml"
    p.write_text(text)
    return p


def _vehicle_toml(tmp_path, tyre: str, name="v.toml") -> Path:
    text = resolve_path("vehicles", "rigid-4x4").read_text()
    for t in PAC:
        text = text.replace(f'tyre = "{t}"', f'tyre = "{tyre}"')
    p = tmp_path / name
    p.write_text(text)
    return p


def test_bad_model_in_a_vehicle_toml_and_the_cli(tmp_path, capsys):
    from axlewise.cli import main

    tyre = tmp_path / "t.toml"
    tyre.write_text(
        resolve_path("tyres", BRUSH).read_text().replace('model = "brush"', 'model = "dugoff"')
    )
    toml = _vehicle_toml(tmp_path, str(tyre))
    with pytest.raises(InputError, match="allowed: pac2002, brush"):
        load_vehicle(toml)
    assert main(["show", "vehicle", str(toml)]) == 2
    err = capsys.readouterr().err
    assert "model" in err and "dugoff" in err
    good = _vehicle_toml(tmp_path, BRUSH, "good.toml")
    v = load_vehicle(good)
    assert {a.tyre.model for a in v.axles} == {"brush"}
    v = load_vehicle(good, {"axles[1].tyre.params.mu": 0.5})
    assert (v.axles[0].tyre.params.mu, v.axles[1].tyre.params.mu) == (0.77751, 0.5)
    capsys.readouterr()
    assert main(["show", "vehicle", str(good)]) == 0
    assert "brush" in capsys.readouterr().out  # the row "tyre model"


def test_missing_tir_file_in_a_vehicle_toml_exits_2_in_the_cli(tmp_path, capsys):
    from axlewise.cli import main

    toml = _vehicle_toml(tmp_path, "tyres/missing.tir")
    assert main(["show", "vehicle", str(toml)]) == 2
    assert "tyre file not found" in capsys.readouterr().err


def test_a_brush_tyre_survives_a_dump_and_reload():
    spec, _ = _brush()
    again = type(spec).model_validate(spec.model_dump())
    assert again == spec and isinstance(again.params, brush.BrushParams)
    assert type(spec).model_validate_json(spec.model_dump_json()) == spec
