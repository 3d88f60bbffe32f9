"""Magic Formula tyre (PAC2002 / MF 5.2 subset, no camber, no turn slip) in compiled code.

Reference: H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, §4.3.2 (the MF 5.2 / PAC2002
equations 4.E1-4.E78: pure slip, then combined slip in the cosine-weighting form); the PAC2002
property-file naming is used. Camber is zero (straight road, no camber model), so every camber term drops out.

Conventions of :func:`mf_forces`
    ``kappa`` = (r_e omega - v_x) / v_x (positive in traction); ``alpha`` in ISO 8855 sense
    (positive alpha gives positive, i.e. leftward, Fy on a normal tyre: alpha = -atan(v_y/|v_x|)).
    Property files written in the ADAMS/TYDEX W-axis convention have ``pky1 < 0`` and use
    alpha_W = -alpha; the packing below stores ``sign(pky1)`` and the kernel evaluates the
    formula at ``sign(pky1) * alpha`` so both conventions give a force opposing side slip.

Road friction scales the peak-friction factors ``lmux``/``lmuy`` (and with them the vertical
shifts) by ``mu / mf_reference_mu``; slip stiffnesses do not change with mu.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..specs.tyre import TyreSpec

# column indices of one packed coefficient row (one tyre, scaling factors folded in)
(
    C_FZ0,
    C_CX,
    C_PDX1,
    C_PDX2,
    C_PEX1,
    C_PEX2,
    C_PEX3,
    C_PEX4,
    C_LEX,
    C_PKX1,
    C_PKX2,
    C_PKX3,
    C_LKX,
    C_SHX1,
    C_SHX2,
    C_SVX1,
    C_SVX2,
    C_LMUX,
    C_RBX1,
    C_RBX2,
    C_RCX1,
    C_REX1,
    C_REX2,
    C_RHX1,
    C_CY,
    C_PDY1,
    C_PDY2,
    C_LMUY,
    C_PEY1,
    C_PEY2,
    C_PEY3,
    C_LEY,
    C_PKY1,
    C_PKY2,
    C_LKY,
    C_SHY1,
    C_SHY2,
    C_SVY1,
    C_SVY2,
    C_RBY1,
    C_RBY2,
    C_RBY3,
    C_RCY1,
    C_REY1,
    C_REY2,
    C_RHY1,
    C_RHY2,
    C_RVY1,
    C_RVY2,
    C_RVY4,
    C_RVY5,
    C_RVY6,
    C_LVYKA,
    C_ALPHA_SIGN,
    C_SHIFTS,
    N_MF,
) = range(56)

_EPS = 1e-9


def pack_mf(tyre: TyreSpec) -> np.ndarray:
    """Pack a tyre's Magic Formula coefficients into one float64 row (scalings folded in).

    With ``tyre.mf_include_shifts`` False every horizontal/vertical shift (``phx*``, ``pvx*``,
    ``phy*``, ``pvy*``, ``rhx1``, ``rhy*``, ``rby3``, ``rvy*``) and the left/right curvature
    asymmetry ``pey3`` are set to zero: the tyre is then left/right symmetric (Fy odd in alpha)
    and ``Fx*kappa >= 0``, ``Fy*alpha >= 0`` hold exactly. (``pex4``, the drive/brake curvature
    difference, is kept.)
    """
    m = tyre.mf
    s = 1.0 if tyre.mf_include_shifts else 0.0
    row = np.zeros(N_MF)
    row[C_FZ0] = m.fnomin_n * m.lfzo
    row[C_CX] = m.pcx1 * m.lcx
    row[C_PDX1], row[C_PDX2] = m.pdx1, m.pdx2
    row[C_PEX1], row[C_PEX2], row[C_PEX3], row[C_PEX4] = m.pex1, m.pex2, m.pex3, m.pex4
    row[C_LEX] = m.lex
    row[C_PKX1], row[C_PKX2], row[C_PKX3] = m.pkx1, m.pkx2, m.pkx3
    row[C_LKX] = m.lkx
    row[C_SHX1], row[C_SHX2] = s * m.phx1 * m.lhx, s * m.phx2 * m.lhx
    row[C_SVX1], row[C_SVX2] = s * m.pvx1 * m.lvx, s * m.pvx2 * m.lvx
    row[C_LMUX] = m.lmux
    row[C_RBX1], row[C_RBX2] = m.rbx1 * m.lxal, m.rbx2
    row[C_RCX1], row[C_REX1], row[C_REX2] = m.rcx1, m.rex1, m.rex2
    row[C_RHX1] = s * m.rhx1
    row[C_CY] = m.pcy1 * m.lcy
    row[C_PDY1], row[C_PDY2] = m.pdy1, m.pdy2
    row[C_LMUY] = m.lmuy
    row[C_PEY1], row[C_PEY2], row[C_PEY3] = m.pey1, m.pey2, s * m.pey3  # pey3: left/right asymmetry
    row[C_LEY] = m.ley
    row[C_PKY1], row[C_PKY2] = m.pky1, m.pky2
    row[C_LKY] = m.lky
    row[C_SHY1], row[C_SHY2] = s * m.phy1 * m.lhy, s * m.phy2 * m.lhy
    row[C_SVY1], row[C_SVY2] = s * m.pvy1 * m.lvy, s * m.pvy2 * m.lvy
    row[C_RBY1], row[C_RBY2], row[C_RBY3] = m.rby1 * m.lyka, m.rby2, s * m.rby3
    row[C_RCY1], row[C_REY1], row[C_REY2] = m.rcy1, m.rey1, m.rey2
    row[C_RHY1], row[C_RHY2] = s * m.rhy1, s * m.rhy2
    row[C_RVY1], row[C_RVY2], row[C_RVY4] = s * m.rvy1, s * m.rvy2, m.rvy4
    row[C_RVY5], row[C_RVY6] = m.rvy5, m.rvy6
    row[C_LVYKA] = m.lvyka
    row[C_ALPHA_SIGN] = -1.0 if m.pky1 < 0 else 1.0
    row[C_SHIFTS] = s
    return row


@njit(cache=True, error_model="numpy", inline="always")
def _mf_curve(b, c, d, e, x):
    """D sin(C atan(Bx - E(Bx - atan(Bx)))): the Magic Formula curve (Pacejka 2012 §4.3)."""
    bx = b * x
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@njit(cache=True, error_model="numpy", inline="always")
def _weight(b, c, e, x):
    """cos(C atan(Bx - E(Bx - atan(Bx)))): the combined-slip weighting function G."""
    bx = b * x
    return math.cos(c * math.atan(bx - e * (bx - math.atan(bx))))


@njit(cache=True, error_model="numpy", inline="always")
def mf_forces(mf, row, fz_n, kappa, alpha_rad, mu_scale):
    """Combined-slip Magic Formula forces of one tyre.

    Parameters
    ----------
    mf : ndarray
        Packed coefficient rows (:func:`pack_mf`), one per axle, 2-D.
    row : int
        Row of ``mf`` to use.
    fz_n : float
        Vertical load of this tyre [N]; <= 0 gives zero force.
    kappa : float
        Longitudinal slip ratio [-] (positive in traction).
    alpha_rad : float
        Slip angle, ISO sense (positive gives positive Fy) [rad].
    mu_scale : float
        Road friction / reference friction of the coefficients [-].

    Returns
    -------
    fx_n, fy_n : float
        Longitudinal and lateral force in the wheel frame [N].
    dfx_dkappa_n : float
        Partial derivative of ``fx_n`` with respect to kappa at constant alpha, of the pure-slip
        curve times the combined-slip weight [N] (used by the semi-implicit wheel update).
    """
    if fz_n <= 0.0:
        return 0.0, 0.0, 0.0
    fz0 = mf[row, C_FZ0]
    dfz = (fz_n - fz0) / fz0  # normalised load change
    shifts = mf[row, C_SHIFTS] != 0.0
    a_mf = mf[row, C_ALPHA_SIGN] * alpha_rad  # alpha in the file's own sign convention

    # ---- longitudinal, pure slip
    shx = mf[row, C_SHX1] + mf[row, C_SHX2] * dfz
    kx = kappa + shx
    lmux = mf[row, C_LMUX] * mu_scale
    mux = (mf[row, C_PDX1] + mf[row, C_PDX2] * dfz) * lmux
    dx = mux * fz_n
    ex = (mf[row, C_PEX1] + mf[row, C_PEX2] * dfz + mf[row, C_PEX3] * dfz * dfz) * mf[row, C_LEX]
    ex *= 1.0 - mf[row, C_PEX4] * (1.0 if kx > 0.0 else (-1.0 if kx < 0.0 else 0.0))
    if ex > 1.0:
        ex = 1.0
    kxk = (
        fz_n
        * (mf[row, C_PKX1] + mf[row, C_PKX2] * dfz)
        * math.exp(mf[row, C_PKX3] * dfz)
        * mf[row, C_LKX]
    )
    if kxk < _EPS:
        kxk = _EPS
    cx = mf[row, C_CX]
    bx = kxk / (cx * dx + _EPS)
    svx = fz_n * (mf[row, C_SVX1] + mf[row, C_SVX2] * dfz) * lmux
    bxk = bx * kx
    at_bxk = math.atan(bxk)
    phix = bxk - ex * (bxk - at_bxk)
    at_phix = math.atan(phix)
    fx0 = dx * math.sin(cx * at_phix) + svx
    # d fx0 / d kappa (chain rule through phi)
    dphix = bx - ex * (bx - bx / (1.0 + bxk * bxk))
    dfx0 = dx * math.cos(cx * at_phix) * cx / (1.0 + phix * phix) * dphix

    # ---- lateral, pure slip (gamma = 0)
    q = fz_n / (mf[row, C_PKY2] * fz0)
    kya = (
        mf[row, C_PKY1] * fz0 * (2.0 * q / (1.0 + q * q)) * mf[row, C_LKY]
    )  # sin(2 atan q) = 2q/(1+q^2)
    shy = mf[row, C_SHY1] + mf[row, C_SHY2] * dfz
    ay = a_mf + shy
    lmuy = mf[row, C_LMUY] * mu_scale
    muy = (mf[row, C_PDY1] + mf[row, C_PDY2] * dfz) * lmuy
    dy = muy * fz_n
    cy = mf[row, C_CY]
    ey = (mf[row, C_PEY1] + mf[row, C_PEY2] * dfz) * mf[row, C_LEY]
    ey *= 1.0 - mf[row, C_PEY3] * (1.0 if ay > 0.0 else (-1.0 if ay < 0.0 else 0.0))
    if ey > 1.0:
        ey = 1.0
    den = cy * dy
    if abs(den) < _EPS:
        den = _EPS
    by = kya / den
    svy = fz_n * (mf[row, C_SVY1] + mf[row, C_SVY2] * dfz) * lmuy
    fy0 = _mf_curve(by, cy, dy, ey, ay) + svy

    # ---- combined slip, cosine weighting
    # cos(atan(x)) = 1/sqrt(1 + x^2)
    rbx2k = mf[row, C_RBX2] * kappa
    bxa = mf[row, C_RBX1] / math.sqrt(1.0 + rbx2k * rbx2k)
    cxa = mf[row, C_RCX1]
    exa = mf[row, C_REX1] + mf[row, C_REX2] * dfz
    if exa > 1.0:
        exa = 1.0
    shxa = mf[row, C_RHX1]
    gxa = _weight(bxa, cxa, exa, a_mf + shxa)
    if shifts:
        gxa /= _weight(bxa, cxa, exa, shxa)
    fx = gxa * fx0
    dfx = gxa * dfx0

    rby2a = mf[row, C_RBY2] * (a_mf - mf[row, C_RBY3])
    byk = mf[row, C_RBY1] / math.sqrt(1.0 + rby2a * rby2a)
    cyk = mf[row, C_RCY1]
    eyk = mf[row, C_REY1] + mf[row, C_REY2] * dfz
    if eyk > 1.0:
        eyk = 1.0
    shyk = mf[row, C_RHY1] + mf[row, C_RHY2] * dfz
    gyk = _weight(byk, cyk, eyk, kappa + shyk)
    fy = gyk * fy0
    if shifts:
        gyk0 = _weight(byk, cyk, eyk, shyk)
        fy /= gyk0
        rvy4a = mf[row, C_RVY4] * a_mf
        dvyk = (
            muy * fz_n * (mf[row, C_RVY1] + mf[row, C_RVY2] * dfz) / math.sqrt(1.0 + rvy4a * rvy4a)
        )
        fy += (
            dvyk * math.sin(mf[row, C_RVY5] * math.atan(mf[row, C_RVY6] * kappa)) * mf[row, C_LVYKA]
        )
    return fx, fy, dfx


@njit(cache=True, error_model="numpy", inline="always")
def mf_peak_x(mf, row, fz_n, mu_scale, side):
    """Peak of one tyre's pure longitudinal slip curve (Pacejka 2012 eq 4.E9-4.E18, gamma = 0).

    The curve D sin(C atan(B k - E (B k - atan(B k)))) peaks where C atan(phi) = pi/2, i.e.
    phi* = tan(pi / (2 C)); the slip follows from (1 - E) x + E atan(x) = phi*, x = B k, solved
    by Newton's method (monotone for E <= 1). The horizontal and vertical shifts are left out
    (they move the peak by < 0.1 % of slip and force for the presets).

    Parameters
    ----------
    mf : ndarray
        Packed coefficient rows (:func:`pack_mf`), 2-D.
    row : int
        Row of ``mf`` to use.
    fz_n : float
        Vertical load of this tyre [N].
    mu_scale : float
        Road friction / reference friction of the coefficients [-].
    side : float
        +1 traction side, -1 braking side (the curvature factor E differs by PEX4).

    Returns
    -------
    peak_n : float
        Peak longitudinal force D [N] (0 for no load).
    kappa_peak : float
        Slip magnitude at the peak [-], in (0, 1]; 1 when the curve has no peak (C <= 1).
    """
    if fz_n <= 0.0:
        return 0.0, 0.1
    fz0 = mf[row, C_FZ0]
    dfz = (fz_n - fz0) / fz0
    dx = (mf[row, C_PDX1] + mf[row, C_PDX2] * dfz) * mf[row, C_LMUX] * mu_scale * fz_n
    if dx <= 0.0:
        return 0.0, 0.1
    ex = (mf[row, C_PEX1] + mf[row, C_PEX2] * dfz + mf[row, C_PEX3] * dfz * dfz) * mf[row, C_LEX]
    ex *= 1.0 - mf[row, C_PEX4] * side
    if ex > 1.0:
        ex = 1.0
    cx = mf[row, C_CX]
    if cx <= 1.0 + 1e-6:
        return dx, 1.0
    kxk = (
        fz_n
        * (mf[row, C_PKX1] + mf[row, C_PKX2] * dfz)
        * math.exp(mf[row, C_PKX3] * dfz)
        * mf[row, C_LKX]
    )
    if kxk < _EPS:
        return dx, 1.0
    bx = kxk / (cx * dx)
    phi = math.tan(0.5 * math.pi / cx)
    x = phi
    for _ in range(12):
        f = (1.0 - ex) * x + ex * math.atan(x) - phi
        df = (1.0 - ex) + ex / (1.0 + x * x)
        if df < 1e-9:
            df = 1e-9
        step = f / df
        x -= step
        if x < 0.0:
            x = 0.5 * (x + step)  # stay on the positive branch
        if abs(step) < 1e-10 * (1.0 + x):
            break
    k = x / bx
    if k > 1.0:
        k = 1.0
    elif k < 1e-4:
        k = 1e-4
    return dx, k


@njit(cache=True, error_model="numpy", inline="always")
def mf_slip_stiffness(mf, row, fz_n):
    """Longitudinal slip stiffness dFx/dkappa at zero slip of one tyre [N] (Pacejka 2012 eq 4.E15).

    ``K_x = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX`` with the load change ``dfz``; independent of
    the road friction (the MF scales only the peak with mu). Rows of :func:`pack_mf`, 2-D
    ``mf``; 0 for no load.
    """
    if fz_n <= 0.0:
        return 0.0
    fz0 = mf[row, C_FZ0]
    dfz = (fz_n - fz0) / fz0
    k = (
        fz_n
        * (mf[row, C_PKX1] + mf[row, C_PKX2] * dfz)
        * math.exp(mf[row, C_PKX3] * dfz)
        * mf[row, C_LKX]
    )
    return max(k, 0.0)


@njit(cache=True, error_model="numpy")
def cornering_stiffness(cf, fz_n):
    """Cornering stiffness dFy/dalpha at zero slip of one tyre [N/rad] (gamma = 0).

    Returned positive (ISO sense) whatever the file's sign convention.
    """
    fz0 = cf[C_FZ0]
    return abs(cf[C_PKY1] * fz0 * math.sin(2.0 * math.atan(fz_n / (cf[C_PKY2] * fz0))) * cf[C_LKY])


@njit(cache=True, error_model="numpy")
def slip_stiffness(cf, fz_n):
    """Longitudinal slip stiffness dFx/dkappa at zero slip of one tyre [N]."""
    fz0 = cf[C_FZ0]
    dfz = (fz_n - fz0) / fz0
    return fz_n * (cf[C_PKX1] + cf[C_PKX2] * dfz) * math.exp(cf[C_PKX3] * dfz) * cf[C_LKX]
