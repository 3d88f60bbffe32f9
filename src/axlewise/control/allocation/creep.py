"""Creep-aware loss: the tyres' longitudinal creep added to the loss the strategies minimise.

A driven or braked tyre transmits ``F_x`` only with a slip ``kappa = F_x / K_x`` (its slip
stiffness, in the linear range), so the wheel turns faster (traction) or slower (braking) than
it rolls, and the slip power ``F_x (r_e omega - v) = v F_x^2 / K_x`` is lost (eq 2.1, the
plant's ``power_slip_long_w``). With the open differential splitting an axle's force equally
between its two wheel ends this is, per axle,

    P_creep,i = k_i (x_i + y_i)^2,    k_i = v_i / 4 (1 / K_left,i + 1 / K_right,i)          (C1)

(:func:`~.build.creep_coefficient`; ``K`` of each wheel end at its current load). The
problem's ``creep_w_per_n2`` carries ``k_i``; zero everywhere is the study's objective.

(C1) is a convex quadratic in each axle's total ``s_i``, the same form as ``plm-weighted``'s
safety term, so the exact path solver of :mod:`.weighted` applies with ``q_i = k_i``: each
axle's PLM path (:mod:`.qp`) keeps its knots, mapped to ``lam = mu + 2 k_i s_i(mu)``, and the
total is bracketed between two consecutive knots and interpolated (no iteration). With every
``k_i = 0`` :func:`solve_loss` is exactly :func:`~.qp.solve_masked`.
"""

from __future__ import annotations

from numba import njit

from .qp import prepare, solve_prepared
from .weighted import _INF, _NPTS, _P0, _build_path, _eval, _lt, _total


@njit(cache=True)
def has_creep(prob):
    """True if any axle carries a creep-loss coefficient."""
    for i in range(prob.creep_w_per_n2.shape[0]):
        if prob.creep_w_per_n2[i] > 0.0:
            return True
    return False


@njit(cache=True)
def solve_paths(work, n, request_n, x_out, y_out):
    """Solve on the mapped per-axle paths built by :func:`~.weighted._build_path`.

    Returns the delivered total force [N]; a request outside the deliverable range gives the
    allocation at the nearest end of the range (as :func:`~.qp.solve_prepared`).
    """
    smin = _total(work, n, -_INF, -1)
    smax = _total(work, n, _INF, 1)
    if (request_n <= smin) | (request_n >= smax):
        lam = -_INF if request_n <= smin else _INF
        side = -1 if request_n <= smin else 1
        s = 0.0
        for i in range(n):
            x, y = _eval(work, i, lam, side)
            x_out[i] = x
            y_out[i] = y
            s += x + y
        return s
    lo_lam = -_INF
    lo_side = -1
    lo_s = smin
    hi_lam = _INF
    hi_side = 1
    hi_s = smax
    for j in range(n):
        m = int(work[j, _NPTS])
        for k in range(m):
            lam = work[j, _P0 + k]
            for si in range(2):
                side = -1 + 2 * si
                if _lt(lo_lam, lo_side, lam, side) & _lt(lam, side, hi_lam, hi_side):
                    s = _total(work, n, lam, side)
                    if s <= request_n:
                        lo_lam, lo_side, lo_s = lam, side, s
                    else:
                        hi_lam, hi_side, hi_s = lam, side, s
    t = 0.0 if lo_s >= request_n else (request_n - lo_s) / (hi_s - lo_s)
    total = 0.0
    for i in range(n):
        xl, yl = _eval(work, i, lo_lam, lo_side)
        xh, yh = _eval(work, i, hi_lam, hi_side)
        x = xl + t * (xh - xl)
        y = yl + t * (yh - yl)
        x_out[i] = x
        y_out[i] = y
        total += x + y
    return total


@njit(cache=True)
def solve_loss(prob, request_n, em_mask, brake_mask, work, x_out, y_out):
    """Exact least-loss allocation with the actuators of ``em_mask`` / ``brake_mask``.

    The loss is PLM's (eq 4.9) plus the tyres' creep (C1) where ``prob.creep_w_per_n2`` is set;
    without creep coefficients this is :func:`~.qp.solve_masked`. Returns the delivered total
    force [N] (equal to ``request_n`` when it is deliverable).
    """
    n = prob.em_force_min_n.shape[0]
    prepare(prob, em_mask, brake_mask, work)
    if not has_creep(prob):
        return solve_prepared(work, n, request_n, x_out, y_out)
    for i in range(n):
        _build_path(work, i, prob.creep_w_per_n2[i])
    return solve_paths(work, n, request_n, x_out, y_out)
