"""Tests of the closed-form symmetric 3 × 3 eigen-solution against LAPACK."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.theory.eigen import eigh3, sym3_eigen


def _matrices(rng: np.random.Generator):
    for _ in range(3000):  # generic
        A = rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-8, 8)
        yield A + A.T
    for _ in range(3000):  # a double eigenvalue, up to rounding (the cut loop's optimum)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        lam = rng.normal(size=3)
        k = int(rng.integers(0, 3))
        lam[(k + 1) % 3] = lam[k] + 10.0 ** rng.uniform(-18, -2) * rng.normal()
        yield (Q * lam) @ Q.T
    for _ in range(300):  # a triple one
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        yield (Q * (rng.normal() + 1e-17 * rng.normal(size=3))) @ Q.T
    yield np.zeros((3, 3))
    yield np.eye(3)
    yield np.diag([3.0, -1.0, 2.0])
    yield np.array([[1.0, 1e-200, 0.0], [1e-200, 1.0, 0.0], [0.0, 0.0, 1.0]])


def test_eigh3_matches_lapack_to_rounding():
    rng = np.random.default_rng(0)
    for A in _matrices(rng):
        A = 0.5 * (A + A.T)
        w, V = sym3_eigen(A)
        scale = max(float(np.abs(A).max()), 1e-300)
        np.testing.assert_allclose(w, np.linalg.eigvalsh(A), rtol=0, atol=1e-14 * scale)
        assert np.all(np.diff(w) >= 0.0)
        np.testing.assert_allclose(V.T @ V, np.eye(3), atol=1e-14)
        np.testing.assert_allclose(A @ V, V * w, rtol=0, atol=1e-14 * scale)


def test_eigh3_takes_plain_floats():
    (l0, l1, l2), (v0, _, _) = eigh3(2.0, 0.0, 0.0, 1.0, 0.0, 3.0)
    assert (l0, l1, l2) == (1.0, 2.0, 3.0)
    assert v0 == (0.0, 1.0, 0.0)
    w, V = sym3_eigen([[4.0, 1.0, 0.0], [1.0, 4.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(w, [1.0, 3.0, 5.0])
    assert abs(V[:, 2] @ np.array([1.0, 1.0, 0.0]) / np.sqrt(2)) == pytest.approx(1.0)


@pytest.mark.parametrize("scale", [1e-250, 1e-120, 1e120, 1e250])
def test_eigh3_at_extreme_magnitudes_is_the_scaled_solution(scale):
    """p³ underflowed for entries below ~1e-100 (a ZeroDivisionError) and overflowed above."""
    A = np.array([[1.0, 0.2, 0.0], [0.2, 3.0, 0.1], [0.0, 0.1, 5.0]])
    w, V = eigh3(*(scale * A[[0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]))
    w_ref, V_ref = np.linalg.eigh(A)
    np.testing.assert_allclose(np.array(w) / scale, w_ref, rtol=1e-13)
    np.testing.assert_allclose(np.abs(np.array(V) @ V_ref), np.eye(3), atol=1e-12)
