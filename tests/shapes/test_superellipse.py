"""The paper's superellipse (§5, eqs. 47–60): the placement, L and S of the four-finger grasp, the
stability regions, and the cross-section's area, moments and gauge.

The closed forms of the paper are written out here independently of handctrl and held against
``handctrl.lsv`` of the placement.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from handctrl import GraspError, analyze_stability, lsv
from handctrl.shapes import (
    SuperEllipse,
    SuperEllipseContacts,
    superellipse_area,
    superellipse_gauge,
    superellipse_second_moments,
)

HALF_PI = 0.5 * np.pi

# -- the paper's closed forms (§5), written independently of the library ----------------------


def cs(psi):
    return np.cos(psi), np.sin(psi)


def lam50(a, b, m, psi):
    c, s = cs(psi)
    return np.sqrt(a**2 * c ** (4 / m) * s**4 + b**2 * s ** (4 / m) * c**4)


def D56(a, b, m, psi):
    c, s = cs(psi)
    return a**2 * c ** (4 / m) * s**2 - b**2 * s ** (4 / m) * c**2


def N56(a, b, m, psi):
    c, s = cs(psi)
    return a * b * c ** (2 / m) * s ** (2 / m)


def L54(a, b, m, psi, fn, ft):
    return 4.0 / lam50(a, b, m, psi) * (ft * D56(a, b, m, psi) - fn * N56(a, b, m, psi))


def S59(a, b, m, psi, fn, ft):
    c, s = cs(psi)
    lam = lam50(a, b, m, psi)
    P = a**2 * c ** (4 / m) * s**4 - b**2 * s ** (4 / m) * c**4
    Q = a * b * c ** ((2 * m + 2) / m) * s ** ((2 * m + 2) / m)
    return -16 * a * b * c ** (2 / m) * s ** (2 / m) / lam**2 * (fn * ft * P + (ft**2 - fn**2) * Q)


def stable56(a, b, m, psi, ratio):
    """The reading of eq. 56 in docs/design.md (f_n > 0): L > 0 ⇔ ratio > N/D if D > 0, < N/D if D < 0."""
    D = D56(a, b, m, psi)
    if abs(D) < 1e-12:  # e.g. ψ = π/4 with a = b: L = −4 f_n N/λ < 0 whatever f_t
        return False
    t = N56(a, b, m, psi) / D
    return ratio > t if D > 0 else ratio < t


def paper_tangents(a, b, m, psi):
    """τ_1..4 as verified in docs/design.md (the OCR'd formulas after eq. 51 are garbled)."""
    c, s = cs(psi)
    lam = lam50(a, b, m, psi)
    t1 = np.array([a * c ** (2 / m) * s**2, -b * s ** (2 / m) * c**2, 0.0]) / lam
    t2 = np.array([-a * c ** (2 / m) * s**2, -b * s ** (2 / m) * c**2, 0.0]) / lam
    return np.array([t1, t2, -t1, -t2])


def paper_normals(a, b, m, psi):
    c, s = cs(psi)
    lam = lam50(a, b, m, psi)
    n1 = np.array([-b * s ** (2 / m) * c**2, -a * c ** (2 / m) * s**2, 0.0]) / lam
    n2 = np.array([b * s ** (2 / m) * c**2, -a * c ** (2 / m) * s**2, 0.0]) / lam
    return np.array([n1, n2, -n1, -n2])


def paper_points(a, b, m, psi):
    c, s = cs(psi)
    r1 = np.array([a * c ** (2 / m), b * s ** (2 / m), 0.0])
    r2 = np.array([-a * c ** (2 / m), b * s ** (2 / m), 0.0])
    return np.array([r1, r2, -r1, -r2])


sizes = st.floats(0.2, 5.0)
exponents = st.floats(0.3, 8.0)
angles = st.floats(0.02, HALF_PI - 0.02)
magnitudes = st.floats(-3.0, 3.0)


# -- placement (eqs. 48–52) ---------------------------------------------------------------------


@settings(max_examples=150, deadline=None)
@given(a=sizes, b=sizes, m=exponents, psi=angles)
def test_placement_matches_eqs_48_to_51(a, b, m, psi):
    c = SuperEllipse(a, b, m).contacts(psi)
    assert isinstance(c, SuperEllipseContacts)
    np.testing.assert_allclose(c.points, paper_points(a, b, m, psi), atol=1e-12)
    np.testing.assert_allclose(c.normals, paper_normals(a, b, m, psi), atol=1e-9)
    np.testing.assert_allclose(c.tangents, paper_tangents(a, b, m, psi), atol=1e-9)
    assert c.lam == pytest.approx(lam50(a, b, m, psi), rel=1e-12)
    # on the curve (47), unit normals and tangents, tangent ⟂ normal
    x, y = np.abs(c.points[:, 0]) / a, np.abs(c.points[:, 1]) / b
    np.testing.assert_allclose(x**m + y**m, 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", c.normals, c.tangents), 0.0, atol=1e-12)
    assert c.forces is None


@settings(max_examples=60, deadline=None)
@given(a=sizes, b=sizes, m=exponents, psi=angles)
def test_placement_normals_are_the_surface_normals(a, b, m, psi):
    """The §5 normals (eqs. 49–50) agree with the general rim normal and −∇ of the level set."""
    shape = SuperEllipse(a, b, m)
    c = shape.contacts(psi)
    np.testing.assert_allclose(shape.normal(c.points), c.normals, atol=1e-9)
    for p, n in zip(c.points, c.normals, strict=True):
        h = 1e-4 * min(a, b, abs(p[0]), abs(p[1]))  # the concave curve bends sharply near its cusps
        grad = np.array(
            [
                (shape.signed_distance([p + h * e])[0] - shape.signed_distance([p - h * e])[0])
                / (2 * h)
                for e in np.eye(3)[:2]
            ]
            + [0.0]
        )
        np.testing.assert_allclose(-grad / np.linalg.norm(grad), n, atol=1e-5)


def test_tangent_orientation_clockwise_at_1_and_3():
    """τ_1 points clockwise (decreasing polar angle) at point 1; τ_2 is its mirror image."""
    c = SuperEllipse(1.0, 0.6, 3.0).contacts(0.7)
    z = np.array([0.0, 0.0, 1.0])
    for i, sign in ((0, -1), (1, +1), (2, -1), (3, +1)):  # clockwise at 1, 3; counter-cw at 2, 4
        assert sign * np.cross(c.points[i], c.tangents[i]) @ z > 0
    mirror = np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(c.tangents[1], mirror * c.tangents[0])
    np.testing.assert_allclose(c.tangents[2], -c.tangents[0])
    np.testing.assert_allclose(c.tangents[3], -c.tangents[1])


@settings(max_examples=60, deadline=None)
@given(a=sizes, b=sizes, m=exponents, psi=angles, fn=magnitudes, ft=magnitudes)
def test_forces_eq_52_are_in_equilibrium(a, b, m, psi, fn, ft):
    c = SuperEllipse(a, b, m).contacts(psi, fn=fn, ft=ft)
    np.testing.assert_allclose(c.forces, fn * c.normals + ft * c.tangents, atol=1e-12)
    scale = 1.0 + abs(fn) + abs(ft)
    np.testing.assert_allclose(c.forces.sum(axis=0), 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(np.cross(c.points, c.forces).sum(axis=0), 0.0, atol=1e-12 * scale)


def test_forces_with_only_one_magnitude():
    shape = SuperEllipse(1.0, 2.0, 1.5)
    c = shape.contacts(0.4, ft=2.0)
    np.testing.assert_allclose(c.forces, 2.0 * c.tangents)
    assert c.fn == 0.0
    c = shape.contacts(0.4, fn=3.0)
    np.testing.assert_allclose(c.forces, 3.0 * c.normals)


@pytest.mark.parametrize("m", [0.5, 2.0 / 3.0, 1.0, 1.5, 2.0, 4.0])
@pytest.mark.parametrize("psi", [0.0, HALF_PI])
def test_end_points_are_one_sided_limits(m, psi):
    shape = SuperEllipse(1.3, 0.7, m)
    c = shape.contacts(psi, fn=1.0, ft=0.3)
    eps = 1e-12
    near = shape.contacts(eps if psi == 0.0 else HALF_PI - eps, fn=1.0, ft=0.3)
    assert c.lam == 0.0
    assert np.all(np.isfinite(c.normals))
    np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0)
    # the points converge like ψ^min(2/m, 2), the normals like ψ^|2 − 2/m| (exact for m = 1)
    np.testing.assert_allclose(c.points, near.points, atol=10 * eps ** min(2 / m, 2))
    rate = abs(2 - 2 / m)
    np.testing.assert_allclose(c.normals, near.normals, atol=10 * eps**rate if rate else 1e-15)
    assert np.isfinite(lsv(c.points, c.forces).L)


def test_end_point_normals_by_convexity():
    """At ψ = 0 the convex curve has the normal −e_x; the concave one the cusp's limit −e_y."""
    np.testing.assert_allclose(SuperEllipse(1, 1, 3).contacts(0.0).normals[0], [-1, 0, 0])
    np.testing.assert_allclose(SuperEllipse(1, 1, 0.5).contacts(0.0).normals[0], [0, -1, 0])
    np.testing.assert_allclose(SuperEllipse(1, 1, 3).contacts(HALF_PI).normals[0], [0, -1, 0])
    np.testing.assert_allclose(SuperEllipse(1, 1, 0.5).contacts(HALF_PI).normals[0], [-1, 0, 0])


@pytest.mark.parametrize("psi", [-0.1, HALF_PI + 1e-6, np.nan, np.inf, "x", None])
def test_bad_psi(psi):
    with pytest.raises(GraspError) as err:
        SuperEllipse(1, 1, 2).contacts(psi)
    assert err.value.argument == "psi"


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"fn": np.nan}, "fn"), ({"ft": "a"}, "ft"), ({"fn": [1, 2]}, "fn")],
)
def test_bad_force_magnitudes(kwargs, name):
    with pytest.raises(GraspError) as err:
        SuperEllipse(1, 1, 2).contacts(0.3, **kwargs)
    assert err.value.argument == name


def test_contacts_are_read_only_and_make_a_grasp():
    c = SuperEllipse(1, 1, 2).contacts(0.3, fn=1.0)
    with pytest.raises(ValueError, match="read-only"):
        c.points[0, 0] = 1.0
    g = c.grasp(0.5, f_min=0.0)
    assert g.n == 4
    np.testing.assert_allclose(g.equilibrium_residual(c.forces), 0.0, atol=1e-12)


# -- L (eq. 54), critical angle (eq. 55), stability region (eq. 56) -------------------------------


GRID_A = [0.5, 1.0, 3.0]
GRID_B = [0.4, 1.0, 2.0]
GRID_M = [0.4, 2.0 / 3.0, 1.0, 1.5, 2.0, 3.0, 6.0]
GRID_PSI = np.linspace(0.05, HALF_PI - 0.05, 9)
GRID_F = [(1.0, 0.0), (1.0, 0.7), (2.0, -1.3), (-0.5, 2.0), (0.0, 1.0)]


def _grid():
    return itertools.product(GRID_A, GRID_B, GRID_M, GRID_PSI)


def test_eq_54_on_a_grid():
    """L of handctrl.lsv equals the closed form (54) over a grid of a, b, m, ψ, f_n, f_t."""
    count = 0
    for a, b, m, psi in _grid():
        shape = SuperEllipse(a, b, m)
        for fn, ft in GRID_F:
            c = shape.contacts(psi, fn=fn, ft=ft)
            got = lsv(c.points, c.forces)
            want = L54(a, b, m, psi, fn, ft)
            scale = (abs(fn) + abs(ft)) * max(a, b)
            assert pytest.approx(want, abs=1e-11 * scale) == got.L, (a, b, m, psi, fn, ft)
            assert pytest.approx(0.0, abs=1e-12 * scale**3) == got.V
            count += 1
    assert count == len(GRID_A) * len(GRID_B) * len(GRID_M) * len(GRID_PSI) * len(GRID_F)


@settings(max_examples=200, deadline=None)
@given(a=sizes, b=sizes, m=exponents, psi=angles, fn=magnitudes, ft=magnitudes)
def test_eq_54_and_59_property(a, b, m, psi, fn, ft):
    c = SuperEllipse(a, b, m).contacts(psi, fn=fn, ft=ft)
    got = lsv(c.points, c.forces)
    scale = (abs(fn) + abs(ft) + 1e-3) * max(a, b)
    assert pytest.approx(L54(a, b, m, psi, fn, ft), abs=1e-10 * scale) == got.L
    assert pytest.approx(S59(a, b, m, psi, fn, ft), abs=1e-9 * scale**2) == got.S


@pytest.mark.parametrize(
    ("a", "b", "m"),
    [(1, 1, 0.5), (1, 1, 2 / 3), (2, 1, 0.8), (1, 3, 1.5), (1, 1, 4.0), (2.5, 1, 6.0), (1, 1, 1.0)],
)
def test_eq_55_critical_angle(a, b, m):
    shape = SuperEllipse(a, b, m)
    psi = shape.critical_angle
    assert psi is not None
    assert np.tan(psi) ** (-1 + 2 / m) == pytest.approx(a / b, rel=1e-12)
    c = shape.contacts(psi)
    # ρ_i ⟂ τ_i there
    np.testing.assert_allclose(np.einsum("ij,ij->i", c.points, c.tangents), 0.0, atol=1e-12)
    Ls = [lsv(c.points, shape.contacts(psi, fn=1.0, ft=ft).forces).L for ft in (-5, 0, 0.3, 5)]
    np.testing.assert_allclose(Ls, Ls[1], atol=1e-12)  # independent of f_t
    assert Ls[1] < 0.0  # and negative


def test_no_critical_angle_for_m_2():
    assert SuperEllipse(2.0, 1.0, 2.0).critical_angle is None


def test_eq_56_stability_region():
    """L > 0 ⇔ eq. 56 read as in docs/design.md (sign of D picks the branch), f_n > 0."""
    ratios = np.linspace(-4, 4, 33)
    checked = 0
    for a, b, m, psi in _grid():
        if m == 2.0 and a == b:
            continue  # D = 0: the circle, L does not depend on f_t
        shape = SuperEllipse(a, b, m)
        for ratio in ratios:
            c = shape.contacts(psi, fn=1.0, ft=ratio)
            L = lsv(c.points, c.forces).L
            if abs(L) < 1e-9 * max(a, b):
                continue
            assert (L > 0) == bool(stable56(a, b, m, psi, ratio)), (a, b, m, psi, ratio)
            checked += 1
    assert checked > 10000


def test_eq_56_literal_reading_fails():
    """The OCR'd '≥ ±' with the minus sign for D < 0 would call unstable points stable."""
    a = b = 1.0
    m, psi = 0.5, 1.2  # D < 0 here (a/b < tan^{-1+2/m} ψ)
    assert D56(a, b, m, psi) < 0
    t = N56(a, b, m, psi) / abs(D56(a, b, m, psi))
    ratio = -t + 0.5  # satisfies the literal 'f_t/f_n ≥ −t'
    c = SuperEllipse(a, b, m).contacts(psi, fn=1.0, ft=ratio)
    assert lsv(c.points, c.forces).L < 0


# -- the ellipse m = 2, a > b (eqs. 57–58), the circle, frictionless grasps ----------------------


@pytest.mark.parametrize("z", [1.2, 2.0, 5.0, 10.0])
def test_eq_57_ellipse(z):
    shape = SuperEllipse(z, 1.0, 2.0)
    for psi in np.linspace(0.05, HALF_PI - 0.05, 15):
        bound = z / (z**2 - 1) * 2 / np.sin(2 * psi)
        for ratio in (bound * 0.99, bound * 1.01, -bound, 0.0):
            c = shape.contacts(psi, fn=1.0, ft=ratio)
            assert (lsv(c.points, c.forces).L > 0) == (ratio > bound)
    # the zero-L line attains its minimum 2z/(z²−1) at ψ = π/4
    bounds = [z / (z**2 - 1) * 2 / np.sin(2 * p) for p in np.linspace(0.1, 1.4, 101)]
    assert min(bounds) >= 2 * z / (z**2 - 1)
    c = shape.contacts(np.pi / 4, fn=1.0, ft=2 * z / (z**2 - 1))
    assert pytest.approx(0.0, abs=1e-12) == lsv(c.points, c.forces).L


def _stable_inside_cone(z: float, mu: float) -> bool:
    """Whether some ψ makes L > 0 at the edge of the cone f_t/f_n = μ (computed by the library)."""
    shape = SuperEllipse(z, 1.0, 2.0)
    for psi in np.linspace(0.1, HALF_PI - 0.1, 201):  # contains π/4
        c = shape.contacts(psi, fn=1.0, ft=mu)
        if lsv(c.points, c.forces).L > 0:
            return True
    return False


def test_eq_58_threshold_mu_0_2():
    mu = 0.2
    z_star = (1 + np.sqrt(1 + mu**2)) / mu
    assert 10.09 < z_star < 10.1  # the paper's "roughly a > 10 b"; the brief's 10.1 b
    assert not _stable_inside_cone(10.05, mu)
    assert not _stable_inside_cone(z_star - 1e-3, mu)
    assert _stable_inside_cone(z_star + 1e-3, mu)
    assert _stable_inside_cone(10.15, mu)
    assert 2 * z_star / (z_star**2 - 1) == pytest.approx(mu, rel=1e-12)


@settings(max_examples=100, deadline=None)
@given(a=sizes, psi=st.floats(0.0, HALF_PI), fn=st.floats(0.01, 5.0), ft=magnitudes)
def test_sphere_always_unstable(a, psi, fn, ft):
    """m = 2, a = b: L = −4 a f_n whatever ψ and f_t (the circle is singular, §5)."""
    c = SuperEllipse(a, a, 2.0).contacts(psi, fn=fn, ft=ft)
    report = analyze_stability(c.points, c.forces, planar=True)
    assert pytest.approx(-4 * a * fn, rel=1e-9) == report.L
    assert not report.stable


@settings(max_examples=100, deadline=None)
@given(
    a=sizes, b=sizes, m=st.floats(1.0, 8.0), psi=st.floats(0.0, HALF_PI), fn=st.floats(0.01, 5.0)
)
def test_frictionless_convex_placement_is_unstable(a, b, m, psi, fn):
    c = SuperEllipse(a, b, m).contacts(psi, fn=fn, ft=0.0)
    assert lsv(c.points, c.forces).L < 0


def test_eq_60_S_positive_region():
    ratios = np.linspace(-4, 4, 41)
    for a, b, m, psi in _grid():
        shape = SuperEllipse(a, b, m)
        lo = -a / b * np.tan(psi) ** (2 - 2 / m)
        hi = b / a * np.tan(psi) ** (-2 + 2 / m)
        for ratio in ratios:
            c = shape.contacts(psi, fn=1.0, ft=ratio)
            S = lsv(c.points, c.forces).S
            if abs(S) < 1e-9 * max(a, b) ** 2:
                continue
            assert (S > 0) == (lo < ratio < hi), (a, b, m, psi, ratio)


# -- superellipse area and moments -----------------------------------------------------------------


@pytest.mark.parametrize("m", [0.3, 0.5, 2.0 / 3.0, 1.0, 1.5, 2.0, 3.0, 7.0])
def test_area_and_moments_by_quadrature(m):
    a, b = 1.3, 0.6

    def half_height(x):
        return b * max(1.0 - abs(x / a) ** m, 0.0) ** (1.0 / m)

    area = 2 * integrate.quad(half_height, -a, a, limit=200)[0]
    ixx = 2 * integrate.quad(lambda x: x**2 * half_height(x), -a, a, limit=200)[0]
    iyy = 2 / 3 * integrate.quad(lambda x: half_height(x) ** 3, -a, a, limit=200)[0]
    assert superellipse_area(a, b, m) == pytest.approx(area, rel=1e-7)
    got = superellipse_second_moments(a, b, m)
    assert got[0] == pytest.approx(ixx, rel=1e-7)
    assert got[1] == pytest.approx(iyy, rel=1e-7)


def test_area_special_cases():
    assert superellipse_area(2, 3, 2) == pytest.approx(np.pi * 6)
    assert superellipse_area(2, 3, 1) == pytest.approx(2 * 6)
    assert superellipse_area(2, 3, 200) == pytest.approx(4 * 6, rel=1e-2)  # → the rectangle
    assert superellipse_second_moments(1, 1, 2)[0] == pytest.approx(np.pi / 4)


@pytest.mark.parametrize("m", [0.3, 2.0 / 3.0, 1.0, 2.0, 7.0, 400.0])
def test_gauge_is_one_on_the_curve_and_homogeneous(m):
    a, b = 1.3, 0.6
    t = np.linspace(0.0, 2.0 * np.pi, 37)
    c, s = np.cos(t), np.sin(t)
    x = a * np.sign(c) * np.abs(c) ** (2 / m)
    y = b * np.sign(s) * np.abs(s) ** (2 / m)
    np.testing.assert_allclose(superellipse_gauge(x, y, a, b, m), 1.0, rtol=1e-12)
    np.testing.assert_allclose(superellipse_gauge(3.0 * x, 3.0 * y, a, b, m), 3.0, rtol=1e-12)
    assert superellipse_gauge(0.0, 0.0, a, b, m) == 0.0
    assert superellipse_gauge(0.5 * a, 0.0, a, b, m) == pytest.approx(0.5)  # inside: < 1
    assert np.isfinite(superellipse_gauge(1e3, 1e3, a, b, m))  # no overflow for large m


# -- the plate -------------------------------------------------------------------------------------


def test_superellipse_default_thickness_and_with_mass():
    se = SuperEllipse(0.4, 0.2, 2.0)
    assert se.thickness == pytest.approx(0.02)
    assert se.volume == pytest.approx(np.pi * 0.08 * 0.02)
    heavy = SuperEllipse.with_mass(0.4, 0.2, 2.0, 5.0)
    assert heavy.mass == pytest.approx(5.0)
    assert heavy.thickness == se.thickness


def test_superellipse_rim():
    se = SuperEllipse(1.0, 0.5, 4.0)
    p, n = se.surface_point([1.0, 1.0, 0.0])
    assert p[2] == 0.0
    assert n[2] == 0.0
    assert (p[0] / 1.0) ** 4 + (p[1] / 0.5) ** 4 == pytest.approx(1.0)
    with pytest.raises(GraspError, match="in-plane") as err:
        se.surface_point([1.0, 0.0, 0.1])
    assert err.value.argument == "direction"
    np.testing.assert_allclose(se.normal([[1.0, 0.0, 0.3]]), [[-1.0, 0.0, 0.0]])


def test_concave_cusps_have_no_normal():
    astroid = SuperEllipse(1.0, 1.0, 2.0 / 3.0)
    with pytest.raises(GraspError, match="cusp") as err:
        astroid.surface_point([1.0, 0.0, 0.0])
    assert err.value.argument == "direction"
    with pytest.raises(GraspError, match="cusp") as err:
        astroid.normal([[0.0, 1.0, 0.0]])
    assert err.value.argument == "points"
    assert not astroid.convex
    p, n = astroid.surface_point([1.0, 1.0, 0.0])  # the diagonal: x = y = 2^{-3/2}
    np.testing.assert_allclose(p[:2], [2**-1.5, 2**-1.5])
    np.testing.assert_allclose(n[:2], [-(2**-0.5), -(2**-0.5)])


def test_superellipse_curvature_closed_forms_and_tips():
    from handctrl.shapes import superellipse_curvature

    assert superellipse_curvature(0.1, 0.0, 0.1, 0.1, 2.0) == pytest.approx(10.0)
    q = 0.05 * 2 ** (-1.5)  # the astroid m = 2/3 at 45°: x = y = a 2^(-3/2)
    assert superellipse_curvature(q, q, 0.05, 0.05, 2 / 3) == pytest.approx(-2 / (3 * 0.05))
    assert superellipse_curvature(0.1, 0.0, 0.1, 0.2, 4.0) == 0.0  # flat tip for m > 2
    assert superellipse_curvature(0.1, 0.0, 0.1, 0.2, 1.5) == np.inf  # sharp tip for 1 < m < 2
    assert superellipse_curvature(0.05, 0.05, 0.1, 0.1, 1.0) == 0.0  # the diamond's sides


@pytest.mark.parametrize("m", [2.0, 4.0, 2 / 3, 1.5])
def test_superellipse_rim_curvature_by_finite_differences(check_curvature, m):
    plate = SuperEllipse(0.05, 0.03, m)
    pts = np.array([plate.contacts(psi).points[k] for psi in (0.3, 0.8, 1.2) for k in range(4)])
    check_curvature(plate, pts)


@pytest.mark.parametrize("m", [5e-324, 1e-3, 2e3, 1e300])
def test_an_exponent_outside_the_range_is_named(m):
    """A subnormal m made the area inf − inf (a RuntimeWarning; found by the contract fuzz)."""
    with pytest.raises(GraspError) as err:
        superellipse_area(1.0, 1.0, m)
    assert err.value.argument == "m"
