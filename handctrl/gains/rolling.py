r"""The stiffness of an object held by rigid fingertip pads that roll without slipping, each driven
by a finger with a full 6×6 stiffness at a control point fixed to the pad — the ``"rolling"`` and
``"soft"`` contact models of :func:`~handctrl.gain_bounds`.

The paper (Svinin, Ueda & Kaneko) glues each finger spring to a material point of the object and
keeps the planned forces fixed in space; its object stiffness is (eqs. 3, 61–65)

.. math:: K_o = \operatorname{diag}(0, K) + \sum_i G_i^T K_i G_i,\qquad G_i = [I, -\Omega(\rho_i)],
   \qquad K = \sum_i K(\rho_i, f_i),\quad K(v, f) = (v\cdot f)I - v f^T.

A real fingertip is a pad of radius :math:`r_i` that rolls on the object's curved surface
(:mod:`handctrl.gains.pads`: the contact point moves on the object by
:math:`\delta\rho_i = B_i\Omega(n_i)(\varphi_i - \theta)`, :math:`B_i = r_i(I + r_i\kappa_i)^{-1}`).
The derivation follows Cutkosky & Kao (1989: the grasp stiffness is the finger stiffness mapped
through the contact kinematics plus force-dependent terms from the change of the geometry under
load), Montana (1988: the contact equations with the relative curvature), Howard & Kumar (1996:
stability as definiteness of the stiffness with the contact constraints, curvature of both
bodies) and Yamada et al. (2001, 3-D spring model with pure rolling: "rolling enhances
stability"). In the paper's letters:

1. **Coordinates.** The object moves by q = (Δx, θ); pad i rotates by φ_i (a massless pad: its
   equilibrium is re-established instantly). Together z = (q, φ_1, …, φ_n).
2. **Finger law** at the control point :math:`x_i = c_i + s_i` (arm :math:`a_i = x_i - \rho_i`):
   the finger's wrench on the pad, force :math:`F_i` and moment :math:`M_i` about :math:`x_i`, is
   :math:`(F_i, M_i) = (f_i, m_i) - K_i\,\mathcal G_i z` with the constant part fixed in space (the
   paper's assumption) and the control frame's displacement
   :math:`\mathcal G_i z = (\Delta x - \Omega(\rho_i)\theta - \Omega(a_i)\varphi_i,\ \varphi_i)`;
   :math:`K_i = k_p W_i + K_{0,i}` (6×6, [translation; rotation], world axes).
3. **Pad equilibrium** (hard contact: no moment about the current contact point p_i):
   :math:`M_i + (x_i - p_i)\times F_i = 0`, linearised with :math:`\delta(x - p) = \varphi\times
   s_i - r_i\delta n_i`.
4. **Object wrench** about O: :math:`\delta W = \sum_i (\delta F_i,\ (\theta\times\rho_i +
   \delta\rho_i)\times f_i + \rho_i\times\delta F_i)`: the paper's −Kθ, the moment of the planned
   force carried along with the rolling contact point, and the springs.
5. **Virtual work** (the φ_i are quasi-coordinates: rolling is nonholonomic; the contact reactions
   do no work) gives the generalised forces Q of object and pads, and their linearisation
   :math:`Q = -Hz` has the closed form

   .. math:: H = \sum_i \mathcal G_i^T K_i \mathcal G_i + \sum_i \mathcal K_i,\qquad
      z^T\mathcal K_i z = \theta^T K(\rho_i, f_i)\theta + \varphi_i^T K(a_i, f_i)\varphi_i
      - (\varphi_i - \theta)^T R_i (\varphi_i - \theta),

   :math:`R_i = \Omega(f_i)B_i\Omega(n_i)`: the paper's tensor for the object, the same tensor for
   each pad about its arm, and a **rolling term** in the relative rotation. For a squeezing normal
   force :math:`-R_i = f_n B_i^\perp \succeq 0`: rolling under load is stabilizing.
6. **Elimination of the pads**: :math:`K_{roll} = H_{qq} - \sum_i H_{q\varphi_i}
   H_{\varphi_i\varphi_i}^{-1} H_{\varphi_i q}` (3×3 per pad), the object's stiffness
   :math:`K_{roll} = -\partial W/\partial q`.
7. **Soft contacts** (torsional friction, the soft finger of GraspIt! and Drake): no relative spin,
   :math:`n_i\cdot(\varphi_i - \theta) = 0`, so :math:`\varphi_i = n_in_i^T\theta + T_i\xi_i`
   (T_i a tangent basis, ξ_i ∈ R²) and :math:`H' = P^THP`; the torsion the contact transmits is
   :math:`\tau_i = n_i\cdot(M_i + a_i\times F_i)`, a planned torsion τ_{0,i} adds the follower terms
   :math:`\mp\tau_{0,i}\,\delta n_i` (object, pad). The ``"soft"`` model is this with r_i = 0 at
   the contact (point contacts whose spin the finger's rotational stiffness holds: a two-finger
   pinch is no longer free to spin about its axis).
8. **Fingers with rigid directions** (fewer than six joints: the Allegro's four-joint finger
   cannot move its control point along the two wrenches :math:`N_i` with :math:`J_i^TN_i = 0`,
   the ``constraints`` of :func:`~handctrl.hand.fingertip_compliance`; there the finger is
   infinitely stiff, and :math:`K_i` — the pseudo-inverse of its compliance — is zero): the
   control frame keeps to the finger's motions, :math:`N_i^T\mathcal G_i z = 0`, c_i conditions
   that fix c_i of the pad's rotations by the object's motion,
   :math:`\varphi_i = \Phi_{q,i}q + Z_i\xi_i`, and :math:`H' = P^THP` as for soft contacts (the
   reactions :math:`N_i\lambda_i` do no work on these motions). The reactions follow from the
   pad's equilibrium in the fixed directions, :math:`\mathcal G_{\varphi,i}^TN_i\lambda_i =
   H_{\varphi_i z}z` (least squares), and enter the contact force: the finger's wrench on the
   pad is :math:`-K_i\mathcal G_i z + N_i\lambda_i`.

9. **Elastic spin** (``Pads.spin_stiffness``: a compliant pad, or a torsional contact
   constraint of finite stiffness): the patch resists the relative spin with the torsion
   :math:`\tau_i = k_{t,i}\,n_i\cdot(\varphi_i - \theta)` on the object and its opposite on
   the pad, the potential :math:`\tfrac12 k_{t,i}(n_i\cdot(\varphi_i - \theta))^2`, so
   :math:`\mathcal K_i` gains :math:`k_{t,i}\,v_iv_i^T`, :math:`v_i = (0, -n_i, n_i)` over
   (Δx, θ, φ_i) (unloaded at the nominal state: no follower term). Unlike the locked spin of
   step 7 it combines with rigid finger directions (step 8): the spring only adds stiffness,
   so every condition keeps its rank. As :math:`k_t \to \infty` the bounds converge to those
   of a locked spin (for fingertip-scale grasps within 1 % from about 10³ N·m/rad).

10. **An extra wrench at the control point, object held** (:func:`wrench_response`): finger i
   applies :math:`w_i` (force; moment about :math:`x_i`) on top of its law while the object is
   fixed (q = 0). Its pad's free coordinates balance it,
   :math:`(\Phi_{x,i}^TH_{\varphi_i\varphi_i}\Phi_{x,i})\,\xi_i = \Phi_{x,i}^T\Gamma_iw_i`,
   :math:`\varphi_i = \Phi_{x,i}\xi_i` (:math:`\Gamma_i = \mathcal G_{\varphi,i}^T`, the
   generalised force of a wrench at the control point on the pad's rotation about the contact),
   the reactions of the rigid directions take the rest,
   :math:`\lambda_i = (\Gamma_iN_i)^+(H_{\varphi_i z}z - \Gamma_iw_i)`, and the contact force
   changes by :math:`D_i\varphi_i + [(I - N_i(\Gamma_iN_i)^+\Gamma_i)\,w_i]_{force}` (D_i the
   pad rows of :func:`response_maps`). Two uses: a **target step** δ_i of a Cartesian law with
   translational stiffness k_p I is :math:`w_i = (k_p\delta_i, 0)` — not the object moving by
   −δ_i, which would drag the finger's joints through its posture and rigid directions — and the
   **settled state of a force-only law**: steps 2–3 take the nominal pad in equilibrium, i.e. a
   finger moment :math:`m_i = -a_i\times f_i` at the control point (handctrl's Cartesian law
   applies it: ``ImpedancePlan.arms``); a law that commands a force alone there leaves
   :math:`w_i = (0, a_i\times f_i)` unapplied, so before any disturbance the reactions and the
   pad's roll shift the contact force by the response to that wrench (zero at the contact point,
   a_i = 0). In MuJoCo the force-only pad-centre law (the controller before the arms) set the
   pinned slip onset at 1.6–2.5× the point bound; this response predicts it within 1 %.

Checks of the result: glued pads (φ_i = θ) give the paper's K_o at any control point; control at
the pad's material contact point with a pad free to rotate gives :math:`K_{roll} = K_o` exactly;
r = 0 gives K_o with the finger's translational stiffness with its rotation relaxed,
:math:`W_{tt} - W_{tr}W_{rr}^+W_{rt}`; a ball held by pads driven at their centres with
translation-only springs is exactly neutral to rotation about its centre. The test suite checks
all of these and compares :math:`K_{roll}` with the finite-difference stiffness of an independent
nonlinear model (tests/gains/nonlinear.py) on a ball, a box, a cylinder and superellipse prisms.

**Symmetry.** H (hence K_roll) is symmetric when every K_i is, the forces are in moment
equilibrium, every control point lies on the line of its force (:math:`a_i\times f_i = 0`) and
the forces are normal (:math:`R_i` symmetric) with no planned torsion. A tangential force makes
:math:`R_i` non-symmetric (rolling moves the contact point and the force there has a moment about
the normal): the nonholonomy of rolling; the contact forces then have no potential and the
stability of the linearised dynamics is what counts (:mod:`handctrl.gains.rolling_bounds`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import GraspError
from handctrl.gains.pads import ContactKinematics, rolling_maps
from handctrl.theory.spatial import skew

__all__ = [
    "RESPONSE_ROWS",
    "ContactResponse",
    "PadGeometry",
    "PadStiffness",
    "combined_stiffness",
    "contact_response",
    "eliminate",
    "evaluate_maps",
    "force_tensor",
    "pad_stiffness",
    "respond",
    "response_maps",
    "wrench_response",
]


def force_tensor(v: FloatArray, f: FloatArray) -> FloatArray:
    r""":math:`K(v, f) = (v\cdot f)I - v f^T` (..., 3, 3) (eq. 3 for one force): a rotation θ about O
    of a force f held at v changes its moment about O by :math:`-K(v, f)\theta`.
    """
    out: FloatArray = np.einsum("...i,...i->...", v, f)[..., None, None] * np.eye(3) - np.einsum(
        "...i,...j->...ij", v, f
    )
    return out


@dataclass(frozen=True, eq=False)
class PadStiffness:
    r"""The blocks of the combined stiffness H of object and pads (module doc, step 5), per
    contact and per gain (leading axes ``...``, then the contact axis n).

    ``qq`` (..., n, 6, 6) is contact i's share of :math:`H_{qq}` (their sum over i is H_qq),
    ``qp`` (..., n, 6, m), ``pq`` (..., n, m, 6), ``pp`` (..., n, m, m) the couplings with pad i's
    coordinates (m = 3 rotations; soft contacts m = 2 rolling coordinates ξ_i), and ``phi_q``
    (n, 3, 6), ``phi_x`` (n, 3, m) the map φ_i = phi_q q + phi_x ξ_i (identity for hard contacts).
    ``full`` (..., n, 6 + m, 6 + m) holds the four blocks in one array (they are its views) and
    ``hard`` says that φ_i = ξ_i (no coordinate map).
    """

    qq: FloatArray
    qp: FloatArray
    pq: FloatArray
    pp: FloatArray
    phi_q: FloatArray
    phi_x: FloatArray
    full: FloatArray
    hard: bool

    @classmethod
    def from_full(
        cls, H: FloatArray, phi_q: FloatArray, phi_x: FloatArray, hard: bool
    ) -> PadStiffness:
        """The blocks of H (..., n, 6 + m, 6 + m) as views."""
        return cls(
            H[..., :6, :6], H[..., :6, 6:], H[..., 6:, :6], H[..., 6:, 6:], phi_q, phi_x, H, hard
        )


@dataclass(frozen=True, eq=False)
class PadGeometry:
    r"""Everything of the rolling model that does not depend on the finger stiffness, computed
    once per grasp (n contacts): the control-frame maps :math:`\mathcal G_i` (n, 6, 9) over
    (q, φ_i) and :math:`\Gamma_i = [\Omega(a_i), I]` (n, 3, 6), the rolling maps of the contact
    point and the normal (:func:`~handctrl.gains.pads.rolling_maps`), the force-induced blocks
    (n, 9, 9) (the :math:`\mathcal K_i` of step 5 with the torsion terms), the turning term
    :math:`\Omega(f_i)\Omega(n_i)`, the coordinate map P (n, 9, 6 + m) of soft contacts and of
    fingers with rigid directions (steps 7, 8; None otherwise) and, for the latter, the reactions'
    wrench bases and solve maps (:func:`constrained_coordinates`).
    """

    points: FloatArray
    normals: FloatArray
    forces: FloatArray
    kin: ContactKinematics
    G: FloatArray
    Gam: FloatArray
    Dq: FloatArray
    Dp: FloatArray
    Nq: FloatArray
    Np: FloatArray
    geometric: FloatArray
    turn: FloatArray
    skew_forces: FloatArray
    skew_offset: FloatArray
    P: FloatArray | None
    reaction: FloatArray | None = None
    react_solve: FloatArray | None = None

    @classmethod
    def create(
        cls,
        points: FloatArray,
        normals: FloatArray,
        forces: FloatArray,
        kin: ContactKinematics,
        torsions: FloatArray | None = None,
    ) -> PadGeometry:
        """The geometry of a grasp (no checks)."""
        n_c = points.shape[0]
        On, Of = skew(normals), skew(forces)
        G = np.zeros((n_c, 6, 9))
        G[:, :3, :3] = np.eye(3)
        G[:, :3, 3:6] = -skew(points)
        G[:, :3, 6:] = -skew(np.asarray(kin.arm))
        G[:, 3:, 6:] = np.eye(3)
        Dq, Dp, Nq, Np = rolling_maps(kin, normals)
        R = Of @ np.asarray(kin.B) @ On  # R_i = Ω(f) B Ω(n)
        geo = np.zeros((n_c, 9, 9))
        geo[:, 3:6, 3:6] = force_tensor(points, forces) - R
        geo[:, 3:6, 6:] = R
        geo[:, 6:, 3:6] = R
        geo[:, 6:, 6:] = force_tensor(np.asarray(kin.arm), forces) - R
        if kin.spin_stiffness is not None:  # step 9: ½ k_t (n·(φ − θ))², a spring in H_f
            nn = np.asarray(kin.spin_stiffness)[:, None, None] * np.einsum(
                "ni,nj->nij", normals, normals
            )
            geo[:, 3:6, 3:6] += nn
            geo[:, 3:6, 6:] -= nn
            geo[:, 6:, 3:6] -= nn
            geo[:, 6:, 6:] += nn
        if torsions is not None and np.any(torsions != 0.0):
            N = np.concatenate([Nq, Np], axis=2) * torsions[:, None, None]  # τ0 ∂δn/∂z
            geo[:, 3:6, :] -= N  # the object feels +τ0 δn
            geo[:, 6:, :] += N  # the pad −τ0 δn
        P, reaction, react_solve = None, None, None
        if kin.constraints is not None:
            P, reaction, react_solve = constrained_coordinates(G, normals, kin)
        elif kin.soft:  # φ = n nᵀ θ + T ξ
            P = np.zeros((n_c, 9, 8))
            P[:, :6, :6] = np.eye(6)
            P[:, 6:, 3:6] = np.einsum("ni,nj->nij", normals, normals)
            P[:, 6:, 6:] = np.asarray(kin.tangent_basis)
        return cls(
            points, normals, forces, kin, G, G[:, :, 6:].transpose(0, 2, 1), Dq, Dp, Nq, Np,
            geo, Of @ On, Of, skew(np.asarray(kin.offset)), P, reaction, react_solve,
        )  # fmt: skip


def constrained_coordinates(
    G: FloatArray, normals: FloatArray, kin: ContactKinematics
) -> tuple[FloatArray, FloatArray, FloatArray]:
    r"""The coordinates of step 8 (module doc) for fingers rigid along the wrenches
    :math:`N_i` (``kin.constraints``), with the soft contacts' no-spin condition where it applies.

    Per pad the conditions :math:`A_i z_i = 0` on :math:`z_i = (q, \varphi_i)` are
    :math:`N_i^T\mathcal G_i z_i = 0` (and :math:`n_i\cdot(\varphi_i - \theta) = 0` for soft
    contacts); with :math:`A_i = [A_q, A_\varphi]` of full row rank in φ they give
    :math:`\varphi_i = -A_\varphi^+A_q q + Z_i\xi_i` (:math:`Z_i` a basis of the null space of
    :math:`A_\varphi`). Returns P (n, 9, 6 + m) (m the largest free count; unused columns
    zero), the reactions' wrench bases (n, 6, c) (zero-padded) and the least-squares maps
    (n, c + 1, 3) from the pad's unbalanced generalised force to the reactions (and the
    torsion of a soft contact, the last row).
    """
    n_c = G.shape[0]
    Ns = kin.constraints or tuple(np.zeros((6, 0)) for _ in range(n_c))
    c_max = max(N.shape[1] for N in Ns)
    rows, frees = [], []
    for i, N in enumerate(Ns):
        A = N.T @ G[i]  # (c, 9)
        if kin.soft:
            spin = np.zeros((1, 9))
            spin[0, 3:6], spin[0, 6:] = -normals[i], normals[i]
            A = np.vstack([A, spin])
        Aq, Ap = A[:, :6], A[:, 6:]
        if A.shape[0]:
            _, sv, Vt = np.linalg.svd(Ap)
        else:
            sv, Vt = np.zeros(0), np.eye(3)
        r = int((sv > 1e-9 * max(float(np.abs(Ap).max(initial=0.0)), 1e-300)).sum())
        if r < A.shape[0]:
            raise GraspError(
                "pads.constraints",
                "rigid finger directions that the pad's rotation can satisfy",
                f"finger {i}: {A.shape[0]} conditions of rank {r} in the pad's rotation",
                detail=f"finger {i} is rigid along directions that lock the object's own motion "
                "(the pad cannot roll to keep them): not supported by the rolling model",
            )
        rows.append(-np.linalg.pinv(Ap) @ Aq if A.shape[0] else np.zeros((3, 6)))
        frees.append(Vt[r:].T)
    m = max(Z.shape[1] for Z in frees)
    P = np.zeros((n_c, 9, 6 + m))
    P[:, :6, :6] = np.eye(6)
    reaction = np.zeros((n_c, 6, c_max))
    react_solve = np.zeros((n_c, c_max + 1, 3))
    for i, N in enumerate(Ns):
        P[i, 6:, :6] = rows[i]
        P[i, 6:, 6 : 6 + frees[i].shape[1]] = frees[i]
        c = N.shape[1]
        reaction[i, :, :c] = N
        M = np.zeros((3, c_max + 1))
        M[:, :c] = G[i, :, 6:].T @ N
        if kin.soft:
            M[:, c_max] = normals[i]
        react_solve[i] = np.linalg.pinv(M, rcond=1e-10)
    return P, reaction, react_solve


def pad_stiffness(
    geom: PadGeometry, K: FloatArray | None, *, geometric: bool = True
) -> PadStiffness:
    r"""The blocks of H (module doc, step 5) for finger stiffnesses ``K`` (..., n, 6, 6) at the
    control points; ``K=None`` gives the force-induced part alone and ``geometric=False`` the
    spring part alone (H is linear in K and in the forces: :math:`H(k) = H_f + H(K_0) + kH(W)`).
    """
    G = geom.G
    H = np.zeros((*G.shape[:1], 9, 9)) if K is None else np.swapaxes(G, -1, -2) @ K @ G
    if geometric:
        H = H + geom.geometric
    n_c = G.shape[0]
    if geom.P is not None:  # soft: H' = Pᵀ H P
        P = geom.P
        H = np.swapaxes(P, -1, -2) @ H @ P
        phi_q, phi_x = P[:, 6:, :6], P[:, 6:, 6:]
    else:
        phi_q = np.zeros((n_c, 3, 6))
        phi_x = np.broadcast_to(np.eye(3), (n_c, 3, 3))
    return PadStiffness.from_full(H, phi_q, np.asarray(phi_x), geom.P is None)


def combined_stiffness(blocks: PadStiffness) -> FloatArray:
    r"""The full H (6 + m n, 6 + m n) of object and pads from its blocks (one gain, no leading
    axes): the arrow matrix with :math:`H_{qq} = \sum_i` ``qq[i]`` and pad i's blocks.
    """
    n_c, m = blocks.pp.shape[0], blocks.pp.shape[-1]
    H = np.zeros((6 + m * n_c, 6 + m * n_c))
    H[:6, :6] = blocks.qq.sum(axis=0)
    for i in range(n_c):
        s = slice(6 + m * i, 6 + m * (i + 1))
        H[:6, s] = blocks.qp[i]
        H[s, :6] = blocks.pq[i]
        H[s, s] = blocks.pp[i]
    return H


@dataclass(frozen=True, eq=False)
class ContactResponse:
    r"""The first-order response of each contact to the object's displacement q = (Δx, θ), with
    the pads in equilibrium (leading axes ``...`` of the gains, then the contact axis n).

    Attributes
    ----------
    stiffness
        :math:`K_{roll} = -\partial W/\partial q` (..., 6, 6) (step 6): the object's stiffness.
    force
        :math:`\partial F_i/\partial q` (..., n, 3, 6): the contact force (the finger's, carried
        by the massless pad).
    normal, point
        :math:`\partial n_i/\partial q`, :math:`\partial\rho_i/\partial q` (..., n, 3, 6): the
        contact normal in space and the contact point on the object.
    pad
        :math:`\partial\varphi_i/\partial q` (..., n, 3, 6): the pads' rotations.
    torsion
        :math:`\partial\tau_i/\partial q` (..., n, 6): the torsion a soft contact or an elastic
        spin (step 9) transmits (zero for hard contacts that spin freely).
    """

    stiffness: FloatArray
    force: FloatArray
    normal: FloatArray
    point: FloatArray
    pad: FloatArray
    torsion: FloatArray


def _pad_solve(pp: FloatArray, pq: FloatArray, qp: FloatArray) -> FloatArray:
    r""":math:`\Phi = -H_{\varphi\varphi}^{-1}H_{\varphi q}` per pad (..., n, m, 6); a singular pad
    block (a rotation the finger does not restrain) is solved in the least-squares sense and must
    be consistent and unloaded, otherwise the model has no equilibrium or is indeterminate.
    """
    m = pp.shape[-1]
    if m == 0:  # every pad rotation fixed by the constraints
        return np.zeros((*pq.shape[:-2], 0, pq.shape[-1]))
    scale = np.abs(pp).max(axis=(-1, -2))
    det = np.linalg.det(pp)
    singular = np.abs(det) <= 1e-10 * np.maximum(scale, 1e-300) ** m
    if not np.any(singular):
        return np.asarray(-np.linalg.solve(pp, pq), dtype=np.float64)
    out = np.empty(pq.shape)
    if np.any(~singular):
        out[~singular] = -np.linalg.solve(pp[~singular], pq[~singular])
    A, b, c = pp[singular], pq[singular], qp[singular]
    X = -np.linalg.pinv(A, rcond=1e-10) @ b
    resid = np.abs(A @ X + b).max(axis=(-1, -2))
    size = np.maximum(np.abs(b).max(axis=(-1, -2)), 1e-300)
    if np.any(resid > 1e-8 * np.maximum(size, np.abs(A).max(axis=(-1, -2)) * 1e-12)):
        raise GraspError(
            "weights",
            "a finger law that holds each pad (a loaded pad rotation needs rotational stiffness)",
            "a pad rotation that is unrestrained but loaded",
            detail="a pad has no equilibrium: one of its rotations (e.g. the spin about the "
            "normal) is unrestrained by the finger but loaded by the contact; give the finger "
            "rotational stiffness at the pad (6×6 weights or pads.base_stiffness), or use soft "
            "contacts",
        )
    _, s, Vt = np.linalg.svd(A)
    free = s < 1e-10 * s[..., :1]
    # a free pad motion v must not act on the object (H_qφ v = 0): else indeterminate
    act = np.abs(np.einsum("rqm,rkm->rkq", c, Vt)).max(axis=-1)  # |H_qφ v_k| per singular value
    if np.any((act > 1e-8 * np.maximum(np.abs(c).max(axis=(-1, -2)), 1e-300)[:, None]) & free):
        raise GraspError(
            "weights",
            "a finger law that determines each pad's rolling",
            "a pad rotation that is unrestrained and moves the contact",
            detail="indeterminate: a pad's rolling is unrestrained (no moment about the contact "
            "resists it) and it changes what the object feels; give the finger rotational "
            "stiffness at the pad",
        )
    out[singular] = X
    return out


#: Rows of the response maps (:func:`response_maps`): ∂F_i (3), ∂n_i (3), ∂ρ_i (3), ∂τ_i (1).
RESPONSE_ROWS = 10


def response_maps(
    geom: PadGeometry, K: FloatArray, constant: bool = True
) -> tuple[FloatArray, FloatArray]:
    r"""Every contact's first-order response as a linear function of its pad's rotations
    :math:`\Phi_i = \partial\varphi_i/\partial q` (3, 6): :math:`Y_i = C_i + D_i\Phi_i`,
    Y_i (..., n, 10, 6) the rows (∂F_i, ∂n_i, ∂ρ_i, ∂τ_i) of :class:`ContactResponse`, for finger
    stiffnesses ``K`` (..., n, 6, 6). Returns (C (..., n, 10, 6), D (..., n, 10, 3)).

    The maps are affine in K (the contact point, the normal, the pads' reactions' force-induced
    part and an elastic spin do not depend on it): ``constant=False`` gives the linear part
    alone, so that the maps of :math:`K = K_0 + kW` are ``response_maps(K0) + k
    response_maps(W, constant=False)``. The rows (module doc, steps 2, 6–9): the control frame's
    displacement :math:`e_i = \mathcal G_{q,i} + \mathcal G_{\varphi,i}\Phi_i`, the finger's
    wrench on the pad :math:`-K_ie_i + N_i\lambda_i` (rigid directions: :math:`\lambda_i` from
    the pad's equilibrium, :func:`constrained_coordinates`), the force its first three rows; the
    rolling maps of the point and the normal; the torsion of a soft contact (the moment about
    the contact point along n_i) or of an elastic spin.
    """
    G = geom.G
    Gq, Gp = G[:, :, :6], G[:, :, 6:]
    lead = K.shape[:-3]
    n_c = G.shape[0]
    KC, KD = K @ Gq, K @ Gp  # −(the finger's wrench): K e = K G_q + K G_φ Φ
    if geom.reaction is not None and geom.react_solve is not None:  # step 8: the reactions
        c = geom.reaction.shape[-1]
        NR = geom.reaction @ geom.react_solve[:, :c, :]  # (n, 6, 3): N λ = NR (H_φz Z)
        Hp = geom.Gam @ K @ G  # the pad's generalised force H_φz (…, n, 3, 9)
        if constant:
            Hp = Hp + geom.geometric[:, 6:, :]
        KC = KC - NR @ Hp[..., :6]
        KD = KD - NR @ Hp[..., 6:]
    C = np.zeros((*lead, n_c, RESPONSE_ROWS, 6))
    D = np.zeros((*lead, n_c, RESPONSE_ROWS, 3))
    C[..., 0:3, :], D[..., 0:3, :] = -KC[..., :3, :], -KD[..., :3, :]
    if constant:
        C[..., 3:6, :], D[..., 3:6, :] = geom.Nq, geom.Np
        C[..., 6:9, :], D[..., 6:9, :] = geom.Dq, geom.Dp
    if geom.kin.soft:  # the moment about the contact point: dM = −Γ K e − Ω(f) δa
        MC, MD = -(geom.Gam @ KC), -(geom.Gam @ KD)
        if constant:  # δa = −Ω(s) Φ − r δn
            r = np.asarray(geom.kin.radius)[:, None, None]
            MC = MC + geom.skew_forces @ (r * geom.Nq)
            MD = MD + geom.skew_forces @ (geom.skew_offset + r * geom.Np)
        C[..., 9, :] = np.einsum("na,...nab->...nb", geom.normals, MC)
        D[..., 9, :] = np.einsum("na,...nab->...nb", geom.normals, MD)
    elif geom.kin.spin_stiffness is not None and constant:  # step 9: τ = k_t n·(φ − θ)
        kt = np.asarray(geom.kin.spin_stiffness)[:, None]
        C[..., 9, 3:] = -kt * geom.normals
        D[..., 9, :] = kt * geom.normals
    return C, D


def eliminate(blocks: PadStiffness) -> tuple[FloatArray, FloatArray]:
    r"""Eliminate the pads (step 6): the object's stiffness :math:`K_{roll}` (..., 6, 6) and the
    pads' rotations :math:`\Phi_i = \partial\varphi_i/\partial q` (..., n, 3, 6) from the blocks
    of H (:func:`pad_stiffness`).
    """
    b = blocks
    Xi = _pad_solve(b.pp, b.pq, b.qp)  # (..., n, m, 6)
    Kroll: FloatArray = (b.qq + b.qp @ Xi).sum(axis=-3)
    Phi: FloatArray = Xi if b.hard else b.phi_q + b.phi_x @ Xi  # the pads' rotations
    return Kroll, Phi


def respond(
    C: FloatArray, D: FloatArray, blocks: PadStiffness
) -> tuple[ContactResponse, FloatArray]:
    r"""Eliminate the pads (step 6) with the blocks of H (:func:`pad_stiffness`) and evaluate the
    response maps (C, D) (:func:`response_maps`, at the same finger stiffnesses; more rows than
    the ten of :class:`ContactResponse` are evaluated too): the :class:`ContactResponse` and the
    evaluated rows Y = C + D Φ (..., n, r, 6).
    """
    Kroll, Phi = eliminate(blocks)
    return evaluate_maps(Kroll, Phi, C, D)


def evaluate_maps(
    Kroll: FloatArray, Phi: FloatArray, C: FloatArray, D: FloatArray
) -> tuple[ContactResponse, FloatArray]:
    r"""The :class:`ContactResponse` and the rows Y = C + D Φ (..., n, r, 6) of the response maps
    (:func:`response_maps`) for the pads eliminated (:func:`eliminate`: K_roll, Φ).
    """
    Y = C + D @ Phi
    r = ContactResponse(
        stiffness=Kroll,
        force=Y[..., 0:3, :],
        normal=Y[..., 3:6, :],
        point=Y[..., 6:9, :],
        pad=Phi,
        torsion=Y[..., 9, :],
    )
    return r, Y


def contact_response(geom: PadGeometry, K: FloatArray, blocks: PadStiffness) -> ContactResponse:
    r"""Eliminate the pads (step 6) for finger stiffnesses ``K`` (..., n, 6, 6) with the blocks of
    H at those K (:func:`pad_stiffness`) and return the object's stiffness and every contact's
    first-order response (:class:`ContactResponse`; :func:`response_maps`, :func:`respond`).
    """
    return respond(*response_maps(geom, K), blocks)[0]


def wrench_response(
    geom: PadGeometry, blocks: PadStiffness, D: FloatArray, wrench: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""The first-order response to an extra wrench ``wrench`` (..., n, 6) [N; N·m] (force, moment
    about the control point) applied by each finger at its control point with the object held
    fixed (module doc, step 10): the pads' rotations φ (..., n, 3) and the rows
    :math:`D_iarphi_i + [(I - N_i(\Gamma_iN_i)^+\Gamma_i)w_i]_{force}` (..., n, r) of the
    response maps (``D`` (..., n, r, 3) of :func:`response_maps` at the same finger stiffnesses
    as ``blocks``; the direct part enters the force rows 0–2 and, when r >= 13, the force rates
    in the turning frame 10–12, the rows :mod:`handctrl.gains.rolling_bounds` appends).

    Hard contacts only (a soft contact's locked spin carries the moment's normal part as a
    torsion, which these rows leave out): GraspError for soft contacts. A singular pad block
    is solved in the least-squares sense (a free pad rotation takes no load).
    """
    if geom.kin.soft:
        raise GraspError(
            "pads.torsional_friction",
            "hard contacts (None) for the response to a wrench at the control point",
            "soft contacts",
        )
    gw = np.einsum("nab,...nb->...na", geom.Gam, wrench)  # Γ w (..., n, 3)
    phx = np.asarray(blocks.phi_x)  # (n, 3, m): the pads' free coordinates (q = 0)
    rhs = np.einsum("nam,...na->...nm", phx, gw)
    xi = np.einsum("...nmk,...nk->...nm", np.linalg.pinv(blocks.pp, rcond=1e-10), rhs)
    phi = np.einsum("nam,...nm->...na", phx, xi)
    direct = np.array(wrench[..., :3], dtype=np.float64)
    if geom.reaction is not None and geom.react_solve is not None:
        c = geom.reaction.shape[-1]
        NR = geom.reaction @ geom.react_solve[:, :c, :]  # (n, 6, 3): N (Γ N)⁺
        direct = direct - np.einsum("nab,...nb->...na", NR, gw)[..., :3]
    rows = np.einsum("...nra,...na->...nr", D, phi)
    rows[..., 0:3] += direct
    if rows.shape[-1] >= 13:
        rows[..., 10:13] += direct
    return phi, rows
