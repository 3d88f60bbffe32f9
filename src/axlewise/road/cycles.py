"""Time-based drive cycles (FASTSim/ADVISOR-style CSV, VECTO ``<t>,<v>,<grad>``) as distance-based routes.

A time-based cycle is a speed trace v(t). The closed loop drives a route by distance, so the trace
is converted once:

* distance s(t) = int v dt by the trapezoidal rule (exact for the piecewise-linear trace through
  the samples; FASTSim's own ``dist`` sums v_i dt_i, which differs by O(dt * dv));
* a **stop** wherever the trace stands still (v < ``stop_speed_mps``) for at least
  ``min_stop_s``: at that distance, for as long as the trace stands (its first to its last
  standing sample). A standstill at the very start (the launch) or the very end (the end of the
  route) is not a stop;
* the **speed limit** over distance is the trace's speed at that distance (the driver's target,
  as VECTO's ``<v>``), floored at ``min_speed_limit_kmh`` so it stays > 0 on the way into and
  out of stops (the planner brakes to the stops itself);
* grade (a fraction, or ``grad`` in % for VECTO) or elevation at each sample, moved to distance.

Limits: the loop does not replay the trace. Its driver follows the planned speed with its own
acceleration and deceleration limits, so the simulated time, the speeds between stops and the
accelerations differ from the trace's; only the road (distance, grade, stops, target speeds)
is the cycle's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError, warn_input
from ..units import KMH_PER_MPS
from .route import Route, integrate_elevation

#: column names recognised for each quantity (first match wins); the factor converts to SI
TIME_COLUMNS = {"time_s": 1.0, "cycSecs": 1.0, "time_seconds": 1.0, "t_s": 1.0}
SPEED_COLUMNS = {
    "speed_mps": 1.0,
    "cycMps": 1.0,
    "speed_kmh": 1 / KMH_PER_MPS,
    "cycKph": 1 / KMH_PER_MPS,
    "speed_mph": 0.44704,
    "cycMph": 0.44704,
}
GRADE_COLUMNS = ("grade", "cycGrade")


def stop_runs(
    t_s: np.ndarray, v_mps: np.ndarray, stop_speed_mps: float = 0.05
) -> list[tuple[int, int]]:
    """Index ranges ``(first, last)`` of consecutive samples with ``v < stop_speed_mps``."""
    z = np.asarray(v_mps) < stop_speed_mps
    edges = np.diff(np.concatenate(([0], z.astype(np.int8), [0])))
    return list(
        zip(
            np.flatnonzero(edges == 1).tolist(),
            (np.flatnonzero(edges == -1) - 1).tolist(),
            strict=True,
        )
    )


def time_cycle_route(
    t_s: np.ndarray,
    v_mps: np.ndarray,
    *,
    grade: np.ndarray | None = None,
    elevation_m: np.ndarray | None = None,
    name: str = "cycle",
    source: str = "",
    ds_m: float = 1.0,
    stop_speed_mps: float = 0.05,
    min_stop_s: float = 1.0,
    min_speed_limit_kmh: float = 5.0,
    line_of=lambda i: None,
) -> Route:
    """A distance-based route from a speed trace (see the module notes).

    Parameters
    ----------
    t_s : time [s], strictly increasing (non-uniform steps allowed)
    v_mps : speed [m/s], >= 0
    grade : rise/run [-] at each sample, or ``elevation_m`` [m] at each sample (else flat)
    ds_m : step of the distance grid [m]
    stop_speed_mps : below this the trace stands still [m/s]
    min_stop_s : shorter standstills are not stops [s]
    min_speed_limit_kmh : floor of the speed limit [km/h]
    """
    t = np.asarray(t_s, dtype=np.float64)
    v = np.asarray(v_mps, dtype=np.float64)
    if t.size < 2:
        raise InputError(f"a cycle needs at least two samples, found {t.size}", source=source)
    d = np.diff(t)
    if np.any(d <= 0):
        i = int(np.flatnonzero(d <= 0)[0]) + 1
        raise InputError(
            f"time must increase strictly (previous sample {t[i - 1]:g} s)",
            source=source,
            line=line_of(i),
            location="time",
            value=float(t[i]),
        )
    if np.any(v < 0):
        i = int(np.flatnonzero(v < 0)[0])
        raise InputError(
            "speed must be >= 0",
            source=source,
            line=line_of(i),
            location="speed",
            value=float(v[i]),
        )
    s_t = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * d)))
    length = float(s_t[-1])
    if not length > 0:
        raise InputError("the cycle never moves (zero distance)", source=source, location="speed")
    # stops: standstills between the launch and the end
    stops_s, stops_t = [], []
    for a, b in stop_runs(t, v, stop_speed_mps):
        if a == 0 or b == t.size - 1:
            continue
        if t[b] - t[a] >= min_stop_s:
            stops_s.append(float(s_t[a]))
            stops_t.append(float(t[b] - t[a]))
    # profiles over distance: samples where the trace moves on (a standstill adds no distance)
    moving = np.concatenate(([True], np.diff(s_t) > 1e-9))
    s_k = s_t[moving]
    n = max(2, int(np.ceil(length / ds_m)) + 1)
    s = np.linspace(0.0, length, n)
    v_lim = np.maximum(np.interp(s, s_k, v[moving]), min_speed_limit_kmh / KMH_PER_MPS)
    if elevation_m is not None:
        z = np.interp(s, s_k, np.asarray(elevation_m, dtype=np.float64)[moving])
        g = np.gradient(z, s)
    elif grade is not None:
        g = np.interp(s, s_k, np.asarray(grade, dtype=np.float64)[moving])
        if np.any(np.abs(g) > 0.5):
            raise InputError(
                "grade is rise/run and must be within +-0.5 (a percentage?)",
                source=source,
                location="grade",
                value=float(g[np.argmax(np.abs(g))]),
            )
        z = integrate_elevation(s, g)
    else:
        g = np.zeros(n)
        z = np.zeros(n)
    if v.max() > 130 / KMH_PER_MPS:
        i = int(np.argmax(v))
        warn_input(
            f"speed {v[i]:g} m/s is {KMH_PER_MPS * v[i]:.0f} km/h, above 130 km/h: km/h in an m/s column?",
            source=source,
            line=line_of(i),
            location="speed",
        )
    return Route(
        name=name,
        s_m=s,
        curvature_1pm=np.zeros(n),
        elevation_m=z,
        grade=g,
        speed_limit_mps=v_lim,
        stops_s_m=np.asarray(stops_s),
        stops_duration_s=np.asarray(stops_t),
        source=source,
        description=f"time-based cycle ({t[-1] - t[0]:.0f} s, {len(stops_s)} stops) driven by distance (no curvature)",
    )


def read_time_cycle_csv(path: Path, df=None, name: str | None = None) -> Route:
    """A time-based cycle CSV: time (``time_s``/``cycSecs``), speed (``speed_mps``/``cycMps``/
    ``speed_kmh``/``cycMph``...), optional ``grade``/``cycGrade`` (fraction) or ``elevation_m``."""
    import pandas as pd

    path = Path(path)
    if df is None:
        try:
            df = pd.read_csv(path, comment="#", skipinitialspace=True, encoding="utf-8-sig")
        except FileNotFoundError:
            raise InputError("file not found", source=path) from None
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise InputError(f"malformed CSV: {str(exc).strip()}", source=path) from None
        df.columns = [str(c).strip().lstrip("\ufeff") for c in df.columns]
    cols = list(df.columns)
    tcol = next((c for c in TIME_COLUMNS if c in cols), None)
    vcol = next((c for c in SPEED_COLUMNS if c in cols), None)
    if tcol is None or vcol is None:
        raise InputError(
            f"a time-based cycle needs a time column ({', '.join(TIME_COLUMNS)}) and a speed column "
            f"({', '.join(SPEED_COLUMNS)}); found columns {sorted(cols)}",
            source=path,
        )

    from .importers import csv_column

    def column(c: str) -> np.ndarray:
        return csv_column(df, c, path)

    gcol = next((c for c in GRADE_COLUMNS if c in cols), None)
    return time_cycle_route(
        column(tcol),
        column(vcol) * SPEED_COLUMNS[vcol],
        grade=column(gcol) if gcol else None,
        elevation_m=column("elevation_m") if "elevation_m" in cols and gcol is None else None,
        name=name or path.stem,
        source=str(path),
        line_of=lambda i: i + 2,
    )
