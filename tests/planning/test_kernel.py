"""Tests of the planner's kernel: verdicts that hold in the TRUE cones (issue 13, item 3), the
zero-load plan (item 9), and solver failures that become answers."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from benchmarks.reference import reference_margin
from handctrl import Grasp, plan_forces
from handctrl.cases import KINDS, random_grasp

G = 9.81


def _pinch(mass: float) -> Grasp:
    """Two fingers pinching a 4 cm block sideways, μ = 1, f_max = 1 N (issue 13, item 3)."""
    p = [[0.02, 0.0, 0.0], [-0.02, 0.0, 0.0]]
    n = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    return Grasp.with_gravity(p, n, 1.0, mass, f_max=1.0)


def test_a_pinch_that_only_the_inner_pyramid_refuses_is_admissible(check_plan):
    g = _pinch(0.19)  # each finger carries 0.93 N tangentially at f_n <= 1 N: |f_t| <= 0.93 μ f_n
    plan = plan_forces(g)
    assert plan.status != "infeasible"
    check_plan(plan, g)
    ratio = plan.tangential_forces / plan.normal_forces
    assert np.all(ratio <= 1.0 + 1e-9)  # inside the true cones ...
    assert np.all(ratio > np.cos(np.pi / 8))  # ... and outside the 8-facet inner pyramid
    assert max(plan.pyramid_facets) > plan.facets  # found by refining the facets
    assert plan.check().ok


def test_infeasible_means_infeasible_in_the_true_cones():
    mass = 0.21
    g = _pinch(mass)
    plan = plan_forces(g)
    assert plan.status == "infeasible" and plan.certified
    assert set(plan.binding) == {"friction", "f_max"}
    # the exact limits of the true cones: each finger holds m g / 2 with |f_t| <= μ f_n
    assert plan.required_mu == pytest.approx(mass * G / 2.0, rel=1e-3)
    assert plan.required_f_max == pytest.approx(mass * G / 2.0, rel=1e-3)
    assert f"μ ≥ {plan.required_mu:.3g}" in plan.message
    assert plan_forces(g.replace(mu=plan.required_mu * 1.001)).status != "infeasible"
    assert plan_forces(g.replace(mu=plan.required_mu * 0.999)).status == "infeasible"
    status, _ = reference_margin(g)
    assert status == "infeasible"


def _grasp_263() -> Grasp:
    """A tripod of five contacts whose inner pyramids have no stable distribution (best
    λ_min = −2.0e-3 with the inscribed cones) while the true cones do (+3.7e-4)."""
    rng = np.random.default_rng(263)
    n, mu, mass = (
        int(rng.integers(3, 6)),
        float(rng.uniform(0.2, 1.2)),
        float(rng.uniform(0.05, 0.5)),
    )
    return random_grasp(rng, n, kind=KINDS[263 % 5], mu=mu, mass=mass)


@pytest.mark.parametrize("objective", ["norm", "margin"])
def test_no_stable_distribution_means_none_in_the_true_cones(objective, check_plan):
    g = _grasp_263()
    inscribed, inner_best = reference_margin(g, mu_scale=np.cos(np.pi / 8))
    status, best = reference_margin(g)
    assert inscribed == status == "solved" and inner_best < 0.0 < best  # the case
    plan = plan_forces(g, objective=objective)
    check_plan(plan, g)
    assert plan.status == "stable" and plan.report.margin >= 0.0
    assert plan.report.margin <= best + 1e-9
    if objective == "margin":
        assert plan.margin_bound is not None and plan.margin_bound >= best - 1e-9


def test_verdicts_agree_with_the_exact_conic_reference():
    rng = np.random.default_rng(17)
    seen = {"infeasible": 0, "unstable": 0, "stable": 0}
    for k in range(60):
        g = random_grasp(
            rng, int(rng.integers(2, 6)), kind=KINDS[k % 5], mu=float(rng.uniform(0.1, 1.2))
        )
        status, best = reference_margin(g)  # exact cones, exact LMI
        plan = plan_forces(g)
        margin = plan_forces(g, objective="margin")
        seen[plan.status] += 1
        tol = 1e-6 * hc.cases.F_MAX
        if plan.status == "infeasible":
            assert status == "infeasible" and margin.status == "infeasible"
            continue
        assert status == "solved"
        if plan.status == "unstable" and plan.certified:
            assert best < tol  # "no stable distribution" holds in the true cones
        if plan.status == "stable":
            assert best >= -tol
        assert margin.report.margin <= best + tol
        assert margin.margin_bound is not None and best <= margin.margin_bound + tol
    assert min(seen.values()) >= 3, seen


def _margin_failures() -> list[Grasp]:
    """Two of the random grasps on which objective="margin" raised SolverError (issue 13)."""
    rng = np.random.default_rng(0)
    out = []
    for i in range(1198):
        kind = KINDS[i % 5]
        n = int(rng.integers(2, 7))
        mu, mass = float(rng.uniform(0.1, 1.5)), float(rng.uniform(0.05, 1))
        g = random_grasp(rng, n, kind=kind, mu=mu, mass=mass)
        if i in (520, 1197):
            out.append(g)
    return out


def test_the_margin_objective_answers_where_it_raised():
    for g in _margin_failures():
        plan = plan_forces(g, objective="margin")
        assert plan.status == plan_forces(g).status == "infeasible"
        assert plan.certified


def test_a_problem_without_load_is_planned_as_exactly_zero():
    rng = np.random.default_rng(5)
    for k in range(20):
        g = random_grasp(rng, int(rng.integers(1, 7)), kind=KINDS[k % 5], gravity=False)
        g = g.replace(f_min=0.0)
        plan = plan_forces(g)
        assert plan.status == "stable" and "no load" in plan.message
        np.testing.assert_array_equal(plan.forces, 0.0)
        assert plan.report.margin == 0.0 and plan.check().ok
        # the verdict is no rounding: asking for stiffness makes it a real problem
        stiff = plan_forces(g, margin=1e-3)
        assert stiff.status in ("stable", "unstable", "infeasible")
        assert "no load" not in stiff.message


def test_tiny_loads_are_planned_at_their_own_scale():
    # issue 13, item 9: plans of ~1e-15 N were judged by rounding and check() raised false
    # alarms (a relative residual of ~0/0); the QP is scaled to the problem
    rng = np.random.default_rng(0)
    checked = 0
    for k in range(120):
        g = random_grasp(rng, int(rng.integers(2, 7)), kind=KINDS[k % 5], mu=1.0)
        g = g.replace(f_min=0.0)
        unit = plan_forces(g)
        s = 1e-15
        tiny = plan_forces(g.replace(wrench=g.wrench * s, f_max=g.f_max * s))
        assert tiny.status == unit.status
        if tiny.status == "infeasible":
            continue
        assert tiny.check().ok, tiny.check().problems
        np.testing.assert_allclose(tiny.forces, unit.forces * s, rtol=1e-6, atol=1e-9 * s)
        checked += 1
    assert checked >= 40


def test_a_failed_margin_qp_falls_back_through_the_refined_cones(check_plan):
    """objective="margin" gave no verdict and the least-norm fallback found its coarse inner
    pyramids (3 facets) infeasible while the outer ones were not: a SolverError, where the
    refined cones hold admissible forces (found by the planning contract fuzz)."""
    points = np.array(
        [
            [8.35039249e-13, 5.38910542e-13, 0.0],
            [1.45221721e-13, -7.46246105e-13, 0.0],
            [9.38126695e-13, -2.57079540e-13, 0.0],
            [-5.37673006e-13, 7.52208449e-13, 0.0],
            [8.30480842e-13, -5.56996294e-13, 0.0],
        ]
    )
    normals = np.array(
        [
            [-0.83503925, -0.53891054, 0.11083718],
            [-0.14522172, 0.74624611, 0.64963636],
            [-0.93812669, 0.25707954, -0.23200951],
            [0.53767301, -0.75220845, -0.38090706],
            [-0.83048084, 0.55699629, 0.00752996],
        ]
    )
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    wrench = [1.35495347e-12, 6.10062397e-13, 1.60157130e-12, -4.30904506e-25, 1.54300748e-24,
              3.08134716e-25]  # fmt: skip
    grasp = hc.Grasp(points, normals, 0.55087065, wrench=wrench, f_min=0.0)
    plan = hc.plan_forces(
        grasp, stability=False, objective="margin", cone_margin=0.0, facets=3, f_max=2e-11
    )
    assert plan.forces is not None and "least-norm admissible forces instead" in plan.message
    check_plan(plan, grasp)


def test_forces_over_their_normal_bound_move_onto_it_and_stay_in_their_cones():
    """onto_normal_bounds: a force over f_max is scaled onto it, one under f_min gains normal
    force; both stay in their true cones; forces inside their bounds are not touched."""
    from handctrl.planning.kernel import onto_normal_bounds

    g = Grasp(
        [[0.02, 0, 0], [-0.02, 0, 0], [0, 0.02, 0]],
        [[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0]],
        mu=0.5,
        f_min=[0.1, 0.5, 0.1],
        f_max=[2.0, 3.0, 4.0],
    )
    f = np.array([[-2.5, 1.0, 0.0], [0.2, 0.05, 0.05], [0.0, -1.0, 0.3]])  # in their cones
    out, moved = onto_normal_bounds(g, f)
    assert moved
    fn = np.einsum("ij,ij->i", out, g.normals)
    np.testing.assert_allclose(fn, [2.0, 0.5, 1.0], rtol=1e-15)
    np.testing.assert_allclose(out[0], f[0] * 2.0 / 2.5, rtol=1e-15)  # scaled
    np.testing.assert_allclose(out[1, 1:], f[1, 1:], rtol=0)  # tangential part kept
    np.testing.assert_array_equal(out[2], f[2])  # inside: untouched
    before, after = hc.cone_margin(f, g.normals, g.mu), hc.cone_margin(out, g.normals, g.mu)
    assert np.all(before > 0) and np.all(after > 0)
    assert after[0] == pytest.approx(before[0] * 2.0 / 2.5) and after[1] > before[1]
    same, moved = onto_normal_bounds(g, out)
    assert not moved and same is out


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_a_reference_far_above_f_max_plans_inside_the_bounds_or_is_refused(backend, check_plan):
    """A reference grip far above f_max = 5 N (the scenario fuzz found 3.5e8 N): the QP's
    answer is exact to about eps·|f_ref|, so at 3.5e8 N it left f_n = 5 + 3.6e-8 N, more than
    check() accepts. Up to REFERENCE_SPAN × f_max the plan is inside its bounds (round-off moved
    onto them, cold and warm); beyond, a GraspError names the reference."""
    from handctrl.planning.options import REFERENCE_SPAN

    p = np.array([[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0], [0, -0.05, 0.0]])
    g = Grasp(p, -p / 0.05, mu=0.5, f_max=5.0, wrench=[0, 0, -2.0, 0, 0, 0])
    opts = hc.PlanOptions(reference=0.8 * REFERENCE_SPAN * 5.0, backend=backend)
    plan = plan_forces(g, opts)
    check_plan(plan, g)
    assert plan.normal_forces.max() == pytest.approx(5.0, rel=1e-12)
    warm = hc.ForcePlanner(g, opts).solve(wrench=[0, 0, -2.5, 0, 0, 0])
    check_plan(warm, g.replace(wrench=[0, 0, -2.5, 0, 0, 0]))
    far = hc.PlanOptions(reference=3.5e8, backend=backend)
    with pytest.raises(hc.GraspError, match=r"reference: .* 3\.5e\+08 N at contact 0"):
        plan_forces(g, far)
    with pytest.raises(hc.GraspError, match="reference"):
        hc.ForcePlanner(g, hc.PlanOptions(backend=backend)).solve(reference=3.5e8)
    with pytest.raises(hc.GraspError, match="reference"):
        hc.plan_batch(np.array([p, p]), np.array([-p / 0.05] * 2), mu=0.5, f_max=5.0, options=far)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_a_reference_far_above_the_load_without_f_max_is_refused(backend, check_plan):
    """No f_max: the span is measured against the load scale max(|w_f| + |w_m|/R, f_min)
    (the scenario fuzz found a 1e12 N grip on a 200 g pinch: the QP, scaled by |f_ref|, resolved
    its rows to 1e-10 × 1e12 N, swallowed the weight and the stability row, and returned
    f_min-forces out of equilibrium by 2 N, "unstable"). Up to the span the plans pass their
    check; beyond, a GraspError names the reference, on every entry point."""
    from handctrl.planning.grasp import load_scale
    from handctrl.planning.options import REFERENCE_SPAN

    p = np.array([[0.02, 0.0, 0.0], [-0.02, 0.0, 0.0]])
    n = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    g = Grasp.with_gravity(p, n, 0.8, mass=0.2, f_min=0.5)
    load = load_scale(g.points, g.wrench, g.f_min)
    assert load == pytest.approx(0.2 * 9.81)
    inside = hc.PlanOptions(reference=0.9 * REFERENCE_SPAN * load, backend=backend)
    check_plan(plan_forces(g, inside), g)
    lighter = g.replace(wrench=[0, 0, -1.5, 0, 0, 0])  # 1.5 N: the same grip is now beyond
    planner = hc.ForcePlanner(g, inside)
    check_plan(planner.solve(wrench=[0, 0, -2.5, 0, 0, 0]), g.replace(wrench=[0, 0, -2.5, 0, 0, 0]))
    with pytest.raises(hc.GraspError, match=r"reference: .* at contact 0 with the load scale"):
        planner.solve(wrench=lighter.wrench)
    far = hc.PlanOptions(reference=1e10, backend=backend)
    with pytest.raises(hc.GraspError, match=r"reference: .* 1e\+10 N at contact 0"):
        plan_forces(g, far)
    with pytest.raises(hc.GraspError, match="reference"):
        hc.plan_batch(p[None], n[None], mu=0.8, wrench=g.wrench, f_min=0.5, options=far)
    # no load, no least force, no f_max: nothing to resolve beside the reference itself
    free = Grasp(p, n, 0.8, f_min=0.0)
    assert load_scale(free.points, free.wrench, free.f_min) == 0.0
    check_plan(plan_forces(free, far), free)


def test_load_scale_of_a_batch_is_each_grasps():
    """load_scale on (B, n, 3) arrays equals the single-grasp value row by row."""
    from handctrl.planning.grasp import load_scale

    rng = np.random.default_rng(3)
    points, wrench, f_min = rng.normal(size=(5, 3, 3)), rng.normal(size=(5, 6)), rng.random((5, 3))
    f_min[2] = 10.0  # this row's scale is its least force
    batch = load_scale(points, wrench, f_min)
    one = [load_scale(points[b], wrench[b], f_min[b]) for b in range(5)]
    np.testing.assert_allclose(batch, one, rtol=1e-14)
    assert batch[2] == 10.0
