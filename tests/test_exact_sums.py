"""The CPU-independent sums and solves of the analyses: exact where they claim to be, as accurate
as numpy's where they do not, and the same bits whichever BLAS kernel or numpy SIMD path runs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest

from pipeline.analysis import exact_sums as ex
from pipeline.store import provenance

EPS = np.finfo(float).eps


def _exact_dot(a: np.ndarray, b: np.ndarray) -> Fraction:
    return sum((Fraction(float(x)) * Fraction(float(y)) for x, y in zip(a, b, strict=True)), Fraction(0))


def test_dot_is_the_exactly_rounded_sum_of_the_products_in_any_order():
    rng = np.random.default_rng(3)
    # terms of both signs over 12 decades: a naive sum loses digits, an exactly rounded one does not
    a = rng.standard_normal(500) * 10.0 ** rng.integers(-6, 6, 500)
    b = rng.standard_normal(500)
    # each product is rounded once (IEEE), then the sum of the rounded products is exactly rounded
    products = a * b
    exact = sum((Fraction(float(p)) for p in products), Fraction(0))
    assert ex.dot(a, b) == float(exact)
    perm = rng.permutation(a.size)
    assert ex.dot(a[perm], b[perm]) == ex.dot(a, b)
    assert ex.total(products[::-1]) == ex.total(products) == float(exact)


def test_gram_and_transpose_times_are_within_pairwise_rounding_of_the_exact_sums():
    rng = np.random.default_rng(4)
    A, b = rng.standard_normal((3000, 5)), rng.standard_normal(3000)
    G, r = ex.gram(A), ex.transpose_times(A, b)
    assert np.array_equal(G, G.T)
    for j in range(5):
        scale = float(np.sum(np.abs(A[:, j] * b)))
        # pairwise summation: error <= ~log2(N) eps of the sum of magnitudes (N = 3000, log2 N < 12)
        assert abs(r[j] - float(_exact_dot(A[:, j], b))) <= 12 * EPS * scale
        for k in range(5):
            scale = float(np.sum(np.abs(A[:, j] * A[:, k])))
            assert abs(G[j, k] - float(_exact_dot(A[:, j], A[:, k]))) <= 12 * EPS * scale


def test_times_adds_the_columns_in_order():
    rng = np.random.default_rng(5)
    A, x = rng.standard_normal((200, 7)), rng.standard_normal(7)
    expected = np.array([float(_exact_dot(row, x)) for row in A])
    scale = np.abs(A) @ np.abs(x)
    # 7 sequential additions: error <= 7 eps of the sum of magnitudes
    assert np.all(np.abs(ex.times(A, x) - expected) <= 7 * EPS * scale)


def test_least_squares_matches_numpy_lstsq_on_a_design_matrix():
    t = np.linspace(-1.0, 1.0, 4000)
    A = np.column_stack(
        [np.polynomial.legendre.legvander(t, 3), np.cos(2 * np.pi * 7.3 * t), np.sin(2 * np.pi * 7.3 * t)]
    )
    rng = np.random.default_rng(6)
    b = A @ np.array([0.3, -1.0, 0.2, 0.05, 1.7, -0.4]) + 1e-3 * rng.standard_normal(t.size)
    x = ex.least_squares(A, b)
    ref = np.linalg.lstsq(A, b, rcond=None)[0]
    # normal equations of the column-normalised matrix: error ~ cond^2 eps; cond of this design
    # after normalisation is ~2, so agreement to ~1e-13 relative of the largest coefficient
    assert np.max(np.abs(x - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_cholesky_solves_and_inverts_and_refuses_a_singular_matrix():
    rng = np.random.default_rng(7)
    M = rng.standard_normal((40, 6))
    G = M.T @ M
    r = rng.standard_normal(6)
    cond = np.linalg.cond(G)
    x = ex.cholesky_solve(ex.cholesky(G), r)
    # backward-stable solve: relative error <= ~cond * (a few hundred) eps
    assert np.allclose(x, np.linalg.solve(G, r), rtol=500 * cond * EPS, atol=0)
    assert np.allclose(ex.inverse_diagonal(G), np.diag(np.linalg.inv(G)), rtol=500 * cond * EPS, atol=0)
    singular = np.outer([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="not positive definite"):
        ex.cholesky(singular)


_PROBE = """
import json, numpy as np
from pipeline.analysis import exact_sums as ex
from pipeline.analysis import spectra as sp
rng = np.random.default_rng(8)
t = np.linspace(0.0, 60.0, 6001)
y = np.cos(2 * np.pi * 2.1 * t) + 0.7 * np.cos(2 * np.pi * 2.07 * t + 0.3) + 1e-3 * rng.standard_normal(t.size)
fit = sp.fit_tones(t, y, [2.1, 2.07])
f, amp = sp.spectrum(t, y)
te, env = sp.envelope(t, y, (1.5, 2.7))
A = rng.standard_normal((3000, 9))
x = ex.least_squares(A, rng.standard_normal(3000))
print(json.dumps([v.tobytes().hex() for v in (fit.frequency, fit.frequency_se, amp, env, x)]))
"""


def test_the_fits_give_the_same_bits_under_another_blas_kernel_and_without_numpy_simd():
    """The tone fit, the spectrum, the envelope and a least-squares solve, each in a fresh process:
    as they are, with OpenBLAS's SSE-era kernel, and with numpy's run-time dispatch off."""
    settings = [{}, {"OPENBLAS_CORETYPE": "Nehalem"}]
    dispatched = provenance.dispatched_features()
    if dispatched:
        settings.append({"NPY_DISABLE_CPU_FEATURES": " ".join(dispatched)})
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    results = []
    for extra in settings:
        env = {**os.environ, "PYTHONPATH": root, **extra}
        done = subprocess.run(
            [sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True, cwd=root
        )
        results.append(json.loads(done.stdout))
    assert all(r == results[0] for r in results[1:])
