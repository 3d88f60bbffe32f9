"""`axlewise allocate`: explains an allocation; bad options exit 2 with one line."""

from __future__ import annotations

import pytest
from alloc_helpers import install_fake_powertrain

from axlewise.cli import main


@pytest.fixture
def powertrain(monkeypatch):
    try:
        from axlewise.powertrain import DriveUnit  # noqa: F401
    except ImportError:
        install_fake_powertrain(monkeypatch)


def test_allocate_all_strategies(powertrain, capsys):
    code = main(
        [
            "allocate",
            "--vehicle",
            "rigid-4x4",
            "--speed-kmh",
            "70",
            "--force-kn",
            "12",
            "--mu",
            "0.5",
            "--lat-acc",
            "2.0",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    for s in ("efu", "plm", "ilplm", "ilplm-exact", "ilplm-study"):  # `all` includes ilplm-study
        assert f"{s}: optimal" in out
    assert "machine switched off" in out  # ilplm idles the IM at 12 kN
    assert "loss" in out and "brakes" in out


def test_allocate_braking_6x4_one_strategy(powertrain, capsys):
    code = main(
        [
            "allocate",
            "--vehicle",
            "rigid-6x4",
            "--force-kn",
            "-150",
            "--mu",
            "0.3",
            "--strategy",
            "plm",
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "plm:" in out and "efu:" not in out
    assert "friction limit -h" in out


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--mu", "0"], "option --mu"),
        (["--speed-kmh", "-5"], "option --speed-kmh"),
        (["--force-kn", "nan"], "option --force-kn"),
        (["--strategy", "greedy"], "option --strategy"),
        (["--vehicle", "rigid-9x9"], "unknown vehicle"),
        (["--set", "mass_kg=-3"], "mass_kg"),
    ],
)
def test_allocate_bad_options(powertrain, capsys, args, words):
    code = main(["allocate", *args])
    err = capsys.readouterr().err
    assert code == 2
    assert words in err
    assert "Traceback" not in err


def test_allocate_with_the_creep_aware_loss(powertrain, capsys):
    import json

    import numpy as np

    from axlewise.control.allocation import allocate, build_problem, static_axle_loads
    from axlewise.specs import load_vehicle
    from axlewise.specs.params import apply_parameter_set

    args = ["allocate", "--vehicle", "rigid-6x4", "--speed-kmh", "40", "--force-kn", "24"]
    args += ["--mu", "0.4", "-s", "plm", "--set", "sim.allocation_creep=true"]
    assert main(args) == 0
    assert "+ tyre creep" in capsys.readouterr().out
    assert main([*args, "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["strategies"]["plm"]
    v = apply_parameter_set(load_vehicle("rigid-6x4"), "calibrated")
    fz = static_axle_loads(v, accel_mps2=24e3 / v.mass_kg)
    p = build_problem(
        v, axle_speed_mps=40 / 3.6, axle_fz_n=fz, mu=0.4, force_request_n=24e3, creep=True
    )
    r = allocate(p, "plm")
    assert got["creep_loss_kw"] == pytest.approx(r.creep_loss_w / 1e3, rel=1e-9)
    assert np.allclose([a["machine_kn"] for a in got["axles"]], r.em_force_n / 1e3, rtol=1e-9)
    assert main([*args[:-1], "sim.allocation_creep=maybe"]) == 2
    assert "allocation_creep" in capsys.readouterr().err
