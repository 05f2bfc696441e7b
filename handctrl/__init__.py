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
from .forceplan import ForcePlan, PlanCheck
from .gains import GainBounds, gain_bounds
from .grasp import Grasp
from .grasp_plan import GraspPlan, plan_grasp
from .planner import ForcePlanner, plan_forces
from .shapes import Box, Cylinder, Shape, Sphere, SuperEllipse, SuperEllipseContacts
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
    "__version__",
    "analyze_stability",
    "BatchStabilityReport",
    "Box",
    "cone_margin",
    "ConfigError",
    "contact_frames",
    "contact_tensor",
    "Cylinder",
    "decompose_forces",
    "external_forces",
    "ForceDecomposition",
    "ForcePlan",
    "ForcePlanner",
    "friction_pyramid",
    "gain_bounds",
    "GainBounds",
    "geometric_center",
    "Grasp",
    "grasp_matrix",
    "GraspError",
    "GraspPlan",
    "gravity_lsv",
    "HandctrlError",
    "in_cone",
    "InfeasibleGraspError",
    "internal_lsv",
    "LSV",
    "lsv",
    "modified_forces",
    "normal_tangential",
    "plan_forces",
    "plan_many",
    "plan_grasp",
    "PlanCheck",
    "ReachError",
    "Shape",
    "skew",
    "SolverError",
    "Sphere",
    "StabilityReport",
    "stiffness_center",
    "stiffness_tensor",
    "SuperEllipse",
    "SuperEllipseContacts",
    "tangent_basis",
    "virtual_springs",
    "VirtualSprings",
]
