"""Inversion test harness of thesis chapter 3 (Figs. 17-27, spec Sec. 8.2).

Ideal actuators (u = u_cmd, no limits), no reference model, no error controller: the
pseudo-control nu is a prescribed signal.  The algebraic loop of the allocation law is broken
by a one-sample memory of sample time h_s (the thesis' Simulink memory block):

    u_k = u_{k-1} + B^-1(x_k, u_{k-1}) [F_des,k - F(x_k, u_{k-1})]          (3.35)

and the plant is integrated with RK4 over [t_k, t_{k+1}] with u_k held.  The analytical
q-dot inversion solves for u_k from the state alone.  The off-axis input is held at trim
(A-11).

Elevator rate in the laws (option ``elevator_rate``).  Ideal actuators have no rate state.
``"implicit"`` (default) takes eta' as the rate of the sample's own increment,
(eta_k - eta_{k-1})/h_s (and eta'' likewise), and solves law + allocation for that increment
(secant iteration; one step for the laws affine in eta').  ``"none"`` sets the eta' and eta''
terms of (3.58), (3.66), (3.73) to zero, so the direct elevator lift shows up as inversion
error.  ``"difference"`` uses the previous samples' backward difference: the memory loop then
has the gain I_yy L_eta / (B_eta m V h_s) on the elevator increment, unstable for h_s below
~0.015 s at the default trim (:func:`rate_feedthrough_gain`).

Inversion error e_k = nu_k - y^(r)_k with the *true* plant derivative.  For q1/V1/theta2
that is q'(x_k, u_k) / V'(x_k, u_k) of the plant.  Where the output derivative one level
below depends directly on the held input (alpha' and gamma' through the elevator lift, n_z
itself), the derivative achieved over the sample is the finite difference of that exact
plant quantity just before consecutive sample instants, F^-_k = F(x_k, u_{k-1}):
alpha2: (alpha'^-_{k+1} - alpha'^-_k)/h_s; gamma3: second difference of gamma'^-; nz2: second
difference of n_z^-.  It includes the jump caused by the input step at t_k, exactly as the
laws' eta' term assumes.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from ..errors import UsageError
from ..fcs import codes as C
from ..fcs.inversion import loop_law, qdot_allocation, qdot_analytical
from ..fcs.loops import loop
from ..plant import aerodynamics as A
from ..plant import aircraft as AC
from ..plant import envelope as E
from ..plant.aircraft import F16
from ..plant.trim import trim
from .options import check_inversion_options, onboard_model
from .rk4 import STAGE_C, combine, stage_state
from .result import COMPLETED, STOPPED, SimulationResult
from .signals import Signal

SUPPORTED = ("q1", "V1", "theta2", "alpha2", "gamma3", "nz2")
(J_T, J_NU, J_V, J_ALPHA, J_Q, J_THETA, J_H, J_GAMMA, J_NZ, J_DE, J_DTH,
 J_QDOT, J_VDOT, J_ADOT_M, J_GDOT_M, J_NZ_M, J_FLAG) = range(17)
N_J = 17
RATE_MODES = {"implicit": 0, "none": 1, "difference": 2}
RATE_IMPLICIT, RATE_NONE, RATE_DIFFERENCE = 0, 1, 2


@njit
def _rk4_plant(x, eta, dth, h, p, tabs, eng, surface, work, kk, tmp):
    """One RK4 step of the plant alone with the inputs held (the memory-block sample).

    ``kk[0]`` holds the derivative at ``x`` already (the caller evaluated it for its log).
    """
    for stage in range(3):
        stage_state(x, kk[stage], STAGE_C[stage], h, tmp)
        st, bad = AC.state_derivative(tmp, eta, dth, p, tabs, eng, surface, work, kk[stage + 1])
        if st != E.OK:
            return st, bad
    if not combine(x, kk, h):
        return E.NOT_FINITE, math.nan
    return E.OK, 0.0


@njit
def run_inversion_test(code, x0, u0, nu, hs, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode, method, rate_mode,
                       log, status):
    """Memory-block inversion loop; returns the index of the last valid log row.

    ``mode``: derivative mode (and value surface) of the on-board model; ``plant_mode``: the
    surface the plant flies (0 multilinear, ``aerodynamics.SMOOTH``).
    """
    n = nu.shape[0]
    x = x0.copy()
    q_ob, q_pl = np.zeros(AC.N_Q), np.zeros(AC.N_Q)
    work = np.zeros(AC.N_Q)
    kk, tmp = np.empty((4, 6)), np.empty(6)
    eta_1, eta_2, eta_3 = u0[0], u0[0], u0[0]  # eta_{k-1}, eta_{k-2}, eta_{k-3}
    dth_1 = u0[1]
    for k in range(n):
        eta_rate, eta_acc = 0.0, 0.0
        if rate_mode == RATE_DIFFERENCE:
            eta_rate = (eta_1 - eta_2) / hs
            eta_acc = (eta_1 - 2.0 * eta_2 + eta_3) / (hs * hs)
        st, bad = AC.evaluate(x, eta_1, dth_1, eta_rate, p_ob, tabs_ob, eng, True, mode, q_ob)
        if st != E.OK:
            status[0], status[1], status[2] = st, bad, k * hs
            return k - 1
        ok = True
        eta_k, dth_k = eta_1, dth_1
        if code == C.V1:
            dth_k = loop_law(code, nu[k], q_ob, p_ob, 0.0, False)
        elif rate_mode == RATE_IMPLICIT and method == C.ALLOCATION:
            # solve r(d) = eta_cmd(rate = d/hs) - eta_{k-1} - d = 0 by secant iteration
            d_prev = eta_1 - eta_2
            da, ra = 0.0, 0.0
            db, rb = 0.0, 0.0
            for it in range(8):
                d = 0.0 if it == 0 else (d_prev if it == 1 else db - rb * (db - da) / (rb - ra))
                if it > 0:  # d = 0: q_ob is the evaluation above (eta_rate 0)
                    st, bad = AC.evaluate(x, eta_1, dth_1, d / hs, p_ob, tabs_ob, eng, True, mode, q_ob)
                    if st != E.OK:
                        break
                out = loop_law(code, nu[k], q_ob, p_ob, (d - d_prev) / (hs * hs), False)
                e_cmd, ok = qdot_allocation(out, q_ob, p_ob)
                r = e_cmd - eta_1 - d
                da, ra, db, rb = db, rb, d, r
                eta_k = e_cmd
                if it >= 1 and (abs(r) <= 1e-15 + 1e-13 * abs(d) or rb == ra):
                    break
            if st != E.OK:
                status[0], status[1], status[2] = st, bad, k * hs
                return k - 1
        else:
            out = loop_law(code, nu[k], q_ob, p_ob, eta_acc, False)
            if method == C.ANALYTICAL:
                eta_k, ok = qdot_analytical(out, q_ob, p_ob, tabs_ob)
            else:
                eta_k, ok = qdot_allocation(out, q_ob, p_ob)
        # plant quantities just before (u_{k-1}) and after (u_k) the input update at t_k
        st, bad = AC.evaluate(x, eta_1, dth_1, 0.0, p_pl, tabs_pl, eng, False, plant_mode, q_pl)
        if st != E.OK:
            status[0], status[1], status[2] = st, bad, k * hs
            return k - 1
        row = log[k]
        row[J_ADOT_M], row[J_GDOT_M], row[J_NZ_M] = q_pl[AC.Q_ADOT], q_pl[AC.Q_GDOT], q_pl[AC.Q_NZ]
        st, bad = AC.state_derivative(x, eta_k, dth_k, p_pl, tabs_pl, eng, plant_mode, q_pl, kk[0])  # RK4 stage 1
        if st != E.OK:
            status[0], status[1], status[2] = st, bad, k * hs
            return k - 1
        row[J_T], row[J_NU] = k * hs, nu[k]
        row[J_V], row[J_ALPHA], row[J_Q], row[J_THETA], row[J_H] = x[0], x[1], x[2], x[3], x[5]
        row[J_GAMMA], row[J_NZ], row[J_DE], row[J_DTH] = q_pl[AC.Q_GAMMA], q_pl[AC.Q_NZ], eta_k, dth_k
        row[J_QDOT], row[J_VDOT] = q_pl[AC.Q_QDOT], q_pl[AC.Q_VDOT]
        row[J_FLAG] = 0.0 if ok else 1.0
        st, bad = _rk4_plant(x, eta_k, dth_k, hs, p_pl, tabs_pl, eng, plant_mode, work, kk, tmp)
        if st != E.OK:
            status[0], status[1], status[2] = st, bad, (k + 1) * hs
            return k
        eta_3, eta_2, eta_1, dth_1 = eta_2, eta_1, eta_k, dth_k
    return n - 1


def _achieved(loop_id: str, rows: np.ndarray, hs: float) -> np.ndarray:
    """True y^(r) per sample (see the module docstring); NaN where it is not defined."""
    n = rows.shape[0]
    out = np.full(n, np.nan)
    if loop_id in ("q1", "theta2"):
        return rows[:, J_QDOT].copy()
    if loop_id == "V1":
        return rows[:, J_VDOT].copy()
    col, order = {"alpha2": (J_ADOT_M, 1), "gamma3": (J_GDOT_M, 2), "nz2": (J_NZ_M, 2)}[loop_id]
    f = rows[:, col]
    if order == 1:
        out[:-1] = np.diff(f) / hs
    else:
        out[1:-1] = (f[2:] - 2.0 * f[1:-1] + f[:-2]) / hs**2
    return out


def inversion_test(loop_id: str, nu: Signal, *, sample_time: float, duration: float,
                   method: str = "allocation", derivative_mode: str = "gradient", speed: float = 150.0,
                   altitude: float = 5000.0, elevator_rate: str = "implicit", plant: F16 | None = None,
                   onboard: F16 | None = None, lift_damping: bool = False,
                   elevator_acceleration_lift: bool = True) -> SimulationResult:
    """Run the chapter-3 inversion test of ``loop_id`` with prescribed pseudo-control ``nu``.

    Signals: ``t, nu, achieved, error (= nu - achieved), V, alpha, q, theta, h, gamma, nz,
    de, dth, inversion_flag``.  ``method``: ``allocation`` | ``analytical`` (q-dot loops only,
    multilinear on-board tables).  ``derivative_mode``: ``gradient`` | ``exact`` | ``smooth``
    (on-board model on the spline surface).  ``plant``: the flown aircraft, e.g.
    ``F16(surface="smooth")``; the "true" derivative is that of the plant's own surface.
    ``lift_damping``, ``elevator_acceleration_lift``: on-board options as in
    :func:`f16verify.sim.simulate` (the latter: gamma3/nz2 laws neglect L_eta eta'').
    """
    if loop_id not in SUPPORTED:
        loop(loop_id)
        raise UsageError(f"the inversion test runs loops that end in an actuator command: {', '.join(SUPPORTED)} "
                         f"(cascaded loops are exact by construction, REQ-NDI-09); got {loop_id!r}")
    check_inversion_options(derivative_mode, method)
    if method == "analytical" and loop_id == "V1":
        raise UsageError("the analytical inversion exists for the elevator (q-dot) path only")
    if elevator_rate not in RATE_MODES:
        raise UsageError(f"elevator_rate must be one of {', '.join(RATE_MODES)}")
    plant, onboard = onboard_model(plant, onboard, lift_damping, elevator_acceleration_lift)
    tp = trim(plant, speed, altitude)
    n = int(round(duration / sample_time)) + 1
    t = np.arange(n) * sample_time
    log = np.zeros((n, N_J))
    status = np.zeros(3)
    last = run_inversion_test(C.CODE[loop_id], tp.state, tp.controls, np.asarray(nu(t), float), sample_time,
                              plant.params, plant.tables, onboard.params, onboard.tables, plant.engine,
                              A.DERIVATIVE_MODES[derivative_mode], plant.surface_mode, C.INVERSION_METHODS[method],
                              RATE_MODES[elevator_rate], log, status)
    rows = log[: last + 1]
    names = {"t": J_T, "nu": J_NU, "V": J_V, "alpha": J_ALPHA, "q": J_Q, "theta": J_THETA, "h": J_H,
             "gamma": J_GAMMA, "nz": J_NZ, "de": J_DE, "dth": J_DTH, "inversion_flag": J_FLAG}
    sig = {k: rows[:, c].copy() for k, c in names.items()}
    sig["achieved"] = _achieved(loop_id, rows, sample_time)
    sig["error"] = sig["nu"] - sig["achieved"]
    meta = {"loop": loop_id, "sample_time": sample_time, "method": method, "derivative_mode": derivative_mode,
            "elevator_rate": elevator_rate, "lift_damping": lift_damping, "plant_surface": plant.surface,
            "elevator_acceleration_lift": elevator_acceleration_lift, "trim": tp}
    if int(status[0]) != E.OK:
        return SimulationResult(sig, STOPPED, f"stopped at t = {status[2]:.4f} s: " + E.describe(int(status[0]), status[1]),
                                float(status[2]), meta)
    return SimulationResult(sig, COMPLETED, "", None, meta)


def rate_feedthrough_gain(aircraft: F16, sample_time: float, speed: float = 150.0, altitude: float = 5000.0) -> float:
    """Loop gain I_yy L_eta / (B_eta m V h_s) of the memory loop when eta' is a backward difference.

    |gain| > 1 means the ``elevator_rate="difference"`` harness diverges.
    """
    tp = trim(aircraft, speed, altitude)
    q = aircraft.quantities(tp.state, tp.controls, 0.0, "gradient")
    c = aircraft.constants
    return float(c.iyy * q[AC.Q_LETA] / (q[AC.Q_BETA] * c.mass * speed * sample_time))
