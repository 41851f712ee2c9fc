"""Validity envelope of the model (spec Sec. 2.7.3) and the status codes the kernels report.

Compiled kernels cannot raise rich exceptions, so they return a status code and the
offending value; :func:`raise_for_status` turns them into :class:`EnvelopeError`.
"""
from __future__ import annotations

import math

from ..errors import EnvelopeError

ALPHA_DEG = (-20.0, 90.0)
ELEVATOR_DEG = (-25.0, 25.0)
MACH = (0.1, 0.6)
ALTITUDE_M = (0.0, 20000.0)
# How far below sea level a *simulated* flight may sink before it has left the envelope [m].  A
# flight trimmed at 0 m sinks by round-off (1.2e-10 m, q1 at 120 m/s) or by a small model
# mismatch (0.1-0.6 mm in 60 s, a smooth-surface plant under the multilinear on-board model):
# with a bound of exactly 0 m these runs stopped.  The model is evaluated at 0 m there (the ISA
# and the engine table start at 0 m, and the altitude enters nothing else), so the run goes on.
# A real descent passes -1 m within seconds (150 m/s at a flight-path angle of 0.4 deg sinks
# 1 m/s; the gamma3/nz2 loops, which diverge, pass it near 1 s) and still stops the run.  Trims and linearisations keep the strict bound (one-sided differences at 0 m).
SEA_LEVEL_TOLERANCE_M = 1.0
THROTTLE = (0.0, 1.0)

OK, ALPHA, ELEVATOR, MACH_NO, ALTITUDE, NOT_FINITE, THROTTLE_POS = 0, 1, 2, 3, 4, 5, 6

_NAMES = {
    ALPHA: ("angle of attack", ALPHA_DEG, "deg"),
    ELEVATOR: ("elevator deflection", ELEVATOR_DEG, "deg"),
    MACH_NO: ("Mach number", MACH, ""),
    ALTITUDE: ("altitude", ALTITUDE_M, "m"),
    THROTTLE_POS: ("throttle position", THROTTLE, ""),
}


def describe(code: int, value: float, names: tuple[str, ...] = ()) -> str:
    """One-line reason for a status code; for a non-finite stop whose ``value`` is the index of the first
    non-finite state variable (a kernel's report), ``names`` names it."""
    if code == NOT_FINITE:
        if names and math.isfinite(value) and 0 <= value < len(names) and value == int(value):
            return f"the state became NaN or infinite (divergence): {names[int(value)]} first"
        return "the state became NaN or infinite (divergence)"
    return str(status_error(code, value))


def status_error(code: int, value: float) -> EnvelopeError:
    name, (lo, hi), unit = _NAMES[code]
    return EnvelopeError(name, value, lo, hi, unit)


def raise_for_status(code: int, value: float) -> None:
    if code == OK:
        return
    if code == NOT_FINITE:
        exc = EnvelopeError("state", math.nan, -math.inf, math.inf)
        exc.args = ("a value of the model became NaN or infinite: "
                    f"{'no finite value' if not math.isfinite(value) else f'{value:.6g}'} where a finite one is needed",)
        raise exc
    raise status_error(code, value)
