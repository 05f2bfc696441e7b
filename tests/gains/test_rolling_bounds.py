"""The gain window under the rolling and soft contact models: the 4 cm ball of issue 14 (the
numbers of the research note), the lower bound as the stability boundary of an independent
model, the upper bound's limits and the soft contacts' torsion."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.gains import Pads
from handctrl.shapes import Sphere
from tests.gains import nonlinear as nl
from tests.gains import rolling_cases as rc

PAD = 0.012


def ball_grasp(a=0.04, grip=2.0, mass=0.0):
    """The Allegro-like ball: contacts on the equator, thumb at 180°, fingers at −40, 0, 40°,
    grip 2 N on each finger (thumb balancing), the weight carried by friction along −z."""
    az = np.radians([180.0, -40.0, 0.0, 40.0])
    P = a * np.stack([np.cos(az), np.sin(az), 0 * az], axis=1)
    N = -P / a
    fn = np.array([grip * (1 + 2 * np.cos(np.radians(40))), grip, grip, grip])
    F = fn[:, None] * N
    if mass:
        A = np.stack([np.ones(4), P[:, 0], P[:, 1]])
        F[:, 2] += np.linalg.lstsq(A, np.array([mass * 9.81, 0, 0]), rcond=None)[0]
    g = hc.Grasp(P, N, 1.0, wrench=[0, 0, -mass * 9.81, 0, 0, 0], f_min=0.0)
    return g, F


def lever(l):
    """K_i = k_p diag(I, l² I): the lever l turns the gain into the pad's rotational stiffness."""
    W = np.zeros((4, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = l**2 * np.eye(3)
    return W


@pytest.mark.parametrize(
    ("control", "l", "want"),
    [
        ("centre", 0.005, 376.06),
        ("centre", 0.012, 70.110),
        ("centre", 1.0, 69.966),
        ("contact", 0.0, 90.956),
        ("contact", 0.012, 84.759),
        ("contact", 0.05, 73.154),
    ],
)
def test_ball_lower_bounds(control, l, want):
    """The research note's table (4 cm ball, 12 mm pads, 2 N grip): the point model's 91.0 N/m;
    pad centre 70.1 at l = 12 mm; contact point 91.0 (= the point model) at l = 0, 84.8 at 12 mm."""
    g, F = ball_grasp()
    pads = Sphere(0.04).pads(g.points, PAD, control=control)
    gb = hc.gain_bounds(g, F, weights=lever(l), contact_model="rolling", pads=pads)
    assert gb.lower == pytest.approx(want, rel=2e-4)
    assert gb.contact_model == "rolling" and gb.asymmetry == 0.0 and gb.lower_check.stable
    point = hc.gain_bounds(g, F, weights=lever(l))
    assert point.lower == pytest.approx(90.956, rel=1e-4)  # the 6×6 relaxed: diag(I) at contacts


def test_ball_centre_control_without_rotational_stiffness():
    """Pads free to rotate, driven at their centres: three neutral rotations about the centre and
    the translation along the palm normal unstable for every k_p (frictionless-like)."""
    g, F = ball_grasp()
    pads = Sphere(0.04).pads(g.points, PAD)
    gb = hc.gain_bounds(g, F, weights=lever(0.0), contact_model="rolling", pads=pads)
    assert gb.lower == np.inf and not gb.feasible and len(gb.neutral) == 3
    q = gb.lower_direction / np.linalg.norm(gb.lower_direction)
    assert np.allclose(np.abs(q), [0, 0, 1, 0, 0, 0], atol=1e-9)
    assert "translation along (+0.000, +0.000, +1.000)" in gb.message
    # with the weight the free pads have no equilibrium at all: a clear error naming the weights
    g2, F2 = ball_grasp(mass=0.2)
    with pytest.raises(hc.GraspError, match="weights"):
        hc.gain_bounds(g2, F2, weights=lever(0.0), contact_model="rolling", pads=pads)


@pytest.mark.parametrize(
    ("control", "l", "want"), [("centre", 0.012, 70.117), ("contact", 0.012, 84.759)]
)
def test_ball_with_its_weight_is_not_symmetric(control, l, want):
    """The 200 g weight carried by friction makes K_roll non-symmetric (tangential forces): the
    energy criterion by a bracketed root; the research note's 70.12 and 84.76 N/m."""
    g, F = ball_grasp(mass=0.2)
    pads = Sphere(0.04).pads(g.points, PAD, control=control)
    gb = hc.gain_bounds(
        g, F, weights=lever(l), contact_model="rolling", pads=pads, disturbance=1e-3
    )
    assert gb.lower == pytest.approx(want, rel=2e-4) and gb.asymmetry > 1e-4
    # the boundary: sym K_roll has a negative eigenvalue just below, none just above
    for factor, stable in ((1 - 1e-5, False), (1 + 1e-7, True)):
        K = gb.object_stiffness(gb.lower * factor)
        S = np.diag([0.04] * 3 + [1.0] * 3)
        lam = np.linalg.eigvalsh(S @ (0.5 * (K + K.T)) @ S)[0]
        assert (lam >= -1e-9 * np.abs(S @ K @ S).max()) == stable


@pytest.mark.slow
def test_lower_bound_is_the_boundary_of_the_nonlinear_model():
    """Independent of the library's elimination: the finite-difference stiffness of the
    nonlinear model at 0.99 and 1.01 × lower has a negative / no negative eigenvalue of its
    symmetric part (astroid prism, four pads with a rotational lever)."""
    sh, nsh, P, N, F, _K, L = rc.grasp("astroid", 4, seed=3)
    W = np.zeros((4, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = 0.02**2 * np.eye(3)
    g = hc.Grasp(P, N, 0.8, wrench=-np.concatenate([F.sum(0), np.cross(P, F).sum(0)]), f_min=0.0)
    gb = hc.gain_bounds(g, F, weights=W, contact_model="rolling", pads=sh.pads(P, PAD))
    assert 0 < gb.lower < np.inf
    S = np.diag([L] * 3 + [1.0] * 3)
    for factor, sign in ((0.99, -1), (1.01, 1)):
        model = nl.NonlinearGrasp(nsh, P, PAD, F, gb.lower * factor * W, control="centre")
        Kfd = rc.fd_stiffness(model, L)
        lam = np.linalg.eigvalsh(S @ (0.5 * (Kfd + Kfd.T)) @ S)[0]
        assert np.sign(lam) == sign


def test_zero_radius_pads_give_the_point_models_upper_bound():
    """r = 0 pads at the contacts with K_i = k_p I: the first-order cone test reproduces the
    point model's exact translational limit (μ f_n − |f_t|)/(√(1+μ²) k d)."""
    g, F = ball_grasp(mass=0.2)
    point = hc.gain_bounds(g, F, disturbance=0.002)
    flat = Pads(0.0, control="contact")
    zero = hc.gain_bounds(g, F, disturbance=0.002, contact_model="rolling", pads=flat)
    np.testing.assert_allclose(zero.upper_per_contact, point.upper_per_contact, rtol=1e-8)
    assert zero.lower == pytest.approx(point.lower, rel=1e-9)
    assert zero.upper_method == "linearised" and point.upper_method == "exact"


def test_rolling_upper_bound_is_the_cone_limit_of_the_linear_response(rng):
    """At 0.999 × each contact's limit no translation |Δx| = d of the linearised response pushes
    it out of its (turning) cone; at 1.001 × the limiting contact's some translation does."""
    g, F = ball_grasp(mass=0.2)
    pads = Sphere(0.04).pads(g.points, PAD)
    d = 1e-3
    gb = hc.gain_bounds(
        g, F, weights=lever(0.012), contact_model="rolling", pads=pads, disturbance=d
    )
    u = rng.normal(size=(20000, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)

    def least_margin(i, k):
        r = gb.model.response(k)
        E = r.force[i] + gb.model.geometry.turn[i] @ r.normal[i]  # the turning frame
        forces = F[i] + d * u @ E[:, :3].T
        return hc.cone_margin(
            forces, np.broadcast_to(g.normals[i], forces.shape), np.ones(len(u))
        ).min()

    for i, k in enumerate(gb.upper_per_contact):
        assert least_margin(i, 0.999 * k) >= 0.0
    assert least_margin(gb.limiting_contact, 1.001 * gb.upper) < 0.0
    assert gb.lower < gb.kp < gb.upper and gb.feasible


@pytest.mark.slow
def test_first_to_leave_agrees_with_the_nonlinear_model():
    """Along the worst translation of the limiting contact, the nonlinear model's cone use of
    that contact reaches 1 between 0.9 and 1.1 × max_disturbance (first order in d)."""
    sh, nsh, P, N, F, K, _L = rc.grasp("ball", 3, seed=8)
    W = K / 300.0
    g = hc.Grasp(P, N, 0.8, wrench=-np.concatenate([F.sum(0), np.cross(P, F).sum(0)]), f_min=0.0)
    k = 300.0
    gb = hc.gain_bounds(g, F, weights=W, contact_model="rolling", pads=sh.pads(P, PAD))
    r = gb.model.response(k)
    radius, i = np.inf, -1
    from handctrl.gains.contact import cone_support_ratio

    E = r.force + gb.model.geometry.turn @ r.normal
    ratio, phi = cone_support_ratio(F, N, g.mu, E[:, :, :3])
    i = int(np.argmin(ratio))
    radius = float(ratio[i])
    t1, t2 = hc.tangent_basis(N)
    c = g.mu[i] * N[i] + np.cos(phi[i]) * t1[i] + np.sin(phi[i]) * t2[i]
    u = -(E[i, :, :3].T @ c)
    u /= np.linalg.norm(u)  # the worst translation for contact i
    model = nl.NonlinearGrasp(nsh, P, PAD, F, k * W, control="centre", steps=8)

    def use(t):
        s = model.solve(np.r_[t * u, 0, 0, 0])
        f, n = s["F"][i], s["nw"][i]
        fn = f @ n
        return np.linalg.norm(f - fn * n) / (g.mu[i] * fn)

    assert use(0.9 * radius) < 1 < use(1.1 * radius)


def test_soft_contacts_hold_a_pinch_about_its_axis():
    """A two-finger pinch: point contacts leave the rotation about the axis neutral; soft
    contacts (torsional friction) lock the spins, and the fingers' rotational stiffness gives
    that rotation 2 k l² (the research note); the torsion limit enters the upper bound."""
    a, k, l = 0.04, 200.0, 0.02
    P = np.array([[a, 0, 0], [-a, 0, 0]])
    N = -P / a
    F = 3.0 * N
    g = hc.Grasp(P, N, 0.8, f_min=0.0)
    W = np.zeros((2, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = l**2 * np.eye(3)
    point = hc.gain_bounds(g, F, weights=W)
    assert len(point.neutral) == 1 and "axis (+1.000, +0.000, +0.000)" in point.neutral[0]
    soft = hc.gain_bounds(
        g, F, weights=W, contact_model="soft", pads=Pads(0.0, torsional_friction=0.005)
    )
    assert soft.neutral == () and soft.lower == pytest.approx(point.lower, rel=1e-9)
    assert soft.object_stiffness(k)[3, 3] == pytest.approx(2 * k * l**2, rel=1e-12)
    # a tiny torsional friction: the torsion a rotation about the axis needs sets the limit
    tight = hc.gain_bounds(
        g, F, weights=W, contact_model="soft", pads=Pads(0.0, torsional_friction=1e-5),
        disturbance=1e-3, rotation=0.01,
    )  # fmt: skip
    loose = hc.gain_bounds(
        g, F, weights=W, contact_model="soft", pads=Pads(0.0, torsional_friction=0.05),
        disturbance=1e-3, rotation=0.01,
    )  # fmt: skip
    assert tight.upper < loose.upper
    with pytest.raises(hc.GraspError, match="torsional_friction"):
        hc.gain_bounds(g, F, weights=W, contact_model="soft", pads=Pads(0.0))


@pytest.mark.parametrize("control", ["centre", "contact"])
def test_pinned_bound_is_the_cone_limit_of_the_settled_step(control):
    """upper_bound="pinned": each contact's limit is where its settled force plus the target
    step's rates (the worst of many sampled step directions) reaches the cone, checked by an
    independent sampling of directions with the cone distance; the point model's pinned bound is
    its static one; a rotation is refused."""
    from handctrl.theory.friction import cone_distance, normal_parts

    g, F = ball_grasp(mass=0.2)
    pads = Sphere(0.04).pads(g.points, PAD, control=control)
    d = 1e-3
    gb = hc.gain_bounds(
        g, F, disturbance=d, weights=lever(0.02), contact_model="rolling", pads=pads,
        upper_bound="pinned",
    )  # fmt: skip
    assert gb.upper_bound == "pinned"
    assert np.isfinite(gb.upper) and gb.upper > 0
    model = gb.model
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(400, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)

    def worst(k):  # the least cone distance over the sampled steps, per contact
        f = model.settled_forces(k)
        out = np.full(4, np.inf)
        for u in dirs:
            w = np.zeros((4, 6))
            w[:, :3] = k * d * u
            dist = cone_distance(*normal_parts(f + model.wrench_rates(k, w), g.normals), g.mu)
            out = np.minimum(out, dist)
        return out

    lim = gb.upper_per_contact
    i = int(np.argmin(lim))
    assert np.all(worst(0.99 * lim[i])[i] >= 0.0)
    assert worst(1.05 * lim[i])[i] < 0.0  # the sampled worst step leaves the cone just above
    point = hc.gain_bounds(g, F, disturbance=d, upper_bound="pinned")
    assert point.upper == hc.gain_bounds(g, F, disturbance=d).upper
    with pytest.raises(hc.GraspError, match="rotation"):
        hc.gain_bounds(
            g, F, disturbance=d, rotation=0.01, weights=lever(0.02), contact_model="rolling",
            pads=pads, upper_bound="pinned",
        )  # fmt: skip
