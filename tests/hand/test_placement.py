"""Grasp placement: the hand IK puts the fingertip pads on the contacts, or refuses."""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

from handctrl.errors import GraspError, ReachError
from handctrl.hand import (
    Hand,
    contact_point_hand,
    default_placement,
    default_shape,
    place_grasp,
    robots_dir,
)
from handctrl.shapes import Box, Sphere


def hint_directions(hand: Hand) -> np.ndarray:
    assert hand.grasp_hint is not None
    return np.array(hand.grasp_hint.directions)


def pose(position, rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    T[:3, 3] = position
    return T


@pytest.mark.parametrize("radius", [0.03, 0.035, 0.04])
def test_allegro_pads_touch_a_sphere_to_well_under_a_millimetre(
    allegro: Hand, radius: float
) -> None:
    centre = np.array([0.09, 0.0, 0.02])
    placement = place_grasp(allegro, Sphere(radius), centre)
    # independent check: every pad centre is at radius + pad radius from the ball's centre
    tips = allegro.fingertip_positions(placement.q)
    gap = np.linalg.norm(tips - centre, axis=1) - (radius + allegro.pad_radius)
    assert np.abs(gap).max() < 1e-3
    assert np.abs(gap).max() < 1e-9  # in fact it converges
    assert placement.max_residual < 1e-9
    assert np.allclose(placement.fingertip_positions, tips)
    # the contact is the pad centre moved by the pad radius along the inward normal
    n_palm = (centre - tips) / np.linalg.norm(centre - tips, axis=1, keepdims=True)
    assert np.allclose(placement.contact_normals, n_palm, atol=1e-9)
    assert np.allclose(placement.contact_points, tips + 0.012 * n_palm, atol=1e-9)
    assert np.all(placement.q >= allegro.lower)
    assert np.all(placement.q <= allegro.upper)


def test_the_thumb_opposes_the_fingers(allegro: Hand) -> None:
    placement = default_placement(allegro)
    n = placement.contact_normals
    assert placement.fingers[3] == "thumb"
    assert n[3] @ n[:3].mean(axis=0) < -0.5
    # no common component of all the normals towards the palm (−x): internal forces can balance
    assert not np.all(n[:, 0] < 0.0)


def finger_points(hand: Hand, q: np.ndarray, finger: int) -> np.ndarray:
    """The finger's joint origins below the palm, the midpoints of its links and its fingertip."""
    model = hand.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    fid = hand.tip_frame_ids[finger]
    chain, j = [], int(model.frames[fid].parentJoint)
    while j > 0:
        chain.append(np.array(data.oMi[j].translation))
        j = int(model.parents[j])
    pts = [*chain[::-1], np.array(data.oMf[fid].translation)]
    mids = [0.5 * (a + b) for a, b in itertools.pairwise(pts)]
    return np.array(pts[1:] + mids)


def test_no_finger_point_is_inside_the_ball(allegro: Hand) -> None:
    ball = Sphere(0.04)
    placement = place_grasp(allegro, ball, np.array([0.09, 0.0, 0.02]))
    for i in range(allegro.n):
        pts = finger_points(allegro, placement.q, i)
        assert len(pts) == 8  # 3 joints off the palm, the tip, the midpoints of 4 links
        assert np.all(np.linalg.norm(pts - [0.09, 0.0, 0.02], axis=1) > 0.04)


def test_grasp_is_in_the_object_frame_with_the_weight(allegro: Hand) -> None:
    ball = Sphere.with_mass(0.04, 0.2)
    rpy = (0.3, -0.2, 0.5)
    T = pose([0.09, 0.0, 0.02], rpy)
    R = T[:3, :3]
    hint_palm = hint_directions(allegro)  # give the same rays, expressed in the object frame
    placement = place_grasp(allegro, ball, T, hint_palm @ R, mu=0.8)
    grasp = placement.grasp
    assert np.allclose(grasp.points, 0.04 * hint_palm @ R)
    assert np.allclose(grasp.normals, -hint_palm @ R)
    assert np.allclose(placement.contact_points, grasp.points @ R.T + T[:3, 3])
    assert grasp.labels == allegro.fingers
    assert np.allclose(grasp.mu, 0.8)
    assert grasp.mass == pytest.approx(0.2)
    assert np.allclose(grasp.wrench[:3], 0.2 * R.T @ allegro.gravity)  # weight, object frame
    assert np.allclose(grasp.wrench[3:], 0.0)
    no_weight = place_grasp(allegro, ball, T, hint_palm @ R, with_gravity=False)
    assert np.allclose(no_weight.grasp.wrench, 0.0)


def test_points_and_directions_give_the_same_placement(allegro: Hand) -> None:
    ball, centre = Sphere(0.04), np.array([0.09, 0.0, 0.02])
    by_rays = place_grasp(allegro, ball, centre, hint_directions(allegro))
    by_points = place_grasp(allegro, ball, centre, points=0.04 * hint_directions(allegro))
    assert np.allclose(by_rays.q, by_points.q)
    assert np.allclose(by_rays.normals, by_points.normals)


def test_restarts_recover_from_a_poor_start(allegro: Hand) -> None:
    q0 = np.array(allegro.lower)  # every joint at its lower limit: LM stalls for 3 fingers
    placement = place_grasp(allegro, Sphere(0.04), np.array([0.09, 0.0, 0.02]), q0=q0, restarts=30)
    assert sum(placement.restarts) > 0
    assert placement.max_residual < 1e-9


def test_trifinger_pads_touch_the_cube_faces(trifinger: Hand) -> None:
    cube = default_shape(trifinger)
    assert isinstance(cube, Box)
    assert cube.size == (0.06, 0.06, 0.06)
    placement = default_placement(trifinger)
    assert placement.max_residual < 1e-9
    tips = placement.fingertip_positions
    centre = placement.transform_object_to_palm[:3, 3]
    # finger0 is on the +x face, the others on the ±y faces, 9.5 mm off the surface
    assert tips[0, 0] - centre[0] == pytest.approx(0.03 + 0.0095)
    assert tips[1, 1] - centre[1] == pytest.approx(0.03 + 0.0095)
    assert tips[2, 1] - centre[1] == pytest.approx(-0.03 - 0.0095)
    assert np.allclose(placement.normals, [[-1, 0, 0], [0, -1, 0], [0, 1, 0]])


def test_trifinger_fingers_reach_the_cube_knee_out(trifinger: Hand) -> None:
    """Issue 12: the placement takes the natural knee-out IK branch: each knee (the middle-to-
    lower joint) lies outside its own fingertip, seen from the cube's vertical axis, so the links
    do not cross above the cube."""
    placement = default_placement(trifinger)
    model = trifinger.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, placement.q)
    axis = placement.transform_object_to_palm[:2, 3]
    tips = placement.fingertip_positions
    for i, finger in enumerate(trifinger.fingers):
        knee = data.oMf[model.getFrameId(f"{finger}_lower_link")].translation
        out = (tips[i, :2] - axis) / np.linalg.norm(tips[i, :2] - axis)  # horizontal, outward
        assert (knee[:2] - axis) @ out > np.linalg.norm(tips[i, :2] - axis) + 0.05


# -- refusals and bad input ----------------------------------------------------------------------
def test_an_object_out_of_reach_is_refused(allegro: Hand) -> None:
    with pytest.raises(ReachError) as err:
        place_grasp(allegro, Sphere(0.04), np.array([0.5, 0.0, 0.0]), restarts=2)
    assert isinstance(err.value, GraspError)
    assert err.value.argument == "directions"
    assert "index" in str(err.value)


def test_bad_placement_input_is_named(allegro: Hand) -> None:
    ball, centre = Sphere(0.04), np.array([0.09, 0.0, 0.02])
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, centre, np.ones((3, 3)))
    assert err.value.argument == "directions"
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, centre, np.ones((4, 3)), points=np.ones((4, 3)))
    assert err.value.argument == "directions"
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, centre, points=np.full((4, 3), 0.01))
    assert err.value.argument == "points"
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, np.eye(3))
    assert err.value.argument == "transform_object_to_palm"
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, bad)
    assert err.value.argument == "transform_object_to_palm"
    with pytest.raises(GraspError) as err:
        place_grasp(allegro, ball, centre, q0=np.zeros(3))
    assert err.value.argument == "q0"


def test_a_hand_without_hint_needs_a_pose() -> None:
    tips = ["finger0_tip_link", "finger120_tip_link", "finger240_tip_link"]
    hand = Hand.from_urdf(robots_dir() / "trifinger.urdf", tips)
    with pytest.raises(GraspError) as err:
        place_grasp(hand, Box((0.06,) * 3))
    assert err.value.argument == "transform_object_to_palm"
    with pytest.raises(GraspError) as err:
        default_shape(hand)
    assert err.value.argument == "hand"
    placed = place_grasp(
        hand,
        Box((0.06,) * 3),
        pin.SE3(np.eye(3), np.array([0, 0, 0.05])),
        [[1.0, 0, 0], [-0.5, 0.866, 0], [-0.5, -0.866, 0]],
        q0=np.tile([-0.2, -0.8, 1.2], 3),
    )
    assert placed.max_residual < 1e-9


def test_contact_point_hand_tracks_the_contact_points(allegro: Hand) -> None:
    hand = allegro
    placement = default_placement(hand, Sphere.with_mass(0.04, 0.2))
    at_contacts = contact_point_hand(hand, placement)
    np.testing.assert_allclose(
        at_contacts.fingertip_positions(placement.q), placement.contact_points, atol=1e-12
    )
    assert np.all(np.asarray(at_contacts.pad_radius) == 0.0)
    # the new frames ride on the distal links: they move with the fingers
    q = placement.q + 0.05
    moved = at_contacts.fingertip_positions(q) - hand.fingertip_positions(q)
    base = placement.contact_points - hand.fingertip_positions(placement.q)
    np.testing.assert_allclose(
        np.linalg.norm(moved, axis=1), np.linalg.norm(base, axis=1), atol=1e-12
    )


def test_wrong_types_are_named(allegro: Hand, allegro_placement) -> None:
    """Issue 13: a non-shape, non-hand or non-placement argument is a GraspError naming it
    (was an AttributeError)."""
    for call, argument in (
        (lambda: place_grasp(allegro, 0.04), "shape"),
        (lambda: place_grasp("allegro", Sphere(0.04)), "hand"),
        (lambda: default_shape(None), "hand"),
        (lambda: contact_point_hand(allegro, allegro_placement.q), "placement"),
        (lambda: place_grasp(allegro, Sphere(0.04), with_gravity="no"), "with_gravity"),
        (lambda: place_grasp(allegro, Sphere(0.04), tol=np.nan), "tol"),
    ):
        with pytest.raises(GraspError) as err:
            call()
        assert err.value.argument == argument


# -- subsets of fingers (issue 12, item 1) -------------------------------------------------------
@pytest.mark.parametrize(
    "fingers", [["thumb", "index", "middle"], ["index", "ring", "thumb"], ["thumb", "middle"]]
)
def test_any_subset_of_fingers_is_placed(allegro: Hand, fingers: list[str]) -> None:
    ball = Sphere.with_mass(0.04, 0.2)
    placed = default_placement(allegro, ball, fingers=fingers)
    full = default_placement(allegro, ball)
    assert placed.fingers == tuple(fingers)
    assert placed.grasp.n == len(fingers)
    assert tuple(placed.grasp.labels) == tuple(fingers)
    assert set(placed.idle_fingers) == set(allegro.fingers) - set(fingers)
    assert placed.max_residual < 1e-9
    # the contacts are the full placement's rows of those fingers
    rows = [allegro.fingers.index(f) for f in fingers]
    np.testing.assert_allclose(placed.points, full.points[rows], atol=1e-12)
    tips = allegro.fingertip_positions(placed.q)[rows]
    np.testing.assert_allclose(tips, placed.fingertip_positions, atol=1e-12)
    # idle fingers: clear of the ball by a pad radius (every joint origin and frame)
    T = placed.transform_object_to_palm
    pin.framesForwardKinematics(allegro.model, allegro.data, placed.q)
    for f in placed.idle_fingers:
        cols = set(allegro.finger_joints[allegro.fingers.index(f)].tolist())
        frames = [
            fr
            for fr in allegro.model.frames
            if fr.parentJoint > 0 and allegro.model.joints[fr.parentJoint].idx_v in cols
        ]
        for fr in frames:
            x = allegro.data.oMf[allegro.model.getFrameId(fr.name)].translation
            assert ball.signed_distance([(x - T[:3, 3]) @ T[:3, :3]])[0] > 0.012
    assert "idle_fingers" in repr(placed)


def test_subset_directions_are_one_per_listed_finger(allegro: Hand) -> None:
    with pytest.raises(GraspError) as err:
        default_placement(allegro, fingers=["thumb", "index"], directions=np.ones((4, 3)))
    assert err.value.argument == "directions"
    with pytest.raises(GraspError) as err:
        default_placement(allegro, fingers=["thumb", "pinky"])
    assert err.value.argument == "fingers"


def test_an_idle_finger_is_moved_clear_of_the_object(allegro: Hand) -> None:
    """A start pose that curls the idle ring finger into the ball: the ring is moved out of it
    (to the first clear candidate), the contact fingers are placed as usual."""
    from handctrl.hand.placement import _idle_points

    ball = Sphere(0.04)
    ring = allegro.finger_joints[allegro.fingers.index("ring")]
    q0 = np.array(allegro.q_pregrasp)
    q0[ring] = [0.3, 0.8, 0.8, 0.8]
    sub = allegro.subset(["index", "middle", "thumb"])
    T = pose(allegro.grasp_hint.position)  # type: ignore[union-attr]
    pin.framesForwardKinematics(allegro.model, sub.data, q0)
    assert ball.signed_distance(_idle_points(sub) - T[:3, 3]).min() < -0.01  # inside at start
    placed = place_grasp(allegro, ball, T, fingers=["index", "middle", "thumb"], q0=q0)
    assert not np.allclose(placed.q[ring], q0[ring])
    pin.framesForwardKinematics(allegro.model, sub.data, placed.q)
    assert ball.signed_distance(_idle_points(sub) - T[:3, 3]).min() > 0.012
    assert placed.max_residual < 1e-9
