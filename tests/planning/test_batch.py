"""Tests of plan_many: in order, equal to single plans, on one or more processes."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl import plan_forces
from handctrl.cases import random_grasp


def test_plan_many_in_order_and_equal_to_single_plans():
    rng = np.random.default_rng(21)
    grasps = [
        random_grasp(rng, n, gravity=True, mu=0.8, kind=kind)
        for n, kind in ((4, "tripod"), (5, "concave"), (4, "sphere"), (3, "box"))
        for _ in range(6)
    ]
    serial = hc.plan_many(grasps, workers=1)
    parallel = hc.plan_many(grasps, workers=2, chunksize=5)
    assert len(serial) == len(parallel) == len(grasps)
    for g, a, b in zip(grasps, serial, parallel, strict=True):
        single = plan_forces(g)
        assert a.grasp is g and a.status == b.status == single.status
        np.testing.assert_allclose(a.forces, single.forces, atol=2e-2)
        np.testing.assert_allclose(b.forces, a.forces, atol=1e-12)
    with pytest.raises(hc.GraspError, match="grasps"):
        hc.plan_many([grasps[0], "nope"])
    with pytest.raises(hc.GraspError, match="workers"):
        hc.plan_many(grasps, workers=0)


def test_plan_many_takes_the_planner_options():
    rng = np.random.default_rng(4)
    grasps = [random_grasp(rng, 4, kind="concave", mu=1.0) for _ in range(5)]
    plans = hc.plan_many(grasps, hc.PlanOptions(reference=1.0), workers=1, objective="margin")
    for g, plan in zip(grasps, plans, strict=True):
        single = plan_forces(g, reference=1.0, objective="margin")
        assert plan.status == single.status
        np.testing.assert_allclose(plan.forces, single.forces, atol=1e-9)
    assert hc.plan_many([], workers=1) == []


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"workers": 1.5}, "workers"),
        ({"workers": True}, "workers"),
        ({"workers": "2"}, "workers"),
        ({"chunksize": 0}, "chunksize"),
        ({"chunksize": -1}, "chunksize"),
        ({"chunksize": 1.5}, "chunksize"),
        ({"chunksize": 2.0}, "chunksize"),
        ({"progress": "yes"}, "progress"),
        ({"margni": 0.1}, "margni"),
    ],
)
def test_bad_batch_arguments(kwargs, argument):
    g = random_grasp(np.random.default_rng(0), 4)
    with pytest.raises(hc.GraspError) as info:
        hc.plan_many([g], **kwargs)
    assert info.value.argument == argument


def test_plan_many_accepts_soft_grasps():
    """plan_many takes grasps with torsional friction (each is plan_forces's plan, on the numpy
    path); so does plan_batch, as arrays (tests/planning/test_arrays.py)."""
    rng = np.random.default_rng(8)
    grasps = []
    for _ in range(4):
        g = random_grasp(rng, 3, gravity=True, mu=0.8)
        moment = np.array([0, 0, 0, 0.01, 0, 0])
        grasps += [g, g.replace(torsional_friction=0.005, wrench=g.wrench + moment)]
    plans = hc.plan_many(grasps, workers=2, chunksize=3)
    for g, plan in zip(grasps, plans, strict=True):
        single = plan_forces(g)
        assert plan.status == single.status
        np.testing.assert_allclose(plan.forces, single.forces, atol=1e-9)
        if g.soft:
            np.testing.assert_allclose(plan.torsions, single.torsions, atol=1e-12)
        else:
            assert plan.torsions is None
    with pytest.raises(hc.GraspError, match="torsional_friction") as info:
        hc.plan_batch(
            np.stack([g.points for g in grasps[:1]]),
            np.stack([g.normals for g in grasps[:1]]),
            0.8,
            torsional_friction=-0.01,
        )
    assert info.value.argument == "torsional_friction"
