"""Sums, products and small least-squares solves whose results do not depend on the CPU.

A BLAS (``@``, ``np.dot``, ``np.linalg``, ``np.polyfit``) picks its kernel by the CPU and adds
the terms of a dot product in the order its kernel's vector width and blocking dictate, so its
last bits change from one CPU to another; after a cancellation (a speed minus the previous
window's speed) those last bits become the leading ones.  Here:

* a dot product or sum of one vector is :func:`math.fsum` of the (correctly rounded, elementwise)
  products: exactly rounded, so the order of the terms cannot matter;
* the many dot products of a Gram matrix are numpy's pairwise sums along contiguous rows, whose
  order numpy's source fixes (:func:`_row_sums`);
* a matrix-vector product with few columns is accumulated column by column in a fixed order
  (elementwise IEEE operations, the same on every CPU);
* the small symmetric positive-definite systems of the normal equations are solved by a
  Cholesky factorisation in plain Python floats, in a fixed order.

Index convention: ``A[i, j]`` is sample i, column (basis function) j.
"""

from __future__ import annotations

import math

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> float:
    """``sum_i a_i b_i``, exactly rounded (1-D arrays of the same length)."""
    return math.fsum((np.asarray(a, dtype=float) * np.asarray(b, dtype=float)).tolist())


def total(a: np.ndarray) -> float:
    """``sum_i a_i``, exactly rounded."""
    return math.fsum(np.asarray(a, dtype=float).ravel().tolist())


def mean(a: np.ndarray) -> float:
    """Mean of ``a``: its exactly rounded sum over its size."""
    a = np.asarray(a, dtype=float)
    return total(a) / a.size


def _row_sums(M: np.ndarray) -> np.ndarray:
    """Sum of each row of the C-contiguous 2-D ``M`` by numpy's pairwise summation, whose order
    (blocks of 128 terms in eight fixed accumulators, halved recursively) is fixed by numpy's
    source and the row length, not by the CPU's vector width (it is plain C, compiled without
    reassociation; checked with numpy's SIMD dispatch switched off).  Relative rounding
    ~log2(N) eps of the sum of magnitudes: as accurate as a BLAS, and ~50 times faster here
    than :func:`math.fsum` for the thousands-by-tens design matrices of the spectral fits."""
    return np.add.reduce(np.ascontiguousarray(M), axis=1)


def gram(A: np.ndarray) -> np.ndarray:
    """``A^T A`` (columns x columns), each entry a fixed-order sum (:func:`_row_sums`)."""
    cols = np.ascontiguousarray(np.asarray(A, dtype=float).T)
    p = cols.shape[0]
    G = np.empty((p, p))
    for j in range(p):
        G[j, j:] = G[j:, j] = _row_sums(cols[j] * cols[j:])
    return G


def transpose_times(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``A^T b`` (one entry per column of A), each entry a fixed-order sum (:func:`_row_sums`)."""
    return _row_sums(np.asarray(A, dtype=float).T * np.asarray(b, dtype=float))


def times(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A x`` (one entry per row of A) accumulated over the columns in order 0, 1, ...; for the
    few columns of a design matrix (tens), so rounding stays at a few ulp of the largest term."""
    A = np.asarray(A, dtype=float)
    out = np.zeros(A.shape[0])
    for j, xj in enumerate(np.asarray(x, dtype=float).tolist()):
        out += A[:, j] * xj
    return out


def cholesky(G: np.ndarray) -> list[list[float]]:
    """Lower-triangular L with L L^T = G (G symmetric positive definite, small); ValueError when
    G is not numerically positive definite."""
    p = G.shape[0]
    g = np.asarray(G, dtype=float).tolist()
    L = [[0.0] * p for _ in range(p)]
    for j in range(p):
        d = g[j][j] - math.fsum(L[j][k] * L[j][k] for k in range(j))
        if not d > 0.0:
            raise ValueError("normal equations not positive definite (columns linearly dependent)")
        L[j][j] = math.sqrt(d)
        for i in range(j + 1, p):
            L[i][j] = (g[i][j] - math.fsum(L[i][k] * L[j][k] for k in range(j))) / L[j][j]
    return L


def cholesky_solve(L: list[list[float]], r: np.ndarray) -> np.ndarray:
    """x with L L^T x = r (L from :func:`cholesky`)."""
    p = len(L)
    y = [0.0] * p
    for i, ri in enumerate(np.asarray(r, dtype=float).tolist()):
        y[i] = (ri - math.fsum(L[i][k] * y[k] for k in range(i))) / L[i][i]
    x = [0.0] * p
    for i in range(p - 1, -1, -1):
        x[i] = (y[i] - math.fsum(L[k][i] * x[k] for k in range(i + 1, p))) / L[i][i]
    return np.array(x)


def inverse_diagonal(G: np.ndarray) -> np.ndarray:
    """Diagonal of G^-1 (G symmetric positive definite, small): column j of the inverse solved
    from the Cholesky factor of G."""
    L = cholesky(G)
    p = len(L)
    return np.array([cholesky_solve(L, np.eye(p)[j])[j] for j in range(p)])


def least_squares(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Least-squares solution of A x = b (A tall, full rank, a few tens of columns) by the
    normal equations of the column-normalised A, solved by Cholesky.  The columns of the
    analyses (Legendre trends, sines and cosines over many periods, polynomials on centred
    abscissae) are nearly orthogonal after normalisation, so squaring the condition number costs
    nothing that matters (checked against numpy's lstsq in the tests)."""
    A = np.asarray(A, dtype=float)
    norm = np.sqrt(_row_sums(A.T * A.T))
    norm[norm == 0] = 1.0
    An = A / norm
    return cholesky_solve(cholesky(gram(An)), transpose_times(An, b)) / norm
