"""Energies per loss category, normalised energy (eq 6.1) and the energy-balance closure.

The simulation integrates every power at the plant step and records the running integral as
``energy_<category>_j`` next to ``power_<category>_w``; these functions read what it gained
over the run (:func:`gained`: the loop's exact float64 ends, the table stores float32).
"""

from __future__ import annotations

import numpy as np

from ..units import J_PER_KWH

#: loss categories recorded by the simulation (all >= 0)
LOSS_CATEGORIES = (
    "slip_long",  # longitudinal tyre slip, eq 2.1 (as a positive loss)
    "slip_lat",  # lateral tyre slip
    "rolling",  # rolling resistance, eq 2.2
    "aero",  # aerodynamic drag
    "brake",  # friction-brake heat, eq 2.6
    "roll_damping",  # suspension roll dampers
    "em",  # electric machines (sum over axles; per axle in axle<i>_em_loss)
    "transmission",  # gear losses, eq 2.3
    "conversion",  # battery + inverter, eq 2.4/2.5
)

#: the losses the study's normalised energy sums (§6: rolling resistance, longitudinal tyre
#: slip, drivetrain, friction brakes)
STUDY_NORMALISED_CATEGORIES = ("rolling", "slip_long", "em", "transmission", "brake")


def gained(source, column: str) -> float:
    """What a recorded series gained over the run: last minus first value, in float64.

    Parameters
    ----------
    source : SimulationResult or pandas.DataFrame
        A result, or its table alone.
    column : str
        Column name (``energy_battery_j``) [the column's unit].

    Notes
    -----
    The result table stores the running integrals ``energy_*`` in float32 (~6e-8 relative);
    the loop's exact float64 values at the first and last row travel with a result in
    ``metadata['integral_ends']``. They are used when they belong to the table at hand: the
    same number of rows, the same first and last ``time_s``, and the table's end values equal
    to them as the column stores them (a sliced or edited table falls back to its own values).
    """
    table = getattr(source, "table", source)
    x = table[column].to_numpy()
    ends = (getattr(source, "metadata", None) or {}).get("integral_ends") or {}
    exact = (ends.get("columns") or {}).get(column)
    if exact is not None and len(x) == ends.get("rows") and len(x):
        t = table["time_s"].to_numpy()
        if (
            float(t[0]) == ends["time_s"][0]
            and float(t[-1]) == ends["time_s"][1]
            and x[0] == x.dtype.type(exact[0])
            and x[-1] == x.dtype.type(exact[1])
        ):
            return float(exact[1] - exact[0])
    return float(np.float64(x[-1]) - np.float64(x[0]))


def final_energy_j(source, name: str) -> float:
    """What the running integral ``energy_<name>_j`` gained over the run [J] (:func:`gained`:
    exact when ``source`` is the result); the trapezoid of ``power_<name>_w`` if absent.

    ``source`` is a :class:`~axlewise.results.SimulationResult` or its table.
    """
    table = getattr(source, "table", source)
    col = f"energy_{name}_j"
    if col in table.columns:
        return gained(source, col)
    pcol = f"power_{name}_w"
    if pcol in table.columns:
        return float(
            np.trapezoid(
                table[pcol].to_numpy(dtype=np.float64), table["time_s"].to_numpy(dtype=np.float64)
            )
        )
    raise KeyError(f"result has neither '{col}' nor '{pcol}'")


def energies_kwh(result) -> dict[str, float]:
    """Energy per loss category [kWh], per machine, and the battery's net output [kWh]."""
    t = result.table
    out = {c: final_energy_j(result, c) / J_PER_KWH for c in LOSS_CATEGORIES}
    for i in range(1, result.n_axles + 1):
        name = f"axle{i}_em_loss"
        if f"energy_{name}_j" in t.columns:
            out[name] = final_energy_j(result, name) / J_PER_KWH
    out["battery"] = final_energy_j(result, "battery") / J_PER_KWH
    return out


def normalised_energy(result, categories=STUDY_NORMALISED_CATEGORIES) -> float:
    """Total of the given losses / (distance x gross mass x g) [-] (study eq 6.1)."""
    t = result.table
    dist = float(t["distance_m"].to_numpy()[-1] - t["distance_m"].to_numpy()[0])
    mass = float(result.metadata["mass_kg"])
    g = float(result.metadata.get("gravity_mps2", 9.81))
    if dist <= 0:
        return float("nan")
    total = sum(final_energy_j(result, c) for c in categories)
    return total / (dist * mass * g)


def energy_balance(result) -> dict[str, float]:
    """Battery energy against the change of mechanical energy plus all losses.

    E_battery (net, out of the battery) = dE_kinetic (translation, yaw, roll and wheel spin)
    + dE_potential + sum of all losses. Returns the parts [J] and ``closure_error``: the
    residual relative to the energy turned over (battery energy plus every loss, so a run
    that mostly recuperates is judged on the same scale).
    """
    e_batt = final_energy_j(result, "battery")
    losses = {c: final_energy_j(result, c) for c in LOSS_CATEGORIES}
    dkin = gained(result, "energy_kinetic_j")
    dpot = gained(result, "energy_potential_j")
    residual = e_batt - (dkin + dpot + sum(losses.values()))
    scale = abs(e_batt) + sum(losses.values())
    return {
        "battery_j": e_batt,
        "kinetic_change_j": dkin,
        "potential_change_j": dpot,
        "losses_j": sum(losses.values()),
        "residual_j": residual,
        "closure_error": residual / scale if scale > 0 else 0.0,
    }


def energy_accounting(result) -> dict[str, float]:
    """Per-km battery figures, efficiencies and loss shares, each named for what it counts.

    Returns
    -------
    dict
        ``battery_kwh_per_km_raw``: net battery energy over the distance [kWh/km], as a meter
        would read it; ``battery_kwh_per_km_corrected``: the same minus the mechanical energy
        the trip leaves stored (kinetic and potential energy at the end minus at the start:
        a one-way trip that ends at speed or higher up is charged only for what it used)
        [kWh/km]; ``efficiency_battery_to_wheel``: drive work at the wheels in traction over
        the energy the battery delivered [-]; ``regen_recovery``: energy back into the battery
        over the braking work at the wheels (regenerative drive work plus friction-brake heat)
        [-]; ``loss_share_<category>``: each loss over the sum of all losses [-]. NaN where a
        denominator is zero or a column is missing.
    """
    t = result.table
    nan = float("nan")
    out: dict[str, float] = {}
    dist_km = float(t["distance_m"].to_numpy()[-1] - t["distance_m"].to_numpy()[0]) / 1000.0
    e_batt = final_energy_j(result, "battery")
    bal = energy_balance(result)
    stored = bal["kinetic_change_j"] + bal["potential_change_j"]
    out["battery_kwh_per_km_raw"] = e_batt / J_PER_KWH / dist_km if dist_km > 0 else nan
    out["battery_kwh_per_km_corrected"] = (
        (e_batt - stored) / J_PER_KWH / dist_km if dist_km > 0 else nan
    )
    have = {
        c
        for c in ("drive_traction", "drive_regen", "battery_out", "battery_in")
        if f"energy_{c}_j" in t.columns
    }
    if {"drive_traction", "battery_out"} <= have:
        e_out = final_energy_j(result, "battery_out")
        out["efficiency_battery_to_wheel"] = (
            final_energy_j(result, "drive_traction") / e_out if e_out > 0 else nan
        )
    if {"drive_regen", "battery_in"} <= have:
        braking = final_energy_j(result, "drive_regen") + final_energy_j(result, "brake")
        out["regen_recovery"] = (
            final_energy_j(result, "battery_in") / braking if braking > 0 else nan
        )
    losses = {c: final_energy_j(result, c) for c in LOSS_CATEGORIES}
    total = sum(losses.values())
    for c, e in losses.items():
        out[f"loss_share_{c}"] = e / total if total > 0 else nan
    return out
