"""Pneumatic friction brakes of an axle: force limit, first-order lag, heat (study eq 2.6).

Dependency-free pure functions; the vehicle plant integrates them. Brake forces follow the
project convention (<= 0 while moving forwards).
"""

from __future__ import annotations

from numba import njit

from .envelope import first_order_step

#: documented default pneumatic lag [s] (``BrakeSpec.time_constant_s``; EBS actuation
#: 0.1-0.2 s to 90 % of the pressure step, see docs/model.md §3)
BRAKE_TIME_CONSTANT_S = 0.12


@njit(cache=True)
def brake_force_command_n(request_n, force_max_n):
    """A brake force request clamped to what the axle's brakes can do: ``[-F_max, 0]`` [N]."""
    return min(0.0, max(request_n, -force_max_n))


@njit(cache=True)
def brake_force_step(force_n, command_n, dt_s, time_constant_s):
    """Brake force [N] after one step of the pneumatic first-order lag (exact for a held command)."""
    return first_order_step(force_n, command_n, dt_s, time_constant_s)


@njit(cache=True)
def brake_torque_nm(force_n, wheel_radius_m):
    """Brake torque of the axle [N m] for a ground force (study eq 3.5: ``T = F r``)."""
    return force_n * wheel_radius_m


@njit(cache=True)
def brake_heat_w(force_n, axle_speed_mps):
    """Brake heat [W] (>= 0): ``-F v`` (eq 2.6: ``2 T_brk w`` per axle = ``F v``).

    Written ``|F v|``: a friction force always opposes the motion, so this equals ``-F v``
    for any direction of travel.
    """
    return abs(force_n * axle_speed_mps)
