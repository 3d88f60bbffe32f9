"""Down-sampling for line plots keeps what the line shows: extremes, endpoints, gaps, order."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from axlewise.plots.decimate import decimate_indices


def _series(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.exponential(1.0, n))  # non-uniform spacing, like time + distance triggers
    x[n // 3 : n // 3 + 50] = x[n // 3]  # a standstill: repeated x
    y = np.sin(x / 50.0) + 0.3 * rng.standard_normal(n)
    y[n // 2] = 25.0  # one-sample spikes must survive
    y[n // 2 + 7] = -30.0
    return x, y


def test_keeps_endpoints_extremes_and_order():
    x, y = _series(200_000)
    i = decimate_indices(x, y, 1000)
    assert i[0] == 0 and i[-1] == x.size - 1
    assert y[i].max() == y.max() and y[i].min() == y.min()
    assert np.all(np.diff(i) > 0)  # sorted, unique
    assert np.all(np.diff(x[i]) >= 0)  # time stays monotone
    assert i.size <= 4 * 1000


def test_keeps_every_bucket_extremes():
    x, y = _series(50_000, seed=3)
    nb = 300
    i = decimate_indices(x, y, nb)
    b = np.minimum(((x - x[0]) / (x[-1] - x[0]) * nb).astype(int), nb - 1)
    kept = np.zeros(x.size, dtype=bool)
    kept[i] = True
    for k in np.unique(b):
        m = b == k
        assert y[m & kept].max() == y[m].max()
        assert y[m & kept].min() == y[m].min()
        first, last = np.flatnonzero(m)[[0, -1]]
        assert kept[first] and kept[last]


def test_gaps_stay_gaps():
    x, y = _series(100_000, seed=1)
    y[40_000:40_010] = np.nan
    y[70_000] = np.inf
    i = decimate_indices(x, y, 500)
    assert np.isnan(y[i]).any() and np.isinf(y[i]).any()
    assert np.nanmax(y[i][np.isfinite(y[i])]) == np.max(y[np.isfinite(y)])


def test_short_or_unsafe_series_unchanged():
    x, y = _series(1_000)
    np.testing.assert_array_equal(decimate_indices(x, y, 1000), np.arange(1_000))
    x, y = _series(20_000)
    x[5] = x[4] - 1.0  # not monotone: nothing can be merged safely
    np.testing.assert_array_equal(decimate_indices(x, y, 100), np.arange(20_000))
    y = np.arange(5000.0)
    y[100] = 1e4
    i = decimate_indices(np.zeros(5000), y, 10)  # one x: first, last and the extremes
    np.testing.assert_array_equal(i, [0, 100, 4999])
    with pytest.raises(ValueError):
        decimate_indices(np.arange(10.0), np.arange(9.0), 2)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.one_of(st.floats(-1e6, 1e6), st.sampled_from([np.nan, np.inf, -np.inf])),
        min_size=2,
        max_size=3000,
    ),
    st.integers(1, 200),
    st.integers(0, 2**31 - 1),
)
def test_properties(values, n_buckets, seed):
    y = np.asarray(values)
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.integers(0, 3, y.size)).astype(float)  # steps of 0, 1 or 2: repeats too
    i = decimate_indices(x, y, n_buckets)
    assert i[0] == 0 and i[-1] == y.size - 1
    assert np.all(np.diff(i) > 0)
    assert i.size <= min(y.size, 5 * n_buckets)
    fin = np.isfinite(y)
    if fin.any():
        assert y[i][np.isfinite(y[i])].max() == y[fin].max()
        assert y[i][np.isfinite(y[i])].min() == y[fin].min()
    assert np.isfinite(y[i]).all() == fin.all()  # a gap anywhere is still a gap


def test_drawing_unchanged():
    """A line through the kept samples paints (almost) the same pixels as through all of them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x, y = _series(100_000, seed=2)

    def render(idx):
        fig, ax = plt.subplots(figsize=(4, 2), dpi=100)
        ax.plot(x[idx], y[idx], lw=0.7, color="k")
        ax.set_xlim(x[0], x[-1])
        ax.set_ylim(-35, 30)
        ax.set_axis_off()
        fig.canvas.draw()
        img = np.asarray(fig.canvas.buffer_rgba())[..., 0].astype(int)
        plt.close(fig)
        return img

    full = render(np.arange(x.size))
    dec = decimate_indices(x, y, 400)  # one bucket per pixel column of a 4 in x 100 dpi figure
    assert dec.size < x.size / 20
    changed = np.abs(render(dec) - full) > 64
    assert changed.mean() < 0.01
