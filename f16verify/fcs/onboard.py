"""Outputs, their derivatives and the achieved pseudo-control nu_hat per loop (spec Sec. 5.5).

All quantities come from the on-board model's quantity vector (``plant.aircraft.evaluate``
with derivatives), evaluated with the measured state and the actual actuator positions and
rates (R-21): with PCH the hedge is nu - nu_hat (4.18).
"""
from __future__ import annotations

import math

from .._jit import njit
from ..plant import aircraft as AC
from . import codes as C


@njit
def measured_outputs(code, q, y):
    """y[j] = j-th time derivative of the loop output, j < relative degree."""
    if code == C.Q1:
        y[0] = q[AC.Q_Q]
    elif code == C.V1:
        y[0] = q[AC.Q_V]
    elif code == C.THETA1 or code == C.THETA2:
        y[0], y[1] = q[AC.Q_THETA], q[AC.Q_Q]
    elif code == C.ALPHA1 or code == C.ALPHA2:
        y[0], y[1] = q[AC.Q_ALPHA], q[AC.Q_ADOT]
    elif code == C.GAMMA1 or code == C.GAMMA2 or code == C.GAMMA3:
        y[0], y[1], y[2] = q[AC.Q_GAMMA], q[AC.Q_GDOT], q[AC.Q_GDDOT]
    else:  # NZ1, NZ2
        y[0], y[1] = q[AC.Q_NZ], q[AC.Q_NZDOT]


@njit
def gamma3_terms(q, p, eta_ddot, with_acc_lift=True):
    """The part of m V gamma''' that does not multiply alpha'' (3.67)-(3.69), V'' neglected.

    m V gamma''' = K_alpha alpha'' + terms, with
    terms = (L_aa - T sin a) a'^2 + L_VV V'^2 + L_ee e'^2 + L_e e'' + m g cos(g) g'^2
            + m g sin(g) g'' + (2 V'/V) SFz' - (2 V'^2/V^2) SFz
    ``with_acc_lift`` False drops the L_e e'' term (the gamma3/nz2 *laws* with the on-board
    option ``elevator_acceleration_lift`` off; nu_hat always keeps it, see
    :func:`achieved_pseudo_control`).
    """
    m, g = p[AC.P_MASS], p[AC.P_G]
    v, vdot, adot, gdot, gddot = q[AC.Q_V], q[AC.Q_VDOT], q[AC.Q_ADOT], q[AC.Q_GDOT], q[AC.Q_GDDOT]
    gam, alpha = q[AC.Q_GAMMA], q[AC.Q_ALPHA]
    acc_lift = q[AC.Q_LETA] * eta_ddot if with_acc_lift else 0.0
    return ((q[AC.Q_LAA] - q[AC.Q_T] * math.sin(alpha)) * adot * adot + q[AC.Q_LVV] * vdot * vdot
            + q[AC.Q_LEE] * q[AC.Q_ETADOT] ** 2 + acc_lift
            + m * g * math.cos(gam) * gdot * gdot + m * g * math.sin(gam) * gddot
            + 2.0 * vdot / v * q[AC.Q_SFZDOT] - 2.0 * vdot * vdot / (v * v) * q[AC.Q_SFZ])


@njit
def gamma_third_derivative(q, p, eta_ddot):
    """gamma''' from (3.67)-(3.69) with the actual alpha'' (on-board estimate)."""
    m, v = p[AC.P_MASS], q[AC.Q_V]
    return (q[AC.Q_KALPHA] * q[AC.Q_ADDOT] + gamma3_terms(q, p, eta_ddot)) / (m * v)


@njit
def nz_second_derivative(q, p, gamma_3dot):
    """n_z'' from (3.78), V'' neglected."""
    g = p[AC.P_G]
    gam, gdot, gddot = q[AC.Q_GAMMA], q[AC.Q_GDOT], q[AC.Q_GDDOT]
    return (gddot * (2.0 * q[AC.Q_VDOT] / g - math.sin(gam)) - gdot * gdot * math.cos(gam)
            + q[AC.Q_V] / g * gamma_3dot)


@njit
def achieved_pseudo_control(code, q, p, eta_ddot):
    """nu_hat: the loop's y^(r) from the on-board model with actual actuator states (Sec. 5.5).

    For gamma3/nz2 the elevator-acceleration lift L_eta eta'' (eta'' from the actuator state
    equation) is always part of nu_hat, also when the law neglects it (on-board option
    ``elevator_acceleration_lift`` off): nu_hat estimates the achieved derivative with every
    measured actuator quantity (4.18), and PCH then keeps the uninverted direct-lift effect out
    of the error dynamics.
    """
    if code == C.Q1 or code == C.THETA2:
        return q[AC.Q_QDOT]
    if code == C.V1:
        return q[AC.Q_VDOT]
    if code == C.THETA1:
        return q[AC.Q_Q]
    if code == C.ALPHA1:
        return q[AC.Q_ADOT]
    if code == C.ALPHA2:
        return q[AC.Q_ADDOT]
    if code == C.GAMMA1:
        return q[AC.Q_GDOT]
    if code == C.GAMMA2:
        return q[AC.Q_GDDOT]
    if code == C.GAMMA3:
        return gamma_third_derivative(q, p, eta_ddot)
    if code == C.NZ1:
        return q[AC.Q_NZDOT]
    return nz_second_derivative(q, p, gamma_third_derivative(q, p, eta_ddot))
