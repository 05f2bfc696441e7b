"""Tests of handctrl.stability against brute force, eigenvalues and the paper's special cases."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import handctrl as hc
from handctrl.theory.spatial import grasp_matrix, skew


def brute_lsv(p: np.ndarray, f: np.ndarray) -> tuple[float, float, float]:
    """Eqs. 10–12 literally: single, double and triple sums."""
    n = len(p)
    L = sum(p[i] @ f[i] for i in range(n))
    S = sum(
        np.cross(p[i], p[j]) @ np.cross(f[i], f[j]) for i, j in itertools.combinations(range(n), 2)
    )
    V = sum(
        (p[i] @ np.cross(p[j], p[k])) * (f[i] @ np.cross(f[j], f[k]))
        for i, j, k in itertools.combinations(range(n), 3)
    )
    return float(L), float(S), float(V)


def brute_k(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Eq. 3 literally."""
    return sum((p[i] @ f[i]) * np.eye(3) - np.outer(p[i], f[i]) for i in range(len(p)))


def _equilibrium(rng, n, equilibrate):
    p = rng.normal(size=(n, 3))
    return p, equilibrate(p, rng.normal(size=(n, 3)))


# -- L-S-V against the sums -------------------------------------------------------------------
@pytest.mark.parametrize("n", range(1, 13))
def test_lsv_matches_brute_force_sums(rng, n):
    for _ in range(5):
        p, f = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
        got = hc.lsv(p, f)
        want = brute_lsv(p, f)
        scale = np.linalg.norm(p, axis=1) @ np.linalg.norm(f, axis=1)
        for g, w, k in zip(got, want, (1, 2, 3), strict=True):
            assert g == pytest.approx(w, abs=1e-12 * scale**k)
        np.testing.assert_allclose(hc.stiffness_tensor(p, f), brute_k(p, f), atol=1e-12 * scale)


@pytest.mark.parametrize("n", [3, 5, 8, 12])
def test_special_cases_below_eq17(rng, n):
    # planar object: V = 0 and the out-of-plane force components do not change L and S
    p = rng.normal(size=(n, 3))
    p[:, 2] = 0.0
    f = rng.normal(size=(n, 3))
    L, S, V = hc.lsv(p, f)
    assert pytest.approx(0.0, abs=1e-12) == V
    f2 = f.copy()
    f2[:, 2] = rng.normal(size=n)
    assert hc.lsv(p, f2)[:2] == pytest.approx((L, S), abs=1e-12)
    # forces in a plane: V = 0
    fp = rng.normal(size=(n, 3))
    fp[:, 0] = 0.0
    assert pytest.approx(0.0, abs=1e-12) == hc.lsv(rng.normal(size=(n, 3)), fp).V
    # one-dimensional object (collinear points) or parallel forces: V = S = 0
    line = np.outer(rng.normal(size=n), rng.normal(size=3))
    _, S1, V1 = hc.lsv(line, rng.normal(size=(n, 3)))
    _, S2, V2 = hc.lsv(rng.normal(size=(n, 3)), np.outer(rng.normal(size=n), [1.0, 2.0, -0.5]))
    assert pytest.approx((0, 0, 0, 0), abs=1e-12) == (S1, V1, S2, V2)
    # planar object, forces orthogonal to its plane, moment equilibrium: K = 0
    fz = np.zeros((n, 3))
    fz[:, 2] = rng.normal(size=n)
    G = grasp_matrix(p)[3:5, 2::3]  # moments about x, y of the z forces
    fz[:, 2] -= np.linalg.pinv(G) @ (G @ fz[:, 2])
    np.testing.assert_allclose(np.cross(p, fz).sum(0), 0.0, atol=1e-12)
    np.testing.assert_allclose(hc.stiffness_tensor(p, fz), 0.0, atol=1e-12)


def test_planar_eigenvalues_eq18(rng, equilibrate):
    for n in (2, 3, 4, 7):
        p = rng.normal(size=(n, 3))
        p[:, 2] = 0.0
        f = rng.normal(size=(n, 3))
        f[:, 2] = 0.0
        f = equilibrate(p, f, moment_only=True)
        L, S, _ = hc.lsv(p, f)
        r = hc.analyze_stability(p, f)
        disc = np.sqrt(max(L * L - 4 * S, 0.0))
        np.testing.assert_allclose(
            r.eigenvalues, np.sort([L, (L + disc) / 2, (L - disc) / 2]), atol=1e-10
        )
        assert hc.analyze_stability(p, f, planar=True).margin == pytest.approx(L)


# -- verdicts ---------------------------------------------------------------------------------
def _shifted_to_boundary(rng, n, equilibrate, rel):
    """Equilibrium forces whose least eigenvalue of K is rel·scale (near the boundary)."""
    p = rng.normal(size=(n, 3))
    f = equilibrate(p, rng.normal(size=(n, 3)))
    K = hc.stiffness_tensor(p, f)
    J = hc.stiffness_tensor(p, p)  # stretching forces f_i = ρ_i: PSD, symmetric
    # the alpha with λ_min(K + αJ) = 0: the largest generalized eigenvalue of (−K, J)
    from scipy.linalg import eigh

    alpha = eigh(-K, J, eigvals_only=True)[-1]
    f = f + alpha * p
    scale = np.linalg.norm(p, axis=1) @ np.linalg.norm(f, axis=1)
    _w, U = np.linalg.eigh(hc.stiffness_tensor(p, f))
    return p, f + rel * scale * (U[:, 0] @ J @ U[:, 0]) ** -1 * p


@settings(max_examples=400, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 9),
    rel=st.sampled_from([0.0, 1e-7, -1e-7, 1e-5, -1e-5, 1e-3, -1e-3, 0.1, -0.1, 1.0, -1.0]),
)
def test_lsv_verdict_equals_eigenvalue_verdict(seed, n, rel):
    from tests.conftest import _equilibrate

    rng = np.random.default_rng(seed)
    if rel == 1.0 or rel == -1.0:  # generic cases
        p = rng.normal(size=(n, 3))
        f = _equilibrate(p, rng.normal(size=(n, 3)))
    else:
        p, f = _shifted_to_boundary(rng, n, _equilibrate, rel)
    r = hc.analyze_stability(p, f)
    assert r.moment_balanced  # the shift f + αρ keeps the moments, not the net force
    eig_verdict = np.linalg.eigvalsh(hc.stiffness_tensor(p, f))[0] >= -r.tol * r.scale
    assert r.stable == eig_verdict
    # eq. 13: eigenvalues are the roots of λ³ − 2Lλ² + (L² + S)λ − (LS − V)
    c = np.poly(r.eigenvalues)
    want = [1.0, -2 * r.L, r.L**2 + r.S, -(r.L * r.S - r.V)]
    for k in range(4):
        assert c[k] == pytest.approx(want[k], abs=1e-9 * max(1.0, r.scale) ** k)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 10))
def test_origin_independence_and_symmetry_at_equilibrium(seed, n):
    from tests.conftest import _equilibrate

    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    f = _equilibrate(p, rng.normal(size=(n, 3)))
    K = hc.stiffness_tensor(p, f)
    np.testing.assert_allclose(K, K.T, atol=1e-12 * np.abs(K).max())  # property (ii)
    d = rng.normal(size=3) * 3.0
    np.testing.assert_allclose(hc.stiffness_tensor(p - d, f), K, atol=1e-11)  # property (i)
    np.testing.assert_allclose(hc.lsv(p - d, f), hc.lsv(p, f), rtol=1e-9, atol=1e-10)


def test_skew_part_is_the_moment_property_ii(rng):
    p, f = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    K = hc.stiffness_tensor(p, f)
    np.testing.assert_allclose(K - K.T, skew(np.cross(p, f).sum(0)), atol=1e-12)
    r = hc.analyze_stability(p, f)
    assert r.asymmetry == pytest.approx(0.5 * np.linalg.norm(np.cross(p, f).sum(0)))
    assert not r.in_equilibrium
    assert "net moment" in r.message and "sym K only" in r.message


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_stretching_is_psd_compressive_is_nsd_property_iv(rng, sign):
    p = rng.normal(size=(7, 3))
    k = sign * rng.uniform(0.1, 2.0, size=7)
    w = np.linalg.eigvalsh(hc.stiffness_tensor(p, k[:, None] * p))
    assert np.all(sign * w > 0)
    assert hc.analyze_stability(p, k[:, None] * p).stable == (sign > 0)


def test_frictionless_convex_grasp_is_unstable(rng, sphere_contacts, equilibrate):
    # frictionless: f_i = c_i n_i with c_i > 0 and inward normals; convex body ⇒ L < 0
    p, nrm = sphere_contacts(rng, 5)
    for _ in range(20):
        c = rng.uniform(0.1, 3.0, size=5)
        assert hc.lsv(p, c[:, None] * nrm).L < 0


def test_zero_forces_are_marginally_stable():
    r = hc.analyze_stability(np.eye(3), np.zeros((3, 3)))
    assert r.stable and r.margin == 0.0 and r.scale == 0.0


def test_planar_requires_points_in_plane(rng):
    with pytest.raises(hc.GraspError, match="points"):
        hc.analyze_stability(rng.normal(size=(4, 3)), rng.normal(size=(4, 3)), planar=True)


# -- batch form -------------------------------------------------------------------------------
@pytest.mark.parametrize("planar", [False, True])
def test_batch_equals_single(rng, equilibrate, planar):
    B, n = 300, 4
    P = rng.normal(size=(B, n, 3))
    if planar:
        P[..., 2] = 0.0
    F = np.stack([equilibrate(P[b], rng.normal(size=(n, 3))) for b in range(B)])
    F[::3] *= -1.0
    rep = hc.analyze_batch(P, F, planar=planar)
    assert isinstance(rep, hc.BatchStabilityReport) and len(rep) == B
    for b in range(0, B, 7):
        r = hc.analyze_stability(P[b], F[b], planar=planar)
        assert (rep.L[b], rep.S[b], rep.V[b]) == pytest.approx(
            (r.L, r.S, r.V), rel=1e-12, abs=1e-12
        )
        np.testing.assert_allclose(rep.eigenvalues[b], r.eigenvalues, atol=1e-12)
        assert rep.stable[b] == r.stable and rep.margin[b] == pytest.approx(r.margin, abs=1e-12)
    assert 0 < rep.stable.sum() < B
    fast = hc.analyze_batch(P, F, planar=planar, eigenvalues=False)
    assert fast.eigenvalues is None and np.array_equal(fast.stable, rep.stable)


def test_batch_streams_in_chunks(rng, monkeypatch):
    from handctrl.theory import batch as stability_batch

    monkeypatch.setattr(stability_batch, "BATCH_CHUNK", 7)
    P, F = rng.normal(size=(50, 3, 3)), rng.normal(size=(50, 3, 3))
    rep = hc.analyze_batch(P, F)
    np.testing.assert_allclose(rep.L, [hc.lsv(P[b], F[b]).L for b in range(50)])


def test_modified_forces_eq67_68(rng):
    p = rng.normal(size=(5, 3))
    f = rng.normal(size=(5, 3))
    k = rng.uniform(1.0, 5.0, size=5)
    rho_s = hc.stiffness_center(p, k)
    np.testing.assert_allclose(rho_s, (k[:, None] * p).sum(0) / k.sum())
    spring = sum(k[i] * skew(p[i] - rho_s).T @ skew(p[i] - rho_s) for i in range(5))
    np.testing.assert_allclose(
        hc.stiffness_tensor(p, hc.modified_forces(p, f, k)),
        hc.stiffness_tensor(p, f) + spring,
        atol=1e-12,
    )


# -- bad input --------------------------------------------------------------------------------
good = np.eye(3)


@pytest.mark.parametrize(
    ("points", "forces", "argument"),
    [
        (np.ones((3, 2)), good, "points"),
        (good, np.ones((4, 3)), "forces"),
        (np.zeros((0, 3)), np.zeros((0, 3)), "points"),
        ([[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]], good, "points"),
        (good, [[np.inf, 0, 0], [0, 1, 0], [0, 0, 1]], "forces"),
        ("abc", good, "points"),
    ],
)
def test_bad_input_names_the_argument(points, forces, argument):
    for fn in (hc.lsv, hc.stiffness_tensor, hc.analyze_stability):
        with pytest.raises(hc.GraspError) as info:
            fn(points, forces)
        assert info.value.argument == argument
        assert argument in str(info.value)


def test_bad_tol_and_weights():
    with pytest.raises(hc.GraspError, match="tol"):
        hc.analyze_stability(good, good, tol=-1.0)
    with pytest.raises(hc.GraspError, match="weights"):
        hc.stiffness_center(good, [1.0, -1.0, 1.0])
    with pytest.raises(hc.GraspError, match="kp"):
        hc.modified_forces(good, good, 0.0)


@given(
    arrays(np.float64, (4, 3), elements=st.floats(-10, 10)),
    arrays(np.float64, (4, 3), elements=st.floats(-10, 10)),
)
@settings(max_examples=200, deadline=None)
def test_lsv_is_symmetric_in_points_and_forces(p, f):
    # The coefficients are symmetric with respect to the points and the forces (§3).
    a, b = hc.lsv(p, f), hc.lsv(f, p)
    s = 1.0 + np.abs(p).max() * np.abs(f).max() * 4
    for k in range(3):
        assert a[k] == pytest.approx(b[k], abs=1e-9 * s ** (k + 1))


def test_analyze_stability_refuses_a_batch_and_names_analyze_batch(rng):
    P = rng.normal(size=(5, 4, 3))
    with pytest.raises(hc.GraspError, match="analyze_batch") as err:
        hc.analyze_stability(P, P)
    assert err.value.argument == "points"


def test_equilibrium_says_which_part_fails(rng, equilibrate):
    p = rng.normal(size=(4, 3))
    f = equilibrate(p, rng.normal(size=(4, 3)), moment_only=True)  # a net force, no net moment
    r = hc.analyze_stability(p, f)
    assert np.linalg.norm(f.sum(0)) > 0.1
    assert r.moment_balanced and not r.force_balanced and not r.in_equilibrium
    assert "net force" in r.message and "net moment" not in r.message
    w = np.concatenate([-f.sum(0), np.zeros(3)])
    assert hc.analyze_stability(p, f, wrench=w).in_equilibrium
    g = equilibrate(p, rng.normal(size=(4, 3)))
    g[0] += [0.0, 0.0, 1.0]  # 1 N more at one contact: both balances fail
    bad = hc.analyze_stability(p, g)
    assert not bad.force_balanced and not bad.moment_balanced
    assert "net force 1 N" in bad.message and "net moment" in bad.message


def test_one_invariant_routine_for_arrays_and_nested_lists(rng):
    from handctrl.theory.stability import invariants

    M = rng.normal(size=(7, 3, 3))
    L, S, V = invariants(M)
    for b in range(7):
        ref = (
            np.trace(M[b]),
            0.5 * (np.trace(M[b]) ** 2 - np.trace(M[b] @ M[b])),
            np.linalg.det(M[b]),
        )
        assert invariants(M[b].tolist()) == pytest.approx(ref, rel=1e-12, abs=1e-12)
        assert (L[b], S[b], V[b]) == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_directional_row_gives_the_stiffness_about_v(rng):
    from handctrl.theory.stability import directional_stiffness_row, sym_stiffness

    p, f = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    K = hc.stiffness_tensor(p, f)
    np.testing.assert_allclose(sym_stiffness(p.T @ f), 0.5 * (K + K.T), atol=1e-13)
    for _ in range(10):
        v = rng.normal(size=3)
        v /= np.linalg.norm(v)
        c = directional_stiffness_row(p, v)
        assert float((c * f).sum()) == pytest.approx(float(v @ K @ v), abs=1e-12)


@pytest.mark.parametrize("size", [1.0, 1e-100, 1e-171, 1e-200])
def test_the_verdict_does_not_depend_on_the_force_unit(size):
    """σ = Σ|ρ||f| took |f| from its square: a 1e-171 N force gave σ = 0, a zero tolerance and
    "unstable" where the same grasp in other units is stable within tol (found by the fuzz)."""
    from handctrl.theory import analyze_batch, analyze_stability

    p = np.array([[0.0, 1.0, 0.0625]])
    f = np.array([[0.0, 2.62148442, 0.0]]) * size  # λ_min = −9.8e-4 σ, inside tol = 1e-3
    assert analyze_stability(p, f, tol=1e-3).stable
    assert analyze_batch(p[None], f[None], tol=1e-3, eigenvalues=False).stable[0]
    assert not analyze_stability(p, f, tol=1e-4).stable
