"""``plm-weighted``: power loss plus a weighted squared-utilisation term, solved exactly.

    minimise  sum_i [a_i x_i^2 + b_i x_i + a_brk,i y_i^2 - v_i y_i]
              + w P_ref sum_i u_i^2,   u_i^2 = ((x_i + y_i)^2 + Fy_i^2) / G_i^2

with the constraints of PLM (eq 4.2-4.4) and ``G_i^2 = h_i^2 + Fy_i^2`` (see :mod:`.margin`).
In braking with ``w > 0`` an axle without a machine carries at most the force ``plm`` gives it
(the cap row (S2a) of :mod:`.margin`): the safety term must not turn regeneration into heat on
an unpowered (steered) axle. The cap is a row ``|s_i| <= |s_i^plm|``; ``G_i`` stays the tyre's.
The Fy term is a constant, so the safety term adds ``q_i s_i^2`` (``q_i = w P_ref / G_i^2``) to
each axle's cost in its total ``s_i = x_i + y_i``. ``w = 0`` is PLM.

Per wheel (``sim.margin_per_wheel``: the problem carries each wheel end's peak force D_w and
lateral force Fy_w, ``ProblemArrays.wheel_grip_n``): an axle's u_i^2 becomes the mean of its
two wheel ends' u_w^2 = (Fx_w^2 + Fy_w^2) / D_w^2 with ``s_i`` split equally (Fx_w = s_i / 2:
exact for the machine force through the open differential, an approximation for friction
brakes, which the kernel splits by the wheels' remaining grip), so
``q_i = w P_ref (1/D_l^2 + 1/D_r^2) / 8``. With equal wheels and no lateral force that is the
axle's ``w P_ref / G_i^2`` (G_i = 2 D), so w keeps its scale. An axle without wheel data keeps
the axle form.

Exact solution. With a multiplier ``lam`` on ``sum s_i = F`` an axle answers with the PLM
response ``s_i(mu)`` of :mod:`.qp` at the shifted multiplier ``mu`` that solves
``mu + 2 q_i s_i(mu) = lam`` (stationarity of ``phi_i(s) + q_i s^2 - lam s`` with ``phi_i`` the
axle's least split cost). Along the PLM path of an axle (its knots, in order) ``mu``, ``x``,
``y`` and ``s`` are piecewise linear, so ``lam = mu + 2 q s`` is too: the axle's weighted path
has the same knots, mapped to ``lam``. The total is again piecewise linear in ``lam``; the
solver brackets ``F`` between two consecutive knots and interpolates, as :mod:`.qp` does.
"""

from __future__ import annotations

from numba import njit

from .evaluate import finish, has_machine
from .problem import PARAM_WEIGHT, WG_PEAK_L, WG_PEAK_R
from .qp import _BMIN, _HAS_HI, _HAS_LO, _KXLO, _L, _LAM_HI, _LAM_LO, _U, _axle, prepare

#: reference power turning the dimensionless utilisation term into watts [W]:
#: the term is w * P_ref * sum_i u_i^2
REFERENCE_POWER_W = 10e3

_NPTS = 19  # work column: number of path points of the axle
_P0 = 20  # work columns _P0 .. _P0+9: lam of the points; +10: x; +20: y
_MAXP = 10
_INF = 1e300
#: work column holding each axle's original friction row while a cap or margin row is in place
#: (free in the weighted layout; :mod:`.margin` uses the same columns)
COL_SAVED_H = 18
#: work column holding each axle's cap row |s_i| <= cap_i (inf: none), after the path columns
COL_CAP = 50


@njit(cache=True, inline="always")
def _lt(m1, s1, m2, s2):
    return (m1 < m2) | ((m1 == m2) & (s1 < s2))


@njit(cache=True)
def _build_path(work, i, q):
    """The axle's PLM path points in order, mapped to lam = mu + 2 q s (in ``work``)."""
    m = 0
    # candidate path points (mu, side), sorted, kept in the columns that later hold lam and x
    cand_mu = work[i, _P0 : _P0 + _MAXP]  # temporary: mu values
    cand_sd = work[i, _P0 + _MAXP : _P0 + 2 * _MAXP]  # temporary: sides
    for k in range(6):
        if k < 2:
            if work[i, _U] <= work[i, _L]:
                continue
            mu = work[i, _KXLO + k]
        elif k < 4:
            if work[i, _BMIN] >= 0.0:
                continue
            mu = work[i, _KXLO + k]
        elif k == 4:
            if work[i, _HAS_HI] <= 0.0:
                continue
            mu = work[i, _LAM_HI]
        else:
            if work[i, _HAS_LO] <= 0.0:
                continue
            mu = work[i, _LAM_LO]
        if not (abs(mu) < _INF):
            continue
        sides = 1
        if k < 4:
            pair = _KXLO + 2 * (k // 2)
            if work[i, pair] == work[i, pair + 1]:
                sides = 2
        for si in range(sides):
            sd = -1.0 + 2.0 * si
            # insertion in (mu, side) order
            j = m
            while (j > 0) and _lt(mu, sd, cand_mu[j - 1], cand_sd[j - 1]):
                cand_mu[j] = cand_mu[j - 1]
                cand_sd[j] = cand_sd[j - 1]
                j -= 1
            cand_mu[j] = mu
            cand_sd[j] = sd
            m += 1
    # evaluate in place: (mu, side) -> (lam, x, y); read before overwrite (same index)
    for j in range(m):
        mu = cand_mu[j]
        sd = cand_sd[j]
        x, y = _axle(work, i, mu, int(sd))
        work[i, _P0 + j] = mu + 2.0 * q * (x + y)
        work[i, _P0 + _MAXP + j] = x
        work[i, _P0 + 2 * _MAXP + j] = y
    work[i, _NPTS] = m
    if m == 0:  # nothing moves: the fixed response
        x, y = _axle(work, i, 0.0, -1)
        work[i, _P0] = 0.0
        work[i, _P0 + _MAXP] = x
        work[i, _P0 + 2 * _MAXP] = y
        work[i, _NPTS] = 1


@njit(cache=True, inline="always")
def _pt(work, i, j):
    return work[i, _P0 + _MAXP + j], work[i, _P0 + 2 * _MAXP + j]


@njit(cache=True)
def _eval(work, i, lam, side):
    """Machine and brake force of axle ``i`` on its weighted path at (lam, side)."""
    m = int(work[i, _NPTS])
    l0 = work[i, _P0]
    if (lam < l0) | ((lam == l0) & (side < 0)):
        return _pt(work, i, 0)
    ln = work[i, _P0 + m - 1]
    if (lam > ln) | ((lam == ln) & (side > 0)):
        return _pt(work, i, m - 1)
    if side < 0:
        j = 0
        while work[i, _P0 + j] < lam:
            j += 1
        if work[i, _P0 + j] == lam:
            return _pt(work, i, j)
        ja, jb = j - 1, j
    else:
        j = m - 1
        while work[i, _P0 + j] > lam:
            j -= 1
        if work[i, _P0 + j] == lam:
            return _pt(work, i, j)
        ja, jb = j, j + 1
    la = work[i, _P0 + ja]
    lb = work[i, _P0 + jb]
    t = (lam - la) / (lb - la)
    xa, ya = _pt(work, i, ja)
    xb, yb = _pt(work, i, jb)
    return xa + t * (xb - xa), ya + t * (yb - ya)


@njit(cache=True)
def _total(work, n, lam, side):
    s = 0.0
    for i in range(n):
        x, y = _eval(work, i, lam, side)
        s += x + y
    return s


@njit(cache=True)
def solve_paths(work, n, request_n, x_out, y_out):
    """Solve on the mapped per-axle paths built by :func:`_build_path`.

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


@njit(cache=True, inline="always")
def utilisation_weight(prob, i, weight):
    """q_i [W/N^2]: the safety term's coefficient of s_i^2 on axle ``i`` (module docstring).

    Per-wheel grip data (``sim.margin_per_wheel``; D_left + D_right > 0): the mean of the two
    wheel ends' u_w^2 with s_i split equally, q_i = w P_ref (1/D_l^2 + 1/D_r^2) / 8; else the
    axle's, q_i = w P_ref / G_i^2.
    """
    dl = prob.wheel_grip_n[WG_PEAK_L, i]
    dr = prob.wheel_grip_n[WG_PEAK_R, i]
    if dl + dr > 0.0:
        # a wheel without grip (D_w = 0) cannot be weighted; it adds nothing, like G_i = 0
        inv = (1.0 / (dl * dl) if dl > 0.0 else 0.0) + (1.0 / (dr * dr) if dr > 0.0 else 0.0)
        return weight * REFERENCE_POWER_W * 0.125 * inv
    h = prob.friction_limit_n[i]
    fy = prob.axle_fy_n[i]
    g2 = h * h + fy * fy
    return weight * REFERENCE_POWER_W / g2 if g2 > 0.0 else 0.0


@njit(cache=True)
def solve_weighted(prob, request_n, weight, work, x_out, y_out, capped=False):
    """Exact optimum of the weighted problem (all actuators); returns the delivered sum [N].

    ``capped``: each axle's row is min(h_i, ``work[i, COL_CAP]``) while the utilisation term
    keeps the tyre's h_i (the cap rows of :func:`plm_weighted`).
    """
    n = prob.em_force_min_n.shape[0]
    everything = (1 << n) - 1
    for i in range(n):
        work[i, COL_SAVED_H] = prob.friction_limit_n[i]
        if capped:
            prob.friction_limit_n[i] = min(prob.friction_limit_n[i], work[i, COL_CAP])
    prepare(prob, everything, everything, work)
    for i in range(n):
        prob.friction_limit_n[i] = work[i, COL_SAVED_H]  # the tyre's row for the safety term
        # + the tyres' creep loss (creep.py)
        _build_path(work, i, utilisation_weight(prob, i, weight) + prob.creep_w_per_n2[i])
    return solve_paths(work, n, request_n, x_out, y_out)


@njit(cache=True, inline="always")
def _needs_caps(prob, request_n, weight):
    """True in braking with w > 0 when an axle without a machine has a brake."""
    need = False
    for i in range(prob.em_force_min_n.shape[0]):
        need |= (has_machine(prob, i) ^ True) & (prob.brake_force_min_n[i] < 0.0)
    return need & (request_n < 0.0) & (weight > 0.0)


@njit(cache=True)
def plm_weighted(prob, request_n, time_s, params, state, out):
    """PLM plus ``w * REFERENCE_POWER_W * sum_i u_i^2`` (``w = params[PARAM_WEIGHT]``), all machines on.

    In braking an axle without a machine carries at most the force ``plm`` gives it (cap row).
    The reported losses and objective are the physical ones (the safety term is not a loss).
    """
    n = prob.em_force_min_n.shape[0]
    everything = (1 << n) - 1
    weight = params[PARAM_WEIGHT]
    capped = _needs_caps(prob, request_n, weight)
    if capped:
        solve_weighted(prob, request_n, 0.0, out.work, out.work_x, out.work_y)  # plm
        for i in range(n):
            out.work[i, COL_CAP] = (
                _INF if has_machine(prob, i) else abs(out.work_x[i] + out.work_y[i])
            )
    solve_weighted(prob, request_n, weight, out.work, out.work_x, out.work_y, capped)
    return finish(prob, request_n, everything, out.work_x, out.work_y, out)
