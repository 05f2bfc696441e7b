r"""Virtual springs of a force distribution (paper §4, eqs. 33–45; private module).

Rotational springs :math:`\alpha_{ij} = (r_i - r_j)^T(f_i - f_j)` (eq. 33), :math:`\alpha = A_o f`
(eqs. 35–36), linear springs :math:`\beta = (A_o A_o^T)^{-1}\alpha` (eq. 38, or the minimum-norm
:math:`(A_o A_o^T)^+\alpha` where :math:`A_o A_o^T` is singular), the L-S-V of the internal forces
:math:`A_o^T\beta` (eqs. 39–42) and the three-finger S (eqs. 43–45). The public names are
re-exported by :mod:`handctrl.decomposition`, whose documentation says when :math:`A_o A_o^T` is
invertible (n = 3, and n = 4 non-coplanar) and when the springs reproduce the internal forces.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_float_array, as_vectors, read_only
from handctrl.errors import GraspError
from handctrl.theory.decomposition import decompose_forces
from handctrl.theory.stability import LSV, invariants, moment_matrix

__all__ = [
    "VirtualSprings",
    "internal_lsv",
    "spring_matrix",
    "spring_pairs",
    "three_finger_S",
    "triangle_normal",
    "virtual_springs",
]


def spring_pairs(n: int) -> np.ndarray:
    """The default pair order of α and β: (0, 1), (0, 2), …, (n−2, n−1), shape (n(n−1)/2, 2).

    (The paper orders its three-finger example as α_23, α_31, α_12, i.e. ``[(1, 2), (2, 0),
    (0, 1)]`` 0-based; pass such a list as ``pairs`` to use it.)
    """
    if not isinstance(n, (int, np.integer)) or n < 2:
        raise GraspError(
            "n",
            "integer >= 2",
            repr(n),
            detail=f"expected an integer >= 2, got {n!r}",
        )
    i, j = np.triu_indices(int(n), k=1)
    return np.column_stack([i, j]).astype(np.int64)


def _pairs(pairs: Any, n: int) -> np.ndarray:
    if pairs is None:
        return spring_pairs(n)
    arr = np.asarray(pairs)
    if (
        arr.ndim != 2
        or arr.shape[1] != 2
        or arr.shape[0] < 1
        or not np.issubdtype(arr.dtype, np.integer)
    ):
        raise GraspError(
            "pairs",
            "(N, 2) integers",
            f"shape {arr.shape}",
            detail=f"expected an integer array of shape (N, 2), got {arr.shape}",
        )
    if np.any(arr < 0) or np.any(arr >= n) or np.any(arr[:, 0] == arr[:, 1]):
        raise GraspError(
            "pairs",
            f"0 <= i != j < {n}",
            str(arr.tolist()),
            detail=f"expected pairs (i, j) of distinct contacts 0 <= i, j < {n}",
        )
    key = np.sort(arr, axis=1)
    if np.unique(key, axis=0).shape[0] != key.shape[0]:
        raise GraspError(
            "pairs",
            "distinct pairs",
            str(arr.tolist()),
            detail="a pair appears twice",
        )
    return arr.astype(np.int64)


def spring_matrix(points: Any, pairs: Any = None) -> FloatArray:
    r"""The matrix :math:`A_o \in \mathbb{R}^{N\times 3n}` of :math:`\alpha = A_o f` (eqs. 35–36).

    Row k for the pair (i, j) holds :math:`r_{ij}^T = (\rho_i - \rho_j)^T` in block i and
    :math:`-r_{ij}^T` in block j (the order of a pair does not matter). Its rows lie in the null
    space of G, so :math:`f = A_o^T\beta` are internal forces for every β (eq. 37).
    """
    p = as_vectors("points", points)
    n = p.shape[0]
    pr = _pairs(pairs, n)
    rij = p[pr[:, 0]] - p[pr[:, 1]]
    A = np.zeros((pr.shape[0], n, 3))
    rows = np.arange(pr.shape[0])
    A[rows, pr[:, 0]] = rij
    A[rows, pr[:, 1]] = -rij
    return A.reshape(pr.shape[0], 3 * n)


@dataclass(frozen=True, eq=False)
class VirtualSprings:
    r"""Rotational and linear virtual springs of a force distribution (eqs. 33–38).

    Attributes
    ----------
    pairs
        (N, 2) contact indices; row k is the pair of ``alpha[k]`` and ``beta[k]``.
    alpha
        :math:`\alpha_{ij} = (r_i - r_j)^T(f_i - f_j)` (eq. 33) [N·m]: < 0 compression, > 0 tension.
    beta
        Linear spring stiffnesses [N/m]: :math:`\beta = (A_o A_o^T)^{-1}\alpha` (eq. 38) when
        :math:`A_o A_o^T` is invertible, otherwise the minimum-norm
        :math:`(A_o A_o^T)^+\alpha` (see :mod:`handctrl.decomposition`).
    A_o
        (N, 3n) (eq. 35).
    rank
        Rank of A_o (≤ 3n − 6); ``invertible`` is ``rank == N``.
    residual
        :math:`|A_o^T\beta - f^{int}|` [N]: zero when the springs reproduce the internal forces.
    exact
        Whether ``residual`` is within 1e-9 of the force scale.
    """

    pairs: np.ndarray
    alpha: FloatArray
    beta: FloatArray
    A_o: FloatArray
    rank: int
    residual: float
    exact: bool

    @property
    def invertible(self) -> bool:
        r"""Whether :math:`A_o A_o^T` is invertible (so β is eq. 38 literally)."""
        return self.rank == self.pairs.shape[0]

    @property
    def spring_forces(self) -> FloatArray:
        r""":math:`A_o^T\beta` as (n, 3) [N] (eq. 37): the internal forces the springs carry."""
        return (self.A_o.T @ self.beta).reshape(-1, 3)


def virtual_springs(points: Any, forces: Any, pairs: Any = None) -> VirtualSprings:
    r"""Virtual springs of a force distribution: α (eq. 33), A_o (eqs. 35–36), β (eq. 38).

    α depends on the internal part only (:math:`A_o f^{ext} = 0`). β solves
    :math:`A_o^T\beta = f^{int}` in the least-squares, minimum-norm sense, which is
    :math:`(A_o A_o^T)^{-1}\alpha` for n = 3 and for n = 4 non-coplanar points and
    :math:`(A_o A_o^T)^+\alpha` otherwise (see :mod:`handctrl.decomposition` for when it is
    exact).

    Parameters
    ----------
    points, forces
        (n, 3) [m], [N]; n ≥ 3 and the points not collinear.
    pairs
        Optional (N, 2) pair order (default :func:`spring_pairs`, lexicographic).
    """
    dec = decompose_forces(points, forces)
    p = as_vectors("points", points)
    f = as_vectors("forces", forces)
    pr = _pairs(pairs, p.shape[0])
    A = spring_matrix(p, pr)
    alpha = np.einsum("ij,ij->i", p[pr[:, 0]] - p[pr[:, 1]], f[pr[:, 0]] - f[pr[:, 1]])
    f_int = dec.internal.ravel()
    beta, *_ = np.linalg.lstsq(A.T, f_int, rcond=None)
    sv = np.linalg.svd(A, compute_uv=False)
    rank = int(np.sum(sv > sv[0] * max(A.shape) * np.finfo(float).eps)) if sv[0] > 0 else 0
    residual = float(np.linalg.norm(A.T @ beta - f_int))
    scale = float(np.linalg.norm(f)) + 1e-300
    return VirtualSprings(
        pairs=pr,
        alpha=read_only(alpha),
        beta=read_only(beta),
        A_o=read_only(A),
        rank=rank,
        residual=residual,
        exact=residual <= 1e-9 * scale,
    )


def internal_lsv(points: Any, beta: Any, pairs: Any = None) -> LSV:
    r"""L-S-V of the internal forces :math:`f = A_o^T\beta` of linear springs β (eqs. 39–42).

    .. math::
        L = \sum_k \bar\beta_k |\bar r_k|^2,\quad
        S = \sum_{k<l} \bar\beta_k\bar\beta_l |\bar r_k \times \bar r_l|^2,\quad
        V = \sum_{k<l<m} \bar\beta_k\bar\beta_l\bar\beta_m [\bar r_k \bar r_l \bar r_m]^2,

    i.e. eqs. 10–12 with the formal change :math:`\rho \to \bar r`, :math:`f \to \bar\beta\bar r`
    (:math:`\bar r_k = \rho_i - \rho_j` for the k-th pair), computed in O(N) from the invariants of
    :math:`\sum_k \bar\beta_k \bar r_k \bar r_k^T` (eq. 39). For three fingers V = 0 and S is
    eq. 43 (:func:`three_finger_S`).
    """
    p = as_vectors("points", points)
    pr = _pairs(pairs, p.shape[0])
    b = as_float_array("beta", beta)
    if b.shape != (pr.shape[0],):
        raise GraspError(
            "beta",
            f"({pr.shape[0]},)",
            f"shape {b.shape}",
            detail=f"expected shape ({pr.shape[0]},) (one per pair), got {b.shape}",
        )
    rbar = p[pr[:, 0]] - p[pr[:, 1]]
    # the formal forces β r̄ are internal (not the caller's): straight to the invariants, without
    # the checks of lsv's arguments (a stiff spring over a long pair may exceed their ±1e12 range)
    L, S, V = invariants(moment_matrix(rbar, b[:, None] * rbar))
    return LSV(float(L), float(S), float(V))


def triangle_normal(points: Any) -> FloatArray:
    r""":math:`n = r_1 \times r_2 + r_2 \times r_3 + r_3 \times r_1` (eq. 44), (3,) [m²].

    Orthogonal to the plane of three contacts, twice the triangle's area in length.
    """
    p = as_vectors("points", points)
    if p.shape[0] != 3:
        raise GraspError(
            "points",
            "(3, 3)",
            f"shape {p.shape}",
            detail=f"expected three contacts, got n = {p.shape[0]}",
        )
    r = p - p.mean(axis=0)
    return np.cross(r[0], r[1]) + np.cross(r[1], r[2]) + np.cross(r[2], r[0])


def three_finger_S(points: Any, beta: Any) -> float:
    r"""S of a three-finger internal loading by eq. 43: :math:`|n|^2(\bar\beta_1\bar\beta_2 +
    \bar\beta_2\bar\beta_3 + \bar\beta_3\bar\beta_1)`.

    Any two edges of the triangle have :math:`|\bar r_k \times \bar r_l| = |n|` (eq. 44), so the
    result does not depend on the pair order. S ≥ 0 ⇔ condition (45).
    """
    n = triangle_normal(points)
    b = as_float_array("beta", beta)
    if b.shape != (3,):
        raise GraspError(
            "beta",
            "(3,)",
            f"shape {b.shape}",
            detail=f"expected shape (3,), got {b.shape}",
        )
    return float(n @ n * (b[0] * b[1] + b[1] * b[2] + b[2] * b[0]))
