"""Second-order actuators with position and rate limits (thesis §2.2, Table 1, eq. 2.42, Fig. 9).

    G_A(s) = w0^2 / (s^2 + 2 zeta w0 s + w0^2),   K0 = w0^2, K1 = 2 zeta w0

State-space form with limits (spec Sec. 3, documented implementation choice), states
position u and rate w:

1. raw acceleration  w'_raw = K0 (u_cmd - u) - K1 w;
2. rate limit: w' = 0 if (w >= w_max and w'_raw > 0) or (w <= w_min and w'_raw < 0);
3. position limit: effective rate w_eff = 0 if (u >= u_max and w > 0) or (u <= u_min and w < 0);
   u' = w_eff;
4. after every integration step w is clamped to [w_min, w_max] and u to [u_min, u_max];
   when u is clamped, w is reset to 0 (no rate wind-up at a position stop).

The controller "measures" u and w_eff (sensor block, §4.3).  ``ideal`` mode: u = u_cmd.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from .._jit import ensure_kernels, njit


class ActuatorParams(NamedTuple):
    """One actuator as the compiled kernels read it (:attr:`Actuator.params`)."""

    w0: float  # rad/s
    zeta: float  # 1
    u_min: float  # rad or throttle fraction
    u_max: float
    rate_min: float  # per second
    rate_max: float


@dataclass(frozen=True)
class Actuator:
    """One actuator of Table 1 (positions in rad or throttle fraction, rates per second).

    ``ideal`` (u = u_cmd) is what the chapter-3 inversion harness assumes; the closed loop
    flies the second-order model (2.42) with its limits.
    """

    name: str
    w0: float
    zeta: float
    u_min: float
    u_max: float
    rate_min: float
    rate_max: float
    ideal: bool = False

    @property
    def k0(self) -> float:
        return self.w0**2

    @property
    def k1(self) -> float:
        return 2.0 * self.zeta * self.w0

    def poles(self) -> np.ndarray:
        """Roots of s^2 + 2 zeta w0 s + w0^2 (§2.2.1-2.2.2), most negative first."""
        return np.sort(np.roots([1.0, self.k1, self.k0]).real)

    def transfer_function(self):
        import control

        return control.tf([self.k0], [1.0, self.k1, self.k0])

    @property
    def params(self) -> ActuatorParams:
        """The kernel record of this actuator."""
        return ActuatorParams(float(self.w0), float(self.zeta), float(self.u_min), float(self.u_max),
                              float(self.rate_min), float(self.rate_max))

    def with_ideal(self, ideal: bool = True) -> "Actuator":
        return replace(self, ideal=ideal)


ELEVATOR = Actuator("elevator", 20.0, 1.2, math.radians(-25.0), math.radians(25.0),
                    math.radians(-60.0), math.radians(60.0))
THROTTLE = Actuator("throttle", 3.0, 1.2, 0.0, 1.0, -0.3, 0.4)


@njit
def effective_rate(u, w, p):
    """Rate seen at the output: zero while pushing against a position stop (rule 3)."""
    if (u >= p.u_max and w > 0.0) or (u <= p.u_min and w < 0.0):
        return 0.0
    return w


@njit
def actuator_derivative(u, w, u_cmd, p):
    """(u', w') of the limited second-order actuator (rules 1-3)."""
    k0 = p.w0 * p.w0
    k1 = 2.0 * p.zeta * p.w0
    acc = k0 * (u_cmd - u) - k1 * w
    if (w >= p.rate_max and acc > 0.0) or (w <= p.rate_min and acc < 0.0):
        acc = 0.0
    return effective_rate(u, w, p), acc


@njit
def actuator_clamp(u, w, p):
    """Post-step clamps (rule 4); returns the corrected (u, w)."""
    if w > p.rate_max:
        w = p.rate_max
    elif w < p.rate_min:
        w = p.rate_min
    if u > p.u_max:
        u, w = p.u_max, 0.0
    elif u < p.u_min:
        u, w = p.u_min, 0.0
    return u, w


@njit
def simulate_actuator_kernel(p, t, u_cmd, u0, out_u, out_w):
    """RK4 of one actuator alone over the time grid ``t`` with sampled command ``u_cmd``.

    The command is held constant over each step (zero-order hold at the step start).
    """
    u, w = u0, 0.0
    out_u[0], out_w[0] = u, effective_rate(u, w, p)
    for k in range(t.shape[0] - 1):
        h = t[k + 1] - t[k]
        c = u_cmd[k]
        d1u, d1w = actuator_derivative(u, w, c, p)
        d2u, d2w = actuator_derivative(u + 0.5 * h * d1u, w + 0.5 * h * d1w, c, p)
        d3u, d3w = actuator_derivative(u + 0.5 * h * d2u, w + 0.5 * h * d2w, c, p)
        d4u, d4w = actuator_derivative(u + h * d3u, w + h * d3w, c, p)
        u += h / 6.0 * (d1u + 2.0 * d2u + 2.0 * d3u + d4u)
        w += h / 6.0 * (d1w + 2.0 * d2w + 2.0 * d3w + d4w)
        u, w = actuator_clamp(u, w, p)
        out_u[k + 1], out_w[k + 1] = u, effective_rate(u, w, p)


def actuator_response(actuator: Actuator, t: np.ndarray, command: np.ndarray,
                      initial: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and rate of the limited actuator (rules 1-4) under a sampled ``command`` on grid ``t``.

    ``t`` [s], ``command`` and ``initial`` in the actuator's unit (rad or throttle fraction);
    the command is held over each step.  Returns ``(position, rate)``.
    """
    t, command = np.asarray(t, float), np.asarray(command, float)
    ensure_kernels()
    pos, rate = np.empty(t.size), np.empty(t.size)
    simulate_actuator_kernel(actuator.params, t, command, float(initial), pos, rate)
    return pos, rate


def step_response(actuator: Actuator, amplitude: float, *, t_step: float = 1.0, duration: float = 3.0,
                  dt: float = 1e-4, initial: float = 0.0) -> dict[str, np.ndarray]:
    """Response of the actuator to a step from ``initial`` to ``initial + amplitude`` at ``t_step``.

    Parameters
    ----------
    actuator : Actuator
        :data:`ELEVATOR` (rad) or :data:`THROTTLE` (fraction), or a variant of them.
    amplitude, initial : float
        Step size and start value in the actuator's unit.
    t_step, duration, dt : float
        Step time, length and sample time of the response [s] (A-09: step at 1 s).

    Returns
    -------
    dict
        ``t``, ``cmd``, ``position``, ``rate`` as numpy arrays.

    Examples
    --------
    >>> r = step_response(ELEVATOR, math.radians(5.0), duration=3.0)
    >>> round(math.degrees(r["position"][-1]), 4), bool(r["rate"].max() <= ELEVATOR.rate_max)
    (5.0, True)
    """
    n = int(round(duration / dt)) + 1
    t = np.linspace(0.0, duration, n)
    cmd = np.where(t >= t_step - 1e-12, initial + amplitude, initial)
    if actuator.ideal:
        return {"t": t, "cmd": cmd, "position": cmd.copy(), "rate": np.gradient(cmd, t)}
    pos, rate = actuator_response(actuator, t, cmd, initial)
    return {"t": t, "cmd": cmd, "position": pos, "rate": rate}
