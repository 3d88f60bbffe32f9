"""Closed-form references of the plant, computed from the vehicle spec (not from the kernel).

These are the textbook solutions the validation tests compare the compiled plant with, and
they are useful on their own (e.g. a report's rollover threshold):

* coast-down with rolling resistance and quadratic drag (analytic ODE solution);
* the linear multi-axle bicycle model (steady-state yaw-rate gain, equivalent wheelbase,
  understeer gradient; Jacobson's compendium ch. 4, Winkler's multi-axle generalisation);
* steady-state roll angle and per-axle lateral load transfer (Gillespie 1992 ch. 8);
* the quasi-static rollover threshold of the suspended vehicle (Gillespie ch. 9) with the
  same roll-moment saturation at wheel lift-off as the plant.
"""

from __future__ import annotations

import math

import numpy as np

from ..specs.sim import SimSpec
from ..specs.vehicle import VehicleSpec
from . import tyres


def _static(vehicle: VehicleSpec, g: float):
    load = np.array([a.static_load_kg for a in vehicle.axles])
    load = load * vehicle.mass_kg / load.sum()
    return load, load * g


def coast_down_speed(
    t_s, v0_mps: float, mass_eff_kg: float, resist_n: float, drag_n_per_mps2: float
):
    """Speed of m_eff dv/dt = -(F_r + c v^2) from v0 [m/s] (valid until v = 0).

    v(t) = sqrt(F_r/c) tan(atan(v0 sqrt(c/F_r)) - sqrt(F_r c) t / m_eff).
    """
    a = resist_n
    c = drag_n_per_mps2
    t = np.asarray(t_s, dtype=float)
    arg = np.arctan(v0_mps * math.sqrt(c / a)) - math.sqrt(a * c) * t / mass_eff_kg
    return np.sqrt(a / c) * np.tan(np.maximum(arg, 0.0))


def equivalent_mass_kg(vehicle: VehicleSpec) -> float:
    """Mass plus the spin inertia of all wheel ends (tyres + reflected rotors) over r_e^2 [kg]."""
    m = vehicle.mass_kg
    for a in vehicle.axles:
        nt = 2 if a.dual_tyres else 1
        j = 2 * nt * a.tyre.inertia_kgm2
        if a.drive is not None:
            j += a.drive.machine.rotor_inertia_kgm2 * a.drive.gear_ratio**2
        m += j / a.tyre.rolling_radius_m**2
    return m


def axle_cornering_stiffness(vehicle: VehicleSpec, sim: SimSpec | None = None) -> np.ndarray:
    """Cornering stiffness of each axle at its static load [N/rad]: the tyre model's
    ``cornering_stiffness`` (MF: pKy1 Fz0 sin(2 atan(Fz/(pKy2 Fz0)))) times the tyres on the axle."""
    g = (sim or SimSpec()).gravity_mps2
    _, fz = _static(vehicle, g)
    out = np.zeros(len(vehicle.axles))
    for i, a in enumerate(vehicle.axles):
        nt = 2 if a.dual_tyres else 1
        out[i] = 2 * nt * tyres.cornering_stiffness(tyres.pack_tyre(a.tyre), fz[i] / (2 * nt))
    return out


def bicycle_steady_state(
    vehicle: VehicleSpec, speed_mps: float, sim: SimSpec | None = None
) -> dict[str, float]:
    """Linear multi-axle single-track model in steady state (small angles).

    Axle i at a_i ahead of the CoG, road-wheel angle g_i delta, slip angle
    alpha_i = g_i delta - (v_y + a_i r)/v_x, force C_i alpha_i; equilibrium
    sum F_i = m v_x r, sum a_i F_i = 0.

    Returns
    -------
    dict
        ``yaw_rate_gain_1ps`` r/delta [1/s], ``lateral_velocity_gain_mps`` v_y/delta,
        ``equivalent_wheelbase_m`` L_eq (the kinematic limit delta = L_eq / R),
        ``understeer_gradient_rad_per_mps2`` K_us in delta = L_eq/R + K_us a_y.
    """
    c = axle_cornering_stiffness(vehicle, sim)
    load, _ = _static(vehicle, (sim or SimSpec()).gravity_mps2)
    x = np.array([a.x_m for a in vehicle.axles])
    x_cg = float(np.sum(load * x) / load.sum())
    a = x_cg - x
    steered = np.array([ax.steered for ax in vehicle.axles])
    rear = ~steered
    x_ref = float(np.sum(load[rear] * x[rear]) / load[rear].sum()) if rear.any() else x_cg
    first = int(np.argmax(steered))
    gain = np.where(steered, (x_ref - x) / (x_ref - x[first]), 0.0)
    m = vehicle.mass_kg

    def solve(v: float, mass: float) -> tuple[float, float]:
        mat = np.array(
            [
                [c.sum() / v, np.sum(c * a) / v + mass * v],
                [np.sum(c * a) / v, np.sum(c * a * a) / v],
            ]
        )
        rhs = np.array([np.sum(c * gain), np.sum(c * a * gain)])
        vy, r = np.linalg.solve(mat, rhs)
        return float(vy), float(r)

    vy, r = solve(speed_mps, m)
    _, r0 = solve(speed_mps, 0.0)  # massless: the kinematic (zero lateral acceleration) limit
    l_eq = speed_mps / r0
    a_y = speed_mps * r
    k_us = 1.0 / a_y - l_eq / speed_mps**2
    return {
        "yaw_rate_gain_1ps": r,
        "lateral_velocity_gain_mps": vy,
        "equivalent_wheelbase_m": l_eq,
        "understeer_gradient_rad_per_mps2": k_us,
    }


def roll_properties(
    vehicle: VehicleSpec, sim: SimSpec | None = None
) -> dict[str, np.ndarray | float]:
    """Sprung mass, roll-axis geometry and effective roll stiffnesses (Gillespie ch. 8).

    Unsprung CoG at the wheel centre (h_u = r_e); sprung CoG height from the whole-vehicle
    CoG; roll axis height at the sprung CoG = sprung-mass-weighted roll-centre height; axle roll
    stiffness = suspension in series with the tyres (n_t k_t t^2 / 2).
    """
    g = (sim or SimSpec()).gravity_mps2
    load, fz = _static(vehicle, g)
    ax = vehicle.axles
    m_u = np.array([a.unsprung_mass_kg for a in ax])
    h_u = np.array([a.tyre.rolling_radius_m for a in ax])
    m_si = load - m_u
    m_s = m_si.sum()
    h_s = (vehicle.mass_kg * vehicle.cog_height_m - np.sum(m_u * h_u)) / m_s
    h_rc = np.array([a.roll_centre_height_m for a in ax])
    h_ra = np.sum(m_si * h_rc) / m_s
    t = np.array([a.track_width_m for a in ax])
    nt = np.array([2.0 if a.dual_tyres else 1.0 for a in ax])
    ks = np.array([a.roll_stiffness_nm_per_rad for a in ax])
    kt = np.array([a.tyre.vertical_stiffness_n_per_m for a in ax]) * nt * t**2 / 2
    return {
        "sprung_mass_kg": float(m_s),
        "sprung_mass_axle_kg": m_si,
        "unsprung_mass_kg": m_u,
        "unsprung_height_m": h_u,
        "arm_m": float(h_s - h_ra),
        "roll_centre_height_m": h_rc,
        "track_m": t,
        "roll_stiffness_nm_per_rad": 1.0 / (1.0 / ks + 1.0 / kt),
        "axle_load_n": fz,
        "gravity_mps2": g,
    }


def steady_roll(
    vehicle: VehicleSpec, ay_mps2: float, sim: SimSpec | None = None
) -> dict[str, np.ndarray | float]:
    """Steady-state roll angle and per-axle lateral load transfer at lateral acceleration a_y.

    phi = m_s h' a_y / (sum K_i - m_s g h')  (small angles);
    dFz_i = (K_i phi + (m_s,i h_rc,i + m_u,i h_u,i) a_y) / t_i  (outer wheel gains dFz_i).
    """
    rp = roll_properties(vehicle, sim)
    k = rp["roll_stiffness_nm_per_rad"]
    mh = rp["sprung_mass_kg"] * rp["arm_m"]
    phi = mh * ay_mps2 / (np.sum(k) - mh * rp["gravity_mps2"])
    geo = (
        rp["sprung_mass_axle_kg"] * rp["roll_centre_height_m"]
        + rp["unsprung_mass_kg"] * rp["unsprung_height_m"]
    )
    dfz = (k * phi + geo * ay_mps2) / rp["track_m"]
    return {"roll_rad": float(phi), "load_transfer_n": dfz}


def rollover_threshold_mps2(
    vehicle: VehicleSpec, sim: SimSpec | None = None, n_phi: int = 5001
) -> tuple[float, float]:
    """Quasi-static rollover threshold of the suspended vehicle [m/s^2] and the roll angle there [rad].

    Roll equilibrium m_s h' (a_y + g sin phi) = sum_i min(K_i phi, cap_i(a_y)), where an axle's
    suspension moment saturates when its inner wheel lifts off:
    cap_i = F_z,i t_i / 2 - (m_s,i h_rc,i + m_u,i h_u,i) a_y. For each phi the equilibrium a_y is
    found by bisection; the threshold is the largest a_y over phi (beyond it no equilibrium).
    Static axle loads (no longitudinal transfer).
    """
    rp = roll_properties(vehicle, sim)
    g = rp["gravity_mps2"]
    k = rp["roll_stiffness_nm_per_rad"]
    mh = rp["sprung_mass_kg"] * rp["arm_m"]
    geo = (
        rp["sprung_mass_axle_kg"] * rp["roll_centre_height_m"]
        + rp["unsprung_mass_kg"] * rp["unsprung_height_m"]
    )
    half_cap = rp["axle_load_n"] * rp["track_m"] / 2

    phi = np.linspace(0.0, 0.5, n_phi)[1:]
    lo = np.zeros_like(phi)
    hi = np.full_like(phi, 2.0 * g)

    def resid(ay: np.ndarray) -> np.ndarray:
        moment = np.minimum(
            k[None, :] * phi[:, None], half_cap[None, :] - geo[None, :] * ay[:, None]
        )
        return moment.sum(axis=1) - mh * (ay + g * np.sin(phi))

    ok = resid(lo) >= 0
    for _ in range(60):  # bisection on a_y for every phi at once
        mid = 0.5 * (lo + hi)
        pos = resid(mid) >= 0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    lo = np.where(ok, lo, 0.0)
    j = int(np.argmax(lo))
    return float(lo[j]), float(phi[j])
