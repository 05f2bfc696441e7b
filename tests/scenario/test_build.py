"""build_scenario: every shipped config builds and plans; frames, gravity, the paper's numbers."""

from __future__ import annotations

import copy
import functools
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from handctrl import HandController, PlanOptions, SuperEllipse, plan_forces
from handctrl.errors import ConfigError, GraspError, ReachError
from handctrl.hand import Hand, contact_point_hand
from handctrl.scenario import (
    Scenario,
    ScenarioResult,
    build_scenario,
    configs_dir,
    controller_gains,
    load_config,
    plan_options,
)
from handctrl.scenario.control import settings_controller
from handctrl.viewer import GraspViewer

SHIPPED = sorted(configs_dir().glob("*.yaml"))
#: The verdict each shipped scenario is designed to have (reported to the lead).
EXPECTED_STATUS = {
    "allegro_box": "stabilized",
    "allegro_sphere": "stabilized",
    "allegro_sphere_three": "stabilized",
    "paper_sphere_spatial": "stabilized",
    "paper_superellipse_planar": "stable",
    "pinch_box_soft": "stabilized",
    "trifinger_cube": "stabilized",
}


@functools.cache
def _shipped(name: str) -> Scenario:
    return build_scenario(name)


def _config(name: str, **changes: Any) -> dict[str, Any]:
    """A shipped config as a mapping, with ``a__b=value`` changes (``...`` deletes)."""
    data = copy.deepcopy(load_config(name).model_dump(exclude_none=True))
    for key, value in changes.items():
        *parents, leaf = key.split("__")
        node = data
        for p in parents:
            node = node[p]
        if value is ...:
            del node[leaf]
        else:
            node[leaf] = value
    return data


@pytest.fixture
def hand(allegro: Hand) -> Iterator[Hand]:
    """The session's Allegro hand, its gravity restored afterwards (a build sets it)."""
    gravity = np.array(allegro.gravity)
    yield allegro
    allegro.gravity = gravity


def _no_compatible_gain(status: str) -> bool:
    return status.replace("_", " ") == "no compatible gain"  # either spelling of GraspStatus


# -- every shipped scenario ------------------------------------------------------------------
@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_config_builds_plans_and_views(path: Path, tmp_path: Path) -> None:
    s = _shipped(path.stem)
    assert isinstance(s, Scenario)
    assert s.source == str(path)
    assert s.status == EXPECTED_STATUS.get(path.stem, s.status)
    assert s.grasp_plan.ok, s.grasp_plan.message
    check = s.grasp_plan.force_plan.check()
    assert check.ok, check.problems
    gains = s.grasp_plan.gains
    assert gains is not None
    assert gains.feasible
    lo, hi = gains.window
    assert lo <= s.grasp_plan.kp < hi
    assert set(s.timings) == {"hand", "placement", "plan", "total"}
    summary = s.summary()
    text = json.dumps(summary, allow_nan=False)  # JSON-ready: no numpy, no inf/nan
    assert json.loads(text)["status"] == s.status
    viewer = s.show()
    assert isinstance(viewer, GraspViewer)
    page = viewer.save_html(tmp_path / "view.html").read_text(encoding="utf-8")
    assert s.label in page
    paths = viewer.scene_paths()
    assert any(p.startswith("/handctrl/hand") for p in paths) == (s.hand is not None)
    assert sum("/cones/" in p for p in paths) >= s.grasp.n


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_palm_frame_forces_balance_the_weight(path: Path) -> None:
    s = _shipped(path.stem)
    g = np.asarray(s.config.gravity)
    T = s.transform_object_to_palm
    # equilibrium in the palm frame, about the object's centre: Σ f + m g = 0, Σ (c − t) × f = 0
    f, c = s.forces_in_palm, s.points_in_palm
    assert np.allclose(f.sum(axis=0) + s.shape.mass * g, 0.0, atol=1e-7)
    assert np.allclose(np.cross(c - T[:3, 3], f).sum(axis=0), 0.0, atol=1e-8)
    assert np.allclose(np.linalg.norm(s.normals_in_palm, axis=1), 1.0)


def test_hand_scenarios_put_the_pads_on_the_contacts() -> None:
    for name in ("allegro_sphere", "allegro_box", "trifinger_cube"):
        s = _shipped(name)
        assert s.hand is not None
        assert s.placement is not None
        tips = s.hand.fingertip_positions(s.placement.q)
        assert np.allclose(tips, s.placement.fingertip_positions)
        pads = s.points_in_palm - s.hand.pad_radius[:, None] * s.normals_in_palm
        assert np.abs(tips - pads).max() < 1e-4  # place_grasp's tolerance
        assert s.grasp.labels == s.hand.fingers


def test_a_three_finger_scenario_grasps_with_its_fingers_and_idles_the_other(
    tmp_path: Path,
) -> None:
    """``fingers: [thumb, index, middle]`` on the four-finger Allegro (issue 12): the contacts,
    the placement, the plan and the controller are the three fingers'; the ring finger is idle,
    clear of the ball, and the controller applies no contact force with it."""
    s = _shipped("allegro_sphere_three")
    assert s.hand is not None and s.placement is not None
    fingers = ("thumb", "index", "middle")
    assert s.grasp.labels == fingers and s.placement.fingers == fingers and s.grasp.n == 3
    assert s.placement.idle_fingers == ("ring",)
    contact = s.hand.subset(fingers)
    tips = contact.fingertip_positions(s.placement.q)
    pads = s.points_in_palm - contact.pad_radius[:, None] * s.normals_in_palm
    assert np.abs(tips - pads).max() < 1e-4
    # the idle fingertip pad stays clear of the ball (radius 4 cm)
    ring = s.hand.fingertip_positions(s.placement.q)[s.hand.fingers.index("ring")]
    centre = s.transform_object_to_palm[:3, 3]
    assert np.linalg.norm(ring - centre) > 0.04 + s.hand.pad_radius[3] + 1e-3
    # at the placement, at rest, the idle joints get their gravity torque only (zero force)
    ctrl = s.controller()
    assert ctrl.hand.idle_fingers == ("ring",)
    tau = ctrl.step(s.placement.q, np.zeros(s.hand.nv))
    idle = list(contact.idle_joints)
    assert len(idle) == 4
    np.testing.assert_allclose(tau[idle], s.hand.gravity_torques(s.placement.q)[idle], atol=1e-9)
    # the contact fingers push with the planned forces: τ = Jᵀ f + g at the targets
    J = contact.fingertip_jacobians(s.placement.q)  # (3, 3, nv)
    expected = np.einsum("ikv,ik->v", J, s.forces_in_palm) + s.hand.gravity_torques(s.placement.q)
    busy = [j for j in range(s.hand.nv) if j not in idle]
    np.testing.assert_allclose(tau[busy], expected[busy], atol=1e-6)
    # saved and loaded, the settings drive the same torques
    settings = s.controller_settings()
    assert settings.fingers == fingers
    loaded = type(settings).load(settings.save(tmp_path / "three.json"))
    again = settings_controller(s.hand, loaded).step(s.placement.q, np.zeros(s.hand.nv))
    np.testing.assert_array_equal(again, tau)


def test_fingers_set_the_number_of_contacts() -> None:
    config = load_config("allegro_sphere_three").model_dump(mode="json", exclude_none=True)
    config["contacts"] = {"directions": [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]}
    with pytest.raises(ConfigError, match=r"contacts\.directions.*expected 3 contacts"):
        build_scenario(config)
    config = load_config("allegro_sphere_three").model_dump(mode="json", exclude_none=True)
    config["fingers"] = ["thumb", "pinky"]
    with pytest.raises(ConfigError, match=r"fingers\[1\]"):
        build_scenario(config)


# -- gravity in the object frame -------------------------------------------------------------
@settings(max_examples=6, deadline=None)
@given(st.lists(st.floats(-0.4, 0.4), min_size=3, max_size=3))
def test_the_wrench_is_the_weight_in_the_object_frame(rpy: list[float]) -> None:
    gravity = [1.0, -2.0, -9.0]
    R = Rotation.from_euler("xyz", rpy).as_matrix()  # independent of the config's rotation
    hint = Hand.from_registry("allegro_right").grasp_hint
    assert hint is not None
    rays = (hint.directions @ R).tolist()  # the same contacts in the palm: R^T d per ray
    data = _config(
        "allegro_sphere", object__pose__rpy=rpy, gravity=gravity, contacts={"directions": rays}
    )
    s = build_scenario(data)
    assert np.allclose(s.transform_object_to_palm[:3, :3], R, atol=1e-12)
    weight = 0.2 * R.T @ np.asarray(gravity)
    assert np.allclose(s.grasp.wrench, np.concatenate([weight, np.zeros(3)]), atol=1e-12)
    assert np.allclose(s.hand.gravity, gravity)  # type: ignore[union-attr]
    assert np.allclose(s.forces_in_palm.sum(axis=0), -0.2 * np.asarray(gravity), atol=1e-7)


def test_a_bare_grasp_rotates_gravity_too() -> None:
    rpy = [0.0, np.pi / 2, 0.0]  # the object's x axis points down (−z of the world)
    data = _config(
        "paper_sphere_spatial",
        gravity=[0.0, 0.0, -9.81],
        object__pose={"position": [0.0, 0.0, 0.0], "rpy": rpy},
    )
    s = build_scenario(data)
    assert np.allclose(s.gravity_in_object, [9.81, 0.0, 0.0], atol=1e-12)
    assert np.allclose(s.grasp.wrench[:3], 0.5 * np.array([9.81, 0.0, 0.0]), atol=1e-12)


# -- the paper's numbers ---------------------------------------------------------------------
def test_paper_sphere_window_is_the_closed_form() -> None:
    s = _shipped("paper_sphere_spatial")
    a, mu, d = 0.1, 0.2, 0.01
    f = s.grasp_plan.forces
    fn = np.einsum("ij,ij->i", f, s.grasp.normals)
    assert np.allclose(fn, 1.0, atol=1e-6)  # the 1 N grip, no gravity: f_i = n_i
    assert np.allclose(f, s.grasp.normals, atol=1e-6)
    assert np.allclose(
        s.grasp.points, a * np.array([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]]) / np.sqrt(2)
    )
    gains = s.grasp_plan.gains
    assert gains is not None
    assert gains.lower == pytest.approx(1.0 / a, rel=1e-6)  # k_p > f_n/a (§6)
    assert gains.upper == pytest.approx(mu * 1.0 / (d * np.sqrt(1 + mu**2)), rel=1e-6)
    assert gains.max_disturbance == pytest.approx(a * mu / np.sqrt(1 + mu**2), rel=1e-6)
    assert pytest.approx(-4 * a * 1.0, rel=1e-6) == s.grasp_plan.force_plan.report.L


def _eq54(a: float, b: float, m: float, psi: float, fn: float, ft: float) -> float:
    c, s = np.cos(psi), np.sin(psi)
    lam = np.sqrt(a**2 * c ** (4 / m) * s**4 + b**2 * s ** (4 / m) * c**4)
    return float(
        4
        / lam
        * (
            ft * (a**2 * c ** (4 / m) * s**2 - b**2 * s ** (4 / m) * c**2)
            - fn * a * b * c ** (2 / m) * s ** (2 / m)
        )
    )


def test_paper_superellipse_forces_and_L_are_eqs_52_and_54() -> None:
    s = _shipped("paper_superellipse_planar")
    a, m, psi, fn, ft = 0.05, 2 / 3, np.pi / 12, 1.0, 0.5
    assert s.forces_given
    assert s.planar
    placed = SuperEllipse(a, a, m).contacts(psi)
    assert np.allclose(s.grasp.points, placed.points)
    assert np.allclose(s.grasp_plan.forces, fn * placed.normals + ft * placed.tangents)
    assert pytest.approx(_eq54(a, a, m, psi, fn, ft)) == s.grasp_plan.force_plan.report.L
    assert s.grasp_plan.force_plan.report.L > 0
    assert s.status == "stable"


@settings(max_examples=15, deadline=None)
@given(st.floats(-0.59, 0.59), st.floats(0.05, 1.45))
def test_given_superellipse_forces_follow_eq_56(ratio: float, psi: float) -> None:
    a, b, m, mu = 0.05, 0.04, 2 / 3, 0.6
    L = _eq54(a, b, m, psi, 1.0, ratio)
    if abs(L) < 1e-6:
        return
    data = _config(
        "paper_superellipse_planar", object__b=b, contacts__psi=psi, contacts__ft=ratio, friction=mu
    )
    s = build_scenario(data)
    assert pytest.approx(L, rel=1e-9, abs=1e-12) == s.grasp_plan.force_plan.report.L
    assert s.grasp_plan.force_plan.status == ("stable" if L > 0 else "unstable")
    if L > 0:
        assert s.status == "stable"
    else:
        assert s.status == "stabilized" or _no_compatible_gain(s.status)


def test_given_forces_outside_the_cone_are_infeasible() -> None:
    s = build_scenario(_config("paper_superellipse_planar", contacts__ft=0.7))  # μ = 0.6
    assert s.status == "infeasible"
    assert s.grasp_plan.force_plan.binding == ("friction",)
    assert s.grasp_plan.gains is None
    with pytest.raises(GraspError, match="nothing to control"):
        s.controller_gains()


def test_given_forces_must_balance_the_load() -> None:
    with pytest.raises(ConfigError) as info:
        build_scenario(_config("paper_superellipse_planar", gravity=[0.0, -9.81, 0.0]))
    assert info.value.field == "contacts.fn"
    assert "equilibrium" in str(info.value)


def _planned_cylinder(**forces: Any) -> dict[str, Any]:
    """The planar superellipse placement on a cylinder, forces planned with ``forces``."""
    return _config(
        "paper_superellipse_planar",
        planar=False,
        contacts__forces="planned",
        contacts__fn=...,
        contacts__ft=...,
        object={
            "shape": "cylinder",
            "a": 0.05,
            "m": 0.6666666666666666,
            "height": 0.05,
            "mass": 0.05,
        },
        forces=forces,
        disturbance={},
    )


def test_planned_superellipse_forces_on_a_cylinder() -> None:
    s = build_scenario(_planned_cylinder(grip=1.0, f_max=5.0))
    assert not s.forces_given
    assert s.grasp.n == 4
    assert s.grasp_plan.force_plan.solver != "given"
    assert s.grasp_plan.force_plan.check().ok
    # §5, spatial case: L > 0 and S > 0 never meet for this placement, so no stable forces
    # exist; without a disturbance any gain above the Liapunov bound is compatible
    assert s.grasp_plan.force_plan.status == "unstable"
    assert s.status == "stabilized"


def test_a_grip_beyond_the_planners_precision_names_forces_grip() -> None:
    """A grip 7e7 × f_max (the scenario fuzz's): refused with the key, not planned to a plan
    that fails its own check."""
    data = _planned_cylinder(grip=3.5e8, f_max=5.0)
    with pytest.raises(ConfigError, match=r"forces\.grip: .*10000 × f_max"):
        build_scenario(data)
    # without f_max, against the load (the fuzz's 1e12 N on the soft pinch, both models)
    for model in ("soft", "point"):
        data = _config("pinch_box_soft", forces={"grip": 1e12, "f_min": 0.5})
        if model == "point":
            for key in ("torsional_friction", "rotational_stiffness"):
                data.pop(key)
            data["contact_model"] = "point"
        with pytest.raises(ConfigError, match=r"forces\.grip: .*the load scale = 1\.962 N"):
            build_scenario(data)


# -- explicit contacts -----------------------------------------------------------------------
def _explicit(points: Any, normals: Any, **extra: Any) -> dict[str, Any]:
    return _config("paper_sphere_spatial", contacts={"points": points, "normals": normals, **extra})


def test_explicit_contacts_with_given_forces() -> None:
    c, h = 0.5, 0.8660254037844386  # cos and sin of 120°
    n = [[-1.0, 0.0, 0.0], [c, -h, 0.0], [c, h, 0.0]]
    p = (-0.1 * np.array(n)).tolist()
    f = (2.0 * np.array(n)).tolist()  # 2 N along each inward normal: balanced
    s = build_scenario(_explicit(p, n, forces=f))
    assert s.forces_given
    assert np.allclose(s.grasp_plan.forces, f)
    assert pytest.approx(-3 * 0.1 * 2.0) == s.grasp_plan.force_plan.report.L  # Σ ρ·f
    assert s.status == "stabilized"
    gains = s.grasp_plan.gains
    assert gains is not None
    assert gains.lower == pytest.approx(2.0 / 0.1, rel=1e-6)


def test_a_two_finger_pinch_is_answered_with_its_neutral_axis() -> None:
    """Issue 13 item 5: an antipodal pinch is a grasp, not bad input: the springs stiffen every
    axis but the contacts' line, which the result names."""
    data = _explicit([[0.1, 0, 0], [-0.1, 0, 0]], [[-1, 0, 0], [1, 0, 0]])
    scenario = build_scenario(data)
    gains = scenario.grasp_plan.gains
    assert gains is not None and gains.feasible
    assert scenario.status in ("stable", "stabilized")
    assert gains.neutral and "rotation about axis (+1.000, +0.000, +0.000)" in gains.neutral[0]
    assert "neutral" in scenario.grasp_plan.message


def test_explicit_contacts_are_checked_against_the_shape() -> None:
    with pytest.raises(ConfigError) as info:
        build_scenario(_explicit([[0.1, 0, 0], [-0.09, 0, 0]], [[-1, 0, 0], [1, 0, 0]]))
    assert info.value.field == "contacts.points[1]"
    assert "0.01 m off" in str(info.value)
    with pytest.raises(ConfigError) as info:
        build_scenario(_explicit([[0.1, 0, 0], [-0.1, 0, 0]], [[-1, 0, 0], [-1, 0, 0]]))
    assert info.value.field == "contacts.normals[1]"
    assert "outward" in str(info.value)


def test_build_errors_name_the_file_and_line(tmp_path: Path) -> None:
    text = (configs_dir() / "paper_sphere_spatial.yaml").read_text(encoding="utf-8")
    start = text.index("contacts:")
    end = text.index("friction:")
    contacts = "contacts:\n  points: [[0.1, 0, 0], [-0.09, 0, 0], [0, 0.1, 0]]\n"
    contacts += "  normals: [[-1, 0, 0], [1, 0, 0], [0, -1, 0]]\n\n"
    bad = tmp_path / "off.yaml"
    bad.write_text(text[:start] + contacts + text[end:], encoding="utf-8")
    line = 1 + text[:start].count("\n") + 1  # the points line
    with pytest.raises(ConfigError) as info:
        build_scenario(bad)
    assert info.value.file == str(bad)
    assert str(info.value).startswith(f"{bad}: contacts.points[1] (line {line}): ")
    assert info.value.line == line


def test_a_box_edge_accepts_either_face_normal() -> None:
    box = {"shape": "box", "size": [0.1, 0.1, 0.1], "mass": 0.5}
    edge = [[0.05, 0.05, 0.0], [-0.05, -0.05, 0.0]]
    for normals in ([[-1, 0, 0], [1, 0, 0]], [[0, -1, 0], [0, 1, 0]]):
        data = _explicit(edge, normals)
        data["object"] = box
        assert build_scenario(data).grasp.n == 2
    data = _explicit(edge, [[0, 0, -1], [1, 0, 0]])
    data["object"] = box
    with pytest.raises(ConfigError, match="normals"):
        build_scenario(data)


def test_planar_needs_points_in_the_plane() -> None:
    data = _explicit([[0, 0, 0.1], [0, 0, -0.1]], [[0, 0, -1], [0, 0, 1]])
    data["planar"] = True
    with pytest.raises(ConfigError) as info:
        build_scenario(data)
    assert info.value.field == "contacts.points[0]"
    data = _config("allegro_sphere", planar=True)
    with pytest.raises(ConfigError) as info:
        build_scenario(data)
    assert info.value.field == "planar"


# -- hands -----------------------------------------------------------------------------------
def test_one_contact_per_finger(hand: Hand) -> None:
    data = _config("allegro_box", contacts={"directions": [[0, 0, 1], [0, 0, -1]]})
    with pytest.raises(ConfigError) as info:
        build_scenario(data, hand=hand)
    assert info.value.field == "contacts.directions"
    assert "4 contacts" in str(info.value)
    assert "thumb" in str(info.value)


def test_an_unreachable_object_names_the_contacts(hand: Hand) -> None:
    data = _config("allegro_sphere", object__pose__position=[0.5, 0.0, 0.3])
    with pytest.raises(ConfigError) as info:
        build_scenario(data, hand=hand)
    assert info.value.field == "contacts"
    assert "cannot reach" in str(info.value)
    assert isinstance(info.value.__cause__, ReachError)


def test_a_given_hand_is_reused_and_must_match(hand: Hand) -> None:
    s = build_scenario("allegro_sphere", hand=hand)
    assert s.hand is hand
    with pytest.raises(GraspError, match="allegro_right"):
        build_scenario("trifinger_cube", hand=hand)


def test_the_default_pose_is_the_hint(hand: Hand) -> None:
    s = build_scenario(_config("allegro_sphere", object__pose=...), hand=hand)
    hint = hand.grasp_hint
    assert hint is not None
    assert np.allclose(s.transform_object_to_palm[:3, 3], hint.position)
    assert np.allclose(s.transform_object_to_palm[:3, :3], hint.rotation)


def test_the_controller_tracks_the_plan() -> None:
    s = _shipped("allegro_sphere")
    ctrl = s.controller()
    assert isinstance(ctrl, HandController)
    assert s.placement is not None
    assert np.allclose(ctrl.targets, s.placement.fingertip_positions)
    assert np.allclose(ctrl.forces, s.forces_in_palm)
    kp, kv, _ = s.controller_gains()
    assert kp == pytest.approx(s.grasp_plan.kp)
    assert kv == pytest.approx(s.grasp_plan.kv)
    # at the plan, at rest, the torque is gravity compensation plus Jᵀ f_d (no spring term)
    hand = s.hand
    assert hand is not None
    q = s.placement.q
    tau = ctrl.step(q, np.zeros(hand.nv))
    J = hand.fingertip_jacobians(q)
    expected = hand.gravity_torques(q) + np.einsum("nav,na->v", J, s.forces_in_palm)
    assert np.allclose(tau, expected, atol=1e-9)
    assert not ctrl.status.fault


def test_controller_overrides_from_the_config() -> None:
    s = build_scenario(_config("allegro_box", controller={"kp": 123.0, "kv": 4.5}))
    assert s.controller_gains()[:2] == (123.0, 4.5)
    s = build_scenario(_config("allegro_box", controller={"kp": 123.0}))
    kp, kv, why = s.controller_gains()
    assert kp == 123.0
    assert np.isfinite(kv)
    assert kv > 0
    assert "config" in why


def test_no_compatible_gain_keeps_liapunov_stability() -> None:
    s = build_scenario(_config("allegro_sphere", friction=0.3, disturbance__translation=0.002))
    assert _no_compatible_gain(s.status)
    gains = s.grasp_plan.gains
    assert gains is not None
    kp, kv, why = s.controller_gains()
    assert kp > gains.lower
    assert np.isfinite(kv)
    assert "no compatible gain" in why
    assert s.show().html()  # drawn with its status


def test_a_bare_grasp_has_no_controller() -> None:
    s = _shipped("paper_sphere_spatial")
    assert s.hand is None
    assert s.placement is None
    with pytest.raises(GraspError, match="needs a hand"):
        s.controller()


def test_the_forces_section_is_the_plan_options() -> None:
    s = _shipped("allegro_sphere")
    opts = s.plan_options
    assert isinstance(opts, PlanOptions)
    assert opts.reference == 2.0  # forces.grip
    assert (opts.objective, opts.solver, opts.facets, opts.planar) == ("norm", "daqp", 8, False)
    assert plan_options(s.config) == opts
    again = plan_forces(s.grasp, opts)  # the plan is the planner's answer to these options
    np.testing.assert_allclose(again.forces, s.grasp_plan.forces, atol=1e-9)
    assert _shipped("paper_superellipse_planar").plan_options.planar


def test_controller_gains_is_a_function_of_the_plan_and_the_controller_section() -> None:
    s = build_scenario(_config("allegro_box", controller={"kp": 123.0, "kv": 4.5}))
    assert controller_gains(s.grasp_plan, s.config.controller) == s.controller_gains()
    kp, kv, why = controller_gains(s.grasp_plan)  # without the section: the plan's own gains
    assert kp == pytest.approx(s.grasp_plan.kp)
    assert kv == pytest.approx(s.grasp_plan.kv)
    assert "selected" in why


def test_result_name_and_loading_forms(tmp_path: Path) -> None:
    assert ScenarioResult is Scenario
    data = _config("paper_sphere_spatial")
    s = build_scenario(data)
    assert s.source is None
    assert s.name == "paper_sphere_spatial"
    path = tmp_path / "copy.yaml"
    path.write_text((configs_dir() / "paper_sphere_spatial.yaml").read_text())
    assert build_scenario(path).source == str(path)
    assert build_scenario(load_config(path)).status == s.status
    with pytest.raises(GraspError, match="config"):
        build_scenario(42)


def test_cone_margin_and_contact_point_control_from_the_config() -> None:
    base = load_config("allegro_sphere")
    cfg = base.model_copy(update={"forces": base.forces.model_copy(update={"cone_margin": 0.05})})
    s = build_scenario(cfg)
    assert np.all(s.grasp_plan.force_plan.cone_margins >= 0.05 - 1e-9)
    assert s.plan_options.cone_margin == 0.05
    q, dq = s.placement.q, np.zeros(s.hand.nv)
    f = s.forces_in_palm
    # at the planned pose, at rest: gravity plus the planned forces through the Jacobians of the
    # driven points — the pad centres, or the contact points where the forces really act
    for point, hand in (("pad", s.hand), ("contact", contact_point_hand(s.hand, s.placement))):
        ctrl = s.controller(control_point=point)
        J = hand.fingertip_jacobians(q)
        want = s.hand.gravity_torques(q) + np.einsum("nav,na->v", J, f)
        np.testing.assert_allclose(ctrl.step(q, dq), want, atol=1e-9)
    contact = s.controller(control_point="contact")
    np.testing.assert_allclose(contact.targets, s.placement.contact_points, atol=1e-12)
    with pytest.raises(GraspError, match="control_point"):
        s.controller(control_point="palm")


def test_a_planar_scenario_is_planned_and_simulated_as_planar(monkeypatch) -> None:
    """issue 13, item 4 (the scenario's side): ``planar: true`` reaches the plan, the gains and
    what the simulation is given (the simulator reads them from the plan)."""
    import handctrl.sim as sim
    from handctrl.cli import main

    s = build_scenario("paper_superellipse_planar")
    assert s.planar and s.plan_options.planar
    assert s.grasp_plan.force_plan.planar and s.grasp_plan.force_plan.report.planar
    assert s.grasp_plan.gains is not None and s.grasp_plan.gains.planar
    given: list[Any] = []

    def spy(plan: Any, **kwargs: Any) -> Any:
        given.append(plan)
        raise ConfigError("stop here", field="spy")

    monkeypatch.setattr(sim, "run_simulation_report", spy)
    assert main(["simulate", "paper_superellipse_planar"]) == 2
    assert given and given[0].force_plan.planar and given[0].gains.planar


def _pinch(**extra: Any) -> dict[str, Any]:
    """A bare two-finger pinch beside the centre of mass (gravity has a moment about its line)."""
    return {
        "object": {"shape": "sphere", "radius": 0.04, "mass": 0.2},
        "hand": None,
        "contacts": {"directions": [[1.0, 0.5, 0.0], [-1.0, 0.5, 0.0]]},
        "friction": 1.0,
        "forces": {"f_min": 1.0},
        **extra,
    }


def test_torsional_friction_makes_soft_contacts():
    hard = build_scenario(_pinch())
    assert hard.grasp.torsional_friction is None and hard.grasp_plan.status == "infeasible"
    soft = build_scenario(_pinch(torsional_friction=[0.01, 0.02]))
    np.testing.assert_array_equal(soft.grasp.torsional_friction, [0.01, 0.02])
    fp = soft.grasp_plan.force_plan
    assert fp.feasible and fp.torsions is not None and fp.torsion_margins.min() >= -1e-12
    assert soft.grasp_plan.gains is not None
    np.testing.assert_array_equal(soft.grasp_plan.gains.torsions, fp.torsions)
    assert soft.grasp_plan.gains.in_equilibrium  # the couples are part of its check
    with pytest.raises(ConfigError, match="torsional_friction"):
        build_scenario(_pinch(torsional_friction=-0.01))
    with pytest.raises(ConfigError, match="torsional_friction"):
        build_scenario(_pinch(torsional_friction=[0.01, 0.01, 0.01]))
