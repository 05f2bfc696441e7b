"""The hand registry in ``robots/``: entries read into frozen specs, hands built from them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.hand import (
    FingerSpec,
    Hand,
    HandSpec,
    example_robot_data_share,
    hand_spec,
    known_hands,
    robots_dir,
)


def test_registry_lists_the_shipped_hands() -> None:
    assert {"allegro_right", "allegro_left", "trifinger"} <= set(known_hands())
    assert (robots_dir() / "trifinger.urdf").is_file()


def test_unknown_hand_name_lists_the_known_ones() -> None:
    with pytest.raises(GraspError) as err:
        Hand.from_registry("shadow_hand")
    assert err.value.argument == "name"
    for name in known_hands():
        assert name in str(err.value)
    with pytest.raises(GraspError) as err:
        hand_spec("shadow_hand")
    assert err.value.argument == "name"


def test_allegro_side_is_checked() -> None:
    with pytest.raises(GraspError) as err:
        Hand.allegro(side="middle")
    assert err.value.argument == "side"


def test_example_robot_data_share_holds_the_allegro() -> None:
    urdf = (
        example_robot_data_share()
        / "example-robot-data"
        / "robots"
        / "allegro_hand_description"
        / "urdf"
        / "allegro_right_hand.urdf"
    )
    assert urdf.is_file()


def test_a_spec_is_a_frozen_reading_of_the_yaml_entry() -> None:
    spec = hand_spec("trifinger")
    assert isinstance(spec, HandSpec)
    assert spec.name == "trifinger"
    assert spec.urdf == robots_dir() / "trifinger.urdf"
    assert spec.pad_radius == pytest.approx(0.0095)
    assert spec.torque_limit == pytest.approx(0.36)
    assert [f.name for f in spec.fingers] == ["finger0", "finger120", "finger240"]
    assert all(isinstance(f, FingerSpec) for f in spec.fingers)
    assert spec.fingers[0].q_pregrasp == (0.0, 0.7, -1.4)  # knee out
    assert spec.grasp is not None
    assert spec.grasp.shape == "cube"
    assert np.allclose(np.linalg.norm(spec.grasp.directions, axis=1), 1.0)
    assert not spec.grasp.directions.flags.writeable
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.name = "other"  # type: ignore[misc]


def test_from_spec_is_from_registry() -> None:
    a, b = Hand.from_spec(hand_spec("trifinger")), Hand.trifinger()
    assert a.fingers == b.fingers
    assert np.array_equal(a.q_pregrasp, b.q_pregrasp)
    assert np.array_equal(a.torque_limits, b.torque_limits)


def test_a_spec_whose_joints_disagree_with_the_tree_names_the_field() -> None:
    spec = hand_spec("trifinger")
    wrong = dataclasses.replace(spec.fingers[0], joints=tuple(reversed(spec.fingers[0].joints)))
    bad = dataclasses.replace(spec, fingers=(wrong, *spec.fingers[1:]))
    with pytest.raises(GraspError) as err:
        Hand.from_spec(bad)
    assert "fingers[0].joints" in str(err.value)


@pytest.mark.parametrize("name", ["allegro_right", "allegro_left", "trifinger"])
def test_meshes_resolve_and_poses_are_inside_the_limits(name: str) -> None:
    hand = Hand.from_registry(name)
    assert hand.visual_model is not None
    assert hand.collision_model is not None
    meshes = [g.meshPath for g in hand.visual_model.geometryObjects if g.meshPath]
    assert meshes
    assert all(Path(p).is_file() for p in meshes)
    for q in (hand.q_default, hand.q_pregrasp):
        assert np.all(q >= hand.lower)
        assert np.all(q <= hand.upper)
