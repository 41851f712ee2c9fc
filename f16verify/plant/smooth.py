"""Smooth (C2) representation of the TP-1538 tables: interpolating cubic splines as per-cell polynomials.

Beyond the thesis (its §6.2 item 2, spec EXT-02).  The multilinear tables of §2.1.6 have
piecewise-constant first and vanishing second derivatives, which is why the thesis drops the
gamma RD-3 and n_z RD-2 loops (§3.2.9, §3.2.11).  Here every table gets an *interpolating*
cubic spline with not-a-knot end conditions (``scipy.interpolate.make_interp_spline``), in
two dimensions the tensor product of such splines (alpha first, then eta; interpolation
along the two axes commutes).  It passes through every table entry, is twice continuously
differentiable inside the grid, and on each table cell it is exactly one bicubic polynomial

    f(a, e) = sum_{m,n=0..3} c[m, n] (a - a_i)^m (e - e_j)^n     (a, e in deg)

so the compiled kernel evaluates values and analytic first and second partials from 16
numbers per cell (:func:`poly2`, :func:`poly1_alpha`, :func:`poly1_eta`).

Layout of the coefficient array ``sc[k, i, j, m, n]`` (``AeroTables.smooth``), cells on the
same grids as the multilinear tables (:mod:`.tables`):

* ``k = S_CXD, S_CZD, S_CMD``: C_X,d, C_Z,d, C_m,d on ALPHA1 x DH1 (19 x 4 cells);
* ``k = S_DS``: the deep-stall increment on ALPHA1 x DH3 (19 x 6 cells; zero for Russell);
* ``k = S_ETA_EL``: eta_el on DH1, stored at i = 0, m = 0 (a polynomial in eta only);
* ``k = S_LEF_X ... S_DCM``: the alpha-only tables in the order of ``tables._ALPHA_TABLES``,
  stored at j = 0, n = 0.  The leading-edge-flap tables are fitted on their native ALPHA2
  grid (-20...45 deg) and *held* above 45 deg (A-06): the cells above 45 deg carry the
  constant 45-deg value, i.e. the smooth surface is spline(min(alpha, 45 deg)), the same
  hold as the multilinear build-up (value continuous, slope zero above 45 deg).

The build-up (2.29)-(2.33) itself -- the eta_el factor, the lef bracket, the damping terms,
the cg transfer and the deep-stall table -- is unchanged: only the interpolant of each
table differs (:func:`f16verify.plant.aerodynamics.coefficients_kernel`, mode ``smooth``).
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import njit

S_CXD, S_CZD, S_CMD, S_DS, S_ETA_EL = 0, 1, 2, 3, 4
S_ALPHA0 = 5  # alpha-only table n (order of tables._ALPHA_TABLES) is S_ALPHA0 + n
N_SMOOTH = S_ALPHA0 + 10
MAX_ALPHA_CELLS, MAX_ETA_CELLS = 19, 6


def _local_cubics(x: np.ndarray, values: np.ndarray, axis: int = 0) -> np.ndarray:
    """Per-cell cubic coefficients of the not-a-knot interpolating spline along ``axis``.

    Returns shape ``(len(x) - 1, 4) + other axes``: ``out[i, m]`` multiplies ``(x - x_i)^m``.
    The spline's derivatives are taken at each cell's midpoint (inside one polynomial piece:
    the spline knots are a subset of the breakpoints) and re-expanded about the cell's left
    breakpoint, which is exact for a cubic.
    """
    from scipy.interpolate import make_interp_spline

    x = np.asarray(x, float)
    v = np.moveaxis(np.asarray(values, float), axis, 0)
    spl = make_interp_spline(x, v, k=3)  # bc_type=None: not-a-knot
    n = x.size - 1
    out = np.zeros((n, 4) + v.shape[1:])
    for i in range(n):
        h = x[i + 1] - x[i]
        xm = x[i] + 0.5 * h
        taylor = [spl(xm, nu=d) / math.factorial(d) for d in range(4)]  # about the midpoint
        for m in range(4):  # (x - xm)^d = (t - h/2)^d with t = x - x_i
            out[i, m] = sum(taylor[d] * math.comb(d, m) * (-0.5 * h) ** (d - m) for d in range(m, 4))
    return out


def bicubic_cells(x: np.ndarray, y: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Bicubic cell coefficients ``c[i, j, m, n]`` of the tensor-product interpolating spline."""
    a = _local_cubics(x, values, axis=0)  # (nx-1, 4, ny): alpha polynomials per eta breakpoint
    b = _local_cubics(y, a, axis=2)  # (ny-1, 4, nx-1, 4): then along eta
    return np.transpose(b, (2, 0, 3, 1))  # (i, j, m, n)


def cubic_cells(x: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Cubic cell coefficients ``c[i, m]`` of the 1-D interpolating spline."""
    return _local_cubics(x, values)


def smooth_coefficients(alpha: np.ndarray, alpha2: np.ndarray, dh1: np.ndarray, dh3: np.ndarray,
                        elevator_tables: list[np.ndarray], ds: np.ndarray, eta_el: np.ndarray,
                        alpha_tables: list[tuple[np.ndarray, bool]]) -> np.ndarray:
    """The array ``sc`` of the module docstring from the raw tables (degrees).

    ``elevator_tables``: C_X,d, C_Z,d, C_m,d on alpha x dh1; ``ds`` on alpha x dh3;
    ``alpha_tables``: (values, defined on ALPHA2 and held above 45 deg) in the S_ALPHA0 order.
    """
    sc = np.zeros((N_SMOOTH, MAX_ALPHA_CELLS, MAX_ETA_CELLS, 4, 4))
    for k, v in zip((S_CXD, S_CZD, S_CMD), elevator_tables):
        sc[k, :, :dh1.size - 1] = bicubic_cells(alpha, dh1, v)
    sc[S_DS, :, :dh3.size - 1] = bicubic_cells(alpha, dh3, ds)
    sc[S_ETA_EL, 0, :dh1.size - 1, 0, :] = cubic_cells(dh1, eta_el)
    for n, (v, on_alpha2) in enumerate(alpha_tables):
        k = S_ALPHA0 + n
        grid = alpha2 if on_alpha2 else alpha
        cells = cubic_cells(grid, v)
        sc[k, :cells.shape[0], 0, :, 0] = cells
        if on_alpha2:  # hold above 45 deg: constant cells
            sc[k, cells.shape[0]:, 0, 0, 0] = v[-1]
    sc.setflags(write=False)
    return sc


# ----------------------------------------------------------------------------- compiled evaluation
@njit
def poly2(sc, k, i, x, j, y):
    """Bicubic cell (i, j) of table ``k`` at offsets x = a - a_i, y = e - e_j (deg).

    Returns ``(f, f_a, f_e, f_aa, f_ee, f_ae)`` per degree (and degree squared).
    """
    f = fa = fe = faa = fee = fae = 0.0
    xm1 = 0.0  # x^(m-1)
    xm2 = 0.0  # x^(m-2)
    xm = 1.0  # x^m
    for m in range(4):
        c0, c1, c2, c3 = sc[k, i, j, m, 0], sc[k, i, j, m, 1], sc[k, i, j, m, 2], sc[k, i, j, m, 3]
        g = c0 + y * (c1 + y * (c2 + y * c3))
        g1 = c1 + y * (2.0 * c2 + 3.0 * y * c3)
        g2 = 2.0 * c2 + 6.0 * y * c3
        f += xm * g
        fe += xm * g1
        fee += xm * g2
        fa += m * xm1 * g
        fae += m * xm1 * g1
        faa += m * (m - 1) * xm2 * g
        xm2 = xm1
        xm1 = xm
        xm = xm * x
    return f, fa, fe, faa, fee, fae


@njit
def poly1_alpha(sc, k, i, x):
    """Cubic alpha-only table ``k`` in cell i at x = a - a_i: ``(f, f_a, f_aa)`` (per deg)."""
    c0, c1, c2, c3 = sc[k, i, 0, 0, 0], sc[k, i, 0, 1, 0], sc[k, i, 0, 2, 0], sc[k, i, 0, 3, 0]
    return (c0 + x * (c1 + x * (c2 + x * c3)), c1 + x * (2.0 * c2 + 3.0 * x * c3), 2.0 * c2 + 6.0 * x * c3)


@njit
def poly1_eta(sc, k, j, y):
    """Cubic eta-only table ``k`` in cell j at y = e - e_j: ``(f, f_e, f_ee)`` (per deg)."""
    c0, c1, c2, c3 = sc[k, 0, j, 0, 0], sc[k, 0, j, 0, 1], sc[k, 0, j, 0, 2], sc[k, 0, j, 0, 3]
    return (c0 + y * (c1 + y * (c2 + y * c3)), c1 + y * (2.0 * c2 + 3.0 * y * c3), 2.0 * c2 + 6.0 * y * c3)
