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

The full 6 × 6 fingertip stiffness (:func:`fingertip_compliance`)
-----------------------------------------------------------------
At a control point p_i fixed to pad i (its centre, or a contact point) the 6 × n_i frame
Jacobian :math:`J_i = [J_{v,i}; J_{\omega,i}]` (LOCAL_WORLD_ALIGNED: the point's velocity and the
pad's angular velocity, palm frame) maps the joint stiffness to the **compliance**

.. math:: C_i = J_i\,(K_{q,i} - K_{g,i})^{-1} J_i^T \quad (6 \times 6),
          \qquad K_{g,i} = -\frac{\partial (J_i^T w_i)}{\partial q},\ w_i = [f_i; m_i]

(derivation: the joint law :math:`\tau = \tau_0 - K_q \delta q` holds the finger against the
load :math:`J^T w` it carries; perturbing the load by :math:`-\delta w_{ext}` and linearising,
:math:`(K_q - K_g)\,\delta q = J^T \delta w_{ext}`, and :math:`[\delta x; \delta\theta] = J
\delta q`). :math:`K_g` comes from Pinocchio's kinematic Hessians at the control point (the
Hessian of :math:`-p\cdot f` for the force, symmetric; a moment fixed in space adds a
non-symmetric part). The compliance always exists; the stiffness does not: a finger with n_i < 6
joints moves its control point in an n_i-dimensional space of twists (the **motions**, the range
of :math:`J_i`) and holds the 6 − n_i complementary wrenches rigidly (the **constraints**,
:math:`J_i^T w = 0`: infinite stiffness, no deflection). :attr:`FingertipCompliance.stiffness` is
the pseudo-inverse :math:`C_i^\dagger` (:func:`scaled_inverse`, unit-consistent through a length
scale): exact on the motions, zero on the constraints — a rolling-contact model must eliminate
the constraint directions as kinematic constraints, not read them as missing springs.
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
    "FingertipCompliance",
    "cartesian_stiffness",
    "fingertip_compliance",
    "fingertip_hessians",
    "geometric_stiffness",
    "joint_stiffness",
    "null_projectors",
    "scaled_inverse",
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


def fingertip_hessians(hand: Hand, q: Any) -> FloatArray:
    r"""The kinematic Hessians of the fingertip frames, :math:`H_{i,a,j,k} = \partial J_{i,aj} /
    \partial q_k` (n, 6, nv, nv), of the 6 × nv frame Jacobians (LOCAL_WORLD_ALIGNED; rows
    [v; ω]), from Pinocchio's ``computeJointKinematicHessians``.
    """
    qq = hand.check_q(q)
    pin.computeJointJacobians(hand.model, hand.data, qq)
    pin.updateFramePlacements(hand.model, hand.data)
    pin.computeJointKinematicHessians(hand.model, hand.data, qq)
    return np.array([_frame_hessian(hand, fid) for fid in hand.tip_frame_ids])


def _loads(hand: Hand, forces: Any) -> FloatArray:
    return as_vectors("forces", forces, rows=hand.n, per="force per finger")


def geometric_stiffness(hand: Hand, q: Any, forces: Any, *, moments: Any = None) -> FloatArray:
    r"""The geometric stiffness :math:`K_g = -\partial (\sum_i J_i^T w_i)/\partial q` (nv, nv)
    [N·m/rad] for fingertip loads applied **on the object** at the fingertip frames (module
    docstring), with :math:`J_i` the 6 × nv frame Jacobian (LOCAL_WORLD_ALIGNED) and
    :math:`w_i = [f_i; m_i]` held fixed in the palm frame.

    Parameters
    ----------
    forces
        f_i (n, 3) [N].
    moments
        m_i (n, 3) [N·m] about the fingertip frames' origins, or None (no moment).

    Returns
    -------
    K_g (nv, nv): row j, column k is :math:`-\partial \tau_j / \partial q_k`, from Pinocchio's
    kinematic Hessians :math:`H_{ajk} = \partial J_{aj}/\partial q_k`. The force part is the
    Hessian of :math:`-\sum_i x_i(q)\cdot f_i`, symmetric; the moment part is not symmetric in
    general (a moment fixed in space is not a conservative load: finite rotations do not
    commute), and is returned as computed.
    """
    qq = hand.check_q(q)
    f = _loads(hand, forces)
    m = (
        None
        if moments is None
        else as_vectors("moments", moments, rows=hand.n, per="moment per finger")
    )
    pin.computeJointJacobians(hand.model, hand.data, qq)
    pin.updateFramePlacements(hand.model, hand.data)
    pin.computeJointKinematicHessians(hand.model, hand.data, qq)
    Kg = np.zeros((hand.nv, hand.nv))
    Km = np.zeros((hand.nv, hand.nv))
    for i, fid in enumerate(hand.tip_frame_ids):
        H = _frame_hessian(hand, fid)
        Kg -= np.tensordot(f[i], H[:3], axes=1)
        if m is not None:
            Km -= np.tensordot(m[i], H[3:], axes=1)
    return 0.5 * (Kg + Kg.T) + Km  # the force part: exact symmetry (round-off only)


def _joint_matrix(hand: Hand, value: Any, *, symmetric: bool = True) -> FloatArray:
    arr = as_float_array("joint_stiffness", value)
    nv = hand.nv
    if arr.ndim <= 1:
        return np.diag(as_per_contact("joint_stiffness", arr, nv, minimum=0.0))
    if arr.shape != (nv, nv):
        raise GraspError(
            "joint_stiffness", f"a scalar, ({nv},) or ({nv}, {nv})", f"shape {arr.shape}"
        )
    if symmetric and not np.allclose(arr, arr.T, atol=1e-9 * (1.0 + np.abs(arr).max())):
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
    hand: Hand,
    q: Any,
    cartesian_stiffness: Any,
    forces: Any = None,
    *,
    null_stiffness: Any = 0.0,
    moments: Any = None,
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
    moments
        Fingertip moments on the object (n, 3) [N·m] about the fingertip frames, palm frame,
        with ``forces`` (their part of :func:`geometric_stiffness`); None: none.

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
        Kq += geometric_stiffness(hand, q, f, moments=moments)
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
        _check_positive(hand, i, block, loaded=forces is not None)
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


# -- the full 6 × 6 fingertip stiffness ----------------------------------------------------------
def scaled_inverse(
    matrix: FloatArray, length: float, rcond: float
) -> tuple[FloatArray, int, FloatArray, FloatArray]:
    r"""The rank-aware inverse of a 6 × 6 twist-from-wrench map A (a compliance, or the
    inverse inertia :math:`J M^{-1} J^T`), unit-consistent through a length scale L.

    Twists :math:`[\delta x; \delta\theta]` and wrenches :math:`[f; m]` are made dimensionless
    by :math:`P = \operatorname{diag}(I/L, I)` (twists) and :math:`w = P \tilde w` (wrenches:
    :math:`\tilde w = [L f; m]`), :math:`\tilde A = P A P`; its SVD
    :math:`\tilde A = U \Sigma V^T` with singular values below ``rcond`` × the largest counted as
    zero (rank r) gives

    - the inverse :math:`A^\dagger = P \tilde A^+ P` (6 × 6): exact on the twists A can produce,
      zero on the others;
    - the **motions** :math:`P^{-1} U_r` (6, r): a basis of the range of A (the twists the point
      can make);
    - the **constraints** :math:`P V_{r:}` (6, 6 − r): a basis of the wrenches A maps to no
      motion (held by the structure, with no joint torque and no deflection: infinitely stiff).

    The quadratic form of :math:`A^\dagger` on the motions is independent of L; only its
    representation on the constraint directions (zero) depends on the metric.
    """
    P = np.diag([1.0 / length] * 3 + [1.0] * 3)
    U, sig, Vt = np.linalg.svd(P @ matrix @ P)
    keep = sig > rcond * max(float(sig[0]), 1e-300)
    r = int(keep.sum())
    inv = P @ ((Vt[:r].T / sig[:r]) @ U[:, :r].T) @ P
    motions = np.linalg.solve(P, U[:, :r])
    constraints = P @ Vt[r:].T
    return inv, r, motions, constraints


@dataclass(frozen=True)
class FingertipCompliance:
    r"""The full 6 × 6 compliance and stiffness of each finger at a control point
    (:func:`fingertip_compliance`), palm frame, with its rank structure.

    Sign and units: a change :math:`\delta w_{ext} = [\delta f; \delta m]` [N, N·m] of the
    wrench the object exerts **on the finger** at the control point moves it by
    :math:`[\delta x; \delta\theta] = C\,\delta w_{ext}` [m, rad] (δθ a small rotation
    vector, palm frame); :math:`\delta w_{ext} = K [\delta x; \delta\theta]` on the motions.

    Attributes
    ----------
    compliance
        C (n, 6, 6): :math:`C_i = J_i (K_{q,i} - K_{g,i})^{-1} J_i^T` (rows/cols [x; θ]).
        Symmetric unless a moment load makes :math:`K_g` non-symmetric.
    stiffness
        K (n, 6, 6): :math:`C_i^\dagger` (:func:`scaled_inverse`): the stiffness on the
        motions the finger can make; zero on its constraint directions, where the true stiffness
        is **infinite** (the finger cannot move there) — not zero.
    rank
        (n,) rank of each C_i (= rank J_i ≤ joints of the finger: 4 for the Allegro, 3 for the
        three-finger hand).
    motions
        Per finger, (6, rank): a basis of the twists [v; ω] the control point can make.
    constraints
        Per finger, (6, 6 − rank): a basis of the wrenches [f; m] the finger holds rigidly
        (:math:`J_i^T w = 0`): the directions a rolling-contact model must treat as kinematic
        constraints, not as springs.
    points
        Control points (n, 3) [m], palm frame, at the configuration used.
    pad_radius
        (n,) [m] pad radius of each finger (the hand's; the centre of curvature of the pad is the
        pad centre, which is the control point only when ``points`` is None).
    length
        (n,) [m] the length scale L of :func:`scaled_inverse` per finger.
    jacobians
        (n, 6, nv) the control points' frame Jacobians (LOCAL_WORLD_ALIGNED), each finger's on its
        own joints only.
    symmetric
        Whether every C_i is symmetric (no moment load).
    fingers
        Finger names.
    """

    compliance: FloatArray
    stiffness: FloatArray
    rank: np.ndarray
    motions: tuple[FloatArray, ...]
    constraints: tuple[FloatArray, ...]
    points: FloatArray
    pad_radius: FloatArray
    length: FloatArray
    jacobians: FloatArray
    symmetric: bool
    fingers: tuple[str, ...]

    @property
    def translational_compliance(self) -> FloatArray:
        """(n, 3, 3) [m/N]: the force → displacement block of C (rotations free)."""
        out: FloatArray = self.compliance[:, :3, :3]
        return out

    @property
    def translational_stiffness(self) -> FloatArray:
        """(n, 3, 3) [N/m]: the inverse of :attr:`translational_compliance` (pseudo-inverse
        where singular), i.e. :func:`cartesian_stiffness` ``.K`` at the control point.
        """
        out = []
        for C in self.translational_compliance:
            Cs = 0.5 * (C + C.T)
            w, V = np.linalg.eigh(Cs)
            keep = w > 1e-9 * max(float(w[-1]), 0.0)
            out.append((V[:, keep] / w[keep]) @ V[:, keep].T)
        return np.array(out)

    def in_frame(self, transform: Any) -> FingertipCompliance:
        r"""The same compliance expressed in another frame B, with ``transform`` the (4, 4) pose
        of B in the palm frame (e.g. ``transform_object_to_palm``): twists and wrenches at the
        same points rotate by :math:`\operatorname{blkdiag}(R^T, R^T)`, the points map to
        :math:`R^T (p - t)`.
        """
        T = np.asarray(transform, dtype=np.float64)
        R, t = T[:3, :3], T[:3, 3]
        B = np.zeros((6, 6))
        B[:3, :3] = B[3:, 3:] = R.T
        rot = np.einsum("ab,nbc,dc->nad", B, self.compliance, B)
        stiff = np.einsum("ab,nbc,dc->nad", B, self.stiffness, B)
        return FingertipCompliance(
            rot,
            stiff,
            self.rank,
            tuple(B @ m for m in self.motions),
            tuple(B @ c for c in self.constraints),
            (self.points - t) @ R,
            self.pad_radius,
            self.length,
            np.einsum("ab,nbv->nav", B, self.jacobians),
            self.symmetric,
            self.fingers,
        )


def _finger_lengths(hand: Hand, points: FloatArray) -> FloatArray:
    """Per finger, the distance from its first own joint to its control point (≥ 1 mm);
    requires the joint placements on ``hand.data``.
    """
    out = []
    for i, cols in enumerate(hand.finger_joints):
        j = next(j for j in range(1, hand.model.njoints) if hand.model.idx_vs[j] == cols[0])
        out.append(max(float(np.linalg.norm(points[i] - hand.data.oMi[j].translation)), 1e-3))
    return np.array(out)


def fingertip_compliance(
    hand: Hand,
    q: Any,
    joint_stiffness: Any,
    *,
    forces: Any = None,
    moments: Any = None,
    points: Any = None,
    length: Any = None,
    rcond: float = 1e-9,
) -> FingertipCompliance:
    r"""The full 6 × 6 fingertip compliance and stiffness at a control point, translational and
    rotational (:class:`FingertipCompliance`), from a joint stiffness, under a load.

    .. math:: C_i = J_i\,(K_{q,i} - K_{g,i})^{-1} J_i^T, \qquad K_i = C_i^\dagger

    with :math:`J_i` the 6 × n_i frame Jacobian of the control point (LOCAL_WORLD_ALIGNED, on
    finger i's own joints) and :math:`K_{g,i}` the geometric stiffness of the load (the 6-D
    :func:`geometric_stiffness`, from Pinocchio's kinematic Hessians at the control point).

    Parameters
    ----------
    hand, q
        The hand and its configuration (nq,) [rad].
    joint_stiffness
        :math:`K_q = -\partial\tau/\partial q` [N·m/rad]: scalar, (nv,) diagonal or (nv, nv)
        (each finger's diagonal block is used; the symmetric part of :math:`K_q - K_g` must be
        positive definite — a finger that buckles under its load raises). E.g. the
        controller's, :func:`handctrl.control.realised_joint_stiffness`.
    forces, moments
        The load each finger applies **on the object** at its control point, f_i (n, 3) [N]
        and m_i (n, 3) [N·m], fixed in the palm frame; None: unloaded / no moment. A force at a
        contact point of a pad is a pure force there (give the contact points as ``points``).
    points
        Control points (n, 3) [m], palm frame at ``q``, fixed to the pads (e.g. the contact
        points :math:`x_i + r_i n_i`); None: the fingertip frames (the pad centres).
    length
        The length scale L [m] of the rank decision and of the pseudo-inverse
        (:func:`scaled_inverse`), scalar or (n,); default: each finger's length from its first
        joint to the control point.
    rcond
        Relative singular-value threshold of the rank decision.
    """
    qq = hand.check_q(q)
    Kq = _joint_matrix(hand, joint_stiffness, symmetric=False)
    rc = as_scalar("rcond", rcond, minimum=0.0, maximum=1.0)
    ctl = hand if points is None else hand.with_tips_at(qq, points)
    Kg = geometric_stiffness(
        ctl, qq, np.zeros((hand.n, 3)) if forces is None else forces, moments=moments
    )
    J = np.array(
        [
            pin.getFrameJacobian(ctl.model, ctl.data, f, pin.LOCAL_WORLD_ALIGNED)
            for f in ctl.tip_frame_ids
        ]
    )  # (n, 6, nv): the kinematics of geometric_stiffness are on ctl.data
    x = np.array([ctl.data.oMf[f].translation for f in ctl.tip_frame_ids])
    L = (
        _finger_lengths(ctl, x)
        if length is None
        else as_per_contact("length", length, hand.n, minimum=0.0, strict=True)
    )
    A = Kq - Kg
    C, K, rank, motions, constraints = [], [], [], [], []
    Jmask = np.zeros_like(J)
    for i, cols in enumerate(hand.finger_joints):
        block = A[np.ix_(cols, cols)]
        _check_positive(hand, i, block, loaded=forces is not None or moments is not None)
        Ji = J[i][:, cols]
        Jmask[i][:, cols] = Ji
        Ci = Ji @ np.linalg.solve(block, Ji.T)
        Ki, r, mot, con = scaled_inverse(Ci, float(L[i]), rc)
        C.append(Ci)
        K.append(Ki)
        rank.append(r)
        motions.append(mot)
        constraints.append(con)
    Carr = np.array(C)
    return FingertipCompliance(
        Carr,
        np.array(K),
        np.array(rank),
        tuple(motions),
        tuple(constraints),
        x,
        np.array(hand.pad_radius),
        np.asarray(L, dtype=np.float64),
        Jmask,
        bool(np.allclose(Carr, np.swapaxes(Carr, 1, 2), atol=1e-12 * (1.0 + np.abs(Carr).max()))),
        hand.fingers,
    )


def _check_positive(hand: Hand, i: int, block: FloatArray, *, loaded: bool) -> None:
    """A GraspError when the symmetric part of finger i's K_q − K_g is not positive definite."""
    lam = np.linalg.eigvalsh(0.5 * (block + block.T))
    if lam[0] <= 1e-12 * max(float(lam[-1]), 1e-300):
        what = "K_q − K_g" if loaded else "K_q"
        raise GraspError(
            "joint_stiffness",
            "positive definite blocks",
            f"least eigenvalue {lam[0]:.3g}",
            detail=f"{what} of finger {hand.fingers[i]!r} is not "
            f"positive definite (least eigenvalue {lam[0]:.3g} N·m/rad)",
        )
