"""Command-line interface: a thin Typer app over the public API.

Exit codes: 0 every run reached its route's end; 1 a run failed (an exception); 2 a user error
(:class:`axlewise.errors.InputError`: one line, no traceback); 3 every run finished but at least
one stopped before the route's end (rollback, stall, off-road, spin, battery-empty, rollover,
time, numerical), each named in a warning line with where and when.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path
from typing import Annotated

import typer
from rich import box
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from .errors import InputError, InputWarning, format_value
from .specs.sim import MU_MAX
from .units import KMH_PER_MPS

#: exit code when every run finished but at least one did not reach the route's end
EXIT_STOPPED_EARLY = 3
#: a wheel-slip spell longer than this is worth a warning [s] (issue: no spell > 0.5 s)
SLIP_SPELL_WARN_S = 0.5
#: a locked spell longer than this is worth a warning [s]
LOCK_SPELL_WARN_S = 0.3


def slip_warnings(fig: dict) -> list[str]:
    """Warnings for a run that reached its end but spun or locked wheels on the way."""
    out = []
    if fig.get("slip_spell_max_s", 0.0) > SLIP_SPELL_WARN_S:
        out.append(
            f"a wheel slipped beyond the report threshold for {fig['slip_spell_max_s']:.1f} s at a stretch "
            f"({fig.get('slip_time_max_s', 0.0):.1f} s in all on the worst wheel)"
        )
    if fig.get("lock_spell_max_s", 0.0) > LOCK_SPELL_WARN_S:
        out.append(f"a wheel was locked for {fig['lock_spell_max_s']:.2f} s at a stretch")
    return out


# Help is plain click help: no rich markup, so units in brackets ("[km/h]", "[kN]") stay as
# written instead of being swallowed as markup tags (tests/integration/test_cli_help.py).
HELP_MARKUP = None

app = typer.Typer(
    name="axlewise",
    help="Wheel-torque coordination for heavy battery-electric trucks with several e-axles.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=HELP_MARKUP,
)
show_app = typer.Typer(
    help="Show a resolved preset or file: vehicle, route, machine.",
    no_args_is_help=True,
    rich_markup_mode=HELP_MARKUP,
)
app.add_typer(show_app, name="show")


def _version_callback(value: bool) -> None:
    if value:
        from ._version import __version__

        print(f"axlewise {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            help="print the version and exit",
            is_eager=True,
            callback=_version_callback,
        ),
    ] = False,
) -> None:
    """Wheel-torque coordination for heavy battery-electric trucks with several e-axles."""


console = Console()
err_console = Console(stderr=True)
#: output width when stdout is not a terminal (a pipe, a file, a test runner): no table wraps
PLAIN_WIDTH = 1000


def _out(*objects, **kwargs) -> None:
    """Print to stdout. Not on a terminal: tables keep one line per row, with ASCII borders."""
    if console.is_terminal:
        console.print(*objects, **kwargs)
        return
    # a console is as wide as it was made (print(width=...) can only narrow it)
    plain = Console(file=sys.stdout, width=PLAIN_WIDTH)
    if not any(isinstance(o, Table) for o in objects):
        plain.print(*objects, **kwargs)
        return
    for o in objects:
        if isinstance(o, Table):
            o.box = box.ASCII
            if o.title:  # a title longer than its table would wrap at the table's width
                plain.print(o.title, highlight=False, soft_wrap=True)
                o.title = None
        plain.print(o, **kwargs)


def plural(n: int, word: str, many: str | None = None) -> str:
    """``1 run``, ``96 runs``."""
    return f"{n} {word if n == 1 else (many or word + 's')}"


JsonOption = Annotated[
    bool,
    typer.Option(
        "--json",
        help="print JSON on stdout instead of tables; progress and warnings stay on stderr (docs/cli-json.md)",
    ),
]


def _jsonable(x):
    """Plain JSON values: numpy scalars as numbers, NaN and inf as null, paths as strings."""
    import math

    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple | set):
        return [_jsonable(v) for v in x]
    if hasattr(x, "model_dump"):
        return _jsonable(x.model_dump(mode="json"))
    if getattr(x, "shape", None) == () and hasattr(x, "item"):
        x = x.item()
    elif hasattr(x, "tolist"):
        return _jsonable(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


def _print_json(obj) -> None:
    """One JSON document on stdout: nothing else goes there in --json mode."""
    import json

    sys.stdout.write(json.dumps(_jsonable(obj), indent=2, allow_nan=False) + "\n")
    sys.stdout.flush()


# --- option conventions, one for every command (tests/integration/test_cli_options.py) -------
# Options are checked while the command line is parsed, so a bad one exits 2 with one line
# before anything is drawn or run.

#: the strategies every --strategy accepts, besides ``all``; a test keeps it equal to
#: :func:`axlewise.control.allocation.strategy_names` (listed here so --help needs no import)
STRATEGY_NAMES = (
    "efu",
    "plm",
    "ilplm",
    "ilplm-exact",
    "ilplm-study",
    "plm-margin",
    "plm-weighted",
    "ilplm-margin",
)
#: ``axlewise run``'s default mu: the study's low-friction case (``simulate()`` and the sim
#: spec default to 0.8, a dry road; the comparison is about the slippery one)
RUN_MU_DEFAULT = 0.4


def _check_mu(value: float | None) -> float | None:
    """--mu: a finite friction coefficient in (0, MU_MAX], the same bounds as the sim spec."""
    import math

    if value is not None and not (math.isfinite(value) and 0.0 < value <= MU_MAX):
        raise typer.BadParameter(
            f"must be greater than 0 and at most {MU_MAX:g} (got {format_value(value)})"
        )
    return value


def _check_workers(value: int | None) -> int | None:
    """--workers: at least 1; left out, one per core."""
    if value is not None and value < 1:
        raise typer.BadParameter(
            f"must be at least 1; leave it out for one per core (got {format_value(value)})"
        )
    return value


def _strategies(default: tuple[str, ...]):
    """--strategy/-s callback: names checked, ``all`` expanded, repeats dropped; none: ``default``."""

    def check(value: list[str] | None) -> list[str]:
        out: list[str] = []
        for v in value or default:
            valid = STRATEGY_NAMES
            if v == "all" or v not in STRATEGY_NAMES:  # installed plug-ins (axlewise.strategies)
                from .control.allocation import strategy_names

                valid = tuple(strategy_names())  # (a broken plug-in: its InputError, exit 2)
            for name in valid if v == "all" else (v,):
                if name not in valid:
                    raise typer.BadParameter(
                        f"unknown strategy; valid names: {', '.join(valid)} or all (got {format_value(v)})"
                    )
                if name not in out:
                    out.append(name)
        return out

    return check


def _mu_option(what: str, note: str = "") -> typer.Option:
    return typer.Option(
        "--mu", help=f"{what} [-], greater than 0 and at most {MU_MAX:g}{note}", callback=_check_mu
    )


def _strategy_option(default: str) -> typer.Option:
    return typer.Option(
        "--strategy",
        "-s",
        help=f"{', '.join(STRATEGY_NAMES)} or all; repeat to compare several; default {default}",
        callback=_strategies(
            tuple(STRATEGY_NAMES) if default == "all" else tuple(default.split(", "))
        ),
    )


def _workers_option(help_: str) -> typer.Option:
    return typer.Option("--workers", help=help_, callback=_check_workers)


def _eta(seconds: float | None) -> str:
    if seconds is None or seconds != seconds or seconds == float("inf"):
        return "ETA -"
    return f"ETA {seconds:.0f} s" if seconds < 90 else f"ETA {seconds / 60:.0f} min"


#: on a pipe or a file, a running run's line is repeated at most this often [s]
LOG_EVERY_S = 15.0


class _RunProgress:
    """What ``axlewise run`` is doing, on stderr: the job's state and one row per strategy
    (queued, running with km and ETA, done, failed).

    Nothing is drawn while the inputs are validated: a bad input is the only line printed.
    On a terminal the rows update in place; on a pipe or a file each change is one line.
    """

    def __init__(self, strategies: list[str], console: Console) -> None:
        self.console, self.strategies = console, strategies
        self.bar = None
        self.tasks: dict[str, int] = {}
        self.started: dict[str, float] = {}
        self.logged: dict[str, float] = {}
        self.state: dict[str, str] = {}
        self.validating = None

    def status(self, s: str, state: str) -> None:
        import time

        if s == "" and state == "validating":
            if self.console.is_terminal:  # a spinner that leaves nothing behind
                self.validating = self.console.status("validating the inputs", spinner="dots")
                self.validating.start()
            return
        self._start()
        if state == "running" and s:
            self.started[s] = time.perf_counter()
        self.state[s] = state
        if self.bar is not None:
            self.bar.update(self.tasks[s], state=state)
            if state in ("done", "failed") and s:
                self.bar.update(self.tasks[s], eta="")
            return
        if s == "":
            what = {
                "compiling": "compiling the simulation kernel (once; later runs load it from the disk cache)",
                "running": f"running {plural(len(self.strategies), 'strategy', 'strategies')}",
                "writing figures": "writing figures and the report",
                "done": "done",
            }.get(state, state)
            self.console.print(what, highlight=False, soft_wrap=True)
        else:
            self.console.print(f"{s}: {state}", highlight=False, soft_wrap=True)

    def progress(self, s: str, d: float, total: float) -> None:
        import time

        if s not in self.started:
            return
        now = time.perf_counter()
        share = min(d / total, 1.0) if total > 0 else 1.0
        el = now - self.started[s]
        eta = el * (1.0 - share) / share if share > 0 else None
        if self.bar is not None:
            finished = self.state.get(s) in ("done", "failed")
            self.bar.update(
                self.tasks[s],
                completed=share,
                km=f"{d / 1e3:.2f} of {total / 1e3:.2f} km",
                eta="" if finished else _eta(eta),
            )
            return
        if self.state.get(s) != "running":
            return
        if now - self.logged.get(s, self.started[s]) >= LOG_EVERY_S:
            self.logged[s] = now
            self.console.print(
                f"{s}: running, {d / 1e3:.2f} of {total / 1e3:.2f} km, {_eta(eta)}", highlight=False
            )

    def _start(self) -> None:
        if self.validating is not None:
            self.validating.stop()
            self.validating = None
        if self.bar is not None or not self.console.is_terminal or self.tasks:
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.bar = Progress(
            TextColumn("{task.description:<12}"),
            TextColumn("{task.fields[state]:<15}"),
            BarColumn(),
            TextColumn("{task.fields[km]:>20}"),
            TextColumn("{task.fields[eta]:>12}"),
            TimeElapsedColumn(),
            console=self.console,
            transient=False,
        )
        self.tasks[""] = self.bar.add_task("job", total=None, state="validated", km="", eta="")
        for s in self.strategies:
            self.tasks[s] = self.bar.add_task(s, total=1.0, state="queued", km="", eta="")
        self.bar.start()

    def close(self) -> None:
        if self.validating is not None:
            self.validating.stop()
        if self.bar is not None:
            self.bar.stop()


SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        help="override by dotted path, e.g. --set mass_kg=20000 --set axles[1].gear_ratio=20",
    ),
]


ParamsOption = Annotated[
    str | None,
    typer.Option(
        "--params",
        help="parameter set: calibrated (default: published component data), study (the "
        "thesis as written) or a TOML file; the same as --set sim.params=...",
    ),
]


def _with_params(set_: list[str] | None, params: str | None) -> list[str]:
    return [*(set_ or []), *([f"sim.params={params}"] if params else [])]


def _params_of(set_: list[str] | None) -> str:
    """The parameter set a list of --set overrides selects (validated like every sim.* field)."""
    from .specs.loader import load_sim, normalise_overrides, split_overrides

    return load_sim(split_overrides(normalise_overrides(set_ or []), strip=False)[1]).params


def _sim_of(set_: list[str] | None):
    """The simulation settings a list of --set overrides gives (validated)."""
    from .specs.loader import load_sim, normalise_overrides, split_overrides

    return load_sim(split_overrides(normalise_overrides(set_ or []), strip=False)[1])


def _table(
    title: str, rows: list[tuple[str, str]], headers: tuple[str, str] = ("parameter", "value")
) -> Table:
    t = Table(title=title, title_justify="left", show_lines=False)
    t.add_column(headers[0], style="cyan")
    t.add_column(headers[1], justify="right")
    for k, v in rows:
        t.add_row(escape(k), escape(v))
    return t


@app.command("list")
def list_presets(json_: JsonOption = False) -> None:
    """List the packaged presets (vehicles, machines, tyres) and built-in routes."""
    from .specs import preset_names

    if json_:
        _print_json(
            {kind: preset_names(kind) for kind in ("vehicles", "machines", "tyres", "routes")}
        )
        return
    t = Table(title="axlewise presets", title_justify="left")
    t.add_column("kind", style="cyan")
    t.add_column("names")
    for kind in ("vehicles", "machines", "tyres", "routes"):
        t.add_row(kind, ", ".join(preset_names(kind)))
    _out(t)


@show_app.command("vehicle")
def show_vehicle(
    name: Annotated[
        str, typer.Argument(help="preset name (rigid-4x4, ...) or path to a vehicle TOML")
    ],
    set_: SetOption = None,
    params: ParamsOption = None,
    json_: JsonOption = False,
) -> None:
    """Show a vehicle's resolved parameters (with its parameter set): body, and one column per axle."""
    from .specs import load_vehicle
    from .specs.params import apply_parameter_set, parameter_set_rows

    set_ = _with_params(set_, params)
    pset = _params_of(set_)
    v = apply_parameter_set(load_vehicle(name, [x for x in set_ if not x.startswith("sim.")]), pset)
    g = 9.81
    if json_:
        _print_json(
            {
                "kind": "vehicle",
                "name": v.name,
                "description": v.description,
                "params": pset,
                "spec": v,
                "derived": {
                    "cog_x_m": v.cog_x_m,
                    "wheelbase_m": v.wheelbase_m,
                    "n_axles": v.n_axles,
                    "axles": [
                        {
                            "axle": i + 1,
                            "static_load_share": a.static_load_kg / v.mass_kg,
                            "static_load_kn": a.static_load_kg * g / 1e3,
                            "max_machine_force_at_wheel_kn": a.drive.machine.torque_max_nm
                            * a.drive.gear_ratio
                            * a.drive.efficiency
                            / a.tyre.rolling_radius_m
                            / 1e3
                            if a.drive
                            else None,
                            "max_axle_speed_kmh": a.drive.machine.speed_max_radps
                            / a.drive.gear_ratio
                            * a.tyre.rolling_radius_m
                            * KMH_PER_MPS
                            if a.drive
                            else None,
                        }
                        for i, a in enumerate(v.axles)
                    ],
                },
            }
        )
        return
    rows = [
        ("wheel formula", v.wheel_formula),
        ("mass [kg]", f"{v.mass_kg:,.0f}"),
        ("CoG behind front axle [m]", f"{v.cog_x_m:.3f}"),
        ("CoG height [m]", f"{v.cog_height_m:.2f}"),
        ("wheelbase (to rear group centre) [m]", f"{v.wheelbase_m:.3f}"),
        ("yaw inertia [kg m^2]", f"{v.yaw_inertia_kgm2:,.0f}"),
        ("roll inertia, sprung [kg m^2]", f"{v.roll_inertia_kgm2:,.0f}"),
        ("drag coefficient x frontal area [m^2]", f"{v.drag_coefficient * v.frontal_area_m2:.2f}"),
        ("steering ratio [-]", f"{v.steering_ratio:g}"),
        (
            "battery [kWh]",
            f"{v.battery.capacity_kwh:g} (eta_mot {v.battery.eta_motoring:g}, eta_gen "
            f"{v.battery.eta_generating:g}, R_i {v.battery.internal_resistance_ohm or 0:g} ohm)",
        ),
        ("parameter set", pset),
    ]
    _out(_table(f"{v.name}: {v.description}", rows))
    ps = Table(
        title=f"parameter set '{pset}' (fills what the vehicle file leaves unset)",
        title_justify="left",
    )
    for col in ("quantity", "value", "source"):
        ps.add_column(col, style="cyan" if col == "quantity" else None)
    for q, val, src in parameter_set_rows(pset):
        ps.add_row(escape(q), escape(val), escape(src))
    _out(ps)
    t = Table(title="axles (1 = front)", title_justify="left")
    t.add_column("parameter", style="cyan")
    for i in range(v.n_axles):
        t.add_column(f"axle {i + 1}", justify="right")

    def row(label, fn):
        t.add_row(escape(label), *[escape(fn(a)) for a in v.axles])

    row("x behind front axle [m]", lambda a: f"{a.x_m:.3f}")
    row("track width [m]", lambda a: f"{a.track_width_m:.2f}")
    row(
        "steered / dual tyres",
        lambda a: f"{'yes' if a.steered else 'no'} / {'yes' if a.dual_tyres else 'no'}",
    )
    row("static load [kg]", lambda a: f"{a.static_load_kg:,.0f}")
    row("static load share [%]", lambda a: f"{100 * a.static_load_kg / v.mass_kg:.1f}")
    row("static load [kN]", lambda a: f"{a.static_load_kg * g / 1e3:.1f}")
    row("load group", lambda a: a.load_group or "-")
    row("unsprung mass [kg]", lambda a: f"{a.unsprung_mass_kg:,.0f}")
    row("roll stiffness [kN m/rad]", lambda a: f"{a.roll_stiffness_nm_per_rad / 1e3:,.0f}")
    row("roll damping [kN m s/rad]", lambda a: f"{a.roll_damping_nms_per_rad / 1e3:,.0f}")
    row("roll-centre height [m]", lambda a: f"{a.roll_centre_height_m:.2f}")
    row("tyre", lambda a: a.tyre.size or a.tyre.name)
    row("tyre model", lambda a: a.tyre.model)
    row("rolling radius [m]", lambda a: f"{a.tyre.rolling_radius_m:.3f}")
    row("brake force max [kN]", lambda a: f"{a.brake.force_max_n / 1e3:.0f}")
    row("machine", lambda a: a.drive.machine.name if a.drive else "-")
    row(
        "machine losses",
        lambda a: (
            (
                Path(a.drive.machine.loss_map).name
                if a.drive.machine.loss_map
                else "analytic" + (" (current cap)" if a.drive.machine.analytic_current_cap else "")
            )
            if a.drive
            else "-"
        ),
    )
    row("role", lambda a: a.drive.role if a.drive else "-")
    row("gear ratio [-]", lambda a: f"{a.drive.gear_ratio:g}" if a.drive else "-")
    row("transmission efficiency [-]", lambda a: f"{a.drive.efficiency:.4f}" if a.drive else "-")
    row(
        "max machine force at wheel [kN]",
        lambda a: (
            f"{a.drive.machine.torque_max_nm * a.drive.gear_ratio * a.drive.efficiency / a.tyre.rolling_radius_m / 1e3:.1f}"
            if a.drive
            else "-"
        ),
    )
    row(
        "max axle speed [km/h]",
        lambda a: (
            f"{a.drive.machine.speed_max_radps / a.drive.gear_ratio * a.tyre.rolling_radius_m * KMH_PER_MPS:.0f}"
            if a.drive
            else "-"
        ),
    )
    _out(t)


@show_app.command("route")
def show_route(
    name: Annotated[
        str,
        typer.Argument(
            help="built-in route (e20, r1758, r180, circle-200m, mountain, city, construction-site) or a file"
        ),
    ],
    plot: Annotated[
        Path | None, typer.Option(help="write a PNG: map, elevation, speed limit vs planned speed")
    ] = None,
    lateral_acc_max: Annotated[
        float, typer.Option("--lat-acc-max", help="speed planning lateral limit [m/s^2]")
    ] = 2.0,
    json_: JsonOption = False,
) -> None:
    """Show a route's statistics (length, elevation, grades, curves, speed bands)."""
    import dataclasses

    from .road import load_route, plan_speed, route_statistics

    route = load_route(name)
    stats = route_statistics(route)
    if json_:
        if plot is not None:
            from .plots.route import plot_route

            plot_route(
                route, plan_speed(route, lateral_acceleration_max_mps2=lateral_acc_max), plot
            )
        _print_json(
            {
                "kind": "route",
                "name": route.name,
                "description": route.description,
                "source": route.source,
                "statistics": dataclasses.asdict(stats),
                "plot": plot,
            }
        )
        return
    rows = [(k, v) for k, v in stats.format_rows()]
    _out(_table(f"route {route.name}: {route.description}", rows))
    if plot is not None:
        from .plots.route import plot_route

        planned = plan_speed(route, lateral_acceleration_max_mps2=lateral_acc_max)
        plot_route(route, planned, plot)
        _out(f"wrote {plot}")


@app.command("run")
def run_cmd(
    vehicle: Annotated[str, typer.Option(help="vehicle preset or TOML file")] = "rigid-4x4",
    route: Annotated[
        str, typer.Option(help="built-in route or a route file (.csv, .vdri, .gpx, .xodr, .toml)")
    ] = "r1758",
    strategy: Annotated[list[str] | None, _strategy_option("efu, plm, ilplm")] = None,
    mu: Annotated[
        float,
        _mu_option(
            "road friction coefficient",
            f"; the default {RUN_MU_DEFAULT:g} is the study's "
            "low-friction case (simulate() and the sim spec default to 0.8)",
        ),
    ] = RUN_MU_DEFAULT,
    set_: SetOption = None,
    params: ParamsOption = None,
    out: Annotated[
        Path | None,
        typer.Option(
            help="output folder; default out/<vehicle>_<route>_mu<mu>, plus "
            "_<strategies> when not the default three and _set-<hash> with --set; "
            "the same command again resumes there"
        ),
    ] = None,
    force: Annotated[
        bool,
        typer.Option("--force", help="replace the results of other inputs in the output folder"),
    ] = False,
    friction_circle_at: Annotated[
        float | None,
        typer.Option("--friction-circle-at", help="distance of the friction-circle figure [m]"),
    ] = None,
    workers: Annotated[
        int | None,
        _workers_option(
            "parallel processes, at least 1 (default: one per core, at most one per strategy)"
        ),
    ] = None,
    json_: JsonOption = False,
) -> None:
    """Simulate several strategies on one route and compare them (the study's evaluation)."""
    import time

    from .experiments import SweepInterrupted
    from .jobs import DEFAULT_STRATEGIES, default_folder, run_comparison

    strategies = strategy or list(DEFAULT_STRATEGIES)
    set_ = _with_params(set_, params)
    folder = out or default_folder(vehicle, route, mu, strategies, set_ or [])
    t0 = time.perf_counter()
    shown = _RunProgress(strategies, err_console)
    try:
        comp = run_comparison(
            vehicle,
            route,
            strategies,
            mu,
            set_ or [],
            folder,
            friction_circle_at,
            shown.progress,
            workers=workers,
            status=shown.status,
            force=force,
        )
    except SweepInterrupted as exc:
        shown.close()
        _interrupted(exc, "the same command")
    finally:
        shown.close()
    wall = time.perf_counter() - t0
    if json_:
        _print_json(
            {
                "vehicle": vehicle,
                "route": route,
                "mu": mu,
                "strategies": strategies,
                "wall_time_s": wall,
                "output_folder": folder,
                "report": folder / "report.html",
                "runs": comp.summary.to_dict("records"),
                "failures": comp.failures,
            }
        )
    else:
        _run_table(comp, vehicle, route, mu, wall)
    _run_warnings(comp)
    if not json_:
        _out(f"results, figures and report: {escape(str(folder))}/report.html")
    if comp.failures:
        raise typer.Exit(1)
    if any(r.stop_reason != "distance" for r in comp.results.values()):
        raise typer.Exit(EXIT_STOPPED_EARLY)


def _interrupted(exc, again: str) -> None:
    """After a Ctrl-C: how many runs were kept and how to resume; exit 130."""
    err_console.print(
        f"[bold yellow]interrupted:[/] {plural(exc.saved, 'finished run')} of {exc.total} saved in "
        f"{escape(str(exc.out_dir))}; run {again} again to resume (finished runs are not run again)",
        highlight=False,
        soft_wrap=True,
    )
    raise typer.Exit(130)


def _validating(console: Console):
    """A spinner while inputs are checked, on a terminal only; it leaves nothing behind."""
    import contextlib

    return (
        console.status("validating the inputs", spinner="dots")
        if console.is_terminal
        else contextlib.nullcontext()
    )


class _SweepProgress:
    """What ``axlewise matrix`` is doing, on stderr: the phase (compiling, running, writing
    figures), runs done / failed / running / queued, km and ETA. On a terminal one bar updates in
    place; on a pipe or a file each phase and each finished run is one line."""

    def __init__(self, name: str, console: Console) -> None:
        self.name, self.console = name, console
        self.bar = self.task = None
        self.phase = ""
        self.t_run: float | None = None  # when the runs started
        self.km_run0 = 0.0

    def _eta(self, p) -> str:
        import time

        if self.t_run is None or p.km_total <= 0:
            return _eta(None)
        share = (p.km_done - self.km_run0) / max(p.km_total - self.km_run0, 1e-9)
        el = time.perf_counter() - self.t_run
        return _eta(el * (1 - share) / share if share > 0 else None)

    def progress(self, p) -> None:
        import time

        if p.phase == "running" and self.t_run is None:
            self.t_run, self.km_run0 = time.perf_counter(), p.km_done
        counts = (
            f"done {p.done}/{p.total}, failed {p.failed}, running {p.running}, queued {p.queued}"
        )
        nd = 1 if p.km_total >= 10 else 2
        km = f"{p.km_done:.{nd}f} of {p.km_total:.{nd}f} km"
        if self.console.is_terminal:
            fields = {
                "completed": p.km_done / p.km_total if p.km_total > 0 else p.done / max(p.total, 1),
                "phase": p.phase,
                "counts": counts,
                "km": km,
                "eta": self._eta(p),
            }
            if self.bar is None:
                from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

                # the phase and the ETA first: on a narrow terminal the counts are cut, not those
                self.bar = Progress(
                    TextColumn("{task.description}"),
                    TextColumn("{task.fields[phase]:<15}"),
                    BarColumn(bar_width=16),
                    TextColumn("{task.fields[eta]:<11}"),
                    TimeElapsedColumn(),
                    TextColumn("{task.fields[counts]}, {task.fields[km]}"),
                    console=self.console,
                    transient=False,
                )
                self.task = self.bar.add_task(self.name, total=1.0, **fields)
                self.bar.start()
            else:
                self.bar.update(self.task, **fields)
        elif p.phase != self.phase and p.phase != "running":
            self.console.print(f"{self.name}: {p.phase}", highlight=False, soft_wrap=True)
        elif p.phase == "running" and (p.phase != self.phase or p.last is not None):
            self.console.print(
                f"{self.name}: running, {counts}, {km}, {self._eta(p)}",
                highlight=False,
                soft_wrap=True,
            )
        self.phase = p.phase
        if p.last is not None and p.last.get("stop_reason") not in ("distance",):
            why = str(p.last.get("error") or "").splitlines()[:1]
            self.console.print(
                f"[yellow]{escape(p.last['vehicle'])} / {escape(p.last['route'])} / {escape(p.last['strategy'])}"
                f" / mu {p.last['mu']:g}: {escape(str(p.last.get('stop_reason')))}[/] {escape(' '.join(why))}"
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _run_table(comp, vehicle: str, route: str, mu: float, wall: float) -> None:
    """The comparison table of ``axlewise run``: one column per strategy."""
    from .jobs import summary_rows_for_terminal, terminal_metrics

    t = Table(title=f"{vehicle} on {route}, mu {mu:g} ({wall:.1f} s wall)", title_justify="left")
    rows = summary_rows_for_terminal(comp.summary)
    # one column per strategy: fits a narrow terminal and reads as a comparison
    t.add_column("", style="cyan")
    for r in rows:
        t.add_column(escape(str(r["strategy"])), justify="right", no_wrap=True)
    for m in terminal_metrics(comp.summary):  # label, unit and format from the metric registry
        t.add_row(escape(m.heading), *(escape(m.format(r.get(m.key))) for r in rows))
    _out(t)


def _run_warnings(comp) -> None:
    """Failed runs, runs that stopped early and slip spells: one line each on stderr."""
    for s, why in comp.failures.items():
        err_console.print(f"[bold red]run {s} failed:[/] {escape(why)}")
    early = {s: r for s, r in comp.results.items() if r.stop_reason != "distance"}
    for s, r in early.items():
        md = r.metadata
        err_console.print(
            f"[bold yellow]warning: run {escape(s)} did not reach the route's end:[/] {escape(r.stop_reason)} "
            f"at {md.get('stop_time_s', float('nan')):.1f} s, {md.get('stop_distance_m', float('nan')) / 1e3:.3f} km "
            f"of {md.get('route_length_m', float('nan')) / 1e3:.3f} km"
        )
    from .metrics.slip import wheel_slip_figures

    for s, r in comp.results.items():
        for note in slip_warnings(wheel_slip_figures(r)):
            err_console.print(f"[bold yellow]warning: run {escape(s)}:[/] {escape(note)}")


# --- commands contributed by other packages are registered below this line ---


@app.command("matrix")
def matrix_cmd(
    experiment: Annotated[
        str, typer.Argument(help="built-in experiment (study) or an experiment TOML")
    ] = "study",
    workers: Annotated[
        int | None,
        _workers_option(
            "local worker processes, at least 1 (default: one per core, at most one per run)"
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(help="Dask scheduler address, e.g. tcp://host:8786 (needs the dask extra)"),
    ] = None,
    out: Annotated[
        Path | None, typer.Option(help="output folder; default out/<experiment name>")
    ] = None,
    json_: JsonOption = False,
) -> None:
    """Run an experiment matrix (resumable: finished runs are skipped) and write its report."""
    from .experiments import load_experiment, run_experiment

    with _validating(err_console):
        exp = load_experiment(experiment)  # every input checked before anything is drawn or runs
    folder = out or Path("out") / exp.name
    shown = _SweepProgress(exp.name, err_console)
    from .experiments import SweepInterrupted

    try:
        res = run_experiment(
            exp, folder, workers=workers, scheduler=scheduler, progress=shown.progress
        )
    except SweepInterrupted as exc:
        shown.close()
        _interrupted(exc, f"'axlewise matrix {experiment} --out {folder}'")
    finally:
        shown.close()
    from .experiments import collect_summary

    df, missing = collect_summary(folder)
    if json_:
        _print_json(
            {
                "experiment": exp.name,
                "wall_time_s": res.wall_time_s,
                "executed": len(res.executed),
                "skipped": len(res.skipped),
                **_folder_json(folder, df, missing),
            }
        )
    else:
        t = Table(
            title=f"{exp.name}: {plural(len(res.executed), 'run')}, {len(res.skipped)} already done "
            f"({res.wall_time_s:.1f} s wall)",
            title_justify="left",
        )
        for c in ("stop reason", "runs"):
            t.add_column(c, justify="right" if c == "runs" else "left")
        for reason, n in df["stop_reason"].value_counts().items():
            t.add_row(escape(str(reason)), str(n))
        if missing:
            t.add_row("not run", str(missing))
        _out(t)
    early = df[df["stop_reason"] != "distance"] if "stop_reason" in df.columns else df.iloc[:0]
    early = early[early["stop_reason"] != "error"]
    for _, r in early.iterrows():
        err_console.print(
            f"[bold yellow]warning: {escape(str(r.get('vehicle')))} / {escape(str(r.get('route')))} / "
            f"{escape(str(r.get('strategy')))} / mu {float(r.get('mu', float('nan'))):g} did not reach the route's end:[/] "
            f"{escape(str(r['stop_reason']))} at {float(r.get('time_s', float('nan'))):.1f} s, "
            f"{float(r.get('distance_m', float('nan'))) / 1e3:.3f} km"
        )
    for _, r in df.iterrows():
        for note in slip_warnings(
            {
                k: float(r[k])
                for k in ("slip_spell_max_s", "slip_time_max_s", "lock_spell_max_s")
                if k in r.index and r[k] == r[k]
            }
        ):
            err_console.print(
                f"[bold yellow]warning: {escape(str(r.get('vehicle')))} / {escape(str(r.get('route')))} / "
                f"{escape(str(r.get('strategy')))} / mu {float(r.get('mu', float('nan'))):g}:[/] {escape(note)}"
            )
    if not json_:
        _out(f"summary, figures and report: {escape(str(folder))}/report.html")
    if res.failed:
        raise typer.Exit(1)
    if len(early):
        raise typer.Exit(EXIT_STOPPED_EARLY)


@app.command("report")
def report_cmd(
    folder: Annotated[
        Path,
        typer.Argument(
            help="output folder of 'axlewise run' or 'axlewise matrix' (finished or partial)"
        ),
    ],
    json_: JsonOption = False,
) -> None:
    """Rebuild the summary tables, figures and report.html of an output folder of run or matrix."""
    from . import jobs
    from .experiments import collect_summary, write_outputs
    from .experiments.outputs import read_experiment

    exp = read_experiment(folder)
    if exp.get("kind") == jobs.KIND:
        jobs.write_outputs(folder)
    else:
        write_outputs(folder)
    df, missing = collect_summary(folder)
    if json_:
        _print_json(
            {
                "kind": "run" if exp.get("kind") == jobs.KIND else "matrix",
                "experiment": exp.get("name"),
                **_folder_json(folder, df, missing),
            }
        )
        return
    _out(
        f"{plural(len(df), 'run')} recorded, {missing} not run yet; report: {escape(str(folder))}/report.html"
    )


def _folder_json(folder: Path, df, missing: int) -> dict:
    """The --json keys an output folder's summary gives (matrix and report; docs/cli-json.md)."""
    rows = []
    for r in df.to_dict("records"):
        if not r.get("error"):
            r.pop("error", None)
        rows.append(r)
    stops = (
        {str(k): int(v) for k, v in df["stop_reason"].value_counts().items()}
        if "stop_reason" in df
        else {}
    )
    figs = sorted(str(p) for p in (Path(folder) / "figures").glob("*.png"))
    return {
        "output_folder": folder,
        "report": Path(folder) / "report.html",
        "recorded": len(df),
        "missing": missing,
        "stop_reasons": stops,
        "figures": figs,
        "runs": rows,
    }


@show_app.command("machine")
def show_machine(
    name: Annotated[
        str, typer.Argument(help="machine preset (pmsm-300kw, im-300kw) or a machine TOML")
    ],
    plot: Annotated[
        Path | None, typer.Option(help="write a PNG: efficiency map, torque envelope, idle loss")
    ] = None,
    set_: SetOption = None,
    params: ParamsOption = None,
    json_: JsonOption = False,
) -> None:
    """Show a machine (losses as its parameter set gives them): rated figures, envelope, loss fits."""
    from .powertrain import ElectricMachine
    from .powertrain.summary import fit_band_rows, idle_loss_rows, idle_loss_source, rated_rows
    from .specs import load_machine
    from .specs.params import apply_parameter_set_machine

    set_ = _with_params(set_, params)
    m = ElectricMachine(
        apply_parameter_set_machine(
            load_machine(name, [x for x in set_ if not x.startswith("sim.")]), _params_of(set_)
        )
    )
    if json_:
        if plot is not None:
            from .plots.machine import plot_machine_map

            plot_machine_map(m, plot)
        _print_json(
            {
                "kind": "machine",
                "name": m.spec.name,
                "description": m.spec.description,
                "spec": m.spec,
                "rated": dict(rated_rows(m)),
                "idle_loss_source": idle_loss_source(m),
                "idle_loss": [
                    {
                        "speed": lab,
                        "speed_rpm": float(rpm),
                        "on_zero_torque_kw": float(on),
                        "on_zero_torque_pct_of_rating": float(pct),
                        "switched_off_kw": float(off),
                    }
                    for lab, rpm, on, pct, off in idle_loss_rows(m)
                ],
                "loss_fit": [
                    {
                        "band": band,
                        "min_r2": float(r2),
                        "at_rpm": float(at.split()[0]),
                        "max_fit_error_pct": float(err.split()[0]),
                    }
                    for band, r2, at, err in fit_band_rows(m)
                ],
                "plot": plot,
            }
        )
        return
    _out(_table(f"{m.spec.name}: {m.spec.description}", rated_rows(m)))
    t = Table(title=f"no-load loss (source: {idle_loss_source(m)})", title_justify="left")
    for col in ("speed", "[rpm]", "on, zero torque [kW]", "[% of rating]", "switched off [kW]"):
        t.add_column(escape(col), justify="right")
    for row in idle_loss_rows(m):
        t.add_row(*(escape(c) for c in row))
    _out(t)
    t = Table(
        title="loss fit a*T^2 + b*T + c over the feasible torques (study eq 4.5-4.6)",
        title_justify="left",
    )
    for col, just in (
        ("speed band", "right"),
        ("min R^2", "right"),
        ("at", "right"),
        ("max fit error / peak loss", "right"),
    ):
        t.add_column(escape(col), justify=just)
    for row in fit_band_rows(m):
        t.add_row(*(escape(c) for c in row))
    _out(t)
    if not m.spec.loss_map:
        # R^2 = 1 is no accident: the analytic model's loss is exactly quadratic in torque
        err_console.print(
            "note: the analytic loss model (DESIGN §6) is exactly quadratic in torque at each speed, "
            "so the fit is exact (R^2 = 1, 0 % error); measured maps show the fit's real error"
        )
    if plot is not None:
        from .plots.machine import plot_machine_map

        plot_machine_map(m, plot)
        _out(f"wrote {plot}")


@app.command("allocate")
def allocate_cmd(
    vehicle: Annotated[str, typer.Option(help="vehicle preset or TOML file")] = "rigid-4x4",
    speed_kmh: Annotated[float, typer.Option("--speed-kmh", help="vehicle speed [km/h]")] = 70.0,
    force_kn: Annotated[
        float, typer.Option("--force-kn", help="total force request [kN], < 0 = braking")
    ] = 12.0,
    mu: Annotated[float, _mu_option("tyre-road friction coefficient")] = 0.5,
    lat_acc: Annotated[float, typer.Option("--lat-acc", help="lateral acceleration [m/s^2]")] = 0.0,
    strategy: Annotated[list[str] | None, _strategy_option("all")] = None,
    set_: SetOption = None,
    params: ParamsOption = None,
    json_: JsonOption = False,
) -> None:
    """Allocate one force request and explain it: per-axle forces, active constraints, losses."""
    import math

    import numpy as np

    from .control.allocation import (
        allocate,
        build_problem,
        static_axle_loads,
        strategy_names,
    )
    from .specs import load_vehicle
    from .units import kmh_to_mps

    for opt, val, ok, rule in (
        (
            "--speed-kmh",
            speed_kmh,
            math.isfinite(speed_kmh) and 0.0 <= speed_kmh <= 250.0,
            "0..250 km/h",
        ),
        (
            "--force-kn",
            force_kn,
            math.isfinite(force_kn) and abs(force_kn) <= 2000.0,
            "-2000..2000 kN",
        ),
        ("--lat-acc", lat_acc, math.isfinite(lat_acc) and abs(lat_acc) <= 15.0, "-15..15 m/s^2"),
    ):
        if not ok:
            raise InputError(f"must be {rule}", source=f"option {opt}", value=val)
    from .control.allocation.params import (
        params_array,
        resolve_strategy_params,
        split_strategy_overrides,
    )
    from .specs.loader import normalise_overrides

    names = strategy or list(strategy_names())
    from .specs.params import apply_parameter_set

    set_ = _with_params(set_, params)
    veh_set, strat_set = split_strategy_overrides(normalise_overrides(set_))
    v = apply_parameter_set(
        load_vehicle(vehicle, {k: x for k, x in veh_set.items() if not k.startswith("sim.")}),
        _params_of(set_),
    )
    speed = kmh_to_mps(speed_kmh)
    force = force_kn * 1e3
    # quasi-static: longitudinal transfer from a = F/m, lateral force shared by static load
    fz = static_axle_loads(v, accel_mps2=force / v.mass_kg)
    share = np.array([a.static_load_kg for a in v.axles]) / v.mass_kg
    fy = v.mass_kg * lat_acc * share
    # --set sim.allocation_creep=true: the tyres' creep loss in the objective (as in simulation)
    creep = bool(_sim_of(set_).allocation_creep)
    prob = build_problem(
        v,
        axle_speed_mps=speed,
        axle_fz_n=fz,
        axle_fy_n=fy,
        mu=mu,
        force_request_n=force,
        creep=creep,
    )
    # each strategy's parameters (--set strategy.<field>=...; the spec's defaults otherwise)
    params_of = {s: params_array(v, resolve_strategy_params(s, strat_set)) for s in names}

    def kn(x: float) -> str:
        return f"{round(x / 1e3, 3) + 0.0:.3f}"  # + 0.0 turns -0.000 into 0.000

    if json_:

        def k(x) -> float:
            return float(x) / 1e3

        results = {}
        for s in names:
            r = allocate(prob, s, params=params_of[s])
            results[s] = {
                "status": r.status,
                "unmet_kn": k(r.unmet_n),
                "active_constraints": list(r.active_constraints),
                "total_loss_kw": k(r.total_loss_w),
                "machine_load_loss_kw": k(r.em_load_loss_w),
                "machine_idle_loss_kw": k(r.em_idle_loss_w),
                "brake_loss_kw": k(r.brake_loss_total_w),
                **({"creep_loss_kw": k(r.creep_loss_w)} if creep else {}),
                "axles": [
                    {
                        "axle": i + 1,
                        "machine_kn": k(r.em_force_n[i]),
                        "brake_kn": k(r.brake_force_n[i]),
                        "sum_kn": k(r.axle_force_n[i]),
                        "machine_on": bool(r.em_on[i]) if v.axles[i].driven else None,
                        "machine_loss_kw": k(r.em_loss_w[i]),
                        "brake_heat_kw": k(r.brake_loss_w[i]),
                    }
                    for i in range(v.n_axles)
                ],
            }
        _print_json(
            {
                "vehicle": v.name,
                "speed_kmh": speed_kmh,
                "force_kn": force_kn,
                "mu": mu,
                "lat_acc_mps2": lat_acc,
                "axles": [
                    {
                        "axle": i + 1,
                        "fz_kn": k(fz[i]),
                        "fy_kn": k(fy[i]),
                        "friction_left_kn": k(prob.friction_limit_n[i]),
                        "machine_min_kn": k(prob.em_force_min_n[i]) if v.axles[i].driven else None,
                        "machine_max_kn": k(prob.em_force_max_n[i]) if v.axles[i].driven else None,
                        "brake_max_kn": -k(prob.brake_force_min_n[i]),
                    }
                    for i in range(v.n_axles)
                ],
                "strategies": results,
            }
        )
        return

    head = Table(
        title=f"{v.name}: {speed_kmh:g} km/h, request {force_kn:g} kN, mu {mu:g}, a_y {lat_acc:g} m/s^2",
        title_justify="left",
    )
    head.add_column("axle", style="cyan")
    for col in ("Fz [kN]", "Fy [kN]", "h [kN]", "machine min..max [kN]", "brake max [kN]"):
        head.add_column(escape(col), justify="right")
    for i in range(v.n_axles):
        head.add_row(
            str(i + 1),
            f"{fz[i] / 1e3:.1f}",
            f"{fy[i] / 1e3:.1f}",
            f"{prob.friction_limit_n[i] / 1e3:.1f}",
            f"{prob.em_force_min_n[i] / 1e3:.1f}..{prob.em_force_max_n[i] / 1e3:.1f}"
            if v.axles[i].driven
            else "-",
            f"{-prob.brake_force_min_n[i] / 1e3:.0f}",
        )
    _out(head)
    _out(
        "h = sqrt((mu Fz)^2 - Fy^2): friction left for |machine + brake| on the axle",
        highlight=False,
    )
    for s in names:
        r = allocate(prob, s, params=params_of[s])
        t = Table(title=f"{s}: {r.status}, unmet {kn(r.unmet_n)} kN", title_justify="left")
        t.add_column("axle", style="cyan")
        for col in (
            "machine [kN]",
            "brake [kN]",
            "sum [kN]",
            "machine",
            "machine loss [kW]",
            "brake heat [kW]",
        ):
            t.add_column(escape(col), justify="right")
        for i in range(v.n_axles):
            state = ("on" if r.em_on[i] else "off") if v.axles[i].driven else "-"
            t.add_row(
                str(i + 1),
                kn(r.em_force_n[i]),
                kn(r.brake_force_n[i]),
                kn(r.axle_force_n[i]),
                state,
                kn(r.em_loss_w[i]),
                kn(r.brake_loss_w[i]),
            )
        _out(t)
        active = "; ".join(r.active_constraints) or "none"
        _out(f"  active constraints: {escape(active)}", highlight=False, soft_wrap=True)
        tyre = f" + tyre creep {kn(r.creep_loss_w)}" if creep else ""
        _out(
            f"  loss {kn(r.total_loss_w)} kW = machines (load) {kn(r.em_load_loss_w)}"
            f" + machines (idle) {kn(r.em_idle_loss_w)} + brakes {kn(r.brake_loss_total_w)}"
            f"{tyre} kW",
            highlight=False,
            soft_wrap=True,
        )
        util = [
            math.hypot(float(r.axle_force_n[i]), float(fy[i])) / (mu * float(fz[i]))
            if fz[i] > 0
            else 0.0
            for i in range(v.n_axles)
        ]
        _out(
            f"  tyre utilisation sqrt(Fx^2 + Fy^2) / (mu Fz): {', '.join(f'{u:.3f}' for u in util)}"
            f" (largest {max(util):.3f})",
            highlight=False,
            soft_wrap=True,
        )


def _show_input_warning(default):
    """A ``warnings.showwarning`` printing each :class:`InputWarning` once as a yellow line on stderr."""
    seen: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, InputWarning):
            return default(message, category, filename, lineno, file, line)
        text = str(message)
        if text not in seen:
            seen.add(text)
            err_console.print(
                f"[yellow]warning: {escape(text)}[/]", highlight=False, soft_wrap=True
            )

    return show


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``axlewise`` console script."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", InputWarning)  # every input of this command, once each
            warnings.showwarning = _show_input_warning(warnings.showwarning)
            # without standalone mode typer returns the code of a typer.Exit (Ctrl-C becomes 130)
            rc = app(args=argv, standalone_mode=False)
    except InputError as exc:
        err_console.print(f"[bold red]error:[/] {exc}", highlight=False, soft_wrap=True)
        return 2
    except typer.Exit as exc:
        return exc.exit_code
    except typer.Abort:
        err_console.print("aborted")
        return 130
    except KeyboardInterrupt:
        err_console.print("interrupted")
        return 130
    except (
        OSError
    ) as exc:  # a file or folder that cannot be read or written: one line, no traceback
        where = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        err_console.print(
            f"[bold red]error:[/] {escape(exc.strerror or str(exc))}{escape(where)}",
            highlight=False,
            soft_wrap=True,
        )
        return 2
    except Exception as exc:
        # click's usage errors (typer vendors click, so match by interface, not by class)
        if hasattr(exc, "show") and hasattr(exc, "exit_code"):
            param = getattr(exc, "param", None)
            if getattr(param, "opts", None) and getattr(
                exc, "message", None
            ):  # a bad option: one line, as InputError
                opt = max(param.opts, key=len)
                err_console.print(
                    f"[bold red]error:[/] option {escape(opt)}: {escape(exc.message)}",
                    highlight=False,
                    soft_wrap=True,
                )
                return 2
            exc.show()
            return int(exc.exit_code) if exc.exit_code else 2
        raise
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
