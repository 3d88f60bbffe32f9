"""The result table the recorder fills: dtypes, growth in place, views, exact integral ends."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from axlewise.metrics import gained
from axlewise.results import SimulationResult
from axlewise.sim import columns as C


def _rows(n_axles: int, m: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = rng.normal(scale=1e4, size=(m, C.n_columns(n_axles)))
    names = C.column_names(n_axles)
    dtypes = C.column_dtypes(n_axles)
    for j, c in enumerate(names):
        if dtypes[j] == np.int8:  # codes are small integers in the kernel too
            rows[:, j] = rng.integers(0, 3, size=m)
        if c == "time_s":
            rows[:, j] = np.sort(rng.uniform(0.0, 100.0, size=m))
    return rows


def _fill(n_axles: int, chunks, precision: str = "mixed", hint: int = 16) -> C.ResultTable:
    t = C.ResultTable(n_axles, precision, rows_hint=hint)
    for c in chunks:
        t.append(c)
    return t


@pytest.mark.parametrize("n_axles", [2, 3])
@pytest.mark.parametrize("precision", ["mixed", "float64"])
def test_chunks_grow_the_table_in_place_and_keep_every_row(n_axles, precision):
    # 16 rows of capacity and chunks of 1..700 rows: many growths, a chunk larger than the
    # capacity, and a last chunk that leaves the capacity unused (cut at the end)
    sizes = [1, 7, 300, 700, 2, 64, 5]
    chunks = [_rows(n_axles, m, k) for k, m in enumerate(sizes)]
    df = _fill(n_axles, chunks, precision).frame()
    want = np.concatenate(chunks)
    assert list(df.columns) == C.column_names(n_axles)
    assert len(df) == sum(sizes)
    for j, (c, dt) in enumerate(zip(df.columns, C.column_dtypes(n_axles, precision), strict=True)):
        assert df[c].dtype == dt
        # what the column holds is the kernel's value in the column's dtype, exactly
        np.testing.assert_array_equal(df[c].to_numpy(), want[:, j].astype(dt))


def test_mixed_precision_dtypes_and_bytes_per_row():
    names = C.column_names(2)
    dtypes = dict(zip(names, C.column_dtypes(2), strict=True))
    assert dtypes["time_s"] == dtypes["distance_m"] == dtypes["soc"] == np.float64
    assert dtypes["energy_battery_j"] == dtypes["wheel1L_fx_n"] == np.float32
    assert dtypes["allocation_status"] == dtypes["axle1_em_on"] == np.int8
    df = _fill(2, [_rows(2, 100, 0)]).frame()
    per_row = sum(dt.itemsize for dt in dtypes.values())
    assert df.memory_usage(index=False).sum() == 100 * per_row
    # float64 throughout would be 8 bytes a column
    assert per_row < 0.5 * 8 * len(names)


def test_columns_are_views_of_one_block_per_dtype():
    df = _fill(2, [_rows(2, 50, 1), _rows(2, 50, 2)]).frame()
    a, b = df["wheel1L_fx_n"].to_numpy(), df["speed_mps"].to_numpy()
    # interleaved in one buffer (rows of the block): no copy per column, no concatenated parts
    assert np.may_share_memory(a, b) and not np.shares_memory(a, b)
    assert not np.may_share_memory(a, df["time_s"].to_numpy())


def test_empty_table():
    t = C.ResultTable(2)
    df = t.frame()
    assert len(df) == 0 and list(df.columns) == C.column_names(2)
    assert t.integral_ends() == {}


def _result(chunks):
    t = _fill(2, chunks)
    return SimulationResult(t.frame(), {"integral_ends": t.integral_ends()})


def test_gained_reads_the_exact_ends_of_its_own_table():
    chunks = [_rows(2, 40, 3), _rows(2, 40, 4)]
    want = np.concatenate(chunks)
    r = _result(chunks)
    j = C.column_names(2).index("energy_battery_j")
    exact = want[-1, j] - want[0, j]
    assert gained(r, "energy_battery_j") == exact
    # the float32 column alone gives the rounded difference
    x = r.table["energy_battery_j"].to_numpy()
    assert gained(r.table, "energy_battery_j") == float(np.float64(x[-1]) - np.float64(x[0]))
    assert gained(r.table, "energy_battery_j") != exact


def test_gained_falls_back_to_the_table_when_the_ends_are_not_its_own():
    r = _result([_rows(2, 40, 5)])
    col = "energy_battery_j"
    # a slice: other rows
    part = SimulationResult(r.table.iloc[:-3], r.metadata)
    x = part.table[col].to_numpy()
    assert gained(part, col) == float(np.float64(x[-1]) - np.float64(x[0]))
    # the same rows with an edited end value
    edited = r.table.copy()
    edited.loc[len(edited) - 1, col] = 7.0
    e = SimulationResult(edited, r.metadata)
    assert gained(e, col) == 7.0 - float(edited[col].iloc[0])


def test_frame_from_blocks_equals_the_plain_constructor():
    chunks = [_rows(3, 200, 6)]
    df = _fill(3, chunks).frame()
    plain = pd.DataFrame({c: df[c].to_numpy().copy() for c in df.columns})
    pd.testing.assert_frame_equal(df, plain)
    assert df.iloc[10:20].equals(plain.iloc[10:20])
