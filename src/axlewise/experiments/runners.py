"""Sweep runners: in this process, a pool of local worker processes, or a Dask cluster.

All three call :func:`axlewise.experiments.execute.execute_run` for every run that is not yet
recorded in the output folder, so they produce the same files bit for bit (each run is
deterministic and independent); only the timing columns differ.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..io import atomic_path
from .definition import Experiment, RunSpec, load_experiment
from .execute import RUNS_DIR, Interrupted, execute_run, is_finished, write_row

ProgressFn = Callable[["SweepProgress"], None]
POOL_ATTEMPTS = 3  # fresh pools tried when worker processes die


@dataclass
class SweepProgress:
    """Counts reported to a progress callback after every finished run (and periodically).

    Attributes
    ----------
    total : runs in the experiment
    skipped : runs already recorded when the sweep started (counted in ``done``)
    done : runs recorded, failed ones included
    failed : runs that raised (``stop_reason = 'error'``)
    running_fraction : sum of the route share done by the runs in flight (local runs only) [-]
    last : the summary row of the run that just finished, if any
    phase : what the sweep is doing: ``validating``, ``queued`` (inputs checked, nothing run
        yet), ``compiling`` (the kernel, before any local run), ``running``, ``writing figures``,
        ``done``
    running : runs in flight (local runs; a Dask sweep counts every submitted run as queued)
    km_total : route length of the runs this sweep executes (skipped runs left out) [km]
    km_done : route length done so far by this sweep, runs in flight included [km]
    states : run key -> ``queued``, ``running``, ``done`` or ``failed`` (runs this sweep executes;
        a Dask sweep reports only ``queued``, ``done`` and ``failed``)
    shares : run key -> share of its route done [-] (runs in flight, local runners)
    """

    total: int
    skipped: int = 0
    done: int = 0
    failed: int = 0
    running_fraction: float = 0.0
    last: dict[str, Any] | None = None
    phase: str = "validating"
    running: int = 0
    km_total: float = 0.0
    km_done: float = 0.0
    states: dict[str, str] = field(default_factory=dict)
    shares: dict[str, float] = field(default_factory=dict)

    @property
    def remaining(self) -> int:
        """Runs not recorded yet."""
        return self.total - self.done

    @property
    def queued(self) -> int:
        """Runs waiting for a worker."""
        return max(self.remaining - self.running, 0)


@dataclass
class SweepResult:
    """What a sweep did: the rows of the runs it executed and the keys it skipped."""

    experiment: Experiment
    out_dir: Path
    executed: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    wall_time_s: float = 0.0
    files: list[Path] = field(default_factory=list)


class SweepInterrupted(KeyboardInterrupt):
    """A Ctrl-C stopped the sweep: ``saved`` of ``total`` runs are recorded in ``out_dir`` and a
    later sweep into the same folder resumes from them (a ``KeyboardInterrupt``, so code that
    catches that keeps working)."""

    def __init__(self, saved: int, total: int, out_dir: Path):
        super().__init__(f"interrupted: {saved} of {total} runs saved in {out_dir}")
        self.saved, self.total, self.out_dir = saved, total, Path(out_dir)


# --------------------------------------------------------------------------- workers
_STOP = None  # shared flag of a local worker process: set by the parent to cancel in-flight runs
_SLOTS = None  # shared progress array (route share done per run index)


def _init_worker(stop, slots) -> None:
    import signal

    global _STOP, _SLOTS
    _STOP, _SLOTS = stop, slots
    # Ctrl-C goes to the parent, which cancels the runs through the shared flag, so a worker
    # is never interrupted in the middle of writing a file
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _pool_run(spec: RunSpec, out_dir: str, slot: int) -> dict[str, Any]:
    def cb(d: float, total: float) -> None:
        if _SLOTS is not None:
            _SLOTS[slot] = d / total if total > 0 else 1.0
        if _STOP is not None and _STOP.value:
            raise KeyboardInterrupt

    return execute_run(spec, out_dir, cb)


def dask_run(spec: dict[str, Any], out_dir: str) -> dict[str, Any]:
    """The task a Dask worker runs (plain-dict input, so the worker needs only axlewise)."""
    return execute_run(spec, out_dir)


# --------------------------------------------------------------------------- sweep
def _write_experiment(exp: Experiment, out: Path) -> Path:
    import json

    p = out / "experiment.json"
    with atomic_path(p) as tmp:
        tmp.write_text(
            json.dumps(
                {
                    "name": exp.name,
                    "description": exp.description,
                    "source": exp.source,
                    **exp.meta,
                    "runs": [r.to_json() for r in exp.runs],
                },
                indent=1,
            ),
            encoding="utf-8",
        )
    return p


def prepare_folder(exp: Experiment, out: Path) -> None:
    """Create the output folder and write ``experiment.json``: the writability check done before
    any simulation starts (an OS error becomes one :class:`InputError`)."""
    try:
        (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
        _write_experiment(exp, out)
    except OSError as exc:
        raise InputError(
            f"cannot write the output folder: {exc.strerror or exc}", source=str(out)
        ) from None


def _clean_temporaries(out: Path) -> None:
    for p in (out / RUNS_DIR).glob(".*.tmp"):
        with contextlib.suppress(OSError):
            p.unlink()


def _route_length(spec: RunSpec, cache: dict[str, float]) -> float:
    if spec.route not in cache:
        try:
            from ..road import load_route

            cache[spec.route] = float(load_route(spec.route).length_m)
        except Exception:
            cache[spec.route] = 0.0
    return cache[spec.route]


def run_experiment(
    experiment: str | Path | Experiment = "study",
    out_dir: str | Path | None = None,
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    progress: ProgressFn | None = None,
    report: bool = True,
    only: Sequence[str] | None = None,
) -> SweepResult:
    """Run every run of an experiment that is not recorded yet in ``out_dir``; write the summary.

    Parameters
    ----------
    experiment
        Built-in name (``study``), path to an experiment TOML, or a loaded :class:`Experiment`.
        It is validated completely before any run starts (:class:`InputError` otherwise).
    out_dir
        Output folder (default ``out/<experiment name>``). Re-running into the same folder
        skips the runs already recorded (runs that raised are retried).
    workers
        Local worker processes (default: one per core, at most one per pending run);
        ``1`` runs everything in this process.
    scheduler
        A Dask scheduler address (``tcp://host:port``) or a ``dask.distributed.Client``; the
        runs are then submitted to that cluster and ``workers`` is ignored. The output folder
        must be reachable at the same path from every Dask worker.
    progress
        Called with a :class:`SweepProgress` after every finished run and a few times a second.
    report
        Write ``summary.parquet``, ``summary.csv``, the figures and ``report.html`` at the end
        (also after a Ctrl-C, for the runs recorded so far).
    only
        Restrict the sweep to these run keys (the others are left as they are).

    Returns
    -------
    SweepResult

    Raises
    ------
    KeyboardInterrupt
        After a Ctrl-C: in-flight runs are cancelled and nothing half-written is left; the
        recorded runs stay and a later sweep resumes from them.
    """
    exp = experiment if isinstance(experiment, Experiment) else load_experiment(experiment)
    if workers is not None and workers < 1:
        raise InputError("workers must be at least 1", source="option --workers", value=workers)
    out = Path(out_dir) if out_dir is not None else Path("out") / exp.name
    prepare_folder(exp, out)
    res = SweepResult(experiment=exp, out_dir=out)
    wanted = set(only) if only is not None else None
    pending: list[RunSpec] = []
    for r in exp.runs:
        if wanted is not None and r.key not in wanted:
            continue
        if is_finished(out, r.key):
            res.skipped.append(r.key)
        else:
            pending.append(r)
    total = len(pending) + len(res.skipped)
    state = SweepProgress(
        total=total,
        skipped=len(res.skipped),
        done=len(res.skipped),
        states={r.key: "queued" for r in pending},
    )
    # longest routes first: the pool's last runs are short, which evens out the workers' ends
    lengths: dict[str, float] = {}
    pending.sort(key=lambda r: -_route_length(r, lengths))
    km_of = {r.key: _route_length(r, lengths) / 1e3 for r in pending}
    state.km_total = sum(km_of.values())
    finished_km = [0.0]  # of the runs recorded by this sweep
    t0 = time.perf_counter()

    def record(row: dict[str, Any]) -> None:
        finished_km[0] += km_of.get(row["key"], 0.0)
        state.km_done = finished_km[0]
        res.rows[row["key"]] = row
        res.executed.append(row["key"])
        state.done += 1
        if row.get("stop_reason") == "error":
            res.failed.append(row["key"])
            state.failed += 1
        state.last = row
        state.states[row["key"]] = "failed" if row.get("stop_reason") == "error" else "done"
        state.shares.pop(row["key"], None)
        if progress is not None:
            progress(state)

    state.phase = "queued"  # inputs checked, every pending run waits
    if progress is not None:
        progress(state)
    interrupted = False
    try:
        if not pending:
            pass
        elif scheduler is not None:
            state.phase = "running"  # the Dask workers compile (or load) the kernel themselves
            _run_dask(pending, out, scheduler, record)
        else:
            n = min(len(pending), workers if workers is not None else (os.cpu_count() or 1))
            from ..sim import compile_kernel

            state.phase = "compiling"
            if progress is not None:
                progress(state)
            # once here, before any run; pool workers load it from numba's disk cache
            compile_kernel(sorted({r.strategy for r in pending}))
            state.phase = "running"
            if n <= 1:
                _run_inline(pending, out, record, state, progress, km_of, finished_km)
            else:
                todo = pending
                for attempt in range(POOL_ATTEMPTS):
                    # a worker process that dies (killed, out of memory, a crash in compiled
                    # code) breaks the whole pool: the runs it took down go to a fresh pool
                    todo = _run_pool(
                        todo,
                        out,
                        n,
                        record,
                        state,
                        progress,
                        km_of,
                        finished_km,
                        last=attempt == POOL_ATTEMPTS - 1,
                    )
                    if not todo:
                        break
    except KeyboardInterrupt:
        interrupted = True
        # counted on disk: a pool worker may have written a run the parent had not collected yet
        keys = [r.key for r in exp.runs if wanted is None or r.key in wanted]
        raise SweepInterrupted(sum(is_finished(out, k) for k in keys), total, out) from None
    except BaseException:
        interrupted = True
        raise
    finally:
        res.wall_time_s = time.perf_counter() - t0
        if scheduler is None or not interrupted:
            _clean_temporaries(out)  # no writer is active any more
        if report:
            from .outputs import write_outputs

            state.phase, state.running, state.last = "writing figures", 0, None
            if progress is not None and not interrupted:
                progress(state)
            try:
                res.files = write_outputs(out)
            except Exception:
                if not interrupted:
                    raise
    state.phase = "done"
    if progress is not None:
        progress(state)
    return res


def _run_inline(
    pending: list[RunSpec],
    out: Path,
    record: Callable[[dict], None],
    state: SweepProgress | None = None,
    progress: ProgressFn | None = None,
    km_of: dict[str, float] | None = None,
    finished_km: list[float] | None = None,
) -> None:
    shown = [0.0]  # when the display was last told
    for spec in pending:

        def cb(
            d: float,
            total: float,
            _km: float = (km_of or {}).get(spec.key, 0.0),
            _key: str = spec.key,
        ) -> None:
            if state is None or progress is None:
                return
            now = time.perf_counter()
            if now - shown[0] < 0.5:  # a few times a second is enough for a display
                return
            shown[0] = now
            state.running_fraction = d / total if total > 0 else 1.0
            state.shares[_key] = state.running_fraction
            state.km_done = (finished_km[0] if finished_km else 0.0) + state.running_fraction * _km
            state.last = None
            progress(state)

        if state is not None:
            state.running = 1
            state.states[spec.key] = "running"
            state.shares[spec.key] = 0.0
            if progress is not None:
                state.last = None
                progress(state)
        try:
            row = execute_run(spec, out, cb)
        except Interrupted:
            raise KeyboardInterrupt from None
        if state is not None:
            state.running, state.running_fraction = 0, 0.0
        record(row)


def _run_pool(
    pending: list[RunSpec],
    out: Path,
    n: int,
    record: Callable[[dict], None],
    state: SweepProgress,
    progress: ProgressFn | None,
    km_of: dict[str, float] | None = None,
    finished_km: list[float] | None = None,
    last: bool = True,
) -> list[RunSpec]:
    """Run ``pending`` on a fresh pool; return the runs lost to a broken pool (unless ``last``:
    then they are recorded as errors)."""
    from concurrent.futures.process import BrokenProcessPool

    broken: list[RunSpec] = []
    ctx = mp.get_context("spawn")  # clean workers, like a cluster's: no inherited state
    stop = ctx.Value("b", 0)
    slots = ctx.Array("d", len(pending))
    pool = ProcessPoolExecutor(n, mp_context=ctx, initializer=_init_worker, initargs=(stop, slots))
    # the workers start while SIGINT is ignored (a spawned child inherits that), so a Ctrl-C
    # sent to the whole process group never hits one in its start-up, before _init_worker
    import signal
    import threading

    main = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        futs = {
            pool.submit(_pool_run, spec, str(out), k): (k, spec) for k, spec in enumerate(pending)
        }
    finally:
        if main:
            signal.signal(signal.SIGINT, old)
    live = set(futs)
    try:
        while live:
            done, live = wait(live, timeout=0.5, return_when=FIRST_COMPLETED)
            for f in done:
                k, spec = futs[f]
                try:
                    row = f.result()
                except Interrupted:
                    continue
                except BrokenProcessPool as exc:
                    if not last:
                        broken.append(spec)
                        continue
                    row = {
                        **spec.inputs(),
                        "stop_reason": "error",
                        "error": f"worker process died: {exc}",
                    }
                    write_row(out, spec.key, row)
                except Exception as exc:  # e.g. the run's inputs could not be sent to the worker
                    row = {
                        **spec.inputs(),
                        "stop_reason": "error",
                        "error": f"{type(exc).__name__}: {exc}",
                    }
                    write_row(out, spec.key, row)
                slots[k] = 0.0
                record(row)
            state.running = min(n, len(live))  # the workers take the runs in submission order
            order = sorted(live, key=lambda f: futs[f][0])
            for j, f in enumerate(order):
                k, spec = futs[f]
                state.states[spec.key] = "running" if j < n else "queued"
                if j < n:
                    state.shares[spec.key] = float(slots[k])
            if progress is not None:
                state.running_fraction = float(sum(slots[futs[f][0]] for f in live))
                state.km_done = (finished_km[0] if finished_km else 0.0) + sum(
                    slots[futs[f][0]] * (km_of or {}).get(futs[f][1].key, 0.0) for f in live
                )
                state.last = None
                progress(state)
    except BaseException:
        stop.value = 1  # in-flight runs stop at their next chunk and write nothing
        for f in live:
            f.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return broken


def _run_dask(
    pending: list[RunSpec], out: Path, scheduler: str | Any, record: Callable[[dict], None]
) -> None:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise InputError(
            "--scheduler needs dask.distributed: pip install 'axlewise[dask]'",
            source="option --scheduler",
            value=str(scheduler),
        ) from None
    own = not isinstance(scheduler, Client)
    try:
        client = Client(scheduler, timeout="20s") if own else scheduler
    except OSError as exc:
        raise InputError(
            f"cannot connect to the Dask scheduler: {exc}",
            source="option --scheduler",
            value=str(scheduler),
        ) from None
    out_s = str(out.resolve())
    try:
        futs = {}
        for spec in pending:
            # the task key is the run key: a resubmission (or a retry after a worker died)
            # is the same task, and its files are written atomically, so nothing duplicates
            f = client.submit(
                dask_run, spec.to_json(), out_s, key=f"axlewise-run-{spec.key}", pure=False
            )
            futs[f] = spec
        try:
            for f in as_completed(list(futs)):
                spec = futs[f]
                try:
                    row = f.result()
                except Interrupted:
                    continue
                except Exception as exc:  # e.g. KilledWorker after repeated worker deaths
                    row = {
                        **spec.inputs(),
                        "stop_reason": "error",
                        "error": f"{type(exc).__name__}: {exc}",
                    }
                    write_row(out, spec.key, row)
                record(row)
        except BaseException:
            client.cancel(list(futs))
            raise
    finally:
        if own:
            client.close()


__all__ = [
    "SweepInterrupted",
    "SweepProgress",
    "SweepResult",
    "dask_run",
    "prepare_folder",
    "run_experiment",
]
