"""Plans as files (handctrl.files): save -> load gives the identical result (arrays bit for bit,
its check passing, the same controller torques), and a changed or broken file is one clear error
naming the file and the field.
"""

from __future__ import annotations

import dataclasses
import json
import math
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import handctrl as hc
from handctrl import files
from handctrl.cases import ball_grasp, box_grasp, paper_sphere, plate_pinch, random_grasp
from handctrl.errors import ConfigError, GraspError

SUFFIXES = (".json", ".npz")


# -- bit-for-bit equality ----------------------------------------------------------------------
def assert_identical(a: Any, b: Any, path: str = "") -> None:
    """Every field equal: arrays of the same dtype and shape with the same bytes, floats with the
    same bits (nan equal to nan), nested results field by field.
    """
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), path
        for f in dataclasses.fields(a):
            assert_identical(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray), path
        assert a.dtype == b.dtype and a.shape == b.shape, path
        assert a.tobytes() == b.tobytes(), path
    elif isinstance(a, float) and not isinstance(a, bool):
        assert isinstance(b, float), path
        same = (math.isnan(a) and math.isnan(b)) or struct.pack("<d", a) == struct.pack("<d", b)
        assert same, (path, a, b)
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_identical(x, y, f"{path}[{i}]")
    else:
        assert a == b and type(a) is type(b), (path, a, b)


def round_trip(obj: Any, tmp_path: Path, suffix: str) -> Any:
    path = tmp_path / f"{type(obj).__name__}{suffix}"
    assert obj.save(path) == path
    return type(obj).load(path)


# -- the results -------------------------------------------------------------------------------
def _plans() -> dict[str, hc.GraspPlan]:
    """One plan per case; the test below checks each status is the case's."""
    sphere = paper_sphere(np.pi / 4, fn=1.0, ft=0.0)
    grasp = hc.Grasp.with_gravity(
        sphere.points, sphere.normals, 0.5, mass=0.2, inertia=1e-4 * np.eye(3)
    )
    box = box_grasp()
    labelled = hc.Grasp.with_gravity(
        box.points,
        box.normals,
        0.8,
        mass=0.3,
        inertia=1e-3 * np.eye(3),
        f_max=4.0 + np.arange(box.n),
        labels=[f"finger{i}" for i in range(box.n)],
    )
    W = np.array([np.diag([1.0, 2.0, 3.0])] * grasp.n)
    return {
        "stabilized": hc.plan_grasp(grasp, disturbance=0.002),
        "stable, labels, finite f_max": hc.plan_grasp(labelled, disturbance=0.001),
        "with a rotation": hc.plan_grasp(ball_grasp(), disturbance=5e-4, rotation=0.02),
        "matrix weights": hc.plan_grasp(grasp, disturbance=0.002, weights=W),
        "infeasible": hc.plan_grasp(plate_pinch(mu=0.05, mass=5.0)),
        "planar": hc.plan_grasp(
            hc.Grasp(sphere.points, sphere.normals, 0.5, f_min=0.0),
            planar=True,
            disturbance=0.001,
        ),
    }


PLANS = _plans()


def test_the_cases_are_what_they_say():
    assert PLANS["stabilized"].status == "stabilized"
    assert PLANS["stable, labels, finite f_max"].gains is not None
    assert PLANS["with a rotation"].gains.rotation > 0
    assert PLANS["matrix weights"].gains.weights.shape[1:] == (3, 3)
    assert PLANS["infeasible"].status == "infeasible" and PLANS["infeasible"].gains is None
    assert PLANS["planar"].force_plan.planar and PLANS["planar"].gains.planar


@pytest.mark.parametrize("suffix", SUFFIXES)
@pytest.mark.parametrize("case", list(PLANS))
def test_a_grasp_plan_loads_identical(case, suffix, tmp_path):
    plan = PLANS[case]
    loaded = round_trip(plan, tmp_path, suffix)
    assert_identical(plan, loaded)
    if plan.status != "infeasible":
        assert loaded.force_plan.check().ok
        assert loaded.kv == plan.kv or (math.isnan(plan.kv) and math.isnan(loaded.kv))
        assert loaded.gains.max_disturbance == plan.gains.max_disturbance
    # the Grasp the plan, its force plan and its gains share is written once, loaded once
    assert loaded.force_plan.grasp is loaded.grasp
    if loaded.gains is not None and plan.gains.grasp is plan.grasp:
        assert loaded.gains.grasp is loaded.grasp


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_force_plan_and_gain_bounds_load_identical(suffix, tmp_path):
    plan = PLANS["with a rotation"]
    assert_identical(plan.force_plan, round_trip(plan.force_plan, tmp_path, suffix))
    assert_identical(plan.gains, round_trip(plan.gains, tmp_path, suffix))


def test_the_json_file_is_for_people(tmp_path):
    plan = PLANS["stable, labels, finite f_max"]
    path = plan.save(tmp_path / "plan.json")
    text = path.read_text(encoding="utf-8")
    doc = json.loads(text)
    assert doc["format"] == "handctrl" and doc["kind"] == "GraspPlan"
    assert doc["schema_version"] == files.SCHEMA_VERSION
    assert doc["frame"] == "object" and "centre of mass" in doc["frames"]["object"]
    assert doc["data"]["grasp"]["labels"] == [f"finger{i}" for i in range(plan.grasp.n)]
    assert doc["data"]["force_plan"]["grasp"] == {"ref": "grasp"}
    assert "gains.kv" in doc["derived"]
    # a force is one line [fx, fy, fz]
    row = json.dumps(doc["data"]["force_plan"]["forces"][0])
    assert row.replace(" ", "") in text.replace(" ", "")
    assert plan.to_dict() == doc and hc.GraspPlan.from_dict(doc).status == plan.status


def test_non_finite_numbers_are_strings(tmp_path):
    plan = PLANS["stabilized"]  # f_max is inf, so is paper_necessary_upper for μ >= 1 …
    doc = plan.to_dict()
    assert doc["data"]["grasp"]["f_max"] == ["inf"] * plan.grasp.n
    text = json.dumps(doc, allow_nan=False)  # standard JSON
    assert "Infinity" not in text and "NaN" not in text


def test_npz_holds_the_arrays_beside_a_json_header(tmp_path):
    plan = PLANS["stabilized"]
    path = plan.save(tmp_path / "plan.npz")
    with np.load(path, allow_pickle=False) as npz:
        header = json.loads(str(npz["header"][()]))
        assert header["data"]["force_plan"]["forces"] == {"npz": "force_plan.forces"}
        np.testing.assert_array_equal(npz["a/force_plan.forces"], plan.forces)
    assert header["digest"] == plan.to_dict()["digest"]  # the same content as the JSON file


@pytest.mark.slow
@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(2, 8),
    suffix=st.sampled_from(SUFFIXES),
    d=st.floats(0.0, 0.01, allow_subnormal=False),  # (subnormal d: see the report)
)
def test_random_plans_load_identical(tmp_path, seed, n, suffix, d):
    grasp = random_grasp(np.random.default_rng(seed), n)
    plan = hc.plan_grasp(grasp, disturbance=d)
    assert_identical(plan, round_trip(plan, tmp_path, suffix))


# -- controller settings -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def sphere_scenario():
    from handctrl.scenario import build_scenario

    return build_scenario("allegro_sphere")


@pytest.mark.parametrize("suffix", SUFFIXES)
@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_controller_settings_give_the_same_torques(
    sphere_scenario, tmp_path, suffix, control_point
):
    from handctrl.scenario.control import settings_controller

    s = sphere_scenario
    settings_ = s.controller_settings(control_point=control_point)
    loaded = round_trip(settings_, tmp_path, suffix)
    assert_identical(settings_, loaded)
    assert loaded.frame == "palm" and loaded.hand == s.hand.name
    doc = json.loads(settings_.save(tmp_path / "ctl.json").read_text(encoding="utf-8"))
    assert doc["frame"] == "palm" and "root frame" in doc["frames"]["palm"]
    rng = np.random.default_rng(1)
    a = s.controller(control_point=control_point)
    b = settings_controller(s.hand, loaded)
    for _ in range(5):
        q = s.hand.clip(s.placement.q + 0.01 * rng.standard_normal(s.hand.nq))
        dq = 0.1 * rng.standard_normal(s.hand.nv)
        assert a.step(q, dq).tobytes() == b.step(q, dq).tobytes()


def test_a_loaded_plan_gives_the_same_controller(sphere_scenario, tmp_path):
    s = sphere_scenario
    loaded = hc.GraspPlan.load(s.grasp_plan.save(tmp_path / "plan.npz"))
    again = dataclasses.replace(s, grasp_plan=loaded)
    q, dq = s.placement.q, np.zeros(s.hand.nv)
    assert s.controller().step(q, dq).tobytes() == again.controller().step(q, dq).tobytes()


def test_controller_settings_are_validated(sphere_scenario):
    s = sphere_scenario
    good = s.controller_settings()
    with pytest.raises(GraspError, match="targets"):
        dataclasses.replace(good, targets=good.targets[:2])
    with pytest.raises(GraspError, match="kp"):
        dataclasses.replace(good, kp=-1.0)
    with pytest.raises(GraspError, match="frame"):
        dataclasses.replace(good, frame="object")
    with pytest.raises(GraspError, match="q_target"):
        dataclasses.replace(good, mode="joint", q_target=None)
    with pytest.raises(GraspError, match="fingers"):
        dataclasses.replace(good, fingers=("index",))
    hand = s.hand
    other = dataclasses.replace(good, hand="trifinger")
    with pytest.raises(GraspError, match="hand"):
        other.check_hand(hand)
    assert set(good.arguments()) >= {"targets", "forces", "kp", "kv", "mode", "q_target"}


# -- broken and changed files ------------------------------------------------------------------
def _saved(tmp_path: Path, obj: Any = None) -> tuple[Path, dict[str, Any]]:
    path = (PLANS["stabilized"] if obj is None else obj).save(tmp_path / "plan.json")
    return path, json.loads(path.read_text(encoding="utf-8"))


def _rewrite(path: Path, doc: dict[str, Any], *, digest: bool = False) -> None:
    if not digest:
        doc.pop("digest", None)
    path.write_text(json.dumps(doc), encoding="utf-8")


def _refused(path: Path, kind: type = hc.GraspPlan) -> ConfigError:
    with pytest.raises(ConfigError) as info:
        kind.load(path)
    assert info.value.file == str(path)
    assert str(info.value).startswith(f"{path}: ")
    return info.value


def test_an_edited_file_is_refused_by_its_digest(tmp_path):
    path, doc = _saved(tmp_path)
    doc["data"]["force_plan"]["forces"][0][0] += 1e-9
    _rewrite(path, doc, digest=True)
    err = _refused(path)
    assert err.field == "digest" and "changed after it was saved" in str(err)


def test_without_its_digest_an_edited_file_is_rechecked(tmp_path):
    path, doc = _saved(tmp_path)
    doc["data"]["force_plan"]["forces"][0] = [5.0, 0.0, 0.0]  # out of equilibrium and cone
    _rewrite(path, doc)
    err = _refused(path)
    assert err.field == "data.force_plan" and "fails its check" in str(err)


def test_a_stability_claim_is_rechecked(tmp_path):
    path, doc = _saved(tmp_path)
    assert doc["data"]["force_plan"]["status"] == "unstable"
    doc["data"]["force_plan"]["status"] = "stable"
    _rewrite(path, doc)
    err = _refused(path)
    assert "claimed stable" in str(err)


def test_gains_are_recomputed(tmp_path):
    path, doc = _saved(tmp_path)
    doc["data"]["gains"]["upper"] *= 1.5
    _rewrite(path, doc)
    err = _refused(path)
    assert err.field == "data.gains.upper"
    path, doc = _saved(tmp_path)
    doc["derived"]["gains.kv"] *= 2
    _rewrite(path, doc)
    assert _refused(path).field == "derived.gains.kv"


def test_nan_forces_are_refused(tmp_path):
    path, doc = _saved(tmp_path)
    doc["data"]["force_plan"]["forces"][1][2] = "nan"
    _rewrite(path, doc)
    err = _refused(path)
    assert err.field.startswith("data.force_plan") and "finite" in str(err)


def test_the_grasp_is_revalidated(tmp_path):
    path, doc = _saved(tmp_path)
    doc["data"]["grasp"]["normals"][0] = [2.0, 0.0, 0.0]
    _rewrite(path, doc)
    err = _refused(path)
    assert err.field == "data.grasp.normals" and "unit" in str(err)


@pytest.mark.parametrize(
    ("edit", "field", "needle"),
    [
        (lambda d: d.update(kind="Banana"), "kind", "one of"),
        (lambda d: d.update(schema_version=99), "schema_version", "newer handctrl"),
        (lambda d: d.update(schema_version="1"), "schema_version", "integer"),
        (lambda d: d.update(frame="palm"), "frame", "object"),
        (lambda d: d["data"].update(colour="red"), "data.colour", "unknown field"),
        (lambda d: d["data"].pop("status"), "data.status", "missing"),
        (lambda d: d["data"].update(status="great"), "data.status", "one of"),
        (lambda d: d["data"]["grasp"].update(mass="heavy"), "data.grasp.mass", "number"),
        (lambda d: d["data"]["grasp"].update(points=[[1, 2], [3]]), "data.grasp.points", "rect"),
        (
            lambda d: d["data"]["force_plan"].update(grasp={"ref": "nowhere"}),
            "data.force_plan.grasp",
            "refers",
        ),
    ],
)
def test_a_broken_document_names_its_field(tmp_path, edit, field, needle):
    path, doc = _saved(tmp_path)
    edit(doc)
    _rewrite(path, doc)
    err = _refused(path)
    assert err.field == field, str(err)
    assert needle in str(err)


def test_a_file_of_another_kind(tmp_path):
    path = PLANS["stabilized"].gains.save(tmp_path / "gains.json")
    err = _refused(path, hc.ForcePlan)
    assert err.field == "kind" and "GainBounds.load" in str(err)


@pytest.mark.parametrize(
    ("name", "content", "needle"),
    [
        ("p.json", b"{not json", "not valid JSON"),
        ("p.json", b"\xff\xfe", "UTF-8"),
        ("p.json", b"[1, 2]", "not a handctrl file"),
        ("p.npz", b"PK not a zip", "npz"),
    ],
)
def test_a_file_that_is_no_document(tmp_path, name, content, needle):
    path = tmp_path / name
    path.write_bytes(content)
    assert needle in str(_refused(path))


def test_paths(tmp_path):
    with pytest.raises(GraspError, match=r"\.json or \.npz"):
        PLANS["stabilized"].save(tmp_path / "plan.txt")
    with pytest.raises(GraspError, match="folder"):
        PLANS["stabilized"].save(tmp_path)
    with pytest.raises(ConfigError, match="cannot read"):
        hc.GraspPlan.load(tmp_path / "missing.json")
    with pytest.raises(GraspError, match="obj"):
        files.save(object(), tmp_path / "x.json")
    a = PLANS["stabilized"].save(tmp_path / "same.json")
    PLANS["planar"].save(a)  # replaced, never half-written
    assert hc.GraspPlan.load(a).force_plan.planar
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
