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
from ._fastmath import atan_fast, cos_fast, exp_fast, sin_fast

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
    C_FAST,
    N_MF,
) = range(57)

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
    """Combined-slip Magic Formula forces of one tyre, exact or fast as the row says.

    ``mf[row, C_FAST] != 0`` (``sim.tyre_mf = "fast"``, :func:`set_mf_fast`) evaluates
    :func:`mf_forces_fast`, else :func:`mf_forces_exact`; same arguments and returns. The branch
    is the same for every call on a row (perfectly predicted in the loop).
    """
    if mf[row, C_FAST] != 0.0:
        return mf_forces_fast(mf, row, fz_n, kappa, alpha_rad, mu_scale)
    return mf_forces_exact(mf, row, fz_n, kappa, alpha_rad, mu_scale)


@njit(cache=True, error_model="numpy", inline="always")
def mf_forces_exact(mf, row, fz_n, kappa, alpha_rad, mu_scale):
    """Combined-slip Magic Formula forces of one tyre (libm's atan, sin, cos).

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


#: shape factors the fast path evaluates as ``sin``/``cos`` of ``C atan(.)``: each must lie in
#: [0, 2] so the argument stays within the polynomials' range |y| <= pi (docs/model.md §4.5)
FAST_SHAPE_COLUMNS = {
    "pcx1*lcx": C_CX,
    "pcy1*lcy": C_CY,
    "rcx1": C_RCX1,
    "rcy1": C_RCY1,
    "rvy5": C_RVY5,
}


def fast_shape_violations(row: np.ndarray) -> list[str]:
    """What makes a packed row unfit for the fast path (empty list: valid): a shape factor
    outside [0, 2] or ``|pKx3| > 2``."""
    out = []
    for name, col in FAST_SHAPE_COLUMNS.items():
        c = float(row[col])
        if col == C_RVY5 and row[C_SHIFTS] == 0.0:
            continue  # the kappa-induced side force is not evaluated without shifts
        if not 0.0 <= c <= 2.0:
            out.append(f"{name} = {c:g}")
    # exp_fast(pKx3 dfz) is accurate for |pKx3 dfz| <= 4: loads up to 3 F_z0 need |pKx3| <= 2
    if abs(row[C_PKX3]) > 2.0:
        out.append(f"pkx3 = {row[C_PKX3]:g} (|pkx3| <= 2)")
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _phi_fast(b, e, x):
    """Bx - E(Bx - atan(Bx)): the inner Magic Formula argument, with :func:`atan_fast`."""
    bx = b * x
    return bx - e * (bx - atan_fast(bx))


@njit(cache=True, error_model="numpy", inline="always")
def mf_forces_fast(mf, row, fz_n, kappa, alpha_rad, mu_scale):
    """:func:`mf_forces_exact` with branch-free polynomial atan, sin and cos (:mod:`._fastmath`).

    The same formula term by term; atan has a max abs error of 1.5e-10 rad, sin/cos of
    1.3e-10, so the forces differ from the exact ones by ~1e-10 of the peak force (measured
    bounds: docs/model.md §4.5, ``benchmarks/bench_mf_fast.py``). Every shape factor C must be
    in [0, 2] (:func:`fast_shape_violations`). ``dfx_dkappa_n`` is the analytic derivative of
    the same pure-slip curve times the weight, written with one division; it matches a finite
    difference of this function's ``fx_n`` to the polynomials' derivative error (~1e-8 relative).
    """
    if fz_n <= 0.0:
        return 0.0, 0.0, 0.0
    fz0 = mf[row, C_FZ0]
    dfz = (fz_n - fz0) / fz0
    shifts = mf[row, C_SHIFTS] != 0.0
    a_mf = mf[row, C_ALPHA_SIGN] * alpha_rad

    # ---- longitudinal, pure slip (selects instead of branches: loads and slips vary per tyre)
    shx = mf[row, C_SHX1] + mf[row, C_SHX2] * dfz
    kx = kappa + shx
    lmux = mf[row, C_LMUX] * mu_scale
    mux = (mf[row, C_PDX1] + mf[row, C_PDX2] * dfz) * lmux
    dx = mux * fz_n
    ex = (mf[row, C_PEX1] + mf[row, C_PEX2] * dfz + mf[row, C_PEX3] * dfz * dfz) * mf[row, C_LEX]
    sgn = (1.0 if kx > 0.0 else 0.0) - (1.0 if kx < 0.0 else 0.0)
    ex = min(ex * (1.0 - mf[row, C_PEX4] * sgn), 1.0)
    kxk = (
        fz_n
        * (mf[row, C_PKX1] + mf[row, C_PKX2] * dfz)
        * exp_fast(mf[row, C_PKX3] * dfz)
        * mf[row, C_LKX]
    )
    kxk = max(kxk, _EPS)
    cx = mf[row, C_CX]
    bx = kxk / (cx * dx + _EPS)
    svx = fz_n * (mf[row, C_SVX1] + mf[row, C_SVX2] * dfz) * lmux
    bxk = bx * kx
    phix = bxk - ex * (bxk - atan_fast(bxk))
    yx = cx * atan_fast(phix)
    fx0 = dx * sin_fast(yx) + svx
    # d fx0 / d kappa = dx cos(yx) cx bx ((1 - ex) + ex / (1 + bxk^2)) / (1 + phix^2), one division
    q1 = 1.0 + bxk * bxk
    dfx0 = dx * cos_fast(yx) * cx * bx * ((1.0 - ex) * q1 + ex) / ((1.0 + phix * phix) * q1)

    # ---- lateral, pure slip (gamma = 0)
    q = fz_n / (mf[row, C_PKY2] * fz0)
    kya = mf[row, C_PKY1] * fz0 * (2.0 * q / (1.0 + q * q)) * mf[row, C_LKY]
    shy = mf[row, C_SHY1] + mf[row, C_SHY2] * dfz
    ay = a_mf + shy
    lmuy = mf[row, C_LMUY] * mu_scale
    muy = (mf[row, C_PDY1] + mf[row, C_PDY2] * dfz) * lmuy
    dy = muy * fz_n
    cy = mf[row, C_CY]
    ey = (mf[row, C_PEY1] + mf[row, C_PEY2] * dfz) * mf[row, C_LEY]
    sgy = (1.0 if ay > 0.0 else 0.0) - (1.0 if ay < 0.0 else 0.0)
    ey = min(ey * (1.0 - mf[row, C_PEY3] * sgy), 1.0)
    den = cy * dy
    den = _EPS if abs(den) < _EPS else den
    by = kya / den
    svy = fz_n * (mf[row, C_SVY1] + mf[row, C_SVY2] * dfz) * lmuy
    fy0 = dy * sin_fast(cy * atan_fast(_phi_fast(by, ey, ay))) + svy

    # ---- combined slip, cosine weighting; cos(atan(x)) = 1/sqrt(1 + x^2)
    rbx2k = mf[row, C_RBX2] * kappa
    bxa = mf[row, C_RBX1] / math.sqrt(1.0 + rbx2k * rbx2k)
    cxa = mf[row, C_RCX1]
    exa = min(mf[row, C_REX1] + mf[row, C_REX2] * dfz, 1.0)
    shxa = mf[row, C_RHX1]
    gxa = cos_fast(cxa * atan_fast(_phi_fast(bxa, exa, a_mf + shxa)))
    if shifts:
        gxa /= cos_fast(cxa * atan_fast(_phi_fast(bxa, exa, shxa)))
    fx = gxa * fx0
    dfx = gxa * dfx0

    rby2a = mf[row, C_RBY2] * (a_mf - mf[row, C_RBY3])
    byk = mf[row, C_RBY1] / math.sqrt(1.0 + rby2a * rby2a)
    cyk = mf[row, C_RCY1]
    eyk = min(mf[row, C_REY1] + mf[row, C_REY2] * dfz, 1.0)
    shyk = mf[row, C_RHY1] + mf[row, C_RHY2] * dfz
    gyk = cos_fast(cyk * atan_fast(_phi_fast(byk, eyk, kappa + shyk)))
    fy = gyk * fy0
    if shifts:
        fy /= cos_fast(cyk * atan_fast(_phi_fast(byk, eyk, shyk)))
        rvy4a = mf[row, C_RVY4] * a_mf
        dvyk = (
            muy * fz_n * (mf[row, C_RVY1] + mf[row, C_RVY2] * dfz) / math.sqrt(1.0 + rvy4a * rvy4a)
        )
        fy += (
            dvyk * sin_fast(mf[row, C_RVY5] * atan_fast(mf[row, C_RVY6] * kappa)) * mf[row, C_LVYKA]
        )
    return fx, fy, dfx


#: lanes of :func:`mf_forces_lanes`: every wheel of a vehicle with up to 8 wheel ends is one
#: lane of one AVX-512 vector (a vehicle with fewer wheels fills the rest with dummy lanes)
LANES = 8
# rows of the flat lane array after the N_MF coefficient rows (row r, lane w at r * LANES + w)
(L_FZ, L_KAPPA, L_ALPHA, L_MU, L_FX, L_FY, L_DFX) = range(N_MF, N_MF + 7)
#: rows of a lane array (coefficients, inputs, outputs); the plant appends its own rows
LANE_ROWS = N_MF + 7


def pack_lanes(mf: np.ndarray, wheel_rows: np.ndarray, extra_rows: int = 0) -> np.ndarray:
    """Flat lane array of :func:`mf_forces_lanes`: coefficient ``c`` of wheel ``w`` at
    ``c * LANES + w`` (wheel ``w`` uses row ``wheel_rows[w]`` of ``mf``); unused lanes repeat
    wheel 0 with a valid load so they compute finite numbers. Inputs and outputs are zero.
    ``extra_rows`` rows of scratch follow (the plant's per-wheel stash)."""
    nw = len(wheel_rows)
    if not 0 < nw <= LANES:
        raise ValueError(f"{nw} wheels: the lane evaluation takes 1..{LANES}")
    lanes = np.zeros((LANE_ROWS + extra_rows, LANES))
    rows = np.concatenate([wheel_rows, np.full(LANES - nw, wheel_rows[0])]).astype(int)
    lanes[:N_MF] = mf[rows, :N_MF].T
    lanes[L_FZ] = mf[rows, C_FZ0]
    lanes[L_MU] = 1.0
    return np.ascontiguousarray(lanes.ravel())


@njit(cache=True, error_model="numpy")
def mf_forces_lanes(lanes, n_lanes):
    """:func:`mf_forces_fast` on ``n_lanes`` (= :data:`LANES`) wheels at once, vectorised.

    Reads ``F_z, kappa, alpha, mu_scale`` of each lane from rows ``L_FZ .. L_MU`` of the flat
    lane array (:func:`pack_lanes`) and writes ``F_x, F_y, dF_x/dkappa`` to rows
    ``L_FX .. L_DFX``. The body has no branch and no call (the shifts are always evaluated:
    with ``mf_include_shifts`` off their coefficients are 0 and they change nothing; ``exp``
    is :func:`._fastmath.exp_fast`), so LLVM's loop vectorizer turns the lane loop into one
    8-wide AVX-512 pass: a 4x4 or 6x4 step evaluates its tyres for the cost of about one.
    ``n_lanes`` is a run-time argument on purpose: with a constant trip count LLVM unrolls
    the loop instead of vectorising it. Results equal :func:`mf_forces_fast` (tested).
    """
    for w in range(n_lanes):
        fz_in = lanes[L_FZ * LANES + w]
        kappa = lanes[L_KAPPA * LANES + w]
        alpha_rad = lanes[L_ALPHA * LANES + w]
        mu_scale = lanes[L_MU * LANES + w]
        loaded = fz_in > 0.0
        fz0 = lanes[C_FZ0 * LANES + w]
        fz_n = fz_in if loaded else fz0  # an unloaded lane computes at F_z0, result zeroed
        dfz = (fz_n - fz0) / fz0
        a_mf = lanes[C_ALPHA_SIGN * LANES + w] * alpha_rad

        shx = lanes[C_SHX1 * LANES + w] + lanes[C_SHX2 * LANES + w] * dfz
        kx = kappa + shx
        lmux = lanes[C_LMUX * LANES + w] * mu_scale
        mux = (lanes[C_PDX1 * LANES + w] + lanes[C_PDX2 * LANES + w] * dfz) * lmux
        dx = mux * fz_n
        ex = (
            lanes[C_PEX1 * LANES + w]
            + lanes[C_PEX2 * LANES + w] * dfz
            + lanes[C_PEX3 * LANES + w] * dfz * dfz
        ) * lanes[C_LEX * LANES + w]
        sgn = (1.0 if kx > 0.0 else 0.0) - (1.0 if kx < 0.0 else 0.0)
        ex = min(ex * (1.0 - lanes[C_PEX4 * LANES + w] * sgn), 1.0)
        kxk = (
            fz_n
            * (lanes[C_PKX1 * LANES + w] + lanes[C_PKX2 * LANES + w] * dfz)
            * exp_fast(lanes[C_PKX3 * LANES + w] * dfz)
            * lanes[C_LKX * LANES + w]
        )
        kxk = max(kxk, _EPS)
        cx = lanes[C_CX * LANES + w]
        bx = kxk / (cx * dx + _EPS)
        svx = fz_n * (lanes[C_SVX1 * LANES + w] + lanes[C_SVX2 * LANES + w] * dfz) * lmux
        bxk = bx * kx
        phix = bxk - ex * (bxk - atan_fast(bxk))
        yx = cx * atan_fast(phix)
        fx0 = dx * sin_fast(yx) + svx
        q1 = 1.0 + bxk * bxk
        dfx0 = dx * cos_fast(yx) * cx * bx * ((1.0 - ex) * q1 + ex) / ((1.0 + phix * phix) * q1)

        fz0y = lanes[C_PKY2 * LANES + w] * fz0
        q = fz_n / fz0y
        kya = lanes[C_PKY1 * LANES + w] * fz0 * (2.0 * q / (1.0 + q * q)) * lanes[C_LKY * LANES + w]
        shy = lanes[C_SHY1 * LANES + w] + lanes[C_SHY2 * LANES + w] * dfz
        ay = a_mf + shy
        lmuy = lanes[C_LMUY * LANES + w] * mu_scale
        muy = (lanes[C_PDY1 * LANES + w] + lanes[C_PDY2 * LANES + w] * dfz) * lmuy
        dy = muy * fz_n
        cy = lanes[C_CY * LANES + w]
        ey = (lanes[C_PEY1 * LANES + w] + lanes[C_PEY2 * LANES + w] * dfz) * lanes[
            C_LEY * LANES + w
        ]
        sgy = (1.0 if ay > 0.0 else 0.0) - (1.0 if ay < 0.0 else 0.0)
        ey = min(ey * (1.0 - lanes[C_PEY3 * LANES + w] * sgy), 1.0)
        den = cy * dy
        den = _EPS if abs(den) < _EPS else den
        by = kya / den
        svy = fz_n * (lanes[C_SVY1 * LANES + w] + lanes[C_SVY2 * LANES + w] * dfz) * lmuy
        fy0 = dy * sin_fast(cy * atan_fast(_phi_fast(by, ey, ay))) + svy

        rbx2k = lanes[C_RBX2 * LANES + w] * kappa
        bxa = lanes[C_RBX1 * LANES + w] / math.sqrt(1.0 + rbx2k * rbx2k)
        cxa = lanes[C_RCX1 * LANES + w]
        exa = min(lanes[C_REX1 * LANES + w] + lanes[C_REX2 * LANES + w] * dfz, 1.0)
        shxa = lanes[C_RHX1 * LANES + w]
        # the shifted weight's normalisation cos(C atan(phi(shxa))) is exactly 1 when shxa = 0
        gxa = cos_fast(cxa * atan_fast(_phi_fast(bxa, exa, a_mf + shxa))) / cos_fast(
            cxa * atan_fast(_phi_fast(bxa, exa, shxa))
        )

        rby2a = lanes[C_RBY2 * LANES + w] * (a_mf - lanes[C_RBY3 * LANES + w])
        byk = lanes[C_RBY1 * LANES + w] / math.sqrt(1.0 + rby2a * rby2a)
        cyk = lanes[C_RCY1 * LANES + w]
        eyk = min(lanes[C_REY1 * LANES + w] + lanes[C_REY2 * LANES + w] * dfz, 1.0)
        shyk = lanes[C_RHY1 * LANES + w] + lanes[C_RHY2 * LANES + w] * dfz
        gyk = cos_fast(cyk * atan_fast(_phi_fast(byk, eyk, kappa + shyk))) / cos_fast(
            cyk * atan_fast(_phi_fast(byk, eyk, shyk))
        )
        rvy4a = lanes[C_RVY4 * LANES + w] * a_mf
        dvyk = (
            muy
            * fz_n
            * (lanes[C_RVY1 * LANES + w] + lanes[C_RVY2 * LANES + w] * dfz)
            / math.sqrt(1.0 + rvy4a * rvy4a)
        )
        # (0 without shifts: rvy1 = rvy2 = 0)
        svyk = (
            dvyk
            * sin_fast(lanes[C_RVY5 * LANES + w] * atan_fast(lanes[C_RVY6 * LANES + w] * kappa))
            * lanes[C_LVYKA * LANES + w]
        )
        z = 1.0 if loaded else 0.0
        lanes[L_FX * LANES + w] = z * (gxa * fx0)
        lanes[L_FY * LANES + w] = z * (gyk * fy0 + svyk)
        lanes[L_DFX * LANES + w] = z * (gxa * dfx0)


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
