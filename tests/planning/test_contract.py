"""The contract of the planning API, property-based (issue 13, "Keep them gone"): for generated
valid and invalid inputs — shapes, NaN/inf, huge and tiny magnitudes, complex numbers, strings,
ragged lists, 0/1/50 contacts, non-unit normals — the outcome is either a result that passes
its own check() AND independent numpy checks (equilibrium residual, true-cone margins, λ_min of
sym K by LAPACK), or a GraspError naming the argument. A short seeded run is in CI; the long one
is ``pytest -m fuzz``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import handctrl as hc
from handctrl.cases import plate_pinch
from handctrl.planning.batch import plan_batch

CI = settings(
    max_examples=40,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
FUZZ = settings(
    max_examples=1500,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

SCALES = st.sampled_from([1e-12, 1e-6, 1e-3, 1.0, 1e3, 1e6])


@st.composite
def geometries(draw, n=None):
    """Valid points (n, 3) and unit inward-ish normals at one length scale."""
    n = draw(st.sampled_from([1, 2, 3, 4, 5, 6, 50])) if n is None else n
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    scale = draw(SCALES)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    kind = draw(st.sampled_from(["sphere", "plane", "line", "concave"]))
    p = scale * d
    if kind == "plane":
        p[:, 2] = 0.0
    elif kind == "line":
        p = scale * np.outer(rng.uniform(-1, 1, n), [1.0, 0.0, 0.0])
    nrm = -d
    if kind == "concave":
        nrm = nrm + 0.8 * rng.normal(size=(n, 3))
        nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return p, nrm, rng


@st.composite
def problems(draw):
    """A valid Grasp and planner options."""
    p, nrm, rng = draw(geometries())
    n = p.shape[0]
    force = draw(SCALES)
    mu = rng.uniform(0.0, 1.5, size=n) if draw(st.booleans()) else float(rng.uniform(0, 1.5))
    moment = force * np.abs(p).max()
    wrench = np.concatenate([force * rng.normal(size=3), moment * rng.normal(size=3)])
    if draw(st.booleans()) or moment > 1e9:
        wrench[3:] = 0.0
    f_min = draw(st.sampled_from([0.0, 0.1 * force, force]))
    f_max = draw(st.sampled_from([np.inf, 20.0 * force, 2.0 * force]))
    g = hc.Grasp(p, nrm, mu, wrench=wrench, f_min=f_min, f_max=f_max)
    opts = {
        "stability": draw(st.booleans()),
        "objective": draw(st.sampled_from(["norm", "norm", "margin"])),
        "cone_margin": draw(st.sampled_from([0.0, 0.01 * force])),
        "facets": draw(st.sampled_from([3, 8])),
    }
    if opts["objective"] == "margin" and not np.isfinite(f_max):
        opts["f_max"] = 20.0 * force
    return g, opts


def verify(plan: hc.ForcePlan, g: hc.Grasp) -> None:
    """The plan's own check, and independent numpy checks of what it claims."""
    assert plan.status in ("stable", "unstable", "infeasible")
    if plan.status == "infeasible":
        assert plan.binding and plan.message.startswith("infeasible")
        return
    assert plan.check().ok, plan.check().problems
    f = plan.forces
    assert np.all(np.isfinite(f))
    R = max(np.linalg.norm(g.points, axis=1).max(), 1e-12)
    rf = f.sum(0) + g.wrench[:3]
    rm = np.cross(g.points, f).sum(0) + g.wrench[3:]
    load = np.linalg.norm(f, axis=1).sum() + np.linalg.norm(g.wrench[:3])
    load += np.linalg.norm(g.wrench[3:]) / R
    assert np.hypot(np.linalg.norm(rf), np.linalg.norm(rm) / R) <= 1e-8 * max(load, 1e-300)
    fn = np.einsum("ij,ij->i", f, g.normals)
    ft = np.linalg.norm(f - fn[:, None] * g.normals, axis=1)
    big = max(np.abs(f).max(), 1e-300)
    assert np.all(g.mu * fn - ft >= -1e-9 * big * np.sqrt(1 + g.mu**2))  # true cones (eq. 46)
    assert np.all(fn >= g.f_min - 1e-9 * big) and np.all(fn <= g.f_max + 1e-9 * big)
    if plan.status == "stable" and not plan.planar:
        M = g.points.T @ f
        K = np.trace(M) * np.eye(3) - 0.5 * (M + M.T)
        sigma = np.sum(np.linalg.norm(g.points, axis=1) * np.linalg.norm(f, axis=1))
        assert np.linalg.eigvalsh(K)[0] >= plan.margin_target - 1e-8 * sigma


def _plan_property(case) -> None:
    g, opts = case
    plan = hc.plan_forces(g, **opts)
    verify(plan, g)
    again = hc.ForcePlanner(g, facets=opts["facets"]).solve(
        **{k: v for k, v in opts.items() if k != "facets"}
    )
    assert again.status == plan.status


@CI
@given(problems())
def test_plan_forces_contract(case):
    _plan_property(case)


@pytest.mark.fuzz
@FUZZ
@given(problems())
def test_plan_forces_contract_fuzz(case):
    _plan_property(case)


BAD_ARRAYS = st.sampled_from(
    [
        np.nan,
        np.inf,
        -np.inf,
        1e200,
        1 + 2j,
        "1.0",
        "heavy",
        [[1, 2, 3], [1, 2]],
        [],
        None,
        True,
        np.zeros((2, 2)),
        np.zeros((0, 3)),
        object(),
    ]
)


@st.composite
def bad_grasp_calls(draw):
    """A Grasp with one argument replaced by something invalid, and that argument's name."""
    p, nrm, _ = draw(geometries(n=4))
    args = {"points": p, "normals": nrm, "mu": 0.5, "wrench": np.zeros(6), "f_min": 0.1}
    name = draw(st.sampled_from(sorted(args)))
    bad = draw(BAD_ARRAYS)
    if name == "normals" and draw(st.booleans()):
        bad = nrm * 1.5  # non-unit normals
    if name == "mu" and draw(st.booleans()):
        bad = -0.5
    if name == "wrench" and bad is None:
        bad = np.zeros(7)
    if name == "f_min" and bad is None:
        bad = -1.0
    args[name] = bad
    return args, name


def _bad_property(call) -> None:
    args, name = call
    with pytest.raises(hc.GraspError) as info:
        hc.plan_forces(hc.Grasp(**args))
    assert info.value.argument == name, (name, str(info.value))


@CI
@given(bad_grasp_calls())
def test_bad_grasps_name_the_argument(call):
    _bad_property(call)


@pytest.mark.fuzz
@FUZZ
@given(bad_grasp_calls())
def test_bad_grasps_name_the_argument_fuzz(call):
    _bad_property(call)


OPTION_VALUES = {
    "margin": [-1.0, np.nan, "0.1", 1 + 1j, [0.1, 0.2]],
    "cone_margin": [-0.1, np.nan, "x", [[0.1]], [0.1] * 7],
    "facets": [2, 2.5, "8", True],
    "max_cuts": [0, -1, 1.5],
    "cut_capacity": [-5, 0, 2.5],
    "objective": ["best", 1],
    "solver": ["nope", 3, ""],
    "stability": ["no", 1, None],
    "reference": [np.nan, -1.0, np.zeros((4, 2)), "grip"],
    "f_max": [0.0, -1.0, np.nan],
    "tol": [-1e-9, np.inf],
}


@CI
@given(st.sampled_from(sorted(OPTION_VALUES)), st.data())
def test_bad_options_name_the_argument(name, data):
    value = data.draw(st.sampled_from(OPTION_VALUES[name]))
    g = plate_pinch()
    with pytest.raises(hc.GraspError) as info:
        hc.plan_forces(g, **{name: value})
    assert info.value.argument == name


@st.composite
def given_forces(draw):
    g, _ = draw(problems())
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    scale = draw(SCALES)
    f = scale * rng.normal(size=(g.n, 3))
    if draw(st.booleans()):
        plan = hc.plan_forces(g, stability=False)
        if plan.status != "infeasible":
            f = plan.forces
    return g, f


@CI
@given(given_forces())
def test_evaluate_forces_contract(case):
    g, f = case
    plan = hc.planning.evaluate_forces(g, f)
    if plan.status == "infeasible":
        assert plan.binding and "not admissible" in plan.message
    else:
        verify(plan, g)


@CI
@given(st.lists(problems(), min_size=1, max_size=4))
def test_plan_many_and_plan_batch_equal_single_plans(cases):
    grasps = [g for g, _ in cases]
    plans = hc.plan_many(grasps, workers=1)
    for g, plan in zip(grasps, plans, strict=True):
        single = hc.plan_forces(g)
        assert plan.status == single.status
        np.testing.assert_array_equal(plan.forces, single.forces)
        verify(plan, g)
    n = grasps[0].n
    same = [g for g in grasps if g.n == n]
    batch = plan_batch(
        np.stack([g.points for g in same]),
        np.stack([g.normals for g in same]),
        np.stack([g.mu for g in same]),
        np.stack([g.wrench for g in same]),
        np.stack([g.f_min for g in same]),
        np.stack([g.f_max for g in same]),
    )
    assert batch.check().ok, batch.check().problems
    for i, g in enumerate(same):
        assert batch.names[i] == hc.plan_forces(g).status


@CI
@given(st.sampled_from(sorted(["points", "normals", "mu", "wrench", "f_min", "f_max"])), BAD_ARRAYS)
def test_bad_batches_name_the_argument(name, bad):
    g = plate_pinch()
    args = {
        "points": g.points[None],
        "normals": g.normals[None],
        "mu": 0.5,
        "wrench": g.wrench,
        "f_min": 0.1,
        "f_max": 20.0,
    }
    if bad is None and name in ("mu", "points", "normals"):
        bad = np.nan
    if bad is None:
        return  # None is the default of the optional arrays: valid
    args[name] = bad
    outcome: list = []
    try:
        outcome.append(plan_batch(**args))
    except hc.GraspError as err:
        outcome.append(err.argument)
    if isinstance(outcome[0], str):
        assert outcome[0] == name
    else:  # the value happened to be valid (e.g. a broadcastable scalar)
        assert outcome[0].check().ok
