"""The Pareto analysis of a strategy-parameter sweep (experiments/pareto.py) and the built-in `pareto`."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from axlewise.experiments import pareto


def _rows():
    # plm-margin over u_max on one truck/road/mu, with plm and efu as references
    u = [1.0, 0.6, 0.4, 0.2]
    e = [1.00, 1.01, 1.03, 1.10]
    p = [0.40, 0.46, 0.47, 0.471]
    rows = [
        {
            "vehicle": "t",
            "route": "r",
            "mu": 0.4,
            "strategy": "plm-margin",
            "strategy.u_max": a,
            "normalised_energy": b,
            "index_study_p20": c,
        }
        for a, b, c in zip(u, e, p, strict=True)
    ]
    rows.append(
        {
            "vehicle": "t",
            "route": "r",
            "mu": 0.4,
            "strategy": "plm",
            "strategy.u_max": np.nan,
            "normalised_energy": 1.00,
            "index_study_p20": 0.40,
        }
    )
    rows.append(
        {
            "vehicle": "t",
            "route": "r",
            "mu": 0.4,
            "strategy": "efu",
            "strategy.u_max": np.nan,
            "normalised_energy": 1.05,
            "index_study_p20": 0.45,
        }
    )
    return pd.DataFrame(rows)


def test_sweep_is_found_and_ordered_safest_last():
    rows = _rows().sample(frac=1.0, random_state=3)  # order must not matter
    assert pareto.sweep_column(rows) == ("plm-margin", "strategy.u_max")
    (f,) = pareto.fronts(rows)
    assert list(f["values"]) == [1.0, 0.6, 0.4, 0.2]  # u_max: smaller is safer
    assert set(f["references"]) == {"plm", "efu"}


def _family_rows():
    # a second family beside plm-margin: plm-weighted over w (larger is safer)
    rows = _rows()
    extra = [
        {
            "vehicle": "t",
            "route": "r",
            "mu": 0.4,
            "strategy": "plm-weighted",
            "strategy.u_max": np.nan,
            "strategy.w": w,
            "normalised_energy": e,
            "index_study_p20": p,
        }
        for w, e, p in [(20.0, 1.04, 0.45), (0.0, 1.00, 0.40), (5.0, 1.02, 0.44)]
    ]
    return pd.concat([rows, pd.DataFrame(extra)], ignore_index=True)


def test_several_families_each_get_a_front():
    rows = _family_rows()
    assert pareto.sweep_columns(rows) == [
        ("plm-margin", "strategy.u_max"),
        ("plm-weighted", "strategy.w"),
    ]
    assert pareto.sweep_column(rows) == ("plm-margin", "strategy.u_max")
    fm, fw = pareto.fronts(rows)
    assert (fm["strategy"], fw["strategy"]) == ("plm-margin", "plm-weighted")
    assert list(fw["values"]) == [0.0, 5.0, 20.0]  # w: larger is safer
    assert list(fw["energy"]) == [1.00, 1.02, 1.04]
    # the references are the strategies that are not swept, for every family
    assert set(fm["references"]) == set(fw["references"]) == {"plm", "efu"}
    t = pareto.cost_table(rows)
    assert list(t["strategy"]) == ["plm-margin"] * 3 + ["plm-weighted"] * 2
    assert t["cost_per_0.01"].iloc[3] == pytest.approx(0.01 * 0.02 / 0.04)
    # efu (1.05, 0.45) is also dominated by w = 20 (1.04, 0.45): listed once per family
    dom = pareto.dominated_references(rows)
    assert [(d["reference"], d["by"].split()[0]) for d in dom] == [
        ("efu", "plm-margin"),
        ("efu", "plm-weighted"),
    ]


def test_several_families_draw(tmp_path):
    from axlewise.plots import matrix as mp
    from axlewise.plots.results import save

    path = save(mp.pareto_panels(_family_rows(), "t"), tmp_path / "pareto_f.png")
    assert path.stat().st_size > 1000


def test_builtin_pareto_family_experiment():
    from axlewise.experiments.definition import load_experiment

    e = load_experiment("pareto-family")
    assert len(e) == 124
    assert {r.strategy for r in e.runs} == {
        "plm-margin",
        "ilplm-margin",
        "plm-weighted",
        "efu",
        "plm",
        "ilplm",
        "ilplm-exact",
    }
    for s, field in (("plm-margin", "u_max"), ("ilplm-margin", "u_max"), ("plm-weighted", "w")):
        vals = {r.overrides[f"strategy.{field}"] for r in e.runs if r.strategy == s}
        assert len(vals) >= 8, s
    assert {r.route for r in e.runs} == {"r180", "mountain"}
    assert len({r.key for r in e.runs}) == 124


def test_knee_is_the_farthest_point_from_the_chord():
    # scaled axes: (0, 0), (0.1, 0.9), (0.3, 0.95), (1, 1): the second point is farthest
    assert pareto.knee_index([0.0, 0.1, 0.3, 1.0], [0.0, 0.9, 0.95, 1.0]) == 1
    assert pareto.knee_index([0.0, 1.0], [0.0, 1.0]) == -1
    # a straight front: every distance 0, the first point
    assert pareto.knee_index([0, 1, 2], [0, 1, 2]) == 0


def test_cost_table_is_the_slope_per_hundredth():
    t = pareto.cost_table(_rows())
    assert len(t) == 3
    assert t["cost_per_0.01"].iloc[0] == pytest.approx(0.01 * 0.01 / 0.06)
    assert t["cost_per_0.01_pct_of_plm"].iloc[0] == pytest.approx(100 * 0.01 * 0.01 / 0.06 / 1.00)
    # a step that does not raise the index has no cost per hundredth
    rows = _rows()
    rows.loc[3, "index_study_p20"] = 0.46
    assert np.isnan(pareto.cost_table(rows)["cost_per_0.01"].iloc[2])


def test_dominated_references():
    dom = pareto.dominated_references(_rows())
    # efu (1.05, 0.45) is dominated by u_max 0.6 (1.01, 0.46) and 0.4 (1.03, 0.47); plm by none
    # (u_max = 1 equals it)
    assert [d["reference"] for d in dom] == ["efu"]
    assert dom[0]["best"] == "u_max=0.4"
    assert "0.6" in dom[0]["by"] and "0.4" in dom[0]["by"]


def test_builtin_pareto_experiment():
    from axlewise.experiments.definition import load_experiment

    e = load_experiment("pareto")
    assert len(e) == 336
    sweep = [r for r in e.runs if r.strategy == "plm-margin"]
    assert len({r.overrides["strategy.u_max"] for r in sweep}) >= 8
    weighted = [r for r in e.runs if r.strategy == "plm-weighted"]
    assert len({r.overrides["strategy.w"] for r in weighted}) >= 8
    assert {r.route for r in e.runs} == {"e20", "r1758", "r180", "mountain"}
    assert {r.strategy for r in e.runs} == {
        "plm-margin",
        "plm-weighted",
        "efu",
        "plm",
        "ilplm",
        "ilplm-exact",
    }
    assert len({r.key for r in e.runs}) == 336


def test_pareto_figure_draws(tmp_path):
    from axlewise.plots import matrix as mp
    from axlewise.plots.results import save

    path = save(mp.pareto_panels(_rows(), "t"), tmp_path / "pareto_t.png")
    assert path.stat().st_size > 1000


def test_a_bad_strategy_parameter_in_an_experiment_names_its_line(tmp_path):
    from axlewise.errors import InputError
    from axlewise.experiments.definition import load_experiment

    f = tmp_path / "bad.toml"
    f.write_text(
        '[axes]\nvehicle = "rigid-4x4"\nroute = "r180"\nstrategy = "plm-margin"\n'
        '"strategy.u_max" = [0.5, 1.5]\n',
        encoding="utf-8",
    )
    with pytest.raises(InputError) as ei:
        load_experiment(f)
    assert ei.value.line == 5
    assert "strategy.u_max" in str(ei.value)


def test_a_strategy_parameter_axis_changes_the_run_keys(tmp_path):
    from axlewise.experiments.definition import load_experiment

    f = tmp_path / "sweep.toml"
    f.write_text(
        '[axes]\nvehicle = "rigid-4x4"\nroute = "r180"\nstrategy = "plm-margin"\n'
        '"strategy.u_max" = [0.5, 0.4]\n',
        encoding="utf-8",
    )
    e = load_experiment(f)
    assert len({r.key for r in e.runs}) == 2
    assert [r.axes["strategy.u_max"] for r in e.runs] == [0.5, 0.4]
