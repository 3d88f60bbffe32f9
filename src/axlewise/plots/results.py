"""Figures of the study's chapters 5-6 for one or several simulation results.

Every function takes results (and options), draws one figure and returns it; ``save`` writes
it atomically. Labels come from ``result.metadata['strategy']`` unless given.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import metrics  # noqa: E402
from ..io import atomic_path  # noqa: E402

COLOURS = {"efu": "tab:blue", "plm": "tab:orange", "ilplm": "tab:green", "ilplm-exact": "tab:red"}


def _label(r) -> str:
    return str(r.metadata.get("label") or r.metadata.get("strategy", "run"))


def _colour(r, k: int) -> str:
    return COLOURS.get(str(r.metadata.get("strategy", "")), f"C{k}")


def _km(r) -> np.ndarray:
    return r.column("distance_m") / 1e3


def _title(r, what: str) -> str:
    md = r.metadata
    return f"{what} ({md.get('vehicle', '?')}, mu = {md.get('mu', '?')}, {md.get('route', '?')})"


def save(fig, path: str | Path, dpi: int = 110) -> Path:
    """Write a figure as PNG atomically and close it."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    plt.close(fig)
    return path


def distance_time(results: Sequence) -> plt.Figure:
    """Distance over time per strategy (study Fig 5.1/5.2)."""
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    for k, r in enumerate(results):
        ax.plot(r.column("time_s"), _km(r), label=f"{_label(r)} ({r.column('time_s')[-1]:.0f} s)", color=_colour(r, k))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("distance [km]")
    ax.set_title(_title(results[0], "distance vs time"))
    ax.legend()
    ax.grid(alpha=0.3)
    return fig


def force_request(results: Sequence) -> plt.Figure:
    """Limited force request vs driving resistance over distance (study Fig 5.3/5.4)."""
    fig, axes = plt.subplots(len(results), 1, figsize=(9, 2.6 * len(results)), sharex=True, squeeze=False, constrained_layout=True)
    for k, r in enumerate(results):
        ax = axes[k, 0]
        ax.plot(_km(r), r.column("force_request_limited_n") / 1e3, label="F_x,tot,req,sat", color="tab:blue", lw=0.8)
        ax.plot(_km(r), r.column("force_resistance_n") / 1e3, "--", label="F_resistance", color="tab:green", lw=0.8)
        ax.set_ylabel("force [kN]")
        ax.set_title(_label(r), fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("distance [km]")
    fig.suptitle(_title(results[0], "force request vs resistance"))
    return fig


def yaw_rate_and_swa(results: Sequence) -> plt.Figure:
    """Yaw rate and steering-wheel angle over distance (study Fig 5.5/5.6)."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
    for k, r in enumerate(results):
        a1.plot(_km(r), r.column("yaw_rate_radps"), label=_label(r), color=_colour(r, k), lw=0.8)
        a2.plot(_km(r), np.degrees(r.column("steering_wheel_angle_rad")), label=_label(r), color=_colour(r, k), lw=0.8)
    a1.set_ylabel("yaw rate [rad/s]")
    a2.set_ylabel("steering-wheel angle [deg]")
    a2.set_xlabel("distance [km]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    a1.set_title(_title(results[0], "yaw rate and steering-wheel angle"))
    return fig


def friction_circles(result, distance_m: float) -> plt.Figure:
    """Friction circle of every wheel at one distance (study Fig 5.7-5.12).

    Circle radius mu Fz; the arrow is the tyre force (Fx, Fy) in the wheel frame; the cross
    adds the rolling resistance to Fx (the whole ground force: a free-rolling wheel sits
    slightly below the Fy axis).
    """
    t = result.table
    i = int(np.argmin(np.abs(result.column("distance_m") - distance_m)))
    mu = float(result.metadata["mu"])
    n = result.n_axles
    fig, axes = plt.subplots(n, 2, figsize=(6.5, 3.0 * n), squeeze=False, constrained_layout=True)
    lim = 0.0
    for a in range(1, n + 1):
        for side in "LR":
            lim = max(lim, mu * float(t[f"wheel{a}{side}_fz_n"].iloc[i]))
    lim = 1.15 * lim / 1e3
    th = np.linspace(0, 2 * np.pi, 181)
    for a in range(1, n + 1):
        for c, side in enumerate("LR"):
            ax = axes[a - 1, c]
            fz = float(t[f"wheel{a}{side}_fz_n"].iloc[i])
            fx = float(t[f"wheel{a}{side}_fx_n"].iloc[i])
            fy = float(t[f"wheel{a}{side}_fy_n"].iloc[i])
            r = mu * fz / 1e3
            ax.plot(r * np.cos(th), r * np.sin(th), color="tab:red", lw=1, label="mu Fz")
            ax.annotate("", xy=(fy / 1e3, fx / 1e3), xytext=(0, 0), arrowprops={"arrowstyle": "->", "color": "k"})
            ax.plot([fy / 1e3], [fx / 1e3], "o", color="tab:blue", ms=4, label="(Fy, Fx)")
            gcol = f"wheel{a}{side}_fx_ground_n"
            if gcol in t.columns:
                ax.plot([fy / 1e3], [float(t[gcol].iloc[i]) / 1e3], "x", color="tab:green", ms=6, label="Fx incl. rolling res.")
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_aspect("equal")
            ax.axhline(0, color="grey", lw=0.5)
            ax.axvline(0, color="grey", lw=0.5)
            ax.set_title(f"axle {a} {'left' if side == 'L' else 'right'}: Fx {fx / 1e3:.1f}, Fy {fy / 1e3:.1f} kN", fontsize=8)
            ax.set_xlabel("Fy [kN]", fontsize=8)
            ax.set_ylabel("Fx [kN]", fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"friction circles at {result.column('distance_m')[i]:.0f} m — {_label(result)}, mu = {mu:g}")
    return fig


def lateral_deviation(results: Sequence) -> plt.Figure:
    """Lateral deviation from the reference line (study Fig 5.13)."""
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    for k, r in enumerate(results):
        ax.plot(_km(r), r.column("lateral_deviation_m"), label=_label(r), color=_colour(r, k), lw=0.8)
    ax.set_xlabel("distance [km]")
    ax.set_ylabel("lateral deviation [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_title(results[0], "lateral deviation"))
    return fig


def lateral_forces(result) -> plt.Figure:
    """Per-wheel lateral force with its positive and negative limits (study Fig 5.16/5.19)."""
    t = result.table
    mu = float(result.metadata["mu"])
    n = result.n_axles
    fig, axes = plt.subplots(n, 2, figsize=(11, 2.4 * n), sharex=True, squeeze=False, constrained_layout=True)
    x = _km(result)
    for a in range(1, n + 1):
        for c, side in enumerate("LR"):
            ax = axes[a - 1, c]
            fz, fx, fy = (t[f"wheel{a}{side}_{q}_n"].to_numpy() for q in ("fz", "fx", "fy"))
            lim = metrics.wheel_lateral_limit_n(mu, fz, fx)
            ax.plot(x, fy / 1e3, color="tab:blue", lw=0.7, label="Fy")
            ax.plot(x, lim / 1e3, color="tab:red", lw=0.7, label="Fy,lim,pos")
            ax.plot(x, -lim / 1e3, color="tab:purple", lw=0.7, label="Fy,lim,neg")
            ax.set_title(f"axle {a} {'left' if side == 'L' else 'right'}", fontsize=9)
            ax.set_ylabel("[kN]")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=3)
    for c in range(2):
        axes[-1, c].set_xlabel("distance [km]")
    fig.suptitle(_title(result, f"lateral forces and limits — {_label(result)}"))
    return fig


def indices_vs_distance(results: Sequence, which: str = "study") -> plt.Figure:
    """Normalised lateral margin index over distance per strategy (study Fig 5.17/5.20)."""
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    for k, r in enumerate(results):
        idx = metrics.stability_indices(r)[which]
        twa = metrics.time_weighted_average(idx, r.column("time_s"))
        ax.plot(_km(r), idx, label=f"{_label(r)} (TWA {twa:.3f})", color=_colour(r, k), lw=0.7)
    ax.set_xlabel("distance [km]")
    ax.set_ylabel(f"index ({which}) [-]")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_title(results[0], "lateral margin index"))
    return fig


def percentile_curves(results: Sequence, which: str = "study", zoom_percent: float | None = None) -> plt.Figure:
    """Percent of (time-weighted) samples vs index (study Fig 5.18/5.21, A.1-A.6)."""
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    for k, r in enumerate(results):
        idx = metrics.stability_indices(r)[which]
        p, v = metrics.time_weighted_percentile_curve(idx, r.column("time_s"))
        ax.plot(v, p, label=f"{_label(r)} (P20 {np.interp(20, p, v) if v.size else np.nan:.3f})", color=_colour(r, k))
    ax.set_xlabel(f"index ({which}) [-]")
    ax.set_ylabel("percent of samples [%]")
    if zoom_percent is not None:
        ax.set_ylim(0, zoom_percent)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_title(results[0], "percent of samples vs index"))
    return fig


ENERGY_BARS = (
    ("em", "drivetrain (machines)"),
    ("transmission", "transmission"),
    ("slip_long", "tyre slip, longitudinal"),
    ("slip_lat", "tyre slip, lateral"),
    ("rolling", "rolling resistance"),
    ("brake", "friction brakes"),
    ("aero", "aerodynamic drag"),
    ("conversion", "conversion (battery+inverter)"),
)


def energy_bars(results: Sequence) -> plt.Figure:
    """Energy per loss category and strategy [kWh] (study Fig 5.22/5.23, A.7-A.10)."""
    fig, ax = plt.subplots(figsize=(10, 4.8), constrained_layout=True)
    n = len(results)
    width = 0.8 / max(n, 1)
    x = np.arange(len(ENERGY_BARS))
    for k, r in enumerate(results):
        e = metrics.energies_kwh(r)
        vals = [e.get(c, np.nan) for c, _ in ENERGY_BARS]
        bars = ax.bar(x + (k - (n - 1) / 2) * width, vals, width, label=_label(r), color=_colour(r, k))
        ax.bar_label(bars, fmt="%.2f", fontsize=6, rotation=90, padding=2)
    ax.set_xticks(x, [lbl for _, lbl in ENERGY_BARS], rotation=25, ha="right", fontsize=8)
    ax.set_ylabel("energy [kWh]")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_title(results[0], "energy per loss"))
    return fig


def axle_losses(results: Sequence) -> plt.Figure:
    """Machine loss power per driven axle over distance (study Fig 5.24/5.25, switching)."""
    axles = [i for i in range(1, results[0].n_axles + 1) if f"axle{i}_em_loss_w" in results[0].table.columns]
    fig, axes = plt.subplots(len(axles), 1, figsize=(9, 2.6 * max(len(axles), 1)), sharex=True, squeeze=False, constrained_layout=True)
    for j, a in enumerate(axles):
        ax = axes[j, 0]
        for k, r in enumerate(results):
            sw = metrics.switch_count(r.column(f"axle{a}_em_on")) if f"axle{a}_em_on" in r.table.columns else 0
            ax.plot(_km(r), r.column(f"axle{a}_em_loss_w") / 1e3, label=f"{_label(r)} ({sw} switch-ons)", color=_colour(r, k), lw=0.7)
        ax.set_ylabel(f"axle {a} loss [kW]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("distance [km]")
    fig.suptitle(_title(results[0], "machine losses per axle"))
    return fig


def tradeoff(rows: Sequence[dict], which: str = "study", percentile: int = 20, title: str = "") -> plt.Figure:
    """Energy-vs-safety trade-off: P20 index against normalised energy (study Fig 6.1/6.2).

    ``rows`` are :func:`axlewise.metrics.summary` rows with ``strategy`` added.
    """
    fig, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
    for k, row in enumerate(rows):
        s = str(row.get("strategy", k))
        ax.scatter(row["normalised_energy"], row[f"index_{which}_p{percentile}"], s=60, color=COLOURS.get(s, f"C{k}"), label=s, zorder=3)
        ax.annotate(s, (row["normalised_energy"], row[f"index_{which}_p{percentile}"]), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_xlabel("normalised total energy consumed [-] (eq 6.1)")
    ax.set_ylabel(f"P{percentile} of lateral margin index ({which}) [-]")
    ax.grid(alpha=0.3)
    ax.set_title(title or "energy vs safety trade-off")
    return fig
