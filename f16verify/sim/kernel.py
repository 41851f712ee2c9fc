"""Compiled fixed-step RK4 over plant + actuators + flight control system (A-10, spec Sec. 8.1).

Full state: ``[V, alpha, q, theta, x_e, h | eta, eta_rate, dth, dth_rate | controller]``.
The controller is a continuous-time system evaluated at every RK4 stage (A-10), in the
order of spec Sec. 8.1: sensor block (on-board model) -> loops outermost to innermost ->
hedge and RM/integrator derivatives -> actuators -> plant.  After each step the actuator
clamps of :mod:`f16verify.plant.actuators` apply.  Logged values at t_k are those of the
first stage of step k (i.e. of the state at t_k).
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from ..fcs import codes as C
from ..fcs.controller import N_SLOT_LOG, controller_stage
from ..plant import aircraft as AC
from ..plant import envelope as E
from ..plant.actuators import A_UMAX, A_UMIN, actuator_clamp, actuator_derivative, effective_rate
from .rk4 import STAGE_C, combine, stage_state

I_ETA, I_ETA_RATE, I_DTH, I_DTH_RATE = 6, 7, 8, 9
I_CTRL = 10
N_X = I_CTRL + C.N_SLOTS * C.N_CTRL_PER_SLOT

(L_T, L_V, L_ALPHA, L_Q, L_THETA, L_XE, L_H, L_GAMMA, L_NZ, L_MACH, L_QBAR,
 L_DE, L_DE_DOT, L_DE_CMD, L_DTH, L_DTH_DOT, L_DTH_CMD, L_THRUST,
 L_VDOT, L_ADOT, L_QDOT, L_GDOT, L_FLAG) = range(23)
L_SLOTS = 23
N_LOG = L_SLOTS + C.N_SLOTS * N_SLOT_LOG

# status vector: code, offending value, time, flag count
S_CODE, S_VALUE, S_TIME, S_ALLOC_FLAGS = range(4)


@njit
def _clamp(u, p):
    return min(max(u, p[A_UMIN]), p[A_UMAX])


@njit
def closed_loop_derivative(xs, ext_cmd, lp, act_e, act_t, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode,
                           inv_method, hold, eta_cmd_prev, qv_ob, qv_pl, y, slog, dx):
    """dX/dt of the whole closed loop.  Returns ``(status, value, eta_cmd, dth_cmd, ok)``.

    ``mode``: derivative mode (and value surface) of the on-board model; ``plant_mode``: the
    value surface the plant flies (0 multilinear, ``aerodynamics.SMOOTH``).
    """
    eta = _clamp(xs[I_ETA], act_e)
    dth = _clamp(xs[I_DTH], act_t)
    eta_rate = effective_rate(eta, xs[I_ETA_RATE], act_e)
    plant_x = xs[:AC.N_STATE]
    # (1) sensor block: on-board model with measured states and actual actuator outputs
    st, bad = AC.evaluate(plant_x, eta, dth, eta_rate, p_ob, tabs_ob, eng, True, mode, qv_ob)
    if st != E.OK:
        return st, bad, 0.0, 0.0, True
    _, eta_acc = actuator_derivative(eta, xs[I_ETA_RATE], eta_cmd_prev, act_e)
    # (2)-(3) loops, hedge, reference models, integrators
    eta_cmd, dth_cmd, ok = controller_stage(xs[I_CTRL:], ext_cmd, lp, qv_ob, p_ob, tabs_ob, inv_method, eta_acc,
                                            hold[0], hold[1], y, dx[I_CTRL:], slog)
    # (4) actuators
    dx[I_ETA], dx[I_ETA_RATE] = actuator_derivative(eta, xs[I_ETA_RATE], eta_cmd, act_e)
    dx[I_DTH], dx[I_DTH_RATE] = actuator_derivative(dth, xs[I_DTH_RATE], dth_cmd, act_t)
    # (5) plant ("truth"): equations of motion (2.34)-(2.39)
    st, bad = AC.evaluate(plant_x, eta, dth, eta_rate, p_pl, tabs_pl, eng, False, plant_mode, qv_pl)
    if st != E.OK:
        return st, bad, eta_cmd, dth_cmd, ok
    AC.equations_of_motion(plant_x, qv_pl, dx)
    return E.OK, 0.0, eta_cmd, dth_cmd, ok


@njit
def _log_row(row, t, xs, qv_pl, eta_cmd, dth_cmd, act_e, act_t, ok, slog):
    row[L_T] = t
    row[L_V], row[L_ALPHA], row[L_Q], row[L_THETA] = xs[0], xs[1], xs[2], xs[3]
    row[L_XE], row[L_H] = xs[4], xs[5]
    row[L_GAMMA], row[L_NZ], row[L_MACH], row[L_QBAR] = qv_pl[AC.Q_GAMMA], qv_pl[AC.Q_NZ], qv_pl[AC.Q_MACH], qv_pl[AC.Q_QBAR]
    row[L_DE] = xs[I_ETA]
    row[L_DE_DOT] = effective_rate(xs[I_ETA], xs[I_ETA_RATE], act_e)
    row[L_DE_CMD] = eta_cmd
    row[L_DTH] = xs[I_DTH]
    row[L_DTH_DOT] = effective_rate(xs[I_DTH], xs[I_DTH_RATE], act_t)
    row[L_DTH_CMD] = dth_cmd
    row[L_THRUST] = qv_pl[AC.Q_T]
    row[L_VDOT], row[L_ADOT], row[L_QDOT], row[L_GDOT] = qv_pl[AC.Q_VDOT], qv_pl[AC.Q_ADOT], qv_pl[AC.Q_QDOT], qv_pl[AC.Q_GDOT]
    row[L_FLAG] = 0.0 if ok else 1.0
    for s in range(slog.shape[0]):
        for k in range(slog.shape[1]):
            row[L_SLOTS + s * N_SLOT_LOG + k] = slog[s, k]


@njit
def run_closed_loop(x0, n_steps, dt, cmds, lp, act_e, act_t, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode,
                    inv_method, hold, log, status):
    """Integrate ``n_steps`` RK4 steps; ``cmds[k, stage, slot]`` holds the external commands at
    t_k, t_k + dt/2 and t_k + dt.  Returns the number of completed steps (the run stops at
    the first envelope violation or non-finite value, with the reason in ``status``).
    """
    nx = x0.shape[0]
    xs = x0.copy()
    kk = np.empty((4, nx))  # the four stage derivatives
    tmp = np.empty(nx)
    qv_ob, qv_pl = np.zeros(AC.N_Q), np.zeros(AC.N_Q)
    y = np.zeros(3)
    slog = np.zeros((C.N_SLOTS, N_SLOT_LOG))
    dummy = np.zeros((C.N_SLOTS, N_SLOT_LOG))
    eta_prev = hold[0]
    status[S_CODE], status[S_ALLOC_FLAGS] = 0.0, 0.0
    for k in range(n_steps + 1):
        t = k * dt
        st, bad, eta_cmd, dth_cmd, ok = closed_loop_derivative(
            xs, cmds[k, 0], lp, act_e, act_t, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode, inv_method, hold,
            eta_prev, qv_ob, qv_pl, y, slog, kk[0])
        if st != E.OK:
            status[S_CODE], status[S_VALUE], status[S_TIME] = st, bad, t
            return k - 1
        _log_row(log[k], t, xs, qv_pl, eta_cmd, dth_cmd, act_e, act_t, ok, slog)
        if not ok:
            status[S_ALLOC_FLAGS] += 1.0
        if k == n_steps:
            break
        eta_prev = eta_cmd
        for stage in range(3):  # stages 2-4; commands at t_k + dt/2 (twice) and t_k + dt
            stage_state(xs, kk[stage], STAGE_C[stage], dt, tmp)
            st, bad, eta_prev, _, _ = closed_loop_derivative(
                tmp, cmds[k, 1 if stage < 2 else 2], lp, act_e, act_t, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode,
                plant_mode, inv_method, hold, eta_prev, qv_ob, qv_pl, y, dummy, kk[stage + 1])
            if st != E.OK:
                status[S_CODE], status[S_VALUE], status[S_TIME] = st, bad, t + dt
                return k
        if not combine(xs, kk, dt):
            status[S_CODE], status[S_VALUE], status[S_TIME] = E.NOT_FINITE, math.nan, t + dt
            return k
        xs[I_ETA], xs[I_ETA_RATE] = actuator_clamp(xs[I_ETA], xs[I_ETA_RATE], act_e)
        xs[I_DTH], xs[I_DTH_RATE] = actuator_clamp(xs[I_DTH], xs[I_DTH_RATE], act_t)
    return n_steps
