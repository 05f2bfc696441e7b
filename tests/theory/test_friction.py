"""Tests of handctrl.theory.friction: the true Coulomb cone (eq. 46) and the inner pyramid."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import handctrl as hc
from handctrl.theory.friction import cone_distance, normal_parts, pyramid_rows


def _unit(rng, n):
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _brute_cone_distance(f, n, mu):
    """Distance to the cone by sampling its surface densely (outside) or the analytic inside."""
    t1, t2 = hc.tangent_basis(n[None])
    s = np.linspace(0.0, 4.0 * np.linalg.norm(f) + 1.0, 1500)
    ang = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
    gen = n[None, :] + mu * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
    gen /= np.linalg.norm(gen, axis=1, keepdims=True)
    pts = s[:, None, None] * gen[None]
    return np.min(np.linalg.norm(pts - f, axis=-1))


@pytest.mark.parametrize("mu", [0.2, 0.5, 1.0, 2.0])
def test_cone_margin_is_the_signed_distance(rng, mu):
    n = _unit(rng, 30)
    f = rng.normal(size=(30, 3)) + 0.8 * n
    m = hc.cone_margin(f, n, mu)
    for i in range(30):
        d = _brute_cone_distance(f[i], n[i], mu)
        inside = np.linalg.norm(np.cross(n[i], f[i])) <= mu * (f[i] @ n[i])
        assert (m[i] >= 0) == inside
        assert abs(m[i]) == pytest.approx(d, abs=2e-2 * (1 + np.linalg.norm(f[i])))
    assert np.array_equal(hc.in_cone(f, n, mu), m >= 0)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), mu=st.floats(0.01, 2.0), facets=st.integers(3, 16))
def test_inner_pyramid_is_inside_the_true_cone(seed, mu, facets):
    rng = np.random.default_rng(seed)
    n = _unit(rng, 1)
    A = hc.friction_pyramid(n, mu, facets)[0]
    # vertices of the pyramid cross-section at n·f = 1 lie on the circle of radius μ
    t1, t2 = hc.tangent_basis(n)
    ang = 2 * np.pi * (np.arange(facets) + 0.5) / facets
    verts = n + mu * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
    assert np.all(A @ verts.T <= 1e-12)
    np.testing.assert_allclose(hc.cone_margin(verts, np.repeat(n, facets, 0), mu), 0.0, atol=1e-12)
    # random forces satisfying the pyramid are inside the true cone
    r = mu * rng.uniform(0.0, 1.2, size=(400, 1))
    phi = rng.uniform(0.0, 2 * np.pi, size=(400, 1))
    f = rng.uniform(0.1, 3.0, size=(400, 1)) * (n + r * (np.cos(phi) * t1 + np.sin(phi) * t2))
    ok = np.all(f @ A.T <= 0.0, axis=1)
    assert ok.sum() > 50
    assert np.all(hc.cone_margin(f[ok], np.repeat(n, ok.sum(), 0), mu) >= -1e-12)


def test_pyramid_rows_are_unit_and_the_public_pyramid(rng):
    n = _unit(rng, 6)
    mu = rng.uniform(0.1, 1.5, 6)
    rows = pyramid_rows(n, mu, 8)
    np.testing.assert_allclose(np.linalg.norm(rows, axis=-1), 1.0, atol=1e-14)
    np.testing.assert_array_equal(hc.friction_pyramid(n, mu, 8), rows)
    # a row's value is the distance to its facet: a force δ inside every facet has margin >= δ
    f = 2.0 * n
    assert np.all(np.einsum("ikj,ij->ik", rows, f) < 0.0)


def test_cone_distance_from_normal_parts_matches_cone_margin(rng):
    n = _unit(rng, 40)
    f = rng.normal(size=(40, 3))
    mu = rng.uniform(0.0, 2.0, 40)
    fn, ft = normal_parts(f, n)
    np.testing.assert_allclose(fn, np.einsum("ij,ij->i", f, n))
    np.testing.assert_allclose(ft, np.linalg.norm(np.cross(n, f), axis=1), atol=1e-14)
    np.testing.assert_array_equal(cone_distance(fn, ft, mu), hc.cone_margin(f, n, mu))


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: hc.cone_margin(np.ones((2, 3)), [[0, 0, 2.0], [0, 0, 1]], 0.5), "normals"),
        (lambda: hc.cone_margin(np.ones((2, 3)), [[0, 0, 1.0], [0, 0, 1]], -0.5), "mu"),
        (lambda: hc.cone_margin(np.ones((2, 3)), [[0, 0, 1.0], [0, 0, 1]], [0.5, 0.5, 0.5]), "mu"),
        (lambda: hc.cone_margin(np.ones((3, 3)), [[0, 0, 1.0], [0, 0, 1]], 0.5), "normals"),
        (lambda: hc.cone_margin(np.ones((2, 3)), [[0, 0, 1.0], [0, 0, 1]], 1j), "mu"),
        (lambda: hc.friction_pyramid([[0, 0, 1.0]], 0.5, 2), "facets"),
        (lambda: hc.friction_pyramid([[0, 0, 1.0]], 0.5, 8.0), "facets"),
        (lambda: hc.in_cone(np.ones((1, 3)), [[0, 0, 1.0]], 0.5, tol=float("nan")), "tol"),
        (lambda: hc.in_cone(np.ones((1, 3)), [[0, 0, 1.0]], 0.5, tol=-1.0), "tol"),
    ],
)
def test_bad_input(call, argument):
    with pytest.raises(hc.GraspError) as info:
        call()
    assert info.value.argument == argument


def test_torsion_distance_is_the_exact_linear_limit():
    from handctrl.theory.friction import torsion_distance

    out = torsion_distance(np.array([2.0, 1.0, 0.0]), np.array([-0.01, 0.03, 0.0]), 0.01)
    np.testing.assert_allclose(out, [0.01, -0.02, 0.0])
