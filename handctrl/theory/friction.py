r"""Coulomb friction at a contact (eq. 46): the true cone, its signed distance, the inner pyramid.

A force f at a contact with inward unit normal n and friction coefficient μ is admissible when

.. math:: |n \times f| \le \mu\, (f \cdot n) \qquad \text{(eq. 46)},

i.e. its tangential part :math:`f_t = f - (f\cdot n) n` and normal part :math:`f_n = f \cdot n`
satisfy :math:`|f_t| \le \mu f_n`. The cone's dual generators are :math:`c(\varphi) = \mu n +
e(\varphi)` (e a unit tangent): f is in the cone iff :math:`c(\varphi)\cdot f \ge 0` for all φ, and
its distance to the surface is :math:`\min_\varphi c(\varphi)\cdot f/\sqrt{1+\mu^2}`. A QP uses an
**inner** pyramid of N facets — tangents :math:`t_k` at angles 2πk/N in the contact frame and
:math:`t_k\cdot f \le \mu\cos(\pi/N)\, f_n` — whose vertices lie on the cone, so every force it
admits is inside the true cone.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import (
    FloatArray,
    as_int,
    as_per_contact,
    as_scalar,
    as_unit_vectors,
    as_vectors,
    same_shape,
)
from handctrl.theory.spatial import tangents

__all__ = [
    "cone_distance",
    "cone_margin",
    "friction_pyramid",
    "in_cone",
    "normal_tangential",
    "pyramid_rows",
    "torsion_distance",
]


def cone_distance(fn: FloatArray, ft: FloatArray, mu: FloatArray) -> FloatArray:
    r"""Signed Euclidean distance [N] of forces with normal part ``fn`` and tangential magnitude
    ``ft`` ≥ 0 to the surface of the cone :math:`|f_t| \le \mu f_n` (eq. 46); broadcasts.

    Inside (and beside the cone, where the nearest point is on a generator) it is
    :math:`(\mu f_n - |f_t|)/\sqrt{1+\mu^2}`; in the polar cone, where the apex is the nearest
    point (:math:`\mu |f_t| + f_n < 0`), it is :math:`-|f|`.
    """
    lateral = (mu * fn - ft) / np.sqrt(1.0 + mu * mu)
    apex = -np.hypot(fn, ft)  # |f| (no underflow for tiny forces)
    out: FloatArray = np.where(mu * ft + fn >= 0.0, lateral, apex)
    return out


def torsion_distance(fn: FloatArray, tau: FloatArray, gamma: FloatArray) -> FloatArray:
    r"""Margin [N·m] of torsions ``tau`` about the normals to the soft-contact limit
    :math:`|\tau| \le \gamma f_n` (torsional friction γ [m], normal part ``fn`` [N]):
    :math:`\gamma f_n - |\tau|`, >= 0 inside; broadcasts. The limit is the two linear
    conditions :math:`\pm\tau \le \gamma f_n` (exact: no pyramid is needed).
    """
    out: FloatArray = gamma * fn - np.abs(tau)
    return out


def normal_parts(f: FloatArray, n: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(f·n, |f − (f·n) n|) of forces and unit normals (..., 3), without checks."""
    fn = np.einsum("...j,...j->...", f, n)
    t = f - fn[..., None] * n  # the tangential part itself: |f|² − f_n² cancels (to √eps |f|)
    ft = np.sqrt(np.einsum("...j,...j->...", t, t))
    return fn, ft


def normal_tangential(forces: ArrayLike, normals: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Split forces into normal magnitudes :math:`f_n = f\cdot n` (n,) and tangential parts (n, 3)."""
    f = as_vectors("forces", forces)
    n = as_unit_vectors("normals", normals)
    same_shape("forces", f, "normals", n)
    fn = np.einsum("ij,ij->i", f, n)
    return fn, f - fn[:, None] * n


def cone_margin(forces: ArrayLike, normals: ArrayLike, mu: ArrayLike) -> FloatArray:
    r"""Signed Euclidean distance [N] of each force to the surface of its true Coulomb cone.

    Positive inside the cone :math:`|n \times f| \le \mu (f \cdot n)` (eq. 46), negative outside
    (:func:`cone_distance`).

    Parameters
    ----------
    forces
        Forces applied by the fingers on the object, shape (n, 3) [N].
    normals
        Inward unit normals, shape (n, 3).
    mu
        Friction coefficient(s) >= 0, scalar or (n,).

    Returns
    -------
    Array of shape (n,) [N].
    """
    f = as_vectors("forces", forces)
    n = as_unit_vectors("normals", normals)
    same_shape("forces", f, "normals", n)
    m = as_per_contact("mu", mu, f.shape[0])
    return cone_distance(*normal_parts(f, n), m)


def in_cone(
    forces: ArrayLike, normals: ArrayLike, mu: ArrayLike, *, tol: float = 0.0
) -> np.ndarray:
    """Whether each force lies in its Coulomb cone, up to ``tol`` >= 0 [N] (boolean array, (n,))."""
    t = as_scalar("tol", tol, minimum=0.0)
    return cone_margin(forces, normals, mu) >= -t


def pyramid_rows(normals: FloatArray, mu: FloatArray, facets: int) -> FloatArray:
    r"""Unit-norm rows of the inner friction pyramid, (n, facets, 3): ``A[i] @ f_i <= 0``.

    Row k is :math:`(t_k - \mu\cos(\pi/N)\, n)/\sqrt{1 + \mu^2\cos^2(\pi/N)}` with :math:`t_k`
    at angle 2πk/N in the frame of :func:`~handctrl.theory.spatial.tangents`. The scaling to unit
    norm makes a row's value the distance of f to that facet, so ``A[i] @ f_i <= -δ`` keeps f a
    distance δ inside the pyramid, hence inside the true cone. No checks (hot path).
    """
    t1, t2 = tangents(normals)
    ang = 2.0 * np.pi * np.arange(facets) / facets
    mu_in = mu * np.cos(np.pi / facets)
    rows: FloatArray = (
        np.cos(ang)[None, :, None] * t1[:, None, :]
        + np.sin(ang)[None, :, None] * t2[:, None, :]
        - mu_in[:, None, None] * normals[:, None, :]
    ) / np.sqrt(1.0 + mu_in**2)[:, None, None]
    return rows


def friction_pyramid(normals: ArrayLike, mu: ArrayLike, facets: int = 8) -> FloatArray:
    r"""Rows of the **inner** friction pyramid, shape (n, facets, 3): ``A[i] @ f_i <= 0``.

    With N = ``facets`` unit tangents :math:`t_k` at angles :math:`2\pi k/N` in the contact frame,
    facet k is :math:`t_k \cdot f - \mu\cos(\pi/N)\, (n \cdot f) \le 0`, scaled to unit norm
    (:func:`pyramid_rows`, the rows the planner uses). The polygon with apothem
    :math:`\mu\cos(\pi/N)` has its vertices on the circle of radius μ, so it is inscribed in the
    true cone: every force satisfying these rows lies inside the Coulomb cone (eq. 46).
    """
    n = as_unit_vectors("normals", normals)
    m = as_per_contact("mu", mu, n.shape[0])
    return pyramid_rows(n, m, as_int("facets", facets, minimum=3))
