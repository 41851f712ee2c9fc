"""The F-16 longitudinal airframe: constants (App. B, Table 12) and equations of motion (2.34-2.41).

The compiled function :func:`evaluate` is the single source of every force, moment and
output of the aircraft.  The plant ("truth") calls it for the state derivative; the flight
control system's on-board model calls the very same function, with its own parameter set and
tables and with the control-effectiveness derivatives switched on (spec Sec. 5.3, §4.3).

State ``x = [V, alpha, q, theta, x_e, h]`` (SI, rad), input ``u = [elevator_rad, throttle]``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._jit import njit
from . import aerodynamics as A
from . import envelope as E
from .atmosphere import G0, isa
from .propulsion import thrust_kernel
from .tables import AeroTables, EngineTables, aero_tables, engine_tables

# state vector layout
IV, IALPHA, IQ, ITHETA, IX, IH = range(6)
N_STATE = 6

# parameter vector layout handed to the kernels
P_MASS, P_S, P_CBAR, P_IYY, P_CG_ARM, P_ZTP, P_G, P_ETA_EL, P_LIFT_DAMPING, P_ETA_ACC_LIFT = range(10)
N_PARAM = 10

# quantity vector written by ``evaluate`` (the "sensor block" of Fig. 35)
(Q_V, Q_ALPHA, Q_Q, Q_THETA, Q_H, Q_GAMMA, Q_RHO, Q_SOS, Q_MACH, Q_QBAR, Q_QHAT,
 Q_X, Q_Z, Q_M, Q_D, Q_L, Q_T, Q_DT_LO, Q_DT_HI, Q_SFX, Q_SFZ, Q_SM,
 Q_VDOT, Q_ADOT, Q_QDOT, Q_GDOT, Q_NZ, Q_ETA, Q_ETADOT, Q_DTH,
 Q_LA_PART, Q_LALPHA, Q_LV, Q_LETA, Q_KALPHA, Q_BETA,
 Q_SFZDOT, Q_GDDOT, Q_ADDOT, Q_NZDOT, Q_LAA, Q_LVV, Q_LEE, Q_LQ) = range(44)
N_QUANT = 44
Q_COEF = 44  # the coefficients follow (aerodynamics.CX ... CZ_Q)
N_Q = Q_COEF + A.N_COEF


@dataclass(frozen=True)
class AircraftConstants:
    """Table 12 (App. B) in SI; x_cg and x_ref also as fractions of the chord (R-05)."""

    mass: float = 9295.44  # kg
    wing_area: float = 27.87  # m^2
    span: float = 9.144  # m
    chord: float = 3.45  # m
    iyy: float = 75673.6  # kg m^2
    x_cg: float = 1.035  # m (0.30 cbar)
    x_ref: float = 1.2075  # m (0.35 cbar)
    h_eng: float = 216.9  # kg m^2/s; no longitudinal effect with zero yaw rate (spec 2.6)
    z_tp: float = 0.0  # m, thrust point below the cg
    g: float = G0  # m/s^2
    use_eta_el: bool = True  # elevator-effectiveness factor in C_m (spec 2.7.2 default)
    # on-board model option (beyond the thesis): keep the lift's pitch-rate damping
    # L_q q' in the derivative chain (3.53)-(3.54) instead of neglecting it (R-10)
    lift_damping: bool = False
    # on-board option of the gamma RD-3 / n_z RD-2 laws: keep the elevator-acceleration lift
    # L_eta eta'' of (3.69) in the law (thesis, default) or neglect it there (beyond the thesis;
    # nu_hat keeps it).  Inverting it cancels the non-minimum-phase zero of gamma/eta (direct
    # tail lift, about +9.4 rad/s at A-08): the elevator then diverges whatever the quality of
    # the table derivatives.
    elevator_acceleration_lift: bool = True

    @property
    def cg_arm(self) -> float:
        """(x_ref - x_cg)/cbar = 0.05 (I-11)."""
        return (self.x_ref - self.x_cg) / self.chord

    def as_array(self) -> np.ndarray:
        p = np.empty(N_PARAM)
        p[P_MASS], p[P_S], p[P_CBAR], p[P_IYY] = self.mass, self.wing_area, self.chord, self.iyy
        p[P_CG_ARM], p[P_ZTP], p[P_G], p[P_ETA_EL] = self.cg_arm, self.z_tp, self.g, float(self.use_eta_el)
        p[P_LIFT_DAMPING] = float(self.lift_damping)
        p[P_ETA_ACC_LIFT] = float(self.elevator_acceleration_lift)
        return p


@njit
def check_envelope(alpha, eta, h, mach):
    """Status code and offending value for the validity envelope (spec 2.7.3)."""
    a_deg = alpha * 57.29577951308232
    e_deg = eta * 57.29577951308232
    if not (math.isfinite(alpha) and math.isfinite(eta) and math.isfinite(h) and math.isfinite(mach)):
        return E.NOT_FINITE, math.nan
    if a_deg < E.ALPHA_DEG[0] or a_deg > E.ALPHA_DEG[1]:
        return E.ALPHA, a_deg
    if e_deg < E.ELEVATOR_DEG[0] - 1e-9 or e_deg > E.ELEVATOR_DEG[1] + 1e-9:
        return E.ELEVATOR, e_deg
    if h < E.ALTITUDE_M[0] or h > E.ALTITUDE_M[1]:
        return E.ALTITUDE, h
    if mach < E.MACH[0] or mach > E.MACH[1]:
        return E.MACH_NO, mach
    return E.OK, 0.0


@njit
def evaluate(x, eta, dth, eta_dot, p, tabs, eng, want_derivs, mode, out):
    """Fill ``out`` (layout ``Q_*``) with forces, moments, outputs and, optionally, the
    partial derivatives used by the inversions.  Returns ``(status, value)``.

    ``mode`` is the derivative mode of :mod:`.aerodynamics` and with it the value surface:
    GRADIENT/EXACT evaluate the multilinear tables, SMOOTH the spline surface (a plant
    evaluation passes its surface's mode with ``want_derivs`` False).

    Kinematic-frame force sums (2.17), moment (2.18), EoM (2.34)-(2.36), outputs (2.40),
    (2.41); lift derivatives (3.55)-(3.57) and second partials (3.70)-(3.72); the
    derivative chain (3.51), (3.53), (3.54), (3.63), (3.75) with the measured elevator rate.
    """
    v, alpha, q, theta, h = x[IV], x[IALPHA], x[IQ], x[ITHETA], x[IH]
    if not math.isfinite(v) or v <= 0.0:
        return E.NOT_FINITE, v
    if not math.isfinite(dth):
        return E.NOT_FINITE, dth
    if dth < E.THROTTLE[0] - 1e-12 or dth > E.THROTTLE[1] + 1e-12:
        return E.THROTTLE_POS, dth
    temp, pres, rho, sos = isa(min(max(h, 0.0), 20000.0))
    mach = v / sos
    status, bad = check_envelope(alpha, eta, h, mach)
    if status != E.OK:
        return status, bad
    m, S, cbar, iyy, g = p[P_MASS], p[P_S], p[P_CBAR], p[P_IYY], p[P_G]
    qbar = 0.5 * rho * v * v
    qhat = q * cbar / (2.0 * v)
    c = out[Q_COEF:]
    e_deg = min(max(eta * 57.29577951308232, -25.0), 25.0)
    A.coefficients_kernel(tabs.tab, tabs.grid, tabs.smooth, alpha * 57.29577951308232, e_deg, qhat, p[P_CG_ARM],
                          p[P_ETA_EL] > 0.5, want_derivs, mode, c)
    sa, ca = math.sin(alpha), math.cos(alpha)
    gamma = theta - alpha
    sg, cg = math.sin(gamma), math.cos(gamma)
    X = qbar * S * c[A.CX]
    Z = qbar * S * c[A.CZ]
    M = qbar * S * cbar * c[A.CM]
    D = -X * ca - Z * sa  # (2.27)
    L = X * sa - Z * ca
    thrust, dt_lo, dt_hi = thrust_kernel(eng.thrust, eng.grid, h, mach, dth)
    sfx = -D + thrust * ca - m * g * sg  # (2.17)
    sfz = -L - thrust * sa + m * g * cg
    sm = M + thrust * p[P_ZTP]  # (2.18), (2.25)
    vdot = sfx / m  # (2.34)
    gdot = -sfz / (m * v)  # (2.40)
    adot = q + sfz / (m * v)  # (2.35)
    qdot = sm / iyy  # (2.36)
    out[Q_V], out[Q_ALPHA], out[Q_Q], out[Q_THETA], out[Q_H] = v, alpha, q, theta, h
    out[Q_GAMMA], out[Q_RHO], out[Q_SOS], out[Q_MACH], out[Q_QBAR], out[Q_QHAT] = gamma, rho, sos, mach, qbar, qhat
    out[Q_X], out[Q_Z], out[Q_M], out[Q_D], out[Q_L], out[Q_T] = X, Z, M, D, L, thrust
    out[Q_DT_LO], out[Q_DT_HI], out[Q_SFX], out[Q_SFZ], out[Q_SM] = dt_lo, dt_hi, sfx, sfz, sm
    out[Q_VDOT], out[Q_ADOT], out[Q_QDOT], out[Q_GDOT] = vdot, adot, qdot, gdot
    out[Q_NZ] = (L + thrust * sa) / (m * g)  # (2.41)
    out[Q_ETA], out[Q_ETADOT], out[Q_DTH] = eta, eta_dot, dth
    if not want_derivs:
        return E.OK, 0.0
    la_part = qbar * S * (c[A.CX_A] * sa - c[A.CZ_A] * ca)
    l_alpha = -D + la_part  # (3.55)
    l_v = 2.0 * L / v  # (3.56)
    l_eta = qbar * S * (c[A.CX_E] * sa - c[A.CZ_E] * ca)  # (3.57)
    k_alpha = l_alpha + thrust * ca  # (3.60)
    sfz_dot = -(l_alpha * adot + l_v * vdot + l_eta * eta_dot) - thrust * ca * adot - m * g * sg * gdot  # (3.53)
    # dL/dq of the damping terms (q_hat = q cbar/2V); neglected by the thesis unless the
    # on-board option ``lift_damping`` keeps L_q q' in (3.54)
    l_q = qbar * S * cbar / (2.0 * v) * (c[A.CX_Q] * sa - c[A.CZ_Q] * ca) if p[P_LIFT_DAMPING] > 0.5 else 0.0
    sfz_dot -= l_q * qdot
    gddot = -sfz_dot / (m * v) + vdot * sfz / (m * v * v)  # (3.63)
    out[Q_LA_PART], out[Q_LALPHA], out[Q_LV], out[Q_LETA], out[Q_KALPHA] = la_part, l_alpha, l_v, l_eta, k_alpha
    out[Q_BETA] = qbar * S * cbar * c[A.CM_E]  # (3.38), R-08
    out[Q_SFZDOT] = sfz_dot
    out[Q_GDDOT] = gddot
    out[Q_ADDOT] = sfz_dot / (m * v) - vdot * sfz / (m * v * v) + qdot  # (3.51)
    out[Q_NZDOT] = v / g * gddot + gdot * (vdot / g - sg)  # (3.75)
    out[Q_LAA] = qbar * S * (c[A.CX_AA] * sa - c[A.CZ_AA] * ca + 2.0 * c[A.CX_A] * ca + 2.0 * c[A.CZ_A] * sa) - L  # (3.70)
    out[Q_LVV] = 2.0 * L / (v * v)  # (3.71)
    out[Q_LEE] = qbar * S * (c[A.CX_EE] * sa - c[A.CZ_EE] * ca)  # (3.72)
    out[Q_LQ] = l_q
    return E.OK, 0.0


@njit
def state_derivative(x, eta, dth, p, tabs, eng, surface, work, dx):
    """Equations of motion (2.34)-(2.39) into ``dx``; returns ``(status, value)``.

    ``surface``: the value mode of the flown tables (0 multilinear, ``aerodynamics.SMOOTH``).
    """
    status, bad = evaluate(x, eta, dth, 0.0, p, tabs, eng, False, surface, work)
    if status != E.OK:
        return status, bad
    equations_of_motion(x, work, dx)
    return E.OK, 0.0


@njit
def equations_of_motion(x, work, dx):
    """State derivative (2.34)-(2.39) into ``dx`` from an :func:`evaluate` result ``work``."""
    v, gamma = x[IV], work[Q_GAMMA]
    dx[IV] = work[Q_VDOT]
    dx[IALPHA] = work[Q_ADOT]
    dx[IQ] = work[Q_QDOT]
    dx[ITHETA] = x[IQ]  # (2.37)
    dx[IX] = v * math.cos(gamma)  # (2.38)
    dx[IH] = v * math.sin(gamma)  # (2.39), R-06


SURFACES = {"multilinear": A.GRADIENT, "smooth": A.SMOOTH}


@dataclass(frozen=True)
class F16:
    """The F-16 longitudinal aircraft model (plant or on-board copy).

    ``variant`` selects the aerodynamic data (``"sonneveldt"`` default, A-05, or
    ``"russell"``); ``constants`` the App. B data and the A-01/A-03 assumptions.

    ``surface`` (beyond the thesis) is the interpolant of the tables this aircraft *flies*
    (plant role, trim, :meth:`derivatives`, :meth:`coefficients`, :meth:`quantities` without
    derivatives): ``"multilinear"`` (default, §2.1.6) or ``"smooth"`` (the interpolating cubic
    splines of :mod:`.smooth`).  As an on-board model the surface follows the derivative mode
    (``gradient``/``exact``: multilinear, ``smooth``: splines), so ``F16(surface="smooth")`` as
    plant with derivative mode ``smooth`` isolates derivative quality, and the multilinear
    plant with mode ``smooth`` adds the model mismatch between the two surfaces.
    """

    variant: str = "sonneveldt"
    constants: AircraftConstants = field(default_factory=AircraftConstants)
    surface: str = "multilinear"

    def __post_init__(self):
        aero_tables(self.variant)  # validates the variant name early
        if self.surface not in SURFACES:
            from ..errors import UsageError

            raise UsageError(f"unknown table surface {self.surface!r}; valid: {', '.join(SURFACES)}")

    @property
    def surface_mode(self) -> int:
        """The value mode the kernels use when this aircraft is flown (0 or ``A.SMOOTH``)."""
        return SURFACES[self.surface]

    @property
    def tables(self) -> AeroTables:
        return aero_tables(self.variant)

    @property
    def engine(self) -> EngineTables:
        return engine_tables()

    @property
    def params(self) -> np.ndarray:
        return self.constants.as_array()

    def with_constants(self, **changes) -> "F16":
        return replace(self, constants=replace(self.constants, **changes))

    # -- evaluation helpers (Python API; the kernels are used directly in the hot loop) --
    def quantities(self, x, u, elevator_rate: float = 0.0, derivatives: str | None = None) -> np.ndarray:
        """Every quantity of the ``Q_*`` layout at state ``x`` and input ``u``.

        ``derivatives`` = None (forces only, on this aircraft's ``surface``), ``"gradient"``,
        ``"exact"`` (multilinear values) or ``"smooth"`` (spline values and partials).
        Raises :class:`~f16verify.errors.EnvelopeError` outside the envelope.
        """
        out = np.zeros(N_Q)
        mode = A.DERIVATIVE_MODES[derivatives] if derivatives else self.surface_mode
        status, bad = evaluate(np.asarray(x, float), float(u[0]), float(u[1]), float(elevator_rate),
                               self.params, self.tables, self.engine, derivatives is not None, mode, out)
        E.raise_for_status(status, bad)
        return out

    def coefficients(self, alpha: float, elevator: float, q: float, speed: float) -> tuple[float, float, float]:
        """Total (C_X, C_Z, C_m) at beta = 0 for alpha, elevator [rad], q [rad/s], V [m/s] (on ``surface``)."""
        a_deg, e_deg = math.degrees(alpha), math.degrees(elevator)
        if not E.ALPHA_DEG[0] <= a_deg <= E.ALPHA_DEG[1]:
            E.raise_for_status(E.ALPHA, a_deg)
        if not E.ELEVATOR_DEG[0] - 1e-9 <= e_deg <= E.ELEVATOR_DEG[1] + 1e-9:
            E.raise_for_status(E.ELEVATOR, e_deg)
        out = np.zeros(A.N_COEF)
        qhat = q * self.constants.chord / (2.0 * speed)
        A.coefficients_kernel(self.tables.tab, self.tables.grid, self.tables.smooth, a_deg, e_deg, qhat,
                              self.constants.cg_arm, self.constants.use_eta_el, False, self.surface_mode, out)
        return float(out[A.CX]), float(out[A.CZ]), float(out[A.CM])

    def coefficient_derivatives(self, alpha: float, elevator: float, q: float, speed: float,
                                mode: str = "gradient") -> dict[str, float]:
        """Coefficients and their alpha/elevator partials (per rad) in derivative ``mode``.

        The values follow the mode (multilinear for ``gradient``/``exact``, splines for
        ``smooth``); ``*_alpha_eta`` are the mixed partials (smooth mode only, else 0).
        """
        self.coefficients(alpha, elevator, q, speed)  # envelope check
        out = np.zeros(A.N_COEF)
        qhat = q * self.constants.chord / (2.0 * speed)
        A.coefficients_kernel(self.tables.tab, self.tables.grid, self.tables.smooth, math.degrees(alpha),
                              math.degrees(elevator), qhat,
                              self.constants.cg_arm, self.constants.use_eta_el, True,
                              A.DERIVATIVE_MODES[mode], out)
        names = ("CX", "CZ", "Cm", "CX_alpha", "CZ_alpha", "Cm_alpha", "CX_eta", "CZ_eta", "Cm_eta",
                 "CX_alpha2", "CZ_alpha2", "Cm_alpha2", "CX_eta2", "CZ_eta2", "Cm_eta2", "CX_qhat", "CZ_qhat",
                 "CX_alpha_eta", "CZ_alpha_eta", "Cm_alpha_eta")
        return {n: float(v) for n, v in zip(names, out)}

    def derivatives(self, x, u) -> np.ndarray:
        """State derivative dx/dt of (2.34)-(2.39) for ``x = [V, alpha, q, theta, x_e, h]``."""
        dx = np.zeros(N_STATE)
        work = np.zeros(N_Q)
        status, bad = state_derivative(np.asarray(x, float), float(u[0]), float(u[1]), self.params,
                                       self.tables, self.engine, self.surface_mode, work, dx)
        E.raise_for_status(status, bad)
        return dx

    def thrust(self, altitude: float, mach: float, throttle: float) -> float:
        """Static thrust [N] (2.24)."""
        if not E.THROTTLE[0] <= throttle <= E.THROTTLE[1]:
            E.raise_for_status(E.THROTTLE_POS, throttle)
        if not E.ALTITUDE_M[0] <= altitude <= E.ALTITUDE_M[1]:
            E.raise_for_status(E.ALTITUDE, altitude)
        if not E.MACH[0] <= mach <= E.MACH[1]:
            E.raise_for_status(E.MACH_NO, mach)
        return float(thrust_kernel(self.engine.thrust, self.engine.grid, altitude, mach, throttle)[0])
