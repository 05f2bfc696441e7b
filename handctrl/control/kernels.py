r"""Compiled ticks (Numba, the optional ``fast`` extra): the Cartesian and joint laws and the
sample guard's check fused into one call after Pinocchio's kinematics.

A controller built with ``backend="numba"`` (or ``"auto"`` when Numba imports) runs each tick as

1. the guard's cheap checks in Python (q, dq float64 (nv,), ``out`` bound), the driver order;
2. Pinocchio: ``computeJointJacobians``, ``updateFramePlacements``, ``computeGeneralizedGravity``
   (the bare calls; their results are read through live views of ``Data``: ``J``, ``g`` and the
   frames' translations);
3. one kernel call (:func:`cartesian_tick` or :func:`joint_tick`): the range check of the sample,
   the law of :mod:`handctrl.control.cartesian` (or :mod:`handctrl.control.joint`) — the same
   formulas, finger by finger (the stacked Jacobian is block-structured: each joint moves one
   fingertip, so :math:`J J^T + \lambda^2 I` is block-diagonal and each block a 3 × 3 Cholesky
   solve) — and the torque check with saturation.

The kernel accepts only samples the NumPy guard accepts; anything it does not accept (a sample
out of range or not finite, a non-finite torque) is handed back to the NumPy path, which decides
and explains (:class:`~handctrl.control.SampleGuard`): the two backends give the same torques
(to round-off) and the same verdicts. The kernels have explicit signatures (compiled when this
module is imported, cached on disk by Numba): a tick never compiles.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numba import njit, types

from handctrl._validation import FloatArray

__all__ = ["CompiledTick", "cartesian_tick", "joint_tick", "pack_range"]

_jacobians = pin.computeJointJacobians
_placements = pin.updateFramePlacements
_gravity = pin.computeGeneralizedGravity

_VEC = types.Array(types.float64, 1, "C")
_INDEX = types.Array(types.int64, 1, "C")
_MAT = types.Array(types.float64, 2, "C")
#: the live views of Pinocchio's Data: all frames' translations (strided, read-only), J
#: (column-major, Eigen's), g
_FRAMES = types.Array(types.float64, 2, "A", readonly=True)
_JWORLD = types.Array(types.float64, 2, "F")
_CARTESIAN_SIGNATURE = types.int64(
    _VEC,
    _VEC,
    _FRAMES,
    _JWORLD,
    _VEC,
    _MAT,
    _MAT,
    _MAT,
    _INDEX,
    _INDEX,
    _VEC,
    _VEC,
    types.float64,
    types.boolean,
    types.boolean,
    _VEC,
)
_JOINT_SIGNATURE = types.int64(_VEC, _VEC, _VEC, _MAT, _VEC, _VEC)


def pack_range(scale: FloatArray, offset: FloatArray, limits: FloatArray) -> FloatArray:
    """The guard's constants in one array [a (2nv); b (2nv); τ_max (nv)] (s = a z + b)."""
    return np.ascontiguousarray(np.concatenate([scale, offset, limits]), dtype=np.float64)


@njit(cache=True, nogil=True, error_model="numpy")
def _range_ok(q: FloatArray, dq: FloatArray, ranges: FloatArray) -> bool:  # pragma: no cover
    nv = q.shape[0]
    for k in range(2 * nv):
        z = q[k] if k < nv else dq[k - nv]
        s = ranges[k] * z + ranges[2 * nv + k]
        if not (s <= 1.0 and s >= -1.0):  # NaN fails
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _finish(tau: FloatArray, ranges: FloatArray, nv: int) -> int:  # pragma: no cover
    """The torque check: -1 if not finite, else the number of joints saturated (clipped)."""
    count = 0
    for k in range(nv):
        t = tau[k]
        if not np.isfinite(t):
            return -1
        lim = ranges[4 * nv + k]
        if t > lim:
            tau[k] = lim
            count += 1
        elif t < -lim:
            tau[k] = -lim
            count += 1
    return count


@njit(_CARTESIAN_SIGNATURE, cache=True, nogil=True, error_model="numpy")
def cartesian_tick(  # pragma: no cover  (compiled; its twin in NumPy is CartesianLaw.compute)
    q: FloatArray,
    dq: FloatArray,
    frames: FloatArray,
    J_world: FloatArray,
    g: FloatArray,
    KD: FloatArray,
    Y: FloatArray,
    Mw: FloatArray,
    tips: np.ndarray,
    owner: np.ndarray,
    ranges: FloatArray,
    work: FloatArray,
    lam2: float,
    posture: bool,
    moments: bool,
    tau: FloatArray,
) -> int:
    r"""The Cartesian law and the guard's check in one call (module docstring).

    Parameters: the sample q, dq (model order); the live views of Pinocchio's ``Data`` (all
    frames' translations (nframes, 3), ``J`` (6, nv), ``g`` (nv,)); the law's constant matrices
    KD (3n, 6n + 1) = [K x_d + f_d, −K, −D], Y (nv, 2nv + 1) = [−K_n, −D_n, K_n q_p] and the
    moment columns Mw (3, nv) (:attr:`CartesianLaw.moment_columns
    <handctrl.control.CartesianLaw.moment_columns>`); the fingertip frame indices (n,); the
    finger moving each joint (nv,) (−1: none); the guard's constants (:func:`pack_range`); a
    work buffer (≥ 9n + 6nv + 1); λ²; whether the posture and the moments act; the torque slot
    τ (nv,).

    Returns the number of saturated joints (≥ 0, τ clipped) or −1: the NumPy path decides.
    """
    n = tips.shape[0]
    nv = q.shape[0]
    if not _range_ok(q, dq, ranges):
        return -1
    w = work[: 6 * n + 1]  # [1; x; ẋ]
    F = work[6 * n + 1 : 9 * n + 1]
    Jc = work[9 * n + 1 : 9 * n + 1 + 3 * nv].reshape((nv, 3))  # joint k's column of its finger
    y = work[9 * n + 1 + 3 * nv : 9 * n + 1 + 4 * nv]
    w[0] = 1.0
    for i in range(n):
        for a in range(3):
            w[1 + 3 * i + a] = frames[tips[i], a]
            w[1 + 3 * n + 3 * i + a] = 0.0
    for k in range(nv):  # J_i[:, k] = v_k + ω_k × x_i (the fingertip's velocity), own joints
        i = owner[k]
        if i < 0:
            Jc[k, 0] = Jc[k, 1] = Jc[k, 2] = 0.0
            continue
        x0, x1, x2 = w[1 + 3 * i], w[2 + 3 * i], w[3 + 3 * i]
        w0, w1, w2 = J_world[3, k], J_world[4, k], J_world[5, k]
        Jc[k, 0] = J_world[0, k] + w1 * x2 - w2 * x1
        Jc[k, 1] = J_world[1, k] + w2 * x0 - w0 * x2
        Jc[k, 2] = J_world[2, k] + w0 * x1 - w1 * x0
        for a in range(3):
            w[1 + 3 * n + 3 * i + a] += Jc[k, a] * dq[k]
    for r in range(3 * n):  # F = f_d + K (x_d − x) − D ẋ = KD w
        acc = 0.0
        for c in range(6 * n + 1):
            acc += KD[r, c] * w[c]
        F[r] = acc
    for k in range(nv):
        y[k] = 0.0
    if posture:
        for k in range(nv):  # y = K_n (q_p − q) − D_n dq
            acc = Y[k, 2 * nv]
            for c in range(nv):
                acc += Y[k, c] * q[c] + Y[k, nv + c] * dq[c]
            y[k] = acc
        for i in range(n):  # F_i −= (J_i J_iᵀ + λ² I)⁻¹ J_i y: Nᵀ y = y − Jᵀ (J Jᵀ + λ² I)⁻¹ J y
            s00 = s11 = s22 = lam2
            s01 = s02 = s12 = 0.0
            r0 = r1 = r2 = 0.0
            for k in range(nv):
                if owner[k] != i:
                    continue
                a0, a1, a2 = Jc[k, 0], Jc[k, 1], Jc[k, 2]
                s00 += a0 * a0
                s11 += a1 * a1
                s22 += a2 * a2
                s01 += a0 * a1
                s02 += a0 * a2
                s12 += a1 * a2
                r0 += a0 * y[k]
                r1 += a1 * y[k]
                r2 += a2 * y[k]
            l00 = np.sqrt(s00)  # Cholesky S = L Lᵀ
            l10 = s01 / l00
            l20 = s02 / l00
            l11 = np.sqrt(s11 - l10 * l10)
            l21 = (s12 - l20 * l10) / l11
            l22 = np.sqrt(s22 - l20 * l20 - l21 * l21)
            z0 = r0 / l00
            z1 = (r1 - l10 * z0) / l11
            z2 = (r2 - l20 * z0 - l21 * z1) / l22
            z2 = z2 / l22
            z1 = (z1 - l21 * z2) / l11
            z0 = (z0 - l10 * z1 - l20 * z2) / l00
            F[3 * i] -= z0
            F[3 * i + 1] -= z1
            F[3 * i + 2] -= z2
    for k in range(nv):  # τ = g + Jᵀ F + J_ωᵀ m + y
        i = owner[k]
        t = g[k] + y[k]
        if i >= 0:
            t += Jc[k, 0] * F[3 * i] + Jc[k, 1] * F[3 * i + 1] + Jc[k, 2] * F[3 * i + 2]
        if moments:
            t += Mw[0, k] * J_world[3, k] + Mw[1, k] * J_world[4, k] + Mw[2, k] * J_world[5, k]
        tau[k] = t
    return _finish(tau, ranges, nv)


@njit(_JOINT_SIGNATURE, cache=True, nogil=True, error_model="numpy")
def joint_tick(  # pragma: no cover  (compiled; its twin in NumPy is JointLaw.compute)
    q: FloatArray,
    dq: FloatArray,
    g: FloatArray,
    Y: FloatArray,
    ranges: FloatArray,
    tau: FloatArray,
) -> int:
    """The joint law τ = g + Y [q; dq; 1] and the guard's check (see :func:`cartesian_tick`)."""
    nv = q.shape[0]
    if not _range_ok(q, dq, ranges):
        return -1
    for k in range(nv):
        acc = g[k] + Y[k, 2 * nv]
        for c in range(nv):
            acc += Y[k, c] * q[c] + Y[k, nv + c] * dq[c]
        tau[k] = acc
    return _finish(tau, ranges, nv)


class CompiledTick:
    r"""A controller's tick on the compiled kernels (module docstring), sharing the NumPy law's
    Pinocchio ``Data`` and the guard's buffers; :meth:`step` falls back to the NumPy path
    (``guard.run(q, dq, out, law.compute)``) for any sample or ``out`` it does not take.

    Parameters
    ----------
    hand
        The hand the law runs on.
    law
        The NumPy law (:class:`~handctrl.control.CartesianLaw` or
        :class:`~handctrl.control.JointLaw`): its constants are packed by :meth:`refresh`.
    guard
        The controller's :class:`~handctrl.control.SampleGuard`.
    """

    __slots__ = (
        "_J_world",
        "_KD",
        "_Mw",
        "_Y",
        "_compute",
        "_data",
        "_dq",
        "_frames",
        "_g",
        "_guard",
        "_joint",
        "_lam2",
        "_law",
        "_model",
        "_moments",
        "_owner",
        "_perm",
        "_posture",
        "_q",
        "_ranges",
        "_shape",
        "_tips",
        "_work",
        "fallbacks",
    )

    def __init__(self, hand: Any, law: Any, guard: Any) -> None:
        from handctrl.control.joint import JointLaw

        self._law, self._guard, self._compute = law, guard, law.compute
        self._joint = isinstance(law, JointLaw)
        self._model, self._data = hand.model, law.data
        nv, n = hand.nv, hand.n
        self._shape = (nv,)
        self._perm = guard.perm
        self._q, self._dq = np.zeros(nv), np.zeros(nv)
        self._ranges = pack_range(guard.range_scale, guard.range_offset, guard.limits)
        self._g = law.gravity_view
        owner = np.full(nv, -1, dtype=np.int64)
        for i, cols in enumerate(hand.finger_joints):
            owner[cols] = i
        self._owner = owner
        self._tips = np.array(hand.tip_frame_ids, dtype=np.int64)
        self._work = np.zeros(9 * n + 1 + 4 * nv)
        self.fallbacks = 0  #: ticks the NumPy path decided (bad samples, unbound ``out``)
        if not self._joint:
            self._frames, self._J_world = law.tips.frames, law.tips.J_world
        self.refresh()

    @staticmethod
    def supports(law: Any) -> bool:
        """Whether ``law`` exposes the live views the kernels read (else: NumPy only)."""
        if getattr(law, "gravity_view", None) is None:
            return False
        tips = getattr(law, "tips", None)
        return tips is None or (tips.views_are_live and tips.frames is not None)

    def refresh(self) -> None:
        """Pack the law's constants again (after ``set_plan``)."""
        law = self._law
        self._Y = np.ascontiguousarray(law.affine_rows)
        if not self._joint:
            self._KD = np.ascontiguousarray(law.fingertip_rows)
            self._Mw = np.ascontiguousarray(law.moment_columns)
            self._lam2 = float(law.null_damping) ** 2
            self._posture = bool(law.plan.has_posture)
            self._moments = bool(law.plan.has_moments)

    def step(self, q: Any, dq: Any, out: Any) -> Any:
        """One tick (the guard's :meth:`~handctrl.control.SampleGuard.run` contract)."""
        guard = self._guard
        try:
            if (
                q.dtype is not _F8
                or dq.dtype is not _F8
                or q.shape != self._shape
                or dq.shape != self._shape
                or not guard.out_is_bound(out)
            ):
                raise ValueError
            qm, dqm = q, dq
            if self._perm is not None:
                qm, dqm = self._q, self._dq
                np.take(q, self._perm, out=qm)
                np.take(dq, self._perm, out=dqm)
            model, data = self._model, self._data
            if self._joint:
                _gravity(model, data, qm)
                code = joint_tick(qm, dqm, self._g, self._Y, self._ranges, guard.tau)
            else:
                _jacobians(model, data, qm)
                _placements(model, data)
                _gravity(model, data, qm)
                code = cartesian_tick(
                    qm,
                    dqm,
                    self._frames,
                    self._J_world,
                    self._g,
                    self._KD,
                    self._Y,
                    self._Mw,
                    self._tips,
                    self._owner,
                    self._ranges,
                    self._work,
                    self._lam2,
                    self._posture,
                    self._moments,
                    guard.tau,
                )
        except (AttributeError, ValueError, TypeError):
            code = -1
        if code < 0:  # the NumPy path decides (and explains)
            self.fallbacks += 1
            return guard.run(q, dq, out, self._compute)
        return guard.accept(code, out)


_F8 = np.dtype(np.float64)
