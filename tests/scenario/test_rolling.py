"""``contact_model: rolling`` in scenarios and the CLI: the window is gain_bounds of the rolling
model with the controller's fingertip stiffness, assembled here by hand from the library's
parts; point scenarios keep the paper's numbers; a bare grasp refuses rolling."""

from __future__ import annotations

import json

import numpy as np
import pytest

from handctrl import HandController, gain_bounds
from handctrl.cli import main
from handctrl.control import realised_compliance, stiffness_split
from handctrl.errors import ConfigError
from handctrl.gains import Pads
from handctrl.scenario import build_scenario
from handctrl.scenario.loader import load_config


def _rolling(name: str, **controller):
    cfg = load_config(name)
    update = {"contact_model": "rolling"}
    if controller:
        update["controller"] = cfg.controller.model_copy(update=controller)
    return cfg, build_scenario(cfg.model_copy(update=update))


def _by_hand(point, control_point: str):
    """The rolling window of a point-planned hand scenario, assembled from the library's parts:
    the controller of the plan, its 6×6 stiffness split, the fingers' rigid wrenches, the pads
    and the curvature, all turned into the object frame here."""
    cfg, plan, hand, placement = point.config, point.grasp_plan, point.hand, point.placement
    ctl = cfg.controller
    ctrl = HandController.from_plan(
        hand,
        plan,
        placement,
        control_point=control_point,
        kp=1.0,
        kv=0.0,
        null_kp=ctl.null_kp,
        null_kv=ctl.null_kv,
    )
    W, K0 = stiffness_split(ctrl)
    rigid = realised_compliance(ctrl).constraints
    R = point.transform_object_to_palm[:3, :3]
    B = np.kron(np.eye(2), R.T)
    local = point.shape.curvature(point.grasp.points)
    pads = Pads(
        hand.pad_radius,
        local.principal,
        local.directions,
        control="centre" if control_point == "pad" else "contact",
        base_stiffness=np.einsum("ab,nbc,dc->nad", B, 0.5 * (K0 + K0.transpose(0, 2, 1)), B),
        constraints=[B @ N for N in rigid],
    )
    d = cfg.disturbance
    return gain_bounds(
        point.grasp,
        plan.forces,
        disturbance=d.translation,
        rotation=d.rotation,
        weights=np.einsum("ab,nbc,dc->nad", B, W, B),
        contact_model="rolling",
        pads=pads,
    )


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "control_point"), [("allegro_sphere", "pad"), ("allegro_box", "contact")]
)
def test_a_rolling_scenario_window_is_gain_bounds_with_the_controllers_pads(name, control_point):
    cfg, s = _rolling(name, control_point=control_point)
    point = build_scenario(cfg.model_copy(update={"controller": s.config.controller}))
    gb = s.grasp_plan.gains
    ref = _by_hand(point, control_point)
    assert gb.contact_model == "rolling" and s.gain_options["contact_model"] == "rolling"
    np.testing.assert_allclose(s.grasp_plan.forces, point.grasp_plan.forces, rtol=0, atol=1e-12)
    for field in ("lower", "upper", "kp", "static_upper"):
        assert getattr(gb, field) == pytest.approx(getattr(ref, field), rel=1e-9), field
    # and not the point model's window
    assert abs(gb.lower / point.grasp_plan.gains.lower - 1) > 0.05


def test_point_scenarios_keep_the_papers_numbers():
    for model in (None, "point"):
        cfg = load_config("paper_sphere_spatial").model_copy(update={"contact_model": model})
        gb = build_scenario(cfg).grasp_plan.gains
        assert gb.contact_model == "point"
        assert gb.lower == pytest.approx(10.0, rel=1e-6)  # f_n / a
        assert gb.upper == pytest.approx(0.2 / (0.01 * np.sqrt(1.04)), rel=1e-6)  # 19.6 N/m
        assert gb.max_disturbance == pytest.approx(0.1 * 0.2 / np.sqrt(1.04), rel=1e-6)  # 1.96 cm


def test_rolling_without_a_hand_is_refused_with_the_reason():
    cfg = load_config("paper_sphere_spatial").model_copy(update={"contact_model": "rolling"})
    with pytest.raises(ConfigError, match="contact_model") as err:
        build_scenario(cfg)
    assert "needs a hand" in str(err.value) and "hand: null" in str(err.value)


def test_rolling_needs_the_cartesian_law():
    with pytest.raises(ConfigError, match=r"controller\.mode"):
        _rolling("allegro_sphere", mode="joint")


@pytest.mark.slow
def test_the_cli_option_overrides_the_files_model(capsys):
    assert main(["gains", "allegro_sphere", "--contact-model", "rolling", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    _, s = _rolling("allegro_sphere")
    assert data["contact_model"] == "rolling"
    assert data["lower"] == pytest.approx(s.grasp_plan.gains.lower, rel=1e-12)
    assert main(["gains", "allegro_sphere", "--contact-model", "point"]) == 0
    out = capsys.readouterr().out
    assert "contact model: point" in out
    assert main(["plan", "allegro_sphere", "--contact-model", "rolling", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["gains"]["contact_model"] == "rolling"


def test_the_cli_choices_are_the_schemas():
    from handctrl.cli.parser import CONTACT_MODELS
    from handctrl.scenario.schema import CONTACT_MODELS as SCHEMA

    assert CONTACT_MODELS == SCHEMA
