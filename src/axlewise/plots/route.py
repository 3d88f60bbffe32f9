"""Route figure: map view, elevation, speed limit vs planned speed."""

from __future__ import annotations

from pathlib import Path

import matplotlib

from ..units import KMH_PER_MPS

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..io import atomic_path  # noqa: E402


def plot_route(route, planned: tuple[np.ndarray, np.ndarray], path: str | Path) -> Path:
    """Write a three-panel PNG: map (coloured by speed limit), elevation, speeds over distance."""
    s_plan, v_plan = planned
    fig = plt.figure(figsize=(11, 8), constrained_layout=True)
    gs = fig.add_gridspec(2, 2, height_ratios=[1.3, 1])
    ax_map = fig.add_subplot(gs[0, 0])
    ax_z = fig.add_subplot(gs[0, 1])
    ax_v = fig.add_subplot(gs[1, :])
    sc = ax_map.scatter(
        route.x_m / 1e3, route.y_m / 1e3, c=route.speed_limit_mps * KMH_PER_MPS, s=2, cmap="viridis"
    )
    ax_map.plot(route.x_m[0] / 1e3, route.y_m[0] / 1e3, "k^", label="start")
    ax_map.set_aspect("equal", adjustable="datalim")
    ax_map.set_xlabel("x [km]")
    ax_map.set_ylabel("y [km]")
    ax_map.set_title(f"{route.name}: map" + (" (synthetic)" if route.synthetic else ""))
    fig.colorbar(sc, ax=ax_map, label="speed limit [km/h]")
    ax_map.legend(loc="best", fontsize=8)
    ax_z.plot(route.s_m / 1e3, route.elevation_m, color="saddlebrown")
    ax_z.set_xlabel("distance [km]")
    ax_z.set_ylabel("elevation [m]")
    ax_z2 = ax_z.twinx()
    ax_z2.plot(route.s_m / 1e3, 100 * route.grade, color="grey", lw=0.6, alpha=0.6)
    ax_z2.set_ylabel("grade [%]", color="grey")
    ax_z.set_title("elevation and grade")
    ax_v.plot(
        route.s_m / 1e3,
        route.speed_limit_mps * KMH_PER_MPS,
        label="speed limit",
        color="tab:red",
        lw=1.2,
    )
    ax_v.plot(s_plan / 1e3, v_plan * KMH_PER_MPS, label="planned speed", color="tab:blue", lw=1.0)
    ax_k = ax_v.twinx()
    ax_k.plot(route.s_m / 1e3, route.curvature_1pm * 1e3, color="tab:green", lw=0.5, alpha=0.5)
    ax_k.set_ylabel("curvature [1/km]", color="tab:green")
    if route.turnaround_m is not None:  # scale to the road, not to the tight U-turn
        a, b = route.turnaround_m
        road = (route.s_m <= a) | (route.s_m > b)
        k = 1.1e3 * float(np.max(np.abs(route.curvature_1pm[road]))) or 1.0
        ax_k.set_ylim(-k, k)
        ax_v.axvspan(a / 1e3, b / 1e3, color="grey", alpha=0.2, lw=0)
    ax_v.set_xlabel("distance [km]")
    ax_v.set_ylabel("speed [km/h]")
    ax_v.set_ylim(bottom=0)
    ax_v.legend(loc="lower left", fontsize=8)
    ax_v.set_title("speed limit vs planned speed")
    out = Path(path)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return out
