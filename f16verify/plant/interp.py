"""Multilinear table interpolation for the compiled kernels.

``cell_n`` locates a query in a strictly increasing breakpoint vector; the lookups take
(index, weight) pairs so that one cell search serves every table on the same grid
(all beta = 0 tables share the alpha breakpoints).  At a breakpoint the value equals
the table entry exactly (weight 0 or 1).  A query outside the grid is clamped to the
edge: callers check the envelope *before* the lookup and report it; the clamp only
guarantees that an out-of-range query never reads outside an array.
"""
from __future__ import annotations

from .._jit import njit


@njit
def cell_n(grid, n, x):
    """Return ``(i, w)`` with ``grid[i] <= x <= grid[i+1]`` and ``w`` in [0, 1], on the first ``n``
    entries of ``grid`` (rows of a padded grid array).

    The right-hand cell is chosen at an interior breakpoint (the slope used by the
    ``exact`` derivative mode is then that of the cell above the breakpoint).
    """
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - grid[lo]) / (grid[lo + 1] - grid[lo])


@njit
def bilin_k(tab, k, i, wi, j, wj):
    """Bilinear interpolation of table ``k`` of a table stack ``tab[k, i, j]``."""
    a = tab[k, i, j] + wj * (tab[k, i, j + 1] - tab[k, i, j])
    b = tab[k, i + 1, j] + wj * (tab[k, i + 1, j + 1] - tab[k, i + 1, j])
    return a + wi * (b - a)


@njit
def lin_k(tab, k, i, w):
    """Linear interpolation of the alpha-only table ``k`` (column 0 of the stack)."""
    return tab[k, i, 0] + w * (tab[k, i + 1, 0] - tab[k, i, 0])


@njit
def lin_row_k(tab, k, j, w):
    """Linear interpolation of the eta-only table ``k`` (row 0 of the stack)."""
    return tab[k, 0, j] + w * (tab[k, 0, j + 1] - tab[k, 0, j])


@njit
def bilin_slopes_k(tab, k, ga, ge, i, wi, j, wj):
    """Partial derivatives of the bilinear interpolant of table ``k`` (per grid unit)."""
    di = ((1.0 - wj) * (tab[k, i + 1, j] - tab[k, i, j]) + wj * (tab[k, i + 1, j + 1] - tab[k, i, j + 1])) / (
        ga[i + 1] - ga[i])
    dj = ((1.0 - wi) * (tab[k, i, j + 1] - tab[k, i, j]) + wi * (tab[k, i + 1, j + 1] - tab[k, i + 1, j])) / (
        ge[j + 1] - ge[j])
    return di, dj
