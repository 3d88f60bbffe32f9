"""Figures. This is the only package that imports matplotlib (Agg backend, files only)."""
