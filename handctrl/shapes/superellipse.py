r"""The superellipse of the paper's §5: the curve (47), the solids with that cross-section, and the
symmetric four-finger placement (eqs. 48–52).

The cross-section is the generalized ellipse

.. math:: (|x|/a)^m + (|y|/b)^m \le 1 \qquad (47)

convex for m ≥ 1, concave (with cusps on the axes) for m < 1, e.g. the astroid m = 2/3. This
module is the one home of its geometry: the closed-form area and second moments
(:func:`superellipse_area`, :func:`superellipse_second_moments`, by Dirichlet's integral), the
Minkowski gauge (:func:`superellipse_gauge`) and normal of the curve, and
:class:`ExtrudedSuperellipse`, what every solid with that cross-section extruded along z shares
(volume, inertia, side-wall normals, level-set signed distance, mesh).

:class:`SuperEllipse` is the paper's planar object, a thin plate of that kind in the xy plane;
:meth:`SuperEllipse.contacts` places four fingers symmetrically at the grasping angle ψ: the
points ρ_i (eq. 48), the inward normals n_i and λ(ψ) (eqs. 49–50), the tangents τ_i (eq. 51)
and the forces :math:`f_i = f_n n_i + f_t \tau_i` (eq. 52), returned as a
:class:`SuperEllipseContacts`. :attr:`SuperEllipse.critical_angle` is the angle of eq. 55. The
generalized cylinder is :class:`~handctrl.shapes.Cylinder` (:mod:`handctrl.shapes.cylinder`).
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.special import gammaln

from handctrl._validation import FloatArray, as_direction, as_scalar, as_vectors, read_only
from handctrl.errors import GraspError
from handctrl.shapes.base import Shape, SurfaceCurvature

if TYPE_CHECKING:
    from handctrl.planning.grasp import Grasp

__all__ = [
    "ExtrudedSuperellipse",
    "SuperEllipse",
    "SuperEllipseContacts",
    "superellipse_area",
    "superellipse_curvature",
    "superellipse_gauge",
    "superellipse_point",
    "superellipse_second_moments",
]


# -- the curve (47) ------------------------------------------------------------------------------


#: The accepted exponents m of eq. 47: outside it the powers x^m and x^(1/m) of the normalised
#: coordinates under- or overflow (a subnormal m made the area inf − inf); the section is then
#: a thin cross (m → 0) or a rectangle to every digit (m → ∞: use Box).
M_RANGE = (0.05, 1000.0)


def _section(a: Any, b: Any, m: Any) -> tuple[float, float, float]:
    """The semi-axes a, b [m] (numbers > 0) and the exponent m of eq. 47 (in :data:`M_RANGE`),
    checked.
    """
    return (
        as_scalar("a", a, minimum=0.0, strict=True),
        as_scalar("b", b, minimum=0.0, strict=True),
        as_scalar("m", m, minimum=M_RANGE[0], maximum=M_RANGE[1]),
    )


def superellipse_area(a: float, b: float, m: float) -> float:
    r"""Area of :math:`(|x|/a)^m + (|y|/b)^m \le 1` (eq. 47) [m²].

    :math:`A = 4ab\,\Gamma(1+1/m)^2/\Gamma(1+2/m)` (π a b for m = 2, 2ab for m = 1).
    """
    a, b, m = _section(a, b, m)
    return float(4.0 * a * b * np.exp(2.0 * gammaln(1.0 + 1.0 / m) - gammaln(1.0 + 2.0 / m)))


def superellipse_second_moments(a: float, b: float, m: float) -> tuple[float, float]:
    r"""Area moments :math:`(\int x^2\,dA, \int y^2\,dA)` [m⁴] of the superellipse (eq. 47).

    By Dirichlet's integral, :math:`\int_{x,y\ge0,\ x^m+y^m\le1} x^p y^q = \Gamma(\tfrac{p+1}{m})
    \Gamma(\tfrac{q+1}{m}) / (m^2\,\Gamma(\tfrac{p+q+2}{m}+1))`, so
    :math:`\int x^2 dA = 4a^3b\,\Gamma(3/m)\Gamma(1/m)/(m^2\Gamma(1+4/m))` and symmetrically for y.
    """
    a, b, m = _section(a, b, m)
    k = 4.0 * np.exp(gammaln(3.0 / m) + gammaln(1.0 / m) - gammaln(1.0 + 4.0 / m)) / m**2
    return float(k * a**3 * b), float(k * a * b**3)


def superellipse_gauge(x: Any, y: Any, a: float, b: float, m: float) -> FloatArray:
    r"""The Minkowski gauge :math:`R = ((|x|/a)^m + (|y|/b)^m)^{1/m}` (R = 1 on the curve, eq. 47).

    Homogeneous of degree one, so the ray from O through (x, y) meets the curve at (x, y)/R;
    R < 1 inside, > 1 outside. ``x``, ``y`` broadcast; a, b, m > 0 are not checked. Computed as
    ``top * ((u/top)^m + (v/top)^m)^(1/m)`` to avoid overflow for large m.
    """
    u = np.abs(np.asarray(x, dtype=np.float64)) / a
    v = np.abs(np.asarray(y, dtype=np.float64)) / b
    top = np.maximum(u, v)
    safe = np.where(top > 0.0, top, 1.0)
    return np.asarray(top * ((u / safe) ** m + (v / safe) ** m) ** (1.0 / m))


def superellipse_point(
    c: FloatArray, s: FloatArray, a: float, b: float, m: float
) -> tuple[FloatArray, FloatArray]:
    r"""The point :math:`(a\,\mathrm{sgn}(c)|c|^{2/m},\ b\,\mathrm{sgn}(s)|s|^{2/m})` of the curve
    (47) at the parameter t with c = cos t, s = sin t (the grasping angle ψ of eq. 48 is that
    parameter); broadcasts, no checks. Returns (x, y).
    """
    e = 2.0 / m
    return a * np.sign(c) * np.abs(c) ** e, b * np.sign(s) * np.abs(s) ** e


def superellipse_curvature(x: Any, y: Any, a: float, b: float, m: float) -> FloatArray:
    r"""Curvature [1/m] of the curve (47) at the points (x, y) of the curve (broadcast), > 0 where
    it is convex (m > 1), < 0 where concave (m < 1), 0 on the flat sides of m = 1.

    From the implicit form :math:`g = u^m + v^m = 1`, u = |x|/a, v = |y|/b:
    :math:`\kappa = (g_{xx}g_y^2 + g_{yy}g_x^2)/|
    abla g|^3` with :math:`g_{xy} = 0`, which on the
    curve simplifies to

    .. math:: \kappa = rac{(m - 1)\,u^{m-2}v^{m-2}}{a^2b^2\,(u^{2m-2}/a^2 + v^{2m-2}/b^2)^{3/2}}

    (1/R for the circle m = 2, a = b = R; −2/(3a) at 45° on the astroid m = 2/3). On an axis
    (u or v = 0) it is 0 for m > 2 and +inf for 1 < m < 2 (a sharp tip: the curve's tips are
    ridges), and the corners of m = 1 are +inf; the cusps of m < 1 have no normal (callers check).
    """
    u = np.abs(np.asarray(x, dtype=np.float64)) / a
    v = np.abs(np.asarray(y, dtype=np.float64)) / b
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        num = (m - 1.0) * u ** (m - 2.0) * v ** (m - 2.0)
        den = (
            a * a * b * b * (u ** (2.0 * m - 2.0) / (a * a) + v ** (2.0 * m - 2.0) / (b * b)) ** 1.5
        )
        k = num / den
    tip = (u == 0.0) | (v == 0.0)
    if m == 1.0:
        out = np.where(tip, np.inf, 0.0)
    elif m > 2.0:
        out = np.where(tip, 0.0, k)
    elif m == 2.0:
        out = k
    else:
        out = np.where(tip, np.inf if m > 1.0 else np.nan, k)
    return np.asarray(out, dtype=np.float64)


def _section_gradient(x: FloatArray, y: FloatArray, a: float, b: float, m: float) -> FloatArray:
    r"""A positive multiple of :math:`\nabla((|x|/a)^m + (|y|/b)^m)`, (k, 2), finite everywhere.

    For m ≥ 1 the gradient divided by ``top^(m-1)``; for m < 1 (concave, cusps on the axes) the
    gradient multiplied by :math:`(uv)^{1-m}/\mathrm{top}^{1-m}`, which vanishes exactly at the
    cusps (a point on an axis), where no normal exists.
    """
    u, v = np.abs(x) / a, np.abs(y) / b
    top = np.maximum(u, v)
    safe = np.where(top > 0.0, top, 1.0)
    us, vs = u / safe, v / safe
    if m >= 1.0:
        gx, gy = us ** (m - 1.0) / a, vs ** (m - 1.0) / b
    else:
        gx, gy = vs ** (1.0 - m) / a, us ** (1.0 - m) / b
    return np.stack([np.sign(x) * gx, np.sign(y) * gy], axis=-1)


@dataclass(frozen=True, init=False)
class ExtrudedSuperellipse(Shape):
    r"""The geometry shared by the solids with the cross-section (47) extruded along z over
    :math:`|z| \le h/2` (:class:`SuperEllipse`, :class:`~handctrl.shapes.Cylinder`): the
    semi-axes ``a``, ``b`` [m] and the exponent ``m`` of eq. 47.
    """

    a: float
    b: float
    m: float

    @property
    @abstractmethod
    def _height(self) -> float:
        """Extent along z [m] (centred at O)."""

    def _set_section(self, a: Any, b: Any, m: Any) -> None:
        """Check and set the semi-axes and the exponent (eq. 47)."""
        for name, value in zip(("a", "b", "m"), _section(a, b, m), strict=True):
            object.__setattr__(self, name, value)

    @property
    def convex(self) -> bool:
        """Whether the cross-section is convex (m ≥ 1)."""
        return self.m >= 1.0

    @property
    def area(self) -> float:
        """Area of the cross-section [m²] (:func:`superellipse_area`)."""
        return superellipse_area(self.a, self.b, self.m)

    @property
    def volume(self) -> float:
        """Area × height [m³]."""
        return self.area * self._height

    @property
    def inertia(self) -> FloatArray:
        """From the area moments (:func:`superellipse_second_moments`) and the height [kg·m²]."""
        ixx, iyy = superellipse_second_moments(self.a, self.b, self.m)  # ∫x² dA, ∫y² dA
        h = self._height
        rho = self.density
        zz = self.area * h**3 / 12.0  # ∫∫∫ z² dV / ... per unit density
        return rho * np.diag([iyy * h + zz, ixx * h + zz, (ixx + iyy) * h])

    def _rim_normals(self, p: FloatArray) -> FloatArray:
        """Inward unit in-plane normals of the side wall at the xy positions of ``p``."""
        g = _section_gradient(p[:, 0], p[:, 1], self.a, self.b, self.m)
        norms = np.linalg.norm(g, axis=1)
        bad = np.flatnonzero(norms == 0.0)
        if bad.size:
            i = int(bad[0])
            where = "the axis" if np.all(p[i, :2] == 0.0) else "a cusp of the concave (m < 1) curve"
            raise GraspError(
                "points",
                "points with a defined normal",
                f"{p[i].tolist()}",
                detail=f"row {i} lies on {where}, where the side wall has no normal",
            )
        out = np.zeros_like(p)
        out[:, :2] = -g / norms[:, None]
        return out

    def _rim_curvature(self, p: FloatArray) -> SurfaceCurvature:
        """The side wall at the xy positions of ``p``: the curve's curvature along the in-plane
        tangent e_z × n, 0 along z (:func:`superellipse_curvature`, at the point of the curve on
        the ray from the axis).
        """
        n = self._rim_normals(p)
        R = superellipse_gauge(p[:, 0], p[:, 1], self.a, self.b, self.m)
        on = p[:, :2] / np.where(R > 0.0, R, 1.0)[:, None]
        kappa = superellipse_curvature(on[:, 0], on[:, 1], self.a, self.b, self.m)
        ez = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
        t = np.cross(ez, n)
        principal = np.stack([kappa, np.zeros_like(kappa)], axis=1)
        return SurfaceCurvature(n, principal, np.stack([t, np.array(ez)], axis=1))

    def _rim_distance(self, p: FloatArray) -> FloatArray:
        """Radial distance in the xy plane to the curve along the ray from the axis (< 0 inside)."""
        R = superellipse_gauge(p[:, 0], p[:, 1], self.a, self.b, self.m)
        r = np.hypot(p[:, 0], p[:, 1])
        safe = np.where(R > 0.0, R, 1.0)
        return np.where(R > 0.0, r * (R - 1.0) / safe, -min(self.a, self.b))

    def _side_point(self, d: FloatArray) -> tuple[FloatArray, FloatArray]:
        point = d / float(superellipse_gauge(d[0], d[1], self.a, self.b, self.m))
        try:
            normal = self._rim_normals(point[None, :])[0]
        except GraspError:
            raise GraspError(
                "direction",
                "a direction off the axes",
                str(d.tolist()),
                detail=f"the ray along {d.tolist()} meets a cusp of the concave (m < 1) "
                "curve, where the surface has no normal",
            ) from None
        return point, normal

    def signed_distance(self, points: Any) -> FloatArray:
        r"""A level set :math:`\max(d_{xy}, |z| - h/2)`: negative inside, zero on the surface.

        :math:`d_{xy}` is the distance in the xy plane from the point to the curve (47) along the
        ray from the z axis (on the axis itself, :math:`-\min(a, b)`). It is exact on the rays, not
        the Euclidean distance.
        """
        p = as_vectors("points", points)
        return np.maximum(self._rim_distance(p), np.abs(p[:, 2]) - 0.5 * self._height)

    def section(self, resolution: int = 64) -> FloatArray:
        r"""Points of the curve (47) counter-clockwise, shape (k, 2), k a multiple of 4.

        Parameterised by :math:`x = a\,\mathrm{sgn}(\cos t)|\cos t|^{2/m}`,
        :math:`y = b\,\mathrm{sgn}(\sin t)|\sin t|^{2/m}` (the tips t = 0, π/2, … are included).
        """
        k = 4 * max(int(np.ceil(int(resolution) / 4)), 2)
        t = 2.0 * np.pi * np.arange(k) / k
        c, s = np.cos(t), np.sin(t)
        c[np.abs(c) < 1e-15] = 0.0
        s[np.abs(s) < 1e-15] = 0.0
        return np.stack(superellipse_point(c, s, self.a, self.b, self.m), axis=-1)

    def mesh(self, resolution: int = 64) -> tuple[FloatArray, np.ndarray]:
        """The extruded cross-section: side wall, and caps as fans from the axis (star-shaped)."""
        ring = self.section(resolution)
        k = ring.shape[0]
        h = 0.5 * self._height
        bottom = np.column_stack([ring, np.full(k, -h)])
        top = np.column_stack([ring, np.full(k, h)])
        verts = np.vstack([bottom, top, [[0.0, 0.0, -h], [0.0, 0.0, h]]])
        j = np.arange(k)
        jn = (j + 1) % k
        cb, ct = 2 * k, 2 * k + 1
        side1 = np.column_stack([j, jn, k + jn])
        side2 = np.column_stack([j, k + jn, k + j])
        cap_top = np.column_stack([np.full(k, ct), k + j, k + jn])
        cap_bottom = np.column_stack([np.full(k, cb), jn, j])
        faces = np.vstack([side1, side2, cap_top, cap_bottom]).astype(np.int64)
        return verts, faces


# -- the planar plate of §5 and its placement ------------------------------------------------


@dataclass(frozen=True, eq=False)
class SuperEllipseContacts:
    r"""The symmetric four-finger placement on the superellipse at grasping angle ψ (§5).

    Attributes
    ----------
    psi
        Grasping angle ψ ∈ [0, π/2] [rad].
    points
        ρ_1..4 (eq. 48), shape (4, 3) [m]: ρ_1 = (a c^{2/m}, b s^{2/m}, 0), ρ_2 its mirror image
        about the y axis, ρ_3 = −ρ_1, ρ_4 = −ρ_2 (c = cos ψ, s = sin ψ).
    normals
        Inward unit normals n_1..4 (eqs. 49–50), (4, 3).
    tangents
        Unit tangents τ_1..4, (4, 3): τ_1 = (a c^{2/m} s², −b s^{2/m} c², 0)/λ (clockwise at
        point 1), τ_2 = (−a c^{2/m} s², −b s^{2/m} c², 0)/λ (τ_1 mirrored about the y axis),
        τ_3 = −τ_1, τ_4 = −τ_2 (the verified form of the garbled formulas after eq. 51).
    lam
        λ(ψ) of eq. 50 [m] (zero at ψ = 0 and π/2, where the placement degenerates to two points;
        the normals and tangents there are the one-sided limits ψ → 0⁺, π/2⁻).
    fn, ft
        Normal and tangential force magnitudes [N], or ``None`` if no forces were asked for.
    forces
        :math:`f_i = f_n n_i + f_t \tau_i` (eq. 52), (4, 3) [N], or ``None``. They are in
        equilibrium (Σ f_i = 0, Σ ρ_i × f_i = 0) for every f_n, f_t.
    """

    psi: float
    points: FloatArray
    normals: FloatArray
    tangents: FloatArray
    lam: float
    fn: float | None = None
    ft: float | None = None
    forces: FloatArray | None = None

    def grasp(self, mu: Any, **kwargs: Any) -> Grasp:
        """A :class:`~handctrl.Grasp` with these contacts (no external wrench unless given)."""
        from handctrl.planning.grasp import Grasp

        return Grasp(self.points, self.normals, mu, **kwargs)


def _placement(a: float, b: float, m: float, psi: float) -> tuple[FloatArray, ...]:
    """(points, normals, tangents, λ) of eqs. 48–51, robust at ψ = 0 and π/2."""
    c = min(max(np.cos(psi), 0.0), 1.0)
    s = min(max(np.sin(psi), 0.0), 1.0)
    if psi == 0.5 * np.pi:
        c = 0.0
    e2 = 2.0 / m
    lam = float(np.sqrt(a**2 * c ** (2 * e2) * s**4 + b**2 * s ** (2 * e2) * c**4))  # eq. 50
    # direction of the outward normal (b s^{2/m} c², a c^{2/m} s²), divided by (cs)^{2/m} for m ≥ 1
    # or by (cs)² for m < 1, so that it stays finite and non-zero at the end points
    e = 2.0 - e2
    v = np.array([b * c**e, a * s**e]) if e >= 0.0 else np.array([b * s**-e, a * c**-e])
    v /= np.linalg.norm(v)
    rho1 = np.array([*superellipse_point(c, s, a, b, m), 0.0])  # eq. 48
    n1 = np.array([-v[0], -v[1], 0.0])
    t1 = np.array([v[1], -v[0], 0.0])
    mirror = np.array([-1.0, 1.0, 1.0])
    points = np.array([rho1, mirror * rho1, -rho1, -mirror * rho1])
    normals = np.array([n1, mirror * n1, -n1, -mirror * n1])
    tangents = np.array([t1, mirror * t1, -t1, -mirror * t1])
    # + 0.0 turns the -0.0 of the mirrored zero components into +0.0
    return points + 0.0, normals + 0.0, tangents + 0.0, np.array(lam)


@dataclass(frozen=True, init=False)
class SuperEllipse(ExtrudedSuperellipse):
    r"""The paper's planar object: the generalized ellipse :math:`(x/a)^m + (y/b)^m = 1` (eq. 47).

    It lies in the xy plane (planar problems use ``planar=True``). Convex for m ≥ 1, concave (with
    cusps on the axes) for m < 1, e.g. the astroid m = 2/3; m = 2, a = b is a circle.

    ``surface_point`` and ``normal`` refer to the rim, the curve (47) at z = 0 (directions must be
    in the plane; ``normal`` ignores z). For the viewer, volume, mass and inertia the object is a
    thin plate of ``thickness`` extruded symmetrically along z (a :class:`~handctrl.shapes.Cylinder`
    of that height); ``signed_distance`` and ``mesh`` are those of the plate.

    Parameters
    ----------
    a, b
        Semi-axes [m].
    m
        Exponent > 0.
    thickness
        Plate thickness [m]; default (``None``) ``0.1 * min(a, b)``.
    density, mass
        At most one of them: the density [kg/m³] (default water) or the mass [kg].
    """

    thickness: float
    density: float

    def __init__(
        self,
        a: float,
        b: float,
        m: float,
        thickness: float | None = None,
        density: float | None = None,
        *,
        mass: float | None = None,
    ) -> None:
        self._set_section(a, b, m)
        t = 0.1 * min(self.a, self.b) if thickness is None else thickness
        object.__setattr__(self, "thickness", as_scalar("thickness", t, minimum=0.0, strict=True))
        self._set_density(density, mass, "thickness")

    @classmethod
    def with_mass(
        cls, a: float, b: float, m: float, mass: float, thickness: float | None = None
    ) -> SuperEllipse:
        """A superellipse plate of the given semi-axes [m] and mass [kg] (as ``mass=``)."""
        return cls(a, b, m, thickness, mass=mass)

    @property
    def _height(self) -> float:
        return self.thickness

    @property
    def critical_angle(self) -> float | None:
        r"""The critical grasping angle of eq. 55, :math:`\tan^{-1+2/m}\psi = a/b` [rad].

        There ρ_i ⟂ τ_i and L (eq. 54) does not depend on f_t. ``None`` for m = 2 (no critical
        angle when a ≠ b; every ψ is critical for the circle a = b).
        """
        if self.m == 2.0:
            return None
        return float(np.arctan((self.a / self.b) ** (self.m / (2.0 - self.m))))

    def contacts(
        self, psi: float, *, fn: float | None = None, ft: float | None = None
    ) -> SuperEllipseContacts:
        r"""The symmetric four-finger placement at grasping angle ψ (eqs. 48–52).

        Parameters
        ----------
        psi
            Grasping angle ψ ∈ [0, π/2] [rad].
        fn, ft
            Normal and tangential force magnitudes [N] of eq. 52 (a missing one counts as 0);
            if both are ``None`` no forces are computed. ``ft > 0`` pulls along the clockwise
            tangent at points 1 and 3 (the object is stretched along x).

        Returns
        -------
        SuperEllipseContacts
        """
        angle = as_scalar("psi", psi)
        if not 0.0 <= angle <= 0.5 * np.pi:
            raise GraspError("psi", "a grasping angle in [0, pi/2]", f"{angle:g}")
        points, normals, tangents, lam = _placement(self.a, self.b, self.m, angle)
        forces = None
        f_n = f_t = None
        if fn is not None or ft is not None:
            f_n = 0.0 if fn is None else as_scalar("fn", fn)
            f_t = 0.0 if ft is None else as_scalar("ft", ft)
            forces = read_only(f_n * normals + f_t * tangents)  # eq. 52
        return SuperEllipseContacts(
            psi=angle,
            points=read_only(points),
            normals=read_only(normals),
            tangents=read_only(tangents),
            lam=float(lam),
            fn=f_n,
            ft=f_t,
            forces=forces,
        )

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The rim point on the in-plane ray along ``direction`` (|d_z| ≤ 1e-9|d|), its normal."""
        d = as_direction("direction", direction)
        if abs(d[2]) > 1e-9:
            raise GraspError(
                "direction",
                "z = 0",
                str(d.tolist()),
                detail=f"the planar SuperEllipse expects an in-plane direction (z = 0), got "
                f"{d.tolist()}; use Cylinder for 3-D directions",
            )
        d = np.array([d[0], d[1], 0.0])
        return self._side_point(d / np.linalg.norm(d))

    def normal(self, points: Any) -> FloatArray:
        """Inward in-plane unit normals of the rim at the xy positions of ``points`` (z ignored)."""
        return self._rim_normals(as_vectors("points", points))

    def curvature(self, points: Any) -> SurfaceCurvature:
        """The rim (the curve (47) extruded along z, z ignored like :meth:`normal`): the
        curve's curvature along its tangent, 0 along z.
        """
        p = as_vectors("points", points)
        off = np.abs(self._rim_distance(p))
        bad = np.flatnonzero(off > 1e-6 * max(self.a, self.b))
        if bad.size:
            i = int(bad[0])
            raise GraspError(
                "points", "points on the rim", f"row {i} is {off[i]:.3g} m off the curve (47)"
            )
        return self._rim_curvature(p)
