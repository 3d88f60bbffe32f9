"""Issue 14: on the 6x4 no split of the longitudinal force raises both the study's index
(eq 5.26) and the weakest axle's index (docs/allocation.md, "Closed-loop check").

The study's index of the 6x4 is min(I_1, I_2 + I_3) and is decided by the steered front axle,
which has no machine. A strategy that only moves longitudinal force between the two driven
tandem axles can change the front axle's index only through the lateral force balance: a tandem
axle with less longitudinal force has more lateral grip, takes a larger share of the tandem's
lateral force, and the yaw-moment balance shifts lateral force to the front when that share
moves to the rearmost axle. This script sweeps a fixed split of the tandem's force, the share
``s`` on axle 3 (the rearmost), with an in-process plug-in strategy ``tandem-split`` that never
brakes the front axle unless the tandem cannot take the request, and prints the P20 of the
three indices and the front axle's, with plm and plm-margin for reference.

If the two indices moved in the same direction with ``s``, some split would raise both; the
table shows they move in opposite directions.

Run: ``python benchmarks/study_tandem_split.py [--route mountain] [--mu 0.4]`` (a minute or two
per run; the plug-in compiles once, uncached).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from numba import njit
from pydantic import Field

import axlewise as aw
from axlewise.control.allocation.evaluate import finish
from axlewise.control.allocation.params import PARAM_PLUGIN_FIRST, StrategyParams
from axlewise.control.allocation.registry import register_strategy

SLOT_SHARE = PARAM_PLUGIN_FIRST


class TandemSplitParams(StrategyParams):
    """``tandem-split``'s parameter."""

    share_rear: float = Field(
        default=0.5,
        ge=0.0,
        le=1.0,
        allow_inf_nan=False,
        description="share of the tandem's force on its rearmost axle [-]",
    )


@njit(cache=False)
def _place(want, lo, hi):
    return min(max(want, lo), hi)


@njit(cache=False)
def tandem_split(prob, request_n, time_s, params, state, out):
    """Machines of the last two axles take (1 - s, s) of the request, overflow to the other;
    in braking the rest goes to the tandem's brakes in the same split, the front's last."""
    n = prob.em_force_min_n.shape[0]
    s = params[SLOT_SHARE]
    x = out.work_x
    y = out.work_y
    a, b = n - 2, n - 1
    for i in range(n):
        x[i] = 0.0
        y[i] = 0.0
    lo = np.empty(2)
    hi = np.empty(2)
    for j, i in enumerate((a, b)):
        h = prob.friction_limit_n[i]
        lo[j] = max(prob.em_force_min_n[i], -h)
        hi[j] = min(prob.em_force_max_n[i], h)
    xa = _place((1.0 - s) * request_n, lo[0], hi[0])
    xb = _place(s * request_n, lo[1], hi[1])
    # overflow to the other machine
    xa = _place(request_n - xb, lo[0], hi[0]) if abs(xa - (1.0 - s) * request_n) < 1e-9 else xa
    xb = _place(request_n - xa, lo[1], hi[1])
    x[a] = xa
    x[b] = xb
    rem = request_n - xa - xb
    if rem < 0.0:
        for j, i in enumerate((a, b)):
            share = (1.0 - s) if j == 0 else s
            ymin = max(prob.brake_force_min_n[i], -prob.friction_limit_n[i] - x[i])
            y[i] = max(share * rem, min(ymin, 0.0))
        rem = request_n - xa - xb - y[a] - y[b]
        for i in (a, b, 0):
            if rem >= 0.0:
                break
            ymin = max(prob.brake_force_min_n[i], -prob.friction_limit_n[i] - x[i])
            extra = max(rem, min(ymin - y[i], 0.0))
            y[i] += extra
            rem -= extra
    everything = (1 << n) - 1
    return finish(prob, request_n, everything, x, y, out)


def _axle_p20(result):
    """P20 of each axle's index (eq 5.11/5.23-5.25), front to rear, as the metrics take it."""
    return [float(np.nanpercentile(i, 20)) for i in aw.metrics.axle_indices(result)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="rigid-6x4")
    ap.add_argument("--route", default="mountain")
    ap.add_argument("--mu", type=float, default=0.4)
    ap.add_argument("--shares", default="0.2,0.35,0.5,0.65,0.8")
    args = ap.parse_args()
    register_strategy("tandem-split", tandem_split, params=TandemSplitParams)
    runs = [("plm", {}), ("plm-margin", {"strategy.u_max": 0.6})]
    runs += [("tandem-split", {"strategy.share_rear": float(s)}) for s in args.shares.split(",")]
    print(f"{args.vehicle} {args.route} mu {args.mu}; load {os.getloadavg()[0]:.1f}")
    print(
        "| strategy | parameter | stop | normalised energy | eq 5.26 P20 | tandem P20 | "
        "weakest axle P20 | axle P20s |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, ov in runs:
        t0 = time.time()
        r = aw.simulate(args.vehicle, args.route, name, mu=args.mu, overrides=ov)
        s = aw.metrics.summary(r)
        par = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in ov.items()) or "-"
        print(
            f"| {name} | {par} | {r.stop_reason} | {s['normalised_energy']:.6f} | "
            f"{s['index_study_p20']:.4f} | {s['index_tandem_p20']:.4f} | "
            f"{s['index_min_axle_p20']:.4f} | "
            f"{' / '.join(f'{v:.4f}' for v in _axle_p20(r))} |"
            f"  ({time.time() - t0:.0f} s)",
            flush=True,
        )


if __name__ == "__main__":
    main()
