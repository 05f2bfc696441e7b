"""Tests of the force-planning QP as the planner exposes it: ``ForcePlanner.problem()``."""

from __future__ import annotations

import numpy as np
import pytest
import qpsolvers

import handctrl as hc
from handctrl import ForcePlanner, plan_forces
from handctrl.cases import F_MAX, box_grasp, paper_superellipse, plate_pinch
from handctrl.planning.qp import Layout, equilibrium_rank


@pytest.mark.parametrize("solver", ["daqp", "clarabel"])
def test_problem_solved_by_qpsolvers_is_the_plan_when_no_cut_is_missing(solver):
    g = plate_pinch()
    planner = ForcePlanner(g)
    plan = planner.solve()
    assert plan.status == "stable" and plan.converged and plan.cuts > 0
    problem = planner.problem()
    assert isinstance(problem, qpsolvers.Problem)
    n, facets = g.n, planner.options.facets
    np.testing.assert_allclose(problem.P, np.eye(3 * n), rtol=1e-15, atol=1e-15)
    np.testing.assert_array_equal(problem.q, np.zeros(3 * n))
    assert problem.A.shape[1] == 3 * n and problem.A.shape[0] <= 6  # independent rows of G
    # pyramids, f_min and f_max, the trace row (14) and every kept cut
    assert problem.G.shape == (n * facets + 2 * n + 1 + planner.cuts, 3 * n)
    assert problem.lb is None and problem.ub is None
    solution = qpsolvers.solve_problem(problem, solver=solver)
    assert solution.found
    np.testing.assert_allclose(solution.x.reshape(-1, 3), plan.forces, atol=1e-6)


def test_problem_of_the_margin_objective_has_the_target_as_last_variable():
    g = plate_pinch()
    planner = ForcePlanner(g, objective="margin")
    plan = planner.solve()
    assert plan.status == "stable" and plan.converged
    problem = planner.problem()
    assert problem.P.shape == (3 * g.n + 1, 3 * g.n + 1)
    assert problem.q[-1] < 0  # maximise t
    x = qpsolvers.solve_problem(problem, solver="daqp").x
    np.testing.assert_allclose(x[:-1].reshape(-1, 3), plan.forces, atol=1e-5 * F_MAX)
    # the target t is the least stiffness eigenvalue λ_min(sym K) of those forces
    assert x[-1] == pytest.approx(plan.report.margin, abs=1e-6 * plan.report.scale)


def test_problem_follows_the_arguments_of_solve():
    g = box_grasp()
    planner = ForcePlanner(g)
    a = planner.problem()
    b = planner.problem(wrench=2.0 * g.wrench, reference=1.0)
    np.testing.assert_allclose(b.b, 2.0 * a.b)  # equilibrium rows: G f = −w, reduced
    assert np.any(b.q != 0.0)  # q = −f_ref
    # as with solve, the call's wrench stays the planner's
    np.testing.assert_allclose(planner.grasp.wrench, 2.0 * g.wrench)
    off = planner.problem(stability=False)
    assert off.G.shape[0] == a.G.shape[0] - 1 - planner.cuts  # no trace row, no cut
    # without the stability rows the QP's answer is the least-norm admissible forces
    x = qpsolvers.solve_problem(off, solver="daqp").x.reshape(-1, 3)
    loose = plan_forces(planner.grasp, stability=False)
    np.testing.assert_allclose(x, loose.forces, atol=1e-8)
    assert loose.status == "unstable"


def test_problem_after_reset_cuts_has_no_cut_rows():
    g = plate_pinch()
    planner = ForcePlanner(g)
    planner.solve()
    with_cuts = planner.problem().G.shape[0]
    kept = planner.cuts
    planner.reset_cuts()
    assert planner.cuts == 0
    assert planner.problem().G.shape[0] == with_cuts - kept


def test_planar_problem_has_one_stability_row_and_no_cut():
    c = paper_superellipse(fn=None, ft=None)
    planner = ForcePlanner(c.grasp(0.8, f_max=F_MAX), planar=True, reference=1.0)
    plan = planner.solve()
    assert plan.cuts == 0 and planner.cuts == 0
    problem = planner.problem()
    assert problem.G.shape[0] == 4 * 8 + 2 * 4 + 1
    x = qpsolvers.solve_problem(problem, solver="daqp").x
    np.testing.assert_allclose(x.reshape(-1, 3), plan.forces, atol=1e-8)


def test_a_single_contact_cannot_hold_an_offset_weight():
    # issue 13, item 2: a 6×3 grasp matrix has a left null space: the moment about the contact
    g = hc.Grasp.with_gravity([[0.05, 0, 0]], [[-0.6, 0, 0.8]], 1.0, mass=0.1)
    plan = plan_forces(g)
    assert plan.status == "infeasible" and plan.binding == ("wrench",)
    # at the centre of mass it can (the wrench is in its range)
    below = hc.Grasp.with_gravity([[0, 0, -0.05]], [[0, 0, 1.0]], 1.0, mass=0.1)
    held = plan_forces(below, stability=False)
    assert held.status != "infeasible" and held.check().ok


@pytest.mark.parametrize(
    ("points", "rank"),
    [
        ([[0.05, 0, 0]], 3),
        ([[0.05, 0, 0], [-0.05, 0, 0]], 5),
        ([[0.01, 0.02, 0.0], [0.02, 0.04, 0.0], [-0.01, -0.02, 0.0]], 5),
        ([[0.05, 0, 0], [0.05, 0, 0]], 3),
        ([[0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]], 6),
        ([[5e-9, 0, 0], [0, 5e-9, 0], [0, 0, 5e-9]], 6),  # tiny, but not degenerate
    ],
)
def test_equilibrium_rows_are_orthonormal_and_span_the_range_of_G(points, rank):
    p = np.array(points, dtype=float)
    n = p.shape[0]
    nrm = -p / np.maximum(np.linalg.norm(p, axis=1, keepdims=True), 1e-300)
    nrm[np.linalg.norm(nrm, axis=1) == 0] = [0, 0, 1.0]
    g = hc.Grasp(p, nrm, 0.5)
    layout = Layout(g, 8, False, 4)
    assert equilibrium_rank(p) == layout.r == rank
    E = layout.A[: layout.r, : 3 * n]
    np.testing.assert_allclose(E @ E.T, np.eye(rank), atol=1e-9)
    # the same row space as the grasp matrix (eq. 20)
    G = g.grasp_matrix
    proj = E.T @ E
    np.testing.assert_allclose(G @ proj, G, atol=1e-9 * np.abs(G).max())
    assert np.linalg.matrix_rank(G, tol=1e-12 * np.abs(G).max()) == rank


def test_the_qp_is_the_same_at_every_scale():
    g = box_grasp()
    base = plan_forces(g)
    for s in (1e-9, 1e6):
        scaled = g.replace(wrench=g.wrench * s, f_min=g.f_min * s, f_max=g.f_max * s)
        plan = plan_forces(scaled)
        assert plan.status == base.status
        np.testing.assert_allclose(plan.forces, base.forces * s, rtol=1e-6, atol=1e-9 * s)
        assert plan.check().ok


def test_compiled_refresh_twin_writes_the_numpy_rows():
    """Layout.refresh by its compiled twin (compiled_rows.refresh on views of the layout's
    arrays, what a planner with the numba backend uses) against the numpy refresh, array by
    array: wrench, bounds, cone margins, references, targets on and off, kept cuts, and a new
    grasp loaded into the same layout.
    """
    from handctrl.cases import random_grasps
    from handctrl.planning import compiled_rows

    grasps = [plate_pinch(), *random_grasps(3, 12, 4, kind="tripod", mu=0.7, mass=0.3)]
    twin = Layout(grasps[0], 8, False, 16, "norm")
    plain = Layout(grasps[0], 8, False, 16, "norm")
    twin.refresher = compiled_rows
    rng = np.random.default_rng(2)
    compared = 0
    for k, g in enumerate(grasps):
        for layout in (twin, plain):
            assert layout.load(g) or k > 0  # (a grasp of another rank is skipped below)
        if twin.r != plain.r or not np.array_equal(twin.points, g.points):
            continue
        for step in range(4):
            g2 = g.replace(wrench=g.wrench + rng.normal(scale=0.3, size=6), f_max=rng.uniform(2, 9))
            delta = np.full(g.n, 0.02 * (step % 2))
            ref = None if step < 2 else rng.uniform(0, 1, 3 * g.n)
            target = None if step == 3 else 0.01 * step
            for layout in (twin, plain):
                layout.set_bounds(g2)
                layout.set_cone_margin(delta)
                layout.objective(ref)
                layout.set_stability(target)
                if step == 1:
                    layout.add_cuts(np.array([[0.0, 0.6, 0.8]]), 0.01, 0.5, 1e-5, 1e-10)
                layout.refresh()
            assert twin.force_unit == pytest.approx(plain.force_unit, rel=1e-15)
            assert twin.empty == plain.empty and twin.wrench_ok == plain.wrench_ok
            for a, b in ((twin.lower, plain.lower), (twin.upper, plain.upper), (twin.q, plain.q)):
                np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-14)
            compared += 1
    assert compared >= 40 and twin._twin is not None  # the twin did the work
