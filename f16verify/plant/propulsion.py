"""Static thrust map T(h, Mach, throttle) (thesis 2.24-2.25, §2.1.5; spec Sec. 2.6, A-04).

Stevens & Lewis idle / military / maximum tables, bilinear in altitude and Mach; the
throttle gearing (power = 64.94*dT below 0.77, 217.38*dT - 117.38 above; thrust linear
idle->mil over power 0-50 and mil->max over 50-100) is piecewise linear in the throttle,
so the map is exactly a 3-D grid with throttle breakpoints {0, 0.77, 1}.  (The gearing
gives power 50.004 rather than 50 at 0.77; the grid takes the spec's round value.)
No power lag: the throttle actuator of Table 1 replaces it.
"""
from __future__ import annotations

from .._jit import njit
from .interp import bilin_k, cell_n

THROTTLE_BREAK = 0.77


@njit(inline="always")
def thrust_kernel(eng_tab, eng_grid, h, mach, dth):
    """Thrust [N] and the slopes dT/d(throttle) of the lower and upper throttle segment.

    At a throttle strictly inside a segment both slopes equal that segment's slope; at
    exactly 0.77 they differ (spec 2.6: the caller picks by the sign of the demand).
    """
    i, wi = cell_n(eng_grid[0], 6, h)
    j, wj = cell_n(eng_grid[1], 6, mach)
    t_idle = bilin_k(eng_tab, 0, i, wi, j, wj)
    t_mil = bilin_k(eng_tab, 1, i, wi, j, wj)
    t_max = bilin_k(eng_tab, 2, i, wi, j, wj)
    s_lo = (t_mil - t_idle) / THROTTLE_BREAK
    s_hi = (t_max - t_mil) / (1.0 - THROTTLE_BREAK)
    if dth < THROTTLE_BREAK:
        return t_idle + s_lo * dth, s_lo, s_lo
    if dth > THROTTLE_BREAK:
        return t_mil + s_hi * (dth - THROTTLE_BREAK), s_hi, s_hi
    return t_mil, s_lo, s_hi
