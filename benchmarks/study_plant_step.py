"""Convergence study of the plant step ``sim.plant_dt_s`` (docs/plant-step-study.md).

Runs the closed loop on short stress cases (launch, braking to a stop, circles, a hairpin
mountain road, low-friction wheel spin and lock) for both study trucks and the strategies given,
at the reference steps (1 ms, 2 ms) and the candidate steps (2.5 ms, 10/3 ms, 5 ms; the 10 ms
controller period must be a whole multiple of the plant step), and prints per case and step:
stop reason, every energy category, the normalised energy, P20 (study and min-axle index),
max |lateral deviation|, wheel-slip figures, closure error, real-time factor, and the
differences against the 1 ms and 2 ms references with a pass/fail against the issue's bounds
(energies within 0.5 %, P20 within 0.002).

Energy bound: a category passes if |dE| <= 0.5 % of max(|E_ref|, FLOOR x E_throughput), with
E_throughput = battery energy out + in of the reference run and FLOOR = 1 % (so a category
below 1 % of the energy turned over is judged on 5e-5 of the throughput instead of on its own
value). Both the own-value relative difference and dE / E_throughput are printed.

Usage (one process: the loop compiles once per strategy)::

    PYTHONPATH=src python benchmarks/study_plant_step.py                # plm + ilplm, ~2 min
    PYTHONPATH=src python benchmarks/study_plant_step.py --strategies plm ilplm efu --save rows.json
    PYTHONPATH=src python benchmarks/study_plant_step.py --save rows.json
    PYTHONPATH=src python benchmarks/study_plant_step.py --load rows.json  # tables only
    PYTHONPATH=src python benchmarks/study_plant_step.py --cases launch --steps 1 5 --strategies plm
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import axlewise as aw
from axlewise.metrics import hold_weights
from axlewise.road import Route, integrate_elevation

STEPS_MS = (0.5, 1.0, 2.0, 2.5, 10.0 / 3.0, 5.0)
REFERENCES_MS = (0.5, 1.0, 2.0)
#: a run is a 'spin/lock' run when its 1 ms reference has any wheel beyond |slip| 0.15 for >= 1 s
SPIN_RUN_S = 1.0
ENERGY_TOL = 0.005  # 0.5 %
P20_TOL = 0.002
FLOOR = 0.01  # categories below 1 % of the battery throughput are judged on 1 % of it
SLIP_THRESHOLD = 0.15
ENERGY_KEYS = (
    "battery",
    "em",
    "transmission",
    "conversion",
    "brake",
    "slip_long",
    "slip_lat",
    "rolling",
    "aero",
    "roll_damping",
)
P20_KEYS = ("index_study_p20", "index_min_axle_p20")


# --------------------------------------------------------------------------- routes
@dataclass
class Seg:
    """A route segment: length, curvature and grade varying linearly from start to end."""

    length_m: float
    kappa0: float = 0.0
    kappa1: float | None = None
    grade0: float = 0.0
    grade1: float | None = None


def build_route(
    name: str,
    segs: list[Seg],
    speed_limit_mps: float,
    *,
    start_speed_mps: float = 0.0,
    stops: tuple[tuple[float, float], ...] = (),
    ds_m: float = 1.0,
) -> Route:
    """A Route from linear-curvature/linear-grade segments sampled every ``ds_m``."""
    s_parts, k_parts, g_parts = (
        [np.zeros(1)],
        [np.array([segs[0].kappa0])],
        [np.array([segs[0].grade0])],
    )
    s0 = 0.0
    for sg in segs:
        n = max(1, int(round(sg.length_m / ds_m)))
        u = np.arange(1, n + 1) / n
        k1 = sg.kappa0 if sg.kappa1 is None else sg.kappa1
        g1 = sg.grade0 if sg.grade1 is None else sg.grade1
        s_parts.append(s0 + u * sg.length_m)
        k_parts.append(sg.kappa0 + (k1 - sg.kappa0) * u)
        g_parts.append(sg.grade0 + (g1 - sg.grade0) * u)
        s0 += sg.length_m
    s = np.concatenate(s_parts)
    kappa = np.concatenate(k_parts)
    grade = np.concatenate(g_parts)
    return Route(
        name=name,
        s_m=s,
        curvature_1pm=kappa,
        elevation_m=integrate_elevation(s, grade),
        grade=grade,
        speed_limit_mps=np.full(s.size, speed_limit_mps),
        stops_s_m=np.array([p for p, _ in stops], dtype=float),
        stops_duration_s=np.array([d for _, d in stops], dtype=float),
        synthetic=True,
        start_speed_mps=start_speed_mps,
        description=name,
    )


def hairpin(radius_m: float, side: int, grade: float, clothoid_m: float = 15.0) -> list[Seg]:
    """A 180 deg turn (side +1 left, -1 right) with clothoid entry/exit, at a constant grade."""
    k = side / radius_m
    # the clothoids turn by k L / 2 each; the arc supplies the rest of pi
    arc = (math.pi - k * side * clothoid_m) / (side * k)
    return [Seg(clothoid_m, 0.0, k, grade), Seg(arc, k, k, grade), Seg(clothoid_m, k, 0.0, grade)]


def ramp(length_m: float, g0: float, g1: float) -> Seg:
    """A straight vertical curve: grade linear from g0 to g1."""
    return Seg(length_m, 0.0, 0.0, g0, g1)


def route_launch() -> Route:
    # flat straight, standstill start; the plan's acceleration (driver override 3 m/s^2) is out
    # of reach, so the request saturates at the machines' (or the friction) limit: full throttle
    return build_route("launch", [Seg(800.0)], 80 / 3.6)


def route_brake_stop() -> Route:
    # flat straight at 80 km/h (steady start), hard stop at 600 m (plan 2.5 m/s^2), 5 s dwell,
    # launch again to 1 000 m
    return build_route(
        "brake-stop", [Seg(1000.0)], 80 / 3.6, start_speed_mps=80 / 3.6, stops=((600.0, 5.0),)
    )


def route_circle_tight(speed_mps: float) -> Route:
    # R 80 m left, 500 m, 0.04 rad slope as the study's circle, steady start at ``speed_mps``
    n = 501
    s = np.linspace(0.0, 500.0, n)
    g = np.full(n, math.tan(0.04))
    return Route(
        name="circle-80m",
        s_m=s,
        curvature_1pm=np.full(n, 1 / 80.0),
        elevation_m=integrate_elevation(s, g),
        grade=g,
        speed_limit_mps=np.full(n, speed_mps),
        synthetic=True,
        start_speed_mps=speed_mps,
    )


def route_hairpins() -> Route:
    # standstill start, climb at 9 % through three hairpins (R 20, 18, 22 m), crest, descend
    # at -9 % through three hairpins (R 20, 16, 25 m), run out flat: about 3.1 km
    up, dn = 0.09, -0.09
    segs = [Seg(150.0), ramp(40.0, 0.0, up), Seg(250.0, grade0=up)]
    for r, side in ((20.0, 1), (18.0, -1), (22.0, 1)):
        segs += hairpin(r, side, up) + [Seg(250.0, grade0=up)]
    segs += [ramp(80.0, up, dn), Seg(250.0, grade0=dn)]
    for r, side in ((20.0, -1), (16.0, 1), (25.0, -1)):
        segs += hairpin(r, side, dn) + [Seg(250.0, grade0=dn)]
    segs += [ramp(40.0, dn, 0.0), Seg(150.0)]
    return build_route("hairpins", segs, 50 / 3.6)


def route_spin_lock(up: float, down: float) -> Route:
    # standstill start, climb at ``up`` with a R 60 m left bend (the inner wheels unload),
    # crest, descent at ``down`` with a hard stop on the slope at 750 m, 5 s dwell, on down to
    # a flat run-out; 50 km/h
    k = 1 / 60.0
    segs = [
        Seg(60.0),
        ramp(30.0, 0.0, up),
        Seg(120.0, grade0=up),
        Seg(20.0, 0.0, k, up),
        Seg(80.0, k, k, up),
        Seg(20.0, k, 0.0, up),
        Seg(120.0, grade0=up),
        ramp(60.0, up, down),
        Seg(450.0, grade0=down),
        ramp(30.0, down, 0.0),
        Seg(100.0),
    ]
    return build_route("spin-lock", segs, 50 / 3.6, stops=((750.0, 5.0),))


@dataclass
class Case:
    name: str
    route: Callable[[], Route | str]
    mu: float
    overrides: dict = field(default_factory=dict)
    note: str = ""


CASES = {
    c.name: c
    for c in (
        Case(
            "launch",
            route_launch,
            0.8,
            {"driver.acceleration_max_mps2": 3.0},
            "0 -> 80 km/h flat, 800 m, plan 3 m/s^2 (saturated request)",
        ),
        Case(
            "brake-stop",
            route_brake_stop,
            0.8,
            {"driver.deceleration_max_mps2": 2.5},
            "80 km/h -> stop at 600 m (plan 2.5 m/s^2), 5 s, relaunch to 1 km",
        ),
        Case(
            "circle-200m", lambda: "circle-200m", 0.8, {}, "study circle R 200 m, 14.14 m/s, mu 0.8"
        ),
        Case(
            "circle-80m",
            lambda: route_circle_tight(15.0),
            0.5,
            {"driver.lateral_acceleration_max_mps2": 3.5},
            "R 80 m, 15 m/s (a_y 2.8 m/s^2), 0.04 rad slope, mu 0.5",
        ),
        Case(
            "circle-80m-mu045",
            lambda: route_circle_tight(15.0),
            0.45,
            {"driver.lateral_acceleration_max_mps2": 3.5},
            "as circle-80m at mu 0.45 (6x4: inner rear tandem wheel spins)",
        ),
        Case("hairpins", route_hairpins, 0.4, {}, "3.1 km, +-9 %, six hairpins R 16-25 m, mu 0.4"),
        Case(
            "spin-lock-30",
            lambda: route_spin_lock(0.04, -0.08),
            0.3,
            {"driver.acceleration_max_mps2": 0.8, "driver.deceleration_max_mps2": 2.0},
            "mu 0.3: launch up 4 % through R 60 m (plan 0.8 m/s^2), stop on -8 % (plan 2 m/s^2)",
        ),
        Case(
            "spin-lock-25",
            lambda: route_spin_lock(0.08, -0.08),
            0.25,
            {"driver.acceleration_max_mps2": 1.0, "driver.deceleration_max_mps2": 1.8},
            "mu 0.25: launch up 8 % through R 60 m (plan 1.0 m/s^2), stop on -8 % (plan 1.8 m/s^2)",
        ),
    )
}


# --------------------------------------------------------------------------- one run
def slip_figures(table) -> dict[str, float]:
    """Time with |slip| > 0.15 on any wheel (and split: spin > +0.15, lock < -0.15), summed
    wheel-seconds, max |slip| (from the recorded samples, sample-and-hold weights)."""
    cols = [c for c in table.columns if c.endswith("_slip_ratio")]
    k = table[cols].to_numpy(dtype=np.float64)
    w = hold_weights(table["time_s"].to_numpy(dtype=np.float64))
    over = np.abs(k) > SLIP_THRESHOLD
    return {
        "slip_time_any_s": float(np.sum(w * over.any(axis=1))),
        "spin_time_s": float(np.sum(w * (k > SLIP_THRESHOLD).any(axis=1))),
        "lock_time_s": float(np.sum(w * (k < -SLIP_THRESHOLD).any(axis=1))),
        "slip_wheel_s": float(np.sum(w[:, None] * over)),
        "slip_max": float(np.max(np.abs(k))) if k.size else 0.0,
    }


def run_one(
    vehicle: str,
    case: Case,
    strategy: str,
    dt_ms: float,
    record_hz: float,
    extra: dict | None = None,
) -> dict:
    ov = dict(case.overrides)
    ov.update(extra or {})
    ov["sim.plant_dt_s"] = dt_ms / 1000.0
    ov["sim.record_rate_hz"] = record_hz
    r = aw.simulate(vehicle, case.route(), strategy, mu=case.mu, overrides=ov)
    s = aw.metrics.summary(r)
    md = r.metadata
    row = {"vehicle": vehicle, "case": case.name, "strategy": strategy, "dt_ms": dt_ms}
    row["stop_reason"] = s["stop_reason"]
    row["time_s"] = s["time_s"]
    row["distance_m"] = s["distance_m"]
    for k in ENERGY_KEYS:
        row[k] = s[f"energy_{k}_kwh"]
    t = r.table
    row["throughput"] = (
        t["energy_battery_out_j"].iloc[-1] + t["energy_battery_in_j"].iloc[-1]
    ) / 3.6e6
    row["normalised_energy"] = s["normalised_energy"]
    for k in P20_KEYS:
        row[k] = s[k]
    row["lat_dev_max_m"] = s.get("lateral_deviation_max_m", float("nan"))
    row["closure_error"] = s["closure_error"]
    row["rtf"] = md["real_time_factor"]
    row["sim_s"] = md["simulated_time_s"]
    row["wall_s"] = md["wall_time_s"]
    row["compile_s"] = md["compile_time_s"]
    row.update(slip_figures(t))
    row["roll_max_rad"] = float(np.max(np.abs(t["roll_rad"].to_numpy())))
    row["finite"] = bool(np.isfinite(t.select_dtypes("number").to_numpy()).all())
    return row


# --------------------------------------------------------------------------- comparison
def compare(row: dict, ref: dict) -> dict:
    """Differences of one run against a reference run (same vehicle, case, strategy)."""
    out = {}
    thr = max(ref["throughput"], 1e-12)
    worst = 0.0
    worst_key = ""
    for k in ENERGY_KEYS:
        d = row[k] - ref[k]
        own = d / abs(ref[k]) if abs(ref[k]) > 0 else (0.0 if d == 0 else math.inf)
        floored = d / max(abs(ref[k]), FLOOR * thr)
        out[f"{k}_rel"] = own
        out[f"{k}_thr"] = d / thr
        out[f"{k}_fl"] = floored
        if abs(floored) > worst:
            worst, worst_key = abs(floored), k
    d = row["normalised_energy"] - ref["normalised_energy"]
    out["normalised_energy_rel"] = d / ref["normalised_energy"]
    for k in P20_KEYS:
        out[f"{k}_abs"] = row[k] - ref[k]
    out["lat_dev_max_rel"] = (
        row["lat_dev_max_m"] / ref["lat_dev_max_m"] - 1 if ref["lat_dev_max_m"] > 0 else math.nan
    )
    out["slip_time_any_ds"] = row["slip_time_any_s"] - ref["slip_time_any_s"]
    out["energy_worst"] = worst
    out["energy_worst_key"] = worst_key
    out["energy_pass"] = worst <= ENERGY_TOL and abs(out["normalised_energy_rel"]) <= ENERGY_TOL
    out["p20_pass"] = all(abs(out[f"{k}_abs"]) <= P20_TOL for k in P20_KEYS)
    out["same_stop"] = row["stop_reason"] == ref["stop_reason"]
    return out


def fmt_pct(x: float) -> str:
    return "   inf " if not math.isfinite(x) else f"{100 * x:+7.3f}"


def label(dt_ms: float) -> str:
    return "3.33" if abs(dt_ms - 10 / 3) < 1e-9 else f"{dt_ms:g}"


def print_tables(rows: list[dict]) -> None:
    key = lambda r: (r["vehicle"], r["case"], r["strategy"])  # noqa: E731
    groups: dict[tuple, dict[float, dict]] = {}
    for r in rows:
        groups.setdefault(key(r), {})[r["dt_ms"]] = r
    print("\n=== raw figures per run (energies kWh) ===")
    hdr = (
        "vehicle",
        "case",
        "strat",
        "dt",
        "stop",
        "t_s",
        "batt",
        "em",
        "trans",
        "conv",
        "brake",
        "slip_x",
        "slip_y",
        "roll",
        "aero",
        "rdamp",
        "E_norm",
        "P20st",
        "P20ax",
        "eymax",
        "spin_s",
        "lock_s",
        "kmax",
        "closure",
        "rtf",
    )
    print(" ".join(f"{h:>16s}" if i == 1 else f"{h:>9s}" for i, h in enumerate(hdr)))
    for by in groups.values():
        for dt in sorted(by):
            r = by[dt]
            vals = [
                r["vehicle"][-3:],
                r["case"],
                r["strategy"],
                label(dt),
                r["stop_reason"][:9],
                f"{r['time_s']:.1f}",
            ]
            vals += [f"{r[k]:.5f}" for k in ENERGY_KEYS]
            vals += [
                f"{r['normalised_energy']:.6f}",
                f"{r['index_study_p20']:.5f}",
                f"{r['index_min_axle_p20']:.5f}",
                f"{r['lat_dev_max_m']:.4f}",
                f"{r['spin_time_s']:.2f}",
                f"{r['lock_time_s']:.2f}",
                f"{r['slip_max']:.3f}",
                f"{r['closure_error']:.1e}",
                f"{r['rtf']:.0f}",
            ]
            print(" ".join(f"{v:>16s}" if i == 1 else f"{v:>9s}" for i, v in enumerate(vals)))
    for ref_dt in REFERENCES_MS:
        print(
            f"\n=== differences against the {ref_dt:g} ms reference: energies [%] own value / floored; "
            f"P20 absolute; pass = energies (floored) <= {100 * ENERGY_TOL:g} %, P20 <= {P20_TOL} ==="
        )
        hdr = (
            ("vehicle", "case", "strat", "dt")
            + tuple(k[:8] for k in ENERGY_KEYS)
            + ("E_norm", "dP20st", "dP20ax", "d_eymax%", "d_slip_s", "E", "P20")
        )
        print(" ".join(f"{h:>16s}" if i == 1 else f"{h:>9s}" for i, h in enumerate(hdr)))
        for g, by in groups.items():
            if ref_dt not in by:
                continue
            for dt in sorted(by):
                if dt <= ref_dt:
                    continue
                c = compare(by[dt], by[ref_dt])
                vals = [g[0][-3:], g[1], g[2], label(dt)]
                vals += [
                    f"{fmt_pct(c[k + '_rel']).strip()}/{fmt_pct(c[k + '_fl']).strip()}"
                    if abs(c[k + "_rel"] - c[k + "_fl"]) > 1e-12
                    else fmt_pct(c[k + "_rel"]).strip()
                    for k in ENERGY_KEYS
                ]
                vals += [
                    fmt_pct(c["normalised_energy_rel"]).strip(),
                    f"{c['index_study_p20_abs']:+.5f}",
                    f"{c['index_min_axle_p20_abs']:+.5f}",
                    fmt_pct(c["lat_dev_max_rel"]).strip(),
                    f"{c['slip_time_any_ds']:+.2f}",
                    "ok" if c["energy_pass"] else "FAIL",
                    "ok" if c["p20_pass"] else "FAIL",
                ]
                if not c["same_stop"]:
                    vals.append(f"stop {by[dt]['stop_reason']} vs {by[ref_dt]['stop_reason']}")
                print(" ".join(f"{v:>16s}" if i == 1 else f"{v:>9s}" for i, v in enumerate(vals)))
    for ref_dt in (1.0, 0.5):
        print_worst(groups, ref_dt)
    print_speed(groups)


def spin_run(by: dict) -> bool:
    """Whether a group (one vehicle/case/strategy) spins or locks a wheel in its 1 ms run."""
    r = by.get(1.0) or next(iter(by.values()))
    return r["slip_time_any_s"] >= SPIN_RUN_S


def print_worst(groups: dict, ref_dt: float = 1.0) -> None:
    """Worst case per energy category and P20 for each step against a reference, for all runs,
    the runs without wheel spin/lock ('grip') and those with it ('spin/lock')."""
    steps = sorted({dt for by in groups.values() for dt in by if dt > ref_dt})
    for subset in ("all", "grip", "spin/lock"):
        sel = {
            g: by
            for g, by in groups.items()
            if ref_dt in by and (subset == "all" or (subset == "spin/lock") == spin_run(by))
        }
        if not sel:
            continue
        print(
            f"\n=== worst |difference| against {ref_dt:g} ms, {subset} runs ({len(sel)} vehicle/case/strategy groups) ==="
        )
        print("(energies: floored relative [%] (own relative [%]) @ case; P20: absolute)")
        for dt in steps:
            print(f"-- dt {label(dt)} ms")
            for k in ENERGY_KEYS + ("normalised_energy",):
                best = None
                for g, by in sel.items():
                    if dt in by:
                        c = compare(by[dt], by[ref_dt])
                        fl = c.get(f"{k}_fl", c.get(f"{k}_rel"))
                        if best is None or abs(fl) > abs(best[0]):
                            best = (fl, c[f"{k}_rel"], g)
                if best:
                    flag = "ok" if abs(best[0]) <= ENERGY_TOL else "FAIL"
                    print(
                        f"   {k:18s} {fmt_pct(best[0])} ({fmt_pct(best[1])})  {flag:4s} @ {' '.join(best[2])}"
                    )
            for k in P20_KEYS:
                best = None
                for g, by in sel.items():
                    if dt in by:
                        d = by[dt][k] - by[ref_dt][k]
                        if best is None or abs(d) > abs(best[0]):
                            best = (d, g)
                if best:
                    flag = "ok" if abs(best[0]) <= P20_TOL else "FAIL"
                    print(f"   {k:18s} {best[0]:+.5f}  {flag:4s} @ {' '.join(best[1])}")
            npass = sum(
                1
                for by in sel.values()
                if dt in by
                and (lambda c: c["energy_pass"] and c["p20_pass"])(compare(by[dt], by[ref_dt]))
            )
            print(
                f"   groups passing both bounds: {npass}/{sum(1 for by in sel.values() if dt in by)}"
            )


def print_speed(groups: dict) -> None:
    """Real-time factor per step: total simulated time / total wall time, and the ratio to 2 ms."""
    tot: dict[float, list[float]] = {}
    for by in groups.values():
        for dt, r in by.items():
            t = tot.setdefault(dt, [0.0, 0.0])
            t[0] += r["sim_s"]
            t[1] += r["wall_s"]
    print(
        "\n=== speed: aggregate real-time factor (sum simulated / sum wall, after compilation) ==="
    )
    base = tot.get(2.0)
    for dt in sorted(tot):
        rtf = tot[dt][0] / tot[dt][1]
        ratio = f"  x{rtf / (base[0] / base[1]):.2f} vs 2 ms" if base else ""
        print(
            f"   dt {label(dt):>5s} ms: {rtf:7.0f}x real time ({tot[dt][0]:.0f} s simulated in {tot[dt][1]:.1f} s){ratio}"
        )


def print_markdown(rows: list[dict], steps=(2.0, 5.0), ref_dt: float = 1.0) -> None:
    """Compact markdown table: differences against ``ref_dt`` per vehicle/case/strategy/step."""
    groups: dict[tuple, dict[float, dict]] = {}
    for r in rows:
        groups.setdefault((r["case"], r["vehicle"], r["strategy"]), {})[r["dt_ms"]] = r
    cols = ("battery", "em", "brake", "slip_long", "slip_lat", "rolling", "aero")
    print(
        "| case | truck | strategy | stop (ref) | spin/lock s (ref) | dt ms | "
        + " | ".join(f"d{c} %" for c in cols)
        + " | dE_norm % | dP20 study | dP20 min-axle | d max e_y % | E | P20 |"
    )
    print("|" + "---|" * (12 + len(cols)))
    for g in sorted(
        groups, key=lambda g: (list(CASES).index(g[0]) if g[0] in CASES else 99, g[1], g[2])
    ):
        by = groups[g]
        if ref_dt not in by:
            continue
        ref = by[ref_dt]
        for dt in steps:
            if dt not in by:
                continue
            c = compare(by[dt], ref)
            cells = [
                g[0],
                g[1].removeprefix("rigid-"),
                g[2],
                ref["stop_reason"] + ("" if c["same_stop"] else f" ({by[dt]['stop_reason']})"),
                f"{ref['spin_time_s']:.1f}/{ref['lock_time_s']:.1f}",
                label(dt),
            ]
            for k in cols:
                own, fl = c[f"{k}_rel"], c[f"{k}_fl"]
                if abs(ref[k]) < 1e-9 and abs(by[dt][k]) < 1e-9:
                    cells.append("0")
                elif abs(own - fl) > 1e-12:
                    cells.append(f"{100 * own:+.2f} ({100 * fl:+.2f})")
                else:
                    cells.append(f"{100 * own:+.2f}")
            cells += [
                f"{100 * c['normalised_energy_rel']:+.2f}",
                f"{c['index_study_p20_abs']:+.4f}",
                f"{c['index_min_axle_p20_abs']:+.4f}",
                f"{100 * c['lat_dev_max_rel']:+.1f}"
                if math.isfinite(c["lat_dev_max_rel"])
                else "-",
                "ok" if c["energy_pass"] else "**fail**",
                "ok" if c["p20_pass"] else "**fail**",
            ]
            print("| " + " | ".join(cells) + " |")


# --------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicles", nargs="+", default=["rigid-4x4", "rigid-6x4"])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--strategies", nargs="+", default=["plm", "ilplm"])
    ap.add_argument(
        "--steps",
        nargs="+",
        type=float,
        default=list(STEPS_MS),
        help="plant steps [ms]; 3.33 means 10/3",
    )
    ap.add_argument(
        "--record-hz",
        type=float,
        default=100.0,
        help="recorder rate (default 100 Hz, a multiple of every step)",
    )
    ap.add_argument("--save", help="write the raw rows as JSON")
    ap.add_argument(
        "--markdown",
        action="store_true",
        help="with --load: print the compact markdown table (2 and 5 ms vs 1 ms)",
    )
    ap.add_argument(
        "--load",
        help="print the tables of saved rows instead of running (filtered by --strategies/--vehicles/--cases)",
    )
    a = ap.parse_args(argv)
    if a.load:
        with open(a.load) as fh:
            rows = json.load(fh)
        rows = [
            r
            for r in rows
            if r["strategy"] in a.strategies and r["vehicle"] in a.vehicles and r["case"] in a.cases
        ]
        if a.markdown:
            print_markdown(rows)
        else:
            print_tables(rows)
        return 0
    steps = [10.0 / 3.0 if abs(s - 3.33) < 0.01 else s for s in a.steps]
    for s in steps:
        n = 10.0 / s
        if abs(n - round(n)) > 1e-9:
            print(
                f"skipping {s:g} ms: the 10 ms controller period is not a whole multiple of it",
                file=sys.stderr,
            )
    steps = [s for s in steps if abs(10.0 / s - round(10.0 / s)) < 1e-9]
    rows = []
    t0 = time.perf_counter()
    for strategy in a.strategies:  # one strategy at a time: the loop compiles once per strategy
        for case in a.cases:
            for vehicle in a.vehicles:
                for dt in steps:
                    row = run_one(vehicle, CASES[case], strategy, dt, a.record_hz)
                    rows.append(row)
                    print(
                        f"[{time.perf_counter() - t0:6.0f} s] {vehicle} {case} {strategy} dt {label(dt)} ms: {row['stop_reason']}, "
                        f"{row['sim_s']:.0f} s simulated, rtf {row['rtf']:.0f}, batt {row['battery']:.4f} kWh, "
                        f"P20 {row['index_study_p20']:.4f}, slip>0.15 {row['slip_time_any_s']:.2f} s",
                        flush=True,
                    )
    if a.save:
        with open(a.save, "w") as fh:
            json.dump(rows, fh, indent=1)
    print_tables(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
