"""The MuJoCo experiments of benchmarks/mujoco_experiments.py against the bounds of gain_bounds:
the k_p sweep across the Liapunov lower bound, pushes beyond the contact-stability bound."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.mujoco_experiments import (
    controller_stiffness,
    critical_damping,
    kp_sweep,
    slip_distance_limit,
)
from handctrl import Grasp, Hand, gain_bounds
from handctrl.shapes import Sphere
from handctrl.sim.mujoco import SLIP_RATIO, Push, run_mujoco


@pytest.mark.mujoco
@pytest.mark.slow
def test_kp_sweep_turns_at_the_lower_bound(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    placement, plan = grasps["up"]
    sweep = kp_sweep(allegro, ball, placement, plan, multipliers=(0.5, 2.0), duration=2.0)
    assert sweep.lower == pytest.approx(plan.gains.lower)
    assert sweep.lower_shapes == pytest.approx(sweep.lower, rel=0.02)
    below, above = sweep.rows
    assert below.verdict != "holds" and below.max_rotation > np.radians(10)
    assert above.verdict == "holds" and above.max_rotation < np.radians(0.5)


@pytest.mark.mujoco
def test_too_stiff_grasp_loses_the_ball_to_a_push(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    placement, plan = grasps["up"]
    gb = gain_bounds(plan.grasp, plan.forces, disturbance=1e-3)
    common = {"shape": ball, "duration": 1.5, "palm": "up", "control_point": "contact"}
    for kp, push, lost in (
        (gb.kp, Push(force=(0, 8, 0)), False),
        (30 * gb.upper, Push(force=(0, 16, 0)), True),
    ):
        kv = critical_damping(plan.grasp, plan.forces, kp)
        r = run_mujoco(allegro, placement, plan, kp=kp, kv=kv, push=push, **common)
        assert r.push is not None and r.push.impulse == pytest.approx(push.impulse)
        assert r.dropped is lost
        if lost:  # a contact reaches its cone first; the torques saturate only after it
            k0 = round(push.start / 1e-3)
            at_cone = np.flatnonzero((r.cone_ratio[k0:] >= SLIP_RATIO).any(axis=1))
            assert at_cone.size and r.time[k0 + at_cone[0]] <= r.first_saturation
            assert r.push.slipped and r.push.first_slip <= r.first_saturation + 0.005
        else:
            assert not r.push.slipped and r.push.residual < 2e-4
            assert r.push.peak_displacement < slip_distance_limit(plan.grasp, plan.forces, kp)


@pytest.mark.mujoco
def test_controller_stiffness_is_isotropic(allegro: Hand, grasps: dict) -> None:
    placement, plan = grasps["up"]
    for point in ("pad", "contact"):
        K = controller_stiffness(allegro, placement, plan, kp=200.0, control_point=point)
        np.testing.assert_allclose(K, np.broadcast_to(200.0 * np.eye(3), K.shape), atol=2.0)


def test_slip_distance_limit_closed_form() -> None:
    # a pinch along z with pure normal forces f_n: sliding along x starts after k_p δ = μ f_n,
    # and the worst direction (into the cone's nearest side) at the cone margin μ f_n/√(1+μ²)
    mu, fn, kp = 0.5, 2.0, 100.0
    g = Grasp(points=[[0, 0, -0.03], [0, 0, 0.03]], normals=[[0, 0, 1], [0, 0, -1]], mu=mu)
    f = fn * g.normals
    assert slip_distance_limit(g, f, kp, (1.0, 0.0, 0.0)) == pytest.approx(mu * fn / kp, rel=1e-9)
    assert slip_distance_limit(g, f, kp) == pytest.approx(mu * fn / np.sqrt(1 + mu**2) / kp)
    # pushing along +z unloads the lower contact: it opens after k_p δ = f_n
    assert slip_distance_limit(g, f, kp, (0.0, 0.0, 1.0)) == pytest.approx(fn / kp, rel=1e-9)


@pytest.mark.mujoco
def test_pinned_ball_slides_at_the_static_upper_bound(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """Object pinned, every fingertip target stepped by 1 mm along the worst direction: no slide
    at 0.95x the static upper bound of gain_bounds, a slide at 1.05x (issue 14: within ±5 %)."""
    from handctrl.sim import worst_translation
    from handctrl.sim.mujoco import SLIDE_THRESHOLD

    placement, plan = grasps["up"]
    upper = gain_bounds(plan.grasp, plan.forces, disturbance=1e-3).upper
    u = worst_translation(plan.grasp, forces=plan.forces, kp=1.0).direction
    R = placement.transform_object_to_palm[:3, :3]
    slides = []
    for factor in (0.95, 1.05):
        kp = factor * upper
        kv = critical_damping(plan.grasp, plan.forces, kp)
        r = run_mujoco(
            allegro, placement, plan, shape=ball, duration=1.0, kp=kp, kv=kv, pinned=True,
            control_point="contact", target_step=R @ (-1e-3 * u), step_time=0.5, settle_time=0.4,
        )  # fmt: skip
        slides.append(r.slide(0.5, 1.0).max())
    assert slides[0] < SLIDE_THRESHOLD < slides[1]


@pytest.mark.mujoco
@pytest.mark.slow
def test_friction_contacts_move_the_transition_off_the_point_bound(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    """Friction contacts, 10 s, a rotational kick about the second principal axis: with the
    springs at the pad centres the ball is lost at 0.15x the point model's bound (7.5 N/m, below
    the rolling model's 12.3 N/m with the spin held) and held at 0.45x; with them at the contact
    points it is held at 0.3x: the point model calls both unstable (docs/results/mujoco_proof.md:
    k* = 0.26x and 0.1x)."""
    from benchmarks.mujoco_proof import kicks, size

    placement, plan = grasps["up"]
    lower = plan.gains.lower
    push = kicks(ball, placement)[1][1]  # about the second principal axis
    verdicts = {}
    for point, factor in (("pad", 0.15), ("pad", 0.45), ("contact", 0.3)):
        kp = factor * lower
        kv = critical_damping(plan.grasp, plan.forces, kp)
        r = run_mujoco(
            allegro, placement, plan, shape=ball, duration=10.0, kp=kp, kv=kv, push=push,
            control_point=point,
        )  # fmt: skip
        verdicts[point, factor] = r.response(1.0, size(ball))
    assert verdicts["pad", 0.15].unstable
    assert not verdicts["pad", 0.45].unstable
    assert not verdicts["contact", 0.3].unstable
