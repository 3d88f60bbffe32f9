"""Branch-free polynomial atan, sin and cos for the fast Magic Formula (``sim.tyre_mf = "fast"``).

Why: inside the Magic Formula's dependent chains (atan -> arithmetic -> atan -> sin/cos) glibc's
calls and a polynomial with a branch on ``|x| > 1`` cost the same (docs/model.md §4.13); these
have no branch (the range reduction is a ``min``/``max`` pair and one division, the result a
select), and their polynomials are evaluated in Estrin's scheme (short dependency chains), so
the out-of-order core overlaps the four chains of a tyre and the tyres of a step.

Coefficients: near-minimax fits (Lawson's iteratively reweighted least squares on Chebyshev
nodes, ``benchmarks/bench_mf_fast.py --fit`` reproduces them) with the values at the ends pinned:

* ``atan_fast``: ``atan(r) = r P(r^2)`` on ``r = min(|x|, 1) / max(|x|, 1)`` in [0, 1], ``P`` of
  degree 10 with ``P(1) = pi/4`` (so the two branches meet at ``|x| = 1``); max abs error
  1.5e-10 rad over the real line; odd; ``atan'(0) = 1 - 3.5e-9``.
* ``exp_fast``: ``exp(a) = E(a/16)^16`` with ``E`` the degree-9 Taylor polynomial; max relative
  error 5.3e-12 for |a| <= 4 (the Magic Formula's ``pKx3 dfz``; checked when chosen), no call.
* ``sin_fast`` / ``cos_fast``: ``sin y = y S(y^2)``, ``cos y = C(y^2)``, degree 7 in ``y^2``,
  ``S(0) = C(0) = 1`` exactly; **valid for |y| <= pi only** (no range reduction), max abs error
  1.3e-11 (sin) and 1.3e-10 (cos) there. The Magic Formula calls them with ``y = C atan(.)``,
  so every shape factor C must be in [0, 2] (checked when the fast path is chosen).
"""

from __future__ import annotations

import math

from numba import njit

_HALF_PI = 0.5 * math.pi

# atan(r) = r P(r^2), r in [0, 1]: P(s) = sum A_k s^k
A0 = 0.9999999965447719
A1 = -0.33333301040691554
A2 = 0.19999104722302502
A3 = -0.14274159918591212
A4 = 0.11027039932175209
A5 = -0.08708167061755323
A6 = 0.06528841794692865
A7 = -0.0419146702168343
A8 = 0.020321371253953172
A9 = -0.0063258094495351165
A10 = 0.0009236909837678064

# sin(y) = y S(y^2), cos(y) = C(y^2), |y| <= pi
S1 = -0.1666666665396325
S2 = 0.008333333070772846
S3 = -0.00019841250047589887
S4 = 2.755658071505332e-06
S5 = -2.503694720781446e-08
S6 = 1.5884126988268047e-10
S7 = -6.575452567013727e-13
K1 = -0.4999999989854546
K2 = 0.04166666403193689
K3 = -0.001388886573209101
K4 = 2.4800621162448148e-05
K5 = -2.7535709189756395e-07
K6 = 2.0609775097630007e-09
K7 = -9.739334358049022e-12


@njit(cache=True, error_model="numpy", inline="always")
def atan_fast(x):
    """atan(x) [rad] for any finite x, branch-free; max abs error 1.5e-10 rad."""
    ax = abs(x)
    big = ax > 1.0
    # r = min/max: one division and no branch (the compiler emits min/max and a select)
    r = min(ax, 1.0) / max(ax, 1.0)
    s = r * r
    s2 = s * s
    s4 = s2 * s2
    s8 = s4 * s4
    # Estrin's scheme: the pairs are independent, the chain is s -> s2 -> s4 -> s8 -> P
    p01 = A0 + A1 * s
    p23 = A2 + A3 * s
    p45 = A4 + A5 * s
    p67 = A6 + A7 * s
    p89 = A8 + A9 * s
    p03 = p01 + p23 * s2
    p47 = p45 + p67 * s2
    p810 = p89 + A10 * s2
    p = (p03 + p47 * s4) + p810 * s8
    a = r * p
    a = _HALF_PI - a if big else a
    return math.copysign(a, x)


@njit(cache=True, error_model="numpy", inline="always")
def sin_fast(y):
    """sin(y) for |y| <= pi (no range reduction); max abs error 1.3e-11."""
    u = y * y
    u2 = u * u
    u4 = u2 * u2
    p = ((1.0 + S1 * u) + (S2 + S3 * u) * u2) + ((S4 + S5 * u) + (S6 + S7 * u) * u2) * u4
    return y * p


@njit(cache=True, error_model="numpy", inline="always")
def cos_fast(y):
    """cos(y) for |y| <= pi (no range reduction); max abs error 1.3e-10."""
    u = y * y
    u2 = u * u
    u4 = u2 * u2
    return ((1.0 + K1 * u) + (K2 + K3 * u) * u2) + ((K4 + K5 * u) + (K6 + K7 * u) * u2) * u4


@njit(cache=True, error_model="numpy", inline="always")
def exp_fast(a):
    """exp(a) for |a| <= 4 (relative error 5.3e-12 there; grows outside), no call, no branch."""
    x = a * 0.0625
    x2 = x * x
    x4 = x2 * x2
    x8 = x4 * x4
    p = (
        ((1.0 + x) + (0.5 + x * (1.0 / 6.0)) * x2)
        + ((1.0 / 24.0 + x * (1.0 / 120.0)) + (1.0 / 720.0 + x * (1.0 / 5040.0)) * x2) * x4
        + (1.0 / 40320.0 + x * (1.0 / 362880.0)) * x8
    )
    p = p * p  # four squarings: E(a/16)^16
    p = p * p
    p = p * p
    return p * p
