"""Named parameter sets: the component data a vehicle file does not give (PyBaMM's idea).

A parameter set fills every field a vehicle or driver spec leaves ``None``: machine losses of
machines without their own map, the analytic model's current cap, e-axle gear efficiency,
battery conversion efficiencies and internal resistance, and the vehicle speed limiter. What a
file or an override gives explicitly always wins. Two sets ship (``data/params``):

- ``study``: the thesis as written (the authors' analytic machine model with their current cap,
  gearing ``0.99^(gr/3)``, a lumped 0.96 battery + inverter, no speed limiter);
- ``calibrated`` (the default): every number from a published source (docs/model.md §4).

A run chooses one with ``sim.params`` (``--params`` on the CLI, a field of experiment files);
it is part of every run key through the resolved specs.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Literal

from pydantic import Field, ValidationError

from ..errors import InputError
from ..units import KMH_PER_MPS
from .base import Spec
from .machine import MachineSpec
from .sim import DriverSpec
from .vehicle import VehicleSpec

#: packaged coefficient files of the VECTO generic maps, by machine kind (data/machines/vecto)
VECTO_GENERIC = {"pmsm": "vecto/psm-generic.csv", "im": "vecto/asm-generic.csv"}


class ParameterSetSpec(Spec):
    """What a parameter set supplies (SI; the limiter in km/h as regulations state it)."""

    name: str = Field(min_length=1)
    description: str = ""
    base: str = Field(
        default="",
        description="another set (name or file) this one starts from; its fields are replaced",
    )
    machine_loss: Literal["analytic", "vecto-generic"] = Field(
        description="losses of machines without a loss_map: the study authors' analytic model, or "
        "VECTO's generic normalised PSM/ASM maps (inverter included) scaled to the rating"
    )
    analytic_current_cap: bool = Field(
        default=False, description="analytic model: the authors' current cap (study: true)"
    )
    transmission: Literal["study", "per-mesh"] = Field(
        description="gear efficiency of drive units without one: 'study' = 0.99^(gr/3) (eq 2.3), "
        "'per-mesh' = mesh_efficiency^stages"
    )
    transmission_mesh_efficiency: float = Field(default=0.985, gt=0.5, le=1.0)
    transmission_stages: int = Field(default=2, ge=1, le=4)
    battery_efficiency_motoring: float = Field(gt=0, le=1)
    battery_efficiency_generating: float = Field(gt=0, le=1)
    battery_internal_resistance_ohm: float = Field(default=0.0, ge=0, le=10)
    battery_open_circuit_voltage_v: float = Field(default=650.0, gt=0, le=2000)
    machine_idle_loss_factor: float = Field(
        default=1.0,
        ge=0,
        le=5,
        description="scales every machine's zero-torque loss (MachineSpec.idle_loss_factor)",
    )
    speed_limiter_kmh: float | None = Field(default=None, gt=0, le=200)
    sources: dict[str, str] = Field(default_factory=dict, description="field -> published source")

    def gear_efficiency(self, gear_ratio: float) -> float:
        """Transmission efficiency [-] this set gives a drive unit of ``gear_ratio``."""
        if self.transmission == "study":
            return 0.99 ** (gear_ratio / 3.0)  # eq 2.3
        return self.transmission_mesh_efficiency**self.transmission_stages


PARAMETER_SETS = ("calibrated", "study")


@functools.lru_cache(maxsize=32)
def _load(path: str, mtime: float) -> ParameterSetSpec:
    from .loader import read_toml, validation_to_input_error

    data, lines = read_toml(Path(path))
    if data.get("base"):
        # a variant: the base set's fields, replaced by this file's (sources merged)
        ref = str(data["base"])
        base_path = Path(path).parent / ref if ref.endswith(".toml") else None
        base = load_parameter_set(base_path if base_path is not None else ref).model_dump()
        sources = {**base.pop("sources"), **data.get("sources", {})}
        data = {**base, **data, "sources": sources}
    try:
        return ParameterSetSpec.model_validate(data)
    except ValidationError as exc:
        raise validation_to_input_error(exc, ParameterSetSpec, Path(path), lines) from None


def load_parameter_set(name_or_path: str | Path) -> ParameterSetSpec:
    """A packaged parameter set by name (``calibrated``, ``study``) or a TOML file."""
    from .loader import data_dir

    text = str(name_or_path)
    packaged = data_dir("params") / f"{text}.toml"
    if (
        not text.endswith(".toml") and packaged.is_file()
    ):  # 'calibrated', 'sensitivity/study-idle-x0.5', ...
        path = packaged
    else:
        path = Path(text)
        if path.suffix != ".toml" or not path.is_file():
            raise InputError(
                f"unknown parameter set; valid names: {', '.join(PARAMETER_SETS)}, or a .toml file",
                location="sim.params",
                value=text,
            )
    return _load(str(path.resolve()), path.stat().st_mtime)


def _machine(m: MachineSpec, ps: ParameterSetSpec) -> MachineSpec:
    upd: dict = {}
    if not m.loss_map and ps.machine_loss == "vecto-generic":
        from .loader import data_dir

        upd["loss_map"] = str(data_dir("machines") / VECTO_GENERIC[m.kind])
        upd["loss_map_kind"] = "vcoef"
    if m.analytic_current_cap is None:
        upd["analytic_current_cap"] = ps.analytic_current_cap
    if m.idle_loss_factor is None:
        upd["idle_loss_factor"] = ps.machine_idle_loss_factor
    return m.model_copy(update=upd) if upd else m


def apply_parameter_set_machine(
    machine: MachineSpec, params: str | Path | ParameterSetSpec
) -> MachineSpec:
    """A machine with its loss source and current cap from a parameter set when it gives none."""
    ps = params if isinstance(params, ParameterSetSpec) else load_parameter_set(params)
    return _machine(machine, ps)


def apply_parameter_set(vehicle: VehicleSpec, params: str | Path | ParameterSetSpec) -> VehicleSpec:
    """The vehicle with every field it leaves ``None`` filled from a parameter set."""
    ps = params if isinstance(params, ParameterSetSpec) else load_parameter_set(params)
    axles = []
    for ax in vehicle.axles:
        if ax.drive is None:
            axles.append(ax)
            continue
        d = ax.drive
        upd: dict = {"machine": _machine(d.machine, ps)}
        if d.transmission_efficiency is None:
            upd["transmission_efficiency"] = ps.gear_efficiency(d.gear_ratio)
        axles.append(ax.model_copy(update={"drive": d.model_copy(update=upd)}))
    b = vehicle.battery
    bu = {
        k: v
        for k, v in (
            ("efficiency_motoring", ps.battery_efficiency_motoring),
            ("efficiency_generating", ps.battery_efficiency_generating),
            ("internal_resistance_ohm", ps.battery_internal_resistance_ohm),
            ("open_circuit_voltage_v", ps.battery_open_circuit_voltage_v),
        )
        if getattr(b, k) is None
    }
    return vehicle.model_copy(update={"axles": tuple(axles), "battery": b.model_copy(update=bu)})


def apply_parameter_set_driver(
    driver: DriverSpec, params: str | Path | ParameterSetSpec
) -> DriverSpec:
    """The driver with its speed limiter from the parameter set when it gives none."""
    ps = params if isinstance(params, ParameterSetSpec) else load_parameter_set(params)
    if driver.speed_max_mps is not None or ps.speed_limiter_kmh is None:
        return driver
    return driver.model_copy(update={"speed_max_mps": ps.speed_limiter_kmh / KMH_PER_MPS})


def parameter_set_rows(params: str | Path | ParameterSetSpec) -> list[tuple[str, str, str]]:
    """(quantity, value, source) rows of a parameter set, for ``show`` commands and docs."""
    ps = params if isinstance(params, ParameterSetSpec) else load_parameter_set(params)
    src = ps.sources
    gear = (
        "0.99^(gr/3)"
        if ps.transmission == "study"
        else f"{ps.transmission_mesh_efficiency:g}^{ps.transmission_stages} = {ps.gear_efficiency(1):.4f}"
    )
    rows = [
        (
            "machine losses",
            ps.machine_loss + (" (current cap)" if ps.analytic_current_cap else ""),
            src.get("machine_loss", ""),
        ),
        ("gear efficiency", gear, src.get("transmission", "")),
        (
            "battery eta_mot / eta_gen",
            f"{ps.battery_efficiency_motoring:g} / {ps.battery_efficiency_generating:g}",
            src.get("battery_efficiency", ""),
        ),
        (
            "battery R_i [ohm] / U_oc [V]",
            f"{ps.battery_internal_resistance_ohm:g} / {ps.battery_open_circuit_voltage_v:g}",
            src.get("battery_resistance", ""),
        ),
        (
            "speed limiter [km/h]",
            "none" if ps.speed_limiter_kmh is None else f"{ps.speed_limiter_kmh:g}",
            src.get("speed_limiter", ""),
        ),
    ]
    return rows
