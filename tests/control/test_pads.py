"""fingertip_pads: the controller's fingertip stiffness, the fingers' rigid directions and the
pads in the object frame, as the rolling model of gain_bounds takes them."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl import HandController, gain_bounds
from handctrl.control import fingertip_pads, realised_compliance, stiffness_split
from handctrl.errors import GraspError
from handctrl.hand import contact_point_hand
from handctrl.shapes import Sphere


def _setup(allegro, allegro_placement, control_point="pad", **kw):
    pl = allegro_placement
    ch = contact_point_hand(allegro, pl) if control_point == "contact" else allegro
    T = pl.transform_object_to_palm
    R = T[:3, :3]
    points = (pl.contact_points - T[:3, 3]) @ R  # object frame
    normals = -points / np.linalg.norm(points, axis=1, keepdims=True)
    f = 1.0 * normals
    ctrl = HandController(
        ch, ch.fingertip_positions(pl.q), f @ R.T, kp=40.0, null_kp=0.5, q_target=pl.q, **kw
    )
    return ctrl, Sphere(float(np.linalg.norm(points, axis=1).mean()), 500.0), points, T, f


@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_the_pads_are_the_controllers_stiffness_in_the_object_frame(
    allegro, allegro_placement, control_point
):
    ctrl, ball, points, T, _ = _setup(allegro, allegro_placement, control_point)
    fp = fingertip_pads(
        ctrl, ball, points, T, radius=allegro.pad_radius, control_point=control_point
    )
    W, K0 = stiffness_split(ctrl)
    R = T[:3, :3]
    for i in range(allegro.n):
        # a twist δ in the palm frame is Bᵀ δ_obj: the object-frame stiffness is B K Bᵀ
        B = np.kron(np.eye(2), R.T)
        np.testing.assert_allclose(fp.weights[i], B @ W[i] @ B.T, atol=1e-9 * np.abs(W).max())
        np.testing.assert_allclose(
            fp.pads.base_stiffness[i], B @ K0[i] @ B.T, atol=1e-9 * np.abs(K0).max() + 1e-12
        )
        N = fp.pads.constraints[i]
        assert N.shape == (6, 2)  # a four-joint finger holds two wrenches rigidly
        J = realised_compliance(ctrl).jacobians[i]
        assert np.abs((np.kron(np.eye(2), R) @ N).T @ J).max() < 1e-9  # Jᵀ N = 0 (palm frame)
    np.testing.assert_allclose(fp.kp, 40.0)
    assert fp.pads.control == ("centre" if control_point == "pad" else "contact")


def test_the_rigid_directions_change_the_window(allegro, allegro_placement):
    """Without them the rolling model sees a finger free along its rigid directions."""
    ctrl, ball, points, T, f = _setup(allegro, allegro_placement, "contact")
    fp = fingertip_pads(ctrl, ball, points, T, radius=allegro.pad_radius, control_point="contact")
    from handctrl import Grasp

    g = Grasp(points, -points / np.linalg.norm(points, axis=1, keepdims=True), 1.0)
    with_rigid = gain_bounds(g, f, weights=fp.weights, contact_model="rolling", pads=fp.pads)
    free = gain_bounds(
        g,
        f,
        weights=fp.weights,
        contact_model="rolling",
        pads=type(fp.pads)(**{**fp.pads.__dict__, "constraints": None}),
    )
    assert np.isfinite(with_rigid.lower) and with_rigid.lower > 0
    assert not np.isclose(free.lower, with_rigid.lower, rtol=0.1)


def test_bad_arguments_name_themselves(allegro, allegro_placement):
    ctrl, ball, points, T, _ = _setup(allegro, allegro_placement)
    r = allegro.pad_radius
    with pytest.raises(GraspError, match="points"):
        fingertip_pads(ctrl, ball, points[:3], T, radius=r)
    with pytest.raises(GraspError, match="control_point"):
        fingertip_pads(ctrl, ball, points, T, radius=r, control_point="centre")
    joint, *_ = _setup(allegro, allegro_placement, mode="joint")
    with pytest.raises(GraspError, match="Cartesian"):
        fingertip_pads(joint, ball, points, T, radius=r)
