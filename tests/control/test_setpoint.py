"""Plans to palm-frame set-points, and HandController.from_plan (issue 12, item 2)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from handctrl import plan_forces, plan_grasp
from handctrl.control import palm_setpoint, plan_damping
from handctrl.errors import GraspError
from handctrl.gains import suggest_damping
from handctrl.hand import Hand, contact_point_hand, place_grasp
from handctrl.shapes import Sphere
from handctrl.theory.stability import moment_matrix, sym_stiffness

BALL = Sphere.with_mass(0.04, 0.2)


def _rotated_pose(hand: Hand) -> tuple[np.ndarray, np.ndarray]:
    """The hint's ball pose turned by a non-trivial rotation, and the hint's rays in the object
    frame (so the contacts sit where the hint puts them in the palm)."""
    assert hand.grasp_hint is not None
    R = pin.rpy.rpyToMatrix(0.2, 0.1, 0.7)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, hand.grasp_hint.position
    return T, hand.grasp_hint.directions @ R  # d_obj = Rᵀ d_palm


@pytest.fixture(scope="module")
def rotated(allegro: Hand) -> dict:
    T, rays = _rotated_pose(allegro)
    placed = place_grasp(allegro, BALL, T, rays, f_min=1.0)
    plan = plan_grasp(placed.grasp, disturbance=0.0005)
    assert plan.status == "stabilized"
    sub = allegro.subset(["thumb", "index", "middle"])
    rows = [allegro.fingers.index(f) for f in sub.fingers]
    placed3 = place_grasp(allegro, BALL, T, rays[rows], f_min=1.0, fingers=sub.fingers)
    plan3 = plan_grasp(placed3.grasp, disturbance=0.0005)
    assert plan3.status == "stabilized"
    return {"T": T, "placed": placed, "plan": plan, "placed3": placed3, "plan3": plan3}


def test_the_setpoint_is_the_plan_rotated_into_the_palm(allegro: Hand, rotated: dict) -> None:
    T, placed, plan = rotated["T"], rotated["placed"], rotated["plan"]
    R, t = T[:3, :3], T[:3, 3]
    sp = palm_setpoint(allegro, plan, placed)
    # written out: f_palm = R f, targets = the placed pad centres = R ρ + t − r R n
    np.testing.assert_allclose(sp.forces, np.array([R @ f for f in plan.forces]), atol=1e-15)
    pads = np.array(
        [
            R @ p + t - 0.012 * (R @ n)
            for p, n in zip(plan.grasp.points, plan.grasp.normals, strict=True)
        ]
    )
    np.testing.assert_allclose(sp.targets, pads, atol=1e-9)  # the IK's residual
    np.testing.assert_array_equal(sp.targets, placed.fingertip_positions)
    np.testing.assert_array_equal(sp.q_target, placed.q)
    assert sp.fingers == allegro.fingers and sp.hand is allegro
    # without the placement: the same targets from the plan's grasp and the pose
    bare = palm_setpoint(allegro, plan, transform_object_to_palm=T)
    np.testing.assert_allclose(bare.targets, pads, atol=1e-15)
    np.testing.assert_array_equal(bare.forces, sp.forces)
    assert bare.q_target is None
    # an SE3 pose is the same pose
    se3 = palm_setpoint(allegro, plan, transform_object_to_palm=pin.SE3(T))
    np.testing.assert_allclose(se3.targets, bare.targets, atol=1e-15)
    # the planned forces balance the weight in the palm frame too
    g = allegro.gravity
    assert np.allclose(sp.forces.sum(axis=0) + BALL.mass * g, 0.0, atol=1e-6)


def test_a_pose_in_a_frame_fixed_to_the_palm(allegro: Hand, rotated: dict) -> None:
    """frame="camera": a frame of the model on the palm; the pose given in it is converted."""
    model = pin.Model(allegro.model)
    cam = pin.SE3(pin.rpy.rpyToMatrix(0.2, 0.5, -0.7), np.array([0.1, -0.05, 0.3]))
    model.addFrame(pin.Frame("camera", 0, 0, cam, pin.FrameType.OP_FRAME))
    hand = Hand(model, allegro.fingertips, fingers=allegro.fingers, pad_radius=0.012)
    T = rotated["T"]
    T_cam = cam.inverse().homogeneous @ T  # the object pose as a camera would report it
    sp = palm_setpoint(hand, rotated["plan"], transform_object_to_palm=T_cam, frame="camera")
    ref = palm_setpoint(hand, rotated["plan"], transform_object_to_palm=T)
    np.testing.assert_allclose(sp.transform_object_to_palm, T, atol=1e-12)
    np.testing.assert_allclose(sp.targets, ref.targets, atol=1e-12)
    np.testing.assert_allclose(sp.forces, ref.forces, atol=1e-12)
    for frame in ("nowhere", "link_3.0_tip", 3):
        with pytest.raises(GraspError) as err:
            palm_setpoint(hand, rotated["plan"], transform_object_to_palm=T, frame=frame)
        assert err.value.argument == "frame"


def test_contact_points_as_control_points(allegro: Hand, rotated: dict) -> None:
    placed, plan = rotated["placed"], rotated["plan"]
    sp = palm_setpoint(allegro, plan, placed, control_point="contact")
    np.testing.assert_allclose(sp.targets, placed.contact_points, atol=1e-12)
    assert sp.hand.name.endswith("@contacts")
    np.testing.assert_allclose(sp.hand.fingertip_positions(placed.q), sp.targets, atol=1e-15)


def test_a_subset_plan_runs_on_the_subset(allegro: Hand, rotated: dict) -> None:
    placed3, plan3 = rotated["placed3"], rotated["plan3"]
    sp = palm_setpoint(allegro, plan3, placed3)
    assert sp.fingers == ("thumb", "index", "middle")
    assert sp.hand.idle_fingers == ("ring",)
    assert sp.targets.shape == sp.forces.shape == (3, 3)
    contact = palm_setpoint(allegro, plan3, placed3, control_point="contact")
    assert contact.hand.fingers == sp.fingers and contact.hand.idle_fingers == ("ring",)
    np.testing.assert_allclose(contact.targets, placed3.contact_points, atol=1e-12)
    at = contact_point_hand(allegro, placed3)
    assert at.n == 3 and len(at.idle_joints) == 4


def test_plan_damping_is_the_selectors_formula(rotated: dict) -> None:
    plan = rotated["plan"]
    g = plan.grasp
    sym_k = sym_stiffness(moment_matrix(g.points, plan.forces))
    assert plan_damping(g, plan.forces, plan.kp) == pytest.approx(plan.kv, rel=1e-12)
    ref = suggest_damping(g, g.points, sym_k, np.ones(g.n), 300.0)[0]
    assert plan_damping(g, plan.forces, 300.0) == pytest.approx(ref, rel=1e-12)


def test_bad_plans_and_mismatches_are_named(allegro: Hand, rotated: dict) -> None:
    placed, plan, placed3 = rotated["placed"], rotated["plan"], rotated["placed3"]
    infeasible = plan_forces(placed.grasp, f_max=1.0)
    assert infeasible.status == "infeasible"
    cases = [
        (lambda: palm_setpoint(allegro, infeasible, placed), "plan"),
        (lambda: palm_setpoint(allegro, placed.grasp, placed), "plan"),
        (lambda: palm_setpoint(allegro, plan), "transform_object_to_palm"),
        (lambda: palm_setpoint(allegro, plan, placed3), "placement"),
        (
            lambda: palm_setpoint(allegro, plan, placed, transform_object_to_palm=np.eye(4)),
            "transform_object_to_palm",
        ),
        (lambda: palm_setpoint(allegro, plan, placed, frame="palm_link"), "frame"),
        (
            lambda: palm_setpoint(
                allegro, plan, transform_object_to_palm=rotated["T"], control_point="contact"
            ),
            "placement",
        ),
        (lambda: palm_setpoint(allegro, plan, placed, control_point="tip"), "control_point"),
        (lambda: palm_setpoint("allegro", plan, placed), "hand"),
    ]
    for call, argument in cases:
        with pytest.raises(GraspError) as err:
            call()
        assert err.value.argument == argument
