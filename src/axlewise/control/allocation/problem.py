"""The allocation problem, its compiled array form and the result.

One allocation problem (study eq 4.1-4.23, generalised to any axle topology) has, per axle
(front to rear), one machine force ``x_i`` and one friction-brake force ``y_i`` at the ground:

    minimise   sum_i [a_i x_i^2 + b_i x_i]  +  sum_i [a_brk,i y_i^2 - v_i y_i]     (eq 4.9)
    subject to sum_i (x_i + y_i) = F_req                                         (B u = v)
               em_min_i <= x_i <= em_max_i,   brk_min_i <= y_i <= 0               (eq 4.2/4.3)
               -h_i <= x_i + y_i <= h_i                                          (eq 4.4)

plus, when ``creep_w_per_n2`` is non-zero (``sim.allocation_creep``), the tyres' creep loss
``sum_i k_i (x_i + y_i)^2`` (docs/allocation.md, "Creep-aware loss").

Python users build an :class:`AllocationProblem` (a validated dataclass); compiled code works on
:class:`ProblemArrays` (a NamedTuple of float64 arrays) and writes into :class:`AllocationArrays`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ...errors import InputError

# --------------------------------------------------------------------------- status codes
STATUS_OPTIMAL = 0
"""The request is delivered (|unmet| <= tolerance)."""
STATUS_SATURATED = 1
"""Not delivered: the request is beyond the actuators' own capability (sum of machine and brake
bounds, the V_max/V_min of eq 3.1/3.2). The closest deliverable allocation is returned."""
STATUS_INFEASIBLE = 2
"""Not delivered: the actuators could, but the friction rows (mu, vertical and lateral load) do
not allow it. The closest deliverable allocation is returned."""
STATUS_NAMES = ("optimal", "saturated", "infeasible-request")

# --------------------------------------------------------------------------- active-constraint flags
FLAG_EM_MIN = 1  # machine at its lower (regeneration) bound
FLAG_EM_MAX = 2  # machine at its upper (traction) bound
FLAG_BRAKE_MIN = 4  # brake at its maximum braking force
FLAG_BRAKE_OFF = 8  # brake released (upper bound 0 active)
FLAG_ROW_POS = 16  # x + y = +h (friction limit in traction)
FLAG_ROW_NEG = 32  # x + y = -h (friction limit in braking)
FLAG_EM_OFF = 64  # machine switched off (ILPLM / ILPLM-exact)
FLAG_NAMES = (
    (FLAG_EM_MIN, "machine at min (regen limit)"),
    (FLAG_EM_MAX, "machine at max (traction limit)"),
    (FLAG_BRAKE_MIN, "brake at max force"),
    (FLAG_BRAKE_OFF, "brake off"),
    (FLAG_ROW_POS, "friction limit +h"),
    (FLAG_ROW_NEG, "friction limit -h"),
    (FLAG_EM_OFF, "machine switched off"),
)

# --------------------------------------------------------------------------- summary slots
SUM_TOTAL_LOSS_W = 0
SUM_EM_LOAD_LOSS_W = 1  # sum of a x^2 + b x over machines that are on
SUM_EM_IDLE_LOSS_W = 2  # sum of c (machines on) + loss_off (machines off)
SUM_BRAKE_LOSS_W = 3  # sum of -v y
SUM_OBJECTIVE_W = 4  # total loss + brake regulariser sum a_brk y^2 (what the optimisers minimise)
SUM_DELIVERED_N = 5
SUM_UNMET_N = 6
SUM_STATUS = 7
SUM_CREEP_LOSS_W = 8  # sum of k (x + y)^2: the tyres' creep loss (0 unless creep_w_per_n2 is set)
SUMMARY_SIZE = 9

# --------------------------------------------------------------------------- strategy params / state
PARAM_MIN_DWELL_S = 0  # ilplm-exact: minimum time between two switches of one machine [s]
PARAM_LOSS_MARGIN_W = 1  # ilplm-exact: switch only if it saves more than this [W]
PARAM_CRUISE_MASK = 2  # ilplm: bit i set = axle i's machine is a cruise machine; < 0 = infer
PARAM_U_MAX = 3  # plm-margin / ilplm-margin: largest tyre utilisation allowed [-], in (0, 1]
PARAM_WEIGHT = 4  # plm-weighted: weight w of the utilisation term [-], >= 0
PARAMS_SIZE = 8

STATE_MASK = 0  # ilplm-exact: current on-set as a bit mask; < 0 = no previous call
STATE_SWITCH_TIME0 = 1  # then one slot per axle: time of that machine's last switch [s]
MAX_AXLES = 8
STATE_SIZE = 1 + MAX_AXLES

#: Relative tolerance used to call a request delivered and a constraint active.
REL_TOL = 1e-9


class ProblemArrays(NamedTuple):
    """Compiled form of an :class:`AllocationProblem`: per-axle float64 arrays (front to rear).

    The force request is passed to the strategies separately (a scalar), so the simulation loop
    can fill these arrays in place once per step.
    """

    em_force_min_n: np.ndarray
    em_force_max_n: np.ndarray
    em_loss_a_w_per_n2: np.ndarray
    em_loss_b_w_per_n: np.ndarray
    em_loss_c_w: np.ndarray
    em_loss_off_w: np.ndarray
    brake_force_min_n: np.ndarray
    brake_loss_a_w_per_n2: np.ndarray
    axle_speed_mps: np.ndarray
    friction_limit_n: np.ndarray
    axle_fz_n: np.ndarray
    axle_fy_n: np.ndarray
    creep_w_per_n2: np.ndarray  # tyre creep loss k_i (x_i + y_i)^2 [W/N^2]; 0 = not modelled
    # per-wheel grip (sim.allocation_friction = "wheel"): peak force D_w at the wheel end's load
    # and its lateral force |Fy_w| [N]; an axle with D_left + D_right = 0 has no per-wheel data
    # (the margin strategies then use the axle's row, docs/allocation.md "Safety-aware strategies")
    # one [4, n] array (rows WG_*), not four: every array of the tuple costs each non-inlined
    # call its reference counts (four separate fields made every compiled call ~2x slower)
    wheel_grip_n: np.ndarray


#: rows of ``ProblemArrays.wheel_grip_n``: peak force left/right, |lateral force| left/right [N]
WG_PEAK_L, WG_PEAK_R, WG_FY_L, WG_FY_R = range(4)
#: AllocationProblem's per-wheel fields (optional, default 0), in the order of the WG_* rows
WHEEL_FIELDS = ("wheel_peak_left_n", "wheel_peak_right_n", "wheel_fy_left_n", "wheel_fy_right_n")
#: the rows of a packed problem (fast.py): the per-axle fields, then the WHEEL_FIELDS
PACKED_FIELDS = (*ProblemArrays._fields[:-1], *WHEEL_FIELDS)


class AllocationArrays(NamedTuple):
    """Compiled output of a strategy (all preallocated by the caller; see :func:`new_output`)."""

    em_force_n: np.ndarray  # [n] machine force at the ground [N]
    brake_force_n: np.ndarray  # [n] brake force at the ground (<= 0) [N]
    em_on: np.ndarray  # [n] int64: 1 machine on, 0 off or no machine
    flags: np.ndarray  # [n] int64: active-constraint bit flags (FLAG_*)
    em_loss_w: np.ndarray  # [n] machine loss incl. idle part [W]
    brake_loss_w: np.ndarray  # [n] brake heat -v*y [W]
    summary: np.ndarray  # [SUMMARY_SIZE] totals (SUM_*)
    work: np.ndarray  # [n, WORK_COLS] solver scratch
    work_x: np.ndarray  # [n] scratch for enumeration
    work_y: np.ndarray  # [n] scratch for enumeration


WORK_COLS = (
    # 18 structured solver (qp.py), 1 margin rows (margin.py), 31 weighted path (weighted.py),
    # 1 margin cap rows (margin.py, appended last so the other columns keep their places),
    # 3 margin per-wheel: the level the kernel splits the brakes at, the saved machine bounds
    54
)


def new_problem_arrays(n_axles: int) -> ProblemArrays:
    """Zeroed :class:`ProblemArrays` for ``n_axles`` axles (to be filled in place)."""
    return ProblemArrays(
        *[np.zeros(n_axles) for _ in ProblemArrays._fields[:-1]], np.zeros((4, n_axles))
    )


def new_output(n_axles: int) -> AllocationArrays:
    """Preallocated :class:`AllocationArrays` for ``n_axles`` axles."""
    return AllocationArrays(
        em_force_n=np.zeros(n_axles),
        brake_force_n=np.zeros(n_axles),
        em_on=np.zeros(n_axles, dtype=np.int64),
        flags=np.zeros(n_axles, dtype=np.int64),
        em_loss_w=np.zeros(n_axles),
        brake_loss_w=np.zeros(n_axles),
        summary=np.zeros(SUMMARY_SIZE),
        work=np.zeros((n_axles, WORK_COLS)),
        work_x=np.zeros(n_axles),
        work_y=np.zeros(n_axles),
    )


def new_state() -> np.ndarray:
    """Fresh hysteresis state for ``ilplm-exact`` (no previous on-set, no switch yet)."""
    s = np.full(STATE_SIZE, -1e300)
    s[STATE_MASK] = -1.0
    return s


def make_params(
    *,
    min_dwell_s: float = 0.0,
    loss_margin_w: float = 0.0,
    cruise_axles: tuple[int, ...] | None = None,
    u_max: float = 0.5,
    weight: float = 1.0,
) -> np.ndarray:
    """Strategy parameter array shared by all strategies.

    Parameters
    ----------
    min_dwell_s
        ``ilplm-exact``: a machine that switched on/off stays so for at least this long [s].
    loss_margin_w
        ``ilplm-exact``: change the on-set only when that saves more than this [W].
    cruise_axles
        ``ilplm``: 0-based indices of the axles whose machine is a cruise machine (study §3.1).
        ``None`` infers them from the problem (see :mod:`.ilplm`).
    u_max
        ``plm-margin`` / ``ilplm-margin``: largest tyre utilisation allowed on any axle [-], in (0, 1].
    weight
        ``plm-weighted``: weight w of the squared-utilisation term [-], >= 0.

    The defaults are those of the strategies' parameter specs (:mod:`.params`).
    """
    if not (math.isfinite(min_dwell_s) and min_dwell_s >= 0):
        raise InputError(
            "minimum dwell time must be a finite number >= 0 s",
            location="min_dwell_s",
            value=min_dwell_s,
        )
    if not (math.isfinite(loss_margin_w) and loss_margin_w >= 0):
        raise InputError(
            "loss margin must be a finite number >= 0 W",
            location="loss_margin_w",
            value=loss_margin_w,
        )
    if not (math.isfinite(u_max) and 0.0 < u_max <= 1.0):
        raise InputError("tyre utilisation limit must be in (0, 1]", location="u_max", value=u_max)
    if not (math.isfinite(weight) and weight >= 0):
        raise InputError(
            "utilisation weight must be a finite number >= 0", location="w", value=weight
        )
    p = np.zeros(PARAMS_SIZE)
    p[PARAM_MIN_DWELL_S] = min_dwell_s
    p[PARAM_LOSS_MARGIN_W] = loss_margin_w
    p[PARAM_U_MAX] = u_max
    p[PARAM_WEIGHT] = weight
    if cruise_axles is None:
        p[PARAM_CRUISE_MASK] = -1.0
    else:
        mask = 0
        for i in cruise_axles:
            if not (0 <= int(i) < MAX_AXLES):
                raise InputError(
                    f"cruise axle index must be 0..{MAX_AXLES - 1}",
                    location="cruise_axles",
                    value=i,
                )
            mask |= 1 << int(i)
        p[PARAM_CRUISE_MASK] = float(mask)
    return p


# --------------------------------------------------------------------------- the Python problem
_ARRAY_FIELDS = (
    "em_force_min_n",
    "em_force_max_n",
    "em_loss_a_w_per_n2",
    "em_loss_b_w_per_n",
    "em_loss_c_w",
    "em_loss_off_w",
    "brake_force_min_n",
    "brake_loss_a_w_per_n2",
    "axle_speed_mps",
    "friction_limit_n",
)


@dataclass(frozen=True)
class AllocationProblem:
    """One wheel-force allocation problem (study eq 4.1-4.23, any number of axles).

    All arrays are per axle, front to rear, float64, SI units. An axle without a machine has
    zero machine bounds and zero loss coefficients.

    Attributes
    ----------
    em_force_min_n, em_force_max_n
        Machine force bounds at the wheel at the current speed [N]; ``min <= 0 <= max``.
    em_loss_a_w_per_n2, em_loss_b_w_per_n, em_loss_c_w
        Machine loss when on, as a quadratic in its wheel force ``x``:
        ``a x^2 + b x + c`` [W] (eq 4.5/4.6 expressed in force); ``a >= 0``.
    em_loss_off_w
        Machine loss when switched off [W]: 0 for an induction machine, magnet/drag loss for a
        PMSM without clutch.
    brake_force_min_n
        Maximum braking force as a (<= 0) lower bound [N].
    brake_loss_a_w_per_n2
        The study's small brake regulariser a_brk (about 1e-5) [W/N^2], >= 0.
    axle_speed_mps
        Axle (wheel-centre) speed [m/s], >= 0; brake loss is ``-v y``.
    friction_limit_n
        h_i = sqrt((mu Fz_i)^2 - Fy_i^2) [N], >= 0; bounds ``|x_i + y_i|`` (eq 4.4/4.7).
    force_request_n
        Total longitudinal force request [N] (positive = traction).
    axle_fz_n
        Vertical axle loads [N], used only by ``efu`` to split by load (eq 4.28/4.32). Optional:
        by default ``friction_limit_n`` is used, which is mu*Fz (same split) without lateral load.
    axle_fy_n
        Lateral axle forces [N] (sign irrelevant), used only by the safety-aware strategies: an
        axle's tyre utilisation is ``sqrt((x + y)^2 + Fy^2) / sqrt(h^2 + Fy^2)`` (with the study's
        rows ``sqrt(Fx^2 + Fy^2) / (mu Fz)``, see docs/allocation.md). Optional: default 0.
    creep_w_per_n2
        Creep-loss coefficient k_i >= 0 of each axle [W/N^2]: the tyres' longitudinal slip loss
        ``k_i (x_i + y_i)^2``, ``k_i = v_i / 4 (1/K_left + 1/K_right)`` with K the wheel ends'
        slip stiffness (see :func:`~.build.creep_coefficient`); added to the objective every
        loss-minimising strategy minimises. Optional: default 0 (the study's objective).
    wheel_peak_left_n, wheel_peak_right_n, wheel_fy_left_n, wheel_fy_right_n
        Per-wheel grip data (``sim.allocation_friction = "wheel"``): each wheel end's peak
        longitudinal force D_w at its load [N], >= 0, and its lateral force Fy_w [N] (sign
        irrelevant). Used only by the margin strategies, which then limit every wheel's
        utilisation ``sqrt(Fx_w^2 + Fy_w^2) / D_w`` (docs/allocation.md). Optional: default 0 =
        no per-wheel data (an axle with ``D_left + D_right = 0`` uses its axle row).
    """

    em_force_min_n: np.ndarray
    em_force_max_n: np.ndarray
    em_loss_a_w_per_n2: np.ndarray
    em_loss_b_w_per_n: np.ndarray
    em_loss_c_w: np.ndarray
    em_loss_off_w: np.ndarray
    brake_force_min_n: np.ndarray
    brake_loss_a_w_per_n2: np.ndarray
    axle_speed_mps: np.ndarray
    friction_limit_n: np.ndarray
    force_request_n: float
    axle_fz_n: np.ndarray | None = field(default=None)
    axle_fy_n: np.ndarray | None = field(default=None)
    creep_w_per_n2: np.ndarray | None = field(default=None)
    wheel_peak_left_n: np.ndarray | None = field(default=None)
    wheel_peak_right_n: np.ndarray | None = field(default=None)
    wheel_fy_left_n: np.ndarray | None = field(default=None)
    wheel_fy_right_n: np.ndarray | None = field(default=None)
    source: str = field(default="allocation problem", compare=False)

    def __post_init__(self) -> None:
        n = None
        for name in _ARRAY_FIELDS:
            raw = getattr(self, name)
            try:
                arr = np.array(raw, dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                raise InputError(
                    "must be a list of numbers, one per axle",
                    source=self.source,
                    location=name,
                    value=raw,
                ) from None
            if n is None:
                n = arr.size
            if arr.size != n or n == 0 or n > MAX_AXLES:
                raise InputError(
                    f"needs one value per axle, the same count for every field (1..{MAX_AXLES}); "
                    f"em_force_min_n has {n}, this field has {arr.size}",
                    source=self.source,
                    location=name,
                    value=arr.tolist(),
                )
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                raise InputError(
                    "must be finite",
                    source=self.source,
                    location=f"{name}[{bad[0]}]",
                    value=float(arr[bad[0]]),
                )
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        fz = self.axle_fz_n
        if fz is None:
            fz = self.friction_limit_n.copy()
        else:
            fz = np.array(fz, dtype=np.float64).reshape(-1)
            if fz.size != n or not np.all(np.isfinite(fz)) or np.any(fz < 0):
                raise InputError(
                    "needs one finite value >= 0 per axle",
                    source=self.source,
                    location="axle_fz_n",
                    value=fz.tolist(),
                )
        fz.flags.writeable = False
        object.__setattr__(self, "axle_fz_n", fz)
        fy = self.axle_fy_n
        if fy is None:
            fy = np.zeros(n)
        else:
            fy = np.array(fy, dtype=np.float64).reshape(-1)
            if fy.size != n or not np.all(np.isfinite(fy)):
                raise InputError(
                    "needs one finite value per axle",
                    source=self.source,
                    location="axle_fy_n",
                    value=fy.tolist(),
                )
            fy = np.abs(fy)
        fy.flags.writeable = False
        object.__setattr__(self, "axle_fy_n", fy)
        k = self.creep_w_per_n2
        if k is None:
            k = np.zeros(n)
        else:
            k = np.array(k, dtype=np.float64).reshape(-1)
            if k.size != n or not np.all(np.isfinite(k)) or np.any(k < 0):
                raise InputError(
                    "needs one finite value >= 0 W/N^2 per axle",
                    source=self.source,
                    location="creep_w_per_n2",
                    value=k.tolist(),
                )
        k.flags.writeable = False
        object.__setattr__(self, "creep_w_per_n2", k)
        for name in WHEEL_FIELDS:
            w = getattr(self, name)
            if w is None:
                w = np.zeros(n)
            else:
                w = np.array(w, dtype=np.float64).reshape(-1)
                peak = name.startswith("wheel_peak")
                if w.size != n or not np.all(np.isfinite(w)) or (peak and np.any(w < 0)):
                    raise InputError(
                        "needs one finite value per axle" + (" >= 0 N" if peak else " [N]"),
                        source=self.source,
                        location=name,
                        value=w.tolist(),
                    )
                w = np.abs(w)
            w.flags.writeable = False
            object.__setattr__(self, name, w)
        req = self.force_request_n
        if not isinstance(req, int | float | np.floating | np.integer) or not math.isfinite(
            float(req)
        ):
            raise InputError(
                "must be a finite number [N]",
                source=self.source,
                location="force_request_n",
                value=req,
            )
        object.__setattr__(self, "force_request_n", float(req))
        self._check_signs()

    def _check_signs(self) -> None:
        def first(mask, name, rule):
            idx = np.flatnonzero(mask)
            if idx.size:
                i = int(idx[0])
                raise InputError(
                    rule,
                    source=self.source,
                    location=f"{name}[{i}]",
                    value=float(getattr(self, name)[i]),
                )

        first(
            self.em_force_min_n > 0,
            "em_force_min_n",
            "must be <= 0 N (a machine can always give zero force)",
        )
        first(
            self.em_force_max_n < 0,
            "em_force_max_n",
            "must be >= 0 N (a machine can always give zero force)",
        )
        first(
            self.em_loss_a_w_per_n2 < 0,
            "em_loss_a_w_per_n2",
            "must be >= 0 W/N^2 (the loss fit must be convex)",
        )
        first(self.em_loss_off_w < 0, "em_loss_off_w", "must be >= 0 W")
        first(
            self.brake_force_min_n > 0,
            "brake_force_min_n",
            "must be <= 0 N (brake forces are <= 0)",
        )
        first(self.brake_loss_a_w_per_n2 < 0, "brake_loss_a_w_per_n2", "must be >= 0 W/N^2")
        first(self.axle_speed_mps < 0, "axle_speed_mps", "must be >= 0 m/s")
        first(self.friction_limit_n < 0, "friction_limit_n", "must be >= 0 N")

    @property
    def n_axles(self) -> int:
        """Number of axles."""
        return int(self.em_force_min_n.size)

    def to_arrays(self) -> ProblemArrays:
        """The compiled form (fresh writable copies)."""
        return ProblemArrays(
            *[np.array(getattr(self, f), dtype=np.float64) for f in ProblemArrays._fields[:-1]],
            np.array(np.stack([getattr(self, f) for f in WHEEL_FIELDS]), dtype=np.float64),
        )

    def with_request(self, force_request_n: float) -> AllocationProblem:
        """The same problem with another force request."""
        kw = {
            f: getattr(self, f)
            for f in (*_ARRAY_FIELDS, "axle_fz_n", "axle_fy_n", "creep_w_per_n2", "source")
        }
        return AllocationProblem(force_request_n=force_request_n, **kw)


@dataclass(frozen=True)
class Allocation:
    """Result of one allocation.

    Attributes
    ----------
    strategy
        Name of the strategy that produced it.
    em_force_n, brake_force_n
        Machine and brake force per axle at the ground [N] (brake <= 0).
    em_on
        Per axle: True if the machine is on (False: off, or no machine on that axle).
    em_loss_w, brake_loss_w
        Per-axle machine loss (incl. idle part) and brake heat [W].
    total_loss_w, em_load_loss_w, em_idle_loss_w, brake_loss_total_w
        Total loss power and its parts [W]: machines' load-dependent part (a x^2 + b x), their
        idle part (c when on, ``em_loss_off_w`` when off) and brake heat (-v y).
    objective_w
        Total loss plus the brake regulariser sum(a_brk y^2) [W] - the quantity PLM minimises
        (with idle parts included).
    delivered_n, unmet_n
        Sum of all forces, and request minus delivered [N].
    status
        ``"optimal"``, ``"saturated"`` or ``"infeasible-request"`` (see ``STATUS_*``).
    flags
        Per-axle active-constraint bit flags (``FLAG_*``).
    creep_loss_w
        The tyres' creep loss ``sum_i k_i (x_i + y_i)^2`` [W] (0 without ``creep_w_per_n2``);
        included in ``total_loss_w`` and ``objective_w``.
    """

    strategy: str
    em_force_n: np.ndarray
    brake_force_n: np.ndarray
    em_on: np.ndarray
    em_loss_w: np.ndarray
    brake_loss_w: np.ndarray
    total_loss_w: float
    em_load_loss_w: float
    em_idle_loss_w: float
    brake_loss_total_w: float
    objective_w: float
    delivered_n: float
    unmet_n: float
    status: str
    flags: np.ndarray
    creep_loss_w: float = 0.0

    @property
    def axle_force_n(self) -> np.ndarray:
        """Machine + brake force per axle [N]."""
        return self.em_force_n + self.brake_force_n

    @property
    def active_constraints(self) -> tuple[str, ...]:
        """Active constraints as text, e.g. ``("axle 1: friction limit +h", ...)``."""
        out = []
        for i, f in enumerate(self.flags):
            for bit, name in FLAG_NAMES:
                if bit == FLAG_BRAKE_OFF:
                    continue  # the normal state; listed in active_constraints_by_axle only
                if int(f) & bit:
                    out.append(f"axle {i + 1}: {name}")
        return tuple(out)

    def active_constraints_by_axle(self) -> list[list[str]]:
        """Per axle, the names of all active constraints (including 'brake off')."""
        return [[name for bit, name in FLAG_NAMES if int(f) & bit] for f in self.flags]

    @classmethod
    def from_arrays(cls, strategy: str, out: AllocationArrays) -> Allocation:
        """Copy a compiled result into an :class:`Allocation`."""
        s = out.summary
        return cls(
            strategy=strategy,
            em_force_n=out.em_force_n.copy(),
            brake_force_n=out.brake_force_n.copy(),
            em_on=out.em_on.astype(bool),
            em_loss_w=out.em_loss_w.copy(),
            brake_loss_w=out.brake_loss_w.copy(),
            total_loss_w=float(s[SUM_TOTAL_LOSS_W]),
            em_load_loss_w=float(s[SUM_EM_LOAD_LOSS_W]),
            em_idle_loss_w=float(s[SUM_EM_IDLE_LOSS_W]),
            brake_loss_total_w=float(s[SUM_BRAKE_LOSS_W]),
            objective_w=float(s[SUM_OBJECTIVE_W]),
            delivered_n=float(s[SUM_DELIVERED_N]),
            unmet_n=float(s[SUM_UNMET_N]),
            status=STATUS_NAMES[int(s[SUM_STATUS])],
            flags=out.flags.copy(),
            creep_loss_w=float(s[SUM_CREEP_LOSS_W]),
        )
