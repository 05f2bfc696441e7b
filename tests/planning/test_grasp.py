"""Tests of handctrl.Grasp: validation on construction, gravity, equilibrium, immutability."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl import Grasp
from handctrl.planning import DEFAULT_F_MIN

P = np.array([[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0]])
N = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0]])


def test_defaults_and_per_contact_fields():
    g = Grasp(P, N, 0.5)
    assert g.n == 3
    np.testing.assert_array_equal(g.mu, [0.5, 0.5, 0.5])
    np.testing.assert_array_equal(g.f_min, DEFAULT_F_MIN)
    assert np.all(np.isinf(g.f_max))
    np.testing.assert_array_equal(g.wrench, np.zeros(6))
    g2 = Grasp(P, N, [0.2, 0.4, 0.6], f_min=[0, 0.1, 0.2], f_max=5.0, labels=("a", "b", "c"))
    np.testing.assert_array_equal(g2.mu, [0.2, 0.4, 0.6])
    assert g2.labels == ("a", "b", "c")


def test_arrays_are_read_only_copies():
    points = P.copy()
    g = Grasp(points, N, 0.5)
    points[0, 0] = 1.0  # the caller's array is not the grasp's
    assert g.points[0, 0] == 0.05
    with pytest.raises(ValueError, match="read-only"):
        g.points[0, 0] = 2.0


def test_with_gravity_is_the_weight_at_the_centre_of_mass():
    g = Grasp.with_gravity(P, N, 0.5, mass=0.3, gravity=(0.0, -9.81, 0.0))
    np.testing.assert_allclose(g.wrench, [0, -0.3 * 9.81, 0, 0, 0, 0])
    assert g.mass == pytest.approx(0.3)
    # a force on contact 2 that cancels the weight: the force balance closes, and the residual
    # moment is exactly that force's moment about O (gravity itself has none)
    f = np.zeros((3, 3))
    f[2, 1] = 0.3 * 9.81
    res = g.equilibrium_residual(f)
    np.testing.assert_allclose(res[:3], 0.0, atol=1e-12)
    np.testing.assert_allclose(res[3:], np.cross(P[2], f[2]), atol=1e-12)


def test_equilibrium_residual_and_cone_margins_match_the_library():
    rng = np.random.default_rng(4)
    f = rng.normal(size=(3, 3))
    g = Grasp(P, N, 0.5, wrench=rng.normal(size=6))
    np.testing.assert_allclose(g.equilibrium_residual(f), g.grasp_matrix @ f.ravel() + g.wrench)
    np.testing.assert_allclose(g.cone_margins(f), hc.cone_margin(f, N, 0.5))


def test_replace_validates_again():
    g = Grasp(P, N, 0.5)
    assert g.replace(mu=0.9).mu[0] == 0.9
    with pytest.raises(hc.GraspError, match="mu"):
        g.replace(mu=-0.1)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"points": np.ones((3, 2))}, "points"),
        ({"points": [[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]]}, "points"),
        ({"normals": N * 2.0}, "normals"),
        ({"normals": np.vstack([N, N[:1]])}, "normals"),
        ({"normals": [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]}, "normals"),
        ({"mu": -0.5}, "mu"),
        ({"mu": [0.5, 0.5]}, "mu"),
        ({"mu": np.inf}, "mu"),
        ({"wrench": np.ones(5)}, "wrench"),
        ({"wrench": [0, 0, np.inf, 0, 0, 0]}, "wrench"),
        ({"f_min": -1.0}, "f_min"),
        ({"f_max": 0.0}, "f_max"),
        ({"f_min": 2.0, "f_max": 1.0}, "f_max"),
        ({"mass": 0.0}, "mass"),
        ({"inertia": np.diag([1.0, -1.0, 1.0])}, "inertia"),
        ({"inertia": np.ones((2, 2))}, "inertia"),
        ({"labels": ("a", "b")}, "labels"),
    ],
)
def test_bad_fields_name_the_field(kwargs, argument):
    base = {"points": P, "normals": N, "mu": 0.5}
    base.update(kwargs)
    with pytest.raises(hc.GraspError) as info:
        Grasp(**base)
    assert info.value.argument == argument
    assert argument in str(info.value)


def test_with_gravity_bad_input():
    with pytest.raises(hc.GraspError, match="mass"):
        Grasp.with_gravity(P, N, 0.5, mass=-1.0)
    with pytest.raises(hc.GraspError, match="gravity"):
        Grasp.with_gravity(P, N, 0.5, mass=1.0, gravity=(0.0, -9.81))


# -- soft contacts (torsional friction) ------------------------------------------------------
@pytest.mark.parametrize(
    "gamma", [-0.01, np.nan, np.inf, [0.01, 0.01], [[0.01, 0.01, 0.01]], "soft"]
)
def test_bad_torsional_friction_names_it(gamma):
    with pytest.raises(hc.GraspError) as info:
        Grasp(P, N, 0.5, torsional_friction=gamma)
    assert info.value.argument == "torsional_friction"
    assert "torsional_friction" in str(info.value)


def test_torsional_friction_is_stored_per_contact_and_zero_means_hard():
    g = Grasp(P, N, 0.5, torsional_friction=0.01)
    assert (
        g.soft and g.torsional_friction.shape == (3,) and not g.torsional_friction.flags.writeable
    )
    assert np.all(g.torsional_friction == 0.01)
    for hard in (None, 0.0, [0.0, 0.0, 0.0]):
        h = Grasp(P, N, 0.5, torsional_friction=hard)
        assert not h.soft and h.torsional_friction is None
    mixed = Grasp(P, N, 0.5, torsional_friction=[0.0, 0.02, 0.01])
    np.testing.assert_array_equal(mixed.torsional_friction, [0.0, 0.02, 0.01])


def test_residual_and_torsion_margins_include_the_torsions():
    g = Grasp(P, N, 0.5, torsional_friction=0.01)
    f = N.copy()  # 1 N along each normal
    tau = np.array([0.005, -0.02, 0.0])
    want = g.equilibrium_residual(f)
    want[3:] += N.T @ tau  # the couples τ_i n_i
    np.testing.assert_allclose(g.equilibrium_residual(f, tau), want, atol=1e-15)
    np.testing.assert_allclose(g.torsion_margins(f, tau), [0.005, -0.01, 0.01], atol=1e-15)
    assert g.torsion_matrix.shape == (6, 3)
    with pytest.raises(hc.GraspError, match="torsions"):
        Grasp(P, N, 0.5).equilibrium_residual(f, tau)  # hard contacts take no torsion
    assert Grasp(P, N, 0.5).torsion_margins(f) is None
