r"""The Liapunov lower bound of the finger stiffness (paper §6, eqs. 65–68).

Finger springs :math:`\Delta f_i = -k_{pi}\Delta x_i` (eq. 61) with :math:`k_{pi} = k_p w_i` make
the object stable iff (eq. 65)

.. math:: \operatorname{sym}K + k_p C \succeq 0,\qquad
   C = \sum_i w_i\,\Omega(\rho_i-\rho_s)^T\Omega(\rho_i-\rho_s),\quad
   \rho_s = \frac{\sum w_i\rho_i}{\sum w_i}\ \text{(eq. 66)},

so the least stabilizing gain is the largest generalized eigenvalue of :math:`(-\operatorname{sym}K,
C)` (0 if sym K ⪰ 0 already, :func:`largest_generalized_eigenvalue`); it is cross-checked by the
L-S-V conditions of the modified forces :math:`f_i + k_{pi}(\rho_i-\rho_s)` (eqs. 67–68,
:func:`modified_forces_report`). Planar: :math:`k_p \ge -L_0/L_1`,
:math:`L_1 = \sum_i w_i |\rho_i - \rho_s|^2` (sphere: f_n/a). With per-contact stiffness matrices
:math:`W_i` (3×3) the 6×6 object stiffness :math:`\operatorname{diag}(0, \operatorname{sym}K) + k_p
C_6`, :math:`C_6 = \sum_i G_i^T W_i G_i` (:func:`~handctrl.theory.spatial.grasp_stiffness`), must be
PSD instead (translation included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.errors import GraspError
from handctrl.theory.spatial import grasp_stiffness
from handctrl.theory.stability import (
    StabilityReport,
    modified_forces,
    stability_report,
    weighted_center,
)

__all__ = [
    "ArrayMath",
    "FloatMath",
    "LowerBound",
    "PencilBound",
    "centre_tensor",
    "critical_rotation",
    "generalized_top_3x3",
    "largest_generalized_eigenvalue",
    "least_psd_gain",
    "least_stabilizing_gain",
    "modified_forces_report",
    "named_lower_bound",
    "relaxed_rotation_report",
    "stabilizing_gain",
    "twist_name",
]


def _collinear(what: str) -> GraspError:
    return GraspError(
        "points",
        "non-collinear contacts",
        "collinear",
        detail=f"the contacts are collinear (or too few): the {what} tensor is "
        "singular, so no finger stiffness can stabilize rotation about their "
        "common line",
    )


class FloatMath:
    """Plain-float arithmetic for :func:`generalized_top_3x3` (one grasp: math, no numpy calls)."""

    sqrt = staticmethod(math.sqrt)
    acos = staticmethod(math.acos)
    cos = staticmethod(math.cos)

    @staticmethod
    def where(cond: Any, a: Any, b: Any) -> Any:
        """``a`` if ``cond`` else ``b``."""
        return a if cond else b

    @staticmethod
    def clip(x: Any, lo: float, hi: float) -> Any:
        """``x`` clipped to [lo, hi]."""
        return min(hi, max(lo, x))

    @staticmethod
    def top(a: Any, b: Any, c: Any) -> Any:
        """The largest of three."""
        return max(a, b, c)


class ArrayMath:
    """Vectorised arithmetic for :func:`generalized_top_3x3` (a batch: numpy, elementwise)."""

    sqrt = staticmethod(np.sqrt)
    acos = staticmethod(np.arccos)
    cos = staticmethod(np.cos)
    where = staticmethod(np.where)

    @staticmethod
    def clip(x: Any, lo: float, hi: float) -> Any:
        """``x`` clipped to [lo, hi], elementwise."""
        return np.clip(x, lo, hi)

    @staticmethod
    def top(a: Any, b: Any, c: Any) -> Any:
        """The largest of three, elementwise."""
        return np.maximum(np.maximum(a, b), c)


def generalized_top_3x3(A: Any, B: Any, xp: Any = FloatMath) -> tuple[Any, Any]:
    r"""The largest λ with :math:`\det(A - \lambda B) = 0` for symmetric 3×3 A and SPD B, in
    closed form, and whether B's pivots are positive (False: B singular, e.g. collinear
    contacts; the value is then meaningless).

    Cholesky :math:`B = LL^T` and :math:`L^{-1}` written out, :math:`X = L^{-1} A L^{-T}`, and the
    largest eigenvalue of the symmetric X by the trigonometric formula
    :math:`q + 2p\cos(\tfrac13\arccos r)`. ``A``, ``B`` are nested 3×3 sequences of entries:
    plain floats (``xp`` = plain math, the single-grasp hot path) or arrays of a batch (``xp`` =
    numpy, :mod:`handctrl.gains.batch`): one formula for both.
    """
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = A
    (b00, b01, b02), (_, b11, b12), (_, _, b22) = B
    tiny = 1e-12 * xp.top(b00 + b11 + b22, 1e-300, 1e-300)
    ok0 = b00 > tiny
    l00 = xp.sqrt(xp.where(ok0, b00, 1.0))
    l10, l20 = b01 / l00, b02 / l00
    d11 = b11 - l10 * l10
    ok1 = d11 > tiny
    l11 = xp.sqrt(xp.where(ok1, d11, 1.0))
    l21 = (b12 - l20 * l10) / l11
    d22 = b22 - l20 * l20 - l21 * l21
    ok2 = d22 > tiny
    l22 = xp.sqrt(xp.where(ok2, d22, 1.0))
    # rows of L^{-1} (lower triangular)
    i00, i11, i22 = 1.0 / l00, 1.0 / l11, 1.0 / l22
    i10 = -l10 * i00 * i11
    i21 = -l21 * i11 * i22
    i20 = -(l20 * i00 + l21 * i10) * i22
    # Y = L⁻¹ A (rows), then X = Y L⁻ᵀ (symmetric: the upper triangle)
    y00, y01, y02 = i00 * a00, i00 * a01, i00 * a02
    y10, y11, y12 = i10 * a00 + i11 * a10, i10 * a01 + i11 * a11, i10 * a02 + i11 * a12
    y20 = i20 * a00 + i21 * a10 + i22 * a20
    y21 = i20 * a01 + i21 * a11 + i22 * a21
    y22 = i20 * a02 + i21 * a12 + i22 * a22
    x00 = y00 * i00
    x01, x11 = y00 * i10 + y01 * i11, y10 * i10 + y11 * i11
    x02, x12 = y00 * i20 + y01 * i21 + y02 * i22, y10 * i20 + y11 * i21 + y12 * i22
    x22 = y20 * i20 + y21 * i21 + y22 * i22
    off = x01 * x01 + x02 * x02 + x12 * x12
    q = (x00 + x11 + x22) / 3.0
    p = xp.sqrt(((x00 - q) ** 2 + (x11 - q) ** 2 + (x22 - q) ** 2 + 2.0 * off) / 6.0)
    diagonal = off == 0.0
    ps = xp.where(p > 0.0, p, 1.0)
    b_00, b_11, b_22 = (x00 - q) / ps, (x11 - q) / ps, (x22 - q) / ps
    b_01, b_02, b_12 = x01 / ps, x02 / ps, x12 / ps
    det = (
        b_00 * (b_11 * b_22 - b_12 * b_12)
        - b_01 * (b_01 * b_22 - b_12 * b_02)
        + b_02 * (b_01 * b_12 - b_11 * b_02)
    )
    r = xp.clip(0.5 * det, -1.0, 1.0)
    top = xp.where(diagonal, xp.top(x00, x11, x22), q + 2.0 * p * xp.cos(xp.acos(r) / 3.0))
    return top, ok0 & ok1 & ok2


def _largest_eigenvalue_3x3(A: FloatArray, B: FloatArray, what: str) -> float:
    """:func:`generalized_top_3x3` for one grasp (plain floats); singular B raises."""
    value, ok = generalized_top_3x3(A.tolist(), B.tolist())
    if not ok:
        raise _collinear(what)
    return float(value)


def largest_generalized_eigenvalue(A: FloatArray, B: FloatArray, what: str = "stiffness") -> float:
    r"""The largest λ with :math:`\det(A - \lambda B) = 0`, for symmetric A and SPD B (k, k).

    3×3 (the scalar-weight bound of eq. 65) in closed form, otherwise through the Cholesky factor
    of B and LAPACK. A singular B (relative pivot below 1e-12) means collinear contacts: a
    :class:`~handctrl.GraspError` that names the ``what`` tensor. No other checks.
    """
    if A.shape == (3, 3):
        return _largest_eigenvalue_3x3(A, B, what)
    try:
        Lc = np.linalg.cholesky(B)
        ok = float(np.min(np.diag(Lc))) ** 2 > 1e-12 * max(float(np.trace(B)), 1e-300)
    except np.linalg.LinAlgError:
        ok = False
    if not ok:
        raise _collinear(what)
    Li = np.linalg.inv(Lc)
    return float(np.linalg.eigvalsh(Li @ A @ Li.T)[-1])


@dataclass(frozen=True)
class PencilBound:
    r"""The least gain k >= 0 with :math:`A_0 + k A_1 \succeq 0` (:func:`least_psd_gain`).

    Attributes
    ----------
    gain
        The least gain (0 if :math:`A_0 \succeq 0` already; inf if no gain makes the pencil PSD).
    neutral
        (m, k) orthonormal columns spanning the common null space of A_0 and A_1: directions that
        no gain stiffens and that are not loaded either (left out of the test).
    critical
        (m,) the direction that sets the gain: the eigenvector that becomes PSD last, or (gain =
        inf) a direction unstable for every gain; zero when gain = 0.
    """

    gain: float
    neutral: FloatArray
    critical: FloatArray


def least_psd_gain(A0: FloatArray, A1: FloatArray, scale: float, tol: float = 1e-9) -> PencilBound:
    r"""The least k >= 0 with :math:`A_0 + k A_1 \succeq -\delta I` outside the common null space
    of A_0 and A_1, for symmetric A_0 and symmetric PSD A_1 (m, m); δ = ``tol`` × ``scale``.

    Also for a singular A_1 (contacts on a line; a finger free to rotate): on the null space N of
    A_1 the gain does nothing, so (i) :math:`N^T A_0 N` must be PSD by itself (otherwise no gain
    stabilizes: inf), (ii) a direction z of N with :math:`z^T A_0 z = 0` is neutral if
    :math:`A_0 z = 0` too (it is reported, not tested), and destabilizes every gain if A_0 couples
    it to the range of A_1, and (iii) on the rest the Schur complement of the positive part P of
    :math:`N^T A_0 N`,

    .. math:: S_0 = V^T A_0 V - V^T A_0 P (P^T A_0 P)^{-1} P^T A_0 V,

    must satisfy :math:`S_0 + k\Lambda \succeq 0` (V, Λ: the range and eigenvalues of A_1), so k is
    the largest eigenvalue of :math:`-\Lambda^{-1/2} S_0 \Lambda^{-1/2}` (0 if negative). A_1's
    null space is its eigenvalues below 1e-12 × its largest.
    """
    m = A0.shape[0]
    delta = tol * scale
    w1, U1 = np.linalg.eigh(A1)
    top = float(w1[-1]) if m else 0.0
    pos = w1 > 1e-12 * top if top > 0.0 else np.zeros(m, dtype=bool)
    V, lam1, N = U1[:, pos], w1[pos], U1[:, ~pos]
    neutral = np.zeros((m, 0))
    P = np.zeros((m, 0))
    e_p = np.zeros(0)
    if N.shape[1]:
        e, E = np.linalg.eigh(N.T @ A0 @ N)
        zero = np.abs(e) <= delta
        Z = N @ E[:, zero]
        coupling = np.abs(V.T @ A0 @ Z).max(axis=0, initial=0.0)
        neutral = Z[:, coupling <= delta]
        if e[0] < -delta:
            return PencilBound(np.inf, neutral, N @ E[:, 0])
        if np.any(coupling > delta):
            return PencilBound(np.inf, neutral, Z[:, int(np.argmax(coupling))])
        positive = e > delta
        P, e_p = N @ E[:, positive], e[positive]
    if V.shape[1] == 0:
        return PencilBound(0.0, neutral, np.zeros(m))
    AV = A0 @ V
    S0 = V.T @ AV
    if P.shape[1]:
        PAV = P.T @ AV
        S0 = S0 - PAV.T @ (PAV / e_p[:, None])
    root = np.sqrt(lam1)
    lam, Y = np.linalg.eigh(-S0 / np.outer(root, root))
    if lam[-1] <= 0.0:
        return PencilBound(0.0, neutral, np.zeros(m))
    y = Y[:, -1] / root
    critical = V @ y
    if P.shape[1]:
        critical = critical - P @ ((P.T @ A0 @ critical) / e_p)
    return PencilBound(float(lam[-1]), neutral, critical / np.linalg.norm(critical))


def twist_name(twist: FloatArray, tol: float = 1e-9) -> str:
    r"""A readable name of a small object displacement q = (Δx [m], θ [rad]) (6,): "rotation about
    axis u through p" (the point of the axis nearest O, :math:`p = \theta\times\Delta x/|\theta|^2`,
    plus the pitch when the motion is a screw) or "translation along u".
    """
    v, w = twist[:3], twist[3:]
    wn = float(np.linalg.norm(w))
    if wn <= tol * max(float(np.linalg.norm(v)), 1e-300):
        u = v / max(float(np.linalg.norm(v)), 1e-300)
        text = f"translation along ({u[0]:+.3f}, {u[1]:+.3f}, {u[2]:+.3f})"
        return text.replace("-0.000", "+0.000")
    u = w / wn
    p = np.cross(w, v) / wn**2 + 0.0
    text = (
        f"rotation about axis ({u[0]:+.3f}, {u[1]:+.3f}, {u[2]:+.3f}) through "
        f"({p[0]:+.4f}, {p[1]:+.4f}, {p[2]:+.4f}) m"
    )
    pitch = float(w @ v) / wn**2
    if abs(pitch) > 1e-9:
        text += f", pitch {pitch:+.4g} m/rad"
    return text.replace("-0.000", "+0.000")


@dataclass(frozen=True)
class LowerBound:
    r"""The Liapunov lower bound of a grasp (:func:`stabilizing_gain`).

    Attributes
    ----------
    gain
        Least stabilizing k_p [N/m]: 0 if the forces are already stable, inf if no gain
        stabilizes some direction (``critical``).
    center
        ρ_s (3,) [m] (eq. 66; for matrices the point about which Σ W_i (ρ_i − ρ_s) = 0).
    neutral
        (k, 6) object displacements q = (Δx, θ) that no gain stiffens and no force loads (e.g. the
        rotation about the line of two point contacts), each scaled to |(Δx/R, θ)| = 1 with R the
        grasp's reach; they are left out of the test.
    neutral_names
        Their names (:func:`twist_name`).
    critical
        (6,) the displacement that sets the bound (becomes stable last), or the one unstable for
        every gain when ``gain`` is inf; zero when the forces are already stable; None when it is
        left to :func:`critical_rotation` (the scalar-weight hot path).
    """

    gain: float
    center: FloatArray
    neutral: FloatArray
    neutral_names: tuple[str, ...]
    critical: FloatArray | None


def _rotations_about(center: FloatArray, axes: FloatArray) -> FloatArray:
    """Twists (k, 6) of rotations about the axes (3, k) through ``center``: (ρ_s × u, u)."""
    u = axes.T
    return np.concatenate([np.cross(center, u), u], axis=1)


def named_lower_bound(
    gain: float, center: FloatArray, neutral: FloatArray, critical: FloatArray, reach: float
) -> LowerBound:
    """The :class:`LowerBound` of the neutral twists (k, 6), sign-canonical, scaled to
    |(Δx/R, θ)| = 1 and named (:func:`twist_name`).
    """
    crit = np.asarray(critical, np.float64)
    if crit.any():
        crit = _canonical(crit[None, :])[0]
    if neutral.shape[0] == 0:
        return LowerBound(gain, center, _NO_TWISTS, (), crit)
    scale = np.array([reach] * 3 + [1.0] * 3)
    rows = _canonical(
        neutral / np.maximum(np.linalg.norm(neutral / scale, axis=1), 1e-300)[:, None]
    )
    return LowerBound(gain, center, rows, tuple(twist_name(q) for q in rows), crit)


_NO_TWISTS = np.zeros((0, 6))
_NO_TWISTS.setflags(write=False)
_EZ = np.array([[0.0], [0.0], [1.0]])


def _canonical(twists: FloatArray) -> FloatArray:
    """Twists (k, 6) with the sign that makes the largest rotation component positive (the
    largest translation component for pure translations): eigenvectors have no sign of their own.
    """
    rot = np.abs(twists[:, 3:]).max(axis=1) > 1e-12 * np.abs(twists).max(axis=1, initial=0.0)
    part = np.where(rot[:, None], twists[:, 3:], twists[:, :3])
    j = np.argmax(np.abs(part), axis=1)
    sign = np.where(part[np.arange(len(part)), j] < 0.0, -1.0, 1.0)
    out: FloatArray = twists * sign[:, None] + 0.0
    return out


def centre_tensor(points: FloatArray, w: FloatArray, center: FloatArray) -> FloatArray:
    r"""C of eq. 65, :math:`\sum_i w_i\Omega(r_i)^T\Omega(r_i) = \sum_i w_i(|r_i|^2 I - r_ir_i^T)`,
    :math:`r_i = \rho_i - \rho_s` (the rotational block of C_6 about ρ_s, written out: the hot
    path of gain_bounds, 4× faster than grasp_stiffness).
    """
    r = points - center
    wr = w[:, None] * r
    C: FloatArray = _EYE3 * float((wr * r).sum()) - r.T @ wr
    return C


_EYE3 = np.eye(3)


def critical_rotation(
    points: FloatArray, sym_k: FloatArray, w: FloatArray, gain: float, center: FloatArray
) -> FloatArray:
    r"""The displacement (6,) that sets the scalar-weight bound: the rotation about an axis through
    ρ_s along the least eigenvector of :math:`\operatorname{sym}K + k_p C` at the bound (singular
    there); zero when the forces are already stable (gain 0).
    """
    if gain == 0.0 or not np.isfinite(gain):
        return np.zeros(6)
    _, V = np.linalg.eigh(sym_k + gain * centre_tensor(points, w, center))
    u = V[:, 0]
    return _canonical(np.concatenate([np.cross(center, u), u])[None, :])[0]


def centre_lower_bound(top: float, center: FloatArray) -> LowerBound:
    r"""The :class:`LowerBound` of scalar weights in space (eq. 65): k_p = max(0, λ_max) for the
    largest root λ_max of :math:`\det(-\operatorname{sym}K - \lambda C) = 0`, about the
    stiffness centre ρ_s; no neutral twists (C is definite), and the critical direction is found
    on first access (:attr:`GainBounds.lower_direction <handctrl.GainBounds.lower_direction>`).
    """
    return LowerBound(max(0.0, top), center, _NO_TWISTS, (), None)


def stabilizing_gain(
    points: FloatArray, sym_k: FloatArray, w: FloatArray, planar: bool, L0: float, scale: float
) -> LowerBound:
    r"""The least stabilizing gain k_p [N/m] (eq. 65), the stiffness centre ρ_s (3,) [m] and the
    neutral directions, for weights ``w`` (n,) or (n, 3, 3) (see :func:`least_stabilizing_gain`).

    ``scale`` is σ = Σ|ρ_i||f_i| [N·m], the scale of the tolerance 1e-9 σ of the verdicts. The
    contacts may be collinear (a two-finger pinch): the rotation about their common line is then
    neutral (no spring stiffens it and, when the forces do not load it, it is reported by name)
    or unstable for every gain (when the forces make it so: :func:`least_psd_gain`).
    """
    reach = max(float(np.sqrt((points * points).sum(axis=1).max())), 1e-12)
    zero6 = np.zeros(6)
    if w.ndim == 1:
        rho_s = weighted_center(points, w)
        if planar:
            r = points - rho_s
            L1 = float(w @ np.einsum("ij,ij->i", r, r))
            if L1 > 1e-24 * reach**2 * float(w.sum()):
                gain = max(0.0, -L0 / L1)
                crit = zero6 if gain == 0.0 else _rotations_about(rho_s, _EZ)[0]
                return named_lower_bound(gain, rho_s, _NO_TWISTS, crit, reach)
            z = _rotations_about(rho_s, _EZ)
            if L0 < -1e-9 * scale:  # all contacts at one point: only the forces' own L
                return named_lower_bound(np.inf, rho_s, _NO_TWISTS, z[0], reach)
            return named_lower_bound(0.0, rho_s, z, zero6, reach)
        C = centre_tensor(points, w, rho_s)
        try:
            gain = largest_generalized_eigenvalue(-sym_k, C, "stiffness-centre")
            return centre_lower_bound(gain, rho_s)
        except GraspError:  # collinear contacts: C is singular along their line
            pb = least_psd_gain(sym_k, C, scale)
        crit = _rotations_about(rho_s, pb.critical[:, None])[0]
        return named_lower_bound(pb.gain, rho_s, _rotations_about(rho_s, pb.neutral), crit, reach)
    # matrix weights: the 6×6 object stiffness diag(0, sym K) + k_p C_6, in the coordinates
    # (Δx/R, θ) so that every entry is in N·m
    C6 = grasp_stiffness(points, w)
    D = np.zeros((6, 6))
    D[3:, 3:] = sym_k
    idx = [0, 1, 5] if planar else list(range(6))  # planar: x, y translation + z rotation
    K_sum = np.einsum("iab->ab", w)
    rho_s = (
        np.linalg.solve(K_sum, np.einsum("iab,ib->a", w, points))
        if np.linalg.matrix_rank(K_sum) == 3
        else (points.mean(axis=0))
    )
    s = np.array([reach] * 3 + [1.0] * 3)[idx]
    sub = np.ix_(idx, idx)
    pb = least_psd_gain(D[sub], s[:, None] * C6[sub] * s, scale)
    full = np.zeros((6, pb.neutral.shape[1]))
    full[idx] = pb.neutral * s[:, None]
    crit = np.zeros(6)
    crit[idx] = pb.critical * s
    return named_lower_bound(pb.gain, rho_s, full.T, crit, reach)


def least_stabilizing_gain(
    points: FloatArray, sym_k: FloatArray, w: FloatArray, planar: bool, L0: float
) -> tuple[float, FloatArray]:
    r"""The least stabilizing gain k_p [N/m] (eq. 65) and the stiffness centre ρ_s (3,) [m].

    Parameters
    ----------
    points
        ρ_i (n, 3) [m].
    sym_k
        sym K (3, 3) of the planned forces [N·m].
    w
        Stiffness weights (n,) (ρ_s of eq. 66) or matrices (n, 3, 3) (ρ_s the point about which
        :math:`\sum_i W_i (\rho_i - \rho_s) = 0`; the mean of the points if Σ W_i is singular).
    planar
        The in-plane problem: :math:`-L_0/L_1`; for matrices the x, y, θ_z block of the 6×6.
    L0
        L of the planned forces (eq. 10) [N·m] (planar only).

    Returns
    -------
    gain, center
        k_p [N/m] — inf when no gain stabilizes (e.g. collinear contacts whose forces make the
        rotation about their line unstable; the neutral directions are in
        :func:`stabilizing_gain`) — and ρ_s (3,) [m].
    """
    scale = float(np.abs(sym_k).max()) + 1e-300
    lb = stabilizing_gain(points, sym_k, w, planar, L0, scale)
    return lb.gain, lb.center


def modified_forces_report(
    points: FloatArray, forces: FloatArray, kp: FloatArray, planar: bool
) -> StabilityReport:
    r"""The L-S-V report (eqs. 10–18) of the modified forces :math:`f_i + k_{pi}(\rho_i - \rho_s)`
    (eq. 68) for finger stiffnesses ``kp`` (n,) > 0 [N/m]: stable iff these springs stabilize the
    grasp (eq. 67), the independent cross-check of :func:`least_stabilizing_gain`.
    """
    return stability_report(points, modified_forces(points, forces, kp), planar=planar)


def relaxed_rotation_report(
    points: FloatArray,
    forces: FloatArray,
    K6: FloatArray,
    planar: bool,
    wrench: FloatArray | None = None,
) -> StabilityReport:
    r"""The L-S-V report (eqs. 10–18) of the rotational stiffness of an object stiffness K6 (6, 6)
    with the translations relaxed: :math:`K_\theta = K_{\theta\theta} - K_{\theta x}K_{xx}^+K_{x\theta}`
    (Schur complement of sym K6; planar: x, y and the rotation about z).

    It is wrapped as the report of a moment matrix :math:`M' = L'I - K_\theta` plus the skew part of
    the planned :math:`M = \sum \rho_i f_i^T` (so the equilibrium residual is that of the planned
    forces), :math:`L' = \operatorname{tr}K_\theta/2` (planar: :math:`L' = K_\theta`): the
    independent L-S-V check of a 6×6 bound (for scalar weights it is the report of the modified
    forces, eq. 68). A translation that no spring restrains (singular :math:`K_{xx}`) is neutral and
    left out by the pseudo-inverse.
    """
    S = 0.5 * (K6 + K6.T)
    t, r = ([0, 1], [5]) if planar else ([0, 1, 2], [3, 4, 5])
    Ktt, Ktr, Krr = S[np.ix_(t, t)], S[np.ix_(t, r)], S[np.ix_(r, r)]
    K_rot = Krr - Ktr.T @ np.linalg.pinv(Ktt, rcond=1e-12, hermitian=True) @ Ktr
    M = points.T @ forces
    skew_part = 0.5 * (M - M.T)
    if planar:
        s = float(K_rot[0, 0])
        M_eff = skew_part + np.diag([0.5 * s, 0.5 * s, 0.0])
    else:
        L = 0.5 * float(np.trace(K_rot))
        M_eff = skew_part + L * np.eye(3) - K_rot
    return stability_report(points, forces, planar=planar, M=M_eff, wrench=wrench)
