"""Fixtures of the control tests: a planned Allegro configuration and a controller factory;
every control test runs on both backends (the compiled Numba tick and the NumPy fallback)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from handctrl.control import HandController
from handctrl.hand import Hand


@pytest.fixture(scope="module")
def planned(allegro: Hand) -> dict[str, np.ndarray]:
    """A configuration near the Allegro's pre-grasp, its fingertips and random forces."""
    rng = np.random.default_rng(1)
    q = allegro.q_pregrasp + 0.05 * rng.uniform(-1.0, 1.0, 16)
    return {"q": q, "x": allegro.fingertip_positions(q), "f": 0.5 * rng.normal(size=(4, 3))}


@pytest.fixture
def make(allegro: Hand, planned: dict[str, np.ndarray]) -> Callable[..., HandController]:
    """``make(**overrides)``: a controller on ``planned`` (kp 500, kv 5, small null gains)."""

    def build(**kw: Any) -> HandController:
        args = {"kp": 500.0, "kv": 5.0, "null_kp": 0.05, "null_kv": 0.002, "q_target": planned["q"]}
        args.update(kw)
        return HandController(allegro, planned["x"], planned["f"], **args)

    return build


@pytest.fixture(autouse=True, params=["numba", "numpy"])
def backend(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """The controller backend of the test (HANDCTRL_CONTROL_BACKEND): each test runs twice."""
    monkeypatch.setenv("HANDCTRL_CONTROL_BACKEND", request.param)
    return str(request.param)
