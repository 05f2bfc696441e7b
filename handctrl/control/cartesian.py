r"""The Cartesian fingertip law, realised through joint torques (paper eq. 61 at the fingertips).

.. math:: \tau = g(q) + \sum_i J_i^T\big(f_{d,i} + K_i (x_{d,i} - x_i) - D_i \dot x_i\big)
          + \sum_i J_{\omega,i}^T m_{d,i} + N^T\big(K_n (q_p - q) - D_n \dot q\big),

with :math:`x_i` the fingertip (pad centre) positions and :math:`J_i` their translational Jacobians
(palm frame) on finger i's own joints, :math:`f_{d,i}` the forces the fingers apply **on the
object**, :math:`m_{d,i} = a_i\times f_{d,i}` their moments about the control points when they act
at the planned contact points :math:`x_{d,i} + a_i` (:class:`~handctrl.control.ImpedancePlan`;
:math:`J_{\omega,i}` the angular rows of the finger's world Jacobian: at the plan the joints then
carry :math:`J_{p,i}^T f_{d,i}`, the contact point's Jacobian, and the pad is in equilibrium), and
:math:`N = I - J^+ J` (damped :math:`J^+ = J^T (J J^T + λ^2 I)^{-1}`) the projector
onto the finger motions the fingertip law does not control: a 4-joint finger holding a 3-D contact
would otherwise roll its pad and let the object creep. :math:`N^T y = y - J^T (J J^T + λ^2 I)^{-1}
J y` costs one 3n × 3n Cholesky factorisation.

The fingertip Jacobians are assembled from Pinocchio's world-frame joint Jacobian (``Data.J``)
and the fingertip positions, :math:`J_i = [I, -\Omega(x_i)]\, J_{world}` on finger i's joints
(:class:`FingertipJacobians`), which costs one product instead of one ``getFrameJacobian`` call per
finger. Every buffer is preallocated: a tick allocates only Pinocchio's gravity vector and one
solve.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from handctrl._validation import FloatArray, as_bool, as_scalar
from handctrl.control.plan import ImpedancePlan
from handctrl.hand.model import Hand
from handctrl.theory.spatial import skew

__all__ = ["CartesianLaw", "FingertipJacobians"]


def _block_diag(blocks: FloatArray) -> FloatArray:
    """The (3n, 3n) block-diagonal matrix of (n, 3, 3) blocks."""
    n = blocks.shape[0]
    out = np.zeros((3 * n, 3 * n))
    for i in range(n):
        out[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = blocks[i]
    return out


def _cross_rows(n: int) -> FloatArray:
    r"""The map P of :math:`[1; x]` (3n + 1,) to the rows :math:`[I, -\Omega(x_i)]` (3n, 6),
    row-major flattened: the rows are affine in x, :math:`[I, 0] + \sum_c x_c [0, -\Omega(e_c)]`.
    """
    P = np.zeros((3 * n, 6, 3 * n + 1))
    minus_omega = -skew(np.eye(3))  # [c, a, b] = −Ω(e_c)[a, b]
    for i in range(n):
        rows = slice(3 * i, 3 * i + 3)
        P[rows, :3, 0] = np.eye(3)
        P[rows, 3:, 1 + 3 * i : 4 + 3 * i] = np.moveaxis(minus_omega, 0, -1)
    return P.reshape(18 * n, 3 * n + 1)


def _frames_view(data: Any, nframes: int) -> FloatArray | None:
    """A read-only (nframes, 3) view of every frame's translation in ``data.oMf``, when the
    bindings hand out references into one evenly strided vector (eigenpy does); else None.
    Checked against the frames' values by :class:`FingertipJacobians`.
    """
    first = data.oMf[0].translation
    if nframes < 2 or first.strides != (8,) or first.flags.owndata:
        return None
    addresses = [data.oMf[k].translation.__array_interface__["data"][0] for k in range(nframes)]
    steps = np.diff(addresses)
    if not np.all(steps == steps[0]) or steps[0] <= 0 or steps[0] % 8:
        return None
    view: FloatArray = np.lib.stride_tricks.as_strided(
        first, shape=(nframes, 3), strides=(int(steps[0]), 8), writeable=False
    )
    return view


class FingertipJacobians:
    r"""Fingertip positions x (3n,) and the stacked translational Jacobian J (3n, nv) of a hand,
    read from a Pinocchio ``Data`` after each :meth:`update` (LOCAL_WORLD_ALIGNED, palm frame;
    finger i's rows only on its own joints).

    Parameters
    ----------
    hand
        The hand (its model, fingertip frames and finger joints).
    data
        The Pinocchio ``Data`` to read (the caller's own).
    affine_x
        Where to write [1; x] (3n + 1,) (x preceded by a constant 1, for affine maps of x): a
        buffer, or None (allocated). :attr:`x` is a view of it.
    jacobian
        Where to write J (3n, nv): a buffer or a view into a bigger matrix, or None.
    copy
        Ask Pinocchio for copies of the fingertip placements and Jacobians every update, as
        happens anyway when the bindings' views into ``data`` do not follow the kinematics.
    """

    __slots__ = (
        "J",
        "_A",
        "_A_flat",
        "_J_world",
        "_P",
        "_T",
        "_data",
        "_fids",
        "_mask",
        "_model",
        "_w1x",
        "_x_views",
        "frames",
        "views_are_live",
        "x",
    )

    def __init__(
        self,
        hand: Hand,
        data: Any,
        *,
        affine_x: FloatArray | None = None,
        jacobian: FloatArray | None = None,
        copy: bool = False,
    ) -> None:
        n, nv = hand.n, hand.nv
        self._model, self._data, self._fids = hand.model, data, hand.tip_frame_ids
        self._w1x = np.zeros(3 * n + 1) if affine_x is None else affine_x  # [1; x]
        self._w1x[0] = 1.0
        self.x = self._w1x[1:]
        self.J = np.zeros((3 * n, nv)) if jacobian is None else jacobian
        self._P = _cross_rows(n)
        self._A = np.zeros((3 * n, 6))
        self._A_flat = self._A.reshape(-1)  # a view
        self._T = np.zeros((3 * n, nv))
        self._mask = np.zeros((3 * n, nv))
        for i, cols in enumerate(hand.finger_joints):
            self._mask[3 * i : 3 * i + 3, cols] = 1.0
        self._x_views = [data.oMf[f].translation for f in self._fids]
        self._J_world = data.J
        copy = as_bool("copy", copy)
        self.frames = None if copy else _frames_view(data, hand.model.nframes)
        self.views_are_live = not copy and self._views_follow(hand)

    @property
    def J_world(self) -> FloatArray:
        """Pinocchio's world-frame joint Jacobian ``Data.J`` (6, nv), a live view."""
        return self._J_world

    def _views_follow(self, hand: Hand) -> bool:
        """Whether the views into Data (eigenpy returns references) follow the kinematics:
        checked at two configurations.
        """
        m, d = self._model, self._data
        live = self._J_world.shape == (6, m.nv)
        for q in (hand.q_default, np.clip(hand.q_pregrasp + 0.05, hand.lower, hand.upper)):
            pin.computeJointJacobians(m, d, np.array(q))
            pin.updateFramePlacements(m, d)
            live &= all(
                np.array_equal(v, d.oMf[f].translation)
                for v, f in zip(self._x_views, self._fids, strict=True)
            )
            live &= bool(np.array_equal(self._J_world, d.J))
            if self.frames is not None and not all(
                np.array_equal(self.frames[k], d.oMf[k].translation) for k in range(m.nframes)
            ):
                self.frames = None
        if not live:
            self.frames = None
        return bool(live)

    def update(self, q: FloatArray) -> None:
        """Run the kinematics at ``q`` (nq,) and write x and J."""
        m, d = self._model, self._data
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        if self.views_are_live:  # J = mask ∘ (A(x) J_world), A = P [1; x]
            np.concatenate(self._x_views, out=self.x)
            np.dot(self._P, self._w1x, out=self._A_flat)
            np.dot(self._A, self._J_world, out=self._T)
        else:  # the bindings copy: ask for each fingertip
            np.concatenate([d.oMf[f].translation for f in self._fids], out=self.x)
            jac = pin.getFrameJacobian
            lwa = pin.LOCAL_WORLD_ALIGNED
            np.concatenate([jac(m, d, f, lwa)[:3] for f in self._fids], out=self._T)
        np.multiply(self._T, self._mask, out=self.J)


class CartesianLaw:
    r"""The fingertip law of the module docstring for one hand and one :class:`ImpedancePlan`.

    Parameters
    ----------
    hand
        The hand (its model; the law keeps its own Pinocchio ``Data``).
    plan
        Targets, forces, gains and posture.
    sample
        The buffer [q (nv); dq (nv); 1] the caller fills before each :meth:`compute`.
    null_damping
        λ [m] of the damped pseudo-inverse in N.
    copy
        Read the fingertips through Pinocchio's copies (see :class:`FingertipJacobians`).
    """

    __slots__ = (
        "_F",
        "_Fy",
        "_G",
        "_GT",
        "_J",
        "_JT",
        "_KD",
        "_Mw",
        "_S",
        "_Y",
        "_damp",
        "_data",
        "_dq",
        "_hand",
        "_llt",
        "_model",
        "_moments",
        "_plan",
        "_posture",
        "_q",
        "_r",
        "_sample",
        "_tau_m",
        "_w",
        "_xdot",
        "_y",
        "gravity_view",
        "null_damping",
        "tips",
    )

    def __init__(
        self,
        hand: Hand,
        plan: ImpedancePlan,
        sample: FloatArray,
        *,
        null_damping: float = 1e-3,
        copy: bool = False,
    ) -> None:
        n, nv = hand.n, hand.nv
        m3 = 3 * n
        lam = as_scalar("null_damping", null_damping, minimum=0.0)
        self._hand, self._model = hand, hand.model
        self._data = hand.model.createData()
        self._sample, self._q, self._dq = sample, sample[:nv], sample[nv : 2 * nv]
        # w = [1; x (3n); ẋ (3n)]: F = KD w = [K x_d + f_d, −K, −D] w
        self._w = np.zeros(6 * n + 1)
        self._w[0] = 1.0
        self._xdot = self._w[m3 + 1 :]
        # G = [J; I_nv] and Fy = [F; y]: τ − g = Jᵀ F + y = Gᵀ Fy, one product
        self._G = np.zeros((m3 + nv, nv))
        self._G[m3:] = np.eye(nv)
        self._J, self._GT = self._G[:m3], self._G.T
        self._JT = self._J.T
        self.tips = FingertipJacobians(
            hand, self._data, affine_x=self._w[: m3 + 1], jacobian=self._J, copy=copy
        )
        self._Fy = np.zeros(m3 + nv)
        self._F, self._y = self._Fy[:m3], self._Fy[m3:]
        self._S = np.zeros((m3, m3))
        self.null_damping = lam  # λ [m] of the damped pseudo-inverse
        self._damp = lam**2 * np.eye(m3)
        self._r = np.zeros(m3)
        self._llt = _llt(np.eye(m3))
        self._KD = np.zeros((m3, 6 * n + 1))
        self._Y = np.zeros((nv, 2 * nv + 1))
        self._Mw = np.zeros((3, nv))  # column k: the moment of the finger joint k moves
        self._tau_m = np.zeros(nv)  # Σ_i J_ω,iᵀ m_i
        self._moments = False
        self._plan = plan
        self.set_plan(plan, rebuild=True)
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
    def fingertip_rows(self) -> FloatArray:
        """KD (3n, 6n + 1) = [K x_d + f_d, −K, −D]: F = KD [1; x; ẋ] (the law's matrix)."""
        return self._KD

    @property
    def affine_rows(self) -> FloatArray:
        """Y (nv, 2nv + 1) = [−K_n, −D_n, K_n q_p]: y = Y [q; dq; 1] (the law's matrix)."""
        return self._Y

    @property
    def moment_columns(self) -> FloatArray:
        r"""M (3, nv): column k the desired moment :math:`m_{d,i}` of the finger joint k moves
        (zero on idle joints): :math:`\sum_i J_{\omega,i}^T m_{d,i} = \sum_a M_{ak}
        J_{\omega,ak}` (the law's matrix).
        """
        return self._Mw

    def _set_moments(self, plan: ImpedancePlan) -> None:
        self._moments = plan.has_moments
        self._Mw[:] = plan.moment_columns(self._hand)

    def set_plan(self, plan: ImpedancePlan, *, rebuild: bool = False) -> None:
        """Follow ``plan``; only the constant term is recomputed when only the targets and the
        forces changed (the other arrays are the same objects), unless ``rebuild``.
        """
        old, self._plan = self._plan, plan
        gains = ("kp", "kv", "q_posture", "null_kp", "null_kv")
        self._set_moments(plan)
        if not rebuild and all(getattr(plan, k) is getattr(old, k) for k in gains):
            self._KD[:, 0] = plan.fingertip_bias()
            return
        self._KD[:] = np.hstack(
            [plan.fingertip_bias()[:, None], -_block_diag(plan.kp), -_block_diag(plan.kv)]
        )
        kn, dn = plan.joint_null_gains(self._hand)
        nv = self._hand.nv
        # y = K_n (q_p − q) − D_n dq = [−K_n, −D_n, K_n q_p] [q; dq; 1]
        self._Y[:, :nv], self._Y[:, nv : 2 * nv] = -np.diag(kn), -np.diag(dn)
        self._Y[:, -1] = kn * plan.q_posture
        self._posture = plan.has_posture
        self._y[:] = 0.0

    def compute(self, tau: FloatArray) -> FloatArray:
        """Write the torque τ (nv,) [N·m] for the sample in the buffer into ``tau``; returns it."""
        q = self._q
        self.tips.update(q)
        g = pin.computeGeneralizedGravity(self._model, self._data, q)
        F = self._F
        np.dot(self._J, self._dq, out=self._xdot)
        np.dot(self._KD, self._w, out=F)  # f_d + K (x_d − x) − D ẋ
        if self._posture:
            J, y, r, S, llt = self._J, self._y, self._r, self._S, self._llt
            np.dot(self._Y, self._sample, out=y)
            np.dot(J, self._JT, out=S)
            S += self._damp
            llt.compute(S)
            np.dot(J, y, out=r)
            F -= llt.solve(r)  # Nᵀ y = y − Jᵀ (J Jᵀ + λ²I)⁻¹ J y
        np.dot(self._GT, self._Fy, out=tau)  # Jᵀ F + y (y = 0 without a posture term)
        tau += g
        if self._moments:  # Σ_i J_ω,iᵀ m_i: the forces act at the contact points
            Jw = self.tips.J_world if self.tips.views_are_live else self._data.J
            np.einsum("ak,ak->k", self._Mw, Jw[3:], out=self._tau_m)
            tau += self._tau_m
        return tau


def live_gravity(hand: Hand, data: Any) -> FloatArray | None:
    """``data.g`` as a live view (what computeGeneralizedGravity writes), checked at two
    configurations; None when the bindings copy.
    """
    view = data.g
    for q in (hand.q_default, hand.q_pregrasp):
        g = pin.computeGeneralizedGravity(hand.model, data, np.array(q))
        if view.shape != g.shape or not np.array_equal(view, g):
            return None
    out: FloatArray = view
    return out


def _llt(S: FloatArray) -> Any:
    """Eigen's Cholesky factorisation (eigenpy ships with Pinocchio): ~1 µs for 12 × 12."""
    import eigenpy

    return eigenpy.LLT(S)
