"""Prediction vs. simulation: the worst translation, the contact-stability limits of
:func:`handctrl.gain_bounds` against the nonlinear motion, and the report of ``handctrl simulate``.

Over the paper's sphere, a spatial 4-contact sphere and 24 seeded random grasps with unstable force
distributions; closed forms of the paper (eqs. 79, 80 and the §7 rotation bound)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import handctrl as hc
from handctrl.gains import gain_bounds, plan_grasp
from handctrl.shapes import SuperEllipse
from handctrl.sim import (
    Disturbance,
    contact_forces,
    run_simulation_report,
    simulate,
    worst_translation,
)
from handctrl.theory import cone_margin, rotation_matrix
from tests.sim.cases import (
    FN,
    MU,
    SEEDS,
    A,
    fibonacci_axes,
    paper_sphere,
    random_unstable,
    settle_time,
    tetra_sphere,
)

CONTACT_CASES = [("paper", 0), ("tetra", 0)] + [("random", s) for s in SEEDS]


def contact_case(kind: str, seed: int) -> tuple[hc.Grasp, np.ndarray]:
    if kind == "paper":
        return paper_sphere(np.pi / 6, 0.5)
    if kind == "tetra":
        return tetra_sphere()
    return random_unstable(seed)


@pytest.mark.parametrize(("kind", "seed"), CONTACT_CASES)
def test_translation_slips_where_the_bound_says(kind: str, seed: int) -> None:
    """k_p in the window of d = max_disturbance/2: no slip at |Δx| = d in any of several
    directions; the exact limit d* (k_pi d* = cone margin) is tight at t = 0 along the worst
    direction: 0.98 d* never slips, 1.02 d* slips at once at the limiting contact."""
    g, f = contact_case(kind, seed)
    md = gain_bounds(g, f, disturbance=1e-4).max_disturbance
    assert md > 0
    d = 0.5 * md
    gb = gain_bounds(g, f, disturbance=d)
    assert gb.feasible
    kp, kv = gb.kp, gb.kv
    T = settle_time(g, f, kp, kv)
    wt = worst_translation(g, forces=f, kp=kp)
    # the simulation's worst direction and the selector's limit are the same number
    assert gain_bounds(g, f, disturbance=wt.size).upper == pytest.approx(kp, rel=1e-9)
    rng = np.random.default_rng(seed)
    dirs = [wt.direction] + [u / np.linalg.norm(u) for u in rng.normal(size=(4, 3))]
    for u in dirs:
        traj = simulate(
            g, Disturbance(translation=d * u), T, 1e-3, forces=f, kp=kp, kv=kv, record_every=100
        )
        assert not traj.slipped, (u, traj.first_slip)
    below = simulate(
        g,
        Disturbance(translation=0.98 * wt.size * wt.direction),
        T,
        1e-3,
        forces=f,
        kp=kp,
        kv=kv,
        record_every=100,
    )
    assert not below.slipped, below.first_slip
    above = simulate(
        g,
        Disturbance(translation=1.02 * wt.size * wt.direction),
        0.01,
        1e-3,
        forces=f,
        kp=kp,
        kv=kv,
    )
    assert above.first_slip is not None
    assert above.first_slip.step == 0
    assert above.first_slip.contact == wt.contact


@pytest.mark.parametrize("seed", SEEDS[:8])
def test_any_direction_below_the_ball_bound_holds_and_above_its_ray_limit_slips(seed: int) -> None:
    """Along a random direction u the static limit s(u) (found by bisection on the forces at
    rest) is >= the ball bound d*; 0.98 d* holds over the whole run, 1.01 s(u) slips at t = 0."""
    g, f = random_unstable(seed)
    gb = gain_bounds(g, f, disturbance=0.5 * gain_bounds(g, f, disturbance=1e-4).max_disturbance)
    kp, kv = gb.kp, gb.kv
    wt = worst_translation(g, forces=f, kp=kp)
    T = settle_time(g, f, kp, kv)
    rng = np.random.default_rng(100 + seed)
    for u in rng.normal(size=(3, 3)):
        u = u / np.linalg.norm(u)

        def slips_at_rest(s: float, u: np.ndarray = u) -> bool:
            _, m = contact_forces(g, s * u[None], np.eye(3)[None], forces=f, kp=kp)
            return bool((m < -1e-9 * np.abs(f).max()).any())

        hi = wt.size
        while not slips_at_rest(hi) and hi < 1e3 * wt.size:
            hi *= 2
        if not slips_at_rest(hi):
            continue  # −u points into every cone: that ray never slips
        lo = 0.0
        for _ in range(50):
            lo, hi = (
                (lo, 0.5 * (lo + hi)) if slips_at_rest(0.5 * (lo + hi)) else (0.5 * (lo + hi), hi)
            )
        assert hi >= wt.size * (1 - 1e-9)
        ok = simulate(
            g,
            Disturbance(translation=0.98 * wt.size * u),
            T,
            1e-3,
            forces=f,
            kp=kp,
            kv=kv,
            record_every=100,
        )
        assert not ok.slipped
        bad = simulate(
            g, Disturbance(translation=1.01 * hi * u), 0.01, 1e-3, forces=f, kp=kp, kv=kv
        )
        assert bad.first_slip is not None
        assert bad.first_slip.step == 0


@pytest.mark.slow
def test_paper_sphere_translation_bounds_79_80_and_exact() -> None:
    r"""§7 with f_t = 0, ψ = π/4: at k_p = f_n/a the exact compatible radius is
    aμ/√(1+μ²) ≈ 1.96 cm (between (79)'s 1.67 cm and (80)'s 2.5 cm); below it no direction
    slips, above it the worst direction does; beyond (80) every direction slips."""
    g, f = paper_sphere()
    kp = FN / A
    exact = A * MU / np.sqrt(1 + MU**2)
    gb = gain_bounds(g, f, disturbance=1e-4)
    assert gb.max_disturbance == pytest.approx(exact, rel=1e-12)
    assert A * MU / (1 + MU) < exact < A * MU / (1 - MU)
    wt = worst_translation(g, forces=f, kp=kp)
    assert wt.size == pytest.approx(exact, rel=1e-12)
    kv = 2.0 * np.sqrt(kp * 1.0)  # critical for the translation (4 springs, 1 kg)
    dirs = fibonacci_axes(60)
    for u in dirs:
        traj = simulate(
            g,
            Disturbance(translation=0.99 * exact * u),
            1.0,
            1e-3,
            forces=f,
            kp=kp,
            kv=kv,
            record_every=100,
        )
        assert not traj.slipped
    traj = simulate(
        g, Disturbance(translation=1.01 * exact * wt.direction), 0.01, 1e-3, forces=f, kp=kp, kv=kv
    )
    assert traj.first_slip is not None
    assert traj.first_slip.step == 0
    b80 = MU * FN / (kp * (1 - MU))
    _, m = contact_forces(
        g, 1.01 * b80 * dirs, np.broadcast_to(np.eye(3), (60, 3, 3)), forces=f, kp=kp
    )
    assert (m.min(axis=1) < 0).all()  # (80): no contact-stable translation of that size


@pytest.mark.parametrize("theta", [0.05, 0.1, 0.3])
def test_paper_sphere_rotation_about_z_matches_the_closed_form(theta: float) -> None:
    r"""Rotation about the normal of the contact plane (§7, f_t = 0): contact stable iff
    k_p <= f_n (sin θ + μ cos θ) / (a (sin θ − μ(1 − cos θ))) (small θ: f_n(1 + μ/θ)/a)."""
    g, f = paper_sphere()
    limit = (
        FN * (np.sin(theta) + MU * np.cos(theta)) / (A * (np.sin(theta) - MU * (1 - np.cos(theta))))
    )
    R = rotation_matrix([0.0, 0.0, theta])[None]
    _, m_in = contact_forces(g, np.zeros((1, 3)), R, forces=f, kp=0.999 * limit)
    _, m_out = contact_forces(g, np.zeros((1, 3)), R, forces=f, kp=1.001 * limit)
    assert m_in.min() > 0 > m_out.min()
    up = gain_bounds(g, f, rotation=theta).upper  # all axes: no larger than the z limit
    assert up <= limit * (1 + 1e-9)
    assert up > 0.99 * limit
    traj = simulate(
        g,
        Disturbance(rotation=[0, 0, theta]),
        2.0,
        1e-3,
        forces=f,
        kp=0.99 * up,
        kv=5.0,
        record_every=100,
    )
    assert not traj.slipped


@pytest.mark.slow
@pytest.mark.parametrize("seed", SEEDS)
def test_rotation_slips_where_the_certified_bound_says(seed: int) -> None:
    """gain_bounds(rotation=θ).upper is certified (no axis slips at t = 0 below it) and tight:
    at 1.05 × upper the worst of 2000 axes slips, and the simulation detects it at step 0; at
    the selected gain no rotation by θ slips during the run."""
    g, f = random_unstable(seed)
    lo = gain_bounds(g, f, disturbance=1e-4).lower
    theta = next(
        t
        for t in (0.2, 0.05, 0.01, 0.002, 0.001, 5e-4, 2e-4)
        if gain_bounds(g, f, rotation=t).upper > 1.3 * lo
    )
    gb = gain_bounds(g, f, rotation=theta)
    axes = fibonacci_axes(2000)
    R = Rotation.from_rotvec(theta * axes).as_matrix()
    zero = np.zeros((len(axes), 3))
    _, m_in = contact_forces(g, zero, R, forces=f, kp=0.999 * gb.upper)
    _, m_out = contact_forces(g, zero, R, forces=f, kp=1.05 * gb.upper)
    assert m_in.min() >= 0.0
    worst = int(np.argmin(m_out.min(axis=1)))
    assert m_out[worst].min() < 0.0
    traj = simulate(
        g,
        Disturbance(rotation=theta * axes[worst]),
        0.01,
        1e-3,
        forces=f,
        kp=1.05 * gb.upper,
        kv=gb.kv,
    )
    assert traj.first_slip is not None
    assert traj.first_slip.step == 0
    T = settle_time(g, f, gb.kp, gb.kv)
    for a in axes[::250]:
        run = simulate(
            g,
            Disturbance(rotation=theta * a),
            T,
            1e-3,
            forces=f,
            kp=gb.kp,
            kv=gb.kv,
            record_every=100,
        )
        assert not run.slipped, run.first_slip


def test_zero_margin_forces_slip_under_any_disturbance() -> None:
    """Forces on the true cone (a pyramid vertex of the planner, margin 0): max_disturbance is
    0 and the simulation sees the slip at once."""
    g, _ = paper_sphere()
    c = SuperEllipse(A, A, 2).contacts(np.pi / 4, fn=FN, ft=MU * FN)  # |f_t| = μ f_n
    assert c.forces is not None
    assert np.allclose(cone_margin(c.forces, c.normals, MU), 0.0, atol=1e-12)
    traj = simulate(
        g, Disturbance(translation=[1e-5, 2e-5, 0.0]), 0.01, 1e-3, forces=c.forces, kp=100.0, kv=1.0
    )
    assert traj.slipped
    assert traj.first_slip is not None
    assert traj.first_slip.step == 0


def test_simulation_report_agrees_with_the_prediction() -> None:
    g, _ = tetra_sphere()
    plan = plan_grasp(g, disturbance=1e-3, reference=3.0)
    rep = run_simulation_report(plan)
    assert (rep.verdict, rep.outcome, rep.agrees) == ("stable", "converged", True)
    assert rep.first_slip is None
    assert "agree" in str(rep)
    lo = plan.gains.lower if plan.gains is not None else 0.0
    bad = run_simulation_report(plan, kp=0.9 * lo)
    assert (bad.verdict, bad.outcome, bad.agrees) == ("unstable", "diverged", True)


def test_an_overflowing_run_is_reported_diverged() -> None:
    g, f = paper_sphere()
    rep = run_simulation_report(
        g, Disturbance(translation=[1e-3, 0, 0]), 10.0, 0.05, forces=f, kp=1e6, kv=0.0
    )
    assert rep.outcome == "diverged"
    assert rep.verdict == "marginal"  # undamped: the linear model knows nothing of dt
    assert not rep.agrees


def test_a_soft_plans_torsions_are_part_of_the_simulated_loads():
    """A soft pinch holding a moment about its axis by the torsions alone: the simulation
    applies their couples with the weight (the object stays at rest); the grasp's wrench alone
    would spin it about that axis, which the point springs leave free."""
    p = np.array([[0.04, 0.0, 0.0], [-0.04, 0.0, 0.0]])
    g = hc.Grasp(
        p, -p / 0.04, 0.5, wrench=[0, 0, 0, 0.005, 0, 0], f_min=1.0, torsional_friction=0.01,
        mass=0.1, inertia=1e-4 * np.eye(3),
    )  # fmt: skip
    W = np.zeros((2, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = 0.012**2 * np.eye(3)
    plan = plan_grasp(g, contact_model="soft", weights=W, disturbance=1e-3)
    assert plan.ok and np.abs(plan.force_plan.torsions).sum() == pytest.approx(0.005, rel=1e-9)
    still = Disturbance(translation=np.zeros(3), rotation=np.zeros(3))
    held = run_simulation_report(plan, still, duration=0.5)
    assert held.max_rotation < 1e-9 and held.max_deviation < 1e-12
    alone = run_simulation_report(plan, still, duration=0.5, gravity=g.wrench)
    assert alone.max_rotation > 0.1  # 0.005 N·m on 1e-4 kg·m² turns it by radians in 0.5 s


def test_a_pinch_spinning_about_its_axis_is_bounded_not_converged():
    """A rotation about the axis through both contacts of a pinch moves no contact: the point
    springs leave it neutral (marginal) and the run keeps it (bounded), though the contacts come
    back; a translation alone converges."""
    p = np.array([[0.04, 0.0, 0.0], [-0.04, 0.0, 0.0]])
    g = hc.Grasp(p, -p / 0.04, 0.5, f_min=1.0, mass=0.1, inertia=1e-4 * np.eye(3))
    plan = plan_grasp(g, disturbance=1e-3)
    spin = Disturbance(translation=np.array([0.0, 1e-3, 0.0]), rotation=np.array([0.01, 0, 0]))
    rep = run_simulation_report(plan, spin, duration=1.0)
    assert rep.verdict == "marginal" and rep.outcome == "bounded" and rep.agrees
    assert rep.final_deviation < 1e-2 * rep.initial_deviation  # the contacts came back
    shift = Disturbance(translation=np.array([0.0, 1e-3, 0.0]), rotation=np.zeros(3))
    assert run_simulation_report(plan, shift, duration=1.0).outcome == "converged"
