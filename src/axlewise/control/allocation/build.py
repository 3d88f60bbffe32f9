"""Build an allocation problem from the vehicle topology and the current state.

Two builders with the same content:

* :func:`build_problem` (Python) - from a :class:`~axlewise.specs.VehicleSpec` through
  ``axlewise.powertrain.DriveUnit``; for the CLI, notebooks and tests.
* :func:`fill_problem` (compiled) - fills a :class:`~.problem.ProblemArrays` in place from the
  powertrain's compiled tables (``axlewise.powertrain.build_drive_tables`` /
  ``drive_coefficients``); for the simulation loop.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...errors import InputError
from ...specs import GRAVITY_MPS2, VehicleSpec
from ...specs.sim import MU_MAX
from .problem import AllocationProblem, make_params

try:  # the powertrain package is written in parallel; fill_problem needs it only when called
    from axlewise.powertrain import drive_coefficients as _drive_coefficients
except (ImportError, AttributeError):  # pragma: no cover - depends on the tree's state
    _drive_coefficients = None

#: The study's brake regulariser a_brk (§4.1.1: "very small, on the order of 1e-5") [W/N^2].
BRAKE_LOSS_A_W_PER_N2 = 1e-5


def friction_limit_n(mu, axle_fz_n, axle_fy_n):
    """Longitudinal force still available on an axle [N] (eq 4.7/4.8, per axle).

    ``h_i = sqrt((mu Fz_i)^2 - Fy_i^2)``, and 0 when the lateral force already uses the whole
    friction circle. (The study writes eq 4.7 as a sum over axles; the constraint of eq 4.4 is
    per axle, so we keep one h per axle.)

    Parameters
    ----------
    mu : float or ndarray
        Tyre-road friction coefficient [-].
    axle_fz_n, axle_fy_n : float or ndarray
        Vertical and lateral axle force [N].
    """
    fx_lim = mu * np.asarray(axle_fz_n, dtype=np.float64)  # eq 4.8
    return np.sqrt(np.maximum(fx_lim * fx_lim - np.asarray(axle_fy_n, dtype=np.float64) ** 2, 0.0))


def static_axle_loads(vehicle: VehicleSpec, accel_mps2: float = 0.0) -> np.ndarray:
    """Quasi-static vertical axle loads [N] with longitudinal load transfer.

    The static loads come from ``axles[i].static_load_kg``. The pitch moment ``m a h_cog`` is
    shared by the axles as ``dFz_i = m a h w_i (x_i - x_cog) / sum_j w_j (x_j - x_cog)^2`` with
    ``w_i`` the static load shares - the solution of the (statically indeterminate) moment and
    force balance for suspensions whose stiffness is proportional to their static load; exact
    for two axles. Simplification for the allocation CLI; the vehicle plant owns the real model.

    Parameters
    ----------
    vehicle
        The vehicle.
    accel_mps2
        Longitudinal acceleration [m/s^2] (positive forward: loads move rearwards).
    """
    w = np.array([a.static_load_kg for a in vehicle.axles], dtype=np.float64)
    x = np.array([a.x_m for a in vehicle.axles], dtype=np.float64)
    fz = w * GRAVITY_MPS2
    x_cg = float(np.sum(w * x) / np.sum(w))
    k = w * (x - x_cg)
    denom = float(np.sum(w * (x - x_cg) ** 2))
    fz = fz + vehicle.mass_kg * accel_mps2 * vehicle.cog_height_m * k / denom
    return np.maximum(fz, 0.0)


def ilplm_params(
    vehicle: VehicleSpec,
    *,
    min_dwell_s: float = 0.0,
    loss_margin_w: float = 0.0,
    u_max: float = 0.5,
    weight: float = 1.0,
) -> np.ndarray:
    """Strategy parameters with the cruise machines taken from the drive units' roles (§3.1)."""
    cruise = tuple(
        i for i, a in enumerate(vehicle.axles) if a.drive is not None and a.drive.role == "cruise"
    )
    return make_params(
        min_dwell_s=min_dwell_s,
        loss_margin_w=loss_margin_w,
        cruise_axles=cruise,
        u_max=u_max,
        weight=weight,
    )


def _per_axle(value, n: int, name: str, *, minimum: float | None = None) -> np.ndarray:
    try:
        arr = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(
            "must be a number or one number per axle", location=name, value=value
        ) from None
    if arr.size == 1:
        arr = np.full(n, float(arr[0]))
    if arr.size != n:
        raise InputError(f"needs one value per axle ({n} axles)", location=name, value=arr.tolist())
    bad = np.flatnonzero(~np.isfinite(arr) | ((arr < minimum) if minimum is not None else False))
    if bad.size:
        rule = "finite" if minimum is None else f"finite and >= {minimum:g}"
        raise InputError(f"must be {rule}", location=f"{name}[{bad[0]}]", value=float(arr[bad[0]]))
    return arr


def build_problem(
    vehicle: VehicleSpec,
    *,
    axle_speed_mps,
    axle_fz_n,
    axle_fy_n=0.0,
    mu: float,
    force_request_n: float,
    brake_loss_a_w_per_n2: float = BRAKE_LOSS_A_W_PER_N2,
    creep: bool = False,
) -> AllocationProblem:
    """The allocation problem of ``vehicle`` in its current state.

    Parameters
    ----------
    vehicle
        Topology: axles with optional drive units, brakes and tyres (rolling radius).
    axle_speed_mps
        Axle speed [m/s]: one value for all axles or one per axle, >= 0.
    axle_fz_n
        Vertical load per axle [N], >= 0.
    axle_fy_n
        Lateral force per axle [N] (one value for all or one per axle).
    mu
        Tyre-road friction coefficient [-], > 0.
    force_request_n
        Total longitudinal force request [N].
    brake_loss_a_w_per_n2
        Brake regulariser a_brk [W/N^2] (study §4.1.1: about 1e-5).
    creep
        Add the tyres' creep loss to the objective (:func:`axle_creep_w_per_n2`;
        ``sim.allocation_creep`` in the simulation).
    """
    from axlewise.powertrain import DriveUnit

    n = vehicle.n_axles
    v = _per_axle(axle_speed_mps, n, "axle_speed_mps", minimum=0.0)
    fz = _per_axle(axle_fz_n, n, "axle_fz_n", minimum=0.0)
    fy = _per_axle(axle_fy_n, n, "axle_fy_n")
    if not (isinstance(mu, int | float) and math.isfinite(mu) and 0.0 < mu <= MU_MAX):
        raise InputError(
            f"friction coefficient must be in (0, {MU_MAX:g}]", location="mu", value=mu
        )
    if not (math.isfinite(brake_loss_a_w_per_n2) and brake_loss_a_w_per_n2 >= 0.0):
        raise InputError(
            "must be >= 0 W/N^2", location="brake_loss_a_w_per_n2", value=brake_loss_a_w_per_n2
        )
    cols = {k: np.zeros(n) for k in ("fmin", "fmax", "a", "b", "c", "off")}
    for i, axle in enumerate(vehicle.axles):
        if axle.drive is None:
            continue
        du = DriveUnit(axle.drive, axle.tyre.rolling_radius_m)
        cols["fmin"][i] = min(float(du.force_min_n(v[i])), 0.0)
        cols["fmax"][i] = max(float(du.force_max_n(v[i])), 0.0)
        a, b, c, _r2 = du.loss_coefficients(v[i])
        cols["a"][i] = max(float(a), 0.0)
        cols["b"][i] = float(b)
        cols["c"][i] = float(c)
        cols["off"][i] = max(float(du.loss_off_w(v[i])), 0.0)
    return AllocationProblem(
        em_force_min_n=cols["fmin"],
        em_force_max_n=cols["fmax"],
        em_loss_a_w_per_n2=cols["a"],
        em_loss_b_w_per_n=cols["b"],
        em_loss_c_w=cols["c"],
        em_loss_off_w=cols["off"],
        brake_force_min_n=np.array([-a.brake.force_max_n for a in vehicle.axles]),
        brake_loss_a_w_per_n2=np.full(n, float(brake_loss_a_w_per_n2)),
        axle_speed_mps=v,
        friction_limit_n=friction_limit_n(mu, fz, fy),
        force_request_n=force_request_n,
        axle_fz_n=fz,
        axle_fy_n=fy,
        creep_w_per_n2=axle_creep_w_per_n2(vehicle, v, fz) if creep else None,
        source=f"vehicle {vehicle.name}",
    )


@njit(cache=True)
def fill_problem(
    prob,
    tables,
    driven,
    brake_force_max_n,
    brake_loss_a_w_per_n2,
    axle_speed_mps,
    axle_fz_n,
    axle_fy_n,
    mu,
):
    """Fill ``prob`` in place for the current state (compiled twin of :func:`build_problem`).

    Parameters
    ----------
    prob : ProblemArrays
        Arrays to overwrite (length n axles).
    tables
        Compiled drive tables from ``axlewise.powertrain.build_drive_tables(vehicle)``.
    driven : int64[n]
        1 where the axle has a drive unit.
    brake_force_max_n, brake_loss_a_w_per_n2 : float64[n]
        Brake capability (> 0) [N] and regulariser [W/N^2] per axle.
    axle_speed_mps, axle_fz_n, axle_fy_n : float64[n]
        Current axle speed [m/s], vertical and lateral axle force [N].
    mu : float
        Friction coefficient [-].
    """
    n = prob.em_force_min_n.shape[0]
    for i in range(n):
        v = max(axle_speed_mps[i], 0.0)
        if driven[i] != 0:
            fmin, fmax, a, b, c, off = _drive_coefficients(tables, i, v)
            prob.em_force_min_n[i] = min(fmin, 0.0)
            prob.em_force_max_n[i] = max(fmax, 0.0)
            prob.em_loss_a_w_per_n2[i] = max(a, 0.0)
            prob.em_loss_b_w_per_n[i] = b
            prob.em_loss_c_w[i] = c
            prob.em_loss_off_w[i] = max(off, 0.0)
        else:
            prob.em_force_min_n[i] = 0.0
            prob.em_force_max_n[i] = 0.0
            prob.em_loss_a_w_per_n2[i] = 0.0
            prob.em_loss_b_w_per_n[i] = 0.0
            prob.em_loss_c_w[i] = 0.0
            prob.em_loss_off_w[i] = 0.0
        prob.brake_force_min_n[i] = -brake_force_max_n[i]
        prob.brake_loss_a_w_per_n2[i] = brake_loss_a_w_per_n2[i]
        prob.axle_speed_mps[i] = v
        fz = max(axle_fz_n[i], 0.0)
        fx_lim = mu * fz  # eq 4.8
        fy = axle_fy_n[i]
        prob.friction_limit_n[i] = np.sqrt(max(fx_lim * fx_lim - fy * fy, 0.0))  # eq 4.7, per axle
        prob.axle_fz_n[i] = fz
        prob.axle_fy_n[i] = abs(fy)


@njit(cache=True, inline="always")
def creep_coefficient(axle_speed_mps, k_left_n, k_right_n):
    """Creep-loss coefficient of an axle [W/N^2] (docs/allocation.md, "Creep-aware loss", C1).

    A wheel end transmitting ``F`` creeps at ``kappa = F / K`` (linear range), losing
    ``v F^2 / K``; with the axle's force ``s`` split equally (open differential) the axle loses
    ``k s^2``, ``k = v / 4 (1 / K_left + 1 / K_right)``. A wheel end without slip stiffness (no
    load: its friction row is 0 as well) adds nothing.

    Parameters
    ----------
    axle_speed_mps : float
        Axle speed [m/s], >= 0.
    k_left_n, k_right_n : float
        Slip stiffness dFx/dkappa of the left and right wheel end (all its tyres) [N], >= 0.
    """
    inv = 0.0
    if k_left_n > 0.0:
        inv += 1.0 / k_left_n
    if k_right_n > 0.0:
        inv += 1.0 / k_right_n
    return 0.25 * max(axle_speed_mps, 0.0) * inv


def axle_creep_w_per_n2(vehicle: VehicleSpec, axle_speed_mps, axle_fz_n) -> np.ndarray:
    """Creep-loss coefficients of ``vehicle``'s axles [W/N^2] (:func:`creep_coefficient`).

    Each wheel end carries half its axle's load (no lateral load transfer) over its tyres; the
    slip stiffness is the tyre model's K_x at that load (PAC2002: the Magic Formula's).
    """
    from ...vehicle.tyres import pack_tyre, tyre_slip_stiffness

    n = vehicle.n_axles
    v = _per_axle(axle_speed_mps, n, "axle_speed_mps", minimum=0.0)
    fz = _per_axle(axle_fz_n, n, "axle_fz_n", minimum=0.0)
    out = np.zeros(n)
    for i, axle in enumerate(vehicle.axles):
        nt = 2 if axle.dual_tyres else 1
        mf = pack_tyre(axle.tyre).reshape(1, -1)
        k_end = nt * float(tyre_slip_stiffness(mf, 0, 0.5 * fz[i] / nt))
        out[i] = float(creep_coefficient(v[i], k_end, k_end))
    return out


@njit(cache=True, inline="always")
def apply_wheel_rows(prob, i, h_left_n, h_right_n):
    """Friction rows of axle ``i`` per wheel end, in place (our extension of eq 4.4/4.7).

    An open differential splits the machine torque equally between the two wheel ends, and the
    friction brakes act per wheel end. With ``h_w`` the longitudinal force wheel end ``w`` has
    left beside its lateral force, every wheel stays inside its own friction circle,
    ``|x_i / 2 + y_w| <= h_w``, exactly when (a) the machine share obeys
    ``|x_i| <= 2 min(h_l, h_r)`` (a box bound, folded into the machine bounds) and (b) the
    axle total obeys ``|x_i + y_i| <= h_l + h_r`` (the axle's row) - given the brake split of
    :func:`split_axle_brake`. The structured solvers stay exact: the problem keeps its form.

    Parameters
    ----------
    prob : ProblemArrays
        Filled by :func:`fill_problem`; ``friction_limit_n`` and the machine bounds of axle
        ``i`` are overwritten.
    i : int
        Axle (0-based).
    h_left_n, h_right_n : float
        Longitudinal force still available at the left and right wheel end [N], >= 0.
    """
    prob.friction_limit_n[i] = h_left_n + h_right_n
    h2 = 2.0 * min(h_left_n, h_right_n)
    prob.em_force_max_n[i] = min(prob.em_force_max_n[i], h2)
    prob.em_force_min_n[i] = max(prob.em_force_min_n[i], -h2)


@njit(cache=True, inline="always")
def split_axle_brake(em_force_n, brake_force_n, h_left_n, h_right_n):
    """The axle's brake force over its two wheel ends [N] (left, right), each <= 0.

    In proportion to what each end has left beside its half of the machine force,
    ``c_w = max(h_w + x / 2, 0)``: if the axle's total is inside its row (``x + y >= -(h_l +
    h_r)``) and the machine inside its wheel bound, each end stays inside its circle. Equal
    halves when neither end has anything left.
    """
    y = min(brake_force_n, 0.0)
    c_l = max(h_left_n + 0.5 * em_force_n, 0.0)
    c_r = max(h_right_n + 0.5 * em_force_n, 0.0)
    y_l = 0.5 * y
    if c_l + c_r > 0.0:
        y_l = y * c_l / (c_l + c_r)
    return y_l, min(y - y_l, 0.0)  # rounding must not make a brake pull
