"""Torque envelope of an electric machine and first-order actuator response.

Scalar ``@njit`` kernels over plain floats; the vectorised, documented API is
:class:`axlewise.powertrain.ElectricMachine`. Machine parameters travel as one float64 vector
(layout ``P_*`` below) so that compiled code never touches a Python object.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# --- layout of the machine parameter vector (one row of DriveTables.machine_params) ---
P_MODEL = 0  # loss model: MODEL_PMSM / MODEL_IM (analytic, DESIGN §6) or MODEL_GRID (map)
P_POWER = 1  # peak motoring power [W]
P_REGEN = 2  # peak generating power [W]
P_TORQUE = 3  # peak torque, constant-torque region [N m] = P_max / w_base
P_WBASE = 4  # base speed [rad/s]
P_WMAX = 5  # max speed [rad/s]
P_FWR = 6  # field-weakening ratio w_max / w_base [-]
P_DRAG = 7  # drag torque of a switched-off rotor [N m]
P_KIND = 8  # KIND_PMSM or KIND_IM (idle semantics)
P_CURRENT_CAP = 9  # 1.0: analytic model caps i_q at sqrt(1 - i_d^2) as the study authors did
N_PARAM = 10

MODEL_PMSM = 0.0
MODEL_IM = 1.0
MODEL_GRID = 2.0
KIND_PMSM = 0.0
KIND_IM = 1.0

#: relative tolerance on the max speed: a rotor exactly at max speed is still in the envelope
SPEED_TOL = 1e-9


@njit(cache=True)
def is_overspeed(params, speed_radps):
    """True when ``|speed|`` exceeds the max speed [rad/s] (zero torque capability there)."""
    return abs(speed_radps) > params[P_WMAX] * (1.0 + SPEED_TOL)


@njit(cache=True)
def torque_limits_nm(params, speed_radps):
    """Torque limits of the machine at a rotor speed.

    Constant torque up to the base speed, constant power above it, zero above max speed.
    Motoring (T w > 0) is limited by the peak power, generating (T w < 0) by the peak
    generating power; the torque magnitude never exceeds the peak torque.

    Parameters
    ----------
    params : ndarray
        Machine parameter vector (layout ``P_*``).
    speed_radps : float
        Rotor speed [rad/s]; negative when the vehicle rolls backwards.

    Returns
    -------
    torque_min_nm, torque_max_nm : float
        Lowest (<= 0) and highest (>= 0) feasible shaft torque [N m].
    """
    w = abs(speed_radps)
    if w > params[P_WMAX] * (1.0 + SPEED_TOL):
        return 0.0, 0.0
    t_pk = params[P_TORQUE]
    t_mot = t_pk
    t_gen = t_pk
    if w * t_pk > params[P_POWER]:
        t_mot = params[P_POWER] / w  # constant power above base speed
    if w * t_pk > params[P_REGEN]:
        t_gen = params[P_REGEN] / w
    if speed_radps >= 0.0:
        return -t_gen, t_mot
    return -t_mot, t_gen  # rolling backwards: positive torque generates


@njit(cache=True)
def first_order_step(state, command, dt_s, time_constant_s):
    """One exact step of a first-order lag ``tau dx/dt = u - x`` with ``u`` held over the step.

    Parameters
    ----------
    state : float
        Current output (torque [N m] or force [N]).
    command : float
        Commanded value, held constant during the step.
    dt_s : float
        Step [s].
    time_constant_s : float
        Lag ``tau`` [s]; ``0`` follows the command at once.

    Returns
    -------
    float
        Output at the end of the step: ``u + (x - u) exp(-dt/tau)``.
    """
    if time_constant_s <= 0.0:
        return command
    return command + (state - command) * math.exp(-dt_s / time_constant_s)


def reflected_inertia_kgm2(rotor_inertia_kgm2, gear_ratio):
    """Rotor inertia seen at the wheel axis through a single gear [kg m^2]: ``J gr^2``.

    The transmission efficiency is not applied to inertia (it acts on transmitted power,
    which the loss bookkeeping already charges).
    """
    return np.asarray(rotor_inertia_kgm2, dtype=float) * np.asarray(gear_ratio, dtype=float) ** 2
