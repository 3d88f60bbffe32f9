"""Reproducible synthetic roads from documented alignment statistics.

The study's roads (E20, väg 1758, Rv 180) came from Trafikverket's road database through a
proprietary tool; that data is not reachable here. The built-in routes are **synthetic
stand-ins** generated from a fixed seed and the statistics in their TOML files (curve radii,
straight lengths, clothoid transitions, grade range, speed bands), chosen from the Swedish
design guideline VGU (Trafikverket, "Vägars och gators utformning", 2020) for the road class.

Alignment: straights and circular arcs joined by clothoids (curvature linear in distance),
the standard element sequence of road design. Profile: constant-grade tangents joined by
parabolic vertical curves (grade linear in distance). Speed limits: bands from the allowed set.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..units import KMH_PER_MPS
from .route import Route, integrate_elevation


@dataclass(frozen=True)
class AlignmentStats:
    """Horizontal alignment statistics."""

    radius_min_m: float
    radius_max_m: float
    straight_min_m: float
    straight_max_m: float
    arc_angle_min_rad: float
    arc_angle_max_rad: float
    clothoid_factor: float  # clothoid length = radius / clothoid_factor  (A = R/sqrt(factor))


@dataclass(frozen=True)
class ProfileStats:
    """Vertical profile statistics."""

    grade_max: float
    tangent_min_m: float
    tangent_max_m: float
    vertical_curve_min_m: float
    grade_min: float | None = None  # None: -grade_max (rolling terrain)


@dataclass(frozen=True)
class SpeedStats:
    """Speed-limit bands."""

    limits_kmh: tuple[float, ...]
    band_min_m: float
    band_max_m: float


@dataclass(frozen=True)
class StopStats:
    """Stops along a synthetic road (bus stops, deliveries, junctions with a stop sign)."""

    spacing_min_m: float
    spacing_max_m: float
    duration_min_s: float
    duration_max_s: float


def _stops(length: float, st: StopStats, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Stop positions every U(spacing_min, spacing_max) metres (none in the last 50 m) and durations."""
    pos, out_s, out_t = 0.0, [], []
    while True:
        pos += rng.uniform(st.spacing_min_m, st.spacing_max_m)
        if pos > length - 50.0:
            break
        out_s.append(pos)
        out_t.append(rng.uniform(st.duration_min_s, st.duration_max_s))
    return np.asarray(out_s), np.asarray(out_t)


def _curvature_profile(s: np.ndarray, st: AlignmentStats, rng: np.random.Generator) -> np.ndarray:
    """Piecewise-linear curvature: straight, clothoid in, arc, clothoid out, ..."""
    knots_s = [0.0]
    knots_k = [0.0]
    pos = 0.0
    length = s[-1]
    sign = rng.choice((-1.0, 1.0))
    while pos < length:
        straight = rng.uniform(st.straight_min_m, st.straight_max_m)
        pos += straight
        knots_s.append(pos)
        knots_k.append(0.0)
        radius = float(np.exp(rng.uniform(np.log(st.radius_min_m), np.log(st.radius_max_m))))
        lc = radius / st.clothoid_factor
        angle = rng.uniform(st.arc_angle_min_rad, st.arc_angle_max_rad)
        arc = max(radius * angle - lc, 0.2 * radius * angle)  # clothoids turn lc/(2R) each
        sign = -sign if rng.uniform() < 0.7 else sign  # mostly alternating curves
        k = sign / radius
        knots_s += [pos + lc, pos + lc + arc, pos + 2 * lc + arc]
        knots_k += [k, k, 0.0]
        pos += 2 * lc + arc
    kappa = np.interp(s, np.asarray(knots_s), np.asarray(knots_k))
    # end on a straight: fade the last element out over its last 200 m if cut mid-curve
    tail = s > length - 200.0
    kappa[tail] *= np.clip((length - s[tail]) / 200.0, 0.0, 1.0)
    return kappa


def _grade_profile(s: np.ndarray, st: ProfileStats, rng: np.random.Generator) -> np.ndarray:
    """Piecewise-linear grade: tangents of constant grade, linear grade change between them."""
    knots_s = [0.0]
    lo = -st.grade_max if st.grade_min is None else st.grade_min
    rolling = st.grade_min is None
    # the draws of a rolling profile are kept as they were (same seed, same road)
    g = rng.uniform(-0.5, 0.5) * st.grade_max if rolling else rng.uniform(lo, st.grade_max)
    knots_g = [g]
    pos = 0.0
    length = s[-1]
    while pos < length:
        pos += rng.uniform(st.tangent_min_m, st.tangent_max_m)
        knots_s.append(pos)
        knots_g.append(g)
        # new grade; a uniform draw over the whole range gives realistic rolling terrain
        g_new = rng.uniform(-1.0, 1.0) * st.grade_max if rolling else rng.uniform(lo, st.grade_max)
        vc = st.vertical_curve_min_m * (0.5 + abs(g_new - g) / (st.grade_max - lo) * 1.5)
        pos += vc
        knots_s.append(pos)
        knots_g.append(g_new)
        g = g_new
    return np.interp(s, np.asarray(knots_s), np.asarray(knots_g))


def _speed_profile(s: np.ndarray, st: SpeedStats, rng: np.random.Generator) -> np.ndarray:
    """Piecewise-constant speed limit: bands of random length; every allowed value appears."""
    limits = list(st.limits_kmh)
    order = list(rng.permutation(len(limits)))
    v = np.empty_like(s)
    pos = 0.0
    i = 0
    length = s[-1]
    band_max = min(st.band_max_m, length / len(limits))
    band_min = min(st.band_min_m, band_max)
    prev = None
    while pos < length:
        if i < len(order):
            val = limits[order[i]]
        else:
            choices = [x for x in limits if x != prev] or limits
            val = choices[int(rng.integers(len(choices)))]
        band = rng.uniform(band_min, band_max)
        v[(s >= pos) & (s < pos + band)] = val
        pos += band
        prev = val
        i += 1
    v[s >= length] = prev if prev is not None else limits[0]
    return v / KMH_PER_MPS


def generate_route(
    name: str,
    length_m: float,
    seed: int,
    alignment: AlignmentStats,
    profile: ProfileStats,
    speed: SpeedStats,
    ds_m: float = 2.0,
    description: str = "",
    source: str = "",
    stops: StopStats | None = None,
) -> Route:
    """Generate one leg of a synthetic road (deterministic for a given seed).

    ``stops`` are drawn after everything else, so a road without them is the same road as before.
    """
    rng = np.random.default_rng(seed)
    n = int(round(length_m / ds_m)) + 1
    s = np.linspace(0.0, length_m, n)
    kappa = _curvature_profile(s, alignment, rng)
    grade = _grade_profile(s, profile, rng)
    v = _speed_profile(s, speed, rng)
    stop_s, stop_t = (
        _stops(length_m, stops, rng) if stops is not None else (np.zeros(0), np.zeros(0))
    )
    return Route(
        stops_s_m=stop_s,
        stops_duration_s=stop_t,
        name=name,
        s_m=s,
        curvature_1pm=kappa,
        elevation_m=integrate_elevation(s, grade, 100.0),
        grade=grade,
        speed_limit_mps=v,
        description=description,
        source=source,
        synthetic=True,
    )


def circle_route(
    name: str,
    length_m: float,
    radius_m: float,
    slope_rad: float,
    speed_mps: float,
    ds_m: float = 1.0,
    description: str = "",
    source: str = "",
) -> Route:
    """Steady-state turning test: constant radius (left turn) and constant slope (study §5.1.4)."""
    n = int(round(length_m / ds_m)) + 1
    s = np.linspace(0.0, length_m, n)
    grade = np.full(n, np.tan(slope_rad))
    return Route(
        name=name,
        s_m=s,
        curvature_1pm=np.full(n, 1.0 / radius_m),
        elevation_m=integrate_elevation(s, grade),
        grade=grade,
        speed_limit_mps=np.full(n, speed_mps),
        description=description,
        source=source,
        synthetic=True,
        start_speed_mps=speed_mps,  # the study's test starts in steady state at 14.14 m/s
    )
