"""A hand scenario held in MuJoCo: run_scenario takes the config's gravity, gains and controller."""

from __future__ import annotations

import numpy as np
import pytest

import handctrl as hc
from handctrl.errors import GraspError
from handctrl.scenario import build_scenario
from handctrl.scenario.mujoco import run_scenario, scenario_options


@pytest.mark.mujoco
def test_run_scenario_uses_the_config() -> None:
    scenario = build_scenario("allegro_sphere")
    r = run_scenario(scenario, duration=1.0)
    kp, kv, _ = scenario.controller_gains()
    assert r.kp == kp and r.kv == kv and r.palm == "fingers_up"  # gravity (0, 0, -9.81)
    np.testing.assert_allclose(r.gravity, scenario.config.gravity)
    assert r.held and r.max_drift < 5e-3 and r.saturation_count == 0
    with pytest.raises(GraspError, match="bare grasp"):
        run_scenario(build_scenario("paper_sphere_spatial"))
    assert hc.run_scenario is run_scenario  # the top-level name


@pytest.mark.mujoco
@pytest.mark.slow
@pytest.mark.parametrize("control_point", ["pad", "contact"])
def test_a_three_finger_scenario_holds_the_ball_in_mujoco(control_point: str) -> None:
    """Issue 12: three fingers of the Allegro plan, place and hold the ball; the idle ring
    finger touches nothing (the scene has pads only for the contact fingers)."""
    scenario = build_scenario("allegro_sphere_three")
    r = run_scenario(scenario, duration=3.0, control_point=control_point)
    assert r.fingers == ("thumb", "index", "middle")
    assert r.held and not r.dropped and r.max_drift < 3e-3 and r.fault_count == 0
    assert r.saturation_count == 0


def test_scenario_options_follow_the_controller_section() -> None:
    scenario = build_scenario("allegro_sphere")
    options = scenario_options(scenario)
    kp, kv, _ = scenario.controller_gains()
    assert (options.duration, options.kp, options.kv) == (3.0, kp, kv)
    ctl = scenario.config.controller
    if ctl is not None:
        assert (options.mode, options.timestep) == (ctl.mode, ctl.dt)
        assert options.null_kp == ctl.null_kp and options.null_kv == ctl.null_kv
    assert scenario_options(scenario, duration=0.8).duration == 0.8


def test_scenario_options_take_the_config_control_point() -> None:
    """run_scenario ignored the config's controller.control_point (issue 13)."""
    base = build_scenario("allegro_sphere")
    cfg = base.config
    assert cfg.controller is not None
    assert scenario_options(base).control_point == cfg.controller.control_point == "pad"
    contact = cfg.model_copy(
        update={"controller": cfg.controller.model_copy(update={"control_point": "contact"})}
    )
    assert scenario_options(build_scenario(contact)).control_point == "contact"


def test_a_run_shorter_than_the_settle_time_is_refused_by_name() -> None:
    """A duration under the settle time (0.5 s) raised a bare numpy error (issue 13)."""
    scenario = build_scenario("allegro_sphere")
    for duration in (0.3, 0.01, 1e-5):
        with pytest.raises(GraspError, match="settle") as err:
            run_scenario(scenario, duration=duration)
        assert err.value.argument == "duration"
