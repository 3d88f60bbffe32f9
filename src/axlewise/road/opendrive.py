"""OpenDRIVE (``.xodr``) import: the reference line of a chain of roads as a :class:`Route`.

What is read (ASAM OpenDRIVE 1.4-1.8):

* ``planView/geometry`` with ``line``, ``arc``, ``spiral`` (Euler clothoid, curvature linear in
  s), ``poly3`` and ``paramPoly3`` (``pRange="arcLength"`` or ``"normalized"``). Position,
  heading and curvature come from each primitive analytically (closed forms for line and arc;
  the clothoid and the cubic curves by Gauss-Legendre quadrature of their exact integrands,
  which is exact to rounding); nothing is differentiated from sampled points.
* ``elevationProfile/elevation``: z = a + b ds + c ds^2 + d ds^3 per record; grade is the
  analytic derivative.
* lane ``<speed>`` records of the driving lanes on the side of travel (right-hand traffic: lanes
  with negative ids drive along the reference line; ``rule="LHT"`` swaps the sides), falling back
  to the road-type ``<speed>``; "no limit" (``max="no limit"``, ``"undefined"`` or a negative
  value) and missing records take ``speed_limit_kmh``.
* links (``road/link/predecessor|successor``) and ``junction/connection`` to chain roads.

Not used: lane offsets and widths (the route is the reference line), ``lateralProfile``
(superelevation and crossfall: the :class:`Route` has no slot for them), objects and signals.

The XML is read with the standard-library expat parser; a document type declaration (and so
any entity, internal or external) is refused, which rules out entity expansion attacks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

import numpy as np

from ..errors import InputError, warn_input
from ..units import KMH_PER_MPS
from .route import Route

#: Gauss-Legendre nodes and weights on [0, 1] (10 points: exact for polynomials of degree 19)
_GL_X, _GL_W = np.polynomial.legendre.leggauss(10)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W
#: largest heading change [rad] inside one quadrature interval (the rule's error is ~(0.5)^20/20!)
_MAX_TURN_PER_INTERVAL_RAD = 0.5
_SPEED_UNITS = {"m/s": 1.0, "km/h": 1 / KMH_PER_MPS, "mph": 0.44704}
DRIVING_LANE_TYPES = frozenset({"driving"})


# --------------------------------------------------------------------------- safe XML
@dataclass
class Node:
    """An XML element with the line it starts on."""

    tag: str
    attrib: dict[str, str]
    line: int
    children: list[Node] = field(default_factory=list)

    def find(self, tag: str) -> Node | None:
        return next((c for c in self.children if c.tag == tag), None)

    def findall(self, tag: str) -> list[Node]:
        return [c for c in self.children if c.tag == tag]


def parse_xml(path: Path) -> Node:
    """Parse ``path`` into :class:`Node` s; refuse DOCTYPE and entity declarations.

    Raises
    ------
    InputError
        Malformed XML, or a DOCTYPE/ENTITY (with its line).
    """
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", source=path) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc}", source=path) from None
    p = expat.ParserCreate()
    stack: list[Node] = []
    root: list[Node] = []

    def refuse(*_args) -> None:
        raise InputError(
            "DOCTYPE and ENTITY declarations are not allowed in OpenDRIVE files (entity expansion is refused)",
            source=path,
            line=p.CurrentLineNumber,
            location="<!DOCTYPE>",
        )

    def start(tag, attrib) -> None:
        node = Node(tag, dict(attrib), p.CurrentLineNumber)
        (stack[-1].children if stack else root).append(node)
        stack.append(node)

    def end(_tag) -> None:
        stack.pop()

    p.StartDoctypeDeclHandler = refuse
    p.EntityDeclHandler = refuse
    p.ExternalEntityRefHandler = refuse
    p.StartElementHandler = start
    p.EndElementHandler = end
    try:
        p.Parse(data, True)
    except expat.ExpatError as exc:
        raise InputError(
            f"malformed XML: {expat.errors.messages[exc.code]}", source=path, line=exc.lineno
        ) from None
    if not root or root[0].tag != "OpenDRIVE":
        raise InputError(
            f"not an OpenDRIVE file: the root element is <{root[0].tag if root else ''}>, not <OpenDRIVE>",
            source=path,
            line=root[0].line if root else None,
        )
    return root[0]


def _num(node: Node, name: str, path: Path, default: float | None = None) -> float:
    raw = node.attrib.get(name)
    if raw is None:
        if default is None:
            raise InputError(
                f"<{node.tag}> needs the attribute {name}",
                source=path,
                line=node.line,
                location=f"{node.tag}@{name}",
            )
        return default
    try:
        v = float(raw)
    except ValueError:
        raise InputError(
            "not a number", source=path, line=node.line, location=f"{node.tag}@{name}", value=raw
        ) from None
    if not math.isfinite(v):
        raise InputError(
            "not a finite number",
            source=path,
            line=node.line,
            location=f"{node.tag}@{name}",
            value=raw,
        )
    return v


# --------------------------------------------------------------------------- quadrature helpers
def _gl_integral(f, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """int_a^b f(t) dt per interval by 10-point Gauss-Legendre (vectorised over intervals)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    h = b - a
    t = a[..., None] + h[..., None] * _GL_X
    return h * (f(t) @ _GL_W)


def _fine_grid(offsets: np.ndarray, length: float, n_min: int) -> tuple[np.ndarray, np.ndarray]:
    """Union of ``offsets`` and a uniform grid of ``n_min`` intervals; index of each offset in it."""
    grid = np.union1d(offsets, np.linspace(0.0, length, n_min + 1))
    return grid, np.searchsorted(grid, offsets)


# --------------------------------------------------------------------------- plan-view primitives
@dataclass(frozen=True)
class Geometry:
    """One ``planView/geometry`` record.

    ``kind`` is ``line``, ``arc``, ``spiral``, ``poly3`` or ``paramPoly3``; ``params`` its
    coefficients: arc ``(k,)``; spiral ``(k0, k1)``; poly3 ``(a, b, c, d)``; paramPoly3
    ``(aU, bU, cU, dU, aV, bV, cV, dV, p_end)`` with p_end = length (arcLength) or 1 (normalized).
    """

    s0_m: float
    x0_m: float
    y0_m: float
    heading0_rad: float
    length_m: float
    kind: str
    params: tuple[float, ...]
    line: int = 0

    def evaluate(self, ds_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, heading and curvature at offsets ``ds_m`` in [0, length] along the piece.

        Returns
        -------
        x_m, y_m, heading_rad, curvature_1pm : world position [m], heading [rad] (not wrapped)
            and curvature [1/m], left turn positive.
        """
        ds = np.asarray(ds_m, dtype=np.float64)
        if self.kind == "line":
            xl, yl, hl, kl = ds, np.zeros_like(ds), np.zeros_like(ds), np.zeros_like(ds)
        elif self.kind == "arc":
            xl, yl, hl, kl = arc_local(ds, self.params[0])
        elif self.kind == "spiral":
            xl, yl, hl, kl = spiral_local(ds, self.params[0], self.params[1], self.length_m)
        elif self.kind == "poly3":
            a, b, c, d = self.params
            xl, yl, hl, kl = param_cubic_local(
                ds, (0.0, 1.0, 0.0, 0.0), (a, b, c, d), None, self.length_m
            )
        else:
            xl, yl, hl, kl = param_cubic_local(
                ds, self.params[0:4], self.params[4:8], self.params[8], self.length_m
            )
        c0, s0 = math.cos(self.heading0_rad), math.sin(self.heading0_rad)
        return (
            self.x0_m + c0 * xl - s0 * yl,
            self.y0_m + s0 * xl + c0 * yl,
            self.heading0_rad + hl,
            kl,
        )


def arc_local(ds: np.ndarray, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Circular arc of curvature ``k`` [1/m] from the origin along +x, in closed form.

    x = sin(k s)/k, y = (1 - cos(k s))/k, heading = k s (the line when k = 0).
    """
    if k == 0.0:
        return ds, np.zeros_like(ds), np.zeros_like(ds), np.zeros_like(ds)
    h = k * ds
    if abs(k) * float(np.max(np.abs(ds), initial=0.0)) < 1e-8:
        # nearly straight (|h| < 1e-8): Taylor terms, error < 1e-25 s; sin(h)/k is wrong for a subnormal k
        return ds - k * k * ds**3 / 6.0, 0.5 * k * ds * ds, h, np.full_like(ds, k)
    # (1 - cos h)/k = 2 sin^2(h/2)/k: no cancellation for small h
    return np.sin(h) / k, 2.0 * np.sin(0.5 * h) ** 2 / k, h, np.full_like(ds, k)


def spiral_local(
    ds: np.ndarray, k0: float, k1: float, length: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Euler clothoid, curvature k0 -> k1 [1/m] linearly over ``length`` [m], from the origin along +x.

    heading psi(s) = k0 s + c s^2/2 with c = (k1 - k0)/length (exact); x = int cos psi ds,
    y = int sin psi ds by Gauss-Legendre on intervals turning at most 0.5 rad (exact to rounding;
    the Fresnel-integral form loses digits to cancellation when c is small).
    """
    c = (k1 - k0) / length if length > 0 else 0.0
    if c == 0.0:
        return arc_local(ds, k0)
    kmax = max(abs(k0), abs(k1))
    n = max(1, int(math.ceil(kmax * length / _MAX_TURN_PER_INTERVAL_RAD)))
    grid, idx = _fine_grid(ds, length, n)

    def psi(t):
        return k0 * t + 0.5 * c * t * t

    dx = _gl_integral(lambda t: np.cos(psi(t)), grid[:-1], grid[1:])
    dy = _gl_integral(lambda t: np.sin(psi(t)), grid[:-1], grid[1:])
    x = np.concatenate(([0.0], np.cumsum(dx)))[idx]
    y = np.concatenate(([0.0], np.cumsum(dy)))[idx]
    return x, y, psi(ds), k0 + c * ds


def _cubic(coef: Sequence[float], p):
    a, b, c, d = coef
    return a + p * (b + p * (c + p * d))


def _cubic_d1(coef: Sequence[float], p):
    _, b, c, d = coef
    return b + p * (2.0 * c + 3.0 * d * p)


def _cubic_d2(coef: Sequence[float], p):
    _, _, c, d = coef
    return 2.0 * c + 6.0 * d * p


def param_cubic_length(cu: Sequence[float], cv: Sequence[float], p_end: float) -> float:
    """True arc length [m] of the cubic curve (u(p), v(p)) over p in [0, p_end] (Gauss-Legendre)."""
    grid = np.linspace(0.0, p_end, 257)
    return float(
        np.sum(
            _gl_integral(
                lambda p: np.hypot(_cubic_d1(cu, p), _cubic_d1(cv, p)), grid[:-1], grid[1:]
            )
        )
    )


def param_cubic_local(
    ds: np.ndarray, cu: Sequence[float], cv: Sequence[float], p_end: float | None, length: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A cubic curve (u(p), v(p)) sampled at arc-length offsets ``ds`` [m].

    ``p_end=None`` (poly3: u = p): the curve ends where its arc length reaches ``length``.
    Otherwise (paramPoly3) the curve runs p in [0, p_end] and its true arc length is scaled onto
    [0, length], so s follows arc length however the polynomial is parameterised. Arc length
    S(p) = int |r'(p)| dp by Gauss-Legendre; p(s) by Newton's method on S(p) = s. Heading
    atan2(v', u'), curvature (u'v'' - v'u'')/|r'|^3, both exact at the solved p.
    """

    def speed(p):
        return np.hypot(_cubic_d1(cu, p), _cubic_d1(cv, p))

    # poly3: S(u) >= u, so the end lies in u <= length
    p_hi = length if p_end is None else p_end
    n = max(16, int(math.ceil(length / 2.0)))
    grid = np.linspace(0.0, p_hi, n + 1)
    s_grid = np.concatenate(([0.0], np.cumsum(_gl_integral(speed, grid[:-1], grid[1:]))))
    if p_end is None:
        if s_grid[-1] < length * (1 - 1e-12):
            raise InputError("poly3 does not reach its length")  # unreachable: S(u) >= u
        scale = 1.0
    else:
        if not s_grid[-1] > 0:
            raise InputError("paramPoly3 has zero length (u and v constant)")
        scale = length / s_grid[-1]
    target = np.asarray(ds, dtype=np.float64) / scale  # arc length on the curve itself

    def arclen(p):
        j = np.clip(np.searchsorted(grid, p, side="right") - 1, 0, n - 1)
        return s_grid[j] + _gl_integral(speed, grid[j], p)

    p = np.interp(target, s_grid, grid)
    for _ in range(30):
        step = (arclen(p) - target) / np.maximum(speed(p), 1e-300)
        p = p - step
        if np.all(np.abs(step) <= 1e-13 * max(p_hi, 1.0)):
            break
    du, dv = _cubic_d1(cu, p), _cubic_d1(cv, p)
    ddu, ddv = _cubic_d2(cu, p), _cubic_d2(cv, p)
    sp = np.hypot(du, dv)
    heading = np.arctan2(dv, du)
    kappa = (du * ddv - dv * ddu) / np.maximum(sp, 1e-300) ** 3
    return _cubic(cu, p), _cubic(cv, p), heading, kappa


# --------------------------------------------------------------------------- roads
@dataclass
class Road:
    """One ``<road>``: plan view, elevation, speed and links."""

    id: str
    length_m: float
    junction: str
    line: int
    geometries: list[Geometry]
    elevation: list[tuple[float, float, float, float, float]]  # (s, a, b, c, d)
    lane_sections: list[Node]
    type_speeds: list[tuple[float, float | None]]  # (s, speed [m/s] or None for no limit)
    predecessor: Node | None
    successor: Node | None
    lht: bool = False

    def has_driving_lane(self, forward: bool) -> bool:
        """A driving lane on the side that travels with (``forward``) or against the reference line."""
        side = self._side(forward)
        return any(
            ln.attrib.get("type") in DRIVING_LANE_TYPES
            for sec in self.lane_sections
            for ln in self._lanes(sec, side)
        )

    def _side(self, forward: bool) -> str:
        return "right" if forward != self.lht else "left"

    @staticmethod
    def _lanes(section: Node, side: str) -> list[Node]:
        node = section.find(side)
        return node.findall("lane") if node is not None else []

    def speed_limit(
        self, s: np.ndarray, forward: bool, path: Path, default_mps: float
    ) -> np.ndarray:
        """Speed limit [m/s] at road coordinates ``s`` for the direction of travel.

        Lane records of the driving lanes on the travelled side (the highest in force where lanes
        differ), else the road-type record, else ``default_mps``; "no limit" -> ``default_mps``.
        """
        out = np.full(s.shape, np.nan)
        # road type records
        for i, (s0, v) in enumerate(self.type_speeds):
            s1 = self.type_speeds[i + 1][0] if i + 1 < len(self.type_speeds) else np.inf
            m = (s >= s0) & (s < s1) if i else (s < s1)
            out[m] = default_mps if v is None else v
        side = self._side(forward)
        starts = [_num(sec, "s", path) for sec in self.lane_sections]
        lane_v = np.full(s.shape, np.nan)
        for i, sec in enumerate(self.lane_sections):
            s0 = starts[i]
            s1 = starts[i + 1] if i + 1 < len(starts) else np.inf
            in_sec = (s >= s0) & (s < s1) if i else (s < s1)
            for ln in self._lanes(sec, side):
                if ln.attrib.get("type") not in DRIVING_LANE_TYPES:
                    continue
                recs = sorted(
                    (_num(r, "sOffset", path, 0.0), _lane_speed(r, path, default_mps))
                    for r in ln.findall("speed")
                )
                for j, (off, v) in enumerate(recs):
                    off1 = recs[j + 1][0] if j + 1 < len(recs) else np.inf
                    m = in_sec & (s >= s0 + off if j else True) & (s < s0 + off1)
                    lane_v[m] = np.fmax(lane_v[m], v)
        out = np.where(np.isfinite(lane_v), lane_v, out)
        return np.where(np.isfinite(out), out, default_mps)


def _speed_value(node: Node, path: Path) -> float | None:
    """A ``<speed max unit>`` in m/s; None for "no limit"/"undefined"/negative."""
    raw = node.attrib.get("max", "").strip()
    if raw.lower() in ("no limit", "undefined", ""):
        return None
    v = _num(node, "max", path)
    if v <= 0:
        return None
    unit = node.attrib.get("unit", "m/s").strip()
    if unit not in _SPEED_UNITS:
        raise InputError(
            f"unknown speed unit; use one of {sorted(_SPEED_UNITS)}",
            source=path,
            line=node.line,
            location="speed@unit",
            value=unit,
        )
    return v * _SPEED_UNITS[unit]


def _lane_speed(node: Node, path: Path, default_mps: float) -> float:
    v = _speed_value(node, path)
    return default_mps if v is None else v


_PRIMITIVES = ("line", "arc", "spiral", "poly3", "paramPoly3")


def _read_geometry(g: Node, path: Path, road_id: str) -> Geometry | None:
    where = f"road {road_id} planView/geometry"
    length = _num(g, "length", path)
    if length < 0:
        raise InputError(
            "geometry length must be >= 0",
            source=path,
            line=g.line,
            location=f"{where}@length",
            value=length,
        )
    kids = [c for c in g.children]
    if len(kids) != 1:
        raise InputError(
            f"a <geometry> holds exactly one of {', '.join(_PRIMITIVES)}; found {len(kids)} elements",
            source=path,
            line=g.line,
            location=where,
        )
    prim = kids[0]
    if prim.tag not in _PRIMITIVES:
        raise InputError(
            f"unknown plan-view primitive <{prim.tag}>; allowed: {', '.join(_PRIMITIVES)}",
            source=path,
            line=prim.line,
            location=where,
            value=prim.tag,
        )
    if length == 0:
        return None
    if prim.tag == "line":
        params: tuple[float, ...] = ()
    elif prim.tag == "arc":
        params = (_num(prim, "curvature", path),)
    elif prim.tag == "spiral":
        params = (_num(prim, "curvStart", path), _num(prim, "curvEnd", path))
    elif prim.tag == "poly3":
        params = tuple(_num(prim, k, path) for k in "abcd")
    else:
        pr = prim.attrib.get("pRange", "normalized")
        if pr not in ("arcLength", "normalized"):
            raise InputError(
                "pRange must be arcLength or normalized",
                source=path,
                line=prim.line,
                location=f"{where}/paramPoly3@pRange",
                value=pr,
            )
        params = tuple(_num(prim, k + ax, path) for ax in "UV" for k in "abcd") + (
            length if pr == "arcLength" else 1.0,
        )
    return Geometry(
        _num(g, "s", path),
        _num(g, "x", path),
        _num(g, "y", path),
        _num(g, "hdg", path),
        length,
        prim.tag,
        params,
        g.line,
    )


def _read_road(r: Node, path: Path) -> Road:
    rid = r.attrib.get("id")
    if rid is None:
        raise InputError("<road> needs an id", source=path, line=r.line, location="road@id")
    length = _num(r, "length", path)
    if length <= 0:
        raise InputError(
            "road length must be > 0",
            source=path,
            line=r.line,
            location=f"road {rid}@length",
            value=length,
        )
    pv = r.find("planView")
    geoms_raw = pv.findall("geometry") if pv is not None else []
    if not geoms_raw:
        raise InputError(
            f"road {rid} has no plan-view geometry (<planView><geometry>)",
            source=path,
            line=(pv or r).line,
            location=f"road {rid}/planView",
        )
    geoms = []
    for g in geoms_raw:
        geo = _read_geometry(g, path, rid)
        if geo is None:
            continue
        if geo.s0_m >= length - 1e-6:
            warn_input(
                f"road {rid}: a {geo.kind} starts at s = {geo.s0_m:.6g} m, at or past the road's length "
                f"{length:.6g} m; ignored",
                source=path,
                line=geo.line,
                location=f"road {rid} planView/geometry",
            )
            continue
        geoms.append(geo)
    geoms.sort(key=lambda g: g.s0_m)
    if not geoms:
        raise InputError(
            f"road {rid} has no plan-view geometry of non-zero length",
            source=path,
            line=r.line,
            location=f"road {rid}/planView",
        )
    if geoms[0].s0_m > 1e-6:
        raise InputError(
            "the first geometry must start at s = 0",
            source=path,
            line=geoms[0].line,
            location=f"road {rid} planView/geometry@s",
            value=geoms[0].s0_m,
        )
    for a, b in zip(geoms, geoms[1:], strict=False):
        gap = b.s0_m - (a.s0_m + a.length_m)
        if abs(gap) > 1e-3:
            raise InputError(
                f"geometry starts at s = {b.s0_m:.6g} m but the one before ends at {a.s0_m + a.length_m:.6g} m",
                source=path,
                line=b.line,
                location=f"road {rid} planView/geometry@s",
                value=b.s0_m,
            )
    for g in geoms:
        if g.kind == "paramPoly3":
            true_len = param_cubic_length(g.params[0:4], g.params[4:8], g.params[8])
            if abs(true_len - g.length_m) > 1e-3 * g.length_m:
                warn_input(
                    f"road {rid}: the paramPoly3 curve is {true_len:.6g} m long, its record says {g.length_m:.6g} m; "
                    "s is scaled onto the record's length",
                    source=path,
                    line=g.line,
                    location=f"road {rid} planView/geometry@length",
                )
    for a, b in zip(geoms, geoms[1:], strict=False):
        xe, ye, _, _ = a.evaluate(np.array([a.length_m]))
        miss = math.hypot(float(xe[0]) - b.x0_m, float(ye[0]) - b.y0_m)
        if miss > 0.05:
            warn_input(
                f"road {rid}: a {b.kind} starts {miss:.3f} m from the end of the {a.kind} before it",
                source=path,
                line=b.line,
                location=f"road {rid} planView/geometry",
            )
    end = geoms[-1].s0_m + geoms[-1].length_m
    if abs(end - length) > 1e-3 * max(1.0, length) and end < length:
        warn_input(
            f"road {rid}: plan view ends at {end:.6g} m, the road's length is {length:.6g} m; using {end:.6g} m",
            source=path,
            line=r.line,
            location=f"road {rid}@length",
        )
        length = end
    elev = []
    ep = r.find("elevationProfile")
    for e in ep.findall("elevation") if ep is not None else []:
        elev.append((_num(e, "s", path), *(_num(e, k, path) for k in "abcd")))
    elev.sort()
    lanes = r.find("lanes")
    sections = sorted(
        lanes.findall("laneSection") if lanes is not None else [], key=lambda n: _num(n, "s", path)
    )
    type_speeds = []
    for t in r.findall("type"):
        sp = t.find("speed")
        if sp is not None:
            type_speeds.append((_num(t, "s", path), _speed_value(sp, path)))
    type_speeds.sort(key=lambda x: x[0])
    link = r.find("link")
    return Road(
        rid,
        length,
        r.attrib.get("junction", "-1"),
        r.line,
        geoms,
        elev,
        sections,
        type_speeds,
        link.find("predecessor") if link is not None else None,
        link.find("successor") if link is not None else None,
        lht=r.attrib.get("rule", "RHT").upper() == "LHT",
    )


# --------------------------------------------------------------------------- network
@dataclass
class Network:
    """Roads and junctions of one OpenDRIVE file."""

    path: Path
    roads: dict[str, Road]
    junctions: dict[str, list[Node]]  # id -> connections
    junction_lines: dict[str, int]

    def next_roads(self, road: Road, forward: bool) -> list[tuple[str, bool]]:
        """``(road id, forward)`` reachable when leaving ``road`` at its end (forward) or start."""
        link = road.successor if forward else road.predecessor
        if link is None:
            return []
        etype = link.attrib.get("elementType", "road")
        eid = link.attrib.get("elementId")
        if etype == "road":
            return [(eid, link.attrib.get("contactPoint", "start") == "start")]
        out = []
        for c in self.junctions.get(eid, []):
            if c.attrib.get("incomingRoad") == road.id:
                out.append(
                    (
                        c.attrib.get("connectingRoad"),
                        c.attrib.get("contactPoint", "start") == "start",
                    )
                )
        return out

    def drivable(self, rid: str, forward: bool) -> bool:
        return self.roads[rid].has_driving_lane(forward)


def _check_links(net: Network) -> None:
    """Every link names an existing road or junction (else InputError at the link's line)."""
    path = net.path
    for road in net.roads.values():
        for link in (road.predecessor, road.successor):
            if link is None:
                continue
            etype = link.attrib.get("elementType", "road")
            eid = link.attrib.get("elementId")
            where = f"road {road.id} link/{link.tag}"
            if etype not in ("road", "junction"):
                raise InputError(
                    "elementType must be road or junction",
                    source=path,
                    line=link.line,
                    location=where,
                    value=etype,
                )
            if etype == "road":
                if eid not in net.roads:
                    raise InputError(
                        f"broken link: no road with id {eid!r}",
                        source=path,
                        line=link.line,
                        location=where,
                        value=eid,
                    )
                cp = link.attrib.get("contactPoint")
                if cp not in ("start", "end"):
                    raise InputError(
                        "a link to a road needs contactPoint start or end",
                        source=path,
                        line=link.line,
                        location=f"{where}@contactPoint",
                        value=cp,
                    )
            elif eid not in net.junctions:
                raise InputError(
                    f"broken link: no junction with id {eid!r}",
                    source=path,
                    line=link.line,
                    location=where,
                    value=eid,
                )
    for jid, conns in net.junctions.items():
        for c in conns:
            for attr in ("incomingRoad", "connectingRoad"):
                if c.attrib.get(attr) not in net.roads:
                    raise InputError(
                        f"broken link: junction {jid} connection names no existing road",
                        source=path,
                        line=c.line,
                        location=f"junction {jid} connection@{attr}",
                        value=c.attrib.get(attr),
                    )
            if c.attrib.get("contactPoint", "start") not in ("start", "end"):
                raise InputError(
                    "contactPoint must be start or end",
                    source=path,
                    line=c.line,
                    location=f"junction {jid} connection@contactPoint",
                    value=c.attrib.get("contactPoint"),
                )


def read_network(path: Path) -> Network:
    """Parse and check an OpenDRIVE file (roads, links, junctions)."""
    path = Path(path)
    root = parse_xml(path)
    roads: dict[str, Road] = {}
    for r in root.findall("road"):
        road = _read_road(r, path)
        if road.id in roads:
            raise InputError(
                f"duplicate road id {road.id!r}",
                source=path,
                line=r.line,
                location="road@id",
                value=road.id,
            )
        roads[road.id] = road
    if not roads:
        raise InputError("the file has no <road>", source=path)
    junctions = {j.attrib.get("id"): j.findall("connection") for j in root.findall("junction")}
    jlines = {j.attrib.get("id"): j.line for j in root.findall("junction")}
    net = Network(path, roads, junctions, jlines)
    _check_links(net)
    return net


def longest_chain(
    net: Network, start: tuple[str, bool] | None = None, budget: int = 200_000
) -> list[tuple[str, bool]]:
    """The longest chain of drivable roads (no road twice) through links and junctions.

    Depth-first over ``(road, direction)`` from every drivable start (or ``start``); after
    ``budget`` expansions the longest chain found so far is returned (longest simple path is
    NP-hard in general; road networks are small enough in practice).
    """
    best: list[tuple[str, bool]] = []
    best_len = -1.0
    count = 0
    starts = (
        [start]
        if start
        else [(rid, fwd) for rid in net.roads for fwd in (True, False) if net.drivable(rid, fwd)]
    )
    for st in starts:
        stack = [(st, [st], net.roads[st[0]].length_m)]
        while stack and count < budget:
            (rid, fwd), chain, length = stack.pop()
            count += 1
            if length > best_len + 1e-9:
                best, best_len = chain, length
            seen = {r for r, _ in chain}
            for nxt in net.next_roads(net.roads[rid], fwd):
                if nxt[0] not in seen and net.drivable(*nxt):
                    stack.append((nxt, chain + [nxt], length + net.roads[nxt[0]].length_m))
    return best


def parse_road_list(items: Sequence[str] | str, net: Network) -> list[tuple[str, bool | None]]:
    """``["12", "7-", "9+"]`` or ``"12,7-,9+"`` -> ``[(id, forward or None)]`` (None: follow the link)."""
    if isinstance(items, str):
        items = [t for t in items.split(",") if t.strip()]
    out: list[tuple[str, bool | None]] = []
    for raw in items:
        t = str(raw).strip()
        fwd: bool | None = None
        if t.endswith(("+", "-")):
            fwd = t.endswith("+")
            t = t[:-1].strip()
        if t not in net.roads:
            raise InputError(
                f"no road with id {t!r} in the file", source=net.path, location="roads", value=raw
            )
        out.append((t, fwd))
    if not out:
        raise InputError("the road list is empty", source=net.path, location="roads")
    return out


def resolve_chain(net: Network, roads: Sequence[tuple[str, bool | None]]) -> list[tuple[str, bool]]:
    """Check that each road follows the one before through a link or junction; fill directions."""
    first, fwd0 = roads[0]
    if fwd0 is None:
        nxt_ids = {roads[1][0]} if len(roads) > 1 else set()
        # the direction from which the next road is reached (forward when neither or both do)
        fwd0 = (
            not nxt_ids
            or any(r in nxt_ids for r, _ in net.next_roads(net.roads[first], True))
            or not any(r in nxt_ids for r, _ in net.next_roads(net.roads[first], False))
        )
    chain = [(first, fwd0)]
    for rid, fwd in roads[1:]:
        prev_id, prev_fwd = chain[-1]
        prev = net.roads[prev_id]
        options = [o for o in net.next_roads(prev, prev_fwd) if o[0] == rid]
        if not options or (fwd is not None and (rid, fwd) not in options):
            link = prev.successor if prev_fwd else prev.predecessor
            reach = (
                ", ".join(f"{r}{'+' if f else '-'}" for r, f in net.next_roads(prev, prev_fwd))
                or "nothing"
            )
            raise InputError(
                f"broken chain: road {rid}{'' if fwd is None else ('+' if fwd else '-')} does not follow road "
                f"{prev_id}{'+' if prev_fwd else '-'} (its {'successor' if prev_fwd else 'predecessor'} leads to {reach})",
                source=net.path,
                line=(link or prev).line,
                location="roads",
                value=rid,
            )
        chain.append(options[0] if fwd is None else (rid, fwd))
    return chain


# --------------------------------------------------------------------------- sampling
def sample_road(road: Road, ds_m: float) -> dict[str, np.ndarray]:
    """Road profiles at s = 0, ds, ..., length plus every geometry start (road coordinates)."""
    n = max(1, int(math.ceil(road.length_m / ds_m)))
    s = np.union1d(np.linspace(0.0, road.length_m, n + 1), [g.s0_m for g in road.geometries])
    s = s[s <= road.length_m]
    x = np.empty_like(s)
    y = np.empty_like(s)
    h = np.empty_like(s)
    k = np.empty_like(s)
    starts = np.array([g.s0_m for g in road.geometries])
    which = np.clip(
        np.searchsorted(starts, s, side="right") - 1, 0, len(starts) - 1
    )  # right-continuous at joints
    for i, g in enumerate(road.geometries):
        m = which == i
        if m.any():
            off = np.clip(s[m] - g.s0_m, 0.0, g.length_m)
            x[m], y[m], h[m], k[m] = g.evaluate(off)
    z = np.zeros_like(s)
    dz = np.zeros_like(s)
    if road.elevation:
        es = np.array([e[0] for e in road.elevation])
        j = np.clip(np.searchsorted(es, s, side="right") - 1, 0, len(es) - 1)
        coef = np.array([e[1:] for e in road.elevation])[j]
        t = s - es[j]
        z = coef[:, 0] + t * (coef[:, 1] + t * (coef[:, 2] + t * coef[:, 3]))
        dz = coef[:, 1] + t * (2 * coef[:, 2] + 3 * coef[:, 3] * t)
    return {"s": s, "x": x, "y": y, "heading": h, "kappa": k, "z": z, "grade": dz}


def chain_route(
    net: Network,
    chain: Sequence[tuple[str, bool]],
    *,
    ds_m: float = 1.0,
    speed_limit_kmh: float = 80.0,
    name: str | None = None,
) -> Route:
    """The route driving ``chain`` (road id, forward) end to end."""
    default = speed_limit_kmh / KMH_PER_MPS
    parts: dict[str, list[np.ndarray]] = {
        k: [] for k in ("s", "x", "y", "heading", "kappa", "z", "grade", "v")
    }
    offset = 0.0
    for rid, fwd in chain:
        road = net.roads[rid]
        p = sample_road(road, ds_m)
        v = road.speed_limit(p["s"], fwd, net.path, default)
        if not fwd:
            p = {
                "s": road.length_m - p["s"][::-1],
                "x": p["x"][::-1],
                "y": p["y"][::-1],
                "heading": p["heading"][::-1] + np.pi,
                "kappa": -p["kappa"][::-1],
                "z": p["z"][::-1],
                "grade": -p["grade"][::-1],
            }
            v = v[::-1]
        if parts["x"]:
            gap = math.hypot(p["x"][0] - parts["x"][-1][-1], p["y"][0] - parts["y"][-1][-1])
            if gap > 0.5:
                warn_input(
                    f"road {rid} starts {gap:.2f} m from the end of the road before it",
                    source=net.path,
                    line=road.line,
                    location=f"road {rid}",
                )
            # the joint sample belongs to the road that starts there
            for key in parts:
                parts[key][-1] = parts[key][-1][:-1]
        parts["s"].append(p["s"] + offset)
        for key in ("x", "y", "heading", "kappa", "z", "grade"):
            parts[key].append(p[key])
        parts["v"].append(v)
        offset += road.length_m
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    x0, y0 = cat["x"][0], cat["y"][0]
    ids = " ".join(f"{r}{'+' if f else '-'}" for r, f in chain)
    return Route(
        name=name or net.path.stem,
        s_m=cat["s"] - cat["s"][0],
        curvature_1pm=cat["kappa"],
        elevation_m=cat["z"],
        grade=cat["grade"],
        speed_limit_mps=cat["v"],
        x_m=cat["x"] - x0,
        y_m=cat["y"] - y0,
        heading_rad=np.unwrap(cat["heading"]),
        source=str(net.path),
        description=f"OpenDRIVE roads {ids} (reference line; origin x={x0:.3f} m, y={y0:.3f} m)",
    )


def read_opendrive(
    path: Path,
    name: str | None = None,
    *,
    roads: Sequence[str] | str | None = None,
    start_road: str | None = None,
    ds_m: float = 1.0,
    speed_limit_kmh: float = 80.0,
) -> Route:
    """Import an OpenDRIVE file as a route along a chain of roads.

    Parameters
    ----------
    path : the ``.xodr`` file
    roads : road ids in driving order, each optionally suffixed ``+`` (along the reference line)
        or ``-`` (against it), e.g. ``["2311000+", "17-"]``; the chain is checked against the
        links. Default: the longest chain of roads with driving lanes (:func:`longest_chain`).
    start_road : ``"id+"`` or ``"id-"``: the longest chain from that road in that direction.
    ds_m : sampling step [m] (every geometry start is also a sample)
    speed_limit_kmh : where the file gives no limit or says "no limit" [km/h]

    Raises
    ------
    InputError
        Malformed file or chain, naming the element and its line.
    """
    path = Path(path)
    if not ds_m > 0:
        raise InputError("sampling step must be > 0", location="ds_m", value=ds_m)
    if not speed_limit_kmh > 0:
        raise InputError(
            "speed limit must be > 0 km/h", location="speed_limit_kmh", value=speed_limit_kmh
        )
    net = read_network(path)
    if roads is not None and start_road is not None:
        raise InputError("give either roads or start_road, not both", source=path, location="roads")
    if roads is not None:
        chain = resolve_chain(net, parse_road_list(roads, net))
    elif start_road is not None:
        ((rid, fwd),) = parse_road_list([start_road], net)
        chain = longest_chain(net, (rid, True if fwd is None else fwd))
    else:
        chain = longest_chain(net)
        if not chain:
            raise InputError("no road with a driving lane in the file", source=path)
    return chain_route(net, chain, ds_m=ds_m, speed_limit_kmh=speed_limit_kmh, name=name)
