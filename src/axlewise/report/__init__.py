"""Self-contained HTML reports of a run comparison (figures embedded as PNG data URIs)."""

from .html import write_report

__all__ = ["write_report"]
