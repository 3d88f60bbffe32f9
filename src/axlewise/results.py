"""Simulation results: one tidy table (a row per recorded sample) plus metadata.

Columns are unit-suffixed and axle/wheel numbered from the front, 1-based (``axle2_em_force_n``,
``wheel1L_fy_n``); see ``docs/nomenclature.md``. Each recorded power ``power_<x>_w`` has its
energy integral ``energy_<x>_j`` beside it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .io import atomic_path


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The outcome of one run.

    Attributes
    ----------
    table : pandas.DataFrame
        Tidy time series, one row per recorded sample.
    metadata : dict
        Inputs (vehicle, route, strategy, mu, overrides), versions, ``stop_reason``,
        ``wall_time_s``, ``real_time_factor`` and anything else JSON-serialisable.
    """

    table: pd.DataFrame
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def stop_reason(self) -> str:
        """Which stop condition ended the run (``distance``, ``rollover``, ``stall``, ...)."""
        return str(self.metadata.get("stop_reason", "unknown"))

    @property
    def n_axles(self) -> int:
        """Number of axles, from the metadata or the table's columns."""
        if "n_axles" in self.metadata:
            return int(self.metadata["n_axles"])
        n = 0
        while f"axle{n + 1}_fz_n" in self.table.columns:
            n += 1
        return n

    def to_pandas(self) -> pd.DataFrame:
        """The tidy table (a shallow copy: columns can be added without touching the result)."""
        return self.table.copy(deep=False)

    def column(self, name: str) -> np.ndarray:
        """One column as a float array; a clear error names the missing column."""
        if name not in self.table.columns:
            raise KeyError(
                f"result has no column '{name}'; it has {len(self.table.columns)} columns, e.g. {list(self.table.columns[:8])}"
            )
        return self.table[name].to_numpy(dtype=np.float64)

    def to_parquet(self, path: str | Path) -> Path:
        """Write the table with the metadata (JSON) in the file's schema; atomic."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        tbl = pa.Table.from_pandas(self.table, preserve_index=False)
        meta = dict(tbl.schema.metadata or {})
        meta[b"axlewise"] = json.dumps(self.metadata, default=_json_default).encode()
        tbl = tbl.replace_schema_metadata(meta)
        path = Path(path)
        # no dictionary pages (floats almost never repeat: building and dropping the
        # dictionaries was 2/3 of the write) and float bytes split into streams, which zstd
        # compresses better: ~3x faster and ~0.45x the size of pyarrow's defaults, lossless
        floats = [f.name for f in tbl.schema if pa.types.is_floating(f.type)]
        with atomic_path(path) as tmp:
            pq.write_table(
                tbl,
                tmp,
                compression="zstd",
                use_dictionary=False,
                column_encoding=dict.fromkeys(floats, "BYTE_STREAM_SPLIT"),
            )
        return path

    @classmethod
    def from_parquet(cls, path: str | Path) -> SimulationResult:
        """Read a result written by :meth:`to_parquet`."""
        import pyarrow.parquet as pq

        tbl = pq.read_table(path)
        raw = (tbl.schema.metadata or {}).get(b"axlewise", b"{}")
        return cls(tbl.to_pandas(), json.loads(raw.decode()))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "model_dump"):
        return obj.model_dump(mode="json")
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")
