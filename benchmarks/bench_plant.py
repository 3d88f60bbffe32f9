"""Plant-only speed: simulated seconds per wall second (real-time factor), fixed inputs, 600 s.

Run: ``python benchmarks/bench_plant.py`` (one core; numba compile time excluded, reported
separately). The reference timed in the same run is the same step function interpreted
(``plant_step.py_func``, plain Python + NumPy) over a short run; the ratio is printed.
Aim (issue 4): >= 3000x real time per vehicle on one core of the 2-core CI machine.
"""

from __future__ import annotations

import time

import numpy as np

from axlewise.specs import SimSpec, load_vehicle
from axlewise.vehicle import build_plant_params, initial_state, plant_step, run_fixed_inputs
from axlewise.vehicle import layout as L
from axlewise.vehicle.scenario import make_inputs

SIM_S = 600.0
REF_SIM_S = 1.0


def _inputs(p, vehicle):
    u = make_inputs(p, 0.8)
    u[L.IN_STEER] = 0.01  # a gentle constant curve: every tyre has combined slip
    u[L.IN_CURVATURE] = 0.01 / vehicle.wheelbase_m  # the road follows (about) the same curve
    u[L.IN_GRADE] = 0.01
    # drive torque that holds ~25 m/s against drag, rolling resistance and grade
    force = 0.5 * p.air_density_kgpm3 * p.drag_area_m2 * 25.0**2 + p.mass_kg * 9.81 * (0.005 + 0.01)
    for i in vehicle.driven_axles:
        u[L.in_drive(i)] = force * p.rolling_radius_m[i] / len(vehicle.driven_axles)
    return u


def bench(name: str, dt: float) -> None:
    v = load_vehicle(name)
    p = build_plant_params(v)
    u = _inputs(p, v)
    out = np.zeros(L.output_size(p.n_axles))
    st = initial_state(p, 20.0)
    t0 = time.perf_counter()
    run_fixed_inputs(st, u, p, dt, 1, out)  # compile (or load from cache)
    t_compile = time.perf_counter() - t0
    n = int(round(SIM_S / dt))
    best = np.inf
    for _ in range(3):
        st = initial_state(p, 20.0)
        t0 = time.perf_counter()
        run_fixed_inputs(st, u, p, dt, n, out)
        best = min(best, time.perf_counter() - t0)
    assert np.isfinite(st).all()
    # reference: the same step interpreted
    st_ref = initial_state(p, 20.0)
    n_ref = int(round(REF_SIM_S / dt))
    py_step = plant_step.py_func
    t0 = time.perf_counter()
    for _ in range(n_ref):
        py_step(st_ref, u, p, dt, out)
    t_ref = (time.perf_counter() - t0) * (n / n_ref)
    rtf = SIM_S / best
    print(
        f"{name:10s} dt {dt * 1e3:.1f} ms: {best:6.3f} s wall for {SIM_S:.0f} s -> real-time factor "
        f"{rtf:7.0f}x ({best / n * 1e9:5.0f} ns/step); interpreted reference {SIM_S / t_ref:5.1f}x, "
        f"ratio {t_ref / best:6.0f}; compile/load {t_compile:.2f} s; end speed {st[L.S_VX]:.1f} m/s"
    )


if __name__ == "__main__":
    dt = SimSpec().plant_dt_s
    for vehicle in ("rigid-4x4", "rigid-6x4"):
        bench(vehicle, dt)
