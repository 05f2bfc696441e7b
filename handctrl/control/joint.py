r"""The joint-space law: the fingertip law linearised at the planned configuration :math:`q_d`.

Through the equivalent joint stiffness of :func:`handctrl.hand.joint_stiffness` (geometric term
included):

.. math:: \tau = g(q) + J^T F_d + J_\omega^T m_d + K_q (q_d - q) - D_q \dot q, \qquad
          F_d = f_d + K (x_d - x(q_d)),

.. math:: K_q = J^T K J + k_n N + K_g(F_d, m_d), \qquad D_q = J^T D J + d_n N

(:math:`J`, :math:`N = I - J^+ J` at :math:`q_d`, :math:`m_d` the moments of forces acting off
the control points, :class:`~handctrl.control.ImpedancePlan`; block-diagonal by finger; joints shared by
fingers get :math:`k_n`, :math:`d_n`; idle joints their idle gains). A tick is one matrix product
and Pinocchio's gravity.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from handctrl._validation import FloatArray, read_only
from handctrl.control.cartesian import live_gravity
from handctrl.control.plan import ImpedancePlan
from handctrl.hand.model import Hand
from handctrl.hand.stiffness import joint_stiffness, null_projectors

__all__ = ["JointLaw"]


class JointLaw:
    r"""The joint-space law of the module docstring for one hand, one plan and one :math:`q_d`.

    Parameters
    ----------
    hand
        The hand (its model; the law keeps its own Pinocchio ``Data``).
    plan
        Targets, forces, gains and posture gains (the posture q_p is not used: the law holds
        :math:`q_d`).
    sample
        The buffer [q (nv); dq (nv); 1] the caller fills before each :meth:`compute`.
    q_target
        The planned configuration :math:`q_d` (nq,) [rad].
    """

    __slots__ = (
        "_Y",
        "_data",
        "_hand",
        "_model",
        "_plan",
        "_q",
        "_q_target",
        "_sample",
        "gravity_view",
    )

    def __init__(
        self, hand: Hand, plan: ImpedancePlan, sample: FloatArray, *, q_target: FloatArray
    ) -> None:
        self._hand, self._model = hand, hand.model
        self._data = hand.model.createData()
        self._sample, self._q = sample, sample[: hand.nv]
        self._q_target = read_only(hand.check_q(q_target, "q_target"))
        self._Y = np.zeros((hand.nv, 2 * hand.nv + 1))
        self._plan = plan
        self.set_plan(plan)
        self.gravity_view = live_gravity(hand, self._data)

    @property
    def plan(self) -> ImpedancePlan:
        """The plan the law follows."""
        return self._plan

    @property
    def data(self) -> Any:
        """The law's own Pinocchio ``Data``."""
        return self._data

    @property
    def affine_rows(self) -> FloatArray:
        """Y (nv, 2nv + 1) = [−K_q, −D_q, Jᵀ F_d + K_q q_d]: τ − g = Y [q; dq; 1]."""
        return self._Y

    @property
    def stiffness(self) -> FloatArray:
        """The joint stiffness K_q (nv, nv) [N·m/rad] (a copy)."""
        return -self._Y[:, : self._hand.nv]

    @property
    def damping(self) -> FloatArray:
        """The joint damping D_q (nv, nv) [N·m·s/rad] (a copy)."""
        return -self._Y[:, self._hand.nv : -1]

    def set_plan(self, plan: ImpedancePlan) -> None:
        """Follow ``plan``: linearise the fingertip law at :math:`q_d` again."""
        hand, qd, nv = self._hand, self._q_target, self._hand.nv
        J = hand.fingertip_jacobians(qd)
        x = hand.fingertip_positions(qd)
        Fd = plan.forces + np.einsum("nab,nb->na", plan.kp, plan.targets - x)
        m = plan.moments if plan.has_moments else None  # fixed in the palm frame
        Kq = joint_stiffness(hand, qd, plan.kp, Fd, null_stiffness=plan.null_kp, moments=m)
        idle = list(hand.idle_joints)
        Kq[idle, idle] = plan.idle_kp  # idle fingers: their own joint stiffness, no K_g
        Dq = np.diag(plan.joint_null_gains(hand)[1])  # joints of no finger keep d_n
        for i, cols in enumerate(hand.finger_joints):
            Ji = J[i][:, cols]
            Dq[np.ix_(cols, cols)] = Ji.T @ plan.kv[i] @ Ji + plan.null_kv[i] * (
                null_projectors(Ji) if Ji.shape[1] > 3 else 0.0
            )
        # τ − g = Jᵀ F_d + K_q (q_d − q) − D_q dq = [−K_q, −D_q, Jᵀ F_d + K_q q_d] [q; dq; 1]
        self._Y[:, :nv], self._Y[:, nv : 2 * nv] = -Kq, -Dq
        self._Y[:, -1] = np.einsum("nav,na->v", J, Fd) + Kq @ qd
        if m is not None:  # + J_ωᵀ m at q_d (the angular rows of the world joint Jacobian)
            pin.computeJointJacobians(self._model, self._data, qd)
            self._Y[:, -1] += np.einsum("ak,ak->k", plan.moment_columns(hand), self._data.J[3:])
        self._plan = plan

    def compute(self, tau: FloatArray) -> FloatArray:
        """Write the torque τ (nv,) [N·m] for the sample in the buffer into ``tau``; returns it."""
        np.dot(self._Y, self._sample, out=tau)
        tau += pin.computeGeneralizedGravity(self._model, self._data, self._q)
        return tau
