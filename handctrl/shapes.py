r"""Object shapes: surface points, inward normals, meshes, mass and inertia.

Every shape is centred at its centre of mass O (the object frame of the paper) and has uniform
density. The common interface (:class:`Shape`):

- ``surface_point(direction) -> (point, inward_normal)``: where the ray from O along ``direction``
  leaves the surface, with the inward unit normal there;
- ``normal(points) -> (k, 3)`` inward unit normals at surface points;
- ``signed_distance(points) -> (k,)`` (< 0 inside; exact for spheres, a level-set value otherwise);
- ``mesh() -> (vertices (V, 3), faces (F, 3))`` a closed triangle mesh for the viewer;
- ``mass`` [kg] and ``inertia`` (3, 3) about O [kg·m²].
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._validation import FloatArray, as_scalar, as_vector3, as_vectors
from .errors import GraspError

__all__ = ["Shape", "Sphere"]


def _unit_direction(direction: Any) -> FloatArray:
    d = as_vector3("direction", direction)
    norm = float(np.linalg.norm(d))
    if norm == 0.0:
        raise GraspError("direction: expected a non-zero vector", argument="direction",
                         expected="non-zero 3-vector", received="zero vector")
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
        object.__setattr__(self, "radius", as_scalar("radius", self.radius, minimum=0.0,
                                                     strict=True))
        object.__setattr__(self, "density", as_scalar("density", self.density, minimum=0.0,
                                                      strict=True))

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
            raise GraspError("points: the centre of a sphere has no normal", argument="points",
                             expected="points on the surface", received="the centre")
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
