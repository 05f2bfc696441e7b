"""Planar problems (§5): the linear model and the object simulation move in the plane only, and a
flip is never called "bounded" (issue 13, item 4)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from handctrl import GraspPlan
from handctrl.errors import GraspError
from handctrl.scenario import build_scenario
from handctrl.sim import (
    Disturbance,
    linear_model,
    resolve_inputs,
    run_simulation_report,
    simulate,
    worst_translation,
)
from handctrl.sim.linear import PLANAR_DOFS


@pytest.fixture(scope="module")
def astroid() -> GraspPlan:
    """The paper's planar example (the astroid at ψ = 15°, given forces): a GraspPlan."""
    return build_scenario("paper_superellipse_planar").grasp_plan


def test_the_plan_is_planar_and_so_are_its_inputs(astroid: GraspPlan) -> None:
    assert astroid.gains is not None and astroid.gains.planar
    assert resolve_inputs(astroid).planar
    assert not resolve_inputs(astroid, planar=False).planar
    with pytest.raises(GraspError) as err:
        resolve_inputs(astroid, planar="yes")
    assert err.value.argument == "planar"


def test_shipped_planar_example_agrees_with_its_prediction(astroid: GraspPlan) -> None:
    """`handctrl simulate paper_superellipse_planar` exited 1 ("DISAGREE"): the out-of-plane
    rotation about x is unstable, but the planar problem never moves out of its plane."""
    rep = run_simulation_report(astroid)
    assert rep.linear.planar and rep.linear.eigenvalues.shape == (6,)
    assert (rep.verdict, rep.outcome, rep.agrees) == ("stable", "converged", True)
    tr = rep.trajectory
    assert np.abs(tr.positions[:, 2]).max() == 0.0
    np.testing.assert_allclose(tr.rotations[:, 2], np.broadcast_to([0, 0, 1.0], (len(tr.time), 3)))
    assert "agree" in str(rep) and "DISAGREE" not in str(rep)


def test_the_same_grasp_in_space_flips_and_that_is_divergence(astroid: GraspPlan) -> None:
    """In space the astroid turns over about x (175° in 1 s); its contact displacement stays
    small, but a flip is "diverged", never "bounded"."""
    rep = run_simulation_report(astroid, planar=False, duration=1.0)
    assert rep.verdict == "unstable" and not rep.linear.planar
    assert rep.max_rotation > np.radians(150) and rep.lost == "turned"
    assert rep.growth < 2.0  # what the old classifier looked at: it said "bounded"
    assert (rep.outcome, rep.agrees) == ("diverged", True)
    assert "turned by more than 90°" in str(rep)


def test_planar_small_motion_follows_the_reduced_linear_model(astroid: GraspPlan) -> None:
    lm = linear_model(astroid)
    idx = np.ix_(PLANAR_DOFS, PLANAR_DOFS)
    M, D, K = lm.M[idx], lm.D[idx], lm.K[idx]
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    np.testing.assert_allclose(
        np.sort_complex(np.linalg.eigvals(A)), np.sort_complex(lm.eigenvalues), rtol=1e-10
    )
    assert lm.stiffness_eigenvalues.shape == (3,)
    assert set(np.flatnonzero(lm.unstable_direction)) <= set(PLANAR_DOFS)
    eps = 1e-6
    z0 = eps * np.array([0.05, -0.02, 0.4, 0.1, 0.2, -1.0])  # (x, y, θz, vx, vy, ωz)
    d = Disturbance(
        translation=[z0[0], z0[1], 0.0],
        rotation=[0.0, 0.0, z0[2]],
        velocity=[z0[3], z0[4], 0.0],
        angular_velocity=[0.0, 0.0, z0[5]],
    )
    tr = simulate(astroid, d, 0.3, 1e-3, record_every=50)
    for t, p, R in zip(tr.time, tr.positions, tr.rotations, strict=True):
        z = expm(A * t) @ z0
        np.testing.assert_allclose(p[:2], z[:2], atol=1e-4 * np.abs(z[:2]).max() + 1e-15)
        assert p[2] == 0.0
        np.testing.assert_allclose(np.arctan2(R[1, 0], R[0, 0]), z[2], atol=1e-4 * abs(z0[2]))


def test_a_planar_run_refuses_out_of_plane_disturbances(astroid: GraspPlan) -> None:
    for kwargs, name in (
        ({"translation": [0.0, 0.0, 1e-3]}, "disturbance.translation"),
        ({"rotation": [0.01, 0.0, 0.0]}, "disturbance.rotation"),
        ({"velocity": [0.0, 0.0, 1e-3]}, "disturbance.velocity"),
        ({"angular_velocity": [0.0, 0.1, 0.0]}, "disturbance.angular_velocity"),
    ):
        with pytest.raises(GraspError) as err:
            simulate(astroid, Disturbance(**kwargs), 0.01)
        assert err.value.argument == name


def test_planar_worst_translation_lies_in_the_plane(astroid: GraspPlan) -> None:
    wt = worst_translation(astroid, kp=astroid.kp)
    assert wt.direction[2] == 0.0 and np.linalg.norm(wt.direction) == pytest.approx(1.0)
    spatial = worst_translation(astroid, kp=astroid.kp, planar=False)
    assert wt.size == pytest.approx(spatial.size)  # in-plane forces: the worst ν is in the plane
