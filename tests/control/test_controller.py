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
