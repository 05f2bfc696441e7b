"""The rolling-contact stiffness (handctrl.gains.rolling) against finite differences of an
independent nonlinear model (tests/gains/nonlinear.py: its own shapes, rotations and root
finding, no linearisation), its special cases and the facts the derivation predicts."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.gains.models import model_weights, relaxed_translation
from handctrl.gains.pads import Pads, contact_kinematics
from handctrl.gains.rolling import (
    PadGeometry,
    contact_response,
    pad_stiffness,
    response_maps,
    wrench_response,
)
from handctrl.theory import skew, stiffness_tensor
from tests.gains import nonlinear as nl
from tests.gains import rolling_cases as rc

TOL = 1e-6  # the acceptance of issue 14: FD agreement to 1e-6 relative
SHAPES = ["ball", "box", "cylinder", "superellipse4", "astroid"]


def _response(
    shape, P, N, F, K, control="centre", radius=rc.PAD, soft=False, torsions=None, spin=None,
    constraints=None,
):  # fmt: skip
    pads = shape.pads(
        P, radius, control=control, torsional_friction=0.01 if soft else None,
        spin_stiffness=spin, constraints=constraints,
    )  # fmt: skip
    kin = contact_kinematics(pads, N, len(P))
    geom = PadGeometry.create(P, N, F, kin, torsions)
    return contact_response(geom, K, pad_stiffness(geom, K))


def _fd_check(name, n, control, seed, **kw):
    sh, nsh, P, N, F, K, L = rc.grasp(name, n, seed=seed)
    soft, tau = kw.get("soft", False), kw.get("torsions")
    Kr = _response(sh, P, N, F, K, control, soft=soft, torsions=tau).stiffness
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, K, control=control, soft=soft, torsion=tau)
    return rc.scaled_error(rc.fd_stiffness(g, L), Kr, L)


def test_rolling_matches_the_nonlinear_model_ball():
    assert _fd_check("ball", 3, "centre", seed=33) < TOL


def test_rolling_matches_the_nonlinear_model_box_contact_point():
    assert _fd_check("box", 3, "contact", seed=34) < TOL


@pytest.mark.slow
@pytest.mark.parametrize("control", ["centre", "contact"])
@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("shape", SHAPES)
def test_rolling_matches_the_nonlinear_model(shape, n, control):
    assert _fd_check(shape, n, control, seed=10 * n + len(shape)) < TOL


@pytest.mark.slow
@pytest.mark.parametrize("shape", SHAPES)
def test_offset_control_and_soft_contacts_match_the_nonlinear_model(shape):
    """A control point fixed to the pad off its axis, and soft contacts (spin locked) with
    planned torsions at the centre and at the contact point."""
    sh, nsh, P, N, F, K, L = rc.grasp(shape, 3, seed=7)
    off = rc.PAD * (0.6 * N + 0.4 * np.cross(N, [0.3, 0.5, 0.8]))
    tau = np.array([2e-3, -1e-3, 5e-4])
    for control, soft in ((off, False), ("centre", True), ("contact", True)):
        Kr = _response(sh, P, N, F, K, control, soft=soft, torsions=tau if soft else None)
        g = nl.NonlinearGrasp(
            nsh, P, rc.PAD, F, K, control=control, soft=soft, torsion=tau if soft else None
        )
        assert rc.scaled_error(rc.fd_stiffness(g, L), Kr.stiffness, L) < TOL


@pytest.mark.slow
def test_contact_force_and_normal_rates_match_the_nonlinear_model():
    """∂F_i/∂q and ∂n_i/∂q (the inputs of the cone test) by finite differences."""
    sh, nsh, P, N, F, K, L = rc.grasp("superellipse4", 3, seed=6)
    r = _response(sh, P, N, F, K, "centre")
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, K, control="centre")

    def both(q):
        s = g.solve(q)
        return np.concatenate([s["F"], s["nw"]], axis=1)

    J = nl.fd_jacobian(both, L)
    S = np.diag([L] * 3 + [1.0] * 3)
    assert np.abs((J[:, :3] - r.force) @ S).max() < TOL * np.abs(r.force @ S).max()
    assert np.abs((J[:, 3:] - r.normal) @ S).max() < TOL * np.abs(r.normal @ S).max()


@pytest.mark.parametrize("shape", ["ball", "box", "cylinder"])
def test_point_model_matches_the_glued_nonlinear_model(shape):
    """The paper's K_o = diag(0, K) + Σ G_iᵀ K_i G_i (3×3 springs glued at the contacts) against
    the nonlinear model with the pads glued to the object."""
    import handctrl as hc

    _sh, nsh, P, N, F, K, L = rc.grasp(shape, 4, seed=5)
    Kt = K[:, :3, :3]
    g = hc.Grasp(P, N, 0.8, wrench=-np.concatenate([F.sum(0), np.cross(P, F).sum(0)]))
    gb = hc.gain_bounds(g, F, weights=Kt / 300.0)
    Ko = gb.object_stiffness(300.0)
    K6 = np.zeros_like(K)
    K6[:, :3, :3] = Kt
    glued = nl.NonlinearGrasp(nsh, P, rc.PAD, F, K6, control="tracking", glued=True)
    assert rc.scaled_error(rc.fd_stiffness(glued, L), Ko, L) < TOL


@pytest.mark.slow
def test_the_check_can_fail():
    """The paper's glued model is far from the rolling FD stiffness of a ball, and so is the
    rolling formula with the curvature left out: the FD check discriminates."""
    sh, nsh, P, N, F, K, L = rc.grasp("ball", 4, seed=2)
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, K, control="centre")
    Kfd = rc.fd_stiffness(g, L)
    rolling = _response(sh, P, N, F, K).stiffness
    flat = Pads(rc.PAD, np.zeros((4, 2)), sh.curvature(P).directions)
    kin = contact_kinematics(flat, N, 4)
    geom = PadGeometry.create(P, N, F, kin)
    no_curvature = contact_response(geom, K, pad_stiffness(geom, K)).stiffness
    G = [np.hstack([np.eye(3), -skew(p)]) for p in P]
    paper = sum(Gi.T @ Ki[:3, :3] @ Gi for Gi, Ki in zip(G, K, strict=True))
    paper[3:, 3:] += stiffness_tensor(P, F)
    assert rc.scaled_error(Kfd, rolling, L) < TOL
    assert rc.scaled_error(Kfd, paper, L) > 1e-2 and rc.scaled_error(Kfd, no_curvature, L) > 1e-3


# -- special cases (rolling.md §6) ----------------------------------------------------------------
def _ball_normal_grip(R=0.04, grip=2.0):
    from handctrl.shapes import Sphere

    az = np.array([0.0, np.pi, np.pi / 2, 3 * np.pi / 2])
    el = np.array([0.0, 0.0, 0.3, -0.3])
    P = R * np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=1)
    N = -P / R
    return Sphere(R), P, N, grip * N


@pytest.mark.slow
def test_free_pads_driven_at_their_centres_leave_a_ball_neutral_to_rotation():
    """Translation-only springs at the pad centres, normal forces: every rotation about the
    centre is neutral for any k_p (a zero rotation block, exactly), confirmed by the nonlinear
    model; gain_bounds names the three neutral rotations about the centre."""
    import handctrl as hc

    sh, P, N, F = _ball_normal_grip()
    K = rc.random_stiffness(np.random.default_rng(4), 4)
    Kt = np.zeros_like(K)
    Kt[:, :3, :3] = K[:, :3, :3]
    Kr = _response(sh, P, N, F, Kt).stiffness
    assert np.abs(Kr[3:, :]).max() < 1e-12 * np.abs(Kr).max()
    assert np.abs(Kr[:, 3:]).max() < 1e-12 * np.abs(Kr).max()
    g = nl.NonlinearGrasp(nl.NLSphere(0.04), P, rc.PAD, F, Kt, control="centre", select_spin=True)
    Kfd = rc.fd_stiffness(g, 0.04)
    assert (
        rc.scaled_error(Kfd, Kr, 0.04) < TOL
        and np.abs(Kfd[3:, 3:]).max() < 1e-8 * np.abs(Kfd).max()
    )
    grasp = hc.Grasp(P, N, 1.0, f_min=0.0)
    gb = hc.gain_bounds(grasp, F, contact_model="rolling", pads=sh.pads(P, rc.PAD))
    assert len(gb.neutral) == 3
    assert all("through (+0.0000, +0.0000, +0.0000)" in s for s in gb.neutral)
    assert np.abs(gb.neutral_directions[:, :3]).max() < 1e-9  # rotations about O
    assert hc.gain_bounds(grasp, F).neutral == ()  # the point model has no neutral direction


def test_contact_point_control_with_a_free_pad_is_the_point_model():
    """Control at the pad's material contact point, no rotational stiffness: to first order the
    pad pivots with the object and K_roll equals the paper's K_o exactly."""
    for name in ["ball", "superellipse4", "box"]:
        sh, _nsh, P, N, F, K, L = rc.grasp(name, 3, seed=9)
        Kt = np.zeros_like(K)
        Kt[:, :3, :3] = K[:, :3, :3]
        Kr = _response(sh, P, N, F, Kt, "contact").stiffness
        G = [np.hstack([np.eye(3), -skew(p)]) for p in P]
        paper = sum(Gi.T @ Ki[:3, :3] @ Gi for Gi, Ki in zip(G, K, strict=True))
        paper[3:, 3:] += stiffness_tensor(P, F)
        assert rc.scaled_error(Kr, paper, L) < 1e-12


def test_zero_radius_is_the_point_model_with_the_rotation_relaxed():
    """r = 0 (a point fingertip): K_o with W_tt − W_tr W_rr⁻¹ W_rt (a point contact transmits
    no moment), the relaxation the point model applies to 6×6 weights."""
    sh, _nsh, P, N, F, K, L = rc.grasp("cylinder", 4, seed=1)
    Kr = _response(sh, P, N, F, K, "contact", radius=0.0).stiffness
    Kx = K[:, :3, :3] - K[:, :3, 3:] @ np.linalg.solve(K[:, 3:, 3:], K[:, 3:, :3])
    np.testing.assert_allclose(relaxed_translation(K), Kx, rtol=1e-12, atol=1e-12)
    G = [np.hstack([np.eye(3), -skew(p)]) for p in P]
    paper = sum(Gi.T @ Ki @ Gi for Gi, Ki in zip(G, Kx, strict=True))
    paper[3:, 3:] += stiffness_tensor(P, F)
    assert rc.scaled_error(Kr, paper, L) < 1e-12
    assert model_weights(K, 4, "point").shape == (4, 3, 3)


def test_symmetry_under_normal_forces_and_not_under_tangential_ones():
    """K_roll is symmetric for normal forces with the control point on the pad's axis and
    symmetric K_i; tangential forces make it non-symmetric (the nonholonomy of rolling)."""
    sh, P, N, F = _ball_normal_grip()
    K = rc.random_stiffness(np.random.default_rng(0), 4)
    for c in ("centre", "contact"):
        Kr = _response(sh, P, N, F, K, c).stiffness
        assert np.abs(Kr - Kr.T).max() < 1e-12 * np.abs(Kr).max()
    sh, _nsh, P, N, F, K, L = rc.grasp("ball", 4, seed=3)
    Kr = _response(sh, P, N, F, K).stiffness
    S = np.diag([L] * 3 + [1.0] * 3)
    assert np.abs(S @ (Kr - Kr.T) @ S).max() > 1e-4 * np.abs(S @ Kr @ S).max()


def _rigid_directions(rng, n, K, c=2):
    """Per finger c random wrench directions it holds rigidly (as the Allegro's four-joint
    fingers hold two), and its stiffness K_i projected onto the motions that keep them."""
    L = 0.05
    S = np.diag([1.0] * 3 + [L] * 3)  # wrench rows [N, N·m] on a common scale
    Ns, Kp = [], []
    for i in range(n):
        N = np.linalg.qr(S @ rng.normal(size=(6, c)))[0]
        Pm = np.eye(6) - N @ N.T  # motions e with Nᵀe = 0 (orthonormal N)
        Ns.append(N)
        Kp.append(Pm @ K[i] @ Pm)
    return Ns, np.array(Kp)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("shape", "control", "rigid"),
    [("ball", "centre", 2), ("box", "contact", 2), ("cylinder", "centre", 3)],
)
def test_fingers_with_rigid_directions_match_the_nonlinear_model(shape, control, rigid):
    """A finger rigid along two wrenches (three: no free pad rotation left) (Pads.constraints:
    the control frame keeps to its motions, the reactions do the rest) against the nonlinear
    model with the same hard constraints (its own reactions as unknowns): stiffness and contact
    forces. The check fails
    when the rigid directions are treated as free (the pseudo-inverse stiffness alone)."""
    sh, nsh, P, N, F, K, L = rc.grasp(shape, 3, seed=21)
    Ns, Kc = _rigid_directions(np.random.default_rng(4), 3, K, rigid)
    pads = sh.pads(P, rc.PAD, control=control, constraints=Ns)
    kin = contact_kinematics(pads, N, 3)
    geom = PadGeometry.create(P, N, F, kin)
    r = contact_response(geom, Kc, pad_stiffness(geom, Kc))
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, Kc, control=control, constraints=Ns)
    assert rc.scaled_error(rc.fd_stiffness(g, L), r.stiffness, L) < TOL
    J = nl.fd_jacobian(lambda q: g.solve(q)["F"], L)
    S = np.diag([L] * 3 + [1.0] * 3)
    assert np.abs((J - r.force) @ S).max() < TOL * np.abs(r.force @ S).max()
    free = _response(sh, P, N, F, Kc + 1e-6 * K, control)  # rigid directions ~free
    assert rc.scaled_error(rc.fd_stiffness(g, L), free.stiffness, L) > 1e-2


@pytest.mark.slow
@pytest.mark.parametrize(
    ("shape", "control", "rigid"),
    [
        ("ball", "centre", 0),
        ("box", "contact", 0),
        ("cylinder", "centre", 2),
        ("superellipse4", "contact", 2),
        ("ball", "contact", 2),
    ],
)
def test_elastic_spin_matches_the_nonlinear_model(shape, control, rigid):
    """Pads whose spin on the object a torsional spring resists (Pads.spin_stiffness, step 9),
    alone and with fingers rigid along two wrenches (the combination a locked spin cannot
    take): stiffness, contact forces and the transmitted torsion against finite differences of
    the nonlinear model with the same spring on its own spin angle. The check fails without the
    spring."""
    sh, nsh, P, N, F, K, L = rc.grasp(shape, 3, seed=27)
    kt = np.array([0.02, 0.5, 3.0])  # [N·m/rad]: weaker and stiffer than the fingers' rotation
    Ns, Kc = (None, K) if rigid == 0 else _rigid_directions(np.random.default_rng(5), 3, K, rigid)
    r = _response(sh, P, N, F, Kc, control, spin=kt, constraints=Ns)
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, Kc, control=control, constraints=Ns, spin=kt)
    fd = rc.fd_stiffness(g, L)
    assert rc.scaled_error(fd, r.stiffness, L) < TOL
    S = np.diag([L] * 3 + [1.0] * 3)
    J = nl.fd_jacobian(lambda q: g.solve(q)["F"], L)
    assert np.abs((J - r.force) @ S).max() < TOL * np.abs(r.force @ S).max()
    T = nl.fd_jacobian(lambda q: g.solve(q)["tau"], L)
    assert np.abs((T - r.torsion) @ S).max() < TOL * np.abs(r.torsion @ S).max()
    free = _response(sh, P, N, F, Kc, control, constraints=Ns)
    assert rc.scaled_error(fd, free.stiffness, L) > 1e-3


def test_spin_stiffness_and_torsional_friction_exclude_each_other():
    sh, _, P, N, *_ = rc.grasp("ball", 3, seed=1)
    pads = sh.pads(P, rc.PAD, torsional_friction=0.01, spin_stiffness=1.0)
    with pytest.raises(GraspError, match="spin_stiffness"):
        contact_kinematics(pads, N, 3)
    with pytest.raises(GraspError, match="spin_stiffness"):
        contact_kinematics(sh.pads(P, rc.PAD, spin_stiffness=-1.0), N, 3)


@pytest.mark.parametrize("variant", ["centre", "soft", "spin", "rigid"])
def test_response_maps_are_affine_in_the_finger_stiffness(variant):
    """response_maps(K0 + kW) = response_maps(K0) + k response_maps(W, constant=False), so the
    bounds' RollingGrasp (maps and blocks precomputed, affine in k) gives contact_response at
    K = K0 + kW."""
    from handctrl.gains.rolling import response_maps
    from handctrl.gains.rolling_bounds import RollingGrasp

    sh, _, P, N, F, K, _ = rc.grasp("cylinder", 3, seed=12)
    kw = {"soft": {"torsional_friction": 0.01}, "spin": {"spin_stiffness": 0.02}}.get(variant, {})
    W = K / 300.0
    if variant == "rigid":
        Ns, K = _rigid_directions(np.random.default_rng(1), 3, K)
        W, kw = K / 300.0, {"constraints": Ns}
    pads = sh.pads(P, rc.PAD, base_stiffness=0.2 * K, **kw)
    kin = contact_kinematics(pads, N, 3)
    geom = PadGeometry.create(P, N, F, kin)
    K0, k = np.asarray(kin.base_stiffness), 37.0
    C, D = response_maps(geom, K0 + k * W)
    C0, D0 = response_maps(geom, K0)
    C1, D1 = response_maps(geom, W, constant=False)
    np.testing.assert_allclose(C0 + k * C1, C, rtol=1e-12, atol=1e-12 * np.abs(C).max())
    np.testing.assert_allclose(D0 + k * D1, D, rtol=1e-12, atol=1e-12 * np.abs(D).max())
    model = RollingGrasp.create(P, N, F, np.full(3, 0.8), kin, W, None, False)
    Kk = K0 + k * W
    want = contact_response(geom, Kk, pad_stiffness(geom, Kk))
    got = model.response(k)
    for name in ("stiffness", "force", "normal", "point", "pad", "torsion"):
        a, b = getattr(got, name), getattr(want, name)
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-10 * np.abs(b).max(initial=1e-300))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("shape", "control", "rigid"),
    [
        ("ball", "centre", 2),
        ("box", "contact", 2),
        ("cylinder", "centre", 0),
        ("ball", "centre", 0),
    ],
)
def test_wrench_response_matches_the_nonlinear_model(shape, control, rigid):
    """An extra wrench of each finger at its control point with the object held (step 10: the
    pads' balance and the rigid directions' reactions) against finite differences of the
    nonlinear model's contact forces in the wrench's size. The check fails without the
    reactions' part."""
    sh, nsh, P, N, F, K, _ = rc.grasp(shape, 3, seed=21)
    rng = np.random.default_rng(8)
    if rigid:
        Ns, Kc = _rigid_directions(np.random.default_rng(4), 3, K, rigid)
    else:
        Ns, Kc = None, K
    pads = sh.pads(P, rc.PAD, control=control, constraints=Ns)
    geom = PadGeometry.create(P, N, F, contact_kinematics(pads, N, 3))
    _, D = response_maps(geom, Kc)
    w = np.concatenate([rng.normal(size=(3, 3)), 0.02 * rng.normal(size=(3, 3))], axis=1)
    _, rows = wrench_response(geom, pad_stiffness(geom, Kc), D, w)
    g = nl.NonlinearGrasp(nsh, P, rc.PAD, F, Kc, control=control, constraints=Ns)

    def forces(s):
        g.extra = s * w
        return g.solve(np.zeros(6))["F"]

    h = 1e-3
    d1 = (forces(h) - forces(-h)) / (2 * h)
    d2 = (forces(h / 2) - forces(-h / 2)) / h
    fd = (4 * d2 - d1) / 3  # Richardson
    assert np.abs(fd - rows[:, 0:3]).max() < TOL * np.abs(fd).max()
    if rigid:
        bare = np.einsum("nra,na->nr", D, wrench_response(geom, pad_stiffness(geom, Kc), D, w)[0])
        assert np.abs(fd - (bare[:, 0:3] + w[:, :3])).max() > 1e-3 * np.abs(fd).max()


def test_settled_forces_are_the_planned_ones_at_the_contact_point():
    """A force-only law at the material contact point leaves no moment unapplied (a_i = 0): the
    settled forces are the planned ones; at the pad centre they are not (a tangential force's
    lever r n × f); a law with the nominal moments (the default) settles to the planned ones."""
    from handctrl.gains.rolling_bounds import RollingGrasp, pinned_step_limits

    sh, _, P, N, F, K, _ = rc.grasp("ball", 3, seed=21)
    mu = np.full(3, 0.8)
    out = {}
    for control in ("contact", "centre"):
        kin = contact_kinematics(sh.pads(P, rc.PAD, control=control), N, 3)
        g = RollingGrasp.create(P, N, F, mu, kin, K / 300.0, None, False)
        out[control] = g.settled_forces(300.0, np.zeros((3, 3)))  # a force-only law
        assert np.array_equal(g.settled_forces(300.0), F)  # the law with the nominal moments
        lim = pinned_step_limits(g, 1e-3, law_moments=np.zeros((3, 3)))
        assert lim.shape == (3,) and np.all(lim > 0)
    assert np.allclose(out["contact"], F, rtol=0, atol=1e-12)
    assert np.abs(out["centre"] - F).max() > 1e-4 * np.abs(F).max()
