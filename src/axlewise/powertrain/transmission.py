"""Single-gear transmission of an e-axle: torque <-> wheel force, and its loss.

Efficiency ``eta = 0.99^(gr/3)`` (study eq 2.3) is ``DriveUnitSpec.efficiency``. The loss acts
on the transmitted power, so the mapping depends on the direction of power flow:

- driving (power from motor to wheel): ``T = F r / (gr eta)``,
- regenerating (power from wheel to motor): ``T = F r eta / gr``.

The study's eq 3.3-3.4 / 4.15-4.16 write ``T = F r gr eta``; multiplying by the gear ratio is
a dimensional slip (a reduction gear divides the wheel torque by ``gr``) and ``eta`` must
divide when driving. See ``docs/model.md §3``.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def motor_speed_radps(axle_speed_mps, gear_ratio, wheel_radius_m):
    """Rotor speed [rad/s] of an e-axle at an axle speed [m/s] (no wheel slip assumed)."""
    return axle_speed_mps * gear_ratio / wheel_radius_m


@njit(cache=True)
def _driving(force_n, axle_speed_mps):
    # power flows motor -> wheel when F and v share a sign; at standstill F > 0 drives
    if axle_speed_mps >= 0.0:
        return force_n >= 0.0
    return force_n <= 0.0


@njit(cache=True)
def motor_torque_nm(force_n, axle_speed_mps, gear_ratio, wheel_radius_m, efficiency):
    """Motor shaft torque [N m] that gives a wheel force [N].

    Parameters
    ----------
    force_n : float
        Longitudinal force of the machine at the axle's wheels [N] (> 0 traction).
    axle_speed_mps : float
        Axle speed [m/s] (decides the power-flow direction).
    gear_ratio, wheel_radius_m, efficiency : float
        Gear ratio [-], wheel radius [m], transmission efficiency [-] (eq 2.3).

    Returns
    -------
    float
        ``F r / (gr eta)`` when driving, ``F r eta / gr`` when regenerating.
    """
    if _driving(force_n, axle_speed_mps):
        return force_n * wheel_radius_m / (gear_ratio * efficiency)
    return force_n * wheel_radius_m * efficiency / gear_ratio


@njit(cache=True)
def wheel_force_n(torque_nm, axle_speed_mps, gear_ratio, wheel_radius_m, efficiency):
    """Wheel force [N] from a motor shaft torque [N m]; inverse of :func:`motor_torque_nm`."""
    if _driving(torque_nm, axle_speed_mps):
        return torque_nm * gear_ratio * efficiency / wheel_radius_m
    return torque_nm * gear_ratio / (wheel_radius_m * efficiency)


@njit(cache=True)
def transmission_loss_w(force_n, axle_speed_mps, efficiency):
    """Transmission loss [W] (>= 0) while carrying a wheel force at an axle speed.

    Driving: ``|F v| (1/eta - 1)`` (the motor delivers ``F v / eta``); regenerating:
    ``|F v| (1 - eta)`` (the motor receives ``F v eta``).
    """
    p = abs(force_n * axle_speed_mps)
    if _driving(force_n, axle_speed_mps):
        return p * (1.0 / efficiency - 1.0)
    return p * (1.0 - efficiency)
