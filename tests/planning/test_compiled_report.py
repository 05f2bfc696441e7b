"""The compiled certificate (handctrl.planning.compiled_report) against the numpy functions it
transliterates, array by array: onto_cones, onto_normal_bounds and stiffness_data (kernel), stability_report
(theory), make_plan's measured fields (result) and certified_stable (the batch verdict); and the
ForcePlan built from it against the one make_plan builds.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import random_grasps
from handctrl.planning import compiled_report as crep
from handctrl.planning.grasp import grasp_reach, wrench_scale
from handctrl.planning.kernel import (
    certified_stable,
    onto_cones,
    onto_normal_bounds,
    stiffness_data,
)
from handctrl.planning.result import assemble_plan, make_plan, new_report
from handctrl.theory.eigen import eigh3
from handctrl.theory.stability import stability_report

REPORT = [f.name for f in dataclasses.fields(hc.StabilityReport)]


def _certify(g: hc.Grasp, forces: np.ndarray, target: float, tol: float, known: bool):
    """The compiled certificate of ``forces`` for ``g``, given their M, eigenpairs and σ
    (computed here in numpy) as the kernel's last iterate when ``known`` (they are recomputed
    otherwise, and when the forces move onto their cones).
    """
    M = g.points.T @ forces
    L = np.trace(M)
    sym = L * np.eye(3) - 0.5 * (M + M.T)
    w, V = eigh3(sym[0, 0], sym[0, 1], sym[0, 2], sym[1, 1], sym[1, 2], sym[2, 2])
    sigma = float(np.linalg.norm(g.points, axis=1) @ np.linalg.norm(forces, axis=1))
    out = np.full(crep.certificate_size(g.n), np.nan)
    reach = grasp_reach(g.points)
    crep.certify(
        np.array(g.points),
        np.array(g.normals),
        np.array(g.mu),
        np.array(g.wrench),
        np.array(g.f_min),
        np.array(g.f_max),
        np.ascontiguousarray(forces),
        M,
        np.array(w),
        np.array(V),
        sigma,
        known,
        target,
        tol,
        reach,
        wrench_scale(g.wrench, reach),
        out,
    )
    return out


def _samples():
    """Grasps with forces inside, on and outside their cones (some with f_n <= 0), tiny ones,
    and forces over f_max."""
    rng = np.random.default_rng(17)
    for k, g in enumerate(random_grasps(6, 60, 4, kind="tripod", mu=0.8, mass=0.2)):
        plan = hc.plan_forces(g, backend="numpy")
        f = np.array(plan.forces)
        if k % 3 == 1:
            f = f + rng.normal(scale=0.3, size=f.shape)  # some outside their cones
        if k % 5 == 2:
            f[0] = -g.normals[0]  # pulling: f_n < 0
        if k % 7 == 3:
            f = f * 1e-95  # σ below TINY_SCALE: the verdict on the rescaled matrix
        if k % 4 == 0:  # some normal forces over f_max
            fn = np.einsum("ij,ij->i", f, g.normals)
            g = g.replace(f_max=np.maximum(0.8 * fn.max(), g.f_min))
        yield g, f


@pytest.mark.parametrize("known", [True, False])
def test_certificate_is_the_numpy_certificate(known):
    moved_any = clipped_any = 0
    for g, f in _samples():
        target, tol = 0.001, 1e-9
        out = _certify(g, f, target, tol, known)
        assert not np.isnan(out).any()
        report_fields, measured = crep.fields(out, g.n, tol)
        # the numpy path of conclude: onto_cones, stiffness_data, stability_report, make_plan
        planned, moved = onto_cones(g, f)
        planned, clipped = onto_normal_bounds(g, planned)
        moved = moved or clipped
        moved_any += moved
        clipped_any += clipped
        lay = _Geometry(g.points)
        known_data = stiffness_data(lay, planned, None)
        ref = stability_report(
            g.points,
            planned,
            tol=tol,
            wrench=g.wrench,
            M=known_data.M,
            eig=(np.array(known_data.eigenvalues), np.array(known_data.eigenvectors).T),
            scale=known_data.sigma,
        )
        scale = max(np.abs(planned).max(), 1e-300)
        np.testing.assert_allclose(measured["forces"], planned, rtol=0, atol=1e-15 * scale)
        assert bool(out[-1]) == moved
        tiny = ref.scale < 1e-90  # eigh3 divides by p³: its eigenpairs are rounding there
        for name in REPORT:
            if tiny and name in ("eigenvalues", "eigenvectors", "margin"):
                continue
            a, b = report_fields[name], getattr(ref, name)
            if isinstance(b, bool):
                assert a == b, name
            elif name == "eigenvectors":  # unit vectors, ill-conditioned at close eigenvalues
                np.testing.assert_allclose(np.abs(a), np.abs(b), atol=1e-9, err_msg=name)
            else:  # relative to the field, or to the loads for sums that cancel (residuals)
                size = max(float(np.max(np.abs(b), initial=0.0)), ref.scale, scale)
                np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * size, err_msg=name)
        reach = grasp_reach(g.points)
        plan = make_plan(g, reach, wrench_scale(g.wrench, reach), planned, ref, **_OUTCOME)
        for name, value in measured.items():
            b = getattr(plan, name)
            size = max(float(np.max(np.abs(b), initial=0.0)), scale)
            np.testing.assert_allclose(value, b, rtol=1e-12, atol=1e-12 * size, err_msg=name)
        lam = report_fields["margin"]  # the batch verdict on the certificate's own λ_min
        verdict = certified_stable(known_data.M.tolist(), lam, known_data.sigma, target, tol, False)
        assert bool(out[crep.offsets(g.n)[-1] + crep.S_CERT]) == verdict
    assert moved_any > 5
    assert clipped_any > 5


class _Geometry:
    """The geometry stiffness_data reads (points, |ρ_i|)."""

    def __init__(self, points: np.ndarray) -> None:
        self.points = points
        self.point_norms = np.linalg.norm(points, axis=1)

    def stiffness_scale(self, f: np.ndarray) -> float:
        return float(self.point_norms @ np.sqrt(np.einsum("ij,ij->i", f, f)))


_OUTCOME = {
    "status": "stable",
    "note": "a note",
    "iterations": 3,
    "cuts": 2,
    "solve_time": 1e-5,
    "solver": "numba",
    "margin_target": 0.0,
    "converged": True,
}


def test_assembled_plan_has_every_field_of_a_constructed_one():
    g = random_grasps(2, 1, 4, kind="tripod", mu=0.8, mass=0.2)[0]
    built = hc.plan_forces(g, backend="numpy")
    report = new_report({name: getattr(built.report, name) for name in REPORT})
    assert report == built.report  # a dataclass equal field by field
    measured = {
        name: getattr(built, name)
        for name in (
            "forces",
            "residual",
            "residual_norm",
            "cone_margins",
            "normal_forces",
            "tangential_forces",
        )
    }
    names = [f.name for f in dataclasses.fields(hc.ForcePlan)]
    rest = {n: getattr(built, n) for n in names if n not in measured and n != "report"}
    for skip in ("planar", "given_binding", "margin_bound", "certified"):  # the defaults
        rest.pop(skip)
    plan = assemble_plan(report, measured, **rest)
    for name in names:
        assert getattr(plan, name) is getattr(built, name) or name == "report", name
    assert plan.check().ok and plan.diagnosis is None and plan.message == built.message
    with pytest.raises(dataclasses.FrozenInstanceError):
        plan.status = "unstable"  # type: ignore[misc]


def test_batch_verdict_is_certified_stable_row_by_row():
    """The certificate's batch verdict (S_CERT) against certified_stable on random moment
    matrices near the boundary of eqs. 14–16 (forces realising each M at three contacts).
    """
    rng = np.random.default_rng(4)
    seen = set()
    for k in range(400):
        p = rng.normal(size=(3, 3))
        M = rng.normal(size=(3, 3))
        if k % 3 == 0:
            M = -np.abs(M)
        if k % 7 == 1:
            M *= 1e-9
        f = np.linalg.solve(p.T, M)  # pᵀ f = M
        nrm = np.tile([0.0, 0.0, 1.0], (3, 1))
        g = hc.Grasp(p, nrm, 1e6, f_min=0.0)  # μ huge: nothing moves
        for target, tol in ((0.0, 1e-9), (0.1, 1e-6)):
            out = _certify(g, f, target, tol, known=False)
            got = bool(out[crep.offsets(3)[-1] + crep.S_CERT])
            Mk = out[crep.offsets(3)[-2] : crep.offsets(3)[-2] + 9].reshape(3, 3)
            lam = out[crep.offsets(3)[1]]
            sigma = out[crep.offsets(3)[-1] + crep.S_SCALE]
            assert got == certified_stable(Mk.tolist(), lam, sigma, target, tol, False)
            seen.add(got)
    assert seen == {True, False}
