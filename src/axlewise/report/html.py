"""A self-contained ``report.html``: summary table plus every figure, embedded."""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ..io import atomic_path

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2em auto;max-width:1200px;color:#222}
h1{font-size:1.5em} h2{font-size:1.2em;margin-top:2em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85em} td,th{border:1px solid #ccc;padding:3px 6px;text-align:right}
th{background:#f3f3f3} td:first-child,th:first-child{text-align:left}
figure{margin:1em 0} img{max-width:100%} figcaption{color:#555;font-size:.9em}
.note{color:#555;font-size:.9em}
"""


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


def write_report(
    path: str | Path,
    title: str,
    summary: pd.DataFrame,
    figures: Sequence[tuple[str, Path]],
    notes: Sequence[str] = (),
) -> Path:
    """Write the report atomically.

    Parameters
    ----------
    path : output file
    title : page title
    summary : one row per run (columns are shown as they are; floats with 4 significant digits)
    figures : (caption, PNG path) pairs, embedded in order
    notes : paragraphs of plain text shown under the title
    """
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"]
    parts.append(f"<h1>{html.escape(title)}</h1>")
    for n in notes:
        parts.append(f"<p class='note'>{html.escape(n)}</p>")
    parts.append("<h2>Summary</h2>")
    parts.append(summary.to_html(index=False, float_format=lambda x: f"{x:.4g}", border=0, na_rep="-"))
    parts.append("<h2>Figures</h2>")
    for caption, fig in figures:
        parts.append(f"<figure>{_img(Path(fig))}<figcaption>{html.escape(caption)}</figcaption></figure>")
    parts.append("</body></html>")
    out = Path(path)
    with atomic_path(out) as tmp:
        tmp.write_text("\n".join(parts), encoding="utf-8")
    return out
