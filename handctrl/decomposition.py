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

from ._force_split import (
    COLLINEAR_TOL,
    ForceDecomposition,
    contact_tensor,
    decompose_forces,
    external_forces,
    geometric_center,
    gravity_lsv,
    gravity_lsv_from_geometry,
)
from ._virtual_springs import (
    VirtualSprings,
    internal_lsv,
    spring_matrix,
    spring_pairs,
    three_finger_S,
    triangle_normal,
    virtual_springs,
)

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
