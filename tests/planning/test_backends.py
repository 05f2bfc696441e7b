"""Tests of the QP backends through ``solver=``: they agree with daqp; unknown names are refused."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl import ForcePlanner, plan_forces
from handctrl.cases import plate_pinch, random_grasp


@pytest.mark.parametrize("solver", ["proxqp", "clarabel"])
def test_other_solvers_agree_with_daqp(solver, check_plan):
    rng = np.random.default_rng(13)
    for _ in range(6):
        g = random_grasp(rng, 4, gravity=True, mu=0.8, kind="concave")
        a = plan_forces(g)
        b = plan_forces(g, solver=solver)
        check_plan(b, g)
        assert b.solver == solver
        if a.status == "infeasible":
            assert b.status == "infeasible"
            continue
        assert a.status == b.status
        np.testing.assert_allclose(a.forces, b.forces, atol=2e-4)


@pytest.mark.parametrize("solver", ["proxqp", "clarabel"])
def test_other_solvers_replan_warm_and_find_the_most_stable_forces(solver):
    g = plate_pinch()
    planner = ForcePlanner(g, solver=solver)
    reference = ForcePlanner(g)
    for k in range(3):
        w = g.wrench * (1.0 + 0.1 * k)
        a, b = reference.solve(wrench=w), planner.solve(wrench=w)
        assert a.status == b.status == "stable"
        assert b.check().ok
        # both certified; their cuts aim above the target by their own primal tolerance, so
        # the objectives agree closely and the forces to the solvers' accuracy
        assert np.sum(b.forces**2) == pytest.approx(np.sum(a.forces**2), rel=1e-3)
        np.testing.assert_allclose(b.forces, a.forces, atol=5e-3)
    best = plan_forces(g, objective="margin")
    other = plan_forces(g, objective="margin", solver=solver)  # a nearly linear QP
    assert other.status == best.status == "stable"
    assert other.report.margin == pytest.approx(best.report.margin, rel=1e-6)


def test_unknown_solver_lists_the_installed_ones():
    g = plate_pinch()
    with pytest.raises(hc.GraspError) as info:
        plan_forces(g, solver="nope")
    assert info.value.argument == "solver"
    assert "daqp" in str(info.value) and "proxqp" in str(info.value)


def test_every_solve_is_bounded():
    from handctrl.planning.backends import DaqpBackend, ProxqpBackend, make_backend

    for name in ("daqp", "proxqp"):
        backend = make_backend(name)
        assert backend.iter_limit > 0 and 0 < backend.time_limit <= 10.0
    planner = ForcePlanner(plate_pinch(), backend="numpy")  # the daqp model (the kernel's
    planner.solve()  # re-plans are bounded by compiled.MAX_ITER, daqp's iteration limit)
    backend = planner._current.backend
    assert isinstance(backend, DaqpBackend)
    settings = backend._model.settings
    assert settings["iter_limit"] == backend.iter_limit
    assert settings["time_limit"] == backend.time_limit
    prox = ForcePlanner(plate_pinch(), solver="proxqp")
    prox.solve()
    assert isinstance(prox._current.backend, ProxqpBackend)
    s = prox._current.backend._qp.settings
    assert s.max_iter_in == ProxqpBackend.max_iter_in and s.max_iter <= ProxqpBackend.iter_limit


_HANGS = """
import numpy as np, time
from handctrl import Grasp, plan_forces
t0 = time.perf_counter()
a = plan_forces(Grasp([[0.1, 0, 0], [0, 0, 0]], [[1, 0, 0], [0, 1, 0]], [0.5, 0.3], f_min=0.1),
                stability=False, solver="proxqp")
N = np.array([[0.407, -0.914, 0], [1, 0, 0], [0, 1, 0], [0.983, 0.181, 0], [0.951, 0.310, 0]])
N /= np.linalg.norm(N, axis=1, keepdims=True)
g = Grasp([[-0.1035, 0.1818, 0], [0.1379, 0, 0], [0, -0.0002, 0], [0, -0.092, 0],
           [0, -0.1546, 0]], N, [0.934, 0.555, 0.296, 0, 0], wrench=[0, -3.146, 0, 0, 0, 0],
          f_min=1.0)
b = plan_forces(g, solver="proxqp")
c = plan_forces(g)
print(a.status, b.status, c.status, round(time.perf_counter() - t0, 2))
"""


@pytest.mark.slow
def test_the_two_proxqp_hangs_end_with_an_answer():
    # issue 13: both never returned (ProxQP's inner iterations are not bounded by max_iter)
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", _HANGS], capture_output=True, text=True, timeout=120, check=True
    )
    statuses = out.stdout.split()
    assert statuses[:3] == ["infeasible"] * 3, out.stdout + out.stderr
    assert float(statuses[3]) < 30.0


def test_a_solver_without_a_verdict_is_answered_by_daqp_and_says_so():
    """The paper's sphere with stability rows: no stable distribution exists, and ProxQP, with
    the tight infeasibility tolerance that avoids false verdicts, stalls on the first QP. The
    planner decides the problem as asked with daqp (exact verdicts on this class) and the plan's
    note names both; before, this raised SolverError (the CLI's exit 3)."""
    from handctrl.shapes import SuperEllipse

    c = SuperEllipse(0.1, 0.1, 2.0).contacts(np.pi / 4, fn=1.0, ft=0.0)
    g = hc.Grasp(c.points, c.normals, mu=0.2, f_min=1.0)
    prox, daqp = plan_forces(g, solver="proxqp"), plan_forces(g, solver="daqp")
    assert prox.status == daqp.status == "unstable"
    assert "proxqp gave no verdict on this QP; daqp decided" in prox.message
    assert "decided" not in daqp.message
    np.testing.assert_allclose(prox.forces, daqp.forces, atol=1e-9)
    assert prox.check()
