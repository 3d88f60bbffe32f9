"""Down-sampling of long time series for line plots, keeping what a line drawing shows.

A line drawn through n >> pixel-width samples paints, in each pixel column, a vertical stroke
from the column's lowest to its highest sample, joined to the neighbouring columns through the
column's first and last samples. Keeping those four samples per column (the M4 aggregation of
Jugel et al., VLDB 2014) draws the same picture from at most four points per column; every
peak, trough and endpoint survives. Pure numpy: no matplotlib here.
"""

from __future__ import annotations

import numpy as np


def _first_per_bucket(mask: np.ndarray, bucket: np.ndarray) -> np.ndarray:
    """Index of the first ``True`` of ``mask`` in every bucket that has one."""
    hits = np.flatnonzero(mask)
    if hits.size == 0:
        return hits
    # buckets are non-decreasing along the samples, so the first hit per bucket is where
    # the bucket number of the hits changes
    keep = np.ones(hits.size, dtype=bool)
    keep[1:] = bucket[hits[1:]] != bucket[hits[:-1]]
    return hits[keep]


def decimate_indices(x: np.ndarray, y: np.ndarray, n_buckets: int) -> np.ndarray:
    """Indices of the samples that draw the same line as all of them (M4 per x bucket).

    The x range is split into ``n_buckets`` equal buckets; each keeps its first and last
    sample, its minimum and maximum of ``y``, and its first non-finite ``y`` (so a gap in the
    line stays a gap). With at least one bucket per pixel column the drawing is unchanged.

    Parameters
    ----------
    x : sample positions [any unit], non-decreasing (time or distance)
    y : sample values [any unit], same length; NaN and inf allowed
    n_buckets : number of x buckets [-], e.g. the figure's width in pixels

    Returns
    -------
    numpy.ndarray
        Sorted, unique integer indices into ``x``/``y``: always the first and the last sample,
        at most ``5 * n_buckets`` of them. All indices when the series is short, when ``x``
        is not finite and non-decreasing (nothing safe to merge), or when ``n_buckets < 1``.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of the same length, got {x.shape} and {y.shape}")
    n = x.size
    if n_buckets < 1 or n <= 4 * n_buckets:
        return np.arange(n)
    dx = np.diff(x)
    if not (np.isfinite(x[0]) and np.isfinite(x[-1]) and np.all(dx >= 0.0)):  # NaN fails too
        return np.arange(n)
    span = x[-1] - x[0]
    if span > 0.0:
        bucket = np.minimum(((x - x[0]) * (n_buckets / span)).astype(np.int64), n_buckets - 1)
    else:  # every sample at one x: a single vertical stroke
        bucket = np.zeros(n, dtype=np.int64)
    new = np.ones(n, dtype=bool)
    new[1:] = bucket[1:] != bucket[:-1]
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:] - 1, n - 1)
    finite = np.isfinite(y)
    yf = np.where(finite, y, np.nan)
    with np.errstate(invalid="ignore"):  # an all-NaN bucket gives NaN, which matches nothing
        lo = np.fmin.reduceat(yf, starts)
        hi = np.fmax.reduceat(yf, starts)
    seg = np.cumsum(new) - 1  # bucket ordinal of every sample
    parts = [
        starts,
        ends,
        _first_per_bucket(yf == lo[seg], seg),
        _first_per_bucket(yf == hi[seg], seg),
        _first_per_bucket(~finite, seg),
    ]
    return np.unique(np.concatenate(parts))


__all__ = ["decimate_indices"]
