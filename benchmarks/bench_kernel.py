"""Issue 10's targets, measured against a reference tree side by side in the same script.

Each figure runs in fresh subprocesses, alternating reference and current (A B A B ...), so a
drift of the machine's speed hits both; the medians and the ratio of medians are printed with
the machine load. The references are source trees given with ``--reference`` (repeatable) or
temporary ``git worktree`` copies of ``--reference-rev`` (repeatable; default ``0164f75``, the
tree issue 10's baseline was measured on); ``--current`` is the tree measured as current (this
one by default). The loop figure also gives a CPU-time real-time factor (simulated s per CPU s
of the ``simulate`` call), which scatters far less than the wall-clock one on a loaded machine.
Issue 10's second pass: ``bench_kernel.py loop --reference-rev 0164f75 --reference-rev main``.

Figures
    loop      closed-loop real-time factor, rigid-4x4 and rigid-6x4, r1758, plm (after compilation)
    run       warm ``axlewise run`` wall time (default comparison: 3 strategies, figures, report)
    cold      ``axlewise run`` wall time with an empty numba cache
    matrix    the 96-run study on 2 workers (``axlewise matrix``), wall time, warm cache
    memory    peak resident memory of one 31 km run, per simulated km

``--current-set KEY=VALUE`` applies a spec override to the current tree's loop runs only
(``--current-set sim.tyre_mf=fast``: the fast Magic Formula against the references' exact one).

Run: ``python benchmarks/bench_kernel.py [loop run cold matrix memory] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

LOOP = """
import json, os, sys, time, resource
import axlewise as aw
out = {}
ov = json.loads(os.environ.get("AXLEWISE_BENCH_OVERRIDES", "{}"))  # --current-set (current only)
for veh in ("rigid-4x4", "rigid-6x4"):
    aw.simulate(veh, "circle-200m", "plm", mu=0.8, **({"overrides": ov} if ov else {}))
    c = time.process_time()
    r = aw.simulate(veh, "r1758", "plm", mu=0.4, **({"overrides": ov} if ov else {}))
    c = time.process_time() - c
    out[veh] = r.metadata["simulated_time_s"] / r.metadata["wall_time_s"]
    # simulated s per CPU s of the whole call (less sensitive to other processes on the machine)
    out[veh + " cpu"] = r.metadata["simulated_time_s"] / c
    out[veh + " km"] = r.metadata["route_length_m"] / 1000
print(json.dumps(out))
"""

MEMORY = """
import json, resource, gc
import axlewise as aw
aw.simulate("rigid-4x4", "circle-200m", "plm", mu=0.8)
gc.collect()
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
r = aw.simulate("rigid-4x4", "r1758", "plm", mu=0.4)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
table_mb = r.table.memory_usage(deep=True).sum() / 1e6
print(json.dumps({"peak_growth_mb": (peak - base) / 1024, "table_mb": table_mb, "km": r.metadata["route_length_m"] / 1000}))
"""


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def child(tree: Path, code: str, env_extra: dict | None = None, timeout: float = 1800) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), **(env_extra or {})}
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def timed(
    tree: Path, args: list[str], env_extra: dict | None = None, cwd: Path | None = None
) -> dict:
    """Wall time and CPU time (user + system, the command's whole process tree) [s]."""
    import resource

    env = {**os.environ, "PYTHONPATH": str(tree / "src"), **(env_extra or {})}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            "from axlewise.cli import main; import sys; sys.exit(main(sys.argv[1:]))",
            *args,
        ],
        env=env,
        capture_output=True,
        text=True,
        check=False,
        cwd=cwd,
    )
    s = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    # 3: a run stopped early (the command finished); anything else is a failure, not a time
    if out.returncode not in (0, 3):
        raise RuntimeError(f"{tree}: axlewise {' '.join(args)} failed:\n{out.stderr[-2000:]}")
    # CPU time scatters far less than wall time on a loaded machine (other sessions' processes)
    return {"wall_s": s, "cpu_s": cpu}


def pairs(name: str, ref, cur: Path, fn, repeats: int) -> None:
    """Run ``fn`` on each reference tree and the current tree in turn, ``repeats`` rounds."""
    refs = list(ref) if isinstance(ref, (list, tuple)) else [ref]
    trees = [*refs, cur]
    labels = [f"reference{'' if len(refs) == 1 else k + 1}" for k in range(len(refs))] + ["current"]
    res: list[list] = [[] for _ in trees]
    loads = []
    for _ in range(repeats):
        for k, t in enumerate(trees):
            res[k].append(fn(t))
            loads.append(os.getloadavg()[0])
    print(
        f"\n## {name} (load {load()}; 1-min load during the runs {min(loads):.2f}-{max(loads):.2f})"
    )
    b = res[-1]
    if isinstance(b[0], dict):
        for key in b[0]:
            med = [statistics.median(x[key] for x in r) for r in res]
            cols = "   ".join(f"{lab} {m:10.2f}" for lab, m in zip(labels, med, strict=True))
            ratios = "   ".join(
                f"current/{lab} {med[-1] / m:6.2f}"
                for lab, m in zip(labels[:-1], med, strict=False)
            )
            runs = "; ".join(
                f"{lab} " + " ".join(f"{x[key]:.3g}" for x in r)
                for lab, r in zip(labels, res, strict=True)
            )
            print(f"  {key:22s} {cols}   {ratios}   (runs: {runs})")
    else:
        med = [statistics.median(r) for r in res]
        for lab, m, r in zip(labels, med, res, strict=True):
            print(f"  {lab:10s} {m:8.2f} s (runs {', '.join(f'{x:.1f}' for x in r)})")
        print(
            "   ".join(
                f"{lab}/current {m / med[-1]:5.2f}"
                for lab, m in zip(labels[:-1], med, strict=False)
            )
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("figures", nargs="*", default=["loop", "run", "cold", "matrix", "memory"])
    ap.add_argument(
        "--reference",
        type=Path,
        action="append",
        help="source tree of a reference (has src/axlewise); repeat for several",
    )
    ap.add_argument(
        "--reference-rev",
        action="append",
        help="git revision for a reference worktree (default 0164f75, issue 10's baseline); repeat",
    )
    ap.add_argument(
        "--current",
        type=Path,
        default=REPO,
        help="source tree measured as current (default: this one)",
    )
    ap.add_argument(
        "--current-set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="spec override for the current tree's loop runs only, e.g. sim.tyre_mf=fast",
    )
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    cur_env = {
        "AXLEWISE_BENCH_OVERRIDES": json.dumps(dict(kv.split("=", 1) for kv in args.current_set))
    }
    tmp = Path(tempfile.mkdtemp(prefix="bench-kernel-"))
    ref = list(args.reference or [])
    made = []
    revs = args.reference_rev or ([] if ref else ["0164f75"])
    for k, rev in enumerate(revs):
        tree = tmp / f"reference-{k}"
        subprocess.run(
            ["git", "-C", str(REPO), "worktree", "add", "-q", "--detach", str(tree), rev],
            check=True,
        )
        ref.append(tree)
        made.append(tree)
    cur = args.current
    print(
        f"references {', '.join(map(str, ref))} (revisions {revs}), current {cur}; "
        f"{os.cpu_count()} cores, load {load()}"
    )
    if len(ref) == 1:
        ref = ref[0]
    try:
        if "loop" in args.figures:
            pairs(
                "closed loop, plm, r1758 mu 0.4: real-time factor",
                ref,
                cur,
                lambda t: child(t, LOOP, cur_env if t == cur else None),
                args.repeats,
            )
        if "run" in args.figures:

            def run(t: Path) -> dict:
                # a fresh folder each time: the same folder again would resume (nothing to run),
                # and another tree's results there are refused
                out = tmp / f"run-{time.time_ns()}"
                s = timed(t, ["run", "--out", str(out)])
                shutil.rmtree(out, ignore_errors=True)
                return s

            for t in [*(ref if isinstance(ref, list) else [ref]), cur]:
                run(t)  # warm every cache
            pairs(
                "warm `axlewise run` (3 strategies, figures, report)",
                ref,
                cur,
                run,
                args.repeats,
            )
        if "cold" in args.figures:

            def cold(t: Path) -> dict:
                d = Path(tempfile.mkdtemp(prefix="cache-", dir=tmp))
                # the reference caches next to its sources: remove them; the current tree uses AXLEWISE_CACHE_DIR
                for p in (t / "src").rglob("*.nb*"):
                    p.unlink()
                # a fresh output folder too: the same folder again resumes (nothing runs)
                out = tmp / f"cold-{time.time_ns()}"
                s = timed(
                    t,
                    ["run", "--out", str(out)],
                    {"AXLEWISE_CACHE_DIR": str(d), "NUMBA_CACHE_DIR": str(d)},
                )
                shutil.rmtree(d, ignore_errors=True)
                shutil.rmtree(out, ignore_errors=True)
                return s

            pairs(
                "`axlewise run` with an empty numba cache", ref, cur, cold, max(1, args.repeats - 1)
            )
        if "matrix" in args.figures:

            def matrix(t: Path) -> dict:
                out = tmp / f"matrix-{time.time_ns()}"
                s = timed(t, ["matrix", "study", "--workers", "2", "--out", str(out)])
                shutil.rmtree(out, ignore_errors=True)
                return s

            for t in [*(ref if isinstance(ref, list) else [ref]), cur]:
                matrix(t)  # warm every cache
            pairs(
                "96-run study on 2 workers (warm cache)", ref, cur, matrix, max(1, args.repeats - 1)
            )
        if "memory" in args.figures:
            pairs(
                "memory of one r1758 run (31 km), MB",
                ref,
                cur,
                lambda t: child(t, MEMORY),
                args.repeats,
            )
    finally:
        for tree in made:
            subprocess.run(
                ["git", "-C", str(REPO), "worktree", "remove", "--force", str(tree)], check=False
            )
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
