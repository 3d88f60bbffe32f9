"""``plm``: power-loss minimisation, study §4.1 (eq 4.1-4.23), solved exactly by :mod:`.qp`
(by :mod:`.creep` when the problem carries creep coefficients)."""

from __future__ import annotations

from numba import njit

from .creep import solve_loss
from .evaluate import finish


@njit(cache=True)
def plm(prob, request_n, time_s, params, state, out):
    """Power-loss-minimising allocation (eq 4.9): all machines on, all brakes available.

    The objective is the machines' a x^2 + b x and the brakes' a_brk y^2 - v y; the idle terms c
    are constant with every machine on, so they are reported but do not change the optimum
    (study §4.1: "c ... not used"). ``time_s``, ``params`` and ``state`` are unused (shared
    strategy signature).

    Returns
    -------
    int
        Status code (``STATUS_*``); the result is written into ``out``.
    """
    n = prob.em_force_min_n.shape[0]
    everything = (1 << n) - 1
    solve_loss(prob, request_n, everything, everything, out.work, out.work_x, out.work_y)
    return finish(prob, request_n, everything, out.work_x, out.work_y, out)
