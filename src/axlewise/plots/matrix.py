"""Figures across an experiment matrix (study chapter 6 and the per-road figures of chapter 5).

- :func:`tradeoff_panels`: P20 lateral index vs normalised energy per truck, a panel per mu
  (study Fig 6.1/6.2), points coloured by strategy, marked by road;
- :func:`percentile_panels`: time-weighted percent of samples vs index per road, a panel per
  truck (Fig 5.18/5.21, A.1-A.6); needs the runs' time series;
- :func:`energy_panels`: energy per loss category per road, a panel per truck
  (Fig 5.22/5.23, A.7-A.10), from the summary rows;
- :func:`mu_sweep`: normalised energy and P20 index vs mu per strategy, a column per road
  (not in the study);
- :func:`savings_panels`: battery energy saved vs EFU per parameter set (``sim.params`` axis), a
  panel per truck (the energy-sensitivity experiment; not in the study);
- :func:`sweep_panels`: normalised energy, the P20 lateral index and battery energy vs a swept
  numeric override axis (a gear ratio, ``mass_kg``, a ``driver.*`` or ``sim.*`` setting), a line
  per strategy, a column per truck, road and mu (not in the study);
- :func:`tradeoff_variant_panels`, :func:`percentile_variant_panels`: the same per index
  variant (the study's eq 5.26 beside the normalised-tandem and weakest-axle ones), for trucks
  with more than two axles, where the study's index is flat across strategies.

Rows are summary rows (dicts or a DataFrame) with ``vehicle``, ``route``, ``strategy``, ``mu``
and the columns of :func:`axlewise.metrics.summary`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .. import metrics
from ..report.labels import axis_label
from .results import COLOURS, ENERGY_BARS, bar_headroom, plt, spread_note

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def _colour(strategy: str, k: int) -> str:
    return COLOURS.get(strategy, f"C{k}")


#: line colours of the swept families when a figure shows several (one family: grey)
FAMILY_COLOURS = ("tab:purple", "tab:olive", "tab:cyan", "tab:brown", "tab:pink")


def _family_colour(families: list, strategy: str) -> str:
    if len(families) <= 1:
        return "0.35"
    return FAMILY_COLOURS[families.index(strategy) % len(FAMILY_COLOURS)]


def _ordered(values) -> list:
    out: list = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def _tradeoff_axes(ax, sub: pd.DataFrame, routes: list, strategies: list, col: str) -> None:
    for k, s in enumerate(strategies):
        for m, r in enumerate(routes):
            pt = sub[(sub["strategy"] == s) & (sub["route"] == r)]
            if pt.empty:
                continue
            ax.scatter(
                pt["normalised_energy"],
                pt[col],
                s=55,
                color=_colour(s, k),
                marker=MARKERS[m % len(MARKERS)],
                edgecolor="k",
                linewidth=0.4,
                zorder=3,
            )
    spread_note(ax, sub["normalised_energy"], sub[col], "normalised energy", "index")
    ax.grid(alpha=0.3)
    ax.set_xlabel("normalised total energy [-] (eq 6.1)", fontsize=8)
    ax.xaxis.set_major_locator(plt.MaxNLocator(4))
    ax.tick_params(labelsize=8)


def _tradeoff_legend(fig, routes: list, strategies: list) -> None:
    handles = [
        plt.Line2D([], [], ls="", marker="o", color=_colour(s, k), label=s)
        for k, s in enumerate(strategies)
    ]
    handles += [
        plt.Line2D([], [], ls="", marker=MARKERS[m % len(MARKERS)], color="grey", label=r)
        for m, r in enumerate(routes)
    ]
    fig.legend(handles=handles, loc="outside right upper", fontsize=8)


def tradeoff_panels(
    rows: pd.DataFrame, vehicle: str, which: str = "study", percentile: int = 20, title: str = ""
) -> plt.Figure:
    """Energy-vs-safety trade-off of one truck, one panel per mu (study Fig 6.1/6.2).

    Parameters
    ----------
    rows : summary rows of the truck's runs
    vehicle : shown in the title
    which : index variant, ``study`` (eq 5.13/5.26), ``tandem`` or ``min_axle``
    percentile : the index percentile on the y axis [%]
    """
    mus = sorted(rows["mu"].unique(), reverse=True)
    routes = _ordered(rows["route"])
    strategies = _ordered(rows["strategy"])
    n = len(mus)
    ncol = min(n, 3)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(4.6 * ncol + 1.4, 4.0 * nrow), squeeze=False, constrained_layout=True
    )
    col = f"index_{which}_p{percentile}"
    for j, mu in enumerate(mus):
        ax = axes[j // ncol, j % ncol]
        _tradeoff_axes(ax, rows[rows["mu"] == mu], routes, strategies, col)
        ax.set_title(f"mu = {mu:g}", fontsize=10)
        ax.set_ylabel(f"P{percentile} of lateral index ({which}) [-]", fontsize=8)
    for j in range(n, nrow * ncol):
        axes[j // ncol, j % ncol].set_visible(False)
    _tradeoff_legend(fig, routes, strategies)
    fig.suptitle(title or f"energy vs safety trade-off ({vehicle})")
    return fig


def tradeoff_variant_panels(
    rows: pd.DataFrame,
    vehicle: str,
    variants: Sequence[str] = metrics.INDEX_VARIANTS,
    percentile: int = 20,
    title: str = "",
) -> plt.Figure:
    """The trade-off of one truck per index variant: a column per variant, a row per mu.

    The first column is the study's index (eq 5.26 as written); a row shares its y axis, so
    a variant that does not separate the strategies shows as flat next to one that does.
    """
    mus = sorted(rows["mu"].unique(), reverse=True)
    routes = _ordered(rows["route"])
    strategies = _ordered(rows["strategy"])
    nrow, ncol = len(mus), len(variants)
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(4.4 * ncol, 3.6 * nrow),
        squeeze=False,
        sharey="row",
        constrained_layout=True,
    )
    for i, mu in enumerate(mus):
        for j, w in enumerate(variants):
            ax = axes[i, j]
            _tradeoff_axes(
                ax, rows[rows["mu"] == mu], routes, strategies, f"index_{w}_p{percentile}"
            )
            ax.set_title(f"{metrics.INDEX_LABELS.get(w, w)}, mu = {mu:g}", fontsize=9)
        axes[i, 0].set_ylabel(f"P{percentile} of lateral index [-]", fontsize=8)
    _tradeoff_legend(fig, routes, strategies)
    fig.suptitle(title or f"energy vs safety trade-off per index variant ({vehicle})")
    return fig


def _percentile_axes(
    ax,
    results: Mapping[tuple[str, str], object],
    vehicle: str,
    which: str,
    indices: dict | None = None,
) -> None:
    for k, ((vv, s), r) in enumerate(results.items()):
        if vv != vehicle:
            continue
        idx = (indices[(vv, s)] if indices is not None else metrics.stability_indices(r))[which]
        p, x = metrics.time_weighted_percentile_curve(idx, r.column("time_s"))
        p20 = np.interp(20, p, x) if x.size else np.nan
        ax.plot(x, p, label=f"{s} (P20 {p20:.3f})", color=_colour(s, k))
    ax.set_xlabel(f"index ({which}) [-]")
    ax.set_ylabel("percent of samples [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def percentile_panels(
    results: Mapping[tuple[str, str], object], which: str = "study", title: str = ""
) -> plt.Figure:
    """Percent of (time-weighted) samples vs index, a panel per truck (Fig 5.18/5.21, A.1-A.6).

    Parameters
    ----------
    results : ``{(vehicle, strategy): SimulationResult}`` of one road and one mu
    which : index variant, ``study``, ``tandem`` or ``min_axle``
    """
    vehicles = _ordered(v for v, _ in results)
    fig, axes = plt.subplots(
        1, len(vehicles), figsize=(5.5 * len(vehicles), 4.5), squeeze=False, constrained_layout=True
    )
    for j, v in enumerate(vehicles):
        _percentile_axes(axes[0, j], results, v, which)
        axes[0, j].set_title(v, fontsize=10)
    fig.suptitle(title or "percent of samples vs index")
    return fig


def percentile_variant_panels(
    results: Mapping[tuple[str, str], object],
    variants: Sequence[str] = metrics.INDEX_VARIANTS,
    title: str = "",
) -> plt.Figure:
    """Percentile curves per index variant: a row per truck, a column per variant (study's first).

    ``results`` as for :func:`percentile_panels` (typically only the trucks with more than two
    axles); a row shares its x axis.
    """
    vehicles = _ordered(v for v, _ in results)
    indices = {key: metrics.stability_indices(r) for key, r in results.items()}  # once per run
    nrow, ncol = len(vehicles), len(variants)
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(5.0 * ncol, 4.0 * nrow),
        squeeze=False,
        sharex="row",
        sharey=True,
        constrained_layout=True,
    )
    for i, v in enumerate(vehicles):
        for j, w in enumerate(variants):
            ax = axes[i, j]
            _percentile_axes(ax, results, v, w, indices)
            ax.axhline(20, color="grey", lw=0.6, ls=":")
            ax.set_title(f"{v}: {metrics.INDEX_LABELS.get(w, w)}", fontsize=9)
    fig.suptitle(title or "percent of samples vs index, per index variant")
    return fig


def energy_panels(rows: pd.DataFrame, title: str = "") -> plt.Figure:
    """Energy per loss category [kWh] and strategy, a panel per truck (Fig 5.22/5.23, A.7-A.10)."""
    vehicles = _ordered(rows["vehicle"])
    fig, axes = plt.subplots(
        len(vehicles), 1, figsize=(10, 4.2 * len(vehicles)), squeeze=False, constrained_layout=True
    )
    x = np.arange(len(ENERGY_BARS))
    for j, v in enumerate(vehicles):
        ax = axes[j, 0]
        sub = rows[rows["vehicle"] == v]
        n = len(sub)
        width = 0.8 / max(n, 1)
        for k, (_, row) in enumerate(sub.iterrows()):
            vals = [float(row.get(f"energy_{c}_kwh", np.nan)) for c, _ in ENERGY_BARS]
            bars = ax.bar(
                x + (k - (n - 1) / 2) * width,
                vals,
                width,
                label=str(row["strategy"]),
                color=_colour(str(row["strategy"]), k),
            )
            ax.bar_label(bars, fmt="%.2f", fontsize=6, rotation=90, padding=2)
        bar_headroom(ax)
        ax.set_xticks(x, [lbl for _, lbl in ENERGY_BARS], rotation=20, ha="right", fontsize=8)
        ax.set_ylabel("energy [kWh]")
        ax.set_title(v, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title or "energy per loss category")
    return fig


def mu_sweep(
    rows: pd.DataFrame, vehicle: str, which: str = "study", percentile: int = 20, title: str = ""
) -> plt.Figure:
    """Normalised energy (top) and the P20 lateral index (bottom) vs mu per strategy, a column per road."""
    routes = _ordered(rows["route"])
    strategies = _ordered(rows["strategy"])
    fig, axes = plt.subplots(
        2,
        len(routes),
        figsize=(4.4 * len(routes), 6.5),
        squeeze=False,
        sharex=True,
        constrained_layout=True,
    )
    col = f"index_{which}_p{percentile}"
    for j, r in enumerate(routes):
        for k, s in enumerate(strategies):
            sub = rows[(rows["route"] == r) & (rows["strategy"] == s)].sort_values("mu")
            if sub.empty:
                continue
            axes[0, j].plot(
                sub["mu"], sub["normalised_energy"], marker="o", color=_colour(s, k), label=s
            )
            axes[1, j].plot(sub["mu"], sub[col], marker="o", color=_colour(s, k), label=s)
        axes[0, j].set_title(str(r), fontsize=10)
        axes[1, j].set_xlabel("road friction coefficient mu [-]")
        for i in range(2):
            axes[i, j].grid(alpha=0.3)
    axes[0, 0].set_ylabel("normalised total energy [-]")
    axes[1, 0].set_ylabel(f"P{percentile} of lateral index ({which}) [-]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title or f"energy and lateral margin vs mu ({vehicle})")
    return fig


def savings_by_params(
    rows: pd.DataFrame, axis: str = "sim.params", reference: str = "efu"
) -> pd.DataFrame:
    """Battery-energy saving of every strategy vs ``reference`` [%], per truck, road and parameter set.

    Returns a tidy frame with ``vehicle``, ``route``, the ``axis`` column, ``strategy`` and
    ``saving_pct`` = 100 (E_ref - E) / E_ref (battery energy, same truck, road and set).
    """
    keys = ["vehicle", "route", axis]
    out = []
    for vals, sub in rows.groupby(keys, sort=False):
        ref = sub.loc[sub["strategy"] == reference, "energy_battery_kwh"]
        if ref.empty or not np.isfinite(float(ref.iloc[0])) or float(ref.iloc[0]) == 0.0:
            continue
        e_ref = float(ref.iloc[0])
        for _, row in sub.iterrows():
            if row["strategy"] != reference:
                out.append(
                    {
                        **dict(zip(keys, vals, strict=True)),
                        "strategy": row["strategy"],
                        "saving_pct": 100.0 * (e_ref - float(row["energy_battery_kwh"])) / e_ref,
                    }
                )
    return pd.DataFrame(out, columns=[*keys, "strategy", "saving_pct"])


def savings_panels(
    rows: pd.DataFrame, axis: str = "sim.params", reference: str = "efu", title: str = ""
) -> plt.Figure:
    """Savings vs ``reference`` per parameter set: a panel per truck, bars per road, a group per set.

    The issue-12 sensitivity figure: how much of a strategy's saving is the component data's
    (study vs calibrated) and the machines' idle loss (x0.5 / x1 / x1.5) rather than the strategy's.
    """
    sav = savings_by_params(rows, axis, reference)
    vehicles = _ordered(rows["vehicle"])
    sets = _ordered(rows[axis])
    strategies = [s for s in _ordered(sav["strategy"])] if not sav.empty else []
    routes = _ordered(rows["route"])
    fig, axes = plt.subplots(
        len(vehicles),
        1,
        figsize=(max(8.0, 1.6 * len(sets) + 3), 3.8 * len(vehicles)),
        squeeze=False,
        constrained_layout=True,
    )
    x = np.arange(len(sets))
    n_bar = max(len(strategies) * len(routes), 1)
    width = 0.8 / n_bar
    for j, v in enumerate(vehicles):
        ax = axes[j, 0]
        k = 0
        for si, strat in enumerate(strategies):
            for ri, rte in enumerate(routes):
                sub = sav[
                    (sav["vehicle"] == v) & (sav["strategy"] == strat) & (sav["route"] == rte)
                ].set_index(axis)
                vals = [float(sub["saving_pct"].get(p, np.nan)) for p in sets]
                ax.bar(
                    x + (k - (n_bar - 1) / 2) * width,
                    vals,
                    width,
                    color=_colour(str(strat), si),
                    alpha=1.0 - 0.25 * ri,
                    hatch=("", "//", "..", "xx")[ri % 4],
                    edgecolor="white",
                    label=f"{strat}, {rte}",
                )
                k += 1
        ax.axhline(0.0, color="black", lw=0.8)
        ax.set_xticks(x, [str(p).split("/")[-1] for p in sets], rotation=15, ha="right", fontsize=8)
        ax.set_ylabel(f"battery energy saved vs {reference} [%]")
        ax.set_title(v, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=7, ncol=max(1, len(strategies)))
    fig.suptitle(title or f"savings vs {reference} by parameter set")
    return fig


def numeric_axis(values) -> bool:
    """Whether an override axis's values are all real numbers (not bools, lists or text)."""
    vals = list(values)
    return bool(vals) and all(
        isinstance(v, int | float | np.integer | np.floating)
        and not isinstance(v, bool | np.bool_)
        and np.isfinite(float(v))
        for v in vals
    )


#: the rows of :func:`sweep_panels`: (column, y label)
SWEEP_ROWS = (
    ("normalised_energy", "normalised total energy [-] (eq 6.1)"),
    ("index_{which}_p{percentile}", "P{percentile} of lateral index ({which}) [-]"),
    ("energy_battery_kwh", "battery energy [kWh]"),
)


#: at most this many panel columns in :func:`sweep_panels` (more wrap onto further bands)
SWEEP_MAX_COLUMNS = 4


def sweep_panels(
    rows: pd.DataFrame, axis: str, which: str = "study", percentile: int = 20, title: str = ""
) -> plt.Figure:
    """Normalised energy, the P20 lateral index and battery energy vs a swept numeric axis.

    A row per quantity (those of :data:`SWEEP_ROWS` present in ``rows``), a column per truck, road
    and mu (in the rows' order; more than :data:`SWEEP_MAX_COLUMNS` wrap), a line per strategy; absolute values, a narrow spread annotated
    (:func:`axlewise.plots.results.spread_note`).

    Parameters
    ----------
    rows : summary rows with the ``axis`` column (one block, the other override axes fixed)
    axis : the override path swept, e.g. ``"axles[1].gear_ratio"``
    which : index variant, ``study``, ``tandem`` or ``min_axle``
    percentile : the index percentile of the second row [%]
    """
    quantities = [
        (
            c.format(which=which, percentile=percentile),
            lbl.format(which=which, percentile=percentile),
        )
        for c, lbl in SWEEP_ROWS
    ]
    quantities = [(c, lbl) for c, lbl in quantities if c in rows.columns]
    panels = _ordered(zip(rows["vehicle"], rows["route"], rows["mu"], strict=True))
    strategies = _ordered(rows["strategy"])
    nq = len(quantities)
    ncol = min(
        len(panels), SWEEP_MAX_COLUMNS
    )  # more panels wrap: a band of nq rows per line of panels
    bands = int(np.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(
        nq * bands,
        ncol,
        figsize=(max(4.2 * ncol, 5.5), 2.9 * nq * bands + 0.8),
        squeeze=False,
        constrained_layout=True,
    )
    for j, (v, r, mu) in enumerate(panels):
        b, jc = divmod(j, ncol)
        sub = rows[(rows["vehicle"] == v) & (rows["route"] == r) & (rows["mu"] == mu)]
        for i, (col, lbl) in enumerate(quantities):
            ax = axes[b * nq + i, jc]
            for k, s in enumerate(strategies):
                line = sub[sub["strategy"] == s].sort_values(axis)
                if not line.empty:
                    ax.plot(
                        pd.to_numeric(line[axis]),
                        pd.to_numeric(line[col], errors="coerce"),
                        marker="o",
                        color=_colour(s, k),
                        label=s,
                    )
            spread_note(
                ax,
                pd.to_numeric(sub[axis]),
                pd.to_numeric(sub[col], errors="coerce"),
                axis,
                lbl.split(" [")[0],
            )
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=8)
            if jc == 0:
                ax.set_ylabel(lbl, fontsize=8)
            if i < nq - 1:
                ax.tick_params(labelbottom=False)
        axes[b * nq, jc].set_title(f"{v}, {r}, mu = {mu:g}", fontsize=9)
        axes[b * nq + nq - 1, jc].set_xlabel(axis_label(axis), fontsize=8)
    for j in range(len(panels), bands * ncol):
        b, jc = divmod(j, ncol)
        for i in range(nq):
            axes[b * nq + i, jc].set_visible(False)
    handles = [
        plt.Line2D([], [], marker="o", color=_colour(s, k), label=s)
        for k, s in enumerate(strategies)
    ]
    fig.legend(handles=handles, loc="outside right upper", fontsize=8)
    fig.suptitle(title or f"energy and lateral margin vs {axis}")
    return fig


def usable(rows: pd.DataFrame, required: Sequence[str] = ("normalised_energy",)) -> pd.DataFrame:
    """Rows of runs that produced results (no error) and have the required columns finite."""
    if rows.empty:
        return rows
    ok = rows["stop_reason"] != "error"
    for c in required:
        if c not in rows.columns:
            return rows.iloc[0:0]
        ok &= pd.to_numeric(rows[c], errors="coerce").notna()
    return rows[ok]


__all__ = [
    "axis_label",
    "energy_panels",
    "numeric_axis",
    "sweep_panels",
    "mu_sweep",
    "savings_by_params",
    "savings_panels",
    "percentile_panels",
    "percentile_variant_panels",
    "tradeoff_panels",
    "tradeoff_variant_panels",
    "usable",
]


def pareto_panels(
    rows: pd.DataFrame, vehicle: str, index_col: str = "index_study_p20", title: str = ""
) -> plt.Figure:
    """The energy-safety front of a parameter sweep: a panel per road (columns) and mu (rows).

    Axes as the study's Fig 6.1/6.2 (normalised energy, eq 6.1; a P20 lateral index). Per panel:
    the sweep's points joined in safety order (the front), the knee circled, the reference
    strategies (efu, plm, ilplm, ilplm-exact, ...) marked in their colours. Each panel has its own
    scales (the roads differ by more than their fronts span). See :mod:`axlewise.experiments.pareto`.
    """
    from ..experiments.pareto import fronts

    fr = fronts(rows, index_col)
    mus = sorted({f["mu"] for f in fr}, reverse=True) or [np.nan]
    routes = _ordered(f["route"] for f in fr) or [""]
    refs = _ordered(s for f in fr for s in f["references"])
    families = _ordered(f["strategy"] for f in fr)
    nr, nc = len(mus), len(routes)
    fig, axes = plt.subplots(
        nr, nc, figsize=(3.3 * nc + 1.8, 2.9 * nr + 0.6), squeeze=False, layout="constrained"
    )
    for f in fr:
        ax = axes[mus.index(f["mu"]), routes.index(f["route"])]
        # one family: grey as before; several: a colour each (legend below)
        line = _family_colour(families, f["strategy"])
        ax.plot(f["energy"], f["index"], "-o", color=line, lw=1.0, ms=3.5, zorder=3)
        k = f["knee"]
        if k >= 0:
            ax.scatter(
                [f["energy"][k]],
                [f["index"][k]],
                s=150,
                facecolor="none",
                edgecolor="k",
                lw=1.4,
                zorder=4,
            )
        for q, (e, p) in f["references"].items():
            ax.scatter(
                [e],
                [p],
                s=55,
                color=_colour(q, refs.index(q) + 5),
                marker="D",
                edgecolor="k",
                linewidth=0.5,
                zorder=5,
                alpha=0.85,
            )
        field = f["column"].removeprefix("strategy.")
        for i in (0, len(f["values"]) - 1):
            ax.annotate(
                f"{field}={f['values'][i]:g}",
                (f["energy"][i], f["index"][i]),
                fontsize=6,
                xytext=(3, -9 if i == 0 else 4),
                textcoords="offset points",
                color="0.25",
            )
        if k >= 0:
            ax.annotate(
                f"knee {field}={f['values'][k]:g}",
                (f["energy"][k], f["index"][k]),
                fontsize=6,
                xytext=(4, 6),
                textcoords="offset points",
                color="k",
            )
    for a, mu in enumerate(mus):
        for b, rte in enumerate(routes):
            ax = axes[a, b]
            ax.set_title(f"{rte}, mu = {mu:g}", fontsize=8)
            ax.grid(alpha=0.3)
            ax.xaxis.set_major_locator(plt.MaxNLocator(3))
            ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 3))
            ax.tick_params(labelsize=7)
            if a == nr - 1:
                ax.set_xlabel("normalised energy [-] (eq 6.1)", fontsize=7)
    variant = (
        "weakest axle"
        if "min_axle" in index_col
        else ("normalised tandem" if "tandem" in index_col else "study")
    )
    for a in range(nr):
        axes[a, 0].set_ylabel(f"P20 lateral index ({variant}) [-]", fontsize=7)
    handles = [
        plt.Line2D(
            [], [], ls="-", marker="o", color=_family_colour(families, q), ms=4, label=f"{q} sweep"
        )
        for q in families
    ] or [plt.Line2D([], [], ls="-", marker="o", color="0.35", ms=4, label="sweep")]
    handles += [plt.Line2D([], [], ls="", marker="o", mfc="none", mec="k", ms=10, label="knee")]
    handles += [
        plt.Line2D([], [], ls="", marker="D", color=_colour(q, k + 5), label=q)
        for k, q in enumerate(refs)
    ]
    fig.legend(handles=handles, loc="outside right upper", fontsize=8)
    fig.suptitle(title or f"energy-safety front, {vehicle}", fontsize=10)
    return fig
