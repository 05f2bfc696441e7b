"""``contact_model: soft`` in scenarios and the CLI: a bare grasp's soft window is gain_bounds of
the soft model with the config's rotational stiffness, assembled here by hand; the shipped
pinch is free to spin about its axis under the point model and held under the soft one; what a
soft scenario lacks is refused naming the key; the hands' rigid finger directions are refused
with the reason."""

from __future__ import annotations

import json

import numpy as np
import pytest

import handctrl as hc
from handctrl.cli import main
from handctrl.errors import ConfigError
from handctrl.gains import Pads
from handctrl.scenario import build_scenario
from handctrl.scenario.loader import load_config, parse_config

PINCH = "pinch_box_soft"


def _pinch(**update):
    return load_config(PINCH).model_copy(update=update)


def test_the_shipped_pinch_window_is_the_soft_model_of_its_config():
    cfg = load_config(PINCH)
    s = build_scenario(cfg)
    gb = s.grasp_plan.gains
    assert s.status == "stabilized" and gb.contact_model == "soft"
    w_r, gamma = cfg.rotational_stiffness, cfg.torsional_friction
    W = np.zeros((2, 6, 6))
    W[:, :3, :3] = np.eye(3)
    W[:, 3:, 3:] = w_r * np.eye(3)
    d = cfg.disturbance
    ref = hc.gain_bounds(
        s.grasp,
        s.grasp_plan.forces,
        disturbance=d.translation,
        rotation=d.rotation,
        weights=W,
        contact_model="soft",
        pads=Pads(0.0, torsional_friction=gamma),
        torsions=s.grasp_plan.force_plan.torsions,
    )
    for field in ("lower", "upper", "kp", "kv", "max_disturbance"):
        assert getattr(gb, field) == pytest.approx(getattr(ref, field), rel=1e-12), field
    # the point model leaves the spin about the grasp axis (x) free; the soft model holds it
    point = build_scenario(_pinch(contact_model="point")).grasp_plan.gains
    assert gb.neutral == () and len(point.neutral) == 1
    assert "axis (+1.000, +0.000, +0.000)" in point.neutral[0]
    K = gb.object_stiffness(gb.kp)
    assert K[3, 3] == pytest.approx(2.0 * gb.kp * w_r, rel=1e-9)  # 2 k_p w_r about the axis
    assert point.object_stiffness(gb.kp)[3, 3] == pytest.approx(0.0, abs=1e-12)
    # the fingers' rotational damping damps that spin: a finite k_v, every mode damped
    assert np.isfinite(gb.kv) and gb.damping_ratio == pytest.approx(1.0, rel=1e-6)


def test_given_forces_are_analysed_with_the_soft_model():
    cfg = load_config(PINCH)
    planned = build_scenario(cfg)
    data = cfg.model_dump(exclude_none=True)
    data["contacts"] = {
        "points": planned.grasp.points.tolist(),
        "normals": planned.grasp.normals.tolist(),
        "forces": planned.grasp_plan.forces.tolist(),
    }
    given = build_scenario(parse_config(data))
    assert given.forces_given and given.grasp_plan.gains.contact_model == "soft"
    assert given.grasp_plan.gains.lower == pytest.approx(planned.grasp_plan.gains.lower, rel=1e-9)


@pytest.mark.parametrize(
    ("update", "field", "words"),
    [
        ({"torsional_friction": None}, "torsional_friction", "give torsional_friction"),
        ({"rotational_stiffness": None}, "rotational_stiffness", "rotational stiffness"),
        ({"rotational_stiffness": [1e-4, 1e-4, 1e-4]}, "rotational_stiffness", "one per contact"),
    ],
)
def test_what_a_bare_soft_grasp_lacks_is_refused_naming_the_key(update, field, words):
    data = load_config(PINCH).model_dump(exclude_none=True)
    data.update(update)
    data = {k: v for k, v in data.items() if v is not None}
    with pytest.raises(ConfigError, match=words) as err:
        build_scenario(parse_config(data))
    assert err.value.field == field


def test_a_hand_takes_no_rotational_stiffness():
    data = load_config("allegro_sphere").model_dump(exclude_none=True)
    data["rotational_stiffness"] = 1e-4
    with pytest.raises(ConfigError, match="comes from its controller") as e:
        parse_config(data)
    assert e.value.field == "rotational_stiffness"


def test_a_hand_whose_fingers_are_rigid_is_refused_with_the_reason():
    """The Allegro's four-joint fingers are rigid along two wrenches each: with the spins
    locked they would hold the object rigidly, which the soft model does not take."""
    cfg = load_config("allegro_sphere")
    with pytest.raises(ConfigError) as err:
        build_scenario(cfg.model_copy(update={"contact_model": "soft"}))
    assert err.value.field == "torsional_friction"
    with pytest.raises(ConfigError, match="rigid along 2 wrenches") as err:
        build_scenario(
            cfg.model_copy(update={"contact_model": "soft", "torsional_friction": 0.005})
        )
    assert err.value.field == "contact_model" and "contact_model: rolling" in str(err.value)


def test_the_cli_plans_gains_and_simulates_a_soft_scenario(capsys):
    assert main(["plan", PINCH, "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    s = build_scenario(PINCH)
    assert plan["gains"]["contact_model"] == "soft" and plan["gains"]["neutral"] == []
    assert plan["force_plan"]["torsions"] == [0.0, 0.0]
    assert plan["gains"]["kp"] == pytest.approx(s.grasp_plan.kp, rel=1e-12)
    assert main(["gains", PINCH, "--contact-model", "point", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    assert point["contact_model"] == "point" and len(point["neutral"]) == 1
    assert main(["gains", PINCH]) == 0
    assert "contact model: soft" in capsys.readouterr().out
    assert main(["simulate", PINCH, "--json", "--duration", "2"]) == 0  # agrees
    sim = json.loads(capsys.readouterr().out)
    assert sim["outcome"] == "bounded" and sim["verdict"] == "marginal"  # the point model's
    assert sim["contact_model"] == "soft" and sim["simulated_contact_model"] == "point"
    assert np.isfinite(sim["kv"])
    main(["simulate", PINCH, "--duration", "0.5"])
    assert "without the soft contacts' rotational stiffness" in capsys.readouterr().out
    # a bare grasp without γ cannot be soft: the option is refused naming the key
    assert main(["gains", "paper_sphere_spatial", "--contact-model", "soft"]) == 2
    assert "torsional_friction" in capsys.readouterr().err
