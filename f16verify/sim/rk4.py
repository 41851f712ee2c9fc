"""Classical Runge-Kutta 4 building blocks shared by the compiled integrators (A-10)."""
from __future__ import annotations

import math

from .._jit import njit

# stage s = 1, 2, 3 (after the first) is evaluated at x + STAGE_C[s-1] * dt * k_s
STAGE_C = (0.5, 0.5, 1.0)


@njit
def stage_state(x, k_prev, c, dt, out):
    """out = x + c * dt * k_prev (the state at which the next stage derivative is evaluated)."""
    for i in range(x.shape[0]):
        out[i] = x[i] + c * dt * k_prev[i]


@njit
def first_nonfinite(x):
    """The index of the first NaN or infinite entry of ``x`` (-1: all finite), as a float for a status value."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return float(i)
    return -1.0


@njit
def combine(x, k, dt):
    """x += dt/6 (k0 + 2 k1 + 2 k2 + k3) for the stage derivatives ``k[0..3]``; False on a non-finite result."""
    finite = True
    for i in range(x.shape[0]):
        x[i] += dt / 6.0 * (k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i])
        finite = finite and math.isfinite(x[i])
    return finite
