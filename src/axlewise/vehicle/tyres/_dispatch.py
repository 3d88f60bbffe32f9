"""Integer dispatch of the tyre models in compiled code.

GENERATED from axlewise.vehicle.tyres.MODELS by `python -m axlewise.vehicle.tyres`;
do not edit (tests/unit/vehicle/test_tyre_models.py checks it is current).
"""

from __future__ import annotations

from numba import njit

from . import brush as _m1
from . import pac2002 as _m0

C_MODEL = 63  # column of the model id in a packed row


@njit(cache=True, error_model="numpy", inline="always")
def tyre_forces(rows, row, fz_n, kappa, alpha_rad, mu_scale):
    """``forces`` of the tyre model whose id is in ``rows[row, C_MODEL]``."""
    model = rows[row, C_MODEL]
    if model == 0.0:
        return _m0.forces(rows, row, fz_n, kappa, alpha_rad, mu_scale)
    if model == 1.0:
        return _m1.forces(rows, row, fz_n, kappa, alpha_rad, mu_scale)
    return 0.0, 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def tyre_peak_x(rows, row, fz_n, mu_scale, side):
    """``peak_x`` of the tyre model whose id is in ``rows[row, C_MODEL]``."""
    model = rows[row, C_MODEL]
    if model == 0.0:
        return _m0.peak_x(rows, row, fz_n, mu_scale, side)
    if model == 1.0:
        return _m1.peak_x(rows, row, fz_n, mu_scale, side)
    return 0.0, 0.1


@njit(cache=True, error_model="numpy", inline="always")
def tyre_peak_x_asymmetric(rows, row):
    """``peak_x_asymmetric`` of the tyre model whose id is in ``rows[row, C_MODEL]``."""
    model = rows[row, C_MODEL]
    if model == 0.0:
        return _m0.peak_x_asymmetric(rows, row)
    if model == 1.0:
        return _m1.peak_x_asymmetric(rows, row)
    return False


@njit(cache=True, error_model="numpy", inline="always")
def tyre_slip_stiffness(rows, row, fz_n):
    """``slip_stiffness_at`` of the tyre model whose id is in ``rows[row, C_MODEL]``."""
    model = rows[row, C_MODEL]
    if model == 0.0:
        return _m0.slip_stiffness_at(rows, row, fz_n)
    if model == 1.0:
        return _m1.slip_stiffness_at(rows, row, fz_n)
    return 0.0
