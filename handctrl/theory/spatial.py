r"""Spatial algebra of a grasp: the skew operator, contact frames, the grasp matrix, the grasp
stiffness of finger springs, and every rotation handctrl uses (one convention).

Conventions: contact points ``points`` (n, 3) are the vectors ρ_i from the object's centre of mass
O, normals are **inward** unit vectors, forces are applied by the fingers on the object. The grasp
matrix maps the forces to the wrench they exert about O, and equilibrium with an external wrench
w = [w_f, w_m] reads (the paper's B_o, eq. 20)

.. math:: G f + w = 0, \qquad G = \begin{bmatrix} I & \dots & I \\
          \Omega(\rho_1) & \dots & \Omega(\rho_n) \end{bmatrix} \in \mathbb{R}^{6 \times 3n}.

Rotations: matrices act on column vectors (``p_world = R @ p_body``); a rotation vector θk is
:math:`\exp(\Omega(\theta k))` (Rodrigues); **quaternions are (x, y, z, w)**, scalar last, the order
of Pinocchio's ``Quaternion.coeffs()``, SciPy and the scenario files; roll-pitch-yaw is
:math:`R = R_z(\text{yaw})\,R_y(\text{pitch})\,R_x(\text{roll})` (Pinocchio's ``rpyToMatrix``).
MuJoCo's (w, x, y, z) is converted where MuJoCo is called, nowhere else.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import FloatArray, as_float_array, as_unit_vectors, as_vectors
from handctrl.errors import GraspError

__all__ = [
    "contact_frames",
    "grasp_matrix",
    "grasp_stiffness",
    "matrix_to_quaternion",
    "quaternion_to_matrix",
    "rotate_vectors",
    "rotation_matrix",
    "rpy_to_matrix",
    "skew",
    "tangent_basis",
    "tangents",
    "torsion_matrix",
    "transform_points",
]


def skew(a: ArrayLike) -> FloatArray:
    r"""The skew matrix :math:`\Omega(a)` with :math:`\Omega(a) b = a \times b` (paper §2).

    Parameters
    ----------
    a
        A 3-vector or a stack of them, shape (..., 3).

    Returns
    -------
    Array of shape (..., 3, 3).
    """
    v = as_float_array("a", a)
    if v.shape[-1:] != (3,):
        raise GraspError("a", "shape (..., 3)", f"shape {v.shape}")
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


def tangents(normals: FloatArray) -> tuple[FloatArray, FloatArray]:
    r"""Two unit tangents :math:`t_1, t_2` per unit normal, :math:`t_1 \times t_2 = n` (no checks).

    Duff et al., "Building an orthonormal basis, revisited" (JCGT 2017): branch-free and
    deterministic (the same normal always gives the same tangents). ``normals`` (..., 3).
    """
    nx, ny, nz = normals[..., 0], normals[..., 1], normals[..., 2]
    sign = np.where(nz >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + nz)
    b = nx * ny * a
    t1 = np.stack([1.0 + sign * nx * nx * a, sign * b, -sign * nx], axis=-1)
    t2 = np.stack([b, sign + ny * ny * a, -ny], axis=-1)
    return t1, t2


def tangent_basis(normals: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Two unit tangents :math:`t_1, t_2` per normal with :math:`t_1 \times t_2 = n`.

    The construction is deterministic and branch-free (:func:`tangents`).

    Parameters
    ----------
    normals
        Unit normals, shape (n, 3).

    Returns
    -------
    t1, t2
        Arrays of shape (n, 3).
    """
    return tangents(as_unit_vectors("normals", normals))


def contact_frames(normals: ArrayLike) -> FloatArray:
    r"""Rotation matrices ``R_i = [t1 t2 n]`` (columns) of the contact frames, shape (n, 3, 3).

    The third axis is the inward normal; the first two are :func:`tangent_basis`. A force
    expressed in the contact frame is ``R_i.T @ f_i = (f_t1, f_t2, f_n)``.
    """
    n = as_unit_vectors("normals", normals)
    t1, t2 = tangents(n)
    return np.stack([t1, t2, n], axis=-1)


def grasp_matrix(points: ArrayLike) -> FloatArray:
    r"""The grasp matrix :math:`G \in \mathbb{R}^{6\times 3n}` (the paper's :math:`B_o`, eq. 20).

    ``G @ f.ravel()`` is the wrench ``[Σ f_i, Σ ρ_i × f_i]`` that the contact forces exert on the
    object about its centre of mass; equilibrium with an external wrench ``w`` is ``G f + w = 0``.
    """
    p = as_vectors("points", points)
    n = p.shape[0]
    G = np.zeros((6, 3 * n))
    G[0:3, :] = np.tile(np.eye(3), n)
    G[3:6, :] = skew(p).transpose(1, 0, 2).reshape(3, 3 * n)
    return G


def torsion_matrix(normals: FloatArray) -> FloatArray:
    r"""The columns :math:`T = [0;\ n_1 \dots n_n] \in \mathbb{R}^{6\times n}` that the torsions of
    soft contacts add to the grasp map (no checks: unit normals (n, 3) as validated by the caller).

    A soft contact transmits, besides its force f_i, a couple :math:`\tau_i n_i` about its inward
    unit normal (a scalar torsion τ_i [N·m]), so the fingers' wrench on the object is
    :math:`G f + T \tau` and equilibrium with an external wrench w is :math:`G f + T\tau + w = 0`.
    """
    n = normals.shape[0]
    T = np.zeros((6, n))
    T[3:6, :] = normals.T
    return T


def grasp_stiffness(points: FloatArray, weights: FloatArray) -> FloatArray:
    r"""The 6×6 stiffness that finger springs give the object, :math:`C_6 = \sum_i G_i^T W_i G_i`.

    :math:`G_i = [I, -\Omega(\rho_i)]` maps a small object displacement q = (Δx, θ) to the motion
    :math:`\Delta x + \theta \times \rho_i` of contact i, and the spring :math:`\Delta f_i =
    -W_i \Delta x_i` (eq. 61) pulls it back; the object then feels :math:`-C_6 q`. With scalar
    weights :math:`W_i = w_i I` the rotational block is
    :math:`\sum_i w_i \Omega(\rho_i)^T\Omega(\rho_i)`, the C of eq. 65 when ρ is taken from ρ_s.

    Parameters
    ----------
    points
        ρ_i (n, 3) [m] (no checks).
    weights
        w_i (n,) or W_i (n, 3, 3) [N/m].

    Returns
    -------
    (6, 6), symmetric positive semi-definite.
    """
    n = points.shape[0]
    W = weights[:, None, None] * np.eye(3) if weights.ndim == 1 else weights
    Gi = np.concatenate([np.broadcast_to(np.eye(3), (n, 3, 3)), -skew(points)], axis=2)
    C6: FloatArray = np.einsum("iak,iab,ibl->kl", Gi, W, Gi)
    return C6


def rotation_matrix(rotation_vector: ArrayLike) -> FloatArray:
    r""":math:`\exp(\Omega(\theta))` for rotation vectors θ (..., 3) [rad] (Rodrigues' formula).

    :math:`R = I + a\,\Omega(\theta) + b\,\Omega(\theta)^2` with :math:`a = \sin t/t`,
    :math:`b = (1 - \cos t)/t^2 = 2\sin^2(t/2)/t^2`, t = |θ| (series below t = 1e-5, so there is
    no cancellation). Returns (..., 3, 3).
    """
    s = as_float_array("rotation_vector", rotation_vector)
    if s.shape[-1:] != (3,):
        raise GraspError("rotation_vector", "shape (..., 3)", f"shape {s.shape}")
    t2 = np.einsum("...i,...i->...", s, s)
    t = np.sqrt(t2)
    small = t2 < 1e-10
    safe = np.where(small, 1.0, t)
    a = np.where(small, 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0), np.sin(safe) / safe)
    h = np.sin(0.5 * safe) / safe
    b = np.where(small, 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0), 2.0 * h * h)
    K = skew(s)
    R: FloatArray = np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)
    return R


def quaternion_to_matrix(quaternion: ArrayLike) -> FloatArray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) = **(x, y, z, w)**."""
    q = as_float_array("quaternion", quaternion)
    if q.shape[-1:] != (4,):
        raise GraspError("quaternion", "shape (..., 4) = (x, y, z, w)", f"shape {q.shape}")
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty((*q.shape[:-1], 3, 3))
    R[..., 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[..., 0, 1] = 2.0 * (x * y - w * z)
    R[..., 0, 2] = 2.0 * (x * z + w * y)
    R[..., 1, 0] = 2.0 * (x * y + w * z)
    R[..., 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[..., 1, 2] = 2.0 * (y * z - w * x)
    R[..., 2, 0] = 2.0 * (x * z - w * y)
    R[..., 2, 1] = 2.0 * (y * z + w * x)
    R[..., 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return R


def matrix_to_quaternion(rotation: ArrayLike) -> FloatArray:
    """The unit quaternion **(x, y, z, w)**, w ≥ 0, of a rotation matrix (3, 3) (Shepperd's
    method: the largest of the four squared components is computed first, so no division is
    ill-conditioned).
    """
    R = as_float_array("rotation", rotation)
    if R.shape != (3, 3):
        raise GraspError("rotation", "a (3, 3) rotation matrix", f"shape {R.shape}")
    tr = float(np.trace(R))
    i = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if i == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    elif i == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif i == 2:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] + R[1, 1] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] - R[1, 1] + R[2, 2])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
    out = np.array(q) / np.linalg.norm(q)
    return -out if out[3] < 0.0 else out


def rpy_to_matrix(rpy: ArrayLike) -> FloatArray:
    r"""Roll, pitch, yaw [rad] (3,) to :math:`R = R_z(\text{yaw})\,R_y(\text{pitch})\,R_x(\text{roll})`
    (Pinocchio's ``rpy.rpyToMatrix``).
    """
    r = as_float_array("rpy", rpy)
    if r.shape != (3,):
        raise GraspError("rpy", "(3,) = [roll, pitch, yaw]", f"shape {r.shape}")
    cr, cp, cy = np.cos(r)
    sr, sp, sy = np.sin(r)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def transform_points(transform: FloatArray, points: ArrayLike) -> FloatArray:
    r"""Points (n, 3) of frame B in frame A: :math:`p_A = R p_B + t` with ``transform`` the
    (4, 4) homogeneous matrix of B in A (e.g. ``transform_object_to_palm``: object → palm).
    """
    T = np.asarray(transform, dtype=np.float64)
    out: FloatArray = np.asarray(points, dtype=np.float64) @ T[:3, :3].T + T[:3, 3]
    return out


def rotate_vectors(transform: FloatArray, vectors: ArrayLike) -> FloatArray:
    r"""Free vectors (n, 3) of frame B (normals, forces, directions) in frame A:
    :math:`v_A = R v_B` with ``transform`` the (4, 4) matrix of B in A (its translation unused).
    """
    T = np.asarray(transform, dtype=np.float64)
    out: FloatArray = np.asarray(vectors, dtype=np.float64) @ T[:3, :3].T
    return out
