"""Cost of the tyre-model seam (issue 13 item 2).

1. The tyre call alone: a compiled loop over 1 million (F_z, kappa, alpha) points calling the
   Magic Formula directly (``mf_forces``, the code before the seam) and through the integer
   dispatch (``tyre_forces``) on the same packed rows, alternating, medians; and the brush
   model through the dispatch.
2. The closed loop A/B: ``--ab OTHER_SRC`` runs this script's loop timing in alternating
   subprocesses with ``PYTHONPATH`` = this checkout's ``src`` and ``OTHER_SRC`` (e.g. main's),
   each with its own numba cache, and prints the medians (after one warm-up run each).

Times are CPU times of the process (``time.process_time``: a shared machine's other load
disturbs them less than wall times). Run:
``python benchmarks/bench_tyre_models.py [--ab /path/to/main/src] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

CASES = (("rigid-4x4", "r1758"), ("rigid-6x4", "mountain"))


def loop_times() -> None:
    """Wall time of one closed-loop run per case (plm, mu 0.4), printed as 'case seconds'."""
    import axlewise as aw

    for vehicle, route in CASES:
        aw.simulate(vehicle, route, "plm", mu=0.4)  # warm (compile / load the cache)
        t = time.process_time()
        aw.simulate(vehicle, route, "plm", mu=0.4)
        print(f"{vehicle}/{route} {time.process_time() - t:.4f}", flush=True)


def tyre_call(repeats: int) -> None:
    import numpy as np
    from numba import njit

    from axlewise.specs import load_tyre
    from axlewise.vehicle.tyre import mf_forces, pack_mf
    from axlewise.vehicle.tyres import pack_tyre, tyre_forces

    @njit(cache=False)
    def direct(mf, fz, k, a):
        s = 0.0
        for j in range(fz.size):
            fx, fy, d = mf_forces(mf, 0, fz[j], k[j], a[j], 1.0)
            s += fx + fy + d
        return s

    @njit(cache=False)
    def dispatched(rows, fz, k, a):
        s = 0.0
        for j in range(fz.size):
            fx, fy, d = tyre_forces(rows, 0, fz[j], k[j], a[j], 1.0)
            s += fx + fy + d
        return s

    rng = np.random.default_rng(0)
    n = 1_000_000
    fz, k, a = rng.uniform(5e3, 6e4, n), rng.uniform(-0.3, 0.3, n), rng.uniform(-0.2, 0.2, n)
    pac = load_tyre("truck-315-80r22.5")
    mf, rows = pack_mf(pac)[None, :], pack_tyre(pac)[None, :]
    brush = pack_tyre(load_tyre("truck-315-80r22.5-brush"))[None, :]
    assert direct(mf, fz, k, a) == dispatched(rows, fz, k, a)  # (compiles both)
    dispatched(brush, fz, k, a)
    res = {"mf_forces (direct)": [], "tyre_forces, pac2002": [], "tyre_forces, brush": []}
    for _ in range(repeats):
        for name, fn, arr in (
            ("mf_forces (direct)", direct, mf),
            ("tyre_forces, pac2002", dispatched, rows),
            ("tyre_forces, brush", dispatched, brush),
        ):
            t = time.process_time()
            fn(arr, fz, k, a)
            res[name].append((time.process_time() - t) / n * 1e9)
    print(f"tyre call, {n} points, median of {repeats} [ns per call]")
    for name, v in res.items():
        print(f"  {name:22s} {statistics.median(v):7.2f}  (min {min(v):.2f})")


def ab(other_src: str, repeats: int) -> None:
    here = str(Path(__file__).resolve().parents[1] / "src")
    srcs = {"this": here, "other": str(Path(other_src).resolve())}
    times: dict[str, dict[str, list[float]]] = {k: {} for k in srcs}
    for _ in range(repeats):
        for tag, src in srcs.items():
            env = dict(os.environ, PYTHONPATH=src)
            env["AXLEWISE_CACHE_DIR"] = (
                env.get("AXLEWISE_CACHE_DIR", "/tmp/cache-bench") + f"-{tag}"
            )
            out = subprocess.run(
                [sys.executable, __file__, "--loop"], env=env, capture_output=True, text=True
            )
            if out.returncode:
                raise SystemExit(out.stderr)
            for line in out.stdout.split("\n"):
                if line.strip():
                    case, sec = line.split()
                    times[tag].setdefault(case, []).append(float(sec))
    print(f"closed loop, plm, mu 0.4: median CPU time of {repeats} alternating runs [s]")
    for case in times["this"]:
        ta, tb = times["this"][case], times["other"][case]
        a, b = statistics.median(ta), statistics.median(tb)
        print(
            f"  {case:20s} this {a:.3f} (min {min(ta):.3f})  other {b:.3f} (min {min(tb):.3f})"
            f"  ratio of medians {a / b:.3f}, of minima {min(ta) / min(tb):.3f}"
        )


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--ab", metavar="OTHER_SRC")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--loop", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.loop:
        loop_times()
    else:
        tyre_call(args.repeats)
        if args.ab:
            ab(args.ab, args.repeats)
