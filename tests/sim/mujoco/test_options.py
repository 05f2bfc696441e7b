"""MujocoOptions: validated on construction, keyword overrides, unknown names listed."""

from __future__ import annotations

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.sim.mujoco import MujocoOptions, Push


def test_defaults_and_replace() -> None:
    o = MujocoOptions()
    assert (o.duration, o.timestep, o.palm, o.contact, o.control_point) == (
        3.0,
        1e-3,
        "up",
        "friction",
        "pad",
    )
    assert o.kp is None and o.kv is None and o.push is None
    p = o.replace(duration=1.0, palm=[0.0, 0.0, -9.81], kp=[1.0, 2.0, 3.0, 4.0], push=Push())
    assert p.duration == 1.0 and o.duration == 3.0  # frozen: a copy
    assert isinstance(p.palm, np.ndarray) and not p.palm.flags.writeable
    assert isinstance(p.kp, np.ndarray) and not p.kp.flags.writeable
    assert MujocoOptions.resolve(None, {"duration": 2.0}).duration == 2.0
    assert MujocoOptions.resolve(o, {}) is o
    assert MujocoOptions(kp=np.float64(5.0)).kp == 5.0
    assert MujocoOptions(torque_limits=np.inf).torque_limits == np.inf


@pytest.mark.parametrize(
    ("changes", "argument"),
    [
        ({"duration": 0.0}, "duration"),
        ({"timestep": -1e-3}, "timestep"),
        ({"palm": "sideways"}, "palm"),
        ({"palm": [0.0, -9.81]}, "palm"),
        ({"contact": "glue"}, "contact"),
        ({"collide": "some"}, "collide"),
        ({"control_point": "tip"}, "control_point"),
        ({"mode": "torque"}, "mode"),
        ({"kp": -1.0}, "kp"),
        ({"kv": "stiff"}, "kv"),
        ({"kp": float("nan")}, "kp"),
        ({"mu": -0.1}, "mu"),
        ({"torque_limits": -1.0}, "torque_limits"),
        ({"noslip_iterations": 2.5}, "noslip_iterations"),
        ({"push": (0.0, 8.0, 0.0)}, "push"),
        ({"urdf": 3}, "urdf"),
        ({"settle_time": -1.0}, "settle_time"),
        ({"duration": 0.4}, "duration"),  # shorter than the settle time 0.5 s
        ({"duration": 0.01, "settle_time": 0.0}, "duration"),  # shorter than the start-up
        ({"duration": 1e12, "timestep": 1e-12}, "timestep"),  # too many steps
        ({"speed": 2.0}, "speed"),
    ],
)
def test_bad_options_name_the_field(changes: dict, argument: str) -> None:
    with pytest.raises(GraspError) as err:
        MujocoOptions().replace(**changes)
    assert err.value.argument == argument
    with pytest.raises(GraspError) as again:
        MujocoOptions.resolve(None, changes)
    assert again.value.argument == argument


def test_unknown_option_lists_the_fields() -> None:
    with pytest.raises(GraspError, match="control_point") as err:
        MujocoOptions.resolve(None, {"pushes": ()})
    assert err.value.argument == "pushes"
    with pytest.raises(GraspError) as err:
        MujocoOptions.resolve({"duration": 1.0}, {})  # type: ignore[arg-type]
    assert err.value.argument == "options"


def test_options_and_pushes_are_values() -> None:
    """Push() == Push() raised (the generated __eq__ compared arrays); options with array
    fields could neither be compared nor hashed (issue 13)."""
    assert Push() == Push() and hash(Push()) == hash(Push())
    assert Push(force=(0.0, 1.0, 0.0)) != Push() and Push() != "push"
    assert len({Push(), Push(), Push(torque=(0.0, 0.0, 0.1))}) == 2
    a = MujocoOptions(kp=[1.0, 2.0, 3.0, 4.0], palm=[0.0, 0.0, -9.81], push=Push())
    b = MujocoOptions(kp=np.array([1.0, 2.0, 3.0, 4.0]), palm=(0.0, 0.0, -9.81), push=Push())
    assert a == b and hash(a) == hash(b)
    assert a != a.replace(kp=[1.0, 2.0, 3.0, 5.0]) and a != a.replace(duration=4.0)
