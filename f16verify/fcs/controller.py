"""The flight control system of one integration stage (thesis Figs. 28-36, spec Sec. 6, 8.1).

Per loop slot (outermost elevator loop, its inner loop, the velocity loop):

1. reference model of order r (4.1): nu_RM = a0 (y_cmd - y_RM) - a1 y_RM' - a2 y_RM'';
2. error controller (4.9): nu = nu_RM + sum_j kp_j e^(j) + sum_j ki_j integral(e^(j)),
   e = y_RM - y.  RD-1: kp = (Kp), ki = (Ki) (4.24).  RD-2 (4.35): kp = (Kp2, Kp1) and the
   integrator on e' (default, R-15) or on e (Fig. 40 variant).  RD-3 (4.42): integrators on
   e'' (K_I1) and e' (K_I2);
3. inversion (:mod:`.inversion`): the command of the next inner loop, the q-dot demand or
   the throttle command;
4. pseudo-control hedging (4.18)-(4.19): nu_h = nu - nu_hat and the RM's highest derivative
   becomes nu_RM - nu_h when PCH is on (Fig. 30).

Signal order (no algebraic loop): nu depends on RM/integrator states and measurements, nu_hat
on plant and actuator states only.
"""
from __future__ import annotations

from .._jit import njit
from . import codes as C
from .inversion import loop_law, qdot_allocation, qdot_analytical
from .onboard import achieved_pseudo_control, measured_outputs

# per-slot values written for logging
SL_CMD, SL_RM, SL_RM1, SL_RM2, SL_NURM, SL_NU, SL_NUHAT, SL_NUH, SL_E, SL_OUT = range(10)
N_SLOT_LOG = 10


@njit
def produces_qdot(code):
    return code == C.Q1 or code == C.THETA2 or code == C.ALPHA2 or code == C.GAMMA3 or code == C.NZ2


@njit
def controller_stage(xc, ext_cmd, lp, q, p, tabs, inv_method, eta_ddot, hold_eta, hold_dth, y, dxc, slog):
    """Evaluate all active loops; write controller-state derivatives into ``dxc``.

    Returns ``(eta_cmd, throttle_cmd, ok)``; ``ok`` is False when the q-dot inversion
    could not invert B_eta (the measured position is then commanded).
    """
    eta_cmd, dth_cmd, ok = hold_eta, hold_dth, True
    handed = 0.0  # command handed from an outer loop to its inner loop
    for s in range(C.N_SLOTS):
        base = s * C.N_CTRL_PER_SLOT
        code = int(lp[s, C.LP_CODE])
        if code < 0:
            for j in range(C.N_CTRL_PER_SLOT):
                dxc[base + j] = 0.0
            continue
        r = int(lp[s, C.LP_ORDER])
        y_cmd = ext_cmd[s] if lp[s, C.LP_CMD_FROM] < 0.0 else handed
        nu_rm = lp[s, C.LP_A0] * (y_cmd - xc[base])
        if r >= 2:
            nu_rm -= lp[s, C.LP_A1] * xc[base + 1]
        if r >= 3:
            nu_rm -= lp[s, C.LP_A2] * xc[base + 2]
        measured_outputs(code, q, y)
        nu = nu_rm
        for j in range(3):
            if j < r:
                e_j = xc[base + j] - y[j]
                nu += lp[s, C.LP_KP0 + j] * e_j + lp[s, C.LP_KI0 + j] * xc[base + 3 + j]
                dxc[base + 3 + j] = e_j
            else:
                dxc[base + 3 + j] = 0.0
        out = loop_law(code, nu, q, p, eta_ddot, lp[s, C.LP_NZ1_THESIS] > 0.5)
        nu_hat = achieved_pseudo_control(code, q, p, eta_ddot)
        nu_h = nu - nu_hat
        for j in range(3):
            if j < r - 1:
                dxc[base + j] = xc[base + j + 1]
            elif j == r - 1:
                dxc[base + j] = nu_rm - nu_h if lp[s, C.LP_PCH] > 0.5 else nu_rm
            else:
                dxc[base + j] = 0.0
        if code == C.V1:
            dth_cmd = out
        elif produces_qdot(code):
            if inv_method == C.ANALYTICAL:
                eta_cmd, ok_s = qdot_analytical(out, q, p, tabs)
            else:
                eta_cmd, ok_s = qdot_allocation(out, q, p)
            ok = ok and ok_s
        else:
            handed = out
        slog[s, SL_CMD] = y_cmd
        slog[s, SL_RM] = xc[base]
        slog[s, SL_RM1] = xc[base + 1] if r >= 2 else nu_rm - (nu_h if lp[s, C.LP_PCH] > 0.5 else 0.0)
        slog[s, SL_RM2] = xc[base + 2] if r >= 3 else (dxc[base + 1] if r == 2 else 0.0)
        slog[s, SL_NURM] = nu_rm
        slog[s, SL_NU] = nu
        slog[s, SL_NUHAT] = nu_hat
        slog[s, SL_NUH] = nu_h
        slog[s, SL_E] = xc[base] - y[0]
        slog[s, SL_OUT] = out
    return eta_cmd, dth_cmd, ok
