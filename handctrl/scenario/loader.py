r"""Reading scenario files: find them, read YAML with line numbers, validate, and one clear error.

A scenario names an object (shape, size, mass, pose in the palm frame), a hand from the registry
(or none: a bare point-contact grasp), the contacts, friction, gravity, force bounds, the
disturbance the finger gains must survive and, for a hand, the controller of the demo run. The
shipped scenarios live in ``configs/`` (:func:`configs_dir`); every file there is commented and
shows the schema by example. The fields, with units (the models are in
:mod:`handctrl.scenario.schema`):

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

YAML is read with a loader that takes ``1e-3`` for a number (as YAML 1.2 does) and records the
line (1-based) of every key and list item; a key given twice is an error. Validation happens in
two passes: the schema (types, ranges, unknown keys — every mapping forbids keys it does not
know) and the cross-field rules (counts, units of normals, what needs a hand). Any problem raises
**one** :class:`~handctrl.errors.ConfigError` naming the file, the field path
(``contacts.normals[1]``), what was expected (the field's description) and the line of the file;
further problems are counted in the same message.
"""

from __future__ import annotations

import functools
import os
import re
import types
import typing
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import yaml
from pydantic import BaseModel, ValidationError

from handctrl._resources import package_data_dir
from handctrl._validation import MAGNITUDE
from handctrl.errors import ConfigError
from handctrl.scenario.schema import (
    CONTACT_FORMS,
    OBJECT_MODELS,
    CylinderObject,
    DirectionContacts,
    ExplicitContacts,
    ForcesFile,
    KeyPath,
    ScenarioConfig,
    SuperellipseContacts,
    SuperEllipseObject,
    dotted,
    key_path,
    line_of,
)

__all__ = [
    "check_per_contact",
    "configs_dir",
    "find_config",
    "is_forces_file",
    "known_configs",
    "load_config",
    "load_forces_file",
    "parse_config",
    "parse_forces_file",
    "read_yaml",
]


# -- where the scenarios live ------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def configs_dir() -> Path:
    """The folder of the shipped scenarios: the package data ``handctrl.configs`` (a wheel
    install), else ``configs/`` next to the package (a source checkout or an editable install).
    """
    path, candidates = package_data_dir("handctrl.configs", "configs")
    if path is not None:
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
    in :func:`configs_dir`). An unknown name raises a ConfigError listing the shipped ones.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    if not (os.sep in text or "/" in text or path.suffix in (".yaml", ".yml")):
        candidate = configs_dir() / f"{text}.yaml"
        if candidate.is_file():
            return candidate
    named = "" if text.strip() else f" {text!r}"
    raise ConfigError(
        f"no such scenario file{named}; give a path or one of the shipped names: "
        f"{', '.join(known_configs())}",
        file=text if text.strip() else None,
    )


# -- loading -----------------------------------------------------------------------------------
def parse_config(
    data: Any, *, file: str | None = None, lines: Mapping[KeyPath, int] | None = None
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
    config.locate(file, lines or {})
    _check(config)
    return config


def load_config(name_or_path: str | os.PathLike[str]) -> ScenarioConfig:
    """Read and validate a scenario file: a path, or a shipped name (:func:`find_config`)."""
    path = find_config(name_or_path)
    data, lines = read_yaml(path)
    return parse_config(data, file=str(path), lines=lines)


def read_yaml(path: str | os.PathLike[str]) -> tuple[Any, dict[KeyPath, int]]:
    """Read a YAML (or JSON) file: its data, and the line (1-based) of every key and list item.

    Numbers such as ``1e-3`` are read as numbers (YAML 1.2). Raises a
    :class:`~handctrl.errors.ConfigError` naming the file when it cannot be read, is not UTF-8
    text (the offending byte and its line), is not valid YAML (line and column), or gives a key
    twice.
    """
    file = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read the file: {exc.strerror or exc}", file=file) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ConfigError(
            f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line}, column {column}; "
            f"save the file as UTF-8",
            file=file,
        ) from None
    loader = None
    try:
        loader = _Loader(text)  # (the reader refuses control characters here)
        node = loader.get_single_node()
        data = None if node is None else loader.construct_document(node)
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        raise ConfigError(
            f"not valid YAML: character {exc.character!r} is not allowed (line {line})", file=file
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = " ".join((getattr(exc, "problem", None) or str(exc)).split())
        raise ConfigError(f"not valid YAML: {problem}{where}", file=file) from None
    except RecursionError:
        raise ConfigError("not valid YAML: nested too deeply", file=file) from None
    finally:
        if loader is not None:
            loader.dispose()
    return data, ({} if node is None else _lines(node, file))


def is_forces_file(data: Any) -> bool:
    """Whether parsed YAML is a file of given points and forces (top-level ``points`` or
    ``forces`` and no ``object``), rather than a scenario.
    """
    return (
        isinstance(data, Mapping)
        and "object" not in data
        and bool({"points", "forces"} & set(data))
    )


def parse_forces_file(
    data: Any, *, file: str | None = None, lines: Mapping[KeyPath, int] | None = None
) -> ForcesFile:
    """Validate a mapping as a :class:`~handctrl.scenario.schema.ForcesFile` (points and forces
    for ``handctrl analyze``): one ConfigError naming the file, the field and its line.
    """
    lines = lines or {}
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"expected a mapping with points and forces, got {type(data).__name__}", file=file
        )
    try:
        forces_file = ForcesFile.model_validate(dict(data))
    except ValidationError as exc:
        raise _config_error(exc, file, lines, ForcesFile) from None
    n, m = len(forces_file.points), len(forces_file.forces)
    if m != n:
        raise ConfigError(
            f"expected {n} rows (one per point), got {m}",
            file=file,
            field="forces",
            line=line_of(("forces",), lines),
        )
    if forces_file.planar:
        for i, row in enumerate(forces_file.points):
            if row[2] != 0.0:
                raise ConfigError(
                    "planar: expected z = 0",
                    file=file,
                    field=f"points[{i}]",
                    line=line_of(("points", i), lines),
                )
    return forces_file


def load_forces_file(path: str | os.PathLike[str]) -> ForcesFile:
    """Read and validate a file of given points and forces (:func:`parse_forces_file`)."""
    data, lines = read_yaml(path)
    return parse_forces_file(data, file=str(path), lines=lines)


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
    node: yaml.Node, file: str, path: KeyPath = (), out: dict[KeyPath, int] | None = None
) -> dict[KeyPath, int]:
    """Line (1-based) of every key and list item; a key given twice raises a ConfigError."""
    out = {} if out is None else out
    if isinstance(node, yaml.MappingNode):
        seen: set[Any] = set()
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode):
                raise ConfigError(
                    f"a key must be a plain name, got a {key.id} (line {key.start_mark.line + 1})",
                    file=file,
                    field=dotted(path) or None,
                )
            k = key.value
            if k in seen:
                raise ConfigError(
                    f"key {k!r} is given twice (line {key.start_mark.line + 1})",
                    file=file,
                    field=dotted((*path, k)),
                )
            seen.add(k)
            out[(*path, k)] = key.start_mark.line + 1
            _lines(value, file, (*path, k), out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out[(*path, i)] = item.start_mark.line + 1
            _lines(item, file, (*path, i), out)
    return out


# -- pydantic's errors as one ConfigError ------------------------------------------------------
#: The model of each tag of the tagged unions (object shapes, contact forms).
_VARIANTS: dict[str, type[BaseModel]] = {
    **{f"~{name}": cls for name, cls in OBJECT_MODELS.items()},
    "~directions": DirectionContacts,
    "~explicit": ExplicitContacts,
    "~placement": SuperellipseContacts,
}

#: pydantic error types whose message reads well followed by ", got <value> (expected <field>)".
_TYPE_ERRORS = frozenset(
    {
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
        "finite_number",
    }
)


def _field_info(
    raw_loc: Sequence[Any], root: type[BaseModel]
) -> tuple[type[BaseModel] | None, Any]:
    """The model holding the last element of ``raw_loc`` (in ``root``) and that field's
    FieldInfo.
    """
    cls: type[BaseModel] | None = root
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


def _untagged(loc: Sequence[Any]) -> KeyPath:
    """A pydantic location without the tags of the tagged unions (``~sphere``, ``~list`` …)."""
    return tuple(p for p in loc if not (isinstance(p, str) and p.startswith("~")))


def _union_problem(loc: KeyPath, error: Any) -> tuple[str, str]:
    """(field path, message) of a value that matches no form of a tagged union."""
    got = error.get("input")
    if loc and loc[-1] == "object":
        if not isinstance(got, Mapping):
            return dotted(loc), f"expected a mapping with a shape, got {_short(got)}"
        shape = got.get("shape")
        return dotted([*loc, "shape"]), (
            f"expected one of {', '.join(OBJECT_MODELS)}, got {_short(shape)}"
            if shape is not None
            else f"missing; expected one of {', '.join(OBJECT_MODELS)}"
        )
    if error.get("ctx", {}).get("tag") == "~several":
        return dotted(loc), f"give exactly one of {CONTACT_FORMS}; got keys {list(got)}"
    return dotted(loc), f"expected {CONTACT_FORMS}; got {_short(got)}"


def _describe(error: Any, root: type[BaseModel]) -> tuple[str, str]:
    """(field path, message) of one pydantic error of the model ``root``."""
    raw = tuple(error["loc"])
    loc = _untagged(raw)
    kind = error["type"]
    if kind in ("union_tag_not_found", "union_tag_invalid"):
        return _union_problem(loc, error)
    owner, info = _field_info(raw, root)
    field = dotted(loc)
    if kind == "extra_forbidden":
        allowed = sorted(owner.model_fields) if owner is not None else []
        return field, f"unknown key; allowed keys here: {', '.join(allowed)}"
    expected = f" (expected {info.description})" if info is not None and info.description else ""
    if kind == "missing":
        return field, f"required field is missing{expected}"
    message = str(error["msg"]).removeprefix("Value error, ")
    bound = error.get("ctx", {})
    if kind in ("less_than_equal", "greater_than_equal") and MAGNITUDE in map(
        abs, (bound.get("le", 0.0), bound.get("ge", 0.0))
    ):
        what = f": {info.description}" if info is not None and info.description else ""
        got = _short(error.get("input"))
        return field, f"got {got}, expected a number within ±{MAGNITUDE:g} (SI units){what}"
    if kind in _TYPE_ERRORS:
        got = _short(error.get("input"))
        return field, f"{message[0].lower()}{message[1:]}, got {got}{expected}"
    return field, message


def _config_error(
    exc: ValidationError,
    file: str | None,
    lines: Mapping[KeyPath, int],
    root: type[BaseModel] = ScenarioConfig,
) -> ConfigError:
    """The first problem (its field, message and line) and the other fields with problems."""
    errors = exc.errors()
    described = [_describe(e, root) for e in errors]
    field, message = described[0]
    line = line_of(key_path(field), lines)
    others = sorted({f for f, _ in described[1:] if f != field})
    if others:
        message += f"; also: {', '.join(others)}"
    return ConfigError(message, file=file, field=field, line=line)


# -- cross-field rules -------------------------------------------------------------------------
def _contact_count(cfg: ScenarioConfig) -> int | None:
    """How many contacts the ``contacts`` section gives (None for the hand's default); raises
    a ConfigError for a rule of the section that spans fields.
    """
    c = cfg.contacts
    if c == "default":
        if cfg.hand is None:
            raise cfg.error("contacts", "'default' uses the hand's grasp hint: it needs a hand")
        return None
    if isinstance(c, DirectionContacts):
        rows, name = c.directions, "directions"
    elif isinstance(c, ExplicitContacts):
        rows, name = c.points, "points"
        for other in ("normals", "forces"):
            given = getattr(c, other)
            if given is not None and len(given) != len(rows):
                raise cfg.error(
                    f"contacts.{other}",
                    f"expected {len(rows)} rows (one per point), got {len(given)}",
                )
    else:
        assert isinstance(c, SuperellipseContacts)  # the union is exhaustive
        _check_superellipse(cfg, c)
        return 4
    if cfg.planar:
        for i, row in enumerate(rows):
            if row[2] != 0.0:
                raise cfg.error(f"contacts.{name}[{i}]", "planar: expected z = 0")
    return len(rows)


def _check_superellipse(cfg: ScenarioConfig, c: SuperellipseContacts) -> None:
    if not isinstance(cfg.object, (SuperEllipseObject, CylinderObject)):
        raise cfg.error(
            "contacts.placement",
            f"the superellipse placement needs an object of shape "
            f"superellipse or cylinder, got {cfg.object.shape}",
        )
    if c.forces == "given" and c.fn is None and c.ft is None:
        raise cfg.error("contacts.fn", "forces: given needs fn and/or ft [N] (eq. 52)")
    if c.forces == "planned" and (c.fn is not None or c.ft is not None):
        raise cfg.error(
            "contacts.fn" if c.fn is not None else "contacts.ft",
            "fn/ft are the given forces of eq. 52; with forces: planned set forces.grip",
        )


def check_per_contact(cfg: ScenarioConfig, n: int | None) -> None:
    """The per-contact fields of ``cfg`` for ``n`` contacts (None: not known yet, the hand's
    default contacts): one number or exactly ``n`` for ``friction``, ``forces.f_min``,
    ``forces.f_max``, ``forces.grip``, ``forces.cone_margin``, ``torsional_friction`` and
    ``rotational_stiffness``, and f_max >= f_min at every contact. A problem is one
    ConfigError naming the field (and its line).
    """
    f = cfg.forces
    if n is not None:
        for field, value in (
            ("friction", cfg.friction),
            ("forces.f_min", f.f_min),
            ("forces.f_max", f.f_max),
            ("forces.grip", f.grip),
            ("forces.cone_margin", f.cone_margin),
            ("torsional_friction", cfg.torsional_friction),
            ("rotational_stiffness", cfg.rotational_stiffness),
        ):
            if isinstance(value, list) and len(value) != n:
                raise cfg.error(
                    field, f"expected one number or {n} (one per contact), got {len(value)}"
                )
    if f.f_max is None:
        return
    lo = f.f_min if isinstance(f.f_min, list) else None
    hi = f.f_max if isinstance(f.f_max, list) else None
    if lo is not None and hi is not None and len(lo) != len(hi):
        return  # the count is checked above once n is known
    count = len(lo) if lo is not None else (len(hi) if hi is not None else 1)
    for i in range(count):
        a = lo[i] if lo is not None else f.f_min
        b = hi[i] if hi is not None else f.f_max
        if b < a:  # type: ignore[operator]
            field = f"forces.f_max[{i}]" if hi is not None else "forces.f_max"
            where = f" at contact {i}" if count > 1 else ""
            raise cfg.error(
                field, f"expected f_max >= f_min, got f_max = {b:g} N < f_min = {a:g} N{where}"
            )


def _check(cfg: ScenarioConfig) -> None:
    """The rules that span fields; each problem is one ConfigError naming its field."""
    check_per_contact(cfg, _contact_count(cfg))
    if cfg.fingers is not None and cfg.hand is None:
        raise cfg.error("fingers", "fingers are a hand's: set hand, or remove fingers")
    if cfg.rotational_stiffness is not None and cfg.hand is not None:
        raise cfg.error(
            "rotational_stiffness",
            "the fingers' rotational stiffness of a bare grasp's soft contacts: a hand's comes "
            "from its controller; remove rotational_stiffness (or set hand: null)",
        )
    if cfg.controller is not None and cfg.hand is None:
        raise cfg.error(
            "controller", "the controller drives a hand: set hand, or remove controller"
        )
    if isinstance(cfg.object, SuperEllipseObject) and not cfg.planar:
        raise cfg.error(
            "planar",
            "a superellipse object is the paper's planar plate: set planar: true "
            "(or use shape: cylinder for the spatial case)",
        )
