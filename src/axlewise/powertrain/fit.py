"""Least-squares quadratic fits ``y = a x^2 + b x + c`` with their coefficient of determination.

Used for the per-speed loss fits of study eq 4.5-4.6 (in motor torque) and for the same
loss expressed in the axle's wheel force (the allocator's coefficients).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _solve3(m, r):
    """Solve a 3x3 linear system by Cramer's rule (well conditioned after scaling)."""
    det = (
        m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
        - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
        + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
    )
    out = np.zeros(3)
    for k in range(3):
        mk = m.copy()
        for i in range(3):
            mk[i, k] = r[i]
        out[k] = (
            mk[0, 0] * (mk[1, 1] * mk[2, 2] - mk[1, 2] * mk[2, 1])
            - mk[0, 1] * (mk[1, 0] * mk[2, 2] - mk[1, 2] * mk[2, 0])
            + mk[0, 2] * (mk[1, 0] * mk[2, 1] - mk[1, 1] * mk[2, 0])
        ) / det
    return out


@njit(cache=True)
def quadratic_fit(x, y, anchored, c_fixed):
    """Least-squares fit of ``y ~ a x^2 + b x + c``.

    Parameters
    ----------
    x, y : ndarray
        Samples (same length, at least 3 distinct ``x``); ``x`` is scaled internally.
    anchored : bool
        If True, ``c`` is fixed to ``c_fixed`` and only ``a``, ``b`` are fitted (used so that
        ``c`` is exactly the zero-force loss the idle-loss logic compares against).
    c_fixed : float
        The fixed intercept when ``anchored``.

    Returns
    -------
    a, b, c, r2 : float
        Coefficients and ``R^2 = 1 - SS_res / SS_tot``; ``R^2 = 1`` when ``y`` is constant
        and fitted exactly. NaN coefficients if a sample is NaN.
    """
    n = x.size
    s = 0.0
    for k in range(n):
        s = max(s, abs(x[k]))
    if s == 0.0:
        s = 1.0
    sx = np.zeros(5)  # sums of (x/s)^p, p = 0..4
    sy = np.zeros(3)  # sums of y (x/s)^p, p = 0..2
    for k in range(n):
        u = x[k] / s
        yk = y[k] - (c_fixed if anchored else 0.0)
        p = 1.0
        for q in range(5):
            sx[q] += p
            if q < 3:
                sy[q] += yk * p
            p *= u
    if anchored:
        # normal equations in (a, b): [S4 S3; S3 S2] [a; b] = [Sy2; Sy1]
        det = sx[4] * sx[2] - sx[3] * sx[3]
        a_s = (sy[2] * sx[2] - sy[1] * sx[3]) / det
        b_s = (sx[4] * sy[1] - sx[3] * sy[2]) / det
        c = c_fixed
    else:
        m = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                m[i, j] = sx[4 - i - j]
        r = np.array([sy[2], sy[1], sy[0]])
        sol = _solve3(m, r)
        a_s = sol[0]
        b_s = sol[1]
        c = sol[2]
    a = a_s / (s * s)
    b = b_s / s
    mean = 0.0
    for k in range(n):
        mean += y[k]
    mean /= n
    ss_tot = 0.0
    ss_res = 0.0
    for k in range(n):
        e = y[k] - (a * x[k] * x[k] + b * x[k] + c)
        ss_res += e * e
        d = y[k] - mean
        ss_tot += d * d
    scale = 0.0
    for k in range(n):
        scale += y[k] * y[k]
    if ss_tot <= 1e-24 * max(scale, 1e-300):
        r2 = 1.0 if ss_res <= 1e-20 * max(scale, 1e-300) else 0.0
    else:
        r2 = 1.0 - ss_res / ss_tot
    return a, b, c, r2
