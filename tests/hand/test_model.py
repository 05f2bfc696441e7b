"""Hands: the Allegro and three-finger models, fingertip kinematics and gravity."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from handctrl.errors import GraspError
from handctrl.hand import Hand, robots_dir

TRIFINGER_TIPS = ["finger0_tip_link", "finger120_tip_link", "finger240_tip_link"]


def random_q(hand: Hand, rng: np.random.Generator, shrink: float = 0.9) -> np.ndarray:
    mid, half = 0.5 * (hand.lower + hand.upper), 0.5 * (hand.upper - hand.lower)
    return mid + shrink * half * rng.uniform(-1.0, 1.0, hand.nq)


# -- the Allegro ---------------------------------------------------------------------------------
def test_allegro_fingers_are_index_middle_ring_thumb_with_four_joints(allegro: Hand) -> None:
    assert allegro.fingers == ("index", "middle", "ring", "thumb")
    groups = [list(g) for g in allegro.finger_joints]
    # Pinocchio orders the joints index (0-3), thumb (12-15), middle (4-7), ring (8-11)
    assert groups == [[0, 1, 2, 3], [8, 9, 10, 11], [12, 13, 14, 15], [4, 5, 6, 7]]
    names = allegro.joint_names
    expected = {
        "index": (0, 1, 2, 3),
        "middle": (4, 5, 6, 7),
        "ring": (8, 9, 10, 11),
        "thumb": (12, 13, 14, 15),
    }
    for finger, group in zip(allegro.fingers, groups, strict=True):
        assert [names[k] for k in group] == [f"joint_{j}.0" for j in expected[finger]]
    assert allegro.common_joints == ()
    assert np.allclose(allegro.torque_limits, 0.7)


def test_allegro_tip_frames_are_the_pad_sphere_centres(allegro: Hand) -> None:
    """The 12 mm collision spheres sit exactly at the fingertip frames."""
    model, geoms = allegro.model, allegro.collision_model
    for fid, r in zip(allegro.tip_frame_ids, allegro.pad_radius, strict=True):
        frame = model.frames[fid]
        spheres = [
            g
            for g in geoms.geometryObjects
            if g.parentJoint == frame.parentJoint and hasattr(g.geometry, "radius")
        ]
        assert len(spheres) == 1
        assert np.allclose(spheres[0].placement.translation, frame.placement.translation)
        assert spheres[0].geometry.radius == pytest.approx(r) == pytest.approx(0.012)


def test_left_hand_mirrors_the_right(allegro: Hand) -> None:
    """Mirrored in y, with the abduction joints (joint_0.0, joint_4.0, joint_8.0) negated."""
    left = Hand.allegro(side="left")
    q = allegro.q_pregrasp
    q_left = np.array(q)
    q_left[[0, 8, 12]] *= -1.0
    right_x, left_x = allegro.fingertip_positions(q), left.fingertip_positions(q_left)
    assert np.allclose(left_x, right_x * [1.0, -1.0, 1.0], atol=1e-12)
    assert np.allclose(left.q_pregrasp, q_left)


def test_allegro_fingers_close_towards_the_palm_side(allegro: Hand) -> None:
    """Flexing a finger moves its tip to +x (the palm faces +x, fingers extend along +z)."""
    open_x = allegro.fingertip_positions(allegro.q_default)
    q = np.array(allegro.q_default)
    for cols in allegro.finger_joints[:3]:
        q[cols[1:]] += 0.5
    closed_x = allegro.fingertip_positions(q)
    assert np.all(closed_x[:3, 0] > open_x[:3, 0] + 0.01)
    assert np.all(open_x[:3, 2] > 0.05)


# -- kinematics ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["allegro", "trifinger"])
def test_fingertip_jacobians_match_finite_differences(
    name: str, request: pytest.FixtureRequest, fd_jacobian
) -> None:
    hand = request.getfixturevalue(name)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = random_q(hand, rng)
        J = hand.fingertip_jacobians(q)
        assert J.shape == (hand.n, 3, hand.nv)
        assert np.allclose(J, fd_jacobian(hand.fingertip_positions, q, 1e-7), atol=1e-7)


def test_jacobian_blocks_live_on_the_fingers_own_joints(allegro: Hand) -> None:
    J = allegro.fingertip_jacobians(allegro.q_pregrasp)
    for i, cols in enumerate(allegro.finger_joints):
        other = np.setdiff1d(np.arange(allegro.nv), cols)
        assert np.all(J[i][:, other] == 0.0)
        assert np.allclose(allegro.finger_jacobian(allegro.q_pregrasp, i), J[i][:, cols])
    assert np.allclose(allegro.finger_jacobian(allegro.q_pregrasp, "thumb"), J[3][:, 4:8])


@pytest.mark.parametrize("name", ["allegro", "trifinger"])
def test_gravity_torques_are_the_gradient_of_the_potential_energy(
    name: str, request: pytest.FixtureRequest, fd_jacobian
) -> None:
    hand = request.getfixturevalue(name)
    q = random_q(hand, np.random.default_rng(5))
    model = hand.model
    data = model.createData()

    def potential(qq: np.ndarray) -> float:
        return float(pin.computePotentialEnergy(model, data, qq))

    assert np.allclose(hand.gravity_torques(q), fd_jacobian(potential, q, 1e-6), atol=1e-7)


def test_gravity_is_settable_in_the_palm_frame() -> None:
    hand = Hand.allegro()
    q = hand.q_pregrasp
    g0 = hand.gravity_torques(q)
    hand.gravity = (0.0, 0.0, 0.0)
    assert np.allclose(hand.gravity_torques(q), 0.0)
    hand.gravity = (0.0, 0.0, 9.81)  # palm upside down: torques flip sign
    assert np.allclose(hand.gravity_torques(q), -g0)
    assert np.allclose(hand.gravity, [0.0, 0.0, 9.81])
    with pytest.raises(GraspError):
        hand.gravity = (0.0, 9.81)


def test_contact_points_are_the_tips_moved_by_the_pad_radius(allegro: Hand) -> None:
    q = allegro.q_pregrasp
    normals = np.tile([1.0, 0.0, 0.0], (4, 1))
    c = allegro.contact_points(q, normals)
    assert np.allclose(c - allegro.fingertip_positions(q), 0.012 * normals)


# -- the three-finger hand -----------------------------------------------------------------------
def test_trifinger_has_three_fingers_of_three_joints_at_120_degrees(trifinger: Hand) -> None:
    assert trifinger.n == 3
    assert [len(g) for g in trifinger.finger_joints] == [3, 3, 3]
    q = np.tile([0.1, -0.4, 1.0], 3)
    x = trifinger.fingertip_positions(q)
    rot = pin.rpy.rpyToMatrix(0.0, 0.0, 2.0 * np.pi / 3.0)
    assert np.allclose(x[1], rot @ x[0], atol=1e-12)
    assert np.allclose(x[2], rot @ x[1], atol=1e-12)
    assert trifinger.pad_radius[0] == pytest.approx(0.0095)


def test_from_urdf_with_defaults() -> None:
    hand = Hand.from_urdf(robots_dir() / "trifinger.urdf", TRIFINGER_TIPS)
    assert hand.fingers == ("finger0", "finger1", "finger2")
    assert np.allclose(hand.torque_limits, 0.36)  # the URDF's efforts
    assert np.allclose(hand.q_default, 0.5 * (hand.lower + hand.upper))


# -- bad input -----------------------------------------------------------------------------------
def test_missing_urdf_is_named() -> None:
    with pytest.raises(GraspError) as err:
        Hand.from_urdf("/nonexistent/hand.urdf", ["tip"])
    assert err.value.argument == "path"


@pytest.mark.parametrize("q", [np.zeros(15), np.zeros((16, 1)), [0.0] * 17])
def test_wrong_q_shape_is_named(allegro: Hand, q: object) -> None:
    with pytest.raises(GraspError) as err:
        allegro.fingertip_positions(q)
    assert err.value.argument == "q"
    assert "(16,)" in str(err.value)


def test_non_finite_q_is_refused(allegro: Hand) -> None:
    q = np.array(allegro.q_default)
    q[2] = np.nan
    with pytest.raises(GraspError) as err:
        allegro.fingertip_jacobians(q)
    assert err.value.argument == "q"


def test_pose_outside_the_limits_is_refused(allegro: Hand) -> None:
    q = np.array(allegro.q_default)
    q[4] = 0.0  # the thumb's first joint starts at 0.263 rad
    with pytest.raises(GraspError) as err:
        Hand(allegro.model, allegro.fingertips, q_default=q)
    assert err.value.argument == "q_default"
    assert "joint_12.0" in str(err.value)


def test_unknown_finger_is_named(allegro: Hand) -> None:
    with pytest.raises(GraspError) as err:
        allegro.finger_jacobian(allegro.q_default, "pinky")
    assert err.value.argument == "finger"


@pytest.mark.parametrize("finger", [4, -1, True, 1.0])
def test_bad_finger_index_is_named(allegro: Hand, finger: object) -> None:
    with pytest.raises(GraspError) as err:
        allegro.finger_jacobian(allegro.q_default, finger)  # type: ignore[arg-type]
    assert err.value.argument == "finger"


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"fingertips": 3.0}, "fingertips"),
        ({"fingertips": None}, "fingertips"),
        ({"fingertips": [TRIFINGER_TIPS[0], TRIFINGER_TIPS[0], TRIFINGER_TIPS[1]]}, "fingertips"),
        ({"fingers": 1.0}, "fingers"),
        ({"fingers": ["a", "b"]}, "fingers"),
        ({"fingers": ["a", "a", "b"]}, "fingers"),
        ({"fingers": ["a", 2, "b"]}, "fingers"),
        ({"name": 1.5}, "name"),
        ({"pad_radius": "0.01"}, "pad_radius"),
        ({"pad_radius": 1j}, "pad_radius"),
    ],
)
def test_bad_hand_construction_is_named(trifinger: Hand, kwargs: dict, argument: str) -> None:
    """Issue 13: non-iterables, repeated frames or names, non-string names, strings and complex
    numbers for numbers — each a GraspError naming the argument (was TypeError or accepted)."""
    args: dict = {"fingertips": TRIFINGER_TIPS, **kwargs}
    with pytest.raises(GraspError) as err:
        Hand(trifinger.model, args.pop("fingertips"), **args)
    assert err.value.argument == argument


@pytest.mark.parametrize("path", [None, 3.0, ["a.urdf"], "/nonexistent/x.urdf"])
def test_a_bad_urdf_path_is_named(path: object) -> None:
    with pytest.raises(GraspError) as err:
        Hand.from_urdf(path, TRIFINGER_TIPS)
    assert err.value.argument == "path"


# -- joint order and drivers (issue 12, item 1) --------------------------------------------------
ALLEGRO_DRIVER = [f"joint_{k}.0" for k in range(16)]  # index, middle, ring, thumb


def test_allegro_model_order_is_index_thumb_middle_ring(allegro: Hand) -> None:
    by_finger = {
        f: [allegro.joint_names[k] for k in c]
        for f, c in zip(allegro.fingers, allegro.finger_joints, strict=True)
    }
    assert by_finger["thumb"] == ["joint_12.0", "joint_13.0", "joint_14.0", "joint_15.0"]
    assert list(allegro.joint_names[4:8]) == by_finger["thumb"]  # thumb second in q
    assert allegro.driver_joints == tuple(ALLEGRO_DRIVER)


def test_joint_order_maps_the_driver_to_the_model(allegro: Hand, rng) -> None:
    order = allegro.joint_order(ALLEGRO_DRIVER)
    assert np.array_equal(order, allegro.joint_order())  # the registry's driver_joints
    assert [allegro.joint_names[k] for k in order] == ALLEGRO_DRIVER
    assert order.tolist() == [0, 1, 2, 3, 8, 9, 10, 11, 12, 13, 14, 15, 4, 5, 6, 7]
    q_model = rng.normal(size=16)
    q_driver = q_model[order]
    back = np.empty(16)
    back[order] = q_driver
    assert np.array_equal(back, q_model)
    # a random driver order round-trips too
    shuffled = list(rng.permutation(allegro.joint_names))
    perm = allegro.joint_order(shuffled)
    assert [allegro.joint_names[k] for k in perm] == shuffled


@pytest.mark.parametrize(
    ("names", "needle"),
    [
        ([*ALLEGRO_DRIVER[:15], "joint_16.0"], "joint_16.0"),  # unknown
        ([*ALLEGRO_DRIVER[:15], "joint_3.0"], "joint_3.0"),  # repeated
        (ALLEGRO_DRIVER[:15], "joint_15.0"),  # missing
        ("joint_0.0", "list"),
        ([0, 1, 2], "strings"),
    ],
)
def test_a_wrong_joint_name_is_named(allegro: Hand, names: object, needle: str) -> None:
    with pytest.raises(GraspError) as err:
        allegro.joint_order(names)
    assert err.value.argument == "names"
    assert needle in str(err.value)


def test_a_hand_without_a_driver_order_says_so(trifinger: Hand) -> None:
    assert trifinger.driver_joints is None
    with pytest.raises(GraspError) as err:
        trifinger.joint_order()
    assert err.value.argument == "names"
    with pytest.raises(GraspError) as err:
        Hand(trifinger.model, TRIFINGER_TIPS, driver_joints=["a"] * 9)
    assert err.value.argument == "driver_joints"


def test_from_urdf_takes_tips_as_a_mapping_and_a_pad_radius() -> None:
    tips = dict(zip(["f0", "f120", "f240"], TRIFINGER_TIPS, strict=True))
    hand = Hand.from_urdf(robots_dir() / "trifinger.urdf", tips=tips, pad_radius=0.0095)
    assert hand.fingers == ("f0", "f120", "f240")
    assert np.allclose(hand.pad_radius, 0.0095)
    old = Hand.from_urdf(robots_dir() / "trifinger.urdf", TRIFINGER_TIPS)  # original spelling
    assert old.fingertips == hand.fingertips
    same = Hand.from_urdf(robots_dir() / "trifinger.urdf", fingertips=TRIFINGER_TIPS)
    assert same.fingertips == hand.fingertips
    for kwargs in ({}, {"tips": TRIFINGER_TIPS, "fingertips": TRIFINGER_TIPS}):
        with pytest.raises(GraspError) as err:
            Hand.from_urdf(robots_dir() / "trifinger.urdf", **kwargs)
        assert err.value.argument == "tips"
    with pytest.raises(GraspError) as err:
        Hand.from_urdf(robots_dir() / "trifinger.urdf", tips=tips, fingers=["a", "b", "c"])
    assert err.value.argument == "fingers"


def test_the_robots_readme_examples_run() -> None:
    """Every ```python block of robots/README.md runs (its asserts included)."""
    import re

    text = (robots_dir() / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2
    for block in blocks:
        exec(compile(block, "robots/README.md", "exec"), {})


# -- finger subsets ------------------------------------------------------------------------------
def test_a_subset_keeps_the_chosen_fingers_and_idles_the_others(allegro: Hand) -> None:
    sub = allegro.subset(["thumb", "index", "middle"])
    assert sub.fingers == ("thumb", "index", "middle")
    assert sub.idle_fingers == ("ring",)
    ring = allegro.finger_joints[allegro.fingers.index("ring")]
    assert sub.idle_joints == tuple(int(k) for k in ring)
    assert allegro.idle_joints == ()
    assert sub.model is allegro.model  # same hand, same gravity
    q = allegro.q_pregrasp
    assert np.array_equal(sub.fingertip_positions(q), allegro.fingertip_positions(q)[[3, 0, 1]])
    assert sub.grasp_hint is not None and allegro.grasp_hint is not None
    assert np.array_equal(sub.grasp_hint.directions, allegro.grasp_hint.directions[[3, 0, 1]])
    assert "idle=['ring']" in repr(sub)
    for bad in (["thumb", "pinky"], ["thumb", "thumb"], [], "thumb"):
        with pytest.raises(GraspError) as err:
            allegro.subset(bad)
        assert err.value.argument == "fingers"


def test_the_docstring_examples_run() -> None:
    import doctest

    import handctrl.hand.model

    result = doctest.testmod(handctrl.hand.model)
    assert result.attempted >= 2 and result.failed == 0
