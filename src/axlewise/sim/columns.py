"""Column layout of the recorder (the tidy result table), derived from :mod:`axlewise.signals`.

Global signals first (indices ``C_*``), then one block of ``N_AXLE_COLS`` per axle (offsets
``A_*`` within the block), then one block of ``N_WHEEL_COLS`` per wheel end (``WC_*``). Names
follow docs/nomenclature.md: axles and wheels numbered from 1, unit in every name, every
power ``power_<x>_w`` next to its energy ``energy_<x>_j``.
"""

from __future__ import annotations

from .. import signals as _sig
from .._layout import (  # noqa: F401  (re-exported: column offsets)
    A_BRAKE,
    A_E_LOSS,
    A_FORCE,
    A_FORCE_CMD,
    A_FY,
    A_FZ,
    A_HLIM,
    A_LOSS,
    A_ON,
    A_OVERSPEED,
    A_SPEED,
    A_TORQUE,
    A_TRANS,
    N_AXLE_COLS,
    N_GLOBAL,
    N_WHEEL_COLS,
    WC_ALPHA,
    WC_FX,
    WC_FXG,
    WC_FY,
    WC_FZ,
    WC_KAPPA,
    WC_OMEGA,
)

GLOBAL_COLUMNS = tuple(s.name for s in _sig.COLUMNS_VEHICLE.signals)
#: per-axle and per-wheel column templates ({k}: axle number from 1, or wheel label 1L, 1R, ..)
AXLE_COLUMNS = tuple(s.name for s in _sig.COLUMNS_AXLE.signals)
WHEEL_COLUMNS = tuple(s.name for s in _sig.COLUMNS_WHEEL.signals)


def column_signals(n_axles: int) -> dict[str, object]:
    """Every column name for ``n_axles`` axles, in recorder order, with its declared
    :class:`~axlewise.signals.Signal` (unit, description)."""
    out = {s.name: s for s in _sig.COLUMNS_VEHICLE.signals}
    for i in range(n_axles):
        out.update({s.name.format(k=i + 1): s for s in _sig.COLUMNS_AXLE.signals})
    for w in range(2 * n_axles):
        out.update({s.name.format(k=_sig.wheel_key(w)): s for s in _sig.COLUMNS_WHEEL.signals})
    return out


def column_names(n_axles: int) -> list[str]:
    """All column names for ``n_axles`` axles, in recorder order."""
    return list(column_signals(n_axles))


def column_units(n_axles: int) -> dict[str, str]:
    """Unit of every column (``"-"`` dimensionless, ``"code"`` enumerations and flags)."""
    return {name: s.unit for name, s in column_signals(n_axles).items()}


def n_columns(n_axles: int) -> int:
    """Number of recorder columns."""
    return N_GLOBAL + N_AXLE_COLS * n_axles + N_WHEEL_COLS * 2 * n_axles


def is_float64(name: str) -> bool:
    """Whether a column is kept in float64 in the result (the rest is float32).

    Running integrals (``energy_*``), time, distance and state of charge keep float64: the
    energy closure and per-km figures are differences of large, slowly growing numbers.
    Everything else (forces, speeds, angles, powers) is exact to ~6e-8 relative in float32,
    far below the model's own error, and halves the memory of a run.
    """
    return name.startswith("energy_") or name in ("time_s", "distance_m", "soc")


def compact(rows, n_axles: int, precision: str = "mixed"):
    """The recorder rows as (float64 columns, narrow columns), copies (the buffer is reused).

    ``precision`` ``"mixed"`` stores the narrow columns as float32 (:func:`is_float64`),
    ``"float64"`` keeps every column exact.
    """
    import numpy as np

    wide, narrow = _split(n_axles)
    return rows[:, wide], rows[:, narrow].astype(np.float32 if precision == "mixed" else np.float64)


def to_frame(parts, n_axles: int):
    """The tidy table from the recorder parts (:func:`compact`), in recording order."""
    import numpy as np
    import pandas as pd

    names = column_names(n_axles)
    wide, narrow = _split(n_axles)
    if parts:
        a64 = np.concatenate([p[0] for p in parts])
        a32 = np.concatenate([p[1] for p in parts])
    else:
        a64 = np.zeros((0, wide.size))
        a32 = np.zeros((0, narrow.size), dtype=np.float32)  # no rows: dtype of the default
    cols = {}
    for k, j in enumerate(wide):
        cols[names[j]] = a64[:, k]
    for k, j in enumerate(narrow):
        cols[names[j]] = a32[:, k]
    return pd.DataFrame({name: cols[name] for name in names}, copy=False)


def _split(n_axles: int):
    import numpy as np

    names = column_names(n_axles)
    flags = np.array([is_float64(c) for c in names])
    return np.flatnonzero(flags), np.flatnonzero(~flags)
