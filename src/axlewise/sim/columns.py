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
    """Whether a column is kept in float64 in the result table (``"mixed"`` precision).

    Time, distance and state of charge keep float64: per-km figures and the time weights of
    the percentiles are differences of large, slowly growing numbers. Everything else is
    float32 (enumerations and flags, unit ``"code"``: int8), exact to ~6e-8 relative, far below the model's own
    error. The running integrals ``energy_*`` are float32 in the table too; the loop's exact
    float64 values at the table's first and last rows go with the result
    (``metadata['integral_ends']``, :func:`integral_ends`), which is where the energy metrics
    read them (:func:`axlewise.metrics.gained`), so no metric reads a rounded energy.
    """
    return name in ("time_s", "distance_m", "soc")


def is_integral(name: str) -> bool:
    """Whether a column is a running integral (``energy_*``), whose exact ends the result keeps."""
    return name.startswith("energy_")


def column_dtypes(n_axles: int, precision: str = "mixed") -> list:
    """The numpy dtype of every column, in recorder order (``precision`` as ``sim.record_precision``)."""
    import numpy as np

    if precision == "float64":
        return [np.dtype(np.float64)] * n_columns(n_axles)
    # enumerations and flags (unit "code") are small integers: int8 holds them exactly
    return [
        np.dtype(np.float64 if is_float64(c) else np.int8 if s.unit == "code" else np.float32)
        for c, s in column_signals(n_axles).items()
    ]


class ResultTable:
    """The result table, filled from the recorder buffer one flush at a time.

    Each dtype's columns live in one row-major block in an anonymous memory map, grown in
    place (``mremap``: no copy, no second buffer) and cut to the rows used at the end; the
    table's columns are views of these blocks (no concatenation of parts, no copy when the
    DataFrame is made). Pages never written are never resident, so the memory of a run is
    its rows times the bytes of a row (:func:`column_dtypes`) plus the recorder buffer.

    Parameters
    ----------
    n_axles
        Number of axles.
    precision
        ``"mixed"`` (:func:`column_dtypes`) or ``"float64"`` (every column exact).
    rows_hint
        Expected number of rows (the first capacity; the blocks grow past it when needed) [-].
    """

    def __init__(self, n_axles: int, precision: str = "mixed", rows_hint: int = 1024) -> None:
        import numpy as np

        self.names = column_names(n_axles)
        dtypes = column_dtypes(n_axles, precision)
        self.rows = 0
        self._first = self._last = None
        cap = max(int(rows_hint), 16)
        self._blocks = [
            _Block(dt, np.flatnonzero([d == dt for d in dtypes]), cap)
            for dt in dict.fromkeys(dtypes)
        ]

    def append(self, rows) -> None:
        """Copy recorder rows (a float64 ``(m, n_columns)`` array) to the end of the table."""
        m = int(rows.shape[0])
        if m == 0:
            return
        if self._first is None:
            self._first = rows[0].copy()
        self._last = rows[m - 1].copy()
        for b in self._blocks:
            b.write(self.rows, rows)
        self.rows += m

    def integral_ends(self) -> dict:
        """The exact (float64) first and last values of every running integral, with the rows
        and the first and last time they belong to (``metadata['integral_ends']``)."""
        if self._first is None:
            return {}
        names = self.names
        t = names.index("time_s")
        return {
            "rows": self.rows,
            "time_s": [float(self._first[t]), float(self._last[t])],
            "columns": {
                c: [float(self._first[j]), float(self._last[j])]
                for j, c in enumerate(names)
                if is_integral(c)
            },
        }

    def frame(self):
        """The table as a DataFrame whose columns are views of the blocks (call once, at the end)."""
        import numpy as np
        import pandas as pd

        arrays = [(b.finish(self.rows), b.columns) for b in self._blocks]
        index, columns = pd.RangeIndex(self.rows), pd.Index(self.names)
        try:
            from pandas.api.internals import create_dataframe_from_blocks
        except ImportError:  # pandas < 2.3 (?): the documented constructor, which copies once
            cols = {}
            for a, idx in arrays:
                for k, j in enumerate(idx):
                    cols[self.names[j]] = a[:, k]
            return pd.DataFrame({c: cols[c] for c in self.names}, copy=False)
        # a block is (columns, rows): the transpose of the row-major buffer, a view
        return create_dataframe_from_blocks(
            [(a.T, np.asarray(idx, dtype=np.intp)) for a, idx in arrays], index, columns
        )


class _Block:
    """The columns of one dtype: a row-major ``(capacity, k)`` array in an anonymous map."""

    def __init__(self, dtype, columns, capacity: int) -> None:
        self.dtype, self.columns = dtype, columns
        self.k = len(columns)
        self.capacity = capacity
        self._map = self._new(capacity)

    def _new(self, rows: int):
        import mmap

        size = max(rows * self.k * self.dtype.itemsize, 1)
        if hasattr(mmap, "MAP_PRIVATE"):  # POSIX: private, so a fork shares it copy-on-write
            return mmap.mmap(-1, size, flags=mmap.MAP_PRIVATE)
        return mmap.mmap(-1, size)  # Windows: anonymous maps take no flags

    def _resize(self, rows: int) -> None:
        import numpy as np

        size = max(rows * self.k * self.dtype.itemsize, 1)
        try:
            self._map.resize(size)  # Linux: mremap, which moves pages rather than bytes
        except (SystemError, OSError, ValueError):  # no mremap: a new map and one copy
            new = self._new(rows)
            keep = min(rows, self.capacity) * self.k * self.dtype.itemsize
            np.frombuffer(new, np.uint8, keep)[:] = np.frombuffer(self._map, np.uint8, keep)
            self._map.close()
            self._map = new
        self.capacity = rows

    def _view(self, rows: int):
        import numpy as np

        return np.frombuffer(self._map, self.dtype, rows * self.k).reshape(rows, self.k)

    def write(self, at: int, rows) -> None:
        m = rows.shape[0]
        if at + m > self.capacity:
            self._resize(max(2 * self.capacity, at + m))
        if self.k:
            # the view is dropped before the next resize (a map with views cannot be resized)
            self._view(self.capacity)[at : at + m] = rows[:, self.columns]

    def finish(self, rows: int):
        import numpy as np

        if rows == 0 or self.k == 0:
            return np.zeros((rows, self.k), dtype=self.dtype)
        if rows < self.capacity:
            self._resize(rows)  # gives the pages of the unused rows back
        return self._view(rows)
