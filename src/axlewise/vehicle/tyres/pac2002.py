"""PAC2002 / MF 5.2 Magic Formula tyre model: the kernel contract around :mod:`..tyre`.

The equations, the packing and the compiled functions live in :mod:`axlewise.vehicle.tyre`
(unchanged); this module only names them for the registry (:mod:`axlewise.vehicle.tyres`).
Its coefficients are the ``[mf]`` section of the tyre spec (``TyreSpec.mf``,
:class:`~axlewise.specs.tyre.MagicFormulaSpec`), which is also what a ``.tir`` file gives.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..tyre import (
    C_PEX4,
    N_MF,
    cornering_stiffness,
    mf_forces,
    mf_peak_x,
    mf_slip_stiffness,
    pack_mf,
    slip_stiffness,
)

#: parameter spec of the model: None = the coefficients are ``TyreSpec.mf`` (the ``[mf]`` table)
PARAMS = None
#: columns of the packed row this model uses (0 .. WIDTH-1)
WIDTH = N_MF

forces = mf_forces
peak_x = mf_peak_x
slip_stiffness_at = mf_slip_stiffness
cornering_stiffness = cornering_stiffness
slip_stiffness = slip_stiffness


def pack(tyre) -> np.ndarray:
    """The packed coefficient row of a PAC2002 tyre (:func:`~axlewise.vehicle.tyre.pack_mf`)."""
    return pack_mf(tyre)


@njit(cache=True, error_model="numpy", inline="always")
def peak_x_asymmetric(rows, row):
    """True when the braking side of the pure-slip curve has its own peak (PEX4 not ~0)."""
    return abs(rows[row, C_PEX4]) > 1e-4  # presets: 3e-6
