"""Public entry point: :func:`simulate` one vehicle on one route with one strategy."""

from __future__ import annotations

import platform
import time
from collections.abc import Callable, Iterable, Mapping
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .._layout import (
    L_N_REC,
    L_STOP_CODE,
)
from ..results import SimulationResult
from ..road import Route, load_route
from ..specs import DriverSpec, SimSpec, VehicleSpec, load_vehicle
from ..specs.loader import (
    apply_overrides,
    normalise_overrides,
    override_vehicle,
    split_overrides,
    validation_to_input_error,
)
from ..specs.params import apply_parameter_set, apply_parameter_set_driver
from . import columns as C
from .build import build_kernel_inputs
from .kernel import STOP_FLUSH, STOP_NONE, check_no_alias, run_loop

STOP_NAMES = {
    1: "distance",
    2: "rollover",
    3: "stall",
    4: "time",
    5: "numerical",
    6: "rollback",
    7: "off-road",
    8: "spin",
    9: "battery-empty",
    0: "interrupted",
}
CHUNK_S = 60.0  # simulated seconds per compiled call (progress and Ctrl-C in between)
# rows of the recorder buffer, emptied into the result table whenever it fills (a return to
# Python per 1 024 rows costs nothing measurable; a bigger buffer is only more memory)
RECORDER_ROWS = 1024


def _spec(model, data: dict, name: str):
    from pydantic import ValidationError

    try:
        return model.model_validate(apply_overrides({}, data, model, name))
    except ValidationError as exc:
        raise validation_to_input_error(exc, model, "--set", None, prefix=name) from None


def resolve_specs(
    vehicle: str | Path | VehicleSpec,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    *,
    mu: float | None = None,
    sim: SimSpec | None = None,
    driver: DriverSpec | None = None,
) -> tuple[VehicleSpec, SimSpec, DriverSpec]:
    """The validated vehicle, simulation and driver specs of a run (what :func:`simulate` uses).

    ``overrides`` as for :func:`simulate`; a bad value raises ``InputError`` naming the field,
    so callers can check a whole batch before anything runs.
    """
    from ..control.allocation.params import check_strategy_overrides, split_strategy_overrides

    norm = normalise_overrides(overrides)
    check_strategy_overrides(split_strategy_overrides(norm)[1])
    ov_veh, ov_sim, ov_drv = split_overrides(norm)
    if mu is not None:
        ov_sim["mu"] = mu
    if isinstance(vehicle, VehicleSpec):
        veh = override_vehicle(vehicle, ov_veh)
    else:
        veh = load_vehicle(vehicle, ov_veh)
    base_sim = (sim or SimSpec()).model_dump()
    base_sim.update(ov_sim)
    simspec = _spec(SimSpec, base_sim, "sim")
    base_drv = (driver or DriverSpec()).model_dump()
    base_drv.update(ov_drv)
    drvspec = _spec(DriverSpec, base_drv, "driver")
    # the parameter set fills what the vehicle and driver leave unset (docs/model.md §4)
    veh = apply_parameter_set(veh, simspec.params)
    drvspec = apply_parameter_set_driver(drvspec, simspec.params)
    return veh, simspec, drvspec


def simulate(
    vehicle: str | Path | VehicleSpec = "rigid-4x4",
    route: str | Path | Route = "r1758",
    strategy: str = "plm",
    mu: float | None = None,
    *,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    sim: SimSpec | None = None,
    driver: DriverSpec | None = None,
    min_dwell_s: float | None = None,
    loss_margin_w: float | None = None,
    limiter_study_form: bool | None = None,
    progress: Callable[[float, float], None] | None = None,
    **kw_overrides: Any,
) -> SimulationResult:
    """Simulate one run of the closed loop (study Fig 3.6).

    Parameters
    ----------
    vehicle, route
        Preset names, file paths, or a ``VehicleSpec`` / ``Route``.
    strategy
        Registered allocation strategy (``efu``, ``plm``, ``ilplm``, ``ilplm-exact``, ...).
    mu
        Road friction [-] (default: ``SimSpec.mu``).
    overrides
        Dotted-path overrides: vehicle fields (``axles[1].gear_ratio``), ``sim.<field>`` and
        ``driver.<field>`` and ``strategy.<field>`` (the strategy's parameters, see
        :mod:`axlewise.control.allocation.params`); keyword arguments are added (``mass_kg=20000``).
    min_dwell_s, loss_margin_w
        ``ilplm-exact`` / ``ilplm-margin`` hysteresis (same as ``strategy.min_dwell_s`` ...).
    limiter_study_form
        Use eq 3.1 as written (friction over all axles in traction); ``strategy.limiter_study_form``.
    progress
        Called after every chunk with ``(distance_m, route_length_m)``.

    Returns
    -------
    SimulationResult
        Also when the run stops early (rollover, stall, ...): ``metadata['stop_reason']``.
    """
    from ..control.allocation import get_strategy
    from ..control.allocation.dispatch import strategy_address
    from ..control.allocation.params import (
        params_array,
        resolve_strategy_params,
        split_strategy_overrides,
    )

    ov = normalise_overrides(overrides)
    ov.update(kw_overrides)
    for name, value in (
        ("min_dwell_s", min_dwell_s),
        ("loss_margin_w", loss_margin_w),
        ("limiter_study_form", limiter_study_form),
    ):
        if value is not None:
            ov[f"strategy.{name}"] = value
    veh, simspec, drvspec = resolve_specs(vehicle, ov, mu=mu, sim=sim, driver=driver)
    rte = route if isinstance(route, Route) else load_route(route)
    fn = get_strategy(strategy)
    sp = resolve_strategy_params(strategy, split_strategy_overrides(ov)[1])
    sp_dict = sp.model_dump()

    t_build = time.perf_counter()
    k = build_kernel_inputs(
        veh,
        rte,
        simspec,
        drvspec,
        limiter_study_form=sp.limiter_study_form,
        recorder_rows=RECORDER_ROWS,
    )
    k.sparams[:] = params_array(veh, sp)
    state, loop, n = k.state, k.loop, veh.n_axles
    # rows expected at the planned speed (the time trigger) plus the distance trigger; the
    # table grows in place if the run takes longer
    expected_rows = (
        k.planned_time_s * simspec.record_rate_hz + rte.length_m / simspec.record_every_m
    )
    rec_table = C.ResultTable(n, simspec.record_precision, int(1.1 * expected_rows) + 16)
    build_s = time.perf_counter() - t_build

    # the strategy's own code, compiled or loaded from the cache (built-in or plug-in alike);
    # the cached loop calls it through its address
    t_c = time.perf_counter()
    address = strategy_address(fn, strategy_arg_types(k), strategy)
    compile_s = time.perf_counter() - t_c
    check_no_alias(*k.head, address, *k.tail, 0.0)  # run_loop's noalias arguments

    def advance(t_end_s: float) -> int:
        while True:
            code = run_loop(*k.head, address, *k.tail, t_end_s)
            if code != STOP_FLUSH:
                return code
            flush()

    def flush() -> None:
        rows = int(loop[L_N_REC])
        if rows:
            rec_table.append(k.rec[:rows])
            loop[L_N_REC] = 0.0

    # compile (or load from the cache) with a zero-length chunk, so the timing below is the run's
    t_c = time.perf_counter()
    advance(0.0)
    compile_s += time.perf_counter() - t_c
    t0 = time.perf_counter()
    code = STOP_NONE
    t_end = 0.0
    error = ""
    try:
        while code == STOP_NONE:
            t_end += CHUNK_S
            code = advance(t_end)
            if progress is not None:
                progress(float(state[0]), rte.length_m)
    except KeyboardInterrupt:
        error = "interrupted by the user"
        code = 0
    wall = time.perf_counter() - t0
    flush()
    table = rec_table.frame()
    n_rec = len(table)
    sim_time = float(table["time_s"].iloc[-1]) if n_rec else 0.0
    meta = {
        "vehicle": veh.name,
        "route": rte.name,
        "strategy": strategy,
        "mu": float(simspec.mu),
        "params": simspec.params,
        # the route has friction segments: the table's mu column is the friction along the road
        "mu_along_road": rte.mu is not None,
        "mass_kg": float(veh.mass_kg),
        "gravity_mps2": float(simspec.gravity_mps2),
        "n_axles": n,
        "route_length_m": float(rte.length_m),
        # the artificial U-turn joining the legs of a mirrored route [m], or None
        "turnaround_m": None if rte.turnaround_m is None else [float(x) for x in rte.turnaround_m],
        "stop_reason": STOP_NAMES.get(int(loop[L_STOP_CODE]) if code else 0, "unknown"),
        # where and when the run ended (the last recorded row)
        "stop_time_s": sim_time,
        "stop_distance_m": float(table["distance_m"].iloc[-1]) if n_rec else 0.0,
        "error": error,
        "overrides": {k: v for k, v in ov.items()},
        "sim": simspec.model_dump(mode="json"),
        "driver": drvspec.model_dump(mode="json"),
        "vehicle_spec": veh.model_dump(mode="json"),
        "strategy_params": sp_dict,
        "min_dwell_s": float(sp_dict.get("min_dwell_s", 0.0)),
        "loss_margin_w": float(sp_dict.get("loss_margin_w", 0.0)),
        "limiter_study_form": bool(sp.limiter_study_form),
        "wall_time_s": wall,
        "build_time_s": build_s,
        "compile_time_s": compile_s,
        # the loop's float64 running integrals at the first and last row (the table's energy
        # columns are float32): what the energy metrics read (metrics.gained)
        "integral_ends": rec_table.integral_ends(),
        "simulated_time_s": sim_time,
        "real_time_factor": sim_time / wall if wall > 0 else float("nan"),
        "versions": _versions(),
    }
    return SimulationResult(table, meta)


def _tiny_run(types_only: bool = False):
    """Vehicle and kernel inputs of a 10 m straight: the kernel's argument types, nothing more.

    ``types_only``: the machines' loss fits are zeros instead of being computed, so nothing is
    compiled for them (~2.5 s on a cold cache): the same types, values of no use for a run.
    """
    from ..road import Route

    veh, simspec, drvspec = resolve_specs("rigid-4x4", {"sim.time_max_s": 0.05})
    s = np.array([0.0, 10.0])
    straight = Route("compile", s, np.zeros(2), np.zeros(2), np.zeros(2), np.full(2, 10.0))
    with _zero_loss_fits() if types_only else nullcontext():
        return straight, build_kernel_inputs(
            veh, straight, simspec, drvspec, recorder_rows=RECORDER_ROWS
        )


@contextmanager
def _zero_loss_fits():
    """The drive tables' loss fits as zeros of the same shapes while the block runs."""
    from ..powertrain import tables

    fit, off = tables._drive_fit_array, tables._off_array
    # both take the axle speeds second to last: (..., v, n_fit) and (..., v, declutched)
    tables._drive_fit_array = lambda *a: np.zeros((a[-2].size, 6))
    tables._off_array = lambda *a: np.zeros(a[-2].size)
    try:
        yield
    finally:
        tables._drive_fit_array, tables._off_array = fit, off


def strategy_arg_types(k) -> tuple:
    """numba types of a strategy's arguments as the kernel passes them (``k``: kernel inputs)."""
    from numba import typeof, types

    return (
        typeof(k.prob),
        types.float64,
        types.float64,
        typeof(k.sparams),
        typeof(k.sstate),
        typeof(k.aout),
    )


def _loop_signature(k) -> tuple:
    from numba import typeof, types

    return (
        tuple(typeof(a) for a in k.head)
        + (types.int64,)
        + tuple(typeof(a) for a in k.tail)
        + (types.float64,)
    )


#: rough cold-compile cost of each job [s] (2-core reference machine, callees included), for
#: sharing the jobs between processes; anything else (a plug-in) counts as 3 s
COMPILE_COST_S = {
    "loop": 25.0,
    "efu": 2.0,
    "plm": 6.5,
    "ilplm": 9.0,
    "ilplm-exact": 3.0,
    "ilplm-study": 3.0,
    "plm-margin": 7.0,
    "plm-weighted": 5.0,
    "ilplm-margin": 5.0,
}


def _compile_jobs(jobs: list[str], types_only: bool = False) -> None:
    """Compile (or load) the loop and the named strategies for the kernel's types, in order.

    ``types_only``: take the types from a build that compiles nothing for the machines' loss
    fits (another process compiles those for the runs).
    """
    from ..control.allocation import get_strategy
    from ..control.allocation.dispatch import strategy_address

    _, k = _tiny_run(types_only)
    for job in jobs:
        if job == "loop":
            run_loop.compile(_loop_signature(k))  # record_row is compiled with it
        else:
            strategy_address(get_strategy(job), strategy_arg_types(k), job)


def _compile_jobs_child(jobs: list[str]) -> None:
    # a spawned share: any failure (a plug-in that does not compile, ...) is reported by the
    # parent, which compiles this share again itself
    import sys

    try:
        _compile_jobs(jobs)
    except BaseException:
        sys.exit(1)


def _cached(dispatcher) -> bool:
    """Whether numba's disk cache holds ``dispatcher`` for today's sources, checked without
    loading it (the index of cached signatures is empty when the source's stamp no longer
    matches); False when the function is not disk-cached."""
    try:
        cache = dispatcher._cache
        return bool(cache._cache_file._load_index())
    except Exception:  # no disk cache, or numba's cache internals moved: compile (or load)
        return False


def _share(jobs: list[str], n: int) -> list[list[str]]:
    """Jobs in ``n`` groups of similar cost (longest first, each to the cheapest group)."""
    groups: list[list[str]] = [[] for _ in range(n)]
    cost = [0.0] * n
    for job in sorted(jobs, key=lambda j: -COMPILE_COST_S.get(j, 3.0)):
        i = cost.index(min(cost))
        groups[i].append(job)
        cost[i] += COMPILE_COST_S.get(job, 3.0)
    return [g for g in groups if g]


def compile_kernel(strategies: Iterable[str] | None = None) -> float:
    """Compile the closed-loop kernel and strategies, or find them in numba's disk cache.

    Returns seconds. ``strategies``: registered names (default: the built-ins). Called in a
    parent process before it fans runs out to worker processes, so a cold cache is compiled
    once and every worker loads the code instead of compiling it; with a warm cache it returns
    at once and loads nothing. The loop does not depend on the strategies when it is compiled
    (:mod:`~axlewise.control.allocation.dispatch`), so on a cold cache the loop and the
    strategies not yet cached are shared out between this process and spawned ones, one per
    core. A strategy that is not disk-cached (a plug-in compiled without ``cache=True``) is
    compiled here only to check it; every worker compiles it again.
    """
    import multiprocessing as mp
    import os

    from numba.core import config as numba_config

    from ..control.allocation import get_strategy
    from ..control.allocation.registry import BUILTIN_NAMES, PLUGIN_MODULES

    t = time.perf_counter()
    if numba_config.DISABLE_JIT:  # nothing is compiled: the loop runs as plain Python
        return 0.0
    names = list(dict.fromkeys(BUILTIN_NAMES if strategies is None else strategies))
    jobs = [] if _cached(run_loop) else ["loop"]
    jobs += [nm for nm in names if not _cached(get_strategy(nm))]
    if not jobs:
        return time.perf_counter() - t
    # a strategy registered in this process only (not built in, not an entry point) is unknown
    # to a spawned process: compiled here
    local = [j for j in jobs if j != "loop" and j not in BUILTIN_NAMES and j not in PLUGIN_MODULES]
    shared = [j for j in jobs if j not in local]
    groups = _share(shared, max(1, min(len(shared), os.cpu_count() or 1))) if shared else [[]]
    groups[0] += local
    ctx = mp.get_context("spawn")
    children = [ctx.Process(target=_compile_jobs_child, args=(g,), daemon=True) for g in groups[1:]]
    for c in children:
        c.start()
    try:
        # with a spawned share (whose full build compiles the loss fits for the runs), this
        # process only needs the kernel's types before it compiles its own share
        _compile_jobs(groups[0], types_only=bool(children))
    finally:
        for c in children:
            c.join()
    for c, g in zip(children, groups[1:], strict=True):
        if c.exitcode != 0:  # a child failed (or was killed): compile its share here
            _compile_jobs(g)
    return time.perf_counter() - t


def _versions() -> dict[str, str]:
    import numba
    import pydantic

    from .._version import __version__

    return {
        "axlewise": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "pydantic": pydantic.__version__,
        "pandas": pd.__version__,
    }


__all__ = ["STOP_NAMES", "compile_kernel", "simulate"]
