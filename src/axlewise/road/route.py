"""The distance-indexed route profile."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..specs.sim import MU_MAX
from ..units import KMH_PER_MPS


def integrate_heading_xy(
    s_m: np.ndarray,
    curvature_1pm: np.ndarray,
    x0_m: float = 0.0,
    y0_m: float = 0.0,
    heading0_rad: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference line from curvature: heading = int kappa ds, x = int cos, y = int sin.

    Trapezoidal in heading; x/y integrate the chord direction at the mid-heading of each
    interval, which is exact for piecewise-constant curvature to second order.

    Parameters
    ----------
    s_m : distance along the route [m], increasing
    curvature_1pm : curvature [1/m], positive = left turn (ISO 8855)

    Returns
    -------
    x_m, y_m, heading_rad
    """
    ds = np.diff(s_m)
    dpsi = 0.5 * (curvature_1pm[1:] + curvature_1pm[:-1]) * ds
    heading = heading0_rad + np.concatenate(([0.0], np.cumsum(dpsi)))
    mid = 0.5 * (heading[1:] + heading[:-1])
    # chord length of an arc of angle dpsi: ds * sinc(dpsi/2)
    chord = ds * np.sinc(dpsi / (2.0 * np.pi))
    x = x0_m + np.concatenate(([0.0], np.cumsum(chord * np.cos(mid))))
    y = y0_m + np.concatenate(([0.0], np.cumsum(chord * np.sin(mid))))
    return x, y, heading


def integrate_elevation(s_m: np.ndarray, grade: np.ndarray, z0_m: float = 0.0) -> np.ndarray:
    """Elevation [m] from grade (rise/run) by the trapezoidal rule."""
    return z0_m + np.concatenate(([0.0], np.cumsum(0.5 * (grade[1:] + grade[:-1]) * np.diff(s_m))))


@dataclass(frozen=True, eq=False)
class Route:
    """A road as profiles over distance ``s_m`` (sampled; linear interpolation in between).

    Attributes
    ----------
    s_m : distance [m], strictly increasing, starting at 0
    curvature_1pm : reference-line curvature [1/m], left turn positive
    elevation_m : elevation [m]
    grade : rise/run [-] (positive uphill), consistent with ``elevation_m``
    speed_limit_mps : posted speed limit [m/s] (> 0)
    stops_s_m, stops_duration_s : standstill positions [m] and durations [s]
    x_m, y_m, heading_rad : reference line, derived from curvature unless given
    elevation_raw_m : the imported elevation before smoothing [m], or None (dropped by
        :meth:`mirrored`)
    mu : road friction coefficient [-] along the route, absolute (not a scale); NaN where the
        run's ``mu`` applies; None: the run's ``mu`` everywhere
    """

    name: str
    s_m: np.ndarray
    curvature_1pm: np.ndarray
    elevation_m: np.ndarray
    grade: np.ndarray
    speed_limit_mps: np.ndarray
    stops_s_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stops_duration_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    x_m: np.ndarray | None = None
    y_m: np.ndarray | None = None
    heading_rad: np.ndarray | None = None
    description: str = ""
    source: str = ""
    synthetic: bool = False
    turnaround_m: tuple[float, float] | None = None  # (start, end) of a U-turn joining two legs
    start_speed_mps: float = 0.0  # speed at s = 0 (0: launch from standstill)
    elevation_raw_m: np.ndarray | None = (
        None  # elevation as imported, before smoothing [m] (None: not smoothed)
    )
    mu: np.ndarray | None = (
        None  # road friction coefficient at each sample [-]; NaN (or None): the run's mu
    )

    def __post_init__(self) -> None:
        arrays = {}
        for name in ("s_m", "curvature_1pm", "elevation_m", "grade", "speed_limit_mps"):
            arrays[name] = np.ascontiguousarray(np.asarray(getattr(self, name), dtype=np.float64))
            object.__setattr__(self, name, arrays[name])
        s = arrays["s_m"]
        n = s.size
        src = self.source or self.name
        if n < 2:
            raise InputError(
                "a route needs at least two samples", source=src, location="s_m", value=n
            )
        for name, a in arrays.items():
            if a.shape != (n,):
                raise InputError(
                    f"length {a.size} differs from s_m's {n}", source=src, location=name
                )
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise InputError(
                    f"value at sample {bad[0]} is not finite",
                    source=src,
                    location=name,
                    value=float(a[bad[0]]),
                )
        d = np.diff(s)
        if np.any(d <= 0):
            i = int(np.flatnonzero(d <= 0)[0]) + 1
            raise InputError(
                f"distance must increase strictly; sample {i} ({s[i]:g} m) follows {s[i - 1]:g} m",
                source=src,
                location="s_m",
                value=float(s[i]),
            )
        if s[0] != 0.0:
            raise InputError(
                "distance must start at 0", source=src, location="s_m", value=float(s[0])
            )
        if np.any(arrays["speed_limit_mps"] <= 0):
            i = int(np.flatnonzero(arrays["speed_limit_mps"] <= 0)[0])
            raise InputError(
                f"speed limit must be > 0 (use stops for standstills); sample {i}",
                source=src,
                location="speed_limit_mps",
                value=float(arrays["speed_limit_mps"][i]),
            )
        if np.any(np.abs(arrays["grade"]) > 0.5):
            i = int(np.flatnonzero(np.abs(arrays["grade"]) > 0.5)[0])
            raise InputError(
                "grade (rise/run) must be within +-0.5",
                source=src,
                location="grade",
                value=float(arrays["grade"][i]),
            )
        stops = np.asarray(self.stops_s_m, dtype=np.float64).reshape(-1)
        durs = np.asarray(self.stops_duration_s, dtype=np.float64).reshape(-1)
        if durs.size != stops.size:
            raise InputError("stops_s_m and stops_duration_s differ in length", source=src)
        if stops.size and (np.any(stops < 0) or np.any(stops > s[-1]) or np.any(durs < 0)):
            raise InputError(
                "stops must lie on the route with durations >= 0", source=src, location="stop_s"
            )
        order = np.argsort(stops, kind="stable")
        object.__setattr__(self, "stops_s_m", stops[order])
        object.__setattr__(self, "stops_duration_s", durs[order])
        if self.mu is not None:
            mu = np.asarray(self.mu, dtype=np.float64).reshape(-1)
            if mu.shape != (n,):
                raise InputError(
                    f"length {mu.size} differs from s_m's {n}", source=src, location="mu"
                )
            bad = np.flatnonzero(np.isfinite(mu) & ~((mu > 0) & (mu <= MU_MAX)))
            if bad.size:
                raise InputError(
                    f"road friction must be in (0, {MU_MAX:g}] (leave it empty for the run's mu); sample {bad[0]}",
                    source=src,
                    location="mu",
                    value=float(mu[bad[0]]),
                )
            object.__setattr__(self, "mu", None if np.all(np.isnan(mu)) else mu)
        if self.elevation_raw_m is not None:
            raw = np.asarray(self.elevation_raw_m, dtype=np.float64)
            if raw.shape != (n,):
                raise InputError(
                    f"length {raw.size} differs from s_m's {n}",
                    source=src,
                    location="elevation_raw_m",
                )
            object.__setattr__(self, "elevation_raw_m", raw)
        if self.x_m is None or self.y_m is None or self.heading_rad is None:
            x, y, h = integrate_heading_xy(s, arrays["curvature_1pm"])
            object.__setattr__(self, "x_m", x)
            object.__setattr__(self, "y_m", y)
            object.__setattr__(self, "heading_rad", h)
        else:
            for name in ("x_m", "y_m", "heading_rad"):
                object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=np.float64))

    # ------------------------------------------------------------------ queries
    @property
    def length_m(self) -> float:
        """Route length [m]."""
        return float(self.s_m[-1])

    def at(self, s_m) -> dict[str, np.ndarray]:
        """Interpolated curvature, elevation, grade and speed limit at distance(s) ``s_m``."""
        s = np.clip(np.asarray(s_m, dtype=np.float64), 0.0, self.length_m)
        return {
            "curvature_1pm": np.interp(s, self.s_m, self.curvature_1pm),
            "elevation_m": np.interp(s, self.s_m, self.elevation_m),
            "grade": np.interp(s, self.s_m, self.grade),
            "speed_limit_mps": np.interp(s, self.s_m, self.speed_limit_mps),
        }

    def resample(self, ds_m: float) -> Route:
        """The same route on a uniform grid of step ~``ds_m`` (the end point is kept).

        Elevation is re-integrated from the resampled grade only if that keeps it closer
        to the original; here it is interpolated directly so the end elevation is exact.
        """
        if not ds_m > 0:
            raise InputError("resampling step must be > 0", location="ds_m", value=ds_m)
        n = max(2, int(np.ceil(self.length_m / ds_m)) + 1)
        s = np.linspace(0.0, self.length_m, n)
        v = self.at(s)
        return Route(
            name=self.name,
            s_m=s,
            curvature_1pm=v["curvature_1pm"],
            elevation_m=v["elevation_m"],
            grade=v["grade"],
            speed_limit_mps=v["speed_limit_mps"],
            stops_s_m=self.stops_s_m,
            stops_duration_s=self.stops_duration_s,
            description=self.description,
            source=self.source,
            synthetic=self.synthetic,
            turnaround_m=self.turnaround_m,
            start_speed_mps=self.start_speed_mps,
            elevation_raw_m=None
            if self.elevation_raw_m is None
            else np.interp(s, self.s_m, self.elevation_raw_m),
            mu=None if self.mu is None else self.mu_at(s),
        )

    def mu_at(self, s_m) -> np.ndarray:
        """Road friction at ``s_m`` from the nearest sample at or before it (segments keep sharp
        edges); NaN where the run's mu applies (also everywhere when the route has none)."""
        s = np.clip(np.asarray(s_m, dtype=np.float64), 0.0, self.length_m)
        if self.mu is None:
            return np.full(s.shape, np.nan)
        i = np.clip(np.searchsorted(self.s_m, s, side="right") - 1, 0, self.s_m.size - 1)
        return self.mu[i]

    def with_mu_segments(self, segments) -> Route:
        """A copy with road friction ``mu`` on ``[(start_m, end_m, mu), ...]`` (later segments win).

        Samples at the segment edges are added, so each segment covers exactly [start, end).
        """
        import dataclasses

        segs = [(float(a), float(b), float(m)) for a, b, m in segments]
        for a, b, m in segs:
            if not (0.0 <= a < b) or not (0 < m <= MU_MAX):
                raise InputError(
                    f"a friction segment needs 0 <= start_m < end_m and 0 < mu <= {MU_MAX:g}",
                    source=self.source or self.name,
                    location="mu_segments",
                    value=(a, b, m),
                )
            if a >= self.length_m:
                raise InputError(
                    f"friction segment starts at {a:g} m, beyond the route's end ({self.length_m:g} m)",
                    source=self.source or self.name,
                    location="mu_segments",
                    value=(a, b, m),
                )
        edges = np.array([x for a, b, _ in segs for x in (a, b) if 0.0 < x < self.length_m])
        s = np.union1d(self.s_m, edges)
        # a new sample takes the value just before it for mu (so the old segment ends there)
        mu = self.mu_at(s) if self.mu is not None else np.full(s.size, np.nan)
        for a, b, m in segs:
            mu[(s >= a) & (s < b)] = m
        v = self.at(s)
        xyh = {}
        if self.x_m is not None:
            xyh = {
                k: np.interp(s, self.s_m, getattr(self, k)) for k in ("x_m", "y_m", "heading_rad")
            }
        return dataclasses.replace(
            self,
            s_m=s,
            curvature_1pm=v["curvature_1pm"],
            elevation_m=v["elevation_m"],
            grade=v["grade"],
            speed_limit_mps=v["speed_limit_mps"],
            mu=mu,
            elevation_raw_m=None
            if self.elevation_raw_m is None
            else np.interp(s, self.s_m, self.elevation_raw_m),
            **xyh,
        )

    def mirrored(
        self,
        turnaround_radius_m: float | None = 12.0,
        turnaround_speed_mps: float = 15 / KMH_PER_MPS,
    ) -> Route:
        """Outbound leg + return leg on the same road (study §3.2).

        The return leg runs the profile backwards: grade and curvature change sign, the
        elevation retraces itself and so returns exactly to the start. With a
        ``turnaround_radius_m``, a flat 180-degree left turn of that radius, signposted
        ``turnaround_speed_mps``, joins the legs (the study's cycles contain such a U-turn);
        the grade passes through zero inside the turn so grade and elevation stay consistent
        (trapezoidal rule). ``None`` joins the legs directly, with a kink in grade.
        """
        s, L = self.s_m, self.length_m
        back_s = L - s[::-1]
        g_end = self.grade[-1]
        parts = {
            "s": [s],
            "k": [self.curvature_1pm],
            "z": [self.elevation_m],
            "g": [self.grade],
            "v": [self.speed_limit_mps],
        }
        turn = None
        if turnaround_radius_m is None:
            offset, first = L, 1  # the return leg starts one interval after the far end
        else:
            if not turnaround_radius_m > 0:
                raise InputError(
                    "turnaround radius must be > 0",
                    location="turnaround_radius_m",
                    value=turnaround_radius_m,
                )
            lt = np.pi * turnaround_radius_m
            n = max(8, int(np.ceil(lt / 2.0)))
            st = np.linspace(0.0, lt, n + 1)[1:-1]  # interior samples
            h = lt / n
            parts["s"].append(L + st)
            # curvature ramps to the turn's value over the first and last interval; this value
            # makes the trapezoidal heading change exactly pi, so the return leg runs back
            # parallel to the outbound one (1/R would leave it turned by ~h/R)
            parts["k"].append(np.full(st.size, np.pi / (lt - h)))
            # grade g_end -> 0 over the first interval and 0 -> -g_end over the last: the
            # climb of the one cancels the other, so the return leg starts at z(L) exactly
            parts["z"].append(np.full(st.size, self.elevation_m[-1] + 0.5 * g_end * h))
            parts["g"].append(np.zeros(st.size))
            parts["v"].append(np.full(st.size, turnaround_speed_mps))
            turn = (L, L + lt)
            offset, first = L + lt, 0
        parts["s"].append(offset + back_s[first:])
        parts["k"].append(-self.curvature_1pm[::-1][first:])
        parts["z"].append(self.elevation_m[::-1][first:])
        parts["g"].append(-self.grade[::-1][first:])
        parts["v"].append(self.speed_limit_mps[::-1][first:])
        mu_parts = None
        if self.mu is not None:
            n_turn = parts["s"][1].size if turnaround_radius_m is not None else 0
            # a sample's mu holds up to the next sample: backwards, it holds from the previous one
            back = (
                np.concatenate((self.mu[-2::-1], self.mu[:1]))[first:]
                if self.mu.size > 1
                else self.mu[first:]
            )
            mu_parts = np.concatenate((self.mu, np.full(n_turn, np.nan), back))
        total = offset + L
        stops_back = total - self.stops_s_m[::-1]
        keep = stops_back > offset + 1e-9  # a stop exactly at the far end is served once
        return Route(
            name=self.name,
            s_m=np.concatenate(parts["s"]),
            curvature_1pm=np.concatenate(parts["k"]),
            elevation_m=np.concatenate(parts["z"]),
            grade=np.concatenate(parts["g"]),
            speed_limit_mps=np.concatenate(parts["v"]),
            stops_s_m=np.concatenate((self.stops_s_m, stops_back[keep])),
            stops_duration_s=np.concatenate(
                (self.stops_duration_s, self.stops_duration_s[::-1][keep])
            ),
            description=self.description
            + (" (there and back)" if self.description else "there and back"),
            source=self.source,
            synthetic=self.synthetic,
            turnaround_m=turn,
            start_speed_mps=self.start_speed_mps,
            mu=mu_parts,
        )

    def to_pandas(self):
        """Tidy table of the profiles, one row per sample."""
        import pandas as pd

        return pd.DataFrame(
            {
                "s_m": self.s_m,
                "x_m": self.x_m,
                "y_m": self.y_m,
                "heading_rad": self.heading_rad,
                "curvature_1pm": self.curvature_1pm,
                "elevation_m": self.elevation_m,
                "grade": self.grade,
                "speed_limit_mps": self.speed_limit_mps,
                **({} if self.mu is None else {"mu": self.mu}),
            }
        )
