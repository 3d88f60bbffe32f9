"""Multi-axle yaw-roll truck plant with wheel spin, one fixed step in compiled code.

Model (docs/model.md §4 has every equation with its source):

* planar rigid body (vx, vy, yaw rate) in the non-rolling vehicle frame, Frenet position
  (s, e_y, e_psi) against the route's reference line;
* sprung-mass roll about a roll axis (linear yaw-roll model, Jacobson compendium / Segel),
  coupled to the lateral motion;
* quasi-static load transfer: longitudinal from the pitch moment, lateral per axle from the
  suspension roll moment, the roll-centre (geometric) and unsprung parts; a wheel cannot pull
  (its load is clipped at zero, the axle's suspension moment saturates: roll-over);
* one spin degree of freedom per wheel end with a linearly implicit (semi-implicit) update of
  the tyre force and a friction brake that can stop but never reverse the wheel;
* Magic Formula combined-slip tyres (:mod:`axlewise.vehicle.tyre`), rolling resistance
  C_rr F_z (study eq 2.2), aero drag 1/2 rho C_d A v^2, grade.

Integration: the velocity vector is rotated exactly by the yaw increment, then the applied
forces are added (explicit), positions use the step-mid velocities. All loss powers use the
step-mid velocities and spin speeds, which makes the discrete energy balance close: the change
of kinetic (incl. spin) and potential energy equals the drive work minus the integrated losses
up to the (small) roll-coupling terms.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import (
    IN_AXLE0,
    IN_CURVATURE,
    IN_GRADE,
    IN_MU,
    IN_STEER,
    OUT_AX,
    OUT_AY,
    OUT_F_AERO,
    OUT_P_AERO,
    OUT_P_BRAKE,
    OUT_P_DRIVE,
    OUT_P_GRADE,
    OUT_P_ROLL_DAMPING,
    OUT_P_ROLL_RES,
    OUT_P_SLIP_X,
    OUT_P_SLIP_Y,
    OUT_S_DOT,
    OUT_WHEEL0,
    S_AX,
    S_AY,
    S_E_AERO,
    S_E_BRAKE,
    S_E_DRIVE,
    S_E_GRADE,
    S_E_ROLL_DAMPING,
    S_E_ROLL_RES,
    S_E_SLIP_X,
    S_E_SLIP_Y,
    S_EPSI,
    S_EY,
    S_ROLL,
    S_ROLL_RATE,
    S_S,
    S_VX,
    S_VY,
    S_WHEEL0,
    S_YAW_ACC,
    S_YAW_RATE,
    S_Z,
    W_ALPHA,
    W_COS_DELTA,
    W_F_RR,
    W_FX,
    W_FY,
    W_FZ,
    W_KAPPA,
    W_OMEGA,
    W_OMEGA0,
    W_P_BRAKE,
    W_P_DRIVE,
    W_P_ROLL_RES,
    W_P_SLIP_X,
    W_P_SLIP_Y,
    W_SIN_DELTA,
    W_T_BRAKE,
    W_T_DRIVE,
    W_VX,
    state_size,
)
from .params import (
    P_COS,
    P_FZ,
    P_OMEGA,
    P_SIN,
    P_VCX,
    P_VDEN,
    PREDICTION_FADE_MPS,
    ROLLING_RESISTANCE_LOW_SPEED_MPS,
    PlantParams,
)
from .tyre import L_ALPHA, L_DFX, L_FX, L_FY, L_FZ, L_KAPPA, L_MU, LANES, mf_forces_lanes
from .tyres import tyre_forces


@njit(cache=True, error_model="numpy")
def axle_loads(p, ax_mps2, grade_rad, aero_force_n, out_fz):
    """Axle vertical loads with quasi-static longitudinal load transfer [N].

    Parameters
    ----------
    p : PlantParams
    ax_mps2 : float
        Body longitudinal acceleration (applied force / m) [m/s^2].
    grade_rad : float
        Road grade angle, uphill positive [rad].
    aero_force_n : float
        Aerodynamic drag force (positive rearward) [N].
    out_fz : ndarray
        Written: axle loads, length n_axles [N]. They sum to m g cos(grade) exactly.
    """
    g = p.gravity_mps2
    # pitch moment about the ground point under the CoG, nose up positive
    m_pitch = (
        p.cog_height_m * p.mass_kg * (ax_mps2 + g * math.sin(grade_rad))
        + p.aero_height_m * aero_force_n
    )
    cg = math.cos(grade_rad)
    for i in range(p.n_axles):
        out_fz[i] = p.fz_static_n[i] * cg + p.long_transfer_1pm[i] * m_pitch


@njit(cache=True, error_model="numpy", inline="always")
def _axle_loads_steer(p, i, cg, m_pitch, phi, phid, ay_prev, steer):
    """Axle ``i``: half its load, the lateral transfer, the road-wheel angles' cos/sin.

    Returns ``half, dfz, cd_l, sd_l, cd_r, sd_r`` and the axle's roll damping and carried
    suspension moment (summed by the caller).
    """
    # ---- loads of axle i: static share, pitch transfer, then lateral transfer
    fz_ax = p.fz_static_n[i] * cg + p.long_transfer_1pm[i] * m_pitch
    if fz_ax < 0.0:
        fz_ax = 0.0
    t = p.track_m[i]
    k_i = p.roll_stiffness_nm_per_rad[i]
    c_i = p.roll_damping_nms_per_rad[i]
    geo = p.lateral_geometric_kgm[i] * ay_prev
    dfz = (k_i * phi + c_i * phid + geo) / t  # right wheel gains in a left turn
    half = 0.5 * fz_ax
    if dfz > half:
        dfz = half
    elif dfz < -half:
        dfz = -half
    m_i = dfz * t - geo  # suspension moment actually carried (saturates at lift-off)

    # ---- steering of axle i (cos/sin of the left and right road-wheel angles)
    d_l = steer * p.steer_gain[i]
    if d_l == 0.0:
        cd_l, sd_l, cd_r, sd_r = 1.0, 0.0, 1.0, 0.0
    elif p.ackermann != 0:
        lb = p.steer_base_m[i]
        tn = math.tan(d_l)
        d_r = math.atan(lb * tn / (lb + 0.5 * t * tn))
        d_l = math.atan(lb * tn / (lb - 0.5 * t * tn))
        cd_l, sd_l, cd_r, sd_r = math.cos(d_l), math.sin(d_l), math.cos(d_r), math.sin(d_r)
    else:
        cd_l = math.cos(d_l)
        sd_l = math.sin(d_l)
        cd_r, sd_r = cd_l, sd_l
    return half, dfz, cd_l, sd_l, cd_r, sd_r, c_i, m_i


@njit(cache=True, error_model="numpy", inline="always")
def _wheel_slips(p, state, i, side, half, dfz, cd_l, sd_l, cd_r, sd_r, vx_e, vy_e, r_e):
    """Wheel end ``side`` (0 left, 1 right) of axle ``i``: lateral position, load, wheel angle,
    wheel-frame speed, its regularised denominator, spin speed and the slips (kappa, alpha)."""
    t = p.track_m[i]
    if side == 0:
        y = 0.5 * t
        fz = half - dfz
        cd, sd = cd_l, sd_l
    else:
        y = -0.5 * t
        fz = half + dfz
        cd, sd = cd_r, sd_r
    # wheel-centre velocity, body frame then wheel frame
    vwx = vx_e - r_e * y
    vwy = vy_e + r_e * p.axle_a_m[i]
    vcx = vwx * cd + vwy * sd
    vcy = -vwx * sd + vwy * cd
    om = state[S_WHEEL0 + 2 * i + side]
    vden = abs(vcx)
    vlow = p.low_speed_mps[i]
    if vden < vlow:
        vden = vlow  # regularised slips at low speed
    kappa = (p.rolling_radius_m[i] * om - vcx) / vden
    alpha = -math.atan(vcy / vden)
    return y, fz, cd, sd, vcx, vden, om, kappa, alpha


@njit(cache=True, error_model="numpy", inline="always")
def _wheel_update(
    p, state, inputs, out, dt, i, w, nw, y, fz, cd, sd, vcx, vden, om, kappa, alpha, fx, fy, dfx
):
    """Spin update and outputs of wheel end ``w`` (axle ``i``) from one tyre's forces.

    ``fx, fy, dfx`` are those of one tyre (the wheel end carries ``n_tyres`` of them).
    Returns the wheel end's force in the body frame (x, y) [N].
    """
    n = p.n_axles
    rr = p.rolling_radius_m[i]
    nt = p.n_tyres[i]
    jw = p.wheel_inertia_kgm2[i]
    crr = p.rolling_resistance_coefficient[i]
    t_drive = 0.5 * inputs[IN_AXLE0 + i]  # open differential: half the axle's torque per end
    t_brake = -inputs[IN_AXLE0 + n + w] * rr  # brakes act per wheel end
    if t_brake < 0.0:
        t_brake = 0.0
    fx *= nt
    fy *= nt
    # ---- semi-implicit spin update: J dw = dt (T - r (Fx + dFx/dw dw) - T_b)
    # Jacobian dFx/domega; past the friction peak (dFx/dkappa < 0) the secant Fx/kappa
    # is used instead, so the update stays implicit (no overshoot of a locking or
    # spinning wheel through zero slip)
    slope = dfx
    if kappa != 0.0:
        sec = fx / (nt * kappa)
        if sec > slope:
            slope = sec
    kw = slope * nt * rr / vden
    if kw < 0.0:
        kw = 0.0
    a_eff = jw + dt * rr * kw
    om_free = om + dt * (t_drive - rr * fx) / a_eff
    imp = dt * t_brake / a_eff
    if abs(om_free) <= imp:  # brake holds the wheel (static friction)
        om_new = 0.0
        tb = om_free * a_eff / dt
    elif om_free > 0.0:
        om_new = om_free - imp
        tb = t_brake
    else:
        om_new = om_free + imp
        tb = -t_brake
    fx_eff = fx + kw * (om_new - om)
    state[S_WHEEL0 + w] = om_new
    out[OUT_WHEEL0 + W_OMEGA0 * nw + w] = om
    # rolling resistance, C_rr Fz opposing the wheel's motion (eq 2.2)
    vr = vcx
    if vr > ROLLING_RESISTANCE_LOW_SPEED_MPS:
        vr = ROLLING_RESISTANCE_LOW_SPEED_MPS
    elif vr < -ROLLING_RESISTANCE_LOW_SPEED_MPS:
        vr = -ROLLING_RESISTANCE_LOW_SPEED_MPS
    f_rr = -crr * fz * vr / ROLLING_RESISTANCE_LOW_SPEED_MPS
    fxw = fx_eff + f_rr
    fbx = fxw * cd - fy * sd
    fby = fxw * sd + fy * cd
    out[OUT_WHEEL0 + W_FX * nw + w] = fx_eff
    out[OUT_WHEEL0 + W_FY * nw + w] = fy
    out[OUT_WHEEL0 + W_FZ * nw + w] = fz
    out[OUT_WHEEL0 + W_KAPPA * nw + w] = kappa
    out[OUT_WHEEL0 + W_ALPHA * nw + w] = alpha
    out[OUT_WHEEL0 + W_OMEGA * nw + w] = om_new
    # what the power terms need (they use the step-mid kinematics below)
    out[OUT_WHEEL0 + W_F_RR * nw + w] = f_rr
    out[OUT_WHEEL0 + W_T_BRAKE * nw + w] = tb
    out[OUT_WHEEL0 + W_T_DRIVE * nw + w] = t_drive
    out[OUT_WHEEL0 + W_COS_DELTA * nw + w] = cd
    out[OUT_WHEEL0 + W_SIN_DELTA * nw + w] = sd
    return fbx, fby


@njit(cache=True, error_model="numpy", inline="always")
def plant_step(state, inputs, p, dt, out):
    """Advance the plant one fixed step in place.

    Parameters
    ----------
    state : ndarray
        Plant state (layout in :mod:`axlewise.vehicle.layout`), updated in place.
    inputs : ndarray
        Per-step inputs (steer, curvature, grade, mu, per-axle drive torque and brake force).
    p : PlantParams
        From :func:`axlewise.vehicle.params.build_plant_params`.
    dt : float
        Step [s].
    out : ndarray
        Preallocated outputs, overwritten: forces, slips and powers of this step.
    """
    n = p.n_axles
    nw = p.n_wheels
    g = p.gravity_mps2
    m = p.mass_kg
    vx = state[S_VX]
    vy = state[S_VY]
    r = state[S_YAW_RATE]
    phi = state[S_ROLL]
    phid = state[S_ROLL_RATE]
    epsi = state[S_EPSI]
    ey = state[S_EY]
    steer = inputs[IN_STEER]
    curv = inputs[IN_CURVATURE]
    grade = inputs[IN_GRADE]
    mu = inputs[IN_MU]
    ay_prev = state[S_AY]
    # Tyre slips are evaluated at the body velocity predicted for the end of the step (from the
    # previous step's accelerations), consistent with the implicit end-of-step spin speed; this
    # removes the O(dt) lag of the slip behind the body. Faded out below 1..2 m/s where the
    # regularised tyre makes the body modes stiff (the prediction halves their stability limit).
    wp = abs(vx) - PREDICTION_FADE_MPS
    if wp < 0.0:
        wp = 0.0
    elif wp > PREDICTION_FADE_MPS:
        wp = 1.0
    else:
        wp /= PREDICTION_FADE_MPS
    vx_e = vx + wp * dt * (state[S_AX] + vy * r)
    vy_e = vy + wp * dt * (ay_prev - vx * r)
    r_e = r + wp * dt * state[S_YAW_ACC]

    f_aero = 0.5 * p.air_density_kgpm3 * p.drag_area_m2 * vx * abs(vx)
    sg = math.sin(grade)
    cg = math.cos(grade)
    m_pitch = p.cog_height_m * m * (state[S_AX] + g * sg) + p.aero_height_m * f_aero

    fx_b = 0.0
    fy_b = 0.0
    mz = 0.0
    m_susp = 0.0
    c_tot = 0.0
    lanes = p.tyre_lanes
    if lanes.size == 0:
        # one wheel at a time: its tyre model through the dispatch (exact PAC2002, brush, ...)
        for i in range(n):
            half, dfz, cd_l, sd_l, cd_r, sd_r, c_i, m_i = _axle_loads_steer(
                p, i, cg, m_pitch, phi, phid, ay_prev, steer
            )
            c_tot += c_i
            m_susp += m_i
            nt = p.n_tyres[i]
            mu_s = mu / p.mu_reference[i]
            for side in range(2):
                w = 2 * i + side
                y, fz, cd, sd, vcx, vden, om, kappa, alpha = _wheel_slips(
                    p, state, i, side, half, dfz, cd_l, sd_l, cd_r, sd_r, vx_e, vy_e, r_e
                )
                fx, fy, dfx = tyre_forces(p.mf, i, fz / nt, kappa, alpha, mu_s)
                fbx, fby = _wheel_update(
                    p,
                    state,
                    inputs,
                    out,
                    dt,
                    i,
                    w,
                    nw,
                    y,
                    fz,
                    cd,
                    sd,
                    vcx,
                    vden,
                    om,
                    kappa,
                    alpha,
                    fx,
                    fy,
                    dfx,
                )
                fx_b += fbx
                fy_b += fby
                mz += p.axle_a_m[i] * fby - y * fbx
    else:
        # fast Magic Formula on every wheel at once (sim.tyre_mf = "fast"): slips of all wheels
        # first, then one vectorised evaluation (tyre.mf_forces_lanes), then the wheel updates
        for i in range(n):
            half, dfz, cd_l, sd_l, cd_r, sd_r, c_i, m_i = _axle_loads_steer(
                p, i, cg, m_pitch, phi, phid, ay_prev, steer
            )
            c_tot += c_i
            m_susp += m_i
            nt = p.n_tyres[i]
            mu_s = mu / p.mu_reference[i]
            for side in range(2):
                w = 2 * i + side
                y, fz, cd, sd, vcx, vden, om, kappa, alpha = _wheel_slips(
                    p, state, i, side, half, dfz, cd_l, sd_l, cd_r, sd_r, vx_e, vy_e, r_e
                )
                lanes[L_FZ * LANES + w] = fz / nt
                lanes[L_KAPPA * LANES + w] = kappa
                lanes[L_ALPHA * LANES + w] = alpha
                lanes[L_MU * LANES + w] = mu_s
                # the plant's own stash rows: what the wheel update needs after the evaluation
                lanes[P_FZ * LANES + w] = fz
                lanes[P_COS * LANES + w] = cd
                lanes[P_SIN * LANES + w] = sd
                lanes[P_VCX * LANES + w] = vcx
                lanes[P_VDEN * LANES + w] = vden
                lanes[P_OMEGA * LANES + w] = om
        mf_forces_lanes(lanes, p.tyre_lanes_n)
        for i in range(n):
            nt = p.n_tyres[i]
            t = p.track_m[i]
            for side in range(2):
                w = 2 * i + side
                y = 0.5 * t if side == 0 else -0.5 * t
                fbx, fby = _wheel_update(
                    p,
                    state,
                    inputs,
                    out,
                    dt,
                    i,
                    w,
                    nw,
                    y,
                    lanes[P_FZ * LANES + w],
                    lanes[P_COS * LANES + w],
                    lanes[P_SIN * LANES + w],
                    lanes[P_VCX * LANES + w],
                    lanes[P_VDEN * LANES + w],
                    lanes[P_OMEGA * LANES + w],
                    lanes[L_KAPPA * LANES + w],
                    lanes[L_ALPHA * LANES + w],
                    lanes[L_FX * LANES + w],
                    lanes[L_FY * LANES + w],
                    lanes[L_DFX * LANES + w],
                )
                fx_b += fbx
                fy_b += fby
                mz += p.axle_a_m[i] * fby - y * fbx

    # ---- body: drag, grade (along the road tangent, at -e_psi in the body frame)
    fx_b -= f_aero
    ce = math.cos(epsi)
    se = math.sin(epsi)
    fx_b += -m * g * sg * ce
    fy_b += m * g * sg * se
    # lateral + roll (linear yaw-roll model, positive roll leans the body to the right, so the
    # sprung CoG moves by -h' sin(phi)): [m, -mh; -mh, I] [a_y; phi''] = [Fy; M_roll]
    mh = p.sprung_mass_kg * p.sprung_arm_m
    ip = p.roll_inertia_axis_kgm2
    m_roll = mh * g * math.sin(phi) - m_susp
    det = m * ip - mh * mh
    ay = (ip * fy_b + mh * m_roll) / det
    phidd = (m * m_roll + mh * fy_b) / det
    ax = fx_b / m
    # exact rotation of the velocity by the yaw increment, then the applied accelerations
    cr = math.cos(r * dt)
    sr = math.sin(r * dt)
    vxr = vx * cr + vy * sr
    vyr = -vx * sr + vy * cr
    # -mh r phi'/m: the sprung mass swinging sideways in the yawing frame (keeps dE/dt exact)
    vx1 = vxr + dt * (ax - mh * r * phid / m)
    vy1 = vyr + dt * ay
    yaw_acc = mz / p.yaw_inertia_kgm2
    r1 = r + dt * yaw_acc
    phid1 = phid + dt * phidd
    phi1 = phi + dt * phid1
    # flush vanishing speeds at standstill to zero (they decay geometrically into denormals)
    if abs(vx1) < 1e-12:
        vx1 = 0.0
    if abs(vy1) < 1e-12:
        vy1 = 0.0
    if abs(r1) < 1e-14:
        r1 = 0.0
    vxm = 0.5 * (vxr + vx1)
    vym = 0.5 * (vyr + vy1)
    rm = 0.5 * (r + r1)
    phidm = 0.5 * (phid + phid1)
    # ---- Frenet kinematics with the step-mid velocities
    v_along = vxm * ce - vym * se
    s_dot = v_along / (1.0 - curv * ey)
    state[S_S] += dt * s_dot
    state[S_EY] += dt * (vxm * se + vym * ce)
    state[S_EPSI] += dt * (rm - curv * s_dot)
    state[S_Z] += dt * sg * v_along
    state[S_VX] = vx1
    state[S_VY] = vy1
    state[S_YAW_RATE] = r1
    state[S_ROLL] = phi1
    state[S_ROLL_RATE] = phid1
    state[S_AX] = ax
    state[S_AY] = ay
    state[S_YAW_ACC] = yaw_acc

    # ---- powers with the step-mid kinematics (loss powers >= 0)
    p_sx = 0.0
    p_sy = 0.0
    p_rr = 0.0
    p_br = 0.0
    p_dr = 0.0
    for i in range(n):
        a_i = p.axle_a_m[i]
        rr = p.rolling_radius_m[i]
        t = p.track_m[i]
        for side in range(2):
            w = 2 * i + side
            y = 0.5 * t if side == 0 else -0.5 * t
            cd = out[OUT_WHEEL0 + W_COS_DELTA * nw + w]
            sd = out[OUT_WHEEL0 + W_SIN_DELTA * nw + w]
            vwx = vxm - rm * y
            vwy = vym + rm * a_i
            vcx = vwx * cd + vwy * sd
            vcy = -vwx * sd + vwy * cd
            om_new = out[OUT_WHEEL0 + W_OMEGA * nw + w]
            fx_eff = out[OUT_WHEEL0 + W_FX * nw + w]
            tb = out[OUT_WHEEL0 + W_T_BRAKE * nw + w]
            td = out[OUT_WHEEL0 + W_T_DRIVE * nw + w]
            omm = 0.5 * (out[OUT_WHEEL0 + W_OMEGA0 * nw + w] + om_new)
            psx = fx_eff * (rr * omm - vcx)  # eq 2.1 per wheel end
            psy = -out[OUT_WHEEL0 + W_FY * nw + w] * vcy
            prr = -out[OUT_WHEEL0 + W_F_RR * nw + w] * vcx  # eq 2.2
            pbr = tb * omm  # eq 2.6
            pdr = td * omm
            out[OUT_WHEEL0 + W_P_SLIP_X * nw + w] = psx
            out[OUT_WHEEL0 + W_P_SLIP_Y * nw + w] = psy
            out[OUT_WHEEL0 + W_P_ROLL_RES * nw + w] = prr
            out[OUT_WHEEL0 + W_P_BRAKE * nw + w] = pbr
            out[OUT_WHEEL0 + W_P_DRIVE * nw + w] = pdr
            out[OUT_WHEEL0 + W_VX * nw + w] = vcx
            p_sx += psx
            p_sy += psy
            p_rr += prr
            p_br += pbr
            p_dr += pdr
    p_aero = f_aero * vxm
    p_grade = -m * g * sg * v_along
    p_rd = c_tot * phidm * phidm
    out[OUT_P_DRIVE] = p_dr
    out[OUT_P_BRAKE] = p_br
    out[OUT_P_SLIP_X] = p_sx
    out[OUT_P_SLIP_Y] = p_sy
    out[OUT_P_ROLL_RES] = p_rr
    out[OUT_P_AERO] = p_aero
    out[OUT_P_ROLL_DAMPING] = p_rd
    out[OUT_P_GRADE] = p_grade
    out[OUT_AX] = ax
    out[OUT_AY] = ay
    out[OUT_S_DOT] = s_dot
    out[OUT_F_AERO] = f_aero
    state[S_E_DRIVE] += dt * p_dr
    state[S_E_BRAKE] += dt * p_br
    state[S_E_SLIP_X] += dt * p_sx
    state[S_E_SLIP_Y] += dt * p_sy
    state[S_E_ROLL_RES] += dt * p_rr
    state[S_E_AERO] += dt * p_aero
    state[S_E_ROLL_DAMPING] += dt * p_rd
    state[S_E_GRADE] += dt * p_grade


def initial_state(p: PlantParams, speed_mps: float = 0.0) -> np.ndarray:
    """A state at rest or rolling straight at ``speed_mps`` on the reference line (free rolling)."""
    st = np.zeros(state_size(p.n_axles))
    st[S_VX] = speed_mps
    for w in range(p.n_wheels):
        st[S_WHEEL0 + w] = speed_mps / p.rolling_radius_m[w // 2]
    return st


@njit(cache=True, error_model="numpy")
def mechanical_energy_njit(state, p):
    """Compiled :func:`mechanical_energy` (same terms) [J]."""
    vx = state[S_VX]
    vy = state[S_VY]
    r = state[S_YAW_RATE]
    phi = state[S_ROLL]
    phid = state[S_ROLL_RATE]
    mh = p.sprung_mass_kg * p.sprung_arm_m
    e = 0.5 * p.mass_kg * (vx * vx + vy * vy) + 0.5 * p.yaw_inertia_kgm2 * r * r
    e += 0.5 * p.roll_inertia_axis_kgm2 * phid * phid - mh * vy * phid
    k_tot = 0.0
    for i in range(p.n_axles):
        k_tot += p.roll_stiffness_nm_per_rad[i]
    e += 0.5 * k_tot * phi * phi + mh * p.gravity_mps2 * (math.cos(phi) - 1.0)
    for w in range(p.n_wheels):
        om = state[S_WHEEL0 + w]
        e += 0.5 * p.wheel_inertia_kgm2[w // 2] * om * om
    e += p.mass_kg * p.gravity_mps2 * state[S_Z]
    return e


def mechanical_energy(state: np.ndarray, p: PlantParams) -> float:
    """Kinetic (body, yaw, roll, wheel spin) + potential (altitude, roll spring and pendulum) [J].

    The roll terms are those of the linear yaw-roll model's energy function
    (-m_s h' v_y phi' coupling, 1/2 K phi^2, m_s g h' (cos phi - 1)); the altitude is the
    plant's integrated ``S_Z``.
    """
    return float(mechanical_energy_njit(np.ascontiguousarray(state, dtype=np.float64), p))


def energy_balance_residual(
    state0: np.ndarray, state1: np.ndarray, p: PlantParams
) -> tuple[float, float]:
    """(Change of mechanical energy) - (drive work - losses), and the scale it is relative to [J].

    The scale is the drive work plus all losses plus |change of kinetic + potential energy|.
    """
    de = mechanical_energy(state1, p) - mechanical_energy(state0, p)
    d = state1 - state0
    losses = (
        d[S_E_BRAKE]
        + d[S_E_SLIP_X]
        + d[S_E_SLIP_Y]
        + d[S_E_ROLL_RES]
        + d[S_E_AERO]
        + d[S_E_ROLL_DAMPING]
    )
    resid = de - (d[S_E_DRIVE] - losses)
    scale = abs(d[S_E_DRIVE]) + abs(losses) + abs(de)
    return float(resid), float(scale)


@njit(cache=True, error_model="numpy")
def run_fixed_inputs(state, inputs, p, dt, n_steps, out):
    """Advance ``n_steps`` steps with constant inputs (benchmarks, simple tests); ``out`` = last step."""
    for _ in range(n_steps):
        plant_step(state, inputs, p, dt, out)


@njit(cache=True, error_model="numpy")
def run_input_table(state, input_table, p, dt, out_table):
    """Advance one step per row of ``input_table``; row k of ``out_table`` gets step k's outputs."""
    for k in range(input_table.shape[0]):
        plant_step(state, input_table[k], p, dt, out_table[k])
