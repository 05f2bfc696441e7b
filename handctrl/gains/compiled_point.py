r"""The point model's window for scalar weights, compiled (Numba, extra ``fast``): everything
:func:`~handctrl.gain_bounds` computes from the grasp and the planned forces before the
contact-stability bracket, in one call.

For contacts ρ_i, inward normals n_i, friction μ_i, planned forces f_i and weights w_i > 0,
:func:`point_window` returns what the numpy path gets from its homes, in the same order of
operations:

- the normal parts :math:`f_n = f\cdot n`, :math:`|f_t|` and the true-cone distances
  (:func:`~handctrl.theory.friction.normal_parts`, :func:`~handctrl.theory.friction.cone_distance`,
  eq. 46);
- :math:`M = \sum_i \rho_i f_i^T`, :math:`L_0 = \operatorname{tr} M`, sym K (eq. 3;
  :func:`~handctrl.theory.stability.moment_matrix`, :func:`~handctrl.theory.stability.sym_stiffness`),
  σ = Σ|ρ_i||f_i| and the natural gain Σ|f_i|/(n max|ρ_i|);
- the stiffness centre ρ_s (eq. 66, :func:`~handctrl.theory.stability.weighted_center`), the
  centre tensor C (eq. 65, :func:`~handctrl.gains.liapunov.centre_tensor`) and the largest λ of
  det(−sym K − λC) = 0 with its Cholesky verdict
  (:func:`~handctrl.gains.liapunov.generalized_top_3x3`).

Each line is a transliteration of the home named beside it; ``tests/gains/test_compiled_point.py``
compares the two paths array by array. Importing this module imports Numba (``import handctrl``
never does); it is compiled once per machine (``cache=True``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from handctrl._validation import FloatArray

__all__ = ["PointWindow", "point_window"]


class PointWindow(NamedTuple):
    """What :func:`point_window` computes (module doc)."""

    fn: FloatArray  # (n,) normal parts f·n [N]
    ft: FloatArray  # (n,) tangential magnitudes |f_t| [N]
    cone_margins: FloatArray  # (n,) true-cone distances [N]
    sym_k: FloatArray  # (3, 3) sym K [N·m]
    L0: float  # tr M [N·m]
    sigma: float  # Σ|ρ_i||f_i| [N·m]
    natural_gain: float  # Σ|f_i|/(n max|ρ_i|) [N/m]
    center: FloatArray  # (3,) ρ_s [m]
    top: float  # largest λ of det(−sym K − λ C) = 0 [N/m]
    pivots_ok: bool  # C's Cholesky pivots positive (False: collinear contacts, top meaningless)


@njit(cache=True)
def _top(A: FloatArray, B: FloatArray) -> tuple[float, bool]:
    """``liapunov.generalized_top_3x3`` (plain floats), line by line."""
    a00, a01, a02 = A[0, 0], A[0, 1], A[0, 2]
    a10, a11, a12 = A[1, 0], A[1, 1], A[1, 2]
    a20, a21, a22 = A[2, 0], A[2, 1], A[2, 2]
    b00, b01, b02 = B[0, 0], B[0, 1], B[0, 2]
    b11, b12, b22 = B[1, 1], B[1, 2], B[2, 2]
    tiny = 1e-12 * max(b00 + b11 + b22, 1e-300)
    ok0 = b00 > tiny
    l00 = math.sqrt(b00 if ok0 else 1.0)
    l10, l20 = b01 / l00, b02 / l00
    d11 = b11 - l10 * l10
    ok1 = d11 > tiny
    l11 = math.sqrt(d11 if ok1 else 1.0)
    l21 = (b12 - l20 * l10) / l11
    d22 = b22 - l20 * l20 - l21 * l21
    ok2 = d22 > tiny
    l22 = math.sqrt(d22 if ok2 else 1.0)
    i00, i11, i22 = 1.0 / l00, 1.0 / l11, 1.0 / l22
    i10 = -l10 * i00 * i11
    i21 = -l21 * i11 * i22
    i20 = -(l20 * i00 + l21 * i10) * i22
    y00, y01, y02 = i00 * a00, i00 * a01, i00 * a02
    y10, y11, y12 = i10 * a00 + i11 * a10, i10 * a01 + i11 * a11, i10 * a02 + i11 * a12
    y20 = i20 * a00 + i21 * a10 + i22 * a20
    y21 = i20 * a01 + i21 * a11 + i22 * a21
    y22 = i20 * a02 + i21 * a12 + i22 * a22
    x00 = y00 * i00
    x01, x11 = y00 * i10 + y01 * i11, y10 * i10 + y11 * i11
    x02, x12 = y00 * i20 + y01 * i21 + y02 * i22, y10 * i20 + y11 * i21 + y12 * i22
    x22 = y20 * i20 + y21 * i21 + y22 * i22
    off = x01 * x01 + x02 * x02 + x12 * x12
    q = (x00 + x11 + x22) / 3.0
    p = math.sqrt(((x00 - q) ** 2 + (x11 - q) ** 2 + (x22 - q) ** 2 + 2.0 * off) / 6.0)
    ok = ok0 and ok1 and ok2
    if off == 0.0:
        return max(max(x00, x11), x22), ok
    ps = p if p > 0.0 else 1.0
    b_00, b_11, b_22 = (x00 - q) / ps, (x11 - q) / ps, (x22 - q) / ps
    b_01, b_02, b_12 = x01 / ps, x02 / ps, x12 / ps
    det = (
        b_00 * (b_11 * b_22 - b_12 * b_12)
        - b_01 * (b_01 * b_22 - b_12 * b_02)
        + b_02 * (b_01 * b_12 - b_11 * b_02)
    )
    r = min(max(0.5 * det, -1.0), 1.0)
    return q + 2.0 * p * math.cos(math.acos(r) / 3.0), ok


@njit(cache=True)
def _window(
    p: FloatArray, nrm: FloatArray, mu: FloatArray, f: FloatArray, w: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, bool]:
    count = p.shape[0]
    parts = np.empty((3, count))  # fn, ft, cone distance
    M = np.zeros((3, 3))
    sigma, f_sum, reach2, w_sum = 0.0, 0.0, 0.0, 0.0
    centre = np.zeros(3)
    for i in range(count):
        # normal_parts: f_n = f·n, |f − f_n n| (the tangential part itself)
        fn = f[i, 0] * nrm[i, 0] + f[i, 1] * nrm[i, 1] + f[i, 2] * nrm[i, 2]
        t0, t1, t2 = f[i, 0] - fn * nrm[i, 0], f[i, 1] - fn * nrm[i, 1], f[i, 2] - fn * nrm[i, 2]
        ft = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        # cone_distance (eq. 46): lateral inside and beside the cone, −|f| in the polar cone
        m = mu[i]
        lateral = (m * fn - ft) / math.sqrt(1.0 + m * m)
        dist = lateral if m * ft + fn >= 0.0 else -math.hypot(fn, ft)
        parts[0, i], parts[1, i], parts[2, i] = fn, ft, dist
        for a in range(3):  # moment_matrix: M = Σ ρ fᵀ (eq. 3)
            for b in range(3):
                M[a, b] += p[i, a] * f[i, b]
        rho2 = p[i, 0] * p[i, 0] + p[i, 1] * p[i, 1] + p[i, 2] * p[i, 2]
        norm_f = math.sqrt(fn * fn + ft * ft)
        sigma += math.sqrt(rho2) * norm_f  # σ = Σ|ρ_i||f_i|
        f_sum += norm_f
        reach2 = max(reach2, rho2)
        w_sum += w[i]
        for a in range(3):  # weighted_center (eq. 66)
            centre[a] += w[i] * p[i, a]
    centre /= w_sum
    L0 = M[0, 0] + M[1, 1] + M[2, 2]
    sym_k = np.empty((3, 3))  # sym_stiffness: L I − ½(M + Mᵀ) (eq. 3)
    for a in range(3):
        for b in range(3):
            sym_k[a, b] = (L0 if a == b else 0.0) - 0.5 * (M[a, b] + M[b, a])
    C = np.zeros((3, 3))  # centre_tensor: Σ w (|r|² I − r rᵀ), r = ρ − ρ_s (eq. 65)
    trace = 0.0
    for i in range(count):
        r0, r1, r2 = p[i, 0] - centre[0], p[i, 1] - centre[1], p[i, 2] - centre[2]
        trace += w[i] * (r0 * r0 + r1 * r1 + r2 * r2)
        r = (r0, r1, r2)
        for a in range(3):
            for b in range(3):
                C[a, b] -= r[a] * (w[i] * r[b])
    for a in range(3):
        C[a, a] += trace
    top, ok = _top(-sym_k, C)
    k_nat = max(f_sum / (count * max(math.sqrt(reach2), 1e-12)), 1e-12)
    return parts, sym_k, centre, np.array([L0, sigma, k_nat, top]), ok


def point_window(
    points: FloatArray,
    normals: FloatArray,
    mu: FloatArray,
    forces: FloatArray,
    w: FloatArray,
) -> PointWindow:
    """The quantities of the module doc for points, normals, forces (n, 3), μ (n,) and weights
    (n,). No checks.
    """
    parts, sym_k, centre, scalars, ok = _window(points, normals, mu, forces, w)
    L0, sigma, k_nat, top = scalars.tolist()
    return PointWindow(parts[0], parts[1], parts[2], sym_k, L0, sigma, k_nat, centre, top, bool(ok))
