"""The MuJoCo scene: joint maps by name, gravity, the object's pose, the quaternion boundary."""

from __future__ import annotations

import sys

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handctrl import Hand
from handctrl.errors import GraspError, HandctrlError, MujocoUnavailableError
from handctrl.shapes import Cylinder, Sphere
from handctrl.sim.mujoco import (
    PALM_ORIENTATIONS,
    build_scene,
    from_mujoco_quaternion,
    palm_gravity,
    require_mujoco,
    to_mujoco_quaternion,
)
from handctrl.theory import quaternion_to_matrix

pytestmark = pytest.mark.mujoco


def _random_q(hand: Hand, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(hand.lower, hand.upper)


def test_joints_are_mapped_by_name(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    hand = allegro
    placement, _ = grasps["up"]
    scene = build_scene(hand, ball, placement, gravity=palm_gravity("up"))
    model = scene.model
    mj_names = [model.joint(int(j)).name for j in range(model.njnt)]
    assert [mj_names.index(n) for n in hand.joint_names] != list(range(hand.nv))  # orders differ
    rng = np.random.default_rng(7)
    data = mujoco.MjData(model)
    for _ in range(3):
        q = _random_q(hand, rng)
        data.qpos[scene.qpos_index] = q
        mujoco.mj_kinematics(model, data)
        tips = data.xpos[list(scene.tip_bodies)]
        np.testing.assert_allclose(tips, hand.fingertip_positions(q), atol=1e-12)
        np.testing.assert_allclose(data.geom_xpos[list(scene.pad_geoms)], tips, atol=1e-12)
        data.qpos[: hand.nq] = q  # the same numbers mapped by position land elsewhere
        mujoco.mj_kinematics(model, data)
        assert np.abs(data.xpos[list(scene.tip_bodies)] - tips).max() > 1e-3


@pytest.mark.parametrize("palm", sorted(PALM_ORIENTATIONS))
def test_bias_force_is_pinocchio_gravity(
    allegro: Hand, ball: Sphere, grasps: dict, palm: str
) -> None:
    hand = allegro
    placement, _ = grasps["up"]
    g = palm_gravity(palm)
    scene = build_scene(hand, ball, placement, gravity=g)
    data = mujoco.MjData(scene.model)
    q = _random_q(hand, np.random.default_rng(3))
    data.qpos[scene.qpos_index] = q
    tau = np.linspace(-0.5, 0.6, hand.nv)  # within ±0.7 N·m
    data.ctrl[scene.actuator_index] = tau
    mujoco.mj_forward(scene.model, data)
    old = hand.gravity
    try:
        hand.gravity = g
        expected = hand.gravity_torques(q)
    finally:
        hand.gravity = old
    assert np.abs(expected).max() > 1e-3  # a real load
    np.testing.assert_allclose(data.qfrc_bias[scene.qvel_index], expected, atol=1e-12)
    np.testing.assert_allclose(data.qfrc_actuator[scene.qvel_index], tau, atol=1e-12)
    np.testing.assert_allclose(scene.model.actuator_ctrlrange[scene.actuator_index, 1], 0.7)


def test_the_object_starts_at_the_placement(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    """The placement's rotation reaches MuJoCo through the (w, x, y, z) boundary unchanged."""
    placement, _ = grasps["down"]
    scene = build_scene(allegro, ball, placement, gravity=palm_gravity("down"))
    data = scene.make_data()
    T = placement.transform_object_to_palm
    np.testing.assert_allclose(data.xpos[scene.object_body], T[:3, 3], atol=1e-12)
    np.testing.assert_allclose(data.xmat[scene.object_body].reshape(3, 3), T[:3, :3], atol=1e-12)
    q = data.qpos[scene.object_qpos + 3 : scene.object_qpos + 7]
    np.testing.assert_allclose(
        quaternion_to_matrix(from_mujoco_quaternion(q)), T[:3, :3], atol=1e-12
    )


def test_quaternion_orders_at_the_boundary() -> None:
    """handctrl (x, y, z, w) ↔ MuJoCo (w, x, y, z), checked against MuJoCo's own conversion."""
    R = Rotation.from_rotvec([0.3, -1.2, 0.7]).as_matrix()
    xyzw = Rotation.from_matrix(R).as_quat()
    wxyz = np.zeros(4)
    mujoco.mju_mat2Quat(wxyz, R.ravel())
    np.testing.assert_allclose(np.abs(to_mujoco_quaternion(xyzw) @ wxyz), 1.0, atol=1e-12)
    np.testing.assert_allclose(to_mujoco_quaternion([0.0, 0.0, 0.0, 1.0]), [1.0, 0, 0, 0])
    stack = np.random.default_rng(0).normal(size=(5, 4))
    np.testing.assert_array_equal(from_mujoco_quaternion(to_mujoco_quaternion(stack)), stack)


def test_missing_mujoco_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # `import mujoco` now raises ImportError
    with pytest.raises(MujocoUnavailableError, match=r"handctrl\[sim\]") as info:
        require_mujoco()
    assert isinstance(info.value, HandctrlError) and isinstance(info.value, ImportError)


def test_bad_scene_arguments_are_named(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    placement, _ = grasps["up"]
    with pytest.raises(GraspError, match="palm"):
        palm_gravity("sideways")
    with pytest.raises(GraspError, match="contact"):
        build_scene(allegro, ball, placement, gravity=palm_gravity("up"), contact="glue")
    with pytest.raises(GraspError, match="collide"):
        build_scene(allegro, ball, placement, gravity=palm_gravity("up"), collide="some")
    with pytest.raises(GraspError, match="shape"):
        build_scene(allegro, Cylinder(0.03, 0.02, 4.0, 0.05), placement, gravity=(0, 0, -9.81))


def test_the_torsional_friction_is_the_pads_and_the_objects(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """γ of the condim-4 contacts, on every pad and on the object (the default MuJoCo's 5 mm);
    a negative or non-finite γ is named."""
    placement, _ = grasps["up"]
    g = palm_gravity("up")
    for gamma in (0.005, 0.0, 0.05):
        kw = {} if gamma == 0.005 else {"torsional_friction": gamma}
        m = build_scene(allegro, ball, placement, gravity=g, **kw).model
        pads = [
            k
            for k in range(m.ngeom)
            if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, k) or "").startswith("pad_")
        ]
        obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "object_geom")
        assert len(pads) == 4
        np.testing.assert_array_equal(m.geom_friction[[*pads, obj], 1], gamma)
        assert np.all(m.geom_condim[[*pads, obj]] == 4)
    for bad in (-1e-3, float("nan")):
        with pytest.raises(GraspError, match="torsional_friction"):
            build_scene(allegro, ball, placement, gravity=g, torsional_friction=bad)
