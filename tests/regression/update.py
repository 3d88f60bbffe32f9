"""Regenerate the golden summaries on purpose: ``python -m tests.regression.update``.

Prints the figures that changed against the current ``golden.json`` before writing the new
file (atomically), so the change can be reviewed alongside the model change that caused it.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

from .cells import CELLS, cell_id, cell_summary, differences

GOLDEN = Path(__file__).with_name("golden.json")


def main() -> int:
    old = json.loads(GOLDEN.read_text()) if GOLDEN.exists() else {}
    new = {}
    for cell in CELLS:
        key = cell_id(cell)
        new[key] = cell_summary(cell)
        diff = differences(old.get(key, {}), new[key]) if key in old else ["new cell"]
        print(f"{key}: {'unchanged' if not diff else ''}")
        for line in diff:
            print(f"    {line}")
    tmp = GOLDEN.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(new, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, GOLDEN)
    print(f"wrote {GOLDEN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
