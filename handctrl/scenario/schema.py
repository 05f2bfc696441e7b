r"""The schema of a scenario file: the pydantic models of every section of the YAML format.

The field types every section uses — strict numbers (an int or a float, never a string or a
bool), positive and non-negative numbers, 3- and 4-vectors, rows of 3-vectors, and "one number
or one per contact" — then the sections:

- ``object``: its :class:`Pose` in the palm frame (:math:`p_{palm} = R\,p_{obj} + t`, R from
  roll, pitch, yaw or a unit quaternion (x, y, z, w)) and one model per shape, told apart by
  ``shape`` (:class:`SphereObject`, :class:`BoxObject`, :class:`CylinderObject` and
  :class:`SuperEllipseObject`, the paper's plate of eq. 47);
- ``contacts``: ``default`` (the hand's grasp hint) or one of three forms told apart by their
  keys: :class:`DirectionContacts` (rays from the centre of mass), :class:`ExplicitContacts`
  (points, inward unit normals and optionally given forces) and :class:`SuperellipseContacts`,
  the paper's symmetric placement at grasping angle ψ with the forces
  :math:`f_i = f_n n_i + f_t \tau_i` of eq. 52;
- ``forces`` (:class:`ForcesConfig`, the planner's bounds and objective), ``disturbance``
  (:class:`DisturbanceConfig`, what the gains must survive) and ``controller``
  (:class:`ControllerConfig`, the demo run);
- :class:`ScenarioConfig`, the whole validated scenario, which knows its file and the line of
  every field (:meth:`ScenarioConfig.error`).

Every mapping forbids keys it does not know. A field is named by its path in the file, a
:data:`KeyPath` such as ``("contacts", "normals", 1)``, written ``contacts.normals[1]``
(:func:`dotted`). Reading files and the cross-field rules are in :mod:`handctrl.scenario.loader`.
"""

from __future__ import annotations

import math
import re
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AllowInfNan,
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Strict,
    Tag,
    field_validator,
    model_validator,
)

from handctrl._validation import MAGNITUDE, UNIT_TOL, FloatArray
from handctrl.errors import ConfigError
from handctrl.shapes.superellipse import M_RANGE
from handctrl.theory.spatial import quaternion_to_matrix, rpy_to_matrix

__all__ = [
    "CONTACT_FORMS",
    "CONTACT_MODELS",
    "OBJECT_MODELS",
    "BoxObject",
    "ContactModel",
    "ContactsConfig",
    "ControllerConfig",
    "CylinderObject",
    "DirectionContacts",
    "DisturbanceConfig",
    "ExplicitContacts",
    "ForcesConfig",
    "ForcesFile",
    "KeyPath",
    "ObjectConfig",
    "Pose",
    "ScenarioConfig",
    "SphereObject",
    "SuperEllipseObject",
    "SuperellipseContacts",
    "dotted",
    "key_path",
    "line_of",
]

# -- field types -------------------------------------------------------------------------------
# numbers: an int or a float, finite and within ±MAGNITUDE (SI units); never a string or a bool
Real = Annotated[float, Strict(), AllowInfNan(False)]  # bounded by its field
Number = Annotated[float, Strict(), AllowInfNan(False), Field(ge=-MAGNITUDE, le=MAGNITUDE)]
Positive = Annotated[float, Strict(), AllowInfNan(False), Field(gt=0.0, le=MAGNITUDE)]
NonNegative = Annotated[float, Strict(), AllowInfNan(False), Field(ge=0.0, le=MAGNITUDE)]
#: The exponent m of eq. 47 (shapes.superellipse.M_RANGE).
Exponent = Annotated[float, Strict(), AllowInfNan(False), Field(ge=M_RANGE[0], le=M_RANGE[1])]
Flag = Annotated[bool, Strict()]
Vec3 = Annotated[list[Number], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[Number], Field(min_length=4, max_length=4)]
Rows = Annotated[list[Vec3], Field(min_length=1)]

#: A value of ``contact_model``: how a finger touches the object in the gain bounds.
ContactModel = Literal["point", "rolling", "soft"]
#: The values of ``contact_model``.
CONTACT_MODELS: tuple[str, ...] = typing.get_args(ContactModel)

#: A key path in the file, e.g. ``("contacts", "points", 1)`` for ``contacts.points[1]``.
KeyPath = tuple[str | int, ...]


def _is_list(value: Any) -> str:
    return "~list" if isinstance(value, (list, tuple)) else "~number"


# a number, or one number per contact (a non-empty list)
PerContactNonNegative = Annotated[
    Annotated[NonNegative, Tag("~number")]
    | Annotated[list[NonNegative], Field(min_length=1), Tag("~list")],
    Discriminator(_is_list),
]
PerContactPositive = Annotated[
    Annotated[Positive, Tag("~number")]
    | Annotated[list[Positive], Field(min_length=1), Tag("~list")],
    Discriminator(_is_list),
]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# -- field paths and lines ---------------------------------------------------------------------
def dotted(path: Sequence[str | int]) -> str:
    """A key path as it is written in messages: ``("contacts", "normals", 1)`` ->
    ``"contacts.normals[1]"``.
    """
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def key_path(field: str) -> KeyPath:
    """The inverse of :func:`dotted`: ``"contacts.normals[1]"`` -> ``("contacts", "normals", 1)``."""
    return tuple(
        int(part[1:-1]) if part.startswith("[") else part
        for part in re.findall(r"\[\d+\]|[^.\[\]]+", field)
    )


def line_of(path: KeyPath, lines: Mapping[KeyPath, int]) -> int | None:
    """The line (1-based) of ``path`` or of its nearest parent in the file (None if unknown)."""
    for cut in range(len(path), 0, -1):
        if path[:cut] in lines:
            return lines[path[:cut]]
    return None


# -- object ------------------------------------------------------------------------------------
class Pose(_Model):
    """The object frame (origin at the centre of mass) in the palm frame."""

    position: Vec3 = Field(
        default_factory=lambda: [0.0, 0.0, 0.0],
        description="the object's centre of mass in the palm frame, [x, y, z] [m]",
    )
    rpy: Vec3 | None = Field(
        None, description="roll, pitch, yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll)"
    )
    quaternion: Vec4 | None = Field(None, description="a unit quaternion [x, y, z, w]")

    @model_validator(mode="after")
    def _one_rotation(self) -> Pose:
        if self.rpy is not None and self.quaternion is not None:
            raise ValueError("give the rotation as rpy or as quaternion, not both")
        return self

    @field_validator("quaternion")
    @classmethod
    def _unit(cls, q: list[float] | None) -> list[float] | None:
        if q is not None and abs(math.sqrt(sum(x * x for x in q)) - 1.0) > UNIT_TOL:
            norm = math.sqrt(sum(x * x for x in q))
            raise ValueError(
                f"expected a unit quaternion [x, y, z, w] (| |q| - 1 | <= {UNIT_TOL:g}), "
                f"got norm {norm:.7g}; write more digits or use rpy"
            )
        return q

    def rotation(self) -> FloatArray:
        """The rotation matrix R (3, 3): p_palm = R p_object + position."""
        if self.quaternion is not None:
            return quaternion_to_matrix(self.quaternion)
        return rpy_to_matrix(self.rpy if self.rpy is not None else (0.0, 0.0, 0.0))

    def transform(self) -> FloatArray:
        """The homogeneous transform_object_to_palm (4, 4)."""
        T = np.eye(4)
        T[:3, :3] = self.rotation()
        T[:3, 3] = self.position
        return T


class _Object(_Model):
    mass: Positive | None = Field(None, description="the object's mass [kg], a number > 0")
    density: Positive | None = Field(None, description="uniform density [kg/m³], a number > 0")
    pose: Pose | None = Field(
        None, description="the object's pose in the palm frame (default: the hand's grasp hint)"
    )

    @model_validator(mode="after")
    def _mass_or_density(self) -> _Object:
        if (self.mass is None) == (self.density is None):
            raise ValueError(
                "give exactly one of mass [kg] or density [kg/m³], got "
                + ("both" if self.mass is not None else "neither")
            )
        return self


class SphereObject(_Object):
    """A ball of radius ``radius``."""

    shape: Literal["sphere"] = Field(description="the kind of object")
    radius: Positive = Field(description="the sphere's radius [m], a number > 0")


class BoxObject(_Object):
    """A box with full edge lengths ``size``."""

    shape: Literal["box"] = Field(description="the kind of object")
    size: Annotated[list[Positive], Field(min_length=3, max_length=3)] = Field(
        description="full edge lengths [x, y, z] [m], three numbers > 0"
    )


class CylinderObject(_Object):
    """A prism along z over the superellipse cross-section of eq. 47."""

    shape: Literal["cylinder"] = Field(description="the kind of object")
    a: Positive = Field(description="semi-axis of the cross-section along x [m], > 0")
    b: Positive | None = Field(None, description="semi-axis along y [m], > 0 (default a)")
    m: Exponent = Field(
        2.0, description=f"exponent of the cross-section (eq. 47), {M_RANGE[0]:g} to {M_RANGE[1]:g}"
    )
    height: Positive = Field(description="length along z [m], a number > 0")


class SuperEllipseObject(_Object):
    """The paper's planar plate bounded by the superellipse of eq. 47."""

    shape: Literal["superellipse"] = Field(description="the kind of object")
    a: Positive = Field(description="semi-axis along x [m], a number > 0")
    b: Positive | None = Field(None, description="semi-axis along y [m], > 0 (default a)")
    m: Exponent = Field(
        description=f"exponent of eq. 47, {M_RANGE[0]:g} to {M_RANGE[1]:g} (m = 2/3: the astroid)"
    )
    thickness: Positive | None = Field(None, description="plate thickness [m] (default a/10)")


#: The model of each ``object.shape``.
OBJECT_MODELS: dict[str, type[_Object]] = {
    "sphere": SphereObject,
    "box": BoxObject,
    "cylinder": CylinderObject,
    "superellipse": SuperEllipseObject,
}


def _object_tag(value: Any) -> str | None:
    if isinstance(value, Mapping):
        shape = value.get("shape")
        return f"~{shape}" if isinstance(shape, str) else None
    shape = getattr(value, "shape", None)
    return f"~{shape}" if isinstance(value, _Object) and isinstance(shape, str) else None


ObjectConfig = Annotated[
    Annotated[SphereObject, Tag("~sphere")]
    | Annotated[BoxObject, Tag("~box")]
    | Annotated[CylinderObject, Tag("~cylinder")]
    | Annotated[SuperEllipseObject, Tag("~superellipse")],
    Discriminator(_object_tag),
]


# -- contacts ----------------------------------------------------------------------------------
class DirectionContacts(_Model):
    """Contacts where rays from the centre of mass leave the surface (one per finger)."""

    directions: Rows = Field(description="rays from the centre of mass, object frame, (n, 3)")

    @field_validator("directions")
    @classmethod
    def _non_zero(cls, rows: list[list[float]]) -> list[list[float]]:
        for i, d in enumerate(rows):
            if not any(d):
                raise ValueError(f"row {i} is the zero vector; expected a non-zero direction")
        return rows


class ExplicitContacts(_Model):
    """Contact points and inward unit normals in the object frame (and optionally the forces)."""

    points: Rows = Field(description="contact points from the centre of mass [m], (n, 3)")
    normals: Rows = Field(description="inward unit normals, object frame, (n, 3)")
    forces: Rows | None = Field(
        None, description="given finger forces on the object [N], (n, 3): analysed, not planned"
    )

    @field_validator("normals")
    @classmethod
    def _unit(cls, rows: list[list[float]]) -> list[list[float]]:
        for i, n in enumerate(rows):
            norm = math.sqrt(sum(x * x for x in n))
            if abs(norm - 1.0) > UNIT_TOL:
                raise ValueError(
                    f"expected unit vectors (| |n| - 1 | <= {UNIT_TOL:g}), row {i} has norm "
                    f"{norm:.7g}; normals are not normalised for you"
                )
        return rows


class SuperellipseContacts(_Model):
    """The paper's symmetric four-finger placement at grasping angle ψ (§5, eqs. 48–52)."""

    placement: Literal["superellipse"] = Field(
        description="the paper's symmetric placement on a superellipse cross-section"
    )
    psi: Real = Field(ge=0.0, le=0.5 * math.pi, description="grasping angle ψ in [0, π/2] [rad]")
    fn: Number | None = Field(None, description="normal force f_n of eq. 52 [N]")
    ft: Number | None = Field(None, description="tangential force f_t of eq. 52 [N]")
    forces: Literal["given", "planned"] | None = Field(
        None,
        description="'given' (analyse f_n n_i + f_t τ_i) or 'planned' (default: given "
        "when fn or ft is set)",
    )

    @property
    def given(self) -> bool:
        """Whether the forces of eq. 52 are analysed (rather than planned)."""
        return self.forces == "given" or (
            self.forces is None and (self.fn is not None or self.ft is not None)
        )


def _contacts_tag(value: Any) -> str | None:
    if isinstance(value, str):
        return "~default" if value == "default" else "~unknown"
    if isinstance(value, BaseModel):
        return {
            DirectionContacts: "~directions",
            ExplicitContacts: "~explicit",
            SuperellipseContacts: "~placement",
        }.get(type(value))
    if not isinstance(value, Mapping):
        return None
    kinds = [
        k
        for k, keys in (
            ("~placement", ("placement", "psi")),
            ("~directions", ("directions",)),
            ("~explicit", ("points", "normals")),
        )
        if any(key in value for key in keys)
    ]
    if len(kinds) > 1:
        return "~several"
    return kinds[0] if kinds else None


ContactsConfig = Annotated[
    Annotated[Literal["default"], Tag("~default")]
    | Annotated[DirectionContacts, Tag("~directions")]
    | Annotated[ExplicitContacts, Tag("~explicit")]
    | Annotated[SuperellipseContacts, Tag("~placement")],
    Discriminator(_contacts_tag),
]
#: The forms of the ``contacts`` section, as error messages list them.
CONTACT_FORMS = (
    "'default' (the hand's grasp hint), {directions: [[x, y, z], ...]}, "
    "{points: [...], normals: [...]} or {placement: superellipse, psi: ..., fn: ..., ft: ...}"
)


# -- loads, gains and the controller -----------------------------------------------------------
class ForcesConfig(_Model):
    """Bounds and objective of the force planner (:func:`~handctrl.plan_forces`)."""

    f_min: PerContactNonNegative = Field(0.1, description="least normal force per contact [N]")
    f_max: PerContactPositive | None = Field(
        None, description="largest normal force per contact [N] (default: unbounded)"
    )
    grip: PerContactNonNegative | None = Field(
        None, description="reference grip: each finger pushes this hard along its normal [N]"
    )
    margin: NonNegative = Field(0.0, description="least stiffness eigenvalue [N·m/rad], >= 0")
    cone_margin: PerContactNonNegative = Field(
        0.0, description="least distance of each force to its friction cone surface [N], >= 0"
    )
    objective: Literal["norm", "margin"] = Field(
        "norm", description="'norm' (closest to the grip) or 'margin' (most stable; needs f_max)"
    )
    stability: Flag = Field(True, description="enforce the L-S-V conditions (true/false)")
    solver: str = Field("daqp", description="QP backend: daqp, proxqp or a qpsolvers name")
    facets: Annotated[int, Strict(), Field(ge=3)] = Field(
        8, description="facets of the inner friction pyramid, an integer >= 3"
    )

    @model_validator(mode="after")
    def _margin_needs_bound(self) -> ForcesConfig:
        if self.objective == "margin" and self.f_max is None:
            raise ValueError("objective 'margin' needs a finite f_max")
        return self


class DisturbanceConfig(_Model):
    """One simultaneous disturbance the gains must survive (:func:`~handctrl.gain_bounds`)."""

    translation: NonNegative = Field(0.0, description="translation radius |Δx| [m], >= 0")
    rotation: Annotated[Real, Field(ge=0.0, lt=math.pi)] = Field(
        0.0, description="rotation about any axis through O [rad], in [0, π)"
    )


class ControllerConfig(_Model):
    """The hand controller of the demo run (:class:`~handctrl.HandController`)."""

    kp: Positive | None = Field(None, description="fingertip stiffness [N/m] (default: planned)")
    kv: NonNegative | None = Field(None, description="fingertip damping [N·s/m] (default: planned)")
    null_kp: NonNegative = Field(0.05, description="posture stiffness [N·m/rad], >= 0")
    null_kv: NonNegative = Field(0.002, description="posture damping [N·m·s/rad], >= 0")
    mode: Literal["cartesian", "joint"] = Field("cartesian", description="'cartesian' or 'joint'")
    control_point: Literal["pad", "contact"] = Field(
        "pad", description="drive the pad centres ('pad') or the contact points ('contact')"
    )
    duration: Positive = Field(0.5, description="length of the demo run [s], > 0")
    dt: Positive = Field(1e-3, description="control period [s], > 0")


# -- given forces (handctrl analyze) -----------------------------------------------------------
class ForcesFile(_Model):
    """A file of given contact points and forces (``handctrl analyze FILE``), not a scenario."""

    name: str | None = Field(None, description="a short name (default: the file name)")
    description: str = Field("", description="free text")
    points: Rows = Field(
        description="contact points ρ_i from the centre of mass O [m], (n, 3), object frame"
    )
    forces: Rows = Field(
        description="forces applied by the fingers on the object [N], (n, 3), object frame"
    )
    wrench: Annotated[list[Number], Field(min_length=6, max_length=6)] | None = Field(
        None,
        description="the external wrench besides the fingers [N, N·m]: force (3) and moment "
        "about O (3); default none (the forces alone must balance)",
    )
    planar: Flag = Field(False, description="judge in-plane rotation only (true/false)")


# -- the scenario ------------------------------------------------------------------------------
class ScenarioConfig(_Model):
    """A validated scenario (see the module docstring); :attr:`source` is the file it came from."""

    name: str | None = Field(None, description="a short name (default: the file name)")
    description: str = Field("", description="free text")
    object: ObjectConfig = Field(description="the grasped object: a mapping with a shape")
    hand: str | None = Field(None, description="a hand of the registry, or null")
    contacts: ContactsConfig = Field(description=CONTACT_FORMS)
    friction: PerContactNonNegative = Field(
        description="Coulomb friction μ >= 0, one number or one per contact"
    )
    torsional_friction: PerContactNonNegative | None = Field(
        None,
        description="soft contacts: torsional friction γ >= 0 [m], one number or one per "
        "contact, with |τ_i| <= γ_i f_n,i for the torsion τ_i about each normal (the "
        "soft-finger model); the planner plans the torsions and the gains get them (default: "
        "none, hard point contacts)",
    )
    gravity: Vec3 = Field(
        default_factory=lambda: [0.0, 0.0, -9.81],
        description="gravity in the palm frame [m/s²], three numbers",
    )
    planar: Flag = Field(False, description="in-plane problem (true/false)")
    fingers: Annotated[list[str], Field(min_length=1)] | None = Field(
        None,
        description="the fingers that touch the object, a subset of the hand's in any order "
        "(e.g. [thumb, index, middle]); the others are idle (default: every finger)",
    )
    contact_model: ContactModel | None = Field(
        None,
        description="how a finger touches the object in the gain window: 'point' (the paper's "
        "point contacts, eqs. 61–80; the default), 'rolling' (the hand's fingertip pads "
        "rolling on the curved surface, driven by the controller's 6×6 fingertip stiffness; "
        "needs a hand) or 'soft' (below). Point stays the default: in the MuJoCo proof "
        "(docs/results/mujoco_proof.md, Allegro, 24 grasps) the measured transition k* lay "
        "below the point bound in every case (k* <= 0.83× of it); with the pads spinning freely on the object "
        "the rolling bound is within ±15 % of k* in 22 of 24, and with MuJoCo's default "
        "torsional friction, which holds the spin in part, k* lies between the rolling bounds "
        "of a free and a held spin. 'soft': point contacts with torsional friction (needs "
        "torsional_friction): each contact's spin is locked, so the fingers' rotational "
        "stiffness about the normals holds the object (a two-finger pinch no longer spins "
        "freely about its axis); a bare grasp needs rotational_stiffness, a hand's comes from "
        "its controller at the contact points (controller.control_point: contact)",
    )
    rotational_stiffness: PerContactNonNegative | None = Field(
        None,
        description="contact_model: soft on a bare grasp (hand: null): each finger's "
        "rotational stiffness at its contact per unit k_p [m²], one number or one per contact; "
        "the finger then resists a rotation with k_p × this [N·m/rad] about every axis (the "
        "part about the normal is what a soft contact transmits), e.g. 1.44e-4 = (12 mm)²: as "
        "stiff as the translation at a 12 mm arm. Required there; refused with a hand (its "
        "controller gives it); used by the soft model only",
    )
    forces: ForcesConfig = Field(
        default_factory=ForcesConfig,  # type: ignore[arg-type]
        description="the force planner's bounds and objective",
    )
    disturbance: DisturbanceConfig = Field(
        default_factory=DisturbanceConfig,  # type: ignore[arg-type]
        description="the disturbance the finger gains must survive",
    )
    controller: ControllerConfig | None = Field(None, description="the demo run (hands only)")

    _source: str | None = PrivateAttr(None)
    _lines: Mapping[KeyPath, int] = PrivateAttr(default_factory=dict)

    @field_validator("fingers")
    @classmethod
    def _distinct(cls, names: list[str] | None) -> list[str] | None:
        if names is not None and len(set(names)) != len(names):
            twice = sorted({f for f in names if names.count(f) > 1})
            raise ValueError(f"each finger at most once, got {', '.join(twice)} more than once")
        return names

    @field_validator("hand")
    @classmethod
    def _known_hand(cls, name: str | None) -> str | None:
        from handctrl.hand import known_hands

        if name is not None and name not in known_hands():
            raise ValueError(f"unknown hand {name!r}; known hands: {', '.join(known_hands())}")
        return name

    def locate(self, file: str | None, lines: Mapping[KeyPath, int]) -> ScenarioConfig:
        """Remember the file this scenario was read from and the line of every key path (the
        loader calls it once, right after validation); returns the config itself.
        """
        self._source = file
        self._lines = dict(lines)
        return self

    @property
    def source(self) -> str | None:
        """The file this scenario was read from (None if built from a mapping)."""
        return self._source

    @property
    def title(self) -> str:
        """``name``, else the file's stem, else ``"scenario"``."""
        if self.name:
            return self.name
        return Path(self._source).stem if self._source else "scenario"

    def error(self, field: str, message: str) -> ConfigError:
        """A ConfigError about ``field`` (e.g. ``"contacts.points[1]"``) of this scenario: it
        names the file and, when known, the line of the field (or of its nearest parent).
        """
        line = line_of(key_path(field), self._lines)
        return ConfigError(message, file=self._source, field=field, line=line)
