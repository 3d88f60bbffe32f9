"""Run-to-run tolerance of the closed-loop margin sweep (issue 14; tests/integration/test_safety_sweep.py).

A run is deterministic: the same inputs give bit-identical figures. What the sweep check must
tolerate is how much the measured figures move under changes that do not matter physically, so
this script re-runs every point of the check's sweep (``plm-margin``, mu 0.4, u_max = 1, 0.6,
0.4, 0.3, 0.2, 0.15; both trucks; r180 and mountain; axle rows and ``sim.margin_per_wheel``)
under each such perturbation and reports the largest change of the P20 of the study's index
(eq 5.13 / 5.26), of the weakest axle's and of the normalised energy (eq 6.1):

``rate``
    record rate 10 -> 12.5 Hz (same physics; the P20 is a percentile of the record);
``du``
    u_max + 0.001 (u_max = 1: 0.999), a change of the limit where the same constraints bind;
``mu``
    mu 0.4 -> 0.4001;
``offset``
    the route started 5 cm later (every profile interpolated at s + 0.05 m, stops shifted).

Each perturbed run is compared with the unperturbed run at the same u_max, so one difference is
what one step of the sweep (two runs) can show without any physical effect (``du`` at u_max = 1
is left out: 0.999 makes the margin bind, a physical change). ``kind=value`` sets a size of its
own. Results are kept in a JSON-lines file, so an interrupted study resumes; the table of
docs/allocation.md ("Closed-loop check", 576 runs, ~11 min wall at load 5-7 with the kernel
compiled) is::

    PYTHONPATH=src python benchmarks/study_sweep_tolerance.py --workers 2 --out /tmp/tol.jsonl
    PYTHONPATH=src python benchmarks/study_sweep_tolerance.py --workers 2 --out /tmp/tol.jsonl \
        --variants rate=8 rate=20 mu=-1e-4 mu=2e-4 offset=0.01 offset=0.2 du=-0.001
    PYTHONPATH=src python benchmarks/study_sweep_tolerance.py --out /tmp/tol.jsonl --table-only

The last table lists every sweep step whose P20 falls against the ensemble of its two points
(the unperturbed run and the counted perturbed ones): a fall whose best case (the ensemble's
highest P20 after the step minus its lowest before) is still negative is not measurement.

``--vehicles``, ``--routes``, ``--rows``, ``--variants``, ``--u-max`` narrow the grid.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

U_MAX = (1.0, 0.6, 0.4, 0.3, 0.2, 0.15)
VEHICLES = ("rigid-4x4", "rigid-6x4")
ROUTES = ("r180", "mountain")
ROWS = ("axle", "wheel")
VARIANTS = ("base", "rate", "du", "mu", "offset")
#: default size of each perturbation: record rate [Hz], u_max step [-], mu step [-], start [m]
DEFAULTS = {"base": 0.0, "rate": 12.5, "du": 0.001, "mu": 1e-4, "offset": 0.05}
MU = 0.4
OFFSET_M = 0.05
FIELDS = ("normalised_energy", "index_study_p20", "index_min_axle_p20")


def shifted_route(route, offset_m: float):
    """``route`` started ``offset_m`` later: every profile at s + offset_m, length - offset_m.

    Parameters
    ----------
    route : axlewise.road.Route
    offset_m : start offset [m], 0 <= offset_m < the first stop and well below the length

    Returns
    -------
    axlewise.road.Route
    """
    from axlewise.road import Route

    s = route.s_m[route.s_m < route.length_m - offset_m]
    s = np.append(s, route.length_m - offset_m)
    v = route.at(s + offset_m)
    ta = route.turnaround_m
    return Route(
        name=route.name,
        s_m=s,
        curvature_1pm=v["curvature_1pm"],
        elevation_m=v["elevation_m"],
        grade=v["grade"],
        speed_limit_mps=v["speed_limit_mps"],
        stops_s_m=np.clip(route.stops_s_m - offset_m, 0.0, None),
        stops_duration_s=route.stops_duration_s,
        description=route.description,
        source=route.source,
        synthetic=route.synthetic,
        turnaround_m=None if ta is None else (ta[0] - offset_m, ta[1] - offset_m),
        start_speed_mps=route.start_speed_mps,
        mu=None if route.mu is None else route.mu_at(s + offset_m),
    )


def parse_variant(variant: str) -> tuple[str, float]:
    """``"kind"`` or ``"kind=value"`` -> (kind, value), the default value of :data:`DEFAULTS`."""
    kind, _, val = variant.partition("=")
    if kind not in DEFAULTS:
        raise ValueError(f"unknown perturbation {variant!r}; use one of {sorted(DEFAULTS)}")
    return kind, float(val) if val else DEFAULTS[kind]


def run_one(vehicle: str, route: str, rows: str, u_max: float, variant: str) -> dict:
    """One run of the sweep under one perturbation; its figures and CPU time [s]."""
    import axlewise as aw
    from axlewise.road import load_route

    kind, val = parse_variant(variant)
    u = u_max
    mu = MU
    rte = load_route(route)
    ov: dict = {"sim.margin_per_wheel": rows == "wheel"}
    if kind == "rate":
        ov["sim.record_rate_hz"] = val
    elif kind == "du":
        # u_max <= 1: at 1 the change goes down (and makes the margin bind: see spread_table)
        u = u_max - abs(val) if u_max + val > 1.0 else u_max + val
    elif kind == "mu":
        mu = MU + val
    elif kind == "offset":
        rte = shifted_route(rte, val)
    ov["strategy.u_max"] = u
    t0 = time.process_time()
    res = aw.simulate(vehicle, rte, "plm-margin", mu=mu, overrides=ov)
    cpu = time.process_time() - t0
    s = aw.metrics.summary(res)
    out = {"vehicle": vehicle, "route": route, "rows": rows, "u_max": u_max, "variant": variant}
    out.update({k: float(s[k]) for k in FIELDS})
    out["stop_reason"] = s["stop_reason"]
    out["energy_battery_kwh"] = float(s["energy_battery_kwh"])
    out["cpu_s"] = cpu
    return out


def _key(d: dict) -> tuple:
    return (d["vehicle"], d["route"], d["rows"], float(d["u_max"]), d["variant"])


def load(path: Path) -> dict:
    """Results already in ``path`` by (vehicle, route, rows, u_max, variant)."""
    done = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            if line.strip():
                d = json.loads(line)
                done[_key(d)] = d
    return done


def _counts(kind: str, u_max: float) -> bool:
    """Whether a perturbation at ``u_max`` measures the tolerance: ``du`` at u_max = 1 does not
    (at 1 no margin row binds; at 0.999 they start to, a physical change, reported apart)."""
    return not (kind == "du" and u_max == 1.0)


def spread_table(done: dict) -> list[dict]:
    """Per (vehicle, route, rows, perturbation): the largest |perturbed - base| over u_max.

    Energy as a relative change; the two P20 as absolute changes. ``du`` at u_max = 1 is left
    out (:func:`_counts`).
    """
    out = []
    groups = sorted({k[:3] for k in done})
    variants = sorted({k[4] for k in done if k[4] != "base"})
    for g in groups:
        for var in variants:
            kind, _ = parse_variant(var)
            d_e, d_s, d_w, n = 0.0, 0.0, 0.0, 0
            for u in U_MAX:
                b, p = done.get((*g, u, "base")), done.get((*g, u, var))
                if b is None or p is None or not _counts(kind, u):
                    continue
                n += 1
                d_e = max(d_e, abs(p["normalised_energy"] / b["normalised_energy"] - 1.0))
                d_s = max(d_s, abs(p["index_study_p20"] - b["index_study_p20"]))
                d_w = max(d_w, abs(p["index_min_axle_p20"] - b["index_min_axle_p20"]))
            if n:
                out.append(
                    {
                        "vehicle": g[0],
                        "route": g[1],
                        "rows": g[2],
                        "variant": var,
                        "n": n,
                        "d_energy_rel": d_e,
                        "d_p20_study": d_s,
                        "d_p20_weakest": d_w,
                    }
                )
    return out


def null_differences(done: dict) -> list[float]:
    """Every counted |P20 perturbed - P20 unperturbed| (both indices; the 4x4's once, its two
    indices are the same min(I_1, I_2))."""
    out = []
    for k, d in done.items():
        b = done.get((*k[:4], "base"))
        if k[4] == "base" or b is None or not _counts(parse_variant(k[4])[0], k[3]):
            continue
        cols = ("index_study_p20",) if k[0] == "rigid-4x4" else FIELDS[1:]
        out += [abs(d[c] - b[c]) for c in cols]
    return out


def sweep_table(done: dict) -> list[str]:
    """The unperturbed sweeps: normalised energy, P20 study, P20 weakest per u_max; the largest
    fall of each P20 between consecutive u_max (negative: it fell); energy non-decreasing."""
    lines = []
    for g in sorted({k[:3] for k in done}):
        rows = [done.get((*g, u, "base")) for u in U_MAX]
        if any(r is None for r in rows):
            continue
        cells = [
            f"{r['normalised_energy']:.6f}, {r['index_study_p20']:.4f}, {r['index_min_axle_p20']:.4f}"
            for r in rows
        ]
        worst = []
        for col in ("index_study_p20", "index_min_axle_p20"):
            worst.append(min(b[col] - a[col] for a, b in itertools.pairwise(rows)))
        e_ok = all(
            b["normalised_energy"] >= a["normalised_energy"] * (1 - 1e-9)
            for a, b in itertools.pairwise(rows)
        )
        lines.append(
            f"| {g[0]} {g[1]} {g[2]} | "
            + " | ".join(cells)
            + f" | {worst[0]:+.5f}, {worst[1]:+.5f} | {'yes' if e_ok else 'NO'} |"
        )
    return lines


def _ensemble(done: dict, g: tuple, u: float, col: str) -> list[float]:
    """``col`` of the point (``g``, ``u``) in its unperturbed run and every counted perturbed one."""
    return [
        d[col] for k, d in done.items() if k[:4] == (*g, u) and _counts(parse_variant(k[4])[0], u)
    ]


def ensemble_table(done: dict) -> list[str]:
    """Every sweep step whose P20 falls in the unperturbed runs, against the ensemble.

    The ensemble of a point is its unperturbed run and every perturbed one that counts
    (:func:`_counts`). A fall is outside the measurement when even the best case, the ensemble's
    highest P20 after the step minus its lowest before, is negative.
    """
    lines = []
    for g in sorted({k[:3] for k in done}):
        for ua, ub in itertools.pairwise(U_MAX):
            for col, name in (("index_study_p20", "study"), ("index_min_axle_p20", "weakest")):
                ba, bb = done.get((*g, ua, "base")), done.get((*g, ub, "base"))
                if ba is None or bb is None or bb[col] - ba[col] >= 0.0:
                    continue

                ea, eb = _ensemble(done, g, ua, col), _ensemble(done, g, ub, col)
                best = max(eb) - min(ea)
                lines.append(
                    f"| {g[0]} {g[1]} {g[2]} | {name} | {ua:g} -> {ub:g} | {bb[col] - ba[col]:+.5f} "
                    f"| {min(ea):.4f}-{max(ea):.4f} ({len(ea)}) | {min(eb):.4f}-{max(eb):.4f} "
                    f"({len(eb)}) | {best:+.5f} |"
                )
    return lines


def print_tables(done: dict) -> None:
    """Markdown tables of the spread, of the sweeps and of the falling steps."""
    tab = spread_table(done)
    print(
        "| truck | road | rows | perturbation | runs | max dE/E | max dP20 study | max dP20 weakest |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for r in tab:
        print(
            f"| {r['vehicle']} | {r['route']} | {r['rows']} | {r['variant']} | {r['n']} | "
            f"{r['d_energy_rel']:.2e} | {r['d_p20_study']:.2e} | {r['d_p20_weakest']:.2e} |"
        )
    if tab:
        print()
        for var in sorted({r["variant"] for r in tab}):
            sel = [r for r in tab if r["variant"] == var]
            print(
                f"{var:12s} over {sum(r['n'] for r in sel):3d} pairs: max dE/E "
                f"{max(r['d_energy_rel'] for r in sel):.2e}, max dP20 "
                f"{max(max(r['d_p20_study'], r['d_p20_weakest']) for r in sel):.2e}"
            )
        for rows in ROWS:
            sel = [r for r in tab if r["rows"] == rows]
            if sel:
                print(
                    f"rows {rows}: max dP20 "
                    f"{max(max(r['d_p20_study'], r['d_p20_weakest']) for r in sel):.2e}"
                )
        m = max(max(r["d_p20_study"], r["d_p20_weakest"]) for r in tab)
        print(f"largest |dP20| over every counted perturbation: {m:.2e}")
        a = np.sort(null_differences(done))
        if a.size:
            p50, p99 = np.percentile(a, [50, 99])
            print(
                f"all {a.size} counted |dP20| (4x4: one index, study = weakest): largest "
                f"{a[-1]:.2e}, next {a[-2] if a.size > 1 else np.nan:.2e}, median {p50:.1e}, "
                f"99th percentile {p99:.1e}, RMS {np.sqrt(np.mean(a**2)):.1e}"
            )
        one = [
            (k, d["index_min_axle_p20"] - done[(*k[:4], "base")]["index_min_axle_p20"])
            for k, d in done.items()
            if parse_variant(k[4])[0] == "du" and k[3] == 1.0 and (*k[:4], "base") in done
        ]
        if one:
            k, v = max(one, key=lambda kv: abs(kv[1]))
            print(f"(not counted: u_max 1 -> 0.999, largest dP20 weakest {v:+.2e} at {k[:3]})")
    print()
    print(
        "| truck road rows | "
        + " | ".join(f"u_max {u:g}" for u in U_MAX)
        + " | worst step | E ok |"
    )
    print("|---|" + "---|" * (len(U_MAX) + 2))
    for line in sweep_table(done):
        print(line)
    print()
    print("| truck road rows | index | step | dP20 | ensemble before | after | best case |")
    print("|---|---|---|---|---|---|---|")
    for line in ensemble_table(done):
        print(line)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("sweep_tolerance.jsonl"))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--vehicles", nargs="+", default=list(VEHICLES))
    ap.add_argument("--routes", nargs="+", default=list(ROUTES))
    ap.add_argument("--rows", nargs="+", default=list(ROWS), choices=ROWS)
    ap.add_argument(
        "--variants",
        nargs="+",
        default=list(VARIANTS),
        help="base and perturbations kind or kind=value (rate [Hz], du, mu step, offset [m])",
    )
    ap.add_argument("--u-max", nargs="+", type=float, default=list(U_MAX))
    ap.add_argument("--table-only", action="store_true")
    a = ap.parse_args(argv)
    for v in a.variants:
        parse_variant(v)
    done = load(a.out)
    todo = [
        k
        for k in itertools.product(a.vehicles, a.routes, a.rows, a.u_max, a.variants)
        if k not in done
    ]
    if not a.table_only and todo:
        print(f"{len(todo)} runs to do, {len(done)} in {a.out}; load {os.getloadavg()}", flush=True)
        with a.out.open("a") as fh:
            if a.workers <= 1:
                for k in todo:
                    d = run_one(*k)
                    fh.write(json.dumps(d) + "\n")
                    fh.flush()
                    done[_key(d)] = d
                    print(k, f"{d['cpu_s']:.0f} s", flush=True)
            else:
                with ProcessPoolExecutor(a.workers) as ex:
                    futs = {ex.submit(run_one, *k): k for k in todo}
                    for f in as_completed(futs):
                        d = f.result()
                        fh.write(json.dumps(d) + "\n")
                        fh.flush()
                        done[_key(d)] = d
                        print(futs[f], f"{d['cpu_s']:.0f} s", flush=True)
    print_tables(done)
    return 0


if __name__ == "__main__":
    sys.exit(main())
