"""Safety-aware strategies with a tyre-utilisation limit: ``plm-margin`` and ``ilplm-margin``.

An axle's tyre utilisation is measured against the problem's own friction row ``h_i``:

    u_i = sqrt(s_i^2 + Fy_i^2) / G_i,   G_i = sqrt(h_i^2 + Fy_i^2),   s_i = x_i + y_i

With the study's per-axle rows ``h_i = sqrt((mu Fz_i)^2 - Fy_i^2)`` (eq 4.7) this is
``sqrt(Fx^2 + Fy^2) / (mu Fz)``; ``u_i = 1`` is exactly the row ``|s_i| = h_i``. The limit
``u_i <= u`` is the tightened row

    |s_i| <= h_i(u) = sqrt(max(u^2 G_i^2 - Fy_i^2, 0))                     (margin row)

so the problem keeps its structure and the exact solvers of :mod:`.qp` apply unchanged.

When no allocation delivers the request within ``u_max``, the strategies take the smallest
level that does, ``u* = min max_i u_i`` (min-max), and the least-loss allocation at that level.
The deliverable range at level ``u`` is ``[-D(u), T(u)]`` with ``T(u) = sum_i min(cap+_i, h_i(u))``
(``cap+_i = min(em_max_i, h_i)``) and ``D(u)`` likewise for braking; both are continuous,
non-decreasing and concave on ``u >= u_0 = max_i Fy_i / G_i``, so ``u*`` is the root of
``T(u) = F`` (or ``D(u) = -F``), found by safeguarded Newton to rounding.

The margin relieves the driven axles by shifting force among them, never onto an axle without a
machine: in braking, such an axle (on the built-in trucks the steered front axle of the 6x4 and
8x4) keeps at most the force ``plm`` gives it, ``|s_k| <= |s_k^plm|`` (cap row; its own margin row
still applies). Moving braking onto an unpowered axle turns regeneration into brake heat and
spends the steer axle's lateral reserve, which decides the study's index on the 6x4 (eq 5.26,
min(I_1, I_2 + I_3)); docs/allocation.md, "Safety-aware strategies". With the cap every axle's
force is bounded by a constant or by ``h_i(u)``, so ``T(u)`` keeps its properties.

**Per wheel.** When the problem carries per-wheel grip data (``wheel_peak_*``, ``wheel_fy_*``,
filled by the kernel with ``sim.allocation_friction = "wheel"``), the level ``u`` limits every
wheel end's utilisation ``sqrt(Fx_w^2 + Fy_w^2) / D_w`` instead: with the wheel rows
``h_w(u) = sqrt(max((u D_w)^2 - Fy_w^2, 0))`` combined as :func:`~.build.apply_wheel_rows`
combines them, the axle row is ``h_l(u) + h_r(u)`` and the machine's share (open differential,
equal halves) ``|x_i| <= 2 min(h_l(u), h_r(u))``. Then the brake split of
:func:`~.build.split_axle_brake` at the rows of level ``u`` keeps every wheel at ``u_w <= u``;
the strategies leave ``u`` in work column :data:`COL_LEVEL` for the kernel's split. ``T(u)`` is
a sum of minima of constants and concave non-decreasing ``h_w(u)`` on ``u >= u_0 = max_w
Fy_w / D_w``, so the min-max level is found as before.
"""

from __future__ import annotations

import math

from numba import njit

from .creep import solve_loss
from .evaluate import has_machine
from .ilplm import ilplm_exact
from .plm import plm
from .problem import PARAM_U_MAX, WG_FY_L, WG_FY_R, WG_PEAK_L, WG_PEAK_R
from .weighted import COL_CAP, COL_SAVED_H

# COL_SAVED_H (each axle's original friction row while the margin rows are in place) and
# COL_CAP (each axle's cap row |s_i| <= cap_i, inf: none; the module docstring) are shared with
# weighted.py, which defines them
#: work column (every axle) where the margin strategies leave the level u they allocated at, so
#: the kernel splits the brakes at the wheel rows of that level (0: not set, i.e. u = 1)
COL_LEVEL = 51
#: work columns holding each axle's original machine bounds while the per-wheel box is in place
COL_SAVED_EM_MIN = 52
COL_SAVED_EM_MAX = 53


@njit(cache=True, inline="always")
def wheel_row_n(peak_n, fy_n, u):
    """h_w(u) = sqrt(max((u D_w)^2 - Fy_w^2, 0)) [N]: a wheel end's longitudinal room at level u.

    At ``u = 1`` bit for bit the kernel's ``sqrt(max(D^2 - Fy^2, 0))``.
    """
    d = u * peak_n
    return math.sqrt(max(d * d - fy_n * fy_n, 0.0))


@njit(cache=True, inline="always")
def has_wheels(prob, i):
    """True if axle ``i`` carries per-wheel grip data (D_left + D_right > 0)."""
    return prob.wheel_grip_n[WG_PEAK_L, i] + prob.wheel_grip_n[WG_PEAK_R, i] > 0.0


@njit(cache=True, inline="always")
def _wheel_rows(prob, i, u):
    """h_l(u), h_r(u) [N] and their derivatives in u [N] (0 where h_w(u) = 0)."""
    dl = prob.wheel_grip_n[WG_PEAK_L, i]
    dr = prob.wheel_grip_n[WG_PEAK_R, i]
    hl = wheel_row_n(dl, prob.wheel_grip_n[WG_FY_L, i], u)
    hr = wheel_row_n(dr, prob.wheel_grip_n[WG_FY_R, i], u)
    sl = u * dl * dl / hl if hl > 0.0 else 0.0
    sr = u * dr * dr / hr if hr > 0.0 else 0.0
    return hl, hr, sl, sr


@njit(cache=True, inline="always")
def machine_box_n(prob, i, u):
    """Bound of |x_i| at level u [N]: 2 min(h_l(u), h_r(u)) with per-wheel data, else inf."""
    if not has_wheels(prob, i):
        return math.inf
    hl, hr, _, _ = _wheel_rows(prob, i, u)
    return 2.0 * min(hl, hr)


@njit(cache=True, inline="always")
def _grip2(prob, i):
    """G_i^2 = h_i^2 + Fy_i^2 [N^2]: the friction circle the axle's row is cut from."""
    h = prob.friction_limit_n[i]
    fy = prob.axle_fy_n[i]
    return h * h + fy * fy


@njit(cache=True, inline="always")
def margin_row_n(prob, i, u):
    """h_i(u) = sqrt(max(u^2 G_i^2 - Fy_i^2, 0)) [N], never above the axle's own row h_i.

    With per-wheel data the axle row of level u, h_l(u) + h_r(u) (never above h_i either).
    """
    if has_wheels(prob, i):
        hl, hr, _, _ = _wheel_rows(prob, i, u)
        return min(hl + hr, prob.friction_limit_n[i])
    fy = prob.axle_fy_n[i]
    r = u * u * _grip2(prob, i) - fy * fy
    return min(math.sqrt(max(r, 0.0)), prob.friction_limit_n[i])


@njit(cache=True)
def utilisation(prob, i, s):
    """Tyre utilisation of axle ``i`` with longitudinal force ``s`` [-]; 0 for an unloaded axle."""
    g2 = _grip2(prob, i)
    if g2 <= 0.0:
        return 0.0
    fy = prob.axle_fy_n[i]
    return math.sqrt((s * s + fy * fy) / g2)


@njit(cache=True, inline="always")
def _capacity(prob, i, sign, work):
    """Largest |s_i| in the request's direction with every actuator on (u = 1 row and cap row)."""
    h = min(prob.friction_limit_n[i], work[i, COL_CAP])
    if sign > 0:
        return max(min(prob.em_force_max_n[i], h), 0.0)
    return max(min(-(prob.em_force_min_n[i] + prob.brake_force_min_n[i]), h), 0.0)


@njit(cache=True, inline="always")
def _wheel_reach(prob, i, u, sign, cap):
    """Largest |s_i| of an axle with per-wheel data at level u [N], and its derivative in u.

    Traction: min(cap, 2 min(h_l, h_r)) (the brakes cannot add traction; the box is below the
    row). Braking: min(cap, min(-x_min, 2 min(h_l, h_r)) - y_min, h_l + h_r). ``cap`` is the
    u = 1 capacity of :func:`_capacity`, a constant in u.
    """
    hl, hr, sl, sr = _wheel_rows(prob, i, u)
    box = 2.0 * hl
    dbox = 2.0 * sl
    if hr < hl:
        box = 2.0 * hr
        dbox = 2.0 * sr
    best = cap
    slope = 0.0
    if sign > 0:
        if box < best:
            best = box
            slope = dbox
        return best, slope
    # braking: the machine's part within its box, the brake's on top, the total within the row
    x_room = -prob.em_force_min_n[i]
    x_slope = 0.0
    if box < x_room:
        x_room = box
        x_slope = dbox
    part = x_room - prob.brake_force_min_n[i]
    if part < best:
        best = part
        slope = x_slope
    row = hl + hr
    if row < best:
        best = row
        slope = sl + sr
    return best, slope


@njit(cache=True, inline="always")
def _reach(prob, u, sign, work):
    """T(u) (sign > 0) or D(u) (sign < 0) [N] and its derivative in u [N]."""
    total = 0.0
    slope = 0.0
    for i in range(prob.em_force_min_n.shape[0]):
        cap = _capacity(prob, i, sign, work)
        if has_wheels(prob, i):
            t, d = _wheel_reach(prob, i, u, sign, cap)
            total += t
            slope += d
            continue
        g2 = _grip2(prob, i)
        fy = prob.axle_fy_n[i]
        r = u * u * g2 - fy * fy
        hu = math.sqrt(max(r, 0.0))
        if hu >= cap:
            total += cap
        else:
            total += hu
            if hu > 0.0:
                slope += u * g2 / hu
    return total, slope


@njit(cache=True, inline="always")
def lateral_floor(prob):
    """u_0 = max_i Fy_i / G_i (per wheel: max_w Fy_w / D_w): no allocation has a lower largest
    utilisation [-]."""
    u0 = 0.0
    for i in range(prob.em_force_min_n.shape[0]):
        if has_wheels(prob, i):
            # per wheel: u_w >= Fy_w / D_w (an unloaded wheel end, D_w = 0, counts as 0)
            dl = prob.wheel_grip_n[WG_PEAK_L, i]
            dr = prob.wheel_grip_n[WG_PEAK_R, i]
            if dl > 0.0:
                u0 = max(u0, prob.wheel_grip_n[WG_FY_L, i] / dl)
            if dr > 0.0:
                u0 = max(u0, prob.wheel_grip_n[WG_FY_R, i] / dr)
            continue
        g2 = _grip2(prob, i)
        if g2 > 0.0:
            fy = prob.axle_fy_n[i]
            u0 = max(u0, math.sqrt(fy * fy / g2))
    return u0


@njit(cache=True, inline="always")
def minmax_level(prob, request_n, work):
    """u* = the smallest largest-utilisation of any allocation that delivers ``request_n`` [-].

    Returns a value > 1 (``inf``) when the request is not deliverable at all.
    """
    u0 = lateral_floor(prob)
    target = abs(request_n)
    sign = 1 if request_n >= 0.0 else -1
    t0, _ = _reach(prob, u0, sign, work)
    if t0 >= target:
        return u0
    t1, _ = _reach(prob, 1.0, sign, work)
    if t1 < target:
        return math.inf
    lo = u0
    hi = 1.0
    u = 1.0
    tol = 1e-13 * max(target, 1.0)  # far inside the delivery tolerance REL_TOL
    for _ in range(100):
        t, d = _reach(prob, u, sign, work)
        if t >= target:
            hi = u
        else:
            lo = u
        if abs(t - target) <= tol:
            return u
        if hi - lo <= 4e-16 * hi:
            break
        nxt = u - (t - target) / d if d > 0.0 else 0.5 * (lo + hi)
        if not ((nxt > lo) & (nxt < hi)):
            nxt = 0.5 * (lo + hi)
        u = nxt
    return hi


@njit(cache=True, inline="always")
def target_level(prob, request_n, u_max, work):
    """The level the margin strategies allocate at: ``u_max`` if it is reachable, else ``u*``."""
    u_max = min(max(u_max, 0.0), 1.0)
    if u_max >= 1.0:
        return 1.0
    if lateral_floor(prob) <= u_max:
        t, _ = _reach(prob, u_max, 1 if request_n >= 0.0 else -1, work)
        if t >= abs(request_n):
            return u_max
    return min(minmax_level(prob, request_n, work), 1.0)


@njit(cache=True, inline="always")
def tighten_rows(prob, u, work):
    """Replace every axle's row by min(h_i(u), cap_i) in place (the originals go to ``work``);
    with per-wheel data also the machine bounds by the box ``|x_i| <= 2 min(h_l(u), h_r(u))``.
    Leaves ``u`` in :data:`COL_LEVEL` (the kernel's brake split)."""
    for i in range(prob.em_force_min_n.shape[0]):
        work[i, COL_LEVEL] = u
        h = prob.friction_limit_n[i]
        work[i, COL_SAVED_H] = h
        work[i, COL_SAVED_EM_MIN] = prob.em_force_min_n[i]
        work[i, COL_SAVED_EM_MAX] = prob.em_force_max_n[i]
        if u < 1.0:
            h = margin_row_n(prob, i, u)
            if has_wheels(prob, i):
                box = machine_box_n(prob, i, u)
                prob.em_force_max_n[i] = min(prob.em_force_max_n[i], box)
                prob.em_force_min_n[i] = max(prob.em_force_min_n[i], -box)
        prob.friction_limit_n[i] = min(h, work[i, COL_CAP])


@njit(cache=True, inline="always")
def restore_rows(prob, work):
    """Undo :func:`tighten_rows` (the level stays in :data:`COL_LEVEL`)."""
    for i in range(prob.em_force_min_n.shape[0]):
        prob.friction_limit_n[i] = work[i, COL_SAVED_H]
        prob.em_force_min_n[i] = work[i, COL_SAVED_EM_MIN]
        prob.em_force_max_n[i] = work[i, COL_SAVED_EM_MAX]


@njit(cache=True, inline="always")
def _set_level(work, u):
    """Leave the level ``u`` in :data:`COL_LEVEL` (every axle)."""
    for i in range(work.shape[0]):
        work[i, COL_LEVEL] = u


@njit(cache=True, inline="always")
def _init_caps(prob, request_n, u_max, work):
    """Clear the cap rows (inf); True in braking with u_max < 1 when an axle without a machine
    has a brake (then the caps of the module docstring apply)."""
    need = False
    for i in range(prob.em_force_min_n.shape[0]):
        work[i, COL_CAP] = math.inf
        unpowered = has_machine(prob, i) ^ True
        need |= unpowered & (prob.brake_force_min_n[i] < 0.0)
    return need & (request_n < 0.0) & (u_max < 1.0)


@njit(cache=True, inline="always")
def _set_caps(prob, x, y, work):
    """Cap rows from an allocation: an axle without a machine keeps at most its |x + y|."""
    for i in range(prob.em_force_min_n.shape[0]):
        if not has_machine(prob, i):
            work[i, COL_CAP] = abs(x[i] + y[i])


@njit(cache=True, inline="always")
def _within(prob, x, y, u_max):
    """True if the allocation's every axle (per-wheel data: every wheel, with the machine's
    equal halves and the brake split at level ``u_max``) is at utilisation <= ``u_max``."""
    for i in range(prob.em_force_min_n.shape[0]):
        s = x[i] + y[i]
        if abs(s) > margin_row_n(prob, i, u_max) * (1.0 + 1e-12):
            return False
        if abs(x[i]) > machine_box_n(prob, i, u_max) * (1.0 + 1e-12):
            return False
    return True


@njit(cache=True)
def plm_margin(prob, request_n, time_s, params, state, out):
    """Least power loss with every axle's tyre utilisation <= ``params[PARAM_U_MAX]``.

    In braking an axle without a machine carries at most the force ``plm`` gives it (cap row).

    If no allocation meets the limit, the least-loss allocation among those with the smallest
    largest utilisation (min-max). The solve is :func:`~.plm.plm` on the margin rows; the
    result's row flags (``friction limit +h/-h``) then mean the margin row is active.
    """
    u_max = params[PARAM_U_MAX]
    if _init_caps(prob, request_n, u_max, out.work):
        # plm first: if it meets the margin it is the optimum; else its unpowered axles' forces
        # are their cap rows
        status = plm(prob, request_n, time_s, params, state, out)
        if _within(prob, out.em_force_n, out.brake_force_n, u_max):
            _set_level(out.work, u_max)
            return status
        _set_caps(prob, out.em_force_n, out.brake_force_n, out.work)
    u = target_level(prob, request_n, u_max, out.work)
    tighten_rows(prob, u, out.work)
    status = plm(prob, request_n, time_s, params, state, out)
    restore_rows(prob, out.work)
    return status


@njit(cache=True)
def ilplm_margin(prob, request_n, time_s, params, state, out):
    """``ilplm-exact`` (machine on/off sets, same hysteresis) inside the margin of ``plm-margin``.

    The level is set with every machine on (``u_max``, or the min-max ``u*`` when ``u_max`` is
    out of reach); an on/off set that cannot deliver the request within that level's rows does
    not deliver it, so a machine is switched off only while the margin still holds and
    hysteresis never holds a set that breaks it.
    """
    u_max = params[PARAM_U_MAX]
    if _init_caps(prob, request_n, u_max, out.work):
        everything = (1 << prob.em_force_min_n.shape[0]) - 1
        solve_loss(prob, request_n, everything, everything, out.work, out.work_x, out.work_y)
        _set_caps(prob, out.work_x, out.work_y, out.work)
    u = target_level(prob, request_n, u_max, out.work)
    tighten_rows(prob, u, out.work)
    status = ilplm_exact(prob, request_n, time_s, params, state, out)
    restore_rows(prob, out.work)
    return status
