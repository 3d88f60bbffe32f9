"""The cells of the golden regression layer and how their summaries are computed.

A cell is one closed-loop run; its golden summary holds the figures a user would quote
(energies, normalised energy, indices, stop reason, closure). ``python -m tests.regression.update``
(from the repository root) regenerates ``golden.json`` on purpose; review its diff before committing.
"""

from __future__ import annotations

import math

#: (vehicle, route, strategy, mu, parameter set): both study trucks, every built-in strategy, two
#: roads with the default (calibrated) component data, and r180 again with the study's
CELLS: tuple[tuple[str, str, str, float, str], ...] = tuple(
    (vehicle, route, strategy, mu, params)
    for vehicle in ("rigid-4x4", "rigid-6x4")
    for route, mu, params in (
        ("r180", 0.4, "calibrated"),
        ("circle-200m", 0.8, "calibrated"),
        ("r180", 0.4, "study"),
    )
    for strategy in ("efu", "plm", "ilplm", "ilplm-exact")
)

#: figures that depend on the machine, not the model
VOLATILE = ("wall_time_s", "real_time_factor")

#: relative tolerance of a golden comparison; absolute floor for figures that are ~0
RTOL = 1e-9
ATOL = 1e-12
#: the goldens are computed with the exact Magic Formula (``sim.tyre_mf = "exact"``); the
#: default fast evaluation must stay within RTOL_FAST of them (docs/model.md §4.5)
RTOL_FAST = 1e-5


def cell_id(cell: tuple[str, str, str, float, str]) -> str:
    """Stable key of a cell: ``rigid-4x4/r180/plm/mu0.4`` (``.../study`` with the study's set)."""
    vehicle, route, strategy, mu, params = cell
    return f"{vehicle}/{route}/{strategy}/mu{mu:g}" + (
        "" if params == "calibrated" else f"/{params}"
    )


def cell_summary(
    cell: tuple[str, str, str, float, str], tyre_mf: str = "exact"
) -> dict[str, float | int | str]:
    """Run one cell and return its summary without the machine-dependent figures.

    ``tyre_mf`` is the Magic Formula evaluation (``sim.tyre_mf``): the goldens are the exact
    path's, so that a change of the fast polynomials never moves them.
    """
    import axlewise as aw

    vehicle, route, strategy, mu, params = cell
    result = aw.simulate(
        vehicle, route, strategy, mu=mu, overrides={"sim.params": params, "sim.tyre_mf": tyre_mf}
    )
    row = aw.metrics.summary(result)
    return {k: v for k, v in row.items() if k not in VOLATILE}


def differences(golden: dict, now: dict, rtol: float = RTOL) -> list[str]:
    """Human-readable list of the figures that drifted beyond ``rtol`` (empty: no drift)."""
    out = []
    for k in sorted(set(golden) | set(now)):
        if k not in golden or k not in now:
            out.append(f"{k}: {'missing now' if k not in now else 'new figure'}")
            continue
        a, b = golden[k], now[k]
        if isinstance(a, str) or isinstance(b, str):
            if a != b:
                out.append(f"{k}: {a!r} -> {b!r}")
            continue
        a, b = float(a), float(b)
        if math.isnan(a) and math.isnan(b):
            continue
        if not abs(a - b) <= ATOL + rtol * max(abs(a), abs(b)):
            rel = abs(a - b) / max(abs(a), abs(b), ATOL)
            out.append(f"{k}: {a!r} -> {b!r} (relative {rel:.2e})")
    return out
