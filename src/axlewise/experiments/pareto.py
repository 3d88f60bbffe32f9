"""The energy-safety Pareto front of a strategy-parameter sweep (summary rows in, tables out).

A sweep is the runs of one strategy over values of one of its parameters (a ``strategy.<field>``
column of the summary, e.g. ``strategy.u_max`` of ``plm-margin``); the other strategies' runs of
the same truck, road and mu are the reference points (the study's efu / plm / ilplm and
ilplm-exact). Pure functions of the summary (no plotting): :mod:`axlewise.plots.matrix` draws
what these return.

Axes: the normalised energy (study eq 6.1, lower is better) and a lateral-index percentile
(``index_study_p20`` of Fig 6.1/6.2 or the weakest axle's ``index_min_axle_p20``; higher is
safer).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: +1: a larger value is the safer setting (w); -1: a smaller one is (u_max)
SAFETY_DIRECTION = {"u_max": -1, "w": 1}

ENERGY = "normalised_energy"


def sweep_columns(rows: pd.DataFrame) -> list[tuple[str, str]]:
    """Every ``(strategy, column)`` sweep in the rows: a strategy whose parameter takes several
    values (e.g. ``plm-margin`` over ``strategy.u_max`` and ``plm-weighted`` over ``strategy.w``),
    each strategy once (its first varying parameter), in column order."""
    out: list[tuple[str, str]] = []
    seen: set[str] = set()
    cols = [c for c in rows.columns if c.startswith("strategy.")]
    for c in cols:
        vals = pd.to_numeric(rows[c], errors="coerce")
        for s, sub in rows.assign(_v=vals).groupby("strategy", sort=False):
            if str(s) not in seen and sub["_v"].nunique() > 1:
                seen.add(str(s))
                out.append((str(s), c))
    return out


def sweep_column(rows: pd.DataFrame) -> tuple[str, str] | None:
    """``(strategy, column)`` of the first swept strategy parameter, or ``None`` (no sweep)."""
    found = sweep_columns(rows)
    return found[0] if found else None


def safety_order(column: str, values) -> np.ndarray:
    """Indices that sort the parameter ``values`` from the least to the most safe setting."""
    field = column.removeprefix("strategy.")
    v = np.asarray(values, dtype=float)
    return np.argsort(SAFETY_DIRECTION.get(field, 1) * v, kind="stable")


def knee_index(energy, index) -> int:
    """The knee of a front (points in safety order): the largest distance from the chord.

    Both axes are scaled to [0, 1] over the front; the chord joins its first and last point
    (the "kneedle" construction, Satopaa et al. 2011). -1 for fewer than three points.
    """
    e = np.asarray(energy, dtype=float)
    p = np.asarray(index, dtype=float)
    if e.size < 3:
        return -1
    span_e = np.ptp(e) or 1.0
    span_p = np.ptp(p) or 1.0
    x = (e - e.min()) / span_e
    y = (p - p.min()) / span_p
    dx, dy = x[-1] - x[0], y[-1] - y[0]
    norm = np.hypot(dx, dy) or 1.0
    dist = np.abs(dy * (x - x[0]) - dx * (y - y[0])) / norm
    return int(np.argmax(dist))


def fronts(rows: pd.DataFrame, index_col: str = "index_study_p20") -> list[dict]:
    """One front per sweep (strategy family) and (vehicle, route, mu): the sweep in safety
    order, the references, the knee.

    Returns dicts with ``vehicle, route, mu, strategy, column, values, energy, index, knee``
    (arrays in safety order) and ``references`` (strategy -> (energy, index)): the runs of the
    strategies that are not swept.
    """
    sweeps = sweep_columns(rows)
    swept = {s for s, _ in sweeps}
    out = []
    for strategy, col in sweeps:
        out += _family_fronts(rows, index_col, strategy, col, swept)
    return out


def _family_fronts(rows, index_col, strategy, col, swept) -> list[dict]:
    out = []
    for (veh, rte, mu), sub in rows.groupby(["vehicle", "route", "mu"], sort=False):
        sw = sub[sub["strategy"] == strategy]
        sw = sw[
            pd.to_numeric(sw[ENERGY], errors="coerce").notna()
            & pd.to_numeric(sw[index_col], errors="coerce").notna()
        ]
        if sw.empty:
            continue
        vals = pd.to_numeric(sw[col], errors="coerce").to_numpy()
        order = safety_order(col, vals)
        e = sw[ENERGY].to_numpy(dtype=float)[order]
        p = sw[index_col].to_numpy(dtype=float)[order]
        refs = {}
        for s, r in sub[~sub["strategy"].isin(swept)].groupby("strategy", sort=False):
            refs[str(s)] = (float(r[ENERGY].iloc[0]), float(r[index_col].iloc[0]))
        out.append(
            {
                "vehicle": veh,
                "route": rte,
                "mu": float(mu),
                "strategy": strategy,
                "column": col,
                "values": vals[order],
                "energy": e,
                "index": p,
                "knee": knee_index(e, p),
                "references": refs,
            }
        )
    return out


def cost_table(
    rows: pd.DataFrame, index_col: str = "index_study_p20", reference: str = "plm"
) -> pd.DataFrame:
    """Energy cost of each +0.01 of the index between consecutive sweep points.

    ``cost_per_0.01`` = 0.01 x dE / dP in normalised-energy units (eq 6.1), and the same in
    percent of ``reference``'s energy on that truck, road and mu; NaN where the index does not
    rise between the two settings.
    """
    recs = []
    for f in fronts(rows, index_col):
        e_ref = f["references"].get(reference, (np.nan, np.nan))[0]
        field = f["column"].removeprefix("strategy.")
        for k in range(len(f["values"]) - 1):
            de = f["energy"][k + 1] - f["energy"][k]
            dp = f["index"][k + 1] - f["index"][k]
            cost = 0.01 * de / dp if dp > 1e-9 else np.nan
            recs.append(
                {
                    "vehicle": f["vehicle"],
                    "route": f["route"],
                    "mu": f["mu"],
                    "strategy": f["strategy"],
                    f"{field} from": f["values"][k],
                    f"{field} to": f["values"][k + 1],
                    f"{index_col} from": f["index"][k],
                    f"{index_col} to": f["index"][k + 1],
                    "energy_from": f["energy"][k],
                    "energy_to": f["energy"][k + 1],
                    "cost_per_0.01": cost,
                    f"cost_per_0.01_pct_of_{reference}": 100.0 * cost / e_ref if e_ref else np.nan,
                }
            )
    return pd.DataFrame(recs)


def dominated_references(
    rows: pd.DataFrame,
    index_col: str = "index_study_p20",
    energy_rel: float = 1e-4,
    index_abs: float = 1e-3,
) -> list[dict]:
    """Reference points that sweep points dominate, one row per reference.

    A sweep point dominates a reference when it needs no more energy (within ``energy_rel``) and
    has no lower index (within ``index_abs``), and is better in one of them by more than that
    (so a sweep point equal to the reference, e.g. u_max = 1 and plm, does not count).
    ``by`` lists the dominating settings; ``best`` is the one with the highest index.
    """
    out = []
    for f in fronts(rows, index_col):
        field = f["column"].removeprefix("strategy.")
        for s, (e_r, p_r) in f["references"].items():
            hits = []
            for v, e, p in zip(f["values"], f["energy"], f["index"], strict=True):
                no_worse = (e <= e_r * (1 + energy_rel)) and (p >= p_r - index_abs)
                better = (e < e_r * (1 - energy_rel)) or (p > p_r + index_abs)
                if no_worse and better:
                    hits.append((v, e, p))
            if hits:
                v, e, p = max(hits, key=lambda h: h[2])
                out.append(
                    {
                        "vehicle": f["vehicle"],
                        "route": f["route"],
                        "mu": f["mu"],
                        "reference": s,
                        "by": f"{f['strategy']} {field} = " + ", ".join(f"{h[0]:g}" for h in hits),
                        "best": f"{field}={v:g}",
                        "energy_ref": e_r,
                        "energy_best": e,
                        "energy_change_pct": 100.0 * (e - e_r) / e_r,
                        "index_ref": p_r,
                        "index_best": p,
                        "index_change": p - p_r,
                    }
                )
    return out


__all__ = [
    "SAFETY_DIRECTION",
    "cost_table",
    "dominated_references",
    "fronts",
    "knee_index",
    "safety_order",
    "sweep_column",
    "sweep_columns",
]
