"""Every user error gives one clear message naming the file, line/field, value and what is
allowed; the CLI exits with code 2 and prints no traceback."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import axlewise as aw
from axlewise.cli import main
from axlewise.errors import InputError
from axlewise.specs.loader import data_dir

BASE_4X4 = (data_dir("vehicles") / "rigid-4x4.toml").read_text()


def _vehicle_file(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "truck.toml"
    p.write_text(text)
    return p


def _expect(fn, *patterns: str) -> InputError:
    with pytest.raises(InputError) as ei:
        fn()
    msg = str(ei.value)
    for pat in patterns:
        assert re.search(pat, msg), f"{pat!r} not in {msg!r}"
    return ei.value


# ---------------------------------------------------------------- vehicle files
def test_missing_file():
    _expect(lambda: aw.load_vehicle("no/such/truck.toml"), r"no/such/truck\.toml", "not found")


def test_unknown_preset_lists_valid_names():
    _expect(
        lambda: aw.load_vehicle("rigid-4x5"),
        "unknown vehicle 'rigid-4x5'",
        "rigid-4x4",
        "rigid-6x4",
    )


def test_malformed_toml_names_line(tmp_path):
    text = BASE_4X4.replace("mass_kg = 17559", "mass_kg = = 17559")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "mass_kg = =" in s)
    e = _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)), "malformed TOML", r"truck\.toml"
    )
    assert e.line == line


def test_misspelt_key_suggests(tmp_path):
    text = BASE_4X4.replace("cog_height_m = 1.60", "cog_heigth_m = 1.60")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "cog_heigth_m" in s)
    e = _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        "unknown key 'cog_heigth_m'",
        "did you mean 'cog_height_m'",
    )
    assert e.line == line


def test_missing_field(tmp_path):
    text = BASE_4X4.replace("frontal_area_m2 = 9.0", "")
    _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        "missing required key 'frontal_area_m2'",
    )


def test_wrong_type_names_field_and_line(tmp_path):
    text = BASE_4X4.replace("gear_ratio = 23", 'gear_ratio = "twenty-three"')
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "twenty-three" in s)
    e = _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        r"axles\[1\]\.drive\.gear_ratio",
        "twenty-three",
    )
    assert e.line == line


def test_negative_mass(tmp_path):
    text = BASE_4X4.replace("mass_kg = 17559", "mass_kg = -17559")
    _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        "'mass_kg'",
        "greater than 0",
        "-17559",
    )


def test_gear_ratio_not_positive():
    _expect(
        lambda: aw.load_vehicle("rigid-4x4", ["axles[0].gear_ratio=0"]),
        r"axles\[0\]\.drive\.gear_ratio",
        "greater than 0",
    )


def test_axle_loads_not_matching_mass(tmp_path):
    text = BASE_4X4.replace("static_load_kg = 7300", "static_load_kg = 6300")
    _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        "sum to 16559 kg but mass_kg is 17559 kg",
    )


def test_axle_positions_not_increasing():
    _expect(
        lambda: aw.load_vehicle("rigid-6x4", ["axles[2].x_m=3.0"]),
        "must increase from front to rear",
        r"axles\[2\]\.x_m",
    )


def test_no_driven_axle(tmp_path):
    text = BASE_4X4
    for block in ('[axles.drive]\nmachine = "pmsm-300kw"', '[axles.drive]\nmachine = "im-300kw"'):
        assert block in text
    text = re.sub(r"\[axles\.drive\][^\[]*", "", text)
    _expect(
        lambda: aw.load_vehicle(_vehicle_file(tmp_path, text)),
        "at least one axle must have a drive unit",
    )


def test_unknown_machine_reference():
    _expect(
        lambda: aw.load_vehicle("rigid-4x4", ["axles[0].drive.machine=pmsm-900kw"]),
        r"axles\[0\]\.drive\.machine",
        "unknown machine 'pmsm-900kw'",
        "pmsm-300kw",
    )


def test_override_unknown_path():
    _expect(
        lambda: aw.load_vehicle("rigid-4x4", ["axles[0].gear_ration=20"]),
        "unknown override path",
        "gear_ration",
    )


def test_override_index_out_of_range():
    _expect(
        lambda: aw.load_vehicle("rigid-4x4", ["axles[2].gear_ratio=20"]),
        "index 2 is out of range",
        r"0\.\.1",
    )


def test_override_malformed():
    _expect(lambda: aw.load_vehicle("rigid-4x4", ["mass_kg"]), "path=value")


def test_tyre_mu_reference_out_of_range(tmp_path):
    src = (data_dir("tyres") / "truck-315-80r22.5.toml").read_text()
    p = tmp_path / "tyre.toml"
    p.write_text(src.replace("mf_reference_mu = 0.78", "mf_reference_mu = 1.8"))
    _expect(lambda: aw.load_tyre(p), "mf_reference_mu", "less than or equal to 1.5", "1.8")


def test_machine_max_speed_not_above_base(tmp_path):
    src = (data_dir("machines") / "pmsm-300kw.toml").read_text()
    p = tmp_path / "m.toml"
    p.write_text(src.replace("field_weakening_ratio = 2.5", "field_weakening_ratio = 1.0"))
    _expect(lambda: aw.load_machine(p), "field_weakening_ratio", "greater than 1")


def test_sim_mu_out_of_range():
    _expect(lambda: aw.specs.load_sim(["mu=1.7"]), "'mu'", "less than or equal to 1.5", "1.7")
    _expect(lambda: aw.specs.load_sim(["mu=0"]), "'mu'", "greater than 0")


def test_plant_step_not_dividing_the_controller_period():
    _expect(
        lambda: aw.specs.load_sim(["plant_dt_s=0.004"]),
        "'sim'|plant",
        "whole number of plant steps",
        "0.004",
        "2.5",
    )


def test_run_checks_sim_overrides_before_anything_runs(tmp_path, capsys, monkeypatch):
    import axlewise.sim as sim

    # nothing may compile or simulate before the bad value is reported
    monkeypatch.setattr(
        sim, "compile_kernel", lambda *a, **k: pytest.fail("compiled before validating")
    )
    monkeypatch.setattr(sim, "simulate", lambda *a, **k: pytest.fail("simulated before validating"))
    code = main(["run", "--set", "sim.plant_dt_s=0.004", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "whole number of plant steps" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- route files
def _csv(tmp_path, text):
    p = tmp_path / "road.csv"
    p.write_text(text)
    return p


def test_route_csv_non_increasing_distance(tmp_path):
    p = _csv(tmp_path, "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,80\n10,0,0,80\n10,0,0,80\n")
    e = _expect(lambda: aw.load_route(p), r"road\.csv:4", "s_m must increase strictly")
    assert e.line == 4


def test_route_csv_nan(tmp_path):
    p = _csv(tmp_path, "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,80\n10,,0,80\n20,0,0,80\n")
    _expect(lambda: aw.load_route(p), r"road\.csv:3", "curvature_1pm", "not a finite number")


def test_route_csv_missing_columns(tmp_path):
    p = _csv(tmp_path, "s_m,grade,speed_limit_kmh\n0,0,80\n10,0,80\n")
    _expect(lambda: aw.load_route(p), "missing column", "curvature_1pm or x_m\\+y_m")


def test_route_csv_grade_in_percent(tmp_path):
    p = _csv(tmp_path, "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,80\n10,0,4.0,80\n")
    _expect(lambda: aw.load_route(p), r"road\.csv:3", "rise/run")


def test_gpx_without_elevation(tmp_path):
    pts = "".join(f'<trkpt lat="57.7{i:02d}" lon="12.0{i:02d}"></trkpt>' for i in range(5))
    p = tmp_path / "t.gpx"
    p.write_text(
        f'<?xml version="1.0"?><gpx version="1.1" creator="t"><trk><trkseg>{pts}</trkseg></trk></gpx>'
    )
    _expect(lambda: aw.load_route(p), r"t\.gpx", "no elevation", "point 0")


def test_vdri_bad_number(tmp_path):
    p = tmp_path / "c.vdri"
    p.write_text("<s>,<v>,<grad>,<stop>\n0,0,0,2\n10,6o,0,0\n")
    e = _expect(lambda: aw.load_route(p), r"c\.vdri:3", "not a number")
    assert e.line == 3


def test_route_toml_bad_value(tmp_path):
    src = (data_dir("routes") / "r180.toml").read_text()
    p = tmp_path / "r.toml"
    p.write_text(src.replace("radius_min_m = 200", "radius_min_m = 2000"))
    _expect(lambda: aw.load_route(p), "radius_min_m", "must not exceed radius_max_m")


def test_unknown_route_lists_valid():
    _expect(lambda: aw.load_route("e21"), "unknown route 'e21'", "e20", "r1758")


# ---------------------------------------------------------------- CLI
@pytest.mark.parametrize(
    "argv, pattern",
    [
        (["show", "vehicle", "rigid-9x4"], "unknown vehicle"),
        (["show", "vehicle", "rigid-4x4", "--set", "mass_kg=-1"], "mass_kg"),
        (["show", "route", "nowhere.csv"], "not found"),
    ],
)
def test_cli_exit_2_without_traceback(argv, pattern, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert re.search(pattern, err)
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) <= 3  # one message (rich may wrap it)


def test_cli_usage_error_exit_2(capsys):
    assert main(["show", "vehicle", "rigid-4x4", "--bogus"]) == 2
    assert "Traceback" not in capsys.readouterr().err
