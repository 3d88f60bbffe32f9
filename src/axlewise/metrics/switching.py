"""Machine on/off switching (study §5.4: the IM switched on and off often under ILPLM)."""

from __future__ import annotations

import numpy as np


def switch_count(on_flags: np.ndarray) -> int:
    """Number of off->on transitions of one machine's on flag."""
    on = np.asarray(on_flags) > 0.5
    return int(np.count_nonzero(on[1:] & ~on[:-1]))


def switch_counts(result) -> dict[str, int]:
    """Off->on transitions per driven axle, keyed ``axle<i>``."""
    out = {}
    for i in range(1, result.n_axles + 1):
        col = f"axle{i}_em_on"
        if col in result.table.columns:
            out[f"axle{i}"] = switch_count(result.table[col].to_numpy())
    return out
