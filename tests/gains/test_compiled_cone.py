"""The compiled cone support ratio (handctrl.gains.compiled_cone) against its numpy home
(handctrl.gains.contact.cone_support_ratio): random forces, normals, friction and maps, the
planar case, degenerate maps, and leading axes."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.gains.compiled_cone import cone_support_ratio as compiled
from handctrl.gains.contact import _ratio, cone_support_ratio


def _inputs(rng, n, m, scale):
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    N[0] = [0.0, 0.0, -1.0]  # the other branch of the tangents
    mu = rng.uniform(0.2, 1.5, n)
    F = rng.uniform(0.5, 3.0, (n, 1)) * N + 0.3 * rng.normal(size=(n, 3))
    E = rng.normal(size=(n, 3, m)) * scale
    return F, N, mu, E


@pytest.mark.parametrize("m", [2, 3])
@pytest.mark.parametrize("seed", range(6))
def test_ratio_equals_the_numpy_path(m, seed):
    rng = np.random.default_rng(seed)
    F, N, mu, E = _inputs(rng, 12, m, 10.0 ** rng.uniform(-3, 3))
    E[1] = 100.0 * np.eye(3)[:, :m]  # an isotropic map
    E[2] = 0.0  # no support: inf
    E[3] = np.outer(N[3], np.ones(m))  # along the normal only
    want, phi_np = cone_support_ratio(F, N, mu, E)
    got, phi = compiled(F, N, mu, E)
    assert np.array_equal(np.isinf(got), np.isinf(want)) and np.isinf(got[2])
    fin = np.isfinite(want)
    np.testing.assert_allclose(got[fin], want[fin], rtol=1e-12)
    # the returned angles attain the ratio (the minimiser may be another of equal value)
    Ec = np.swapaxes(E, 1, 2) @ np.stack([N, *_tangents(N)], axis=2)
    a, b, e = mu[:, None] * Ec[:, :, 0], Ec[:, :, 1], Ec[:, :, 2]
    dots = tuple(x.sum(1) for x in (a * a, b * b, e * e, a * b, a * e, b * e))
    f0 = mu * np.einsum("ij,ij->i", F, N)
    t1, t2 = _tangents(N)
    f1, f2 = np.einsum("ij,ij->i", F, t1), np.einsum("ij,ij->i", F, t2)
    at = _ratio(f0, f1, f2, dots, phi[:, None])[:, 0] * (1 - 1e-12)
    np.testing.assert_allclose(at[fin], got[fin], rtol=1e-12)
    assert np.all(np.isfinite(phi_np) == np.isfinite(phi))


def _tangents(N):
    from handctrl.theory.spatial import tangents

    return tangents(N)


def test_leading_axes_are_the_same_contacts():
    rng = np.random.default_rng(7)
    F, N, mu, _ = _inputs(rng, 4, 3, 1.0)
    E = rng.normal(size=(5, 2, 4, 3, 3))
    got, _ = compiled(F, N, mu, E)
    assert got.shape == (5, 2, 4)
    for idx in np.ndindex(5, 2):
        want, _ = cone_support_ratio(F, N, mu, E[idx])
        np.testing.assert_allclose(got[idx], want, rtol=1e-12)


def test_constant_ratio_uses_the_grid():
    """E = W (a spring −k_p Δx along f's own normal-only cone): the quartic can vanish; the
    coarse grid and φ = π still give the numpy path's value."""
    N = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    F = 2.0 * N
    mu = np.array([0.5, 0.8])
    E = np.stack([np.eye(3), np.eye(3)])
    want, _ = cone_support_ratio(F, N, mu, E)
    got, _ = compiled(F, N, mu, E)
    np.testing.assert_allclose(got, want, rtol=1e-12)
