"""The loop's contact monitor: raw views of MuJoCo's contact array, or its fields."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl import Hand
from handctrl.shapes import Sphere
from handctrl.sim.mujoco import (
    ContactMonitor,
    MujocoOptions,
    build_scene,
    control_loop,
    palm_gravity,
    require_mujoco,
)
from handctrl.sim.mujoco import loop as loop_module
from handctrl.sim.mujoco.run import _controller

pytestmark = pytest.mark.mujoco


def test_the_raw_views_are_bound_to_a_data_with_contacts(
    allegro: Hand, ball: Sphere, grasps: dict
) -> None:
    mujoco = require_mujoco()
    placement, _ = grasps["up"]
    scene = build_scene(allegro, ball, placement, gravity=palm_gravity("up"))
    monitor = ContactMonitor(scene, 1)
    empty = mujoco.MjData(scene.model)  # never stepped: no contacts
    assert not monitor.bind(empty) and monitor.raw_views(empty)[0].shape == (0, 12)
    data = scene.make_data()
    assert data.ncon > 0 and monitor.bind(data) and monitor.check(data)
    reals, ints = monitor.raw_views(data)
    nc = data.ncon
    np.testing.assert_array_equal(reals[:nc, :3], data.contact.pos)
    np.testing.assert_array_equal(reals[:nc, 3:], data.contact.frame)
    np.testing.assert_array_equal(ints[:nc, :2], data.contact.geom)
    np.testing.assert_array_equal(ints[:nc, monitor.layout.address], data.contact.efc_address)
    mujoco.mj_step(scene.model, data)  # the views follow the data
    reals, ints = monitor.raw_views(data)
    np.testing.assert_array_equal(reals[: data.ncon, 3:], data.contact.frame)
    assert monitor.check(data)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_the_fields_record_what_the_raw_views_record(
    allegro: Hand, ball: Sphere, grasps: dict, backend: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A MuJoCo whose contact struct is not laid out as expected is read through its fields."""
    if backend == "numba":
        pytest.importorskip("numba")
    placement, plan = grasps["up"]
    g = palm_gravity("up")
    scene = build_scene(allegro, ball, placement, gravity=g)
    old = allegro.gravity

    def run() -> object:
        ctrl = _controller(allegro, placement, plan, MujocoOptions(), g, plan.kp, plan.kv)
        return control_loop(scene, ctrl, 0.3, None, backend=backend)

    try:
        raw = run()
        monkeypatch.setattr(
            loop_module, "_contact_layout", lambda: loop_module._Layout(False, 0, 3, 0, 2)
        )
        fields = run()
    finally:
        allegro.gravity = old
    for name in ("position", "force", "cone_ratio", "slip_velocity", "contact_point"):
        assert np.array_equal(getattr(raw, name), getattr(fields, name), equal_nan=True), name
    assert raw.in_contact[-1].all()
