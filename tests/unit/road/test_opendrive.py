"""OpenDRIVE import: every plan-view primitive against closed forms, elevation, speeds, chains,
malformed files, and the A9 file of the shared data."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.special import fresnel

import axlewise as aw
from axlewise import cli
from axlewise.errors import InputError, InputWarning
from axlewise.road.opendrive import param_cubic_length, read_network, read_opendrive

LANES = """<lanes><laneSection s="0">
  <left><lane id="1" type="driving" level="false">{left}</lane></left>
  <center><lane id="0" type="none" level="false"/></center>
  <right><lane id="-1" type="driving" level="false">{right}</lane></right>
</laneSection></lanes>"""


def road(
    rid, geometries, *, length=None, link="", elevation="", lanes=None, junction="-1", extra=""
):
    """One <road> from (kind, length, attrs, x, y, hdg) geometry tuples laid end to end in s."""
    s = 0.0
    geo = []
    for kind, ln, attrs, x, y, hdg in geometries:
        geo.append(
            f'<geometry s="{s!r}" x="{x!r}" y="{y!r}" hdg="{hdg!r}" length="{ln!r}"><{kind} {attrs}/></geometry>'
        )
        s += ln
    total = s if length is None else length
    return (
        f'<road name="" length="{total!r}" id="{rid}" junction="{junction}">{extra}<link>{link}</link>'
        f"<planView>{''.join(geo)}</planView>"
        f"<elevationProfile>{elevation}</elevationProfile>"
        f"{LANES.format(left='', right='') if lanes is None else lanes}</road>"
    )


def xodr(
    tmp_path, *roads, junctions="", name="t.xodr", head='<?xml version="1.0" standalone="yes"?>\n'
):
    path = tmp_path / name
    path.write_text(
        f'{head}<OpenDRIVE><header revMajor="1" revMinor="6"/>\n'
        + "\n".join(roads)
        + junctions
        + "\n</OpenDRIVE>\n"
    )
    return path


H0 = 0.7  # start heading [rad] of the hand-written pieces
X0, Y0 = 0.0, 0.0


def _rot(xl, yl, h=H0):
    return X0 + math.cos(h) * xl - math.sin(h) * yl, Y0 + math.sin(h) * xl + math.cos(h) * yl


def _end(path):
    r = read_opendrive(path, ds_m=1.0)
    return r, r.x_m[-1], r.y_m[-1], r.heading_rad[-1], r.curvature_1pm[-1]


def _check(r, x, y, h, k, want_x, want_y, want_h, want_k, length):
    assert abs(x - want_x) < 1e-6 and abs(y - want_y) < 1e-6, (x - want_x, y - want_y)
    assert abs(h - want_h) < 1e-9, h - want_h
    assert k == pytest.approx(want_k, rel=1e-9, abs=1e-12)
    assert abs(r.length_m - length) <= 1e-9 * length


def test_line(tmp_path):
    L = 123.456
    r, x, y, h, k = _end(xodr(tmp_path, road(1, [("line", L, "", X0, Y0, H0)])))
    _check(r, x, y, h, k, *_rot(L, 0.0), H0, 0.0, L)
    np.testing.assert_array_equal(r.curvature_1pm, 0.0)


@pytest.mark.parametrize("kappa", [1 / 15.0, -1 / 250.0])
def test_arc(tmp_path, kappa):
    L = 80.0
    r, x, y, h, k = _end(
        xodr(tmp_path, road(1, [("arc", L, f'curvature="{kappa!r}"', X0, Y0, H0)]))
    )
    want_x = X0 + (math.sin(H0 + kappa * L) - math.sin(H0)) / kappa
    want_y = Y0 - (math.cos(H0 + kappa * L) - math.cos(H0)) / kappa
    _check(r, x, y, h, k, want_x, want_y, H0 + kappa * L, kappa, L)
    # every sample lies on the circle, heading k s everywhere
    cx, cy = X0 - math.sin(H0) / kappa, Y0 + math.cos(H0) / kappa
    np.testing.assert_allclose(np.hypot(r.x_m - cx, r.y_m - cy), 1 / abs(kappa), atol=1e-9)
    np.testing.assert_allclose(r.heading_rad, H0 + kappa * r.s_m, atol=1e-12)


@pytest.mark.parametrize("k1", [1 / 20.0, -1 / 60.0])
def test_spiral_from_straight_matches_fresnel(tmp_path, k1):
    """Clothoid from zero curvature: x = sqrt(pi/c) C(L sqrt(c/pi)), y = +-sqrt(pi/c) S(..)."""
    L = 90.0
    r, x, y, h, k = _end(
        xodr(tmp_path, road(1, [("spiral", L, f'curvStart="0" curvEnd="{k1!r}"', X0, Y0, H0)]))
    )
    c = abs(k1) / L
    fs, fc = fresnel(L * math.sqrt(c / math.pi))
    a = math.sqrt(math.pi / c)
    _check(r, x, y, h, k, *_rot(a * fc, math.copysign(a * fs, k1)), H0 + 0.5 * k1 * L, k1, L)


def test_spiral_between_curvatures_matches_quadrature(tmp_path):
    """k0 -> k1 both non-zero (an S-bend through an inflexion): independent adaptive quadrature."""
    L, k0, k1 = 150.0, 1 / 40.0, -1 / 25.0
    r, x, y, h, k = _end(
        xodr(tmp_path, road(1, [("spiral", L, f'curvStart="{k0!r}" curvEnd="{k1!r}"', X0, Y0, H0)]))
    )
    c = (k1 - k0) / L

    def psi(t):
        return k0 * t + 0.5 * c * t * t

    xl = quad(lambda t: math.cos(psi(t)), 0, L, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    yl = quad(lambda t: math.sin(psi(t)), 0, L, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    _check(r, x, y, h, k, *_rot(xl, yl), H0 + psi(L), k1, L)
    np.testing.assert_allclose(r.curvature_1pm, k0 + c * r.s_m, atol=1e-14)


def _parabola_arclength(c, u):
    """int_0^u sqrt(1 + (2 c t)^2) dt in closed form."""
    q = 2 * c * u
    return 0.5 * u * math.sqrt(1 + q * q) + math.asinh(q) / (4 * c)


def test_poly3_parabola(tmp_path):
    """v = c u^2: the end is where the closed-form arc length reaches the record's length."""
    L, c = 60.0, 0.004
    r, x, y, h, k = _end(
        xodr(tmp_path, road(1, [("poly3", L, f'a="0" b="0" c="{c!r}" d="0"', X0, Y0, H0)]))
    )
    u = brentq(lambda t: _parabola_arclength(c, t) - L, 0, L, xtol=1e-14)
    _check(
        r,
        x,
        y,
        h,
        k,
        *_rot(u, c * u * u),
        H0 + math.atan(2 * c * u),
        2 * c / (1 + (2 * c * u) ** 2) ** 1.5,
        L,
    )


@pytest.mark.parametrize("prange", ["arcLength", "normalized"])
def test_param_poly3_parabola(tmp_path, prange):
    """u = p, v = c p^2 over p in [0, P]: end point, heading and curvature of the parabola at u = P;
    s follows the true arc length scaled onto the record's length (here the exact one)."""
    c, P = 0.004, 50.0
    L = _parabola_arclength(c, P)
    if prange == "arcLength":
        # p in [0, L]: u = (P/L) p, v = c (P/L)^2 p^2
        f = P / L
        attrs = f'aU="0" bU="{f!r}" cU="0" dU="0" aV="0" bV="0" cV="{c * f * f!r}" dV="0" pRange="arcLength"'
    else:
        attrs = f'aU="0" bU="{P!r}" cU="0" dU="0" aV="0" bV="0" cV="{c * P * P!r}" dV="0" pRange="normalized"'
    r, x, y, h, k = _end(xodr(tmp_path, road(1, [("paramPoly3", L, attrs, X0, Y0, H0)])))
    _check(
        r,
        x,
        y,
        h,
        k,
        *_rot(P, c * P * P),
        H0 + math.atan(2 * c * P),
        2 * c / (1 + (2 * c * P) ** 2) ** 1.5,
        L,
    )
    # halfway along in s is halfway along in arc length
    i = int(np.argmin(np.abs(r.s_m - L / 2)))
    u_mid = brentq(lambda t: _parabola_arclength(c, t) - r.s_m[i], 0, P, xtol=1e-14)
    xm, ym = _rot(u_mid, c * u_mid * u_mid)
    assert abs(r.x_m[i] - xm) < 1e-6 and abs(r.y_m[i] - ym) < 1e-6


def test_pieces_chain_and_curvature_jumps_are_right_continuous(tmp_path):
    """line -> arc -> line: the arc's end feeds the next piece; the joint sample takes the new piece's curvature."""
    R = 30.0
    xa, ya = _rot(50.0, 0.0)
    ha = H0 + 40.0 / R
    xb = xa + (math.sin(ha) - math.sin(H0)) * R
    yb = ya - (math.cos(ha) - math.cos(H0)) * R
    p = xodr(
        tmp_path,
        road(
            1,
            [
                ("line", 50.0, "", X0, Y0, H0),
                ("arc", 40.0, f'curvature="{1 / R!r}"', xa, ya, H0),
                ("line", 30.0, "", xb, yb, ha),
            ],
        ),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)  # the pieces join: no gap warning
        r = read_opendrive(p)
    assert r.curvature_1pm[np.searchsorted(r.s_m, 50.0)] == pytest.approx(1 / R)
    assert r.curvature_1pm[np.searchsorted(r.s_m, 90.0)] == 0.0
    assert r.heading_rad[-1] == pytest.approx(ha, abs=1e-12)
    assert r.length_m == pytest.approx(120.0, rel=1e-12)


def test_elevation_cubics_and_analytic_grade(tmp_path):
    e = (
        '<elevation s="0" a="100" b="0.02" c="1e-4" d="-2e-6"/>'
        '<elevation s="40" a="101.024" b="0.018" c="0" d="0"/>'
    )
    r = read_opendrive(xodr(tmp_path, road(1, [("line", 100.0, "", 0.0, 0.0, 0.0)], elevation=e)))
    s = r.s_m
    z = np.where(s < 40, 100 + 0.02 * s + 1e-4 * s**2 - 2e-6 * s**3, 101.024 + 0.018 * (s - 40))
    g = np.where(s < 40, 0.02 + 2e-4 * s - 6e-6 * s**2, 0.018)
    np.testing.assert_allclose(r.elevation_m, z, atol=1e-12)
    np.testing.assert_allclose(r.grade, g, atol=1e-14)


def test_lane_speed_records(tmp_path):
    lanes = """<lanes>
      <laneSection s="0"><left><lane id="1" type="driving"><speed sOffset="0" max="70" unit="km/h"/></lane></left>
        <right><lane id="-1" type="driving"><speed sOffset="0" max="50" unit="km/h"/></lane>
               <lane id="-2" type="shoulder"><speed sOffset="0" max="90" unit="km/h"/></lane></right></laneSection>
      <laneSection s="50"><left><lane id="1" type="driving"/></left>
        <right><lane id="-1" type="driving"><speed sOffset="0" max="60" unit="km/h"/><speed sOffset="20" max="20" unit="mph"/></lane></right></laneSection>
      <laneSection s="100"><right><lane id="-1" type="driving"><speed sOffset="0" max="no limit"/></lane></right></laneSection>
    </lanes>"""
    p = xodr(
        tmp_path,
        road(
            1,
            [("line", 150.0, "", 0.0, 0.0, 0.0)],
            lanes=lanes,
            extra='<type s="0" type="rural"><speed max="25" unit="m/s"/></type>',
        ),
    )
    r = read_opendrive(p, speed_limit_kmh=77.0)
    v = r.at(np.array([10.0, 55.0, 80.0, 120.0]))["speed_limit_mps"]
    np.testing.assert_allclose(v, [50 / 3.6, 60 / 3.6, 20 * 0.44704, 77 / 3.6], rtol=1e-12)
    # backwards: the left lanes; the last sections have no left speed record -> the road type's 25 m/s
    back = read_opendrive(p, roads=["1-"])
    np.testing.assert_allclose(
        back.at(np.array([10.0, 140.0]))["speed_limit_mps"], [25.0, 70 / 3.6], rtol=1e-12
    )


def _junction_net(tmp_path):
    """Road 1 (100 m) -> junction 9 -> connecting road 5 (arc, 40 m) -> road 2 entered at its END
    (driven backwards, 200 m); or -> connecting road 6 (20 m) -> road 3 (50 m)."""
    R = 25.0
    x1, y1 = 100.0, 0.0
    h5 = 40.0 / R
    x5 = x1 + R * math.sin(h5)
    y5 = y1 + R * (1 - math.cos(h5))
    # road 2 runs towards the junction: it ends at (x5, y5) heading h5 + pi... we drive it backwards
    h2 = h5 + math.pi
    x2s, y2s = x5 - 200.0 * math.cos(h2), y5 - 200.0 * math.sin(h2)
    roads = [
        road(
            1,
            [("line", 100.0, "", 0.0, 0.0, 0.0)],
            link='<successor elementType="junction" elementId="9"/>',
        ),
        road(
            5,
            [("arc", 40.0, f'curvature="{1 / R!r}"', x1, y1, 0.0)],
            junction="9",
            link='<predecessor elementType="road" elementId="1" contactPoint="end"/>'
            '<successor elementType="road" elementId="2" contactPoint="end"/>',
        ),
        road(
            2,
            [("line", 200.0, "", x2s, y2s, h2)],
            link='<successor elementType="junction" elementId="9"/>',
        ),
        road(
            6,
            [("line", 20.0, "", x1, y1, 0.0)],
            junction="9",
            link='<predecessor elementType="road" elementId="1" contactPoint="end"/>'
            '<successor elementType="road" elementId="3" contactPoint="start"/>',
        ),
        road(
            3,
            [("line", 50.0, "", x1 + 20.0, y1, 0.0)],
            link='<predecessor elementType="junction" elementId="9"/>',
        ),
    ]
    junction = (
        '<junction id="9" name="j">'
        '<connection id="0" incomingRoad="1" connectingRoad="5" contactPoint="start"/>'
        '<connection id="1" incomingRoad="1" connectingRoad="6" contactPoint="start"/>'
        '<connection id="2" incomingRoad="2" connectingRoad="5" contactPoint="end"/>'
        "</junction>"
    )
    return xodr(tmp_path, *roads, junctions=junction), R


def test_longest_chain_through_a_junction(tmp_path):
    p, R = _junction_net(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", InputWarning)  # the roads meet end to start: no gap warnings
        r = read_opendrive(p)
    assert "roads 1+ 5+ 2-" in r.description or "roads 2+ 5- 1-" in r.description
    assert r.length_m == pytest.approx(340.0, rel=1e-12)
    # the arc of the connecting road turns by 40/R in either direction of travel
    assert abs(r.heading_rad[-1] - r.heading_rad[0]) == pytest.approx(40.0 / R, abs=1e-9)
    assert np.max(np.abs(r.curvature_1pm)) == pytest.approx(1 / R)


def test_explicit_road_list_and_start_road(tmp_path):
    p, _ = _junction_net(tmp_path)
    r = read_opendrive(p, roads="1,6,3")
    assert "roads 1+ 6+ 3+" in r.description and r.length_m == pytest.approx(170.0)
    r = read_opendrive(p, start_road="2+")
    assert "roads 2+ 5- 1-" in r.description
    with pytest.raises(InputError, match=r"broken chain: road 3 does not follow road 1\+"):
        read_opendrive(p, roads=["1", "3"])
    with pytest.raises(InputError, match="broken chain"):
        read_opendrive(p, roads=["1+", "5-"])
    with pytest.raises(InputError, match="no road with id '42'"):
        read_opendrive(p, roads=["42"])


MALFORMED = {
    "missing geometry": (
        '<road name="" length="10" id="1" junction="-1"><planView/></road>',
        r"t\.xodr:\d+, field 'road 1/planView': road 1 has no plan-view geometry",
    ),
    "negative length": (
        road(1, [("line", -5.0, "", 0.0, 0.0, 0.0)], length=10.0),
        r"t\.xodr:\d+, field 'road 1 planView/geometry@length': geometry length must be >= 0 \(got -5\.0\)",
    ),
    "unknown primitive": (
        road(1, [("clothoid", 10.0, "", 0.0, 0.0, 0.0)]),
        r"t\.xodr:\d+, field 'road 1 planView/geometry': unknown plan-view primitive <clothoid>",
    ),
    "broken link": (
        road(
            1,
            [("line", 10.0, "", 0.0, 0.0, 0.0)],
            link='<successor elementType="road" elementId="7" contactPoint="start"/>',
        ),
        r"t\.xodr:\d+, field 'road 1 link/successor': broken link: no road with id '7'",
    ),
    "bad number": (
        road(1, [("arc", 10.0, 'curvature="abc"', 0.0, 0.0, 0.0)]),
        r"t\.xodr:\d+, field 'arc@curvature': not a number",
    ),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_files_name_element_and_line(tmp_path, case):
    body, pattern = MALFORMED[case]
    p = xodr(tmp_path, body)
    with pytest.raises(InputError, match=pattern) as err:
        read_opendrive(p)
    # the line points at the element: it holds that element's tag
    lines = p.read_text().splitlines()
    assert err.value.line is not None and 1 <= err.value.line <= len(lines)


def test_entity_expansion_is_refused(tmp_path):
    head = (
        '<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
        ' <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">\n]>\n'
    )
    p = xodr(
        tmp_path,
        road(1, [("line", 10.0, "", 0.0, 0.0, 0.0)], extra="<userData>&lol2;</userData>"),
        head=head,
    )
    with pytest.raises(
        InputError,
        match=r"t\.xodr:2, field '<!DOCTYPE>': DOCTYPE and ENTITY declarations are not allowed",
    ):
        read_opendrive(p)


def test_external_entity_is_refused(tmp_path):
    head = '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n'
    p = xodr(
        tmp_path,
        road(1, [("line", 10.0, "", 0.0, 0.0, 0.0)], extra="<userData>&x;</userData>"),
        head=head,
    )
    with pytest.raises(InputError, match="DOCTYPE and ENTITY"):
        read_opendrive(p)


def test_malformed_xml_and_wrong_root(tmp_path):
    p = tmp_path / "bad.xodr"
    p.write_text("<OpenDRIVE><road></OpenDRIVE>")
    with pytest.raises(InputError, match=r"bad\.xodr:1: malformed XML: mismatched tag"):
        read_opendrive(p)
    p.write_text("<gpx/>")
    with pytest.raises(InputError, match="not an OpenDRIVE file"):
        read_opendrive(p)


def test_cli_exits_2_on_a_malformed_file(tmp_path, capsys):
    p = xodr(tmp_path, road(1, [("clothoid", 10.0, "", 0.0, 0.0, 0.0)]))
    assert cli.main(["show", "route", str(p)]) == 2
    err = capsys.readouterr().err
    assert "unknown plan-view primitive" in err and "Traceback" not in err


def test_load_route_dispatches_xodr(tmp_path):
    r = aw.load_route(xodr(tmp_path, road(1, [("line", 75.0, "", 0.0, 0.0, 0.0)])))
    assert r.length_m == pytest.approx(75.0) and r.speed_limit_mps[0] == pytest.approx(80 / 3.6)


# --------------------------------------------------------------------------- the A9 file
def _a9(shared_data):
    return shared_data / "roads" / "opendrive" / "A9_Garching_highway_north.xodr"


def test_a9_matches_its_own_records(shared_data):
    path = _a9(shared_data)
    text = path.read_text(encoding="utf-8-sig")
    with pytest.warns(InputWarning, match="at or past the road's length"):  # its stray 57 m line
        r = aw.load_route(path)
    road_len = float(re.search(r'<road [^>]*length="([^"]+)"', text).group(1))
    assert abs(r.length_m - road_len) <= 1e-9 * road_len
    # elevation: each record's a at its s, and the cubic in between
    recs = [
        tuple(map(float, m))
        for m in re.findall(
            r'<elevation s="([^"]+)" a="([^"]+)" b="([^"]+)" c="([^"]+)" d="([^"]+)"', text
        )
    ]
    assert len(recs) == 12
    for s0, a, b, c, d in recs:
        i = int(np.searchsorted(r.s_m, s0))
        t = r.s_m[i] - s0
        assert r.elevation_m[i] == pytest.approx(a + b * t + c * t * t + d * t**3, abs=1e-9)
        assert r.grade[i] == pytest.approx(b + 2 * c * t + 3 * d * t * t, abs=1e-12)
    # speed: every lane record says max="-1" (no limit): the fallback applies everywhere
    speeds = re.findall(r'<speed [^>]*max="([^"]+)"', text)
    assert speeds and set(speeds) == {"-1"}
    np.testing.assert_array_equal(r.speed_limit_mps, 80 / 3.6)
    # the four paramPoly3 pieces join their successors' records within 1e-6 m and 1e-9 rad
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        net = read_network(path)
    g = net.roads["2311000"].geometries
    assert [x.kind for x in g] == ["paramPoly3"] * 4
    for x in g:  # each curve's true arc length is its record's (so s is arc length)
        assert (
            abs(param_cubic_length(x.params[0:4], x.params[4:8], x.params[8]) - x.length_m) < 1e-6
        )
    for a, b in zip(g, g[1:], strict=False):
        x, y, h, _ = a.evaluate(np.array([a.length_m]))
        assert math.hypot(x[0] - b.x0_m, y[0] - b.y0_m) < 1e-6
        assert abs(h[0] - b.heading0_rad) < 1e-9
    # a straight motorway: curvature radius > 100 km, grade below 1 %
    assert np.max(np.abs(r.curvature_1pm)) < 1e-5 and np.max(np.abs(r.grade)) < 0.01


@pytest.mark.slow
def test_a9_closed_loop_smoke(shared_data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputWarning)
        res = aw.simulate("rigid-4x4", _a9(shared_data), "plm")
    assert res.metadata["stop_reason"] == "distance"
    assert res.metadata["stop_distance_m"] == pytest.approx(1724.447, abs=2.0)


def test_route_definition_beside_the_file_picks_the_roads(tmp_path):
    p, _ = _junction_net(tmp_path)
    d = tmp_path / "via6.toml"
    d.write_text(
        f'name = "via6"\nkind = "file"\nfile = "{p.name}"\nroads = ["1", "6+", "3"]\nspeed_limit_kmh = 40\n'
    )
    r = aw.load_route(d)
    assert r.name == "via6" and "roads 1+ 6+ 3+" in r.description
    np.testing.assert_allclose(r.speed_limit_mps, 40 / 3.6)
    d.write_text(
        f'name = "x"\nkind = "file"\nfile = "{p.name}"\nroads = ["1"]\nstart_road = "1+"\n'
    )
    with pytest.raises(InputError, match="either roads or start_road"):
        aw.load_route(d)
    csv = tmp_path / "r.csv"
    csv.write_text("s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,50\n100,0,0,50\n")
    d.write_text('name = "x"\nkind = "file"\nfile = "r.csv"\nroads = ["1"]\n')
    with pytest.raises(InputError, match=r"roads applies to OpenDRIVE \(\.xodr\) files only"):
        aw.load_route(d)


# --------------------------------------------------------------------------- properties
from hypothesis import example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from axlewise.road.opendrive import Geometry  # noqa: E402


@settings(max_examples=40, deadline=None)
@given(
    k0=st.floats(-0.08, 0.08),
    k1=st.floats(-0.08, 0.08),
    L=st.floats(1.0, 400.0),
    h=st.floats(-3.1, 3.1),
)
@example(
    k0=5e-324, k1=0.0, L=2.5, h=0.0
)  # a subnormal curvature (c underflows to 0): once 0.5 m off
def test_spiral_matches_quadrature_for_any_curvatures(k0, k1, L, h):
    g = Geometry(0.0, 10.0, -5.0, h, L, "spiral", (k0, k1))
    x, y, hd, k = g.evaluate(np.array([0.0, L]))
    c = (k1 - k0) / L

    def psi(t):
        return h + k0 * t + 0.5 * c * t * t

    xe = 10.0 + quad(lambda t: math.cos(psi(t)), 0, L, epsabs=1e-11, epsrel=1e-12, limit=400)[0]
    ye = -5.0 + quad(lambda t: math.sin(psi(t)), 0, L, epsabs=1e-11, epsrel=1e-12, limit=400)[0]
    assert abs(x[1] - xe) < 1e-6 and abs(y[1] - ye) < 1e-6
    assert abs(hd[1] - psi(L)) < 1e-9 and k[1] == pytest.approx(k1, abs=1e-12)
    assert x[0] == 10.0 and y[0] == -5.0


@settings(max_examples=30, deadline=None)
@example(bu=0.5, cu=-0.001953125, cv=0.0, dv=4.5656243033416157e-07, L=91.0, normalized=False)
@given(
    bu=st.floats(0.5, 1.5),
    cu=st.floats(-2e-3, 2e-3),
    cv=st.floats(-5e-3, 5e-3),
    dv=st.floats(-2e-5, 2e-5),
    L=st.floats(10.0, 200.0),
    normalized=st.booleans(),
)
def test_param_poly3_heading_and_curvature_are_consistent_with_the_points(
    bu, cu, cv, dv, L, normalized
):
    """Along any mildly curved paramPoly3 whose record length is the curve's: |dr/ds| = 1 (s is arc
    length), dr/ds points along the heading, and dpsi/ds is the curvature (central differences)."""
    p_end = 1.0 if normalized else L
    f = L if normalized else 1.0  # the same curve in both parameterisations
    cu_, cv_, dv_ = cu * f * f, cv * f * f, dv * f**3
    cuv = (0.0, bu * f, cu_, 0.0), (0.0, 0.0, cv_, dv_)
    length = quad(
        lambda p: math.hypot(bu * f + 2 * cu_ * p, 2 * cv_ * p + 3 * dv_ * p * p),
        0,
        p_end,
        epsrel=1e-13,
    )[0]
    assert param_cubic_length(*cuv, p_end) == pytest.approx(length, rel=1e-10)
    g = Geometry(0.0, 0.0, 0.0, 0.3, length, "paramPoly3", (*cuv[0], *cuv[1], p_end))
    # 1601 points: the central difference of the heading errs by ~h^2 k''/6, which reached
    # 1.07e-5 (> atol) with 401 points on a slowly parameterised curve (bu 0.5, cu -0.00195)
    s = np.linspace(0.0, length, 1601)
    x, y, hd, k = g.evaluate(s)
    hs = s[1] - s[0]
    dx, dy = np.gradient(x, hs), np.gradient(y, hs)
    inner = slice(2, -2)
    np.testing.assert_allclose(np.hypot(dx, dy)[inner], 1.0, atol=1e-4)
    np.testing.assert_allclose(
        np.arctan2(dy, dx)[inner], np.angle(np.exp(1j * hd))[inner], atol=1e-4
    )
    np.testing.assert_allclose(np.gradient(hd, hs)[inner], k[inner], atol=1e-5)


def test_param_poly3_whose_record_length_differs_warns(tmp_path):
    attrs = 'aU="0" bU="0.5" cU="0" dU="0" aV="0" bV="0" cV="0" dV="0" pRange="arcLength"'
    p = xodr(tmp_path, road(1, [("paramPoly3", 10.0, attrs, 0.0, 0.0, 0.0)]))
    with pytest.warns(InputWarning, match="the paramPoly3 curve is 5 m long, its record says 10 m"):
        r = read_opendrive(p)
    assert r.length_m == 10.0 and r.x_m[-1] == pytest.approx(
        5.0
    )  # the road's own s, the curve's end
