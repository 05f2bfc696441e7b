"""Fixtures of the planning tests: the properties every plan must have."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import handctrl as hc


def _check_plan(plan: hc.ForcePlan, g: hc.Grasp) -> None:
    assert plan.status in ("stable", "unstable", "infeasible")
    if plan.status == "infeasible":
        return
    assert np.all(hc.cone_margin(plan.forces, g.normals, g.mu) >= -1e-9)
    assert plan.residual_norm <= 1e-8
    fn = np.einsum("ij,ij->i", plan.forces, g.normals)
    assert np.all(fn >= g.f_min - 1e-9) and np.all(fn <= g.f_max + 1e-9)
    assert plan.check().ok, plan.check().problems
    if plan.status == "stable":
        L, S, V = hc.lsv(g.points, plan.forces)
        assert L >= 0 and L * L + S >= -1e-12 and L * S - V >= -1e-12  # eqs. 14–16
        assert np.linalg.eigvalsh(hc.stiffness_tensor(g.points, plan.forces))[0] >= -1e-9


@pytest.fixture(scope="session")
def check_plan() -> Callable[[Any, Any], None]:
    """``check_plan(plan, grasp)``: admissible forces (true cones, bounds, equilibrium) and, for
    a "stable" plan, the L-S-V conditions (eqs. 14–16), all checked from scratch."""
    return _check_plan
