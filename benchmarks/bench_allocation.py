"""Allocation speed: microseconds per call per strategy, next to daqp, on the same problems.

    python benchmarks/bench_allocation.py [--problems 10000] [--seed 1]
    python benchmarks/bench_allocation.py --ab OTHER/src [--rounds 3]


Prints, per strategy, (a) microseconds per call inside compiled code (a jitted loop over the
problems that refills one ProblemArrays in place, as the simulation does) and (b) from Python
(:class:`axlewise.control.allocation.fast.Allocator`, and the convenience ``allocate()``), and
daqp (``daqp.Model``: update + solve per problem, from Python) on the same problems in the same
run, with the ratios. Targets (issue 5): ``plm`` <= 1 us inside compiled code; from Python,
faster than daqp. Nothing is asserted: this is a benchmark, not a test.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from axlewise.control.allocation import (
    STRATEGIES,
    AllocationProblem,
    allocate,
    make_params,
    new_output,
    new_state,
)
from axlewise.control.allocation.fast import Allocator
from axlewise.control.allocation.problem import PACKED_FIELDS, new_problem_arrays

TOPOLOGIES = {  # per axle: (machine, static share)
    "4x4": [(True, 0.42), (True, 0.58)],
    "6x4": [(False, 0.35), (True, 0.35), (True, 0.30)],
    "8x4": [(False, 0.22), (False, 0.22), (True, 0.29), (True, 0.27)],
}
#: a three-machine layout, measured separately for the safety-aware strategies (issue 14: <= 2 us
#: for 2-3 machines); not in TOPOLOGIES, so the table above stays comparable with earlier runs
THREE_MACHINES = {"6x6": [(True, 0.35), (True, 0.35), (True, 0.30)]}


def random_problems(topo: str, m: int, rng: np.random.Generator, creep: bool = False):
    """m packed problems (m, 17, n) and requests (m,) of one topology (``creep``: with the tyres'
    creep loss k = v / 4 (2 / K), K of 0.3-1.5 MN per wheel end, as ``sim.allocation_creep``)."""
    axles = {**TOPOLOGIES, **THREE_MACHINES}[topo]
    n = len(axles)
    packed = np.zeros((m, len(PACKED_FIELDS), n))
    req = np.zeros(m)
    share = np.array([s for _, s in axles])
    for k in range(m):
        mass = rng.choice([10e3, 18e3, 26e3, 32e3])
        mu = rng.uniform(0.1, 1.0)
        v = rng.uniform(0.0, 30.0)
        fz = mass * 9.81 * share * rng.uniform(0.8, 1.2, n)
        fy = mass * rng.uniform(0.0, 3.0) * share
        h = np.sqrt(np.maximum((mu * fz) ** 2 - fy**2, 0.0))
        has = np.array([a for a, _ in axles])
        fmax = np.where(has, rng.uniform(10e3, 80e3, n), 0.0)
        fmin = -fmax * rng.uniform(0.5, 1.0, n)
        a = np.where(has, rng.uniform(1e-6, 1e-5, n), 0.0)
        b = np.where(has, rng.uniform(0.0, 0.2, n), 0.0)
        c = np.where(has, rng.uniform(200.0, 3000.0, n), 0.0)
        off = np.where(has, c * rng.choice([0.0, 0.8], n), 0.0)
        bmin = -np.full(n, 95e3)
        k_creep = 0.5 * v / rng.uniform(3e5, 1.5e6, n) if creep else np.zeros(n)
        # the first 13 fields (the per-wheel data appended after them stay 0: the axle rows)
        packed[k, :13] = np.stack(
            [fmin, fmax, a, b, c, off, bmin, np.full(n, 1e-5), np.full(n, v), h, fz, fy, k_creep]
        )
        lo = np.maximum(fmin + bmin, -h).sum()
        hi = np.minimum(fmax, h).sum()
        req[k] = rng.uniform(lo, hi) if rng.uniform() < 0.95 else rng.choice([lo, hi]) * 1.5
    return packed, req


@njit(cache=True)
def _fill(prob, packed_k):
    n = packed_k.shape[1]
    for i in range(n):
        prob.em_force_min_n[i] = packed_k[0, i]
        prob.em_force_max_n[i] = packed_k[1, i]
        prob.em_loss_a_w_per_n2[i] = packed_k[2, i]
        prob.em_loss_b_w_per_n[i] = packed_k[3, i]
        prob.em_loss_c_w[i] = packed_k[4, i]
        prob.em_loss_off_w[i] = packed_k[5, i]
        prob.brake_force_min_n[i] = packed_k[6, i]
        prob.brake_loss_a_w_per_n2[i] = packed_k[7, i]
        prob.axle_speed_mps[i] = packed_k[8, i]
        prob.friction_limit_n[i] = packed_k[9, i]
        prob.axle_fz_n[i] = packed_k[10, i]
        prob.axle_fy_n[i] = packed_k[11, i]
        prob.creep_w_per_n2[i] = packed_k[12, i]


@njit
def _loop(fn, prob, packed, req, params, state, out):
    s = 0.0
    for k in range(packed.shape[0]):
        _fill(prob, packed[k])
        s += fn(prob, req[k], 0.01 * k, params, state, out)
    return s


@njit
def _null(prob, request_n, time_s, params, state, out):
    return 0


def _time(fn, *args, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t)
    return best


def _daqp_setup(packed_k, r):
    n = packed_k.shape[1]
    fmin, fmax, a, b, _c, _off, bmin, ab, v, h, _fz, _fy = packed_k[:12]
    s = 1e3
    H = np.diag(np.r_[np.where(a > 0, 2 * a, 1e-6), 2 * ab] * s * s)
    f = np.r_[b, -v] * s
    A = np.zeros((n + 1, 2 * n))
    for i in range(n):
        A[i, i] = A[i, n + i] = 1.0
    A[n] = 1.0
    bu = np.r_[fmax, np.zeros(n), h, r] / s
    bl = np.r_[fmin, bmin, -h, r] / s
    sense = np.zeros(3 * n + 1, dtype=np.int32)
    sense[-1] = 5
    return H, f, A, bu, bl, sense


AB_STRATEGIES = ("plm", "plm-margin", "ilplm-exact", "ilplm-margin", "plm-weighted")
AB_TOPOLOGIES = ("4x4", "6x4", "8x4", "6x6")


def compiled_times(per: int = 2000, seed: int = 1, repeat: int = 7) -> dict[str, float]:
    """us per call inside compiled code, per ``topology:strategy`` (best of ``repeat``)."""
    rng = np.random.default_rng(seed)
    params = make_params(u_max=0.5, weight=1.0)
    out_t = {}
    for topo in AB_TOPOLOGIES:
        packed, req = random_problems(topo, per, rng)
        n = packed.shape[2]
        for name in AB_STRATEGIES:
            prob = new_problem_arrays(n)
            out = new_output(n)
            fn = STRATEGIES[name]
            _loop(fn, prob, packed[:2], req[:2], params, new_state(), out)
            t = _time(_loop, fn, prob, packed, req, params, new_state(), out, repeat=repeat)
            out_t[f"{topo}:{name}"] = t / per * 1e6
    return out_t


def ab(other_src: str, rounds: int) -> None:
    """A/B: this checkout against ``other_src`` (e.g. main's ``src``), alternating processes."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    here = str(Path(__file__).resolve().parents[1] / "src")
    code = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); import bench_allocation as b; "
        "print(json.dumps(b.compiled_times()))"
    )
    best: dict[str, dict[str, float]] = {"this": {}, "other": {}}
    for k in range(rounds):
        for label, src in (("other", other_src), ("this", here)):
            env = {**os.environ, "PYTHONPATH": src}
            load = os.getloadavg()[0]
            res = subprocess.run(
                [sys.executable, "-c", code, str(Path(__file__).resolve().parent)],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            times = json.loads(res.stdout.strip().splitlines()[-1])
            for key, v in times.items():
                best[label][key] = min(best[label].get(key, np.inf), v)
            print(f"round {k + 1} {label:<5} (load {load:.1f}) done", flush=True)
    print(f"{'topology:strategy':<20} {'other us':>9} {'this us':>8} {'ratio':>6}")
    for key in best["this"]:
        o, t = best["other"][key], best["this"][key]
        print(f"{key:<20} {o:>9.3f} {t:>8.3f} {t / o:>6.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument(
        "--creep",
        action="store_true",
        help="problems with the tyres' creep loss (sim.allocation_creep); daqp then solves without it",
    )
    ap.add_argument(
        "--ab", metavar="SRC", help="A/B inside compiled code against another checkout's src"
    )
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds for --ab")
    args = ap.parse_args()
    if args.ab:
        ab(args.ab, args.rounds)
        return
    import daqp

    rng = np.random.default_rng(args.seed)
    per = args.problems // len(TOPOLOGIES)
    groups = {t: random_problems(t, per, rng, args.creep) for t in TOPOLOGIES}
    total = per * len(TOPOLOGIES)
    # the safety-aware strategies at u_max = 0.5 (binding on part of the problems) and w = 1
    params = make_params(u_max=0.5, weight=1.0)
    print(f"{total} problems ({per} each of {', '.join(TOPOLOGIES)})")

    # daqp reference (update + solve per problem, from Python) and agreement with plm
    t_daqp = 0.0
    max_diff = 0.0
    for _topo, (packed, req) in groups.items():
        n = packed.shape[2]
        model = daqp.Model()
        model.setup(*_daqp_setup(packed[0], req[0]))
        data = [_daqp_setup(packed[k], req[k]) for k in range(per)]  # built outside the timing
        xs = [None] * per

        def daqp_loop(model=model, data=data, xs=xs):
            for k, (H, f, _A, bu, bl, _sense) in enumerate(data):
                model.update(H=H, f=f, bupper=bu, blower=bl)
                xs[k] = model.solve()[0]

        t_daqp += _time(daqp_loop)
        al = Allocator(n, "plm")
        for k in range(per):
            lo = np.maximum(packed[k, 0] + packed[k, 6], -packed[k, 9]).sum()
            hi = np.minimum(packed[k, 1], packed[k, 9]).sum()
            if lo < req[k] < hi:
                al(packed[k], req[k])
                x = np.asarray(xs[k]) * 1e3
                max_diff = max(
                    max_diff,
                    float(np.max(np.abs(x[:n] - al.em_force_n))),
                    float(np.max(np.abs(x[n:] - al.brake_force_n))),
                )
    us_daqp = t_daqp / total * 1e6
    print(
        f"daqp.Model update+solve from Python: {us_daqp:.2f} us/call; max |plm - daqp| = {max_diff:.2e} N (deliverable requests)"
    )

    # compiled-loop overhead (refill + call of a strategy that does nothing)
    t_null = 0.0
    for _topo, (packed, req) in groups.items():
        n = packed.shape[2]
        prob = new_problem_arrays(n)
        out = new_output(n)
        _loop(_null, prob, packed[:2], req[:2], params, new_state(), out)
        t_null += _time(_loop, _null, prob, packed, req, params, new_state(), out)
    us_null = t_null / total * 1e6

    header = f"{'strategy':<12} {'compiled us':>11} {'net us':>7} {'Python us':>10} {'allocate() us':>14} {'daqp/Python':>12}"
    print(f"compiled-loop overhead (refill + empty strategy): {us_null:.3f} us/call")
    print(header)
    compiled = {}
    for name, fn in STRATEGIES.items():
        t_c = 0.0
        t_p = 0.0
        for _topo, (packed, req) in groups.items():
            n = packed.shape[2]
            prob = new_problem_arrays(n)
            out = new_output(n)
            _loop(fn, prob, packed[:2], req[:2], params, new_state(), out)
            t_c += _time(_loop, fn, prob, packed, req, params, new_state(), out)
            al = Allocator(n, name, params=params)
            al(packed[0], req[0])

            def py_loop(al=al, packed=packed, req=req):
                for k in range(packed.shape[0]):
                    al(packed[k], req[k])

            t_p += _time(py_loop)
        # the convenience API on a subset
        sub = 300
        packed, req = groups["4x4"]
        probs = [
            AllocationProblem(
                *packed[k, :10],
                force_request_n=req[k],
                axle_fz_n=packed[k, 10],
                axle_fy_n=packed[k, 11],
            )
            for k in range(sub)
        ]
        t0 = time.perf_counter()
        for p in probs:
            allocate(p, name, params=params)
        us_api = (time.perf_counter() - t0) / sub * 1e6
        us_c = t_c / total * 1e6
        us_p = t_p / total * 1e6
        compiled[name] = us_c
        print(
            f"{name:<12} {us_c:>11.3f} {us_c - us_null:>7.3f} {us_p:>10.3f} {us_api:>14.1f} {us_daqp / us_p:>11.1f}x"
        )
    print(
        "ratios: daqp/Python > 1 means the Allocator path from Python is faster than daqp from Python"
    )
    print(
        f"plm inside compiled code: {compiled['plm']:.3f} us/call (target <= 1 us); daqp from Python is {us_daqp / compiled['plm']:.0f}x that"
    )
    safe = [s for s in ("plm-margin", "plm-weighted", "ilplm-margin") if s in compiled]
    if safe:
        print(
            "safety-aware strategies inside compiled code (target <= 2 us, 2 machines per truck here): "
            + ", ".join(f"{s} {compiled[s]:.3f} us" for s in safe)
        )
        packed, req = random_problems("6x6", per, rng)
        n = packed.shape[2]
        line = []
        for name in ("plm", "ilplm-exact", *safe):
            prob = new_problem_arrays(n)
            out = new_output(n)
            fn = STRATEGIES[name]
            _loop(fn, prob, packed[:2], req[:2], params, new_state(), out)
            line.append(
                f"{name} {_time(_loop, fn, prob, packed, req, params, new_state(), out) / per * 1e6:.3f} us"
            )
        print("three machines (6x6), compiled: " + ", ".join(line))


if __name__ == "__main__":
    main()
