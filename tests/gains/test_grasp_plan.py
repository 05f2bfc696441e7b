"""plan_grasp: forces and gains in one call, and the GraspPlan status."""

from __future__ import annotations

import json
import typing

import numpy as np
import pytest

import handctrl as hc
from handctrl.gains import GraspStatus

A = 0.1


def test_plan_grasp_status(placement):
    g, _f = placement(A, A, 2.0, 0.6, mass=0.5, inertia=2e-3 * np.eye(3))
    g = g.replace(f_min=0.5)
    ok = hc.plan_grasp(g, disturbance=0.001)
    assert ok.status == "stabilized" and ok.ok and "stabilized by k_p" in ok.label
    bad = hc.plan_grasp(g, disturbance=0.2)
    assert bad.status == "no_compatible_gain" and not bad.ok
    assert bad.label == "no compatible gain"  # the status in words, for displays
    with pytest.raises(hc.InfeasibleGraspError):
        hc.plan_grasp(g, disturbance=0.2, strict=True)
    summary = ok.summary()
    assert summary["status"] == "stabilized" and len(summary["forces"]) == 4
    assert summary["paper_sufficient_upper"] == ok.gains.paper_sufficient_upper  # (79)
    assert summary["paper_necessary_upper"] == ok.gains.paper_necessary_upper  # (80)
    assert hc.plan_grasp(g).summary()["paper_sufficient_upper"] is None  # no translation: inf
    json.dumps(summary)  # JSON-ready


def test_infeasible_plan_has_no_gains(placement):
    g, _f = placement(A, A, 2.0, 0.6, mu=0.05)
    g = g.replace(f_min=0.5, wrench=np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]), f_max=1.0)
    plan = hc.plan_grasp(g)
    assert plan.status == "infeasible" and plan.gains is None and not plan.ok
    assert np.isnan(plan.kp) and np.isnan(plan.kv) and plan.label == "infeasible"


def test_status_values_have_no_spaces():
    values = typing.get_args(GraspStatus)
    assert set(values) == {"stable", "stabilized", "no_compatible_gain", "infeasible"}
    assert all(" " not in v for v in values)


def _pinch(moment, gamma=0.01):
    p = np.array([[0.04, 0.0, 0.0], [-0.04, 0.0, 0.0]])
    return hc.Grasp(
        p, -p / 0.04, 0.5, wrench=[0, 0, 0, moment, 0, 0], f_min=1.0, torsional_friction=gamma
    )


def test_plan_grasp_feeds_the_planned_torsions_to_the_gains():
    """A soft pinch holding a moment about its axis: the planned torsions go to the gains —
    the soft model (default point pads with the grasp's γ) and the point model (equilibrium
    check only; its window is that of the forces alone)."""
    W = np.zeros((2, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = 0.012**2 * np.eye(3)
    g = _pinch(0.005)
    soft = hc.plan_grasp(g, contact_model="soft", weights=W, disturbance=1e-3)
    assert soft.ok and soft.gains.contact_model == "soft"
    np.testing.assert_array_equal(soft.gains.torsions, soft.force_plan.torsions)
    np.testing.assert_array_equal(soft.gains.model.torsions, soft.force_plan.torsions)
    assert soft.gains.in_equilibrium and "WARNING" not in soft.message
    point = hc.plan_grasp(g, disturbance=1e-3)
    assert point.ok and point.gains.in_equilibrium and "WARNING" not in point.message
    alone = hc.gain_bounds(g.replace(wrench=np.zeros(6)), point.forces, disturbance=1e-3)
    assert point.gains.lower == alone.lower and point.gains.upper == alone.upper
    summary = point.summary()
    assert summary["torsions"] == point.force_plan.torsions.tolist()
    for plan in (point, soft):  # saved and re-checked (the point window re-computed with them)
        back = hc.GraspPlan.from_dict(plan.to_dict())
        np.testing.assert_array_equal(back.gains.torsions, plan.force_plan.torsions)
        assert back.gains.in_equilibrium and back.status == plan.status
    # the paper's point-model numbers stand (sphere: 10 N/m, 19.6 N/m, 1.96 cm)
    from handctrl.cases import paper_sphere

    sphere = paper_sphere().grasp(0.2)
    for g in (sphere, sphere.replace(torsional_friction=0.01)):  # hard, and soft (τ = 0)
        paper = hc.plan_grasp(g, reference=1.0, disturbance=0.01)
        assert paper.gains.lower == pytest.approx(10.0, rel=1e-9)
        assert paper.gains.upper == pytest.approx(0.2 / np.sqrt(1.04) / 0.01, rel=1e-9)
        assert paper.gains.max_disturbance == pytest.approx(0.1 * 0.2 / np.sqrt(1.04), rel=1e-9)
