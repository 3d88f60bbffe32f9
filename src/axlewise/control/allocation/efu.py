"""``efu``: equal friction utilisation, study §4.3 (eq 4.24-4.33, Fig 4.3), any topology."""

from __future__ import annotations

from numba import njit

from .evaluate import finish


@njit(cache=True)
def water_fill(target_n, weight, cap_n, member_mask, z_out):
    """Split ``target_n`` >= 0 over the members in proportion to ``weight``, capped by ``cap_n``.

    Members whose proportional share would exceed their cap are fixed at the cap and the rest
    is split again over the others (the study's "overflow to the other axle", eq 4.28/4.29 and
    4.32/4.33 generalised to any number of axles). Non-members get 0.

    Returns
    -------
    float
        The assigned total [N] (``target_n`` unless every member saturates).
    """
    n = z_out.shape[0]
    fixed = 0
    for i in range(n):
        z_out[i] = 0.0
    for _ in range(n + 1):
        w_sum = 0.0
        count = 0
        rem = target_n
        for i in range(n):
            if (member_mask >> i) & 1:
                if (fixed >> i) & 1:
                    rem -= cap_n[i]
                else:
                    w_sum += weight[i]
                    count += 1
        if (count == 0) | (rem <= 0.0):
            break
        newly = False
        for i in range(n):
            if ((member_mask >> i) & 1) & (1 - ((fixed >> i) & 1)):
                share = rem * weight[i] / w_sum if w_sum > 0.0 else rem / count
                if share >= cap_n[i]:
                    fixed |= 1 << i
                    newly = True
        if not newly:
            for i in range(n):
                if ((member_mask >> i) & 1) & (1 - ((fixed >> i) & 1)):
                    z_out[i] = rem * weight[i] / w_sum if w_sum > 0.0 else rem / count
            break
    total = 0.0
    for i in range(n):
        if (fixed >> i) & 1:
            z_out[i] = cap_n[i]
        total += z_out[i]
    return total


@njit(cache=True)
def efu(prob, request_n, time_s, params, state, out):
    """Equal-friction-utilisation allocation (Fig 4.3) with overflow between axles.

    Traction: the request is split over the axles whose machine can drive, in proportion to
    their vertical loads (eq 4.24/4.28); a machine limited by its capability or its friction
    limit h_i passes the overflow to the other driven axles. Braking: the machines regenerate
    first, split the same way with overflow; the remainder goes to the friction brakes in axle
    order front to rear (§4.3.2 "1st-2nd-3rd axle"), each up to its brake capability and the
    friction its axle has left. Every machine stays on.

    Returns
    -------
    int
        Status code; the result is written into ``out``.
    """
    n = prob.em_force_min_n.shape[0]
    x = out.work_x
    y = out.work_y
    cap = out.work[:, 0]
    weight = out.work[:, 1]
    z = out.work[:, 2]
    members = 0
    for i in range(n):
        y[i] = 0.0
        x[i] = 0.0
        weight[i] = max(prob.axle_fz_n[i], 0.0)
        h = prob.friction_limit_n[i]
        if request_n > 0.0:
            cap[i] = min(prob.em_force_max_n[i], h)
        else:
            cap[i] = min(-prob.em_force_min_n[i], h)
        if cap[i] > 0.0:
            members |= 1 << i
        else:
            cap[i] = 0.0
    if request_n > 0.0:
        water_fill(request_n, weight, cap, members, z)
        for i in range(n):
            x[i] = z[i]
    elif request_n < 0.0:
        water_fill(-request_n, weight, cap, members, z)
        rem = request_n
        for i in range(n):
            x[i] = 0.0 - z[i]  # (not -z: avoids -0.0)
            rem -= x[i]
        for i in range(n):  # brakes take the remainder, front to rear
            if rem >= 0.0:
                break
            y_min = max(prob.brake_force_min_n[i], -prob.friction_limit_n[i] - x[i])
            yi = max(rem, min(y_min, 0.0))
            y[i] = yi
            rem -= yi
    everything = (1 << n) - 1
    return finish(prob, request_n, everything, x, y, out)
