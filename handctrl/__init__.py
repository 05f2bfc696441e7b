"""handctrl: stable multi-finger grasps (Svinin, Ueda & Kaneko, *On the Liapunov stability of
multi-finger grasps*).

Analyse a force distribution (:func:`analyze_stability`), plan contact forces inside the friction
cones under the L-S-V stability conditions (:func:`plan_forces`), size the finger stiffness between
the Liapunov and the contact-stability bounds (:func:`gain_bounds`), and run the result on a real
hand model (:class:`HandController`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .batch import plan_many
from .decomposition import (
    ForceDecomposition,
    VirtualSprings,
    contact_tensor,
    decompose_forces,
    external_forces,
    geometric_center,
    gravity_lsv,
    internal_lsv,
    virtual_springs,
)
from .errors import (
    ConfigError,
    GraspError,
    HandctrlError,
    InfeasibleGraspError,
    ReachError,
    SolverError,
)
from .forceplan import ForcePlan, PlanCheck
from .gains import GainBounds, gain_bounds
from .geometry import (
    cone_margin,
    contact_frames,
    friction_pyramid,
    grasp_matrix,
    in_cone,
    normal_tangential,
    skew,
    tangent_basis,
)
from .grasp import Grasp
from .grasp_plan import GraspPlan, plan_grasp
from .planner import ForcePlanner, plan_forces
from .shapes import Box, Cylinder, Shape, Sphere, SuperEllipse, SuperEllipseContacts
from .stability import (
    LSV,
    StabilityReport,
    analyze_stability,
    lsv,
    modified_forces,
    stiffness_center,
    stiffness_tensor,
)
from .stability_batch import BatchStabilityReport

__version__ = "0.1.0"

if TYPE_CHECKING:
    from .config import ScenarioConfig, find_config, known_configs, load_config
    from .controller import HandController, StepInfo
    from .hand import Hand, known_hands
    from .linear_model import LinearModel, linear_model
    from .mujoco_result import MujocoResult
    from .mujoco_sim import Push, prepare_grasp, run_mujoco, run_scenario
    from .placement import Placement, default_placement, place_grasp
    from .scenario import Scenario, build_scenario
    from .sim import (
        Disturbance,
        SimulationReport,
        SlipEvent,
        Trajectory,
        run_simulation_report,
        simulate,
    )
    from .stiffness import (
        CartesianStiffness,
        cartesian_stiffness,
        geometric_stiffness,
        joint_stiffness,
    )
    from .viewer import GraspViewer

#: Names loaded on first use: they pull in Pinocchio, meshcat or pydantic, which the analysis and
#: planning API does not need (``import handctrl`` stays light).
_LAZY = {
    "Hand": "hand",
    "known_hands": "hand",
    "CartesianStiffness": "stiffness",
    "cartesian_stiffness": "stiffness",
    "geometric_stiffness": "stiffness",
    "joint_stiffness": "stiffness",
    "Placement": "placement",
    "default_placement": "placement",
    "place_grasp": "placement",
    "HandController": "controller",
    "StepInfo": "controller",
    "Disturbance": "sim",
    "SimulationReport": "sim",
    "SlipEvent": "sim",
    "Trajectory": "sim",
    "run_simulation_report": "sim",
    "simulate": "sim",
    "LinearModel": "linear_model",
    "linear_model": "linear_model",
    "MujocoResult": "mujoco_result",
    "Push": "mujoco_sim",
    "prepare_grasp": "mujoco_sim",
    "run_mujoco": "mujoco_sim",
    "run_scenario": "mujoco_sim",
    "GraspViewer": "viewer",
    "ScenarioConfig": "config",
    "find_config": "config",
    "known_configs": "config",
    "load_config": "config",
    "Scenario": "scenario",
    "build_scenario": "scenario",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'handctrl' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "LSV",
    "BatchStabilityReport",
    "Box",
    "CartesianStiffness",
    "ConfigError",
    "Cylinder",
    "Disturbance",
    "ForceDecomposition",
    "ForcePlan",
    "ForcePlanner",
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
    "Placement",
    "PlanCheck",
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
