"""handctrl: stable multi-finger grasps (Svinin, Ueda & Kaneko, *On the Liapunov stability of
multi-finger grasps*).

Analyse a force distribution (:func:`analyze_stability`), plan contact forces inside the friction
cones under the L-S-V stability conditions (:func:`plan_forces`), size the finger stiffness between
the Liapunov and the contact-stability bounds (:func:`gain_bounds`), and run the result on a real
hand model (:class:`HandController`).
"""

from __future__ import annotations

from .errors import (
    ConfigError,
    GraspError,
    HandctrlError,
    InfeasibleGraspError,
    ReachError,
    SolverError,
)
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
from .forceplan import ForcePlan, PlanCheck
from .grasp import Grasp
from .planner import ForcePlanner, plan_forces
from .stability import (
    LSV,
    BatchStabilityReport,
    StabilityReport,
    analyze_stability,
    lsv,
    modified_forces,
    stiffness_center,
    stiffness_tensor,
)

__version__ = "0.1.0"

__all__ = [
    "LSV",
    "BatchStabilityReport",
    "ConfigError",
    "ForcePlan",
    "ForcePlanner",
    "Grasp",
    "GraspError",
    "HandctrlError",
    "InfeasibleGraspError",
    "PlanCheck",
    "ReachError",
    "SolverError",
    "StabilityReport",
    "__version__",
    "analyze_stability",
    "cone_margin",
    "contact_frames",
    "friction_pyramid",
    "grasp_matrix",
    "in_cone",
    "lsv",
    "modified_forces",
    "normal_tangential",
    "plan_forces",
    "skew",
    "stiffness_center",
    "stiffness_tensor",
    "tangent_basis",
]
