"""Joint ↔ Cartesian finger stiffness and the geometric stiffness of loaded fingers."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.hand import (
    Hand,
    cartesian_stiffness,
    geometric_stiffness,
    joint_stiffness,
    null_projectors,
)


def random_q(hand: Hand, rng: np.random.Generator) -> np.ndarray:
    mid, half = 0.5 * (hand.lower + hand.upper), 0.5 * (hand.upper - hand.lower)
    return mid + 0.7 * half * rng.uniform(-1.0, 1.0, hand.nq)


def trifinger_q(rng: np.random.Generator) -> np.ndarray:
    """Bent fingers, away from the stretched (singular) posture."""
    return np.tile([0.0, -0.6, 1.3], 3) + 0.3 * rng.uniform(-1.0, 1.0, 9)


def random_spd(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    A = rng.normal(size=(n, n))
    return scale * (A @ A.T + n * np.eye(n))


def fingertip_law_torque(
    hand: Hand, q: np.ndarray, f: np.ndarray, Kx: np.ndarray, x_d: np.ndarray
) -> np.ndarray:
    """τ(q) = Σ J_iᵀ (f_i + K_i (x_d,i − x_i(q))): the Cartesian law through the joints."""
    J, x = hand.fingertip_jacobians(q), hand.fingertip_positions(q)
    F = f + np.einsum("nab,nb->na", Kx, x_d - x)
    return np.einsum("nav,na->v", J, F)


# -- the geometric stiffness ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["allegro", "trifinger"])
def test_geometric_stiffness_matches_finite_differences_of_jt_f(
    name: str, request: pytest.FixtureRequest, fd_jacobian
) -> None:
    hand = request.getfixturevalue(name)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q, f = random_q(hand, rng), rng.normal(size=(hand.n, 3))
        Kg = geometric_stiffness(hand, q, f)

        def jt_f(qq: np.ndarray, f: np.ndarray = f) -> np.ndarray:
            return np.einsum("nav,na->v", hand.fingertip_jacobians(qq), f)

        fd = fd_jacobian(jt_f, q)
        assert np.abs(fd).max() > 1e-3  # a real load, not a trivially zero matrix
        assert np.allclose(Kg, -fd, atol=1e-8)
        assert np.allclose(Kg, Kg.T, atol=1e-12)


def test_geometric_stiffness_of_a_pushing_finger_has_the_column_sign(trifinger: Hand) -> None:
    """A stretched finger pushing along its own axis (compression) needs positive K_g = l f."""
    q = np.zeros(9)
    x = trifinger.fingertip_positions(q)
    base = np.array([0.1, 0.0, 0.29])  # finger0's upper joint (robots/trifinger.urdf)
    f = np.zeros((3, 3))
    f[0] = [0.0, 0.0, -2.0]  # pushes straight down, along the hanging finger
    Kg = geometric_stiffness(trifinger, q, f)
    # The upper joint turns the lever r = x − base about the world x axis by φ: the tip height
    # is z(φ) = base_z + r_y sin φ + r_z cos φ, so K_g = −∂²(x·f)/∂φ² = |f_z| (−r_z) at φ = 0.
    lever = x[0] - base
    assert lever[2] == pytest.approx(-0.32)
    assert Kg[0, 0] == pytest.approx(2.0 * -lever[2], rel=1e-9)
    assert Kg[0, 0] > 0.0


# -- the maps and their inverses ------------------------------------------------------------------
def test_joint_stiffness_is_the_torque_jacobian_of_the_fingertip_law(
    allegro: Hand, fd_jacobian
) -> None:
    rng = np.random.default_rng(2)
    q = random_q(allegro, rng)
    f = rng.normal(size=(4, 3))
    Kx = np.array([random_spd(rng, 3, 100.0) for _ in range(4)])
    x_d = allegro.fingertip_positions(q)  # the springs are relaxed at q: the load is f
    Kq = joint_stiffness(allegro, q, Kx, f)
    fd = fd_jacobian(lambda qq: fingertip_law_torque(allegro, qq, f, Kx, x_d), q)
    assert np.allclose(Kq, -fd, atol=1e-6 * np.abs(Kq).max())


def test_unloaded_maps_are_inverse_for_three_joint_fingers(trifinger: Hand) -> None:
    rng = np.random.default_rng(4)
    for _ in range(3):
        q = trifinger_q(rng)
        Kx = np.array([random_spd(rng, 3, 200.0) for _ in range(3)])
        Kq = joint_stiffness(trifinger, q, Kx)
        back = cartesian_stiffness(trifinger, q, Kq)
        assert back.full_rank
        assert np.allclose(back.K, Kx, rtol=1e-8, atol=1e-8)
        blocks = np.zeros((9, 9))
        for cols in trifinger.finger_joints:
            blocks[np.ix_(cols, cols)] = random_spd(rng, 3, 0.5)
        Kx2 = cartesian_stiffness(trifinger, q, blocks).K
        assert np.allclose(joint_stiffness(trifinger, q, Kx2), blocks, atol=1e-9)


def test_square_finger_stiffness_is_the_inverse_congruence(trifinger: Hand) -> None:
    """Independent form for square J: K_x = J⁻ᵀ K_q J⁻¹."""
    rng = np.random.default_rng(6)
    q = trifinger_q(rng)
    kq = rng.uniform(0.5, 2.0, 9)
    K = cartesian_stiffness(trifinger, q, kq).K
    J = trifinger.fingertip_jacobians(q)
    for i, cols in enumerate(trifinger.finger_joints):
        Jinv = np.linalg.inv(J[i][:, cols])
        assert np.allclose(K[i], Jinv.T @ np.diag(kq[cols]) @ Jinv, rtol=1e-9)


def test_four_joint_fingers_round_trip_with_null_stiffness(allegro: Hand) -> None:
    rng = np.random.default_rng(8)
    q = random_q(allegro, rng)
    Kx = np.array([random_spd(rng, 3, 300.0) for _ in range(4)])
    Kq = joint_stiffness(allegro, q, Kx, null_stiffness=0.2)
    assert np.linalg.eigvalsh(Kq).min() > 0.0
    back = cartesian_stiffness(allegro, q, Kq)
    assert np.allclose(back.K, Kx, rtol=1e-7)
    # without the null-space term the 4×4 finger blocks are singular: refused with a reason
    with pytest.raises(GraspError) as err:
        cartesian_stiffness(allegro, q, joint_stiffness(allegro, q, Kx))
    assert err.value.argument == "joint_stiffness"


def test_loaded_maps_are_inverse(allegro: Hand, trifinger: Hand) -> None:
    rng = np.random.default_rng(9)
    q, f = trifinger_q(rng), rng.normal(size=(3, 3))
    Kx = np.array([random_spd(rng, 3, 300.0) for _ in range(3)])
    Kq = joint_stiffness(trifinger, q, Kx, f)
    assert not np.allclose(Kq, joint_stiffness(trifinger, q, Kx))  # the load matters
    assert np.allclose(cartesian_stiffness(trifinger, q, Kq, forces=f).K, Kx, rtol=1e-7)
    q4, f4 = random_q(allegro, rng), rng.normal(size=(4, 3))
    Kx4 = np.array([random_spd(rng, 3, 300.0) for _ in range(4)])
    Kq4 = joint_stiffness(allegro, q4, Kx4, f4, null_stiffness=0.3)
    assert np.allclose(cartesian_stiffness(allegro, q4, Kq4, forces=f4).K, Kx4, rtol=1e-7)


def test_null_projector_annihilates_the_task(allegro: Hand) -> None:
    J = allegro.finger_jacobian(allegro.q_pregrasp, 0)
    N = null_projectors(J)
    assert np.allclose(J @ N, 0.0, atol=1e-12)
    assert np.allclose(N @ N, N, atol=1e-12)
    assert np.linalg.matrix_rank(N, tol=1e-9) == 1


# -- rank reports --------------------------------------------------------------------------------
def test_three_joint_fingers_are_full_rank_away_from_singularities(trifinger: Hand) -> None:
    rng = np.random.default_rng(12)
    for _ in range(5):
        report = cartesian_stiffness(trifinger, trifinger_q(rng), 1.0)
        assert report.full_rank
        assert np.all(np.isfinite(report.condition))
        assert all(u.shape == (0, 3) for u in report.singular_directions)
        assert np.all(np.linalg.eigvalsh(report.K) > 0.0)
        assert "full-rank" in report.message


def test_stretched_finger_reports_the_direction_it_cannot_stiffen(trifinger: Hand) -> None:
    """Straight down (q = 0) the knee is extended: the tip cannot move along the finger (nearly
    vertical; the finger's links are offset sideways by 59.45 mm)."""
    report = cartesian_stiffness(trifinger, np.zeros(9), 1.0)
    assert not report.full_rank
    assert list(report.rank) == [2, 2, 2]
    J = trifinger.fingertip_jacobians(np.zeros(9))
    for i, u in enumerate(report.singular_directions):
        assert u.shape == (1, 3)
        assert np.allclose(u[0] @ J[i], 0.0, atol=1e-12)  # no joint moves the tip along u
        assert abs(u[0, 2]) == pytest.approx(0.32 / np.hypot(0.32, 0.05945), abs=1e-9)
    assert np.all(np.isinf(report.condition))
    assert "rank 2" in report.message
    # the pseudo-inverse stiffness acts only where the finger can move
    for K, u in zip(report.K, report.singular_directions, strict=True):
        assert np.allclose(K @ u[0], 0.0, atol=1e-9)


# -- bad input -----------------------------------------------------------------------------------
def test_bad_stiffness_inputs_are_named(allegro: Hand) -> None:
    q = allegro.q_pregrasp
    with pytest.raises(GraspError) as err:
        joint_stiffness(allegro, q, np.ones((4, 2, 2)))
    assert err.value.argument == "cartesian_stiffness"
    with pytest.raises(GraspError) as err:
        joint_stiffness(allegro, q, np.array([[1.0, 2.0, 0], [0, 1, 0], [0, 0, 1]]))
    assert err.value.argument == "cartesian_stiffness"  # not symmetric
    with pytest.raises(GraspError) as err:
        joint_stiffness(allegro, q, -np.eye(3))
    assert err.value.argument == "cartesian_stiffness"  # not PSD
    with pytest.raises(GraspError) as err:
        joint_stiffness(allegro, q, 100.0, np.zeros((3, 3)))
    assert err.value.argument == "forces"
    with pytest.raises(GraspError) as err:
        cartesian_stiffness(allegro, q, np.ones((16, 16)))
    assert err.value.argument == "joint_stiffness"  # couples the fingers
    with pytest.raises(GraspError) as err:
        cartesian_stiffness(allegro, q, np.ones(15))
    assert err.value.argument == "joint_stiffness"
    with pytest.raises(GraspError) as err:
        cartesian_stiffness(allegro, np.zeros(3), 1.0)
    assert err.value.argument == "q"


def test_finger_stiffness_shapes(trifinger: Hand) -> None:
    """A scalar, one per finger, a shared 3×3 and one 3×3 per finger mean the same K_x."""
    q = np.tile([0.0, -0.6, 1.3], 3)
    I3 = np.eye(3)
    assert np.allclose(joint_stiffness(trifinger, q, 5.0), joint_stiffness(trifinger, q, 5.0 * I3))
    per_finger = joint_stiffness(trifinger, q, [1.0, 2.0, 3.0])
    assert np.allclose(per_finger, joint_stiffness(trifinger, q, [I3, 2.0 * I3, 3.0 * I3]))
    assert not np.allclose(per_finger, joint_stiffness(trifinger, q, 2.0))
    K = np.diag([1.0, 2.0, 3.0])
    assert np.allclose(joint_stiffness(trifinger, q, K), joint_stiffness(trifinger, q, [K, K, K]))


@pytest.mark.parametrize("rcond", [np.nan, -1.0, 2.0, "1e-8", 1e-8j, None])
def test_bad_rcond_is_named(trifinger: Hand, rcond: object) -> None:
    """Issue 13 (tol/nan): rcond = nan was accepted (and made every direction singular)."""
    with pytest.raises(GraspError) as err:
        cartesian_stiffness(trifinger, trifinger.q_default, 1.0, rcond=rcond)  # type: ignore[arg-type]
    assert err.value.argument == "rcond"


@pytest.mark.parametrize(
    ("J", "damping", "argument"),
    [
        (3.0, 0.0, "J"),
        ([[1.0, 2.0], [3.0]], 0.0, "J"),
        (np.full((3, 4), np.nan), 0.0, "J"),
        (np.ones((3, 4)), 0.0, "J"),  # rank 1: J Jᵀ singular without damping
        (np.eye(3, 4), np.nan, "damping"),
        (np.eye(3, 4), -1e-3, "damping"),
        (np.eye(3, 4), 1e300, "damping"),
        (np.eye(3, 4), "0.1", "damping"),
    ],
)
def test_bad_null_projector_input_is_named(J: object, damping: object, argument: str) -> None:
    with pytest.raises(GraspError) as err:
        null_projectors(J, damping)  # type: ignore[arg-type]
    assert err.value.argument == argument
    assert np.allclose(null_projectors(np.ones((3, 4)), 1e-3) @ np.ones(4), 0.0, atol=1e-5)


# -- the full 6 × 6 fingertip stiffness (issue 14) -----------------------------------------------
def frame_jacobians6(hand: Hand, q: np.ndarray) -> np.ndarray:
    """(n, 6, nv) LOCAL_WORLD_ALIGNED frame Jacobians, straight from Pinocchio."""
    import pinocchio as pin

    data = hand.model.createData()
    pin.computeJointJacobians(hand.model, data, q)
    pin.updateFramePlacements(hand.model, data)
    return np.array(
        [
            pin.getFrameJacobian(hand.model, data, f, pin.LOCAL_WORLD_ALIGNED)
            for f in hand.tip_frame_ids
        ]
    )


def tip_poses(hand: Hand, q: np.ndarray) -> list:
    import pinocchio as pin

    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return [data.oMf[f].copy() for f in hand.tip_frame_ids]


@pytest.mark.parametrize("name", ["allegro", "trifinger"])
def test_the_6d_geometric_stiffness_matches_finite_differences(
    name: str, request: pytest.FixtureRequest, fd_jacobian
) -> None:
    """K_g = −∂(Σ J_iᵀ [f_i; m_i])/∂q with the 6 × nv Jacobians, forces and moments."""
    hand = request.getfixturevalue(name)
    rng = np.random.default_rng(12)
    q = random_q(hand, rng) if name == "allegro" else trifinger_q(rng)
    f, m = rng.normal(size=(hand.n, 3)), 0.05 * rng.normal(size=(hand.n, 3))

    def jt_w(qq: np.ndarray) -> np.ndarray:
        J = frame_jacobians6(hand, qq)
        return np.einsum("nav,na->v", J, np.hstack([f, m]))

    fd = fd_jacobian(jt_w, q)
    Kg = geometric_stiffness(hand, q, f, moments=m)
    assert np.abs(fd).max() > 1e-3
    np.testing.assert_allclose(Kg, -fd, atol=1e-8)
    assert not np.allclose(Kg, Kg.T, atol=1e-6)  # a moment fixed in space is not conservative
    np.testing.assert_allclose(
        geometric_stiffness(hand, q, f, moments=np.zeros((hand.n, 3))),
        geometric_stiffness(hand, q, f),
        atol=1e-15,
    )


def _equilibrium_twist(hand: Hand, q0, Kq, load, dw, finger: int) -> np.ndarray:
    """The nonlinear static answer (scipy root, no Hessians): the finger's joints settle where
    τ0 − K_q (q − q0) = J(q)ᵀ (w − δw_ext); returns [δx; δθ] of its control point."""
    import pinocchio as pin
    from scipy.optimize import root

    cols = hand.finger_joints[finger]
    tau0 = frame_jacobians6(hand, q0)[finger][:, cols].T @ load

    def residual(qc: np.ndarray) -> np.ndarray:
        q = np.array(q0)
        q[cols] = qc
        J = frame_jacobians6(hand, q)[finger][:, cols]
        return tau0 - Kq @ (qc - q0[cols]) - J.T @ (load - dw)

    sol = root(residual, q0[cols], tol=1e-15, method="lm")
    assert sol.success
    q = np.array(q0)
    q[cols] = sol.x
    a, b = tip_poses(hand, q0)[finger], tip_poses(hand, q)[finger]
    return np.concatenate([b.translation - a.translation, pin.log3(b.rotation @ a.rotation.T)])


@pytest.mark.parametrize(
    ("name", "loaded"), [("allegro", False), ("allegro", True), ("trifinger", True)]
)
def test_the_6d_compliance_is_the_loaded_fingers_static_answer(
    name: str, loaded: bool, request: pytest.FixtureRequest
) -> None:
    """C_i from fingertip_compliance = ∂[δx; δθ]/∂δw_ext of the nonlinear equilibrium (central
    differences over a root solve), column by column."""
    from handctrl.hand import fingertip_compliance

    hand = request.getfixturevalue(name)
    rng = np.random.default_rng(13)
    q0 = random_q(hand, rng) if name == "allegro" else trifinger_q(rng)
    ni = len(hand.finger_joints[0])
    Kq = np.zeros((hand.nv, hand.nv))
    blocks = [random_spd(rng, ni, 0.2) for _ in range(hand.n)]
    for cols, B in zip(hand.finger_joints, blocks, strict=True):
        Kq[np.ix_(cols, cols)] = B
    f = 0.5 * rng.normal(size=(hand.n, 3)) if loaded else np.zeros((hand.n, 3))
    report = fingertip_compliance(hand, q0, Kq, forces=f)
    eps = 1e-5
    for finger in (0, hand.n - 1):
        load = np.concatenate([f[finger], np.zeros(3)])
        cols = []
        for a in range(6):
            e = np.zeros(6)
            e[a] = eps
            plus = _equilibrium_twist(hand, q0, blocks[finger], load, e, finger)
            minus = _equilibrium_twist(hand, q0, blocks[finger], load, -e, finger)
            cols.append((plus - minus) / (2 * eps))
        C_fd = np.array(cols).T
        C = report.compliance[finger]
        assert np.abs(C_fd - C).max() <= 1e-6 * np.abs(C).max()
    assert report.symmetric
    assert list(report.rank) == [ni] * hand.n


def test_the_rank_structure_of_four_joint_fingers(allegro: Hand, allegro_placement) -> None:
    """Rank 4 of 6: the motions span the Jacobian's range, the constraints are the wrenches
    Jᵀ w = 0, K is the pseudo-inverse (C K C = C, K C K = K) and its form on the motions does
    not depend on the length scale; the 3-D block is cartesian_stiffness."""
    from handctrl.hand import fingertip_compliance

    q, f = allegro_placement.q, 1.2 * allegro_placement.contact_normals
    Kq = joint_stiffness(allegro, q, 400.0, f, null_stiffness=0.05)
    fc = fingertip_compliance(allegro, q, Kq, forces=f)
    other = fingertip_compliance(allegro, q, Kq, forces=f, length=0.02)
    for i, cols in enumerate(allegro.finger_joints):
        J = fc.jacobians[i][:, cols]
        C, K = fc.compliance[i], fc.stiffness[i]
        assert fc.rank[i] == 4
        M, W = fc.motions[i], fc.constraints[i]
        assert M.shape == (6, 4) and W.shape == (6, 2)
        assert np.linalg.matrix_rank(np.hstack([J, M]), tol=1e-9) == 4  # same span
        np.testing.assert_allclose(J.T @ W, 0.0, atol=1e-12)
        np.testing.assert_allclose(C @ W, 0.0, atol=1e-15)
        np.testing.assert_allclose(C @ K @ C, C, atol=1e-9 * np.abs(C).max())
        np.testing.assert_allclose(K @ C @ K, K, atol=1e-9 * np.abs(K).max())
        form = M.T @ K @ M
        np.testing.assert_allclose(M.T @ other.stiffness[i] @ M, form, rtol=1e-8, atol=1e-9)
    ref = cartesian_stiffness(allegro, q, Kq, forces=f).K
    np.testing.assert_allclose(fc.translational_stiffness, ref, rtol=1e-8, atol=1e-6)
    np.testing.assert_allclose(
        fc.translational_stiffness, 400.0 * np.tile(np.eye(3), (4, 1, 1)), rtol=1e-9, atol=1e-6
    )  # the law's K at the fingertip


def test_a_control_point_on_the_pad(allegro: Hand, allegro_placement, fd_jacobian) -> None:
    """At the contact points (fixed to the pads), J is the point's Jacobian and a force there
    has the geometric term of that point."""
    from handctrl.hand import fingertip_compliance

    q, c = allegro_placement.q, allegro_placement.contact_points
    f = 1.0 * allegro_placement.contact_normals
    at = allegro.with_tips_at(q, c)
    np.testing.assert_allclose(at.fingertip_positions(q), c, atol=1e-15)
    fc = fingertip_compliance(allegro, q, 0.5, forces=f, points=c)
    np.testing.assert_allclose(fc.points, c, atol=1e-15)

    def jt_f(qq: np.ndarray) -> np.ndarray:
        return np.einsum("nav,na->v", at.fingertip_jacobians(qq), f)

    Kg = -fd_jacobian(jt_f, q)
    A = 0.5 * np.eye(16) - Kg
    i, cols = 2, allegro.finger_joints[2]
    J = frame_jacobians6(at, q)[i][:, cols]
    ref = J @ np.linalg.solve(A[np.ix_(cols, cols)], J.T)
    np.testing.assert_allclose(fc.compliance[i], ref, rtol=1e-6, atol=1e-9)


def test_the_compliance_in_the_object_frame(allegro: Hand, allegro_placement) -> None:
    import pinocchio as pin

    from handctrl.hand import fingertip_compliance

    q = allegro_placement.q
    fc = fingertip_compliance(allegro, q, 0.5)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = pin.rpy.rpyToMatrix(0.3, -0.2, 0.9), [0.09, 0.0, 0.02]
    obj = fc.in_frame(T)
    R = T[:3, :3]
    B = np.kron(np.eye(2), R.T)
    rng = np.random.default_rng(3)
    for i in range(4):
        w = rng.normal(size=6)  # a wrench in the palm frame
        np.testing.assert_allclose(
            obj.compliance[i] @ (B @ w), B @ (fc.compliance[i] @ w), atol=1e-15
        )
    np.testing.assert_allclose(obj.points, (fc.points - T[:3, 3]) @ R, atol=1e-15)


def test_bad_6d_input_is_named(allegro: Hand) -> None:
    from handctrl.hand import fingertip_compliance

    q = allegro.q_pregrasp
    for kwargs, argument in (
        ({"moments": np.zeros((3, 3))}, "moments"),
        ({"points": np.zeros((4, 2))}, "points"),
        ({"length": -1.0}, "length"),
        ({"rcond": np.nan}, "rcond"),
    ):
        with pytest.raises(GraspError) as err:
            fingertip_compliance(allegro, q, 1.0, **kwargs)
        assert err.value.argument == argument
    with pytest.raises(GraspError) as err:  # a finger that buckles under its load
        fingertip_compliance(allegro, q, 1e-4, forces=np.full((4, 3), 5.0))
    assert err.value.argument == "joint_stiffness"
