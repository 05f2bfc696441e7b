r"""Multi-finger hands on Pinocchio: the model and its fingers, the registry in ``robots/``, joint
↔ Cartesian stiffness with the loaded finger's geometric term, and grasp placement by IK.

May import: ``errors``, ``_validation``, ``_resources``, ``theory``, ``planning``, ``gains``, ``shapes``.

Inside, left to right: ``tree`` (fingers of a kinematic tree) and ``registry`` (YAML entries as a
:class:`HandSpec`) → ``model`` (:class:`Hand`) → ``stiffness`` (joint ↔ fingertip, 3-D and the
full 6 × 6), ``dynamics`` (apparent inertia) and ``placement`` (functions of a Hand).
"""

from handctrl.hand.dynamics import ApparentInertia, apparent_inertia
from handctrl.hand.model import Hand
from handctrl.hand.placement import (
    Placement,
    contact_point_hand,
    default_placement,
    default_shape,
    pad_targets,
    place_grasp,
)
from handctrl.hand.registry import (
    FingerSpec,
    GraspHint,
    HandSpec,
    example_robot_data_share,
    hand_spec,
    known_hands,
    robots_dir,
)
from handctrl.hand.stiffness import (
    CartesianStiffness,
    FingertipCompliance,
    cartesian_stiffness,
    fingertip_compliance,
    fingertip_hessians,
    geometric_stiffness,
    joint_stiffness,
    null_projectors,
    scaled_inverse,
)

__all__ = [
    "ApparentInertia",
    "CartesianStiffness",
    "FingerSpec",
    "FingertipCompliance",
    "GraspHint",
    "Hand",
    "HandSpec",
    "Placement",
    "apparent_inertia",
    "cartesian_stiffness",
    "contact_point_hand",
    "default_placement",
    "default_shape",
    "example_robot_data_share",
    "fingertip_compliance",
    "fingertip_hessians",
    "geometric_stiffness",
    "hand_spec",
    "joint_stiffness",
    "known_hands",
    "null_projectors",
    "pad_targets",
    "place_grasp",
    "robots_dir",
    "scaled_inverse",
]
