"""The classified response of a held object: exponential growth, creep, settling, drops — the
same verdict whatever the axis of the motion (issue 14, item 3)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from handctrl.errors import GraspError
from handctrl.sim.mujoco import classify_response

T = np.arange(1, 10001) * 1e-3  # 10 s at 1 kHz


def _run(angle: np.ndarray, axis: np.ndarray, shift: np.ndarray | None = None, dropped=False):  # type: ignore[no-untyped-def]
    u = axis / np.linalg.norm(axis)
    q = np.concatenate([np.sin(0.5 * angle)[:, None] * u, np.cos(0.5 * angle)[:, None]], axis=1)
    pos = np.zeros((len(T), 3)) if shift is None else shift
    return SimpleNamespace(
        time=T,
        position=pos,
        quaternion=q,
        dropped=dropped,
        max_rotation=float(np.abs(angle).max()),  # from the planned pose (the start)
        max_drift=float(np.linalg.norm(pos, axis=1).max()),
    )


@pytest.mark.parametrize("axis", [(1.0, 0, 0), (0, 1.0, 0), (0, 0.6, 0.8)])
def test_the_verdict_does_not_depend_on_the_axis(axis: tuple[float, ...]) -> None:
    u = np.array(axis)
    s = np.maximum(T - 1.0, 0.0)
    grow = _run(1e-3 * np.exp(0.6 * s) * (T > 1.0), u)  # a kick at 1 s, then e^{0.6 (t − 1)}
    r = classify_response(grow, 1.0, 0.04)
    assert r.verdict == "diverges" and r.unstable
    assert r.growth_rate == pytest.approx(0.6, rel=0.05)
    creep = _run(1e-3 + 2e-4 * np.maximum(T - 1.0, 0.0), u)
    c = classify_response(creep, 1.0, 0.04)
    assert c.verdict == "creeps" and not c.unstable
    assert c.creep_rate == pytest.approx(2e-4, rel=1e-3)
    settle = _run(1e-3 * np.exp(-3.0 * s) * (T > 1.0), u)  # kicked, then back
    assert classify_response(settle, 1.0, 0.04).verdict == "settles"


def test_translation_counts_in_units_of_the_object_size() -> None:
    shift = np.zeros((len(T), 3))
    shift[:, 1] = 1e-5 * np.exp(np.maximum(T - 1.0, 0.0)) * (T > 1.0)  # grows like e^t
    r = classify_response(_run(np.zeros(len(T)), np.array([1.0, 0, 0]), shift), 1.0, 0.02)
    assert r.verdict == "diverges" and r.growth_rate == pytest.approx(1.0, rel=0.05)
    assert 1e-5 * np.exp(0.5) / 0.02 < r.start_deviation < 1e-5 * np.exp(1.0) / 0.02


def test_a_drop_is_a_drop_and_bad_times_are_named() -> None:
    r = classify_response(_run(np.zeros(len(T)), np.array([1.0, 0, 0]), dropped=True), 1.0, 0.04)
    assert r.verdict == "drops" and r.unstable
    with pytest.raises(GraspError) as err:
        classify_response(_run(np.zeros(len(T)), np.array([1.0, 0, 0])), 9.9, 0.04)
    assert err.value.argument == "start"
    with pytest.raises(GraspError) as err:
        classify_response(_run(np.zeros(len(T)), np.array([1.0, 0, 0])), 1.0, 0.0)
    assert err.value.argument == "length"


@pytest.mark.parametrize(("degrees", "verdict"), [(60.0, "departs"), (9.0, "settles")])
def test_a_grasp_that_rolled_away_before_the_kick_departs(degrees: float, verdict: str) -> None:
    """Rolled away while settling (before the kick at 1 s), then at rest far from the plan: the
    fit after the kick sees nothing, the departure from the planned pose is the verdict (more
    than 10°); a smaller offset settles."""
    angle = np.radians(degrees) * np.minimum(T / 0.5, 1.0)
    r = classify_response(_run(angle, np.array([0, 0, 1.0])), 1.0, 0.03)
    assert r.verdict == verdict and r.unstable == (verdict == "departs")
    shift = np.zeros((len(T), 3))
    shift[:, 0] = 6e-3 * np.minimum(T / 0.5, 1.0)  # 6 mm away: departs too
    moved = classify_response(_run(np.zeros(len(T)), np.array([1.0, 0, 0]), shift), 1.0, 0.03)
    assert moved.verdict == "departs"
