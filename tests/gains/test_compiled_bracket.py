"""The compiled rotation bracket (handctrl.gains.compiled_bracket) against the numpy path of
handctrl.gains.bracket: the certified intervals, the estimates and certified lower bounds row by
row, max_disturbance, and the soundness of the compiled certificate against a dense sampling of
the bracket over the generator angle.
"""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import paper_sphere, random_grasps
from handctrl.gains.bracket import Bracket, turned_cosine
from handctrl.gains.compiled_bracket import bracket_certified, bracket_estimate, certified_limits
from handctrl.gains.contact import certified_contact_limits, max_disturbance
from handctrl.planning.options import BACKEND_ENV


def _cases():
    """(forces, points, normals, mu) of the paper's sphere and of planned random tripods."""
    c = paper_sphere(0.6, fn=1.0, ft=0.1)
    g = c.grasp(0.2, f_min=0.0)
    out = [(c.forces, g.points, g.normals, g.mu)]
    for g in random_grasps(3, 12, 4, kind="tripod", mu=0.8, mass=0.2):
        plan = hc.plan_forces(g)
        if plan.status == "stable":
            out.append((plan.forces, g.points, g.normals, g.mu))
    return out


CASES = _cases()
DISTURBANCES = [(0.005, 0.1, False), (0.0, 0.3, False), (0.01, 0.02, False), (0.005, 0.1, True)]


@pytest.mark.parametrize(("d", "theta", "planar"), DISTURBANCES)
def test_intervals_equal_the_numpy_path(monkeypatch, d, theta, planar):
    """The same intervals, up to one step of the certification: each end is moved toward an
    anchor inside the interval by the first factor of a fixed sequence (1, 1 − 1e-4, 1 − 1e-3,
    …) whose certified bracket is >= 0, and at a root that bracket is 0 up to rounding, so the
    two paths may stop one factor apart. Both ends are certified by the numpy bracket.
    """
    for f, p, n, mu in CASES[:6]:
        w = np.linspace(0.8, 1.2, len(f))
        monkeypatch.setenv(BACKEND_ENV, "numpy")
        lo_np, hi_np = certified_contact_limits(f, p, n, mu, w, d, theta, planar, 10.0)
        monkeypatch.setenv(BACKEND_ENV, "numba")
        lo_c, hi_c = certified_contact_limits(f, p, n, mu, w, d, theta, planar, 10.0)
        assert np.array_equal(np.isinf(lo_c), np.isinf(lo_np))
        assert np.array_equal(np.isinf(hi_c), np.isinf(hi_np))
        fin = np.isfinite(hi_np) & np.isfinite(lo_np)
        width = np.where(fin, hi_np - lo_np, 0.0)
        for a, b in ((lo_c, lo_np), (hi_c, hi_np)):
            both = np.isfinite(a)
            gap = np.abs(a[both] - b[both])
            assert np.all(gap <= 1e-7 * np.abs(b[both]) + 1.1e-3 * width[both] + 1e-12)
        bracket = Bracket(f, p, n, mu, w, d, theta, planar)
        rows = np.arange(len(f))
        held = lo_c <= hi_c  # empty intervals are (inf, 0)
        for ends in (lo_c, hi_c):
            ok = np.isfinite(ends) & held
            assert np.all(bracket.certified(rows[ok], ends[ok]) >= 0.0)


@pytest.mark.parametrize("planar", [False, True])
def test_rows_equal_bracket_estimate_and_certified(planar):
    rng = np.random.default_rng(4)
    for f, p, n, mu in CASES[:5]:
        b = Bracket(f, p, n, mu, np.ones(len(f)), 0.004, 0.15, planar)
        rows = rng.integers(0, len(f), 40)
        k = np.concatenate([[0.0], rng.uniform(0.0, 40.0, 39)])
        scale = np.linalg.norm(f[rows], axis=1)
        est_np, est_c = b.estimate(rows, k), bracket_estimate(b, rows, k)
        cert_np, cert_c = b.certified(rows, k), bracket_certified(b, rows, k)
        np.testing.assert_allclose(est_c, est_np, rtol=0, atol=1e-12 * scale.max())
        np.testing.assert_allclose(cert_c, cert_np, rtol=0, atol=1e-12 * scale.max())
        assert np.all(cert_c <= est_c + 1e-15 * scale)  # a lower bound of the estimated min


@pytest.mark.parametrize("planar", [False, True])
def test_compiled_certificate_is_below_the_dense_minimum(planar):
    """The certified value is a lower bound of min over φ, which a dense grid approaches from
    above; the estimate is within the certificate's resolution of it.
    """
    phi = np.linspace(0.0, 2.0 * np.pi, 20001)
    for f, p, n, mu in CASES:
        b = Bracket(f, p, n, mu, np.ones(len(f)), 0.003, 0.2, planar)
        rows = np.arange(len(f))
        for k in (0.0, 3.0, 30.0):
            kk = np.full(len(f), k)
            dense, _ = b.value(rows, kk, np.broadcast_to(phi, (len(f), phi.size)))
            lowest = dense.min(axis=1)
            cert = bracket_certified(b, rows, kk)
            est = bracket_estimate(b, rows, kk)
            scale = np.linalg.norm(f, axis=1)
            assert np.all(cert <= lowest + 1e-12 * scale)
            assert np.all(lowest - cert <= 5e-3 * scale)
            assert np.all(est >= cert - 1e-12 * scale)


def test_interval_ends_hold_and_just_outside_fail():
    """At the compiled interval's ends the certified bracket is >= 0; 2 % of the interval's
    width outside an end that is not 0 or inf the dense minimum is < 0 (the interval is tight to
    the certification's steps, which move an end toward the interval's inside by fractions of
    its distance to an inner anchor).
    """
    phi = np.linspace(0.0, 2.0 * np.pi, 20001)
    checked = 0
    for f, p, n, mu in CASES[:6]:
        w = np.ones(len(f))
        b = Bracket(f, p, n, mu, w, 0.004, 0.1, False)
        lo, hi = certified_limits(b, 10.0)
        rows = np.arange(len(f))
        width = np.where(np.isfinite(hi) & (lo <= hi), hi - lo, 0.0)
        for ends, outside in ((lo, lo - 0.02 * width), (hi, hi + 0.02 * width)):
            ok = np.isfinite(ends) & (ends > 0.0) & (lo <= hi)
            if not ok.any():
                continue
            assert np.all(bracket_certified(b, rows[ok], ends[ok]) >= 0.0)
            grid = np.broadcast_to(phi, (int(ok.sum()), phi.size))
            val, _ = b.value(rows[ok], outside[ok], grid)
            assert np.all(val.min(axis=1) < 0.0)
            checked += int(ok.sum())
    assert checked >= 8  # both ends of the paper sphere's four contacts at least


@pytest.mark.parametrize("planar", [False, True])
def test_max_disturbance_equals_the_numpy_path(monkeypatch, planar):
    for f, p, n, mu in CASES[:5]:
        w = np.ones(len(f))
        monkeypatch.setenv(BACKEND_ENV, "numpy")
        r_np, k_np = max_disturbance(f, p, n, mu, w, 0.1, planar, 5.0, 10.0)
        monkeypatch.setenv(BACKEND_ENV, "numba")
        r_c, k_c = max_disturbance(f, p, n, mu, w, 0.1, planar, 5.0, 10.0)
        assert k_c == pytest.approx(k_np, rel=1e-12)
        assert r_c == pytest.approx(r_np, rel=1e-9)


def test_turned_cosine_is_the_cosine_of_the_turned_angle():
    x = np.linspace(-1.0, 1.0, 401)
    for theta in (0.0, 0.1, 1.0, 2.5, np.pi - 1e-9):
        expected = np.cos(np.minimum(np.pi, np.arccos(x) + theta))
        np.testing.assert_allclose(turned_cosine(x, theta), expected, atol=1e-7)
