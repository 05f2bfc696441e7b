"""The compiled per-tick copies of the MuJoCo loop record what the NumPy path records, to the bit."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from handctrl import Hand
from handctrl.errors import GraspError
from handctrl.shapes import Sphere
from handctrl.sim.mujoco import MujocoOptions, Push, build_scene, control_loop, palm_gravity
from handctrl.sim.mujoco.run import _controller

pytestmark = pytest.mark.mujoco

FIELDS = (
    "position",
    "quaternion",
    "quaternion0",
    "force",
    "cone_ratio",
    "slip_speed",
    "torque_ratio",
    "slip_velocity",
    "contact_point",
    "in_contact",
)


def _run(hand: Hand, ball: Sphere, grasp: Any, backend: str, contact: str, **kw: Any) -> Any:
    placement, plan = grasp
    g = palm_gravity("up")
    scene = build_scene(hand, ball, placement, gravity=g, contact=contact)
    old = hand.gravity
    try:
        point = "contact" if contact == "sticky" else "pad"
        opt = MujocoOptions(control_point=point)
        ctrl = _controller(hand, placement, plan, opt, g, plan.kp, plan.kv)
        return control_loop(scene, ctrl, 0.4, kw.pop("push", None), backend=backend, **kw)
    finally:
        hand.gravity = old


def _same(a: Any, b: Any) -> None:
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert np.array_equal(x, y, equal_nan=True), name
    assert a.contact_overflow == b.contact_overflow


@pytest.mark.parametrize(
    ("contact", "kw"),
    [
        ("friction", {}),
        (
            "friction",
            {
                "push": Push(force=[0.0, 8.0, 0.0], start=0.1, duration=0.005),
                "sensor_noise": 1e-3,
                "latency": 2,
                "seed": 3,
                "target_step": np.full((4, 3), 2e-4),
                "step_time": 0.2,
            },
        ),
        ("sticky", {"push": Push(force=[0.0, 4.0, 0.0], start=0.1, duration=0.005)}),
    ],
)
def test_the_compiled_copies_record_the_numpy_run(
    allegro: Hand, ball: Sphere, grasps: dict, contact: str, kw: dict
) -> None:
    pytest.importorskip("numba")
    a = _run(allegro, ball, grasps["up"], "numba", contact, **dict(kw))
    b = _run(allegro, ball, grasps["up"], "numpy", contact, **dict(kw))
    _same(a, b)
    assert a.in_contact[-1].all() and np.abs(a.force[-1]).sum() > 0.5


def test_an_unknown_backend_is_named(allegro: Hand, ball: Sphere, grasps: dict) -> None:
    with pytest.raises(GraspError, match="backend"):
        _run(allegro, ball, grasps["up"], "fortran", "friction")


def _arrays(nv: int = 2, slots: int = 2, span: int = 3, rows: int = 4, ticks: int = 3) -> dict:
    rng = np.random.default_rng(0)
    front = 7 + nv
    width = front + 1 + (12 + span) * slots + 2 * rows
    reals = rng.normal(size=(slots, 12))
    ints = rng.integers(-1, 9, size=(slots, span)).astype(np.int32)
    reals.flags.writeable = ints.flags.writeable = False
    io = np.zeros(3 * nv)
    io[2 * nv :] = rng.normal(size=nv)  # the tick's torque
    return {
        "xpos": rng.normal(size=3),
        "xquat": rng.normal(size=4),
        "qpos": rng.normal(size=nv + 3),
        "qvel": rng.normal(size=nv + 2),
        "index": np.array([2, 0, 1, 0], dtype=np.int64)[: 2 * nv],
        "noise": rng.normal(size=(ticks, nv)),
        "reals": reals,
        "ints": ints,
        "efc_force": rng.normal(size=rows),
        "efc_vel": rng.normal(size=rows),
        "record": np.zeros((ticks, width)),
        "io": io,
        "front": front,
    }


def _call(k: int, ncon: int, a: dict) -> int:
    from handctrl.sim.mujoco.kernels import copy_tick

    keys = ("xpos", "xquat", "qpos", "qvel", "index", "noise", "reals", "ints")
    return int(
        copy_tick(
            k, ncon, *(a[key] for key in keys), a["efc_force"], a["efc_vel"], a["record"], a["io"]
        )
    )


def test_copy_tick_copies_the_tick_and_reads_the_next_sample() -> None:
    pytest.importorskip("numba")
    a = _arrays()
    nv, front, span, slots = 2, a["front"], 3, 2
    assert _call(0, 2, a) == 0
    row = a["record"][0]
    np.testing.assert_array_equal(row[:3], a["xpos"])
    np.testing.assert_array_equal(row[3:7], a["xquat"])
    np.testing.assert_array_equal(row[7:front], a["io"][2 * nv :])
    assert row[front] == 2
    reals = row[front + 1 : front + 1 + 12 * slots].reshape(slots, 12)
    ints = row[front + 1 + 12 * slots : front + 1 + (12 + span) * slots].reshape(slots, span)
    np.testing.assert_array_equal(reals, a["reals"])
    np.testing.assert_array_equal(ints, a["ints"])
    first = front + 1 + (12 + span) * slots
    np.testing.assert_array_equal(row[first : first + 4], a["efc_force"])
    np.testing.assert_array_equal(row[first + 4 :], a["efc_vel"])
    idx = a["index"]
    np.testing.assert_array_equal(a["io"][:nv], a["qpos"][idx[:nv]] + a["noise"][1])
    np.testing.assert_array_equal(a["io"][nv : 2 * nv], a["qvel"][idx[nv:]])
    assert _call(2, 0, a) == 0  # the last tick: no noise row after it
    np.testing.assert_array_equal(a["io"][:nv], a["qpos"][idx[:nv]])
    assert not a["record"][2, front:].any()  # no contacts: nothing past the torque


@pytest.mark.parametrize("case", ["more contacts", "more rows", "unbound"])
def test_copy_tick_hands_the_contacts_back(case: str) -> None:
    pytest.importorskip("numba")
    a = _arrays()
    if case == "more rows":
        a["efc_force"], a["efc_vel"] = np.zeros(5), np.zeros(5)
    if case == "unbound":
        a["reals"] = np.zeros((0, 12))
        a["reals"].flags.writeable = False
    assert _call(1, 3 if case == "more contacts" else 1, a) == 1
    row = a["record"][1]
    np.testing.assert_array_equal(row[:3], a["xpos"])  # the pose is recorded
    assert not row[a["front"] :].any()  # the contacts are left to the monitor
