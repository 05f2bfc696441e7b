r"""Joint ↔ Cartesian stiffness of the fingers, with the geometric stiffness of a loaded finger.

Finger i has the translational fingertip Jacobian :math:`J_i` (3 × n_i, over its own joints, palm
frame) and the joint stiffness block :math:`K_{q,i}` (n_i × n_i,
:math:`\delta\tau = -K_q\,\delta q`).

Sign convention of the load: ``forces`` f_i are the forces each fingertip applies **on the object**
(the project's convention), so the object pushes back on the finger with −f_i and the static joint
torque is :math:`\tau_i = J_i^T f_i`. The fingertip law :math:`F = f + K_x (x_d - x(q))` realised
through :math:`\tau = J^T F` has the joint stiffness :math:`K_q = -\partial\tau/\partial q`:

.. math:: K_q = J^T K_x J + K_g, \qquad
          K_g = -\frac{\partial (J^T f)}{\partial q}\Big|_{f} = -\sum_a f_a \nabla^2_q x_a(q)

(the conservative congruence transformation: :math:`K_g = \partial(J^T f_{ext})/\partial q` with
:math:`f_{ext} = -f` the load on the finger). :math:`K_g` is symmetric: it is the Hessian of
:math:`-x(q)\cdot f`; it comes from Pinocchio's kinematic Hessians. The reverse map, from a joint
stiffness to the stiffness felt at the fingertip under the same load, is

.. math:: K_x = \big(J (K_q - K_g)^{-1} J^T\big)^{-1}

(unloaded: :math:`K_x = (J K_q^{-1} J^T)^{-1}`, docs/design.md, "Fingers"). A finger with more joints than
3 has a null space that :math:`J^T K_x J` does not stiffen; ``null_stiffness`` adds
:math:`k_n (I - J^+ J)` there, and with it the two maps are exact inverses.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from handctrl._validation import (
    FloatArray,
    as_float_array,
    as_gains,
    as_per_contact,
    as_scalar,
    as_vectors,
)
from handctrl.errors import GraspError
from handctrl.hand.model import Hand

__all__ = [
    "CartesianStiffness",
    "cartesian_stiffness",
    "geometric_stiffness",
    "joint_stiffness",
    "null_projectors",
]


@functools.lru_cache(maxsize=1)
def _hessian_is_column_major() -> bool:
    """Whether the bindings hand out Eigen's column-major Hessian tensor buffer with C strides
    (pin 3.x–4.1 do). Probed once on a two-joint arm with a known Hessian.
    """
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    j2 = model.addJoint(j1, pin.JointModelRY(), pin.SE3(np.eye(3), np.array([1.0, 0, 0])), "j2")
    model.addJointFrame(j2)
    data = model.createData()
    q = np.array([0.3, 0.7])
    pin.computeJointKinematicHessians(model, data, q)
    raw = np.asarray(pin.getJointKinematicHessian(model, data, j2, pin.WORLD))
    # The world-frame axis of joint 1 (column 0) never depends on q: H[:, 0, :] = 0, while the
    # axis of joint 2 turns with joint 1: H[3:, 1, 0] = ω_1 × ω_2 ≠ 0.
    as_c = raw.reshape(6, 2, 2)
    as_f = raw.ravel().reshape((6, 2, 2), order="F")
    if np.allclose(as_f[:, 0, :], 0.0) and not np.allclose(as_f[3:, 1, 0], 0.0):
        return True
    if np.allclose(as_c[:, 0, :], 0.0) and not np.allclose(as_c[3:, 1, 0], 0.0):
        return False
    raise GraspError(
        "pinocchio",
        "a kinematic Hessian (6, nv, nv) in a known memory layout",
        f"an unrecognised layout of shape {raw.shape}",
    )


def _frame_hessian(hand: Hand, frame_id: int) -> FloatArray:
    """H[a, j, k] = ∂J[a, j]/∂q_k of a frame (LOCAL_WORLD_ALIGNED), (6, nv, nv); requires
    ``computeJointKinematicHessians`` on ``hand.data``.
    """
    raw = np.asarray(
        pin.getFrameKinematicHessian(hand.model, hand.data, frame_id, pin.LOCAL_WORLD_ALIGNED)
    )
    nv = hand.nv
    if _hessian_is_column_major():
        return raw.ravel().reshape((6, nv, nv), order="F")
    return raw.reshape(6, nv, nv)


def _loads(hand: Hand, forces: Any) -> FloatArray:
    return as_vectors("forces", forces, rows=hand.n, per="force per finger")


def geometric_stiffness(hand: Hand, q: Any, forces: Any) -> FloatArray:
    r"""The geometric stiffness :math:`K_g = -\partial (\sum_i J_i^T f_i)/\partial q` (nv, nv)
    [N·m/rad] for fingertip forces f_i (n, 3) applied **on the object** (module docstring).
    """
    qq = hand.check_q(q)
    f = _loads(hand, forces)
    pin.computeJointJacobians(hand.model, hand.data, qq)
    pin.updateFramePlacements(hand.model, hand.data)
    pin.computeJointKinematicHessians(hand.model, hand.data, qq)
    Kg = np.zeros((hand.nv, hand.nv))
    for i, fid in enumerate(hand.tip_frame_ids):
        Kg -= np.tensordot(f[i], _frame_hessian(hand, fid)[:3], axes=1)
    return 0.5 * (Kg + Kg.T)  # exact symmetry (a Hessian); removes round-off only


def _joint_matrix(hand: Hand, value: Any) -> FloatArray:
    arr = as_float_array("joint_stiffness", value)
    nv = hand.nv
    if arr.ndim <= 1:
        return np.diag(as_per_contact("joint_stiffness", arr, nv, minimum=0.0))
    if arr.shape != (nv, nv):
        raise GraspError(
            "joint_stiffness", f"a scalar, ({nv},) or ({nv}, {nv})", f"shape {arr.shape}"
        )
    if not np.allclose(arr, arr.T, atol=1e-9 * (1.0 + np.abs(arr).max())):
        raise GraspError("joint_stiffness", "a symmetric matrix", "a non-symmetric matrix")
    return arr


def null_projectors(J: Any, damping: float = 0.0) -> FloatArray:
    r"""Null-space projectors :math:`N = I - J^+ J` of finger Jacobians J (..., k, m), (..., m, m);
    with ``damping`` λ the damped :math:`J^+ = J^T (J J^T + λ^2 I)^{-1}`.

    Without damping the rows of J must be independent (a singular :math:`J J^T` raises a
    GraspError naming ``J``: give a positive ``damping``).
    """
    J = as_float_array("J", J)
    if J.ndim < 2:
        raise GraspError("J", "Jacobians of shape (..., k, m)", f"shape {J.shape}")
    lam = as_scalar("damping", damping, minimum=0.0)
    JJt = J @ np.swapaxes(J, -1, -2) + lam**2 * np.eye(J.shape[-2])
    if lam == 0.0 and np.any(np.linalg.matrix_rank(JJt) < J.shape[-2]):
        raise GraspError(
            "J", "independent rows (or a positive damping)", "a rank-deficient Jacobian"
        )
    pinv_J = np.swapaxes(np.linalg.solve(JJt, J), -1, -2)  # (..., m, 3)
    return np.eye(J.shape[-1]) - pinv_J @ J


def joint_stiffness(
    hand: Hand, q: Any, cartesian_stiffness: Any, forces: Any = None, *, null_stiffness: Any = 0.0
) -> FloatArray:
    r"""The joint stiffness realising fingertip stiffnesses K_x under a load (module docstring).

    .. math:: K_q = \operatorname{blockdiag}_i\big(J_i^T K_{x,i} J_i + k_{n,i}(I - J_i^+ J_i)\big)
              + K_g(f)

    Parameters
    ----------
    cartesian_stiffness
        K_x per finger [N/m]: scalar, (n,), (3, 3) or (n, 3, 3).
    forces
        Fingertip forces on the object (n, 3) [N], palm frame; None: unloaded (K_g = 0).
    null_stiffness
        k_n [N·m/rad], scalar or (n,): stiffness of each finger's null-space motion.

    Returns
    -------
    K_q (nv, nv) [N·m/rad], block-diagonal by finger (joints of no finger get k_n).
    """
    Kx = as_gains("cartesian_stiffness", cartesian_stiffness, hand.n, matrix=True)
    kn = as_per_contact("null_stiffness", null_stiffness, hand.n, minimum=0.0)
    f = None if forces is None else _loads(hand, forces)
    J = hand.fingertip_jacobians(q)
    Kq = np.zeros((hand.nv, hand.nv))
    owned = np.zeros(hand.nv, dtype=bool)
    for i, cols in enumerate(hand.finger_joints):
        Ji = J[i][:, cols]
        block = Ji.T @ Kx[i] @ Ji
        if kn[i] > 0.0:
            block = block + kn[i] * null_projectors(Ji)
        Kq[np.ix_(cols, cols)] = block
        owned[cols] = True
    for k in np.flatnonzero(~owned):  # joints of no finger (e.g. a wrist): held by k_n
        Kq[k, k] = kn.max()
    if f is not None:
        Kq += geometric_stiffness(hand, q, f)
    return Kq


@dataclass(frozen=True)
class CartesianStiffness:
    r"""Fingertip stiffnesses from a joint stiffness (:func:`cartesian_stiffness`).

    Attributes
    ----------
    K
        (n, 3, 3) [N/m]: :math:`(J K^{-1} J^T)^{-1}`, or its pseudo-inverse where the compliance is
        singular (then the stiffness on the directions the finger can move).
    compliance
        (n, 3, 3) [m/N]: :math:`C_i = J_i (K_{q,i} - K_{g,i})^{-1} J_i^T`.
    rank
        (n,) rank of each compliance (3: full).
    singular_directions
        Per finger, (3 − rank, 3) unit vectors u with :math:`C u = 0`: the fingertip cannot move
        along u to first order (fewer than 3 joints, or a singular Jacobian), so no joint
        stiffness produces a stiffness there.
    condition
        (n,) ratio of the largest to the smallest compliance eigenvalue (inf when singular).
    fingers
        Finger names.
    """

    K: FloatArray
    compliance: FloatArray
    rank: np.ndarray
    singular_directions: tuple[FloatArray, ...]
    condition: FloatArray
    fingers: tuple[str, ...]

    @property
    def full_rank(self) -> bool:
        """Every finger produces stiffness in every direction."""
        return bool(np.all(self.rank == 3))

    @property
    def message(self) -> str:
        """One line: every fingertip full rank, or which are not and along what."""
        bad = [
            f"{name} (rank {r}, cannot act along {np.round(u, 3).tolist()})"
            for name, r, u in zip(self.fingers, self.rank, self.singular_directions, strict=True)
            if r < 3
        ]
        if not bad:
            return "every fingertip has a full-rank stiffness"
        return "singular fingertip stiffness: " + "; ".join(bad)

    def __str__(self) -> str:
        return self.message


def cartesian_stiffness(
    hand: Hand, q: Any, joint_stiffness: Any, *, forces: Any = None, rcond: float = 1e-8
) -> CartesianStiffness:
    r"""Fingertip stiffnesses :math:`K_{x,i} = (J_i (K_{q,i} - K_{g,i})^{-1} J_i^T)^{-1}`.

    Parameters
    ----------
    joint_stiffness
        K_q [N·m/rad]: scalar, (nv,) diagonal or (nv, nv) (only each finger's diagonal block is
        used: a coupling between fingers raises).
    forces
        The fingertip forces on the object (n, 3) [N] the finger carries; None: unloaded.
    rcond
        A compliance eigenvalue below ``rcond`` × the largest counts as zero.
    """
    rcond = as_scalar("rcond", rcond, minimum=0.0, maximum=1.0)
    Kq = _joint_matrix(hand, joint_stiffness)
    if forces is not None:
        Kq = Kq - geometric_stiffness(hand, q, forces)
    J = hand.fingertip_jacobians(q)
    cross = np.zeros((hand.nv, hand.nv), dtype=bool)  # pairs of joints of different fingers
    for i, a in enumerate(hand.finger_joints):
        for b in hand.finger_joints[i + 1 :]:
            cross[np.ix_(a, b)] = cross[np.ix_(b, a)] = True
    coupling = float(np.abs(Kq[cross]).max(initial=0.0))
    if coupling > 1e-9 * (1.0 + np.abs(Kq).max()):
        raise GraspError(
            "joint_stiffness",
            "one block per finger (block-diagonal)",
            f"a coupling of {coupling:g} N·m/rad between the joints of different fingers",
        )
    K, C, rank, dirs, cond = [], [], [], [], []
    for i, cols in enumerate(hand.finger_joints):
        Ji, block = J[i][:, cols], Kq[np.ix_(cols, cols)]
        lam = np.linalg.eigvalsh(0.5 * (block + block.T))
        if lam[0] <= 1e-12 * max(lam[-1], 1e-300):
            what = "K_q − K_g" if forces is not None else "K_q"
            raise GraspError(
                "joint_stiffness",
                "positive definite blocks",
                f"least eigenvalue {lam[0]:.3g}",
                detail=f"{what} of finger {hand.fingers[i]!r} is not "
                f"positive definite (least eigenvalue {lam[0]:.3g} N·m/rad)",
            )
        Ci = Ji @ np.linalg.solve(block, Ji.T)
        Ci = 0.5 * (Ci + Ci.T)
        w, V = np.linalg.eigh(Ci)
        keep = w > rcond * max(w[-1], 0.0)
        K.append((V[:, keep] / w[keep]) @ V[:, keep].T)
        C.append(Ci)
        rank.append(int(keep.sum()))
        dirs.append(np.ascontiguousarray(V[:, ~keep].T))
        cond.append(w[-1] / w[0] if keep.all() else np.inf)
    return CartesianStiffness(
        np.array(K), np.array(C), np.array(rank), tuple(dirs), np.array(cond), hand.fingers
    )
