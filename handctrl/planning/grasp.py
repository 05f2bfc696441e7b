r"""The grasp problem: contact points, inward normals, friction and the external wrench.

Equilibrium convention (forces applied **by the fingers on the object**, wrench about the centre of
mass O of everything else acting on the object, e.g. gravity):

.. math:: \sum_i f_i + w_f = 0, \qquad \sum_i \rho_i \times f_i + w_m = 0.

Soft contacts (``torsional_friction`` γ_i given: the soft-finger model of GraspIt! and Drake)
also transmit a torsion τ_i [N·m] about their inward normal, limited by
:math:`|\tau_i| \le \gamma_i f_{n,i}`; the moment balance becomes
:math:`\sum_i \rho_i \times f_i + \sum_i \tau_i n_i + w_m = 0`
(:func:`~handctrl.theory.spatial.torsion_matrix`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_float_array,
    as_per_contact,
    as_scalar,
    as_unit_vectors,
    as_vector3,
    as_vectors,
    as_wrench,
    same_shape,
)
from handctrl.errors import GraspError
from handctrl.theory.friction import cone_margin, normal_parts, torsion_distance
from handctrl.theory.spatial import grasp_matrix, torsion_matrix

__all__ = ["DEFAULT_F_MIN", "Grasp", "grasp_reach", "load_scale", "wrench_scale"]

#: Default least normal force per contact [N]: a light grip so that no contact opens. Pass
#: ``f_min=0`` to allow contacts to carry no load.
DEFAULT_F_MIN = 0.1


def grasp_reach(points: FloatArray) -> float:
    """R = max|ρ_i| [m] (at least 1e-12): the length that weighs moments against forces."""
    return max(float(np.sqrt(np.einsum("ij,ij->i", points, points).max())), 1e-12)


def wrench_scale(wrench: FloatArray, reach: float) -> float:
    """|w_f| + |w_m| / R [N]: the wrench's share of the scale of an equilibrium residual."""
    w = wrench.tolist()
    force = (w[0] ** 2 + w[1] ** 2 + w[2] ** 2) ** 0.5
    moment = (w[3] ** 2 + w[4] ** 2 + w[5] ** 2) ** 0.5
    return float(force + moment / reach)


def load_scale(points: FloatArray, wrench: FloatArray, f_min: FloatArray) -> Any:
    r"""The force scale [N] a grasp's forces must resolve, one per grasp of (..., n, 3) points,
    (..., 6) wrenches and (..., n) least normal forces: :math:`\max(|w_f| + |w_m|/R,\
    \max_i f_{min,i})`, R = max|ρ_i| (at least 1e-12) — the load to balance and the least
    grip (0 for a grasp with neither). A float for one grasp ((n, 3) points), else (...,).
    """
    if points.ndim == 2:  # one grasp: the scalar helpers (a re-plan's hot path)
        grip = float(f_min.max()) if f_min.shape[0] else 0.0
        return max(wrench_scale(wrench, grasp_reach(points)), grip)
    reach = np.maximum(np.sqrt(np.einsum("...ij,...ij->...i", points, points)).max(axis=-1), 1e-12)
    w = np.asarray(wrench)
    share = np.linalg.norm(w[..., :3], axis=-1) + np.linalg.norm(w[..., 3:], axis=-1) / reach
    least = f_min.max(axis=-1) if f_min.shape[-1] else np.zeros(f_min.shape[:-1])
    return np.maximum(share, least)


_F64 = np.dtype(np.float64)


def _frozen(a: FloatArray) -> FloatArray:
    a = np.array(a, dtype=np.float64)  # own copy
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Grasp:
    r"""A multi-contact grasp (validated on construction; arrays are read-only copies).

    Parameters
    ----------
    points
        Contact points ρ_i from the object's centre of mass O, shape (n, 3) [m].
    normals
        Inward unit surface normals n_i at the contacts, shape (n, 3) (not normalised for you).
    mu
        Coulomb friction coefficient(s) μ_i >= 0, scalar or (n,); stored as (n,).
    wrench
        External wrench on the object besides the fingers, ``[force (3), moment about O (3)]``
        [N, N·m]; default zero.
    f_min, f_max
        Bounds on the normal forces f_i·n_i [N], scalar or (n,). ``f_min`` defaults to
        :data:`DEFAULT_F_MIN`; ``f_max`` to +inf.
    mass, inertia
        Optional rigid-body data of the object [kg], (3, 3) about O in the object frame [kg·m²],
        used by the gain selector's damping and by the simulator.
    labels
        Optional names of the contacts (e.g. the fingers), n strings.
    torsional_friction
        γ_i >= 0 [m], scalar or (n,): soft contacts that also transmit a torsion τ_i about their
        normal with :math:`|\tau_i| \le \gamma_i f_{n,i}` (the soft-finger model; the planner
        then plans the torsions, :attr:`~handctrl.ForcePlan.torsions`). ``None`` (the default)
        or all zeros: hard point contacts (stored as ``None``); else stored as (n,).
    """

    points: FloatArray
    normals: FloatArray
    mu: FloatArray
    wrench: FloatArray = field(default_factory=lambda: np.zeros(6))
    f_min: Any = None  # (n,) FloatArray after construction [N]
    f_max: Any = None  # (n,) FloatArray after construction [N]
    mass: float | None = None
    inertia: FloatArray | None = None
    labels: tuple[str, ...] | None = None
    torsional_friction: Any = None  # (n,) FloatArray or None after construction [m]

    def __post_init__(self) -> None:
        p = as_vectors("points", self.points)
        n = as_unit_vectors("normals", self.normals)
        same_shape("points", p, "normals", n)
        k = p.shape[0]
        mu = as_per_contact("mu", self.mu, k, minimum=0.0)
        w = as_wrench("wrench", np.zeros(6) if self.wrench is None else self.wrench)
        f_min = as_per_contact(
            "f_min", DEFAULT_F_MIN if self.f_min is None else self.f_min, k, minimum=0.0
        )
        f_max = as_per_contact(
            "f_max",
            np.inf if self.f_max is None else self.f_max,
            k,
            minimum=0.0,
            strict=True,
            allow_inf=True,
        )
        if np.any(f_min > f_max):
            i = int(np.flatnonzero(f_min > f_max)[0])
            raise GraspError(
                "f_max",
                "f_max >= f_min",
                f"{f_max[i]:g}",
                detail=f"expected f_max >= f_min, contact {i} has f_min = "
                f"{f_min[i]:g} N > f_max = {f_max[i]:g} N",
            )
        mass = None if self.mass is None else as_scalar("mass", self.mass, minimum=0.0, strict=True)
        inertia = None
        if self.inertia is not None:
            inertia = as_float_array("inertia", self.inertia)
            spd = "a symmetric positive definite (3, 3) matrix"
            if inertia.shape != (3, 3):
                raise GraspError("inertia", spd, f"shape {inertia.shape}")
            if not np.allclose(inertia, inertia.T, atol=1e-12 * (1 + np.abs(inertia).max())):
                raise GraspError("inertia", spd, "an asymmetric matrix")
            least = float(np.linalg.eigvalsh(inertia)[0])
            if least <= 0:
                raise GraspError("inertia", spd, f"least eigenvalue {least:.3g}")
        labels = None
        if self.labels is not None:
            labels = tuple(str(s) for s in self.labels)
            if len(labels) != k:
                raise GraspError("labels", f"{k} names", f"{len(labels)}")
        gamma = None
        if self.torsional_friction is not None:
            gamma = as_per_contact("torsional_friction", self.torsional_friction, k, minimum=0.0)
            gamma = _frozen(gamma) if np.any(gamma > 0.0) else None
        for name, value in (
            ("points", p),
            ("normals", n),
            ("mu", mu),
            ("wrench", w),
            ("f_min", f_min),
            ("f_max", f_max),
        ):
            object.__setattr__(self, name, _frozen(value))
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "inertia", None if inertia is None else _frozen(inertia))
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "torsional_friction", gamma)

    # -- construction helpers -------------------------------------------------------------
    @classmethod
    def with_gravity(
        cls,
        points: Any,
        normals: Any,
        mu: Any,
        mass: float,
        gravity: Any = (0.0, 0.0, -9.81),
        **kwargs: Any,
    ) -> Grasp:
        r"""A grasp whose external wrench is the object's weight: :math:`w = [m g, 0]`.

        Gravity acts at the centre of mass O, so it has no moment about O; the fingers must
        supply :math:`\sum f_i = -m g` (eq. 1 at rest).
        """
        m = as_scalar("mass", mass, minimum=0.0, strict=True)
        g = as_vector3("gravity", gravity)
        return cls(
            points, normals, mu, wrench=np.concatenate([m * g, np.zeros(3)]), mass=m, **kwargs
        )

    def replace(self, **changes: Any) -> Grasp:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def _from_checked(
        cls,
        points: FloatArray,
        normals: FloatArray,
        mu: FloatArray,
        wrench: FloatArray,
        f_min: FloatArray,
        f_max: FloatArray,
        torsional_friction: FloatArray | None = None,
    ) -> Grasp:
        """A grasp of arrays already validated (a row of a checked batch): no checks, no copies
        beyond the read-only views the batch hands out; ``torsional_friction`` (n,) >= 0 or
        None (all zeros: hard contacts, stored as None, as the constructor does).
        """
        gamma = None
        if torsional_friction is not None and np.any(torsional_friction > 0.0):
            gamma = _frozen(np.array(torsional_friction, dtype=np.float64))
        new = object.__new__(cls)
        new.__dict__.update(
            points=points,
            normals=normals,
            mu=mu,
            wrench=wrench,
            f_min=f_min,
            f_max=f_max,
            mass=None,
            inertia=None,
            labels=None,
            torsional_friction=gamma,
        )
        return new

    def _replace_checked_arrays(self, **arrays: FloatArray) -> Grasp:
        """A copy with fields replaced by arrays the caller has already validated (hot path);
        an array that is read-only already is taken as it is (the caller's own copy), any other
        is copied.
        """
        new = object.__new__(Grasp)
        d = new.__dict__
        d.update(self.__dict__)
        for name, value in arrays.items():
            own = value.dtype is _F64 and not value.flags.writeable and value.base is None
            d[name] = value if own else _frozen(value)
        return new

    # -- derived quantities ---------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of contacts."""
        return int(self.points.shape[0])

    @property
    def soft(self) -> bool:
        """Whether the contacts are soft (``torsional_friction`` given, not all zero)."""
        return self.torsional_friction is not None

    @property
    def grasp_matrix(self) -> FloatArray:
        """G (6, 3n): ``G @ f.ravel()`` is the fingers' wrench about O (eq. 20)."""
        return grasp_matrix(self.points)

    @property
    def torsion_matrix(self) -> FloatArray:
        """T (6, n): ``T @ tau`` is the wrench of the soft contacts' torsions τ_i n_i
        (:func:`~handctrl.theory.spatial.torsion_matrix`); the grasp map of soft contacts is
        ``[G, T]``.
        """
        return torsion_matrix(self.normals)

    def checked_torsions(self, torsions: Any) -> FloatArray | None:
        """Torsions τ (n,) [N·m] validated for this grasp: None for hard contacts (``torsions``
        None or all zero), else (n,) finite (zeros when None); a :class:`~handctrl.GraspError`
        naming ``torsions`` when a hard grasp is given nonzero torsions.
        """
        if torsions is None:
            return None if self.torsional_friction is None else np.zeros(self.n)
        tau = as_per_contact("torsions", torsions, self.n, minimum=None)
        if self.torsional_friction is None:
            if np.any(tau != 0.0):
                raise GraspError(
                    "torsions",
                    "no torsions for hard contacts (give the Grasp torsional_friction)",
                    f"{float(np.abs(tau).max()):g} N·m",
                )
            return None
        return tau

    def equilibrium_residual(self, forces: Any, torsions: Any = None) -> FloatArray:
        """``G f + T τ + w`` (6,): zero at equilibrium [N, N·m] (τ: the torsions (n,) [N·m] of
        soft contacts, default zero).
        """
        f = as_vectors("forces", forces)
        same_shape("points", self.points, "forces", f)
        out = np.concatenate([f.sum(axis=0), np.cross(self.points, f).sum(axis=0)]) + self.wrench
        tau = self.checked_torsions(torsions)
        if tau is not None:
            out = out + self.torsion_matrix @ tau
        return out

    def cone_margins(self, forces: Any) -> FloatArray:
        """Signed distance of each force to its true Coulomb cone (n,) [N]; >= 0 inside."""
        return cone_margin(forces, self.normals, self.mu)

    def torsion_margins(self, forces: Any, torsions: Any = None) -> FloatArray | None:
        """γ_i f_n,i − |τ_i| (n,) [N·m] of soft contacts (>= 0 inside the torsion limit;
        :func:`~handctrl.theory.friction.torsion_distance`); None for hard contacts.
        """
        f = as_vectors("forces", forces)
        same_shape("points", self.points, "forces", f)
        tau = self.checked_torsions(torsions)
        if tau is None or self.torsional_friction is None:
            return None
        return torsion_distance(normal_parts(f, self.normals)[0], tau, self.torsional_friction)

    def __repr__(self) -> str:
        return (
            f"Grasp(n={self.n}, mu={np.array2string(self.mu, precision=3)}, "
            f"wrench={np.array2string(self.wrench, precision=4)})"
        )
