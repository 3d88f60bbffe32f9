"""Compiled helpers shared by all strategies: loss of a candidate allocation and result filling."""

from __future__ import annotations

from numba import njit

from .problem import (
    FLAG_BRAKE_MIN,
    FLAG_BRAKE_OFF,
    FLAG_EM_MAX,
    FLAG_EM_MIN,
    FLAG_EM_OFF,
    FLAG_ROW_NEG,
    FLAG_ROW_POS,
    REL_TOL,
    STATUS_INFEASIBLE,
    STATUS_OPTIMAL,
    STATUS_SATURATED,
    SUM_BRAKE_LOSS_W,
    SUM_CREEP_LOSS_W,
    SUM_DELIVERED_N,
    SUM_EM_IDLE_LOSS_W,
    SUM_EM_LOAD_LOSS_W,
    SUM_OBJECTIVE_W,
    SUM_STATUS,
    SUM_TOTAL_LOSS_W,
    SUM_UNMET_N,
)


@njit(cache=True, inline="always")
def has_machine(prob, i):
    """True if axle ``i`` carries a machine (non-zero range or non-zero idle losses)."""
    # bitwise, not `or`: short-circuit branches around NamedTuple arguments cost numba ~0.5 us
    ranged = prob.em_force_max_n[i] > prob.em_force_min_n[i]
    idles = prob.em_loss_c_w[i] != 0.0
    drags = prob.em_loss_off_w[i] != 0.0
    return ranged | idles | drags


@njit(cache=True)
def machine_mask(prob):
    """Bit mask of the axles that carry a machine."""
    m = 0
    for i in range(prob.em_force_min_n.shape[0]):
        if has_machine(prob, i):
            m |= 1 << i
    return m


@njit(cache=True, inline="always")
def em_loss_w(prob, i, x, on):
    """Machine loss [W]: ``a x^2 + b x + c`` when on (eq 4.5/4.6 in wheel force), else off-loss."""
    if not has_machine(prob, i):
        return 0.0
    if on:
        return (prob.em_loss_a_w_per_n2[i] * x + prob.em_loss_b_w_per_n[i]) * x + prob.em_loss_c_w[
            i
        ]
    return prob.em_loss_off_w[i]


@njit(cache=True)
def objective_w(prob, em_mask, x, y):
    """Loss objective incl. idle losses, the brake regulariser and tyre creep [W] (eq 4.1 + c terms, §4.2)."""
    j = 0.0
    for i in range(x.shape[0]):
        j += em_loss_w(prob, i, x[i], (em_mask >> i) & 1)
        # brake heat -v y (eq 2.6 at the ground) + the study's regulariser a_brk y^2 (§4.1.1)
        j += (prob.brake_loss_a_w_per_n2[i] * y[i] - prob.axle_speed_mps[i]) * y[i]
        # the tyres' creep loss k (x + y)^2 (0 unless the creep-aware loss is on)
        s = x[i] + y[i]
        j += prob.creep_w_per_n2[i] * s * s
    return j


@njit(cache=True, inline="always")
def request_tolerance_n(request_n):
    """Absolute tolerance [N] for 'request delivered': REL_TOL relative, at least 1e-9 N."""
    return REL_TOL * max(abs(request_n), 1.0)


@njit(cache=True)
def finish(prob, request_n, em_mask, x, y, out):
    """Fill ``out`` (forces, on/off, losses, flags, summary) from forces ``x``, ``y``.

    Forces are clipped to their boxes first to remove rounding (at most a few ulp). Returns the
    status code.
    """
    n = x.shape[0]
    load = 0.0
    idle = 0.0
    brake = 0.0
    reg = 0.0
    creep = 0.0
    delivered = 0.0
    cap_hi = 0.0
    cap_lo = 0.0
    for i in range(n):
        on = (((em_mask >> i) & 1) == 1) & has_machine(prob, i)
        lo = prob.em_force_min_n[i] if on else 0.0
        hi = prob.em_force_max_n[i] if on else 0.0
        xi = min(max(x[i], lo), hi)
        bmin = prob.brake_force_min_n[i]
        yi = min(max(y[i], bmin), 0.0)
        out.em_force_n[i] = xi
        out.brake_force_n[i] = yi
        out.em_on[i] = 1 if on else 0
        lm = em_loss_w(prob, i, xi, on)
        out.em_loss_w[i] = lm
        if has_machine(prob, i):
            ci = prob.em_loss_c_w[i] if on else prob.em_loss_off_w[i]
            idle += ci
            load += lm - ci
        lb = -prob.axle_speed_mps[i] * yi
        out.brake_loss_w[i] = lb
        brake += lb
        reg += prob.brake_loss_a_w_per_n2[i] * yi * yi
        creep += prob.creep_w_per_n2[i] * (xi + yi) * (xi + yi)
        delivered += xi + yi
        cap_hi += prob.em_force_max_n[i]
        cap_lo += prob.em_force_min_n[i] + bmin
        # active constraints, relative to the axle's force scale
        h = prob.friction_limit_n[i]
        scale = max(1.0, abs(prob.em_force_min_n[i]), prob.em_force_max_n[i], -bmin, h)
        tol = REL_TOL * scale * 10.0
        f = 0
        if (not on) & has_machine(prob, i):
            f |= FLAG_EM_OFF
        if on & (hi > lo):
            if (xi <= lo + tol) & (lo < 0.0):
                f |= FLAG_EM_MIN
            if (xi >= hi - tol) & (hi > 0.0):
                f |= FLAG_EM_MAX
        if bmin < 0.0:
            if yi <= bmin + tol:
                f |= FLAG_BRAKE_MIN
            if yi >= -tol:
                f |= FLAG_BRAKE_OFF
        s = xi + yi
        if (s >= h - tol) & ((hi > 0.0) | (h <= tol)):
            f |= FLAG_ROW_POS
        if (s <= -h + tol) & ((lo + bmin < 0.0) | (h <= tol)):
            f |= FLAG_ROW_NEG
        out.flags[i] = f
    unmet = request_n - delivered
    if abs(unmet) <= request_tolerance_n(request_n):
        status = STATUS_OPTIMAL
    elif (request_n > cap_hi) | (request_n < cap_lo):
        status = STATUS_SATURATED
    else:
        status = STATUS_INFEASIBLE
    sm = out.summary
    sm[SUM_TOTAL_LOSS_W] = load + idle + brake + creep
    sm[SUM_EM_LOAD_LOSS_W] = load
    sm[SUM_EM_IDLE_LOSS_W] = idle
    sm[SUM_BRAKE_LOSS_W] = brake
    sm[SUM_OBJECTIVE_W] = load + idle + brake + creep + reg
    sm[SUM_CREEP_LOSS_W] = creep
    sm[SUM_DELIVERED_N] = delivered
    sm[SUM_UNMET_N] = unmet
    sm[SUM_STATUS] = status
    return status
