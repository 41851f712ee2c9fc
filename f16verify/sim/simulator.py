"""Closed-loop simulation entry point: ``simulate(...)`` -> :class:`SimulationResult`.

Example (notebook)::

    from f16verify.sim import simulate, signals
    r = simulate("alpha2", {"alpha2": signals.step(1.0, math.radians(5))}, duration=14)
    r["alpha"], r["alpha2.rm"], r["de"]

Commands are given per externally commanded loop (the outermost elevator loop and ``V1``),
by default *relative to the trim value* of the commanded variable (spec 8.3).  The cascade of
an outer loop is added automatically (theta1 -> q1, gamma1 -> alpha2, ...; Sec. 5.2).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ..errors import UsageError
from ..fcs import codes as C
from ..fcs.controller import N_SLOT_LOG, SL_CMD, SL_E, SL_NU, SL_NUH, SL_NUHAT, SL_NURM, SL_OUT, SL_RM, SL_RM1, SL_RM2
from ..fcs.error_controller import RD2_INTEGRATOR, error_controller_gains
from ..fcs.loops import ReferenceModel, cascade, loop
from ..fcs.onboard import measured_outputs
from ..plant import aerodynamics as A
from ..plant import aircraft as AC
from ..plant import envelope as E
from ..plant.actuators import ELEVATOR, THROTTLE, Actuator
from ..plant.aircraft import F16
from ..plant.trim import TrimPoint, trim
from . import kernel as K
from .options import check_inversion_options, onboard_model
from .result import COMPLETED, STOPPED, SimulationResult
from .signals import Constant, Signal

_SLOT_FIELDS = (("cmd", SL_CMD), ("rm", SL_RM), ("rm_d1", SL_RM1), ("rm_d2", SL_RM2), ("nu_rm", SL_NURM),
                ("nu", SL_NU), ("nu_hat", SL_NUHAT), ("nu_hedge", SL_NUH), ("e", SL_E), ("out", SL_OUT))
_GLOBAL_FIELDS = (("t", K.L_T), ("V", K.L_V), ("alpha", K.L_ALPHA), ("q", K.L_Q), ("theta", K.L_THETA),
                  ("gamma", K.L_GAMMA), ("nz", K.L_NZ), ("h", K.L_H), ("x_e", K.L_XE), ("mach", K.L_MACH),
                  ("qbar", K.L_QBAR), ("de", K.L_DE), ("de_dot", K.L_DE_DOT), ("de_cmd", K.L_DE_CMD),
                  ("dth", K.L_DTH), ("dth_dot", K.L_DTH_DOT), ("dth_cmd", K.L_DTH_CMD), ("thrust", K.L_THRUST),
                  ("V_dot", K.L_VDOT), ("alpha_dot", K.L_ADOT), ("q_dot", K.L_QDOT), ("gamma_dot", K.L_GDOT),
                  ("inversion_flag", K.L_FLAG))


@dataclass(frozen=True)
class LoopSettings:
    """Per-loop controller settings (defaults: the published Tables 3-11)."""

    gains: Mapping[str, float] | None = None
    reference_model: ReferenceModel | None = None
    pch: bool = True


def _resolve_loops(loops: Sequence[str] | str) -> tuple[list[str], bool]:
    """Elevator-loop cascade (outermost first) and whether V1 is active."""
    if isinstance(loops, str):
        loops = [loops]
    for lid in loops:
        loop(lid)  # raises UsageError listing the valid ids
    velocity = "V1" in loops
    elevator = [lid for lid in loops if lid != "V1"]
    if len(elevator) > 1:
        # accept an explicitly listed cascade (e.g. theta1, q1)
        outer = [lid for lid in elevator if not any(lid in cascade(o)[1:] for o in elevator)]
        if len(outer) != 1 or set(elevator) - set(cascade(outer[0])):
            raise UsageError(f"only one elevator loop (with its cascade) can fly at a time; got {', '.join(elevator)}")
        elevator = outer
    chain = cascade(elevator[0]) if elevator else []
    return chain, velocity


@dataclass
class SimulationSetup:
    """Everything that defines one closed-loop run (kept in ``result.meta``)."""

    chain: list[str]
    velocity: bool
    duration: float
    dt: float
    substeps: int
    speed: float
    altitude: float
    gamma: float
    derivative_mode: str
    inversion: str
    rd2_integrator_on: str
    nz1_thesis_denominator: bool
    settings: dict[str, LoopSettings] = field(default_factory=dict)
    lift_damping: bool = False
    plant_surface: str = "multilinear"
    elevator_acceleration_lift: bool = True


def simulate(loops: Sequence[str] | str, commands: Mapping[str, Signal] | None = None, *, duration: float,
             dt: float = 0.02, substeps: int = 1, speed: float = 150.0, altitude: float = 5000.0,
             gamma: float = 0.0, pch: bool | Mapping[str, bool] = True, derivative_mode: str = "gradient",
             inversion: str = "allocation", rd2_integrator_on: str = "de", nz1_thesis_denominator: bool = False,
             gains: Mapping[str, Mapping[str, float]] | None = None,
             reference_models: Mapping[str, ReferenceModel] | None = None,
             commands_relative: bool | Mapping[str, bool] = True,
             plant: F16 | None = None, onboard: F16 | None = None,
             elevator: Actuator = ELEVATOR, throttle: Actuator = THROTTLE,
             trim_point: TrimPoint | None = None, lift_damping: bool = False,
             elevator_acceleration_lift: bool = True) -> SimulationResult:
    """Fly the closed loop from a wings-level trim (A-08: 150 m/s, 5000 m) and record every signal.

    ``loops``: the elevator loop id (its cascade is added) and/or ``"V1"``.  ``commands``: a
    signal per externally commanded loop id (missing ones hold the trim value).  ``dt`` is
    the output sample time (0.02 s, §5); ``substeps`` > 1 integrates with dt/substeps and
    decimates the output (A-10).  ``derivative_mode``: ``gradient`` | ``exact`` (A-07) |
    ``smooth`` (beyond the thesis: the whole on-board model on the interpolating cubic-spline
    surface, values and first/second partials, :mod:`f16verify.plant.smooth`);
    ``inversion``: ``allocation`` (3.35) | ``analytical`` (q-dot inversion solved exactly on the
    multilinear tables; not with ``smooth``).  ``plant``: the flown aircraft, e.g.
    ``F16(surface="smooth")`` to fly the spline surface (default ``F16()``, multilinear);
    ``onboard`` defaults to the plant's variant and constants.
    ``lift_damping`` (beyond the thesis): the on-board model keeps the lift's pitch-rate
    damping L_q q' that the thesis neglects (R-10).  ``elevator_acceleration_lift`` False
    (beyond the thesis): the gamma3/nz2 laws neglect L_eta eta'' of (3.69), whose inversion
    cancels the non-minimum-phase zero of gamma/eta and makes the elevator diverge (nu_hat keeps
    it).  Loops without published gains (gamma3, nz2) fly the designed ones of
    ``data/designed_gains.json`` unless ``gains``/``reference_models`` are given.
    """
    chain, velocity = _resolve_loops(loops)
    check_inversion_options(derivative_mode, inversion)
    if elevator.ideal or throttle.ideal:
        raise UsageError("ideal actuators need the one-sample memory of the chapter-3 harness "
                         "(f16verify.sim.inversion_test); the closed loop flies the Table 1 actuators")
    if rd2_integrator_on not in RD2_INTEGRATOR:
        raise UsageError(f"rd2_integrator_on must be one of {', '.join(RD2_INTEGRATOR)}")
    if dt <= 0 or duration <= 0 or substeps < 1:
        raise UsageError("dt and duration must be positive and substeps >= 1")
    commands = dict(commands or {})
    external = ([chain[0]] if chain else []) + (["V1"] if velocity else [])
    for key in commands:
        if key not in external:
            raise UsageError(f"command for {key!r} but the externally commanded loops are {', '.join(external) or 'none'}")
    plant, onboard = onboard_model(plant, onboard, lift_damping, elevator_acceleration_lift)
    tp = trim_point or trim(plant, speed, altitude, gamma)

    # --- loop parameter rows -------------------------------------------------------------
    lp = np.full((C.N_SLOTS, C.N_LP), 0.0)
    lp[:, C.LP_CODE] = -1.0
    slots = {}
    for i, lid in enumerate(chain):
        slots[lid] = i
    if velocity:
        slots["V1"] = C.SLOT_VELOCITY
    settings = {}
    for lid, s in slots.items():
        spec = loop(lid)
        g = (gains or {}).get(lid, spec.gains)
        rm = (reference_models or {}).get(lid, spec.reference_model)
        if g is None or rm is None:
            raise UsageError(f"loop {lid} has no published gains/reference model (thesis §4.2.10/4.2.12): "
                             "pass gains= and reference_models= for it")
        if rm.order != spec.relative_degree:
            raise UsageError(f"loop {lid}: reference model order {rm.order} != relative degree {spec.relative_degree}")
        try:
            kp, ki = error_controller_gains(spec.relative_degree, g, rd2_integrator_on)
        except UsageError as exc:
            raise UsageError(f"loop {lid}: {exc}") from None
        kp, ki = kp + [0.0] * (3 - len(kp)), ki + [0.0] * (3 - len(ki))
        use_pch = pch if isinstance(pch, bool) else bool(pch.get(lid, True))
        row = lp[s]
        row[C.LP_CODE] = C.CODE[lid]
        row[C.LP_ORDER] = spec.relative_degree
        for j, a in enumerate(rm.coefficients):
            row[C.LP_A0 + j] = a
        row[C.LP_KP0:C.LP_KP0 + 3] = kp
        row[C.LP_KI0:C.LP_KI0 + 3] = ki
        row[C.LP_PCH] = 1.0 if use_pch else 0.0
        row[C.LP_CMD_FROM] = C.CMD_EXTERNAL if (lid in external) else float(s - 1)
        row[C.LP_NZ1_THESIS] = 1.0 if nz1_thesis_denominator else 0.0
        settings[lid] = LoopSettings(dict(g), rm, use_pch)

    # --- initial state: trim, actuators at trim, RMs on the plant outputs ---------------
    mode = A.DERIVATIVE_MODES[derivative_mode]
    x0 = np.zeros(K.N_X)
    x0[:AC.N_STATE] = tp.state
    x0[K.I_ETA], x0[K.I_DTH] = tp.elevator, tp.throttle
    q0 = onboard.quantities(tp.state, tp.controls, 0.0, derivative_mode)
    y = np.zeros(3)
    trim_values = {}
    for lid, s in slots.items():
        measured_outputs(C.CODE[lid], q0, y)
        r = loop(lid).relative_degree
        x0[K.I_CTRL + s * C.N_CTRL_PER_SLOT: K.I_CTRL + s * C.N_CTRL_PER_SLOT + r] = y[:r]
        trim_values[lid] = float(y[0])

    # --- commands on the stage grid -----------------------------------------------------
    h = dt / substeps
    n = int(round(duration / h))
    t = np.arange(n + 1) * h
    cmds = np.zeros((n + 1, 3, C.N_SLOTS))
    for lid in external:
        rel = commands_relative if isinstance(commands_relative, bool) else bool(commands_relative.get(lid, True))
        sig = commands.get(lid, Constant(0.0 if rel else trim_values[lid]))
        base = trim_values[lid] if rel else 0.0
        for stage, off in enumerate((0.0, 0.5 * h, h)):
            cmds[:, stage, slots[lid]] = base + sig(t + off)
    hold = np.array([tp.elevator, tp.throttle])
    log = np.zeros((n + 1, K.N_LOG))
    status = np.zeros(4)
    last = K.run_closed_loop(x0, n, h, cmds, lp, elevator.as_array(), throttle.as_array(), plant.params,
                             plant.tables, onboard.params, onboard.tables, plant.engine,
                             mode, plant.surface_mode, C.INVERSION_METHODS[inversion], hold, log, status)
    rows = log[: last + 1: substeps]
    sig = {name: rows[:, col].copy() for name, col in _GLOBAL_FIELDS}
    for lid, s in slots.items():
        for name, k in _SLOT_FIELDS:
            sig[f"{lid}.{name}"] = rows[:, K.L_SLOTS + s * N_SLOT_LOG + k].copy()
    code = int(status[K.S_CODE])
    setup = SimulationSetup(chain, velocity, duration, dt, substeps, speed, altitude, gamma, derivative_mode,
                            inversion, rd2_integrator_on, nz1_thesis_denominator, settings, lift_damping,
                            plant.surface, elevator_acceleration_lift)
    meta = {"setup": setup, "trim": tp, "trim_values": trim_values, "loops": list(slots),
            "inversion_flags": int(status[K.S_ALLOC_FLAGS])}
    if code != E.OK:
        return SimulationResult(sig, STOPPED, f"stopped at t = {status[K.S_TIME]:.3f} s: "
                                + E.describe(code, status[K.S_VALUE]), float(status[K.S_TIME]), meta)
    return SimulationResult(sig, COMPLETED, "", None, meta)
