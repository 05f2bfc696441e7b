r"""Fingertip pads on a curved object: the contact description of the rolling and soft contact
models, and the first-order kinematics of rolling without slipping (Montana 1988).

**What a pad is.** Finger i ends in a rigid sphere of radius :math:`r_i \ge 0` (0: a point
fingertip) touching the object at :math:`\rho_i` with the inward normal :math:`n_i`; its centre
is :math:`c_i = \rho_i - r_i n_i`. The finger drives a *control point* :math:`x_i` fixed to the pad
(its centre, its material point at the nominal contact, or any offset :math:`s_i = x_i - c_i`); the
arm from the contact to it is :math:`a_i = x_i - \rho_i = s_i - r_i n_i`. The object's surface has,
at the contact, principal curvatures :math:`\kappa_{i1}, \kappa_{i2}` (> 0 convex, < 0 concave, 0
flat, +inf at a vertex or a ridge; :meth:`~handctrl.shapes.Shape.curvature`) along the principal
directions :math:`d_{i1}, d_{i2}`; the shape operator is :math:`\kappa_i = \sum_j \kappa_{ij}
d_{ij}d_{ij}^T` (:math:`dn = -\kappa\,d\rho` for the inward normal).

**Rolling (Montana's contact equations, first order).** The object moves by q = (Δx, θ) (a
translation of O and a small rotation), pad i by the small rotation :math:`\varphi_i`. No slip: the
material points of pad and object at the contact have the same velocity, so the relative motion is
a rotation :math:`\varphi_i - \theta` about the contact point, and the pad centre stays on the
offset surface :math:`\rho - r n` of the object: :math:`(I + r\kappa)\,\delta\rho = r(\theta -
\varphi)\times n`. The contact point moves **on the object** by

.. math:: \delta\rho_i = B_i\,\Omega(n_i)(\varphi_i - \theta),\qquad
   B_i = r_i (I + r_i\kappa_i)^{-1} = \sum_j \frac{r_i}{1 + r_i\kappa_{ij}} d_{ij}d_{ij}^T
   \quad\text{(tangent, 0 along } n_i)

(Montana 1988, with the relative curvature :math:`\kappa_o + \kappa_f`, :math:`\kappa_f = I/r`
for the sphere: :math:`B = (\kappa_o + \kappa_f)^{-1}`), and in space the contact point and the
normal move by

.. math:: \delta p_i = \Delta x + \theta\times\rho_i + \delta\rho_i,\qquad
   \delta n_i = \theta\times n_i - \kappa_i\,\delta\rho_i,

while the control point, a point of the pad, moves by :math:`\delta x_i = \Delta x +
\theta\times\rho_i + \varphi_i\times a_i`. Spin (:math:`\varphi - \theta \parallel n`) does not move
the contact. :math:`\kappa_i B_i = \sum_j \frac{r_i\kappa_{ij}}{1 + r_i\kappa_{ij}} d_{ij}d_{ij}^T`
stays finite at a ridge (→ the projector onto that direction); a pad fits the surface only if
:math:`1 + r_i\kappa_{ij} > 0` (it is smaller than every concave radius of curvature). For
r = 0 the contact point is fixed to both bodies (:math:`B = \kappa B = 0`).

:class:`Pads` holds this description; :func:`contact_kinematics` turns it into the arrays of the
stiffness model (:mod:`handctrl.gains.rolling`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_float_array, as_per_contact, read_only
from handctrl.errors import GraspError
from handctrl.theory.spatial import skew, tangents

__all__ = ["CONTROL_POINTS", "ContactKinematics", "Pads", "contact_kinematics", "shape_operator"]

#: The named control points of a pad: its centre, or its material point at the nominal contact.
CONTROL_POINTS = ("centre", "contact")


def shape_operator(curvature: FloatArray, directions: FloatArray) -> FloatArray:
    r""":math:`\kappa = \sum_j \kappa_j d_j d_j^T` (..., 3, 3) from principal curvatures (..., 2)
    [1/m] and unit directions (..., 2, 3) (finite curvatures only; no checks).
    """
    out: FloatArray = np.einsum("...j,...ja,...jb->...ab", curvature, directions, directions)
    return out


@dataclass(frozen=True, eq=False)
class Pads:
    r"""The fingertip pads of a grasp for ``contact_model="rolling"`` or ``"soft"`` of
    :func:`~handctrl.gain_bounds` (module doc; validated against the grasp there).

    Parameters
    ----------
    radius
        Pad radii r_i [m] (>= 0), a scalar or (n,); 0 is a point fingertip. The robots/ registry
        gives 12 mm for the Allegro.
    curvature
        Principal curvatures κ_i1, κ_i2 of the **object's** surface at the contacts [1/m], (n, 2)
        (> 0 convex; +inf at an edge or vertex), e.g. from
        :meth:`~handctrl.shapes.Shape.curvature`; ``None``: flat (a box face). Not used by
        ``"soft"`` (point contacts).
    directions
        The principal directions (n, 2, 3), unit, tangent to the surface; ``None`` with a
        ``None`` curvature.
    control
        The point each finger drives, fixed to its pad: ``"centre"`` (the pad centre, what
        handctrl's controller drives by default), ``"contact"`` (the pad's material point at the
        nominal contact, :func:`~handctrl.hand.contact_point_hand`) or offsets s_i (n, 3) [m] of
        the point from the pad centre.
    base_stiffness
        The part of the fingertip stiffness at the control point that does **not** scale with
        k_p, (n, 6, 6) [N/m, N/rad; N, N·m/rad], symmetric PSD (e.g. the null-space and the
        loaded-finger geometric terms); the finger law is :math:`K_i = k_p W_i + K_{0,i}` with
        the gain-scaled W_i the ``weights`` of :func:`~handctrl.gain_bounds`. ``None``: zero.
    torsional_friction
        γ_i [m] (>= 0), a scalar or (n,): a soft contact with torsional friction
        :math:`|\tau_i| \le \gamma_i f_{n,i}` (the pad cannot spin on the object: its spin is
        locked, the torsion it transmits is checked against the limit). ``None``: hard contacts
        (free spin), the default of ``"rolling"``; ``"soft"`` needs it.
    spin_stiffness
        k_t,i [N·m/rad] (>= 0, finite), a scalar or (n,): the contact patch resists the pad's
        spin on the object elastically, with the torsion :math:`\tau_i = k_{t,i}\,n_i\cdot
        (\varphi_i - \theta)` on the object (and its opposite on the pad) — a compliant pad, or
        a torsional contact constraint of finite stiffness. ``None`` (the default): free spin
        (0). Large values approach a locked spin (``torsional_friction``, which cannot be combined
        with fingers that have rigid directions); the two cannot both be given. With rigid
        finger directions a stiff spring holds some object motions rigidly too: the object's
        stiffness (the lower bound) converges as k_t grows, but the contact forces' rates along
        those motions grow with k_t, so the contact-stability (upper) bound falls toward 0 — read
        a large k_t as the lower bound's limit, not as an upper bound.
    constraints
        The wrenches each finger holds **rigidly** at its control point: per finger a (6, c_i)
        array (c_i <= 3; [force; moment] columns, the grasp's frame), or one (n, 6, c) array;
        ``None``: none. A finger with fewer than six joints cannot move its control point along
        :math:`J_i^T w = 0` (the ``constraints`` of
        :func:`~handctrl.hand.fingertip_compliance`: two for the Allegro's four-joint fingers);
        there its stiffness is infinite, not the zero of the pseudo-inverse ``K_i``. The model
        then keeps the control frame's displacement on the finger's motions,
        :math:`N_i^T\mathcal G_i z = 0`, which fixes c_i of the pad's three rotations in terms
        of the object's motion (:mod:`handctrl.gains.rolling`, step 8), and the contact force
        includes the reaction :math:`N_i\lambda_i`.
    """

    radius: Any
    curvature: Any = None
    directions: Any = None
    control: Any = "centre"
    base_stiffness: Any = None
    torsional_friction: Any = None
    constraints: Any = None
    spin_stiffness: Any = None


@dataclass(frozen=True, eq=False)
class ContactKinematics:
    r"""The validated pads of a grasp and the first-order maps of rolling (module doc), (n, ...).

    Attributes
    ----------
    radius
        r_i (n,) [m].
    B, kappa_b
        :math:`B_i = r_i(I + r_i\kappa_i)^{-1}` and :math:`\kappa_i B_i` (n, 3, 3) [m], [1].
    arm
        :math:`a_i = x_i - \rho_i` (n, 3) [m]: from the contact to the control point.
    offset
        :math:`s_i = x_i - c_i` (n, 3) [m]: from the pad centre to the control point.
    base_stiffness
        :math:`K_{0,i}` (n, 6, 6).
    gamma
        γ_i (n,) [m] of soft contacts, or None (hard contacts).
    tangent_basis
        (n, 3, 2) tangents [t1 t2] of the normals (the soft contacts' rolling coordinates).
    control
        The control point as given (a name, or "offsets").
    constraints
        Per finger the (6, c_i) orthonormal basis of the wrenches it holds rigidly (c_i = 0:
        a (6, 0) array), or None (no finger has any).
    spin_stiffness
        k_t,i (n,) [N·m/rad] of contacts that resist the relative spin elastically, or None.
    """

    radius: FloatArray
    B: FloatArray
    kappa_b: FloatArray
    arm: FloatArray
    offset: FloatArray
    base_stiffness: FloatArray
    gamma: FloatArray | None
    tangent_basis: FloatArray
    control: str
    constraints: tuple[FloatArray, ...] | None = None
    spin_stiffness: FloatArray | None = None

    @property
    def soft(self) -> bool:
        """Whether the contacts are soft (spin locked, torsional friction)."""
        return self.gamma is not None


def _principal(
    pads: Pads, normals: FloatArray, n: int, point_contacts: bool
) -> tuple[FloatArray, FloatArray]:
    """(κ (n, 2), d (n, 2, 3)) checked: unit tangent orthogonal directions, κ > −inf."""
    if point_contacts or (pads.curvature is None and pads.directions is None):
        t1, t2 = tangents(normals)
        return np.zeros((n, 2)), np.stack([t1, t2], axis=1)
    if pads.curvature is None or pads.directions is None:
        raise GraspError(
            "pads",
            "both curvature and directions, or neither",
            "only one of them",
        )
    kap = np.asarray(as_real(pads.curvature, "pads.curvature"), dtype=np.float64)
    if kap.shape != (n, 2):
        raise GraspError("pads.curvature", f"shape ({n}, 2)", f"shape {kap.shape}")
    if np.any(np.isnan(kap)) or np.any(kap == -np.inf):
        raise GraspError("pads.curvature", "real curvatures (+inf at a ridge)", "nan or -inf")
    d = as_float_array("pads.directions", pads.directions)
    if d.shape != (n, 2, 3):
        raise GraspError("pads.directions", f"shape ({n}, 2, 3)", f"shape {d.shape}")
    gram = np.einsum("nja,nka->njk", d, d)
    tang = np.abs(np.einsum("nja,na->nj", d, normals)).max()
    if np.abs(gram - np.eye(2)).max() > 1e-6 or tang > 1e-6:
        raise GraspError(
            "pads.directions",
            "two orthonormal directions tangent to the surface (orthogonal to the normal)",
            f"|DᵀD − I| = {np.abs(gram - np.eye(2)).max():.3g}, |d·n| = {tang:.3g}",
        )
    return kap, d


def as_real(value: Any, name: str) -> np.ndarray:
    """Real numbers, +inf allowed (principal curvatures at a ridge)."""
    from handctrl._validation import as_real_array

    return as_real_array(name, value)


def _control(
    control: Any, radius: FloatArray, normals: FloatArray, n: int
) -> tuple[FloatArray, str]:
    """The offsets s_i (n, 3) of the control points from the pad centres, and their name."""
    if isinstance(control, str):
        if control not in CONTROL_POINTS:
            raise GraspError(
                "pads.control",
                "'centre', 'contact' or (n, 3) offsets from the pad centres [m]",
                repr(control),
            )
        s = np.zeros((n, 3)) if control == "centre" else radius[:, None] * normals
        return s, control
    s = as_float_array("pads.control", control)
    if s.shape != (n, 3):
        raise GraspError("pads.control", f"shape ({n}, 3) or a name", f"shape {s.shape}")
    return s, "offsets"


def _base(value: Any, n: int) -> FloatArray:
    """K_0 (n, 6, 6), symmetric PSD (zero for None)."""
    if value is None:
        return np.zeros((n, 6, 6))
    K0 = as_float_array("pads.base_stiffness", value)
    if K0.shape == (6, 6):
        K0 = np.broadcast_to(K0, (n, 6, 6))
    if K0.shape != (n, 6, 6):
        raise GraspError("pads.base_stiffness", f"shape (6, 6) or ({n}, 6, 6)", f"shape {K0.shape}")
    check_stiffness6("pads.base_stiffness", K0)
    return np.array(K0)


def _constraints(value: Any, n: int) -> tuple[FloatArray, ...] | None:
    """Per finger an orthonormal (6, c_i) basis of its rigid wrenches (None: no finger has any)."""
    if value is None:
        return None
    if isinstance(value, np.ndarray) or not isinstance(value, (list, tuple)):
        arr = as_float_array("pads.constraints", value)
        if arr.ndim != 3 or arr.shape[:2] != (n, 6):
            raise GraspError(
                "pads.constraints", f"({n}, 6, c) or {n} arrays (6, c_i)", f"shape {arr.shape}"
            )
        value = list(arr)
    if len(value) != n:
        raise GraspError(
            "pads.constraints", f"{n} arrays (6, c_i), one per finger", f"{len(value)}"
        )
    out = []
    for i, v in enumerate(value):
        N = as_float_array(f"pads.constraints[{i}]", v)
        if N.ndim != 2 or N.shape[0] != 6 or N.shape[1] > 3:
            raise GraspError(f"pads.constraints[{i}]", "shape (6, c) with c <= 3", f"{N.shape}")
        if N.shape[1]:
            U, sv, _ = np.linalg.svd(N, full_matrices=False)
            if sv[-1] <= 1e-9 * sv[0]:
                raise GraspError(
                    f"pads.constraints[{i}]", "linearly independent wrenches", "dependent ones"
                )
            N = U
        out.append(read_only(np.array(N)))
    return tuple(out) if any(N.shape[1] for N in out) else None


def check_stiffness6(name: str, K: FloatArray) -> None:
    """GraspError unless every (6, 6) matrix of ``K`` (n, 6, 6) is symmetric PSD."""
    scale = 1.0 + float(np.abs(K).max())
    if not np.allclose(K, np.swapaxes(K, 1, 2), atol=1e-9 * scale):
        raise GraspError(name, "symmetric (6, 6) matrices", "a non-symmetric matrix")
    floor = float(np.linalg.eigvalsh(0.5 * (K + np.swapaxes(K, 1, 2)))[:, 0].min())
    if floor < -1e-9 * scale:
        raise GraspError(
            name, "positive semi-definite (6, 6) matrices", f"least eigenvalue {floor:.3g}"
        )


def contact_kinematics(
    pads: Any, normals: FloatArray, n: int, *, point_contacts: bool = False
) -> ContactKinematics:
    r"""Validate ``pads`` (:class:`Pads`) for a grasp of n contacts with inward ``normals`` (n, 3)
    and return the :class:`ContactKinematics`. ``point_contacts`` (the soft model): radius 0 and
    no curvature, whatever the pads say; the control point is then the contact.
    """
    if not isinstance(pads, Pads):
        raise GraspError("pads", "a handctrl.gains.Pads", type(pads).__name__)
    r = np.zeros(n) if point_contacts else as_per_contact("pads.radius", pads.radius, n)
    kap, d = _principal(pads, normals, n, point_contacts)
    grow = 1.0 + r[:, None] * kap  # 1 + r κ_j (inf at a ridge)
    if np.any(grow <= 1e-9):
        i = int(np.argwhere(grow <= 1e-9)[0][0])
        raise GraspError(
            "pads.radius",
            "pads that fit the surface (1 + r κ > 0: r below every concave radius of curvature)",
            f"r = {r[i]:.3g} m at contact {i} with curvature {kap[i].min():.3g} 1/m",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        b = np.where(np.isinf(grow), 0.0, r[:, None] / grow)  # r / (1 + r κ)
        kb = np.where(np.isinf(kap), 1.0, np.where(r[:, None] > 0, kap * b, 0.0))
    B = np.einsum("nj,nja,njb->nab", b, d, d)
    kB = np.einsum("nj,nja,njb->nab", kb, d, d)
    s, name = (
        (np.zeros((n, 3)), "contact") if point_contacts else _control(pads.control, r, normals, n)
    )
    gamma = (
        None
        if pads.torsional_friction is None
        else as_per_contact("pads.torsional_friction", pads.torsional_friction, n)
    )
    if point_contacts and gamma is None:
        raise GraspError(
            "pads.torsional_friction",
            "γ_i >= 0 [m] for soft contacts (|τ_i| <= γ_i f_n,i)",
            "None",
        )
    spin = None
    if pads.spin_stiffness is not None and not point_contacts:
        if gamma is not None:
            raise GraspError(
                "pads.spin_stiffness",
                "either spin_stiffness (an elastic patch) or torsional_friction (a locked spin)",
                "both",
            )
        spin = as_per_contact("pads.spin_stiffness", pads.spin_stiffness, n)
    t1, t2 = tangents(normals)
    return ContactKinematics(
        radius=read_only(r),
        B=read_only(B),
        kappa_b=read_only(kB),
        arm=read_only(s - r[:, None] * normals),
        offset=read_only(s),
        base_stiffness=read_only(_base(pads.base_stiffness, n)),
        gamma=None if gamma is None else read_only(gamma),
        tangent_basis=read_only(np.stack([t1, t2], axis=2)),
        control=name,
        constraints=_constraints(pads.constraints, n),
        spin_stiffness=None if spin is None or not np.any(spin) else read_only(spin),
    )


def rolling_maps(
    kin: ContactKinematics, normals: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    r"""The first-order maps of the contact point and the normal (module doc), per contact:
    :math:`\delta\rho = D_q q + D_\varphi\varphi` and :math:`\delta n = N_q q + N_\varphi\varphi`,
    returned as (D_q (n, 3, 6), D_φ (n, 3, 3), N_q (n, 3, 6), N_φ (n, 3, 3)).
    """
    On = skew(normals)
    BOn = kin.B @ On
    kBOn = kin.kappa_b @ On
    n_c = normals.shape[0]
    Dq = np.zeros((n_c, 3, 6))
    Dq[:, :, 3:] = -BOn
    Nq = np.zeros((n_c, 3, 6))
    Nq[:, :, 3:] = -On + kBOn
    return Dq, BOn, Nq, -kBOn
