"""International Standard Atmosphere, 0-20 km (thesis eqs. 2.19-2.21, spec Sec. 2.4).

Troposphere (0-11 km) polytropic, lower stratosphere (11-20 km) isothermal, with the
printed constants.  ``g0`` and ``R`` are the values that reproduce every printed digit
of the exponents 5.25588 and 0.000157688 (R-03).
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .._jit import njit
from ..errors import EnvelopeError

G0 = 9.80665  # m/s^2
R_AIR = 287.053  # J/(kg K)
KAPPA = 1.4  # isentropic exponent
T0, P0, RHO0 = 288.15, 101325.0, 1.225
LAPSE = 0.0065  # K/m
EXP_P, EXP_RHO = 5.25588, 4.25588  # printed (2.19)
H11, T11, P11, RHO11 = 11000.0, 216.65, 22632.0, 0.364
K_STRAT = 0.000157688  # 1/m, printed (2.20)
N_TR = 1.0 / (1.0 - LAPSE * R_AIR / G0)  # polytropic exponent implied by (2.19), ~1.235
H_MIN, H_MAX = 0.0, 20000.0


@njit
def isa(h: float) -> tuple[float, float, float, float]:
    """Temperature [K], pressure [Pa], density [kg/m^3], speed of sound [m/s] at altitude h [m].

    No range check here (the callers check the envelope); eqs. (2.19)-(2.21).
    """
    if h <= H11:
        base = 1.0 - LAPSE * h / T0
        temp = T0 - LAPSE * h
        p = P0 * base**EXP_P
        rho = RHO0 * base**EXP_RHO
    else:
        ex = math.exp(-K_STRAT * (h - H11))
        temp = T11
        p = P11 * ex
        rho = RHO11 * ex
    return temp, p, rho, math.sqrt(KAPPA * R_AIR * temp)


class Atmosphere(NamedTuple):
    temperature: float
    pressure: float
    density: float
    speed_of_sound: float


def atmosphere(h: float) -> Atmosphere:
    """ISA state at altitude ``h`` [m]; raises :class:`EnvelopeError` outside 0-20 km."""
    if not (H_MIN <= h <= H_MAX) or math.isnan(h):
        raise EnvelopeError("altitude", h, H_MIN, H_MAX, "m")
    return Atmosphere(*isa(float(h)))


def mach(speed: float, h: float) -> float:
    """Mach number V/a (2.21)."""
    return speed / atmosphere(h).speed_of_sound
