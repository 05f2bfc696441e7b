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
the caller takes the numpy path. ``tests/gains/test_compiled_rolling.py`` compares the two paths
array by array. Importing this module imports Numba (``import handctrl`` never does); it is
compiled once per machine (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from handctrl._validation import FloatArray

__all__ = ["eliminate_pads"]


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
