"""Golden regression: the summaries of a handful of closed-loop cells must not drift.

Any change above 1e-9 relative (energies, normalised energy, indices, closure) or of the stop
reason fails, unless ``golden.json`` is regenerated on purpose with
``python -m tests.regression.update`` and the diff reviewed.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from .cells import CELLS, RTOL_FAST, cell_id, cell_summary, differences

GOLDEN = json.loads(Path(__file__).with_name("golden.json").read_text())


def test_every_cell_has_a_golden_summary():
    assert sorted(GOLDEN) == sorted(cell_id(c) for c in CELLS)


@pytest.mark.slow
@pytest.mark.parametrize("cell", CELLS, ids=cell_id)
def test_cell_matches_golden(cell):
    diff = differences(GOLDEN[cell_id(cell)], cell_summary(cell))
    assert not diff, "drift against tests/regression/golden.json:\n" + "\n".join(diff)


@pytest.mark.slow
@pytest.mark.parametrize("cell", CELLS, ids=cell_id)
def test_cell_fast_tyre_close_to_golden(cell):
    # the default (fast) Magic Formula against the exact path's goldens (measured <= 1.1e-7)
    diff = differences(GOLDEN[cell_id(cell)], cell_summary(cell, "fast"), rtol=RTOL_FAST)
    assert not diff, "fast Magic Formula beyond RTOL_FAST of the goldens:\n" + "\n".join(diff)


def test_differences_detects_drift():
    # the comparison itself must be able to fail
    base = {"stop_reason": "distance", "energy_battery_kwh": 10.0, "index_study_p20": 0.8}
    assert differences(base, dict(base)) == []
    assert differences(base, {**base, "energy_battery_kwh": 10.0 * (1 + 1e-8)})
    assert not differences(base, {**base, "energy_battery_kwh": 10.0 * (1 + 1e-10)})
    assert differences(base, {**base, "stop_reason": "stall"})
    assert differences(base, {k: v for k, v in base.items() if k != "index_study_p20"})
    assert not differences(base, {**base, "energy_battery_kwh": 10.0 * (1 + 1e-6)}, rtol=1e-5)
    assert differences(base, {**base, "energy_battery_kwh": 10.0 * (1 + 1e-4)}, rtol=1e-5)
