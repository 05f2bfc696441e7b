r"""The rolling model's elimination of the pads at many gains, compiled (Numba, extra ``fast``):
the hot step of every evaluation of :mod:`handctrl.gains.rolling_bounds` (each root-search step of
the lower bound and of the contact limits eliminates the pads of every contact at its gain).

For the blocks :math:`H(k) = H_0 + kH_1` of every contact (:class:`~handctrl.gains.rolling_bounds.
RollingGrasp`: ``fixed.full``, ``scaled.full``, (n, 6 + m, 6 + m)) and gains k (R, n) (one per
row and contact), :func:`eliminate_pads` returns what the numpy path gets from its homes, in the
same order of operations: the blocks at k (``rolling_bounds._add``), the pads' solve
:math:`\Xi_i = -H_{\varphi\varphi}^{-1}H_{\varphi q}` by an LU factorisation with partial pivoting
(``rolling._pad_solve``: LAPACK's getrf/getrs there, the same algorithm; the same singularity
test on the determinant), and the object's stiffness :math:`K_{roll} = \sum_i (H_{qq,i} +
H_{q\varphi,i}\Xi_i)` (:func:`~handctrl.gains.rolling.eliminate`). A singular pad block (the
least-squares branch of ``_pad_solve`` and its errors) is not compiled: the kernel says so and
the caller takes the numpy path.

:func:`energy_margin` is the lower bound's margin at common gains (``rolling_bounds._margin_fn``:
the least eigenvalue of :math:`C^T\operatorname{sym}K_{roll}C` in the scaled coordinates over the
scale, and the pads' Routh–Hurwitz margin ``rolling_bounds._hurwitz_margin``, the least of the
two), transliterated line by line except for one step that differs in method, not in result:
the least eigenvalue by cyclic Jacobi rotations instead of LAPACK's syevd (a LAPACK call per gain
costs more than the whole margin), both backward stable. ``tests/gains/test_compiled_rolling.py``
compares the two paths array by array. Importing this module imports Numba (``import handctrl``
never does); it is compiled once per machine (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from handctrl._validation import FloatArray

__all__ = ["eliminate_pads", "energy_margin"]


@njit(cache=True)
def _eliminate(
    H0: FloatArray,
    H1: FloatArray,
    ks: FloatArray,
    Kroll: FloatArray,
    Xi: FloatArray,
    pp: FloatArray,
) -> bool:
    """Fill K_roll (R, 6, 6), Ξ (R, n, m, 6) and the pad blocks (R, n, m, m) (module doc);
    False at the first singular pad block.
    """
    R, n = ks.shape
    m = H0.shape[-1] - 6
    A = np.empty((m, m))
    B = np.empty((m, 6))
    piv = np.empty(m, np.int64)
    for r in range(R):
        Kroll[r] = 0.0
        for i in range(n):
            k = ks[r, i]
            scale = 0.0
            for a in range(m):  # rolling_bounds._add
                for b in range(m):
                    A[a, b] = H0[i, 6 + a, 6 + b] + k * H1[i, 6 + a, 6 + b]
                    pp[r, i, a, b] = A[a, b]
                    scale = max(scale, abs(A[a, b]))
                for b in range(6):
                    B[a, b] = H0[i, 6 + a, b] + k * H1[i, 6 + a, b]
            det = 1.0  # rolling._pad_solve: LU with partial pivoting, det = ± Π u_jj
            for j in range(m):
                p = j
                for a in range(j + 1, m):
                    if abs(A[a, j]) > abs(A[p, j]):
                        p = a
                piv[j] = p
                if p != j:
                    det = -det
                    for b in range(m):
                        A[j, b], A[p, b] = A[p, b], A[j, b]
                det *= A[j, j]
                if A[j, j] != 0.0:
                    for a in range(j + 1, m):
                        A[a, j] /= A[j, j]
                        for b in range(j + 1, m):
                            A[a, b] -= A[a, j] * A[j, b]
            if m and abs(det) <= 1e-10 * max(scale, 1e-300) ** m:
                return False
            for j in range(m):  # the row swaps, then L y = P b and U x = y
                p = piv[j]
                if p != j:
                    for b in range(6):
                        B[j, b], B[p, b] = B[p, b], B[j, b]
            for b in range(6):
                for a in range(m):
                    v = B[a, b]
                    for c in range(a):
                        v -= A[a, c] * B[c, b]
                    B[a, b] = v
                for a in range(m - 1, -1, -1):
                    v = B[a, b]
                    for c in range(a + 1, m):
                        v -= A[a, c] * B[c, b]
                    B[a, b] = v / A[a, a]
                for a in range(m):
                    Xi[r, i, a, b] = -B[a, b]
            for a in range(6):  # rolling.eliminate: K_roll += H_qq + H_qφ Ξ
                for b in range(6):
                    s = 0.0
                    for j in range(m):
                        s += (H0[i, a, 6 + j] + k * H1[i, a, 6 + j]) * Xi[r, i, j, b]
                    Kroll[r, a, b] += (H0[i, a, b] + k * H1[i, a, b]) + s
    return True


def eliminate_pads(
    H0: FloatArray, H1: FloatArray, ks: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    r"""For the blocks H_0, H_1 (n, 6 + m, 6 + m) and gains ``ks`` (R, n): (K_roll (R, 6, 6),
    Ξ (R, n, m, 6), :math:`H_{\varphi\varphi}(k)` (R, n, m, m)), or None where a pad block is
    singular (module doc).
    """
    R, n = ks.shape
    m = H0.shape[-1] - 6
    Kroll = np.empty((R, 6, 6))
    Xi = np.empty((R, n, m, 6))
    pp = np.empty((R, n, m, m))
    if not _eliminate(H0, H1, np.ascontiguousarray(ks, dtype=np.float64), Kroll, Xi, pp):
        return None
    return Kroll, Xi, pp


@njit(cache=True)
def _det(A: FloatArray) -> float:
    """Det A (m, m) by LU with partial pivoting (numpy.linalg.det: getrf), A left intact."""
    m = A.shape[0]
    U = A.copy()
    det = 1.0
    for j in range(m):
        p = j
        for a in range(j + 1, m):
            if abs(U[a, j]) > abs(U[p, j]):
                p = a
        if p != j:
            det = -det
            for b in range(m):
                U[j, b], U[p, b] = U[p, b], U[j, b]
        det *= U[j, j]
        if U[j, j] != 0.0:
            for a in range(j + 1, m):
                f = U[a, j] / U[j, j]
                for b in range(j + 1, m):
                    U[a, b] -= f * U[j, b]
    return det


@njit(cache=True)
def _hurwitz(A: FloatArray) -> float:  # rolling_bounds._hurwitz_margin, one block
    m = A.shape[0]
    if m == 0:
        return np.inf
    size = 0.0
    for a in range(m):
        for b in range(m):
            size += A[a, b] * A[a, b]
    size = max(np.sqrt(size), 1e-300)
    if m == 1:
        return A[0, 0] / size
    if m == 2:
        tr = A[0, 0] + A[1, 1]
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        return min(tr / size, det / size**2)
    a2 = A[0, 0] + A[1, 1] + A[2, 2]
    a1 = (
        A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        + A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]
        + A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    )  # fmt: skip
    a0 = _det(A)
    return min(min(a2 / size, a0 / size**3), (a2 * a1 - a0) / size**3)


@njit(cache=True)
def _least_eigenvalue(S: FloatArray) -> float:
    """The least eigenvalue of the symmetric S (c, c) by cyclic Jacobi rotations (in place):
    numpy.linalg.eigvalsh's to rounding (both backward stable).
    """
    c = S.shape[0]
    for _ in range(50):
        off, diag = 0.0, 0.0
        for a in range(c):
            diag += S[a, a] * S[a, a]
            for b in range(a + 1, c):
                off += S[a, b] * S[a, b]
        if off <= 1e-36 * diag or off == 0.0:
            break
        for p in range(c - 1):
            for q in range(p + 1, c):
                apq = S[p, q]
                if apq == 0.0:
                    continue
                theta = (S[q, q] - S[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + np.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                cs = 1.0 / np.sqrt(t * t + 1.0)
                sn = t * cs
                for r in range(c):  # S ← S J (columns p, q), then Jᵀ S (rows p, q)
                    srp, srq = S[r, p], S[r, q]
                    S[r, p] = cs * srp - sn * srq
                    S[r, q] = sn * srp + cs * srq
                for r in range(c):
                    spr, sqr = S[p, r], S[q, r]
                    S[p, r] = cs * spr - sn * sqr
                    S[q, r] = sn * spr + cs * sqr
                S[p, q] = 0.0
                S[q, p] = 0.0
    out = S[0, 0]
    for a in range(1, c):
        out = min(out, S[a, a])
    return out


@njit(cache=True)
def _energy(
    Kroll: FloatArray,
    pp: FloatArray,
    idx: np.ndarray,
    s: FloatArray,
    C: FloatArray,
    shift: FloatArray,
    scale: float,
    out: FloatArray,
) -> None:  # rolling_bounds._margin_fn's margin, one gain per row
    R, n, m = pp.shape[0], pp.shape[1], pp.shape[2]
    d, c = C.shape
    K = np.empty((d, d))
    KC = np.empty((d, c))
    S = np.empty((c, c))
    A = np.empty((m, m))
    for r in range(R):
        for a in range(d):  # the scaled coordinates, symmetrised
            for b in range(d):
                K[a, b] = Kroll[r, idx[a], idx[b]] * s[a] * s[b]
        for a in range(d):
            for b in range(a + 1, d):
                K[a, b] = K[b, a] = 0.5 * (K[a, b] + K[b, a])
        obj = np.inf
        if c:
            for e in range(d):  # K C, then Cᵀ (K C)
                for b in range(c):
                    w = 0.0
                    for f in range(d):
                        w += K[e, f] * C[f, b]
                    KC[e, b] = w
            for a in range(c):
                for b in range(c):
                    v = 0.0
                    for e in range(d):
                        v += C[e, a] * KC[e, b]
                    S[a, b] = v
            for a in range(c):
                for b in range(a + 1, c):
                    S[a, b] = S[b, a] = 0.5 * (S[a, b] + S[b, a])
            obj = _least_eigenvalue(S)
        pad = np.inf
        for i in range(n):
            for a in range(m):
                for b in range(m):
                    A[a, b] = pp[r, i, a, b] + shift[i, a, b]
            pad = min(pad, _hurwitz(A))
        out[r] = min(obj / scale, pad)


def energy_margin(
    H0: FloatArray,
    H1: FloatArray,
    ks: FloatArray,
    idx: np.ndarray,
    s: FloatArray,
    C: FloatArray,
    shift: FloatArray,
    scale: float,
) -> FloatArray | None:
    """The energy criterion's margin (G,) at the common gains ``ks`` (G,)
    (``rolling_bounds._margin_fn``: the object's coordinates ``idx``, their scaling ``s``, the
    complement C of the neutral twists, the pads' neutral shift and the scale [N·m]), or None
    where a pad block is singular (then the numpy path decides).
    """
    n = H0.shape[0]
    done = eliminate_pads(H0, H1, np.repeat(np.asarray(ks, np.float64)[:, None], n, axis=1))
    if done is None:
        return None
    Kroll, _, pp = done
    out = np.empty(ks.shape[0])
    _energy(
        Kroll, pp, np.asarray(idx, np.int64), np.ascontiguousarray(s, np.float64),
        np.ascontiguousarray(C, np.float64), np.ascontiguousarray(shift, np.float64),
        float(scale), out,
    )  # fmt: skip
    return out
