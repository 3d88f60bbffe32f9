"""Index layout of the plant's flat state, input and output arrays.

Everything the compiled plant reads or writes is a flat ``float64`` array. Code (tests, the
simulation loop, the recorder) addresses entries through the named constants and helpers of
this module, never through bare numbers.

Wheel ends are numbered ``w = 2 * i + side`` for axle ``i`` (0-based, from the front) and
``side`` 0 = left, 1 = right (ISO 8855: y to the left).

State (``state_size(n_axles)`` entries)
    ``S_S`` distance along the route reference line [m]; ``S_EY`` lateral deviation from it,
    positive to the left [m]; ``S_EPSI`` heading error (vehicle yaw minus road heading) [rad];
    ``S_VX``/``S_VY`` CoG velocity in the (non-rolling) vehicle frame [m/s]; ``S_YAW_RATE``
    [rad/s]; ``S_ROLL``/``S_ROLL_RATE`` sprung-mass roll angle about the roll axis, positive =
    right-hand about x (body leans to the right, the outward side in a left turn) [rad],
    [rad/s]; ``S_Z`` altitude gained since the start [m]; ``S_AX``/``S_AY``/``S_YAW_ACC`` body
    accelerations of the previous step (load transfer, slip prediction) [m/s^2], [rad/s^2]; ``S_E_*`` energy
    integrals of the power outputs [J]; ``S_WHEEL0 + w`` wheel spin speed [rad/s].

Inputs (``input_size(n_axles)`` entries)
    ``IN_STEER`` road-wheel angle of the first steered axle [rad] (positive = left);
    ``IN_CURVATURE`` of the reference line at s [1/m] (left = positive); ``IN_GRADE`` road grade
    angle at s [rad] (uphill positive); ``IN_MU`` road friction [-]; ``in_drive(i)`` drive torque
    at axle i's wheels (sum of both ends) [N m]; ``in_brake(i, n)`` brake force demand of axle i
    at the ground [N], <= 0.

Outputs (``output_size(n_axles)`` entries)
    Whole-vehicle powers (every loss power >= 0), accelerations, then per-wheel fields at
    ``out_wheel(field, w, n_wheels)``; tyre forces are in the wheel frame (x along the wheel
    heading), the rolling-resistance force is not included in ``W_FX``.
"""

from __future__ import annotations

from numba import njit

# --------------------------------------------------------------------------- state
S_S = 0
S_EY = 1
S_EPSI = 2
S_VX = 3
S_VY = 4
S_YAW_RATE = 5
S_ROLL = 6
S_ROLL_RATE = 7
S_Z = 8
S_AX = 9
S_AY = 10
S_YAW_ACC = 11
S_E_DRIVE = 12
S_E_BRAKE = 13
S_E_SLIP_X = 14
S_E_SLIP_Y = 15
S_E_ROLL_RES = 16
S_E_AERO = 17
S_E_ROLL_DAMPING = 18
S_E_GRADE = 19
S_WHEEL0 = 20

STATE_NAMES = (
    "distance_m",
    "lateral_deviation_m",
    "heading_error_rad",
    "vx_mps",
    "vy_mps",
    "yaw_rate_radps",
    "roll_rad",
    "roll_rate_radps",
    "altitude_m",
    "ax_mps2",
    "ay_mps2",
    "yaw_acceleration_radps2",
    "drive_energy_j",
    "brake_loss_energy_j",
    "slip_x_loss_energy_j",
    "slip_y_loss_energy_j",
    "rolling_resistance_loss_energy_j",
    "aero_loss_energy_j",
    "roll_damping_loss_energy_j",
    "grade_work_j",
)

# --------------------------------------------------------------------------- inputs
IN_STEER = 0
IN_CURVATURE = 1
IN_GRADE = 2
IN_MU = 3
IN_AXLE0 = 4

# --------------------------------------------------------------------------- outputs
OUT_P_DRIVE = 0
OUT_P_BRAKE = 1
OUT_P_SLIP_X = 2
OUT_P_SLIP_Y = 3
OUT_P_ROLL_RES = 4
OUT_P_AERO = 5
OUT_P_ROLL_DAMPING = 6
OUT_P_GRADE = 7
OUT_AX = 8
OUT_AY = 9
OUT_S_DOT = 10
OUT_F_AERO = 11
OUT_WHEEL0 = 12

GLOBAL_OUTPUT_NAMES = (
    "drive_power_w",
    "brake_loss_power_w",
    "slip_x_loss_power_w",
    "slip_y_loss_power_w",
    "rolling_resistance_loss_power_w",
    "aero_loss_power_w",
    "roll_damping_loss_power_w",
    "grade_power_w",
    "ax_mps2",
    "ay_mps2",
    "distance_rate_mps",
    "aero_force_n",
)

# per-wheel fields
W_FX = 0
W_FY = 1
W_FZ = 2
W_KAPPA = 3
W_ALPHA = 4
W_P_SLIP_X = 5
W_P_SLIP_Y = 6
W_P_ROLL_RES = 7
W_P_BRAKE = 8
W_P_DRIVE = 9
W_VX = 10
W_OMEGA = 11
N_WHEEL_FIELDS = 12

WHEEL_FIELD_NAMES = (
    "fx_n",
    "fy_n",
    "fz_n",
    "slip_ratio",
    "slip_angle_rad",
    "slip_x_loss_power_w",
    "slip_y_loss_power_w",
    "rolling_resistance_loss_power_w",
    "brake_loss_power_w",
    "drive_power_w",
    "vx_mps",
    "spin_speed_radps",
)


@njit(cache=True)
def state_size(n_axles):
    """Length of the plant state for ``n_axles`` axles."""
    return S_WHEEL0 + 2 * n_axles


@njit(cache=True)
def input_size(n_axles):
    """Length of the plant input vector for ``n_axles`` axles."""
    return IN_AXLE0 + 2 * n_axles


@njit(cache=True)
def output_size(n_axles):
    """Length of the plant output vector for ``n_axles`` axles."""
    return OUT_WHEEL0 + N_WHEEL_FIELDS * 2 * n_axles


@njit(cache=True)
def in_drive(i):
    """Input index of axle ``i``'s drive torque [N m] (0-based axle)."""
    return IN_AXLE0 + i


@njit(cache=True)
def in_brake(i, n_axles):
    """Input index of axle ``i``'s brake force demand [N] (<= 0)."""
    return IN_AXLE0 + n_axles + i


@njit(cache=True)
def wheel_index(i, side):
    """Wheel-end number of axle ``i`` (0-based), ``side`` 0 = left, 1 = right."""
    return 2 * i + side


@njit(cache=True)
def out_wheel(field, w, n_wheels):
    """Output index of per-wheel ``field`` (``W_*``) of wheel end ``w``."""
    return OUT_WHEEL0 + field * n_wheels + w


def wheel_label(w: int) -> str:
    """Tidy-table label of wheel end ``w``: ``'wheel1L'``, ``'wheel2R'`` (axles from 1)."""
    return f"wheel{w // 2 + 1}{'LR'[w % 2]}"


def state_names(n_axles: int) -> list[str]:
    """Column names of the state entries, unit-suffixed."""
    return list(STATE_NAMES) + [f"{wheel_label(w)}_spin_speed_radps" for w in range(2 * n_axles)]


def output_names(n_axles: int) -> list[str]:
    """Column names of the output entries, unit-suffixed, in output order."""
    nw = 2 * n_axles
    names = list(GLOBAL_OUTPUT_NAMES)
    for f in WHEEL_FIELD_NAMES:
        names += [f"{wheel_label(w)}_{f}" for w in range(nw)]
    return names
