"""Wheel-slip figures of a run: excessive-slip and locking spells, slip-control activity.

The kernel keeps the running figures per wheel end (``wheel{k}_slip_run_max_s``,
``wheel{k}_lock_run_max_s``, ``wheel{k}_slip_time_s``, ``wheel{k}_abs_time_s``) and per axle
(``axle{k}_tcs_time_s``) at the plant step, so they are exact whatever the record rate; these
functions read them from the last row.
"""

from __future__ import annotations

import numpy as np

from .energy import gained


def _largest(t, suffix: str, *, increase: bool) -> float:
    """Largest final value over the columns ending in ``suffix`` (``increase``: last minus first)."""
    out = 0.0
    for c in t.columns:
        if c.endswith(suffix):
            x = t[c].to_numpy(dtype=np.float64)
            out = max(out, float(x[-1] - x[0]) if increase else float(x[-1]))
    return out


def wheel_slip_figures(result) -> dict[str, float]:
    """Slip figures of a run (empty for tables without the slip columns).

    Returns
    -------
    dict
        ``slip_spell_max_s``: longest spell of any wheel end with |slip| beyond
        ``sim.slip_report_threshold`` while moving [s]; ``slip_time_max_s``: the largest total of
        such time on one wheel end [s]; ``lock_spell_max_s``: longest locked spell (slip <= -0.95,
        moving) [s]; ``abs_time_max_s``: largest time ABS limited one wheel end's brake [s];
        ``tcs_time_max_s``: largest time traction / drag-torque control limited one machine [s];
        ``hill_hold_time_s``: time on hill hold [s] (from the records).
    """
    t = result.table
    if not any(c.endswith("_slip_run_max_s") for c in t.columns):
        return {}
    out = {
        # running maxima: their last value; integrated times: what the run added
        "slip_spell_max_s": _largest(t, "_slip_run_max_s", increase=False),
        "slip_time_max_s": _largest(t, "_slip_time_s", increase=True),
        "lock_spell_max_s": _largest(t, "_lock_run_max_s", increase=False),
        "abs_time_max_s": _largest(t, "_abs_time_s", increase=True),
        "tcs_time_max_s": _largest(t, "_tcs_time_s", increase=True),
    }
    if "hill_hold" in t.columns and len(t) > 1:
        time_s = t["time_s"].to_numpy(dtype=np.float64)
        hold = t["hill_hold"].to_numpy(dtype=np.float64)
        out["hill_hold_time_s"] = float(np.sum(np.diff(time_s) * hold[1:]))
    return out


def slip_energy_shares(result) -> dict[str, float]:
    """Longitudinal slip energy against the work it was spent on (empty without the columns).

    The tyres' longitudinal slip power ``sum_w F_x,w (r_e omega_w - v_x,w) >= 0`` (eq 2.1) is
    paid in traction (the wheel turns faster than it rolls) and in braking (slower) alike, so
    each share below sets one phase's slip energy against the same phase's work
    (docs/model.md, "Slip energy"):

    Returns
    -------
    dict
        ``slip_long_share_traction``: slip energy while the drive power is positive over the
        traction work at the wheels, ``∫_{P_drive > 0} P_slip,x dt / ∫ max(P_drive, 0) dt``
        [-] (from the records, trapezoids); ``slip_long_share_work``: all longitudinal slip
        energy over all work at the wheels, traction + regeneration + friction braking
        (``E_slip,x / (E_drive,traction + E_drive,regen + E_brake)``, the loop's running
        integrals, exact) [-]; ``slip_long_per_traction``: all slip energy over the traction
        work only [-] - the figure issue 11 first stated, which charges the braking phases'
        slip to the traction work (on a there-and-back mountain road about 1.8x the traction
        share).
    """
    t = result.table
    need = ("energy_slip_long_j", "energy_drive_traction_j", "energy_drive_regen_j")
    if any(c not in t.columns for c in need) or len(t) < 2:
        return {}

    e_slip = gained(result, "energy_slip_long_j")
    e_trac = gained(result, "energy_drive_traction_j")
    e_regen = gained(result, "energy_drive_regen_j")
    e_brake = gained(result, "energy_brake_j") if "energy_brake_j" in t.columns else 0.0
    out = {
        "slip_long_share_work": e_slip / (e_trac + e_regen + e_brake)
        if e_trac + e_regen + e_brake > 0.0
        else float("nan"),
        "slip_long_per_traction": e_slip / e_trac if e_trac > 0.0 else float("nan"),
    }
    if "power_drive_w" in t.columns and "power_slip_long_w" in t.columns:
        tt = t["time_s"].to_numpy(dtype=np.float64)
        p_drive = t["power_drive_w"].to_numpy(dtype=np.float64)
        p_slip = t["power_slip_long_w"].to_numpy(dtype=np.float64)
        trac = float(np.trapezoid(np.clip(p_drive, 0.0, None), tt))
        slip = float(np.trapezoid(np.where(p_drive > 0.0, p_slip, 0.0), tt))
        out["slip_long_share_traction"] = slip / trac if trac > 0.0 else float("nan")
    return out
