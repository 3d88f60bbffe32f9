"""Summary tables, figures and the HTML report of an experiment's output folder.

Everything here reads the folder only (``experiment.json`` and ``runs/``), so it works on a
finished or a partial sweep, and ``axlewise report DIR`` can rebuild it at any time.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import InputError
from ..io import atomic_path
from .execute import read_row, run_paths

INPUT_COLUMNS = ("key", "index", "block", "repetition", "vehicle", "route", "strategy", "mu")
TIMING_COLUMNS = ("wall_time_s", "real_time_factor", "compile_time_s", "run_time_s")


def read_experiment(out_dir: str | Path) -> dict[str, Any]:
    """The ``experiment.json`` of an output folder."""
    p = Path(out_dir) / "experiment.json"
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(
            "not an output folder of 'axlewise run' or 'axlewise matrix' (no experiment.json)",
            source=str(out_dir),
        ) from None
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"cannot read experiment.json: {exc}", source=str(p)) from None


def collect_summary(out_dir: str | Path) -> tuple[pd.DataFrame, int]:
    """One row per recorded run in the experiment's order, and the number of runs not recorded.

    Columns: the inputs (``key``, ``index``, ``block``, ``repetition``, ``vehicle``, ``route``,
    ``strategy``, ``mu``, one column per override axis), ``stop_reason``, ``time_s``,
    ``distance_m``, ``energy_<category>_kwh``, ``normalised_energy``, the indices' TWA and
    P5/P20/P50, ``lateral_deviation_max_m``, ``switch_count``, ``closure_error``, the timings
    [s] and ``error``.
    """
    exp = read_experiment(out_dir)
    rows, missing = [], 0
    for r in exp["runs"]:
        row = read_row(out_dir, r["key"])
        if row is None:
            missing += 1
            continue
        rows.append(row)
    cols: list[str] = []
    for row in rows:
        for c in row:
            if c not in cols:
                cols.append(c)
    tail = [c for c in (*TIMING_COLUMNS, "error") if c in cols]
    cols = [c for c in cols if c not in tail] + tail
    df = pd.DataFrame(rows, columns=cols)
    if "error" in df.columns:
        df["error"] = df["error"].fillna("").astype(str)
    return df, missing


def _arrow_safe(df: pd.DataFrame) -> pd.DataFrame:
    out = df.copy()
    for c in out.columns:
        if out[c].dtype == object:
            kinds = {type(v) for v in out[c] if not (isinstance(v, float) and math.isnan(v))}
            if len(kinds) > 1 or any(k in (list, dict) for k in kinds):
                out[c] = out[c].map(lambda v: v if isinstance(v, str) else json.dumps(v))
    return out


def write_summary(out_dir: str | Path, df: pd.DataFrame) -> list[Path]:
    """``summary.parquet`` and ``summary.csv``, atomically."""
    out = Path(out_dir)
    pq, csv = out / "summary.parquet", out / "summary.csv"
    with atomic_path(pq) as tmp:
        _arrow_safe(df).to_parquet(tmp, index=False)
    with atomic_path(csv) as tmp:
        df.to_csv(tmp, index=False)
    return [pq, csv]


def remove_stale_figures(fig_dir: Path, keep: list[Path]) -> None:
    """Remove the PNG files of an earlier report that the new one did not draw (a folder's
    figures are always those of its current report)."""
    names = {Path(p).name for p in keep}
    for p in Path(fig_dir).glob("*.png"):
        if p.name not in names:
            p.unlink(missing_ok=True)


def _slug(text: str) -> str:
    """A file-name part: lower case, only ``[a-z0-9_-]`` (no dots or brackets)."""
    from ..plots.results import slug

    return slug(text)


def _cases(df: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """Split by block and by the values of the override axes (figures compare within a case)."""
    extra = _override_axes(df)
    # a strategy parameter is compared within a case (the Pareto sweep), not split into cases
    extra = [c for c in extra if c in df.columns and not c.startswith("strategy.")]
    keys = ["block", *extra]
    out = []
    for vals, sub in df.groupby(keys, sort=False, dropna=False):
        vals = vals if isinstance(vals, tuple) else (vals,)
        label = ", ".join(
            [str(vals[0])] + [f"{k}={v}" for k, v in zip(extra, vals[1:], strict=True)]
        )
        out.append((label, sub))
    return out


def _override_axes(df: pd.DataFrame) -> list[str]:
    """The override columns of a summary: dotted or indexed ones (``sim.params``,
    ``axles[1].tyre``) and the top-level vehicle fields (``mass_kg``)."""
    top = _top_level_overrides(df)
    return [c for c in df.columns if c not in INPUT_COLUMNS and ("." in c or "[" in c or c in top)]


#: how many distinct values a numeric override axis needs for its own sweep figure
SWEEP_MIN_VALUES = 3


def sweep_axes(df: pd.DataFrame) -> list[str]:
    """The override axes of a summary that get a figure across their values: numeric, with at
    least :data:`SWEEP_MIN_VALUES` distinct values within a block."""
    from ..plots.matrix import numeric_axis

    known = set(INPUT_COLUMNS) | {"stop_reason", "error"}
    from ..metrics.registry import report_metrics

    metric_cols = {m.key for m in report_metrics(list(df.columns))}
    out = []
    for c in df.columns:
        if c in known or c in metric_cols or c in TIMING_COLUMNS:
            continue
        vals = df[c].dropna()
        if not ("." in c or "[" in c or c in _top_level_overrides(df)) or not numeric_axis(vals):
            continue
        blocks = (
            df.groupby("block", sort=False)[c].nunique()
            if "block" in df.columns
            else pd.Series([vals.nunique()])
        )
        if int(blocks.max()) >= SWEEP_MIN_VALUES:
            out.append(c)
    return out


def _top_level_overrides(df: pd.DataFrame) -> set[str]:
    """Override columns without a dot (top-level vehicle fields such as ``mass_kg``): the
    columns between the inputs and ``stop_reason`` of a summary."""
    cols = list(df.columns)
    if "stop_reason" not in cols:
        return set()
    head = cols[: cols.index("stop_reason")]
    return {c for c in head if c not in INPUT_COLUMNS}


def _sweep_figures(ok: pd.DataFrame, fig_dir: Path, which: str) -> list[tuple[str, Path]]:
    """A figure across each swept numeric override axis (:func:`sweep_axes`), per block and per
    value of the other override axes: normalised energy, P20 index and battery energy vs the
    axis, a line per strategy, a column per truck, road and mu."""
    from ..plots import matrix as mp
    from ..plots.results import save

    figs: list[tuple[str, Path]] = []
    for axis in sweep_axes(ok):
        others = [c for c in _override_axes(ok) if c != axis]
        keys = ["block", *others] if "block" in ok.columns else others
        groups = ok.groupby(keys, sort=False, dropna=False) if keys else [((), ok)]
        for vals, sub in groups:
            vals = vals if isinstance(vals, tuple) else (vals,)
            if pd.to_numeric(sub[axis]).nunique() < SWEEP_MIN_VALUES:
                continue
            label = (
                ", ".join(
                    [str(vals[0])] + [f"{k}={v}" for k, v in zip(others, vals[1:], strict=True)]
                )
                if keys
                else ""
            )
            name = "_".join(p for p in ("sweep", _slug(axis), _slug(label)) if p)
            cap = (
                f"Energy and lateral margin vs {mp.axis_label(axis)}"
                + (f" ({label})" if label else "")
                + ": normalised energy, P20 lateral index and battery energy, a line per strategy (not in the study)"
            )
            fig = mp.sweep_panels(
                sub, axis, which, title=f"sweep of {axis}" + (f" ({label})" if label else "")
            )
            figs.append((cap, save(fig, fig_dir / f"{name}.png")))
    return figs


def write_figures(
    out_dir: str | Path, df: pd.DataFrame, which: str = "study", focus_mu: float | None = None
) -> list[tuple[str, Path]]:
    """The matrix figures of a summary; returns ``(caption, png)`` pairs.

    Per case (block and override values): the trade-off per truck (a panel per mu), the mu
    sweep per truck (when several mu), and per road the percentile curves (from the run
    tables) and the energy bars at ``focus_mu`` (default: the case's lowest mu, as the study
    presents mu = 0.4). For trucks with more than two axles, where the study's index (eq 5.26)
    does not separate the strategies, also the trade-off and the percentile curves per index
    variant (study, normalised tandem, weakest axle); for two axles the variants coincide.
    """
    from ..metrics import INDEX_VARIANTS
    from ..plots import matrix as mp
    from ..plots.results import save
    from ..results import SimulationResult

    variants_note = (
        "the study's Index 4 (eq 5.26, as written) beside the normalised-tandem (a load group's mean axle index) "
        "and the weakest-axle variants (not in the study)"
    )

    out = Path(out_dir)
    fig_dir = out / "figures"
    figs: list[tuple[str, Path]] = []
    ok = mp.usable(df)
    if "repetition" in ok.columns:
        ok = ok[ok["repetition"] == 0]
    figs += _pareto_figures(ok, fig_dir)
    for label, case in _cases(ok):
        tag = _slug(label)
        for v in dict.fromkeys(case["vehicle"]):
            sub = case[case["vehicle"] == v]
            cap = f"Energy vs safety trade-off, {v} ({label}): P20 of the lateral index vs normalised energy (study Fig 6.1/6.2)"
            figs.append(
                (
                    cap,
                    save(
                        mp.tradeoff_panels(sub, v, which, title=f"trade-off, {v} ({label})"),
                        fig_dir / f"tradeoff_{tag}_{_slug(v)}.png",
                    ),
                )
            )
            variants = [w for w in INDEX_VARIANTS if f"index_{w}_p20" in sub.columns]
            if _multi_axle(sub) and len(variants) > 1:
                cap = (
                    f"Energy vs safety trade-off per index variant, {v} ({label}): {variants_note}"
                )
                figs.append(
                    (
                        cap,
                        save(
                            mp.tradeoff_variant_panels(
                                sub,
                                v,
                                variants,
                                title=f"trade-off per index variant, {v} ({label})",
                            ),
                            fig_dir / f"tradeoff_variants_{tag}_{_slug(v)}.png",
                        ),
                    )
                )
            if sub["mu"].nunique() > 1:
                cap = f"Normalised energy and P20 lateral index vs mu per strategy, {v} ({label}) (not in the study)"
                figs.append(
                    (
                        cap,
                        save(
                            mp.mu_sweep(sub, v, which, title=f"mu sweep, {v} ({label})"),
                            fig_dir / f"mu_sweep_{tag}_{_slug(v)}.png",
                        ),
                    )
                )
        mu = (
            focus_mu
            if focus_mu is not None and (case["mu"] == focus_mu).any()
            else float(case["mu"].min())
        )
        at = case[case["mu"] == mu]
        for rte in dict.fromkeys(at["route"]):
            sub = at[at["route"] == rte]
            results = {}
            for _, row in sub.iterrows():
                p = run_paths(out, row["key"])[0]
                if p.is_file():
                    results[(row["vehicle"], row["strategy"])] = SimulationResult.from_parquet(p)
            if results:
                cap = f"Percent of samples vs lateral index, {rte}, mu = {mu:g} ({label}) (study Fig 5.18/5.21, A.1-A.6)"
                figs.append(
                    (
                        cap,
                        save(
                            mp.percentile_panels(
                                results,
                                which,
                                title=f"percent of samples vs index, {rte}, mu = {mu:g}",
                            ),
                            fig_dir / f"percentile_{tag}_{_slug(rte)}.png",
                        ),
                    )
                )
                multi = {k: r for k, r in results.items() if r.n_axles > 2}
                if multi:
                    cap = f"Percent of samples vs lateral index per index variant, {rte}, mu = {mu:g} ({label}): {variants_note}"
                    fig = mp.percentile_variant_panels(
                        multi, title=f"percent of samples vs index per variant, {rte}, mu = {mu:g}"
                    )
                    figs.append(
                        (cap, save(fig, fig_dir / f"percentile_variants_{tag}_{_slug(rte)}.png"))
                    )
                del results, multi
            cap = f"Energy per loss category, {rte}, mu = {mu:g} ({label}) (study Fig 5.22/5.23, A.7-A.10)"
            figs.append(
                (
                    cap,
                    save(
                        mp.energy_panels(
                            sub, title=f"energy per loss category, {rte}, mu = {mu:g}"
                        ),
                        fig_dir / f"energy_{tag}_{_slug(rte)}.png",
                    ),
                )
            )
    if (
        "sim.params" in ok.columns
        and ok["sim.params"].nunique() > 1
        and (ok["strategy"] == "efu").any()
    ):
        cap = (
            "Battery energy saved vs EFU per parameter set (study vs calibrated component data, machines' idle loss "
            "x0.5 / x1 / x1.5): how much of each strategy's saving the component data decide (not in the study)"
        )
        figs.append((cap, save(mp.savings_panels(ok), fig_dir / "savings_by_params.png")))
    figs += _sweep_figures(ok, fig_dir, which)
    return figs


PARETO_INDICES = (
    ("index_study_p20", "the study's index (Fig 6.1/6.2 axes)"),
    ("index_min_axle_p20", "the weakest axle's index"),
)


def _pareto_figures(rows: pd.DataFrame, fig_dir: Path) -> list[tuple[str, Path]]:
    """Energy-safety fronts of a strategy-parameter sweep, per truck and index (none without a sweep)."""
    from ..plots import matrix as mp
    from ..plots.results import save
    from .pareto import sweep_columns

    found = sweep_columns(rows)
    if not found:
        return []
    sweeps = ", ".join(f"{s} over {c}" for s, c in found)
    figs = []
    for v in dict.fromkeys(rows["vehicle"]):
        sub = rows[rows["vehicle"] == v]
        for index_col, what in PARETO_INDICES:
            if index_col not in sub.columns:
                continue
            cap = (
                f"Energy-safety front, {v}: P20 of {what} vs normalised energy (eq 6.1); the sweep of {sweeps} "
                "joined in safety order (one line per family), knees circled, the reference strategies marked"
            )
            fig = mp.pareto_panels(
                sub, v, index_col, title=f"energy-safety front, {v}, {index_col}"
            )
            figs.append((cap, save(fig, fig_dir / f"pareto_{_slug(v)}_{_slug(index_col)}.png")))
    return figs


def pareto_tables(rows: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """The report's Pareto tables: energy cost of +0.01 P20 per sweep step; dominated references."""
    from .pareto import cost_table, dominated_references, sweep_column

    if rows.empty or sweep_column(rows) is None:
        return []
    out = []
    for index_col, what in PARETO_INDICES:
        if index_col not in rows.columns:
            continue
        cost = cost_table(rows, index_col)
        if not cost.empty:
            out.append(
                (
                    f"Energy cost of each +0.01 of the P20 of {what} between consecutive sweep settings: "
                    "0.01 x dE/dP in normalised energy (eq 6.1) and in percent of plm's energy "
                    "(empty where the index does not rise)",
                    cost,
                )
            )
        dom = pd.DataFrame(dominated_references(rows, index_col))
        if not dom.empty:
            out.append(
                (
                    f"Reference strategies dominated by a sweep setting on the P20 of {what}: no more energy "
                    "(within 0.01 %) and no lower index (within 0.001), better in one of them",
                    dom,
                )
            )
    return out


def _multi_axle(rows: pd.DataFrame) -> bool:
    """Whether a truck's rows are of more than two axles (``n_axles``); rows recorded before
    that column existed: whether its study and weakest-axle indices differ anywhere (for two
    axles they are equal by construction, eq 5.13)."""
    if "n_axles" in rows.columns:
        n = pd.to_numeric(rows["n_axles"], errors="coerce")
        if n.notna().any():
            return bool((n > 2).any())
    cols = ("index_study_p20", "index_min_axle_p20")
    if not all(c in rows.columns for c in cols):
        return False
    a, b = (pd.to_numeric(rows[c], errors="coerce") for c in cols)
    return bool(((a - b).abs() > 1e-12).any())


#: the input columns the report's table starts with (then the override axes, then the metrics
#: with a report rank in :mod:`axlewise.metrics.registry`)
REPORT_INPUTS = ("block", "vehicle", "route", "strategy", "mu")


def mp_usable(df: pd.DataFrame) -> pd.DataFrame:
    """Rows with results (as the figures use them)."""
    from ..plots.matrix import usable

    ok = usable(df)
    return ok[ok["repetition"] == 0] if "repetition" in ok.columns else ok


def write_outputs(out_dir: str | Path, figures: bool = True) -> list[Path]:
    """Summary tables, figures and ``report.html`` of an output folder (finished or partial)."""
    from ..report import write_report

    out = Path(out_dir)
    exp = read_experiment(out)
    df, missing = collect_summary(out)
    files = write_summary(out, df)
    figs = write_figures(out, df) if figures and not df.empty else []
    remove_stale_figures(out / "figures", [p for _, p in figs])
    files += [p for _, p in figs]
    extra = [c for c in df.columns if c not in INPUT_COLUMNS and ("." in c or "[" in c)]
    from ..metrics.registry import report_metrics

    cols = (
        [c for c in REPORT_INPUTS if c in df.columns]
        + extra
        + [m.key for m in report_metrics(list(df.columns))]
    )
    n_err = int((df["stop_reason"] == "error").sum()) if "stop_reason" in df else 0
    stops = df["stop_reason"].value_counts().to_dict() if "stop_reason" in df else {}
    notes = [
        exp.get("description") or exp["name"],
        f"{len(df)} of {len(exp['runs'])} runs recorded ({missing} not run yet); stop reasons: "
        + ", ".join(f"{k}: {v}" for k, v in stops.items())
        + (f"; {n_err} failed" if n_err else ""),
        "Index (study): min(Index 1, Index 2) for two axles (eq 5.13), min(Index 1, Index 2 + Index 3) for three (eq 5.26). "
        "Our variants: tandem, a load group's axle indices averaged instead of summed (min(Index 1, (Index 2 + Index 3)/2) "
        "on the 6x4); min_axle, the weakest axle's index; for two axles all three coincide. "
        "P20: the value the time-weighted index stays below 20 % of the time. Normalised energy: eq 6.1.",
        "Percentile curves and energy bars are shown at the lowest mu of each block (the study presents mu = 0.4); "
        "the mu-sweep figure shows all mu. Full table: summary.csv / summary.parquet.",
    ]
    if n_err:
        for _, r in df[df["stop_reason"] == "error"].head(10).iterrows():
            notes.append(
                f"failed: {r['vehicle']} / {r['route']} / {r['strategy']} / mu {r['mu']}: {str(r['error']).splitlines()[0]}"
            )
    table = df[cols] if cols else df
    tables = pareto_tables(mp_usable(df)) if not df.empty else []
    for k, (_, t) in enumerate(tables):
        path = out / f"pareto_table{k + 1}.csv"
        t.to_csv(path, index=False)
        files.append(path)
    files.append(
        write_report(
            out / "report.html",
            f"axlewise experiment: {exp['name']}",
            table,
            figs,
            notes,
            tables=tables,
        )
    )
    return files


__all__ = [
    "collect_summary",
    "read_experiment",
    "remove_stale_figures",
    "write_figures",
    "write_outputs",
    "write_summary",
]
