r"""The rows of one grasp's QP, written by compiled code into preallocated arrays: the compiled
twin of :class:`~handctrl.planning.qp.Layout` (``objective="norm"``) for the cut loop of
:mod:`~handctrl.planning.compiled`.

The arrays and their row layout are the layout's, value for value (its docstring has the
table): equilibrium rows from the contact tensor J_c (eq. 24) with its null directions dropped,
the inner N-facet pyramids (:func:`~handctrl.theory.friction.pyramid_rows`) and the outer ones on
the same angles (:func:`~handctrl.planning.cones.cone_rows`), the normal-force bounds, the trace
row of condition (14) and a ring of stability cuts
(:func:`~handctrl.theory.stability.directional_stiffness_row`), all in the scaled variables
z = f / F. Each function is a transliteration of the numpy code it names, in the same order of
floating-point operations where that is cheap, so that both paths agree to rounding
(``tests/planning/test_compiled.py`` compares them array by array). The closed-form 3 × 3
eigen-solution is :func:`~handctrl.theory.eigen.eigh3`'s, line for line.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from handctrl._validation import FloatArray

__all__ = [
    "GEO_EMPTY",
    "GEO_F",
    "GEO_L_NORM",
    "GEO_REACH",
    "GEO_WRENCH_OK",
    "GEO_WRENCH_SCALE",
    "INF",
    "INT_CUTS",
    "INT_KEPT",
    "INT_NEXT",
    "INT_RANK",
    "INT_WARM",
    "Rows",
    "add_cuts",
    "bounds_and_refresh",
    "eigh3",
    "load_rows",
    "new_rows",
    "refresh",
    "reload_rows",
    "set_cones",
    "set_wrench",
]

#: "No bound" (:data:`handctrl.planning.qp.INF`).
INF = 1e30
#: :data:`handctrl.theory.decomposition.COLLINEAR_TOL`.
COLLINEAR_TOL = 1e-10
#: :data:`handctrl.planning.qp.WRENCH_TOL`.
WRENCH_TOL = 1e-9
_TWO_PI_3 = 2.0 * math.pi / 3.0


#: Indices of the float scalars of :class:`Rows` (``Rows.geo``): R = max|ρ_i| [m], the force
#: unit F [N], |∂L/∂f| = sqrt(Σ|ρ_i|²), |w_f| + |w_m|/R [N], 1.0 when the wrench has no part
#: the contacts cannot balance, 1.0 when the problem has no load at all (F = 0).
GEO_REACH, GEO_F, GEO_L_NORM, GEO_WRENCH_SCALE, GEO_WRENCH_OK, GEO_EMPTY = range(6)
#: Indices of the integer scalars of :class:`Rows` (``Rows.ints``): the equilibrium rank r, the
#: cut rows in use, the ring's next slot, the moment rows (r − 3), and 1 when the solver's state
#: beside the rows is that of their last solve on the inner pyramids (the kernel's warm start).
INT_RANK, INT_CUTS, INT_NEXT, INT_KEPT, INT_WARM = range(5)


class Rows(NamedTuple):
    """One grasp's QP (``objective="norm"``), preallocated for n contacts and N facets."""

    A: FloatArray  #: (6 + nN + n + 1 + capacity, 3n) unit rows
    lo: FloatArray  #: lower bounds
    up: FloatArray  #: upper bounds
    q: FloatArray  #: (3n,) the linear term −f_ref / F
    inner: FloatArray  #: (nN, 3) inner pyramid rows
    outer: FloatArray  #: (nN, 3) outer pyramid rows on the same angles
    cut_norm: FloatArray  #: (capacity,) |c| of each cut
    cut_aim: FloatArray  #: (capacity,) each cut's aim above ε [N·m/rad]
    W: FloatArray  #: (3, 3) moment rows Λ^{-1/2} Qᵀ (kept directions first)
    null: FloatArray  #: (3, 3) J_c's null directions (rows 0 .. 2 − kept)
    moment: FloatArray  #: (3,) −w_m + ρ_c × w_f [N·m]
    pnorm: FloatArray  #: (n,) |ρ_i| [m]
    cm: FloatArray  #: (n,) cone margins δ_i [N]
    geo: FloatArray  #: float scalars (``GEO_*``)
    ints: np.ndarray  #: int64 scalars (``INT_*``)


@njit(cache=True)
def new_rows(n: int, facets: int, capacity: int) -> Rows:
    """Arrays for a grasp of n contacts, N = ``facets`` and ``capacity`` cut rows."""
    m = 6 + n * facets + n + 1 + capacity
    return Rows(
        np.zeros((m, 3 * n)),
        np.full(m, -INF),
        np.full(m, INF),
        np.zeros(3 * n),
        np.zeros((n * facets, 3)),
        np.zeros((n * facets, 3)),
        np.ones(capacity),
        np.zeros(capacity),
        np.zeros((3, 3)),
        np.zeros((3, 3)),
        np.zeros(3),
        np.zeros(n),
        np.zeros(n),
        np.zeros(8),
        np.zeros(8, dtype=np.int64),
    )


# -- the closed-form 3 × 3 eigen-solution (handctrl.theory.eigen.eigh3, line for line) -----------
@njit(cache=True)
def _cross(a0: float, a1: float, a2: float, b0: float, b1: float, b2: float) -> tuple:
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


@njit(cache=True)
def _isolated_vector(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float, lam: float
) -> tuple:
    r0 = (a00 - lam, a01, a02)
    r1 = (a01, a11 - lam, a12)
    r2 = (a02, a12, a22 - lam)
    best, size = (1.0, 0.0, 0.0), 0.0
    for c in (
        _cross(r0[0], r0[1], r0[2], r1[0], r1[1], r1[2]),
        _cross(r0[0], r0[1], r0[2], r2[0], r2[1], r2[2]),
        _cross(r1[0], r1[1], r1[2], r2[0], r2[1], r2[2]),
    ):
        s = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        if s > size:
            best, size = c, s
    if size == 0.0:
        return (1.0, 0.0, 0.0)
    k = 1.0 / math.sqrt(size)
    return (best[0] * k, best[1] * k, best[2] * k)


@njit(cache=True)
def _sorted_diagonal(a00: float, a11: float, a22: float, V: FloatArray) -> tuple:
    """The diagonal case of eigh3: a stable sort of (a_kk, e_k), as Python's ``sorted``."""
    vals = (a00, a11, a22)
    o0, o1, o2 = 0, 1, 2  # an insertion sort of the indices (stable, as sorted's)
    if vals[o1] < vals[o0]:
        o0, o1 = o1, o0
    if vals[o2] < vals[o1]:
        o1, o2 = o2, o1
        if vals[o1] < vals[o0]:
            o0, o1 = o1, o0
    for c in range(3):
        V[0, c] = 1.0 if c == o0 else 0.0
        V[1, c] = 1.0 if c == o1 else 0.0
        V[2, c] = 1.0 if c == o2 else 0.0
    return (vals[o0], vals[o1], vals[o2])


@njit(cache=True)
def eigh3(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float, V: FloatArray
) -> tuple:
    r"""Eigenvalues (ascending, a 3-tuple) of a symmetric 3 × 3 matrix, its unit eigenvectors
    written to the rows of V (3, 3): :func:`handctrl.theory.eigen.eigh3` compiled.
    """
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    off = a01 * a01 + a02 * a02 + a12 * a12
    p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off) / 6.0
    if p2 <= 0.0 or off <= 1e-300 * p2:
        return _sorted_diagonal(a00, a11, a22, V)
    p = math.sqrt(p2)
    det = (
        b00 * (b11 * b22 - a12 * a12)
        - a01 * (a01 * b22 - a12 * a02)
        + a02 * (a01 * a12 - b11 * a02)
    )
    r = min(1.0, max(-1.0, det / (2.0 * p * p2)))
    phi = math.acos(r) / 3.0
    top = r >= 0.0
    lam = q + 2.0 * p * math.cos(phi if top else phi + _TWO_PI_3)
    v = _isolated_vector(a00, a01, a02, a11, a12, a22, lam)
    if abs(v[0]) <= abs(v[1]) and abs(v[0]) <= abs(v[2]):
        u = _cross(v[0], v[1], v[2], 1.0, 0.0, 0.0)
    elif abs(v[1]) <= abs(v[2]):
        u = _cross(v[0], v[1], v[2], 0.0, 1.0, 0.0)
    else:
        u = _cross(v[0], v[1], v[2], 0.0, 0.0, 1.0)
    k = 1.0 / math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    u = (u[0] * k, u[1] * k, u[2] * k)
    w = _cross(v[0], v[1], v[2], u[0], u[1], u[2])
    Au = (
        a00 * u[0] + a01 * u[1] + a02 * u[2],
        a01 * u[0] + a11 * u[1] + a12 * u[2],
        a02 * u[0] + a12 * u[1] + a22 * u[2],
    )
    Aw = (
        a00 * w[0] + a01 * w[1] + a02 * w[2],
        a01 * w[0] + a11 * w[1] + a12 * w[2],
        a02 * w[0] + a12 * w[1] + a22 * w[2],
    )
    a = u[0] * Au[0] + u[1] * Au[1] + u[2] * Au[2]
    b = w[0] * Au[0] + w[1] * Au[1] + w[2] * Au[2]
    c = w[0] * Aw[0] + w[1] * Aw[1] + w[2] * Aw[2]
    m, d = 0.5 * (a + c), 0.5 * (a - c)
    h = math.hypot(d, b)
    theta = 0.5 * math.atan2(b, d)
    ct, st = math.cos(theta), math.sin(theta)
    e_hi = (ct * u[0] + st * w[0], ct * u[1] + st * w[1], ct * u[2] + st * w[2])
    e_lo = (ct * w[0] - st * u[0], ct * w[1] - st * u[1], ct * w[2] - st * u[2])
    if top:  # (the same sort as there, on scalars and tuples: no list is allocated)
        w0, w1, w2 = m - h, m + h, lam
        v0, v1, v2 = e_lo, e_hi, v
    else:
        w0, w1, w2 = lam, m - h, m + h
        v0, v1, v2 = v, e_lo, e_hi
    if w1 < w0:
        w0, w1, v0, v1 = w1, w0, v1, v0
    if w2 < w1:
        w1, w2, v1, v2 = w2, w1, v2, v1
        if w1 < w0:
            w0, w1, v0, v1 = w1, w0, v1, v0
    V[0, 0], V[0, 1], V[0, 2] = v0[0], v0[1], v0[2]
    V[1, 0], V[1, 1], V[1, 2] = v1[0], v1[1], v1[2]
    V[2, 0], V[2, 1], V[2, 2] = v2[0], v2[1], v2[2]
    return (w0, w1, w2)


# -- geometry -----------------------------------------------------------------------------------
@njit(cache=True)
def _pyramids(rows: Rows, normals: FloatArray, mu: FloatArray, facets: int) -> None:
    """Inner rows (``pyramid_rows``) and outer rows on the regular angles (``cone_rows``)."""
    n = normals.shape[0]
    mu_scale = math.cos(math.pi / facets)
    for i in range(n):
        nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
        sign = 1.0 if nz >= 0.0 else -1.0  # tangents(): Duff et al.
        a = -1.0 / (sign + nz)
        b = nx * ny * a
        t1 = (1.0 + sign * nx * nx * a, sign * b, -sign * nx)
        t2 = (b, sign + ny * ny * a, -ny)
        mu_in = mu[i] * mu_scale
        inv_in = math.sqrt(1.0 + mu_in**2)
        inv_out = math.sqrt(1.0 + mu[i] * mu[i])
        for k in range(facets):
            ang = 2.0 * np.pi * k / facets
            ca, sa = math.cos(ang), math.sin(ang)
            theta = (2.0 * k + 1.0) * np.pi / facets
            ct, st = math.cos(theta), math.sin(theta)
            for c in range(3):
                nc = normals[i, c]
                rows.inner[i * facets + k, c] = (ca * t1[c] + sa * t2[c] - mu_in * nc) / inv_in
                rows.outer[i * facets + k, c] = (ct * t1[c] + st * t2[c] - mu[i] * nc) / inv_out


@njit(cache=True)
def set_cones(rows: Rows, outer: bool, facets: int) -> None:
    """Write the inner (or the outer) pyramid rows into A (``Layout.set_cone_rows``)."""
    src = rows.outer if outer else rows.inner
    off = rows.ints[INT_RANK]
    for j in range(src.shape[0]):
        i = j // facets
        for c in range(3):
            rows.A[off + j, 3 * i + c] = src[j, c]


@njit(cache=True)
def _equilibrium(
    rows: Rows, p: FloatArray, center: tuple, lam: tuple, V: FloatArray, reach: float
) -> int:
    """The moment rows of ``Layout._load_equilibrium`` and the null directions; the rank r."""
    n = p.shape[0]
    top = lam[2]
    kept = 0
    nulls = 0
    for k in range(3):
        keep = top > (1e-12 * reach) ** 2 and lam[k] > COLLINEAR_TOL * top
        if keep:
            for c in range(3):
                rows.W[kept, c] = V[k, c] / math.sqrt(lam[k])
            kept += 1
        else:
            for c in range(3):
                rows.null[nulls, c] = V[k, c]
            nulls += 1
    A = rows.A
    for i in range(n):
        r0, r1, r2 = p[i, 0] - center[0], p[i, 1] - center[1], p[i, 2] - center[2]
        for k in range(kept):
            w0, w1, w2 = rows.W[k, 0], rows.W[k, 1], rows.W[k, 2]
            # (W D)[k, 3i + c] with D f = Σ r_i × f_i
            A[3 + k, 3 * i] = w1 * r2 + w2 * -r1
            A[3 + k, 3 * i + 1] = w0 * -r2 + w2 * r0
            A[3 + k, 3 * i + 2] = w0 * r1 + w1 * -r0
    rows.ints[INT_KEPT] = kept
    return 3 + kept


@njit(cache=True)
def load_rows(
    rows: Rows,
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    facets: int,
    capacity: int,
) -> None:
    """``Layout.load`` + ``Layout.set_bounds`` of one grasp (no cuts, inner pyramids)."""
    n = p.shape[0]
    A, geo, ints = rows.A, rows.geo, rows.ints
    A[:, :] = 0.0
    rows.lo[:] = -INF
    rows.up[:] = INF
    most = 0.0
    for i in range(n):
        s = p[i, 0] * p[i, 0] + p[i, 1] * p[i, 1] + p[i, 2] * p[i, 2]
        most = max(most, s)
        rows.pnorm[i] = math.sqrt(s)
    reach = max(math.sqrt(most), 1e-12)
    cx, cy, cz = 0.0, 0.0, 0.0
    for i in range(n):
        cx += p[i, 0]
        cy += p[i, 1]
        cz += p[i, 2]
    center = (cx / n, cy / n, cz / n)
    S = np.zeros((3, 3))  # rᵀ r of the centred points
    for i in range(n):
        for a in range(3):
            for c in range(3):
                S[a, c] += (p[i, a] - center[a]) * (p[i, c] - center[c])
    tr = S[0, 0] + S[1, 1] + S[2, 2]
    V = np.zeros((3, 3))
    lam = eigh3(tr - S[0, 0], -S[0, 1], -S[0, 2], tr - S[1, 1], -S[1, 2], tr - S[2, 2], V)
    r = _equilibrium(rows, p, center, lam, V, reach)
    ints[INT_RANK] = r
    inv = 1.0 / math.sqrt(n)
    for i in range(n):
        for c in range(3):
            A[c, 3 * i + c] = inv
    _pyramids(rows, normals, mu, facets)
    set_cones(rows, False, facets)
    off_nrm = r + n * facets
    L_norm = 0.0
    for i in range(n):
        L_norm += rows.pnorm[i] * rows.pnorm[i]
        for c in range(3):
            A[off_nrm + i, 3 * i + c] = normals[i, c]
    L_norm = math.sqrt(L_norm)
    if L_norm > 0.0:
        for i in range(n):
            for c in range(3):
                A[off_nrm + n, 3 * i + c] = p[i, c] / L_norm
    geo[GEO_REACH], geo[GEO_L_NORM] = reach, L_norm
    ints[INT_CUTS] = ints[INT_NEXT] = ints[INT_WARM] = 0
    _wrench(rows, wrench, center, reach)


@njit(cache=True)
def reload_rows(
    rows: Rows,
    p: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    wrench: FloatArray,
    facets: int,
    capacity: int,
) -> None:
    """:func:`load_rows` keeping the cuts (``Layout.load(keep_cuts=True)``: valid for the same
    points, a cut depends on them alone).
    """
    n = p.shape[0]
    row0 = rows.ints[INT_RANK] + rows.inner.shape[0] + n + 1
    cuts, nxt = rows.ints[INT_CUTS], rows.ints[INT_NEXT]
    kept = rows.A[row0 : row0 + capacity].copy()
    norms, aims = rows.cut_norm.copy(), rows.cut_aim.copy()
    load_rows(rows, p, normals, mu, wrench, facets, capacity)
    row0 = rows.ints[INT_RANK] + rows.inner.shape[0] + n + 1
    rows.A[row0 : row0 + capacity] = kept
    rows.cut_norm[:] = norms
    rows.cut_aim[:] = aims
    rows.ints[INT_CUTS], rows.ints[INT_NEXT] = cuts, nxt


@njit(cache=True)
def set_wrench(rows: Rows, p: FloatArray, wrench: FloatArray) -> None:
    """``Layout.set_bounds`` of a new wrench on the loaded points p (n, 3) (the moment about
    their geometric centre, the wrench scale, whether the contacts can balance it).
    """
    n = p.shape[0]
    cx, cy, cz = 0.0, 0.0, 0.0
    for i in range(n):
        cx += p[i, 0]
        cy += p[i, 1]
        cz += p[i, 2]
    _wrench(rows, wrench, (cx / n, cy / n, cz / n), rows.geo[GEO_REACH])


@njit(cache=True)
def _wrench(rows: Rows, w: FloatArray, center: tuple, reach: float) -> None:
    """``Layout.set_bounds``: the moment to balance, the part no force can, the wrench scale."""
    c, m, geo = center, rows.moment, rows.geo
    m[0] = -w[3] + (c[1] * w[2] - c[2] * w[1])
    m[1] = -w[4] + (c[2] * w[0] - c[0] * w[2])
    m[2] = -w[5] + (c[0] * w[1] - c[1] * w[0])
    nulls = 3 - rows.ints[INT_KEPT]
    residual = 0.0
    for k in range(nulls):
        s = rows.null[k, 0] * m[0] + rows.null[k, 1] * m[1] + rows.null[k, 2] * m[2]
        residual += s * s
    residual = math.sqrt(residual)
    force = (w[0] ** 2 + w[1] ** 2 + w[2] ** 2) ** 0.5
    moment = (w[3] ** 2 + w[4] ** 2 + w[5] ** 2) ** 0.5
    geo[GEO_WRENCH_SCALE] = force + moment / reach
    size = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * reach + math.sqrt(
        w[3] * w[3] + w[4] * w[4] + w[5] * w[5]
    )
    geo[GEO_WRENCH_OK] = 1.0 if residual <= WRENCH_TOL * size else 0.0


# -- right-hand sides and cuts ----------------------------------------------------------------
@njit(cache=True)
def _scale(
    rows: Rows, f_min: FloatArray, f_ref: FloatArray, has_ref: bool, target: float, on: bool
) -> float:
    """``Layout.problem_scale``."""
    scale = rows.geo[GEO_WRENCH_SCALE]
    n = f_min.shape[0]
    if n:
        scale = max(scale, f_min.max())
    if has_ref:
        top = 0.0
        for i in range(n):
            top = max(top, f_ref[i, 0] ** 2 + f_ref[i, 1] ** 2 + f_ref[i, 2] ** 2)
        scale = max(scale, math.sqrt(top))
    top = 0.0
    for i in range(n):
        top = max(top, rows.cm[i])
    scale = max(scale, top)
    if on:
        scale = max(scale, target / rows.geo[GEO_REACH])
    return scale


@njit(cache=True)
def refresh(
    rows: Rows,
    wrench: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    f_ref: FloatArray,
    has_ref: bool,
    target: float,
    on: bool,
    facets: int,
) -> None:
    """``Layout.refresh``: every right-hand side and q, the stability rows on (``on``: target
    ε [N·m/rad]) or off.
    """
    n = f_min.shape[0]
    geo, lo, up, ints = rows.geo, rows.lo, rows.up, rows.ints
    F = _scale(rows, f_min, f_ref, has_ref, target, on)
    geo[GEO_EMPTY] = 1.0 if F == 0.0 else 0.0
    if F == 0.0:
        F = 1.0
    geo[GEO_F] = F
    r = ints[INT_RANK]
    inv = 1.0 / F
    for c in range(3):
        lo[c] = wrench[c] * (-inv / math.sqrt(n))
    W, mom = rows.W, rows.moment
    for k in range(r - 3):
        lo[3 + k] = (W[k, 0] * mom[0] + W[k, 1] * mom[1] + W[k, 2] * mom[2]) * inv
    for k in range(r):
        up[k] = lo[k]
    for j in range(n * facets):
        up[r + j] = rows.cm[j // facets] * -inv
    off_nrm = r + n * facets
    for i in range(n):
        lo[off_nrm + i] = f_min[i] * inv
        up[off_nrm + i] = min(f_max[i] * inv, INF)
        for c in range(3):
            rows.q[3 * i + c] = f_ref[i, c] * -inv if has_ref else 0.0
    row_L = off_nrm + n
    L_norm = geo[GEO_L_NORM]
    if not on or L_norm == 0.0:
        lo[row_L:] = -INF
        return
    lo[row_L] = 1.5 * target * inv / L_norm
    for j in range(ints[INT_CUTS]):
        lo[row_L + 1 + j] = (target + rows.cut_aim[j]) * inv / rows.cut_norm[j]


@njit(cache=True)
def bounds_and_refresh(
    rows: Rows,
    wrench: FloatArray,
    center: FloatArray,
    f_min: FloatArray,
    f_max: FloatArray,
    f_ref: FloatArray,
    has_ref: bool,
    target: float,
    on: bool,
    facets: int,
    bounds: bool,
) -> None:
    """``Layout.set_bounds`` (when ``bounds``: the moment about the geometric centre ``center``
    (3,), the wrench scale and whether the contacts can balance the wrench) and
    :func:`refresh`, in one call: the twin of a numpy layout's re-plan.
    """
    if bounds:
        _wrench(rows, wrench, (center[0], center[1], center[2]), rows.geo[GEO_REACH])
    refresh(rows, wrench, f_min, f_max, f_ref, has_ref, target, on, facets)


@njit(cache=True)
def add_cuts(
    rows: Rows,
    p: FloatArray,
    V: FloatArray,
    count: int,
    target: float,
    sigma: float,
    cut_aim: float,
    primal_tol: float,
    side: np.ndarray,
) -> tuple:
    r"""``Layout.add_cuts`` for the first ``count`` directions (rows of V): the cuts
    :math:`v^T K(f) v \ge \epsilon + \text{aim}`; (cuts added, whether one overwrote a row
    active in ``side`` (the solver's row states), so that the next solve must be cold).
    """
    n = p.shape[0]
    ints, A = rows.ints, rows.A
    capacity = rows.cut_norm.shape[0]
    if capacity == 0:
        return 0, False
    C = np.empty((count, 3 * n))
    sizes = np.empty(count)
    for k in range(count):
        v0, v1, v2 = V[k, 0], V[k, 1], V[k, 2]
        s = 0.0
        for i in range(n):
            pv = v0 * p[i, 0] + v1 * p[i, 1] + v2 * p[i, 2]
            for c in range(3):
                x = p[i, c] - pv * V[k, c]
                C[k, 3 * i + c] = x
                s += x * x
        sizes[k] = math.sqrt(s)
    void = 1e-12 * max(rows.geo[GEO_L_NORM], 1e-300)
    F = rows.geo[GEO_F]
    row0 = ints[INT_RANK] + rows.inner.shape[0] + n + 1
    added, clobbered = 0, False
    for k in range(count):
        if sizes[k] <= void or added == capacity:
            continue
        norm = sizes[k]
        aim = max(cut_aim * sigma, (100.0 * primal_tol * F) * norm)
        j = (ints[INT_NEXT] + added) % capacity
        row = row0 + j
        clobbered = clobbered or (j < ints[INT_CUTS] and side[row] != 0)
        for col in range(3 * n):
            A[row, col] = C[k, col] / norm
        rows.cut_norm[j] = norm
        rows.cut_aim[j] = aim
        rows.lo[row] = (target + aim) / (F * norm)
        added += 1
    ints[INT_NEXT] = (ints[INT_NEXT] + added) % capacity
    ints[INT_CUTS] = min(ints[INT_CUTS] + added, capacity)
    return added, clobbered
