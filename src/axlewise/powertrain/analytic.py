"""Normalised analytic loss model of a PMSM and an induction machine (DESIGN §6).

The model is the one the study's authors used to generate their machine maps (their public
``CreateElectricMotorMap.py``; the coefficients below are the facts listed in DESIGN §6). All
quantities are normalised: speed ``w = omega / omega_base`` in ``[0, FWR]``, torque
``t = T / T_max`` in ``[-1, 1]``, loss as a fraction of the peak power ``P_max``.
"""

from __future__ import annotations

import math

from numba import njit

from .envelope import MODEL_PMSM, P_CURRENT_CAP, P_FWR, P_POWER, P_TORQUE, P_WBASE


@njit(cache=True)
def normalised_loss(w, t, fwr, is_pmsm, current_cap=False):
    """Normalised machine loss ``P_loss / P_max`` at normalised speed and torque.

    Parameters
    ----------
    w : float
        Normalised speed ``omega / omega_base`` [-], ``>= 0``.
    t : float
        Normalised torque ``T / T_max`` [-]; only ``|t|`` matters (the model is symmetric
        between motoring and generating).
    fwr : float
        Field-weakening ratio ``omega_max / omega_base`` [-], ``> 1``.
    is_pmsm : bool
        True for a PMSM, False for an induction machine.
    current_cap : bool
        True caps ``i_q`` at ``sqrt(1 - i_d^2)`` (rated current), as the study authors' code
        does. Default False: ``i_q = |t|/psi``, the current the torque actually needs, so the
        loss keeps growing with torque in deep field weakening (see docs/model.md §3.2).

    Returns
    -------
    float
        Loss / P_max [-]: copper + iron + windage.
    """
    psi = 1.0 if w <= 1.0 else 1.0 / w  # flux, weakened above base speed
    if is_pmsm:
        # demagnetising d-current grows linearly through the field-weakening range
        i_d = min(1.0, max(w - 1.0, 0.0) / (fwr - 1.0))
    else:
        i_d = 0.15 * psi  # magnetising current of the induction machine
    i_q = abs(t) / psi
    if current_cap:  # the authors' current limit I <= 1 (caps torque production, not the envelope)
        i_q = min(i_q, math.sqrt(max(1.0 - i_d * i_d, 0.0)))
    cur2 = i_d * i_d + i_q * i_q
    if is_pmsm:
        copper = 0.025 * cur2
    else:
        copper = 0.03 * cur2 + 0.035 * i_q * i_q  # stator + rotor (slip) copper
    iron = 0.01 * w + 0.003 * w * psi * psi + 0.003 * (w * psi) ** 2
    windage = 0.02 * (w / fwr) ** 3
    return copper + iron + windage


@njit(cache=True)
def analytic_loss_w(params, speed_radps, torque_nm):
    """Loss [W] of the analytic model scaled to a machine's rating.

    Parameters
    ----------
    params : ndarray
        Machine parameter vector (layout ``P_*`` in :mod:`.envelope`).
    speed_radps : float
        Rotor speed [rad/s] (the sign is ignored: the model is symmetric).
    torque_nm : float
        Shaft torque [N m].

    Returns
    -------
    float
        Loss [W] = normalised loss x P_max (DESIGN §6).
    """
    w = abs(speed_radps) / params[P_WBASE]
    t = torque_nm / params[P_TORQUE]
    cap = params[P_CURRENT_CAP] > 0.5
    return normalised_loss(w, t, params[P_FWR], params[0] == MODEL_PMSM, cap) * params[P_POWER]
