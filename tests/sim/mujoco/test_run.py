"""The Allegro hand holding a ball or a box in MuJoCo with HandController at 1 kHz."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl import Hand
from handctrl.errors import GraspError
from handctrl.shapes import Box, Cylinder, Sphere
from handctrl.sim.mujoco import MujocoOptions, palm_gravity, prepare_grasp, run_mujoco

pytestmark = pytest.mark.mujoco


@pytest.mark.parametrize("palm", ["up", "down"])
def test_allegro_holds_ball_for_3_s(allegro: Hand, ball: Sphere, grasps: dict, palm: str) -> None:
    hand = allegro
    placement, plan = grasps[palm]
    assert plan.ok and np.isfinite(plan.kp)
    R = placement.transform_object_to_palm[:3, :3]
    weight = ball.mass * (R.T @ palm_gravity(palm))
    np.testing.assert_allclose(plan.grasp.wrench[:3], weight, atol=1e-12)  # planned with it
    r = run_mujoco(hand, placement, plan, shape=ball, duration=3.0, palm=palm)
    assert r.max_drift < 5e-3
    assert r.drift_after < 1e-3
    assert r.saturation_count == 0 and r.fault_count == 0
    assert not r.dropped and r.held and not r.slipped
    # the fingers carry the weight: Σ f_i + m g = 0 at rest, measured from MuJoCo's contacts
    np.testing.assert_allclose(
        r.force[-50:].sum(axis=1).mean(axis=0), -ball.mass * r.gravity, atol=0.02
    )
    assert hand.gravity[2] == pytest.approx(-9.81)  # restored


@pytest.mark.parametrize("point", ["pad", "contact"])
def test_the_grasp_rests_at_its_plan_whatever_the_control_point(
    allegro: Hand, ball: Sphere, grasps: dict, point: str
) -> None:
    """At a low gain (67 N/m, 1.34× the point model's bound) the ball stays where it was
    planned: the fingers apply the planned forces at the planned contact points (for the pad
    centre through the moments a_i × f_i of HandController's arms; without them the ball
    settles away from the plan by an offset growing as 1/k_p), and MuJoCo's contact forces are
    the planned ones."""
    placement, plan = grasps["up"]
    r = run_mujoco(
        allegro, placement, plan, shape=ball, duration=1.5, palm="up", control_point=point, kp=67.0
    )
    assert r.max_drift < 1e-4 and r.max_rotation < np.radians(0.05)
    R = placement.transform_object_to_palm[:3, :3]
    np.testing.assert_allclose(r.force[-50:].mean(axis=0), plan.forces @ R.T, atol=0.02)


def test_box_is_held_palm_up(allegro: Hand) -> None:
    box = Box.with_mass((0.06, 0.06, 0.06), 0.2)
    placement, plan = prepare_grasp(allegro, box, palm="up")
    r = run_mujoco(allegro, placement, plan, shape=box, duration=2.0, palm="up")
    assert r.max_drift < 5e-3 and r.drift_after < 1e-3 and r.saturation_count == 0


def test_plan_for_another_palm_is_refused(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    placement, plan = grasps["up"]
    with pytest.raises(GraspError, match="weight"):
        run_mujoco(
            allegro, placement, plan, shape=ball, duration=0.05, settle_time=0.0, palm="down"
        )


def test_sticky_contacts_carry_the_planned_forces(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    placement, plan = grasps["up"]
    r = run_mujoco(
        allegro,
        placement,
        plan,
        shape=ball,
        duration=0.3,
        settle_time=0.1,
        palm="up",
        contact="sticky",
        control_point="contact",
    )
    R = placement.transform_object_to_palm[:3, :3]
    np.testing.assert_allclose(r.force[-1], plan.forces @ R.T, atol=0.05)
    np.testing.assert_allclose(r.force[-1].sum(axis=0), -ball.mass * r.gravity, atol=1e-3)
    assert np.all(r.slip_speed == 0.0) and r.max_drift < 2e-4


def test_options_and_keywords_are_the_same_run(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    """Keywords are overrides of MujocoOptions: the same options, the same (deterministic) run."""
    placement, plan = grasps["up"]
    options = MujocoOptions(
        duration=0.2, settle_time=0.1, palm="up", kp=2.0 * plan.kp, timestep=2e-3
    )
    a = run_mujoco(allegro, placement, plan, shape=ball, options=options)
    keywords = {
        "duration": 0.2,
        "settle_time": 0.1,
        "palm": "up",
        "kp": 2.0 * plan.kp,
        "timestep": 2e-3,
    }
    b = run_mujoco(allegro, placement, plan, shape=ball, **keywords)
    longer = options.replace(duration=1.0)
    c = run_mujoco(allegro, placement, plan, shape=ball, options=longer, duration=0.2)
    assert len(a.time) == 100 and a.kp == 2.0 * plan.kp and a.kv == plan.kv
    for r in (b, c):
        np.testing.assert_array_equal(r.position, a.position)
        np.testing.assert_array_equal(r.force, a.force)


def test_bad_run_arguments_are_named(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    placement, plan = grasps["up"]
    with pytest.raises(GraspError, match="control_point"):
        run_mujoco(allegro, placement, plan, shape=ball, control_point="tip")
    with pytest.raises(GraspError, match="speed"):
        run_mujoco(allegro, placement, plan, shape=ball, speed=2.0)
    with pytest.raises(GraspError, match="options"):
        run_mujoco(allegro, placement, plan, shape=ball, options={"duration": 1.0})
    with pytest.raises(GraspError, match="kp"):
        run_mujoco(allegro, placement, plan, shape=ball, kp=float("nan"))


def test_a_pinned_object_does_not_move_and_a_placement_error_is_measured_from_where_it_was_put(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    placement, plan = grasps["up"]
    pinned = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, pinned=True)
    assert pinned.max_drift == 0.0 and pinned.max_rotation == 0.0 and pinned.held
    assert pinned.in_contact[-100:].all()  # the fingers still press on it
    off = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, object_offset=(0, 1e-3, 0))
    T = placement.transform_object_to_palm
    np.testing.assert_allclose(off.position[0], T[:3, 3] + [0, 1e-3, 0], atol=2e-4)
    assert off.held and off.max_drift < 3e-3  # from the offset pose (the springs pull it back)


def test_noise_latency_and_a_heavier_object_are_run_as_asked(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    placement, plan = grasps["up"]
    base = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6)
    noisy = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, sensor_noise=1e-3)
    again = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, sensor_noise=1e-3)
    late = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, latency=2e-3)
    heavy = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, object_mass=0.3)
    assert np.abs(noisy.position - base.position).max() > 1e-7  # the noise reaches the plant
    np.testing.assert_array_equal(noisy.position, again.position)  # seeded
    assert np.abs(late.position - base.position).max() > 1e-7
    np.testing.assert_allclose(  # the fingers carry the scene's weight, not the planned one
        heavy.force[-50:].sum(axis=1).mean(axis=0), -0.3 * heavy.gravity, atol=0.03
    )
    with pytest.raises(GraspError, match="latency"):
        run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, latency=1.5e-3)


def test_the_urdf_joint_friction_locks_the_fingers(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """With the URDF's own joint friction (5-12 N·m, above the 0.7 N·m motors) the fingers
    cannot move and the ball is lost palm down: why the scene overrides it (stated, measured)."""
    placement, plan = grasps["down"]
    r = run_mujoco(
        allegro, placement, plan, shape=ball, duration=1.0, palm="down", urdf_joint_dynamics=True
    )
    assert r.dropped and r.slipped and np.isfinite(r.drop_time)


def test_a_cylinder_held_on_its_side(allegro: Hand) -> None:
    from handctrl.theory import rotation_matrix

    cyl = Cylinder.with_mass(0.03, 0.03, 2.0, 0.10, 0.2)
    hint = allegro.grasp_hint
    R = rotation_matrix(np.array([-np.pi / 2, 0.0, 0.0]))
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, hint.position
    placement, plan = prepare_grasp(
        allegro, cyl, palm="up", transform_object_to_palm=T, directions=hint.directions @ R
    )
    r = run_mujoco(allegro, placement, plan, shape=cyl, duration=1.5)
    assert r.held and r.max_drift < 3e-3 and r.object_name == "Cylinder"
    assert r.hold is not None and r.hold.verdict in ("settles", "creeps")
