r"""The hand control loop: :class:`HandController`, fingertip springs around planned contact
forces (eq. 61) realised through joint torques, tick by tick, never raising on a bad sample.

May import: ``errors``, ``_validation``, ``theory``, ``planning``, ``gains``, ``shapes``, ``hand``.

Inside, one job each: ``plan`` (:class:`ImpedancePlan`: targets, forces, gains, posture) →
``cartesian`` (:class:`CartesianLaw`, with :class:`FingertipJacobians` read from Pinocchio's Data)
and ``joint`` (:class:`JointLaw`) → ``guard`` (:class:`SampleGuard`: range checks, saturation,
faults) → ``controller`` (:class:`HandController` composes them); ``setpoint``
(:func:`palm_setpoint`: a plan in the object frame as the palm-frame targets and forces, the one
home of that conversion, used by :meth:`HandController.from_plan`); ``stiffness`` (the joint and
6 × 6 fingertip stiffness a controller realises: :func:`realised_joint_stiffness`,
:func:`realised_compliance`); ``pads`` (:func:`fingertip_pads`: the controller's stiffness,
the fingers' rigid directions, the pads and the object's curvature as the ``weights`` and
``pads`` of the rolling and soft contact models, object frame).
"""

from handctrl.control.cartesian import CartesianLaw, FingertipJacobians
from handctrl.control.controller import HandController
from handctrl.control.guard import SampleGuard, StepInfo
from handctrl.control.joint import JointLaw
from handctrl.control.pads import FingertipPads, fingertip_pads
from handctrl.control.plan import ImpedancePlan
from handctrl.control.setpoint import CONTROL_POINTS, PalmSetpoint, palm_setpoint, plan_damping
from handctrl.control.stiffness import (
    commanded_forces,
    realised_compliance,
    realised_joint_stiffness,
    stiffness_split,
)

__all__ = [
    "CONTROL_POINTS",
    "CartesianLaw",
    "FingertipJacobians",
    "FingertipPads",
    "HandController",
    "ImpedancePlan",
    "JointLaw",
    "PalmSetpoint",
    "SampleGuard",
    "StepInfo",
    "commanded_forces",
    "fingertip_pads",
    "palm_setpoint",
    "plan_damping",
    "realised_compliance",
    "realised_joint_stiffness",
    "stiffness_split",
]
