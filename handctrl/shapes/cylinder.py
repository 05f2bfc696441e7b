r"""The generalized cylinder: the superellipse cross-section (eq. 47) extruded along z.

The geometry it shares with the paper's plate (volume, inertia, side wall, mesh) is
:class:`~handctrl.shapes.superellipse.ExtrudedSuperellipse`; a circular cylinder is m = 2, a = b.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_direction, as_scalar, as_vectors
from handctrl.errors import GraspError
from handctrl.shapes.base import SurfaceCurvature
from handctrl.shapes.superellipse import ExtrudedSuperellipse, superellipse_gauge

__all__ = ["Cylinder"]


@dataclass(frozen=True, init=False)
class Cylinder(ExtrudedSuperellipse):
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
    density, mass
        At most one of them: the density [kg/m³] (default water) or the mass [kg].

    Notes
    -----
    Normals: on the side wall the inward in-plane normal of the curve; on a cap ∓e_z. Where the side
    meets a cap, ``surface_point`` and ``normal`` pick the side wall when its normalised coordinate
    (the gauge R of the cross-section) is at least that of the cap, :math:`|z|/(h/2)`.
    """

    height: float
    density: float

    def __init__(
        self,
        a: float,
        b: float,
        m: float,
        height: float,
        density: float | None = None,
        *,
        mass: float | None = None,
    ) -> None:
        self._set_section(a, b, m)
        object.__setattr__(self, "height", as_scalar("height", height, minimum=0.0, strict=True))
        self._set_density(density, mass, "height")

    @classmethod
    def with_mass(cls, a: float, b: float, m: float, height: float, mass: float) -> Cylinder:
        """A generalized cylinder of the given dimensions [m] and mass [kg] (as ``mass=``)."""
        return cls(a, b, m, height, mass=mass)

    @property
    def _height(self) -> float:
        return self.height

    def surface_point(self, direction: Any) -> tuple[FloatArray, FloatArray]:
        """The side-wall or cap point on the ray (class doc) and its inward normal."""
        d = as_direction("direction", direction)
        gauge = float(superellipse_gauge(d[0], d[1], self.a, self.b, self.m))
        cap = abs(d[2]) / (0.5 * self.height)
        if gauge >= cap:
            return self._side_point(d)
        return d / cap, np.array([0.0, 0.0, -np.sign(d[2])])

    def normal(self, points: Any) -> FloatArray:
        """The side-wall or cap normal at each point (class doc); the centre has none."""
        p = as_vectors("points", points)
        gauge = superellipse_gauge(p[:, 0], p[:, 1], self.a, self.b, self.m)
        cap = np.abs(p[:, 2]) / (0.5 * self.height)
        side = gauge >= cap
        if np.any((gauge == 0.0) & (cap == 0.0)):
            raise GraspError(
                "points",
                "points on the surface",
                "the centre",
                detail="the centre of a cylinder has no normal",
            )
        out = np.zeros_like(p)
        out[~side, 2] = -np.sign(p[~side, 2])
        if np.any(side):
            out[side] = self._rim_normals(p[side])
        return out

    def curvature(self, points: Any) -> SurfaceCurvature:
        """The side wall (the curve's curvature along its tangent, 0 along z) or a flat cap (κ = 0
        along x and y), chosen as in :meth:`normal`; the rim where they meet is an edge.
        """
        p = self._on_surface(points, max(self.a, self.b, 0.5 * self.height))
        normals = self.normal(p)
        side = normals[:, 2] == 0.0
        k = len(p)
        principal = np.zeros((k, 2))
        directions = np.zeros((k, 2, 3))
        directions[:, 0, 0] = 1.0
        directions[:, 1, 1] = 1.0
        if np.any(side):
            wall = self._rim_curvature(p[side])
            principal[side] = wall.principal
            directions[side] = wall.directions
        return SurfaceCurvature(normals, principal, directions)
