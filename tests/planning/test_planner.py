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
