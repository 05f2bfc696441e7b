"""Shared fixtures: seeded generators, random grasps, the shipped hands, finite differences.

The hands are session-scoped (building one takes ~0.1 s): a test that changes a hand (its
gravity, say) must restore it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import settings

from handctrl.theory.spatial import grasp_matrix

# No per-example deadline: speed is measured in benchmarks/, not asserted by tests, and a first
# example may compile Numba kernels when the cache is cold (a fresh clone: seconds).
settings.register_profile("handctrl", deadline=None)
settings.load_profile("handctrl")


def _equilibrate(
    points: np.ndarray, forces: np.ndarray, *, moment_only: bool = False
) -> np.ndarray:
    """Project forces onto the null space of the grasp matrix (or of its moment rows)."""
    G = grasp_matrix(points)
    if moment_only:
        G = G[3:]
    x = forces.ravel()
    x = x - np.linalg.pinv(G) @ (G @ x)
    return x.reshape(-1, 3)


def central_difference(fun: Callable[[np.ndarray], Any], x: np.ndarray, eps: float) -> np.ndarray:
    r"""The Jacobian of ``fun`` at ``x`` by central differences, shape (*fun(x).shape, x.size):
    :math:`\partial_k f \approx (f(x + \epsilon e_k) - f(x - \epsilon e_k)) / 2\epsilon`."""
    x = np.asarray(x, dtype=np.float64)
    cols = []
    for k in range(x.size):
        e = np.zeros_like(x)
        e.flat[k] = eps
        cols.append((np.asarray(fun(x + e)) - np.asarray(fun(x - e))) / (2.0 * eps))
    return np.stack(cols, axis=-1)


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator (each test gets the same stream)."""
    return np.random.default_rng(20261214)


@pytest.fixture
def equilibrate() -> Callable[..., np.ndarray]:
    """``equilibrate(points, forces, moment_only=False)``: forces in (moment) equilibrium."""
    return _equilibrate


@pytest.fixture
def fd_jacobian() -> Callable[..., np.ndarray]:
    """``fd_jacobian(fun, x, eps=1e-6)``: the central-difference Jacobian (the one FD helper)."""

    def jac(fun: Callable[[np.ndarray], Any], x: np.ndarray, eps: float = 1e-6) -> np.ndarray:
        return central_difference(fun, x, eps)

    return jac


@pytest.fixture
def sphere_contacts() -> Callable[..., tuple[np.ndarray, np.ndarray]]:
    """``sphere_contacts(rng, n, radius)``: n random points on a sphere and inward normals."""

    def make(
        rng: np.random.Generator, n: int, radius: float = 0.05
    ) -> tuple[np.ndarray, np.ndarray]:
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return radius * d, -d

    return make


@pytest.fixture(scope="session")
def allegro() -> Any:
    """The Allegro right hand of the registry (one per test session; restore what you change)."""
    from handctrl.hand import Hand

    return Hand.allegro()


@pytest.fixture(scope="session")
def trifinger() -> Any:
    """The three-finger hand of ``robots/`` (one per test session)."""
    from handctrl.hand import Hand

    return Hand.trifinger()


@pytest.fixture(scope="session")
def allegro_placement(allegro: Any) -> Any:
    """The Allegro's default placement around the 4 cm ball of its registry hint."""
    from handctrl.hand import default_placement

    return default_placement(allegro)


#: Set (to anything but "" or "0") in CI: a browser test then fails when Chromium is missing.
REQUIRE_BROWSER = "HANDCTRL_REQUIRE_BROWSER"


@pytest.fixture(autouse=True)
def _browser_available(request: pytest.FixtureRequest) -> None:
    """Tests marked ``browser`` need headless Chromium: without it they skip, saying why and how
    to install it, unless $HANDCTRL_REQUIRE_BROWSER is set (CI), where they fail.
    """
    if request.node.get_closest_marker("browser") is None:
        return
    from handctrl.errors import BrowserError
    from handctrl.viewer.browser import chromium_path

    try:
        chromium_path()
        return
    except BrowserError as exc:
        missing = str(exc)
    if os.environ.get(REQUIRE_BROWSER, "") not in ("", "0"):
        pytest.fail(
            f"{missing} (${REQUIRE_BROWSER} is set: the browser is required)", pytrace=False
        )
    pytest.skip(f"{missing} (set ${REQUIRE_BROWSER}=1 to make this a failure)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """The long property-based runs (marker ``fuzz``) run only when asked: ``pytest -m fuzz``."""
    if "fuzz" in (config.getoption("-m") or ""):
        return
    skip = pytest.mark.skip(reason="the long property-based run: pytest -m fuzz")
    for item in items:
        if "fuzz" in item.keywords:
            item.add_marker(skip)
