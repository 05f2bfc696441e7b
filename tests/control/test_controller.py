"""The controller as a whole: the tick at the plan, updates, the placed grasp, heap, bad input."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from handctrl.control import HandController, ImpedancePlan, StepInfo
from handctrl.errors import GraspError
from handctrl.hand import Hand


@pytest.mark.parametrize("mode", ["cartesian", "joint"])
def test_step_at_the_plan_is_gravity_plus_the_planned_forces(
    allegro: Hand, planned: dict, make, mode: str
) -> None:
    ctrl = make(mode=mode)
    tau = ctrl.step(planned["q"], np.zeros(16))
    J = allegro.fingertip_jacobians(planned["q"])
    expected = allegro.gravity_torques(planned["q"]) + np.einsum("nav,na->v", J, planned["f"])
    assert np.abs(expected).max() < 0.7  # not saturated: the comparison is exact
    assert np.allclose(tau, expected, atol=1e-12)
    assert not ctrl.status.fault
    assert ctrl.status.saturated == 0
    assert ctrl.mode == ctrl.status.mode == mode


def test_three_finger_hand(trifinger: Hand) -> None:
    q = np.tile([0.0, -0.6, 1.3], 3)
    x, f = trifinger.fingertip_positions(q), np.full((3, 3), 0.2)
    ctrl = HandController(trifinger, x, f, kp=300.0, kv=2.0)
    J = trifinger.fingertip_jacobians(q)
    expected = trifinger.gravity_torques(q) + np.einsum("nav,na->v", J, f)
    assert np.allclose(ctrl.step(q, np.zeros(9)), np.clip(expected, -0.36, 0.36), atol=1e-12)


def test_a_placed_grasp_drives_the_controller(allegro: Hand, allegro_placement) -> None:
    """Placement -> controller: at the placed configuration the tick is g + Σ Jᵀ f_d."""
    placement = allegro_placement
    forces = 1.5 * placement.contact_normals  # squeeze along the inward normals
    ctrl = HandController(
        allegro,
        placement.fingertip_positions,
        forces,
        kp=500.0,
        kv=2.0,
        null_kp=0.05,
        q_target=placement.q,
    )
    J = allegro.fingertip_jacobians(placement.q)
    expected = allegro.gravity_torques(placement.q) + np.einsum("nav,na->v", J, forces)
    assert np.allclose(ctrl.step(placement.q, np.zeros(16)), expected, atol=1e-12)


# -- the plan and its updates --------------------------------------------------------------------
def test_the_controller_exposes_its_frozen_plan(planned: dict, make) -> None:
    ctrl = make(kp=[100.0, 200.0, 300.0, 400.0])
    plan = ctrl.plan
    assert isinstance(plan, ImpedancePlan)
    assert np.allclose(plan.kp[2], 300.0 * np.eye(3))
    assert np.array_equal(plan.q_posture, planned["q"])  # default posture: q_target
    assert np.array_equal(ctrl.targets, planned["x"])
    assert np.array_equal(ctrl.forces, planned["f"])
    ctrl.targets[0, 0] = 1.0  # a copy
    assert np.array_equal(ctrl.targets, planned["x"])


def test_update_matches_a_fresh_controller(allegro: Hand, planned: dict, make) -> None:
    ctrl = make()
    q, dq = planned["q"] + 0.01, np.full(16, 0.1)
    f2, x2 = planned["f"] * 1.5, planned["x"] + 0.002
    ctrl.update(forces=f2, targets=x2)
    fresh = HandController(
        allegro, x2, f2, kp=500.0, kv=5.0, null_kp=0.05, null_kv=0.002, q_target=planned["q"]
    )
    assert np.allclose(ctrl.step(q, dq), fresh.step(q, dq), atol=1e-14)
    ctrl.update(gains=(800.0, 3.0), null_kp=0.1)
    fresh = HandController(
        allegro, x2, f2, kp=800.0, kv=3.0, null_kp=0.1, null_kv=0.002, q_target=planned["q"]
    )
    assert np.allclose(ctrl.step(q, dq), fresh.step(q, dq), atol=1e-14)
    ctrl.update(q_posture=allegro.q_default)
    fresh = HandController(
        allegro,
        x2,
        f2,
        kp=800.0,
        kv=3.0,
        null_kp=0.1,
        null_kv=0.002,
        q_target=planned["q"],
        q_posture=allegro.q_default,
    )
    assert np.allclose(ctrl.step(q, dq), fresh.step(q, dq), atol=1e-14)
    with pytest.raises(GraspError) as err:
        ctrl.update(forces=np.zeros((3, 3)))
    assert err.value.argument == "forces"


# -- counters and memory -------------------------------------------------------------------------
def test_status_counts_the_ticks(planned: dict, make) -> None:
    ctrl = make()
    for _ in range(3):
        ctrl.step(planned["q"], np.zeros(16))
    ctrl.step(planned["q"][:3], np.zeros(16))
    status = ctrl.status
    assert isinstance(status, StepInfo)
    assert (status.ticks, status.fault_count) == (4, 1)
    assert (ctrl.ticks, ctrl.fault, ctrl.fault_count) == (4, True, 1)
    assert ctrl.fault_reason == status.fault_reason
    assert "ticks=4" in repr(ctrl)


def test_memory_does_not_grow_over_many_ticks(planned: dict, make) -> None:
    ctrl = make()
    q, dq = planned["q"] + 0.01, np.full(16, 0.05)
    out = np.empty(16)
    for _ in range(2_000):  # warm up caches
        ctrl.step(q, dq, out)
    tracemalloc.start()
    try:
        before = tracemalloc.take_snapshot()
        for _ in range(20_000):
            ctrl.step(q, dq, out)
        after = tracemalloc.take_snapshot()
    finally:
        tracemalloc.stop()
    growth = sum(s.size_diff for s in after.compare_to(before, "filename"))
    assert growth < 10_000  # bytes: no per-tick leak (20 000 ticks)


# -- bad construction ----------------------------------------------------------------------------
def test_bad_construction_is_named(allegro: Hand, planned: dict) -> None:
    x, f = planned["x"], planned["f"]
    with pytest.raises(GraspError) as err:
        HandController(allegro, x[:3], f, kp=100.0)
    assert err.value.argument == "targets"
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=100.0, mode="joint")
    assert err.value.argument == "q_target"
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=100.0, mode="torque")
    assert err.value.argument == "mode"
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=np.ones((4, 2)))
    assert err.value.argument == "kp"
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=1.0, q_posture=np.zeros(3))
    assert err.value.argument == "q_posture"
    for name, value in (
        ("torque_limits", 0.0),
        ("q_margin", -0.1),
        ("dq_max", np.zeros(16)),
        ("null_damping", -1.0),
        ("q_target", np.zeros(3)),
    ):
        with pytest.raises(GraspError) as err:
            HandController(allegro, x, f, kp=1.0, **{name: value})
        assert err.value.argument == name


@pytest.mark.parametrize("gains", [500.0, (1.0,), (1.0, 2.0, 3.0), "ab", None])
def test_bad_update_gains_are_named(make, gains: object) -> None:
    """Issue 13: update(gains=500.0) raised 'cannot unpack non-iterable float object'."""
    ctrl = make()
    if gains is None:
        ctrl.update(gains=None)  # None: unchanged
        return
    with pytest.raises(GraspError) as err:
        ctrl.update(gains=gains)
    assert err.value.argument == "gains"


def test_the_hand_must_be_a_hand(planned: dict) -> None:
    with pytest.raises(GraspError) as err:
        HandController("allegro", planned["x"], planned["f"], kp=1.0)  # type: ignore[arg-type]
    assert err.value.argument == "hand"


# -- driver joint order (issue 12, item 1) -------------------------------------------------------
DRIVER = [f"joint_{k}.0" for k in range(16)]


@pytest.mark.parametrize("mode", ["cartesian", "joint"])
@pytest.mark.parametrize("spelling", ["indices", "names", "driver"])
def test_a_driver_ordered_sample_gives_the_same_torques_reordered(
    allegro: Hand, planned: dict, make, mode: str, spelling: str
) -> None:
    order = allegro.joint_order(DRIVER)
    given = {"indices": order, "names": DRIVER, "driver": "driver"}[spelling]
    model_ctrl = make(mode=mode)
    driver_ctrl = make(mode=mode, joint_order=given)
    assert np.array_equal(driver_ctrl.joint_order, order)
    rng = np.random.default_rng(3)
    out = np.empty(16)
    for _ in range(5):
        q = planned["q"] + 0.02 * rng.normal(size=16)
        dq = 0.2 * rng.normal(size=16)
        tau_model = model_ctrl.step(q, dq)
        tau_driver = driver_ctrl.step(q[order], dq[order])
        assert np.array_equal(tau_driver, tau_model[order])
        assert driver_ctrl.step(list(q[order]), dq[order], out=out) is out
        # a list takes the NumPy path on either backend: equal to round-off
        np.testing.assert_allclose(out, tau_model[order], rtol=0, atol=1e-14)
        np.testing.assert_allclose(driver_ctrl.last_command, tau_model[order], rtol=0, atol=1e-14)
    # the thumb's first joint is driver index 12, model index 4
    assert allegro.joint_names[4] == "joint_12.0" and order[12] == 4
    bad = planned["q"][order].copy()
    bad[12] = 10.0
    tau = driver_ctrl.step(bad, np.zeros(16))
    assert driver_ctrl.fault
    reason = driver_ctrl.fault_reason or ""
    assert reason.startswith("q[12] = 10 rad") and reason.endswith("(joint_12.0)")
    assert np.array_equal(tau, driver_ctrl.last_command)
    bad[12] = np.nan
    driver_ctrl.step(bad, np.zeros(16))
    assert driver_ctrl.fault_reason == "q[12] is not finite (joint_12.0)"


@pytest.mark.parametrize(
    ("joint_order", "needle"),
    [
        ([*DRIVER[:15], "joint_16.0"], "joint_16.0"),
        ([*DRIVER[:15], "joint_2.0"], "joint_2.0"),
        (DRIVER[:15], "joint_15.0"),
        (np.arange(15), "permutation"),
        (np.zeros(16, dtype=int), "permutation"),
        (np.arange(16) + 0.0, "permutation"),
        ("joints", "permutation"),
    ],
)
def test_a_wrong_joint_order_is_named(make, joint_order: object, needle: str) -> None:
    with pytest.raises(GraspError) as err:
        make(joint_order=joint_order)
    assert err.value.argument == "joint_order"
    assert needle in str(err.value)


# -- a subset of fingers: idle fingers held in joint space (issue 12, item 1) --------------------
def _subset_reference(
    hand: Hand, active: list[str], q, dq, x_d, f_d, kp, kv, q_p, kn, dn, ikp, ikv, lam=1e-3
) -> np.ndarray:
    """τ = g + Σ_active J_iᵀ F_i + Nᵀ y with N from the active Jacobians only and the idle
    joints' posture gains ikp, ikv (numpy only, no controller code)."""
    rows = [hand.fingers.index(f) for f in active]
    J = hand.fingertip_jacobians(q)[rows]
    x = hand.fingertip_positions(q)[rows]
    tau = hand.gravity_torques(q)
    for k in range(len(rows)):
        tau += J[k].T @ (f_d[k] + kp * (x_d[k] - x[k]) - kv * (J[k] @ dq))
    idle = [j for i, c in enumerate(hand.finger_joints) if i not in rows for j in c]
    k_joint, d_joint = np.full(hand.nv, kn), np.full(hand.nv, dn)
    k_joint[idle], d_joint[idle] = ikp, ikv
    y = k_joint * (q_p - q) - d_joint * dq
    Ja = J.reshape(-1, hand.nv)
    pinv = Ja.T @ np.linalg.inv(Ja @ Ja.T + lam**2 * np.eye(Ja.shape[0]))
    return tau + (np.eye(hand.nv) - pinv @ Ja).T @ y


def test_idle_fingers_get_gravity_and_posture_only(allegro: Hand, allegro_placement) -> None:
    fingers = ["thumb", "index", "middle"]
    from handctrl.hand import default_placement

    placed = default_placement(allegro, fingers=fingers)
    f_d = 0.6 * placed.contact_normals
    ctrl = HandController(
        allegro,
        placed.fingertip_positions,
        f_d,
        kp=400.0,
        kv=2.0,
        null_kp=0.05,
        null_kv=0.002,
        q_target=placed.q,
        fingers=fingers,
        idle_kp=0.4,
        idle_kv=0.004,
        torque_limits=np.inf,
    )
    assert ctrl.fingers == tuple(fingers) and ctrl.hand.idle_fingers == ("ring",)
    ring = list(allegro.finger_joints[allegro.fingers.index("ring")])
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = placed.q + 0.03 * rng.normal(size=16)
        dq = 0.3 * rng.normal(size=16)
        tau = ctrl.step(q, dq)
        ref = _subset_reference(
            allegro,
            fingers,
            q,
            dq,
            placed.fingertip_positions,
            f_d,
            400.0,
            2.0,
            placed.q,
            0.05,
            0.002,
            0.4,
            0.004,
        )
        np.testing.assert_allclose(tau, ref, atol=1e-10)
        # the idle finger: gravity + joint PD, exactly; no contact force through its Jacobian
        idle_pd = 0.4 * (placed.q[ring] - q[ring]) - 0.004 * dq[ring]
        g = allegro.gravity_torques(q)
        np.testing.assert_allclose(tau[ring], g[ring] + idle_pd, atol=1e-13)
        # moving the idle finger changes nothing on the contact fingers
        q2 = q.copy()
        q2[ring] += 0.1
        tau2 = ctrl.step(q2, dq)
        others = [k for k in range(16) if k not in ring]
        np.testing.assert_allclose(tau2[others], tau[others], atol=1e-13)


def test_the_joint_mode_holds_idle_fingers_too(allegro: Hand) -> None:
    from handctrl.hand import default_placement

    placed = default_placement(allegro, fingers=["thumb", "index", "middle"])
    ctrl = HandController(
        allegro,
        placed.fingertip_positions,
        0.6 * placed.contact_normals,
        kp=400.0,
        q_target=placed.q,
        mode="joint",
        fingers=placed.fingers,
        idle_kp=0.3,
        idle_kv=0.01,
    )
    ring = list(allegro.finger_joints[allegro.fingers.index("ring")])
    q = placed.q.copy()
    q[ring] += 0.05
    dq = np.zeros(16)
    dq[ring] = 0.2
    tau = ctrl.step(q, dq)
    g = allegro.gravity_torques(q)
    np.testing.assert_allclose(tau[ring], g[ring] - 0.3 * 0.05 - 0.01 * 0.2, atol=1e-12)


def test_no_idle_gain_means_a_limp_gravity_compensated_finger(allegro: Hand) -> None:
    from handctrl.hand import default_placement

    placed = default_placement(allegro, fingers=["thumb", "index"])
    ctrl = HandController(
        allegro,
        placed.fingertip_positions,
        0.5 * placed.contact_normals,
        kp=300.0,
        q_target=placed.q,
        fingers=placed.fingers,
        idle_kp=0.0,
        idle_kv=0.0,
    )
    idle = list(ctrl.hand.idle_joints)
    assert len(idle) == 8
    q = placed.q.copy()
    q[idle] += 0.05
    tau = ctrl.step(q, np.zeros(16))
    np.testing.assert_allclose(tau[idle], allegro.gravity_torques(q)[idle], atol=1e-13)
    with pytest.raises(GraspError) as err:
        HandController(
            allegro,
            placed.fingertip_positions,
            np.zeros((2, 3)),
            kp=1.0,
            fingers=placed.fingers,
            idle_kp=np.ones(3),
        )
    assert err.value.argument == "idle_kp"
    with pytest.raises(GraspError) as err:
        HandController(
            allegro,
            placed.fingertip_positions,
            np.zeros((2, 3)),
            kp=1.0,
            fingers=["thumb", "pinky"],
        )
    assert err.value.argument == "fingers"


def test_the_docstring_examples_run() -> None:
    import doctest

    import handctrl.control.controller

    result = doctest.testmod(handctrl.control.controller)
    assert result.attempted >= 4 and result.failed == 0


# -- from_plan (issue 12, item 2) ----------------------------------------------------------------
@pytest.fixture(scope="module")
def planned_ball(allegro: Hand) -> dict:
    import pinocchio as pin

    from handctrl import plan_grasp
    from handctrl.hand import place_grasp
    from handctrl.shapes import Sphere

    assert allegro.grasp_hint is not None
    R = pin.rpy.rpyToMatrix(0.2, 0.1, 0.7)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, allegro.grasp_hint.position
    placed = place_grasp(
        allegro, Sphere.with_mass(0.04, 0.2), T, allegro.grasp_hint.directions @ R, f_min=1.0
    )
    return {"placed": placed, "plan": plan_grasp(placed.grasp, disturbance=0.0005), "R": R}


@pytest.mark.parametrize("mode", ["cartesian", "joint"])
@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_from_plan_is_the_controller_built_by_hand(
    allegro: Hand, planned_ball: dict, mode: str, control_point: str
) -> None:
    """from_plan = HandController(hand, targets, R f, kp=plan.kp, kv=plan.kv, q_target=q)
    with the frames converted by hand (numpy), tick for tick."""
    from handctrl.hand import contact_point_hand

    placed, plan, R = planned_ball["placed"], planned_ball["plan"], planned_ball["R"]
    ctrl = HandController.from_plan(
        allegro, plan, placed, control_point=control_point, mode=mode, null_kp=0.05
    )
    hand = allegro if control_point == "pad" else contact_point_hand(allegro, placed)
    targets = placed.fingertip_positions if control_point == "pad" else placed.contact_points
    manual = HandController(
        hand,
        targets,
        np.einsum("ab,nb->na", R, plan.forces),
        kp=plan.kp,
        kv=plan.kv,
        q_target=placed.q,
        mode=mode,
        null_kp=0.05,
        arms=placed.contact_points - targets,  # zero at the contact points
    )
    rng = np.random.default_rng(5)
    for _ in range(4):
        q, dq = placed.q + 0.01 * rng.normal(size=16), 0.1 * rng.normal(size=16)
        np.testing.assert_allclose(ctrl.step(q, dq), manual.step(q, dq), atol=1e-11)
    np.testing.assert_allclose(ctrl.plan.kp[0], plan.kp * np.eye(3))


@pytest.mark.parametrize("mode", ["cartesian", "joint"])
@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_from_plan_applies_the_planned_forces_at_the_contact_points(
    allegro: Hand, planned_ball: dict, mode: str, control_point: str
) -> None:
    """At the plan (q = q_d, dq = 0) the joints carry exactly what the planned contact forces
    need, Σ J_p,iᵀ f_i with J_p,i the Jacobian of the pad's material point at the contact
    (Pinocchio, through contact_point_hand): the pad is in equilibrium whichever point the
    stiffness acts at. Without the moments a_i × f_i a pad-centre law misses it by the
    moment of the tangential forces about the pad centre (checked to differ)."""
    from handctrl.hand import contact_point_hand

    placed, plan, R = planned_ball["placed"], planned_ball["plan"], planned_ball["R"]
    ctrl = HandController.from_plan(
        allegro, plan, placed, control_point=control_point, mode=mode, null_kp=0.05
    )
    q = placed.q
    f = np.einsum("ab,nb->na", R, plan.forces)
    Jp = contact_point_hand(allegro, placed).fingertip_jacobians(q)  # (n, 3, nv)
    need = np.einsum("nav,na->v", Jp, f)
    tau = ctrl.step(q, np.zeros(16)) - allegro.gravity_torques(q)
    np.testing.assert_allclose(tau, need, atol=1e-10)
    if control_point == "pad":
        at_centre = np.einsum("nav,na->v", allegro.fingertip_jacobians(q), f)
        assert np.abs(at_centre - need).max() > 1e-3  # the moments matter on this grasp


def test_from_plan_gains(allegro: Hand, planned_ball: dict) -> None:
    from handctrl.control import plan_damping

    placed, plan = planned_ball["placed"], planned_ball["plan"]
    ctrl = HandController.from_plan(allegro, plan, placed, kp=300.0)
    kv = plan_damping(plan.grasp, plan.forces, 300.0)
    np.testing.assert_allclose(ctrl.plan.kv[0], kv * np.eye(3))
    ctrl = HandController.from_plan(allegro, plan, placed, kp=300.0, kv=1.5)
    np.testing.assert_allclose(ctrl.plan.kv[0], 1.5 * np.eye(3))
    with pytest.raises(GraspError) as err:
        HandController.from_plan(allegro, plan.force_plan, placed)  # a ForcePlan has no gain
    assert err.value.argument == "kp"
    ctrl = HandController.from_plan(allegro, plan.force_plan, placed, kp=200.0)
    assert np.isfinite(ctrl.plan.kv).all()
    with pytest.raises(GraspError) as err:
        HandController.from_plan(allegro, plan, placed, kp=np.full(4, 200.0))
    assert err.value.argument == "kv"
    ctrl = HandController.from_plan(
        allegro, plan, placed, joint_order="driver", q_target=placed.q + 0.0
    )
    order = allegro.joint_order()
    ref = HandController.from_plan(allegro, plan, placed)
    np.testing.assert_array_equal(
        ctrl.step(placed.q[order], np.zeros(16)), ref.step(placed.q, np.zeros(16))[order]
    )


# -- backends (issue 11, item 5) -----------------------------------------------------------------
@pytest.mark.parametrize("mode", ["cartesian", "joint"])
@pytest.mark.parametrize("variant", ["plain", "no_posture", "subset", "driver", "saturating"])
def test_the_compiled_tick_is_the_numpy_tick(
    allegro: Hand, planned: dict, mode: str, variant: str
) -> None:
    """backend="numba" and backend="numpy": the same torques (to round-off), saturation counts
    and verdicts, sample after sample; the compiled tick really runs (no fallback)."""
    from handctrl.hand import default_placement

    args: dict = {"kp": 500.0, "kv": 5.0, "null_kp": 0.05, "null_kv": 0.002, "mode": mode}
    x, f, q0 = planned["x"], planned["f"], planned["q"]
    if variant == "no_posture":
        args.update(null_kp=0.0, null_kv=0.0)
    if variant == "subset":
        placed = default_placement(allegro, fingers=["thumb", "index", "middle"])
        x, f, q0 = placed.fingertip_positions, placed.contact_normals, placed.q
        args["fingers"] = placed.fingers
    if variant == "driver":
        args["joint_order"] = "driver"
    if variant == "saturating":
        f = 40.0 * f
    fast = HandController(allegro, x, f, q_target=q0, backend="numba", **args)
    slow = HandController(allegro, x, f, q_target=q0, backend="numpy", **args)
    assert (fast.backend, slow.backend) == ("numba", "numpy")
    order = allegro.joint_order() if variant == "driver" else np.arange(16)
    rng = np.random.default_rng(17)
    out_fast, out_slow = np.empty(16), np.empty(16)
    for k in range(30):
        q = (q0 + 0.03 * rng.normal(size=16))[order]
        dq = (0.3 * rng.normal(size=16))[order]
        if k == 7:
            q[3] = np.nan  # a bad sample: both reject it, with the same reason
        a, b = fast.step(q, dq, out_fast), slow.step(q, dq, out_slow)
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)
        assert fast.status == slow.status
    assert fast.status.fault_count == 1
    if variant == "saturating":
        assert fast.status.saturation_count > 20
    # one tick binds the out buffer, one rejects a NaN: every other tick was compiled
    assert fast._compiled is not None and fast._compiled.fallbacks == 2


def test_the_backend_is_chosen_and_checked(allegro: Hand, planned: dict, monkeypatch) -> None:
    import sys

    x, f = planned["x"], planned["f"]
    monkeypatch.setenv("HANDCTRL_CONTROL_BACKEND", "numpy")
    assert HandController(allegro, x, f, kp=1.0).backend == "numpy"
    monkeypatch.setenv("HANDCTRL_CONTROL_BACKEND", "auto")
    assert HandController(allegro, x, f, kp=1.0).backend == "numba"
    assert HandController(allegro, x, f, kp=1.0, backend="numpy").backend == "numpy"
    monkeypatch.setenv("HANDCTRL_CONTROL_BACKEND", "fortran")
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=1.0)
    assert err.value.argument == "backend"
    monkeypatch.setenv("HANDCTRL_CONTROL_BACKEND", "auto")
    monkeypatch.setitem(sys.modules, "handctrl.control.kernels", None)  # Numba missing
    assert HandController(allegro, x, f, kp=1.0).backend == "numpy"
    with pytest.raises(GraspError) as err:
        HandController(allegro, x, f, kp=1.0, backend="numba")
    assert err.value.argument == "backend" and "handctrl[fast]" in str(err.value)


def test_update_refreshes_the_compiled_tick(allegro: Hand, planned: dict) -> None:
    q, dq = planned["q"] + 0.01, np.full(16, 0.1)
    fast = HandController(
        allegro,
        planned["x"],
        planned["f"],
        kp=500.0,
        null_kp=0.05,
        q_target=planned["q"],
        backend="numba",
    )
    fast.update(forces=2 * planned["f"], gains=(300.0, 1.0), null_kp=0.0, null_kv=0.0)
    fresh = HandController(
        allegro,
        planned["x"],
        2 * planned["f"],
        kp=300.0,
        kv=1.0,
        q_target=planned["q"],
        backend="numpy",
    )
    np.testing.assert_allclose(fast.step(q, dq), fresh.step(q, dq), rtol=0, atol=1e-13)
