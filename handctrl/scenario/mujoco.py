r"""A hand scenario held in MuJoCo: :func:`run_scenario` (``handctrl simulate CONFIG --engine
mujoco``).

The scenario gives the placement, the plan, the gravity (``gravity`` of the config, palm frame: a
named orientation of :data:`~handctrl.sim.mujoco.PALM_ORIENTATIONS` when it is one), the gains
(:meth:`~handctrl.scenario.Scenario.controller_gains`) and the controller section's null-space
gains, mode, control point and control period; :func:`scenario_options` turns them into
:class:`~handctrl.sim.mujoco.MujocoOptions`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.scenario.result import Scenario
from handctrl.sim.mujoco.options import MujocoOptions
from handctrl.sim.mujoco.result import MujocoResult
from handctrl.sim.mujoco.run import run_mujoco
from handctrl.sim.mujoco.scene import PALM_ORIENTATIONS

__all__ = ["run_scenario", "scenario_options"]


def scenario_options(scenario: Scenario, *, duration: float | None = None) -> MujocoOptions:
    """The :class:`~handctrl.sim.mujoco.MujocoOptions` of a hand scenario (module doc);
    ``duration`` [s] defaults to 3 s.
    """
    if scenario.hand is None or scenario.placement is None:
        raise scenario.config.error(
            "hand", f"{scenario.name!r} is a bare grasp (hand: null); MuJoCo needs a hand"
        )
    kp, kv, _ = scenario.controller_gains()
    options = MujocoOptions(
        duration=3.0 if duration is None else duration,
        palm=_palm_name(np.asarray(scenario.config.gravity, dtype=np.float64)),
        kp=kp,
        kv=kv,
    )
    ctl = scenario.config.controller
    if ctl is not None:
        options = options.replace(
            null_kp=ctl.null_kp,
            null_kv=ctl.null_kv,
            mode=ctl.mode,
            timestep=ctl.dt,
            control_point=ctl.control_point,
        )
    return options


def run_scenario(
    scenario: Scenario, *, duration: float | None = None, **overrides: Any
) -> MujocoResult:
    """:func:`~handctrl.sim.mujoco.run_mujoco` for a hand :class:`~handctrl.scenario.Scenario`.

    Parameters
    ----------
    scenario
        A scenario with a hand (``hand: null`` is a GraspError).
    duration
        Simulated time [s]; default 3 s.
    **overrides
        Fields of :class:`~handctrl.sim.mujoco.MujocoOptions` that override the scenario's
        (:func:`scenario_options`).

    Returns
    -------
    MujocoResult
        The measured run.
    """
    options = scenario_options(scenario, duration=duration)
    assert scenario.hand is not None and scenario.placement is not None  # scenario_options
    return run_mujoco(
        scenario.hand,
        scenario.placement,
        scenario.grasp_plan,
        shape=scenario.shape,
        options=options.replace(**overrides) if overrides else options,
    )


def _palm_name(gravity: FloatArray) -> str | FloatArray:
    """The name of :data:`~handctrl.sim.mujoco.PALM_ORIENTATIONS` for this gravity, else it."""
    for name, g in PALM_ORIENTATIONS.items():
        if np.allclose(gravity, g, rtol=0.0, atol=1e-9):
            return name
    return gravity
