"""Route importers: CSV survey exports, VECTO distance-based cycles (.vdri), GPX tracks."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import InputError, warn_input
from ..units import KMH_PER_MPS
from .route import Route, integrate_elevation

EARTH_RADIUS_M = 6_371_000.0  # mean Earth radius (IUGG)

# plausibility: allowed, but more likely a unit mix-up or a typo than a real road (InputWarning)
#: a speed limit above this in an m/s column is probably km/h [m/s] (130 km/h)
PLAUSIBLE_SPEED_LIMIT_MPS = 130.0 / KMH_PER_MPS
#: a route shorter than this is probably s_m written in km [m]
PLAUSIBLE_LENGTH_MIN_M = 50.0
#: grades steeper than this are beyond any public road [-] (25 %)
PLAUSIBLE_GRADE_MAX = 0.25
#: curve radii tighter than this are beyond a truck's turning circle [m]
PLAUSIBLE_RADIUS_MIN_M = 8.0


def _samples(n: int) -> str:
    return f"{n} sample" if n == 1 else f"{n} samples"


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def warn_implausible(
    source: Path | str,
    s_m: np.ndarray,
    grade: np.ndarray | None = None,
    curvature_1pm: np.ndarray | None = None,
    line_of: Callable[[int], int | None] = lambda i: None,
) -> None:
    """Warn (not fail) about a route that is allowed but probably a mistake.

    ``line_of(i)`` maps a sample index to the file's line number when it is known. Speed limits
    are checked by the readers, which know the column's unit.
    """
    length = float(s_m[-1] - s_m[0])
    if length < PLAUSIBLE_LENGTH_MIN_M:
        warn_input(
            f"the route is only {length:g} m long (under {PLAUSIBLE_LENGTH_MIN_M:g} m): s_m in km?",
            source=source,
            location="s_m",
        )
    if grade is not None:
        steep = np.abs(grade) > PLAUSIBLE_GRADE_MAX
        if steep.any():
            i = _first(steep)
            warn_input(
                f"grade of {100 * grade[i]:+.1f} % is steeper than {100 * PLAUSIBLE_GRADE_MAX:g} % "
                f"({_samples(int(steep.sum()))})",
                source=source,
                location="grade",
                line=line_of(i),
            )
    if curvature_1pm is not None:
        tight = np.abs(curvature_1pm) > 1.0 / PLAUSIBLE_RADIUS_MIN_M
        if tight.any():
            i = _first(tight)
            warn_input(
                f"curve radius of {1.0 / abs(curvature_1pm[i]):.2f} m is tighter than {PLAUSIBLE_RADIUS_MIN_M:g} m "
                f"({_samples(int(tight.sum()))})",
                source=source,
                location="curvature_1pm",
                line=line_of(i),
            )


def curvature_from_xy(
    s_m: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, smooth_m: float = 30.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Curvature [1/m] of a polyline, smoothed over ``smooth_m``.

    Coordinates are resampled on a uniform arc-length grid, smoothed with a Savitzky-Golay
    filter (cubic, window ~``smooth_m``) and differentiated: kappa = (x'y'' - y'x'')/|r'|^3.
    Survey and GPS coordinates are noisy; without smoothing the second derivative is noise.

    Returns
    -------
    curvature_1pm, heading_rad, s_uniform_m — on the input ``s_m`` grid except the last.
    """
    from scipy.signal import savgol_filter

    length = s_m[-1]
    ds = max(min(np.median(np.diff(s_m)), smooth_m / 5.0), 0.5)
    n = max(int(np.ceil(length / ds)) + 1, 5)
    su = np.linspace(0.0, length, n)
    xu = np.interp(su, s_m, x_m)
    yu = np.interp(su, s_m, y_m)
    h = su[1] - su[0]
    win = int(round(smooth_m / h)) | 1  # odd window of ~smooth_m
    win = min(max(win, 5), n if n % 2 else n - 1)
    dx = savgol_filter(xu, win, 3, deriv=1, delta=h)
    dy = savgol_filter(yu, win, 3, deriv=1, delta=h)
    ddx = savgol_filter(xu, win, 3, deriv=2, delta=h)
    ddy = savgol_filter(yu, win, 3, deriv=2, delta=h)
    kappa = (dx * ddy - dy * ddx) / np.maximum(np.hypot(dx, dy), 1e-9) ** 3
    heading = np.unwrap(np.arctan2(dy, dx))
    return np.interp(s_m, su, kappa), np.interp(s_m, su, heading), su


def smooth_elevation(
    s_m: np.ndarray, elevation_m: np.ndarray, window_m: float, polyorder: int = 3
) -> tuple[np.ndarray, np.ndarray]:
    """Distance-based Savitzky-Golay smoothing of an elevation profile.

    The profile is resampled on a uniform distance grid unless it is on one already (step h =
    min(median sample spacing, window/10), at least 0.1 m), fitted by a local polynomial of degree ``polyorder`` over a
    window of ``window_m`` metres (Savitzky & Golay 1964), and evaluated back on ``s_m``. The
    grade is the analytic derivative of the same local fits, not a finite difference of the
    smoothed heights. Distances are untouched (the route keeps its length); a polynomial of degree
    <= ``polyorder`` (a constant grade, a parabolic vertical curve) passes unchanged.

    Parameters
    ----------
    s_m : distance [m], increasing
    elevation_m : raw elevation [m] (GPS, DEM)
    window_m : smoothing window [m]; GPS altitude noise of ~1-5 m needs 50-200 m
    polyorder : degree of the local fit

    Returns
    -------
    elevation_m, grade : smoothed elevation [m] and grade (rise/run) on ``s_m``
    """
    from scipy.signal import savgol_filter

    if not window_m > 0:
        raise InputError(
            "elevation smoothing window must be > 0 m",
            location="elevation_smooth_m",
            value=window_m,
        )
    s = np.asarray(s_m, dtype=np.float64)
    z = np.asarray(elevation_m, dtype=np.float64)
    length = float(s[-1] - s[0])
    d = np.diff(s)
    if (
        np.ptp(d) <= 1e-9 * d.mean()
    ):  # already uniform: no resampling (which would blur by h^2 z''/8)
        su = s
    else:
        h = max(min(float(np.median(d)), window_m / 10.0), 0.1)
        su = np.linspace(s[0], s[-1], max(int(np.ceil(length / h)) + 1, polyorder + 2))
    n = su.size
    h = su[1] - su[0]
    zu = np.interp(su, s, z)
    win = int(round(window_m / h)) | 1
    win = max(win, polyorder + 2 + (polyorder + 2 + 1) % 2)
    if win > n:
        win = n if n % 2 else n - 1
    if win <= polyorder:
        return z.copy(), np.gradient(z, s)
    zs = savgol_filter(zu, win, polyorder, mode="interp")
    gs = savgol_filter(zu, win, polyorder, deriv=1, delta=h, mode="interp")
    return np.interp(s, su, zs), np.interp(s, su, gs)


# --------------------------------------------------------------------------- CSV
def csv_column(df, c: str, path: Path) -> np.ndarray:
    """Column ``c`` of a route CSV as float64; the first non-finite cell is an InputError with its line."""
    import pandas as pd

    v = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        i = int(bad[0])
        raise InputError(
            "not a finite number", source=path, line=i + 2, location=c, value=df[c].iloc[i]
        )
    return v


def read_route_csv(
    path: Path, name: str | None = None, elevation_smooth_m: float | None = None
) -> Route:
    """Read a route CSV with a header row.

    Columns: ``s_m`` (required, strictly increasing); ``curvature_1pm`` or ``x_m`` and ``y_m``;
    ``elevation_m`` or ``grade`` (rise/run); ``speed_limit_mps`` or ``speed_limit_kmh``;
    optional ``stop_s`` (a cell with a value marks a stop at that row's ``s_m``, the value is
    the standstill time [s]); optional ``mu``: the road friction coefficient from that row to the
    next (absolute; an empty cell: the run's mu). Other columns are ignored. ``elevation_smooth_m``: smooth an
    ``elevation_m`` column over that window (:func:`smooth_elevation`; the raw column is kept as
    ``Route.elevation_raw_m``). A file with a time column (``time_s``, ``cycSecs``) and no
    ``s_m`` is a time-based drive cycle (:func:`~axlewise.road.cycles.read_time_cycle_csv`).
    """
    import pandas as pd

    path = Path(path)
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"malformed CSV: {str(exc).strip()}", source=path) from None
    df.columns = [str(c).strip().lstrip("\ufeff") for c in df.columns]
    cols = set(df.columns)
    if len(df) < 2:
        raise InputError(f"a route needs at least two rows of data, found {len(df)}", source=path)

    def need(*alternatives: tuple[str, ...]) -> tuple[str, ...]:
        for alt in alternatives:
            if all(c in cols for c in alt):
                return alt
        want = " or ".join("+".join(a) for a in alternatives)
        raise InputError(f"missing column: need {want}; found columns {sorted(cols)}", source=path)

    def column(c: str) -> np.ndarray:
        return csv_column(df, c, path)

    if "s_m" not in cols and cols & {"time_s", "cycSecs", "time_seconds", "t_s"}:
        from .cycles import read_time_cycle_csv

        return read_time_cycle_csv(path, df, name)  # a time-based cycle (FASTSim/ADVISOR style)
    need(("s_m",))
    s = column("s_m")
    d = np.diff(s)
    if np.any(d <= 0):
        i = int(np.flatnonzero(d <= 0)[0]) + 1
        raise InputError(
            f"s_m must increase strictly (previous row has {s[i - 1]:g})",
            source=path,
            line=i + 2,
            location="s_m",
            value=s[i],
        )
    s0 = s[0]
    s = s - s0
    geo = need(("curvature_1pm",), ("x_m", "y_m"))
    x = y = heading = None
    if geo == ("curvature_1pm",):
        kappa = column("curvature_1pm")
    else:
        x, y = column("x_m"), column("y_m")
        kappa, heading, _ = curvature_from_xy(s, x, y)
    vert = need(("elevation_m",), ("grade",))
    z_raw = None
    if vert == ("elevation_m",):
        z = column("elevation_m")
        if elevation_smooth_m is not None:
            z_raw = z
            z, grade = smooth_elevation(s, z, elevation_smooth_m)
        else:
            grade = np.gradient(z, s)
    else:
        grade = column("grade")
        if np.any(np.abs(grade) > 0.5):
            i = int(np.flatnonzero(np.abs(grade) > 0.5)[0])
            raise InputError(
                "grade is rise/run and must be within +-0.5 (a percentage?)",
                source=path,
                line=i + 2,
                location="grade",
                value=grade[i],
            )
        z = integrate_elevation(s, grade)
    sp = need(("speed_limit_mps",), ("speed_limit_kmh",))
    v = column(sp[0]) / (KMH_PER_MPS if sp[0] == "speed_limit_kmh" else 1.0)
    if np.any(v <= 0):
        i = int(np.flatnonzero(v <= 0)[0])
        raise InputError(
            "speed limit must be > 0 (mark standstills with stop_s)",
            source=path,
            line=i + 2,
            location=sp[0],
            value=v[i],
        )
    if sp[0] == "speed_limit_mps" and np.any(v > PLAUSIBLE_SPEED_LIMIT_MPS):
        i = int(np.argmax(v))
        warn_input(
            f"speed limit {v[i]:g} m/s is {KMH_PER_MPS * v[i]:.0f} km/h, above 130 km/h: km/h in an m/s column?",
            source=path,
            line=i + 2,
            location=sp[0],
        )
    warn_implausible(path, s, grade, kappa, line_of=lambda i: i + 2)
    stops_s = np.zeros(0)
    stops_t = np.zeros(0)
    if "stop_s" in cols:
        st = pd.to_numeric(df["stop_s"], errors="coerce").to_numpy(dtype=np.float64)
        raw_nonempty = df["stop_s"].notna().to_numpy()
        badmask = raw_nonempty & ~np.isfinite(st)
        if badmask.any():
            i = int(np.flatnonzero(badmask)[0])
            raise InputError(
                "stop duration must be a number of seconds",
                source=path,
                line=i + 2,
                location="stop_s",
                value=df["stop_s"].iloc[i],
            )
        m = np.isfinite(st)
        if np.any(st[m] < 0):
            i = int(np.flatnonzero(m & (st < 0))[0])
            raise InputError(
                "stop duration must be >= 0 s",
                source=path,
                line=i + 2,
                location="stop_s",
                value=st[i],
            )
        stops_s, stops_t = s[m], st[m]
    mu = None
    if "mu" in cols:
        from ..specs.sim import MU_MAX

        mu = pd.to_numeric(df["mu"], errors="coerce").to_numpy(dtype=np.float64)
        given = df["mu"].notna().to_numpy()
        bad = given & ~((mu > 0) & (mu <= MU_MAX))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(
                f"road friction must be a number in (0, {MU_MAX:g}] (leave the cell empty for the run's mu)",
                source=path,
                line=i + 2,
                location="mu",
                value=df["mu"].iloc[i],
            )
    return Route(
        name=name or path.stem,
        s_m=s,
        curvature_1pm=kappa,
        elevation_m=z,
        grade=grade,
        speed_limit_mps=v,
        stops_s_m=stops_s,
        stops_duration_s=stops_t,
        mu=mu,
        x_m=None if x is None else x - x[0],
        y_m=None if y is None else y - y[0],
        heading_rad=heading,
        source=str(path),
        elevation_raw_m=z_raw,
    )


# --------------------------------------------------------------------------- VECTO .vdri
def read_vdri_table(
    path: Path, first: str = "s"
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rows of a VECTO distance-based cycle: s [m], v [km/h], grad [%], stop [s].

    ``first="t"``: a time-based cycle ``<t>,<v>,<grad>``: t [s], v [km/h], grad [%], (unused).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file: {exc}", source=path) from None
    rows: list[tuple[float, float, float, float]] = []
    header_seen = False
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = [p.strip() for p in line.split(",")]
        if not header_seen:
            header_seen = True
            names = [p.strip("<> ").lower() for p in parts]
            if names[:2] != [first, "v"]:
                want = (
                    "distance-based header '<s>,<v>,<grad>,<stop>'"
                    if first == "s"
                    else "time-based header '<t>,<v>,<grad>'"
                )
                raise InputError(f"expected a VECTO {want}", source=path, line=n, value=raw.strip())
            continue
        if len(parts) < 2:
            raise InputError("expected at least s and v", source=path, line=n, value=raw.strip())
        try:
            vals = [float(p) if p else 0.0 for p in parts[:4]] + [0.0] * (4 - min(len(parts), 4))
        except ValueError:
            raise InputError("not a number", source=path, line=n, value=raw.strip()) from None
        if not all(np.isfinite(vals)):
            raise InputError("not a finite number", source=path, line=n, value=raw.strip())
        if rows and vals[0] < rows[-1][0]:
            raise InputError(
                f"distance decreases (previous row {rows[-1][0]:g} m)",
                source=path,
                line=n,
                value=vals[0],
            )
        if vals[1] < 0 or vals[3] < 0:
            raise InputError(
                "speed and stop time must be >= 0", source=path, line=n, value=raw.strip()
            )
        rows.append(tuple(vals[:4]))
    if len(rows) < 2:
        raise InputError("a cycle needs at least two rows", source=path)
    a = np.asarray(rows)
    return a[:, 0], a[:, 1], a[:, 2], a[:, 3]


def _vdri_is_time_based(path: Path) -> bool:
    """Whether the first non-comment line of a .vdri is a ``<t>,...`` header."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            for raw in fh:
                line = raw.split("#", 1)[0].strip()
                if line:
                    return line.split(",")[0].strip("<> ").lower() == "t"
    except (OSError, UnicodeDecodeError):
        return False  # read_vdri_table reports it
    return False


def read_vdri(path: Path, name: str | None = None, ds_m: float = 1.0) -> Route:
    """Import a VECTO distance-based cycle (``<s>,<v>,<grad>,<stop>``).

    VECTO's compressed cycles list a row only where a value changes; each value holds until
    the next row. A row with v = 0 is a stop at that distance for ``stop`` seconds; the speed
    limit there is the next non-zero target speed. Grade [%] is converted to rise/run and
    integrated exactly as a piecewise-constant function, so the elevation at every row
    equals the sum of grade x distance up to it. VECTO cycles carry no curvature (straight road).
    A time-based VECTO cycle (``<t>,<v>,<grad>``) is converted by :func:`~axlewise.road.cycles.time_cycle_route`.
    """
    path = Path(path)
    if _vdri_is_time_based(path):
        from .cycles import time_cycle_route

        t_rows, v_kmh, g_pct, _ = read_vdri_table(path, first="t")
        return time_cycle_route(
            t_rows,
            v_kmh / KMH_PER_MPS,
            grade=g_pct / 100.0,
            name=name or path.stem,
            source=str(path),
            ds_m=ds_m,
        )
    s_rows, v_rows, g_rows, stop_rows = read_vdri_table(path)
    s_rows = s_rows - s_rows[0]
    # drop zero-length rows (a stop row followed by a row at the same s)
    length = s_rows[-1]
    if length <= 0:
        raise InputError("cycle has zero length", source=path)
    # speed: v = 0 rows take the next non-zero value
    v_fill = v_rows.copy()
    nxt = 0.0
    for i in range(len(v_fill) - 1, -1, -1):
        if v_fill[i] > 0:
            nxt = v_fill[i]
        else:
            v_fill[i] = nxt
    if np.all(v_fill <= 0):
        raise InputError("cycle has no non-zero target speed", source=path)
    last = v_fill[v_fill > 0][-1]
    v_fill[v_fill <= 0] = last
    n = int(np.ceil(length / ds_m)) + 1
    s = np.linspace(0.0, length, n)
    idx = np.searchsorted(s_rows, s, side="right") - 1  # row in force at s (hold semantics)
    idx = np.clip(idx, 0, len(s_rows) - 1)
    grade = g_rows[idx] / 100.0
    # exact integral of the piecewise-constant grade, evaluated on the grid
    seg_len = np.diff(s_rows)
    z_rows = np.concatenate(([0.0], np.cumsum(g_rows[:-1] / 100.0 * seg_len)))
    z = z_rows[idx] + g_rows[idx] / 100.0 * (s - s_rows[idx])
    stop_mask = (v_rows == 0) | (stop_rows > 0)
    warn_implausible(path, s_rows, g_rows / 100.0)
    return Route(
        name=name or path.stem,
        s_m=s,
        curvature_1pm=np.zeros(n),
        elevation_m=z,
        grade=grade,
        speed_limit_mps=v_fill[idx] / KMH_PER_MPS,
        stops_s_m=s_rows[stop_mask],
        stops_duration_s=stop_rows[stop_mask],
        source=str(path),
        description="VECTO distance-based cycle (no curvature)",
    )


# --------------------------------------------------------------------------- GPX
def read_gpx(
    path: Path,
    name: str | None = None,
    speed_limit_kmh: float = 80.0,
    smooth_m: float = 40.0,
    elevation_smooth_m: float | None = None,
) -> Route:
    """Import a GPX track with elevation.

    Positions are projected to a local tangent plane at the first point (equirectangular,
    adequate for tracks of tens of km), distance is the cumulative 3-D-free (horizontal)
    length, curvature comes from the smoothed coordinates (:func:`curvature_from_xy`).
    GPX carries no speed limits, so ``speed_limit_kmh`` applies everywhere. Elevation is
    smoothed over distance by :func:`smooth_elevation` with a window of ``elevation_smooth_m``
    (default ``smooth_m``; 0 turns it off); the raw ``<ele>`` values are kept as
    ``Route.elevation_raw_m``.
    """
    import gpxpy
    import gpxpy.gpx

    path = Path(path)
    try:
        with path.open(encoding="utf-8") as fh:
            gpx = gpxpy.parse(fh)
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except (gpxpy.gpx.GPXException, ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"malformed GPX: {exc}", source=path) from None
    pts = [p for trk in gpx.tracks for seg in trk.segments for p in seg.points]
    if not pts:
        pts = [p for r in gpx.routes for p in r.points]
    if len(pts) < 3:
        raise InputError(f"a GPX track needs at least 3 points, found {len(pts)}", source=path)
    missing = [i for i, p in enumerate(pts) if p.elevation is None]
    if missing:
        raise InputError(
            f"GPX point {missing[0]} (of {len(pts)}) has no elevation (<ele>); a route needs elevation at every point",
            source=path,
            location="trkpt/ele",
        )
    lat = np.radians([p.latitude for p in pts])
    lon = np.radians([p.longitude for p in pts])
    ele = np.asarray([p.elevation for p in pts], dtype=np.float64)
    x = EARTH_RADIUS_M * np.cos(lat[0]) * (lon - lon[0])
    y = EARTH_RADIUS_M * (lat - lat[0])
    step = np.hypot(np.diff(x), np.diff(y))
    keep = np.concatenate(([True], step > 0.05))  # repeated fixes carry no geometry
    x, y, ele = x[keep], y[keep], ele[keep]
    s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))
    kappa, heading, _ = curvature_from_xy(s, x, y, smooth_m)
    if not speed_limit_kmh > 0:
        raise InputError(
            "speed limit must be > 0 km/h", location="speed_limit_kmh", value=speed_limit_kmh
        )
    # smooth elevation: GPS altitude is noisy and grade = dz/ds amplifies it (raw kept)
    win = smooth_m if elevation_smooth_m is None else elevation_smooth_m
    ele_s, grade = smooth_elevation(s, ele, win) if win > 0 else (ele, np.gradient(ele, s))
    warn_implausible(path, s)  # GPS curvature and grade are smoothed estimates: length only
    return Route(
        name=name or path.stem,
        s_m=s,
        curvature_1pm=kappa,
        elevation_m=ele_s,
        grade=grade,
        elevation_raw_m=ele,
        speed_limit_mps=np.full(s.size, speed_limit_kmh / KMH_PER_MPS),
        x_m=x,
        y_m=y,
        heading_rad=heading,
        source=str(path),
        description=f"GPX track ({speed_limit_kmh:g} km/h assumed)",
    )
