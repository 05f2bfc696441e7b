r"""The certificate of planned forces, computed by compiled code (Numba, extra ``fast``): what
:func:`~handctrl.planning.planner.conclude` derives from the kernel's forces, in one pass.

:func:`certify` takes the forces the kernel (:mod:`~handctrl.planning.compiled`) found and writes
into one flat array (the offsets ``C_*`` below, for n contacts):

- the forces moved onto their true cones and normal-force bounds where the solver's tolerance left
  them outside (:func:`~handctrl.planning.kernel.onto_cones`,
  :func:`~handctrl.planning.kernel.onto_normal_bounds`), and their stiffness data — M, the eigenpairs of
  sym K by the closed-form 3 × 3 solution, σ (:func:`~handctrl.planning.kernel.stiffness_data`:
  the kernel's own when the forces did not move);
- the L-S-V report (:func:`~handctrl.theory.stability.stability_report`: L, S, V of eqs. 10–12,
  the verdict of conditions 14–16 with the tolerance tol·σ, the asymmetry, the net force and
  moment with the wrench and whether they balance);
- the measured fields of the plan (:func:`~handctrl.planning.result.make_plan`: the residual
  G f + w and its relative size, the normal and tangential parts, the true-cone margins, eq. 46);
- the row verdict of an array batch (:func:`~handctrl.planning.kernel.certified_stable`).

Each block is a transliteration of the numpy function it names (its one home), in the same
order of floating-point operations where that is cheap; ``tests/planning/test_compiled_report.py``
compares them array by array. :func:`fields` reads the array back as the fields of a
:class:`~handctrl.ForcePlan` and its :class:`~handctrl.StabilityReport` (views, no copies).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from handctrl._validation import FloatArray
from handctrl.planning import compiled_rows as cr
from handctrl.theory.stability import EQUILIBRIUM_TOL, TINY_SCALE

__all__ = [
    "N_SCALARS",
    "certificate_size",
    "certify",
    "fields",
    "offsets",
    "stiffness",
]

#: The scalars at the end of the certificate, in this order: L, S, V, λ_min, asymmetry, σ,
#: the relative residual, the report's verdict, the batch verdict, force and moment balance,
#: whether the forces were moved onto their cones (booleans as 0.0 / 1.0).
S_L, S_S, S_V, S_MARGIN, S_ASYM, S_SCALE, S_RESID, S_STABLE, S_CERT, S_FORCE, S_MOMENT, S_MOVED = (
    range(12)
)
N_SCALARS = 12


@njit(cache=True)
def offsets(n: int) -> tuple:
    """The offsets of the blocks of a certificate of n contacts: forces (3n), eigenvalues (3),
    eigenvectors as columns (9), net force (3), net moment (3), residual (6), normal parts (n),
    tangential parts (n), cone margins (n), M (9), the scalars (:data:`N_SCALARS`).
    """
    f = 0
    e = 3 * n
    u = e + 3
    nf = u + 9
    nm = nf + 3
    res = nm + 3
    fn = res + 6
    ft = fn + n
    cm = ft + n
    mm = cm + n
    sc = mm + 9
    return f, e, u, nf, nm, res, fn, ft, cm, mm, sc


def certificate_size(n: int) -> int:
    """The length of the certificate array of n contacts."""
    return 6 * n + 33 + N_SCALARS


@njit(cache=True)
def _invariants(
    m00: float,
    m01: float,
    m02: float,
    m10: float,
    m11: float,
    m12: float,
    m20: float,
    m21: float,
    m22: float,
) -> tuple:
    """:func:`~handctrl.theory.stability.invariants`: (tr M, ½(tr²M − tr M²), det M)."""
    L = m00 + m11 + m22
    S = (m00 * m11 - m01 * m10) + (m00 * m22 - m02 * m20) + (m11 * m22 - m12 * m21)
    V = (
        m00 * (m11 * m22 - m12 * m21)
        - m01 * (m10 * m22 - m12 * m20)
        + m02 * (m10 * m21 - m11 * m20)
    )
    return L, S, V


@njit(cache=True)
def _shifted(L: float, S: float, V: float, delta: float) -> bool:
    """:func:`~handctrl.theory.stability.shifted_verdict` (conditions 14–16 of sym K + δI)."""
    e1 = 2.0 * L
    e2 = L * L + S
    e3 = L * S - V
    c1 = e1 + 3.0 * delta
    c2 = e2 + 2.0 * delta * e1 + 3.0 * delta * delta
    c3 = e3 + delta * e2 + delta * delta * e1 + delta**3
    return c1 >= 0.0 and c2 >= 0.0 and c3 >= 0.0


@njit(cache=True)
def _norm3(a: float, b: float, c: float) -> float:
    """``np.linalg.norm`` of a 3-vector (the sum of squares, then its root)."""
    return math.sqrt(a * a + b * b + c * c)


@njit(cache=True)
def stiffness(p: FloatArray, f: FloatArray, M: FloatArray, V: FloatArray) -> tuple:
    """:func:`~handctrl.planning.kernel.stiffness_data` of forces f (n, 3) at points p: M = Σ ρ_i
    f_iᵀ written to ``M`` (3, 3), the eigenpairs of sym K = L I − sym M (eq. 3) by the
    closed-form solution (eigenvectors to the rows of ``V``); (λ0, λ1, λ2, σ = Σ|ρ_i||f_i|).
    """
    n = p.shape[0]
    for a in range(3):
        for c in range(3):
            s = 0.0
            for i in range(n):
                s += p[i, a] * f[i, c]
            M[a, c] = s
    L = M[0, 0] + M[1, 1] + M[2, 2]
    w = cr.eigh3(
        L - M[0, 0],
        -0.5 * (M[0, 1] + M[1, 0]),
        -0.5 * (M[0, 2] + M[2, 0]),
        L - M[1, 1],
        -0.5 * (M[1, 2] + M[2, 1]),
        L - M[2, 2],
        V,
    )
    scale = 0.0
    for i in range(n):
        pn = math.sqrt(p[i, 0] * p[i, 0] + p[i, 1] * p[i, 1] + p[i, 2] * p[i, 2])
        fs = f[i, 0] * f[i, 0] + f[i, 1] * f[i, 1] + f[i, 2] * f[i, 2]
        scale += pn * math.sqrt(fs)
    return w[0], w[1], w[2], scale


@njit(cache=True)
def certify(
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    forces: FloatArray,
    M: FloatArray,
    lam: FloatArray,
    V: FloatArray,
    sigma: float,
    known: bool,
    target: float,
    tol: float,
    reach: float,
    w_scale: float,
    out: FloatArray,
) -> None:
    """Write the certificate of the kernel's ``forces`` (n, 3) into ``out`` (module docstring).

    ``known``: M, the eigenpairs (λ ascending (3,), unit vectors as the rows of V) and σ are
    those of ``forces`` (the kernel's last iterate); they are recomputed otherwise, and when the
    forces move onto their cones or normal-force bounds (f_min, f_max (n,) [N]). ``target`` is
    the margin of the batch verdict; ``reach`` R and ``w_scale`` |w_f| + |w_m|/R those of the
    grasp. Not planar.
    """
    n = p.shape[0]
    o_f, o_e, o_u, o_nf, o_nm, o_res, o_fn, o_ft, o_cm, o_mm, o_sc = offsets(n)
    # onto_cones: normal_parts, then the forces outside their true cones moved onto them;
    # onto_normal_bounds: then those outside f_min <= f·n <= f_max moved onto the bound
    moved = False
    for i in range(n):
        f0, f1, f2 = forces[i, 0], forces[i, 1], forces[i, 2]
        n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
        fn = f0 * n0 + f1 * n1 + f2 * n2
        t0, t1, t2 = f0 - fn * n0, f1 - fn * n1, f2 - fn * n2
        ft = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        if ft > mu[i] * fn:
            moved = True
            if fn <= 0.0:
                f0 = f1 = f2 = 0.0
            else:
                k = mu[i] * fn / ft
                f0, f1, f2 = fn * n0 + t0 * k, fn * n1 + t1 * k, fn * n2 + t2 * k
        fn = f0 * n0 + f1 * n1 + f2 * n2
        if fn > f_max[i]:
            moved = True
            k = f_max[i] / fn
            f0, f1, f2 = f0 * k, f1 * k, f2 * k
        elif fn < f_min[i]:
            moved = True
            k = f_min[i] - fn
            f0, f1, f2 = f0 + k * n0, f1 + k * n1, f2 + k * n2
        out[o_f + 3 * i] = f0
        out[o_f + 3 * i + 1] = f1
        out[o_f + 3 * i + 2] = f2
    f = out[o_f : o_f + 3 * n].reshape((n, 3))
    mm = out[o_mm : o_mm + 9].reshape((3, 3))
    U = out[o_u : o_u + 9].reshape((3, 3))
    if known and not moved:
        for a in range(3):
            out[o_e + a] = lam[a]
            for c in range(3):
                mm[a, c] = M[a, c]
                U[a, c] = V[c, a]
        scale = sigma
    else:  # stiffness_data
        Vs = np.empty((3, 3))
        w0, w1, w2, scale = stiffness(p, f, mm, Vs)
        out[o_e], out[o_e + 1], out[o_e + 2] = w0, w1, w2
        for a in range(3):
            for c in range(3):
                U[a, c] = Vs[c, a]
    # stability_report (not planar)
    m00, m01, m02 = mm[0, 0], mm[0, 1], mm[0, 2]
    m10, m11, m12 = mm[1, 0], mm[1, 1], mm[1, 2]
    m20, m21, m22 = mm[2, 0], mm[2, 1], mm[2, 2]
    L, S, Vd = _invariants(m00, m01, m02, m10, m11, m12, m20, m21, m22)
    delta = tol * scale
    mo0, mo1, mo2 = m12 - m21, m20 - m02, m01 - m10
    asym = 0.5 * math.sqrt(mo0 * mo0 + mo1 * mo1 + mo2 * mo2)
    fo0, fo1, fo2 = 0.0, 0.0, 0.0
    load_f = 0.0
    force_sum = 0.0
    for i in range(n):
        fo0 += f[i, 0]
        fo1 += f[i, 1]
        fo2 += f[i, 2]
        load_f += math.sqrt(f[i, 0] * f[i, 0] + f[i, 1] * f[i, 1] + f[i, 2] * f[i, 2])
    fo0, fo1, fo2 = fo0 + wrench[0], fo1 + wrench[1], fo2 + wrench[2]
    mo0, mo1, mo2 = mo0 + wrench[3], mo1 + wrench[4], mo2 + wrench[5]
    load_f += _norm3(wrench[0], wrench[1], wrench[2])
    load_m = scale + _norm3(wrench[3], wrench[4], wrench[5])
    eq_tol = max(EQUILIBRIUM_TOL, tol)
    force_ok = _norm3(fo0, fo1, fo2) <= eq_tol * load_f
    moment_ok = _norm3(mo0, mo1, mo2) <= eq_tol * load_m
    s00, s11, s22 = m00, m11, m22
    s01, s02, s12 = 0.5 * (m01 + m10), 0.5 * (m02 + m20), 0.5 * (m12 + m21)
    # certified_stable (the batch verdict): the shifted conditions without rescaling
    Ls, Ss, Vs_ = _invariants(s00, s01, s02, s01, s11, s12, s02, s12, s22)
    lam0 = out[o_e]
    batch_ok = _shifted(Ls, Ss, Vs_, delta) and lam0 >= target - delta
    d = delta
    if scale < TINY_SCALE:  # judged at unit size: the invariants would underflow
        unit = max(
            max(abs(s00), abs(s01), abs(s02), abs(s11), abs(s12), abs(s22)),
            delta,
        )
        if unit == 0.0:
            unit = 1.0
        s00, s01, s02, s11, s12, s22 = (
            s00 / unit,
            s01 / unit,
            s02 / unit,
            s11 / unit,
            s12 / unit,
            s22 / unit,
        )
        d = delta / unit
        Ls, Ss, Vs_ = _invariants(s00, s01, s02, s01, s11, s12, s02, s12, s22)
    stable = _shifted(Ls, Ss, Vs_, d)
    # the measured fields (result._measured): normal parts, residual, cone margins
    for i in range(n):
        n0, n1, n2 = normals[i, 0], normals[i, 1], normals[i, 2]
        fn = f[i, 0] * n0 + f[i, 1] * n1 + f[i, 2] * n2
        t0, t1, t2 = f[i, 0] - fn * n0, f[i, 1] - fn * n1, f[i, 2] - fn * n2
        ft = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        out[o_fn + i] = fn
        out[o_ft + i] = ft
        force_sum += math.sqrt(fn * fn + ft * ft)
        m = mu[i]
        if m * ft + fn >= 0.0:  # cone_distance
            out[o_cm + i] = (m * fn - ft) / math.sqrt(1.0 + m * m)
        else:
            out[o_cm + i] = -math.hypot(fn, ft)
    out[o_nf], out[o_nf + 1], out[o_nf + 2] = fo0, fo1, fo2
    out[o_nm], out[o_nm + 1], out[o_nm + 2] = mo0, mo1, mo2
    out[o_res], out[o_res + 1], out[o_res + 2] = fo0, fo1, fo2
    out[o_res + 3], out[o_res + 4], out[o_res + 5] = mo0, mo1, mo2
    rf = fo0**2 + fo1**2 + fo2**2  # result._residual_ratio
    rm = (mo0**2 + mo1**2 + mo2**2) / reach**2
    resid = (rf + rm) ** 0.5 / max(force_sum + w_scale, 1e-12)
    out[o_sc + S_L] = L
    out[o_sc + S_S] = S
    out[o_sc + S_V] = Vd
    out[o_sc + S_MARGIN] = lam0
    out[o_sc + S_ASYM] = asym
    out[o_sc + S_SCALE] = scale
    out[o_sc + S_RESID] = resid
    out[o_sc + S_STABLE] = 1.0 if stable else 0.0
    out[o_sc + S_CERT] = 1.0 if batch_ok else 0.0
    out[o_sc + S_FORCE] = 1.0 if force_ok else 0.0
    out[o_sc + S_MOMENT] = 1.0 if moment_ok else 0.0
    out[o_sc + S_MOVED] = 1.0 if moved else 0.0


_OFFSETS: dict[int, tuple[int, ...]] = {}


def fields(out: FloatArray, n: int, tol: float) -> tuple[dict[str, Any], dict[str, Any]]:
    """The fields of a :class:`~handctrl.StabilityReport` (not planar, with ``tol``) and the
    measured fields of a :class:`~handctrl.ForcePlan` (``forces``, ``residual``,
    ``residual_norm``, ``cone_margins``, ``normal_forces``, ``tangential_forces``) of a
    certificate ``out`` of n contacts: views of it.
    """
    o = _OFFSETS.get(n)
    if o is None:
        o = _OFFSETS[n] = tuple(int(x) for x in offsets(n))
    o_f, o_e, o_u, o_nf, o_nm, o_res, o_fn, o_ft, o_cm, _, o_sc = o
    L, S, V, margin, asym, scale, resid, stable, _, force_ok, moment_ok, _ = out[
        o_sc : o_sc + N_SCALARS
    ].tolist()
    report = {
        "L": L,
        "S": S,
        "V": V,
        "eigenvalues": out[o_e : o_e + 3],
        "eigenvectors": out[o_u : o_u + 9].reshape(3, 3),
        "margin": margin,
        "stable": stable != 0.0,
        "asymmetry": asym,
        "net_force": out[o_nf : o_nf + 3],
        "net_moment": out[o_nm : o_nm + 3],
        "force_balanced": force_ok != 0.0,
        "moment_balanced": moment_ok != 0.0,
        "scale": scale,
        "planar": False,
        "tol": tol,
    }
    measured = {
        "forces": out[o_f : o_f + 3 * n].reshape(n, 3),
        "residual": out[o_res : o_res + 6],
        "residual_norm": resid,
        "cone_margins": out[o_cm : o_cm + n],
        "normal_forces": out[o_fn : o_fn + n],
        "tangential_forces": out[o_ft : o_ft + n],
    }
    return report, measured
