"""Tests of ForcePlan: its certificate, its check, and the plan of given forces (evaluate_forces)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import handctrl as hc
from handctrl import plan_forces
from handctrl.cases import ball_grasp, box_grasp, paper_sphere, paper_superellipse, plate_pinch
from handctrl.planning import evaluate_forces


def _relative_residual(g: hc.Grasp, f: np.ndarray) -> float:
    """|[r_f, r_m / R]| / (Σ|f_i| + |w_f| + |w_m| / R), R = max|ρ_i|, written out."""
    r = g.grasp_matrix @ f.ravel() + g.wrench
    R = np.linalg.norm(g.points, axis=1).max()
    load = np.linalg.norm(f, axis=1).sum() + np.linalg.norm(g.wrench[:3])
    load += np.linalg.norm(g.wrench[3:]) / R
    return float(np.hypot(np.linalg.norm(r[:3]), np.linalg.norm(r[3:]) / R) / load)


@pytest.mark.parametrize("make", [plate_pinch, ball_grasp, box_grasp])
def test_a_plan_carries_its_certificate(make, check_plan):
    g = make()
    plan = plan_forces(g)
    check_plan(plan, g)
    f = plan.forces
    np.testing.assert_allclose(plan.residual, g.grasp_matrix @ f.ravel() + g.wrench, atol=1e-15)
    assert plan.residual_norm == pytest.approx(_relative_residual(g, f), rel=1e-9, abs=1e-15)
    fn = np.einsum("ij,ij->i", f, g.normals)
    ft = np.linalg.norm(f - fn[:, None] * g.normals, axis=1)
    np.testing.assert_allclose(plan.normal_forces, fn, atol=1e-12)
    np.testing.assert_allclose(plan.tangential_forces, ft, atol=1e-12)
    np.testing.assert_allclose(plan.cone_margins, hc.cone_margin(f, g.normals, g.mu), atol=1e-12)
    # daqp, or the compiled kernel where it decides (tests/planning/test_compiled.py)
    assert plan.grasp is g and plan.solver in ("daqp", "numba") and plan.binding == ()
    assert plan.required_mu is None and plan.required_f_max is None
    assert plan.stable == (plan.status == "stable") and plan.feasible
    assert str(plan).startswith(f"ForcePlan({plan.status}: ")


def test_check_finds_what_is_wrong():
    g = plate_pinch()
    plan = plan_forces(g)
    check = plan.check()
    assert check.ok and bool(check) and check.problems == ()
    assert check.residual == pytest.approx(plan.residual_norm, rel=1e-6, abs=1e-15)
    assert check.min_cone_margin == pytest.approx(plan.cone_margins.min())
    pushed = dataclasses.replace(plan, forces=plan.forces * 1.5)  # off equilibrium
    assert not pushed.check().ok
    assert any("equilibrium" in p for p in pushed.check().problems)
    claimed = dataclasses.replace(plan, margin_target=10.0)
    assert any("claimed stable" in p for p in claimed.check().problems)
    asked = dataclasses.replace(plan, cone_margin_target=np.full(4, 100.0))
    assert any("short of its cone margin" in p for p in asked.check().problems)


def test_given_forces_of_the_paper_superellipse_are_stable():
    c = paper_superellipse()  # the astroid at ψ = π/12, f_t / f_n = 0.5 (§5)
    g = c.grasp(0.6)
    plan = evaluate_forces(g, c.forces, planar=True)
    assert plan.status == "stable" and plan.solver == "given"
    assert plan.iterations == 0 and plan.cuts == 0 and plan.converged
    assert plan.report.planar and plan.report.L > 0
    assert plan.residual_norm < 1e-12 and plan.check().ok
    assert "the given forces are stable" in plan.message
    np.testing.assert_array_equal(plan.forces, c.forces)
    # more stiffness than they have is asked for: unstable
    assert evaluate_forces(g, c.forces, planar=True, margin=2 * plan.report.L).status == "unstable"


def test_given_forces_of_the_paper_sphere_are_unstable():
    c = paper_sphere(fn=1.0)
    plan = evaluate_forces(c.grasp(0.2), c.forces)
    assert plan.status == "unstable"
    assert plan.report.L == pytest.approx(-0.1 * 4.0)  # L = −a Σ f_n
    assert plan.check().ok


def test_evaluating_planned_forces_gives_the_same_certificate():
    for g in (plate_pinch(), ball_grasp(), box_grasp()):
        plan = plan_forces(g)
        again = evaluate_forces(g, plan.forces)
        assert again.status == plan.status
        assert again.residual_norm == pytest.approx(plan.residual_norm, rel=1e-6, abs=1e-15)
        np.testing.assert_allclose(again.cone_margins, plan.cone_margins, atol=1e-12)
        assert again.report.margin == pytest.approx(plan.report.margin, abs=1e-12)


@pytest.mark.parametrize(
    ("change", "binding"),
    [
        ("tangential", ("friction",)),
        ("weak", ("f_min",)),
        ("strong", ("f_max",)),
        ("unbalanced", ("wrench",)),
        ("cone_margin", ("cone_margin",)),
    ],
)
def test_inadmissible_given_forces_name_the_limit(change, binding):
    c = paper_superellipse()
    f = np.array(c.forces)
    kwargs: dict = {"planar": True}
    g = c.grasp(0.6, f_max=5.0)
    if change == "tangential":
        f = c.normals + 0.7 * c.tangents  # f_t / f_n = 0.7 > μ = 0.6
    elif change == "weak":
        f = 0.05 * f  # f_n = 0.05 N < f_min = 0.1 N
    elif change == "strong":
        kwargs["f_max"] = 0.5  # the options' f_max replaces the grasp's
    elif change == "unbalanced":
        f[0] *= 1.1
    else:
        kwargs["cone_margin"] = 1.0  # [N], more than these forces keep from their cones
    plan = evaluate_forces(g, f, **kwargs)
    assert plan.status == "infeasible" and not plan.feasible
    assert plan.binding == binding
    assert "not admissible" in plan.message and binding[0] in plan.message
    with pytest.raises(hc.InfeasibleGraspError) as info:
        evaluate_forces(g, f, strict=True, **kwargs)
    assert info.value.binding == binding
    assert info.value.problem is info.value.plan.grasp  # the grasp evaluated (its f_max replaced)
    assert info.value.problem is g or change == "strong"


def test_evaluate_forces_checks_its_input():
    c = paper_superellipse()
    g = c.grasp(0.6)
    with pytest.raises(hc.GraspError) as info:
        evaluate_forces(g, c.forces[:3])
    assert info.value.argument == "forces"
    with pytest.raises(hc.GraspError) as info:
        evaluate_forces(g, np.full((4, 3), np.nan))
    assert info.value.argument == "forces"
    with pytest.raises(hc.GraspError) as info:
        evaluate_forces("grasp", c.forces)  # type: ignore[arg-type]
    assert info.value.argument == "grasp"
    with pytest.raises(hc.GraspError) as info:
        evaluate_forces(g, c.forces, cone_margin=[0.1, 0.1])
    assert info.value.argument == "cone_margin"
    lifted = g.replace(points=g.points + np.array([0.0, 0.0, 0.01]))
    with pytest.raises(hc.GraspError) as info:
        evaluate_forces(lifted, c.forces, planar=True)
    assert info.value.argument == "points"


# -- soft contacts (torsional friction) ------------------------------------------------------
def _soft_pinch(moment=0.01, gamma=0.01):
    p = np.array([[0.04, 0.0, 0.0], [-0.04, 0.0, 0.0]])
    return hc.Grasp(
        p, -p / 0.04, 0.5, wrench=[0, 0, 0, moment, 0, 0], f_min=1.0, torsional_friction=gamma
    )


def test_evaluate_given_torsions():
    g = _soft_pinch()
    f = g.normals * 2.0  # a 2 N squeeze
    ok = evaluate_forces(g, f, torsions=[0.005, -0.005])
    assert ok.feasible and ok.residual_norm < 1e-15
    np.testing.assert_allclose(ok.torsion_margins, [0.015, 0.015])
    short = evaluate_forces(g, f)  # no torsions: the moment is not balanced
    assert short.binding == ("wrench",)
    over = evaluate_forces(g, f, torsions=[0.03, -0.03])  # 0.03 > γ f_n = 0.02, off balance too
    assert "torsion" in over.binding
    limit = evaluate_forces(g, f * 1.5, torsions=[0.0, -0.01])
    assert limit.feasible
    over = evaluate_forces(g, f * 0.5, torsions=[0.0, -0.01])  # γ f_n = 0.01 ... at the limit
    assert over.feasible
    over = evaluate_forces(g, f * 0.4, torsions=[0.0, -0.01])  # γ f_n = 0.008 < 0.01
    assert over.binding == ("torsion", "f_min")  # (and 0.8 N < f_min)
    with pytest.raises(hc.GraspError, match="torsions"):
        evaluate_forces(g.replace(torsional_friction=None), f, torsions=[0.005, -0.005])


def test_soft_plan_round_trips_and_is_rechecked(tmp_path):
    plan = plan_forces(_soft_pinch())
    assert plan.feasible
    for suffix in (".json", ".npz"):
        path = plan.save(tmp_path / f"soft{suffix}")
        back = hc.ForcePlan.load(path)
        np.testing.assert_array_equal(back.torsions, plan.torsions)
        np.testing.assert_array_equal(back.grasp.torsional_friction, plan.grasp.torsional_friction)
        assert back.check().ok
    tampered = dataclasses.replace(plan, torsions=plan.torsions * 3.0)
    problems = tampered.check().problems
    assert any("torsion limit" in p for p in problems) and any("residual" in p for p in problems)
