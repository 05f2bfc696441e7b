"""The stiffness a controller realises, against finite differences of its own torque."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.control import (
    HandController,
    commanded_forces,
    realised_compliance,
    realised_joint_stiffness,
)
from handctrl.hand import Hand, cartesian_stiffness, contact_point_hand, default_placement


def torque_jacobian(ctrl: HandController, fd_jacobian, q: np.ndarray) -> np.ndarray:
    """−∂(τ − g)/∂q of the controller's tick at rest, by central differences."""
    hand = ctrl.hand

    def tau(qq: np.ndarray) -> np.ndarray:
        out = ctrl.step(qq, np.zeros(hand.nv)) - hand.gravity_torques(qq)
        assert not ctrl.fault
        return out

    return -fd_jacobian(tau, q)


@pytest.mark.parametrize(
    "case",
    [
        "at_plan",
        "off_posture",
        "matrix_gains",
        "subset",
        "contact_points",
        "joint_mode",
        "arms",
        "arms_joint_mode",
    ],
)
def test_the_realised_joint_stiffness_is_the_torque_jacobian(
    allegro: Hand, allegro_placement, fd_jacobian, case: str
) -> None:
    placed = allegro_placement
    rng = np.random.default_rng(31)
    kp: object = 400.0
    hand, targets, forces, fingers = (
        allegro,
        placed.fingertip_positions,
        placed.contact_normals,
        None,
    )
    if case == "matrix_gains":
        A = rng.normal(size=(4, 3, 3))
        kp = 200.0 * np.eye(3) + 30.0 * np.einsum("nab,ncb->nac", A, A)
    if case == "subset":
        placed = default_placement(allegro, fingers=["thumb", "index", "middle"])
        targets, forces, fingers = (
            placed.fingertip_positions,
            placed.contact_normals,
            placed.fingers,
        )
    if case == "contact_points":
        hand = contact_point_hand(allegro, placed)
        targets = placed.contact_points
    arms = None
    if case.startswith("arms"):  # forces acting 12 mm off the pad centres: the moments' K_g
        arms = 0.012 * rng.normal(size=(4, 3))
        forces = forces + 0.4 * rng.normal(size=(4, 3))
    ctrl = HandController(
        hand,
        targets,
        1.2 * forces,
        kp=kp,
        kv=1.0,
        null_kp=0.08,
        null_kv=0.002,
        q_target=placed.q,
        torque_limits=np.inf,
        fingers=fingers,
        mode="joint" if case.endswith("joint_mode") else "cartesian",
        arms=arms,
    )
    q = placed.q + (0.03 * rng.normal(size=16) if case in ("off_posture", "arms") else 0.0)
    K = realised_joint_stiffness(ctrl, q)
    K_fd = torque_jacobian(ctrl, fd_jacobian, q)
    assert np.abs(K_fd).max() > 0.1
    np.testing.assert_allclose(K, K_fd, atol=1e-7 * np.abs(K_fd).max())


def test_the_realised_fingertip_stiffness(allegro: Hand, allegro_placement, fd_jacobian) -> None:
    """At the plan the translational part is the commanded K (to the damped pseudo-inverse's
    leak, λ = 1e-3); it equals cartesian_stiffness of the finite-difference K_q under the
    commanded load (the formula of benchmarks/mujoco_experiments.controller_stiffness); the
    posture gain sets the rotational compliance the fingertip law leaves free."""
    placed = allegro_placement
    f = 1.2 * placed.contact_normals
    soft, stiff = (
        HandController(
            allegro,
            placed.fingertip_positions,
            f,
            kp=300.0,
            null_kp=kn,
            q_target=placed.q,
            torque_limits=np.inf,
        )
        for kn in (0.02, 0.2)
    )
    rc = realised_compliance(soft)
    np.testing.assert_allclose(commanded_forces(soft), f, atol=1e-12)  # at the plan: f_d
    np.testing.assert_allclose(
        rc.translational_stiffness, 300.0 * np.tile(np.eye(3), (4, 1, 1)), rtol=1e-3, atol=0.1
    )
    K_fd = torque_jacobian(soft, fd_jacobian, placed.q)
    ref = cartesian_stiffness(allegro, placed.q, 0.5 * (K_fd + K_fd.T), forces=f).K
    np.testing.assert_allclose(rc.translational_stiffness, ref, rtol=1e-6, atol=1e-4)
    assert list(rc.rank) == [4, 4, 4, 4]
    rs = realised_compliance(stiff)
    for i in range(4):
        M = rc.motions[i]
        ratio = np.trace(M.T @ rs.stiffness[i] @ M) / np.trace(M.T @ rc.stiffness[i] @ M)
        assert ratio > 1.0  # a stiffer posture stiffens the pad's free motion
        rot = rc.compliance[i][3:, 3:]
        assert np.trace(rs.compliance[i][3:, 3:]) < np.trace(rot)


@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_the_stiffness_splits_into_kp_times_weights_plus_a_base(
    allegro: Hand, allegro_placement, control_point: str
) -> None:
    """K(k_p) = k_p W + K_0 at the plan: the split from one controller predicts another's 6×6
    fingertip stiffness at other gains exactly; W has rank 3 (k_p stiffens translations)."""
    from handctrl.control import stiffness_split

    placed = allegro_placement
    hand = allegro if control_point == "pad" else contact_point_hand(allegro, placed)
    targets = placed.fingertip_positions if control_point == "pad" else placed.contact_points

    def controller(kp: object) -> HandController:
        return HandController(
            hand,
            targets,
            1.2 * placed.contact_normals,
            kp=kp,
            null_kp=0.08,
            q_target=placed.q,
            torque_limits=np.inf,
        )

    W, K0 = stiffness_split(controller(300.0))
    for kp in (150.0, np.array([200.0, 400.0, 600.0, 800.0])):
        rc = realised_compliance(controller(kp))
        k = np.broadcast_to(kp, (4,))
        np.testing.assert_allclose(
            k[:, None, None] * W + K0,
            rc.stiffness,
            rtol=1e-8,
            atol=1e-8 * np.abs(rc.stiffness).max(),
        )
    K = k[:, None, None] * W + K0
    for i in range(4):
        M = rc.motions[i]  # on the motions the split stiffness inverts the compliance
        np.testing.assert_allclose(rc.compliance[i] @ K[i] @ M, M, atol=1e-9)
        w = np.linalg.eigvalsh(0.5 * (W[i] + W[i].T))
        assert w.min() > -1e-9 * w.max() and np.count_nonzero(w > 1e-9 * w.max()) == 3
