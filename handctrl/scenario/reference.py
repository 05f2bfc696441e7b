r"""The scenario format as documents: its JSON Schema and its reference page, both generated from
the pydantic models of :mod:`handctrl.scenario.schema`.

:func:`json_schema` is the JSON Schema (draft 2020-12) of scenario files, or of the
points-and-forces files of ``handctrl analyze`` (``handctrl schema [forces]``): editors and
``jsonschema`` validate a file against it. It checks types, ranges, required and unknown keys;
the rules that span fields (one number per contact, points on the surface, what needs a hand)
are checked when a file is loaded (:mod:`handctrl.scenario.loader`).

:func:`reference_markdown` is the reference page (``docs/scenario-format.md``, written by
``handctrl schema --markdown``): every section and every field with its type, unit, default
and meaning.
"""

from __future__ import annotations

import json
import re
from typing import Any

from pydantic import BaseModel

from handctrl._validation import MAGNITUDE, as_choice
from handctrl.scenario.schema import (
    CONTACT_FORMS,
    BoxObject,
    ControllerConfig,
    CylinderObject,
    DirectionContacts,
    DisturbanceConfig,
    ExplicitContacts,
    ForcesConfig,
    ForcesFile,
    Pose,
    ScenarioConfig,
    SphereObject,
    SuperellipseContacts,
    SuperEllipseObject,
)

__all__ = ["SCHEMA_DIALECT", "SCHEMA_KINDS", "json_schema", "reference_markdown"]

#: The JSON Schema dialect of :func:`json_schema`.
SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
#: The files :func:`json_schema` describes: their root model, title and description.
SCHEMA_KINDS: dict[str, tuple[type[BaseModel], str, str]] = {
    "scenario": (
        ScenarioConfig,
        "handctrl scenario",
        "A grasp to plan, size and run: the object, the hand (or none), the contacts, friction, "
        "gravity, the force planner's bounds, the disturbance the finger gains must survive and "
        "the demo controller (docs/scenario-format.md).",
    ),
    "forces": (
        ForcesFile,
        "handctrl points and forces",
        "Given contact points and forces for handctrl analyze: L, S, V and the verdict.",
    ),
}


def _plain(text: str) -> str:
    """Docstring markup as plain text: ``:class:`~handctrl.X``` -> ``X``, ````x```` -> ``x``."""
    text = re.sub(r":\w+:`~?(?:[\w.]+\.)?([^`]+)`", r"\1", text)
    return " ".join(text.replace("``", "").split())


def _tidy(node: Any) -> Any:
    """Descriptions in plain text, recursively."""
    if isinstance(node, dict):
        return {
            k: (_plain(v) if k == "description" and isinstance(v, str) else _tidy(v))
            for k, v in node.items()
        }
    if isinstance(node, list):
        return [_tidy(v) for v in node]
    return node


def json_schema(kind: str = "scenario") -> dict[str, Any]:
    """The JSON Schema of scenario files (``kind="scenario"``) or of the points-and-forces files
    of ``handctrl analyze`` (``"forces"``), from the pydantic models (module docstring).

    ``hand`` lists the hands of the registry (``robots/``).
    """
    model, title, what = SCHEMA_KINDS[as_choice("kind", kind, SCHEMA_KINDS)]
    schema = _tidy(model.model_json_schema())
    if kind == "scenario":
        from handctrl.hand import known_hands

        for option in schema["properties"]["hand"]["anyOf"]:
            if option.get("type") == "string":
                option["enum"] = list(known_hands())
    head = {
        "$schema": SCHEMA_DIALECT,
        "title": title,
        "description": (
            f"{what} Units are SI (m, N, rad, kg, s); numbers are finite "
            f"and within ±{MAGNITUDE:g}. Rules that span fields (one value per contact, points "
            f"on the surface, what needs a hand) are checked when the file is loaded."
        ),
    }
    schema.pop("title", None)
    schema.pop("description", None)
    return {**head, **schema}


# -- the reference page ------------------------------------------------------------------------
#: The sections of the page: (heading, model, what it is, the key path it sits at).
_SECTIONS: tuple[tuple[str, type[BaseModel], str], ...] = (
    ("object: shape sphere", SphereObject, "object"),
    ("object: shape box", BoxObject, "object"),
    ("object: shape cylinder", CylinderObject, "object"),
    ("object: shape superellipse", SuperEllipseObject, "object"),
    ("object.pose", Pose, "object.pose"),
    ("contacts: directions", DirectionContacts, "contacts"),
    ("contacts: points and normals", ExplicitContacts, "contacts"),
    ("contacts: placement superellipse", SuperellipseContacts, "contacts"),
    ("forces", ForcesConfig, "forces"),
    ("disturbance", DisturbanceConfig, "disturbance"),
    ("controller", ControllerConfig, "controller"),
)


def _type_text(prop: dict[str, Any]) -> str:
    """A field's JSON Schema as words: ``number > 0``, ``list of 3 numbers``, ``'a' or 'b'``."""
    if "anyOf" in prop:
        parts = [_type_text(p) for p in prop["anyOf"] if p.get("type") != "null"]
        nullable = any(p.get("type") == "null" for p in prop["anyOf"])
        text = " or ".join(dict.fromkeys(parts))
        return f"{text} or null" if nullable else text
    if "oneOf" in prop:
        return " or ".join(dict.fromkeys(_type_text(p) for p in prop["oneOf"]))
    if "$ref" in prop:
        return "mapping (" + prop["$ref"].rsplit("/", 1)[-1] + ")"
    if "const" in prop:
        return repr(prop["const"])
    if "enum" in prop:
        return " or ".join(repr(v) for v in prop["enum"])
    kind = prop.get("type")
    if kind == "array":
        item = _type_text(prop.get("items", {}))
        lo, hi = prop.get("minItems"), prop.get("maxItems")
        count = f"{lo} " if lo is not None and lo == hi else ("" if not lo else f"{lo}+ ")
        return f"list of {count}{item}"
    if kind == "number":
        bounds = [
            f"{op} {_num(prop[key])}"
            for key, op in (("exclusiveMinimum", ">"), ("minimum", ">="))
            if key in prop and abs(prop[key]) < MAGNITUDE
        ] + [
            f"{op} {_num(prop[key])}"
            for key, op in (("exclusiveMaximum", "<"), ("maximum", "<="))
            if key in prop and abs(prop[key]) < MAGNITUDE
        ]
        return "number" + (" " + ", ".join(bounds) if bounds else "")
    if kind == "integer":
        return "integer" + (f" >= {prop['minimum']}" if "minimum" in prop else "")
    return {"boolean": "true or false", "string": "string", "object": "mapping"}.get(
        str(kind), str(kind)
    )


def _num(x: float) -> str:
    return f"{x:.6g}"


#: A unit in brackets: ``[m]``, ``[N·m/rad]``, ``[kg/m³]``, ``[m/s²]`` (not ``[x, y, z]``).
_UNIT = re.compile(r"\[((?:m|s|kg|rad|N)(?:[·/](?:m|s|kg|rad|N)|[²³])*)\]")


def _unit(description: str) -> str:
    """The unit of a field, from the last ``[unit]`` in its description ("" if none)."""
    found = _UNIT.findall(description)
    return found[-1] if found else ""


def _default(model: type[BaseModel], name: str) -> str:
    info = model.model_fields[name]
    if info.is_required():
        return "required"
    factory = info.default_factory
    value = factory() if factory is not None else info.default  # type: ignore[call-arg]
    if value is None:
        return "none"
    if isinstance(value, BaseModel):
        return f"see [{name}](#{name})"
    return f"`{json.dumps(value, ensure_ascii=False)}`"


def _cell(text: str) -> str:
    """Text for a Markdown table cell: ``|`` and brackets escaped (``[m]`` is no link)."""
    return text.replace("|", "\\|").replace("[", "\\[").replace("]", "\\]")


def _table(model: type[BaseModel], prefix: str) -> list[str]:
    props = model.model_json_schema()["properties"]
    rows = ["| field | type | unit | default | meaning |", "|---|---|---|---|---|"]
    for name, info in model.model_fields.items():
        description = _plain(info.description or "")
        path = f"{prefix}.{name}" if prefix else name
        kind = _cell(_type_text(props[name]))
        unit = _unit(description)
        text = _cell(description)
        rows.append(f"| `{path}` | {kind} | {unit} | {_default(model, name)} | {text} |")
    return rows


def reference_markdown() -> str:
    """The reference page of the scenario format (module docstring), as Markdown."""
    out = [
        "# Scenario files",
        "",
        "<!-- generated by `handctrl schema --markdown` from handctrl/scenario/schema.py; "
        "tests/scenario/test_reference.py checks it is up to date -->",
        "",
        "A scenario is a YAML file: the object, the hand (or none: a bare point-contact grasp), "
        "the contacts, friction, gravity, the force planner's bounds, the disturbance the "
        "finger gains must survive and the demo controller. Start from a shipped one "
        "(`handctrl configs --copy allegro_box .`), check it with `handctrl plan FILE`, and "
        "validate it in an editor with the JSON Schema (`handctrl schema --output "
        "scenario.schema.json`).",
        "",
        "Units are SI (m, N, rad, kg, s). Numbers are finite and within "
        f"±{MAGNITUDE:g}; `1e-3` is a number. Every mapping refuses keys it does not know. A "
        "problem is one error naming the file, the field (`contacts.normals[1]`) and its line.",
        "",
        "Frames: the **object frame** has its origin at the object's centre of mass O (contact "
        "points, normals, given forces); the **palm frame** is the hand model's root frame "
        "(the object's pose, gravity). Normals point into the object and are unit vectors "
        "(|n| = 1 ± 1e-6). Forces are applied by the fingers on the object.",
        "",
        "## The top level",
        "",
        *_table(ScenarioConfig, ""),
        "",
        f"`contacts` is one of: {CONTACT_FORMS}. `friction`, `forces.f_min`, `forces.f_max`, "
        "`forces.grip` and `forces.cone_margin` are one number, or a list of one number per "
        "contact (per finger of the hand). A hand needs `object.pose` or its registry's grasp "
        "hint; `contacts: default` uses the hint's directions.",
        "",
    ]
    for heading, model, prefix in _SECTIONS:
        out += [f"## {heading}", "", _plain(model.__doc__ or ""), "", *_table(model, prefix), ""]
    out += [
        "## Points-and-forces files (`handctrl analyze FILE`)",
        "",
        "A file with top-level `points` and `forces` (and no `object`) is analysed as given: "
        "L, S, V, the principal stiffness axes and the verdict (`handctrl schema forces` is its "
        "JSON Schema).",
        "",
        *_table(ForcesFile, ""),
        "",
    ]
    return "\n".join(out)
