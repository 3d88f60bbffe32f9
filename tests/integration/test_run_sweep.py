"""`axlewise run` on the sweep engine: a Ctrl-C keeps the finished strategies and says how to
resume, an output folder never mixes the results of different inputs, `report` rebuilds a run
folder, and output-folder problems are one-line errors before anything runs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from axlewise.cli import main
from axlewise.jobs import default_folder

# 300 m of gentle curve: a few seconds per run, long enough to be interrupted in the middle
ROUTE = "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,40\n150,0.002,0.01,40\n300,0,0,40\n"
# 30 km at 40 km/h: ~1 s per run at ~2 700x real time, so the interrupt lands in the middle of
# a run (3 km took ~0.1 s a run once the loop got 2.7x faster: a race with the 50 ms polling)
LONG_ROUTE = (
    "s_m,curvature_1pm,grade,speed_limit_kmh\n0,0,0,40\n15000,0.002,0.01,40\n30000,0,0,40\n"
)


@pytest.fixture
def short_route(tmp_path):
    p = tmp_path / "short.csv"
    p.write_text(ROUTE)
    return p


def _recorded(out: Path) -> dict[str, dict]:
    rows = {}
    for p in (out / "runs").glob("*.json"):
        rows[p.stem] = json.loads(p.read_text())
    return rows


@pytest.mark.slow
@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_during_run_keeps_the_finished_strategies(tmp_path, workers):
    """SIGINT to the whole process group (what a terminal's Ctrl-C does) as soon as the first
    strategy's result is on disk: exit 130 with a message, the finished runs kept, no
    traceback from any process; the same command again runs only the missing strategies."""
    route = tmp_path / "long.csv"
    route.write_text(LONG_ROUTE)
    out = tmp_path / "o"
    cmd = [
        sys.executable,
        "-m",
        "axlewise",
        "run",
        "--route",
        str(route),
        "-s",
        "efu",
        "-s",
        "plm",
        "-s",
        "ilplm",
        "--workers",
        workers,
        "--out",
        str(out),
    ]
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2] / "src")}
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
        # a shell's background job (`pytest ... &`) ignores SIGINT, the child would inherit that
        # and Python then installs no KeyboardInterrupt handler: the default, as in a terminal
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 600
        while not list((out / "runs").glob("*.json")):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no run finished"
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=300)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    rows = _recorded(out)
    saved = [k for k, r in rows.items() if r["stop_reason"] != "error"]
    assert 1 <= len(saved) < 3, rows
    assert (
        f"interrupted: {len(saved)} finished run{'s' if len(saved) > 1 else ''} of 3 saved in {out}"
        in " ".join(stderr.split())
    ), stderr
    assert "again to resume" in stderr
    assert not list((out / "runs").glob(".*.tmp"))  # nothing half-written
    stamps = {k: (out / "runs" / f"{k}.parquet").stat().st_mtime_ns for k in saved}
    # resume: the same command runs only the missing strategies and keeps the others' files
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert res.returncode == 0, res.stderr
    keys = [r["key"] for r in json.loads((out / "experiment.json").read_text())["runs"]]
    assert len(keys) == 3 and set(keys) <= set(_recorded(out)) and set(saved) <= set(keys)
    assert {k: (out / "runs" / f"{k}.parquet").stat().st_mtime_ns for k in saved} == stamps
    assert (out / "report.html").is_file()


def _files(out: Path) -> set[str]:
    return {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()}


@pytest.mark.slow
def test_run_twice_into_one_folder_never_mixes_inputs(short_route, tmp_path, capsys):
    out = tmp_path / "o"
    base = ["run", "--route", str(short_route), "-s", "plm", "--workers", "1", "--out", str(out)]
    assert main([*base, "--mu", "0.4"]) == 0
    first = _recorded(out)
    assert [r["mu"] for r in first.values()] == [0.4]
    capsys.readouterr()
    # other inputs into the same folder: refused before anything runs, the first results intact
    before = {p: (out / p).read_bytes() for p in _files(out)}
    assert main([*base, "--mu", "0.3"]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "holds the results of other inputs" in err and "--force" in err and "mu = 0.4" in err
    assert {p: (out / p).read_bytes() for p in _files(out)} == before
    # with --force the folder is the second run's only: no file of the first run is left
    assert main([*base, "--mu", "0.3", "--force"]) == 0
    second = _recorded(out)
    assert [r["mu"] for r in second.values()] == [0.3] and not set(first) & set(second)
    exp = json.loads((out / "experiment.json").read_text())
    assert [r["mu"] for r in exp["runs"]] == [0.3]
    import pandas as pd

    summary = pd.read_csv(out / "summary.csv")
    assert list(summary["key"]) == list(second)
    # the same inputs again: resumed, nothing run again
    stamp = (out / "runs" / f"{next(iter(second))}.parquet").stat().st_mtime_ns
    assert main([*base, "--mu", "0.3"]) == 0
    assert (out / "runs" / f"{next(iter(second))}.parquet").stat().st_mtime_ns == stamp
    # report rebuilds a run folder: the same summary and report, figures of this run only
    (out / "report.html").unlink()
    (out / "figures" / "stale_from_elsewhere.png").write_bytes(b"x")
    assert main(["report", str(out)]) == 0
    assert (out / "report.html").is_file() and not (
        out / "figures" / "stale_from_elsewhere.png"
    ).exists()
    assert "1 run recorded" in capsys.readouterr().out


def test_a_folder_of_other_files_is_refused_before_anything_runs(short_route, tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert main(["run", "--route", str(short_route), "-s", "plm", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "files that are not the results of these inputs" in err and "Traceback" not in err
    assert _files(out) == {"notes.txt"}


def test_an_unwritable_output_folder_is_one_line_before_anything_runs(
    short_route, tmp_path, capsys
):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert (
        main(["run", "--route", str(short_route), "-s", "plm", "--out", str(blocker / "sub")]) == 2
    )
    err = capsys.readouterr().err
    assert (
        err.startswith("error:")
        and "cannot write the output folder" in err
        and len(err.strip().splitlines()) == 1
    )
    assert "compiling" not in err
    assert main(["run", "--route", str(short_route), "-s", "plm", "--out", str(blocker)]) == 2
    assert "is a file" in capsys.readouterr().err


def test_the_default_folder_follows_set_and_strategies():
    base = default_folder("rigid-4x4", "r1758", 0.4)
    assert base == Path("out/rigid-4x4_r1758_mu0.4")
    assert default_folder("rigid-4x4", "r1758", 0.4, ["plm"]) != base
    a = default_folder("rigid-4x4", "r1758", 0.4, overrides=["mass_kg=20000"])
    b = default_folder("rigid-4x4", "r1758", 0.4, overrides=["mass_kg=21000"])
    assert len({base, a, b}) == 3 and a.name.startswith(base.name + "_set-")


def test_report_of_a_folder_that_is_none_of_ours(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "not an output folder of 'axlewise run' or 'axlewise matrix'" in capsys.readouterr().err


def test_ctrl_c_while_drawing_keeps_every_run(short_route, tmp_path, monkeypatch):
    """A Ctrl-C after the runs, while the figures are drawn: all runs are saved and counted."""
    from axlewise import jobs
    from axlewise.experiments import SweepInterrupted

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(jobs, "write_figures", interrupt)
    out = tmp_path / "o"
    with pytest.raises(SweepInterrupted) as exc:
        jobs.run_comparison("rigid-4x4", str(short_route), ["plm"], 0.4, out_dir=out)
    assert (exc.value.saved, exc.value.total, exc.value.out_dir) == (1, 1, out)
    assert len(_recorded(out)) == 1
