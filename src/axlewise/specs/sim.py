"""Driver and simulation settings."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import Spec

#: highest road friction coefficient accepted anywhere (options, specs, experiment files,
#: allocation problems): dry asphalt peaks near 1.0-1.2 for truck tyres, so 1.5 leaves room
MU_MAX = 1.5


class DriverSpec(Spec):
    """Driver model and speed-planning settings.

    Longitudinal: F_req = m a_ref + resistances + PI on the speed error, with a preview of the
    planned speed. Lateral: preview path follower on curvature, lateral deviation and heading error.
    """

    speed_kp_n_per_mps: float = Field(
        default=8000.0, ge=0, description="P gain on speed error [N/(m/s)]"
    )
    speed_ki_n_per_m: float = Field(default=800.0, ge=0, description="I gain on speed error [N/m]")
    speed_preview_s: float = Field(default=1.0, ge=0, le=10)
    lateral_preview_s: float = Field(default=1.0, gt=0, le=5)
    steer_rate_max_radps: float = Field(
        default=0.5, gt=0, le=10, description="road-wheel angle rate limit [rad/s]"
    )
    lateral_deviation_gain_1pm: float = Field(default=0.03, ge=0, description="[rad/m]")
    heading_error_gain: float = Field(default=1.0, ge=0, description="[rad/rad]")
    lateral_acceleration_max_mps2: float = Field(
        default=2.0, gt=0, le=8, description="speed planning: v <= sqrt(a_y,max/|kappa|)"
    )
    acceleration_max_mps2: float = Field(
        default=0.6, gt=0, le=5, description="speed planning, forward pass"
    )
    deceleration_max_mps2: float = Field(
        default=0.8, gt=0, le=8, description="speed planning, backward pass"
    )
    launch_speed_mps: float = Field(default=0.0, ge=0, le=40, description="initial speed [m/s]")
    speed_max_mps: float | None = Field(
        default=None,
        gt=0,
        le=60,
        description="vehicle speed limiter [m/s]: caps the route's speed limits; None = the run's "
        "parameter set (calibrated: 90 km/h, EU heavy trucks; study: none)",
    )
    preview_speed_min_mps: float = Field(
        default=3.0,
        ge=0,
        le=30,
        description="speed preview distance uses at least this speed [m/s]",
    )
    stop_window_m: float = Field(
        default=2.0,
        gt=0,
        le=50,
        description="a route stop counts as reached this far before it [m]",
    )
    stop_speed_mps: float = Field(
        default=0.3,
        gt=0,
        le=3,
        description="below this speed at a route stop the dwell starts [m/s]",
    )
    hold_force_g: float = Field(
        default=0.3,
        ge=0,
        le=1.5,
        description="brake request while standing at a stop, as a multiple of m g [-]",
    )


class SimSpec(Spec):
    """Integration, recording and stop-condition settings, and the environment."""

    mu: float = Field(default=0.8, gt=0, le=MU_MAX, description="road friction coefficient [-]")
    params: str = Field(
        default="calibrated",
        min_length=1,
        description="parameter set filling what the vehicle and driver leave unset: 'calibrated' "
        "(published component data, the default), 'study' (the thesis as written) or a TOML file",
    )
    allocation_friction: Literal["wheel", "axle"] = Field(
        default="wheel",
        description="friction rows of the allocation and limiter: 'wheel' (each wheel's own friction "
        "circle at the tyre's peak, machine share <= 2 x the weaker wheel through the open differential, "
        "brakes per wheel) or 'axle' (the study's per-axle rows sqrt((mu Fz)^2 - Fy^2), brakes split equally)",
    )
    allocation_creep: bool = Field(
        default=False,
        description="add the tyres' creep loss v Fx^2 / K_x (slip stiffness at each wheel's load, linear "
        "range) to the loss plm/ilplm/ilplm-exact minimise; false = the study's objective",
    )
    margin_per_wheel: bool = Field(
        default=False,
        description="plm-margin / ilplm-margin limit every wheel end's utilisation and "
        "plm-weighted weights it (with allocation_friction 'wheel'); false = each axle's "
        "(docs/allocation.md, 'Per wheel')",
    )
    tyre_mf: Literal["exact", "fast"] = Field(
        default="fast",
        description="Magic Formula evaluation: 'fast' (branch-free polynomials, every wheel in one "
        "vectorised pass; forces within 3e-9 of mu Fz, summaries within ~1e-7 of 'exact', "
        "docs/model.md §4.5) or 'exact' (libm atan/sin/cos/exp, the regression goldens' path)",
    )
    plant_dt_s: float = Field(default=0.002, gt=0, le=0.01, description="fixed plant step [s]")
    controller_rate_hz: float = Field(default=100.0, gt=0, le=2000)
    record_rate_hz: float = Field(default=10.0, gt=0, le=1000)
    record_every_m: float = Field(
        default=10.0, gt=0, description="also record every this many metres"
    )
    air_density_kgpm3: float = Field(default=1.2, gt=0, le=2, description="study Table 3.1")
    gravity_mps2: float = Field(default=9.81, gt=9, lt=10.5, description="study Table 3.1")
    rollover_angle_rad: float = Field(default=1.0, gt=0, le=1.6, description="study §3.3.6")
    stall_speed_mps: float = Field(default=0.8, ge=0, description="study §3.3.6")
    stall_time_s: float = Field(default=4.0, gt=0, description="study §3.3.6")
    launch_time_max_s: float = Field(
        default=30.0,
        gt=0,
        le=3600,
        description="stall: the truck has not exceeded the stall speed this long after the start (planned stops aside) [s]",
    )
    rollback_speed_mps: float = Field(
        default=0.5,
        gt=0,
        le=5,
        description="rollback: the truck moves backwards faster than this [m/s]",
    )
    lane_half_width_m: float = Field(
        default=1.75,
        gt=0,
        le=20,
        description="off-road: lateral deviation from the reference line beyond this [m]",
    )
    spin_course_error_rad: float = Field(
        default=0.8,
        gt=0,
        le=3.1,
        description="spin: course error (heading error + sideslip) beyond this [rad]",
    )
    slip_report_threshold: float = Field(
        default=0.15,
        gt=0,
        lt=1,
        description="wheel-slip bookkeeping: time with |slip| beyond this counts as excessive slip [-]",
    )
    time_max_s: float | None = Field(
        default=None,
        gt=0,
        description="time limit [s]; default: time_limit_factor x the planned trip time + 300 s",
    )
    time_limit_factor: float = Field(default=2.0, ge=1, le=100, description="see time_max_s [-]")
    record_precision: Literal["mixed", "float64"] = Field(
        default="mixed",
        description="result columns: time, distance and SoC in float64, flags int8, the rest "
        "(running integrals too; their exact ends go with the result) in float32 ('mixed', "
        "under half the memory), or all float64",
    )

    @model_validator(mode="after")
    def _check(self) -> SimSpec:
        if self.controller_rate_hz * self.plant_dt_s > 1.0 + 1e-12:
            raise ValueError(
                f"controller_rate_hz {self.controller_rate_hz:g} is faster than the plant step "
                f"{self.plant_dt_s:g} s allows (at most {1 / self.plant_dt_s:g} Hz)"
            )
        ratio = 1.0 / (self.controller_rate_hz * self.plant_dt_s)
        if abs(ratio - round(ratio)) > 1e-6 * ratio:
            raise ValueError(
                f"the controller period 1/{self.controller_rate_hz:g} Hz must be a whole number of plant "
                f"steps of {self.plant_dt_s:g} s (it is {ratio:.4g}); e.g. plant_dt_s = "
                f"{1.0 / (self.controller_rate_hz * max(1, round(ratio))):g}"
            )
        return self
