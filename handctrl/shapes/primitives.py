r"""The primitive solids: :class:`Sphere` and :class:`Box` (the :class:`~handctrl.shapes.Shape`
interface; the superellipse solids are in :mod:`handctrl.shapes.superellipse` and
:mod:`handctrl.shapes.cylinder`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_direction, as_scalar, as_vector3, as_vectors
from handctrl.errors import GraspError
from handctrl.shapes.base import Shape, SurfaceCurvature
from handctrl.theory.spatial import tangents

__all__ = ["Box", "Sphere"]


@dataclass(frozen=True, init=False)
class Sphere(Shape):
    """A ball of ``radius`` [m] centred at O.

    Parameters
    ----------
    radius
        [m], > 0.
    density, mass
        At most one of them: the density [kg/m³] (default water) or the mass [kg].
    """

    radius: float
    density: float

    def __init__(
        self, radius: float, density: float | None = None, *, mass: float | None = None
    ) -> None:
        object.__setattr__(self, "radius", as_scalar("radius", radius, minimum=0.0, strict=True))
        self._set_density(density, mass, "radius")

    @classmethod
    def with_mass(cls, radius: float, mass: float) -> Sphere:
        """A sphere of the given radius [m] and mass [kg] (as ``Sphere(radius, mass=mass)``)."""
        return cls(radius, mass=mass)

    @property
    def volume(self) -> float:
        """4/3 π r³ [m³]."""
        return 4.0 / 3.0 * np.pi * self.radius**3

    @property
    def inertia(self) -> FloatArray:
        """2/5 m r² I [kg·m²]."""
        return 0.4 * self.mass * self.radius**2 * np.eye(3)

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The point r·d and the normal −d, for the unit direction d."""
        d = as_direction("direction", direction)
        return self.radius * d, -d

    def normal(self, points: Any) -> FloatArray:
        """−p/|p| (the centre has none: GraspError)."""
        p = as_vectors("points", points)
        norms = np.linalg.norm(p, axis=1)
        if np.any(norms == 0.0):
            raise GraspError(
                "points",
                "points on the surface",
                "the centre",
                detail="the centre of a sphere has no normal",
            )
        return -p / norms[:, None]

    def signed_distance(self, points: Any) -> FloatArray:
        """|p| − r, the exact Euclidean signed distance."""
        p = as_vectors("points", points)
        return np.linalg.norm(p, axis=1) - self.radius

    def curvature(self, points: Any) -> SurfaceCurvature:
        """κ_1 = κ_2 = 1/r in every tangent direction (an umbilic surface); the directions are
        the tangents of :func:`~handctrl.theory.spatial.tangents`.
        """
        p = self._on_surface(points, self.radius)
        n = self.normal(p)
        t1, t2 = tangents(n)
        return SurfaceCurvature(
            n, np.full((len(p), 2), 1.0 / self.radius), np.stack([t1, t2], axis=1)
        )

    def mesh(self, resolution: int = 32) -> tuple[FloatArray, np.ndarray]:
        """A UV sphere: ``resolution`` segments around z, half as many rings, and the poles."""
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


@dataclass(frozen=True, init=False)
class Box(Shape):
    r"""A rectangular box with full edge lengths ``size`` = (l_x, l_y, l_z) [m], centred at O.

    At edges and corners (where faces meet) the normal is that of the face with the largest
    normalised coordinate :math:`|p_k| / (l_k/2)`; on an exact tie the face of the lower axis index
    (x before y before z) wins. ``signed_distance`` is the exact Euclidean signed distance.

    Parameters
    ----------
    size
        Three edge lengths > 0 [m] (stored as a tuple of floats).
    density, mass
        At most one of them: the density [kg/m³] (default water) or the mass [kg].
    """

    size: tuple[float, float, float]
    density: float

    def __init__(
        self, size: Any, density: float | None = None, *, mass: float | None = None
    ) -> None:
        edges = as_vector3("size", size)
        if np.any(edges <= 0.0):
            raise GraspError("size", "three edge lengths > 0", str(edges.tolist()))
        object.__setattr__(self, "size", (float(edges[0]), float(edges[1]), float(edges[2])))
        self._set_density(density, mass, "size")

    @classmethod
    def with_mass(cls, size: Any, mass: float) -> Box:
        """A box of the given full edge lengths [m] and mass [kg] (as ``Box(size, mass=mass)``)."""
        return cls(size, mass=mass)

    @property
    def half(self) -> FloatArray:
        """Half edge lengths (3,) [m]."""
        return 0.5 * np.array(self.size)

    @property
    def volume(self) -> float:
        """l_x l_y l_z [m³]."""
        return float(np.prod(self.size))

    @property
    def inertia(self) -> FloatArray:
        """m/12 diag(l_y² + l_z², l_x² + l_z², l_x² + l_y²) [kg·m²]."""
        sq = np.array(self.size) ** 2
        return self.mass / 12.0 * np.diag([sq[1] + sq[2], sq[0] + sq[2], sq[0] + sq[1]])

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The point of the face the ray meets first, and that face's inward normal."""
        d = as_direction("direction", direction)
        with np.errstate(divide="ignore", over="ignore"):  # a tiny component: t = inf
            t = np.where(d != 0.0, self.half / np.abs(d), np.inf)
        k = int(np.argmin(t))  # the face hit first = the largest normalised coordinate
        normal = np.zeros(3)
        normal[k] = -np.sign(d[k])
        return t[k] * d, normal

    def normal(self, points: Any) -> FloatArray:
        """The inward normal of the face of the largest normalised coordinate (class doc)."""
        p = as_vectors("points", points)
        q = np.abs(p) / self.half
        k = np.argmax(q, axis=1)
        rows = np.arange(p.shape[0])
        if np.any(q[rows, k] == 0.0):
            raise GraspError(
                "points",
                "points on the surface",
                "the centre",
                detail="the centre of a box has no normal",
            )
        out = np.zeros_like(p)
        out[rows, k] = -np.sign(p[rows, k])
        return out

    def signed_distance(self, points: Any) -> FloatArray:
        """The exact Euclidean signed distance."""
        p = as_vectors("points", points)
        q = np.abs(p) - self.half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def curvature(self, points: Any) -> SurfaceCurvature:
        """Flat faces: κ = 0 along the face's two axes (at an edge or corner, those of the face
        whose normal :meth:`normal` reports; the edge itself is a curvature singularity a pad
        rolling across it would meet).
        """
        p = self._on_surface(points, float(max(self.size)))
        n = self.normal(p)
        k = np.argmax(np.abs(n), axis=1)
        eye = np.eye(3)
        d = np.stack([eye[(k + 1) % 3], eye[(k + 2) % 3]], axis=1)
        return SurfaceCurvature(n, np.zeros((len(p), 2)), d)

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
