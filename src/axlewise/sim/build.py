"""Specs -> compiled arrays for the closed loop (the one place where the two layers meet).

:func:`build_kernel_inputs` is the one builder: it calls the plant's, the powertrain's and the
allocation's array builders and this module's route and control builders, and sets the initial
loop state, so :func:`~axlewise.sim.simulate` and :func:`~axlewise.sim.compile_kernel` hand the
kernel exactly the same types.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from ..control.allocation.build import BRAKE_LOSS_A_W_PER_N2
from ..road import Route, plan_speed
from ..specs import DriverSpec, SimSpec, VehicleSpec


class RouteArrays(NamedTuple):
    """Route profiles on a uniform distance grid ``k * ds_m`` (compiled lookups)."""

    ds_m: float
    length_m: float
    curvature_1pm: np.ndarray
    grade: np.ndarray
    speed_ref_mps: np.ndarray
    speed_limit_mps: np.ndarray
    stops_s_m: np.ndarray
    stops_duration_s: np.ndarray
    mu: (
        np.ndarray
    )  # road friction on the grid [-]; empty: the run's mu everywhere (ControlParams.mu)


class ControlParams(NamedTuple):
    """Driver, limiter, actuator, stop-condition and recorder settings as plain numbers."""

    dt_s: float
    dt_ctrl_s: float
    controller_every: int
    mu: float
    kp: float
    ki: float
    speed_preview_s: float
    preview_speed_min_mps: float
    rolling_resistance_coefficient: float
    lateral_preview_s: float
    wheelbase_m: float
    understeer_gradient: float
    deviation_gain_1pm: float
    heading_gain: float
    steer_max_rad: float
    steer_rate_max_radps: float
    steering_ratio: float
    limiter_study_form: bool
    driven_f: np.ndarray
    brake_force_max_n: np.ndarray
    brake_time_constant_s: np.ndarray
    brake_loss_a_w_per_n2: np.ndarray
    hold_force_n: float
    stop_window_m: float
    stop_speed_mps: float
    rollover_angle_rad: float
    stall_speed_mps: float
    stall_time_s: float
    launch_time_max_s: float
    rollback_speed_mps: float
    lane_half_width_m: float
    spin_course_error_rad: float
    soc_min: float
    time_max_s: float
    record_dt_s: float
    record_ds_m: float
    mass_kg: float
    gravity_mps2: float
    air_density_kgpm3: float
    drag_area_m2: float
    rolling_radius_m: np.ndarray
    # grip: friction rows per wheel, wheel-slip control (ABS, traction / drag-torque control), hill hold
    grip_wheel: bool
    creep_aware: bool  # sim.allocation_creep: the tyres' creep loss in the allocation's objective
    margin_per_wheel: bool  # sim.margin_per_wheel: the margin strategies' u_max per wheel end
    abs_on: bool
    tcs_on: bool
    slip_target_fixed: float
    slip_target_factor: float
    slip_speed_min_mps: float
    slip_release_rate_1ps: float
    slip_apply_rate_1ps: float
    abs_release_gain: float
    abs_reapply_fraction: float
    slip_report_threshold: float
    hill_hold: bool
    hill_hold_speed_mps: float
    regen_fade_speed_mps: float
    stop_decel_mps2: float
    mf: np.ndarray
    n_tyres: np.ndarray
    mu_scale: np.ndarray


def build_route_arrays(
    route: Route, driver: DriverSpec, ds_m: float = 1.0, mu_default: float | None = None
) -> tuple[RouteArrays, float]:
    """Uniform-grid route profiles plus the planned speed; also the planned trip time [s].

    Road friction: the route's ``mu`` where it has one, ``mu_default`` (the run's) elsewhere; a
    route without friction segments gets an empty array (the kernel then uses the run's mu
    unchanged, so such runs are bit-identical to before).
    """
    n = max(2, int(math.ceil(route.length_m / ds_m)) + 1)
    s = np.linspace(0.0, route.length_m, n)
    if (
        driver.speed_max_mps is not None
        and float(np.max(route.speed_limit_mps)) > driver.speed_max_mps
    ):
        # the vehicle's speed limiter caps every posted limit (EU heavy trucks: 90 km/h)
        route = dataclasses.replace(
            route, speed_limit_mps=np.minimum(route.speed_limit_mps, driver.speed_max_mps)
        )
    prof = route.at(s)
    s_plan, v_plan = plan_speed(
        route,
        lateral_acceleration_max_mps2=driver.lateral_acceleration_max_mps2,
        acceleration_max_mps2=driver.acceleration_max_mps2,
        deceleration_max_mps2=driver.deceleration_max_mps2,
        start_speed_mps=max(driver.launch_speed_mps, route.start_speed_mps),
        ds_m=ds_m,  # plan on the lookup grid: coarse route samples would stretch launches
    )
    v_ref = np.interp(s, s_plan, v_plan)
    # trip time of the plan; standstills at stops and the launch count at a 1 m/s floor
    t_plan = float(np.sum(np.diff(s) / np.maximum(0.5 * (v_ref[1:] + v_ref[:-1]), 1.0))) + float(
        np.sum(route.stops_duration_s)
    )
    arr = RouteArrays(
        ds_m=float(s[1] - s[0]),
        length_m=float(route.length_m),
        curvature_1pm=np.ascontiguousarray(prof["curvature_1pm"]),
        grade=np.ascontiguousarray(prof["grade"]),
        speed_ref_mps=np.ascontiguousarray(v_ref),
        speed_limit_mps=np.ascontiguousarray(prof["speed_limit_mps"]),
        stops_s_m=np.ascontiguousarray(route.stops_s_m, dtype=np.float64),
        stops_duration_s=np.ascontiguousarray(route.stops_duration_s, dtype=np.float64),
        mu=np.zeros(0)
        if route.mu is None or mu_default is None
        else np.ascontiguousarray(np.where(np.isnan(m := route.mu_at(s)), mu_default, m)),
    )
    return arr, t_plan


def build_control_params(
    vehicle: VehicleSpec,
    driver: DriverSpec,
    sim: SimSpec,
    time_max_s: float,
    plant,
    *,
    limiter_study_form: bool = False,
) -> ControlParams:
    """Flatten the driver, actuator and stop-condition settings.

    ``plant`` is the run's :class:`~axlewise.vehicle.params.PlantParams`: the slip targets use
    its tyre coefficients (the very arrays the plant evaluates).
    """
    from ..vehicle.reference import bicycle_steady_state

    sc = vehicle.chassis_control
    every = max(1, int(round(1.0 / (sim.controller_rate_hz * sim.plant_dt_s))))
    bic = bicycle_steady_state(vehicle, 20.0, sim)
    loads = np.array([a.static_load_kg for a in vehicle.axles])
    crr = float(
        np.sum(loads * np.array([a.tyre.rolling_resistance_coefficient for a in vehicle.axles]))
        / loads.sum()
    )
    return ControlParams(
        dt_s=float(sim.plant_dt_s),
        dt_ctrl_s=float(every * sim.plant_dt_s),
        controller_every=every,
        mu=float(sim.mu),
        kp=float(driver.speed_kp_n_per_mps),
        ki=float(driver.speed_ki_n_per_m),
        speed_preview_s=float(driver.speed_preview_s),
        preview_speed_min_mps=float(driver.preview_speed_min_mps),
        rolling_resistance_coefficient=crr,
        lateral_preview_s=float(driver.lateral_preview_s),
        wheelbase_m=float(bic["equivalent_wheelbase_m"]),
        understeer_gradient=float(bic["understeer_gradient_rad_per_mps2"]),
        deviation_gain_1pm=float(driver.lateral_deviation_gain_1pm),
        heading_gain=float(driver.heading_error_gain),
        steer_max_rad=float(vehicle.steer_angle_max_rad),
        steer_rate_max_radps=float(driver.steer_rate_max_radps),
        steering_ratio=float(vehicle.steering_ratio),
        limiter_study_form=bool(limiter_study_form),
        driven_f=np.array([1.0 if a.driven else 0.0 for a in vehicle.axles]),
        brake_force_max_n=np.array([a.brake.force_max_n for a in vehicle.axles]),
        brake_time_constant_s=np.array([a.brake.time_constant_s for a in vehicle.axles]),
        brake_loss_a_w_per_n2=np.full(vehicle.n_axles, BRAKE_LOSS_A_W_PER_N2),
        hold_force_n=float(driver.hold_force_g * vehicle.mass_kg * sim.gravity_mps2),
        stop_window_m=float(driver.stop_window_m),
        stop_speed_mps=float(driver.stop_speed_mps),
        rollover_angle_rad=float(sim.rollover_angle_rad),
        stall_speed_mps=float(sim.stall_speed_mps),
        stall_time_s=float(sim.stall_time_s),
        launch_time_max_s=float(sim.launch_time_max_s),
        rollback_speed_mps=float(sim.rollback_speed_mps),
        lane_half_width_m=float(sim.lane_half_width_m),
        spin_course_error_rad=float(sim.spin_course_error_rad),
        soc_min=float(vehicle.battery.soc_min),
        time_max_s=float(time_max_s),
        record_dt_s=1.0 / float(sim.record_rate_hz),
        record_ds_m=float(sim.record_every_m),
        mass_kg=float(vehicle.mass_kg),
        gravity_mps2=float(sim.gravity_mps2),
        air_density_kgpm3=float(sim.air_density_kgpm3),
        drag_area_m2=float(vehicle.drag_coefficient * vehicle.frontal_area_m2),
        rolling_radius_m=np.array([a.tyre.rolling_radius_m for a in vehicle.axles]),
        grip_wheel=sim.allocation_friction == "wheel",
        creep_aware=bool(sim.allocation_creep),
        margin_per_wheel=bool(sim.margin_per_wheel and sim.allocation_friction == "wheel"),
        abs_on=bool(sc.abs_enabled),
        tcs_on=bool(sc.tcs_enabled),
        slip_target_fixed=float(sc.slip_target or 0.0),
        slip_target_factor=float(sc.slip_target_factor),
        slip_speed_min_mps=float(sc.abs_speed_min_mps),
        slip_release_rate_1ps=float(sc.release_rate_1ps),
        slip_apply_rate_1ps=float(sc.apply_rate_1ps),
        abs_release_gain=float(sc.abs_release_gain),
        abs_reapply_fraction=float(sc.abs_reapply_fraction),
        slip_report_threshold=float(sim.slip_report_threshold),
        hill_hold=bool(sc.hill_hold),
        hill_hold_speed_mps=float(sc.hill_hold_speed_mps),
        regen_fade_speed_mps=float(sc.regen_fade_speed_mps),
        stop_decel_mps2=float(driver.deceleration_max_mps2),
        mf=plant.mf,
        n_tyres=plant.n_tyres,
        mu_scale=sim.mu / plant.mu_reference,
    )


class KernelInputs(NamedTuple):
    """Everything the kernel takes, in its argument order (``head``, strategy, ``tail``)."""

    route: RouteArrays
    plant: object  # PlantParams
    tables: object  # DriveTables
    ctrl: ControlParams
    prob: object  # ProblemArrays
    aout: object  # AllocationArrays
    sparams: np.ndarray
    sstate: np.ndarray
    state: np.ndarray
    inputs: np.ndarray
    pout: np.ndarray
    loop: np.ndarray
    axle_state: np.ndarray
    rec: np.ndarray
    planned_time_s: float

    @property
    def head(self) -> tuple:
        """Arguments before the strategy."""
        return (self.route, self.plant, self.tables, self.ctrl, self.prob, self.aout)

    @property
    def tail(self) -> tuple:
        """Arguments after the strategy, before the chunk end time."""
        return (
            self.sparams,
            self.sstate,
            self.state,
            self.inputs,
            self.pout,
            self.loop,
            self.axle_state,
            self.rec,
        )


def build_kernel_inputs(
    vehicle: VehicleSpec,
    route: Route,
    sim: SimSpec,
    driver: DriverSpec,
    *,
    min_dwell_s: float = 0.0,
    loss_margin_w: float = 0.0,
    limiter_study_form: bool = False,
    recorder_rows: int = 4096,
) -> KernelInputs:
    """All kernel inputs of one run, with the initial state (the one builder).

    The time limit is ``sim.time_max_s`` when given, else ``sim.time_limit_factor`` x the
    planned trip time + 300 s (it follows the route: a 500 km trip is not cut at two hours).
    """
    from .._layout import (
        AXLE_STATE_COLS,
        L_DELTA,
        L_NEXT_REC_S,
        L_NEXT_REC_T,
        L_SOC,
        LOOP_SIZE,
        S_VX,
        S_YAW_RATE,
        X_ABS_CAP_L,
        X_ABS_CAP_R,
        X_FZ,
        X_FZ_L,
        X_FZ_R,
        X_TCS_CAP,
    )
    from ..control.allocation.build import ilplm_params
    from ..control.allocation.problem import new_output, new_problem_arrays, new_state
    from ..powertrain import build_drive_tables
    from ..vehicle.layout import input_size, output_size
    from ..vehicle.params import build_plant_params
    from ..vehicle.plant import initial_state
    from .columns import n_columns

    p = build_plant_params(vehicle, sim)
    tables = build_drive_tables(vehicle)
    rarr, t_plan = build_route_arrays(route, driver, mu_default=float(sim.mu))
    time_max = (
        sim.time_max_s if sim.time_max_s is not None else sim.time_limit_factor * t_plan + 300.0
    )
    ctrl = build_control_params(
        vehicle, driver, sim, time_max, p, limiter_study_form=limiter_study_form
    )
    n = vehicle.n_axles
    state = initial_state(p, max(driver.launch_speed_mps, route.start_speed_mps))
    loop = np.zeros(LOOP_SIZE)
    v0 = float(state[S_VX])
    if v0 > 0.0:  # start in steady cornering on the route's initial curvature
        k0 = float(rarr.curvature_1pm[0])
        state[S_YAW_RATE] = v0 * k0
        loop[L_DELTA] = (ctrl.wheelbase_m + ctrl.understeer_gradient * v0 * v0) * k0
    loop[L_SOC] = vehicle.battery.soc_initial
    loop[L_NEXT_REC_T] = 0.0
    loop[L_NEXT_REC_S] = 0.0
    axs = np.zeros((n, AXLE_STATE_COLS))
    axs[:, X_FZ] = p.fz_static_n
    axs[:, X_FZ_L] = 0.5 * p.fz_static_n
    axs[:, X_FZ_R] = 0.5 * p.fz_static_n
    axs[:, X_ABS_CAP_L] = 0.5 * ctrl.brake_force_max_n
    axs[:, X_ABS_CAP_R] = 0.5 * ctrl.brake_force_max_n
    axs[:, X_TCS_CAP] = 1e12  # clipped to the machine's peak torque at the first step
    return KernelInputs(
        route=rarr,
        plant=p,
        tables=tables,
        ctrl=ctrl,
        prob=new_problem_arrays(n),
        aout=new_output(n),
        sparams=ilplm_params(vehicle, min_dwell_s=min_dwell_s, loss_margin_w=loss_margin_w),
        sstate=new_state(),
        state=state,
        inputs=np.zeros(input_size(n)),
        pout=np.zeros(output_size(n)),
        loop=loop,
        axle_state=axs,
        # the recorder buffer holds a chunk's rows; when it fills, the kernel returns STOP_FLUSH
        # and its rows move to the result (memory follows what is recorded, whatever the route)
        rec=np.zeros((recorder_rows, n_columns(n))),
        planned_time_s=t_plan,
    )
