"""The fast Magic Formula (``sim.tyre_mf = "fast"``) against the exact one: error and speed.

1. **Error** (``--error``): the forces of ``mf_forces_fast`` and ``mf_forces_exact`` on a grid of
   (kappa, alpha, F_z, mu) for every PAC2002 preset (``src/axlewise/data/tyres``) and every
   PAC2002/MF 5.2 ``.tir`` of ``/work/shared/data/tyres`` (``--tir-dir``), shifts off (the
   default) and on: max abs error of F_x, F_y, dF_x/dkappa, relative to the friction force
   mu F_z of the point (the forces' scale), and the max abs error where |F| > 1 % of mu F_z.
   Also the fast path's own dF_x/dkappa against a central finite difference of its F_x.
2. **Speed** (default): a compiled loop that mimics the plant step: 4 or 6 wheels with their
   own loads, every step's slips and loads depending on the previous step's forces (a
   semi-implicit wheel update with dF_x/dkappa, load transfer from the forces), so the calls
   form the same dependent chains as in the closed loop. Three ways, alternating, CPU time,
   medians: exact and scalar fast through the row's flag (``mf_forces``, one wheel at a time,
   as the plant's fallback), and the fast lanes (``mf_forces_lanes``: every wheel's slips,
   one vectorised call, then the updates, as the plant's default path). Printed in ns per
   tyre evaluation, with the machine load.
3. ``--loop``: the closed loop (rigid-4x4 and rigid-6x4, r1758, plm, mu 0.4) with
   ``sim.tyre_mf`` exact and fast alternating in one process (the same compiled kernel: the
   path is data), CPU-time real-time factors. Against other trees: ``bench_kernel.py loop
   --current-set sim.tyre_mf=...``.
4. ``--fit`` reproduces the polynomial coefficients of ``axlewise.vehicle._fastmath``.

Run: ``python benchmarks/bench_mf_fast.py [--error] [--loop] [--fit] [--repeats 7]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def fit() -> None:
    """Near-minimax fits (Lawson's IRLS on Chebyshev nodes) with the end values pinned."""

    def lawson(target, a, weight, iters=200):
        w = np.ones(len(target))
        for _ in range(iters):
            sw = np.sqrt(w) * weight
            c, *_ = np.linalg.lstsq(a * sw[:, None], target * sw, rcond=None)
            err = np.abs((a @ c - target) * weight)
            w = w * err + 1e-300
            w /= w.sum()
        return c

    r = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, 8000))
    r = r[(r > 0) & (r < 1)]
    s = r * r
    n = 10  # atan(r) = r (pi/4 + (s - 1) Q(s)): P(1) = pi/4 exactly
    q = lawson(
        (np.arctan(r) / r - np.pi / 4) / (s - 1), np.vander(s, n, increasing=True), r * (1 - s)
    )
    p = np.zeros(n + 1)
    p[0] = np.pi / 4
    p[:n] -= q
    p[1:] += q
    rr = np.linspace(0, 1, 400001)[1:]
    print("atan P (degree 10 in r^2):", [float(x) for x in p])
    print("  max abs error", np.max(np.abs(rr * np.polyval(p[::-1], rr * rr) - np.arctan(rr))))
    y = np.pi * np.cos(np.linspace(0, np.pi / 2, 8000))
    y = y[y > 0]
    u = (y / np.pi) ** 2
    a = np.vander(u, 7, increasing=True)
    k = np.arange(8)
    cs = np.concatenate([[1.0], lawson((np.sin(y) / y - 1) / u, a, y * u)]) / np.pi ** (2 * k)
    cc = np.concatenate([[1.0], lawson((np.cos(y) - 1) / u, a, u)]) / np.pi ** (2 * k)
    yy = np.linspace(-np.pi, np.pi, 400001)
    print("sin S (degree 7 in y^2):", [float(x) for x in cs])
    print("  max abs error", np.max(np.abs(yy * np.polyval(cs[::-1], yy * yy) - np.sin(yy))))
    print("cos C (degree 7 in y^2):", [float(x) for x in cc])
    print("  max abs error", np.max(np.abs(np.polyval(cc[::-1], yy * yy) - np.cos(yy))))


def tyres(tir_dir: Path):
    """(label, TyreSpec) of every PAC2002 preset and readable .tir file."""
    from axlewise.specs import load_tyre
    from axlewise.vehicle.tir import read_tir

    out = []
    for p in sorted((REPO / "src/axlewise/data/tyres").glob("*.toml")):
        t = load_tyre(p.stem)
        if t.model == "pac2002":
            out.append((p.stem, t))
    for p in sorted(tir_dir.rglob("*.tir")) if tir_dir.is_dir() else []:
        try:
            out.append((p.name, read_tir(p)))
        except Exception as exc:  # noqa: BLE001 (report and go on)
            print(f"  skipped {p.name}: {exc}")
    return out


def error(tir_dir: Path) -> None:
    from numba import njit

    from axlewise.vehicle.tyre import (
        C_FAST,
        fast_shape_violations,
        mf_forces_exact,
        mf_forces_fast,
        pack_mf,
    )

    @njit(cache=False, error_model="numpy")
    def grid(mf, fzs, kappas, alphas, mus, fast):
        n = fzs.size * kappas.size * alphas.size * mus.size
        out = np.empty((n, 5))
        j = 0
        for fz in fzs:
            for mu in mus:
                for k in kappas:
                    for a in alphas:
                        if fast:
                            fx, fy, d = mf_forces_fast(mf, 0, fz, k, a, mu)
                        else:
                            fx, fy, d = mf_forces_exact(mf, 0, fz, k, a, mu)
                        out[j, 0], out[j, 1], out[j, 2] = fx, fy, d
                        out[j, 3], out[j, 4] = fz, mu
                        j += 1
        return out

    kappas = np.concatenate([-np.geomspace(1.0, 1e-6, 60), [0.0], np.geomspace(1e-6, 1.0, 60)])
    alphas = np.concatenate([-np.geomspace(0.5, 1e-6, 40), [0.0], np.geomspace(1e-6, 0.5, 40)])
    mus = np.array([0.2, 0.4, 0.8, 1.2])
    print(
        "error of the fast path: max |fast - exact| / (mu_scale F_z) over "
        f"{kappas.size} kappa x {alphas.size} alpha x 8 F_z (0.1-2.5 F_z0) x {mus.size} mu_scale"
    )
    print(
        f"  {'tyre':40s} {'shifts':6s} {'Fx':>9s} {'Fy':>9s} {'dFx/dk':>9s}  {'Fx rel>1%':>9s} {'Fy rel>1%':>9s}  FD dFx"
    )
    worst = np.zeros(5)
    for label, t in tyres(tir_dir):
        for shifts in (False, True):
            row = pack_mf(t.model_copy(update={"mf_include_shifts": shifts}))
            bad = fast_shape_violations(row)
            if bad:
                print(f"  {label:40s} {shifts!s:6s} fast path not valid: {', '.join(bad)}")
                continue
            row[C_FAST] = 1.0
            mf = row[None, :]
            fzs = row[0] * np.array([0.1, 0.3, 0.6, 1.0, 1.3, 1.7, 2.0, 2.5])
            ex = grid(mf, fzs, kappas, alphas, mus, False)
            fa = grid(mf, fzs, kappas, alphas, mus, True)
            scale = np.abs(ex[:, 3] * ex[:, 4])
            e = np.abs(fa[:, :3] - ex[:, :3]) / scale[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.abs(fa[:, :2] - ex[:, :2]) / np.abs(ex[:, :2])
            big = np.abs(ex[:, :2]) > 0.01 * scale[:, None]
            relx = float(np.max(rel[big[:, 0], 0])) if big[:, 0].any() else 0.0
            rely = float(np.max(rel[big[:, 1], 1])) if big[:, 1].any() else 0.0
            fd = fd_check(mf, fzs)
            worst = np.maximum(worst, [*e.max(axis=0), relx, rely])
            print(
                f"  {label:40s} {shifts!s:6s} {e[:, 0].max():9.2e} {e[:, 1].max():9.2e} "
                f"{e[:, 2].max():9.2e}  {relx:9.2e} {rely:9.2e}  {fd:8.1e}"
            )
    print("  worst: " + " ".join(f"{x:.2e}" for x in worst))


def fd_check(mf, fzs) -> float:
    """Max |dFx/dkappa - central difference| / max(|dFx/dkappa|, 0.01 K_x) of the fast path."""
    from axlewise.vehicle.tyre import mf_forces_fast, mf_slip_stiffness

    worst = 0.0
    for fz in fzs:
        kx0 = mf_slip_stiffness(mf, 0, fz)
        for k in np.linspace(-0.9, 0.9, 37):
            for a in (0.0, 0.02, -0.1):
                h = 1e-6
                fp = mf_forces_fast(mf, 0, fz, k + h, a, 1.0)[0]
                fm = mf_forces_fast(mf, 0, fz, k - h, a, 1.0)[0]
                d = mf_forces_fast(mf, 0, fz, k, a, 1.0)[2]
                # the analytic derivative leaves out the weight's own kappa-dependence (§4.5);
                # compare at alpha = 0, where G = 1, and report the rest separately
                if a == 0.0:
                    worst = max(worst, abs(d - (fp - fm) / (2 * h)) / max(abs(d), 0.01 * kx0))
    return worst


def make_loop(fn):
    from numba import njit

    @njit(cache=False, error_model="numpy")  # as the plant step (inlined callees take it)
    def loop(mf, rows, nts, fz_static, transfer, n_steps):
        """A plant-like chain: wheel spin (semi-implicit), load transfer, lateral drift."""
        nw = rows.size
        dt = 0.002
        rr = 0.47
        jw = 20.0
        om = np.empty(nw)
        v = 20.0
        for w in range(nw):
            om[w] = v / rr
        ax = 0.0
        ay = 0.0
        acc = 0.0
        mass = 2000.0 * nw
        for k in range(n_steps):
            # drive/brake torque: a triangle wave (traction, braking, through the peak)
            ph = (k % 4000) / 2000.0 - 1.0
            tq = 9000.0 * (1.0 - 2.0 * abs(ph)) - 1500.0
            fx_sum = 0.0
            fy_sum = 0.0
            for w in range(nw):
                fz = fz_static[w] + transfer[w] * ax + 0.1 * fz_static[w] * ay * (1 - 2 * (w % 2))
                kappa = (rr * om[w] - v) / v
                alpha = 0.01 * (1 + (w // 2)) - 0.002 * ay
                nt = nts[w]
                fx, fy, dfx = fn(mf, rows[w], fz / nt, kappa, alpha, 0.5)
                fx *= nt
                fy *= nt
                slope = dfx
                if kappa != 0.0:
                    sec = fx / (nt * kappa)
                    if sec > slope:
                        slope = sec
                kw = max(slope * nt * rr / v, 0.0)
                om[w] += dt * (tq - rr * fx) / (jw + dt * rr * kw)
                fx_sum += fx
                fy_sum += fy
            ax = fx_sum / mass
            ay = fy_sum / mass
            v = min(max(v + dt * ax, 5.0), 30.0)
            acc += fx_sum + fy_sum
        return acc

    return loop


def make_loop_lanes():
    """The same chain as :func:`make_loop`, the tyres evaluated as the plant's fast path does:
    every wheel's slips first, one vectorised ``mf_forces_lanes`` call, then the updates."""
    from numba import njit

    from axlewise.vehicle.tyre import L_ALPHA, L_DFX, L_FX, L_FY, L_FZ, L_KAPPA, L_MU, LANES
    from axlewise.vehicle.tyre import mf_forces_lanes as lanes_fn

    @njit(cache=False, error_model="numpy")
    def loop(lanes, rows, nts, fz_static, transfer, n_steps):
        nw = rows.size
        dt = 0.002
        rr = 0.47
        jw = 20.0
        om = np.empty(nw)
        v = 20.0
        for w in range(nw):
            om[w] = v / rr
        ax = 0.0
        ay = 0.0
        acc = 0.0
        mass = 2000.0 * nw
        n_lanes = lanes.size // lanes.size * LANES  # run-time lane count (see mf_forces_lanes)
        for k in range(n_steps):
            ph = (k % 4000) / 2000.0 - 1.0
            tq = 9000.0 * (1.0 - 2.0 * abs(ph)) - 1500.0
            for w in range(nw):
                fz = fz_static[w] + transfer[w] * ax + 0.1 * fz_static[w] * ay * (1 - 2 * (w % 2))
                lanes[L_FZ * LANES + w] = fz / nts[w]
                lanes[L_KAPPA * LANES + w] = (rr * om[w] - v) / v
                lanes[L_ALPHA * LANES + w] = 0.01 * (1 + (w // 2)) - 0.002 * ay
                lanes[L_MU * LANES + w] = 0.5
            lanes_fn(lanes, n_lanes)
            fx_sum = 0.0
            fy_sum = 0.0
            for w in range(nw):
                nt = nts[w]
                kappa = lanes[L_KAPPA * LANES + w]
                fx = lanes[L_FX * LANES + w] * nt
                fy = lanes[L_FY * LANES + w] * nt
                slope = lanes[L_DFX * LANES + w]
                if kappa != 0.0:
                    sec = fx / (nt * kappa)
                    if sec > slope:
                        slope = sec
                kw = max(slope * nt * rr / v, 0.0)
                om[w] += dt * (tq - rr * fx) / (jw + dt * rr * kw)
                fx_sum += fx
                fy_sum += fy
            ax = fx_sum / mass
            ay = fy_sum / mass
            v = min(max(v + dt * ax, 5.0), 30.0)
            acc += fx_sum + fy_sum
        return acc

    return loop


def speed(repeats: int, n_steps: int) -> None:
    from axlewise.specs import load_tyre
    from axlewise.vehicle.tyre import C_FAST, mf_forces, pack_lanes, pack_mf

    loop = make_loop(mf_forces)
    loop_lanes = make_loop_lanes()
    a = pack_mf(load_tyre("truck-385-65r22.5"))
    b = pack_mf(load_tyre("truck-315-80r22.5"))
    cases = {
        "4x4 (4 wheels, 2 rows)": (np.array([0, 0, 1, 1]), np.array([1.0, 1.0, 2.0, 2.0])),
        "6x4 (6 wheels, 3 rows)": (np.array([0, 0, 1, 1, 2, 2]), np.array([1.0, 1.0, 2, 2, 2, 2])),
    }
    print(f"speed: plant-like dependent loop, {n_steps} steps, median CPU time of {repeats}")
    for name, (rows, nts) in cases.items():
        mf_exact = np.vstack([a, b, b][: rows.max() + 1])
        mf_fast = mf_exact.copy()
        mf_fast[:, C_FAST] = 1.0
        fz_static = np.where(rows == 0, 40e3, 55e3) + 1e3 * np.arange(rows.size)
        transfer = np.where(rows == 0, -3000.0, 2000.0)
        args = (rows, nts, fz_static, transfer)
        lanes = pack_lanes(mf_fast, rows)
        runs = {
            "exact": lambda n, m=mf_exact, a=args: loop(m, *a, n),
            "fast, per wheel": lambda n, m=mf_fast, a=args: loop(m, *a, n),
            "fast, lanes": lambda n, la=lanes, a=args: loop_lanes(la, *a, n),
        }
        res = {tag: fn(2000) for tag, fn in runs.items()}
        t = {tag: [] for tag in runs}
        for _ in range(repeats):
            for tag, fn in runs.items():
                c = time.process_time()
                fn(n_steps)
                t[tag].append((time.process_time() - c) / (n_steps * rows.size) * 1e9)
        me = statistics.median(t["exact"])
        print(f"  {name} [ns per tyre per step, median (min)]")
        for tag in runs:
            m = statistics.median(t[tag])
            print(
                f"    {tag:16s} {m:6.1f} ({min(t[tag]):.1f})  exact/this {me / m:5.2f}  "
                f"loop result rel. to exact {abs(res[tag] / res['exact'] - 1):.1e}"
            )
    print(f"  load {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def closed_loop(repeats: int) -> None:
    import axlewise as aw

    print(f"closed loop, r1758, plm, mu 0.4: CPU-time real-time factor, {repeats} alternating runs")
    for veh in ("rigid-4x4", "rigid-6x4"):
        aw.simulate(veh, "circle-200m", "plm", mu=0.8)  # compile or load
        t: dict[str, list[float]] = {"exact": [], "fast": []}
        for rep in range(repeats):
            for mode in ("exact", "fast") if rep % 2 == 0 else ("fast", "exact"):
                c = time.process_time()
                r = aw.simulate(veh, "r1758", "plm", mu=0.4, overrides={"sim.tyre_mf": mode})
                t[mode].append(r.metadata["simulated_time_s"] / (time.process_time() - c))
        me, mf = statistics.median(t["exact"]), statistics.median(t["fast"])
        runs = "; ".join(f"{k} " + " ".join(f"{x:.0f}" for x in v) for k, v in t.items())
        print(f"  {veh}: exact {me:.0f}x, fast {mf:.0f}x, fast/exact {mf / me:.2f} (runs: {runs})")
    print(f"  load {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--error", action="store_true")
    ap.add_argument("--fit", action="store_true")
    ap.add_argument("--loop", action="store_true")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--tir-dir", type=Path, default=Path("/work/shared/data/tyres"))
    args = ap.parse_args()
    if args.fit:
        fit()
    if args.error:
        error(args.tir_dir)
    if args.loop:
        closed_loop(args.repeats)
    if not (args.fit or args.error or args.loop):
        speed(args.repeats, args.steps)
