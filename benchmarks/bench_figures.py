"""Figures + ``report.html`` of a comparison: seconds per figure and in total, new vs reference.

The reference is the same package at another git revision (default: where this branch left
``main``), unpacked into a temporary directory and imported as ``axlewise_ref`` in the same
process; both write the figures of the same results, alternately, so machine load hits both
alike. Medians of the repeats are printed, with the load average.

Results come from parquet files (``<strategy>.parquet`` in each directory given) or, with no
directory, from simulating the default comparison (rigid-4x4, r1758, efu/plm/ilplm, mu 0.4;
``--save DIR`` keeps them). Long runs: e.g. ``--route e20 --record-rate-hz 100``.

Run: ``python benchmarks/bench_figures.py [DIR ...] [--repeats 5] [--ref REV | --no-ref]``.

Baseline measured in the session that wrote the new code (2 shared cores, load avg 1.2-3.3;
noisy): default comparison, 3 runs of ~22 700 samples: 4.2-4.8 s at the reference, of which
~3.8 s in ``savefig``; e20 at 100 Hz recording, 3 runs of ~129 000 samples: 8.8-12 s.
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

import numpy as np
import pandas as pd

import axlewise.jobs as new_jobs
from axlewise import metrics
from axlewise.results import SimulationResult

FIGURE_FUNCTIONS = (
    "distance_time",
    "force_request",
    "yaw_rate_and_swa",
    "friction_circles",
    "lateral_deviation",
    "lateral_forces",
    "indices_vs_distance",
    "percentile_curves",
    "energy_bars",
    "axle_losses",
    "tradeoff",
)


def load_results(dirs: list[Path], args) -> list[tuple[str, dict[str, SimulationResult]]]:
    """``(name, {strategy: result})`` per directory, or one simulated comparison."""
    out = []
    for d in dirs:
        runs = {p.stem: SimulationResult.from_parquet(p) for p in sorted(d.glob("*.parquet"))}
        known = ("efu", "plm", "ilplm")  # the report's order
        order = sorted(runs, key=lambda s: known.index(s) if s in known else len(known))
        out.append((d.name, {s: runs[s] for s in order}))
    if not dirs:
        ovr = [f"sim.record_rate_hz={args.record_rate_hz}"] if args.record_rate_hz else None
        t = time.perf_counter()
        comp = new_jobs.run_comparison(
            args.vehicle, args.route, tuple(args.strategies), args.mu, overrides=ovr, figures=False
        )
        print(f"simulated {args.vehicle} on {args.route} in {time.perf_counter() - t:.1f} s")
        if args.save:
            for s, r in comp.results.items():
                r.to_parquet(Path(args.save) / f"{s}.parquet")
        out.append((f"{args.vehicle}/{args.route}", comp.results))
    return out


def comparison(runs: dict[str, SimulationResult]) -> new_jobs.Comparison:
    """The object ``write_figures`` takes; the summary is computed once, outside the timing."""
    comp = new_jobs.Comparison()
    comp.results = dict(runs)
    comp.summary = pd.DataFrame([{"strategy": s, **metrics.summary(r)} for s, r in runs.items()])
    return comp


def reference_package(rev: str, tmp: Path):
    """``axlewise`` at git revision ``rev``, importable as ``axlewise_ref``."""
    root = Path(__file__).resolve().parents[1]
    blob = subprocess.run(
        ["git", "-C", str(root), "archive", rev, "src/axlewise"], check=True, capture_output=True
    ).stdout
    with tarfile.open(fileobj=BytesIO(blob)) as tar:
        tar.extractall(tmp, filter="data")
    (tmp / "src" / "axlewise").rename(tmp / "axlewise_ref")
    sys.path.insert(0, str(tmp))
    return importlib.import_module("axlewise_ref.jobs")


class Timer:
    """Wraps the figure functions and ``save`` of one implementation: seconds per PNG written.

    A figure's time is the call that builds it plus the ``save`` that draws and encodes it.
    """

    def __init__(self, jobs_module) -> None:
        self.jobs = jobs_module
        pkg = jobs_module.__name__.rsplit(".", 1)[0]
        self.rp = importlib.import_module(f"{pkg}.plots.results")
        self.report = importlib.import_module(f"{pkg}.report")
        self.times: dict[str, float] = {}
        self._pending = 0.0
        for name in FIGURE_FUNCTIONS:
            setattr(self.rp, name, self._build(getattr(self.rp, name)))
        self.rp.save = self._save(self.rp.save)
        self.report.write_report = self._report(self.report.write_report)

    def _build(self, fn):
        def wrapped(*a, **k):
            t = time.perf_counter()
            fig = fn(*a, **k)
            self._pending += time.perf_counter() - t
            return fig

        return wrapped

    def _save(self, fn):
        def wrapped(fig, path, *a, **k):
            t = time.perf_counter()
            out = fn(fig, path, *a, **k)
            self.times[Path(path).stem] = self._pending + time.perf_counter() - t
            self._pending = 0.0
            return out

        return wrapped

    def _report(self, fn):
        def wrapped(*a, **k):
            t = time.perf_counter()
            out = fn(*a, **k)
            self.times["report.html"] = time.perf_counter() - t
            return out

        return wrapped

    def run(self, comp, out: Path) -> tuple[float, dict[str, float], list[Path]]:
        self.times = {}
        t = time.perf_counter()
        files = self.jobs.write_figures(comp, out)
        return time.perf_counter() - t, dict(self.times), files


def pixel_difference(a: Path, b: Path) -> str:
    """Share of pixels that differ by more than 1/4 of full scale in any channel."""
    from PIL import Image

    x = np.asarray(Image.open(a).convert("RGB"), dtype=np.int16)
    y = np.asarray(Image.open(b).convert("RGB"), dtype=np.int16)
    if x.shape != y.shape:
        return f"size {x.shape[1]}x{x.shape[0]} vs {y.shape[1]}x{y.shape[0]}"
    return f"{100.0 * np.mean(np.abs(x - y).max(axis=2) > 64):.3f} % px"


def reference_revision(rev: str | None) -> str:
    """``rev``, or the commit where this branch left ``main``."""
    if rev:
        return rev
    root = Path(__file__).resolve().parents[1]
    cmd = ["git", "-C", str(root), "merge-base", "HEAD", "main"]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()


def bench(name: str, runs: dict, impls: dict[str, Timer], repeats: int, tmp: Path, keep) -> None:
    """Time every implementation on one comparison, alternately; print medians per figure."""
    comp = comparison(runs)
    n = len(runs)
    rows = ", ".join(f"{s} {len(r.table)}" for s, r in runs.items())
    print(f"\n{name}: {n} runs ({rows} samples); load average {os.getloadavg()[0]:.2f} at start")
    totals: dict[str, list[float]] = {k: [] for k in impls}
    per: dict[str, list[dict[str, float]]] = {k: [] for k in impls}
    files: dict[str, list[Path]] = {}
    for rep in range(repeats + 1):  # round 0 warms caches and fonts; not counted
        for k, timer in impls.items():
            last = keep is not None and rep == repeats
            out = keep / _slug(name) / k if last else tmp / f"out-{k}-{rep}"
            total, times, files[k] = timer.run(comp, out)
            if rep > 0:
                totals[k].append(total)
                per[k].append(times)
    print(f"load average {os.getloadavg()[0]:.2f} at end; medians of {repeats} repeats [s]:")
    ab = "ref" in impls
    head = "".join(f"{k:>9s}" for k in impls)
    print(f"  {'figure':32s}{head}" + ("    ratio  pixels changed (ref vs new)" if ab else ""))
    for key in per["new"][0]:
        cells = [statistics.median(t.get(key, np.nan) for t in per[k]) for k in impls]
        line = f"  {key:32s}" + "".join(f"{c:9.3f}" for c in cells)
        if ab:
            pair = [next((p for p in files[k] if p.name == f"{key}.png"), None) for k in impls]
            diff = pixel_difference(*pair) if all(pair) else ""
            line += f"  {cells[0] / cells[1]:7.2f}  {diff}"
        print(line)
    cells = [statistics.median(totals[k]) for k in impls]
    ratio = f"  {cells[0] / cells[1]:7.2f}" if ab else ""
    print(f"  {'total':32s}" + "".join(f"{c:9.3f}" for c in cells) + ratio)
    print(f"  {'per run':32s}" + "".join(f"{c / n:9.3f}" for c in cells) + "   (target <= 2 s)")
    same = len({len(v) for v in files.values()}) == 1
    print(
        "  files: "
        + ", ".join(f"{k} {len(v)}" for k, v in files.items())
        + ("" if same else "  DIFFER")
    )


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in text)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="*", type=Path, help="directories of <strategy>.parquet results")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument(
        "--ref", default=None, help="reference git revision (default: merge-base with main)"
    )
    ap.add_argument("--no-ref", action="store_true", help="time the new code only")
    ap.add_argument("--vehicle", default="rigid-4x4")
    ap.add_argument("--route", default="r1758")
    ap.add_argument("--strategies", nargs="+", default=["efu", "plm", "ilplm"])
    ap.add_argument("--mu", type=float, default=0.4)
    ap.add_argument("--record-rate-hz", type=float, default=None)
    ap.add_argument("--save", default=None, help="keep simulated results in this directory")
    ap.add_argument("--keep", type=Path, default=None, help="write the last repeat's figures here")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        impls = {"new": Timer(new_jobs)}
        if not args.no_ref:
            rev = reference_revision(args.ref)
            impls = {"ref": Timer(reference_package(rev, tmp / "ref")), **impls}
            print(f"reference: git revision {rev[:12]}")
        for name, runs in load_results(args.dirs, args):
            bench(name, runs, impls, args.repeats, tmp, args.keep)


if __name__ == "__main__":
    main()
