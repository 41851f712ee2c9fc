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

from typing import Any, NamedTuple

import numpy as np

from .._jit import borrowed, ensure_kernels, njit
from ..fcs.inversion import ALLOCATION, ANALYTICAL, INVERSION_METHODS, loop_law, qdot_allocation, qdot_analytical
from ..fcs.loops import loop
from ..plant import aerodynamics as A
from ..plant import aircraft as AC
from ..plant import envelope as E
from ..plant.aircraft import F16
from ..plant.tables import borrowed_aero, borrowed_engine
from ..plant.trim import A08, trim
from .rk4 import STAGE_C, combine, first_nonfinite, stage_state
from .result import COMPLETED, STOPPED, SimulationResult
from .scenario import RATE_MODES, InversionScenario, check_options
from .signals import Signal

RATE_IMPLICIT, RATE_NONE, RATE_DIFFERENCE = (RATE_MODES[m] for m in ("implicit", "none", "difference"))
_V1 = loop("V1").code
# one record per sample; the "_before" fields are plant quantities just before the input update
# at t_k (F^-_k = F(x_k, u_{k-1})), from which the achieved derivative is differenced
LOG_DTYPE = np.dtype([(name, np.float64) for name in (
    "t", "nu", "V", "alpha", "q", "theta", "h", "gamma", "nz", "de", "dth", "q_dot", "V_dot",
    "alpha_dot_before", "gamma_dot_before", "nz_before")] + [("inversion_flag", np.bool_)])
SIGNALS = ("t", "nu", "V", "alpha", "q", "theta", "h", "gamma", "nz", "de", "dth", "inversion_flag")


class InversionStatus(NamedTuple):
    """How the harness ended: the last valid sample and, for a stop, why and when."""

    last: int
    code: int
    value: float
    time: float


@njit
def _stop_value(st, bad, x):
    """The status value of a stop: for a non-finite stop the index of the first non-finite state
    variable of ``x`` (-1 when the state is finite and an input was not), else the offending value."""
    return first_nonfinite(x) if st == E.NOT_FINITE else bad


@njit
def _rk4_plant(x, eta, dth, h, p, tabs, eng, surface, work, kk, tmp):
    """One RK4 step of the plant alone with the inputs held (the memory-block sample).

    ``kk[0]`` holds the derivative at ``x`` already (the caller evaluated it for its log).
    """
    for stage in range(3):
        stage_state(x, kk[stage], STAGE_C[stage], h, tmp)
        st, bad = AC.state_derivative(tmp, eta, dth, p, tabs, eng, surface, work, kk[stage + 1])
        if st != E.OK:
            return st, _stop_value(st, bad, tmp)
    if not combine(x, kk, h):
        return E.NOT_FINITE, first_nonfinite(x)
    return E.OK, 0.0



@njit
def run_inversion_test(code, x0, u0, nu, hs, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode, method, rate_mode,
                       log):
    """Memory-block inversion loop of loop ``code``; returns an :class:`InversionStatus`.

    ``mode``: derivative mode (and value surface) of the on-board model; ``plant_mode``: the
    surface the plant flies (0 multilinear, ``aerodynamics.SMOOTH``); ``method``: ALLOCATION or
    ANALYTICAL; ``rate_mode``: one of :data:`~f16verify.sim.scenario.RATE_MODES`; ``log``: one
    :data:`LOG_DTYPE` record per sample of ``nu``.
    """
    # the work arrays live here, for the whole call of _inversion_loop, which works on borrowed
    # views of them and of every argument (no reference counting in the loop; see _jit.borrowed)
    rec = np.zeros(3, AC.QUANTITY_DTYPE)  # on-board, plant, RK4 scratch: records of a live array (see _jit.py)
    return _inversion_loop(code, x0.copy(), u0, nu, hs, p_pl, tabs_pl, p_ob, tabs_ob, eng, mode, plant_mode,
                           method, rate_mode, log, rec, np.empty((4, AC.N_STATE)), np.empty(AC.N_STATE))


@njit
def _inversion_loop(code, x_owned, u0, nu_owned, hs, p_pl, tabs_pl_owned, p_ob, tabs_ob_owned, eng_owned, mode,
                    plant_mode, method, rate_mode, log_owned, rec_owned, kk_owned, tmp_owned):
    """The loop of :func:`run_inversion_test` on borrowed views of its (caller-held) arrays."""
    x, nu, log, rec = borrowed(x_owned), borrowed(nu_owned), borrowed(log_owned), borrowed(rec_owned)
    kk, tmp = borrowed(kk_owned), borrowed(tmp_owned)
    tabs_pl, tabs_ob, eng = borrowed_aero(tabs_pl_owned), borrowed_aero(tabs_ob_owned), borrowed_engine(eng_owned)
    n = nu.shape[0]
    eta_1, eta_2, eta_3 = u0[0], u0[0], u0[0]  # eta_{k-1}, eta_{k-2}, eta_{k-3}
    dth_1 = u0[1]
    for k in range(n):
        eta_rate, eta_acc = 0.0, 0.0
        if rate_mode == RATE_DIFFERENCE:
            eta_rate = (eta_1 - eta_2) / hs
            eta_acc = (eta_1 - 2.0 * eta_2 + eta_3) / (hs * hs)
        st, bad = AC.evaluate(x, eta_1, dth_1, eta_rate, p_ob, tabs_ob, eng, True, mode, rec[0])
        if st != E.OK:
            return InversionStatus(k - 1, st, _stop_value(st, bad, x), k * hs)
        ok = True
        eta_k, dth_k = eta_1, dth_1
        if code == _V1:
            dth_k = loop_law(code, nu[k], rec[0], p_ob, 0.0, False)
        elif rate_mode == RATE_IMPLICIT and method == ALLOCATION:
            # solve r(d) = eta_cmd(rate = d/hs) - eta_{k-1} - d = 0 by secant iteration
            d_prev = eta_1 - eta_2
            da, ra = 0.0, 0.0
            db, rb = 0.0, 0.0
            for it in range(8):
                d = 0.0 if it == 0 else (d_prev if it == 1 else db - rb * (db - da) / (rb - ra))
                if it > 0:  # d = 0: rec[0] is the evaluation above (eta_rate 0)
                    st, bad = AC.evaluate(x, eta_1, dth_1, d / hs, p_ob, tabs_ob, eng, True, mode, rec[0])
                    if st != E.OK:
                        break
                out = loop_law(code, nu[k], rec[0], p_ob, (d - d_prev) / (hs * hs), False)
                e_cmd, ok = qdot_allocation(out, rec[0], p_ob)
                r = e_cmd - eta_1 - d
                da, ra, db, rb = db, rb, d, r
                eta_k = e_cmd
                if it >= 1 and (abs(r) <= 1e-15 + 1e-13 * abs(d) or rb == ra):
                    break
            if st != E.OK:
                return InversionStatus(k - 1, st, _stop_value(st, bad, x), k * hs)
        else:
            out = loop_law(code, nu[k], rec[0], p_ob, eta_acc, False)
            if method == ANALYTICAL:
                eta_k, ok = qdot_analytical(out, rec[0], p_ob, tabs_ob)
            else:
                eta_k, ok = qdot_allocation(out, rec[0], p_ob)
        # plant quantities just before (u_{k-1}) and after (u_k) the input update at t_k
        st, bad = AC.evaluate(x, eta_1, dth_1, 0.0, p_pl, tabs_pl, eng, False, plant_mode, rec[1])
        if st != E.OK:
            return InversionStatus(k - 1, st, _stop_value(st, bad, x), k * hs)
        row = log[k]
        row.alpha_dot_before, row.gamma_dot_before, row.nz_before = rec[1].alpha_dot, rec[1].gamma_dot, rec[1].nz
        st, bad = AC.state_derivative(x, eta_k, dth_k, p_pl, tabs_pl, eng, plant_mode, rec[1], kk[0])  # RK4 stage 1
        if st != E.OK:
            return InversionStatus(k - 1, st, _stop_value(st, bad, x), k * hs)
        row.t, row.nu = k * hs, nu[k]
        row.V, row.alpha, row.q, row.theta, row.h = x[AC.IV], x[AC.IALPHA], x[AC.IQ], x[AC.ITHETA], x[AC.IH]
        row.gamma, row.nz, row.de, row.dth = rec[1].gamma, rec[1].nz, eta_k, dth_k
        row.q_dot, row.V_dot = rec[1].q_dot, rec[1].V_dot
        row.inversion_flag = not ok
        st, bad = _rk4_plant(x, eta_k, dth_k, hs, p_pl, tabs_pl, eng, plant_mode, rec[2], kk, tmp)
        if st != E.OK:
            return InversionStatus(k, st, bad, (k + 1) * hs)
        eta_3, eta_2, eta_1, dth_1 = eta_2, eta_1, eta_k, dth_k
    return InversionStatus(n - 1, E.OK, 0.0, 0.0)


def _achieved(loop_id: str, rows: np.ndarray, hs: float) -> np.ndarray:
    """True y^(r) per sample (see the module docstring); NaN where it is not defined.

    From the registry: an RD-1 loop and theta2 (whose y'' is q') read the plant derivative of
    the sample directly; for alpha2, gamma3 and nz2 the derivative one level below depends on
    the held input, so the achieved derivative is the (r - 1)-th or r-th difference of the
    plant quantity just before the sample instants.
    """
    spec = loop(loop_id)
    if spec.output == "V":
        return rows["V_dot"].copy()
    if spec.output in ("q", "theta"):
        return rows["q_dot"].copy()
    n = rows.shape[0]
    out = np.full(n, np.nan)
    f, order = {"alpha": (rows["alpha_dot_before"], spec.relative_degree - 1),
                "gamma": (rows["gamma_dot_before"], spec.relative_degree - 1),
                "nz": (rows["nz_before"], spec.relative_degree)}[spec.output]
    if order == 1:
        out[:-1] = np.diff(f) / hs
    else:
        out[1:-1] = (f[2:] - 2.0 * f[1:-1] + f[:-2]) / hs**2
    return out


def fly_inversion(scenario: InversionScenario) -> SimulationResult:
    """Run one chapter-3 inversion test (spec Sec. 8.2).

    Parameters
    ----------
    scenario : InversionScenario
        Loop, prescribed pseudo-control, memory-block sample time, duration and options.

    Returns
    -------
    SimulationResult
        Signals ``t, nu, achieved, error (= nu - achieved), V, alpha, q, theta, h, gamma, nz,
        de, dth, inversion_flag`` per sample (SI, rad); ``achieved`` is the plant's true y^(r).
    """
    ensure_kernels()
    plant, onboard = scenario.models()
    tp = trim(plant, scenario.speed, scenario.altitude, scenario.gamma)
    hs = scenario.sample_time
    n = int(round(scenario.duration / hs)) + 1
    t = np.arange(n) * hs
    log = np.zeros(n, LOG_DTYPE)
    status = run_inversion_test(loop(scenario.loop).code, tp.state, tp.controls, np.asarray(scenario.nu(t), float), hs,
                                plant.params, plant.tables, onboard.params, onboard.tables, plant.engine,
                                A.DERIVATIVE_MODES[scenario.derivative_mode], plant.surface_mode,
                                INVERSION_METHODS[scenario.inversion], RATE_MODES[scenario.elevator_rate], log)
    rows = log[: status.last + 1]
    sig = {k: rows[k].copy() for k in SIGNALS}
    sig["achieved"] = _achieved(scenario.loop, rows, hs)
    sig["error"] = sig["nu"] - sig["achieved"]
    meta = {"scenario": scenario, "trim": tp}
    if status.code != E.OK:
        return SimulationResult(sig, STOPPED, f"stopped at t = {status.time:.4f} s: "
                                + E.describe(status.code, status.value, AC.STATE_NAMES), float(status.time), meta)
    return SimulationResult(sig, COMPLETED, "", None, meta)


def inversion_test(loop_id: str, nu: Signal, **options: Any) -> SimulationResult:
    """Run the chapter-3 inversion test of ``loop_id`` with prescribed pseudo-control ``nu``.

    Parameters
    ----------
    loop_id : str
        q1, V1, theta2, alpha2, gamma3 or nz2 (a loop whose law commands an actuator).
    nu : Signal
        The pseudo-control (SI units of y^(r), e.g. rad/s^2 for q1).
    **options
        Fields of :class:`~f16verify.sim.scenario.InversionScenario`: ``sample_time`` [s] and
        ``duration`` [s] (required), ``inversion`` (allocation | analytical, q-dot loops only),
        ``derivative_mode``, ``speed``, ``altitude``, ``elevator_rate``, ``plant``, ``onboard``,
        ``lift_damping``, ``elevator_acceleration_lift``, ``elevator_rate_lift``.

    Returns
    -------
    SimulationResult
        See :func:`fly_inversion`.

    Examples
    --------
    >>> import math
    >>> from f16verify.sim import signals
    >>> r = inversion_test("q1", signals.Sine(math.radians(20), angular_frequency=3.0), sample_time=1e-3,
    ...                    duration=1.0, inversion="analytical")
    >>> float(abs(r["error"]).max()) < 1e-12
    True
    """
    check_options(InversionScenario, options, ("loop", "nu"), "inversion-test")
    return fly_inversion(InversionScenario(loop=loop_id, nu=nu, **options))


def rate_feedthrough_gain(aircraft: F16, sample_time: float, speed: float = A08.speed,
                          altitude: float = A08.altitude) -> float:
    """Loop gain I_yy L_eta / (B_eta m V h_s) of the memory loop when eta' is a backward difference.

    ``sample_time`` h_s [s], trim at ``speed`` [m/s] and ``altitude`` [m]; |gain| > 1 means the
    ``elevator_rate="difference"`` harness diverges.
    """
    tp = trim(aircraft, speed, altitude)
    q = aircraft.quantities(tp.state, tp.controls, 0.0, "gradient")
    c = aircraft.constants
    return float(c.iyy * q["L_eta"] / (q["B_eta"] * c.mass * speed * sample_time))
