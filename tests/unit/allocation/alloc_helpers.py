"""Helpers for the allocation tests: problem generators and an independent QP reference (daqp)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from axlewise.control.allocation import AllocationProblem

REL = 1e-9

# topologies: per axle (has machine, is PMSM/cruise, static load share)
TOPOLOGIES = {
    "4x4": [(True, True, 0.42), (True, False, 0.58)],
    "6x4": [(False, False, 0.35), (True, False, 0.35), (True, True, 0.30)],
    "8x4": [(False, False, 0.22), (False, False, 0.22), (True, False, 0.29), (True, True, 0.27)],
    "8x8": [(True, True, 0.22), (True, True, 0.22), (True, False, 0.29), (True, False, 0.27)],
}
MASS_KG = {"4x4": 17559.0, "6x4": 25334.0, "8x4": 32000.0, "8x8": 32000.0}


def deliverable_range(p: AllocationProblem) -> tuple[float, float]:
    """[min, max] total force the actuators and friction rows allow (independent formula)."""
    lo = np.maximum(p.em_force_min_n + p.brake_force_min_n, -p.friction_limit_n)
    hi = np.minimum(p.em_force_max_n, p.friction_limit_n)
    return float(lo.sum()), float(hi.sum())


def objective(p: AllocationProblem, x, y, on=None) -> float:
    """Independent evaluation of the loss objective incl. idle losses [W]."""
    has = (p.em_force_max_n > p.em_force_min_n) | (p.em_loss_c_w != 0) | (p.em_loss_off_w != 0)
    on = np.ones(p.n_axles, bool) if on is None else np.asarray(on, bool)
    em = np.where(
        on, p.em_loss_a_w_per_n2 * x**2 + p.em_loss_b_w_per_n * x + p.em_loss_c_w, p.em_loss_off_w
    )
    em = np.where(has, em, 0.0)
    br = p.brake_loss_a_w_per_n2 * y**2 - p.axle_speed_mps * y
    return float(em.sum() + br.sum())


def capped_rows(p: AllocationProblem, w: float) -> np.ndarray:
    """The rows plm-weighted solves on: the tyre's, and in braking (w > 0) an unpowered axle's
    cap at plm's force (S2a, docs/allocation.md)."""
    from axlewise.control.allocation import allocate

    h = np.asarray(p.friction_limit_n, dtype=float).copy()
    unpowered = (
        (p.em_force_max_n <= p.em_force_min_n) & (p.em_loss_c_w == 0) & (p.em_loss_off_w == 0)
    )
    if p.force_request_n < 0 and w > 0 and np.any(unpowered & (p.brake_force_min_n < 0)):
        plm = allocate(p, "plm")
        h = np.where(unpowered, np.minimum(h, np.abs(plm.axle_force_n)), h)
    return h


def daqp_coupled(p: AllocationProblem, coupling_w_per_n2, h=None, em_on=None):
    """min loss + sum_i c_i (x_i + y_i)^2 under PLM's constraints, by daqp: (x, y, exitflag).

    ``coupling_w_per_n2``: c_i (the tyres' creep coefficients, or plm-weighted's utilisation
    weights q_i); ``h``: friction rows (default the problem's); ``em_on``: machines off have
    zero bounds. Solved in kN so that daqp's absolute tolerances mean something.
    """
    import daqp

    n = p.n_axles
    c = np.asarray(coupling_w_per_n2, dtype=float)
    h = p.friction_limit_n if h is None else np.asarray(h, dtype=float)
    on = np.ones(n, bool) if em_on is None else np.asarray(em_on, bool)
    s = 1e3
    H = np.zeros((2 * n, 2 * n))
    H[:n, :n] += np.diag(2 * p.em_loss_a_w_per_n2)
    H[n:, n:] += np.diag(2 * p.brake_loss_a_w_per_n2)
    for i in range(n):
        for a in (i, n + i):
            for b in (i, n + i):
                H[a, b] += 2 * c[i]
    H = H * s * s + 1e-9 * np.eye(2 * n)
    fvec = np.r_[p.em_loss_b_w_per_n, -p.axle_speed_mps] * s
    A = np.zeros((n + 1, 2 * n))
    for i in range(n):
        A[i, i] = A[i, n + i] = 1.0
    A[n, :] = 1.0
    f = p.force_request_n
    xmax = np.where(on, p.em_force_max_n, 0.0)
    xmin = np.where(on, p.em_force_min_n, 0.0)
    bu = np.r_[xmax, np.zeros(n), h, f] / s
    bl = np.r_[xmin, p.brake_force_min_n, -h, f] / s
    sense = np.zeros(3 * n + 1, dtype=np.int32)
    sense[-1] = 5
    sense[: 2 * n][bu[: 2 * n] <= bl[: 2 * n]] = 5
    sense[2 * n : 3 * n][h <= 0] = 5
    z, _, flag, _ = daqp.solve(H, fvec, A, bu, bl, sense)
    return z[:n] * s, z[n:] * s, flag


def daqp_plm(p: AllocationProblem, request_n: float, em_on=None, brake_on=None):
    """PLM optimum by the general QP solver daqp. Returns (x, y, exitflag).

    Fixed variables (lb = ub) are eliminated first. If daqp reports failure on a degenerate
    problem (request exactly at capability: more active constraints than variables), the
    request is moved inwards by 1e-10 of the deliverable range and solved again.
    """
    import daqp

    n = p.n_axles
    em_on = np.ones(n, bool) if em_on is None else np.asarray(em_on, bool)
    brake_on = np.ones(n, bool) if brake_on is None else np.asarray(brake_on, bool)
    lb = np.r_[np.where(em_on, p.em_force_min_n, 0.0), np.where(brake_on, p.brake_force_min_n, 0.0)]
    ub = np.r_[np.where(em_on, p.em_force_max_n, 0.0), np.zeros(n)]
    free = ub > lb
    s = 1e3  # kN scaling keeps daqp's absolute tolerances meaningful
    a = np.r_[p.em_loss_a_w_per_n2, p.brake_loss_a_w_per_n2] * s * s
    f = np.r_[p.em_loss_b_w_per_n, -p.axle_speed_mps] * s
    rows = np.zeros((n + 1, 2 * n))
    for i in range(n):
        rows[i, i] = 1.0
        rows[i, n + i] = 1.0
    # zero-friction axles have sum 0 (their row is an equality), so the total row covers only
    # the others - keeps the equality rows independent for daqp
    pos = p.friction_limit_n > 0.0
    rows[n, :] = np.r_[pos, pos].astype(float)
    full = np.zeros(2 * n)
    if not free.any():
        return full[:n], full[n:], 1
    idx = np.flatnonzero(free)
    H = np.diag(np.maximum(2.0 * a[idx], 1e-12))
    A = rows[:, idx]
    lo_r = float(np.maximum(lb[:n] + lb[n:], -p.friction_limit_n).sum())
    hi_r = float(np.minimum(ub[:n], p.friction_limit_n).sum())
    flag = -1
    for shrink in (0.0, 1e-10, 1e-8):
        req = request_n
        if shrink:
            mid = 0.5 * (lo_r + hi_r)
            req = request_n + shrink * (mid - request_n) / max(abs(mid - request_n), 1.0) * (
                hi_r - lo_r
            )
        bu = np.r_[ub[idx], p.friction_limit_n, req] / s
        bl = np.r_[lb[idx], -p.friction_limit_n, req] / s
        sense = np.zeros(idx.size + n + 1, dtype=np.int32)
        sense[-1] = 5
        sense[idx.size : idx.size + n][~pos] = 5  # zero friction: equality row
        keep = np.ones(sense.size, bool)
        if not np.any(A[n] != 0.0):
            keep[-1] = False  # no axle with friction left: the total is 0 by the rows
        Ak = A[keep[idx.size :]]
        z, _f, flag, _info = daqp.solve(
            H, f[idx], Ak, bu[keep], bl[keep], sense[keep], primal_tol=1e-12
        )
        if flag >= 1:
            break
    full[idx] = np.asarray(z) * s
    return full[:n], full[n:], flag


@st.composite
def problems(draw, topology=None):
    """Realistic random allocation problems across topologies, loads, speeds and mu."""
    topo = draw(st.sampled_from(sorted(TOPOLOGIES))) if topology is None else topology
    axles = TOPOLOGIES[topo]
    n = len(axles)
    load = draw(st.sampled_from(["light", "heavy"]))
    mass = MASS_KG[topo] * (0.55 if load == "light" else 1.0)
    mu = draw(st.sampled_from([0.05, 0.2, 0.4, 0.8, 1.0]) | st.floats(0.05, 1.0))
    speed = draw(st.sampled_from([0.0, 0.5, 5.0, 19.4, 30.6]) | st.floats(0.0, 31.0))
    lat_acc = draw(st.sampled_from([0.0, 0.0, 1.0, 2.0, 3.5]) | st.floats(0.0, 4.0))
    g = 9.81
    share = np.array([s for _, _, s in axles])
    share = share / share.sum()
    fz = mass * g * share * np.array(draw(st.lists(st.floats(0.7, 1.3), min_size=n, max_size=n)))
    fy = mass * lat_acc * share
    h = np.sqrt(np.maximum((mu * fz) ** 2 - fy**2, 0.0))
    fmin = np.zeros(n)
    fmax = np.zeros(n)
    a = np.zeros(n)
    b = np.zeros(n)
    c = np.zeros(n)
    off = np.zeros(n)
    for i, (has, pmsm, _) in enumerate(axles):
        if not has:
            continue
        declutched = draw(st.sampled_from([False] * 9 + [True]))
        if declutched:  # e.g. above max speed: no force, but idle losses
            fmin[i] = fmax[i] = 0.0
        else:
            fmax[i] = draw(st.floats(5e3, 90e3))
            fmin[i] = -fmax[i] * draw(st.floats(0.3, 1.2))
        a[i] = draw(st.floats(1e-7, 2e-5))
        b[i] = draw(st.floats(-0.05, 0.4))
        c[i] = draw(st.floats(0.0, 4000.0))
        off[i] = (
            c[i] * draw(st.floats(0.3, 1.0)) if pmsm else draw(st.sampled_from([0.0, 0.0, 50.0]))
        )
    bmin = -np.array(
        draw(
            st.lists(
                st.sampled_from([0.0, 60e3, 95e3]) | st.floats(1e3, 1.2e5), min_size=n, max_size=n
            )
        )
    )
    abrk = np.full(n, draw(st.sampled_from([1e-5, 1e-6, 1e-4])))
    p = AllocationProblem(
        em_force_min_n=fmin,
        em_force_max_n=fmax,
        em_loss_a_w_per_n2=a,
        em_loss_b_w_per_n=b,
        em_loss_c_w=c,
        em_loss_off_w=off,
        brake_force_min_n=bmin,
        brake_loss_a_w_per_n2=abrk,
        axle_speed_mps=np.full(n, speed),
        friction_limit_n=h,
        force_request_n=0.0,
        axle_fz_n=fz,
    )
    lo, hi = deliverable_range(p)
    kind = draw(
        st.sampled_from(["inside", "inside", "inside", "at-max", "at-min", "beyond", "zero"])
    )
    if kind == "inside":
        req = lo + (hi - lo) * draw(st.floats(0.0, 1.0))
    elif kind == "at-max":
        req = hi
    elif kind == "at-min":
        req = lo
    elif kind == "zero":
        req = 0.0
    else:  # regen or traction beyond what machines, brakes and friction allow
        req = draw(st.sampled_from([-1.0, 1.0])) * (
            max(abs(lo), abs(hi)) * draw(st.floats(1.01, 3.0)) + 1.0
        )
    p = p.with_request(req)
    labels = [f"topology {topo}", f"load {load}", f"request {kind}"]
    if req < float(np.sum(fmin)) and req >= lo:
        labels.append("regen beyond machine capability (brakes needed)")
    if mu <= 0.2 and lat_acc > 0:
        labels.append("low mu with lateral load")
    if np.any(h == 0.0):
        labels.append("zero friction limit on an axle")
    if np.any((fmin == fmax) & np.array([has for has, _, _ in axles])):
        labels.append("declutched machine (equal bounds)")
    return p, topo, tuple(labels)


def check_feasible(p: AllocationProblem, r, rel: float = REL) -> None:
    """Every bound and friction row holds to ``rel`` relative; no NaN."""
    x = r.em_force_n
    y = r.brake_force_n
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y))
    scale = np.maximum.reduce(
        [
            np.abs(p.em_force_min_n),
            p.em_force_max_n,
            -p.brake_force_min_n,
            p.friction_limit_n,
            np.ones(p.n_axles),
        ]
    )
    tol = rel * scale
    on = r.em_on
    lx = np.where(on, p.em_force_min_n, 0.0)
    ux = np.where(on, p.em_force_max_n, 0.0)
    assert np.all(x >= lx - tol), (x, lx)
    assert np.all(x <= ux + tol), (x, ux)
    assert np.all(y >= p.brake_force_min_n - tol), (y, p.brake_force_min_n)
    assert np.all(y <= tol), y
    assert np.all(np.abs(x + y) <= p.friction_limit_n + tol), (x + y, p.friction_limit_n)


# --------------------------------------------------------------------------- fake powertrain
class FakeDriveUnit:
    """Stand-in for ``axlewise.powertrain.DriveUnit`` with the agreed contract (tests only)."""

    def __init__(self, drive, wheel_radius_m):
        self.drive = drive
        self.r = wheel_radius_m

    def _motor_speed(self, v):
        return v / self.r * self.drive.gear_ratio

    def force_max_n(self, v):
        m = self.drive.machine
        w = self._motor_speed(v)
        if w > m.speed_max_radps:
            return 0.0
        torque = m.torque_max_nm if w <= m.speed_base_radps else m.power_max_w / w
        return torque * self.drive.gear_ratio * self.drive.efficiency / self.r

    def force_min_n(self, v):
        return -self.force_max_n(v)

    def loss_coefficients(self, v):
        p = self.drive.machine.power_max_w
        return 2e-6 * 300e3 / p, 0.02, 300.0 + 20.0 * v, 0.99

    def loss_off_w(self, v):
        m = self.drive.machine
        return (300.0 + 20.0 * v) * 0.8 if (m.kind == "pmsm" and not self.drive.clutch) else 0.0


def fake_drive_coefficients(tables, axle_index, axle_speed_mps):
    """Python stand-in for the compiled ``drive_coefficients`` (tables = list of FakeDriveUnit)."""
    du = tables[axle_index]
    a, b, c, _r2 = du.loss_coefficients(axle_speed_mps)
    return (
        du.force_min_n(axle_speed_mps),
        du.force_max_n(axle_speed_mps),
        a,
        b,
        c,
        du.loss_off_w(axle_speed_mps),
    )


def install_fake_powertrain(monkeypatch):
    """Put a fake ``axlewise.powertrain`` (DriveUnit only) into sys.modules for this test."""
    import sys
    import types

    mod = types.ModuleType("axlewise.powertrain")
    mod.DriveUnit = FakeDriveUnit
    mod.drive_coefficients = fake_drive_coefficients
    monkeypatch.setitem(sys.modules, "axlewise.powertrain", mod)
    return mod


def make_problem(**kw) -> AllocationProblem:
    """A two-axle problem with sensible defaults; keyword overrides per field."""
    base = dict(
        em_force_min_n=[-40e3, -50e3],
        em_force_max_n=[40e3, 60e3],
        em_loss_a_w_per_n2=[5e-6, 8e-6],
        em_loss_b_w_per_n=[0.05, 0.1],
        em_loss_c_w=[800.0, 1200.0],
        em_loss_off_w=[700.0, 0.0],
        brake_force_min_n=[-95e3, -95e3],
        brake_loss_a_w_per_n2=[1e-5, 1e-5],
        axle_speed_mps=[19.4, 19.4],
        friction_limit_n=[1e6, 1e6],
        force_request_n=12e3,
    )
    base.update(kw)
    return AllocationProblem(**base)
