r"""The stiffness a :class:`~handctrl.HandController` actually realises, at the joints and at the
fingertips (the gain selector's weights, issue 14's rolling model).

Cartesian law at rest (:math:`\dot q = 0`, :mod:`handctrl.control.cartesian`):
:math:`\tau - g = J^T F + J_\omega^T m_d + N^T y` with :math:`F = f_d + K (x_d - x(q))`, :math:`y = K_n (q_p -
q)`, :math:`N = I - J^T S^{-1} J`, :math:`S = J J^T + \lambda^2 I`. Its joint stiffness
:math:`K_q = -\partial(\tau - g)/\partial q` is, exactly,

.. math:: K_q = J^T K J_x + K_g(F, m_d) + N^T K_n + D_N, \qquad
          (D_N)_{:,k} = H_k^T r + J^T S^{-1}\big(H_k y - H_k J^T r - J H_k^T r\big),
          \quad r = S^{-1} J y

(:math:`J_x = \partial x/\partial q`, :math:`J` the law's Jacobian — the same on a hand without
joints shared by fingers —, :math:`H_k = \partial J/\partial q_k` from Pinocchio's kinematic
Hessians, :math:`K_g(F, m_d) = -\partial(J^T F + J_\omega^T m_d)/\partial q|_{F, m_d}` the loaded fingers'
geometric term (the moments :math:`m_d` of forces acting off the control points, fixed in space);
:math:`D_N` is the turning of the null-space projector, zero at the posture where y = 0). The
joint law's :math:`K_q` is its constant matrix (:attr:`JointLaw.stiffness
<handctrl.control.JointLaw.stiffness>`).

At the fingertips, under the load F the fingers carry, the compliance the object feels is
:func:`~handctrl.hand.fingertip_compliance` of that :math:`K_q`:
:math:`C_i = J_i (K_q - K_g(F, m_d))^{-1} J_i^T` (6 × 6 at the controller's control points: its pad
centres, or the contact points of a :func:`~handctrl.hand.contact_point_hand`). At the plan the
translational part is the commanded K (the null-space term stiffens only what the fingertip law
leaves free: the pad's rotation about the directions a 4-joint finger can roll), and the
rotational part is set by the posture gains :math:`K_n`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.control.joint import JointLaw
from handctrl.hand.stiffness import FingertipCompliance, fingertip_compliance, fingertip_hessians

if TYPE_CHECKING:
    from handctrl.control.controller import HandController

__all__ = [
    "commanded_forces",
    "realised_compliance",
    "realised_joint_stiffness",
    "stiffness_split",
]


def _configuration(controller: HandController, q: Any) -> FloatArray:
    """``q`` checked, or the controller's planned configuration (else its posture)."""
    hand = controller.hand
    if q is not None:
        return hand.check_q(q)
    qt = controller.q_target
    return np.array(controller.plan.q_posture if qt is None else qt)


def commanded_forces(controller: HandController, q: Any = None) -> FloatArray:
    r"""The fingertip forces (n, 3) [N], palm frame, the controller commands at rest at q
    (default its planned configuration): :math:`F = f_d + K (x_d - x(q))`; in joint mode the
    linearisation's :math:`F_d` at :math:`q_d`.
    """
    plan, hand = controller.plan, controller.hand
    qq = _configuration(controller, q)
    if isinstance(controller.law, JointLaw):
        qq = np.array(controller.q_target)
    x = hand.fingertip_positions(qq)
    out: FloatArray = plan.forces + np.einsum("nab,nb->na", plan.kp, plan.targets - x)
    return out


def _masked_hessians(
    controller: HandController, q: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The law's stacked Jacobian J (3n, nv) and ∂J/∂q_k as H (3n, nv, nv), each finger's rows
    on its own joints (the law's mask), the full translational Jacobian J_x (3n, nv), and the
    angular rows' ∂J_ω/∂q_k (3n, nv, nv) on the same mask.
    """
    hand = controller.hand
    H6 = fingertip_hessians(hand, q)  # (n, 6, nv, nv), kinematics at q on hand.data
    J6 = hand.fingertip_jacobians(q)  # (n, 3, nv)
    n, nv = hand.n, hand.nv
    mask = np.zeros((n, nv))
    for i, cols in enumerate(hand.finger_joints):
        mask[i, cols] = 1.0
    J = (J6 * mask[:, None, :]).reshape(3 * n, nv)
    H = (H6[:, :3] * mask[:, None, :, None]).reshape(3 * n, nv, nv)
    Hw = (H6[:, 3:] * mask[:, None, :, None]).reshape(3 * n, nv, nv)
    return J, H, J6.reshape(3 * n, nv), Hw


def realised_joint_stiffness(controller: HandController, q: Any = None) -> FloatArray:
    r"""The controller's joint stiffness :math:`K_q = -\partial(\tau - g)/\partial q` (nv, nv)
    [N·m/rad] at rest at q (default: its planned configuration), exactly (module docstring).
    """
    law = controller.law
    if isinstance(law, JointLaw):
        return law.stiffness
    hand, plan = controller.hand, controller.plan
    qq = _configuration(controller, q)
    J, H, Jx, Hw = _masked_hessians(controller, qq)
    n = hand.n
    Kblk = np.zeros((3 * n, 3 * n))
    for i in range(n):
        Kblk[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = plan.kp[i]
    F = commanded_forces(controller, qq)
    # −∂(Jᵀ F)/∂q = Jᵀ K J_x + K_g(F), K_g per finger on the law's rows
    Kq = J.T @ Kblk @ Jx - np.einsum("a,ajk->jk", F.ravel(), H)
    if plan.has_moments:  # −∂(J_ωᵀ m_d)/∂q, m_d fixed in space
        Kq -= np.einsum("a,ajk->jk", plan.moments.ravel(), Hw)
    if not plan.has_posture:
        return Kq
    kn, _ = plan.joint_null_gains(hand)
    y = kn * (plan.q_posture - qq)
    S = J @ J.T + law.null_damping**2 * np.eye(3 * n)
    N = np.eye(hand.nv) - J.T @ np.linalg.solve(S, J)
    r = np.linalg.solve(S, J @ y)
    Hy = np.einsum("ajk,j->ak", H, y)  # column k: H_k y
    HJr = np.einsum("ajk,bj,b->ak", H, J, r)  # H_k Jᵀ r
    JHr = J @ np.einsum("ajk,a->jk", H, r)  # J H_kᵀ r
    D = np.einsum("ajk,a->jk", H, r) + J.T @ np.linalg.solve(S, Hy - HJr - JHr)
    return Kq + N.T @ np.diag(kn) + D


def realised_compliance(
    controller: HandController, q: Any = None, *, length: Any = None, rcond: float = 1e-9
) -> FingertipCompliance:
    r"""The 6 × 6 fingertip compliance and stiffness the controller realises at its control
    points (its hand's fingertip frames), under the forces it commands (module docstring).

    Parameters
    ----------
    controller
        A :class:`~handctrl.HandController` (Cartesian or joint mode).
    q
        Where (nq,) [rad]; default the controller's planned configuration.
    length, rcond
        As in :func:`~handctrl.hand.fingertip_compliance`.

    Returns
    -------
    :class:`~handctrl.hand.FingertipCompliance` in the palm frame (``.in_frame(T)`` for the
    object frame); ``.translational_stiffness`` (n, 3, 3) is the commanded K at the plan.
    """
    hand = controller.hand
    qq = _configuration(controller, q)
    Kq = realised_joint_stiffness(controller, qq)
    F = commanded_forces(controller, qq)
    plan = controller.plan
    m = plan.moments if plan.has_moments else None
    return fingertip_compliance(hand, qq, Kq, forces=F, moments=m, length=length, rcond=rcond)


def stiffness_split(
    controller: HandController, *, length: Any = None
) -> tuple[FloatArray, FloatArray]:
    r"""The controller's 6 × 6 fingertip stiffness at the plan split as
    :math:`K_i = k_{p,i} W_i + K_{0,i}` (n, 6, 6) each, palm frame (rows [x; θ]) — the
    ``weights`` and ``Pads.base_stiffness`` of the rolling contact model of
    :func:`~handctrl.gain_bounds` (after ``FingertipCompliance.in_frame``-style rotation into
    the object frame: :math:`B K B^T`, :math:`B = \operatorname{blkdiag}(R^T, R^T)`).

    At the plan the commanded force is :math:`f_d` whatever k_p, so :math:`A = K_q - K_g` is
    affine in k_p: :math:`A_i = k_{p,i} J_i^T J_{x,i} + A_{0,i}` (the posture and the
    null-space projector's terms in :math:`A_0`), and on the motions of the control point
    (:func:`~handctrl.hand.scaled_inverse`: :math:`C^\dagger = P \tilde J^{+T} A \tilde J^{+} P`,
    :math:`\tilde J = P J_i` of full column rank) so is the stiffness:
    :math:`W_i = P\tilde J^{+T} J_i^T J_{x,i} \tilde J^{+} P`, :math:`K_{0,i} = C_i^\dagger -
    k_{p,i} W_i`. Like :attr:`FingertipCompliance.stiffness`, they describe the stiffness on the
    motions only: along the constraint wrenches (``FingertipCompliance.constraints``) the finger
    is rigid, and a model must treat those as kinematic constraints, not as zero stiffness.

    Needs isotropic fingertip gains (``kp`` scalar or one per finger) and the Cartesian mode.
    """
    from handctrl.errors import GraspError

    plan, hand = controller.plan, controller.hand
    if isinstance(controller.law, JointLaw):
        raise GraspError("controller", "a Cartesian-mode controller", "joint mode")
    kp = np.array([float(np.trace(k)) / 3.0 for k in plan.kp])
    if not np.allclose(plan.kp, kp[:, None, None] * np.eye(3), atol=1e-12 * (1 + kp.max())):
        raise GraspError("kp", "isotropic fingertip gains (a scalar or one per finger)", "matrices")
    q = _configuration(controller, None)
    rc = realised_compliance(controller, q, length=length)
    Jx = hand.fingertip_jacobians(q)  # (n, 3, nv) translational, at the control points
    W = np.zeros((hand.n, 6, 6))
    for i, cols in enumerate(hand.finger_joints):
        J = rc.jacobians[i][:, cols]
        P = np.diag([1.0 / rc.length[i]] * 3 + [1.0] * 3)
        pinv = np.linalg.pinv(P @ J)  # (m, 6): P J has full column rank (rank = m)
        A1 = J[:3].T @ Jx[i][:, cols]  # ∂A/∂k_p of finger i: Jᵀ J_x
        W[i] = P @ pinv.T @ (0.5 * (A1 + A1.T)) @ pinv @ P
    K0 = rc.stiffness - kp[:, None, None] * W
    return W, K0
