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
THROTTLE = (0.0, 1.0)

OK, ALPHA, ELEVATOR, MACH_NO, ALTITUDE, NOT_FINITE, THROTTLE_POS = 0, 1, 2, 3, 4, 5, 6

_NAMES = {
    ALPHA: ("angle of attack", ALPHA_DEG, "deg"),
    ELEVATOR: ("elevator deflection", ELEVATOR_DEG, "deg"),
    MACH_NO: ("Mach number", MACH, ""),
    ALTITUDE: ("altitude", ALTITUDE_M, "m"),
    THROTTLE_POS: ("throttle position", THROTTLE, ""),
}


def describe(code: int, value: float) -> str:
    """One-line reason for a status code."""
    if code == NOT_FINITE:
        return "the state became NaN or infinite (divergence)"
    return str(status_error(code, value))


def status_error(code: int, value: float) -> EnvelopeError:
    name, (lo, hi), unit = _NAMES[code]
    return EnvelopeError(name, value, lo, hi, unit)


def raise_for_status(code: int, value: float) -> None:
    if code == OK:
        return
    if code == NOT_FINITE:
        raise EnvelopeError("state", math.nan, -math.inf, math.inf)
    raise status_error(code, value)
