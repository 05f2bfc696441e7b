"""What a MuJoCo run measured: pushes, the JSON summary and the readable report."""

from __future__ import annotations

import json

import numpy as np
import pytest

from handctrl import Hand
from handctrl.errors import GraspError
from handctrl.shapes import Sphere
from handctrl.sim.mujoco import SLIDE_THRESHOLD, Push, run_mujoco, slide


def test_push_is_validated_and_knows_its_ticks() -> None:
    p = Push(force=(0.0, 8.0, 0.0), start=0.5, duration=0.005, torque=(0.0, 0.0, 0.1))
    assert p.impulse == pytest.approx(0.04)
    np.testing.assert_array_equal(p.wrench, [0.0, 8.0, 0.0, 0.0, 0.0, 0.1])
    assert p.ticks(1e-3) == (500, 505)
    assert Push(start=0.0, duration=1e-4).ticks(1e-3) == (0, 1)  # at least one tick
    assert not p.force.flags.writeable
    for kwargs, argument in (
        ({"force": (1.0, 2.0)}, "push.force"),
        ({"duration": 0.0}, "push.duration"),
        ({"start": -1.0}, "push.start"),
    ):
        with pytest.raises(GraspError) as err:
            Push(**kwargs)
        assert err.value.argument == argument


@pytest.mark.mujoco
def test_summary_is_json_and_str_is_readable(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    placement, plan = grasps["up"]
    r = run_mujoco(
        allegro,
        placement,
        plan,
        shape=ball,
        duration=0.7,
        palm="up",
        push=Push(force=(0, 2, 0), start=0.3),
    )
    s = json.loads(json.dumps(r.summary()))
    assert s["max_drift_m"] == pytest.approx(r.max_drift) and s["push"]["impulse_Ns"] == 0.01
    assert s["real_time_factor"] > 0 and s["fingers"] == list(allegro.fingers)
    text = str(r)
    assert "real time" in text and "push" in text and "drift" in text


@pytest.mark.mujoco
def test_a_ball_that_falls_has_slipped_and_says_when(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """A 0.6 kg ball in a grasp planned for 0.2 kg, palm down: its contacts slide at cone use
    0.99 (the old flag at 0.999 read "no slip") and it falls; slide and fall are reported with the
    time of their first occurrence (issue 14, item 4)."""
    placement, plan = grasps["down"]
    r = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, palm="down", object_mass=0.6)
    assert r.dropped and not r.held and r.slipped
    assert 0.02 < r.drop_time < 0.4
    assert np.all(np.isfinite(r.first_slip)) and np.nanmax(r.first_slip) < r.drop_time
    assert np.all(r.max_slide > SLIDE_THRESHOLD)
    assert np.all(np.isfinite(r.first_loss))
    s = r.summary()
    assert s["slipped"] is True and s["drop_time_s"] == pytest.approx(r.drop_time)
    assert "DROPPED at t =" in str(r) and "slid" in str(r)
    held = run_mujoco(allegro, placement, plan, shape=ball, duration=0.6, palm="down")
    assert held.held and not held.slipped and np.isnan(held.drop_time)
    assert np.all(held.max_slide < SLIDE_THRESHOLD) and np.all(np.isnan(held.first_slip))


def test_slide_integrates_the_sliding_velocity() -> None:
    v = np.zeros((1000, 2, 3))
    v[100:200, 0, 0] = 1e-3  # 0.1 mm along x over 0.1 s
    v[100:200, 1, 1] = 1e-3
    v[200:300, 1, 1] = -1e-3  # back again: a net slide of zero, a path of 0.2 mm
    np.testing.assert_allclose(slide(v, 1e-3, 0.0, 1.0), [1e-4, 0.0], atol=1e-15)
    np.testing.assert_allclose(slide(v, 1e-3, 0.15, 1.0), [5e-5, 5e-5], atol=1e-15)


@pytest.mark.mujoco
def test_the_live_read_and_the_recorded_contacts_agree(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """ContactMonitor.read (one tick, live) and record + finish (raw copies, after the run) give
    the same forces, cone use and sliding speed; the forces balance the weight."""
    import mujoco

    from handctrl.sim.mujoco import ContactMonitor, MujocoOptions, build_scene, palm_gravity
    from handctrl.sim.mujoco.run import _controller
    from handctrl.theory import quaternion_to_matrix

    placement, plan = grasps["up"]
    g = palm_gravity("up")
    scene = build_scene(allegro, ball, placement, gravity=g)
    old = allegro.gravity
    try:
        ctrl = _controller(allegro, placement, plan, MujocoOptions(), g, plan.kp, plan.kv)
        data = scene.make_data()
        ticks = 300
        mon = ContactMonitor(scene, ticks)
        live = ContactMonitor(scene)
        pos, R = np.zeros((ticks, 3)), np.zeros((ticks, 3, 3))
        f, c, s = np.zeros((ticks, 4, 3)), np.zeros((ticks, 4)), np.zeros((ticks, 4))
        for k in range(ticks):
            data.ctrl[scene.actuator_index] = ctrl.step(
                data.qpos[scene.qpos_index], data.qvel[scene.qvel_index]
            )
            mujoco.mj_step(scene.model, data)
            pos[k] = data.xpos[scene.object_body]
            R[k] = quaternion_to_matrix(np.roll(data.xquat[scene.object_body], -1))
            mon.record(data, k)
            live.read(data, f[k], c[k], s[k])
    finally:
        allegro.gravity = old
    rec = mon.finish(R, pos)
    np.testing.assert_allclose(rec.force, f, atol=1e-12)
    np.testing.assert_allclose(rec.cone_ratio, c, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rec.slip_velocity, axis=2), s, atol=1e-12)
    assert rec.in_contact[-1].all() and rec.overflow == 0
    np.testing.assert_allclose(rec.force[-1].sum(axis=0), -ball.mass * g, atol=0.05)
    pts = rec.contact_point[-1]  # on the ball's surface, pad radius from the placement's
    np.testing.assert_allclose(np.linalg.norm(pts, axis=1), ball.radius, atol=1e-3)
