r"""The external/internal split of a force distribution (paper §4, eqs. 19–32; private module).

The geometric centre :math:`\rho_c = \frac1n\sum\rho_i` (eq. 19), :math:`r_i = \rho_i - \rho_c`,
the contact tensor :math:`J_c = \sum_i (r_i^T r_i) I - r_i r_i^T` (eq. 24), the pseudo-inverse
("external", the paper's "gravity") part of forces with total wrench :math:`[f_c, m_o] = G f`,
:math:`f_i = f_c/n - r_i \times J_c^{-1}(m_o - \rho_c \times f_c)` in O(n) (eqs. 20–23), the
internal rest in the null space of G (eq. 32), and the closed-form L-S-V of the gravity-induced
forces (eqs. 25–27). The public names are re-exported by :mod:`handctrl.decomposition`, whose
documentation gives the whole of §4.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_float_array, as_vectors, read_only, same_shape
from handctrl.errors import GraspError
from handctrl.theory.stability import LSV

__all__ = [
    "COLLINEAR_TOL",
    "ForceDecomposition",
    "contact_tensor",
    "decompose_forces",
    "external_forces",
    "geometric_center",
    "gravity_lsv",
    "gravity_lsv_from_geometry",
]

#: Points count as collinear when λ_min(J_c) <= COLLINEAR_TOL · λ_max(J_c).
COLLINEAR_TOL = 1e-10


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
            "points",
            "n >= 3, not collinear",
            f"n = {n}",
            detail=f"expected at least 3 contact points that are not collinear (J_c of eq. 24 is "
            f"singular otherwise), got n = {n}",
        )
    center = p.mean(axis=0)
    r = p - center
    J = _tensor(r)
    w = np.linalg.eigvalsh(J)
    if w[0] <= COLLINEAR_TOL * max(w[2], 0.0):
        raise GraspError(
            "points",
            "points not on a common line",
            "collinear points",
            detail="the contact points are collinear (or coincide), so the contact tensor J_c "
            f"(eq. 24) is singular (eigenvalues {np.array2string(w, precision=3)})",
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
    from handctrl._validation import as_vector3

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
        external=read_only(ext),
        internal=read_only(f - ext),
        force=read_only(f_c),
        moment=read_only(m_o),
        center=read_only(center),
        contact_tensor=read_only(J),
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
                name,
                "(..., 3)",
                f"shape {arr.shape}",
                detail=f"expected shape (..., 3), got shape {arr.shape}",
            )
    J = as_float_array("contact_tensor", contact_tensor)
    if J.shape != (3, 3) or not np.allclose(J, J.T, rtol=0.0, atol=1e-12 * np.abs(J).max()):
        raise GraspError(
            "contact_tensor",
            "symmetric (3, 3)",
            f"shape {J.shape}",
            detail="expected a symmetric (3, 3) matrix",
        )
    w = np.linalg.eigvalsh(J)
    if w[0] <= COLLINEAR_TOL * max(w[2], 0.0):
        raise GraspError(
            "contact_tensor",
            "positive definite",
            f"eigenvalues {np.array2string(w, precision=3)}",
            detail="expected a positive definite J_c (points not collinear)",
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
    from handctrl._validation import as_vector3

    _, center, _, J = _geometry(points)
    f = as_vector3("f_c", f_c)
    try:
        return gravity_lsv_from_geometry(center, J, f)
    except GraspError as exc:  # ρ_c or J_c (of size |ρ|²) beyond the accepted magnitudes
        raise GraspError(
            "points",
            "contact points whose geometry (ρ_c, J_c) stays within the accepted magnitudes",
            str(exc),
        ) from None
