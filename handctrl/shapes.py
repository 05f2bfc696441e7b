r"""Object shapes: surface points, inward normals, meshes, mass and inertia.

Every shape is centred at its centre of mass O (the object frame of the paper) and has uniform
density. The common interface (:class:`Shape`):

- ``surface_point(direction) -> (point, inward_normal)``: where the ray from O along ``direction``
  leaves the surface, with the inward unit normal there;
- ``normal(points) -> (k, 3)`` inward unit normals at surface points;
- ``signed_distance(points) -> (k,)`` (< 0 inside; exact for spheres, a level-set value otherwise);
- ``mesh(resolution) -> (vertices (V, 3), faces (F, 3))`` a closed, outward-oriented triangle mesh
  for the viewer (counter-clockwise faces seen from outside);
- ``volume`` [m³], ``mass`` [kg] and ``inertia`` (3, 3) about O [kg·m²].

The shapes: :class:`Sphere`, :class:`Box`, :class:`Cylinder` (a superellipse cross-section
extruded along z) and :class:`SuperEllipse`, the planar object of the paper's §5 (eq. 47) with the
symmetric four-finger placement :meth:`SuperEllipse.contacts` (eqs. 48–52).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from scipy.special import gammaln

from ._validation import FloatArray, as_scalar, as_vector3, as_vectors
from .errors import GraspError

if TYPE_CHECKING:
    from .grasp import Grasp

__all__ = [
    "Box",
    "Cylinder",
    "Shape",
    "Sphere",
    "SuperEllipse",
    "SuperEllipseContacts",
    "superellipse_area",
    "superellipse_second_moments",
]


def _unit_direction(direction: Any) -> FloatArray:
    d = as_vector3("direction", direction)
    norm = float(np.linalg.norm(d))
    if norm == 0.0:
        raise GraspError(
            "direction: expected a non-zero vector",
            argument="direction",
            expected="non-zero 3-vector",
            received="zero vector",
        )
    return d / norm


class Shape(ABC):
    """A closed, uniform-density solid centred at its centre of mass."""

    density: float

    @property
    @abstractmethod
    def volume(self) -> float:
        """Volume [m³]."""

    @property
    def mass(self) -> float:
        """Mass [kg] (density × volume)."""
        return self.density * self.volume

    @property
    @abstractmethod
    def inertia(self) -> FloatArray:
        """Inertia tensor about O in the object frame, (3, 3) [kg·m²]."""

    @abstractmethod
    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The surface point on the ray from O along ``direction`` and its inward unit normal."""

    @abstractmethod
    def normal(self, points: Any) -> FloatArray:
        """Inward unit normals at surface points, (k, 3)."""

    @abstractmethod
    def signed_distance(self, points: Any) -> FloatArray:
        """Negative inside, zero on the surface, positive outside, (k,)."""

    @abstractmethod
    def mesh(self, resolution: int = 32) -> tuple[FloatArray, np.ndarray]:
        """A closed triangle mesh: vertices (V, 3) [m] and faces (F, 3) vertex indices."""


@dataclass(frozen=True)
class Sphere(Shape):
    """A ball of ``radius`` [m]; give ``mass`` [kg] or ``density`` [kg/m³] (default water)."""

    radius: float
    density: float = 1000.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "radius", as_scalar("radius", self.radius, minimum=0.0, strict=True)
        )
        object.__setattr__(
            self, "density", as_scalar("density", self.density, minimum=0.0, strict=True)
        )

    @classmethod
    def with_mass(cls, radius: float, mass: float) -> Sphere:
        """A sphere of the given radius [m] and mass [kg]."""
        r = as_scalar("radius", radius, minimum=0.0, strict=True)
        m = as_scalar("mass", mass, minimum=0.0, strict=True)
        return cls(r, m / (4.0 / 3.0 * np.pi * r**3))

    @property
    def volume(self) -> float:
        return 4.0 / 3.0 * np.pi * self.radius**3

    @property
    def inertia(self) -> FloatArray:
        return 0.4 * self.mass * self.radius**2 * np.eye(3)

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        d = _unit_direction(direction)
        return self.radius * d, -d

    def normal(self, points: Any) -> FloatArray:
        p = as_vectors("points", points)
        norms = np.linalg.norm(p, axis=1)
        if np.any(norms == 0.0):
            raise GraspError(
                "points: the centre of a sphere has no normal",
                argument="points",
                expected="points on the surface",
                received="the centre",
            )
        return -p / norms[:, None]

    def signed_distance(self, points: Any) -> FloatArray:
        p = as_vectors("points", points)
        return np.linalg.norm(p, axis=1) - self.radius

    def mesh(self, resolution: int = 32) -> tuple[FloatArray, np.ndarray]:
        rings = max(int(resolution) // 2, 4)
        seg = max(int(resolution), 8)
        theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
        phi = np.linspace(0.0, 2.0 * np.pi, seg, endpoint=False)
        tt, pp = np.meshgrid(theta, phi, indexing="ij")
        ring_pts = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], -1)
        verts = np.vstack([[0.0, 0.0, 1.0], ring_pts.reshape(-1, 3), [0.0, 0.0, -1.0]])
        faces = []
        top, bottom = 0, len(verts) - 1
        for j in range(seg):
            faces.append([top, 1 + j, 1 + (j + 1) % seg])
        for i in range(rings - 2):
            for j in range(seg):
                a = 1 + i * seg + j
                b = 1 + i * seg + (j + 1) % seg
                c = a + seg
                d = b + seg
                faces += [[a, c, b], [b, c, d]]
        last = 1 + (rings - 2) * seg
        for j in range(seg):
            faces.append([last + j, bottom, last + (j + 1) % seg])
        return self.radius * verts, np.asarray(faces, dtype=np.int64)


def _positive(name: str, value: Any) -> float:
    return as_scalar(name, value, minimum=0.0, strict=True)


def _read_only(a: Any) -> FloatArray:
    arr = np.array(a, dtype=np.float64)
    arr.setflags(write=False)
    return arr


# -- Box ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Box(Shape):
    r"""A rectangular box with full edge lengths ``size`` = (l_x, l_y, l_z) [m], centred at O.

    ``size`` is stored as a tuple of floats.

    Give ``density`` [kg/m³] (default water) or use :meth:`with_mass`.

    At edges and corners (where faces meet) the normal is that of the face with the largest
    normalised coordinate :math:`|p_k| / (l_k/2)`; on an exact tie the face of the lower axis index
    (x before y before z) wins. ``signed_distance`` is the exact Euclidean signed distance.
    """

    size: tuple[float, float, float]
    density: float = 1000.0

    def __post_init__(self) -> None:
        size = as_vector3("size", self.size)
        if np.any(size <= 0.0):
            raise GraspError(
                f"size: expected three positive edge lengths, got {size.tolist()}",
                argument="size",
                expected="(3,) > 0",
                received=str(size.tolist()),
            )
        object.__setattr__(self, "size", (float(size[0]), float(size[1]), float(size[2])))
        object.__setattr__(self, "density", _positive("density", self.density))

    @classmethod
    def with_mass(cls, size: Any, mass: float) -> Box:
        """A box of the given full edge lengths [m] and mass [kg]."""
        box = cls(size)
        return cls(box.size, _positive("mass", mass) / box.volume)

    @property
    def half(self) -> FloatArray:
        """Half edge lengths (3,) [m]."""
        return 0.5 * np.array(self.size)

    @property
    def volume(self) -> float:
        return float(np.prod(self.size))

    @property
    def inertia(self) -> FloatArray:
        sq = np.array(self.size) ** 2
        return self.mass / 12.0 * np.diag([sq[1] + sq[2], sq[0] + sq[2], sq[0] + sq[1]])

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        d = _unit_direction(direction)
        with np.errstate(divide="ignore", over="ignore"):  # a tiny component: t = inf
            t = np.where(d != 0.0, self.half / np.abs(d), np.inf)
        k = int(np.argmin(t))  # the face hit first = the largest normalised coordinate
        normal = np.zeros(3)
        normal[k] = -np.sign(d[k])
        return t[k] * d, normal

    def normal(self, points: Any) -> FloatArray:
        p = as_vectors("points", points)
        q = np.abs(p) / self.half
        k = np.argmax(q, axis=1)
        rows = np.arange(p.shape[0])
        if np.any(q[rows, k] == 0.0):
            raise GraspError(
                "points: the centre of a box has no normal",
                argument="points",
                expected="points on the surface",
                received="the centre",
            )
        out = np.zeros_like(p)
        out[rows, k] = -np.sign(p[rows, k])
        return out

    def signed_distance(self, points: Any) -> FloatArray:
        p = as_vectors("points", points)
        q = np.abs(p) - self.half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def mesh(self, resolution: int = 32) -> tuple[FloatArray, np.ndarray]:
        """The 8 corners and 12 triangles of the box (``resolution`` is not used)."""
        corners = np.array(
            [[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64
        )
        # vertex index = 4*ix + 2*iy + iz with i = 0 for -, 1 for +
        faces = np.array(
            [
                [0, 1, 3],
                [0, 3, 2],  # x = -
                [4, 6, 7],
                [4, 7, 5],  # x = +
                [0, 4, 5],
                [0, 5, 1],  # y = -
                [2, 3, 7],
                [2, 7, 6],  # y = +
                [0, 2, 6],
                [0, 6, 4],  # z = -
                [1, 5, 7],
                [1, 7, 3],  # z = +
            ],
            dtype=np.int64,
        )
        return corners * self.half, faces


# -- superellipse cross-sections -------------------------------------------------------------


def superellipse_area(a: float, b: float, m: float) -> float:
    r"""Area of :math:`(|x|/a)^m + (|y|/b)^m \le 1` (eq. 47) [m²].

    :math:`A = 4ab\,\Gamma(1+1/m)^2/\Gamma(1+2/m)` (π a b for m = 2, 2ab for m = 1).
    """
    a, b, m = _positive("a", a), _positive("b", b), _positive("m", m)
    return float(4.0 * a * b * np.exp(2.0 * gammaln(1.0 + 1.0 / m) - gammaln(1.0 + 2.0 / m)))


def superellipse_second_moments(a: float, b: float, m: float) -> tuple[float, float]:
    r"""Area moments :math:`(\int x^2\,dA, \int y^2\,dA)` [m⁴] of the superellipse (eq. 47).

    By Dirichlet's integral, :math:`\int_{x,y\ge0,\ x^m+y^m\le1} x^p y^q = \Gamma(\tfrac{p+1}{m})
    \Gamma(\tfrac{q+1}{m}) / (m^2\,\Gamma(\tfrac{p+q+2}{m}+1))`, so
    :math:`\int x^2 dA = 4a^3b\,\Gamma(3/m)\Gamma(1/m)/(m^2\Gamma(1+4/m))` and symmetrically for y.
    """
    a, b, m = _positive("a", a), _positive("b", b), _positive("m", m)
    k = 4.0 * np.exp(gammaln(3.0 / m) + gammaln(1.0 / m) - gammaln(1.0 + 4.0 / m)) / m**2
    return float(k * a**3 * b), float(k * a * b**3)


def _gauge(x: Any, y: Any, a: float, b: float, m: float) -> FloatArray:
    r"""The Minkowski gauge :math:`R = ((|x|/a)^m + (|y|/b)^m)^{1/m}` (R = 1 on the curve, eq. 47).

    Homogeneous of degree one, so the ray from O through (x, y) meets the curve at (x, y)/R.
    Computed as ``top * ((u/top)^m + (v/top)^m)^(1/m)`` to avoid overflow for large m.
    """
    u = np.abs(np.asarray(x, dtype=np.float64)) / a
    v = np.abs(np.asarray(y, dtype=np.float64)) / b
    top = np.maximum(u, v)
    safe = np.where(top > 0.0, top, 1.0)
    return np.asarray(top * ((u / safe) ** m + (v / safe) ** m) ** (1.0 / m))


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


class _SuperellipseSolid(Shape):
    """Shared geometry of the solids with the cross-section (47) extruded along z."""

    a: float
    b: float
    m: float
    density: float

    @property
    @abstractmethod
    def _height(self) -> float:
        """Extent along z [m] (centred at O)."""

    def _check_section(self) -> None:
        for name in ("a", "b", "m", "density"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))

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
        return self.area * self._height

    @property
    def inertia(self) -> FloatArray:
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
                f"points: row {i} lies on {where}, where the side wall has no normal",
                argument="points",
                expected="points with a defined normal",
                received=f"{p[i].tolist()}",
            )
        out = np.zeros_like(p)
        out[:, :2] = -g / norms[:, None]
        return out

    def _rim_distance(self, p: FloatArray) -> FloatArray:
        """Radial distance in the xy plane to the curve along the ray from the axis (< 0 inside)."""
        R = _gauge(p[:, 0], p[:, 1], self.a, self.b, self.m)
        r = np.hypot(p[:, 0], p[:, 1])
        safe = np.where(R > 0.0, R, 1.0)
        return np.where(R > 0.0, r * (R - 1.0) / safe, -min(self.a, self.b))

    def _side_point(self, d: FloatArray) -> tuple[FloatArray, FloatArray]:
        point = d / float(_gauge(d[0], d[1], self.a, self.b, self.m))
        try:
            normal = self._rim_normals(point[None, :])[0]
        except GraspError:
            raise GraspError(
                f"direction: the ray along {d.tolist()} meets a cusp of the concave (m < 1) "
                "curve, where the surface has no normal",
                argument="direction",
                expected="a direction off the axes",
                received=str(d.tolist()),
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
        e = 2.0 / self.m
        return np.stack(
            [self.a * np.sign(c) * np.abs(c) ** e, self.b * np.sign(s) * np.abs(s) ** e], axis=-1
        )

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


@dataclass(frozen=True)
class Cylinder(_SuperellipseSolid):
    r"""A generalized cylinder: the superellipse :math:`(|x|/a)^m + (|y|/b)^m \le 1` (eq. 47)
    extruded along z over :math:`|z| \le h/2`; m = 2 with a = b is a circular cylinder.

    Parameters
    ----------
    a, b
        Semi-axes of the cross-section [m].
    m
        Exponent > 0 (convex for m ≥ 1; concave, with cusps on the axes, for m < 1).
    height
        Length along z [m].
    density
        [kg/m³] (default water); or use :meth:`with_mass`.

    Normals: on the side wall the inward in-plane normal of the curve; on a cap ∓e_z. Where the side
    meets a cap, ``surface_point`` and ``normal`` pick the side wall when its normalised coordinate
    (the gauge R of the cross-section) is at least that of the cap, :math:`|z|/(h/2)`.
    """

    a: float
    b: float
    m: float
    height: float
    density: float = 1000.0

    def __post_init__(self) -> None:
        self._check_section()
        object.__setattr__(self, "height", _positive("height", self.height))

    @classmethod
    def with_mass(cls, a: float, b: float, m: float, height: float, mass: float) -> Cylinder:
        """A generalized cylinder of the given dimensions [m] and mass [kg]."""
        shape = cls(a, b, m, height)
        return cls(a, b, m, height, _positive("mass", mass) / shape.volume)

    @property
    def _height(self) -> float:
        return self.height

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        d = _unit_direction(direction)
        gauge = float(_gauge(d[0], d[1], self.a, self.b, self.m))
        cap = abs(d[2]) / (0.5 * self.height)
        if gauge >= cap:
            return self._side_point(d)
        return d / cap, np.array([0.0, 0.0, -np.sign(d[2])])

    def normal(self, points: Any) -> FloatArray:
        p = as_vectors("points", points)
        gauge = _gauge(p[:, 0], p[:, 1], self.a, self.b, self.m)
        cap = np.abs(p[:, 2]) / (0.5 * self.height)
        side = gauge >= cap
        if np.any((gauge == 0.0) & (cap == 0.0)):
            raise GraspError(
                "points: the centre of a cylinder has no normal",
                argument="points",
                expected="points on the surface",
                received="the centre",
            )
        out = np.zeros_like(p)
        out[~side, 2] = -np.sign(p[~side, 2])
        if np.any(side):
            out[side] = self._rim_normals(p[side])
        return out


# -- the planar superellipse of §5 -----------------------------------------------------------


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
        from .grasp import Grasp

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
    rho1 = np.array([a * c**e2, b * s**e2, 0.0])
    n1 = np.array([-v[0], -v[1], 0.0])
    t1 = np.array([v[1], -v[0], 0.0])
    mirror = np.array([-1.0, 1.0, 1.0])
    points = np.array([rho1, mirror * rho1, -rho1, -mirror * rho1])
    normals = np.array([n1, mirror * n1, -n1, -mirror * n1])
    tangents = np.array([t1, mirror * t1, -t1, -mirror * t1])
    # + 0.0 turns the -0.0 of the mirrored zero components into +0.0
    return points + 0.0, normals + 0.0, tangents + 0.0, np.array(lam)


@dataclass(frozen=True)
class SuperEllipse(_SuperellipseSolid):
    r"""The paper's planar object: the generalized ellipse :math:`(x/a)^m + (y/b)^m = 1` (eq. 47).

    It lies in the xy plane (planar problems use ``planar=True``). Convex for m ≥ 1, concave (with
    cusps on the axes) for m < 1, e.g. the astroid m = 2/3; m = 2, a = b is a circle.

    ``surface_point`` and ``normal`` refer to the rim, the curve (47) at z = 0 (directions must be
    in the plane; ``normal`` ignores z). For the viewer, volume, mass and inertia the object is a
    thin plate of ``thickness`` extruded symmetrically along z (a :class:`Cylinder` of that
    height); ``signed_distance`` and ``mesh`` are those of the plate.

    Parameters
    ----------
    a, b
        Semi-axes [m].
    m
        Exponent > 0.
    thickness
        Plate thickness [m]; default ``0.1 * min(a, b)``.
    density
        [kg/m³] (default water); or use :meth:`with_mass`.
    """

    a: float
    b: float
    m: float
    thickness: float | None = None
    density: float = 1000.0

    def __post_init__(self) -> None:
        self._check_section()
        t = 0.1 * min(self.a, self.b) if self.thickness is None else self.thickness
        object.__setattr__(self, "thickness", _positive("thickness", t))

    @classmethod
    def with_mass(
        cls, a: float, b: float, m: float, mass: float, thickness: float | None = None
    ) -> SuperEllipse:
        """A superellipse plate of the given semi-axes [m] and mass [kg]."""
        shape = cls(a, b, m, thickness)
        return cls(a, b, m, shape.thickness, _positive("mass", mass) / shape.volume)

    @property
    def _height(self) -> float:
        return cast(float, self.thickness)  # set to a float in __post_init__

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
            raise GraspError(
                f"psi: expected a grasping angle in [0, pi/2], got {angle:g}",
                argument="psi",
                expected="0 <= psi <= pi/2",
                received=f"{angle:g}",
            )
        points, normals, tangents, lam = _placement(self.a, self.b, self.m, angle)
        forces = None
        f_n = f_t = None
        if fn is not None or ft is not None:
            f_n = 0.0 if fn is None else as_scalar("fn", fn)
            f_t = 0.0 if ft is None else as_scalar("ft", ft)
            forces = _read_only(f_n * normals + f_t * tangents)  # eq. 52
        return SuperEllipseContacts(
            psi=angle,
            points=_read_only(points),
            normals=_read_only(normals),
            tangents=_read_only(tangents),
            lam=float(lam),
            fn=f_n,
            ft=f_t,
            forces=forces,
        )

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The rim point on the in-plane ray along ``direction`` (|d_z| ≤ 1e-9|d|), its normal."""
        d = _unit_direction(direction)
        if abs(d[2]) > 1e-9:
            raise GraspError(
                f"direction: the planar SuperEllipse expects an in-plane direction (z = 0), got "
                f"{d.tolist()}; use Cylinder for 3-D directions",
                argument="direction",
                expected="z = 0",
                received=str(d.tolist()),
            )
        d = np.array([d[0], d[1], 0.0])
        return self._side_point(d / np.linalg.norm(d))

    def normal(self, points: Any) -> FloatArray:
        """Inward in-plane unit normals of the rim at the xy positions of ``points`` (z ignored)."""
        return self._rim_normals(as_vectors("points", points))
