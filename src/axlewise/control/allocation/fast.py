"""Low-overhead Python entry to the compiled strategies, for many calls from Python.

Calling a compiled strategy with its NamedTuple arguments from Python costs several
microseconds of argument typing. :class:`Allocator` keeps everything preallocated and calls a
thin compiled wrapper with a packed problem (one ``(17, n)`` array, rows in
``ProblemArrays._fields`` order), which brings a call from Python below a microsecond or two.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ...errors import InputError
from .efu import efu
from .ilplm import ilplm, ilplm_exact, ilplm_study
from .margin import ilplm_margin, plm_margin
from .plm import plm
from .problem import (
    PACKED_FIELDS,
    SUMMARY_SIZE,
    WORK_COLS,
    Allocation,
    AllocationArrays,
    AllocationProblem,
    ProblemArrays,
    make_params,
    new_state,
)
from .weighted import plm_weighted

N_FIELDS = len(PACKED_FIELDS)


@njit(cache=True)
def _views(packed, buf, out_i):
    # one flat float buffer holds forces/losses (6 n), the summary and the solver scratch:
    # fewer arguments make the call from Python cheaper
    n = packed.shape[1]
    out_f = buf[: 6 * n].reshape((6, n))
    summary = buf[6 * n : 6 * n + SUMMARY_SIZE]
    work = buf[6 * n + SUMMARY_SIZE :].reshape((n, WORK_COLS))
    prob = ProblemArrays(
        packed[0],
        packed[1],
        packed[2],
        packed[3],
        packed[4],
        packed[5],
        packed[6],
        packed[7],
        packed[8],
        packed[9],
        packed[10],
        packed[11],
        packed[12],
        packed[13:17],
    )
    out = AllocationArrays(
        out_f[0],
        out_f[1],
        out_i[0],
        out_i[1],
        out_f[2],
        out_f[3],
        summary,
        work,
        out_f[4],
        out_f[5],
    )
    return prob, out


@njit(cache=True)
def _efu_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return efu(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _plm_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return plm(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _ilplm_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return ilplm(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _ilplm_exact_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return ilplm_exact(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _ilplm_study_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return ilplm_study(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _plm_margin_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return plm_margin(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _plm_weighted_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return plm_weighted(prob, request_n, time_s, params, state, out)


@njit(cache=True)
def _ilplm_margin_packed(packed, request_n, time_s, params, state, buf, out_i):
    prob, out = _views(packed, buf, out_i)
    return ilplm_margin(prob, request_n, time_s, params, state, out)


@njit
def _generic_packed(fn, packed, request_n, time_s, params, state, buf, out_i):
    # for user-registered strategies (a function argument: compiled per process, not cached)
    prob, out = _views(packed, buf, out_i)
    return fn(prob, request_n, time_s, params, state, out)


PACKED = {
    "efu": _efu_packed,
    "plm": _plm_packed,
    "ilplm": _ilplm_packed,
    "ilplm-exact": _ilplm_exact_packed,
    "ilplm-study": _ilplm_study_packed,
    "plm-margin": _plm_margin_packed,
    "plm-weighted": _plm_weighted_packed,
    "ilplm-margin": _ilplm_margin_packed,
}


def pack(problem: AllocationProblem) -> np.ndarray:
    """The ``(17, n)`` packed array of a problem (rows in ``PACKED_FIELDS`` order)."""
    return np.ascontiguousarray(
        np.stack([np.asarray(getattr(problem, f), dtype=np.float64) for f in PACKED_FIELDS])
    )


class Allocator:
    """A strategy bound to preallocated arrays for problems of ``n_axles`` axles.

    Parameters
    ----------
    n_axles
        Number of axles of the problems it will solve.
    strategy
        Registered strategy name.
    params, state
        As for :func:`~.registry.allocate`; ``state`` persists across calls (hysteresis).

    Examples
    --------
    >>> alloc = Allocator(2, "plm")                      # doctest: +SKIP
    >>> status = alloc(pack(problem), problem.force_request_n)  # doctest: +SKIP
    >>> alloc.em_force_n, alloc.brake_force_n            # doctest: +SKIP
    """

    def __init__(self, n_axles: int, strategy: str = "plm", *, params=None, state=None) -> None:
        from .registry import get_strategy

        self.strategy = strategy
        self._fn = get_strategy(strategy)
        self._packed_fn = PACKED.get(strategy)
        self.n_axles = int(n_axles)
        self.params = (
            make_params() if params is None else np.ascontiguousarray(params, dtype=np.float64)
        )
        self.state = new_state() if state is None else state
        n = self.n_axles
        self.buf = np.zeros(6 * n + SUMMARY_SIZE + n * WORK_COLS)
        self.out_f = self.buf[: 6 * n].reshape(6, n)  # views into buf
        self.summary = self.buf[6 * n : 6 * n + SUMMARY_SIZE]
        self.work = self.buf[6 * n + SUMMARY_SIZE :].reshape(n, WORK_COLS)
        self.out_i = np.zeros((2, n), dtype=np.int64)

    def __call__(self, packed: np.ndarray, request_n: float, time_s: float = 0.0) -> int:
        """Solve one packed problem; results stay in this object's arrays. Returns the status code."""
        if self._packed_fn is not None:
            return self._packed_fn(
                packed, request_n, time_s, self.params, self.state, self.buf, self.out_i
            )
        if packed.shape != (N_FIELDS, self.n_axles):
            raise InputError(
                f"packed problem must have shape ({N_FIELDS}, {self.n_axles})", value=packed.shape
            )
        return _generic_packed(
            self._fn, packed, request_n, time_s, self.params, self.state, self.buf, self.out_i
        )

    @property
    def em_force_n(self) -> np.ndarray:
        """Machine force per axle of the last call [N]."""
        return self.out_f[0]

    @property
    def brake_force_n(self) -> np.ndarray:
        """Brake force per axle of the last call [N]."""
        return self.out_f[1]

    def result(self) -> Allocation:
        """The last call's result as an :class:`Allocation` (copies)."""
        out = AllocationArrays(
            self.out_f[0],
            self.out_f[1],
            self.out_i[0],
            self.out_i[1],
            self.out_f[2],
            self.out_f[3],
            self.summary,
            self.work,
            self.out_f[4],
            self.out_f[5],
        )
        return Allocation.from_arrays(self.strategy, out)
