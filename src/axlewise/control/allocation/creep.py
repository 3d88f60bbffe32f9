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
from .weighted import _build_path, solve_paths


@njit(cache=True)
def has_creep(prob):
    """True if any axle carries a creep-loss coefficient."""
    for i in range(prob.creep_w_per_n2.shape[0]):
        if prob.creep_w_per_n2[i] > 0.0:
            return True
    return False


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
