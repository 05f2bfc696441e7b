r"""Stability of a force distribution (Svinin, Ueda & Kaneko, §2–3).

A rigid body held by constant forces :math:`f_i` at points :math:`\rho_i` (from its centre of mass O)
responds to a small rotation θ with the moment change :math:`-K\theta`, where

.. math:: K = \sum_i (\rho_i \cdot f_i) I - \rho_i f_i^T = L I - M, \qquad M = \sum_i \rho_i f_i^T
   \qquad \text{(eq. 3)}

is the *stiffness tensor*. The force distribution is stable when :math:`\operatorname{sym} K \succeq 0`.
The paper's L-S-V coefficients (eqs. 10–12) are the invariants of M,

.. math:: L = \operatorname{tr} M,\quad S = \tfrac12\big((\operatorname{tr} M)^2 - \operatorname{tr} M^2\big),
   \quad V = \det M,

so they cost O(n) (by Cauchy–Binet they equal the double and triple sums of eqs. 11–12). For a
symmetric K the characteristic polynomial is :math:`\lambda^3 - 2L\lambda^2 + (L^2+S)\lambda - (LS-V)`
(eq. 13) and :math:`K \succeq 0 \iff L \ge 0,\ L^2+S \ge 0,\ LS-V \ge 0` (eqs. 14–16). K is linear
in f, so :math:`v^T K(f) v = \sum_i (\rho_i - (v\cdot\rho_i)v)\cdot f_i` is a linear function of the
forces for every direction v (:func:`directional_stiffness_row`): the planner's stability cuts.

Tolerances
----------
Every verdict is taken relative to the scale of the data, :math:`\sigma = \sum_i |\rho_i||f_i|`
[N·m], which bounds every entry of K. With ``tol`` (default 1e-9) and :math:`\delta = \mathrm{tol}\,\sigma`,
the distribution is declared stable when :math:`\operatorname{sym} K + \delta I \succeq 0`, decided
exactly by the L-S-V conditions (14–16) of the shifted tensor (so the L-S-V verdict and the eigenvalue
verdict :math:`\lambda_{\min} \ge -\delta` agree). Equilibrium — :math:`\sum f_i + w_f = 0` and
:math:`\sum \rho_i\times f_i + w_m = 0` with an optional external wrench w — is checked separately,
relative to the loads, with :data:`EQUILIBRIUM_TOL`; the skew part of K,
:math:`\tfrac12 |\sum_i \rho_i \times f_i|`, is the asymmetry (property ii).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from handctrl._validation import (
    FloatArray,
    as_per_contact,
    as_real_array,
    as_scalar,
    as_vectors,
    as_wrench,
    read_only,
    same_shape,
)
from handctrl.errors import GraspError

__all__ = [
    "EQUILIBRIUM_TOL",
    "LSV",
    "StabilityReport",
    "analyze_stability",
    "check_planar",
    "directional_stiffness_row",
    "invariants",
    "lsv",
    "modified_forces",
    "moment_matrix",
    "shifted_verdict",
    "stability_report",
    "stiffness_center",
    "stiffness_scale",
    "stiffness_tensor",
    "sym_stiffness",
    "weighted_center",
]

#: Relative tolerance of the equilibrium check of a :class:`StabilityReport`.
EQUILIBRIUM_TOL = 1e-8


class LSV(NamedTuple):
    r"""The paper's L-S-V coefficients (eqs. 10–12): sums of the principal minors of M of order 1–3."""

    L: Any  #: [N·m]  L = Σ ρ_i·f_i (eq. 10)
    S: Any  #: [(N·m)²]  S = Σ_{i<j} (ρ_i×ρ_j)·(f_i×f_j) (eq. 11)
    V: Any  #: [(N·m)³]  V = Σ_{i<j<k} [ρ_i ρ_j ρ_k][f_i f_j f_k] (eq. 12)


# -- the formulas (one home each) ------------------------------------------------------------
def moment_matrix(points: FloatArray, forces: FloatArray) -> FloatArray:
    r""":math:`M = \sum_i \rho_i f_i^T` (eq. 3), (..., 3, 3), one matrix product per grasp."""
    M: FloatArray = np.matmul(np.swapaxes(points, -1, -2), forces)
    return M


def invariants(M: Any) -> tuple[Any, Any, Any]:
    r"""The principal-minor sums (tr M, ½(tr²M − tr M²), det M) of a 3×3 matrix: L, S, V (eqs. 10–12).

    ``M`` is an array (..., 3, 3) (vectorised over the leading axes) or one matrix as nested
    lists (``M.tolist()``: plain floats, the fast path for a single grasp).
    """
    if isinstance(M, list):
        (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = M
    else:
        m00, m01, m02 = M[..., 0, 0], M[..., 0, 1], M[..., 0, 2]
        m10, m11, m12 = M[..., 1, 0], M[..., 1, 1], M[..., 1, 2]
        m20, m21, m22 = M[..., 2, 0], M[..., 2, 1], M[..., 2, 2]
    L = m00 + m11 + m22
    S = (m00 * m11 - m01 * m10) + (m00 * m22 - m02 * m20) + (m11 * m22 - m12 * m21)
    V = (
        m00 * (m11 * m22 - m12 * m21)
        - m01 * (m10 * m22 - m12 * m20)
        + m02 * (m10 * m21 - m11 * m20)
    )
    return L, S, V


def sym_stiffness(M: FloatArray) -> FloatArray:
    r""":math:`\operatorname{sym} K = L I - \tfrac12(M + M^T)` (eq. 3) from M (..., 3, 3)."""
    L = np.trace(M, axis1=-2, axis2=-1)
    K: FloatArray = np.multiply.outer(L, _EYE3) - 0.5 * (M + np.swapaxes(M, -1, -2))
    return K


_EYE3 = np.eye(3)


#: Below this σ = Σ|ρ_i||f_i| [N·m] the entries of M are so small that the invariants (products
#: of up to three of them) underflow: the verdict is then taken on sym M scaled to unit size
#: (the conditions 14–16 are homogeneous, so the scaling does not change them).
TINY_SCALE = 1e-90


def shifted_verdict(L: Any, S: Any, V: Any, delta: Any) -> Any:
    r"""Conditions (14–16) for :math:`\operatorname{sym}K + \delta I \succeq 0`, in the L, S, V
    (eqs. 10–12) of sym M — the paper's coefficients, at moment equilibrium.

    With :math:`e_1 = 2L`, :math:`e_2 = L^2+S`, :math:`e_3 = LS-V` the elementary symmetric functions
    of the eigenvalues of K, the shifted tensor has :math:`e_1' = e_1 + 3\delta`,
    :math:`e_2' = e_2 + 2\delta e_1 + 3\delta^2`, :math:`e_3' = e_3 + \delta e_2 + \delta^2 e_1 + \delta^3`;
    it is PSD iff all three are >= 0. Vectorised.
    """
    e1 = 2.0 * L
    e2 = L * L + S
    e3 = L * S - V
    c1 = e1 + 3.0 * delta
    c2 = e2 + 2.0 * delta * e1 + 3.0 * delta * delta
    c3 = e3 + delta * e2 + delta * delta * e1 + delta**3
    return (c1 >= 0.0) & (c2 >= 0.0) & (c3 >= 0.0)


def stiffness_scale(points: FloatArray, forces: FloatArray) -> Any:
    r""":math:`\sigma = \sum_i |\rho_i||f_i|` [N·m] (...,): bounds every entry of K.

    The lengths by ``hypot``: squaring a 1e-171 N force underflows to 0 (σ = 0 then made the
    tolerance of a tiny grasp zero, and its verdict depend on its units).
    """

    def lengths(x: FloatArray) -> FloatArray:
        out: FloatArray = np.linalg.norm(x, axis=-1)
        small = out < 1e-150  # the squares may have underflowed: hypot (slower) for those
        if np.any(small):
            out = np.where(small, np.hypot(np.hypot(x[..., 0], x[..., 1]), x[..., 2]), out)
        return out

    return np.einsum("...i,...i->...", lengths(points), lengths(forces))


def directional_stiffness_row(points: FloatArray, v: FloatArray) -> FloatArray:
    r"""The coefficients c (n, 3) of :math:`v^T K(f) v = \sum_i c_i \cdot f_i` for a unit v (3,).

    From eq. 3, :math:`v^T K v = \sum_i (\rho_i\cdot f_i) - (v\cdot\rho_i)(v\cdot f_i)`, so
    :math:`c_i = \rho_i - (v\cdot\rho_i)\,v`: the component of ρ_i orthogonal to v. A force
    distribution with :math:`\sum c_i\cdot f_i < \epsilon` has stiffness below ε about v: the
    linear cut of the planner (eq. 14–16 as an LMI). A stack of directions v (k, 3) gives the
    rows of every direction at once, (k, n, 3).
    """
    pv = v @ points.T  # (n,) or (k, n): v·ρ_i
    c: FloatArray = points - pv[..., None] * v[..., None, :]
    return c


def weighted_center(points: FloatArray, weights: FloatArray) -> FloatArray:
    r""":math:`\rho_s = \sum_i k_i\rho_i / \sum_i k_i` (eq. 66) for weights k (n,) > 0 (no checks)."""
    c: FloatArray = (weights @ points) / weights.sum()
    return c


def check_planar(points: FloatArray, tol: float = 1e-9) -> None:
    """GraspError unless every point lies in the xy plane (|z| <= max(tol, 1e-9) × extent)."""
    z = np.abs(points[..., 2])
    extent = max(float(np.max(np.abs(points), initial=0.0)), 1e-300)
    if np.any(z > max(tol, 1e-9) * extent):
        raise GraspError(
            "points",
            "z = 0 for planar problems",
            f"|z| up to {z.max():.3g} m",
        )


# -- the report -------------------------------------------------------------------------------
@dataclass(frozen=True)
class StabilityReport:
    r"""Stability certificate of one force distribution (eqs. 3, 10–18).

    Attributes
    ----------
    L, S, V
        The paper's coefficients (eqs. 10–12) of :math:`M = \sum \rho_i f_i^T`.
    eigenvalues
        Eigenvalues of :math:`\operatorname{sym} K`, ascending, shape (3,) [N·m/rad].
    eigenvectors
        The matching unit eigenvectors as columns, shape (3, 3): the principal stiffness axes.
    margin
        The least eigenvalue (the in-plane stiffness L when planar) [N·m/rad]; > 0 strictly stable.
    stable
        The verdict of conditions (14–16) (``planar``: L ≥ 0), within the tolerance δ = tol·scale.
    asymmetry
        :math:`\tfrac12|\sum_i \rho_i \times f_i|`, the spectral norm of the skew part of K [N·m].
    net_force, net_moment
        :math:`\sum f_i + w_f` (3,) [N] and :math:`\sum \rho_i\times f_i + w_m` (3,) [N·m]: the
        equilibrium residual with the external wrench w given to :func:`analyze_stability`.
    force_balanced, moment_balanced
        Whether each residual is within :data:`EQUILIBRIUM_TOL` of the loads.
    scale
        :math:`\sum_i |\rho_i||f_i|` [N·m], the scale every tolerance is relative to.
    planar
        Whether the verdict is the planar one (rotation about z only).
    tol
        Relative tolerance of the verdict.
    """

    L: float
    S: float
    V: float
    eigenvalues: FloatArray
    eigenvectors: FloatArray
    margin: float
    stable: bool
    asymmetry: float
    net_force: FloatArray
    net_moment: FloatArray
    force_balanced: bool
    moment_balanced: bool
    scale: float
    planar: bool
    tol: float

    @property
    def in_equilibrium(self) -> bool:
        """Whether both the force and the moment balance hold."""
        return self.force_balanced and self.moment_balanced

    @property
    def lsv(self) -> LSV:
        """The coefficients as an :class:`LSV` tuple."""
        return LSV(self.L, self.S, self.V)

    @property
    def conditions(self) -> tuple[float, float, float]:
        """The left-hand sides of conditions (14–16): (L, L² + S, LS − V)."""
        return (self.L, self.L**2 + self.S, self.L * self.S - self.V)

    @property
    def equilibrium_message(self) -> str:
        """Which part of equilibrium fails (empty when both hold)."""
        parts = []
        if not self.force_balanced:
            parts.append(f"net force {np.linalg.norm(self.net_force):.3g} N")
        if not self.moment_balanced:
            parts.append(f"net moment {np.linalg.norm(self.net_moment):.3g} N·m")
        if not parts:
            return ""
        text = "the forces are not in equilibrium (" + ", ".join(parts) + ")"
        if not self.moment_balanced:
            text += "; the verdict is for sym K only"
        return text

    @property
    def message(self) -> str:
        """One human sentence: the verdict, and which part of equilibrium fails if one does."""
        kind = "in-plane rotation" if self.planar else "rotation"
        verdict = "stable" if self.stable else "unstable"
        text = f"{verdict} for {kind} (least stiffness {_num(self.margin)} N·m/rad)"
        if not self.in_equilibrium:
            text += "; WARNING: " + self.equilibrium_message
        return text

    def __str__(self) -> str:
        return (
            f"L = {_num(self.L)}, S = {_num(self.S)}, V = {_num(self.V)}; eigenvalues "
            f"[{', '.join(_num(x) for x in self.eigenvalues)}]: {self.message}"
        )


def _num(x: float) -> str:
    """``x`` to 6 significant digits, without a sign on zero ("V = 0", not "V = -0")."""
    return f"{x + 0.0:.6g}" if x != 0.0 else "0"


def stability_report(
    p: FloatArray,
    f: FloatArray,
    *,
    planar: bool = False,
    tol: float = 1e-9,
    wrench: FloatArray | None = None,
    M: FloatArray | None = None,
    eig: tuple[FloatArray, FloatArray] | None = None,
    scale: float | None = None,
) -> StabilityReport:
    """:func:`analyze_stability` of one (n, 3) pair without input checks (for the hot paths).

    ``M`` (= pᵀf), ``eig`` (= eigh of sym K) and ``scale`` (= σ) may be passed when the caller
    has them; ``wrench`` (6,) is the external wrench of the equilibrium check.
    """
    if M is None:
        M = p.T @ f
    m = M.tolist()
    L, S, V = invariants(m)
    if scale is None:
        scale = float(stiffness_scale(p, f))
    delta = tol * scale
    if eig is None:
        eig = np.linalg.eigh(sym_stiffness(M))
    w, U = eig
    moment = np.array([m[1][2] - m[2][1], m[2][0] - m[0][2], m[0][1] - m[1][0]])
    asym = 0.5 * float(np.sqrt(moment @ moment))
    force = f.sum(axis=0)
    load_f = float(np.sqrt((f * f).sum(axis=1)).sum())  # Σ|f_i| [N]
    load_m = float(scale)  # Σ|ρ_i||f_i| [N·m]
    if wrench is not None:
        force = force + wrench[:3]
        moment = moment + wrench[3:]
        load_f += float(np.linalg.norm(wrench[:3]))
        load_m += float(np.linalg.norm(wrench[3:]))
    eq_tol = max(EQUILIBRIUM_TOL, tol)
    force_ok = float(np.linalg.norm(force)) <= eq_tol * load_f
    moment_ok = float(np.linalg.norm(moment)) <= eq_tol * load_m
    if planar:
        stable = bool(-delta <= L)
        margin = float(L)
    else:
        ms = [[0.5 * (m[i][j] + m[j][i]) for j in range(3)] for i in range(3)]
        if scale < TINY_SCALE:  # judged at unit size: the invariants would underflow
            unit = max(max(abs(x) for row in ms for x in row), delta) or 1.0
            ms, delta = [[x / unit for x in row] for row in ms], delta / unit
        stable = bool(shifted_verdict(*invariants(ms), delta))
        margin = float(w[0])
    return StabilityReport(
        L=float(L),
        S=float(S),
        V=float(V),
        eigenvalues=w,
        eigenvectors=U,
        margin=margin,
        stable=stable,
        asymmetry=asym,
        net_force=force,
        net_moment=moment,
        force_balanced=bool(force_ok),
        moment_balanced=bool(moment_ok),
        scale=float(scale),
        planar=planar,
        tol=tol,
    )


# -- the public, validated functions ----------------------------------------------------------
def _pair(points: ArrayLike, forces: ArrayLike, *, batch: bool) -> tuple[FloatArray, FloatArray]:
    p = as_vectors("points", points, batch=batch)
    f = as_vectors("forces", forces, batch=batch)
    same_shape("points", p, "forces", f)
    return p, f


def _single_or_batch(points: ArrayLike, forces: ArrayLike) -> tuple[FloatArray, FloatArray]:
    return _pair(points, forces, batch=as_real_array("points", points).ndim == 3)


def stiffness_tensor(points: ArrayLike, forces: ArrayLike) -> FloatArray:
    r"""The stiffness tensor :math:`K = \sum_i (\rho_i^T f_i) I - \rho_i f_i^T` (eq. 3).

    Parameters
    ----------
    points
        Contact points ρ_i from the centre of mass, shape (n, 3) [m], or (B, n, 3).
    forces
        Forces applied by the fingers on the object, same shape [N].

    Returns
    -------
    K of shape (3, 3) [N·m/rad] (or (B, 3, 3)). It is symmetric at moment equilibrium:
    :math:`K - K^T = \Omega(\sum_i \rho_i \times f_i)` (property ii).
    """
    p, f = _single_or_batch(points, forces)
    M = moment_matrix(p, f)
    L = M[..., 0, 0] + M[..., 1, 1] + M[..., 2, 2]
    K: FloatArray = L[..., None, None] * np.eye(3) - M
    return K


def lsv(points: ArrayLike, forces: ArrayLike) -> LSV:
    r"""The L-S-V coefficients (eqs. 10–12) from the invariants of :math:`M = \sum_i \rho_i f_i^T`.

    O(n) time and O(1) extra memory per grasp: the double and triple sums of eqs. 11–12 are never
    formed (Cauchy–Binet makes them the principal-minor sums of M). Accepts (n, 3) or (B, n, 3)
    arrays; returns floats or (B,) arrays.
    """
    p, f = _single_or_batch(points, forces)
    L, S, V = invariants(moment_matrix(p, f))
    if p.ndim == 2:
        return LSV(float(L), float(S), float(V))
    return LSV(L, S, V)


def analyze_stability(
    points: ArrayLike,
    forces: ArrayLike,
    *,
    planar: bool = False,
    tol: float = 1e-9,
    wrench: ArrayLike | None = None,
) -> StabilityReport:
    r"""Stability of one force distribution: L-S-V (eqs. 10–12), eigenvalues, verdict (eqs. 14–16).

    Parameters
    ----------
    points
        Contact points ρ_i from the centre of mass O, (n, 3) [m]. (A batch (B, n, 3) goes to
        :func:`~handctrl.theory.batch.analyze_batch`.)
    forces
        Forces applied by the fingers on the object, (n, 3) [N].
    planar
        Judge in-plane rotation only (points in the xy plane): stable ⇔ L ≥ 0 (eq. 4; the
        eigenvalue of K about z is L, eq. 18).
    tol
        Relative tolerance: the verdict is taken for sym K + tol·σ·I, σ = Σ|ρ_i||f_i| (module doc).
    wrench
        The external wrench on the object besides the fingers, [force, moment about O] (6,),
        for the equilibrium check (default: none, the forces alone must balance).

    Returns
    -------
    StabilityReport
    """
    from handctrl._validation import as_bool

    t = as_scalar("tol", tol, minimum=0.0)
    planar = as_bool("planar", planar)
    if as_real_array("points", points).ndim == 3:  # (a ragged list is a GraspError here)
        raise GraspError(
            "points",
            "one grasp, (n, 3)",
            f"a batch of shape {np.shape(points)}",
            detail="expected one grasp (n, 3); use handctrl.analyze_batch for a batch (B, n, 3)",
        )
    p, f = _pair(points, forces, batch=False)
    w = None if wrench is None else as_wrench("wrench", wrench)
    if planar:
        check_planar(p, t)
    return stability_report(p, f, planar=planar, tol=t, wrench=w)


def stiffness_center(points: ArrayLike, weights: ArrayLike | None = None) -> FloatArray:
    r"""The centre of stiffness :math:`\rho_s = \sum_i k_{pi}\rho_i / \sum_i k_{pi}` (eq. 66).

    With ``weights`` the damping gains it is the centre of damping :math:`\rho_d` (eq. 64).

    Parameters
    ----------
    points
        Contact points, shape (n, 3) [m].
    weights
        Finger stiffnesses k_pi > 0, scalar or (n,) [N/m]; ``None`` means equal (the geometric
        centre ρ_c of eq. 19).
    """
    p = as_vectors("points", points)
    w = (
        np.ones(p.shape[0])
        if weights is None
        else as_per_contact("weights", weights, p.shape[0], minimum=0.0, strict=True)
    )
    return read_only(weighted_center(p, w))


def modified_forces(points: ArrayLike, forces: ArrayLike, kp: ArrayLike) -> FloatArray:
    r"""Forces with the finger springs folded in: :math:`f_i + k_{pi}(\rho_i - \rho_s)` (eq. 68).

    Their stiffness tensor is the object's stiffness under the control law (61),
    :math:`K + \sum_i k_{pi}\Omega(\rho_i-\rho_s)^T\Omega(\rho_i-\rho_s)` (eqs. 65, 67), so the L-S-V
    conditions (14–16) of these forces decide the stability of the stabilised grasp.

    Parameters
    ----------
    points, forces
        Shape (n, 3) [m], [N].
    kp
        Finger stiffness k_pi > 0, scalar or (n,) [N/m].
    """
    p, f = _pair(points, forces, batch=False)
    k = as_per_contact("kp", kp, p.shape[0], minimum=0.0, strict=True)
    out: FloatArray = f + k[:, None] * (p - weighted_center(p, k))
    return out
