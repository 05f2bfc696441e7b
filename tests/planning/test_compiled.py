"""The compiled planner kernel (handctrl.planning.compiled) against the numpy/daqp path: the QP
solver alone against daqp on random QPs (feasible and infeasible: exact verdicts), the compiled
rows against planning.qp.Layout array by array, the compiled eigh3 against theory.eigen, and
whole plans (status equal, forces within 1e-9 relative) on seeded samples and hypothesis cases.
"""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import daqp
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import handctrl as hc
from handctrl.cases import ball_grasp, box_grasp, plate_pinch, random_grasps
from handctrl.planning import compiled_rows as cr
from handctrl.planning.compiled import DECIDED, UNDECIDED, plan_compiled
from handctrl.planning.cones import cone_rows
from handctrl.planning.dual_qp import FAILED, INFEASIBLE, OPTIMAL, qp_work, rebase, solve_qp
from handctrl.planning.options import BACKEND_ENV
from handctrl.planning.qp import Layout
from handctrl.theory.eigen import eigh3
from tests.planning.test_contract import CI, FUZZ, problems, verify

STATUSES = ("stable", "unstable", "infeasible")


# -- the QP solver alone -----------------------------------------------------------------------
def _random_qp(rng: np.random.Generator, infeasible: bool):
    """A QP of the planner's form (unit rows, H = I, first rows equalities) around a point x0
    that satisfies every row with a slack (feasible), or with two rows contradicting each other
    by a clear gap (infeasible).
    """
    nx = int(rng.integers(3, 13))
    neq = int(rng.integers(0, min(4, nx)))
    m = neq + int(rng.integers(5, 40))
    A = rng.normal(size=(m, nx))
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    x0 = rng.normal(size=nx)
    v = A @ x0
    lo = v - rng.uniform(0.0, 1.0, m)
    up = v + rng.uniform(0.0, 1.0, m)
    lo[:neq] = up[:neq] = v[:neq]
    one_sided = rng.random(m) < 0.4
    one_sided[:neq] = False
    lo[one_sided & (rng.random(m) < 0.5)] = -1e30
    up[one_sided & (lo > -1e29)] = 1e30
    if infeasible:  # a copy of an inequality row whose range misses the other's by >= 0.1
        k = int(rng.integers(neq, m))
        j = m - 1 if k != m - 1 else m - 2
        A[j] = A[k]
        lo[k], up[k] = v[k] - 1.0, v[k]
        lo[j], up[j] = v[k] + rng.uniform(0.1, 1.0), 1e30
    q = rng.normal(size=nx) * 3.0
    return A, lo, up, neq, q


def _daqp(A, lo, up, neq, q):
    sense = np.zeros(A.shape[0], dtype=np.int32)
    sense[:neq] = 5
    x, _, flag, _ = daqp.solve(np.eye(A.shape[1]), q, A, up, lo, sense)
    return flag, np.array(x)


@pytest.mark.parametrize("infeasible", [False, True])
def test_dual_qp_matches_daqp_on_random_qps(infeasible):
    rng = np.random.default_rng(11 if infeasible else 12)
    for _ in range(300):
        A, lo, up, neq, q = _random_qp(rng, infeasible)
        work = qp_work(A.shape[1], A.shape[0])
        code = solve_qp(A, lo, up, A.shape[0], neq, q, 1.0, work, True, 1e-10, 2000)
        flag, x = _daqp(A, lo, up, neq, q)
        if infeasible:
            assert flag == -1 and code == INFEASIBLE
            continue
        assert flag in (1, 2) and code == OPTIMAL
        np.testing.assert_allclose(work.z, x, rtol=0, atol=1e-9 * max(1.0, np.abs(x).max()))
        Az = A @ work.z
        assert np.all(Az >= lo - 1e-9) and np.all(Az <= up + 1e-9)


def test_dual_qp_warm_start_after_adding_rows_equals_a_cold_solve():
    rng = np.random.default_rng(5)
    for _ in range(100):
        A, lo, up, neq, q = _random_qp(rng, False)
        m = A.shape[0]
        head = neq + (m - neq) // 2
        work = qp_work(A.shape[1], m)
        assert solve_qp(A, lo, up, head, neq, q, 1.0, work, True, 1e-10, 2000) == OPTIMAL
        warm = solve_qp(A, lo, up, m, neq, q, 1.0, work, False, 1e-10, 2000)
        cold = qp_work(A.shape[1], m)
        assert warm == solve_qp(A, lo, up, m, neq, q, 1.0, cold, True, 1e-10, 2000) == OPTIMAL
        np.testing.assert_allclose(work.z, cold.z, atol=1e-10 * max(1.0, np.abs(cold.z).max()))


@pytest.mark.parametrize("h", [1.0, 2.5])
def test_dual_qp_rebase_after_new_bounds_equals_a_cold_solve(h):
    # a re-plan: the same rows, new bounds (some gone) and q; warm from the last active set
    rng = np.random.default_rng(11)
    kept = 0
    for _ in range(300):
        A, lo, up, neq, q = _random_qp(rng, False)
        m, nx = A.shape
        work = qp_work(nx, m)
        assert solve_qp(A, lo, up, m, neq, q, h, work, True, 1e-10, 2000) == OPTIMAL
        lo2, up2 = lo.copy(), up.copy()
        shift = rng.normal(size=m) * 0.3
        lo2[lo2 > -1e29] += shift[lo2 > -1e29]
        up2[up2 < 1e29] += shift[up2 < 1e29] + rng.uniform(0.0, 0.1, m)[up2 < 1e29]
        up2[:neq] = lo2[:neq]
        gone = rng.random(m) < 0.1
        gone[:neq] = False
        lo2[gone] = -1e30
        q2 = q + rng.normal(size=nx)
        before = int(work.counts[0])
        assert rebase(lo2, up2, neq, q2, h, work)
        kept += int(work.counts[0]) == before
        warm = solve_qp(A, lo2, up2, m, neq, q2, h, work, False, 1e-10, 2000)
        cold = qp_work(nx, m)
        assert warm == solve_qp(A, lo2, up2, m, neq, q2, h, cold, True, 1e-10, 2000)
        if warm == OPTIMAL:
            np.testing.assert_allclose(work.z, cold.z, atol=1e-9 * max(1.0, np.abs(cold.z).max()))
    assert 0 < kept < 300  # both: active sets kept whole, and constraints dropped


def test_dual_qp_long_warm_sequence_with_near_duplicate_rows_equals_cold_solves():
    # the solver keeps only the active set's columns J_1 of J, a new one orthogonalised by
    # Gram-Schmidt: rows nearly parallel to active ones (the planner's kept cuts) and many
    # re-plans on one state must still give the cold solve's and daqp's minimiser
    rng = np.random.default_rng(21)
    nx, neq = 36, 6
    base = rng.normal(size=(40, nx))
    twins = base[rng.integers(0, 40, 40)] + 1e-4 * rng.normal(size=(40, nx))
    A = np.vstack([rng.normal(size=(neq, nx)), base, twins])
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    m = A.shape[0]
    x0 = rng.normal(size=nx)
    v = A @ x0
    work = qp_work(nx, m)
    most = 0
    for k in range(60):
        lo = v - rng.uniform(0.0, 0.3, m)
        up = v + rng.uniform(0.0, 0.3, m)
        lo[:neq] = up[:neq] = v[:neq]
        one_sided = rng.random(m) < 0.3
        one_sided[:neq] = False
        up[one_sided] = 1e30
        q = 20.0 * rng.normal(size=nx)
        if k == 0:
            warm = solve_qp(A, lo, up, m, neq, q, 1.0, work, True, 1e-10, 2000)
        else:
            assert rebase(lo, up, neq, q, 1.0, work)
            warm = solve_qp(A, lo, up, m, neq, q, 1.0, work, False, 1e-10, 2000)
        cold = qp_work(nx, m)
        assert warm == solve_qp(A, lo, up, m, neq, q, 1.0, cold, True, 1e-10, 2000) == OPTIMAL
        flag, x = _daqp(A, lo, up, neq, q)
        assert flag in (1, 2)
        scale = max(1.0, np.abs(x).max())
        np.testing.assert_allclose(work.z, cold.z, rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(work.z, x, rtol=0, atol=1e-9 * scale)
        most = max(most, int(work.counts[0]))
    assert most > nx // 2  # the active sets were large: J_1 held most of J


def test_dual_qp_inconsistent_equalities_and_iteration_limit():
    A = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    lo = np.array([1.0, 2.0, -1e30])
    up = np.array([1.0, 2.0, 0.5])
    work = qp_work(2, 3)
    assert solve_qp(A, lo, up, 3, 2, np.zeros(2), 1.0, work, True, 1e-10, 100) == INFEASIBLE
    # a bounded solve: with no active-set change allowed, a QP that needs one fails
    A = np.array([[1.0, 0.0], [0.0, 1.0]])
    lo, up = np.array([1.0, -1e30]), np.array([1e30, 1e30])
    assert solve_qp(A, lo, up, 2, 0, np.zeros(2), 1.0, qp_work(2, 2), True, 1e-10, 0) == FAILED
    work = qp_work(2, 2)
    assert solve_qp(A, lo, up, 2, 0, np.zeros(2), 1.0, work, True, 1e-10, 1) == OPTIMAL
    np.testing.assert_allclose(work.z, [1.0, 0.0], atol=1e-15)


# -- the compiled pieces against their numpy originals ---------------------------------------
# entries of 0 or of magnitude 1e-6 .. 1e3 (theory.eigen.eigh3 divides by p³, which underflows
# to 0 below about 1e-100: far below any stiffness the planner meets)
ENTRY = st.one_of(st.just(0.0), st.floats(1e-6, 1e3), st.floats(-1e3, -1e-6))


@given(st.lists(ENTRY, min_size=6, max_size=6), st.sampled_from([0, 1, 2, 3]))
def test_compiled_eigh3_is_theory_eigh3(entries, kind):
    a = list(entries)
    if kind == 1:  # diagonal
        a[1] = a[2] = a[4] = 0.0
    elif kind == 2:  # a double eigenvalue
        v = np.array(a[:3]) / (np.linalg.norm(a[:3]) or 1.0)
        m = 2.0 * np.eye(3) + 5.0 * np.outer(v, v)
        a = [m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2]]
    elif kind == 3:
        a = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0]
    V = np.zeros((3, 3))
    w = cr.eigh3(*a, V)
    w_ref, V_ref = eigh3(*a)
    scale = max(1.0, max(abs(x) for x in a))
    np.testing.assert_allclose(w, w_ref, rtol=0, atol=1e-12 * scale)
    A = np.array([[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]])
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(A)), w, atol=1e-9 * scale)
    for k in range(3):  # eigenpairs, whichever sign or basis of a repeated eigenvalue
        np.testing.assert_allclose(A @ V[k], w[k] * V[k], atol=1e-9 * scale)
    if kind != 2:
        np.testing.assert_allclose(np.abs(V), np.abs(np.array(V_ref)), atol=1e-9)


@pytest.mark.parametrize("grasp", [plate_pinch(), box_grasp(), ball_grasp()])
def test_compiled_rows_are_the_layouts_rows(grasp):
    gs = [grasp, *random_grasps(4, 20, grasp.n, kind="sphere", mu=0.7, mass=0.3)]
    for g, cm, margin in zip(gs, [0.0, 0.02] * 11, [0.0, 0.01, 0.03] * 7, strict=False):
        layout = Layout(g, 8, False, 16, "norm")
        delta = np.full(g.n, cm)
        layout.set_cone_margin(delta)
        layout.objective(None)
        layout.set_stability(margin)
        layout.refresh()
        rows = cr.new_rows(g.n, 8, 16)
        rows.cm[:] = delta
        cr.load_rows(rows, g.points, g.normals, g.mu, g.wrench, 8, 16)
        cr.refresh(rows, g.wrench, g.f_min, g.f_max, np.zeros((0, 3)), False, margin, True, 8)
        m = layout.off_cut
        assert rows.ints[cr.INT_RANK] == layout.r
        assert rows.geo[cr.GEO_F] == pytest.approx(layout.force_unit, rel=1e-14)
        r = layout.r  # the moment rows: an orthonormal basis of J_c's eigenvectors, which is
        # not unique for a repeated eigenvalue (the symmetric ball): compare AᵀA and Aᵀl
        Ak, Al = rows.A[3:r], layout.A[3:r]
        np.testing.assert_allclose(Ak.T @ Ak, Al.T @ Al, atol=1e-12)
        np.testing.assert_allclose(Ak.T @ rows.lo[3:r], Al.T @ layout.lower[3:r], atol=1e-12)
        for a, b in ((rows.A, layout.A), (rows.lo, layout.lower), (rows.up, layout.upper)):
            np.testing.assert_allclose(a[:3], b[:3], rtol=1e-13, atol=1e-13)
            np.testing.assert_allclose(a[r:m], b[r:m], rtol=1e-13, atol=1e-13)
        outer = cone_rows(g.normals, g.mu, layout.cones.angles, "outer").rows
        cr.set_cones(rows, True, 8)  # the confirming problem's friction rows
        contact = np.arange(8 * g.n) // 8
        blocks = rows.A[r : layout.off_nrm].reshape(8 * g.n, g.n, 3)[np.arange(8 * g.n), contact]
        np.testing.assert_allclose(blocks, outer, atol=1e-13)
        cr.set_cones(rows, False, 8)
        np.testing.assert_allclose(rows.A[r:m], layout.A[r:m], atol=1e-13)
        V = np.array([[1.0, 0.0, 0.0], [0.0, 0.6, 0.8]])
        sigma = 0.3
        layout.add_cuts(V, margin, sigma, 1e-5, 1e-10)
        added, _ = cr.add_cuts(
            rows, g.points, V, 2, margin, sigma, 1e-5, 1e-10, np.zeros(200, dtype=np.int64)
        )
        assert added == layout.n_cuts
        k = m + added
        np.testing.assert_allclose(rows.A[m:k], layout.A[m:k], atol=1e-13)
        np.testing.assert_allclose(rows.lo[m:k], layout.lower[m:k], rtol=1e-13)


# -- whole plans -------------------------------------------------------------------------------
def _same_plan(a: hc.ForcePlan, b: hc.ForcePlan) -> None:
    """Plans of the kernel (a) and the numpy path (b) of one problem agree."""
    assert a.status == b.status, (a.message, b.message)
    if b.status == "infeasible":
        return
    scale = max(np.abs(b.forces).max(), 1e-300)
    np.testing.assert_allclose(a.forces, b.forces, rtol=0, atol=1e-9 * scale)
    assert a.report.margin == pytest.approx(b.report.margin, rel=1e-6, abs=1e-9 * a.report.scale)
    assert a.certified == b.certified and a.converged == b.converged


OPTIONS = [
    {},
    {"margin": 0.01},
    {"cone_margin": 0.05},
    {"reference": 1.0},
    {"f_max": 5.0},
    {"stability": False},
    {"facets": 4},
    {"margin": 0.005, "reference": 0.5, "cone_margin": 0.01},
]


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["sphere", "box", "plate", "tripod"])
def test_kernel_plans_equal_the_numpy_path_on_seeded_grasps(kind, check_plan):
    codes = set()
    for n in (2, 3, 4, 6):
        for g in random_grasps(3 * n + len(kind), 6, n, kind=kind, mu=0.6, mass=0.2):
            for opts in OPTIONS:
                a = hc.plan_forces(g, backend="numba", **opts)
                b = hc.plan_forces(g, backend="numpy", **opts)
                _same_plan(a, b)
                check_plan(a, a.grasp)
                codes.add((a.solver, a.status))
    assert ("numba", "infeasible") in codes or ("numba", "unstable") in codes or kind == "tripod"
    assert any(s == "numba" for s, _ in codes)


def test_kernel_plans_a_tripod_sample_exactly_like_daqp(check_plan):
    decided = 0
    for g in random_grasps(1, 40, 4, kind="tripod", mu=0.8, mass=0.2):
        a = hc.plan_forces(g, backend="numba")
        b = hc.plan_forces(g, backend="numpy")
        _same_plan(a, b)
        check_plan(a, g)
        if a.solver == "numba":
            decided += 1
            assert (a.iterations, a.cuts) == (b.iterations, b.cuts)  # the same cut sequence
            assert b.solver == "daqp"
    assert decided >= 30


def _kernel_equals_numpy_path(case) -> None:
    g, opts = case
    try:
        b = hc.plan_forces(g, backend="numpy", **opts)
    except hc.GraspError:
        with pytest.raises(hc.GraspError):
            hc.plan_forces(g, backend="numba", **opts)
        return
    a = hc.plan_forces(g, backend="numba", **opts)
    _same_plan(a, b)
    verify(a, g)


@CI
@given(problems())
def test_kernel_equals_numpy_path_on_hypothesis_problems(case):
    _kernel_equals_numpy_path(case)


@pytest.mark.fuzz
@FUZZ
@given(problems())
def test_kernel_equals_numpy_path_fuzz(case):
    _kernel_equals_numpy_path(case)


def test_kernel_confirms_unstable_and_infeasible_verdicts_in_the_outer_pyramids():
    # no stable forces (μ small), no admissible ones (too heavy): confirmed with outer pyramids
    for g, status in ((plate_pinch(mu=0.05), "unstable"), (plate_pinch(mass=50.0), "infeasible")):
        a = hc.plan_forces(g, backend="numba")
        b = hc.plan_forces(g, backend="numpy")
        assert a.solver == "numba" and b.solver == "daqp"
        assert a.status == status == b.status and a.certified and b.certified
        assert (a.iterations, a.cuts) == (b.iterations, b.cuts)
        assert a.message == b.message
        _same_plan(a, b)


def test_kernel_leaves_what_it_cannot_decide_to_the_numpy_path():
    gs = random_grasps(3, 300, 4, kind="tripod", mu=0.8, mass=0.2)
    for i, status in ((96, "unstable"), (161, "stable"), (204, "stable")):
        assert plan_compiled(gs[i], hc.PlanOptions()) is None  # the pyramids need refining
        plan = hc.plan_forces(gs[i], backend="numba")
        assert plan.solver == "daqp" and plan.status == status
        # refined from the kernel's state (kernel.refined_outcome): the numpy path's answer
        ref = hc.plan_forces(gs[i], backend="numpy")
        _same_plan(plan, ref)
        assert (plan.iterations, plan.cuts) == (ref.iterations, ref.cuts)
        assert plan.pyramid_facets == ref.pyramid_facets
        assert plan.certified == ref.certified and plan.message == ref.message
    for opts in ({"objective": "margin", "f_max": 10.0}, {"solver": "proxqp"}, {"planar": True}):
        assert not hc.PlanOptions(backend="numba", **opts).kernel
    decided = plan_compiled(plate_pinch(), hc.PlanOptions())
    assert decided is not None and decided[0].forces is not None
    assert UNDECIDED != DECIDED


def test_a_wrench_no_contact_can_balance_is_infeasible_in_the_kernel():
    p = np.array([[-0.02, 0.0, 0.0], [0.02, 0.0, 0.0]])
    nrm = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    g = hc.Grasp(p, nrm, 0.8, wrench=[0, 0, 0, 1.0, 0, 0])  # a moment about the contact line
    a = hc.plan_forces(g, backend="numba")
    b = hc.plan_forces(g, backend="numpy")
    assert a.status == b.status == "infeasible" and a.solver == "numba"
    assert a.binding == b.binding
    with pytest.raises(hc.InfeasibleGraspError):
        hc.plan_forces(g, backend="numba", strict=True)


def test_batch_rows_equal_single_kernel_plans_bit_for_bit():
    gs = [*random_grasps(9, 60, 4, kind="tripod", mu=0.8, mass=0.2), plate_pinch(4, mu=0.05)]
    arrays = [np.array([getattr(g, k) for g in gs]) for k in ("points", "normals", "mu", "wrench")]
    f_min = np.array([g.f_min for g in gs])
    f_max = np.array([g.f_max for g in gs])
    kern = hc.plan_batch(*arrays, f_min, f_max, backend="numba")
    nump = hc.plan_batch(*arrays, f_min, f_max, backend="numpy")
    assert kern.check().ok
    np.testing.assert_array_equal(kern.status, nump.status)
    for i, g in enumerate(gs):
        single = hc.plan_forces(g, backend="numba")
        assert STATUSES[kern.status[i]] == single.status
        if single.status != "infeasible":
            np.testing.assert_array_equal(kern.forces[i], single.forces)
            assert kern.margin[i] == single.report.margin
            scale = np.abs(nump.forces[i]).max()
            np.testing.assert_allclose(kern.forces[i], nump.forces[i], atol=1e-9 * scale)


def test_batch_with_reference_forces_and_cone_margin_equals_single_plans():
    gs = random_grasps(2, 12, 3, kind="sphere", mu=0.7, mass=0.3)
    arrays = [np.array([getattr(g, k) for g in gs]) for k in ("points", "normals", "mu", "wrench")]
    ref = np.full((3, 3), 0.1)
    for opts in (
        {"reference": ref},
        {"reference": [0.5, 1.0, 1.5], "cone_margin": 0.02},
        {"f_max": [3.0, 4.0, 5.0], "margin": 0.001},
    ):
        kern = hc.plan_batch(*arrays, backend="numba", **opts)
        for i, g in enumerate(gs):
            single = hc.plan_forces(g, backend="numba", **opts)
            assert STATUSES[kern.status[i]] == single.status
            if single.status != "infeasible":
                np.testing.assert_array_equal(kern.forces[i], single.forces)


def test_kernel_plans_in_threads_equal_sequential_plans():
    gs = random_grasps(5, 40, 4, kind="tripod", mu=0.8, mass=0.2)
    alone = [hc.plan_forces(g, backend="numba") for g in gs]
    with ThreadPoolExecutor(max_workers=4) as pool:
        together = list(pool.map(lambda g: hc.plan_forces(g, backend="numba"), gs))
    for a, b in zip(alone, together, strict=True):
        assert a.status == b.status
        np.testing.assert_array_equal(a.forces, b.forces)


# -- warm re-plans: ForcePlanner on the kernel's own rows (compiled.replan_one) ----------------
def _same_replan(pa: hc.ForcePlanner, pb: hc.ForcePlanner, a: hc.ForcePlan, b: hc.ForcePlan):
    """A kernel re-plan (a, planner pa) and the numpy path's (b, pb) agree: status, forces,
    certificate, the same cut sequence and the same cuts kept."""
    _same_plan(a, b)
    assert (a.iterations, a.cuts) == (b.iterations, b.cuts)
    assert pa.cuts == pb.cuts
    assert a.grasp is pa.grasp and (a.status == "infeasible" or a.check().ok)


def _planners(g, **opts):
    return hc.ForcePlanner(g, backend="numba", **opts), hc.ForcePlanner(g, backend="numpy", **opts)


@pytest.mark.parametrize(
    "grasp",
    [
        plate_pinch(),
        plate_pinch(8),
        box_grasp(),
        ball_grasp(),
        *random_grasps(4, 3, 4, kind="tripod"),
    ],
)
def test_warm_replans_equal_the_numpy_planner(grasp):
    pa, pb = _planners(grasp)
    w0 = grasp.wrench
    for k in range(40):
        w = w0 * (1.0 + 0.15 * np.sin(0.7 * k)) + 0.02 * np.abs(w0).max() * np.cos(k + np.arange(6))
        a, b = pa.solve(wrench=w), pb.solve(wrench=w)
        _same_replan(pa, pb, a, b)
        verify(a, a.grasp)  # checked from scratch (sym K: the wrench has a moment)
        assert (a.solver, b.solver) == ("numba", "daqp")
    # per-call options: the bounds and targets of the same rows change (warm)
    for opts in OPTIONS[:6]:
        _same_replan(pa, pb, pa.solve(**opts), pb.solve(**opts))
    # another grasp: the same points (the cuts kept), then other points (dropped)
    same_points = grasp.replace(mu=grasp.mu * 0.9)
    _same_replan(pa, pb, pa.solve(same_points), pb.solve(same_points))
    moved = grasp.replace(points=grasp.points * 1.02)
    _same_replan(pa, pb, pa.solve(moved), pb.solve(moved))
    _same_replan(pa, pb, pa.solve(wrench=w0), pb.solve(wrench=w0))


def test_warm_replans_confirm_unstable_and_infeasible_verdicts():
    g = plate_pinch()
    pa, pb = _planners(g)
    for w in (g.wrench, g.wrench * 400.0, g.wrench, g.wrench * 1.1):  # infeasible, then back
        _same_replan(pa, pb, pa.solve(wrench=w), pb.solve(wrench=w))
    for mu in (0.05, 0.8):  # no stable forces (μ small), then stable again
        h = g.replace(mu=mu)
        _same_replan(pa, pb, pa.solve(h), pb.solve(h))
    with pytest.raises(hc.InfeasibleGraspError):
        pa.solve(wrench=g.wrench * 400.0, strict=True)


def test_the_cuts_follow_the_path_that_planned_last():
    g = plate_pinch()
    pa, pb = _planners(g)
    ws = [g.wrench * (1.0 + 0.1 * k) for k in range(6)]
    for w in ws[:3]:
        _same_replan(pa, pb, pa.solve(wrench=w), pb.solve(wrench=w))
    # the QP of problem() holds the kernel's cuts, as the numpy planner's holds its own
    qa, qb = pa.problem(), pb.problem()
    np.testing.assert_allclose(qa.G, qb.G, atol=1e-12)
    np.testing.assert_allclose(qa.h, qb.h, atol=1e-12)
    # a call on the numpy path takes the kernel's cuts; the kernel then takes the layout's
    _same_replan(pa, pb, pa.solve(wrench=ws[3], backend="numpy"), pb.solve(wrench=ws[3]))
    _same_replan(pa, pb, pa.solve(wrench=ws[4]), pb.solve(wrench=ws[4]))
    pa.reset_cuts()
    pb.reset_cuts()
    assert pa.cuts == pb.cuts == 0
    _same_replan(pa, pb, pa.solve(wrench=ws[5]), pb.solve(wrench=ws[5]))
    # a grasp of another size, then back
    for h in (plate_pinch(5), g):
        _same_replan(pa, pb, pa.solve(h), pb.solve(h))


def test_a_replan_the_kernel_cannot_decide_goes_to_the_numpy_path(monkeypatch):
    from handctrl.planning import compiled

    g = plate_pinch()
    pa, pb = _planners(g)
    for k in range(3):
        w = g.wrench * (1.0 + 0.1 * k)
        _same_replan(pa, pb, pa.solve(wrench=w), pb.solve(wrench=w))
    real = compiled.replan_one

    def failing(*args):
        real(*args)
        return compiled.FAILED_CODE

    monkeypatch.setattr(compiled, "replan_one", failing)
    a = pa.solve(wrench=g.wrench * 1.3)
    b = pb.solve(wrench=g.wrench * 1.3)
    assert a.solver == "daqp"
    _same_plan(a, b)
    monkeypatch.undo()
    _same_replan(pa, pb, pa.solve(wrench=g.wrench), pb.solve(wrench=g.wrench))


def test_soft_contacts_replan_on_the_numpy_path_and_the_cuts_follow():
    g = plate_pinch()
    soft = g.replace(torsional_friction=0.002)
    pa, pb = _planners(g)
    for h in (g, g.replace(wrench=g.wrench * 1.1), soft, g, g.replace(wrench=g.wrench * 0.9)):
        a, b = pa.solve(h), pb.solve(h)
        _same_replan(pa, pb, a, b)
        assert a.solver == ("daqp" if h.torsional_friction is not None else "numba")


def test_a_bad_replan_argument_changes_nothing():
    g = plate_pinch()
    pa, pb = _planners(g)
    _same_replan(pa, pb, pa.solve(), pb.solve())
    for kwargs in ({"wrench": [np.nan] * 6}, {"cone_margin": [0.1] * 3}, {"reference": [1.0] * 5}):
        with pytest.raises(hc.GraspError):
            pa.solve(**kwargs)
    assert pa.grasp is not None and np.array_equal(pa.grasp.wrench, g.wrench)
    _same_replan(pa, pb, pa.solve(wrench=g.wrench * 1.1), pb.solve(wrench=g.wrench * 1.1))


@st.composite
def _replans(draw):
    """A grasp of the contract's problems ("norm") and a sequence of random wrenches: random
    forces of up to twice the grasp's force scale added to its wrench (its moment kept: a
    random moment on the contract's near-degenerate geometries asks for forces far beyond any
    the solvers resolve to 1e-9)."""
    g, opts = draw(problems())
    opts = {k: v for k, v in opts.items() if k != "objective"}
    force = max(np.abs(g.wrench[:3]).max(), 1e-3)
    factors = draw(st.lists(st.floats(-2.0, 2.0), min_size=3 * 3, max_size=3 * 6))
    ws = [
        g.wrench + np.r_[force * np.array(factors[i : i + 3]), np.zeros(3)]
        for i in range(0, len(factors) - 2, 3)
    ]
    return g, opts, ws


@CI
@given(_replans())
def test_warm_replans_equal_the_numpy_planner_on_random_wrenches(case):
    g, opts, ws = case
    try:
        pb = hc.ForcePlanner(g, backend="numpy", **opts)
        b0 = pb.solve()
    except hc.GraspError:
        with pytest.raises(hc.GraspError):
            hc.ForcePlanner(g, backend="numba", **opts).solve()
        return
    if hc.plan_forces(g, backend="numba", **opts).status != b0.status:
        # the cold kernel's own verdict differs (found on main too: tolerance-level cases, e.g.
        # a cone margin of 1e-14 N at a load of 1e-12 N): the re-plans start from it
        return
    pa = hc.ForcePlanner(g, backend="numba", **opts)
    _same_replan(pa, pb, pa.solve(), b0)
    for w in ws:
        a = pa.solve(wrench=w)
        try:
            b = pb.solve(wrench=w)
        except hc.SolverError:  # daqp gave no verdict (the kernel did): nothing to compare
            return
        _same_replan(pa, pb, a, b)
        verify(a, a.grasp)


# -- the backend option ----------------------------------------------------------------------
def test_backend_option_and_environment(monkeypatch):
    with pytest.raises(hc.GraspError) as info:
        hc.PlanOptions(backend="fortran")
    assert info.value.argument == "backend"
    monkeypatch.setenv(BACKEND_ENV, "numpy")
    assert not hc.PlanOptions().kernel
    assert hc.plan_forces(plate_pinch()).solver == "daqp"
    assert hc.plan_forces(plate_pinch(), backend="numba").solver == "numba"
    monkeypatch.setenv(BACKEND_ENV, "numba")
    assert hc.plan_forces(plate_pinch()).solver == "numba"
    monkeypatch.setenv(BACKEND_ENV, "gpu")
    with pytest.raises(hc.GraspError) as info:
        hc.plan_forces(plate_pinch())
    assert info.value.argument == BACKEND_ENV
    monkeypatch.setenv(BACKEND_ENV, "auto")
    assert hc.PlanOptions().kernel
    monkeypatch.delenv(BACKEND_ENV)
    assert hc.PlanOptions().kernel  # numba is installed with the test extras: "auto" takes it
    assert hc.plan_forces(plate_pinch()).solver == "numba"
    assert not hc.PlanOptions(backend="numpy").kernel
    assert hc.plan_batch(*_arrays([plate_pinch()]), f_max=20.0).options.backend == "auto"


def _arrays(gs):
    return [np.array([getattr(g, k) for g in gs]) for k in ("points", "normals", "mu", "wrench")]


def test_import_handctrl_does_not_import_numba():
    code = (
        "import sys, handctrl, handctrl.cli.main; from handctrl.cases import plate_pinch; "
        "handctrl.PlanOptions().kernel; handctrl.plan_forces(plate_pinch(), backend='numpy'); "
        "print('numba' in sys.modules)"
    )
    env = {k: v for k, v in os.environ.items() if k != BACKEND_ENV}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
