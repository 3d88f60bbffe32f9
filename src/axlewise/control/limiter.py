"""Force-request limiter (study §3.3.3, eq 3.1/3.2 and 4.26/4.27, 4.30/4.31)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def limit_force_request(
    force_request_n: float,
    em_force_min_n: np.ndarray,
    em_force_max_n: np.ndarray,
    brake_force_min_n: np.ndarray,
    axle_fz_n: np.ndarray,
    driven: np.ndarray,
    mu: float,
    study_form: bool,
) -> float:
    """Saturate the driver's total force request by actuator capability and road friction.

    Traction (eq 3.1): F_sat = min(min(F_req, V_max,total), mu * sum(Fz)), with V_max,total the
    sum of the machines' force limits. Braking (eq 3.2): F_sat = max(max(F_req, V_min,total),
    -mu * sum(Fz)), with V_min,total the sum of the machines' regenerative limits and the brake
    limits.

    ``study_form=True`` sums Fz over all axles in traction as eq 3.1/4.30 are written (for a
    6x4 that counts the undriven front axle); ``False`` sums only the driven axles in
    traction, which is what the tyres can actually deliver. Braking always uses every axle.

    Parameters
    ----------
    force_request_n : driver's request [N], positive in traction
    em_force_min_n, em_force_max_n : per-axle machine bounds at the wheel [N] (0 if undriven)
    brake_force_min_n : per-axle brake bound [N] (<= 0)
    axle_fz_n : per-axle vertical load [N]
    driven : per-axle 1.0 if a machine drives it, else 0.0
    mu : road friction [-]
    """
    if force_request_n >= 0.0:
        v_max = 0.0
        fz = 0.0
        for i in range(axle_fz_n.size):
            v_max += em_force_max_n[i]
            if study_form or driven[i] > 0.5:
                fz += axle_fz_n[i]
        return min(min(force_request_n, v_max), mu * fz)  # eq 3.1
    v_min = 0.0
    fz = 0.0
    for i in range(axle_fz_n.size):
        v_min += em_force_min_n[i] + brake_force_min_n[i]
        fz += axle_fz_n[i]
    return max(max(force_request_n, v_min), -mu * fz)  # eq 3.2
