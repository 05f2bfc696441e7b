"""Tests of batches as arrays: plan_batch equals plan_forces row by row; check() re-verifies."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import KINDS, random_grasp
from handctrl.planning.arrays import batch_inputs
from handctrl.planning.batch import plan_batch


def _batch(seed: int, count: int, n: int, kinds=KINDS):
    rng = np.random.default_rng(seed)
    grasps = [
        random_grasp(rng, n, kind=kinds[k % len(kinds)], mu=float(rng.uniform(0.2, 1.2)))
        for k in range(count)
    ]
    stack = {
        "points": np.stack([g.points for g in grasps]),
        "normals": np.stack([g.normals for g in grasps]),
        "mu": np.stack([g.mu for g in grasps]),
        "wrench": np.stack([g.wrench for g in grasps]),
        "f_max": np.stack([g.f_max for g in grasps]),
    }
    return grasps, stack


@pytest.mark.parametrize(("n", "objective"), [(4, "norm"), (3, "norm"), (5, "margin")])
def test_every_row_is_the_single_plan(n, objective):
    grasps, arrays = _batch(n, 40, n)
    batch = plan_batch(**arrays, objective=objective)
    assert len(batch) == 40 and batch.check().ok, batch.check().problems
    for i, g in enumerate(grasps):
        single = hc.plan_forces(g, objective=objective)
        assert batch.names[i] == single.status
        if single.status == "infeasible":
            assert np.all(np.isnan(batch.forces[i]))
            continue
        np.testing.assert_allclose(batch.forces[i], single.forces, rtol=1e-9, atol=0)
        assert batch.margin[i] == pytest.approx(single.report.margin, rel=1e-9, abs=1e-15)
        np.testing.assert_allclose(batch.cone_margins[i], single.cone_margins, atol=1e-12)
        assert batch.certified[i] == single.certified
    assert set(batch.counts()) == {"stable", "unstable", "infeasible", "failed"}
    assert sum(batch.counts().values()) == 40
    assert batch.plan(3).status == batch.names[3]


def _soft_batch(seed: int, count: int, n: int):
    """Grasps with gravity and a moment about x, every other one soft (γ = 5 mm, or per
    contact); the rows of the batch, γ = 0 at the hard ones."""
    rng = np.random.default_rng(seed)
    grasps = []
    for k in range(count):
        g = random_grasp(rng, n, gravity=True, mu=float(rng.uniform(0.4, 1.0)))
        if k % 2:
            gamma = 0.005 if k % 4 == 1 else rng.uniform(0.0, 0.01, n)
            moment = rng.normal(0.0, 0.01, 3)
            g = g.replace(torsional_friction=gamma, wrench=g.wrench + np.r_[0, 0, 0, moment])
        grasps.append(g)
    arrays = {
        "points": np.stack([g.points for g in grasps]),
        "normals": np.stack([g.normals for g in grasps]),
        "mu": np.stack([g.mu for g in grasps]),
        "wrench": np.stack([g.wrench for g in grasps]),
        "f_max": np.stack([g.f_max for g in grasps]),
        "torsional_friction": np.stack(
            [g.torsional_friction if g.soft else np.zeros(n) for g in grasps]
        ),
    }
    return grasps, arrays


@pytest.mark.parametrize(("n", "objective", "workers"), [(3, "norm", 1), (4, "margin", 2)])
def test_soft_rows_are_the_single_plan(n, objective, workers):
    """A batch with torsional friction: every row (soft rows on plan_forces's numpy path, the
    hard ones on the batch path) has plan_forces's status, forces, torsions and margins."""
    grasps, arrays = _soft_batch(30 + n, 24, n)
    if objective == "margin":
        arrays["f_max"] = np.full((24, n), 20.0)
        grasps = [g.replace(f_max=20.0) for g in grasps]
    batch = plan_batch(**arrays, objective=objective, workers=workers, chunk=5)
    check = batch.check()
    assert check.ok, check.problems
    assert batch.torsions is not None and batch.torsion_margins is not None
    soft = 0
    for i, g in enumerate(grasps):
        single = hc.plan_forces(g, objective=objective)
        assert batch.names[i] == single.status, i
        assert batch.grasp(i).soft == g.soft
        if single.status == "infeasible":
            assert np.all(np.isnan(batch.forces[i])) and np.all(np.isnan(batch.torsions[i]))
            continue
        np.testing.assert_allclose(batch.forces[i], single.forces, rtol=1e-9, atol=0)
        assert batch.margin[i] == pytest.approx(single.report.margin, rel=1e-9, abs=1e-15)
        assert batch.residual[i] == pytest.approx(single.residual_norm, abs=1e-12)
        if g.soft:
            soft += 1
            np.testing.assert_allclose(batch.torsions[i], single.torsions, rtol=1e-9, atol=0)
            np.testing.assert_allclose(
                batch.torsion_margins[i], single.torsion_margins, rtol=0, atol=1e-12
            )
        else:
            np.testing.assert_array_equal(batch.torsions[i], 0.0)
    assert soft >= 3  # some soft rows had forces
    assert np.any(np.abs(np.nan_to_num(batch.torsions)) > 1e-6)  # and carried torsions
    # the hard rows are the hard batch's, bit for bit
    hard = ~batch.inputs.soft
    alone = plan_batch(**{k: v[hard] for k, v in arrays.items() if k != "torsional_friction"},
                       objective=objective)  # fmt: skip
    np.testing.assert_array_equal(np.nan_to_num(batch.forces[hard]), np.nan_to_num(alone.forces))
    assert alone.torsions is None


def test_check_sees_a_torsion_beyond_its_limit_or_missing():
    _, arrays = _soft_batch(5, 16, 3)
    batch = plan_batch(**arrays)
    assert batch.check().ok
    rows = np.flatnonzero((batch.status <= 1) & batch.inputs.soft)
    assert rows.size
    tau = np.array(batch.torsions)
    fn = np.einsum("ij,ij->i", batch.forces[rows[0]], batch.inputs.normals[rows[0]])
    tau[rows[0]] = 2.0 * batch.inputs.torsional_friction[rows[0]] * fn + 1e-3
    check = dataclasses.replace(batch, torsions=tau).check()
    assert not check.ok and check.bad[rows[0]]
    assert any("torsion beyond its limit" in p for p in check.problems)
    assert any("equilibrium" in p for p in check.problems)  # the couples no longer balance
    assert not dataclasses.replace(batch, torsions=None).check().ok


def test_the_stability_certificate_holds_for_every_stable_row():
    _, arrays = _batch(11, 120, 4, kinds=("tripod", "concave"))
    batch = plan_batch(**arrays)
    stable = batch.status == 0
    assert stable.sum() >= 20
    check = batch.check()
    assert check.ok
    # from scratch: λ_min of sym K by LAPACK, and the L-S-V conditions (14–16)
    for i in np.flatnonzero(stable):
        L, S, V = hc.lsv(batch.inputs.points[i], batch.forces[i])
        sigma = np.sum(
            np.linalg.norm(batch.inputs.points[i], axis=1) * np.linalg.norm(batch.forces[i], axis=1)
        )
        tol = 1e-8 * sigma
        assert L >= -tol and L * L + S >= -tol * sigma and L * S - V >= -tol * sigma**2
        assert check.least_eigenvalue[i] >= -tol


def test_check_finds_what_is_wrong():
    _, arrays = _batch(2, 30, 4, kinds=("tripod",))
    batch = plan_batch(**arrays)
    assert batch.check().ok
    forces = np.array(batch.forces)
    forces[0] *= 1.5
    bad = dataclasses.replace(batch, forces=forces)
    check = bad.check()
    assert not check.ok and check.bad[0] and not check.bad[1:].any()
    assert any("equilibrium" in p for p in check.problems)
    status = np.array(batch.status)
    status[np.flatnonzero(batch.status == 1)[:1]] = 0  # claim an unstable row stable
    claimed = dataclasses.replace(batch, status=status)
    if (batch.status == 1).any():
        assert any("claimed stable" in p for p in claimed.check().problems)


def test_the_empty_batch_and_broadcast_inputs():
    g = hc.cases.plate_pinch()
    one = plan_batch(g.points[None], g.normals[None], 0.8, g.wrench, f_max=20.0)
    assert one.names[0] == hc.plan_forces(g).status
    empty = plan_batch(np.zeros((0, 4, 3)), np.zeros((0, 4, 3)), 0.5)
    assert len(empty) == 0 and empty.check().ok and empty.forces.shape == (0, 4, 3)


@pytest.mark.parametrize(
    ("change", "argument"),
    [
        ({"points": np.zeros((2, 4, 2))}, "points"),
        ({"points": [[[0, 0, 0]], [[0, 0]]]}, "points"),
        ({"normals": np.ones((2, 4, 3))}, "normals"),
        ({"normals": np.zeros((2, 3, 3))}, "normals"),
        ({"mu": -1.0}, "mu"),
        ({"mu": np.full((2, 5), 0.5)}, "mu"),
        ({"mu": "0.5"}, "mu"),
        ({"mu": 0.5 + 1j}, "mu"),
        ({"wrench": np.zeros(5)}, "wrench"),
        ({"wrench": [np.inf] * 6}, "wrench"),
        ({"f_min": 2.0, "f_max": 1.0}, "f_max"),
        ({"f_max": np.nan}, "f_max"),
        ({"torsional_friction": -0.01}, "torsional_friction"),
        ({"torsional_friction": np.full((2, 3), 0.01)}, "torsional_friction"),
    ],
)
def test_bad_batch_inputs_name_the_argument(change, argument):
    p = np.tile(hc.cases.plate_pinch().points, (2, 1, 1))
    base = {"points": p, "normals": np.tile(hc.cases.plate_pinch().normals, (2, 1, 1)), "mu": 0.5}
    base.update(change)
    with pytest.raises(hc.GraspError) as info:
        batch_inputs(**base)
    assert info.value.argument == argument
