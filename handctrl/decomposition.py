r"""External/internal decomposition of a force distribution and virtual springs (paper §4).

With the geometric centre :math:`\rho_c = \frac1n\sum\rho_i` (eq. 19) and
:math:`r_i = \rho_i - \rho_c`, the grasp matrix factors as :math:`G = B_{oc} B_c` (eqs. 20–21)
and, since :math:`\sum r_i = 0`, :math:`B_c B_c^T = \operatorname{diag}(nI, J_c)` with the
*contact tensor*

.. math:: J_c = \sum_i (r_i^T r_i) I - r_i r_i^T \qquad \text{(eq. 24)},

the inertia tensor of unit masses at the r_i. It is positive definite iff n ≥ 3 and the points are
not collinear; otherwise the functions that need :math:`J_c^{-1}` raise :class:`GraspError`.

- The pseudo-inverse ("external", the paper's "gravity") part of forces with total wrench
  :math:`[f_c, m_o] = G f` is, in O(n) block form (eqs. 22–23),
  :math:`f_i = f_c/n - r_i \times J_c^{-1}(m_o - \rho_c \times f_c)`; the rest is internal, in the
  null space of G (eq. 32), and orthogonal to the external part.
- Virtual springs (eqs. 33–38): :math:`\alpha_{ij} = (r_i - r_j)^T(f_i - f_j)`,
  :math:`\alpha = A_o f` and :math:`\beta = (A_o A_o^T)^{-1}\alpha`. The rows of :math:`A_o` lie
  in the null space of G, which has dimension 3n − 6, while there are N = n(n−1)/2 rows:
  :math:`A_o A_o^T` is invertible only for n = 3 (non-collinear) and n = 4 (non-coplanar). The
  paper's "nonsingular for n ≤ 7" is what comparing N with 3n (instead of 3n − 6) gives; it is
  singular for every n ≥ 5. In the singular cases we return the minimum-norm
  :math:`\beta = (A_o A_o^T)^+\alpha` and report whether :math:`A_o^T\beta` reproduces the
  internal forces. It does whenever the rows of A_o span the whole null space (n ≥ 5 points in
  general position); it does not for coplanar points with n ≥ 4, whose out-of-plane internal
  forces no spring in the plane can carry (the paper's own four-finger example of §5 is coplanar:
  there rank A_o = 5 < 6).
- Eq. 34: :math:`\frac1n\sum_{i<j}\alpha_{ij} = \sum_i r_i\cdot f_i = L - \rho_c\cdot\sum_i f_i`,
  the L of the internal part. It equals L exactly when :math:`\rho_c \cdot \sum f_i = 0` (no
  net force, or :math:`\rho_c = 0`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import FloatArray, as_float_array, as_vectors, same_shape
from .errors import GraspError
from .stability import LSV, lsv

__all__ = [
    "COLLINEAR_TOL",
    "ForceDecomposition",
    "VirtualSprings",
    "contact_tensor",
    "decompose_forces",
    "external_forces",
    "geometric_center",
    "gravity_lsv",
    "gravity_lsv_from_geometry",
    "internal_lsv",
    "spring_matrix",
    "spring_pairs",
    "three_finger_S",
    "triangle_normal",
    "virtual_springs",
]

#: Points count as collinear when λ_min(J_c) <= COLLINEAR_TOL · λ_max(J_c).
COLLINEAR_TOL = 1e-10


def _read_only(a: Any) -> FloatArray:
    arr = np.array(a, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def geometric_center(points: Any) -> FloatArray:
    r"""The geometric centre of the contacts, :math:`\rho_c = \frac1n\sum_i \rho_i` (eq. 19) [m]."""
    return as_vectors("points", points).mean(axis=0)


def _tensor(r: FloatArray) -> FloatArray:
    Mc = r.T @ r  # Σ r_i r_iᵀ
    return np.trace(Mc) * np.eye(3) - Mc


def contact_tensor(points: Any) -> FloatArray:
    r"""The contact tensor :math:`J_c = \sum_i (r_i^T r_i) I - r_i r_i^T` (eq. 24), (3, 3) [m²].

    Here :math:`r_i = \rho_i - \rho_c` (eq. 19).

    The inertia tensor of unit masses at the contact points about their geometric centre; it is
    singular for fewer than three points or collinear points (no check here).
    """
    p = as_vectors("points", points)
    return _tensor(p - p.mean(axis=0))


def _geometry(points: Any) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(p, ρ_c, r, J_c) with J_c checked positive definite (n ≥ 3, not collinear)."""
    p = as_vectors("points", points)
    n = p.shape[0]
    if n < 3:
        raise GraspError(
            f"points: expected at least 3 contact points that are not collinear (J_c of eq. 24 is "
            f"singular otherwise), got n = {n}",
            argument="points",
            expected="n >= 3, not collinear",
            received=f"n = {n}",
        )
    center = p.mean(axis=0)
    r = p - center
    J = _tensor(r)
    w = np.linalg.eigvalsh(J)
    if w[0] <= COLLINEAR_TOL * max(w[2], 0.0):
        raise GraspError(
            "points: the contact points are collinear (or coincide), so the contact tensor J_c "
            f"(eq. 24) is singular (eigenvalues {np.array2string(w, precision=3)})",
            argument="points",
            expected="points not on a common line",
            received="collinear points",
        )
    return p, center, r, J


def external_forces(points: Any, force: Any, moment: Any = None) -> FloatArray:
    r"""The pseudo-inverse (minimum-norm) forces that exert the wrench [force, moment] (eqs. 22–23).

    .. math:: f_i = \frac{f_c}{n} - r_i \times J_c^{-1}(m_o - \rho_c \times f_c),

    i.e. ``pinv(G) @ [f_c, m_o]`` in O(n). With :math:`m_o = 0` it is eq. 23,
    :math:`f_i = f_c/n + r_i \times J_c^{-1}(\rho_c \times f_c)`: the fingers carrying the weight,
    :math:`f_c = -m g`, without internal loading.

    Parameters
    ----------
    points
        Contact points ρ_i from the centre of mass, (n, 3) [m], n ≥ 3, not collinear.
    force
        Total finger force :math:`f_c = \sum f_i` (3,) [N].
    moment
        Total finger moment about O, :math:`m_o = \sum \rho_i \times f_i` (3,) [N·m]; default 0.

    Returns
    -------
    Forces (n, 3) [N].
    """
    from ._validation import as_vector3

    p, center, r, J = _geometry(points)
    f_c = as_vector3("force", force)
    m_o = np.zeros(3) if moment is None else as_vector3("moment", moment)
    w = np.linalg.solve(J, m_o - np.cross(center, f_c))
    return f_c / p.shape[0] - np.cross(r, w)


@dataclass(frozen=True, eq=False)
class ForceDecomposition:
    r"""A force distribution split into its external (pseudo-inverse) and internal parts (§4).

    Attributes
    ----------
    external
        ``pinv(G) @ (G f)`` (eqs. 22–23), (n, 3) [N]: the least-norm forces with the same wrench.
    internal
        ``f - external`` (n, 3) [N]: in the null space of G (eq. 32), orthogonal to ``external``.
    force, moment
        The wrench of the forces, :math:`f_c = \sum f_i` (3,) [N] and
        :math:`m_o = \sum \rho_i \times f_i` about O (3,) [N·m].
    center
        The geometric centre ρ_c (eq. 19), (3,) [m].
    contact_tensor
        J_c (eq. 24), (3, 3) [m²].
    """

    external: FloatArray
    internal: FloatArray
    force: FloatArray
    moment: FloatArray
    center: FloatArray
    contact_tensor: FloatArray

    @property
    def wrench(self) -> FloatArray:
        """``G f`` = [force, moment] (6,)."""
        return np.concatenate([self.force, self.moment])


def decompose_forces(points: Any, forces: Any) -> ForceDecomposition:
    r"""Split forces into the pseudo-inverse part of their wrench and internal forces.

    Eqs. 20–23 and 32.

    General wrench, not only gravity: with :math:`[f_c, m_o] = G f`,
    :math:`f^{ext}_i = f_c/n - r_i \times J_c^{-1}(m_o - \rho_c \times f_c)` (O(n), no 6×3n
    pseudo-inverse is formed) and :math:`f^{int} = f - f^{ext}`, so that :math:`G f^{int} = 0` and
    :math:`\sum_i f^{ext}_i \cdot f^{int}_i = 0`. The L of the parts are
    :math:`\rho_c \cdot f_c` (eq. 25; it holds for any :math:`m_o`, since
    :math:`r_i \cdot (r_i \times w) = 0`) and
    :math:`\sum_i r_i \cdot f_i = \frac1n\sum_{i<j}\alpha_{ij}` (eq. 34).

    Raises
    ------
    GraspError
        For n < 3 or collinear points (J_c singular).
    """
    p, center, r, J = _geometry(points)
    f = as_vectors("forces", forces)
    same_shape("points", p, "forces", f)
    f_c = f.sum(axis=0)
    m_o = np.cross(p, f).sum(axis=0)
    w = np.linalg.solve(J, m_o - np.cross(center, f_c))
    ext = f_c / p.shape[0] - np.cross(r, w)
    return ForceDecomposition(
        external=_read_only(ext),
        internal=_read_only(f - ext),
        force=_read_only(f_c),
        moment=_read_only(m_o),
        center=_read_only(center),
        contact_tensor=_read_only(J),
    )


def gravity_lsv_from_geometry(center: Any, contact_tensor: Any, f_c: Any) -> LSV:
    r"""L-S-V of the external forces of eq. 23 from the grasp geometry (eqs. 25–27).

    .. math::
        L &= \rho_c^T f_c, \\
        S &= (\rho_c \times J_c f_c)^T J_c^{-1} m_c + m_c^T (I - 2l J_c^{-1} + s J_c^{-2}) m_c, \\
        V &= \{\rho_c^T (J_c + s J_c^{-1}) m_c\}\{f_c^T J_c^{-1} m_c\},

    with :math:`m_c = \rho_c \times f_c`. **Here l and s are the first two L-S-V invariants of**
    :math:`M_c = \sum_i r_i r_i^T = \tfrac12 \operatorname{tr}(J_c) I - J_c` (i.e.
    ``handctrl.lsv(r, r)``), **not those of J_c** as the paper's text says: with these l, s the
    three formulas hold exactly (verified against the direct L-S-V of the eq. 23 forces in the
    tests); with the invariants of J_c, S and V are wrong.

    Vectorised: ``center`` and ``f_c`` broadcast as (..., 3) against each other; ``contact_tensor``
    is one symmetric positive definite (3, 3).
    """
    rho = as_float_array("center", center)
    f = as_float_array("f_c", f_c)
    for name, arr in (("center", rho), ("f_c", f)):
        if arr.shape[-1:] != (3,):
            raise GraspError(
                f"{name}: expected shape (..., 3), got shape {arr.shape}",
                argument=name,
                expected="(..., 3)",
                received=f"shape {arr.shape}",
            )
    J = as_float_array("contact_tensor", contact_tensor)
    if J.shape != (3, 3) or not np.allclose(J, J.T, rtol=0.0, atol=1e-12 * np.abs(J).max()):
        raise GraspError(
            "contact_tensor: expected a symmetric (3, 3) matrix",
            argument="contact_tensor",
            expected="symmetric (3, 3)",
            received=f"shape {J.shape}",
        )
    w = np.linalg.eigvalsh(J)
    if w[0] <= COLLINEAR_TOL * max(w[2], 0.0):
        raise GraspError(
            "contact_tensor: expected a positive definite J_c (points not collinear)",
            argument="contact_tensor",
            expected="positive definite",
            received=f"eigenvalues {np.array2string(w, precision=3)}",
        )
    Mc = 0.5 * np.trace(J) * np.eye(3) - J
    l = np.trace(Mc)
    s = 0.5 * (l * l - np.trace(Mc @ Mc))
    Ji = np.linalg.inv(J)
    rho, f = np.broadcast_arrays(rho, f)
    m = np.cross(rho, f)
    Jim = m @ Ji  # J_c⁻¹ m_c (J_c symmetric)
    L = np.einsum("...i,...i->...", rho, f)
    S = np.einsum("...i,...i->...", np.cross(rho, f @ J), Jim) + np.einsum(
        "...i,...i->...", m, m - 2.0 * l * Jim + s * (Jim @ Ji)
    )
    V = np.einsum("...i,...i->...", rho, m @ J + s * Jim) * np.einsum("...i,...i->...", f, Jim)
    if np.ndim(L) == 0:
        return LSV(float(L), float(S), float(V))
    return LSV(L, S, V)


def gravity_lsv(points: Any, f_c: Any) -> LSV:
    r"""L-S-V of the gravity-induced forces (eq. 23) by the closed forms of eqs. 25–27.

    ``f_c`` = −m g is the total force the fingers exert (no moment about O). See
    :func:`gravity_lsv_from_geometry` for the formulas and for the reading of l, s: they are the
    invariants of :math:`M_c = \sum r_i r_i^T` = ``handctrl.lsv(r, r)``, not of J_c.

    Raises
    ------
    GraspError
        For n < 3 or collinear points.
    """
    from ._validation import as_vector3

    _, center, _, J = _geometry(points)
    return gravity_lsv_from_geometry(center, J, as_vector3("f_c", f_c))


# -- virtual springs (eqs. 33–45) ------------------------------------------------------------


def spring_pairs(n: int) -> np.ndarray:
    """The default pair order of α and β: (0, 1), (0, 2), …, (n−2, n−1), shape (n(n−1)/2, 2).

    (The paper orders its three-finger example as α_23, α_31, α_12, i.e. ``[(1, 2), (2, 0),
    (0, 1)]`` 0-based; pass such a list as ``pairs`` to use it.)
    """
    if not isinstance(n, (int, np.integer)) or n < 2:
        raise GraspError(
            f"n: expected an integer >= 2, got {n!r}",
            argument="n",
            expected="integer >= 2",
            received=repr(n),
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
            f"pairs: expected an integer array of shape (N, 2), got {arr.shape}",
            argument="pairs",
            expected="(N, 2) integers",
            received=f"shape {arr.shape}",
        )
    if np.any(arr < 0) or np.any(arr >= n) or np.any(arr[:, 0] == arr[:, 1]):
        raise GraspError(
            f"pairs: expected pairs (i, j) of distinct contacts 0 <= i, j < {n}",
            argument="pairs",
            expected=f"0 <= i != j < {n}",
            received=str(arr.tolist()),
        )
    key = np.sort(arr, axis=1)
    if np.unique(key, axis=0).shape[0] != key.shape[0]:
        raise GraspError(
            "pairs: a pair appears twice",
            argument="pairs",
            expected="distinct pairs",
            received=str(arr.tolist()),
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
        :math:`(A_o A_o^T)^+\alpha` (module doc).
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
    :math:`(A_o A_o^T)^+\alpha` otherwise (see the module doc for when it is exact).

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
        alpha=_read_only(alpha),
        beta=_read_only(beta),
        A_o=_read_only(A),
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
            f"beta: expected shape ({pr.shape[0]},) (one per pair), got {b.shape}",
            argument="beta",
            expected=f"({pr.shape[0]},)",
            received=f"shape {b.shape}",
        )
    rbar = p[pr[:, 0]] - p[pr[:, 1]]
    return lsv(rbar, b[:, None] * rbar)


def triangle_normal(points: Any) -> FloatArray:
    r""":math:`n = r_1 \times r_2 + r_2 \times r_3 + r_3 \times r_1` (eq. 44), (3,) [m²].

    Orthogonal to the plane of three contacts, twice the triangle's area in length.
    """
    p = as_vectors("points", points)
    if p.shape[0] != 3:
        raise GraspError(
            f"points: expected three contacts, got n = {p.shape[0]}",
            argument="points",
            expected="(3, 3)",
            received=f"shape {p.shape}",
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
            f"beta: expected shape (3,), got {b.shape}",
            argument="beta",
            expected="(3,)",
            received=f"shape {b.shape}",
        )
    return float(n @ n * (b[0] * b[1] + b[1] * b[2] + b[2] * b[0]))
