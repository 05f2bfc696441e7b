r"""Closed-loop checks of the predictions: the linearised closed loop (eq. 62), the grasped object
as a rigid body under the finger springs, and the hand holding it in MuJoCo (:mod:`.mujoco`).

Modules: ``inputs`` (grasp, forces, gains) → ``linear`` (eq. 62); ``forces`` (Newton–Euler) →
``integrator`` (RKMK4; ``compiled``: the same scheme in a Numba kernel, optional) →
``rigid_body`` (``simulate``, in and out: ``trajectory``) → ``report``; ``slide`` (the free
object's stick–slip after a target step: the predicted slide and the slide-threshold bound).

May import: everything left of it (``theory`` … ``control``); never ``viewer``, ``scenario``, ``cli``,
and nothing of ``handctrl.sim`` may import its optional ``handctrl.sim.mujoco``.
"""

from handctrl.sim.inputs import SimInputs, resolve_inputs
from handctrl.sim.integrator import STATE_SIZE, integrate
from handctrl.sim.linear import LinearModel, LinearVerdict, linear_model
from handctrl.sim.report import (
    SimulationReport,
    WorstTranslation,
    run_simulation_report,
    worst_translation,
)
from handctrl.sim.rigid_body import ObjectModel, contact_forces, simulate
from handctrl.sim.slide import FreeSlide, free_slide, slide_bound
from handctrl.sim.trajectory import Disturbance, SlipEvent, Trajectory

__all__ = [
    "STATE_SIZE",
    "Disturbance",
    "FreeSlide",
    "LinearModel",
    "LinearVerdict",
    "ObjectModel",
    "SimInputs",
    "SimulationReport",
    "SlipEvent",
    "Trajectory",
    "WorstTranslation",
    "contact_forces",
    "free_slide",
    "integrate",
    "linear_model",
    "resolve_inputs",
    "run_simulation_report",
    "simulate",
    "slide_bound",
    "worst_translation",
]
