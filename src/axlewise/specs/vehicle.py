"""Vehicle, axle, drive-unit, brake and battery specs."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from ..units import J_PER_KWH
from .base import Spec
from .machine import MachineSpec
from .tyre import TyreSpec

GRAVITY_MPS2 = 9.81  # study Table 3.1


class BrakeSpec(Spec):
    """Pneumatic friction brake of one axle (both wheel ends together)."""

    force_max_n: float = Field(
        gt=0, le=5e5, description="max braking force of the axle at the ground [N]"
    )
    time_constant_s: float = Field(default=0.12, ge=0, le=2.0, description="first-order lag [s]")


class DriveUnitSpec(Spec):
    """An e-axle: machine, single-speed gear, role and an optional clutch."""

    machine: MachineSpec
    gear_ratio: float = Field(gt=0, le=100, description="motor speed / wheel speed [-]")
    role: Literal["cruise", "startability"]
    clutch: bool = Field(default=False, description="a (dog) clutch can disconnect the rotor")
    transmission_efficiency: float | None = Field(
        default=None, gt=0, le=1.0, description="default 0.99**(gear_ratio/3) (study eq 2.3)"
    )

    @property
    def efficiency(self) -> float:
        """Transmission efficiency [-]: 0.99^(gr/3) unless given (eq 2.3)."""
        if self.transmission_efficiency is not None:
            return self.transmission_efficiency
        return 0.99 ** (self.gear_ratio / 3.0)


class AxleSpec(Spec):
    """One axle with its two wheel ends.

    ``x_m`` is the distance behind the front axle (front axle at 0). Axles that share a
    ``load_group`` (a tandem bogie) share load transfer in proportion to their static loads.
    """

    x_m: float = Field(ge=0, le=20, description="distance behind the front axle [m]")
    track_width_m: float = Field(gt=1.0, le=3.0)
    steered: bool = False
    dual_tyres: bool = False
    static_load_kg: float = Field(
        gt=0, le=20000, description="static axle load on flat ground [kg]"
    )
    unsprung_mass_kg: float = Field(gt=0, le=3000)
    roll_stiffness_nm_per_rad: float = Field(
        gt=0, le=1e8, description="suspension roll stiffness [N m/rad]"
    )
    roll_damping_nms_per_rad: float = Field(
        ge=0, le=1e7, description="suspension roll damping [N m s/rad]"
    )
    roll_centre_height_m: float = Field(
        ge=0, le=2.0, description="roll-centre height above ground [m]"
    )
    tyre: TyreSpec
    brake: BrakeSpec
    drive: DriveUnitSpec | None = None
    load_group: str = Field(
        default="", description="name of a tandem group sharing load; '' = none"
    )

    @property
    def driven(self) -> bool:
        """True when an e-axle drives this axle."""
        return self.drive is not None


class BatterySpec(Spec):
    """Battery: capacity, conversion efficiencies (study eq 2.4/2.5) and internal resistance.

    Fields left ``None`` are filled by the run's parameter set (``sim.params``, docs/model.md §4).
    """

    capacity_kwh: float = Field(gt=0, le=5000, description="usable capacity [kWh] (study: 400)")
    soc_initial: float = Field(default=0.8, ge=0, le=1)
    soc_min: float = Field(
        default=0.0,
        ge=0,
        lt=1,
        description="floor of the usable window: battery-empty when SoC reaches it [-]",
    )
    efficiency_motoring: float | None = Field(
        default=None,
        gt=0,
        le=1,
        description="eta_mot, eq 2.4 [-]; None = the run's parameter set (study: 0.96 for battery + inverter)",
    )
    efficiency_generating: float | None = Field(
        default=None,
        gt=0,
        le=1,
        description="eta_gen, eq 2.5 [-]; None = the run's parameter set (study: 0.96)",
    )
    internal_resistance_ohm: float | None = Field(
        default=None,
        ge=0,
        le=10,
        description="pack internal resistance [ohm] (I^2 R on the pack current); None = the run's parameter set",
    )
    open_circuit_voltage_v: float | None = Field(
        default=None,
        gt=0,
        le=2000,
        description="pack open-circuit voltage [V]; None = the run's parameter set",
    )

    @property
    def eta_motoring(self) -> float:
        """eta_mot [-] (the study's 0.96 when neither the file nor a parameter set gives it)."""
        return 0.96 if self.efficiency_motoring is None else self.efficiency_motoring

    @property
    def eta_generating(self) -> float:
        """eta_gen [-] (the study's 0.96 when neither the file nor a parameter set gives it)."""
        return 0.96 if self.efficiency_generating is None else self.efficiency_generating

    @property
    def capacity_j(self) -> float:
        """Usable capacity [J]."""
        return self.capacity_kwh * J_PER_KWH


class ChassisControlSpec(Spec):
    """The truck's chassis controllers between the allocation and the actuators: wheel-slip
    control, hill hold and the fade of regenerative braking at low speed.

    ABS (per wheel, on the friction brake command) and traction / drag-torque control (per
    driven axle, on the machine torque command: traction and regeneration) regulate the
    longitudinal slip to a target taken from the tyre's force-slip curve at the wheel's current
    load and the road friction (the peak of the Magic Formula's pure-slip curve), or to a fixed
    target. ABS is mandatory on EU heavy trucks (UN ECE R13); both are on by default.
    """

    abs_enabled: bool = Field(default=True, description="ABS on each wheel's friction brake")
    tcs_enabled: bool = Field(
        default=True, description="traction and drag-torque control on each machine"
    )
    slip_target: float | None = Field(
        default=None,
        gt=0,
        lt=1,
        description="fixed slip target |kappa| [-]; None: the peak slip of the tyre curve at the current load",
    )
    slip_target_factor: float = Field(
        default=1.0, gt=0, le=2, description="multiplies the tyre-curve slip target [-]"
    )
    abs_speed_min_mps: float = Field(
        default=1.5,
        ge=0,
        le=10,
        description="below this vehicle speed ABS stands by, so the truck can come to a stop [m/s]",
    )
    release_rate_1ps: float = Field(
        default=30.0,
        gt=0,
        le=1000,
        description="traction control: torque-cap decrease per second per unit of relative slip excess, in peak torques [1/s]",
    )
    abs_release_gain: float = Field(
        default=0.5,
        gt=0,
        le=10,
        description="ABS release: the brake command drops to the force acting x (1 - gain x relative slip excess) [-]",
    )
    abs_reapply_fraction: float = Field(
        default=0.85,
        ge=0,
        le=1,
        description="ABS re-apply: once the wheel is back within target, the command returns at once to this "
        "fraction of the force at which the slip passed the target [-]",
    )
    apply_rate_1ps: float = Field(
        default=3.0,
        gt=0,
        le=100,
        description="cap increase per second while the slip is below target, in wheel friction forces (ABS) "
        "or peak torques (traction control), scaled by the relative slip deficit [1/s]",
    )
    hill_hold: bool = Field(
        default=True,
        description="at standstill on a grade the drive cannot overcome, hold the truck on its brakes",
    )
    hill_hold_speed_mps: float = Field(
        default=0.3, gt=0, le=3, description="hill hold engages below this speed [m/s]"
    )
    regen_fade_speed_mps: float = Field(
        default=2.0,
        ge=0,
        le=10,
        description="the machines' regenerative force bound fades linearly to 0 below this speed, the "
        "friction brakes take over (a machine cannot brake at standstill without reversing); 0 = no fade [m/s]",
    )


class VehicleSpec(Spec):
    """A rigid truck with N axles (2..5), numbered from the front.

    The CoG longitudinal position follows from the static axle loads (moment balance), so it
    is a derived property; the CoG height is given.
    """

    name: str = Field(min_length=1)
    description: str = ""
    mass_kg: float = Field(gt=0, le=100000, description="total mass incl. payload [kg]")
    cog_height_m: float = Field(gt=0, le=4.0, description="CoG height of the whole vehicle [m]")
    yaw_inertia_kgm2: float = Field(
        gt=0, le=1e7, description="Izz of the whole vehicle about its CoG [kg m^2]"
    )
    roll_inertia_kgm2: float = Field(
        gt=0, le=1e6, description="Ixx of the sprung mass about its CoG [kg m^2]"
    )
    frontal_area_m2: float = Field(gt=0, le=20)
    drag_coefficient: float = Field(gt=0, le=2.0)
    steering_ratio: float = Field(
        default=20.0, gt=1, le=50, description="steering-wheel / road-wheel angle [-]"
    )
    steer_angle_max_rad: float = Field(default=0.7, gt=0, le=1.2)
    ackermann: bool = Field(default=False, description="Ackermann geometry on steered axles")
    battery: BatterySpec
    axles: tuple[AxleSpec, ...] = Field(min_length=2, max_length=5)
    chassis_control: ChassisControlSpec = Field(default_factory=ChassisControlSpec)

    @model_validator(mode="after")
    def _check(self) -> VehicleSpec:
        xs = [a.x_m for a in self.axles]
        if abs(xs[0]) > 1e-9:
            raise ValueError(
                f"axles[0].x_m must be 0 (positions are measured from the front axle), got {xs[0]}"
            )
        for i in range(1, len(xs)):
            if xs[i] <= xs[i - 1]:
                raise ValueError(
                    f"axle positions must increase from front to rear: axles[{i}].x_m = {xs[i]} "
                    f"is not behind axles[{i - 1}].x_m = {xs[i - 1]}"
                )
        total = sum(a.static_load_kg for a in self.axles)
        if abs(total - self.mass_kg) > 1e-3 * self.mass_kg:
            raise ValueError(
                f"static axle loads sum to {total:g} kg but mass_kg is {self.mass_kg:g} kg; "
                "they must agree within 0.1 %"
            )
        if not any(a.driven for a in self.axles):
            raise ValueError("at least one axle must have a drive unit ([axles.drive])")
        if not any(a.steered for a in self.axles):
            raise ValueError("at least one axle must be steered")
        unsprung = sum(a.unsprung_mass_kg for a in self.axles)
        if unsprung >= self.mass_kg:
            raise ValueError(
                f"unsprung masses sum to {unsprung:g} kg, not less than mass_kg {self.mass_kg:g}"
            )
        for i, a in enumerate(self.axles):
            if a.unsprung_mass_kg >= a.static_load_kg:
                raise ValueError(
                    f"axles[{i}].unsprung_mass_kg ({a.unsprung_mass_kg:g}) must be less than its "
                    f"static_load_kg ({a.static_load_kg:g})"
                )
            cap = a.tyre.load_max_n * (4 if a.dual_tyres else 2)
            if a.static_load_kg * GRAVITY_MPS2 > 1.5 * cap:
                raise ValueError(
                    f"axles[{i}] static load {a.static_load_kg:g} kg is over 150 % of its tyres' "
                    f"rated capacity ({cap / GRAVITY_MPS2:.0f} kg)"
                )
        groups: dict[str, list[int]] = {}
        for i, a in enumerate(self.axles):
            if a.load_group:
                groups.setdefault(a.load_group, []).append(i)
        for g, idx in groups.items():
            if len(idx) < 2:
                raise ValueError(
                    f"load_group '{g}' has only one axle (axles[{idx[0]}]); a group needs two or more"
                )
            if idx != list(range(idx[0], idx[-1] + 1)):
                raise ValueError(f"load_group '{g}' axles {idx} are not adjacent")
        if self.cog_x_m <= 0 or self.cog_x_m >= xs[-1]:
            raise ValueError(
                f"CoG from the axle loads lies at {self.cog_x_m:.3f} m, outside the axles"
            )
        return self

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return len(self.axles)

    @property
    def cog_x_m(self) -> float:
        """CoG distance behind the front axle [m], from the static axle loads."""
        return sum(a.static_load_kg * a.x_m for a in self.axles) / sum(
            a.static_load_kg for a in self.axles
        )

    @property
    def wheelbase_m(self) -> float:
        """Distance from the front axle to the centre of the rearmost axle group [m]."""
        last = self.axles[-1]
        if last.load_group:
            grp = [a for a in self.axles if a.load_group == last.load_group]
            return sum(a.x_m for a in grp) / len(grp)
        return last.x_m

    @property
    def driven_axles(self) -> tuple[int, ...]:
        """Indices (0-based) of the driven axles."""
        return tuple(i for i, a in enumerate(self.axles) if a.driven)

    @property
    def wheel_formula(self) -> str:
        """E.g. '6x4': wheel positions x driven wheel positions."""
        return f"{2 * self.n_axles}x{2 * len(self.driven_axles)}"
