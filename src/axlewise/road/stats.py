"""Route statistics for `axlewise show route` and for the tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import KMH_PER_MPS
from .route import Route

CURVE_CURVATURE_1PM = 1.0 / 5000.0  # |kappa| above this counts as "in a curve" (R < 5 km)


@dataclass(frozen=True)
class RouteStatistics:
    """Summary figures of a route (SI units)."""

    length_m: float
    elevation_min_m: float
    elevation_max_m: float
    elevation_change_m: float
    climb_m: float
    grade_min: float
    grade_max: float
    radius_min_m: float
    curve_share: float
    left_share: float
    speed_limits_kmh: tuple[float, ...]
    speed_limit_shares: tuple[float, ...]
    n_stops: int
    turnaround_radius_m: float | None = None

    def format_rows(self) -> list[tuple[str, str]]:
        """Rows of (label with unit, value) for a terminal table."""
        bands = ", ".join(
            f"{v:g} km/h ({100 * sh:.0f} %)"
            for v, sh in zip(self.speed_limits_kmh, self.speed_limit_shares, strict=True)
        )
        return [
            ("length [km]", f"{self.length_m / 1e3:.3f}"),
            ("elevation range [m]", f"{self.elevation_min_m:.1f} .. {self.elevation_max_m:.1f}"),
            ("elevation change start->end [m]", f"{self.elevation_change_m:+.2f}"),
            ("total climb [m]", f"{self.climb_m:.0f}"),
            ("grade range [%]", f"{100 * self.grade_min:+.2f} .. {100 * self.grade_max:+.2f}"),
            (
                "min curve radius, excl. U-turn [m]",
                f"{self.radius_min_m:,.0f}" if np.isfinite(self.radius_min_m) else "straight",
            ),
            ("share of distance in curves (R < 5 km) [%]", f"{100 * self.curve_share:.1f}"),
            ("of which left turns [%]", f"{100 * self.left_share:.1f}"),
            ("speed limits", bands),
            ("stops", str(self.n_stops)),
            (
                "turnaround (U-turn) radius [m]",
                "-" if self.turnaround_radius_m is None else f"{self.turnaround_radius_m:g}",
            ),
        ]


def _weights(s: np.ndarray) -> np.ndarray:
    """Distance each sample stands for (half the intervals on either side) [m]."""
    d = np.diff(s)
    w = np.zeros_like(s)
    w[:-1] += 0.5 * d
    w[1:] += 0.5 * d
    return w


def route_statistics(route: Route) -> RouteStatistics:
    """Length, elevation and grade ranges, curvature statistics, speed bands, stops."""
    s, k, z = route.s_m, route.curvature_1pm, route.elevation_m
    w = _weights(s)
    road = np.ones(s.size, dtype=bool)
    if route.turnaround_m is not None:  # the U-turn is not part of the road's alignment
        a, b = route.turnaround_m
        road = (s <= a) | (s > b)
    in_curve = (np.abs(k) > CURVE_CURVATURE_1PM) & road
    kmax = float(np.max(np.abs(k[road])))
    vk = np.round(route.speed_limit_mps[road] * KMH_PER_MPS, 3)
    w_road = w[road]
    limits = np.unique(vk)
    shares = tuple(float(w_road[vk == v].sum() / w_road.sum()) for v in limits)
    dz = np.diff(z)
    return RouteStatistics(
        length_m=route.length_m,
        elevation_min_m=float(z.min()),
        elevation_max_m=float(z.max()),
        elevation_change_m=float(z[-1] - z[0]),
        climb_m=float(dz[dz > 0].sum()),
        grade_min=float(route.grade.min()),
        grade_max=float(route.grade.max()),
        radius_min_m=1.0 / kmax if kmax > 0 else float("inf"),
        curve_share=float(w[in_curve].sum() / w[road].sum()),
        left_share=float(w[in_curve & (k > 0)].sum() / max(w[in_curve].sum(), 1e-12)),
        speed_limits_kmh=tuple(float(v) for v in limits),
        speed_limit_shares=shares,
        n_stops=int(route.stops_s_m.size),
        turnaround_radius_m=None if road.all() else float(1.0 / np.max(np.abs(k[~road]))),
    )
