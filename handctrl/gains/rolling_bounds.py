r"""The gain window under the rolling and soft contact models (:mod:`handctrl.gains.rolling`):
the Liapunov lower bound, the contact-stability upper bound and the largest disturbance.

**Gains.** Finger i's stiffness at its control point is :math:`K_i = k_p W_i + K_{0,i}`, so the
combined stiffness of object and pads is affine in the gain, :math:`H(k) = H_0 + kH_1`
(:math:`H_0` the force-induced part and :math:`K_0`'s springs, :math:`H_1` the W springs), while
the object's stiffness :math:`K_{roll}(k)` — the pads eliminated — is a rational function of k.

**Lower bound** (:func:`rolling_lower_bound`). When H is symmetric (normal forces, control points
on the forces' lines, symmetric K_i, no planned torsion: :mod:`handctrl.gains.rolling`) the grasp
is conservative and stable iff :math:`H(k) \succeq 0` (the object, and every massless pad's own
rolling equilibrium); the least such k is the pencil bound of :math:`(H_0, H_1)`
(:func:`~handctrl.gains.liapunov.least_psd_gain`: one symmetric eigenproblem; directions that no
gain stiffens and nothing loads are reported as neutral, e.g. the rotation of a ball about its
centre held by freely rolling pads). Otherwise (tangential forces: rolling is nonholonomic and the
stiffness is not symmetric) the *energy criterion* is used: :math:`\operatorname{sym}K_{roll}(k)
\succeq 0` outside the neutral directions and every pad block :math:`H_{\varphi_i\varphi_i}(k)`
with eigenvalues of non-negative real part. It is sufficient for stability in the overdamped limit
(:math:`V = q^T D q` decreases for any symmetric D ≻ 0) and means that the restoring force does
positive work against every straight displacement; with inertia and light damping a circulatory
(non-symmetric) stiffness can flutter, so :class:`~handctrl.GainBounds` also reports the
asymmetry and checks the eigenvalues of the linearised dynamics :math:`M\ddot q + D\dot q +
K_{roll}q = 0` at the selected gains. The least gain is found by a bracketed root of the least
eigenvalue along k (Brent), started from the pencil bound of the symmetrised H.

**Upper bound** (:func:`rolling_contact_limits`). Under a disturbance q the contact force in the
frame that turns with the contact normal (no spin, :math:`\alpha_i = n_i\times\delta n_i`) is, to
first order, :math:`F_i = f_i + E_i q` with :math:`E_i = \partial F_i/\partial q +
\Omega(f_i)\Omega(n_i)\,\partial n_i/\partial q` (3×6, from the pads' rolling response). It stays
in its cone for every disturbance |Δx| ≤ d, |θ| ≤ θ_max iff

.. math:: c\cdot f_i - d\,|E_{i,x}^T c| - \theta_{max}|E_{i,\theta}^T c| \ge 0
   \quad\text{for every generator } c(\varphi) = \mu n_i + e(\varphi)

(the support function of the disturbance set through the linear map E_i). For translations alone
the least ratio :math:`\min_c c\cdot f_i/|E_{i,x}^Tc|` is found exactly
(:func:`~handctrl.gains.contact.cone_support_ratio`); with a rotation the condition is minimised
on a grid of 96 generator angles refined around the least one. Soft contacts must also keep
:math:`|\tau_{0,i} + \delta\tau_i| \le \gamma_i(f_{n,i} + \delta f_{n,i})`, two conditions of the
same form without φ. Each contact's admissible gains are found along k (a log-grid, then secant
steps on each end), and the contact that leaves its cone first — at the least gain — is the
limiting contact. The model is first order in the disturbance: for millimetre disturbances the
nonlinear exit size agrees within a few per cent (the tests check ±10 %).

**Cost.** Every step of these searches eliminates the pads at a gain: :class:`RollingGrasp` keeps
the blocks of H and the response maps (:func:`~handctrl.gains.rolling.response_maps`) affine in
k, so a step is one elimination and one matrix product. On the compiled planning path
(:func:`~handctrl.planning.options.use_compiled`) the elimination and the lower bound's margin
run in :mod:`handctrl.gains.compiled_rolling`, the cone ratio in
:mod:`handctrl.gains.compiled_cone`; the numpy path stays (and decides where a pad block is
singular).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import GraspError
from handctrl.gains.contact import cone_support_ratio
from handctrl.gains.liapunov import LowerBound, least_psd_gain, named_lower_bound
from handctrl.gains.pads import ContactKinematics
from handctrl.gains.rolling import (
    ContactResponse,
    PadGeometry,
    PadStiffness,
    combined_stiffness,
    eliminate,
    evaluate_maps,
    pad_stiffness,
    response_maps,
    wrench_response,
)
from handctrl.planning.options import use_compiled
from handctrl.theory.friction import cone_distance, normal_parts
from handctrl.theory.spatial import tangents

__all__ = [
    "RollingGrasp",
    "pinned_step_limits",
    "rolling_contact_limits",
    "rolling_lower_bound",
    "rolling_max_disturbance",
]

Score = Callable[[FloatArray], FloatArray]
_NEAR = np.array([0.5, 0.8, 0.95, 0.99, 0.999, 1.0, 1.001, 1.01, 1.05, 1.25, 2.0])
_FAR = np.geomspace(1e-6, 1e8, 29)  # the lower bound's grid, in units of the natural gain
_GRID = 96  # generator angles of the rotational cone test
_SPAN = 13  # gains of the first log-grid of the contact limits (factor ~7 apart)
_SECANT = 6  # secant steps on each end of a contact's interval


def _add(a: PadStiffness, b: PadStiffness, k: FloatArray | float) -> PadStiffness:
    """The blocks of a + k b (k broadcast over the leading axes of a gain grid, or per contact)."""
    kk = np.asarray(k, dtype=np.float64)[..., None, None]
    return PadStiffness.from_full(a.full + kk * b.full, a.phi_q, a.phi_x, a.hard)


@dataclass(frozen=True, eq=False)
class RollingGrasp:
    r"""A grasp under the rolling or soft contact model, ready for the bounds: the pads'
    kinematics, the gain-scaled and the fixed fingertip stiffnesses, and the blocks of
    :math:`H(k) = H_0 + kH_1`.

    Build it with :meth:`create`; ``response(k)`` gives the :class:`ContactResponse` at gains k
    (a scalar, (G,) for a grid, or (n,) one gain per contact). The response maps
    (:func:`~handctrl.gains.rolling.response_maps`) are affine in k too, :math:`C(k) = C_0 +
    kC_1`, :math:`D(k) = D_0 + kD_1`, with the force rates in the turning frame
    (:func:`_turning_rates`) as three more rows (``maps``; ``rate_maps`` the torsion and those
    three, what the contact limits evaluate): each gain costs one elimination of the pads.
    """

    points: FloatArray
    normals: FloatArray
    forces: FloatArray
    mu: FloatArray
    kin: ContactKinematics
    W: FloatArray
    torsions: FloatArray | None
    planar: bool
    reach: float
    geometry: PadGeometry
    fixed: PadStiffness
    scaled: PadStiffness
    maps: tuple[FloatArray, FloatArray, FloatArray, FloatArray]
    rate_maps: tuple[FloatArray, FloatArray, FloatArray, FloatArray]

    @classmethod
    def create(
        cls,
        points: FloatArray,
        normals: FloatArray,
        forces: FloatArray,
        mu: FloatArray,
        kin: ContactKinematics,
        W: FloatArray,
        torsions: FloatArray | None,
        planar: bool,
    ) -> RollingGrasp:
        """The model of a grasp (inputs validated by the caller)."""
        geom = PadGeometry.create(points, normals, forces, kin, torsions)
        K0 = np.asarray(kin.base_stiffness)
        fixed = _contiguous(pad_stiffness(geom, K0))
        scaled = _contiguous(pad_stiffness(geom, W, geometric=False))
        reach = max(float(np.sqrt((points * points).sum(axis=1).max())), 1e-12)
        maps = []
        for C, D in (response_maps(geom, K0), response_maps(geom, W, constant=False)):
            maps += [_with_turning(C, geom), _with_turning(D, geom)]
        C0, D0, C1, D1 = maps
        r0, r1, s0, s1 = (np.ascontiguousarray(M[:, 9:]) for M in (C0, C1, D0, D1))
        return cls(
            points, normals, forces, mu, kin, W, torsions, planar, reach, geom, fixed, scaled,
            (C0, C1, D0, D1), (r0, r1, s0, s1),
        )  # fmt: skip

    def stiffness(self, k: FloatArray | float) -> FloatArray:
        """K_i = k W_i + K_0,i (..., n, 6, 6)."""
        kk = np.asarray(k, dtype=np.float64)[..., None, None]
        out: FloatArray = kk * self.W + np.asarray(self.kin.base_stiffness)
        return out

    def blocks(self, k: FloatArray | float) -> PadStiffness:
        """The blocks of H(k) = H_0 + kH_1 at gains k (the leading axes of :meth:`response`)."""
        return _add(self.fixed, self.scaled, k)

    def eliminate(self, k: FloatArray | float) -> tuple[FloatArray, FloatArray, FloatArray]:
        r"""The pads eliminated at gains k (the leading axes of :meth:`response`): K_roll
        (..., 6, 6), the pads' rotations Φ (..., n, 3, 6) and the pad blocks
        :math:`H_{\varphi\varphi}(k)` (..., n, m, m) (:func:`~handctrl.gains.rolling.eliminate`;
        compiled when the planning path is, :mod:`handctrl.gains.compiled_rolling`).
        """
        if use_compiled():
            from handctrl.gains.compiled_rolling import eliminate_pads

            n = self.forces.shape[0]
            kk = np.broadcast_to(
                np.asarray(k, dtype=np.float64), np.broadcast_shapes(np.shape(k), (n,))
            )
            lead = kk.shape[:-1]
            out = eliminate_pads(self.fixed.full, self.scaled.full, kk.reshape(-1, n))
            if out is not None:  # else a singular pad block: the numpy path decides
                Kr, Xi, pp = out
                m = Xi.shape[-2]
                Xi = Xi.reshape(*lead, n, m, 6)
                b = self.fixed
                Phi = Xi if b.hard else b.phi_q + b.phi_x @ Xi
                return Kr.reshape(*lead, 6, 6), Phi, pp.reshape(*lead, n, m, m)
        blocks = self.blocks(k)
        Kr, Phi = eliminate(blocks)
        return Kr, Phi, blocks.pp

    def evaluate(self, k: FloatArray | float) -> tuple[ContactResponse, FloatArray]:
        """:meth:`response` and the evaluated rows (..., n, 13, 6) of the response maps: the ten
        of :class:`ContactResponse`, then the force rates in the turning frame.
        """
        kk = np.asarray(k, dtype=np.float64)[..., None, None]
        C0, C1, D0, D1 = self.maps
        Kr, Phi, _ = self.eliminate(k)
        return evaluate_maps(Kr, Phi, C0 + kk * C1, D0 + kk * D1)

    def rates(self, k: FloatArray | float) -> tuple[FloatArray, FloatArray]:
        """What the contact limits need at gains k (the leading axes of :meth:`response`): the
        force rates in the turning frame E (..., n, 3, 6) and the torsion rates (..., n, 6).
        """
        kk = np.asarray(k, dtype=np.float64)[..., None, None]
        C0, C1, D0, D1 = self.rate_maps
        Phi = self.eliminate(k)[1]
        Y = (C0 + kk * C1) + (D0 + kk * D1) @ Phi
        return Y[..., 1:, :], Y[..., 0, :]

    def response(self, k: FloatArray | float) -> ContactResponse:
        """The contacts' first-order response at gains k: a scalar (one gain), (..., n) (one
        gain per contact) or (G, 1) (a grid of common gains); the results have the leading
        axes of k without its last (module doc of the rolling model).
        """
        return self.evaluate(k)[0]

    def wrench_rates(self, k: FloatArray | float, wrench: FloatArray) -> FloatArray:
        r"""The contact forces' change (..., n, 3) [N] in the frame turning with the normal when
        each finger applies the extra wrench ``wrench`` (..., n, 6) at its control point with
        the object held fixed, at the gain k (a scalar, or (n,) one gain per contact)
        (:func:`~handctrl.gains.rolling.wrench_response`).
        """
        _, _, D0, D1 = self.maps
        kk = np.asarray(k, dtype=np.float64)[..., None, None]
        rows = wrench_response(self.geometry, self.blocks(k), D0 + kk * D1, wrench)[1]
        out: FloatArray = rows[..., 10:13]
        return out

    def settled_forces(
        self, k: FloatArray | float, law_moments: FloatArray | None = None
    ) -> FloatArray:
        r"""The contact forces (n, 3) [N] of the object held by a law that applies the planned
        forces with the moments ``law_moments`` (n, 3) [N·m] about the control points, at gain k (a
        scalar, or (n,) one gain per contact).

        The model's nominal state has each pad in equilibrium, i.e. the moment
        :math:`-a_i\times f_i` at the control point (the force acting at the contact): None (the
        default) is that law — handctrl's Cartesian law with its arms
        (:class:`~handctrl.control.ImpedancePlan`) — and returns the planned forces. Another law
        leaves the wrench :math:`(0, m_i + a_i\times f_i)` unbalanced, and the reactions and the
        pads' roll shift the forces by its response (module doc of the rolling model, step 10):
        zeros for a law that commands a force alone at the pad centre. The planned forces where
        the control point is the contact (a_i = 0) and the law applies no moment.
        """
        arm = np.asarray(self.kin.arm)
        if law_moments is None:
            return np.array(self.forces)
        extra = np.asarray(law_moments, dtype=np.float64) + np.cross(arm, self.forces)
        if not np.any(extra):
            return np.array(self.forces)
        w = np.concatenate([np.zeros_like(arm), extra], axis=1)
        out: FloatArray = self.forces + self.wrench_rates(k, w)
        return out

    @property
    def q_index(self) -> list[int]:
        """The object coordinates of the problem: (x, y, θ_z) when planar, else all six."""
        return [0, 1, 5] if self.planar else list(range(6))

    @property
    def scale(self) -> FloatArray:
        """(6,) the scaling (R, R, R, 1, 1, 1) that puts every entry in N·m."""
        return np.array([self.reach] * 3 + [1.0] * 3)


def _contiguous(b: PadStiffness) -> PadStiffness:
    """The blocks with their full array in C order (the compiled elimination reads it)."""
    return PadStiffness.from_full(np.ascontiguousarray(b.full), b.phi_q, b.phi_x, b.hard)


def _with_turning(M: FloatArray, geom: PadGeometry) -> FloatArray:
    """Response maps (n, 10, c) with the rows of the force rate in the turning frame appended
    (n, 13, c) (:func:`_turning_rates`: linear in the rows of force and normal).
    """
    return np.concatenate([M, _turning_rates(M[:, 0:3], M[:, 3:6], geom)], axis=1)


# -- lower bound ---------------------------------------------------------------------------------
def _object_twists(Z: FloatArray, grasp: RollingGrasp) -> FloatArray:
    """Object parts (k, 6) of z-space directions (columns of Z, scaled coordinates), without the
    pure pad motions, orthonormalised in the scaled coordinates and unscaled.
    """
    idx = grasp.q_index
    if Z.shape[1] == 0:
        return np.zeros((0, 6))
    Q = Z[: len(idx)]
    U, s, _ = np.linalg.svd(Q, full_matrices=False)
    keep = s > 1e-6 * max(float(s.max(initial=0.0)), 1e-300)
    out = np.zeros((int(keep.sum()), 6))
    out[:, idx] = U[:, keep].T * grasp.scale[idx]
    return out


def _full(grasp: RollingGrasp, blocks: PadStiffness) -> FloatArray:
    """H in the scaled coordinates (Δx/R, θ, pads), restricted to the planar q when planar."""
    H = combined_stiffness(blocks)
    idx = grasp.q_index
    keep = idx + list(range(6, H.shape[0]))
    s = np.concatenate([grasp.scale[idx], np.ones(H.shape[0] - 6)])
    out: FloatArray = s[:, None] * H[np.ix_(keep, keep)] * s
    return out


def _margin_fn(grasp: RollingGrasp, neutral: FloatArray, scale: float) -> Score:
    """The energy criterion's margin at gains k (G,): min(λ_min of sym K_roll outside the neutral
    twists, min Re eig of the pad blocks), relative to ``scale`` [N·m].
    """
    idx = grasp.q_index
    s = grasp.scale[idx]
    if neutral.shape[0]:
        Nn = (neutral[:, idx] / s).T
        Nn, _ = np.linalg.qr(Nn)
        C = np.linalg.svd(Nn, full_matrices=True)[0][:, Nn.shape[1] :]
    else:
        C = np.eye(len(idx))

    # a pad rotation that no gain restrains and nothing loads from the pad side (a right null
    # vector v of both parts of H_φφ, e.g. the free spin) is neutral: shifting it by s v vᵀ moves
    # its zero eigenvalue to s and leaves the others (H_φφ v = 0: block triangular)
    pp0, pp1 = grasp.fixed.pp, grasp.scaled.pp
    _, sv, Vt = np.linalg.svd(np.concatenate([pp0, pp1], axis=1))
    top = np.maximum(sv[:, :1], 1e-300)
    null = sv < 1e-10 * top
    shift = np.einsum("nk,nki,nkj->nij", null * scale, Vt, Vt)

    compiled = use_compiled()
    index = np.array(idx)

    def margin(ks: FloatArray) -> FloatArray:
        if compiled:
            from handctrl.gains.compiled_rolling import energy_margin

            H0, H1 = grasp.fixed.full, grasp.scaled.full
            done = energy_margin(H0, H1, ks, index, s, C, shift, scale)
            if done is not None:  # else a singular pad block: the numpy path decides
                return done
        Kr, _, pp = grasp.eliminate(ks[:, None])  # a common gain per row
        K = Kr[..., idx, :][..., :, idx] * s[:, None] * s
        Ks = C.T @ (0.5 * (K + np.swapaxes(K, -1, -2))) @ C
        obj = np.linalg.eigvalsh(Ks)[..., 0] if Ks.shape[-1] else np.full(ks.shape, np.inf)
        pad = _hurwitz_margin(pp + shift).min(axis=-1)
        out: FloatArray = np.minimum(obj / scale, pad)
        return out

    return margin


def _hurwitz_margin(A: FloatArray) -> FloatArray:
    r"""A continuous margin (...,) that is > 0 iff every eigenvalue of each A (..., m, m), m <= 3,
    has a positive real part: the Routh–Hurwitz conditions on :math:`\det(sI + A)`,
    :math:`s^3 + a_2s^2 + a_1s + a_0` (:math:`a_2 = \operatorname{tr}A`, :math:`a_1` the principal
    2×2 minors, :math:`a_0 = \det A`): :math:`a_2, a_0 > 0` and :math:`a_2a_1 > a_0` (m = 2:
    tr A, det A > 0), each made dimensionless by |A|. No eigen-solver: the pads' rolling
    equilibria checked in closed form.
    """
    if A.shape[-1] == 0:  # no free pad rotation (fixed by the fingers' rigid directions)
        return np.full(A.shape[:-2], np.inf)
    size = np.maximum(np.sqrt((A * A).sum(axis=(-1, -2))), 1e-300)
    if A.shape[-1] == 1:
        out1: FloatArray = A[..., 0, 0] / size
        return out1
    if A.shape[-1] == 2:
        tr = A[..., 0, 0] + A[..., 1, 1]
        det = A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
        out2: FloatArray = np.minimum(tr / size, det / size**2)
        return out2
    a2 = A[..., 0, 0] + A[..., 1, 1] + A[..., 2, 2]
    a1 = (
        A[..., 0, 0] * A[..., 1, 1] - A[..., 0, 1] * A[..., 1, 0]
        + A[..., 0, 0] * A[..., 2, 2] - A[..., 0, 2] * A[..., 2, 0]
        + A[..., 1, 1] * A[..., 2, 2] - A[..., 1, 2] * A[..., 2, 1]
    )  # fmt: skip
    a0 = np.linalg.det(A)
    out: FloatArray = np.minimum(np.minimum(a2 / size, a0 / size**3), (a2 * a1 - a0) / size**3)
    return out


def rolling_lower_bound(
    grasp: RollingGrasp, k_scale: float, sigma: float
) -> tuple[LowerBound, float]:
    r"""The least stabilizing gain under the rolling/soft model (module doc), as a
    :class:`~handctrl.gains.liapunov.LowerBound`, and the asymmetry
    :math:`|K - K^T|/|K|` of the object's stiffness there (0 when H is symmetric).

    ``k_scale`` is a typical gain [N/m] (where the search starts when H is not symmetric) and
    ``sigma`` [N·m] the scale of the tolerance 1e-9 σ of the verdicts.
    """
    A0 = _full(grasp, grasp.fixed)
    A1 = _full(grasp, grasp.scaled)
    scale = max(sigma, float(np.abs(A0).max()))
    asym = float(np.abs(A0 - A0.T).max()) / max(float(np.abs(A0).max()), 1e-300)
    center = weighted_center_6(grasp)
    sym0 = 0.5 * (A0 + A0.T)
    pb = least_psd_gain(sym0, 0.5 * (A1 + A1.T), scale)
    neutral = _object_twists(pb.neutral, grasp)
    if asym <= 1e-12:
        k_eval = pb.gain * (1 - 1e-6) if np.isfinite(pb.gain) else 1e3 * k_scale
        crit = _critical(grasp, k_eval, neutral)[0] if pb.gain > 0 else np.zeros(6)
        return _named(pb.gain, center, neutral, crit, grasp), 0.0
    # not symmetric: the energy criterion on sym K_roll(k) and the pads, by a bracketed root
    margin = _margin_fn(grasp, neutral, scale)
    k0 = pb.gain if np.isfinite(pb.gain) and pb.gain > 0 else k_scale
    ks = np.unique(np.concatenate([k0 * _NEAR, k_scale * _FAR]))
    try:
        vals = margin(ks)
    except GraspError:  # some gains of the grid (far below the bound) leave a pad indeterminate
        margin(np.array([k0]))  # … unless the model has no equilibrium at a typical gain either
        vals = np.array([_safe(margin, k) for k in ks])
    tol = 1e-9
    ok = vals >= -tol
    if ok[0]:
        return _named(0.0, center, neutral, np.zeros(6), grasp), _critical(grasp, ks[0], neutral)[1]
    if not ok.any():
        crit, asym = _critical(grasp, float(ks[-1]), neutral)
        return _named(np.inf, center, neutral, crit, grasp), asym
    tail = np.flatnonzero(~ok)
    j = int(tail[-1]) + 1  # the least grid gain above which every grid gain is stable
    if j >= ks.size:
        crit, asym = _critical(grasp, float(ks[-1]), neutral)
        return _named(np.inf, center, neutral, crit, grasp), asym

    def f(k: FloatArray) -> FloatArray:  # one gain per call (the root search has one row)
        return np.array([_safe(margin, float(x)) + tol for x in k]) if k.size > 1 else _one(k)

    def _one(k: FloatArray) -> FloatArray:
        try:
            return margin(k) + tol
        except GraspError:
            return np.full(k.shape, -np.inf)

    lo, hi = np.array([ks[j - 1]]), np.array([ks[j]])
    k_star = float(
        _illinois(f, hi, lo, np.array([vals[j] + tol]), np.array([vals[j - 1] + tol]))[0]
    )
    crit, asym = _critical(grasp, k_star * (1 - 1e-6), neutral)
    return _named(k_star, center, neutral, crit, grasp), asym


def _critical(grasp: RollingGrasp, k: float, neutral: FloatArray) -> tuple[FloatArray, float]:
    """At gain k: the object displacement (6,) of the least eigenvalue of sym K_roll outside the
    neutral twists (the direction that sets, or defeats, the lower bound), and the asymmetry
    |K − Kᵀ| / |K| of K_roll (scaled coordinates); one elimination of the pads.
    """
    idx = grasp.q_index
    s = grasp.scale[idx]
    try:
        K = grasp.eliminate(float(k))[0][np.ix_(idx, idx)] * s[:, None] * s
    except GraspError:
        return np.zeros(6), float("nan")
    asym = float(np.abs(K - K.T).max()) / max(float(np.abs(K).max()), 1e-300)
    C = np.eye(len(idx))
    if neutral.shape[0]:
        Q, _ = np.linalg.qr((neutral[:, idx] / s).T)
        C = np.linalg.svd(Q, full_matrices=True)[0][:, Q.shape[1] :]
    out = np.zeros(6)
    if C.shape[1]:
        _, V = np.linalg.eigh(C.T @ (0.5 * (K + K.T)) @ C)
        out[idx] = (C @ V[:, 0]) * s
    return out, asym


def _safe(margin: Score, k: float) -> float:
    """The margin at one gain; −inf where a pad has no equilibrium there (an unrestrained pad)."""
    try:
        return float(margin(np.array([k]))[0])
    except GraspError:
        return -np.inf


def weighted_center_6(grasp: RollingGrasp) -> FloatArray:
    """The point about which the translational stiffness Σ W_tt,i couples to no rotation
    (Σ W_tt,i (ρ_i − ρ_s) = 0; the mean of the points if Σ W_tt,i is singular).
    """
    Wt = grasp.W[:, :3, :3]
    S = Wt.sum(axis=0)
    if np.linalg.matrix_rank(S) < 3:
        c: FloatArray = grasp.points.mean(axis=0)
        return c
    out: FloatArray = np.linalg.solve(S, np.einsum("iab,ib->a", Wt, grasp.points))
    return out


def _named(
    gain: float, center: FloatArray, neutral: FloatArray, crit: FloatArray, grasp: RollingGrasp
) -> LowerBound:
    """A LowerBound with named neutral twists (sign-canonical, scaled to |(Δx/R, θ)| = 1)."""
    return named_lower_bound(gain, center, neutral, crit, grasp.reach)


# -- upper bound ---------------------------------------------------------------------------------
def _turning_rates(force: FloatArray, normal: FloatArray, geom: PadGeometry) -> FloatArray:
    r"""E_i (..., n, 3, c): the force rate in the frame turning with the normal (module doc),
    from the rates of the contact force and the normal (..., n, 3, c).
    """
    out: FloatArray = force + geom.turn @ normal  # + Ω(f)Ω(n) δn
    return out


def _support_parts(E: FloatArray, grasp: RollingGrasp) -> tuple[FloatArray, FloatArray]:
    """The translation and rotation parts of E (..., n, 3, 6) the disturbance acts through:
    (..., n, 3, 3|2) and (..., n, 3, 3|1) (planar: xy translations, rotation about z).
    """
    if grasp.planar:
        return E[..., :, :2], E[..., :, 5:6]
    return E[..., :, :3], E[..., :, 3:]


def _margins(
    grasp: RollingGrasp, ks: FloatArray, d: float, theta: float
) -> tuple[FloatArray, FloatArray]:
    r"""Per contact (..., n) at gains ``ks`` (..., n) (one gain per contact): a score that is >= 0
    where the contact holds under the disturbance — log(radius/d) for translations alone, the
    relative cone margin with a rotation — and the largest translation radius [m] at that gain
    (module doc). Soft contacts include the torsion limit.
    """
    E, dtau = grasp.rates(ks)
    Et, Er = _support_parts(E, grasp)
    f, n, mu = grasp.forces, grasp.normals, grasp.mu
    shape = ks.shape
    if theta == 0.0 and grasp.kin.gamma is None and use_compiled():
        from handctrl.gains.compiled_cone import cone_support_ratio as compiled

        radius = compiled(f, n, mu, Et)[0]  # every leading row at once
        with np.errstate(divide="ignore"):
            score = np.log(np.maximum(radius, 1e-300) / max(d, 1e-300))
        return score, radius
    lead = int(np.prod(shape[:-1])) if len(shape) > 1 else 1
    nc = f.shape[0]
    ff = np.broadcast_to(f, (lead, nc, 3)).reshape(-1, 3)
    nn = np.broadcast_to(n, (lead, nc, 3)).reshape(-1, 3)
    mm = np.broadcast_to(mu, (lead, nc)).reshape(-1)
    Et2 = Et.reshape(-1, 3, Et.shape[-1])
    Er2 = Er.reshape(-1, 3, Er.shape[-1])
    if theta == 0.0:
        radius, _ = cone_support_ratio(ff, nn, mm, Et2)
        margin = None
    else:
        t1, t2 = tangents(nn)
        phi = np.linspace(0.0, 2 * np.pi, _GRID, endpoint=False)
        c = (
            mm[:, None, None] * nn[:, None, :]
            + np.cos(phi)[None, :, None] * t1[:, None, :]
            + (np.sin(phi)[None, :, None] * t2[:, None, :])
        )  # (R, P, 3)
        cf = np.einsum("rpa,ra->rp", c, ff)
        st = np.linalg.norm(np.einsum("rpa,rak->rpk", c, Et2), axis=-1)
        sr = np.linalg.norm(np.einsum("rpa,rak->rpk", c, Er2), axis=-1)
        held = cf - theta * sr
        fnorm = np.linalg.norm(ff, axis=1) * np.sqrt(1.0 + mm * mm) + 1e-300
        margin = (held - d * st).min(axis=1) / fnorm
        radius = _radius(held, st).min(axis=1)
    if grasp.kin.gamma is not None:
        gam = np.broadcast_to(np.asarray(grasp.kin.gamma), (lead, nc)).reshape(-1)
        tau0 = np.zeros(nc) if grasp.torsions is None else grasp.torsions
        t0 = np.broadcast_to(tau0, (lead, nc)).reshape(-1)
        dtau = dtau.reshape(-1, 6)
        fn = np.einsum("ra,ra->r", ff, nn)
        dfn = np.einsum("ra,rak->rk", nn, E.reshape(-1, 3, 6))
        tidx, ridx = ([0, 1], [5]) if grasp.planar else ([0, 1, 2], [3, 4, 5])
        tscale = gam * np.abs(fn) + np.abs(t0) + 1e-300
        for sgn in (1.0, -1.0):
            rate = sgn * dtau - gam[:, None] * dfn  # the torsion margin's rate, (R, 6)
            held_t = gam * fn - sgn * t0 - theta * np.linalg.norm(rate[:, ridx], axis=1)
            st_t = np.linalg.norm(rate[:, tidx], axis=1)
            if margin is not None:
                margin = np.minimum(margin, (held_t - d * st_t) / tscale)
            radius = np.minimum(radius, _radius(held_t, st_t))
    if margin is None:
        with np.errstate(divide="ignore"):
            score = np.log(np.maximum(radius, 1e-300) / max(d, 1e-300))
    else:
        score = margin
    return score.reshape(shape), radius.reshape(shape)


def _radius(held: FloatArray, support: FloatArray) -> FloatArray:
    """Held / support (the radius a condition held − d·support >= 0 allows), ±inf where the
    support vanishes.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        out: FloatArray = np.where(
            support > 0, held / support, np.where(held >= 0, np.inf, -np.inf)
        )
    return out


def _illinois(
    fn: Score, good: FloatArray, bad: FloatArray, fg: FloatArray, fb: FloatArray
) -> FloatArray:
    """Illinois (regula falsi) root search in log x on [good, bad] per row, all rows with one
    call of ``fn`` per step (fn(good) >= 0 > fn(bad), either order; good = bad for a row that
    needs nothing): returns the good end, where 0 <= fn <= 1e-9 or within 1e-9 (relative) of
    the root, after at most 60 calls of ``fn``.
    """
    # the rows are contacts (a few): their bookkeeping in floats, one call of fn per step
    g, b = [math.log(x) for x in good], [math.log(x) for x in bad]
    vg, vb = [float(x) for x in fg], [float(x) for x in fb]
    side = [0.0] * len(g)
    for _ in range(60):
        live = [abs(bi - gi) > 1e-9 and fgi > 1e-9 for gi, bi, fgi in zip(g, b, vg, strict=True)]
        if not any(live):  # done: a tiny bracket or a root found
            break
        t = list(g)
        for i, on in enumerate(live):
            if on:
                den = vg[i] - vb[i] if vg[i] - vb[i] > 0 else 1.0
                t[i] = g[i] + min(max(vg[i] / den, 1e-3), 1 - 1e-3) * (b[i] - g[i])
        ft = fn(np.exp(np.array(t)))
        for i, on in enumerate(live):
            if not on:
                continue
            f = float(ft[i])
            if f >= 0:
                if side[i] > 0:  # Illinois: halve the value kept at the end that did not
                    vb[i] *= 0.5  # move twice in a row
                g[i], vg[i], side[i] = t[i], f, 1.0
            else:
                if side[i] < 0:
                    vg[i] *= 0.5
                b[i], vb[i], side[i] = t[i], f, -1.0
    out: FloatArray = np.exp(np.array(g))
    return out


def _refine_end(
    grasp: RollingGrasp,
    good: FloatArray,
    bad: FloatArray,
    fg: FloatArray,
    fb: FloatArray,
    d: float,
    theta: float,
) -> FloatArray:
    """Per contact, the good end of [good, bad] (scores fg >= 0 > fb known) moved to within 1e-9
    of the root of the score (:func:`_illinois`; good = bad for a contact that needs nothing).
    """

    def fn(k: FloatArray) -> FloatArray:
        out: FloatArray = _margins(grasp, k, d, theta)[0]
        return out

    return _illinois(fn, good, bad, fg, fb)


def rolling_contact_limits(
    grasp: RollingGrasp, d: float, theta: float, k_from: float, k_scale: float
) -> tuple[FloatArray, FloatArray]:
    r"""Per-contact intervals (lower (n,), upper (n,)) [N/m] of the gains that keep contact i in
    its cone under the disturbance (|Δx| <= d, |θ| <= θ), searched for k >= ``k_from`` (the
    Liapunov bound: below it the model's pads or object are unstable), by the module's first-order
    cone test. Empty intervals are (inf, 0); no disturbance gives [0, inf).
    """
    n_c = grasp.forces.shape[0]
    if d == 0.0 and theta == 0.0:
        return np.zeros(n_c), np.full(n_c, np.inf)
    start = max(k_from, 1e-6 * k_scale) * (1.0 + 1e-9)
    ks = start * np.geomspace(1.0, 1e10, _SPAN)
    vals = _margins(grasp, np.repeat(ks[:, None], n_c, axis=1), d, theta)[0]  # (G, n)
    ok = vals >= 0.0
    has = ok.any(axis=0)
    first = np.argmax(ok, axis=0)
    last = ok.shape[0] - 1 - np.argmax(ok[::-1], axis=0)
    hi = np.where(has, np.inf, 0.0)
    rows = np.arange(n_c)
    top = has & (last < ks.size - 1)
    if np.any(top):
        nxt = np.where(top, last + 1, last)
        hi = np.where(
            top,
            _refine_end(grasp, ks[last], ks[nxt], vals[last, rows], vals[nxt, rows], d, theta),
            hi,
        )
    lo = np.where(has, k_from if k_from > 0 else 0.0, np.inf)
    bottom = has & (first > 0)
    if np.any(bottom):
        prv = np.where(bottom, first - 1, first)
        lo = np.where(
            bottom,
            _refine_end(grasp, ks[first], ks[prv], vals[first, rows], vals[prv, rows], d, theta),
            lo,
        )
    empty = ~has | (lo > hi)
    return np.where(empty, np.inf, lo), np.where(empty, 0.0, hi)


def rolling_max_disturbance(
    grasp: RollingGrasp, theta: float, k_min: float, k_scale: float
) -> tuple[float, float]:
    r"""The largest translation radius d [m] for which some gain k >= ``k_min`` keeps every contact
    in its cone (with the rotation θ), and that gain: min over the contacts of their radius at k
    (module doc), maximised over a log-grid of k >= k_min refined twice.
    """
    n_c = grasp.forces.shape[0]
    start = max(k_min, 1e-6 * k_scale) * (1.0 + 1e-9)

    def radius(ks: FloatArray) -> FloatArray:
        grid = np.broadcast_to(ks[:, None], (ks.size, n_c)).copy()
        try:
            out: FloatArray = _margins(grasp, grid, 0.0, theta)[1].min(axis=1)
        except GraspError:
            out = np.full(ks.size, -np.inf)
        return out

    lo, hi = np.log(start), np.log(start * 1e6)
    best_k, best = start, float(radius(np.array([start]))[0])
    for _ in range(3):
        grid = np.linspace(lo, hi, 17)
        r = radius(np.exp(grid))
        j = int(np.argmax(r))
        if r[j] > best:
            best_k, best = float(np.exp(grid[j])), float(r[j])
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    return max(best, 0.0), best_k


def pinned_step_limits(
    grasp: RollingGrasp,
    d: float,
    direction: FloatArray | None = None,
    law_moments: FloatArray | None = None,
) -> FloatArray:
    r"""Per-contact upper limits (n,) [N/m] of the gain for the **pinned** experiment: the
    object held fixed, every finger's target stepped by δ (|δ| <= d, or δ = d·``direction`` (3,)
    for one direction) under a Cartesian law with translational stiffness k I at the control
    point (the extra wrench :math:`(k\delta, 0)`), from the forces the law settles to with its
    moments ``law_moments`` (:meth:`RollingGrasp.settled_forces`; None: the planned forces, the
    law of handctrl's controller; zeros: a force-only law). Contact i holds at gain k iff its
    settled force plus the step's rates stays in its cone: :math:`\min_c c\cdot f_i'(k) - k d|E_i(k)^Tc| \ge 0`
    with :math:`E_i(k)` the rates per unit wrench force (the exact ratio of
    :func:`~handctrl.gains.contact.cone_support_ratio`; along one direction the cone distance).
    The pads are independent with the object held, so each contact's limit is its own: the
    greatest k of the held interval that starts at 0, by bisection in log k (45 steps, from
    1e-6 to 1e9 N/m, every contact at its own gain in one evaluation); inf where no gain there
    leaves the cone. Hard contacts.
    """
    n = grasp.forces.shape[0]
    nrm, mu = grasp.normals, grasp.mu
    if d <= 0.0:
        return np.full(n, np.inf)
    arm = np.asarray(grasp.kin.arm)
    extra = (
        np.zeros((n, 3))
        if law_moments is None
        else np.asarray(law_moments, dtype=np.float64) + np.cross(arm, grasp.forces)
    )
    # one call per gain vector: the law's unbalanced moment and the three unit forces (or the
    # step), stacked on a leading axis, each contact at its own gain
    stack = np.zeros((4, n, 6))
    stack[0, :, 3:] = extra
    for a in range(3):
        stack[1 + a, :, a] = 1.0
    if direction is not None:
        stack[1, :, :3] = d * np.asarray(direction, dtype=np.float64)

    def held(k: FloatArray) -> FloatArray:
        rates = grasp.wrench_rates(k, stack[:2] if direction is not None else stack)
        f = grasp.forces + rates[0]
        if direction is not None:
            out: FloatArray = cone_distance(*normal_parts(f + k[:, None] * rates[1], nrm), mu)
            return out
        E = np.moveaxis(rates[1:], 0, 2)  # (n, 3, 3): the rates per unit step force
        ratio, _ = cone_support_ratio(f, nrm, mu, E)
        return ratio - k * d

    lo, hi = np.full(n, 1e-6), np.full(n, 1e9)
    top = held(hi) >= 0.0
    for _ in range(45):  # (1e15)^(2^-45) - 1 < 1e-12: the bracket's relative width
        mid = np.sqrt(lo * hi)
        ok = held(mid) >= 0.0
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return np.where(top, np.inf, lo)
