"""The compiled closed loop (study Fig 3.6): route lookup, driver, limiter, allocation,
actuators, plant, stop conditions and recorder, all inside one ``@njit`` function.

The loop runs in chunks of simulated time (``t_chunk_end_s``) so the Python side can show
progress and react to Ctrl-C between chunks; every quantity that must survive a chunk lives in
the flat arrays ``loop`` (``L_*``) and ``axle_state`` (``X_*`` columns, one row per axle).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core.compiler import Compiler

from .._layout import (
    L_DELTA,
    L_DWELL_LEFT,
    L_DWELLING,
    L_E_BATT,
    L_E_BATT_IN,
    L_E_BATT_OUT,
    L_E_CONV,
    L_E_DRIVE_NEG,
    L_E_DRIVE_POS,
    L_E_EM,
    L_E_TRANS,
    L_FALLOC,
    L_FREQ,
    L_FRES,
    L_FSAT,
    L_GRADE,
    L_HOLD,
    L_INTEGRAL,
    L_KAPPA,
    L_LAUNCH_TIME,
    L_LAUNCHED,
    L_MU,
    L_N_REC,
    L_NEXT_REC_S,
    L_NEXT_REC_T,
    L_P_BATT,
    L_P_CONV,
    L_P_EM,
    L_P_TRANS,
    L_SLIP_ACTIVE,
    L_SLOW_TIME,
    L_SOC,
    L_STATUS,
    L_STEP,
    L_STOP_CODE,
    L_STOP_INDEX,
    L_TIME,
    L_UNMET,
    L_VLIM,
    L_VREF,
    X_ABS_CAP_L,
    X_ABS_MEM_L,
    X_ABS_ON_L,
    X_ABS_REL_L,
    X_ABS_TIME_L,
    X_BRAKE,
    X_BRAKE_CMD,
    X_BRAKE_CMD_L,
    X_BRAKE_L,
    X_E_LOSS,
    X_FORCE,
    X_FORCE_CMD,
    X_FY,
    X_FY_L,
    X_FZ,
    X_FZ_L,
    X_HLIM,
    X_HW_L,
    X_KB_L,
    X_KT_L,
    X_LOCK_MAX_L,
    X_LOCK_RUN_L,
    X_LOSS,
    X_MODE,
    X_OVERSPEED,
    X_SLIP_MAX_L,
    X_SLIP_RUN_L,
    X_SLIP_TIME_L,
    X_SPEED,
    X_TCS_CAP,
    X_TCS_ON,
    X_TCS_TIME,
    X_TORQUE,
    X_TORQUE_CMD,
    X_TQ_SCALE,
    X_TRANS,
)
from ..control.allocation.build import (
    apply_wheel_rows,
    creep_coefficient,
    fill_problem,
    split_axle_brake,
)
from ..control.allocation.dispatch import call_strategy
from ..control.allocation.margin import COL_LEVEL, wheel_row_n
from ..control.allocation.problem import (
    SUM_DELIVERED_N,
    SUM_UNMET_N,
    WG_FY_L,
    WG_FY_R,
    WG_PEAK_L,
    WG_PEAK_R,
)
from ..control.driver import (
    interp_uniform,
    longitudinal_request_n,
    resistance_force_n,
    steering_angle_rad,
)
from ..control.limiter import limit_force_request
from ..powertrain.battery import battery_power_w, battery_step, pack_power_w
from ..powertrain.brakes import brake_force_step
from ..powertrain.envelope import P_DRAG
from ..powertrain.tables import (
    STATE_DECLUTCHED,
    STATE_OFF,
    STATE_ON,
    axle_motor_speed_radps,
    axle_motor_torque_nm,
    axle_overspeed_flag,
    machine_loss_off_w,
    machine_loss_w,
    machine_torque_limits_nm,
    machine_torque_step,
)
from ..powertrain.transmission import transmission_loss_w, wheel_force_n
from ..vehicle.layout import (
    IN_CURVATURE,
    IN_GRADE,
    IN_MU,
    IN_STEER,
    OUT_P_DRIVE,
    S_EPSI,
    S_EY,
    S_ROLL,
    S_S,
    S_VX,
    S_VY,
    S_WHEEL0,
    S_YAW_RATE,
    W_FY,
    W_FZ,
    W_KAPPA,
    in_drive,
    in_wheel_brake,
    out_wheel,
)
from ..vehicle.plant import plant_step
from ..vehicle.tyres import tyre_peak_x, tyre_peak_x_asymmetric, tyre_slip_stiffness
from ._recorder import record_row

# Called every controller step with NamedTuples of ~45 arrays: inlined copies of the same
# functions (same source, same arithmetic, bit-identical results) save the reference counting
# of every array argument at each call (issue 10).
_fill_problem = njit(inline="always")(getattr(fill_problem, "py_func", fill_problem))


class _NoAliasCompiler(Compiler):
    """numba's pipeline with its ``noalias`` flag: array arguments marked LLVM ``noalias``.

    It tells LLVM that no two arguments share memory that the call writes, so values read from
    the parameter tuples (tyre rows, tables) stay in registers across the stores into the
    state/output arrays and across libm calls, instead of being read again. That holds for
    :func:`run_loop`'s only caller, :func:`axlewise.sim.run.simulate`: every array the loop
    writes (``state``, ``inputs``, ``pout``, ``loop``, ``axle_state``, ``rec``, the problem,
    output and strategy-state arrays) is its own allocation (``sim.build``), the parameter
    arrays are only read (an array in two tuples, such as the tyre rows, is fine: read-only),
    and numba gives every array argument its own reference-count record when it unboxes it.
    A caller passing one written array twice, or a view of it, would break that promise.
    """

    def __init__(self, typingctx, targetctx, library, args, return_type, flags, locals):
        flags = flags.copy()
        flags.noalias = True
        super().__init__(typingctx, targetctx, library, args, return_type, flags, locals)


#: positions of :func:`run_loop`'s arguments that the loop writes (arrays or tuples of arrays)
WRITTEN_ARGS = (4, 5, 8, 9, 10, 11, 12, 13, 14)


def check_no_alias(*args) -> None:
    """Raise ``RuntimeError`` if :func:`run_loop`'s arguments break its ``noalias`` promise.

    ``args`` are the loop's arguments in order; an array that the loop writes (positions
    :data:`WRITTEN_ARGS`, tuples of arrays taken apart) may share memory with no other array
    argument. Costs ~0.4 ms per run (``np.may_share_memory`` over the pairs).
    """
    arrays = []
    for k, a in enumerate(args):
        for x in a if isinstance(a, tuple) else (a,):
            if isinstance(x, np.ndarray):
                arrays.append((k in WRITTEN_ARGS, k, x))
    for i, (w_i, k_i, a_i) in enumerate(arrays):
        for w_j, k_j, a_j in arrays[i + 1 :]:
            if (w_i | w_j) and np.may_share_memory(a_i, a_j):
                raise RuntimeError(
                    f"run_loop arguments {k_i} and {k_j} share memory the loop writes "
                    "(its array arguments are compiled as noalias)"
                )


# stop codes (names in sim.run.STOP_NAMES)
STOP_NONE = 0
STOP_DISTANCE = 1
STOP_ROLLOVER = 2
STOP_STALL = 3
STOP_TIME = 4
STOP_NUMERICAL = 5
STOP_ROLLBACK = 6
STOP_OFF_ROAD = 7
STOP_SPIN = 8
STOP_BATTERY_EMPTY = 9
STOP_FLUSH = -1  # not a stop: the recorder buffer is full

#: slip at or below which a wheel counts as locked (its speed under 5 % of the ground speed)
LOCK_SLIP = -0.95
#: below this speed [m/s] slip bookkeeping pauses (the regularised slip means little there)
SLIP_BOOK_SPEED_MPS = 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _spin_possible(epsi_rad, vy_mps, vx_mps, limit_rad):
    """False when the course error certainly stays within ``limit_rad`` (skips an atan2).

    ``|atan2(vy, x)| <= |vy| / x`` for ``x = max(|vx|, 1) > 0``; the 1e-6 margin covers the
    rounding of both sides, so the spin check gives the same answer as without this test.
    """
    return abs(epsi_rad) + abs(vy_mps) / max(abs(vx_mps), 1.0) >= limit_rad * (1.0 - 1e-6)


@njit(cache=True, error_model="numpy", inline="always")
def _controller_request(route, tables, ctrl, prob, state, loop, axle_state, fz, fy, speeds):
    """First half of a controller update: driver, allocation problem, limiter.

    Returns the limited force request [N] for the allocation. Takes no PlantParams (the few
    plant numbers it needs are in ``ctrl``): every NamedTuple of arrays passed to a compiled
    call costs reference counting per array.
    """
    n = axle_state.shape[0]
    s = state[S_S]
    v = state[S_VX]
    kappa = interp_uniform(0.0, route.ds_m, route.curvature_1pm, s)
    grade = interp_uniform(0.0, route.ds_m, route.grade, s)
    v_ref = interp_uniform(0.0, route.ds_m, route.speed_ref_mps, s)
    d_prev = max(v, ctrl.preview_speed_min_mps) * ctrl.speed_preview_s
    v_ahead = interp_uniform(0.0, route.ds_m, route.speed_ref_mps, s + d_prev)
    # a stop on the route: brake to it, stand still for its duration, then go on
    # (bitwise '&'/'|' on bools throughout: numba's short-circuit 'and'/'or' in functions that
    # take NamedTuples of arrays cost ~0.3 us each, reference counting on the extra branches)
    k = int(loop[L_STOP_INDEX])
    at_stop = False
    if (k < route.stops_s_m.size) & (loop[L_DWELLING] == 0.0):
        s_stop = route.stops_s_m[k]
        if s >= s_stop - ctrl.stop_window_m:
            # at (or past) the stop: the target is standstill until the stop is served
            at_stop = True
            v_ref = 0.0
            v_ahead = 0.0
            if abs(v) < ctrl.stop_speed_mps:
                loop[L_DWELLING] = 1.0
                loop[L_DWELL_LEFT] = route.stops_duration_s[k]
        elif s + d_prev > s_stop:
            # the preview must not look past a stop that is still to be served
            v_ahead = interp_uniform(0.0, route.ds_m, route.speed_ref_mps, s_stop)
            d_prev = s_stop - s
    dwelling = loop[L_DWELLING] > 0.0
    if dwelling:
        v_ref = 0.0
        v_ahead = 0.0
    loop[L_VREF] = v_ref
    loop[L_VLIM] = interp_uniform(0.0, route.ds_m, route.speed_limit_mps, s)
    loop[L_KAPPA] = kappa
    loop[L_GRADE] = grade
    f_res = resistance_force_n(
        v,
        grade,
        ctrl.mass_kg,
        ctrl.gravity_mps2,
        ctrl.air_density_kgpm3,
        ctrl.drag_area_m2,
        ctrl.rolling_resistance_coefficient,
    )
    f_req, err = longitudinal_request_n(
        v, v_ref, v_ahead, d_prev, f_res, ctrl.mass_kg, ctrl.kp, ctrl.ki, loop[L_INTEGRAL]
    )
    if dwelling:
        f_req = -ctrl.hold_force_n
    elif at_stop & (v > ctrl.stop_speed_mps):
        # at (or past) a stop and still moving: brake at least at the planning deceleration
        f_req = min(f_req, f_res - ctrl.mass_kg * ctrl.stop_decel_mps2)
    for i in range(n):
        fz[i] = axle_state[i, X_FZ]
        fy[i] = axle_state[i, X_FY]
        speeds[i] = (
            0.5 * (state[S_WHEEL0 + 2 * i] + state[S_WHEEL0 + 2 * i + 1]) * ctrl.rolling_radius_m[i]
        )
    # road friction here (a perfect estimator): the route's segments, else the run's mu
    mu = ctrl.mu
    mu_ratio = 1.0
    if route.mu.size > 0:
        mu = interp_uniform(0.0, route.ds_m, route.mu, s)
        mu_ratio = mu / ctrl.mu
    loop[L_MU] = mu
    _fill_problem(
        prob,
        tables,
        tables.driven,
        ctrl.brake_force_max_n,
        ctrl.brake_loss_a_w_per_n2,
        speeds,
        fz,
        fy,
        mu,
    )
    # the tuple's arrays bound once: each attribute access of an array costs its reference counts
    mf = ctrl.mf
    n_tyres = ctrl.n_tyres
    mu_scale = ctrl.mu_scale
    # per wheel end: the tyre's peak force at its load (a perfect friction estimator), the
    # longitudinal force left beside its lateral force, and the slip targets of the slip control
    for i in range(n):
        if (ctrl.regen_fade_speed_mps > 0.0) & (speeds[i] < ctrl.regen_fade_speed_mps):
            # brake blending: regeneration fades out towards standstill, the brakes take over
            prob.em_force_min_n[i] *= max(speeds[i], 0.0) / ctrl.regen_fade_speed_mps
        nt = n_tyres[i]
        mus = mu_scale[i] * mu_ratio  # x 1.0 exactly without friction segments
        for side in range(2):
            fzw = axle_state[i, X_FZ_L + side]
            fyw = axle_state[i, X_FY_L + side]
            d_t, k_t = tyre_peak_x(mf, i, fzw / nt, mus, 1.0)
            k_b = k_t
            if tyre_peak_x_asymmetric(mf, i):  # braking peak of its own (PAC2002: PEX4)
                d_b, k_b = tyre_peak_x(mf, i, fzw / nt, mus, -1.0)
            dpk = nt * d_t
            axle_state[i, X_HW_L + side] = math.sqrt(max(dpk * dpk - fyw * fyw, 0.0))
            if ctrl.margin_per_wheel:
                # per-wheel grip data for the margin strategies (their wheel rows h_w(u))
                if side == 0:
                    prob.wheel_grip_n[WG_PEAK_L, i] = dpk
                    prob.wheel_grip_n[WG_FY_L, i] = abs(fyw)
                else:
                    prob.wheel_grip_n[WG_PEAK_R, i] = dpk
                    prob.wheel_grip_n[WG_FY_R, i] = abs(fyw)
            if ctrl.slip_target_fixed > 0.0:
                k_t = ctrl.slip_target_fixed
                k_b = ctrl.slip_target_fixed
            else:
                k_t *= ctrl.slip_target_factor
                k_b *= ctrl.slip_target_factor
            axle_state[i, X_KT_L + side] = k_t
            axle_state[i, X_KB_L + side] = k_b
        if ctrl.creep_aware:
            # the tyres' creep loss k (x + y)^2 in the allocation's objective (creep.py, C1)
            k_l = nt * tyre_slip_stiffness(mf, i, axle_state[i, X_FZ_L] / nt)
            k_r = nt * tyre_slip_stiffness(mf, i, axle_state[i, X_FZ_L + 1] / nt)
            prob.creep_w_per_n2[i] = creep_coefficient(prob.axle_speed_mps[i], k_l, k_r)
        if ctrl.grip_wheel:
            # friction rows per wheel: the axle's total within the sum of its wheels' circles, and
            # the machine's share (split equally by the open differential) within twice the
            # weaker wheel's; brakes act per wheel (split in _controller_commands)
            apply_wheel_rows(prob, i, axle_state[i, X_HW_L], axle_state[i, X_HW_L + 1])
    if ctrl.grip_wheel:
        # eq 3.1/3.2 with the wheels' friction in place of mu * sum(Fz)
        f_sat = limit_force_request(
            f_req,
            prob.em_force_min_n,
            prob.em_force_max_n,
            prob.brake_force_min_n,
            prob.friction_limit_n,
            ctrl.driven_f,
            1.0,
            ctrl.limiter_study_form,
        )
    else:
        f_sat = limit_force_request(
            f_req,
            prob.em_force_min_n,
            prob.em_force_max_n,
            prob.brake_force_min_n,
            fz,
            ctrl.driven_f,
            mu,
            ctrl.limiter_study_form,
        )
    # hill hold: standing (or rolling back) on an upgrade the deliverable force cannot climb
    hold = False
    if ctrl.hill_hold & (not dwelling) & (v < ctrl.hill_hold_speed_mps) & (grade > 0.0):
        th = math.atan(grade)
        f_static = (
            ctrl.mass_kg
            * ctrl.gravity_mps2
            * (math.sin(th) + ctrl.rolling_resistance_coefficient * math.cos(th))
        )
        hold = f_sat < f_static
    loop[L_HOLD] = 1.0 if hold else 0.0
    # conditional integration: the integrator only runs while the request is deliverable and
    # no slip controller is cutting it
    if (
        (not dwelling)
        & (loop[L_SLIP_ACTIVE] == 0.0)
        & ((abs(f_sat - f_req) < 1e-6 * max(abs(f_req), 1.0)) | (err * f_req < 0.0))
    ):
        loop[L_INTEGRAL] += err * ctrl.dt_ctrl_s
    loop[L_FREQ] = f_req
    loop[L_FSAT] = f_sat
    loop[L_FRES] = f_res
    return f_sat


@njit(cache=True, error_model="numpy", inline="always")
def _controller_commands(status, route, tables, ctrl, prob, aout, state, loop, axle_state, speeds):
    """Second half of a controller update: actuator commands from the allocation, steering."""
    n = axle_state.shape[0]
    s = state[S_S]
    v = state[S_VX]
    dwelling = loop[L_DWELLING] > 0.0
    loop[L_STATUS] = status
    loop[L_UNMET] = aout.summary[SUM_UNMET_N]
    loop[L_FALLOC] = aout.summary[SUM_DELIVERED_N]
    hold = loop[L_HOLD] > 0.0
    hold_total = 0.0
    fz_total = 0.0
    if hold:
        hold_total = max(
            ctrl.hold_force_n,
            1.2 * ctrl.mass_kg * ctrl.gravity_mps2 * math.sin(math.atan(loop[L_GRADE])),
        )
        for i in range(n):
            fz_total += axle_state[i, X_FZ]
    for i in range(n):
        axle_state[i, X_HLIM] = prob.friction_limit_n[i]
        axle_state[i, X_FORCE_CMD] = aout.em_force_n[i]
        y = min(aout.brake_force_n[i], 0.0)
        axle_state[i, X_BRAKE_CMD] = y
        # the axle's brake force over its wheel ends: in proportion to what each wheel has left
        # beside its half of the machine force (so neither leaves its friction circle), or
        # equally with the study's per-axle rows
        if ctrl.grip_wheel:
            h_l = axle_state[i, X_HW_L]
            h_r = axle_state[i, X_HW_L + 1]
            level = aout.work[i, COL_LEVEL]  # set only by the margin strategies (0: u = 1)
            if ctrl.margin_per_wheel & (level > 0.0) & (level < 1.0):
                # at the wheel rows of the margin's level: every wheel stays at u_w <= level
                h_l = wheel_row_n(
                    prob.wheel_grip_n[WG_PEAK_L, i], prob.wheel_grip_n[WG_FY_L, i], level
                )
                h_r = wheel_row_n(
                    prob.wheel_grip_n[WG_PEAK_R, i], prob.wheel_grip_n[WG_FY_R, i], level
                )
            y_l, y_r = split_axle_brake(aout.em_force_n[i], y, h_l, h_r)
        else:
            y_l = 0.5 * y
            y_r = y - y_l
        if hold & (fz_total > 0.0):
            hw = min(
                0.5 * hold_total * axle_state[i, X_FZ] / fz_total, 0.5 * ctrl.brake_force_max_n[i]
            )
            y_l = min(y_l, -hw)
            y_r = min(y_r, -hw)
        axle_state[i, X_BRAKE_CMD_L] = y_l
        axle_state[i, X_BRAKE_CMD_L + 1] = y_r
        if tables.driven[i] == 0:
            axle_state[i, X_MODE] = STATE_OFF
            continue
        if aout.em_on[i] != 0:
            w = axle_motor_speed_radps(tables, i, speeds[i])
            tq = axle_motor_torque_nm(tables, i, aout.em_force_n[i], speeds[i])
            tmin, tmax = machine_torque_limits_nm(tables, i, w)
            axle_state[i, X_TORQUE_CMD] = min(max(tq, tmin), tmax)
            axle_state[i, X_TQ_SCALE] = max(tmax, -tmin, 1.0)
            axle_state[i, X_MODE] = STATE_ON
        else:
            axle_state[i, X_TORQUE_CMD] = 0.0
            axle_state[i, X_MODE] = STATE_DECLUTCHED if tables.clutch[i] == 1 else STATE_OFF
    # steering: preview path follower on curvature ahead, deviation and heading error
    kappa_ahead = interp_uniform(
        0.0, route.ds_m, route.curvature_1pm, s + 0.5 * max(v, 1.0) * ctrl.lateral_preview_s
    )
    course = state[S_EPSI] + math.atan2(state[S_VY], max(abs(v), 1.0))
    delta = steering_angle_rad(
        v,
        state[S_YAW_RATE],
        state[S_EY],
        course,
        kappa_ahead,
        ctrl.lateral_preview_s,
        ctrl.wheelbase_m,
        ctrl.understeer_gradient,
        ctrl.deviation_gain_1pm,
        ctrl.heading_gain,
        ctrl.steer_max_rad,
    )
    # the driver's hands: the steering angle cannot jump
    dmax = ctrl.steer_rate_max_radps * ctrl.dt_ctrl_s
    loop[L_DELTA] = min(max(delta, loop[L_DELTA] - dmax), loop[L_DELTA] + dmax)
    if dwelling:
        loop[L_DWELL_LEFT] -= ctrl.dt_ctrl_s
        if loop[L_DWELL_LEFT] <= 0.0:
            loop[L_DWELLING] = 0.0
            loop[L_STOP_INDEX] += 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _step(route, p, tables, ctrl, state, inputs, pout, loop, axle_state, rec):
    """One plant step: actuators, power flow, battery, plant, stop conditions, recorder.

    Returns a stop code, ``STOP_FLUSH`` when the recorder buffer is full (not a stop: the caller
    empties it and goes on) or ``STOP_NONE``.
    """
    n = p.n_axles
    dt = ctrl.dt_s
    step = int(loop[L_STEP])
    # actuators and the powertrain's power flow at the current wheel speeds
    p_em = 0.0
    p_tr = 0.0
    p_conv = 0.0
    p_batt = 0.0
    nw = 2 * n
    abs_ready = ctrl.abs_on & (abs(state[S_VX]) > ctrl.slip_speed_min_mps)
    rel = ctrl.slip_release_rate_1ps * dt
    app = ctrl.slip_apply_rate_1ps * dt
    slip_active = False
    radius = ctrl.rolling_radius_m
    brake_max = ctrl.brake_force_max_n
    brake_tau = ctrl.brake_time_constant_s
    for i in range(n):
        # written out, not a call: a call taking the PlantParams tuple costs its refcounts
        v_ax = 0.5 * (state[S_WHEEL0 + 2 * i] + state[S_WHEEL0 + 2 * i + 1]) * radius[i]
        axle_state[i, X_SPEED] = v_ax
        mode = int(axle_state[i, X_MODE])
        if mode == STATE_ON:
            tq_cmd = axle_state[i, X_TORQUE_CMD]
            axle_state[i, X_TCS_ON] = 0.0
            if ctrl.tcs_on:
                # traction / drag-torque control: a cap on the torque magnitude, cut in
                # proportion to the worse wheel's relative slip excess in the torque's direction
                # (both ends get the same torque through the open differential) and restored
                # while the slip stays below target
                sgn = 1.0 if tq_cmd >= 0.0 else -1.0
                scale = axle_state[i, X_TQ_SCALE]
                e = -1.0
                for side in range(2):
                    kap = pout[out_wheel(W_KAPPA, 2 * i + side, nw)]
                    kt = axle_state[i, X_KT_L + side] if sgn > 0.0 else axle_state[i, X_KB_L + side]
                    es = (sgn * kap - kt) / kt
                    if es > e:
                        e = es
                cap = axle_state[i, X_TCS_CAP]
                if e > 0.0:
                    ta = abs(axle_state[i, X_TORQUE])
                    if ta < cap:
                        cap = ta
                    cap = max(cap - rel * e * scale, 0.0)
                else:
                    cap -= app * e * scale
                if cap > scale:
                    cap = scale
                axle_state[i, X_TCS_CAP] = cap
                if abs(tq_cmd) > cap:
                    tq_cmd = sgn * cap
                    axle_state[i, X_TCS_ON] = 1.0
                    slip_active = True
            axle_state[i, X_TORQUE] = machine_torque_step(
                tables, i, axle_state[i, X_TORQUE], tq_cmd, dt
            )
        else:
            axle_state[i, X_TORQUE] = 0.0
            axle_state[i, X_TCS_ON] = 0.0
        # friction brakes per wheel end, each with ABS: a cap on the brake force, dropped to the
        # force acting when the wheel slips past its target and cut in proportion to the relative
        # slip excess, raised again while the slip stays below target; the pneumatic lag acts on
        # whatever ABS lets through
        bmax = 0.5 * brake_max[i]
        fb_axle = 0.0
        for side in range(2):
            cmd = axle_state[i, X_BRAKE_CMD_L + side]
            fb = axle_state[i, X_BRAKE_L + side]
            on = 0.0
            if ctrl.abs_on:
                cap = axle_state[i, X_ABS_CAP_L + side]
                if abs_ready:
                    hw = max(axle_state[i, X_HW_L + side], 1.0)
                    kb = axle_state[i, X_KB_L + side]
                    e = (-pout[out_wheel(W_KAPPA, 2 * i + side, nw)] - kb) / kb
                    if e > 0.0:
                        # release: below the force acting, the more the deeper the slip (a
                        # locked wheel dumps at once); remember the force where it began
                        if axle_state[i, X_ABS_REL_L + side] == 0.0:
                            axle_state[i, X_ABS_REL_L + side] = 1.0
                            axle_state[i, X_ABS_MEM_L + side] = -fb
                        cap = min(cap, max(-fb * (1.0 - ctrl.abs_release_gain * e), 0.0))
                    else:
                        if axle_state[i, X_ABS_REL_L + side] > 0.0:
                            # back within target: re-apply at once to just below that force
                            axle_state[i, X_ABS_REL_L + side] = 0.0
                            cap = max(
                                cap, ctrl.abs_reapply_fraction * axle_state[i, X_ABS_MEM_L + side]
                            )
                        cap -= app * e * hw  # then probe upwards, slower near the target
                else:
                    cap = bmax
                if cap > bmax:
                    cap = bmax
                axle_state[i, X_ABS_CAP_L + side] = cap
                if -cmd > cap:
                    cmd = -cap
                    on = 1.0
                    slip_active = True
            axle_state[i, X_ABS_ON_L + side] = on
            fb = brake_force_step(fb, cmd, dt, brake_tau[i])
            axle_state[i, X_BRAKE_L + side] = fb
            inputs[in_wheel_brake(2 * i + side, n)] = fb
            fb_axle += fb
        axle_state[i, X_BRAKE] = fb_axle
        # the e-axle's power flow: powertrain.axle_power_flow written out in place, because
        # binding the DriveTables NamedTuple in a call costs ~0.25 us (reference counting of
        # its ~30 arrays); tests/unit/sim check that both give the same numbers
        force = 0.0
        loss = 0.0
        trans = 0.0
        p_term = 0.0
        pb = 0.0
        if (tables.driven[i] == 1) & ((mode != STATE_DECLUTCHED) | (tables.clutch[i] == 0)):
            w_m = v_ax * tables.gear_ratio[i] / tables.wheel_radius_m[i]
            if mode == STATE_ON:
                torque = axle_state[i, X_TORQUE]
                loss = machine_loss_w(tables, i, w_m, torque)
            else:
                drag = tables.machine_params[i, P_DRAG]
                torque = -drag if w_m > 0.0 else (drag if w_m < 0.0 else 0.0)
                loss = machine_loss_off_w(tables, i, w_m)
            p_term = torque * w_m + loss
            force = wheel_force_n(
                torque, v_ax, tables.gear_ratio[i], tables.wheel_radius_m[i], tables.efficiency[i]
            )
            trans = transmission_loss_w(force, v_ax, tables.efficiency[i])
            pb = battery_power_w(
                p_term, tables.battery_efficiency_motoring, tables.battery_efficiency_generating
            )
        if tables.driven[i] == 1:
            axle_state[i, X_OVERSPEED] = (
                1.0
                if axle_overspeed_flag(tables, i, axle_motor_speed_radps(tables, i, v_ax))
                else 0.0
            )
        if not math.isfinite(loss):
            # over max speed the machine has no torque capability and no defined loss
            force, loss, trans, p_term, pb = 0.0, 0.0, 0.0, 0.0, 0.0
        axle_state[i, X_FORCE] = force
        axle_state[i, X_LOSS] = loss
        axle_state[i, X_TRANS] = trans
        axle_state[i, X_E_LOSS] += loss * dt
        inputs[in_drive(i)] = force * p.rolling_radius_m[i]
        p_em += loss
        p_tr += trans
        p_conv += pb - p_term
        p_batt += pb
    if tables.battery_resistance_ohm > 0.0:
        # the pack's I^2 R acts on its total current: once, on the sum of the axles' DC power
        p_pack = pack_power_w(p_batt, tables.battery_voltage_v, tables.battery_resistance_ohm)
        p_conv += p_pack - p_batt
        p_batt = p_pack
    loop[L_P_EM] = p_em
    loop[L_P_TRANS] = p_tr
    loop[L_P_CONV] = p_conv
    loop[L_P_BATT] = p_batt
    loop[L_E_EM] += p_em * dt
    loop[L_E_TRANS] += p_tr * dt
    loop[L_E_CONV] += p_conv * dt
    loop[L_E_BATT] += p_batt * dt
    soc, e_out, e_in = battery_step(
        loop[L_SOC], loop[L_E_BATT_OUT], loop[L_E_BATT_IN], p_batt, dt, tables.battery_capacity_j
    )
    loop[L_SOC] = soc
    loop[L_E_BATT_OUT] = e_out
    loop[L_E_BATT_IN] = e_in
    inputs[IN_STEER] = loop[L_DELTA]
    inputs[IN_CURVATURE] = interp_uniform(0.0, route.ds_m, route.curvature_1pm, state[S_S])
    inputs[IN_GRADE] = math.atan(interp_uniform(0.0, route.ds_m, route.grade, state[S_S]))
    inputs[IN_MU] = (
        ctrl.mu if route.mu.size == 0 else interp_uniform(0.0, route.ds_m, route.mu, state[S_S])
    )
    plant_step(state, inputs, p, dt, pout)
    loop[L_SLIP_ACTIVE] = 1.0 if slip_active else 0.0
    p_drive = pout[OUT_P_DRIVE]
    if p_drive > 0.0:
        loop[L_E_DRIVE_POS] += p_drive * dt
    else:
        loop[L_E_DRIVE_NEG] -= p_drive * dt
    moving = abs(state[S_VX]) > SLIP_BOOK_SPEED_MPS
    thr = ctrl.slip_report_threshold
    for i in range(n):
        fz_sum = 0.0
        fy_sum = 0.0
        for side in range(2):
            w = 2 * i + side
            fzw = pout[out_wheel(W_FZ, w, nw)]
            fyw = pout[out_wheel(W_FY, w, nw)]
            axle_state[i, X_FZ_L + side] = fzw
            axle_state[i, X_FY_L + side] = fyw
            fz_sum += fzw
            fy_sum += fyw
            # slip bookkeeping: spells of excessive slip and of locking, while moving
            kap = pout[out_wheel(W_KAPPA, w, nw)]
            if moving & (abs(kap) > thr):
                run = axle_state[i, X_SLIP_RUN_L + side] + dt
                axle_state[i, X_SLIP_TIME_L + side] += dt
                if run > axle_state[i, X_SLIP_MAX_L + side]:
                    axle_state[i, X_SLIP_MAX_L + side] = run
            else:
                run = 0.0
            axle_state[i, X_SLIP_RUN_L + side] = run
            if moving & (kap <= LOCK_SLIP):
                run = axle_state[i, X_LOCK_RUN_L + side] + dt
                if run > axle_state[i, X_LOCK_MAX_L + side]:
                    axle_state[i, X_LOCK_MAX_L + side] = run
            else:
                run = 0.0
            axle_state[i, X_LOCK_RUN_L + side] = run
            if axle_state[i, X_ABS_ON_L + side] > 0.0:
                axle_state[i, X_ABS_TIME_L + side] += dt
        if axle_state[i, X_TCS_ON] > 0.0:
            axle_state[i, X_TCS_TIME] += dt
        axle_state[i, X_FZ] = fz_sum
        axle_state[i, X_FY] = fy_sum
    loop[L_TIME] += dt
    loop[L_STEP] = step + 1
    # ---- stop conditions (study §3.3.6)
    code = STOP_NONE
    v = state[S_VX]
    spin = False
    if _spin_possible(state[S_EPSI], state[S_VY], v, ctrl.spin_course_error_rad):
        spin = (
            abs(state[S_EPSI] + math.atan2(state[S_VY], max(abs(v), 1.0)))
            > ctrl.spin_course_error_rad
        )
    if not (math.isfinite(v) & math.isfinite(state[S_ROLL]) & math.isfinite(state[S_S])):
        code = STOP_NUMERICAL
    elif state[S_S] >= route.length_m:
        code = STOP_DISTANCE
    elif abs(state[S_ROLL]) > ctrl.rollover_angle_rad:
        code = STOP_ROLLOVER
    elif v < -ctrl.rollback_speed_mps:
        code = STOP_ROLLBACK
    elif abs(state[S_EY]) > ctrl.lane_half_width_m:
        code = STOP_OFF_ROAD
    elif spin:
        code = STOP_SPIN
    elif loop[L_SOC] <= ctrl.soc_min:
        code = STOP_BATTERY_EMPTY
    else:
        if v > ctrl.stall_speed_mps:
            loop[L_LAUNCHED] = 1.0
        # a planned standstill is not a stall: count only while the plan wants motion
        wants_motion = (loop[L_DWELLING] == 0.0) & (loop[L_VREF] > ctrl.stall_speed_mps)
        if (loop[L_LAUNCHED] > 0.0) & (v < ctrl.stall_speed_mps) & wants_motion:
            loop[L_SLOW_TIME] += dt
        elif (loop[L_LAUNCHED] == 0.0) & (loop[L_DWELLING] == 0.0):
            # not yet moving: from standstill the plan's speed at s stays near 0 until the truck
            # moves, so the wait counts whenever it is not a planned standstill at a stop
            loop[L_LAUNCH_TIME] += dt
            loop[L_SLOW_TIME] = 0.0
        else:
            loop[L_SLOW_TIME] = 0.0
        if (loop[L_SLOW_TIME] >= ctrl.stall_time_s) | (
            loop[L_LAUNCH_TIME] >= ctrl.launch_time_max_s
        ):
            code = STOP_STALL
        elif loop[L_TIME] >= ctrl.time_max_s:
            code = STOP_TIME
    # ---- recorder (time and distance triggers, and the last state)
    row = int(loop[L_N_REC])
    if (
        (code != STOP_NONE)
        | (loop[L_TIME] >= loop[L_NEXT_REC_T] - 1e-9)
        | (state[S_S] >= loop[L_NEXT_REC_S])
    ):
        record_row(rec, row, p, tables, ctrl, state, pout, loop, axle_state)
        loop[L_N_REC] = row + 1
        while loop[L_NEXT_REC_T] <= loop[L_TIME] + 1e-9:
            loop[L_NEXT_REC_T] += ctrl.record_dt_s
        while loop[L_NEXT_REC_S] <= state[S_S]:
            loop[L_NEXT_REC_S] += ctrl.record_ds_m
    if code != STOP_NONE:
        loop[L_STOP_CODE] = code
        return code
    if loop[L_N_REC] >= rec.shape[0]:
        return STOP_FLUSH
    return STOP_NONE


@njit(cache=True, error_model="numpy", pipeline_class=_NoAliasCompiler)
def run_loop(
    route,
    p,
    tables,
    ctrl,
    prob,
    aout,
    strategy_address,
    sparams,
    sstate,
    state,
    inputs,
    pout,
    loop,
    axle_state,
    rec,
    t_chunk_end_s,
):
    """Advance the closed loop with the strategy at ``strategy_address`` until ``t_chunk_end_s``.

    Cached to disk once for every strategy: the strategy is called through the address of its
    own compiled code (:mod:`~axlewise.control.allocation.dispatch`).
    Returns a stop code, ``STOP_FLUSH`` (recorder full: empty it and call again) or ``STOP_NONE``
    (the chunk ended without a stop).
    """
    n = p.n_axles
    dt = ctrl.dt_s
    fz = np.zeros(n)
    fy = np.zeros(n)
    speeds = np.zeros(n)
    every = ctrl.controller_every
    while loop[L_TIME] < t_chunk_end_s - 0.5 * dt:
        if int(loop[L_STEP]) % every == 0:
            f_sat = _controller_request(
                route, tables, ctrl, prob, state, loop, axle_state, fz, fy, speeds
            )
            status = call_strategy(
                strategy_address, prob, f_sat, loop[L_TIME], sparams, sstate, aout
            )
            _controller_commands(
                status, route, tables, ctrl, prob, aout, state, loop, axle_state, speeds
            )
        code = _step(route, p, tables, ctrl, state, inputs, pout, loop, axle_state, rec)
        if code != STOP_NONE:
            return code
    return STOP_NONE
