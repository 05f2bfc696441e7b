"""The contract (issue 13, "keep them gone"): for generated valid and invalid inputs, every public
function either returns a result that passes a check against independent numpy code, or raises a
GraspError naming one of its arguments; every CLI command exits 0, 1 or 2, and a 2 is ONE line on
stderr naming what to fix (the file, the field and its line for a scenario), never a traceback.

Inputs: shapes right and wrong, NaN/inf, huge (1e200) and tiny (1e-300) magnitudes, complex
numbers, strings and numeric strings, ragged lists, booleans, zero/one/fifty contacts, non-unit
normals, and scenario files mutated line by line and byte by byte.

Each property runs twice: ``test_<name>`` in CI, bounded and seeded (hypothesis
``derandomize``), and ``test_<name>_fuzz`` (marker ``fuzz``: skipped unless ``pytest -m fuzz``)
with thousands of random examples.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import math
import re
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import handctrl as hc
from handctrl.errors import ConfigError, GraspError
from handctrl.theory import (
    analyze_batch,
    analyze_stability,
    cone_margin,
    contact_tensor,
    decompose_forces,
    external_forces,
    gravity_lsv,
    in_cone,
    internal_lsv,
    lsv,
    modified_forces,
    skew,
    stiffness_center,
    stiffness_tensor,
    virtual_springs,
)
from handctrl.theory.stability import TINY_SCALE

HEALTH = [
    HealthCheck.too_slow,
    HealthCheck.filter_too_much,
    HealthCheck.data_too_large,
    HealthCheck.function_scoped_fixture,
]


def contract(ci: int) -> Any:
    """The CI run of a property: ``ci`` examples, seeded (hypothesis ``derandomize``)."""
    return settings(max_examples=ci, derandomize=True, deadline=None, suppress_health_check=HEALTH)


def fuzzing(examples: int) -> Any:
    """The long run of a property (``pytest -m fuzz``): ``examples`` random ones."""
    return settings(max_examples=examples, deadline=None, suppress_health_check=HEALTH)


# -- inputs ------------------------------------------------------------------------------------
#: The entries of an array: ordinary numbers and exact (signed) zeros ...
ELEMENTS = st.one_of(
    st.floats(-10.0, 10.0, allow_nan=False, width=64), st.sampled_from([0.0, -0.0, 1.0, -1.0])
)
#: ... times one magnitude per array: ordinary, tiny (1e-300: products underflow), large (the
#: accepted inputs end at 1e12). Within one array the entries share a scale: comparisons against
#: independent code are in floating point, which cannot span 12 orders within one sum.
SCALES = st.sampled_from([1.0, 1.0, 1.0, 0.05, 1e-6, 1e-300, 1e6, 1e10])
COUNTS = st.sampled_from([0, 1, 2, 3, 3, 4, 4, 5, 7, 50])


@st.composite
def good_rows(draw: Any, n: int, cols: int = 3) -> np.ndarray:
    values = draw(st.lists(ELEMENTS, min_size=n * cols, max_size=n * cols))
    return draw(SCALES) * np.array(values, dtype=np.float64).reshape(n, cols)


@st.composite
def bad_rows(draw: Any, n: int) -> Any:
    """Something that is not a finite real (n, 3) array of magnitudes <= 1e12."""
    base = draw(good_rows(max(n, 1)))
    kind = draw(
        st.sampled_from(
            [
                "nan",
                "inf",
                "huge",
                "complex",
                "strings",
                "numeric strings",
                "ragged",
                "bools",
                "none",
                "objects",
                "shape",
                "scalar",
                "flat",
                "dict",
                "empty",
            ]
        )
    )
    i, j = draw(st.integers(0, base.shape[0] - 1)), draw(st.integers(0, 2))
    if kind in ("nan", "inf", "huge"):
        base[i, j] = {"nan": np.nan, "inf": -np.inf, "huge": 1e200}[kind]
        return base
    if kind == "complex":
        return base + 1j
    if kind == "strings":
        return [["a", "b", "c"]] * max(n, 1)
    if kind == "numeric strings":
        return base.astype(str).tolist()
    if kind == "ragged":
        rows = base.tolist()
        rows[i] = rows[i][:2]
        return rows
    if kind == "bools":
        return base > 0
    if kind == "objects":
        rows: list[Any] = base.tolist()
        rows[i][j] = None
        return rows
    return {
        "none": None,
        "shape": base[:, :2],
        "scalar": 1.0,
        "flat": base.ravel(),
        "dict": {"x": 1},
        "empty": [],
    }[kind]


def rows(n: int) -> st.SearchStrategy[Any]:
    """Mostly valid (n, 3) rows, sometimes something else."""
    return st.one_of(good_rows(n), good_rows(n), good_rows(n), bad_rows(n))


#: Flags and tolerances, valid or not.
FLAGS = st.sampled_from([False, True, False, True, "no", 1, None, np.bool_(True)])
TOLS = st.sampled_from([1e-9, 1e-9, 0.0, 1e-3, -1.0, math.nan, math.inf, "1e-9", True])


# -- the outcome -------------------------------------------------------------------------------
def outcome(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Call ``fn``: its result, or None after checking the GraspError names an argument of it."""
    names = set(inspect.signature(fn).parameters)
    error: GraspError | None = None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a RuntimeWarning is a defect (overflow, 0/0)
        try:
            return fn(*args, **kwargs)
        except GraspError as exc:
            error = exc
    text = str(error)
    assert error.argument in names, f"{fn.__name__}: {error.argument!r} is no argument: {text}"
    assert text.startswith(f"{error.argument}: "), text
    assert "\n" not in text
    return None


def norms(x: np.ndarray) -> np.ndarray:
    """Row lengths without underflow (|x| = 1e-186 has a square of 0)."""
    return np.hypot(np.hypot(x[..., 0], x[..., 1]), x[..., 2])


def scale_of(p: np.ndarray, f: np.ndarray) -> float:
    """σ = Σ|ρ_i||f_i|, the scale of every stiffness tolerance."""
    return float(np.sum(norms(p) * norms(f)))


def reference_K(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """K = Σ (ρ_i·f_i) I − ρ_i f_iᵀ (eq. 3), written out independently."""
    K = np.zeros((3, 3))
    for rho, force in zip(p, f, strict=True):
        K += float(rho @ force) * np.eye(3) - np.outer(rho, force)
    return K


def reference_lsv(p: np.ndarray, f: np.ndarray) -> tuple[float, float, float]:
    """L = tr M, S = ½((tr M)² − tr M²), V = det M (by the rule of Sarrus) with
    M = Σ ρ_i f_iᵀ (eqs. 10–12)."""
    M = sum((np.outer(rho, force) for rho, force in zip(p, f, strict=True)), np.zeros((3, 3)))
    (a, b, c), (d, e, g), (h, i, j) = M.tolist()
    det = a * e * j + b * g * h + c * d * i - c * e * h - b * d * j - a * g * i
    return float(np.trace(M)), 0.5 * float(np.trace(M) ** 2 - np.trace(M @ M)), det


def close(a: float, b: float, scale: float, power: int = 1, rtol: float = 1e-9) -> bool:
    return abs(a - b) <= rtol * scale**power + 1e-300


def reference_G(p: np.ndarray) -> np.ndarray:
    """The 6×3n grasp matrix [I ...; Ω(ρ_i) ...], written out."""
    n = p.shape[0]
    G = np.zeros((6, 3 * n))
    for i, rho in enumerate(p):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = np.array(
            [[0, -rho[2], rho[1]], [rho[2], 0, -rho[0]], [-rho[1], rho[0], 0]]
        )
    return G


# -- theory ------------------------------------------------------------------------------------
@st.composite
def pair(draw: Any, planar: bool = False) -> tuple[Any, Any]:
    n = draw(COUNTS)
    p, f = draw(rows(n)), draw(st.one_of(rows(n), rows(draw(COUNTS))))
    if planar and isinstance(p, np.ndarray) and p.ndim == 2 and p.shape[1:] == (3,):
        p = p.copy()
        if draw(st.booleans()):
            p[:, 2] = 0.0
    return p, f


def check_report(p: np.ndarray, f: np.ndarray, rep: Any, planar: bool, tol: float) -> None:
    sigma = scale_of(p, f)
    L, S, V = reference_lsv(p, f)
    assert close(rep.L, L, sigma) and close(rep.S, S, sigma, 2) and close(rep.V, V, sigma, 3)
    K = reference_K(p, f)
    lam = np.linalg.eigvalsh(0.5 * (K + K.T))
    np.testing.assert_allclose(rep.eigenvalues, lam, rtol=0, atol=1e-9 * sigma + 1e-300)
    least = L if planar else lam[0]
    band = 1e-7 * sigma + 1e-300  # the verdict is for sym K + tol·σ·I ⪰ 0
    if least > -tol * sigma + band:
        assert rep.stable, (least, sigma)
    if least < -tol * sigma - band:
        assert not rep.stable, (least, sigma)
    moment = np.cross(p, f).sum(axis=0)
    assert close(rep.asymmetry, 0.5 * float(np.linalg.norm(moment)), sigma)
    np.testing.assert_allclose(rep.net_force, f.sum(axis=0), atol=1e-12 * np.abs(f).sum() + 1e-300)
    if sigma < TINY_SCALE:  # the flags compare norms whose squares underflow: the verdict is
        return  # what counts there (and is judged at unit size)
    loads = float(np.linalg.norm(f, axis=1).sum())
    if np.linalg.norm(f.sum(axis=0)) > 1e-3 * loads:
        assert not rep.force_balanced and not rep.in_equilibrium
    if np.linalg.norm(moment) > 1e-3 * sigma:
        assert not rep.moment_balanced and not rep.in_equilibrium


def check_analyze_stability(data, planar, tol):
    p, f = data
    rep = outcome(analyze_stability, p, f, planar=planar, tol=tol)
    if rep is not None:
        check_report(np.asarray(p), np.asarray(f), rep, bool(planar), float(tol))


@pytest.mark.slow
@contract(ci=300)
@given(data=pair(planar=True), planar=FLAGS, tol=TOLS)
def test_analyze_stability(data, planar, tol):
    check_analyze_stability(data, planar, tol)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=pair(planar=True), planar=FLAGS, tol=TOLS)
def test_analyze_stability_fuzz(data, planar, tol):
    check_analyze_stability(data, planar, tol)


def check_lsv_and_stiffness_tensor(data):
    p, f = data
    out = outcome(lsv, p, f)
    K = outcome(stiffness_tensor, p, f)
    assert (out is None) == (K is None)
    if out is not None:
        p, f = np.asarray(p), np.asarray(f)
        sigma = scale_of(p, f)
        L, S, V = reference_lsv(p, f)
        assert close(out.L, L, sigma) and close(out.S, S, sigma, 2) and close(out.V, V, sigma, 3)
        np.testing.assert_allclose(K, reference_K(p, f), rtol=0, atol=1e-12 * sigma + 1e-300)


@pytest.mark.slow
@contract(ci=200)
@given(data=pair())
def test_lsv_and_stiffness_tensor(data):
    check_lsv_and_stiffness_tensor(data)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=pair())
def test_lsv_and_stiffness_tensor_fuzz(data):
    check_lsv_and_stiffness_tensor(data)


@st.composite
def batch(draw: Any) -> tuple[Any, Any]:
    B, n = draw(st.integers(0, 6)), draw(st.sampled_from([1, 2, 3, 4, 50]))
    if draw(st.integers(0, 4)) == 0:  # a broken batch
        return draw(bad_rows(n)), draw(rows(n))
    p = np.stack([draw(good_rows(n)) for _ in range(B)]) if B else np.zeros((0, n, 3))
    f = np.stack([draw(good_rows(n)) for _ in range(B)]) if B else np.zeros((0, n, 3))
    return p, f


def check_analyze_batch(data, planar, tol, eig):
    p, f = data
    rep = outcome(analyze_batch, p, f, planar=planar, tol=tol, eigenvalues=eig)
    if rep is None:
        return
    assert len(rep) == np.asarray(p).shape[0]
    for b in range(len(rep)):
        pb, fb = np.asarray(p)[b], np.asarray(f)[b]
        sigma = scale_of(pb, fb)
        L, S, V = reference_lsv(pb, fb)
        assert close(rep.L[b], L, sigma) and close(rep.S[b], S, sigma, 2)
        assert close(rep.V[b], V, sigma, 3)
        K = reference_K(pb, fb)
        lam = np.linalg.eigvalsh(0.5 * (K + K.T))
        least = L if planar else lam[0]
        band = 1e-7 * sigma + 1e-300
        if least > -float(tol) * sigma + band:
            assert rep.stable[b]
        if least < -float(tol) * sigma - band:
            assert not rep.stable[b]
        if rep.eigenvalues is not None:
            np.testing.assert_allclose(rep.eigenvalues[b], lam, atol=1e-9 * sigma + 1e-300)


@pytest.mark.slow
@contract(ci=150)
@given(data=batch(), planar=FLAGS, tol=TOLS, eig=FLAGS)
def test_analyze_batch(data, planar, tol, eig):
    check_analyze_batch(data, planar, tol, eig)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=batch(), planar=FLAGS, tol=TOLS, eig=FLAGS)
def test_analyze_batch_fuzz(data, planar, tol, eig):
    check_analyze_batch(data, planar, tol, eig)


def check_decompose_forces(data):
    p, f = data
    dec = outcome(decompose_forces, p, f)
    if dec is None:
        return
    p, f = np.asarray(p, dtype=float), np.asarray(f, dtype=float)
    G = reference_G(p)
    w = G @ f.ravel()
    check_min_norm(G, dec.external.ravel(), w)
    scale = float(np.abs(G).max() * np.abs(f).max() * f.size) + 1e-300
    np.testing.assert_allclose(G @ dec.internal.ravel(), 0.0, atol=1e-9 * scale)
    np.testing.assert_allclose(dec.external + dec.internal, f, atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(dec.center, p.mean(axis=0))
    np.testing.assert_allclose(dec.contact_tensor, contact_tensor(p))


@pytest.mark.slow
@contract(ci=200)
@given(data=pair())
def test_decompose_forces(data):
    check_decompose_forces(data)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=pair())
def test_decompose_forces_fuzz(data):
    check_decompose_forces(data)


def check_external_forces_and_gravity_lsv(p, force, moment):
    fc = force[0] if isinstance(force, np.ndarray) and force.shape == (1, 3) else force
    mo = moment[0] if isinstance(moment, np.ndarray) and moment.shape == (1, 3) else moment
    f = outcome(external_forces, p, fc, mo)
    if f is None:
        return
    p = np.asarray(p, dtype=float)
    G = reference_G(p)
    w = np.concatenate([fc, np.zeros(3) if mo is None else mo])
    check_min_norm(G, f.ravel(), w)
    if mo is None:
        g = outcome(gravity_lsv, p, fc)
        if g is not None:
            # the closed forms (eqs. 25–27) use J_c⁻¹ and J_c⁻²: their round-off is relative to
            # the grasp's scale R |f_c| (not to σ of the resulting forces, which may cancel)
            # times the condition number of J_c
            J = contact_tensor(p)
            lam = np.linalg.eigvalsh(J)
            s = max(scale_of(p, f), float(np.abs(p).max() * np.linalg.norm(fc)))
            rtol = 1e-9 * lam[-1] / lam[0]
            L, S, V = reference_lsv(p, f)
            assert close(g.L, L, s, rtol=rtol) and close(g.S, S, s, 2, rtol=rtol), (g, L, S)
            assert close(g.V, V, s, 3, rtol=rtol), (g, V)


@pytest.mark.slow
@contract(ci=150)
@given(
    p=st.one_of(good_rows(3), good_rows(4), good_rows(7), rows(2)),
    force=st.one_of(good_rows(1), bad_rows(1)),
    moment=st.one_of(st.none(), good_rows(1), bad_rows(1)),
)
def test_external_forces_and_gravity_lsv(p, force, moment):
    check_external_forces_and_gravity_lsv(p, force, moment)


@pytest.mark.fuzz
@fuzzing(3000)
@given(
    p=st.one_of(good_rows(3), good_rows(4), good_rows(7), rows(2)),
    force=st.one_of(good_rows(1), bad_rows(1)),
    moment=st.one_of(st.none(), good_rows(1), bad_rows(1)),
)
def test_external_forces_and_gravity_lsv_fuzz(p, force, moment):
    check_external_forces_and_gravity_lsv(p, force, moment)


def check_min_norm(G: np.ndarray, x: np.ndarray, w: np.ndarray) -> None:
    """x solves G x = w with the least norm: the wrench is met, and where G is well
    conditioned x is pinv(G) w (numpy's SVD)."""
    scale = float(np.abs(G).max() * np.abs(x).max() * x.size) + float(np.abs(w).max()) + 1e-300
    reach = max(1.0, float(np.abs(G).max()))
    if 0.0 < float(np.abs(w).max()) < 1e-280 * reach**2:
        return  # J_c⁻¹ m (J_c ~ R²) is subnormal: a few digits are all there are
    np.testing.assert_allclose(G @ x, w, atol=1e-9 * scale)
    sv = np.linalg.svd(G, compute_uv=False)
    if sv[-1] > 1e-6 * sv[0]:
        np.testing.assert_allclose(x, np.linalg.pinv(G) @ w, atol=1e-7 * (np.abs(x).max() + 1e-300))


def check_virtual_springs_and_internal_lsv(data):
    p, f = data
    vs = outcome(virtual_springs, p, f)
    if vs is None:
        return
    p, f = np.asarray(p, dtype=float), np.asarray(f, dtype=float)
    for k, (i, j) in enumerate(vs.pairs):
        assert math.isclose(
            vs.alpha[k],
            float((p[i] - p[j]) @ (f[i] - f[j])),
            rel_tol=1e-9,
            abs_tol=1e-12 * scale_of(p, f) + 1e-300,
        )
    np.testing.assert_allclose(vs.A_o @ f.ravel(), vs.alpha, atol=1e-9 * scale_of(p, f) + 1e-300)
    f_int = decompose_forces(p, f).internal
    assert math.isclose(
        vs.residual,
        float(np.linalg.norm(vs.spring_forces - f_int)),
        rel_tol=1e-6,
        abs_tol=1e-9 * (np.linalg.norm(f) + 1e-300),
    )
    out = outcome(internal_lsv, p, vs.beta)
    if out is None:  # β beyond the accepted magnitudes: refused, naming beta
        return
    fs = vs.spring_forces
    # eq. 39 sums β_k |r̄_k|² terms: with near-coincident contacts β is large and r̄ small, and
    # the rounding is relative to those terms, not to the (cancelling) spring forces
    pairs = np.asarray(vs.pairs)
    rbar = p[pairs[:, 0]] - p[pairs[:, 1]] if len(pairs) else np.zeros((0, 3))
    terms = float(np.sum(np.abs(vs.beta) * np.sum(rbar * rbar, axis=1)))
    sigma = max(scale_of(p, fs), terms)
    L, S, V = reference_lsv(p, fs)
    got = (out.L, out.S, out.V)
    assert close(out.L, L, sigma, rtol=1e-7), (got, (L, S, V), sigma, p.tolist(), f.tolist())
    assert close(out.S, S, sigma, 2, rtol=1e-7), (got, (L, S, V), sigma)
    assert close(out.V, V, sigma, 3, rtol=1e-7), (got, (L, S, V), sigma)


@pytest.mark.slow
@contract(ci=80)
@given(data=pair())
def test_virtual_springs_and_internal_lsv(data):
    check_virtual_springs_and_internal_lsv(data)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=pair())
def test_virtual_springs_and_internal_lsv_fuzz(data):
    check_virtual_springs_and_internal_lsv(data)


@st.composite
def cone_inputs(draw: Any) -> tuple[Any, Any, Any]:
    n = draw(COUNTS)
    f = draw(rows(n))
    d = draw(good_rows(max(n, 1)))
    norms = np.linalg.norm(d, axis=1, keepdims=True)
    unit = d / np.where(norms > 1e-6, norms, 1.0)
    unit[norms[:, 0] <= 1e-6] = [0.0, 0.0, 1.0]
    normals = draw(st.sampled_from(["unit", "unit", "scaled", "zero", "bad"]))
    if normals == "scaled":
        nrm = unit * 1.01
    elif normals == "zero":
        nrm = np.zeros_like(unit)
    elif normals == "bad":
        nrm = draw(bad_rows(n))
    else:
        nrm = unit
    mu = draw(
        st.one_of(
            st.floats(0.0, 2.0),
            st.sampled_from([-0.1, math.nan, "0.5", [0.5] * 3, None, math.inf]),
        )
    )
    return f, nrm, mu


def check_cone_margin_and_in_cone(data, tol):
    f, nrm, mu = data
    m = outcome(cone_margin, f, nrm, mu)
    inside = outcome(in_cone, f, nrm, mu, tol=tol)
    if m is None:
        return
    f, nrm = np.asarray(f, dtype=float), np.asarray(nrm, dtype=float)
    fn = np.einsum("ij,ij->i", f, nrm)
    ft = np.linalg.norm(f - fn[:, None] * nrm, axis=1)
    mu_arr = np.broadcast_to(np.asarray(mu, dtype=float), fn.shape)
    # the distance of (f_n, |f_t|) to the cone's boundary ray t (1, μ)/√(1+μ²), t >= 0,
    # positive inside (|f_t| <= μ f_n)
    u = np.stack([np.ones_like(mu_arr), mu_arr]) / np.sqrt(1 + mu_arr**2)
    x = np.stack([fn, ft])
    s_ray = np.maximum(0.0, (x * u).sum(axis=0))
    gap = x - s_ray * u
    dist = np.hypot(gap[0], gap[1])  # (no underflow for tiny forces)
    want = np.where((ft <= mu_arr * fn) & (fn >= 0), dist, -dist)
    np.testing.assert_allclose(m, want, atol=1e-9 * (np.abs(f).max() + 1e-300))
    if inside is not None:
        np.testing.assert_array_equal(inside, m >= -float(tol))


@pytest.mark.slow
@contract(ci=200)
@given(data=cone_inputs(), tol=TOLS)
def test_cone_margin_and_in_cone(data, tol):
    check_cone_margin_and_in_cone(data, tol)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=cone_inputs(), tol=TOLS)
def test_cone_margin_and_in_cone_fuzz(data, tol):
    check_cone_margin_and_in_cone(data, tol)


def check_skew_stiffness_center_and_modified_forces(a, p, w, kp):
    out = outcome(skew, a)
    if out is not None:
        v = np.asarray(a, dtype=float)
        b = np.ones(v.shape)
        np.testing.assert_allclose(
            np.einsum("...ij,...j->...i", out, b),
            np.cross(v, b),
            atol=1e-12 * (np.abs(v).max() + 1),
        )
    rho_s = outcome(stiffness_center, p, w)
    if rho_s is not None:
        pts = np.asarray(p, dtype=float)
        weights = np.ones(3) if w is None else np.broadcast_to(np.asarray(w, dtype=float), (3,))
        np.testing.assert_allclose(
            rho_s, weights @ pts / weights.sum(), atol=1e-9 * (np.abs(pts).max() + 1e-300)
        )
    f = np.ones((3, 3))
    g = outcome(modified_forces, p, f, kp)
    if g is not None:
        pts = np.asarray(p, dtype=float)
        k = np.broadcast_to(np.asarray(kp, dtype=float), (3,))
        center = k @ pts / k.sum()
        np.testing.assert_allclose(
            g,
            f + k[:, None] * (pts - center),
            atol=1e-9 * (1 + np.abs(pts).max() * np.abs(k).max()),
        )


@pytest.mark.slow
@contract(ci=150)
@given(
    a=st.one_of(good_rows(1), good_rows(4), bad_rows(1), st.sampled_from([math.nan, 1.0, "x"])),
    p=rows(3),
    w=st.one_of(st.none(), st.floats(-1, 2), st.lists(st.floats(-1, 2), min_size=3, max_size=3)),
    kp=st.one_of(
        st.floats(-1, 100), st.just(math.nan), st.lists(st.floats(0, 100), min_size=3, max_size=3)
    ),
)
def test_skew_stiffness_center_and_modified_forces(a, p, w, kp):
    check_skew_stiffness_center_and_modified_forces(a, p, w, kp)


@pytest.mark.fuzz
@fuzzing(3000)
@given(
    a=st.one_of(good_rows(1), good_rows(4), bad_rows(1), st.sampled_from([math.nan, 1.0, "x"])),
    p=rows(3),
    w=st.one_of(st.none(), st.floats(-1, 2), st.lists(st.floats(-1, 2), min_size=3, max_size=3)),
    kp=st.one_of(
        st.floats(-1, 100), st.just(math.nan), st.lists(st.floats(0, 100), min_size=3, max_size=3)
    ),
)
def test_skew_stiffness_center_and_modified_forces_fuzz(a, p, w, kp):
    check_skew_stiffness_center_and_modified_forces(a, p, w, kp)


# -- regressions the contract found ------------------------------------------------------------
def test_a_ragged_list_is_a_grasp_error_in_every_entry_point():
    ragged = [[0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    for fn in (analyze_stability, lsv, stiffness_tensor):
        with pytest.raises(GraspError, match=r"^points: "):
            fn(ragged, np.ones((3, 3)))


@pytest.mark.parametrize("tiny", [1e-300, 1e-200, 1e-160])
def test_tiny_forces_are_judged_at_unit_size(tiny):
    """The invariants of sym M underflowed: unstable forces of 1e-300 N were called stable."""
    p = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 3.0]])
    f = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, tiny, 0.0]])
    K = reference_K(p, f)
    assert np.linalg.eigvalsh(0.5 * (K + K.T))[0] < 0  # a pure shear: unstable at any scale
    assert not analyze_stability(p, f).stable
    assert not analyze_batch(p[None], f[None], eigenvalues=False).stable[0]
    assert analyze_stability(p, -f * 0).stable  # zero forces: (marginally) stable


def test_gravity_lsv_names_points_when_the_geometry_is_too_large():
    p = np.array([[0.0, 0.0, 0.0], [0.0, 1e11, 0.0], [0.0, 0.0, 1e11]])
    with pytest.raises(GraspError, match=r"^points: "):
        gravity_lsv(p, [0.0, 0.0, 1.0])


# -- scenario files, mutated -------------------------------------------------------------------
SHIPPED = sorted(hc.scenario.configs_dir().glob("*.yaml")) if hasattr(hc, "scenario") else []
if not SHIPPED:
    from handctrl.scenario import configs_dir

    SHIPPED = sorted(configs_dir().glob("*.yaml"))

#: What a mutation writes in place of a value.
TOKENS = [
    "",
    "null",
    "-1",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e400",
    ".nan",
    ".inf",
    "-.inf",
    "'x'",
    '"5"',
    "[1, 2]",
    "[[1, 2, 3]]",
    "[]",
    "{}",
    "{a: 1}",
    "true",
    "no",
    "1e-300",
    "1e-3",
    "[.nan, 0, 0]",
    "[1e200, 0, 0]",
    "!!python/object:os.system",
    "&a [1]",
    "*a",
    "[1, 2",
    "0x10",
    "1_000",
    "2001-01-01",
    "~",
    "'café'",
    "|",
    "? [a]",
    "1j",
]


@st.composite
def mutated(draw: Any) -> tuple[Path, bytes]:
    """A shipped scenario with one to three line or byte mutations."""
    path = draw(st.sampled_from(SHIPPED))
    data = path.read_bytes()
    for _ in range(draw(st.integers(1, 3))):
        lines = data.split(b"\n")
        k = draw(st.integers(0, max(len(lines) - 1, 0)))
        kind = draw(
            st.sampled_from(
                [
                    "value",
                    "value",
                    "value",
                    "number",
                    "delete",
                    "duplicate",
                    "indent",
                    "key",
                    "bytes",
                    "truncate",
                ]
            )
        )
        line = lines[k]
        if kind == "value" and b":" in line:
            head = line.split(b":", 1)[0]
            lines[k] = head + b": " + draw(st.sampled_from(TOKENS)).encode()
        elif kind == "number":
            number = draw(
                st.one_of(
                    st.floats(allow_nan=False, allow_infinity=False),
                    st.sampled_from([1e12, 1.0000001e12, -1e-320, 5e-324]),
                )
            )
            lines[k] = re.sub(rb"-?\d+\.?\d*(e-?\d+)?", repr(number).encode(), line, count=1)
        elif kind == "delete":
            del lines[k]
        elif kind == "duplicate":
            lines.insert(k, line)
        elif kind == "indent":
            lines[k] = (b"  " + line) if draw(st.booleans()) else line[2:]
        elif kind == "key" and b":" in line:
            lines[k] = line.replace(b":", b"x:", 1)
        elif kind == "bytes":
            lines[k] = line + draw(st.binary(min_size=1, max_size=4))
        elif kind == "truncate":
            lines = lines[: k + 1]
        data = b"\n".join(lines)
    return path, data


def check_config_error(exc: ConfigError, path: Path, data: bytes) -> None:
    """One line naming the file, and the field and its line when it names them."""
    text = str(exc)
    assert "\n" not in text, text
    assert exc.file == str(path) and text.startswith(f"{path}: "), text
    if exc.field:
        assert exc.field in text, text
    if exc.line is not None:
        assert 1 <= exc.line <= data.count(b"\n") + 1, (exc.line, text)
        assert f"(line {exc.line})" in text


_HANDS: dict[str, Any] = {}


def _hand(name: str | None) -> Any:
    if name is None:
        return None
    if name not in _HANDS:
        from handctrl.hand import Hand

        _HANDS[name] = Hand.from_registry(name)
    return _HANDS[name]


def check_mutated_scenario_files(case, tmp_path_factory):
    from handctrl.scenario import build_scenario, load_config

    source, data = case
    path = tmp_path_factory.mktemp("mutated") / source.name
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            config = load_config(path)
            scenario = build_scenario(config, hand=_hand(config.hand))
        except ConfigError as exc:
            check_config_error(exc, path, data)
            return
    plan = scenario.grasp_plan
    if plan.force_plan.status != "infeasible":  # the result passes its own check
        assert plan.force_plan.check().ok, plan.force_plan.check().problems
    if plan.gains is not None and plan.gains.feasible:
        lo, hi = plan.gains.window
        assert lo <= plan.kp < hi


@pytest.mark.slow
@contract(ci=200)
@given(case=mutated())
def test_mutated_scenario_files(case, tmp_path_factory):
    check_mutated_scenario_files(case, tmp_path_factory)


@pytest.mark.fuzz
@fuzzing(4000)
@given(case=mutated())
def test_mutated_scenario_files_fuzz(case, tmp_path_factory):
    check_mutated_scenario_files(case, tmp_path_factory)


# -- the command line --------------------------------------------------------------------------
@st.composite
def command_lines(draw: Any, folder: Path) -> tuple[list[str], set[str]]:
    """A command line (valid or not) and the tokens an error about it may name."""
    names = [p.stem for p in SHIPPED]
    bare = ["paper_sphere_spatial", "paper_superellipse_planar"]
    source, data = draw(mutated())
    broken = folder / f"m_{source.name}"
    broken.write_bytes(data)
    latin = folder / "latin1.yaml"
    latin.write_bytes("name: café\n".encode("latin-1"))
    points = folder / "points.yaml"
    points.write_text(
        draw(
            st.sampled_from(
                [
                    "points: [[0.05, 0, 0], [-0.05, 0, 0]]\nforces: [[-1, 0, 0], [1, 0, 0]]\n",
                    "points: [[0.05, 0, 0], [-0.05, 0, 0]]\n",
                    "points: [[0.05, 0, 0]]\nforces: [[1, 0]]\n",
                    "forces: [[.nan, 0, 0]]\npoints: [[1, 0, 0]]\n",
                    "points: [[0.05, 0, 0], [-0.05, 0, 0]]\nforces: [[-1, 0, 0], [1, 0, 0]]\n"
                    "wrench: [0, 0, 0, 0, 0, 1e20]\n",
                ]
            )
        ),
        encoding="utf-8",
    )
    configs = [*names, str(broken), str(latin), str(folder / "missing.yaml"), str(folder), ""]
    numbers = ["0", "-1", "1e-3", "0.01", "nan", "inf", "1e308", "x", "1e-300", "3.5"]
    command = draw(
        st.sampled_from(
            [
                "analyze",
                "plan",
                "gains",
                "view",
                "simulate",
                "demo",
                "figures",
                "bench",
                "configs",
                "schema",
                "junk",
            ]
        )
    )
    argv: list[str] = [command]
    config = draw(st.sampled_from(configs))
    if command == "analyze":
        argv += [draw(st.sampled_from([*configs, str(points)]))]
        if draw(st.booleans()):
            argv += ["--tol", draw(st.sampled_from(numbers))]
        if draw(st.booleans()):
            argv += ["--planar"]
    elif command == "plan":
        argv += [config]
        for option, values in (
            ("--solver", ["daqp", "proxqp", "nosuch", ""]),
            ("--margin", numbers),
            ("--objective", ["norm", "margin", "best"]),
            (
                "--save",
                [str(folder / "p.json"), str(folder / "p.npz"), str(folder / "p.txt"), str(folder)],
            ),
        ):
            if draw(st.integers(0, 3)) == 0:
                argv += [option, draw(st.sampled_from(values))]
    elif command == "gains":
        argv += [config]
        for option in ("--disturbance", "--rotation"):
            if draw(st.booleans()):
                argv += [option, draw(st.sampled_from(numbers))]
    elif command == "view":
        argv += [draw(st.sampled_from([*bare, str(broken), str(latin)]))]
        argv += ["--html", draw(st.sampled_from([str(folder / "v.html"), str(folder)]))]
        if draw(st.integers(0, 4)) == 0:
            argv += ["--png", str(folder / "v.png")]  # Chromium is missing (below)
    elif command == "simulate":
        argv += [draw(st.sampled_from([*bare, str(broken), "allegro_sphere"]))]
        argv += ["--duration", draw(st.sampled_from(["0.05", "0.2", *numbers]))]
        if draw(st.integers(0, 3)) == 0:
            argv += ["--engine", draw(st.sampled_from(["mujoco", "bogus"]))]
    elif command == "demo":  # only what fails fast: a full demo is a test of its own
        argv += draw(
            st.sampled_from(
                [
                    ["--ticks", "0"],
                    ["--ticks", "-5"],
                    ["--ticks", "x"],
                    ["--out", str(points)],
                    ["--config", str(latin)],
                    ["--config", str(broken), "--ticks", "0"],
                ]
            )
        )
    elif command == "figures":
        argv += draw(st.sampled_from([[str(points)], [str(folder), "--format", "gif"]]))
    elif command == "bench":
        argv += ["--bogus"]
    elif command == "configs":
        if draw(st.booleans()):
            argv += [
                "--copy",
                draw(st.sampled_from([*names, "nosuch", str(broken)])),
                draw(st.sampled_from([str(folder / "copy"), str(points)])),
            ]
    elif command == "schema":
        argv += draw(
            st.sampled_from(
                [
                    [],
                    ["forces"],
                    ["bogus"],
                    ["--markdown"],
                    ["--output", str(folder / "s.json")],
                    ["--output", str(folder / "s.txt")],
                    ["--markdown", "--output", str(folder / "s.md")],
                ]
            )
        )
    else:
        argv = draw(
            st.sampled_from([["--frobnicate"], [], ["plan"], ["gains", "x", "--disturbance"]])
        )
    if argv and argv[0] != "junk" and draw(st.booleans()):
        argv.append("--json")
    if command == "junk":  # a usage error: argparse names what is missing or unknown
        return argv, {"COMMAND", "config", "--frobnicate", "argument", "--disturbance"}
    named = {a.lstrip("-") for a in argv[1:] if a and a != "--json"} | {str(broken), str(latin)}
    named |= {repr(a) for a in argv[1:]}
    return argv, named


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    from handctrl.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: usage errors and --help
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


def check_every_command(data, tmp_path_factory, monkeypatch):
    import json

    folder = tmp_path_factory.mktemp("cli")
    monkeypatch.setenv("HANDCTRL_CHROMIUM", str(folder / "no-chromium"))
    argv, named = data.draw(command_lines(folder))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, out, err = run_cli(argv)
    assert "Traceback" not in err, (argv, err)
    assert code in (0, 1, 2), (argv, code, err)
    if code == 2:
        assert err.count("\n") == 1 and err.endswith("\n"), (argv, err)
        assert "error" in err, (argv, err)
        assert any(token in err for token in named if token), (argv, err)
        found = re.search(r"\(line (\d+)\)", err)
        if found and argv[1:2] and Path(argv[1]).is_file():
            assert int(found.group(1)) <= Path(argv[1]).read_bytes().count(b"\n") + 1
    elif "--json" in argv and out.strip():
        json.loads(out, parse_constant=lambda c: pytest.fail(f"{argv}: {c} in the JSON output"))


@pytest.mark.slow
@contract(ci=120)
@given(data=st.data())
def test_every_command(data, tmp_path_factory, monkeypatch):
    check_every_command(data, tmp_path_factory, monkeypatch)


@pytest.mark.fuzz
@fuzzing(3000)
@given(data=st.data())
def test_every_command_fuzz(data, tmp_path_factory, monkeypatch):
    check_every_command(data, tmp_path_factory, monkeypatch)


def test_tiny_forces_outside_the_cone_have_a_negative_margin():
    """cone_distance: |f| of a tiny force pulling away underflowed to -0.0 ("on the surface")."""
    m = cone_margin([[0.0, 0.0, 7e-274]], [[0.0, 0.0, -1.0]], 0.0)
    assert m[0] == pytest.approx(-7e-274, rel=1e-12) and m[0] < 0


def test_a_subnormal_disturbance_is_refused_or_answered():
    """translational_limits: margin / (w d) overflowed (a RuntimeWarning) for d = 5e-324 m."""
    from handctrl.cases import paper_sphere

    c = paper_sphere(np.pi / 4, fn=1.0, ft=0.0)
    refused: GraspError | None = None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            gb = hc.gain_bounds(c.grasp(0.2, f_min=0.0), c.forces, disturbance=5e-324)
        except GraspError as exc:
            refused = exc
    if refused is not None:
        assert refused.argument == "disturbance"
    else:
        assert gb.upper > 0


def test_a_force_nearly_along_its_normal_keeps_its_tangential_part():
    """normal_parts took |f_t| = √(|f|² − f_n²), which cancels: 1e-9 N of tangential force on
    1 N read as 0 (or as 2e-8 N), wrong against a μ = 0 cone by 20×."""
    m = cone_margin([[0.0, 1e-9, 1.0]], [[0.0, 0.0, 1.0]], 0.0)
    assert m[0] == pytest.approx(-1e-9, rel=1e-6)
    m = cone_margin([[3e-9, 0.0, 2.0]], [[0.0, 0.0, 1.0]], 1e-9)
    assert m[0] == pytest.approx((2e-9 - 3e-9) / math.sqrt(1 + 1e-18), rel=1e-6)
