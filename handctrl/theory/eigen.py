r"""The eigen-decomposition of a symmetric 3 × 3 matrix in closed form (plain floats).

The hot paths of handctrl diagonalise one 3 × 3 symmetric matrix at a time — sym K (eq. 3) in the
planner's cut loop and in every certificate, the contact tensor J_c (eq. 24) of a grasp — where
LAPACK's call overhead dominates. :func:`eigh3` does it in a few dozen float operations and stays
accurate (errors of order :math:`\epsilon \|A\|` in every eigenvalue, orthonormal eigenvectors)
also for double eigenvalues, where the textbook trigonometric formula loses half its digits:

1. The trigonometric solution of the characteristic cubic (Smith, CACM 4(4), 1961): with
   :math:`q = \operatorname{tr}A/3`, :math:`p = \sqrt{\operatorname{tr}(A-qI)^2/6}`,
   :math:`B = (A - qI)/p` and :math:`r = \det B / 2 \in [-1, 1]`, the eigenvalues are
   :math:`q + 2p\cos(\varphi + 2\pi k/3)`, :math:`\varphi = \tfrac13\arccos r`, k = 0, 1, 2.
   Only the **isolated** eigenvalue is taken from it — the largest when r >= 0, the least when
   r < 0 — for which :math:`\cos(\tfrac13\arccos r)` is well conditioned in r.
2. Its eigenvector is the largest cross product of two rows of :math:`A - \lambda I` (rank 2,
   since the eigenvalue is isolated).
3. The other two eigenpairs are those of the 2 × 2 restriction of A to the plane orthogonal to
   it, solved exactly: :math:`m \pm \sqrt{d^2 + b^2}` with a Jacobi rotation.

(The generalized 3 × 3 problem of the Liapunov gain bound, eq. 65, is reduced to this one by a
Cholesky factor in :mod:`handctrl.gains.liapunov`.)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from handctrl._validation import FloatArray

__all__ = ["eigh3", "sym3_eigen"]

_TWO_PI_3 = 2.0 * math.pi / 3.0

Vector = tuple[float, float, float]


#: Entry magnitudes outside [_TINY, _HUGE] are rescaled first (p³ ~ |A|³ must stay a normal
#: float).
_TINY, _HUGE = 1e-90, 1e90


def _cross(a: Vector, b: Vector) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _isolated_vector(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float, lam: float
) -> Vector:
    """Unit eigenvector of an isolated eigenvalue ``lam``: the largest cross product of two rows
    of A − λI.
    """
    r0 = (a00 - lam, a01, a02)
    r1 = (a01, a11 - lam, a12)
    r2 = (a02, a12, a22 - lam)
    best, size = (1.0, 0.0, 0.0), 0.0
    for c in (_cross(r0, r1), _cross(r0, r2), _cross(r1, r2)):
        s = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        if s > size:
            best, size = c, s
    if size == 0.0:  # pragma: no cover - A − λI of rank < 2 means λ is not isolated
        return (1.0, 0.0, 0.0)
    k = 1.0 / math.sqrt(size)
    return (best[0] * k, best[1] * k, best[2] * k)


def eigh3(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float
) -> tuple[Vector, tuple[Vector, Vector, Vector]]:
    r"""Eigenvalues (ascending) and unit eigenvectors of the symmetric matrix
    :math:`\begin{bmatrix} a_{00} & a_{01} & a_{02}\\ \cdot & a_{11} & a_{12}\\ \cdot & \cdot &
    a_{22}\end{bmatrix}`, in closed form (module docstring). Plain Python floats, no checks.

    Returns
    -------
    (λ0, λ1, λ2), (v0, v1, v2)
        λ0 <= λ1 <= λ2 and the matching orthonormal eigenvectors (3-tuples).
    """
    big = max(abs(a00), abs(a01), abs(a02), abs(a11), abs(a12), abs(a22))
    if 0.0 < big < _TINY or big > _HUGE:  # p³ below would under- or overflow: solve A / big
        scaled, vectors = eigh3(a00 / big, a01 / big, a02 / big, a11 / big, a12 / big, a22 / big)
        return (scaled[0] * big, scaled[1] * big, scaled[2] * big), vectors
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    off = a01 * a01 + a02 * a02 + a12 * a12
    p2 = (b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * off) / 6.0
    if p2 <= 0.0 or off <= 1e-300 * p2:  # diagonal (or A = qI): sort the diagonal
        pairs = sorted(
            ((a00, (1.0, 0.0, 0.0)), (a11, (0.0, 1.0, 0.0)), (a22, (0.0, 0.0, 1.0))),
            key=lambda t: t[0],
        )
        return (pairs[0][0], pairs[1][0], pairs[2][0]), (pairs[0][1], pairs[1][1], pairs[2][1])
    p = math.sqrt(p2)
    det = (
        b00 * (b11 * b22 - a12 * a12)
        - a01 * (a01 * b22 - a12 * a02)
        + a02 * (a01 * a12 - b11 * a02)
    )
    r = min(1.0, max(-1.0, det / (2.0 * p * p2)))
    phi = math.acos(r) / 3.0
    top = r >= 0.0  # the largest eigenvalue is the isolated one (else the least)
    lam = q + 2.0 * p * math.cos(phi if top else phi + _TWO_PI_3)
    v = _isolated_vector(a00, a01, a02, a11, a12, a22, lam)
    # an orthonormal basis (u, w) of the plane orthogonal to v
    if abs(v[0]) <= abs(v[1]) and abs(v[0]) <= abs(v[2]):
        u = _cross(v, (1.0, 0.0, 0.0))
    elif abs(v[1]) <= abs(v[2]):
        u = _cross(v, (0.0, 1.0, 0.0))
    else:
        u = _cross(v, (0.0, 0.0, 1.0))
    k = 1.0 / math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    u = (u[0] * k, u[1] * k, u[2] * k)
    w = _cross(v, u)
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
    theta = 0.5 * math.atan2(b, d)  # (cos θ, sin θ) in (u, w) belongs to m + h
    ct, st = math.cos(theta), math.sin(theta)
    e_hi = (ct * u[0] + st * w[0], ct * u[1] + st * w[1], ct * u[2] + st * w[2])
    e_lo = (ct * w[0] - st * u[0], ct * w[1] - st * u[1], ct * w[2] - st * u[2])
    ws: list[float]
    vs: list[Vector]
    if top:
        ws, vs = [m - h, m + h, lam], [e_lo, e_hi, v]
    else:
        ws, vs = [lam, m - h, m + h], [v, e_lo, e_hi]
    # equal up to rounding: keep the order ascending (and each vector with its value)
    if ws[1] < ws[0]:
        ws[0], ws[1], vs[0], vs[1] = ws[1], ws[0], vs[1], vs[0]
    if ws[2] < ws[1]:
        ws[1], ws[2], vs[1], vs[2] = ws[2], ws[1], vs[2], vs[1]
        if ws[1] < ws[0]:
            ws[0], ws[1], vs[0], vs[1] = ws[1], ws[0], vs[1], vs[0]
    return (ws[0], ws[1], ws[2]), (vs[0], vs[1], vs[2])


def sym3_eigen(A: Any) -> tuple[FloatArray, FloatArray]:
    """:func:`eigh3` of a symmetric (3, 3) array or nested list, as numpy's ``eigh`` returns it:
    eigenvalues (3,) ascending and the eigenvectors as the columns of a (3, 3) array.
    """
    m = A.tolist() if isinstance(A, np.ndarray) else A
    w, V = eigh3(m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2])
    return np.array(w), np.array(V).T
