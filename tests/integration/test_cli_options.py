"""One set of option conventions across the commands: every --mu has the bounds of the sim spec,
every --strategy/-s repeats and takes ``all``, every --workers follows one rule. Walks the click
parameters of every command, so a new command that strays fails here."""

from __future__ import annotations

import math

import pytest
from cli_helpers import COMMANDS
from typer.testing import CliRunner

from axlewise import cli
from axlewise.control.allocation import strategy_names
from axlewise.specs.sim import MU_MAX, SimSpec


def _params(opt: str):
    """``(command path, command, parameter)`` for every parameter spelled ``opt``."""
    return [
        (path, cmd, p)
        for path, cmd in COMMANDS
        for p in getattr(cmd, "params", [])
        if opt in getattr(p, "opts", [])
    ]


def _accepts(cmd, p, value) -> bool:
    """Whether the command line would accept ``value`` for ``p`` (type and callback, no run)."""
    try:
        p.process_value(_context(cmd), value)
    except Exception as exc:  # click's BadParameter (typer vendors click: match by interface)
        assert hasattr(exc, "exit_code") and exc.exit_code == 2, exc
        return False
    return True


def _context(cmd):
    from typer._click import Context

    return Context(cmd)


def _names(path):
    return " ".join(path)


def test_the_options_exist_where_the_issue_says():
    assert {_names(p) for p, _, _ in _params("--mu")} >= {"run", "allocate"}
    assert {_names(p) for p, _, _ in _params("--strategy")} >= {"run", "allocate"}
    assert {_names(p) for p, _, _ in _params("--workers")} >= {"run", "matrix"}


@pytest.mark.parametrize(
    ("path", "cmd", "p"), _params("--mu"), ids=lambda x: _names(x) if isinstance(x, tuple) else ""
)
def test_every_mu_has_the_spec_bounds(path, cmd, p):
    spec_max = SimSpec.model_fields["mu"].metadata
    assert any(getattr(m, "le", None) == MU_MAX for m in spec_max)  # the spec's own bound is MU_MAX
    for ok in (1e-3, 0.4, 0.8, MU_MAX):
        assert _accepts(cmd, p, str(ok)), (path, ok)
    for bad in ("0", "-0.1", str(MU_MAX + 1e-6), "nan", "inf"):
        assert not _accepts(cmd, p, bad), (path, bad)
    assert p.default is None or 0 < p.default <= MU_MAX
    assert f"at most {MU_MAX:g}" in p.help


@pytest.mark.parametrize(
    ("path", "cmd", "p"),
    _params("--strategy"),
    ids=lambda x: _names(x) if isinstance(x, tuple) else "",
)
def test_every_strategy_repeats_and_takes_all(path, cmd, p):
    assert "-s" in p.opts and p.multiple
    ctx = _context(cmd)
    assert p.process_value(ctx, ("all",)) == strategy_names()
    assert p.process_value(ctx, ("plm", "efu")) == ["plm", "efu"]
    assert p.process_value(ctx, ("plm", "all")) == [
        "plm",
        *[s for s in strategy_names() if s != "plm"],
    ]
    assert not _accepts(cmd, p, ("eff",))
    assert "all" in p.help and "repeat" in p.help


def test_the_strategy_list_of_the_help_is_the_real_one():
    assert list(cli.STRATEGY_NAMES) == strategy_names()


@pytest.mark.parametrize(
    ("path", "cmd", "p"),
    _params("--workers"),
    ids=lambda x: _names(x) if isinstance(x, tuple) else "",
)
def test_every_workers_is_at_least_one(path, cmd, p):
    assert p.default is None  # left out: one per core
    for ok in ("1", "2", "64"):
        assert _accepts(cmd, p, ok), (path, ok)
    for bad in ("0", "-1"):
        assert not _accepts(cmd, p, bad), (path, bad)
    assert "at least 1" in p.help and "one per core" in p.help


def test_run_documents_its_default_mu():
    ((_, _, p),) = [x for x in _params("--mu") if x[0] == ("run",)]
    assert p.default == cli.RUN_MU_DEFAULT == 0.4
    assert "low-friction" in p.help and "0.8" in p.help
    assert math.isclose(SimSpec().mu, 0.8)  # the other default the help names


@pytest.mark.parametrize(
    "args",
    [
        ["run", "-s", "eff"],
        ["run", "--mu", "1.6"],
        ["run", "--mu", "0"],
        ["run", "--workers", "0"],
        ["matrix", "--workers", "0"],
        ["allocate", "--mu", "2"],
        ["allocate", "-s", "greedy"],
    ],
)
def test_a_bad_option_exits_2_before_any_progress(args, monkeypatch):
    import axlewise.sim as sim

    monkeypatch.setattr(
        sim, "compile_kernel", lambda *a, **k: pytest.fail("compiled before validating")
    )
    monkeypatch.setattr(sim, "simulate", lambda *a, **k: pytest.fail("simulated before validating"))
    res = CliRunner().invoke(cli.app, args)
    assert res.exit_code == 2, res.output
    text = res.output + (res.stderr if res.stderr_bytes is not None else "")
    opt = next(a for a in args if a.startswith("-"))
    assert opt in text or "--strategy" in text
    for word in ("compiling", "queued", "running", "km", "ETA", "writing figures", "━"):
        assert word not in text, (args, word)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["run", "-s", "eff"], "error: option --strategy: unknown strategy"),
        (["matrix", "--workers", "0"], "error: option --workers: must be at least 1"),
        (
            ["run", "--mu", "nan"],
            "error: option --mu: must be greater than 0 and at most 1.5 (got NaN)",
        ),
    ],
)
def test_the_console_script_prints_one_line(args, words, capsys):
    assert cli.main(args) == 2
    cap = capsys.readouterr()
    assert words in cap.err and "Traceback" not in cap.err and "Usage" not in cap.err
    assert len(cap.err.strip().splitlines()) == 1 and cap.out == ""
