"""Specs -> flat arrays for the compiled plant (the only place the vehicle specs are read).

:func:`build_plant_params` turns a :class:`~axlewise.specs.VehicleSpec` into a
:class:`PlantParams` NamedTuple of floats and float64/int arrays. Every derived quantity
(sprung-mass split, roll-axis height, load-transfer coefficients, steering gains, wheel-end
inertia incl. the reflected rotor) is computed here once, so the per-step code is arithmetic.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..specs.sim import SimSpec
from ..specs.vehicle import VehicleSpec
from .tyre import C_FAST, LANE_ROWS, LANES, fast_shape_violations, pack_lanes
from .tyres import ROW_WIDTH, pack_tyre

# the plant's stash rows of the lane array (after the tyre's rows): per wheel end, what its
# spin update needs once every wheel's tyre has been evaluated (vehicle/plant.py)
P_FZ, P_COS, P_SIN, P_VCX, P_VDEN, P_OMEGA = range(LANE_ROWS, LANE_ROWS + 6)

ROLLING_RESISTANCE_LOW_SPEED_MPS = 0.1
"""Below this wheel speed the rolling-resistance force fades linearly to zero [m/s]."""

PREDICTION_FADE_MPS = 1.0
"""The end-of-step slip prediction is off below this speed and fully on above twice it [m/s]."""


class PlantParams(NamedTuple):
    """Flat plant parameters (SI units). Per-axle arrays have length ``n_axles``.

    Fields
    ------
    n_axles, n_wheels
        Topology.
    mass_kg, yaw_inertia_kgm2
        Whole vehicle.
    sprung_mass_kg, sprung_arm_m, roll_inertia_axis_kgm2
        Sprung mass, height of its CoG above the roll axis h' and its roll inertia about the
        roll axis (I_xx,s + m_s h'^2).
    cog_height_m, aero_height_m
        Whole-vehicle CoG height and the height at which aero drag acts (pitch moment).
    gravity_mps2, air_density_kgpm3, drag_area_m2
        Environment and C_d * A.
    ackermann
        1 when steered axles use Ackermann wheel angles.
    axle_a_m
        Axle distance ahead of the CoG [m] (negative behind).
    track_m, n_tyres
        Track width; tyres per wheel end (1 single, 2 dual).
    steer_gain, steer_base_m
        Road-wheel angle of each axle per unit input angle; distance to the virtual
        (non-steered) rear axle used by the Ackermann geometry.
    fz_static_n
        Static axle load on flat ground (loads normalised so they sum to m g exactly).
    long_transfer_1pm
        Axle load change per unit pitch moment [N/(N m) = 1/m] (sums to zero).
    roll_stiffness_nm_per_rad, roll_damping_nms_per_rad
        Effective roll stiffness (suspension in series with the tyres) and suspension damping.
    lateral_geometric_kgm
        m_s,i h_rc,i + m_u,i h_u,i: the load transfer that bypasses the suspension per unit a_y.
    rolling_radius_m, rolling_resistance_coefficient, wheel_inertia_kgm2, low_speed_mps
        Per wheel end (inertia: n_tyres * J_tyre + J_rotor gr^2 / 2).
    mf, mu_reference
        Packed tyre-model row per axle (one tyre, ``vehicle.tyres.ROW_WIDTH`` wide, the model id
        in its last column; PAC2002: the Magic Formula row) and its reference friction.
    tyre_lanes, tyre_lanes_n
        ``sim.tyre_mf = "fast"`` with PAC2002 on every axle and at most 8 wheel ends: the flat
        lane array of :func:`axlewise.vehicle.tyre.mf_forces_lanes` (coefficients per wheel,
        then inputs, outputs and the plant's stash rows ``P_*``; written by every plant step,
        so one simulation at a time per array) and its lane count; otherwise an empty array
        (the plant evaluates one wheel at a time).
    """

    n_axles: int
    n_wheels: int
    mass_kg: float
    yaw_inertia_kgm2: float
    sprung_mass_kg: float
    sprung_arm_m: float
    roll_inertia_axis_kgm2: float
    cog_height_m: float
    aero_height_m: float
    gravity_mps2: float
    air_density_kgpm3: float
    drag_area_m2: float
    ackermann: int
    axle_a_m: np.ndarray
    track_m: np.ndarray
    n_tyres: np.ndarray
    steer_gain: np.ndarray
    steer_base_m: np.ndarray
    fz_static_n: np.ndarray
    long_transfer_1pm: np.ndarray
    roll_stiffness_nm_per_rad: np.ndarray
    roll_damping_nms_per_rad: np.ndarray
    lateral_geometric_kgm: np.ndarray
    rolling_radius_m: np.ndarray
    rolling_resistance_coefficient: np.ndarray
    wheel_inertia_kgm2: np.ndarray
    low_speed_mps: np.ndarray
    mf: np.ndarray
    mu_reference: np.ndarray
    tyre_lanes: np.ndarray
    tyre_lanes_n: int


def _tyre_rows(axles, tyre_mf: str) -> tuple[np.ndarray, np.ndarray]:
    """Packed tyre rows of the axles and the lane array (empty unless every wheel can use it).

    ``tyre_mf = "fast"`` flags every PAC2002 row for the fast Magic Formula (an InputError if a
    row is outside its validity, :func:`~axlewise.vehicle.tyre.fast_shape_violations`).
    """
    n = len(axles)
    mf = np.ascontiguousarray(np.vstack([pack_tyre(a.tyre) for a in axles]).reshape(n, ROW_WIDTH))
    lanes = np.zeros(0)
    if tyre_mf != "fast":
        return mf, lanes
    for i, a in enumerate(axles):
        if a.tyre.model != "pac2002":
            continue  # other tyre models have one evaluation
        bad = fast_shape_violations(mf[i])
        if bad:
            raise InputError(
                f"sim.tyre_mf = 'fast' needs every shape factor C in [0, 2] and |pkx3| <= 2; "
                f"tyre {a.tyre.name!r} has {', '.join(bad)} (use tyre_mf = 'exact')",
                location=f"axles[{i}].tyre",
                value=a.tyre.name,
            )
        mf[i, C_FAST] = 1.0
    if all(a.tyre.model == "pac2002" for a in axles) and 2 * n <= LANES:
        lanes = pack_lanes(mf, np.repeat(np.arange(n), 2), extra_rows=6)
    return mf, lanes


def load_groups(vehicle: VehicleSpec) -> list[list[int]]:
    """Axle indices per load group; an axle without ``load_group`` is its own group."""
    groups: list[list[int]] = []
    names: dict[str, int] = {}
    for i, a in enumerate(vehicle.axles):
        if a.load_group and a.load_group in names:
            groups[names[a.load_group]].append(i)
        else:
            if a.load_group:
                names[a.load_group] = len(groups)
            groups.append([i])
    return groups


def longitudinal_transfer_coefficients(
    x_m: np.ndarray, fz_n: np.ndarray, groups: list[list[int]]
) -> np.ndarray:
    """Axle load change per unit pitch moment [1/m].

    The axle groups are taken as supports of a rigid body on springs of stiffness proportional
    to their static loads (so the static loads are the springs' equilibrium): a pitch moment M
    (nose up positive) gives dFz_g = M w_g (x_g - x_cg) / sum w (x - x_cg)^2, x rearward. For two
    groups this is exactly +-M/L (L between group centres). Inside a group (tandem bogie) the
    change is shared in proportion to the static axle loads (a fixed ratio).
    """
    x_cg = float(np.sum(fz_n * x_m) / np.sum(fz_n))
    wg = np.array([fz_n[g].sum() for g in groups])
    xg = np.array([np.sum(fz_n[g] * x_m[g]) / fz_n[g].sum() for g in groups])
    denom = float(np.sum(wg * (xg - x_cg) ** 2))
    out = np.zeros(len(x_m))
    for k, g in enumerate(groups):
        cg = wg[k] * (xg[k] - x_cg) / denom
        for i in g:
            out[i] = cg * fz_n[i] / wg[k]
    return out


def build_plant_params(
    vehicle: VehicleSpec, sim: SimSpec | None = None, *, aero_height_m: float | None = None
) -> PlantParams:
    """Build the compiled plant's parameters from a vehicle spec.

    Parameters
    ----------
    vehicle
        The truck.
    sim
        Environment (gravity, air density); ``SimSpec()`` defaults when omitted.
    aero_height_m
        Height of the aerodynamic drag force for the pitch moment [m]; default the CoG height.

    Raises
    ------
    InputError
        When the derived sprung-mass CoG is not above the roll axis.
    """
    sim = sim or SimSpec()
    g = sim.gravity_mps2
    axles = vehicle.axles
    n = len(axles)
    m = vehicle.mass_kg
    load_kg = np.array([a.static_load_kg for a in axles])
    load_kg = load_kg * m / load_kg.sum()  # presets agree to 0.1 %; make sum(Fz) = m g exact
    fz_static = load_kg * g
    x = np.array([a.x_m for a in axles])
    x_cg = float(np.sum(load_kg * x) / m)
    m_u = np.array([a.unsprung_mass_kg for a in axles])
    m_s_i = load_kg - m_u
    m_s = float(m_s_i.sum())
    r_roll = np.array([a.tyre.rolling_radius_m for a in axles])
    h_u = r_roll  # unsprung CoG at the wheel centre
    h_s = (m * vehicle.cog_height_m - float(np.sum(m_u * h_u))) / m_s
    h_rc = np.array([a.roll_centre_height_m for a in axles])
    h_ra = float(np.sum(m_s_i * h_rc) / m_s)  # roll axis height at the sprung CoG
    arm = h_s - h_ra
    if arm <= 0.05:
        raise InputError(
            f"the sprung-mass CoG ({h_s:.3f} m, from cog_height_m and the unsprung masses) must lie "
            f"at least 0.05 m above the roll axis ({h_ra:.3f} m, mass-weighted roll_centre_height_m)",
            source=f"vehicle '{vehicle.name}'",
            location="cog_height_m",
            value=vehicle.cog_height_m,
        )
    track = np.array([a.track_width_m for a in axles])
    nt = np.array([2.0 if a.dual_tyres else 1.0 for a in axles])
    # roll stiffness: suspension in series with the tyres' vertical stiffness (n_t k_t t^2 / 2)
    k_susp = np.array([a.roll_stiffness_nm_per_rad for a in axles])
    k_tyre = np.array([a.tyre.vertical_stiffness_n_per_m for a in axles]) * nt * track**2 / 2.0
    k_eff = k_susp * k_tyre / (k_susp + k_tyre)
    c_roll = np.array([a.roll_damping_nms_per_rad for a in axles])

    steered = np.array([a.steered for a in axles])
    rear = ~steered
    if rear.any():
        x_ref = float(np.sum(load_kg[rear] * x[rear]) / load_kg[rear].sum())
    else:  # all-wheel steer: refer the angles to the CoG
        x_ref = x_cg
    first = int(np.argmax(steered))
    base = x_ref - x
    gain = np.where(steered, base / base[first], 0.0)

    inertia = np.array([a.tyre.inertia_kgm2 for a in axles]) * nt
    for i, a in enumerate(axles):
        if a.drive is not None:
            inertia[i] += 0.5 * a.drive.machine.rotor_inertia_kgm2 * a.drive.gear_ratio**2

    mf, lanes = _tyre_rows(axles, sim.tyre_mf)
    return PlantParams(
        n_axles=n,
        n_wheels=2 * n,
        mass_kg=float(m),
        yaw_inertia_kgm2=float(vehicle.yaw_inertia_kgm2),
        sprung_mass_kg=m_s,
        sprung_arm_m=float(arm),
        roll_inertia_axis_kgm2=float(vehicle.roll_inertia_kgm2 + m_s * arm**2),
        cog_height_m=float(vehicle.cog_height_m),
        aero_height_m=float(vehicle.cog_height_m if aero_height_m is None else aero_height_m),
        gravity_mps2=float(g),
        air_density_kgpm3=float(sim.air_density_kgpm3),
        drag_area_m2=float(vehicle.drag_coefficient * vehicle.frontal_area_m2),
        ackermann=1 if vehicle.ackermann else 0,
        axle_a_m=x_cg - x,
        track_m=track,
        n_tyres=nt,
        steer_gain=gain,
        steer_base_m=np.where(steered, base, 0.0),
        fz_static_n=fz_static,
        long_transfer_1pm=longitudinal_transfer_coefficients(x, fz_static, load_groups(vehicle)),
        roll_stiffness_nm_per_rad=k_eff,
        roll_damping_nms_per_rad=c_roll,
        lateral_geometric_kgm=m_s_i * h_rc + m_u * h_u,
        rolling_radius_m=r_roll,
        rolling_resistance_coefficient=np.array(
            [a.tyre.rolling_resistance_coefficient for a in axles]
        ),
        wheel_inertia_kgm2=inertia,
        low_speed_mps=np.array([a.tyre.low_speed_mps for a in axles]),
        mf=mf,
        mu_reference=np.array([a.tyre.mf_reference_mu for a in axles]),
        tyre_lanes=lanes,
        tyre_lanes_n=LANES,
    )
