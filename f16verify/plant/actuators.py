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
from dataclasses import dataclass

import numpy as np

from .._jit import njit

# parameter vector layout: w0, zeta, u_min, u_max, w_min, w_max, ideal (0/1)
A_W0, A_ZETA, A_UMIN, A_UMAX, A_WMIN, A_WMAX, A_IDEAL = range(7)


@dataclass(frozen=True)
class Actuator:
    """One actuator of Table 1 (positions in rad or throttle fraction, rates per second)."""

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

    def as_array(self) -> np.ndarray:
        return np.array([self.w0, self.zeta, self.u_min, self.u_max, self.rate_min, self.rate_max,
                         1.0 if self.ideal else 0.0])

    def with_ideal(self, ideal: bool = True) -> "Actuator":
        from dataclasses import replace

        return replace(self, ideal=ideal)


ELEVATOR = Actuator("elevator", 20.0, 1.2, math.radians(-25.0), math.radians(25.0),
                    math.radians(-60.0), math.radians(60.0))
THROTTLE = Actuator("throttle", 3.0, 1.2, 0.0, 1.0, -0.3, 0.4)


@njit
def effective_rate(u, w, p):
    """Rate seen at the output: zero while pushing against a position stop (rule 3)."""
    if (u >= p[A_UMAX] and w > 0.0) or (u <= p[A_UMIN] and w < 0.0):
        return 0.0
    return w


@njit
def actuator_derivative(u, w, u_cmd, p):
    """(u', w') of the limited second-order actuator (rules 1-3)."""
    k0 = p[A_W0] * p[A_W0]
    k1 = 2.0 * p[A_ZETA] * p[A_W0]
    acc = k0 * (u_cmd - u) - k1 * w
    if (w >= p[A_WMAX] and acc > 0.0) or (w <= p[A_WMIN] and acc < 0.0):
        acc = 0.0
    return effective_rate(u, w, p), acc


@njit
def actuator_clamp(u, w, p):
    """Post-step clamps (rule 4); returns the corrected (u, w)."""
    if w > p[A_WMAX]:
        w = p[A_WMAX]
    elif w < p[A_WMIN]:
        w = p[A_WMIN]
    if u > p[A_UMAX]:
        u, w = p[A_UMAX], 0.0
    elif u < p[A_UMIN]:
        u, w = p[A_UMIN], 0.0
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


def step_response(actuator: Actuator, amplitude: float, *, t_step: float = 1.0, duration: float = 3.0,
                  dt: float = 1e-4, initial: float = 0.0) -> dict[str, np.ndarray]:
    """Response of the limited actuator to a step from ``initial`` to ``initial + amplitude`` at ``t_step``.

    Returns ``t``, ``cmd``, ``position``, ``rate`` (A-09: step at 1 s).
    """
    n = int(round(duration / dt)) + 1
    t = np.linspace(0.0, duration, n)
    cmd = np.where(t >= t_step - 1e-12, initial + amplitude, initial)
    pos, rate = np.empty(n), np.empty(n)
    if actuator.ideal:
        return {"t": t, "cmd": cmd, "position": cmd.copy(), "rate": np.gradient(cmd, t)}
    simulate_actuator_kernel(actuator.as_array(), t, cmd, float(initial), pos, rate)
    return {"t": t, "cmd": cmd, "position": pos, "rate": rate}
