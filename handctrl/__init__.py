"""handctrl: stable multi-finger grasps (Svinin, Ueda & Kaneko, *On the Liapunov stability of
multi-finger grasps*).

Analyse a force distribution (:func:`analyze_stability`), plan contact forces inside the friction
cones under the L-S-V stability conditions (:func:`plan_forces`), size the finger stiffness between
the Liapunov and the contact-stability bounds (:func:`gain_bounds`), and run the result on a real
hand model (:class:`HandController`).

May import: every stage; the analysis and planning stages eagerly, ``hand``, ``control``, ``sim``,
``viewer`` and ``scenario`` on first use (they pull in Pinocchio, meshcat, MuJoCo, pydantic).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from handctrl.errors import (
    ConfigError,
    GraspError,
    HandctrlError,
    InfeasibleGraspError,
    ReachError,
    SolverError,
)
from handctrl.files import ControllerSettings
from handctrl.gains import (
    GainBatch,
    GainBounds,
    GraspPlan,
    Pads,
    gain_bounds,
    gain_bounds_batch,
    plan_grasp,
)
from handctrl.planning import (
    BatchPlan,
    ForcePlan,
    ForcePlanner,
    Grasp,
    PlanCheck,
    PlanOptions,
    plan_batch,
    plan_file,
    plan_forces,
    plan_many,
)
from handctrl.shapes import Box, Cylinder, Shape, Sphere, SuperEllipse, SuperEllipseContacts
from handctrl.theory import (
    LSV,
    BatchStabilityReport,
    ForceDecomposition,
    StabilityReport,
    VirtualSprings,
    analyze_batch,
    analyze_stability,
    cone_margin,
    contact_frames,
    contact_tensor,
    decompose_forces,
    external_forces,
    friction_pyramid,
    geometric_center,
    grasp_matrix,
    gravity_lsv,
    in_cone,
    internal_lsv,
    lsv,
    modified_forces,
    normal_tangential,
    skew,
    stiffness_center,
    stiffness_tensor,
    tangent_basis,
    virtual_springs,
)

__version__ = "0.1.0"

if TYPE_CHECKING:
    from handctrl.control import (
        HandController,
        StepInfo,
    )
    from handctrl.hand import (
        CartesianStiffness,
        Hand,
        Placement,
        cartesian_stiffness,
        default_placement,
        geometric_stiffness,
        joint_stiffness,
        known_hands,
        place_grasp,
    )
    from handctrl.scenario import (
        Scenario,
        ScenarioConfig,
        build_scenario,
        find_config,
        known_configs,
        load_config,
    )
    from handctrl.scenario.mujoco import run_scenario
    from handctrl.sim import (
        Disturbance,
        LinearModel,
        SimulationReport,
        SlipEvent,
        Trajectory,
        linear_model,
        run_simulation_report,
        simulate,
    )
    from handctrl.sim.mujoco import (
        MujocoResult,
        Push,
        prepare_grasp,
        run_mujoco,
    )
    from handctrl.viewer import (
        GraspViewer,
    )

#: Names loaded on first use: they pull in Pinocchio, meshcat, MuJoCo or pydantic, which the
#: analysis and planning API does not need (``import handctrl`` stays light).
_LAZY = {
    "Hand": "hand",
    "known_hands": "hand",
    "CartesianStiffness": "hand",
    "cartesian_stiffness": "hand",
    "geometric_stiffness": "hand",
    "joint_stiffness": "hand",
    "Placement": "hand",
    "default_placement": "hand",
    "place_grasp": "hand",
    "HandController": "control",
    "StepInfo": "control",
    "Disturbance": "sim",
    "SimulationReport": "sim",
    "SlipEvent": "sim",
    "Trajectory": "sim",
    "run_simulation_report": "sim",
    "simulate": "sim",
    "LinearModel": "sim",
    "linear_model": "sim",
    "MujocoResult": "sim.mujoco",
    "Push": "sim.mujoco",
    "prepare_grasp": "sim.mujoco",
    "run_mujoco": "sim.mujoco",
    "run_scenario": "scenario.mujoco",
    "GraspViewer": "viewer",
    "ScenarioConfig": "scenario",
    "find_config": "scenario",
    "known_configs": "scenario",
    "load_config": "scenario",
    "Scenario": "scenario",
    "build_scenario": "scenario",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'handctrl' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"handctrl.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "LSV",
    "BatchPlan",
    "BatchStabilityReport",
    "Box",
    "CartesianStiffness",
    "ConfigError",
    "ControllerSettings",
    "Cylinder",
    "Disturbance",
    "ForceDecomposition",
    "ForcePlan",
    "ForcePlanner",
    "GainBatch",
    "GainBounds",
    "Grasp",
    "GraspError",
    "GraspPlan",
    "GraspViewer",
    "Hand",
    "HandController",
    "HandctrlError",
    "InfeasibleGraspError",
    "LinearModel",
    "MujocoResult",
    "Pads",
    "Placement",
    "PlanCheck",
    "PlanOptions",
    "Push",
    "ReachError",
    "Scenario",
    "ScenarioConfig",
    "Shape",
    "SimulationReport",
    "SlipEvent",
    "SolverError",
    "Sphere",
    "StabilityReport",
    "StepInfo",
    "SuperEllipse",
    "SuperEllipseContacts",
    "Trajectory",
    "VirtualSprings",
    "__version__",
    "analyze_batch",
    "analyze_stability",
    "build_scenario",
    "cartesian_stiffness",
    "cone_margin",
    "contact_frames",
    "contact_tensor",
    "decompose_forces",
    "default_placement",
    "external_forces",
    "find_config",
    "friction_pyramid",
    "gain_bounds",
    "gain_bounds_batch",
    "geometric_center",
    "geometric_stiffness",
    "grasp_matrix",
    "gravity_lsv",
    "in_cone",
    "internal_lsv",
    "joint_stiffness",
    "known_configs",
    "known_hands",
    "linear_model",
    "load_config",
    "lsv",
    "modified_forces",
    "normal_tangential",
    "place_grasp",
    "plan_batch",
    "plan_file",
    "plan_forces",
    "plan_grasp",
    "plan_many",
    "prepare_grasp",
    "run_mujoco",
    "run_scenario",
    "run_simulation_report",
    "simulate",
    "skew",
    "stiffness_center",
    "stiffness_tensor",
    "tangent_basis",
    "virtual_springs",
]
