"""Fingertip apparent inertia Λ = (J M⁻¹ Jᵀ)⁻¹, checked against forward dynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from handctrl.errors import GraspError
from handctrl.hand import Hand, apparent_inertia


def tip_acceleration(hand: Hand, q: np.ndarray, finger: int, wrench: np.ndarray) -> np.ndarray:
    """[a; α] of fingertip ``finger`` at rest under ``wrench`` at the tip (ABA, no gravity):
    independent of CRBA and of the apparent-inertia code."""
    model = pin.Model(hand.model)
    model.gravity = pin.Motion.Zero()
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    fid = hand.tip_frame_ids[finger]
    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
    ddq = pin.aba(model, data, q, np.zeros(hand.nv), J.T @ wrench)
    return J @ ddq  # at rest: no J̇ q̇ term


@pytest.mark.parametrize("name", ["allegro", "trifinger"])
def test_the_mobility_is_what_forward_dynamics_does(name: str, request) -> None:
    hand = request.getfixturevalue(name)
    rng = np.random.default_rng(21)
    q = np.clip(hand.q_pregrasp + 0.1 * rng.normal(size=hand.nq), hand.lower, hand.upper)
    ai3 = apparent_inertia(hand, q)
    ai6 = apparent_inertia(hand, q, rotational=True)
    for i in range(hand.n):
        for _ in range(2):
            w = rng.normal(size=6)
            np.testing.assert_allclose(
                ai6.mobility[i] @ w, tip_acceleration(hand, q, i, w), rtol=1e-9, atol=1e-9
            )
            f = np.concatenate([w[:3], np.zeros(3)])
            a = tip_acceleration(hand, q, i, f)[:3]
            np.testing.assert_allclose(ai3.mobility[i] @ w[:3], a, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(ai3.inertia[i] @ a, w[:3], rtol=1e-7, atol=1e-9)  # Λ a = f
    assert list(ai3.rank) == [3] * hand.n
    nj = len(hand.finger_joints[0])
    assert list(ai6.rank) == [min(nj, 6)] * hand.n  # 4 (Allegro) or 3 (three-finger) of 6
    Lam, A = ai6.inertia[0], ai6.mobility[0]
    np.testing.assert_allclose(A @ Lam @ A, A, atol=1e-9 * np.abs(A).max())
    u = np.tile([1.0, 0.0, 0.0], (hand.n, 1))
    np.testing.assert_allclose(ai3.along(u), 1.0 / ai3.mobility[:, 0, 0])
    assert np.all(ai3.along(u) > 0)


def test_contact_points_and_bad_input(allegro: Hand, allegro_placement) -> None:
    q, c = allegro_placement.q, allegro_placement.contact_points
    ai = apparent_inertia(allegro, q, points=c)
    np.testing.assert_allclose(ai.points, c, atol=1e-15)
    # a fingertip is lighter than its finger: between 1 g and the hand's link masses
    w = np.linalg.eigvalsh(ai.inertia)
    assert np.all(w > 1e-3) and np.all(w < 1.0)
    for kwargs, argument in (
        ({"rotational": "yes"}, "rotational"),
        ({"length": 0.0}, "length"),
        ({"rcond": -1.0}, "rcond"),
    ):
        with pytest.raises(GraspError) as err:
            apparent_inertia(allegro, q, **kwargs)
        assert err.value.argument == argument
