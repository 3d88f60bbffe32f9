"""A gear-ratio sweep on a short road: `matrix --json` and `report --json` give the keys
docs/cli-json.md lists, the report has a figure across the gear ratio, and the HTML of a `run`
and of a `matrix` report is valid, self-contained and fits a 1 400 px window."""

from __future__ import annotations

import base64
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pandas as pd
import pytest
from cli_helpers import SHORT_CIRCLE_ROAD
from test_cli_json import _documented_keys

from axlewise.cli import main
from axlewise.experiments.outputs import sweep_axes
from axlewise.report.labels import axis_label

GEARS = """
name = "gears"
[axes]
vehicle = "rigid-4x4"
route = "road.toml"
strategy = ["efu", "plm"]
mu = 0.5
"axles[1].gear_ratio" = [18, 23, 28]
"""

# elements without an end tag (HTML living standard, "void elements")
VOID = {
    "area",
    "base",
    "br",
    "col",
    "embed",
    "hr",
    "img",
    "input",
    "link",
    "meta",
    "source",
    "track",
    "wbr",
}
MAX_WIDTH_PX = 1400


class _Checker(HTMLParser):
    """Collects what a person's browser would fetch or mis-nest: unbalanced tags, external
    resources, images, CSS widths, and which tables sit in a scroll container."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.problems: list[str] = []
        self.images: list[str] = []
        self.css: list[str] = []
        self.tables_in_wrap = self.tables = 0
        self._divs: list[bool] = []  # per open <div>: whether it is a scroll container
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag not in VOID:
            self.stack.append(tag)
        for k, v in attrs:
            v = v or ""
            if k in ("src", "href", "srcset", "data", "action") and re.match(r"\s*(https?:)?//", v):
                self.problems.append(f"external {k} on <{tag}>: {v[:80]}")
            if k == "style":
                self.css.append(v)
        if tag == "script" and "src" in a:
            self.problems.append(f"<script src={a['src'][:80]}>")
        if tag == "link" and "stylesheet" in (a.get("rel") or ""):
            self.problems.append(f"<link rel=stylesheet href={a.get('href')}>")
        if tag == "img":
            self.images.append(a.get("src") or "")
        if tag == "table":
            self.tables += 1
            self.tables_in_wrap += any(self._divs)
        if tag == "div":
            self._divs.append("tablewrap" in (a.get("class") or "").split())
        if tag == "style":
            self._in_style = True

    def handle_startendtag(self, tag, attrs):
        self.handle_starttag(tag, attrs)
        if tag not in VOID and self.stack and self.stack[-1] == tag:
            self.stack.pop()

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1] != tag:
            self.problems.append(f"</{tag}> closes <{self.stack[-1] if self.stack else 'nothing'}>")
            if tag in self.stack:
                while self.stack and self.stack.pop() != tag:
                    pass
            return
        self.stack.pop()
        if tag == "div":
            self._divs.pop()
        if tag == "style":
            self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.css.append(data)


def check_html(path: Path) -> _Checker:
    """Parse a report and assert it is valid and self-contained as a browser sees it."""
    text = path.read_text(encoding="utf-8")
    assert text.lower().startswith("<!doctype html>")
    c = _Checker()
    c.feed(text)
    c.close()
    assert not c.problems, c.problems
    assert c.stack == [], f"unclosed tags: {c.stack}"
    assert c.images, "no figures embedded"
    for src in c.images:
        assert src.startswith("data:image/png;base64,"), src[:60]
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    css = "\n".join(c.css)
    assert "url(" not in css and "@import" not in css
    for prop, px in re.findall(r"((?:min-)?width)\s*:\s*(\d+(?:\.\d+)?)px", css):
        assert float(px) <= MAX_WIDTH_PX, f"{prop}: {px}px"
    assert re.search(r"\.tablewrap\s*\{[^}]*overflow-x\s*:\s*auto", css), (
        "tables need a scroll container"
    )
    assert c.tables >= 1 and c.tables_in_wrap == c.tables, "every table sits in a scroll container"
    return c


def test_checker_can_fail(tmp_path):
    """The checker rejects what it is meant to: a linked image, a stray end tag, a wide table."""
    for bad in (
        "<img src='https://x/y.png'>",
        "<p><b>x</p></b>",
        "<script src='//cdn/x.js'></script>",
        "<div style='width:2000px'></div>",
    ):
        p = tmp_path / "bad.html"
        p.write_text(
            "<!doctype html><html><head><style>.tablewrap{overflow-x:auto}</style></head><body>"
            "<div class='tablewrap'><table></table></div>"
            f"<img src='data:image/png;base64,iVBORw0KGgo='>{bad}</body></html>"
        )
        with pytest.raises(AssertionError):
            check_html(p)


@pytest.fixture(scope="module")
def gears(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gears")
    (folder / "road.toml").write_text(SHORT_CIRCLE_ROAD)
    (folder / "exp.toml").write_text(GEARS)
    return folder


def _json(capsys, argv, code=0):
    assert main(argv) == code
    cap = capsys.readouterr()
    return json.loads(cap.out), cap.err


@pytest.mark.slow
def test_matrix_and_report_json_and_the_sweep_figure(gears, capsys):
    out = gears / "out"
    d, err = _json(
        capsys, ["matrix", str(gears / "exp.toml"), "--workers", "1", "--out", str(out), "--json"]
    )
    assert set(d) == _documented_keys("matrix")
    assert d["executed"] + d["skipped"] == 6 and d["recorded"] == 6 and d["missing"] == 0
    assert d["stop_reasons"] == {"distance": 6}
    assert sorted({r["axles[1].gear_ratio"] for r in d["runs"]}) == [18, 23, 28]
    assert all(r["energy_battery_kwh"] > 0 and "error" not in r for r in d["runs"])
    assert Path(d["report"]).is_file() and "summary, figures and report" not in err

    sweep = [Path(f) for f in d["figures"] if Path(f).name.startswith("sweep_")]
    assert [p.name for p in sweep] == ["sweep_axles_1_gear_ratio_main.png"]
    html_text = Path(d["report"]).read_text(encoding="utf-8")
    embedded = base64.b64encode(sweep[0].read_bytes()).decode("ascii")
    assert embedded in html_text  # the report embeds the sweep figure ...
    assert (
        "Energy and lateral margin vs axles[1].gear_ratio [-]" in html_text
    )  # ... with the axis and its unit in the caption
    # ... in the answer, before the notes
    assert html_text.index(embedded) < html_text.index("id='notes'")
    check_html(Path(d["report"]))

    r, _ = _json(capsys, ["report", str(out), "--json"])
    assert set(r) == _documented_keys("report")
    assert r["kind"] == "matrix" and r["recorded"] == 6 and r["figures"] == d["figures"]


@pytest.mark.slow
def test_run_report_html(tmp_path, capsys):
    p = tmp_path / "short.csv"
    p.write_text(
        "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,40\n200,0.002,0.01,40\n400,0,0,40\n"
    )
    out = tmp_path / "o"
    d, _ = _json(
        capsys,
        [
            "run",
            "--route",
            str(p),
            "-s",
            "plm",
            "-s",
            "efu",
            "--workers",
            "1",
            "--out",
            str(out),
            "--json",
        ],
    )
    check_html(Path(d["report"]))
    r, _ = _json(capsys, ["report", str(out), "--json"])
    assert set(r) == _documented_keys("report") and r["kind"] == "run" and r["recorded"] == 2
    check_html(Path(r["report"]))


@pytest.mark.parametrize(
    ("path", "label"),
    [
        ("axles[1].gear_ratio", "axles[1].gear_ratio [-]"),
        ("mass_kg", "mass_kg [kg]"),
        ("driver.speed_kp_n_per_mps", "driver.speed_kp_n_per_mps [N/(m/s)]"),
        ("driver.speed_ki_n_per_m", "driver.speed_ki_n_per_m [N/m]"),
        ("sim.plant_dt_s", "sim.plant_dt_s [s]"),
        ("axles[0].brake.apply_rate_1ps", "axles[0].brake.apply_rate_1ps [1/s]"),
        ("roll_damping_nms_per_rad", "roll_damping_nms_per_rad [N m s/rad]"),
        ("strategy.switch_threshold", "strategy.switch_threshold [-]"),
    ],
)
def test_axis_label_has_the_unit_of_the_field(path, label):
    assert axis_label(path) == label


def test_sweep_axes_are_the_numeric_overrides_with_three_values():
    rows = []
    for k, (m, g, p) in enumerate(
        [
            (m, g, p)
            for m in (20000, 25000, 30000)
            for g in (18.0, 23.0)
            for p in ("study", "calibrated")
        ]
    ):
        rows.append(
            {
                "key": str(k),
                "block": "main",
                "vehicle": "v",
                "route": "r",
                "strategy": "efu",
                "mu": 0.4,
                "mass_kg": m,
                "axles[1].gear_ratio": g,
                "sim.params": p,
                "flag.enabled": True,
                "stop_reason": "distance",
                "normalised_energy": 0.01 + k,
                "time_s": 10.0 + k,
            }
        )
    df = pd.DataFrame(rows)
    # mass: numeric, 3 values; gear ratio: only 2; params: text; mu, time_s: not override axes
    assert sweep_axes(df) == ["mass_kg"]
    df["axles[1].gear_ratio"] = [18.0, 23.0, 28.0] * 4
    assert sweep_axes(df) == ["mass_kg", "axles[1].gear_ratio"]
    # per block: three values spread over two blocks of two are no sweep
    df = df.iloc[:4].assign(block=["a", "a", "b", "b"], mass_kg=[1, 2, 3, 3])
    assert "mass_kg" not in sweep_axes(df)


def test_cases_split_by_top_level_overrides_too():
    from axlewise.experiments.outputs import _cases

    rows = [
        {
            "key": f"{m}{p}",
            "block": "main",
            "vehicle": "v",
            "route": "r",
            "strategy": s,
            "mu": 0.4,
            "mass_kg": m,
            "sim.params": p,
            "strategy.u_max": 0.5,
            "stop_reason": "distance",
            "normalised_energy": 0.01,
        }
        for m in (20000, 30000)
        for p in ("study", "calibrated")
        for s in ("efu", "plm")
    ]
    cases = _cases(pd.DataFrame(rows))
    # one case per (mass, params); the strategy parameter and the metrics never split
    assert [label for label, _ in cases] == [
        "main, mass_kg=20000, sim.params=study",
        "main, mass_kg=20000, sim.params=calibrated",
        "main, mass_kg=30000, sim.params=study",
        "main, mass_kg=30000, sim.params=calibrated",
    ]
    assert all(len(sub) == 2 for _, sub in cases)


def test_sweep_panels_a_line_per_strategy_and_panels_wrap():
    from axlewise.plots import matrix as mp

    rows = pd.DataFrame(
        [
            {
                "vehicle": v,
                "route": "r",
                "mu": mu,
                "strategy": s,
                "axles[1].gear_ratio": g,
                "normalised_energy": 0.01 + 1e-4 * g + (s == "plm") * 1e-4,
                "index_study_p20": 0.8 + 0.001 * g,
                "energy_battery_kwh": 1.0 + 0.01 * g,
            }
            for v in ("a", "b")
            for mu in (0.8, 0.5, 0.4)
            for s in ("efu", "plm")
            for g in (28, 18, 23)
        ]
    )
    fig = mp.sweep_panels(rows, "axles[1].gear_ratio")
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert (
        len(shown) == 3 * 6 and len(fig.axes) == 3 * 2 * mp.SWEEP_MAX_COLUMNS
    )  # 6 panels: two bands of 4 columns
    first = shown[0]
    assert [ln.get_label() for ln in first.lines] == ["efu", "plm"]
    assert list(first.lines[0].get_xdata()) == [18, 23, 28]  # sorted along the axis
    assert first.get_title() == "a, r, mu = 0.8"
    assert {ax.get_xlabel() for ax in shown if ax.get_xlabel()} == {"axles[1].gear_ratio [-]"}
    mp.plt.close(fig)
