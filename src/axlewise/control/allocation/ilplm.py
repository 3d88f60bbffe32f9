"""``ilplm-study`` (study §4.2, Fig 4.2 literally), ``ilplm`` (the same, never worse than PLM) and
``ilplm-exact`` (global optimum over machine on/off sets).

All add the machines' idle losses to the PLM objective: a machine that is on costs ``c`` at
zero force, one that is off costs ``em_loss_off_w`` (0 for an induction machine, the magnet and
drag loss of a PMSM without clutch) and gives no force.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .creep import solve_loss
from .evaluate import finish, has_machine, machine_mask, objective_w, request_tolerance_n
from .problem import (
    PARAM_CRUISE_MASK,
    PARAM_LOSS_MARGIN_W,
    PARAM_MIN_DWELL_S,
    STATE_MASK,
    STATE_SWITCH_TIME0,
)


@njit(cache=True)
def cruise_mask(prob, params):
    """Bit mask of the cruise machines.

    From ``params[PARAM_CRUISE_MASK]`` when >= 0 (the builder sets it from the drive units'
    roles); otherwise inferred: the machines with the largest switched-off loss (a PMSM without
    clutch cannot shed its magnet loss, so it is the one the study keeps on - §3.1), or the
    frontmost machine when all switched-off losses are equal.
    """
    mm = machine_mask(prob)
    if params[PARAM_CRUISE_MASK] >= 0.0:
        return int(params[PARAM_CRUISE_MASK]) & mm
    n = prob.em_force_min_n.shape[0]
    worst = -1.0
    best = -1.0
    for i in range(n):
        if (mm >> i) & 1:
            worst = max(worst, prob.em_loss_off_w[i])
            best = prob.em_loss_off_w[i] if best < 0.0 else min(best, prob.em_loss_off_w[i])
    m = 0
    if worst > best:
        for i in range(n):
            if ((mm >> i) & 1 == 1) & (prob.em_loss_off_w[i] >= worst):
                m |= 1 << i
    else:
        for i in range(n):
            if (mm >> i) & 1:
                return 1 << i
    return m


@njit(cache=True)
def _keep(out):
    """Copy the scratch solution into the result arrays (they hold the best so far)."""
    for i in range(out.work_x.shape[0]):
        out.em_force_n[i] = out.work_x[i]
        out.brake_force_n[i] = out.work_y[i]


@njit(cache=True)
def _try(prob, request_n, em_mask, brake_mask, out, best_j, best_em):
    """Solve one configuration; keep it (in ``out``) if it delivers and is cheaper."""
    delivered = solve_loss(prob, request_n, em_mask, brake_mask, out.work, out.work_x, out.work_y)
    if abs(request_n - delivered) > request_tolerance_n(request_n):
        return best_j, best_em
    j = objective_w(prob, em_mask, out.work_x, out.work_y)
    if j < best_j:
        _keep(out)
        return j, em_mask
    return best_j, best_em


@njit(cache=True)
def _study(prob, request_n, params, out):
    """The study's candidate configurations (Fig 4.2 steps 1 and 2).

    Returns ``(best_j, best_em)``: the least objective among the candidates that deliver the
    request and the machine mask of that candidate, whose forces are then in
    ``out.em_force_n`` / ``out.brake_force_n``; ``best_em < 0`` when there is no cruise machine
    or no candidate delivers (the study then runs full PLM, step 3).
    """
    n = prob.em_force_min_n.shape[0]
    mm = machine_mask(prob)
    cm = cruise_mask(prob, params)
    tm = mm & ~cm
    best_j = np.inf
    best_em = -1
    if cm == 0:
        return best_j, best_em
    tol = request_tolerance_n(request_n)
    lo = 0.0
    hi = 0.0
    for i in range(n):
        if (cm >> i) & 1:
            h = prob.friction_limit_n[i]
            lo += max(prob.em_force_min_n[i], -h)
            hi += min(prob.em_force_max_n[i], h)
    if (lo - tol <= request_n) & (request_n <= hi + tol):
        best_j, best_em = _try(prob, request_n, cm, 0, out, best_j, best_em)
        best_j, best_em = _try(prob, request_n, cm, tm, out, best_j, best_em)
    else:
        best_j, best_em = _try(prob, request_n, cm, tm, out, best_j, best_em)
        best_j, best_em = _try(prob, request_n, cm | tm, 0, out, best_j, best_em)
    return best_j, best_em


@njit(cache=True)
def _plm_all(prob, request_n, out):
    """Step 3 of Fig 4.2: full PLM (every machine on, every brake), written into ``out``."""
    everything = (1 << prob.em_force_min_n.shape[0]) - 1
    solve_loss(prob, request_n, everything, everything, out.work, out.work_x, out.work_y)
    return finish(prob, request_n, everything, out.work_x, out.work_y, out)


@njit(cache=True)
def ilplm_study(prob, request_n, time_s, params, state, out):
    """The study's ILPLM flowchart (Fig 4.2) taken literally, for any number of machines.

    1. If the cruise machines alone can deliver the request (each limited by its capability and
       its axle's friction limit), compare (a) cruise machines only and (b) cruise machines plus
       the friction brakes of the startability axles; take the lower total loss.
    2. Otherwise compare (c) cruise machines plus startability-axle brakes and (d) cruise plus
       startability machines; take the lower loss among those that deliver the request.
    3. Otherwise (neither delivers it) run full PLM with every machine on and every brake.

    Losses include idle losses (machines off cost ``em_loss_off_w``). Each configuration is
    solved exactly by the PLM solver restricted to its actuators. Full PLM is never compared
    with the step-1/2 candidates, so this can lose to ``plm`` (e.g. braking beyond the cruise
    machine's regeneration at speed: (c) brakes where PLM would regenerate) - see ``ilplm``.

    Returns
    -------
    int
        Status code; the result is written into ``out``.
    """
    best_j, best_em = _study(prob, request_n, params, out)
    if best_em < 0:
        return _plm_all(prob, request_n, out)
    # finish reads each axle's force before overwriting it, so it may work in place
    return finish(prob, request_n, best_em, out.em_force_n, out.brake_force_n, out)


@njit(cache=True, inline="always")
def _box_min(a, b, lo, hi):
    """min of ``a z^2 + b z`` over ``lo <= z <= hi`` (``a >= 0``)."""
    if a > 0.0:
        z = min(max(-b / (2.0 * a), lo), hi)
    else:
        z = lo if b > 0.0 else hi
    return (a * z + b) * z


@njit(cache=True)
def _plm_dual_bound(prob, request_n, lam):
    """A lower bound on PLM's objective (idle losses included) from multiplier ``lam``.

    Lagrangian dual of the all-on PLM problem with the friction rows relaxed: for any ``lam``,
    ``lam F + sum_i min_box [a x^2 + (b - lam) x] + min_box [a_brk y^2 - (v + lam) y] + c_i``
    is at most the optimum (weak duality; dropping rows only lowers it).
    """
    j = lam * request_n
    for i in range(prob.em_force_min_n.shape[0]):
        j += prob.em_loss_c_w[i]  # 0 on an axle without machine
        j += _box_min(
            prob.em_loss_a_w_per_n2[i],
            prob.em_loss_b_w_per_n[i] - lam,
            prob.em_force_min_n[i],
            prob.em_force_max_n[i],
        )
        j += _box_min(
            prob.brake_loss_a_w_per_n2[i],
            -prob.axle_speed_mps[i] - lam,
            prob.brake_force_min_n[i],
            0.0,
        )
    return j


@njit(cache=True)
def _plm_cannot_win(prob, request_n, em_mask, x, y, best_j):
    """True if full PLM is provably no cheaper than ``best_j`` (so its solve can be skipped).

    Tries the marginal losses of the study's solution ``x``, ``y`` (mask ``em_mask``) as the
    multiplier of :func:`_plm_dual_bound`: per axle the machine's ``b + 2 a x`` if it is on and
    inside its bounds, else the brake's ``2 a_brk y - v`` if it is inside its bounds.
    """
    for i in range(x.shape[0]):
        lo = prob.em_force_min_n[i]
        hi = prob.em_force_max_n[i]
        if (((em_mask >> i) & 1) == 1) & (x[i] > lo) & (x[i] < hi):
            lam = prob.em_loss_b_w_per_n[i] + 2.0 * prob.em_loss_a_w_per_n2[i] * x[i]
        elif (y[i] > prob.brake_force_min_n[i]) & (y[i] < 0.0):
            lam = 2.0 * prob.brake_loss_a_w_per_n2[i] * y[i] - prob.axle_speed_mps[i]
        else:
            continue
        if _plm_dual_bound(prob, request_n, lam) >= best_j:
            return True
    return False


#: ``ilplm`` takes full PLM over the study's choice only when it is cheaper by more than this
#: fraction of the loss (so rounding never flips a tie away from the study's configuration)
PLM_TIE_REL = 1e-12


@njit(cache=True)
def ilplm(prob, request_n, time_s, params, state, out):
    """ILPLM that never loses to PLM: the study's candidates (Fig 4.2) plus full PLM.

    Evaluates the study's configurations exactly as :func:`ilplm_study` and also the all-on
    PLM solution (every machine on, every brake - which the flowchart reaches only in step 3),
    and keeps the cheaper in the objective incl. idle losses. Ties (within ``PLM_TIE_REL`` of
    the loss) keep the study's configuration. All-on is one of the candidates, so the objective
    is never above ``plm``'s. The PLM solve is skipped when a Lagrangian lower bound on its
    objective (multiplier from the study's solution, rows relaxed) already reaches the study's.

    Returns
    -------
    int
        Status code; the result is written into ``out``.
    """
    best_j, best_em = _study(prob, request_n, params, out)
    if best_em < 0:
        return _plm_all(prob, request_n, out)
    if _plm_cannot_win(prob, request_n, best_em, out.em_force_n, out.brake_force_n, best_j):
        return finish(prob, request_n, best_em, out.em_force_n, out.brake_force_n, out)
    everything = (1 << prob.em_force_min_n.shape[0]) - 1
    # a request some subset delivers is delivered by all actuators, so no delivery check
    solve_loss(prob, request_n, everything, everything, out.work, out.work_x, out.work_y)
    j = objective_w(prob, everything, out.work_x, out.work_y)
    if j < best_j - PLM_TIE_REL * max(abs(best_j), 1.0):
        return finish(prob, request_n, everything, out.work_x, out.work_y, out)
    return finish(prob, request_n, best_em, out.em_force_n, out.brake_force_n, out)


@njit(cache=True, inline="always")
def _shortfall(prob, request_n, em_mask):
    """How far the request lies beyond what machine set ``em_mask`` (all brakes) can deliver [N].

    Traction: ``F - sum_on min(x_max, h)``; braking: ``-F - sum_i min(-x_min [on] - y_min, h)``
    (<= 0 when deliverable). Exact reach of the masked problem's boxes and rows.
    """
    reach = 0.0
    for i in range(prob.em_force_min_n.shape[0]):
        on = (em_mask >> i) & 1 == 1
        h = prob.friction_limit_n[i]
        if request_n >= 0.0:
            if on:
                reach += max(min(prob.em_force_max_n[i], h), 0.0)
        else:
            cap = -prob.brake_force_min_n[i]
            if on:
                cap -= prob.em_force_min_n[i]
            reach += max(min(cap, h), 0.0)
    return abs(request_n) - reach


@njit(cache=True, inline="always")
def _multiplier(prob, em_mask, x, y):
    """A multiplier of ``sum(x + y) = F`` from a solution: a free actuator's marginal loss [W/N].

    Returns ``(found, lam)``: the first machine that is on and strictly inside its bounds gives
    ``b + 2 a x``, else the first brake strictly inside its bounds ``2 a_brk y - v``.
    """
    for i in range(x.shape[0]):
        if (
            (((em_mask >> i) & 1) == 1)
            & (x[i] > prob.em_force_min_n[i])
            & (x[i] < prob.em_force_max_n[i])
        ):
            return True, prob.em_loss_b_w_per_n[i] + 2.0 * prob.em_loss_a_w_per_n2[i] * x[i]
    for i in range(x.shape[0]):
        if (y[i] > prob.brake_force_min_n[i]) & (y[i] < 0.0):
            return True, 2.0 * prob.brake_loss_a_w_per_n2[i] * y[i] - prob.axle_speed_mps[i]
    return False, 0.0


@njit(cache=True, inline="always")
def _masked_dual_bound(prob, request_n, em_mask, lam):
    """Lower bound on the objective of machine set ``em_mask`` (all brakes) at multiplier ``lam``.

    Weak duality with the friction rows relaxed: ``lam F + sum_on [c + min_box (a x^2 +
    (b - lam) x)] + sum_off loss_off + sum_i min_box (a_brk y^2 - (v + lam) y)`` is at most the
    objective (idle losses included) of any allocation of that set delivering ``F``.
    """
    j = lam * request_n
    for i in range(prob.em_force_min_n.shape[0]):
        if (em_mask >> i) & 1:
            j += prob.em_loss_c_w[i]
            j += _box_min(
                prob.em_loss_a_w_per_n2[i],
                prob.em_loss_b_w_per_n[i] - lam,
                prob.em_force_min_n[i],
                prob.em_force_max_n[i],
            )
        elif has_machine(prob, i):
            j += prob.em_loss_off_w[i]
        j += _box_min(
            prob.brake_loss_a_w_per_n2[i],
            -prob.axle_speed_mps[i] - lam,
            prob.brake_force_min_n[i],
            0.0,
        )
    return j


@njit(cache=True)
def _better(u1, j1, u2, j2, tol):
    """Lexicographic: less unmet force first (beyond tolerance), then less loss."""
    if u1 < u2 - tol:
        return True
    if u1 > u2 + tol:
        return False
    return j1 < j2


@njit(cache=True)
def ilplm_exact(prob, request_n, time_s, params, state, out):
    """Global minimum of machine + idle + brake losses over all machine on/off sets.

    Enumerates the 2^m on-sets of the m machines, solves PLM exactly on each (all brakes
    available) and takes the least loss among the sets that deliver the most force.

    Hysteresis (optional, for studying the switching the study reports in §5.4): with
    ``params[PARAM_MIN_DWELL_S] > 0`` a machine that switched less than that long ago keeps its
    state, and with ``params[PARAM_LOSS_MARGIN_W] > 0`` the on-set changes only if the new set
    saves more than the margin. The current set and each machine's last switch time live in
    ``state`` (see :func:`~.problem.new_state`); ``time_s`` is the current time. Hysteresis
    never costs force: if the held set cannot deliver what another set can, the solver switches
    at once.

    Returns
    -------
    int
        Status code; the result is written into ``out``.
    """
    n = prob.em_force_min_n.shape[0]
    mm = machine_mask(prob)
    everything = (1 << n) - 1
    tol = request_tolerance_n(request_n)
    dwell = params[PARAM_MIN_DWELL_S]
    margin = params[PARAM_LOSS_MARGIN_W]
    cur = int(state[STATE_MASK]) & mm if state[STATE_MASK] >= 0.0 else -1
    g_mask = -1
    g_u = np.inf
    g_j = np.inf
    r_mask = -1
    r_u = np.inf
    r_j = np.inf
    c_u = np.inf
    c_j = np.inf
    lam = 0.0
    have_lam = False
    sub = mm
    while True:
        # skip a set that provably cannot beat the best so far (never the held set, whose loss
        # the hysteresis compares): it falls short of the request by more than the tie zone, or
        # (no dwell, so every set is allowed) its Lagrangian bound is above the best loss
        if (sub != mm) & (sub != cur) & (g_u <= tol):
            if _shortfall(prob, request_n, sub) > 3.0 * tol:
                if sub == 0:
                    break
                sub = (sub - 1) & mm
                continue
            if have_lam & (dwell <= 0.0):
                if _masked_dual_bound(prob, request_n, sub, lam) - 2.0 * abs(lam) * tol > g_j:
                    if sub == 0:
                        break
                    sub = (sub - 1) & mm
                    continue
        delivered = solve_loss(prob, request_n, sub, everything, out.work, out.work_x, out.work_y)
        u = abs(request_n - delivered)
        j = objective_w(prob, sub, out.work_x, out.work_y)
        if (g_mask < 0) | _better(u, j, g_u, g_j, tol):
            g_mask, g_u, g_j = sub, u, j
            _keep(out)
            have_lam, lam = _multiplier(prob, sub, out.em_force_n, out.brake_force_n)
        if cur >= 0:
            if sub == cur:
                c_u, c_j = u, j
            changed = sub ^ cur
            ok = True
            for i in range(n):
                if ((changed >> i) & 1 == 1) & (time_s - state[STATE_SWITCH_TIME0 + i] < dwell):
                    ok = False
            if ok & ((r_mask < 0) | _better(u, j, r_u, r_j, tol)):
                r_mask, r_u, r_j = sub, u, j
        if sub == 0:
            break
        sub = (sub - 1) & mm
    chosen = g_mask
    if cur >= 0:
        if r_u > g_u + tol:
            chosen = g_mask  # the held set would cost force: switch now
        elif r_mask == cur:
            chosen = cur
        elif (c_u > r_u + tol) | (r_j < c_j - margin):
            chosen = r_mask
        else:
            chosen = cur
        changed = chosen ^ cur
        for i in range(n):
            if (changed >> i) & 1:
                state[STATE_SWITCH_TIME0 + i] = time_s
    state[STATE_MASK] = float(chosen)
    if chosen == g_mask:  # kept during the enumeration; finish works in place
        return finish(prob, request_n, chosen, out.em_force_n, out.brake_force_n, out)
    solve_loss(prob, request_n, chosen, everything, out.work, out.work_x, out.work_y)
    return finish(prob, request_n, chosen, out.work_x, out.work_y, out)
