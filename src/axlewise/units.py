"""Unit conversions, used only at the edges (CLI, files, plots, report)."""

KMH_PER_MPS = 3.6
J_PER_KWH = 3.6e6
RPM_PER_RADPS = 60.0 / (2.0 * 3.141592653589793)


def kmh_to_mps(v_kmh):
    """Speed [km/h] -> [m/s]."""
    return v_kmh / KMH_PER_MPS


def mps_to_kmh(v_mps):
    """Speed [m/s] -> [km/h]."""
    return v_mps * KMH_PER_MPS


def rpm_to_radps(n_rpm):
    """Rotational speed [rpm] -> [rad/s]."""
    return n_rpm / RPM_PER_RADPS


def radps_to_rpm(w_radps):
    """Rotational speed [rad/s] -> [rpm]."""
    return w_radps * RPM_PER_RADPS


def j_to_kwh(e_j):
    """Energy [J] -> [kWh]."""
    return e_j / J_PER_KWH


def kwh_to_j(e_kwh):
    """Energy [kWh] -> [J]."""
    return e_kwh * J_PER_KWH
