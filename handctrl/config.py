r"""Scenario files: the YAML schema of a grasp scenario, and loading with one clear error.

A scenario names an object (shape, size, mass, pose in the palm frame), a hand from the registry
(or none: a bare point-contact grasp), the contacts, friction, gravity, force bounds, the
disturbance the finger gains must survive and, for a hand, the controller of the demo run. The
shipped scenarios live in ``configs/`` (:func:`configs_dir`); every file there is commented and
shows the schema by example. The fields, with units:

.. code-block:: yaml

    name: my_scenario                   # optional (default: the file name)
    description: free text
    object:                             # shape: sphere | box | cylinder | superellipse
      shape: sphere
      radius: 0.04                      # [m]   box: size [x, y, z]; cylinder: a, b, m, height;
      mass: 0.2                         # [kg]  superellipse (planar plate): a, b, m, thickness
      pose:                             # object frame (centre of mass) in the palm frame
        position: [0.09, 0.0, 0.02]     # [m]
        rpy: [0.0, 0.0, 0.0]            # [rad] R = Rz(yaw) Ry(pitch) Rx(roll); or quaternion
    hand: allegro_right                 # a registry name (robots/), or null
    contacts: default                   # or {directions: [...]}, {points: [...], normals: [...]},
                                        # or {placement: superellipse, psi: ..., fn: ..., ft: ...}
    friction: 0.8                       # μ >= 0, one number or one per contact
    gravity: [0.0, 0.0, -9.81]          # [m/s²] in the palm frame
    planar: false                       # in-plane problem (points in the object's xy plane)
    forces: {f_min: 0.1, f_max: 5.0, grip: 1.0, margin: 0.0, objective: norm}
    disturbance: {translation: 0.0005, rotation: 0.0}     # [m], [rad]
    controller: {kp: null, kv: null, null_kp: 0.05, null_kv: 0.002, duration: 0.5}

Validation happens in two passes: the schema (types, ranges, unknown keys — every mapping forbids
keys it does not know) and the cross-field rules (counts, units of normals, what needs a hand).
Any problem raises **one** :class:`~handctrl.errors.ConfigError` naming the file, the field path
(``contacts.normals[1]``), what was expected and the line of the file; further problems are
counted in the same message. Numbers are read as YAML 1.2 does (``1e-3`` is a number, not a
string), and a key given twice is an error.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import os
import re
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Strict,
    Tag,
    ValidationError,
    field_validator,
    model_validator,
)

from ._validation import UNIT_TOL, FloatArray
from .errors import ConfigError

__all__ = [
    "BoxObject",
    "ControllerConfig",
    "CylinderObject",
    "DirectionContacts",
    "DisturbanceConfig",
    "ExplicitContacts",
    "ForcesConfig",
    "Pose",
    "ScenarioConfig",
    "SphereObject",
    "SuperEllipseObject",
    "SuperellipseContacts",
    "configs_dir",
    "find_config",
    "known_configs",
    "load_config",
    "parse_config",
]

# -- field types -------------------------------------------------------------------------------
Number = Annotated[float, Strict()]  # an int or a float; never a string or a bool
Positive = Annotated[float, Strict(), Field(gt=0.0)]
NonNegative = Annotated[float, Strict(), Field(ge=0.0)]
Flag = Annotated[bool, Strict()]
Vec3 = Annotated[list[Number], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[Number], Field(min_length=4, max_length=4)]
Rows = Annotated[list[Vec3], Field(min_length=1)]
_Path = tuple[str | int, ...]  # a key path in the file, e.g. ("contacts", "points", 1)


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
            x, y, z, w = self.quaternion
            return np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                    [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                    [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
                ]
            )
        r, p, yaw = self.rpy if self.rpy is not None else (0.0, 0.0, 0.0)
        cr, sr, cp, sp, cy, sy = (
            math.cos(r),
            math.sin(r),
            math.cos(p),
            math.sin(p),
            math.cos(yaw),
            math.sin(yaw),
        )
        Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
        Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
        Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
        return Rz @ Ry @ Rx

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
    shape: Literal["sphere"]
    radius: Positive = Field(description="the sphere's radius [m], a number > 0")


class BoxObject(_Object):
    shape: Literal["box"]
    size: Annotated[list[Positive], Field(min_length=3, max_length=3)] = Field(
        description="full edge lengths [x, y, z] [m], three numbers > 0"
    )


class CylinderObject(_Object):
    shape: Literal["cylinder"]
    a: Positive = Field(description="semi-axis of the cross-section along x [m], > 0")
    b: Positive | None = Field(None, description="semi-axis along y [m], > 0 (default a)")
    m: Positive = Field(2.0, description="exponent of the cross-section (eq. 47), > 0")
    height: Positive = Field(description="length along z [m], a number > 0")


class SuperEllipseObject(_Object):
    shape: Literal["superellipse"]
    a: Positive = Field(description="semi-axis along x [m], a number > 0")
    b: Positive | None = Field(None, description="semi-axis along y [m], > 0 (default a)")
    m: Positive = Field(description="exponent of eq. 47, > 0 (m = 2/3: the astroid)")
    thickness: Positive | None = Field(None, description="plate thickness [m] (default a/10)")


_OBJECTS: dict[str, type[_Object]] = {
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

    placement: Literal["superellipse"]
    psi: Number = Field(ge=0.0, le=0.5 * math.pi, description="grasping angle ψ in [0, π/2] [rad]")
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
_CONTACT_FORMS = (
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
    rotation: Annotated[float, Strict(), Field(ge=0.0, lt=math.pi)] = Field(
        0.0, description="rotation about any axis through O [rad], in [0, π)"
    )


class ControllerConfig(_Model):
    """The hand controller of the demo run (:class:`~handctrl.controller.HandController`)."""

    kp: Positive | None = Field(None, description="fingertip stiffness [N/m] (default: planned)")
    kv: NonNegative | None = Field(None, description="fingertip damping [N·s/m] (default: planned)")
    null_kp: NonNegative = Field(0.05, description="posture stiffness [N·m/rad], >= 0")
    null_kv: NonNegative = Field(0.002, description="posture damping [N·m·s/rad], >= 0")
    mode: Literal["cartesian", "joint"] = Field("cartesian", description="'cartesian' or 'joint'")
    duration: Positive = Field(0.5, description="length of the demo run [s], > 0")
    dt: Positive = Field(1e-3, description="control period [s], > 0")


# -- the scenario ------------------------------------------------------------------------------
class ScenarioConfig(_Model):
    """A validated scenario (see the module docstring); :attr:`source` is the file it came from."""

    name: str | None = Field(None, description="a short name (default: the file name)")
    description: str = Field("", description="free text")
    object: ObjectConfig = Field(description="the grasped object: a mapping with a shape")
    hand: str | None = Field(None, description="a hand of the registry, or null")
    contacts: ContactsConfig = Field(description=_CONTACT_FORMS)
    friction: PerContactNonNegative = Field(
        description="Coulomb friction μ >= 0, one number or one per contact"
    )
    gravity: Vec3 = Field(
        default_factory=lambda: [0.0, 0.0, -9.81],
        description="gravity in the palm frame [m/s²], three numbers",
    )
    planar: Flag = Field(False, description="in-plane problem (true/false)")
    forces: ForcesConfig = Field(default_factory=ForcesConfig)  # type: ignore[arg-type]
    disturbance: DisturbanceConfig = Field(default_factory=DisturbanceConfig)  # type: ignore[arg-type]
    controller: ControllerConfig | None = Field(None, description="the demo run (hands only)")

    _source: str | None = PrivateAttr(None)
    _lines: Mapping[_Path, int] = PrivateAttr(default_factory=dict)

    @field_validator("hand")
    @classmethod
    def _known_hand(cls, name: str | None) -> str | None:
        from .hand import known_hands

        if name is not None and name not in known_hands():
            raise ValueError(f"unknown hand {name!r}; known hands: {', '.join(known_hands())}")
        return name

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
        names the file and, when known, the line of the field (or of its nearest parent)."""
        path = tuple(
            int(part[1:-1]) if part.startswith("[") else part
            for part in re.findall(r"\[\d+\]|[^.\[\]]+", field)
        )
        return ConfigError(message + _line_of(path, self._lines), file=self._source, field=field)


# -- where the scenarios live ------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def configs_dir() -> Path:
    """The folder of the shipped scenarios: the package data ``handctrl.configs`` (a wheel
    install), else ``configs/`` next to the package (a source checkout or an editable install)."""
    candidates = []
    try:
        spec = importlib.util.find_spec("handctrl.configs")
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.submodule_search_locations:
        candidates += [Path(p) for p in spec.submodule_search_locations]
    candidates.append(Path(__file__).resolve().parent.parent / "configs")
    for path in candidates:
        if any(path.glob("*.yaml")):
            return path
    raise ConfigError(
        f"the shipped scenarios (configs/*.yaml) were not found; looked in "
        f"{[str(c) for c in candidates]}",
        field="configs",
    )


def known_configs() -> tuple[str, ...]:
    """Names of the shipped scenarios (``find_config(name)``)."""
    return tuple(sorted(p.stem for p in configs_dir().glob("*.yaml")))


def find_config(name_or_path: str | os.PathLike[str]) -> Path:
    """The scenario file for a path, or for a bare name such as ``"allegro_sphere"`` (looked up
    in :func:`configs_dir`). An unknown name raises a ConfigError listing the shipped ones."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    if not (os.sep in text or "/" in text or path.suffix in (".yaml", ".yml")):
        candidate = configs_dir() / f"{text}.yaml"
        if candidate.is_file():
            return candidate
    raise ConfigError(
        f"no such scenario file; give a path or one of the shipped names: "
        f"{', '.join(known_configs())}",
        file=text,
    )


# -- YAML with line numbers --------------------------------------------------------------------
class _Loader(yaml.SafeLoader):
    """SafeLoader that reads ``1e-3`` as a number (YAML 1.2), as people write it."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^[-+]?(?:(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)
            |\.[0-9_]+(?:[eE][-+]?[0-9]+))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def _lines(
    node: yaml.Node, file: str, path: _Path = (), out: dict[_Path, int] | None = None
) -> dict[_Path, int]:
    """Line (1-based) of every key and list item; a key given twice raises a ConfigError."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        seen: set[Any] = set()
        for key, value in node.value:
            k = key.value
            if k in seen:
                raise ConfigError(
                    f"key {k!r} is given twice (line {key.start_mark.line + 1})",
                    file=file,
                    field=_dotted((*path, k)),
                )
            seen.add(k)
            out[(*path, k)] = key.start_mark.line + 1
            _lines(value, file, (*path, k), out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out[(*path, i)] = item.start_mark.line + 1
            _lines(item, file, (*path, i), out)
    return out


def _dotted(path: typing.Sequence[str | int]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


# -- error messages ----------------------------------------------------------------------------
#: The model of each tag of the tagged unions (object shapes, contact forms).
_VARIANTS: dict[str, type[BaseModel]] = {
    **{f"~{name}": cls for name, cls in _OBJECTS.items()},
    "~directions": DirectionContacts,
    "~explicit": ExplicitContacts,
    "~placement": SuperellipseContacts,
}


def _field_info(raw_loc: typing.Sequence[Any]) -> tuple[type[BaseModel] | None, Any]:
    """The model holding the last element of ``raw_loc`` and that field's FieldInfo."""
    cls: type[BaseModel] | None = ScenarioConfig
    info = None
    for part in raw_loc:
        if isinstance(part, str) and part.startswith("~"):
            cls = _VARIANTS.get(part, cls)
            continue
        if cls is None or not isinstance(part, str) or part not in cls.model_fields:
            return (cls if isinstance(part, str) else None), None
        info = cls.model_fields[part]
        cls = _model_in(info.annotation)
    return cls, info


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if typing.get_origin(annotation) in (Union, types.UnionType) and len(args) == 1:
        return _model_in(args[0])
    return None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(error: Any) -> tuple[str, str]:
    """(field path, message) of one pydantic error."""
    raw = tuple(error["loc"])
    loc = [p for p in raw if not (isinstance(p, str) and p.startswith("~"))]
    kind, got = error["type"], error.get("input")
    if kind == "union_tag_not_found" or kind == "union_tag_invalid":
        if loc and loc[-1] == "object":
            shape = got.get("shape") if isinstance(got, Mapping) else None
            if not isinstance(got, Mapping):
                return _dotted(loc), f"expected a mapping with a shape, got {_short(got)}"
            return _dotted([*loc, "shape"]), (
                f"expected one of {', '.join(_OBJECTS)}, got {_short(shape)}"
                if shape is not None
                else f"missing; expected one of {', '.join(_OBJECTS)}"
            )
        if error.get("ctx", {}).get("tag") == "~several":
            return _dotted(loc), f"give exactly one of {_CONTACT_FORMS}; got keys {list(got)}"
        return _dotted(loc), f"expected {_CONTACT_FORMS}; got {_short(got)}"
    owner, info = _field_info(raw)
    field = _dotted(loc)
    if kind == "extra_forbidden":
        allowed = sorted(owner.model_fields) if owner is not None else []
        return field, f"unknown key; allowed keys here: {', '.join(allowed)}"
    expected = f" (expected {info.description})" if info is not None and info.description else ""
    if kind == "missing":
        return field, f"required field is missing{expected}"
    message = str(error["msg"]).removeprefix("Value error, ")
    if kind in (
        "float_type",
        "int_type",
        "bool_type",
        "string_type",
        "list_type",
        "model_type",
        "model_attributes_type",
        "literal_error",
        "too_short",
        "too_long",
        "greater_than",
        "greater_than_equal",
        "less_than",
        "less_than_equal",
        "int_from_float",
    ):
        return field, f"{message[0].lower()}{message[1:]}, got {_short(got)}{expected}"
    return field, message


def _line_of(path: _Path, lines: Mapping[_Path, int]) -> str:
    """`` (line k)`` of the path or of its nearest parent in the file ("" if unknown)."""
    for cut in range(len(path), 0, -1):
        if path[:cut] in lines:
            return f" (line {lines[path[:cut]]})"
    return ""


def _config_error(
    exc: ValidationError, file: str | None, lines: Mapping[_Path, int]
) -> ConfigError:
    errors = exc.errors()
    described = [_describe(e) for e in errors]
    field, message = described[0]
    raw = tuple(p for p in errors[0]["loc"] if not (isinstance(p, str) and p.startswith("~")))
    message += _line_of(raw, lines)
    others = sorted({f for f, _ in described[1:] if f != field})
    if others:
        message += f"; also: {', '.join(others)}"
    return ConfigError(message, file=file, field=field)


# -- loading -----------------------------------------------------------------------------------
def parse_config(
    data: Any, *, file: str | None = None, lines: Mapping[_Path, int] | None = None
) -> ScenarioConfig:
    """Validate a mapping (e.g. parsed YAML) as a :class:`ScenarioConfig`.

    ``file`` names the source in error messages; ``lines`` maps key paths to line numbers.
    """
    if isinstance(data, ScenarioConfig):
        return data
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"expected a mapping of scenario fields, got {type(data).__name__}", file=file
        )
    try:
        config = ScenarioConfig.model_validate(dict(data))
    except ValidationError as exc:
        raise _config_error(exc, file, lines or {}) from None
    config._source = file
    config._lines = dict(lines or {})
    _check(config)
    return config


def load_config(name_or_path: str | os.PathLike[str]) -> ScenarioConfig:
    """Read and validate a scenario file: a path, or a shipped name (:func:`find_config`)."""
    path = find_config(name_or_path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read the file: {exc}", file=file) from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        data = None if node is None else loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"not valid YAML: {problem}{where}", file=file) from None
    finally:
        loader.dispose()
    lines = {} if node is None else _lines(node, file)
    return parse_config(data, file=file, lines=lines)


# -- cross-field rules -------------------------------------------------------------------------
def _count(value: Any) -> int | None:
    return len(value) if isinstance(value, list) else None


def _check(cfg: ScenarioConfig) -> None:
    """The rules that span fields; each problem is one ConfigError naming its field."""

    def fail(field: str, message: str) -> None:
        raise cfg.error(field, message)

    c, obj = cfg.contacts, cfg.object
    n: int | None = None
    if c == "default":
        if cfg.hand is None:
            fail("contacts", "'default' uses the hand's grasp hint: it needs a hand")
    elif isinstance(c, DirectionContacts):
        n = len(c.directions)
        if cfg.planar:
            for i, d in enumerate(c.directions):
                if d[2] != 0.0:
                    fail(f"contacts.directions[{i}]", "planar: expected z = 0")
    elif isinstance(c, ExplicitContacts):
        n = len(c.points)
        for name in ("normals", "forces"):
            rows = getattr(c, name)
            if rows is not None and len(rows) != n:
                fail(f"contacts.{name}", f"expected {n} rows (one per point), got {len(rows)}")
        if cfg.planar:
            for i, p in enumerate(c.points):
                if p[2] != 0.0:
                    fail(f"contacts.points[{i}]", "planar: expected z = 0")
    elif isinstance(c, SuperellipseContacts):
        n = 4
        if not isinstance(obj, (SuperEllipseObject, CylinderObject)):
            fail(
                "contacts.placement",
                f"the superellipse placement needs an object of shape "
                f"superellipse or cylinder, got {obj.shape}",
            )
        if c.forces == "given" and c.fn is None and c.ft is None:
            fail("contacts.fn", "forces: given needs fn and/or ft [N] (eq. 52)")
        if c.forces == "planned" and (c.fn is not None or c.ft is not None):
            fail(
                "contacts.fn" if c.fn is not None else "contacts.ft",
                "fn/ft are the given forces of eq. 52; with forces: planned set forces.grip",
            )
    if n is not None:
        for field, value in (
            ("friction", cfg.friction),
            ("forces.f_min", cfg.forces.f_min),
            ("forces.f_max", cfg.forces.f_max),
            ("forces.grip", cfg.forces.grip),
        ):
            k = _count(value)
            if k is not None and k != n:
                fail(field, f"expected one number or {n} (one per contact), got {k}")
    if cfg.controller is not None and cfg.hand is None:
        fail("controller", "the controller drives a hand: set hand, or remove controller")
    if isinstance(obj, SuperEllipseObject) and not cfg.planar:
        fail(
            "planar",
            "a superellipse object is the paper's planar plate: set planar: true "
            "(or use shape: cylinder for the spatial case)",
        )
