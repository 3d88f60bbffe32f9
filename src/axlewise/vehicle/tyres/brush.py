"""Brush tyre model: isotropic friction, parabolic pressure distribution, combined slip.

Reference: H. B. Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, ch. 3 (§3.2, the brush
model with a parabolic pressure distribution, pure and combined slip). With the normalised slip

    t_x = C_kappa kappa / (3 mu F_z),   t_y = C_alpha tan(alpha) / (3 mu F_z),
    lambda = sqrt(t_x^2 + t_y^2),

the force magnitude is ``mu F_z (3 lambda - 3 lambda^2 + lambda^3) = mu F_z (1 - (1 - lambda)^3)``
below full sliding (lambda < 1) and ``mu F_z`` beyond; it acts along ``(t_x, t_y)``, so

    F_x = C_kappa kappa g(lambda) / 3,   F_y = C_alpha tan(alpha) g(lambda) / 3,
    g = 3 - 3 lambda + lambda^2 (lambda < 1),  g = 1 / lambda (lambda >= 1).

Small slip: ``F_x = C_kappa kappa``, ``F_y = C_alpha tan(alpha)``; the force never leaves the
friction circle ``F_x^2 + F_y^2 <= (mu F_z)^2`` and is on it once the whole contact slides.
Our simplifications (docs/model.md §4.5b): practical slips ``(kappa, tan alpha)`` in place of
the theoretical slips ``(kappa, tan alpha)/(1 + kappa)`` (equal to first order, no singularity
of a locked wheel), one friction coefficient for adhesion and sliding (no falling branch past
the peak), different slip and cornering stiffnesses through the normalised slip vector above
(exact for C_kappa = C_alpha). Load dependence: ``C(F_z) = C_0 (F_z/F_z0)^p`` and
``mu(F_z) = (mu_0 + mu_1 dfz) mu_scale`` with ``dfz = (F_z - F_z0)/F_z0`` (the PAC2002 pDx1/pDx2 form).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from pydantic import Field

from ...specs.base import Spec


class BrushParams(Spec):
    """Brush-model parameters (the ``[params]`` table of a tyre with ``model = "brush"``)."""

    fnomin_n: float = Field(gt=0, description="nominal load F_z0 [N]")
    slip_stiffness_n: float = Field(gt=0, description="C_kappa = dFx/dkappa at zero slip, F_z0 [N]")
    cornering_stiffness_n_per_rad: float = Field(
        gt=0, description="C_alpha = dFy/dalpha at zero slip, F_z0 [N/rad]"
    )
    slip_stiffness_load_exponent: float = Field(
        default=1.0, ge=0, le=2, description="p_x in C_kappa (F_z/F_z0)^p_x [-]"
    )
    cornering_stiffness_load_exponent: float = Field(
        default=1.0, ge=0, le=2, description="p_y in C_alpha (F_z/F_z0)^p_y [-]"
    )
    mu: float = Field(gt=0, le=2, description="friction coefficient mu_0 at F_z0 [-]")
    mu_load_slope: float = Field(
        default=0.0, ge=-1, le=1, description="mu_1: d mu / d dfz, dfz = (F_z - F_z0)/F_z0 [-]"
    )


PARAMS = BrushParams

# columns of the packed row
(B_FZ0, B_CK, B_CA, B_PX, B_PY, B_MU0, B_MU1, WIDTH) = range(8)

_MU_MIN = 1e-6  # friction floor at extreme loads (mu_1 < 0)


def pack(tyre) -> np.ndarray:
    """Pack a brush tyre's parameters into one float64 row of :data:`WIDTH` values."""
    b = tyre.params
    row = np.zeros(WIDTH)
    row[B_FZ0] = b.fnomin_n
    row[B_CK] = b.slip_stiffness_n
    row[B_CA] = b.cornering_stiffness_n_per_rad
    row[B_PX] = b.slip_stiffness_load_exponent
    row[B_PY] = b.cornering_stiffness_load_exponent
    row[B_MU0] = b.mu
    row[B_MU1] = b.mu_load_slope
    return row


@njit(cache=True, error_model="numpy", inline="always")
def _stiffness(c0, p, fz_n, fz0):
    """C_0 (F_z/F_z0)^p [N or N/rad]."""
    return c0 * (fz_n / fz0) ** p


@njit(cache=True, error_model="numpy", inline="always")
def _mu(rows, row, fz_n, mu_scale):
    """Friction coefficient at a load, road friction applied [-]."""
    fz0 = rows[row, B_FZ0]
    mu = (rows[row, B_MU0] + rows[row, B_MU1] * (fz_n - fz0) / fz0) * mu_scale
    return mu if mu > _MU_MIN else _MU_MIN


@njit(cache=True, error_model="numpy", inline="always")
def forces(rows, row, fz_n, kappa, alpha_rad, mu_scale):
    """Combined-slip brush forces of one tyre (same contract as ``mf_forces``).

    Parameters
    ----------
    rows : ndarray
        Packed rows (:func:`pack`), one per axle, 2-D.
    row : int
        Row of ``rows`` to use.
    fz_n : float
        Vertical load of this tyre [N]; <= 0 gives zero force.
    kappa : float
        Longitudinal slip ratio [-] (positive in traction).
    alpha_rad : float
        Slip angle, ISO sense (positive gives positive Fy) [rad].
    mu_scale : float
        Road friction / reference friction of the parameters [-].

    Returns
    -------
    fx_n, fy_n : float
        Longitudinal and lateral force [N].
    dfx_dkappa_n : float
        dFx/dkappa at constant alpha [N] (exact derivative of the formula above).
    """
    if fz_n <= 0.0:
        return 0.0, 0.0, 0.0
    fz0 = rows[row, B_FZ0]
    ck = _stiffness(rows[row, B_CK], rows[row, B_PX], fz_n, fz0)
    ca = _stiffness(rows[row, B_CA], rows[row, B_PY], fz_n, fz0)
    f3 = 3.0 * _mu(rows, row, fz_n, mu_scale) * fz_n
    tx = ck * kappa / f3
    ty = ca * math.tan(alpha_rad) / f3
    lam = math.sqrt(tx * tx + ty * ty)
    if lam < 1.0:
        g = 3.0 - 3.0 * lam + lam * lam
        dg = -3.0 + 2.0 * lam
    else:
        g = 1.0 / lam
        dg = -1.0 / (lam * lam)
    fx = ck * kappa * g / 3.0
    fy = ca * math.tan(alpha_rad) * g / 3.0
    # d fx / d kappa = C_kappa / 3 (g + g'(lambda) t_x^2 / lambda)
    dfx = ck * g / 3.0
    if lam > 0.0:
        dfx += ck * dg * tx * tx / (3.0 * lam)
    return fx, fy, dfx


@njit(cache=True, error_model="numpy", inline="always")
def peak_x(rows, row, fz_n, mu_scale, side):
    """Peak of the pure longitudinal curve: ``mu F_z`` reached at full sliding,
    ``kappa = 3 mu F_z / C_kappa`` (the same on both sides).

    Returns
    -------
    peak_n : float
        mu F_z [N] (0 for no load).
    kappa_peak : float
        Slip where the whole contact slides [-], clipped to [1e-4, 1].
    """
    if fz_n <= 0.0:
        return 0.0, 0.1
    d = _mu(rows, row, fz_n, mu_scale) * fz_n
    k = 3.0 * d / _stiffness(rows[row, B_CK], rows[row, B_PX], fz_n, rows[row, B_FZ0])
    if k > 1.0:
        k = 1.0
    elif k < 1e-4:
        k = 1e-4
    return d, k


@njit(cache=True, error_model="numpy", inline="always")
def slip_stiffness_at(rows, row, fz_n):
    """Slip stiffness C_kappa at a load in compiled code [N] (2-D rows; 0 for no load)."""
    if fz_n <= 0.0:
        return 0.0
    return _stiffness(rows[row, B_CK], rows[row, B_PX], fz_n, rows[row, B_FZ0])


@njit(cache=True, error_model="numpy", inline="always")
def peak_x_asymmetric(rows, row):
    """False: braking and traction have the same peak."""
    return False


@njit(cache=True, error_model="numpy")
def cornering_stiffness(cf, fz_n):
    """Cornering stiffness dFy/dalpha at zero slip of one tyre [N/rad] (1-D packed row)."""
    return cf[B_CA] * (fz_n / cf[B_FZ0]) ** cf[B_PY]


@njit(cache=True, error_model="numpy")
def slip_stiffness(cf, fz_n):
    """Longitudinal slip stiffness dFx/dkappa at zero slip of one tyre [N] (1-D packed row)."""
    return cf[B_CK] * (fz_n / cf[B_FZ0]) ** cf[B_PX]
