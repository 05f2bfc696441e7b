r"""Fingertip dynamics: the apparent inertia of each finger at a control point.

The inertia a force at fingertip i meets (Khatib's operational-space inertia), from the joint
mass matrix M(q) (Pinocchio's CRBA) and the control point's frame Jacobian :math:`J_i`
(LOCAL_WORLD_ALIGNED, every joint that moves it):

.. math:: \Lambda_i = \big(J_i M(q)^{-1} J_i^T\big)^{-1}

— 3 × 3 [kg] for the translational rows, 6 × 6 ([kg, kg·m; kg·m, kg·m²]) with the rotational
ones. A force step Δf at the fingertip accelerates it by :math:`\Lambda_i^{-1}\Delta f` at first,
before any spring reacts: the fingers' own inertia absorbs part of a target step (issue 14's
dynamic upper bound). A 4-joint finger cannot accelerate its pad in all six directions: the 6 × 6
:math:`J_i M^{-1} J_i^T` has rank 4 and :math:`\Lambda_i` is its pseudo-inverse
(:func:`~handctrl.hand.scaled_inverse`): exact on the motions the finger can make, zero on the
constraint directions (where the inertia is infinite).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from handctrl._validation import FloatArray, as_bool, as_per_contact, as_scalar
from handctrl.hand.model import Hand
from handctrl.hand.stiffness import scaled_inverse

__all__ = ["ApparentInertia", "apparent_inertia"]


@dataclass(frozen=True)
class ApparentInertia:
    r"""The fingertips' apparent inertia (:func:`apparent_inertia`), palm frame.

    Attributes
    ----------
    inertia
        :math:`\Lambda_i` (n, 3, 3) [kg] or (n, 6, 6): the (pseudo-)inverse of
        :attr:`mobility`.
    mobility
        :math:`J_i M^{-1} J_i^T` (n, 3, 3) [1/kg] or (n, 6, 6): acceleration per unit force.
    rank
        (n,) rank of each mobility (3 or 6 when full).
    points
        Control points (n, 3) [m], palm frame.
    rotational
        Whether the matrices are 6 × 6 (rows [x; θ]).
    fingers
        Finger names.
    """

    inertia: FloatArray
    mobility: FloatArray
    rank: np.ndarray
    points: FloatArray
    rotational: bool
    fingers: tuple[str, ...]

    def along(self, directions: Any) -> FloatArray:
        r"""The scalar inertia :math:`1/(u_i^T \Lambda_i^{-1} u_i)` [kg] each fingertip shows
        to a force along the unit vector u_i (n, 3) (translational rows).
        """
        u = np.asarray(directions, dtype=np.float64)
        u = u / np.linalg.norm(u, axis=1, keepdims=True)
        mob = np.einsum("na,nab,nb->n", u, self.mobility[:, :3, :3], u)
        out: FloatArray = 1.0 / mob
        return out


def apparent_inertia(
    hand: Hand,
    q: Any,
    *,
    points: Any = None,
    rotational: bool = False,
    length: Any = None,
    rcond: float = 1e-9,
) -> ApparentInertia:
    r"""The fingertips' apparent inertia :math:`\Lambda_i = (J_i M(q)^{-1} J_i^T)^{-1}`
    (module docstring).

    Parameters
    ----------
    hand, q
        The hand and its configuration (nq,) [rad].
    points
        Control points (n, 3) [m], palm frame at ``q``, fixed to the pads; None: the fingertip
        frames (pad centres).
    rotational
        6 × 6 (force and moment) instead of 3 × 3 (force).
    length
        The length scale [m] of the 6 × 6 pseudo-inverse (scalar or (n,)); default 0.1 m.
    rcond
        Relative singular-value threshold of the rank decision.
    """
    qq = hand.check_q(q)
    rot = as_bool("rotational", rotational)
    rc = as_scalar("rcond", rcond, minimum=0.0, maximum=1.0)
    L = as_per_contact("length", 0.1 if length is None else length, hand.n, strict=True)
    ctl = hand if points is None else hand.with_tips_at(qq, points)
    model, data = ctl.model, ctl.data
    M = pin.crba(model, data, qq)
    M = np.triu(M) + np.triu(M, 1).T  # CRBA fills the upper triangle
    pin.computeJointJacobians(model, data, qq)
    pin.updateFramePlacements(model, data)
    rows = 6 if rot else 3
    inertia, mobility, rank = [], [], []
    for i, fid in enumerate(ctl.tip_frame_ids):
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:rows]
        A = J @ np.linalg.solve(M, J.T)
        A = 0.5 * (A + A.T)
        if rot:
            Lam, r, _, _ = scaled_inverse(A, float(L[i]), rc)
        else:
            w, V = np.linalg.eigh(A)
            keep = w > rc * max(float(w[-1]), 0.0)
            Lam, r = (V[:, keep] / w[keep]) @ V[:, keep].T, int(keep.sum())
        inertia.append(Lam)
        mobility.append(A)
        rank.append(r)
    x = np.array([data.oMf[f].translation for f in ctl.tip_frame_ids])
    return ApparentInertia(
        np.array(inertia), np.array(mobility), np.array(rank), x, rot, hand.fingers
    )
