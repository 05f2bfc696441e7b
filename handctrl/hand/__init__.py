r"""Multi-finger hands on Pinocchio: the model and its fingers, the registry in ``robots/``, joint
↔ Cartesian stiffness with the loaded finger's geometric term, and grasp placement by IK.

May import: ``errors``, ``_validation``, ``_resources``, ``theory``, ``planning``, ``gains``, ``shapes``.

Inside, left to right: ``tree`` (fingers of a kinematic tree) and ``registry`` (YAML entries as a
:class:`HandSpec`) → ``model`` (:class:`Hand`) → ``stiffness`` and ``placement`` (functions of a
Hand).
"""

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
    cartesian_stiffness,
    geometric_stiffness,
    joint_stiffness,
    null_projectors,
)

__all__ = [
    "CartesianStiffness",
    "FingerSpec",
    "GraspHint",
    "Hand",
    "HandSpec",
    "Placement",
    "cartesian_stiffness",
    "contact_point_hand",
    "default_placement",
    "default_shape",
    "example_robot_data_share",
    "geometric_stiffness",
    "hand_spec",
    "joint_stiffness",
    "known_hands",
    "null_projectors",
    "pad_targets",
    "place_grasp",
    "robots_dir",
]
