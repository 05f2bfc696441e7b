"""Tests of the force planner (both objectives, one cut loop) against an independent convex
reference (cvxpy + Clarabel, exact cones and LMI: ``benchmarks/reference.py``)."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

import handctrl as hc
from benchmarks.reference import reference_margin
from handctrl import ForcePlanner, Grasp, plan_forces
from handctrl.cases import F_MAX, paper_sphere, paper_superellipse, plate_pinch, random_grasp

CASES = [
    (kind, n, gravity, mu)
    for kind in ("sphere", "box", "plate", "tripod", "concave")
    for n, gravity, mu in (
        (3, True, 0.5),
        (4, False, 0.2),
        (5, True, 1.2),
        (6, True, 0.8),
        (8, False, 0.4),
        (4, True, 1.0),
    )
]


@pytest.mark.parametrize(("kind", "n", "gravity", "mu"), CASES)
def test_planner_agrees_with_convex_reference(kind, n, gravity, mu, check_plan):
    rng = np.random.default_rng(zlib.crc32(f"{kind}{n}{gravity}{mu}".encode()))
    for _ in range(4):
        g = random_grasp(rng, n, gravity=gravity, mu=mu, kind=kind)
        plan = plan_forces(g)
        check_plan(plan, g)
        inner_status, inner_t = reference_margin(
            g, mu_scale=np.cos(np.pi / 8)
        )  # inside our pyramid
        outer_status, outer_t = reference_margin(g)  # the true cones
        scale = 0.05 * F_MAX
        if outer_status == "infeasible":
            assert plan.status == "infeasible"
        if inner_status == "solved":
            assert plan.status != "infeasible"
            if inner_t > 1e-5 * scale:  # clearly stable inside the pyramid
                assert plan.status == "stable"
        if outer_status == "solved" and outer_t < -1e-5 * scale:  # clearly no stable forces
            assert plan.status != "stable"
        if plan.status == "stable":
            assert outer_t >= -1e-6 * scale


def test_max_margin_objective_matches_reference(check_plan):
    rng = np.random.default_rng(3)
    found = 0
    for _ in range(30):
        g = random_grasp(rng, 4, gravity=True, mu=1.0, kind="concave")
        plan = plan_forces(g, objective="margin")
        check_plan(plan, g)
        _, inner_t = reference_margin(g, mu_scale=np.cos(np.pi / 8))
        _, outer_t = reference_margin(g)
        if plan.status == "infeasible":
            continue
        found += 1
        # the pyramid lies between the inscribed and the true cone
        assert inner_t - 1e-6 <= plan.report.margin <= outer_t + 1e-6
    assert found >= 10


def test_margin_target_is_met_exactly():
    rng = np.random.default_rng(5)
    for _ in range(10):
        g = random_grasp(rng, 5, gravity=True, mu=1.0, kind="concave")
        best = plan_forces(g, objective="margin")
        if best.status != "stable" or best.report.margin <= 0:
            continue
        target = 0.5 * best.report.margin
        plan = plan_forces(g, margin=target)
        assert plan.status == "stable"
        assert plan.report.margin >= target  # the cuts aim above the target: no tolerance
        too_much = plan_forces(g, margin=2.0 * best.report.margin)
        assert too_much.status == "unstable"


def test_sphere_has_no_stable_distribution():
    rng = np.random.default_rng(11)
    for _ in range(10):
        g = random_grasp(rng, 4, gravity=True, mu=1.2, kind="sphere")
        plan = plan_forces(g)
        assert plan.status in ("unstable", "infeasible")
        if plan.status == "unstable":
            assert plan.report.margin < 0 and "gain" in plan.message


def test_replanning_matches_a_fresh_plan_and_keeps_cuts():
    rng = np.random.default_rng(7)
    g = None
    for _ in range(50):
        g = random_grasp(rng, 5, gravity=True, mu=1.0, kind="concave")
        if plan_forces(g).status == "stable":
            break
    assert g is not None
    planner = ForcePlanner(g)
    exact = ForcePlanner(g, cut_aim=1e-12, max_cuts=500)  # converged far below the default aim
    first = planner.solve()
    kept = planner.cuts
    for k in range(20):
        w = g.wrench * (1.0 + 0.2 * np.sin(k)) + np.r_[0.1 * np.cos(k), 0, 0, 0, 0, 0]
        warm = planner.solve(wrench=w)
        fresh = plan_forces(g.replace(wrench=w))
        assert warm.status == fresh.status == "stable"
        assert warm.iterations <= fresh.iterations
        # Both are certified stable; they differ only by the cut loop's approximation of the
        # LMI, which shrinks with the cut aim: the objective agrees closely, forces to ~1e-2.
        best = exact.solve(wrench=w)
        for plan in (warm, fresh):
            assert 0.5 * np.sum(plan.forces**2) == pytest.approx(
                0.5 * np.sum(best.forces**2), rel=1e-4
            )
            np.testing.assert_allclose(plan.forces, best.forces, atol=2e-2)
        np.testing.assert_allclose(exact.solve(wrench=w).forces, best.forces, atol=1e-6)
    assert planner.cuts >= kept and first.status == "stable"
    # moving the points invalidates the cuts
    planner.solve(g.replace(points=g.points * 1.01))
    assert planner.cuts <= kept + 60


def test_planar_superellipse_stability_row():
    # square-ish concave plate: points in the xy plane, stability is L >= margin only
    p = np.array([[0.03, 0.01, 0], [-0.03, 0.01, 0], [-0.03, -0.01, 0], [0.03, -0.01, 0]])
    t = np.array([[1.0, -3.0, 0], [-1.0, -3.0, 0], [-1.0, 3.0, 0], [1.0, 3.0, 0]])
    nrm = t / np.linalg.norm(t, axis=1, keepdims=True)
    g = Grasp(p, nrm, 1.0, f_max=F_MAX)
    plan = plan_forces(g, planar=True)
    assert plan.planar and plan.report.planar
    assert (plan.status == "stable") == (-1e-9 * plan.report.scale <= plan.report.L)


def _eq56_interval(a, b, m, psi):
    """The f_t/f_n with L > 0 for the symmetric placement (eq. 56, the safe reading of docs/design.md)."""
    c, s = np.cos(psi), np.sin(psi)
    D = a**2 * c ** (4 / m) * s**2 - b**2 * s ** (4 / m) * c**2
    t = a * b * c ** (2 / m) * s ** (2 / m) / D
    return (t, np.inf) if D > 0 else (-np.inf, t)


@pytest.mark.parametrize("m", [0.5, 2 / 3, 0.8])
def test_concave_superellipse_stable_where_eq56_allows(m):
    mu = 0.8
    inner = mu * np.cos(np.pi / 8)  # the inscribed circle of the planner's pyramid
    found = 0
    for psi in np.linspace(0.05, np.pi / 2 - 0.05, 25):
        c = paper_superellipse(psi, m=m, fn=None, ft=None)
        g = Grasp(c.points, c.normals, mu, f_max=F_MAX)
        plan = plan_forces(g, planar=True, reference=1.0)
        lo, hi = _eq56_interval(0.05, 0.05, m, psi)
        if max(lo, -inner) < min(hi, inner) - 1e-6:  # a stable symmetric distribution exists
            assert plan.status == "stable", psi
            found += 1
        if plan.status == "stable":  # L >= 0 within the documented tolerance
            assert plan.report.L >= -plan.report.tol * plan.report.scale
    assert found >= 3


@pytest.mark.parametrize("psi", [0.2, 0.5, 0.8, 1.1, 1.4])
def test_paper_sphere_is_unstable_for_every_friction(psi):
    c = paper_sphere(psi)
    for mu in (0.2, 1.0, 3.0):
        plan = plan_forces(Grasp(c.points, c.normals, mu, f_max=F_MAX), planar=True, reference=1.0)
        assert plan.status == "unstable"
        assert plan.report.L == pytest.approx(-0.1 * plan.normal_forces.sum())  # L = −a Σ f_n


def test_cone_margin_keeps_forces_inside_their_cones():
    rng = np.random.default_rng(31)
    checked = 0
    for _ in range(20):
        g = random_grasp(rng, 4, gravity=True, mu=1.0, kind="sphere")
        plain = plan_forces(g, reference=2.0)
        if plain.status == "infeasible":
            continue
        delta = 0.2  # [N]
        plan = plan_forces(g, reference=2.0, cone_margin=delta)
        if plan.status == "infeasible":
            assert plan.binding == ("cone_margin",)
            continue
        assert np.all(plan.cone_margins >= delta - 1e-9)
        assert plan.check().ok
        # the translational contact-stability bound grows with the margin (k_p d <= margin)
        gb = hc.gain_bounds(g, plan.forces, disturbance=1e-3)
        assert gb.upper >= delta / 1e-3 * (1 - 1e-9)
        checked += 1
    assert checked >= 5
    with pytest.raises(hc.GraspError, match="cone_margin"):
        plan_forces(g, cone_margin=-0.1)


def test_margin_objective_replans_warm_and_keeps_its_cuts():
    g = plate_pinch()
    planner = ForcePlanner(g, objective="margin")
    first = planner.solve()
    assert first.status == "stable" and first.converged and first.cuts > 0
    kept = planner.cuts
    assert first.cuts <= kept <= 4 * first.cuts  # each cut round adds a fan of up to 4 rows
    again = planner.solve(wrench=g.wrench * 1.05)
    fresh = plan_forces(g.replace(wrench=g.wrench * 1.05), objective="margin")
    assert again.cuts < first.cuts  # the kept cuts still hold: fewer new ones
    assert again.report.margin == pytest.approx(fresh.report.margin, rel=1e-4)
    # the norm objective of the same planner has its own QP and its own cuts
    norm = planner.solve(objective="norm")
    assert norm.status == "stable" and norm.margin_target == 0.0
    assert planner.solve(objective="margin").report.margin == pytest.approx(
        again.report.margin, rel=1e-4
    )
    planner.reset_cuts()
    assert planner.cuts == 0
    assert planner.solve().report.margin == pytest.approx(fresh.report.margin, rel=1e-4)


@pytest.mark.parametrize("objective", ["norm", "margin"])
def test_both_objectives_stop_at_max_cuts(objective):
    g = plate_pinch()  # needs several cuts for either objective
    plan = plan_forces(g, objective=objective, max_cuts=1)
    assert plan.cuts <= (2 if objective == "margin" else 1)  # "margin": the outer bound's loop
    assert not plan.converged
    assert "cut loop stopped after 1 cuts" in plan.message
    full = plan_forces(g, objective=objective)
    assert full.converged and full.cuts > 1 and full.status == "stable"


def test_margin_objective_is_the_most_stable():
    g = plate_pinch()
    best = plan_forces(g, objective="margin")
    assert best.status == "stable" and best.margin_target == 0.0
    assert "most stable" in best.message
    # λ_min in the true cones lies between the pyramid's best and the outer bound
    assert best.margin_bound is not None and best.margin_bound >= best.report.margin
    _, exact = reference_margin(g)  # the true cones (cvxpy + Clarabel)
    assert best.report.margin - 1e-9 <= exact <= best.margin_bound + 1e-9
    # no distribution asked for more stiffness than the bound is stable; a little less is
    assert plan_forces(g, margin=1.01 * best.margin_bound).status == "unstable"
    assert plan_forces(g, margin=0.99 * best.report.margin).status == "stable"
    # planar: the trace row L >= t is exact
    c = paper_superellipse(fn=None, ft=None)
    planar = plan_forces(c.grasp(0.6, f_max=F_MAX), objective="margin", planar=True)
    assert planar.cuts == 0 and planar.status == "stable" and planar.report.L > 0


def test_stability_off_gives_the_least_norm_forces():
    g = plate_pinch()
    loose = plan_forces(g, stability=False)
    tight = plan_forces(g)
    assert loose.cuts == 0 and loose.iterations == 1
    assert np.sum(loose.forces**2) <= np.sum(tight.forces**2)
    if loose.status == "unstable":
        assert "not enforced" in loose.message


def test_unknown_grasp_type():
    with pytest.raises(hc.GraspError, match="grasp"):
        ForcePlanner("not a grasp")  # type: ignore[arg-type]


def test_an_infeasible_warm_replan_leaves_the_diagnosis_for_later(monkeypatch):
    # issue 13: the diagnosis (bisections, ~10 ms) ran on every infeasible re-plan
    from handctrl.planning import result

    calls = []
    real = result.diagnose
    monkeypatch.setattr(result, "diagnose", lambda *a: calls.append(a) or real(*a))
    el = np.deg2rad(60.0)
    az = np.deg2rad([0.0, 120.0, 240.0])
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.full(3, np.sin(el))], 1)
    g = Grasp.with_gravity(0.05 * d, -d, 0.1, 1.0)
    planner = ForcePlanner(g)
    plans = [planner.solve(wrench=g.wrench * (1.0 + 0.01 * k)) for k in range(20)]
    assert all(p.status == "infeasible" for p in plans) and calls == []
    assert "diagnosis" not in vars(plans[-1])
    assert plans[-1].binding == ("friction",) and len(calls) == 1  # computed on access ...
    assert "μ ≥" in plans[-1].message and len(calls) == 1  # ... once
    assert plans[-1].diagnosis is not None and plans[-1].diagnosis.required_mu is not None


def test_the_cone_margin_follows_a_grasp_of_another_size():
    # issue 13: the margin was dropped when the planner got a grasp of another size
    planner = ForcePlanner(plate_pinch(4), cone_margin=0.05)
    five = planner.solve(plate_pinch(5))
    assert five.grasp.n == 5 and np.all(five.cone_margins >= 0.05 - 1e-9)
    np.testing.assert_array_equal(five.cone_margin_target, 0.05)
    four = planner.solve(plate_pinch(4))
    assert np.all(four.cone_margins >= 0.05 - 1e-9)
    per_contact = ForcePlanner(plate_pinch(4), cone_margin=[0.05] * 4)
    with pytest.raises(hc.GraspError) as info:
        per_contact.solve(plate_pinch(5))
    assert info.value.argument == "cone_margin"


def test_a_bad_wrench_is_refused_and_the_planner_keeps_its_own():
    g = plate_pinch()
    planner = ForcePlanner(g)
    before = planner.solve()
    for bad in ([1e200, 0, 0, 0, 0, 0], [np.nan] * 6, [1, 2, 3], "heavy", [1 + 1j] * 6):
        with pytest.raises(hc.GraspError) as info:
            planner.solve(wrench=bad)
        assert info.value.argument == "wrench"
    np.testing.assert_array_equal(planner.grasp.wrench, g.wrench)
    after = planner.solve()
    assert after.status == before.status
    np.testing.assert_allclose(after.forces, before.forces, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"cut_capacity": -5}, "cut_capacity"),
        ({"cut_capacity": 2.5}, "cut_capacity"),
        ({"max_cuts": 0}, "max_cuts"),
        ({"facets": 2}, "facets"),
        ({"stability": "no"}, "stability"),
        ({"margin": np.inf}, "margin"),
        ({"cut_aim": -1.0}, "cut_aim"),
    ],
)
def test_bad_planner_options_name_the_argument(kwargs, argument):
    with pytest.raises(hc.GraspError) as info:
        ForcePlanner(plate_pinch(), **kwargs)
    assert info.value.argument == argument


def test_plan_forces_does_not_depend_on_what_was_planned_before():
    rng = np.random.default_rng(8)
    grasps = [random_grasp(rng, 4, kind="tripod") for _ in range(6)]
    first = [plan_forces(g) for g in grasps]
    again = [plan_forces(g) for g in reversed(grasps)][::-1]
    for a, b, g in zip(first, again, grasps, strict=True):
        assert a.status == b.status
        np.testing.assert_array_equal(a.forces, b.forces)  # bit for bit
        fresh = ForcePlanner(g, backend="numpy").solve()  # a new planner: the numpy path,
        np.testing.assert_array_equal(fresh.forces, plan_forces(g, backend="numpy").forces)
        # bit for bit; with the compiled stiffness data of its iterates, within the tolerance
        warm = ForcePlanner(g).solve()
        top = np.abs(fresh.forces).max()
        np.testing.assert_allclose(warm.forces, fresh.forces, rtol=0, atol=1e-9 * top)
        assert warm.status == fresh.status
        scale = np.abs(
            a.forces
        ).max()  # a is the compiled kernel's with $HANDCTRL_PLAN_BACKEND=numba
        np.testing.assert_allclose(fresh.forces, a.forces, rtol=0, atol=1e-9 * scale)


# -- soft contacts (torsional friction) ------------------------------------------------------
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

from handctrl.planning.options import BACKEND_ENV  # noqa: E402

RADIUS = 0.04  # [m] the ball of the pinch


def pinch(moment: float, gamma: float | None, **kw):
    """Two fingers squeezing a ball along x, and a moment about that (grasp) axis [N·m]."""
    p = np.array([[RADIUS, 0.0, 0.0], [-RADIUS, 0.0, 0.0]])
    return Grasp(
        p, -p / RADIUS, 0.5, wrench=[0, 0, 0, moment, 0, 0], f_min=1.0, torsional_friction=gamma,
        **kw,
    )  # fmt: skip


def _check_soft(plan, g):
    """Equilibrium with the couples, every force in its cone and every torsion in its limit."""
    tau, f = plan.torsions, plan.forces
    fn = np.einsum("ij,ij->i", f, g.normals)
    residual = g.equilibrium_residual(f, tau)
    np.testing.assert_allclose(plan.residual, residual, atol=1e-12)
    scale = np.abs(f).sum() + np.abs(tau).sum() / RADIUS + np.abs(g.wrench).sum() / RADIUS
    assert np.abs(residual).max() <= 1e-12 * max(scale, 1.0)
    assert np.all(np.abs(tau) <= g.torsional_friction * fn + 1e-12 * scale * RADIUS)
    assert np.all(hc.cone_margin(f, g.normals, g.mu) >= -1e-12 * scale)
    np.testing.assert_allclose(
        plan.torsion_margins, g.torsional_friction * fn - np.abs(tau), atol=1e-15
    )
    assert plan.check().ok, plan.check().problems


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_soft_pinch_resists_a_moment_about_its_axis(backend, monkeypatch):
    """Hard point contacts cannot exert a moment about the line through them; soft ones can,
    with |τ_i| <= γ f_n,i, on either backend (soft grasps go to the numpy path)."""
    monkeypatch.setenv(BACKEND_ENV, backend)
    hard = plan_forces(pinch(0.01, None))
    assert hard.status == "infeasible" and hard.binding == ("wrench",)
    assert hard.torsions is None and hard.torsion_margins is None
    g = pinch(0.01, 0.01)
    soft = plan_forces(g)
    assert soft.feasible and soft.solver == "daqp"  # never the compiled kernel
    _check_soft(soft, g)
    assert soft.residual_norm <= 1e-12
    moment = g.torsion_matrix @ soft.torsions
    np.testing.assert_allclose(moment[3:], [-0.01, 0, 0], atol=1e-12)  # the couples balance it
    # the planner path with a ForcePlanner gives the same plan
    again = ForcePlanner(g).solve()
    np.testing.assert_allclose(again.forces, soft.forces, atol=1e-12)
    np.testing.assert_allclose(again.torsions, soft.torsions, atol=1e-12)


def test_soft_planner_reloads_gamma_and_the_moment():
    """A warm ForcePlanner takes a new wrench and a new γ on the same points (rows reloaded)."""
    planner = ForcePlanner(pinch(0.01, 0.01))
    first = planner.solve()
    assert first.feasible
    smaller = planner.solve(pinch(0.01, 0.004))  # γ f_min = 0.004 < the moment's 0.005 share
    assert smaller.feasible
    _check_soft(smaller, pinch(0.01, 0.004))
    assert np.all(smaller.normal_forces >= 0.01 / 2 / 0.004 - 1e-9)  # squeezes harder
    bigger = planner.solve(wrench=[0, 0, 0, 0.03, 0, 0])
    _check_soft(bigger, planner.grasp)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_torsion_limit_binds_when_the_moment_grows(backend, monkeypatch):
    """With f_max the couples are at most 2 γ f_max: beyond it the torsion limit binds, and the
    diagnosis gives the least γ (= moment / (2 f_max)) alongside the least f_max."""
    monkeypatch.setenv(BACKEND_ENV, backend)
    gamma, f_max = 0.005, 4.0
    ok = plan_forces(pinch(2 * gamma * f_max * 0.99, gamma, f_max=f_max))
    assert ok.feasible
    assert ok.torsion_margins.min() <= 1e-9  # at the limit: f_n up to f_max
    plan = plan_forces(pinch(0.08, gamma, f_max=f_max))
    assert plan.status == "infeasible"
    assert "torsion" in plan.binding and "f_max" in plan.binding
    assert plan.required_torsional_friction == pytest.approx(0.08 / (2 * f_max), rel=1e-3)
    assert plan.required_f_max == pytest.approx(0.08 / (2 * gamma), rel=1e-3)
    assert "torsional friction too low" in plan.message
    assert plan.diagnosis.torsions is not None and plan.torsions is not None
    with pytest.raises(hc.InfeasibleGraspError):
        plan_forces(pinch(0.08, gamma, f_max=f_max), strict=True)


@pytest.mark.parametrize("backend", ["numba", "numpy"])
def test_hard_problem_unchanged_by_zero_torsional_friction(backend, monkeypatch):
    """γ = 0 is the hard problem itself: the same plan, bit for bit, on the same backend."""
    monkeypatch.setenv(BACKEND_ENV, backend)
    rng = np.random.default_rng(14)
    for _ in range(10):
        g = random_grasp(rng, 4, gravity=True, mu=0.8)
        a = plan_forces(g)
        b = plan_forces(g.replace(torsional_friction=0.0))
        assert a.status == b.status and a.solver == b.solver
        np.testing.assert_array_equal(a.forces, b.forces)
        assert b.torsions is None


def test_soft_grasp_with_no_moment_plans_the_hard_forces():
    """Without a moment about the grasp axis the torsions are zero and the forces are the hard
    plan's (the |τ|²/R² term of the objective vanishes at τ = 0)."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        g = random_grasp(rng, 3, gravity=True, mu=0.8)
        hard = plan_forces(g, backend="numpy")
        if not hard.feasible:
            continue
        soft = plan_forces(g.replace(torsional_friction=1e-4), backend="numpy")
        assert soft.feasible
        # the soft problem is a relaxation: its objective is at most the hard one's
        ref = (
            np.sum(soft.forces**2)
            + np.sum(soft.torsions**2) / np.max(np.linalg.norm(g.points, axis=1)) ** 2
        )
        assert ref <= np.sum(hard.forces**2) * (1 + 1e-9)


def test_soft_margin_objective_and_stability_certificate():
    """objective='margin' and the stability cuts work with torsion variables: the most stable
    soft plan is admissible, below its bound, and a stable soft plan meets its margin."""
    rng = np.random.default_rng(5)
    stable_seen = 0
    for _ in range(20):
        g = random_grasp(rng, 4, gravity=True, mu=0.8, kind="tripod").replace(f_max=20.0)
        soft = g.replace(torsional_friction=0.01)
        best = plan_forces(soft, objective="margin")
        hard = plan_forces(g, objective="margin")
        if not best.feasible:
            continue
        assert best.check().ok, best.check().problems
        assert best.report.margin <= best.margin_bound + 1e-9
        assert best.report.margin >= hard.report.margin - 1e-6  # soft contacts relax the problem
        if best.report.margin > 1e-3:
            target = 0.5 * best.report.margin
            plan = plan_forces(soft, margin=target)
            assert plan.status == "stable"
            assert plan.report.margin >= target - 1e-9 * plan.report.scale
            assert plan.check().ok
            stable_seen += 1
    assert stable_seen >= 3


def moments(g, plan):
    """Σ ρ_i × f_i of a plan's forces [N·m]."""
    return np.cross(g.points, plan.forces).sum(axis=0)


def _potential(points, forces, couple, theta):
    """U(θ) of forces fixed in space at points turned by R(θ) = exp(Ω(θ)), and of constant
    couples c (work c·θ): the point model's potential with the soft contacts' couples."""
    R = Rotation.from_rotvec(theta).as_matrix()  # exp(Ω(θ)), independent of handctrl
    moved = points @ R.T - points
    return -np.sum(forces * moved) - couple @ theta


@pytest.mark.parametrize("moment", [0.0, 0.004, 0.01])
def test_constant_couples_add_nothing_to_the_stiffness(moment):
    """The soft plan's stiffness under the point model (forces fixed in space) is that of its
    forces alone: the finite-difference Hessian of U (couples' work included) equals sym K(f),
    and the point model's gain window with the torsions equals the one without."""
    g = pinch(moment, 0.01)
    plan = plan_forces(g)
    assert plan.feasible
    couple = (g.torsion_matrix @ plan.torsions)[3:] + g.wrench[3:]  # couples and load moment
    h = 1e-4
    H = np.zeros((3, 3))
    eye = np.eye(3)
    for a in range(3):
        for b in range(3):
            H[a, b] = (
                _potential(g.points, plan.forces, couple, h * (eye[a] + eye[b]))
                - _potential(g.points, plan.forces, couple, h * (eye[a] - eye[b]))
                - _potential(g.points, plan.forces, couple, h * (eye[b] - eye[a]))
                + _potential(g.points, plan.forces, couple, -h * (eye[a] + eye[b]))
            ) / (4 * h * h)
    K = hc.stiffness_tensor(g.points, plan.forces)
    sym_k = 0.5 * (K + K.T)
    scale = np.abs(sym_k).max()
    np.testing.assert_allclose(H, sym_k, atol=1e-6 * scale)
    np.testing.assert_allclose(
        np.sort(np.linalg.eigvalsh(H)), plan.report.eigenvalues, atol=1e-6 * scale
    )
    # the gradient of U at 0 is the moment balance with the couples: zero at equilibrium
    grad = np.array(
        [
            (
                _potential(g.points, plan.forces, couple, h * e)
                - _potential(g.points, plan.forces, couple, -h * e)
            )
            / (2 * h)
            for e in eye
        ]
    )
    np.testing.assert_allclose(grad, -(couple + moments(g, plan)), atol=1e-12)
    np.testing.assert_allclose(grad, 0.0, atol=1e-9)
    with_tau = hc.gain_bounds(g, plan.forces, disturbance=1e-3, torsions=plan.torsions)
    without = hc.gain_bounds(g.replace(wrench=np.zeros(6)), plan.forces, disturbance=1e-3)
    assert with_tau.lower == without.lower and with_tau.upper == without.upper
    assert with_tau.in_equilibrium  # the couples balance the moment


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**31),
    n=st.integers(2, 5),
    gamma=st.floats(1e-4, 0.05),
    moment=st.floats(-0.2, 0.2),
)
def test_every_soft_plan_is_in_its_cones_and_torsion_limits(seed, n, gamma, moment):
    rng = np.random.default_rng(seed)
    g = random_grasp(rng, n, gravity=True, mu=0.6)
    axis = rng.normal(size=3)
    w = g.wrench + np.concatenate([np.zeros(3), moment * axis / np.linalg.norm(axis)])
    soft = g.replace(torsional_friction=gamma, wrench=w)
    plan = plan_forces(soft)
    if not plan.feasible:
        assert plan.binding
        return
    tau, f = plan.torsions, plan.forces
    fn = np.einsum("ij,ij->i", f, soft.normals)
    top = max(float(np.abs(f).max()), 1e-12)
    assert np.all(np.abs(tau) <= gamma * fn + 1e-9 * top * gamma)
    assert np.all(hc.cone_margin(f, soft.normals, soft.mu) >= -1e-9 * top)
    assert plan.residual_norm <= 1e-8
    assert plan.check().ok, plan.check().problems
