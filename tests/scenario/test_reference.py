"""The scenario format as documents: the JSON Schema validates every shipped file and agrees with
the loader, the reference page is up to date, and ``handctrl configs --copy`` starts a new one.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from handctrl.cli import main
from handctrl.hand import known_hands
from handctrl.scenario import ScenarioConfig, configs_dir, load_config
from handctrl.scenario.reference import SCHEMA_DIALECT, json_schema, reference_markdown
from handctrl.scenario.schema import ForcesFile

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted(configs_dir().glob("*.yaml"))
SCHEMA = json_schema()
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)


def _data(path: Path) -> dict[str, Any]:
    return yaml.load(path.read_text(encoding="utf-8"), Loader=yaml.SafeLoader)


def test_the_schema_is_a_valid_json_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$schema"] == SCHEMA_DIALECT
    hand = next(o for o in SCHEMA["properties"]["hand"]["anyOf"] if o.get("type") == "string")
    assert hand["enum"] == list(known_hands())
    jsonschema.Draft202012Validator.check_schema(json_schema("forces"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_config_validates_against_the_schema(path):
    data = _data(path)
    errors = sorted(VALIDATOR.iter_errors(data), key=str)
    assert not errors, [e.message for e in errors]
    load_config(path)  # and the loader takes it


@pytest.mark.parametrize(
    "change",
    [
        {"frction": 0.5},
        {"friction": -0.1},
        {"friction": "high"},
        {"planar": "yes"},
        {"gravity": [0, -9.81]},
        {"hand": "shadow_hand"},
        {"object": {"shape": "cube", "size": 0.1, "mass": 1.0}},
        {"object": {"shape": "sphere", "radius": 1e308, "mass": 0.1}},
        {"forces": {"objective": "fast"}},
        {"contact_model": "sticky"},
        {"fingers": []},
        {"controller": {"mode": "torque"}},
    ],
)
def test_the_schema_refuses_what_the_loader_refuses(change):
    data = {**_data(configs_dir() / "allegro_sphere.yaml"), **change}
    assert not VALIDATOR.is_valid(data)
    with pytest.raises(ValidationError):
        ScenarioConfig.model_validate(data)


#: Values a mutation puts somewhere in a scenario.
VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**15), 10**15),
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from(["", "sphere", "default", "x", "1e-3", "norm", "point"]),
    st.lists(st.floats(-1, 1), max_size=4),
    st.lists(st.lists(st.floats(-1, 1), min_size=3, max_size=3), max_size=3),
    st.dictionaries(st.sampled_from(["a", "shape", "radius", "mass"]), st.floats(0, 1), max_size=2),
)


def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _paths(v, (*prefix, i))
    return out


def _set(data: Any, path: tuple, value: Any) -> None:
    node = data
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    config=st.sampled_from(SHIPPED),
    where=st.integers(0, 10**6),
    value=VALUES,
    extra=st.booleans(),
)
def test_schema_and_models_agree_on_mutated_files(config, where, value, extra):
    """Whatever the models accept the schema accepts (the models add the rules JSON Schema cannot
    state: unit normals, unit quaternions, both mass and density); whatever the schema refuses
    the models refuse."""
    data = copy.deepcopy(_data(config))
    paths = _paths(data)
    if extra:
        parent = paths[where % len(paths)][:-1]
        node = data
        for p in parent:
            node = node[p]
        if isinstance(node, dict):
            node["unknown_key"] = value
    else:
        _set(data, paths[where % len(paths)], value)
    try:
        ScenarioConfig.model_validate(data)
    except ValidationError:
        return  # the models refuse: the schema may accept a rule it cannot state
    errors = [e.message for e in VALIDATOR.iter_errors(data)]
    assert not errors, (data, errors)


def test_the_forces_file_schema():
    validator = jsonschema.Draft202012Validator(json_schema("forces"))
    good = {"points": [[0.05, 0, 0], [-0.05, 0, 0]], "forces": [[-1, 0, 0], [1, 0, 0]]}
    assert validator.is_valid(good)
    ForcesFile.model_validate(good)
    assert not validator.is_valid({**good, "object": {}})
    assert not validator.is_valid({"points": good["points"]})


def test_the_reference_page_is_up_to_date():
    page = ROOT / "docs" / "scenario-format.md"
    assert page.read_text(encoding="utf-8") == reference_markdown() + "\n", (
        "regenerate it: handctrl schema --markdown --output docs/scenario-format.md"
    )


def test_the_reference_page_lists_every_field_with_its_unit():
    page = reference_markdown()
    for name in ScenarioConfig.model_fields:
        assert f"| `{name}` |" in page
    assert "| `object.radius` | number > 0 | m | required |" in page
    assert "| `forces.margin` | number >= 0 | N·m/rad | `0.0` |" in page
    assert "| `controller.dt` | number > 0 | s | `0.001` |" in page
    assert "| `gravity` | list of 3 number | m/s² | `[0.0, 0.0, -9.81]` |" in page


def test_handctrl_schema_prints_and_writes(capsys, tmp_path):
    assert main(["schema"]) == 0
    assert json.loads(capsys.readouterr().out) == SCHEMA
    out = tmp_path / "scenario.schema.json"
    assert main(["schema", "--output", str(out)]) == 0
    assert json.loads(out.read_text(encoding="utf-8")) == SCHEMA
    assert str(out.resolve()) in capsys.readouterr().out
    assert main(["schema", "forces"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "handctrl points and forces"
    assert main(["schema", "--markdown"]) == 0
    assert capsys.readouterr().out.startswith("# Scenario files")


def test_configs_copy_starts_from_a_shipped_one(capsys, tmp_path):
    folder = tmp_path / "mine"
    assert main(["configs", "--copy", "allegro_box", str(folder)]) == 0
    copied = folder / "allegro_box.yaml"
    assert copied.read_bytes() == (configs_dir() / "allegro_box.yaml").read_bytes()
    assert str(copied.resolve()) in capsys.readouterr().out
    assert load_config(copied).hand == "allegro_right"
    # the copy is not replaced, an unknown name lists the shipped ones
    assert main(["configs", "--copy", "allegro_box", str(folder)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["configs", "--copy", "no_such", str(folder)]) == 2
    assert "allegro_sphere" in capsys.readouterr().err
    assert main(["configs", "--copy", str(copied), str(tmp_path / "other")]) == 2
    assert "shipped" in capsys.readouterr().err
