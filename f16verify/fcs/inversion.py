"""Inversion laws of the eleven loops (thesis §3.2, spec Sec. 5) and the shared q-dot inversion.

Each law turns the loop's pseudo-control nu into the input it produces (Sec. 5.2):
a q command (theta1, alpha1, gamma2, nz1 -> q1), an alpha command (gamma1 -> alpha2),
a q-dot demand (q1, theta2, alpha2, gamma3, nz2 -> :func:`qdot_inversion`) or a throttle
command (V1).  Every quantity comes from the on-board model vector ``q`` (Sec. 5.3).
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import njit
from ..plant import aerodynamics as A
from ..plant import aircraft as AC
from . import codes as C
from .onboard import gamma3_terms

_ELEVATOR_SEGMENTS = np.array([-25.0, -10.0, 0.0, 10.0, 15.0, 20.0, 25.0])  # DH1 u DH3 [deg]
_RAD = math.pi / 180.0


@njit
def loop_law(code, nu, q, p, eta_ddot, nz1_thesis_denominator):
    """Output of the loop's inversion for pseudo-control ``nu``.

    q1, theta2: the q-dot demand itself (3.39), (3.47); V1: throttle command (3.44).
    """
    m, g = p[AC.P_MASS], p[AC.P_G]
    v, alpha = q[AC.Q_V], q[AC.Q_ALPHA]
    gam = q[AC.Q_GAMMA]
    if code == C.Q1 or code == C.THETA2:
        return nu
    if code == C.V1:  # (3.42)-(3.44)
        demand = m * nu - q[AC.Q_SFX]
        slope = q[AC.Q_DT_HI] if demand > 0.0 else q[AC.Q_DT_LO]
        return q[AC.Q_DTH] + demand / (slope * math.cos(alpha))
    if code == C.THETA1:  # (3.46)
        return nu
    if code == C.ALPHA1:  # (3.50)
        return nu - q[AC.Q_SFZ] / (m * v)
    two_l_sfz = q[AC.Q_VDOT] / v * (2.0 * q[AC.Q_L] + q[AC.Q_SFZ])
    eta_term = q[AC.Q_ETADOT] * q[AC.Q_LETA]
    # lift damping L_q q' (zero unless the on-board option keeps it): the q-dot of the
    # measurement in the q-commanding laws, an unknown on both sides in alpha2
    damp = q[AC.Q_LQ] * q[AC.Q_QDOT]
    if code == C.ALPHA2:
        if p[AC.P_LIFT_DAMPING] > 0.5:  # alpha'' = c q' + rest, c = 1 - L_q/(mV)
            c = 1.0 - q[AC.Q_LQ] / (m * v)
            return (nu - (q[AC.Q_ADDOT] - c * q[AC.Q_QDOT])) / c
        # (3.58), R-09
        return nu + (q[AC.Q_ADOT] * q[AC.Q_KALPHA] + two_l_sfz + eta_term
                     + q[AC.Q_GDOT] * m * g * math.sin(gam)) / (m * v)
    if code == C.GAMMA1:  # (3.62), R-11
        return alpha + (nu * m * v - (q[AC.Q_L] + q[AC.Q_T] * math.sin(alpha) - m * g * math.cos(gam))) / q[AC.Q_KALPHA]
    if code == C.GAMMA2:  # (3.66)
        return (nu * m * v + q[AC.Q_GDOT] * (q[AC.Q_LA_PART] + q[AC.Q_SFX]) - eta_term - two_l_sfz - damp) / q[AC.Q_KALPHA]
    if code == C.NZ1:  # (3.77), R-13; option: the printed denominator K_alpha - T cos(alpha)
        k = q[AC.Q_KALPHA]
        if nz1_thesis_denominator:
            k -= q[AC.Q_T] * math.cos(alpha)
        return (m * g * nu + q[AC.Q_GDOT] * (q[AC.Q_LA_PART] + m * g * math.sin(gam)) - two_l_sfz - eta_term - damp) / k
    if code == C.NZ2:  # R-14: equivalent gamma''' demand, then the gamma3 law
        nu = g / v * (nu - q[AC.Q_GDDOT] * (2.0 * q[AC.Q_VDOT] / g - math.sin(gam))
                      + q[AC.Q_GDOT] ** 2 * math.cos(gam))
    # GAMMA3 (re-derived law of Sec. 5.4.9, R-12): alpha'' demand, then q' = alpha'' + gamma''
    # the on-board option elevator_acceleration_lift off drops L_eta eta'': inverting it would cancel
    # the non-minimum-phase zero of gamma/eta (beyond the thesis, see AircraftConstants)
    acc = p[AC.P_ETA_ACC_LIFT] > 0.5
    return (m * v * nu - gamma3_terms(q, p, eta_ddot, acc)) / q[AC.Q_KALPHA] + q[AC.Q_GDDOT]


@njit
def qdot_allocation(nu_qdot, q, p):
    """Elevator command of the control-allocation q-dot inversion (3.38)-(3.40).

    Returns ``(eta_cmd, ok)``; ``ok`` is False when |B_eta| is too small to invert, in
    which case the measured position is returned (the caller holds and flags).
    """
    b = q[AC.Q_BETA]
    if not abs(b) > 1.0:  # N m/rad; trim values are ~1e5-1e6
        return q[AC.Q_ETA], False
    return q[AC.Q_ETA] + (p[AC.P_IYY] * nu_qdot - q[AC.Q_SM]) / b, True


@njit
def _cm_at(tabs, alpha_deg, eta_deg, qhat, cg_arm, use_eta_el, scratch):
    A.coefficients_kernel(tabs.tab, tabs.grid, tabs.smooth, alpha_deg, eta_deg, qhat, cg_arm, use_eta_el, False, 0,
                          scratch)
    return scratch[A.CM]


@njit
def qdot_analytical(nu_qdot, q, p, tabs):
    """"Analytical" q-dot inversion (§3.2.1, test only): solve M(x, eta) + T z_TP = I_yy nu exactly.

    On every elevator segment of DH1 u DH3 the tabulated C_m is at most quadratic in eta
    (eta_el times a linear table), so the root is found in closed form on the segment where
    the residual changes sign.  Outside the tabulated range the nearest end is returned with
    ``ok = False`` (spec 5.4.1).
    """
    scratch = np.empty(A.N_COEF)
    qbar_sc = q[AC.Q_QBAR] * p[AC.P_S] * p[AC.P_CBAR]
    target = (p[AC.P_IYY] * nu_qdot - q[AC.Q_T] * p[AC.P_ZTP]) / qbar_sc
    a_deg = q[AC.Q_ALPHA] / _RAD
    qhat, arm, use_el = q[AC.Q_QHAT], p[AC.P_CG_ARM], p[AC.P_ETA_EL] > 0.5
    segs = _ELEVATOR_SEGMENTS
    f_lo = _cm_at(tabs, a_deg, segs[0], qhat, arm, use_el, scratch) - target
    best_eta, best_f = segs[0], abs(f_lo)
    for k in range(segs.shape[0] - 1):
        e0, e1 = segs[k], segs[k + 1]
        f_hi = _cm_at(tabs, a_deg, e1, qhat, arm, use_el, scratch) - target
        if abs(f_hi) < best_f:
            best_eta, best_f = e1, abs(f_hi)
        if f_lo == 0.0:
            return e0 * _RAD, True
        if f_lo * f_hi <= 0.0:
            em = 0.5 * (e0 + e1)
            f_m = _cm_at(tabs, a_deg, em, qhat, arm, use_el, scratch) - target
            hseg = e1 - e0
            # f(s) = c0 + c1 s + c2 s^2 on s = eta - e0 through (0, f_lo), (h/2, f_m), (h, f_hi)
            c0 = f_lo
            c2 = 2.0 * (f_hi - 2.0 * f_m + f_lo) / (hseg * hseg)
            c1 = (f_hi - f_lo) / hseg - c2 * hseg
            if abs(c2) * hseg < 1e-12 * (abs(c1) + 1e-300):
                s = -c0 / c1
            else:
                disc = math.sqrt(max(c1 * c1 - 4.0 * c2 * c0, 0.0))
                # numerically stable roots; take the one inside the segment
                qq = -0.5 * (c1 + math.copysign(disc, c1))
                r1 = qq / c2
                r2 = c0 / qq if qq != 0.0 else r1
                s = r1 if -1e-9 <= r1 <= hseg + 1e-9 else r2
            return (e0 + min(max(s, 0.0), hseg)) * _RAD, True
        f_lo = f_hi
    return best_eta * _RAD, False
