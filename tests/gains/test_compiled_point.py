"""The compiled point-model window (handctrl.gains.compiled_point) against the numpy homes of each
quantity, an independent generalized eigen-solution, and whole gain_bounds on both backends.
"""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import paper_sphere, random_grasps
from handctrl.gains.compiled_point import point_window
from handctrl.gains.liapunov import centre_tensor, generalized_top_3x3
from handctrl.planning.options import BACKEND_ENV
from handctrl.theory.friction import cone_distance, normal_parts
from handctrl.theory.stability import moment_matrix, sym_stiffness, weighted_center


def _planned():
    out = []
    for g in random_grasps(11, 16, 4, kind="tripod", mu=0.7, mass=0.3):
        plan = hc.plan_forces(g)
        if plan.status != "infeasible":
            out.append((g, plan.forces))
    c = paper_sphere(0.6, fn=1.0, ft=0.1)
    out.append((c.grasp(0.2, f_min=0.0), c.forces))
    return out


PLANNED = _planned()


def test_window_equals_the_homes():
    rng = np.random.default_rng(2)
    for g, f in PLANNED:
        w = rng.uniform(0.5, 2.0, g.n)
        win = point_window(g.points, g.normals, g.mu, f, w)
        fn, ft = normal_parts(f, g.normals)
        np.testing.assert_allclose(win.fn, fn, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(win.ft, ft, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(win.cone_margins, cone_distance(fn, ft, g.mu), atol=1e-14)
        M = moment_matrix(g.points, f)
        np.testing.assert_allclose(win.sym_k, sym_stiffness(M), atol=1e-15)
        assert win.L0 == pytest.approx(np.trace(M), abs=1e-15)
        norm_p = np.linalg.norm(g.points, axis=1)
        norm_f = np.linalg.norm(f, axis=1)
        assert win.sigma == pytest.approx(norm_p @ norm_f, rel=1e-12)
        assert win.natural_gain == pytest.approx(norm_f.sum() / (g.n * norm_p.max()), rel=1e-12)
        rho_s = weighted_center(g.points, w)
        np.testing.assert_allclose(win.center, rho_s, atol=1e-15)
        # the top root of det(−sym K − λC) = 0, independently: the eigenvalues of C⁻¹(−sym K)
        C = centre_tensor(g.points, w, rho_s)
        eig = np.linalg.eigvals(np.linalg.solve(C, -sym_stiffness(M))).real
        assert win.pivots_ok
        assert win.top == pytest.approx(eig.max(), abs=1e-9 * np.abs(eig).max())
        top, ok = generalized_top_3x3((-sym_stiffness(M)).tolist(), C.tolist())
        assert ok
        assert win.top == pytest.approx(top, abs=1e-12 * np.abs(eig).max())


def test_collinear_contacts_report_singular_pivots():
    g = hc.Grasp(
        points=[[0.03, 0, 0], [-0.03, 0, 0]], normals=[[-1, 0, 0], [1, 0, 0]], mu=0.5,
        wrench=np.zeros(6),
    )  # fmt: skip
    f = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    win = point_window(g.points, g.normals, g.mu, f, np.ones(2))
    assert not win.pivots_ok


@pytest.mark.parametrize(
    "kwargs",
    [
        {"disturbance": 0.01},
        {"disturbance": 0.0},
        {"disturbance": 0.004, "rotation": 0.1},
        {"disturbance": 0.004, "weights": [1.0, 2.0, 1.5, 0.5]},
    ],
)
def test_gain_bounds_equal_on_both_backends(monkeypatch, kwargs):
    for g, f in PLANNED[:8]:
        if g.n != 4:
            continue
        monkeypatch.setenv(BACKEND_ENV, "numpy")
        a = hc.gain_bounds(g, f, **kwargs)
        monkeypatch.setenv(BACKEND_ENV, "numba")
        b = hc.gain_bounds(g, f, **kwargs)
        for name in ("lower", "upper", "kp", "contact_lower", "upper_translation"):
            x, y = getattr(a, name), getattr(b, name)
            assert (np.isnan(x) and np.isnan(y)) or y == pytest.approx(x, rel=1e-6, abs=1e-12)
        np.testing.assert_allclose(b.stiffness_center, a.stiffness_center, atol=1e-15)
        assert a.limiting_contact == b.limiting_contact
        assert a.feasible == b.feasible
