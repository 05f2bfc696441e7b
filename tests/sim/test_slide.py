"""The free object's slide after a target step (handctrl.sim.slide): the closed-form stick–slip of
one finger on a pinned object, the t = 0⁺ force step of the dynamic bound, zero slide while every
contact sticks, the slide threshold's bound, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.gains.dynamic import force_step_maps
from handctrl.sim.slide import free_slide, slide_bound
from tests.sim.cases import paper_sphere

MU, FN, LAM = 0.5, 2.0, 0.05  # one finger: friction, normal force [N], tip inertia [kg]
HEAVY = 1e9  # [kg] a pinned object


def _one_finger(mass: float = HEAVY) -> tuple[hc.Grasp, np.ndarray, np.ndarray]:
    """One contact at O, normal +z, the planned force (0, 0, FN) and Λ = LAM·I."""
    g = hc.Grasp(
        np.zeros((1, 3)), [[0.0, 0.0, 1.0]], MU, mass=mass, inertia=mass * 1e-2 * np.eye(3)
    )
    return g, np.array([[0.0, 0.0, FN]]), LAM * np.eye(3)[None]


@pytest.mark.parametrize("d", [3e-3, 4e-3, 6e-3, 7.4e-3])
def test_one_finger_on_a_pinned_object_slides_2_d_minus_a(d):
    """λ ẍ = k (d − x) − μ f_n from rest: x = (d − a)(1 − cos ωt) until ẋ = 0 at π/ω, a slide of
    2 (d − a) for a < d <= 3a (a = μ f_n / k = 2.5 mm), then stuck for good."""
    k = 400.0
    g, f, lam = _one_finger()
    r = free_slide(g, f, lam, k, [d, 0.0, 0.0], kv=0.0, duration=0.06, dt=4e-5)
    a = MU * FN / k
    assert r.length[0] == pytest.approx(2.0 * (d - a), rel=2e-3)
    np.testing.assert_allclose(r.slide[0] / r.length[0], [1.0, 0.0, 0.0], atol=1e-9)
    assert r.first_slide[0] == 0.0 and r.max_cone_use[0] == pytest.approx(1.0)
    assert not r.separated[0]


def test_one_finger_below_the_cone_sticks():
    """d <= a: the pinned object's contact holds the spring force k d <= μ f_n: no slide."""
    g, f, lam = _one_finger()
    r = free_slide(g, f, lam, 400.0, [2e-3, 0.0, 0.0], kv=0.0, duration=0.1, dt=1e-4)
    assert r.max_slide == 0.0 and np.isnan(r.first_slide[0])
    assert r.max_cone_use[0] == pytest.approx(400.0 * 2e-3 / (MU * FN), rel=1e-9)


def test_a_free_mass_halves_the_force_step():
    """One finger on a free mass m = Λ: the force step is k d m/(m + Λ) = k d / 2 (the dynamic
    bound's E), so a step the pinned object would not hold is held by the free one."""
    g, f, lam = _one_finger(mass=LAM)
    k, d = 400.0, 4e-3  # k d = 1.6 N > μ f_n = 1 N > k d / 2
    r = free_slide(g, f, lam, k, [d, 0.0, 0.0], kv=0.0, duration=0.05, dt=1e-4)
    np.testing.assert_allclose(r.initial_force_step[0], [k * d / 2, 0.0, 0.0], rtol=1e-9)
    assert r.max_slide == 0.0


def _sphere() -> tuple[hc.Grasp, np.ndarray, np.ndarray, np.ndarray]:
    g, f = paper_sphere()
    lam = np.array([0.05, 0.08, 0.03, 0.06])[:, None, None] * np.eye(3) + 0.01
    return g, f, lam, np.array([3e-3, -4e-3, 2e-3])


def _initial_exit(g, f, lam, d, k):
    """Per contact: f_0 + E_i d leaves the cone (the dynamic bound's t = 0⁺ test)."""
    E = force_step_maps(g.points, k * np.broadcast_to(np.eye(3), (g.n, 3, 3)), lam, 1.0, g.inertia)
    step = f + np.einsum("iab,b->ia", E, d)
    fn = np.einsum("ia,ia->i", step, g.normals)
    ft = np.linalg.norm(step - fn[:, None] * g.normals, axis=1)
    return ft > g.mu * fn, np.einsum("iab,b->ia", E, d)


def test_the_first_step_is_the_dynamic_bounds_force_step():
    g, f, lam, d = _sphere()
    for k in (20.0, 100.0):  # every contact sticks at t = 0⁺
        r = free_slide(g, f, lam, k, d, kv=0.0, duration=1e-3, dt=1e-4)
        _, Ed = _initial_exit(g, f, lam, d, k)
        np.testing.assert_allclose(r.initial_force_step, Ed, rtol=1e-9, atol=1e-12)


def test_zero_slide_while_every_contact_sticks_and_slide_above_the_exit():
    g, f, lam, d = _sphere()
    low = free_slide(g, f, lam, 10.0, d, duration=0.3, dt=2e-4)
    out, _ = _initial_exit(g, f, lam, d, 10.0)
    assert not out.any() and low.max_cone_use.max() < 1.0
    assert low.max_slide == 0.0 and np.all(np.isnan(low.first_slide)) and low.unresolved == 0
    high = free_slide(g, f, lam, 2000.0, d, duration=0.3, dt=2e-4)
    out, _ = _initial_exit(g, f, lam, d, 2000.0)
    assert out.any()
    # the contacts the step expels slide (or lose their normal force) from the first step on
    assert np.all((high.first_slide[out] == 0.0) | high.separated[out])
    assert high.max_slide > 0.0 and high.unresolved == 0
    assert np.all(high.max_cone_use[~high.separated] <= 1.0 + 1e-9)  # forces stay in the cones
    # the slide grows with the gain
    higher = free_slide(g, f, lam, 4000.0, d, duration=0.3, dt=2e-4)
    assert higher.max_slide > high.max_slide


def test_the_time_step_converges():
    g, f, lam, d = _sphere()
    a = free_slide(g, f, lam, 2000.0, d, duration=0.1, dt=2e-4).length
    b = free_slide(g, f, lam, 2000.0, d, duration=0.1, dt=1e-4).length
    assert b.max() > 0.0
    np.testing.assert_allclose(a, b, rtol=0.05, atol=0.02 * b.max())


@pytest.mark.slow
def test_slide_bound_of_one_finger():
    """2 (d − μ f_n/k) > s ⟺ k > μ f_n/(d − s/2): 285.7 N/m for d = 4 mm, s = 1 mm."""
    g, f, lam = _one_finger()
    k = slide_bound(
        g,
        f,
        lam,
        [4e-3, 0.0, 0.0],
        1e-3,
        k_start=250.0,
        kv=lambda k: 0.0,
        duration=0.06,
        dt=5e-5,
        rtol=1e-3,
    )
    assert k == pytest.approx(MU * FN / 3.5e-3, rel=5e-3)
    # below the threshold up to k_max: inf; above it at k_start: k_start
    assert slide_bound(g, f, lam, [4e-3, 0, 0], 1.0, k_start=100.0, k_max=120.0, duration=0.01) == (
        np.inf
    )
    k = slide_bound(g, f, lam, [4e-3, 0, 0], 1e-3, k_start=400.0, kv=lambda k: 0.0, duration=0.06)
    assert k == 400.0


def test_bad_input_names_the_argument():
    g, f, lam = _one_finger()
    d = [1e-3, 0.0, 0.0]
    cases = [
        ("forces", {"forces": np.zeros((2, 3))}),
        ("forces", {"forces": np.array([[1.0, 0.0, 1.0]])}),  # outside the cone μ = 0.5
        ("tip_inertia", {"tip_inertia": np.zeros((1, 3, 3))}),
        ("tip_inertia", {"tip_inertia": np.eye(3)}),
        ("step", {"step": [1.0, 2.0]}),
        ("kp", {"kp": -1.0}),
        ("dt", {"dt": 0.0}),
        ("grasp", {"grasp": "ball"}),
    ]
    for name, change in cases:
        args = {"grasp": g, "forces": f, "tip_inertia": lam, "kp": 100.0, "step": d} | change
        with pytest.raises(hc.GraspError, match=name):
            free_slide(**args)
    bare = hc.Grasp(np.zeros((1, 3)), [[0.0, 0.0, 1.0]], MU)
    with pytest.raises(hc.GraspError, match="mass"):
        free_slide(bare, f, lam, 100.0, d)
    with pytest.raises(hc.GraspError, match="inertia"):
        free_slide(bare, f, lam, 100.0, d, mass=1.0, inertia=np.zeros((3, 3)))
    with pytest.raises(hc.GraspError, match="threshold"):
        slide_bound(g, f, lam, d, 0.0, k_start=1.0)
    with pytest.raises(hc.GraspError, match="k_start"):
        slide_bound(g, f, lam, d, 1e-4, k_start=0.0)
