r"""The :class:`Shape` interface of the object shapes.

Every shape is a closed, uniform-density solid centred at its centre of mass O (the object frame
of the paper):

- ``surface_point(direction) -> (point, inward_normal)``: where the ray from O along ``direction``
  leaves the surface, with the inward unit normal there;
- ``normal(points) -> (k, 3)`` inward unit normals at surface points;
- ``signed_distance(points) -> (k,)`` (< 0 inside; exact for spheres and boxes, a level-set value
  otherwise);
- ``mesh(resolution) -> (vertices (V, 3), faces (F, 3))`` a closed, outward-oriented triangle mesh
  for the viewer (counter-clockwise faces seen from outside);
- ``curvature(points) -> SurfaceCurvature``: the inward normals, the principal curvatures
  κ_1, κ_2 [1/m] (> 0 convex, < 0 concave, 0 flat, +inf on an edge or a vertex) and the principal
  directions at surface points: the shape operator :math:`\kappa = \sum_j \kappa_j d_j d_j^T`
  with :math:`dn = -\kappa\, d\rho` for the inward normal n (what a rolling fingertip pad sees,
  :mod:`handctrl.gains.pads`); ``pads(points, radius, …)`` packs it for
  :func:`~handctrl.gain_bounds` with ``contact_model="rolling"``;
- ``volume`` [m³], ``density`` [kg/m³], ``mass`` [kg] and ``inertia`` (3, 3) about O [kg·m²].

Every constructor takes the geometry and *either* ``density`` *or* ``mass=`` (as a scenario file
does); with neither the density is :data:`DEFAULT_DENSITY` (water).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray, as_scalar
from handctrl.errors import GraspError
from handctrl.gains.pads import Pads

__all__ = ["DEFAULT_DENSITY", "Shape", "SurfaceCurvature"]

#: Density [kg/m³] of a shape given neither its mass nor its density: water.
DEFAULT_DENSITY = 1000.0
#: Smallest accepted volume [m³] (a 1 µm cube is 1e-18 m³): below it the mass and the inertia
#: of a dense solid underflow, and a mass given in kg divides by ~0.
TINY_VOLUME = 1e-30


class SurfaceCurvature(NamedTuple):
    r"""The local shape of a surface at k points (:meth:`Shape.curvature`).

    ``normals`` (k, 3) inward unit normals; ``principal`` (k, 2) principal curvatures κ_1, κ_2
    [1/m] (> 0 convex, < 0 concave, 0 flat, +inf on an edge, a vertex or a sharp tip);
    ``directions`` (k, 2, 3) the unit principal directions (tangent, orthogonal). The shape
    operator :math:`\sum_j \kappa_j d_j d_j^T` gives :math:`dn = -\kappa\,d\rho` along the surface.
    """

    normals: FloatArray
    principal: FloatArray
    directions: FloatArray


class Shape(ABC):
    """A closed, uniform-density solid centred at its centre of mass."""

    density: float

    def _set_density(self, density: Any, mass: Any, size: str) -> None:
        """Set ``density`` [kg/m³] from exactly one of ``density`` or ``mass`` [kg] (neither:
        :data:`DEFAULT_DENSITY`); the geometry (hence ``volume``) must be set already, and
        ``size`` names the constructor argument that sets it (for an error).
        """
        if density is not None and mass is not None:
            raise GraspError("mass", "exactly one of mass [kg] or density [kg/m³]", "both")
        volume = self.volume
        if not (math.isfinite(volume) and volume >= TINY_VOLUME):
            raise GraspError(
                size,
                f"dimensions of a solid of at least {TINY_VOLUME:g} m³ (mass and inertia "
                "underflow below it)",
                f"a volume of {volume:g} m³",
            )
        if mass is not None:
            value = as_scalar("mass", mass, minimum=0.0, strict=True) / self.volume
        elif density is not None:
            value = as_scalar("density", density, minimum=0.0, strict=True)
        else:
            value = DEFAULT_DENSITY
        object.__setattr__(self, "density", value)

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

    @abstractmethod
    def curvature(self, points: Any) -> SurfaceCurvature:
        """Inward normals, principal curvatures [1/m] and directions at surface points (k, 3)."""

    def _on_surface(self, points: Any, size: float) -> FloatArray:
        """``points`` (k, 3) checked to lie on the surface (|signed distance| <= 1e-6 × size)."""
        from handctrl._validation import as_vectors

        p = as_vectors("points", points)
        off = np.abs(self.signed_distance(p))
        bad = np.flatnonzero(off > 1e-6 * size)
        if bad.size:
            i = int(bad[0])
            raise GraspError(
                "points",
                "points on the surface (curvature is a property of the surface)",
                f"row {i} is {off[i]:.3g} m off the surface",
            )
        return p

    def pads(
        self,
        points: Any,
        radius: Any,
        *,
        control: Any = "centre",
        base_stiffness: Any = None,
        torsional_friction: Any = None,
        constraints: Any = None,
        spin_stiffness: Any = None,
    ) -> Pads:
        """The :class:`~handctrl.gains.Pads` of fingertip pads of ``radius`` [m] touching this
        shape at ``points`` (n, 3) (its curvature there; the other arguments as in ``Pads``).
        """
        local = self.curvature(points)
        return Pads(
            radius=radius,
            curvature=local.principal,
            directions=local.directions,
            control=control,
            base_stiffness=base_stiffness,
            torsional_friction=torsional_friction,
            constraints=constraints,
            spin_stiffness=spin_stiffness,
        )
