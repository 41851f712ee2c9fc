"""Minimal realisation, poles and zeros of a SISO state-space system.

python-control's ``minreal`` for state-space models needs slycot (not installed), and
cancelling poles against zeros by distance fails for the multiple reference-model poles
(their eigenvalues are only accurate to eps^(1/m)).  The block interconnections of
:mod:`.linear_models` are therefore reduced by a Kalman decomposition (staircase
algorithm) before poles and zeros are computed.
"""
from __future__ import annotations

import numpy as np

#: relative rank tolerance of the minimal realisation (cancelled modes sit at round-off level)
MINIMAL_RTOL = 1e-11


def _clean(values: np.ndarray) -> np.ndarray:
    """Sorted roots with multiple roots merged and numerically real roots made real.

    A root of multiplicity m is computed as a cluster of spread ~eps^(1/m) (1e-5 for the
    triple pole of a third-order reference model (s + 2)^3); clusters closer than
    1e-4 max(1, |s|) are replaced by their mean, which is accurate to round-off.
    """
    v = list(np.asarray(values, complex))
    out = []
    while v:
        z = v.pop(0)
        near = [w for w in v if abs(w - z) <= 1e-4 * max(1.0, abs(z))]
        for w in near:
            v.remove(w)
        out += [np.mean([z] + near)] * (1 + len(near))
    o = np.asarray(out, complex)
    tiny = np.abs(o.imag) <= 1e-7 * np.maximum(1.0, np.abs(o))
    o = np.where(tiny, o.real + 0j, o)
    return np.array(sorted(o, key=lambda z: (round(z.real, 9), -z.imag)), complex)


def _controllable_basis(A: np.ndarray, B: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of the controllable subspace (controllability staircase form).

    Orthogonal similarity transformations compress B, then the coupling block of A from
    the states found so far to the rest, step by step; a step with no singular value above
    ``tol`` ends the staircase.
    """
    n = A.shape[0]
    At, Q, k, block = A.copy(), np.eye(n), 0, B.copy()
    while k < n and block.size:
        u, sv, _ = np.linalg.svd(block, full_matrices=True)
        r = int(np.sum(sv > tol))
        if r == 0:
            break
        T = np.eye(n)
        T[k:, k:] = u
        At, Q = T.T @ At @ T, Q @ T
        block = At[k + r:, k:k + r]
        k += r
    return Q[:, :k]


def minimal_realisation(A, B, C, D, rtol: float = MINIMAL_RTOL):
    """Controllable and observable part of (A, B, C, D) by orthogonal projections.

    python-control's ``minreal`` for state-space needs slycot (not installed), and matching
    poles against zeros fails for multiple reference-model poles (their eigenvalues are
    only accurate to eps^(1/m)), so the Kalman decomposition is done here with the
    staircase algorithm: project on the controllable subspace, then on the observable
    subspace of the result.  Rank decisions use ``rtol * ||A||``: the structurally cancelled
    modes of the interconnection sit at round-off level (< 1e-13 ||A||), while genuine
    near-cancellations (e.g. gamma2 with the integrator on e, a pole/zero pair 4e-9 apart)
    stay well above it (~2e-9 ||A||).
    """
    A, B, C, D = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, C, D))
    if A.size == 0:
        return A, B, C, D
    tol = rtol * max(1.0, np.linalg.norm(A, 2))
    V = _controllable_basis(A, B, tol)
    A, B, C = V.T @ A @ V, V.T @ B, C @ V
    if A.size == 0:
        return A, B, C, D
    W = _controllable_basis(A.T, C.T, tol)
    return W.T @ A @ W, W.T @ B, C @ W, D


def minimal_zeros_poles(sys) -> tuple[np.ndarray, np.ndarray]:
    """Zeros and poles of a SISO state-space system after removing its uncontrollable and
    unobservable modes (:func:`minimal_realisation`).

    Poles are the eigenvalues of the minimal A, zeros its finite invariant zeros (QZ through
    python-control).  A minimal SISO system of order n and relative degree d has n - d
    finite zeros; d follows from the Markov parameters D, CB, CAB, ..., and the QZ values
    of largest magnitude beyond n - d (numerically infinite eigenvalues) are dropped.
    """
    import control

    A, B, C, D = minimal_realisation(sys.A, sys.B, sys.C, sys.D)
    n = A.shape[0]
    if n == 0:
        return np.zeros(0, complex), np.zeros(0, complex)
    poles = np.linalg.eigvals(A)
    d = relative_degree(A, B, C, D)
    zeros = np.array([z for z in control.ss(A, B, C, D).zeros() if np.isfinite(z)], complex)
    zeros = zeros[np.argsort(np.abs(zeros))][:n - d]
    return _clean(zeros), _clean(poles)


def relative_degree(A, B, C, D) -> int:
    """Smallest k with a Markov parameter (D for k = 0, C A^(k-1) B else) above round-off.

    After balancing A (``scipy.linalg.matrix_balance``) the round-off of C A^(k-1) B is
    bounded by k eps ||C|| ||A||^(k-1) ||B||; a parameter counts as non-zero above 1000
    times that bound (the vanishing ones sit below the bound itself).
    """
    from scipy.linalg import matrix_balance

    A, T = matrix_balance(np.asarray(A, float), permute=False)
    B = np.linalg.solve(T, np.asarray(B, float))
    C = np.asarray(C, float) @ T
    eps, nA, nBC = np.finfo(float).eps, np.linalg.norm(A, 2), np.linalg.norm(B) * np.linalg.norm(C)
    if abs(float(np.asarray(D).ravel()[0])) > 1e3 * eps * nBC:
        return 0
    v = B
    for k in range(1, A.shape[0] + 1):
        if abs(float((C @ v).ravel()[0])) > 1e3 * k * eps * nBC * nA ** (k - 1):
            return k
        v = A @ v
    return A.shape[0]
