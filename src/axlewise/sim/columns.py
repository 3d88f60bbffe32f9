"""Column layout of the recorder (the tidy result table).

Global signals first (indices ``C_*``), then one block of ``N_AXLE_COLS`` per axle (offsets
``A_*`` within the block), then one block of ``N_WHEEL_COLS`` per wheel end (``W_*``). Names
follow docs/nomenclature.md: axles and wheels numbered from 1, unit in every name, every
power ``power_<x>_w`` next to its energy ``energy_<x>_j``.
"""

from __future__ import annotations

GLOBAL_COLUMNS = (
    "time_s",
    "distance_m",
    "speed_mps",
    "lateral_velocity_mps",
    "yaw_rate_radps",
    "roll_rad",
    "lateral_deviation_m",
    "heading_error_rad",
    "steering_wheel_angle_rad",
    "road_wheel_angle_rad",
    "speed_ref_mps",
    "speed_limit_mps",
    "curvature_1pm",
    "grade",
    "altitude_m",
    "longitudinal_acceleration_mps2",
    "lateral_acceleration_mps2",
    "force_request_n",
    "force_request_limited_n",
    "force_resistance_n",
    "force_allocated_n",
    "allocation_unmet_n",
    "allocation_status",
    "soc",
    "power_drive_w",
    "power_slip_long_w",
    "power_slip_lat_w",
    "power_rolling_w",
    "power_aero_w",
    "power_brake_w",
    "power_roll_damping_w",
    "power_em_w",
    "power_transmission_w",
    "power_conversion_w",
    "power_battery_w",
    "energy_drive_j",
    "energy_slip_long_j",
    "energy_slip_lat_j",
    "energy_rolling_j",
    "energy_aero_j",
    "energy_brake_j",
    "energy_roll_damping_j",
    "energy_em_j",
    "energy_transmission_j",
    "energy_conversion_j",
    "energy_battery_j",
    "energy_battery_out_j",
    "energy_battery_in_j",
    "energy_kinetic_j",
    "energy_potential_j",
)
(
    C_TIME, C_DIST, C_SPEED, C_VY, C_YAW_RATE, C_ROLL, C_EY, C_EPSI, C_SWA, C_DELTA, C_VREF, C_VLIM,
    C_KAPPA, C_GRADE, C_ALT, C_AX, C_AY, C_FREQ, C_FSAT, C_FRES, C_FALLOC, C_UNMET, C_STATUS, C_SOC,
    C_P_DRIVE, C_P_SLIP_X, C_P_SLIP_Y, C_P_ROLL, C_P_AERO, C_P_BRAKE, C_P_ROLL_DAMPING, C_P_EM,
    C_P_TRANS, C_P_CONV, C_P_BATT,
    C_E_DRIVE, C_E_SLIP_X, C_E_SLIP_Y, C_E_ROLL, C_E_AERO, C_E_BRAKE, C_E_ROLL_DAMPING, C_E_EM,
    C_E_TRANS, C_E_CONV, C_E_BATT, C_E_BATT_OUT, C_E_BATT_IN, C_E_KIN, C_E_POT,
) = range(len(GLOBAL_COLUMNS))
N_GLOBAL = len(GLOBAL_COLUMNS)

AXLE_COLUMNS = (
    "em_torque_nm",
    "em_speed_radps",
    "em_force_n",
    "em_force_cmd_n",
    "em_loss_w",
    "em_on",
    "em_overspeed",
    "transmission_loss_w",
    "brake_force_n",
    "fz_n",
    "fy_n",
    "friction_limit_n",
    "energy_em_loss_j",
)
A_TORQUE, A_SPEED, A_FORCE, A_FORCE_CMD, A_LOSS, A_ON, A_OVERSPEED, A_TRANS, A_BRAKE, A_FZ, A_FY, A_HLIM, A_E_LOSS = range(
    len(AXLE_COLUMNS)
)
N_AXLE_COLS = len(AXLE_COLUMNS)

# fx_n is the tyre's (Magic Formula) force; fx_ground_n adds the rolling-resistance force, i.e.
# the whole horizontal ground force on the wheel (a free-rolling wheel has fx_ground_n < 0)
WHEEL_COLUMNS = ("fx_n", "fx_ground_n", "fy_n", "fz_n", "slip_ratio", "slip_angle_rad", "spin_speed_radps")
WC_FX, WC_FXG, WC_FY, WC_FZ, WC_KAPPA, WC_ALPHA, WC_OMEGA = range(len(WHEEL_COLUMNS))
N_WHEEL_COLS = len(WHEEL_COLUMNS)


def column_names(n_axles: int) -> list[str]:
    """All column names for ``n_axles`` axles, in recorder order."""
    names = list(GLOBAL_COLUMNS)
    for i in range(n_axles):
        for c in AXLE_COLUMNS:
            # energy columns keep the "energy_" prefix rule: energy_axle2_em_loss_j
            names.append(f"energy_axle{i + 1}_em_loss_j" if c == "energy_em_loss_j" else f"axle{i + 1}_{c}")
    for w in range(2 * n_axles):
        for c in WHEEL_COLUMNS:
            names.append(f"wheel{w // 2 + 1}{'LR'[w % 2]}_{c}")
    return names


def n_columns(n_axles: int) -> int:
    """Number of recorder columns."""
    return N_GLOBAL + N_AXLE_COLS * n_axles + N_WHEEL_COLS * 2 * n_axles


def is_float64(name: str) -> bool:
    """Whether a column is kept in float64 in the result (the rest is float32).

    Running integrals (``energy_*``), time, distance and state of charge keep float64: the
    energy closure and per-km figures are differences of large, slowly growing numbers.
    Everything else (forces, speeds, angles, powers) is exact to ~6e-8 relative in float32,
    far below the model's own error, and halves the memory of a run.
    """
    return name.startswith("energy_") or name in ("time_s", "distance_m", "soc")


def compact(rows, n_axles: int):
    """The recorder rows as (float64 columns, float32 columns), copies (the buffer is reused)."""
    import numpy as np

    wide, narrow = _split(n_axles)
    return rows[:, wide], rows[:, narrow].astype(np.float32)


def to_frame(parts, n_axles: int):
    """The tidy table from the recorder parts (:func:`compact`), in recording order."""
    import numpy as np
    import pandas as pd

    names = column_names(n_axles)
    wide, narrow = _split(n_axles)
    if parts:
        a64 = np.concatenate([p[0] for p in parts])
        a32 = np.concatenate([p[1] for p in parts])
    else:
        a64 = np.zeros((0, wide.size))
        a32 = np.zeros((0, narrow.size), dtype=np.float32)
    cols = {}
    for k, j in enumerate(wide):
        cols[names[j]] = a64[:, k]
    for k, j in enumerate(narrow):
        cols[names[j]] = a32[:, k]
    return pd.DataFrame({name: cols[name] for name in names}, copy=False)


def _split(n_axles: int):
    import numpy as np

    names = column_names(n_axles)
    flags = np.array([is_float64(c) for c in names])
    return np.flatnonzero(flags), np.flatnonzero(~flags)
