"""The Shape interface on every shape: closed outward meshes, volume and inertia by mesh
integration, surface points on their rays with the level set's normal, convex bodies under
frictionless grasps, mass or density, and bad input.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from handctrl import GraspError, lsv
from handctrl.shapes import (
    DEFAULT_DENSITY,
    Box,
    Cylinder,
    Sphere,
    SuperEllipse,
    superellipse_gauge,
)


@settings(max_examples=60, deadline=None)
@given(
    shape=st.sampled_from(
        [
            Sphere(0.3),
            Box((0.2, 0.5, 0.3)),
            Cylinder(0.2, 0.4, 1.0, 0.3),
            Cylinder(0.3, 0.3, 2.0, 0.5),
            Cylinder(0.5, 0.2, 4.0, 0.1),
        ]
    ),
    dirs=st.lists(
        st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=8
    ),
    fn=st.floats(0.01, 10.0),
)
def test_frictionless_grasp_of_any_convex_body_has_L_negative(shape, dirs, fn):
    """§3: along an inward normal of a convex body containing O, ρ·n < 0, so L = Σ f_n ρ·n < 0."""
    pts, nrm = [], []
    for d in dirs:
        if np.linalg.norm(d) < 1e-3:
            continue
        p, n = shape.surface_point(d)
        pts.append(p)
        nrm.append(n)
    if not pts:
        return
    assert lsv(np.array(pts), fn * np.array(nrm)).L < 0


# -- meshes, volumes, inertia ----------------------------------------------------------------------


SOLIDS = [
    Box((0.2, 0.5, 0.3)),
    Box.with_mass((1.0, 1.0, 2.0), 3.0),
    Cylinder(0.3, 0.3, 2.0, 0.5),
    Cylinder(0.4, 0.2, 4.0, 0.3, density=500.0),
    Cylinder(0.3, 0.5, 2.0 / 3.0, 0.2),
    Cylinder(0.3, 0.3, 1.0, 0.4),
    SuperEllipse(0.4, 0.25, 0.5),
    SuperEllipse.with_mass(0.4, 0.25, 3.0, mass=0.7, thickness=0.05),
    Sphere(0.2),
]


def _mesh_integrals(verts, faces):
    """Volume and Σ x xᵀ dV of a closed mesh by signed tetrahedra from the origin."""
    a, b, c = verts[faces[:, 0]], verts[faces[:, 1]], verts[faces[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    s = a + b + c
    second = (
        np.einsum("t,ti,tj->ij", vol, a, a)
        + np.einsum("t,ti,tj->ij", vol, b, b)
        + np.einsum("t,ti,tj->ij", vol, c, c)
        + np.einsum("t,ti,tj->ij", vol, s, s)
    ) / 20.0
    return vol.sum(), second


@pytest.mark.parametrize("shape", SOLIDS, ids=lambda s: type(s).__name__)
def test_mesh_is_closed_and_outward(shape):
    verts, faces = shape.mesh(256)
    assert faces.dtype.kind == "i"
    assert faces.min() >= 0
    assert faces.max() < len(verts)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    assert len(directed) == len(edges)  # no directed edge twice: consistently oriented
    assert all((j, i) in directed for i, j in directed)  # every edge has its twin: closed
    vol, _ = _mesh_integrals(verts, faces)
    assert vol > 0  # outward
    assert vol == pytest.approx(shape.volume, rel=2e-3)
    np.testing.assert_allclose(shape.signed_distance(verts), 0.0, atol=1e-9)


@pytest.mark.parametrize("shape", SOLIDS, ids=lambda s: type(s).__name__)
def test_inertia_by_mesh_integration(shape):
    verts, faces = shape.mesh(512)
    _, C = _mesh_integrals(verts, faces)
    J = shape.density * (np.trace(C) * np.eye(3) - C)
    np.testing.assert_allclose(shape.inertia, J, rtol=3e-3, atol=1e-6 * np.abs(J).max())
    assert shape.mass == pytest.approx(shape.density * shape.volume)


# -- surface points and normals --------------------------------------------------------------------

directions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
    lambda d: np.linalg.norm(d) > 1e-2
)
SURFACE_SHAPES = [
    Box((0.2, 0.5, 0.3)),
    Cylinder(0.3, 0.3, 2.0, 0.5),
    Cylinder(0.4, 0.2, 4.0, 0.3),
    Cylinder(0.3, 0.5, 0.6, 0.2),
    Sphere(0.25),
]


def _fd_normal(shape, p, h):
    g = np.array(
        [
            (shape.signed_distance([p + h * e])[0] - shape.signed_distance([p - h * e])[0])
            / (2 * h)
            for e in np.eye(3)
        ]
    )
    return -g / np.linalg.norm(g)


@settings(max_examples=150, deadline=None)
@given(shape=st.sampled_from(SURFACE_SHAPES), d=directions)
def test_surface_point_on_ray_with_normal(shape, d):
    d = np.array(d)
    on_axis = (
        isinstance(shape, Cylinder)
        and shape.m < 1
        and superellipse_gauge(d[0], d[1], shape.a, shape.b, shape.m)
        >= abs(d[2]) / (0.5 * shape.height)
    )
    if on_axis and min(abs(d[0]), abs(d[1])) == 0.0:  # the cusps of the concave cylinder
        with pytest.raises(GraspError) as err:
            shape.surface_point(d)
        assert err.value.argument == "direction"
        return
    # a denormal beside a cusp underflows either way: no defined answer to hold it to
    assume(not (on_axis and 0.0 < min(abs(d[0]), abs(d[1])) < 1e-300))
    p, n = shape.surface_point(d)
    u = d / np.linalg.norm(d)
    assert np.linalg.norm(p) > 0
    np.testing.assert_allclose(p / np.linalg.norm(p), u, atol=1e-12)
    assert abs(shape.signed_distance([p])[0]) < 1e-12
    assert np.linalg.norm(n) == pytest.approx(1.0)
    np.testing.assert_allclose(shape.normal([p])[0], n, atol=1e-12)
    # away from edges and corners the normal is −∇ of the level set
    h = 1e-7
    fd = _fd_normal(shape, p, h)
    if isinstance(shape, Box):
        q = np.sort(np.abs(p) / shape.half)
        smooth = q[1] < 1 - 1e-4
    elif isinstance(shape, Cylinder):
        smooth = abs(
            superellipse_gauge(p[0], p[1], shape.a, shape.b, shape.m) - 2 * abs(p[2]) / shape.height
        )
        smooth = smooth > 1e-4 and min(abs(p[0]), abs(p[1])) > 1e-4
    else:
        smooth = True
    if smooth:
        np.testing.assert_allclose(fd, n, atol=1e-4)
    if not (isinstance(shape, Cylinder) and shape.m < 1):
        assert p @ n < 0  # convex: the inward normal faces O


@pytest.mark.parametrize(
    ("make", "name"),
    [
        (lambda: Box((1.0, 0.0, 1.0)), "size"),
        (lambda: Box((1.0, 2.0)), "size"),
        (lambda: Box.with_mass((1, 1, 1), -1.0), "mass"),
        (lambda: Cylinder(-1.0, 1.0, 2.0, 1.0), "a"),
        (lambda: Cylinder(1.0, 1.0, 0.0, 1.0), "m"),
        (lambda: Cylinder(1.0, 1.0, 2.0, np.nan), "height"),
        (lambda: SuperEllipse(1.0, "b", 2.0), "b"),
        (lambda: SuperEllipse(1.0, 1.0, 2.0, thickness=0.0), "thickness"),
        (lambda: SuperEllipse(1.0, 1.0, 2.0, density=-3.0), "density"),
        (lambda: Box((1, 1, 1)).normal([[0.0, 0.0, 0.0]]), "points"),
        (lambda: Cylinder(1, 1, 2, 1).normal([[0.0, 0.0, 0.0]]), "points"),
        (lambda: Cylinder(1, 1, 2, 1).surface_point([0.0, 0.0, 0.0]), "direction"),
        (lambda: Box((1, 1, 1)).signed_distance([1.0, 2.0]), "points"),
        # a volume that underflows (each dimension > 0): a mass divided by 0 (contract fuzz)
        (lambda: Box((1e-200, 1e-200, 0.01), mass=0.1), "size"),
        (lambda: Sphere(1e-120, mass=0.1), "radius"),
        (lambda: Cylinder(1e-200, 1e-200, 2.0, 0.1), "height"),
        (lambda: SuperEllipse(1e-200, 1e-200, 2.0, thickness=0.01), "thickness"),
    ],
)
def test_bad_input(make, name):
    with pytest.raises(GraspError) as err:
        make()
    assert err.value.argument == name


# -- mass or density -------------------------------------------------------------------------------

MAKERS = [
    (lambda **kw: Sphere(0.2, **kw), lambda mass: Sphere.with_mass(0.2, mass)),
    (lambda **kw: Box((0.2, 0.5, 0.3), **kw), lambda mass: Box.with_mass((0.2, 0.5, 0.3), mass)),
    (
        lambda **kw: Cylinder(0.3, 0.2, 3.0, 0.4, **kw),
        lambda mass: Cylinder.with_mass(0.3, 0.2, 3.0, 0.4, mass),
    ),
    (
        lambda **kw: SuperEllipse(0.4, 0.25, 0.5, 0.05, **kw),
        lambda mass: SuperEllipse.with_mass(0.4, 0.25, 0.5, mass, 0.05),
    ),
]


@pytest.mark.parametrize(
    ("make", "with_mass"), MAKERS, ids=["Sphere", "Box", "Cylinder", "SuperEllipse"]
)
def test_mass_or_density_as_in_a_scenario_file(make, with_mass):
    """Every constructor takes ``mass=`` or ``density=`` (exactly one; neither: water)."""
    heavy = make(mass=2.5)
    assert heavy.mass == pytest.approx(2.5, rel=1e-12)
    assert heavy.density == pytest.approx(2.5 / heavy.volume, rel=1e-12)
    assert heavy == with_mass(2.5)
    assert make(density=700.0).density == 700.0
    assert make().density == DEFAULT_DENSITY == 1000.0
    assert dataclasses.replace(heavy).mass == pytest.approx(2.5)  # the fields rebuild it
    with pytest.raises(GraspError, match="exactly one") as err:
        make(mass=1.0, density=1.0)
    assert err.value.argument == "mass"
    for bad in (0.0, -1.0, np.nan, "1"):
        with pytest.raises(GraspError) as err:
            make(mass=bad)
        assert err.value.argument == "mass"
