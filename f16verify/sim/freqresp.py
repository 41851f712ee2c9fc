"""Compiled frequency response of a single-input single-output state-space model.

L(j w) = c (j w I - A)^-1 b + d at every frequency of a grid, each by Gaussian elimination with
partial pivoting of j w I - A: the algorithm of LAPACK's ``zgesv`` (the pivot is the entry of
largest |Re| + |Im|, as LAPACK's ``izamax`` chooses it), written out so that one compiled call
serves every frequency.  numpy's batched solve of the same systems pays its dispatch per call
and per matrix; this kernel is 2.5 times faster for 1000 frequencies of a 16-state real loop and
four times faster for the few frequencies of a crossover refinement (analysis/margins.py).
The two agree to 4e-13 relative; against a 40-digit solve (10 loops, 8 frequencies each)
this one is within 1.2e-13, numpy's within 0.8e-13.

Orthogonal reductions (Hessenberg or Schur form first, then an O(n^2) solve per frequency) are
faster still but lose accuracy on the real loops, whose state mixes speeds, angles and
altitudes in SI units: 3e-9 relative (Hessenberg), 4e-10 after balancing, measured against the
40-digit solve.  Elimination on the matrix as it is keeps the accuracy of the dense solve.
"""
from __future__ import annotations

import numpy as np

from .._jit import ensure_kernels, njit


@njit
def _response(A, b, c, d, omega, out):
    """``out[k] = c (j omega[k] I - A)^-1 b + d`` for real ``A`` (n x n), ``b``, ``c`` (n) and ``d``;
    returns the index of the first frequency where j w I - A is exactly singular (a zero pivot,
    as LAPACK's ``info > 0``), else -1."""
    n = A.shape[0]
    M = np.empty((n, n), np.complex128)
    x = np.empty(n, np.complex128)
    for k in range(omega.size):
        jw = 1j * omega[k]
        for i in range(n):
            for j in range(n):
                M[i, j] = -A[i, j]
            M[i, i] += jw
            x[i] = b[i]
        for col in range(n - 1):  # forward elimination with row interchanges
            p = col
            largest = abs(M[col, col].real) + abs(M[col, col].imag)
            for i in range(col + 1, n):
                size = abs(M[i, col].real) + abs(M[i, col].imag)
                if size > largest:
                    largest, p = size, i
            if p != col:
                for j in range(col, n):
                    M[col, j], M[p, j] = M[p, j], M[col, j]
                x[col], x[p] = x[p], x[col]
            if M[col, col] == 0.0:
                return k
            inverse = 1.0 / M[col, col]
            for i in range(col + 1, n):
                factor = M[i, col] * inverse
                if factor != 0.0:
                    for j in range(col + 1, n):
                        M[i, j] -= factor * M[col, j]
                    x[i] -= factor * x[col]
        if M[n - 1, n - 1] == 0.0:
            return k
        for i in range(n - 1, -1, -1):  # back substitution
            s = x[i]
            for j in range(i + 1, n):
                s -= M[i, j] * x[j]
            x[i] = s / M[i, i]
        y = d + 0j
        for i in range(n):
            y += c[i] * x[i]
        out[k] = y
    return -1


def siso_response(A, b, c, d: float, omega) -> np.ndarray:
    """L(j w) = c (j w I - A)^-1 b + d at each frequency.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix (real, n >= 1).
    b, c : array_like, shape (n,)
        Input and output vectors.
    d : float
        Feedthrough.
    omega : array_like
        Frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex, shape of ``omega`` (at least 1-d)

    Raises
    ------
    numpy.linalg.LinAlgError
        j w I - A is exactly singular at a frequency (an eigenvalue j w on the axis), as
        ``numpy.linalg.solve`` raises it.
    """
    ensure_kernels()
    w = np.atleast_1d(np.asarray(omega, float))
    out = np.empty(w.size, np.complex128)
    singular = _response(np.ascontiguousarray(A, float), np.ascontiguousarray(np.ravel(b), float),
                         np.ascontiguousarray(np.ravel(c), float), float(d), np.ascontiguousarray(w.ravel()), out)
    if singular >= 0:
        raise np.linalg.LinAlgError(f"Singular matrix: j w I - A at w = {w.ravel()[singular]:g} rad/s")
    return out.reshape(w.shape)
