r"""From a plan to a controller set-point: the object-frame plan in the palm frame.

A plan (:class:`~handctrl.GraspPlan` or :class:`~handctrl.ForcePlan`) is in the **object
frame** (origin at the centre of mass O): contact points :math:`\rho_i`, inward normals
:math:`\hat n_i` and the forces :math:`f_i` the fingers apply on the object. A
:class:`~handctrl.HandController` works in the **palm frame** (the hand model's root frame). With
the object pose :math:`T = (R, t)`, ``transform_object_to_palm`` (:math:`p_{palm} = R p_{obj} +
t`), the set-point is

.. math:: f_{palm,i} = R f_i, \qquad c_i = R \rho_i + t, \qquad
          x_{d,i} = c_i - r_i R \hat n_i \ \text{(pad centres)} \ \text{or}\ c_i
          \ \text{(contact points)}

(:func:`~handctrl.hand.pad_targets`). With a :class:`~handctrl.hand.Placement` the targets are
the placed fingertips (the same points, to the IK's residual) and the planned configuration is
its q. This is the one home of the conversion: :meth:`HandController.from_plan
<handctrl.control.HandController.from_plan>` and the scenarios call :func:`palm_setpoint`.

Which fingers: the plan's contacts are matched to fingers by the grasp's labels when they are
finger names (a placed grasp is labelled so), else by the placement's fingers, else one contact
per finger of the hand in its order. Fewer contacts than fingers make the others idle
(:meth:`~handctrl.hand.Hand.subset`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handctrl._validation import FloatArray, as_choice, as_transform, describe, read_only
from handctrl.errors import GraspError
from handctrl.gains import suggest_damping
from handctrl.hand.model import Hand
from handctrl.hand.placement import contact_point_hand, pad_targets
from handctrl.planning import Grasp
from handctrl.theory.spatial import rotate_vectors
from handctrl.theory.stability import moment_matrix, sym_stiffness

__all__ = ["CONTROL_POINTS", "PalmSetpoint", "palm_setpoint", "plan_damping"]

#: The points a controller may drive: the fingertip pad centres, or the material contact points.
CONTROL_POINTS = ("pad", "contact")


@dataclass(frozen=True, eq=False)
class PalmSetpoint:
    r"""A plan in the palm frame, ready for a :class:`~handctrl.HandController`.

    Attributes
    ----------
    hand
        The hand the controller runs on: the given one, its subset of the contact fingers, or
        (``control_point="contact"``) its copy with the tips at the contact points.
    targets
        Desired fingertip positions x_d (k, 3) [m], palm frame, one per contact finger.
    forces
        Forces f_d = R f (k, 3) [N] the fingers apply on the object, palm frame.
    q_target
        The planned configuration (nq,) [rad] (the placement's), or None.
    fingers
        The contact fingers, in the rows' order.
    transform_object_to_palm
        The object pose (4, 4) used.
    control_point
        ``"pad"`` or ``"contact"``.
    arms
        Where each force acts relative to its target (k, 3) [m], palm frame: the planned
        contact point minus the pad centre (``"pad"``), zero (``"contact"``); the
        :attr:`ImpedancePlan.arms <handctrl.control.ImpedancePlan.arms>` that make the fingers
        apply the planned forces at the planned contact points.
    """

    hand: Hand
    targets: FloatArray
    forces: FloatArray
    q_target: FloatArray | None
    fingers: tuple[str, ...]
    transform_object_to_palm: FloatArray
    control_point: str
    arms: FloatArray


def _plan_parts(plan: Any) -> tuple[Grasp, FloatArray]:
    """The grasp and the object-frame forces of a GraspPlan or ForcePlan with forces to use."""
    grasp, forces = getattr(plan, "grasp", None), getattr(plan, "forces", None)
    if not isinstance(grasp, Grasp) or forces is None:
        raise GraspError("plan", "a GraspPlan or a ForcePlan", describe(plan))
    status = str(getattr(plan, "status", ""))
    if status == "infeasible":
        message = getattr(plan, "message", "")
        raise GraspError(
            "plan",
            "a plan with admissible forces",
            "status infeasible",
            detail=f"the plan is infeasible ({message}): its forces are not admissible",
        )
    return grasp, np.asarray(forces, dtype=np.float64)


def _fingers(hand: Hand, grasp: Grasp, placement: Any) -> tuple[str, ...]:
    """The finger of each contact of ``grasp`` (module docstring)."""
    labels = grasp.labels
    placed = None if placement is None else tuple(getattr(placement, "fingers", hand.fingers))
    if labels is not None and set(labels) <= set(hand.fingers):
        if placed is not None and tuple(labels) != placed:
            raise GraspError(
                "placement",
                f"the plan's fingers {list(labels)}",
                f"a placement of {list(placed)}",
            )
        return tuple(labels)
    if placed is not None:
        if len(placed) != grasp.n:
            raise GraspError(
                "placement", f"{grasp.n} contact fingers (the plan's)", f"{len(placed)}"
            )
        return placed
    if grasp.n != hand.n:
        raise GraspError(
            "plan",
            f"contacts labelled by fingers of the hand {list(hand.fingers)}, or {hand.n} contacts",
            f"{grasp.n} contacts labelled {list(labels) if labels else None}",
        )
    return hand.fingers


def _palm_pose(hand: Hand, transform: Any, frame: Any) -> FloatArray:
    """``transform`` (object → ``frame``) as the object pose in the palm (root) frame."""
    T = as_transform("transform_object_to_palm", transform)
    if frame == "palm":
        return T
    model = hand.model
    if not isinstance(frame, str) or not model.existFrame(frame):
        raise GraspError("frame", "'palm' or the name of a frame of the hand model", repr(frame))
    f = model.frames[model.getFrameId(frame)]
    if f.parentJoint != 0:
        raise GraspError(
            "frame",
            "a frame fixed to the palm (on no joint)",
            repr(frame),
            detail=f"frame {frame!r} moves with joint {model.names[f.parentJoint]!r}: "
            "an object pose in it would depend on q",
        )
    out: FloatArray = f.placement.homogeneous @ T
    return out


def palm_setpoint(
    hand: Hand,
    plan: Any,
    placement: Any = None,
    *,
    transform_object_to_palm: Any = None,
    frame: str = "palm",
    control_point: str = "pad",
) -> PalmSetpoint:
    r"""The palm-frame set-point of a plan (module docstring).

    Parameters
    ----------
    hand
        The hand.
    plan
        A :class:`~handctrl.GraspPlan` or :class:`~handctrl.ForcePlan` (object frame; not
        infeasible).
    placement
        A :class:`~handctrl.hand.Placement` of the plan's grasp: its fingertips are the targets,
        its q the planned configuration, its pose the transform.
    transform_object_to_palm
        The object pose (pin.SE3, (4, 4) or a (3,) translation) when there is no placement (or
        the same pose as the placement's, checked).
    frame
        The frame ``transform_object_to_palm`` maps into: ``"palm"`` (the hand model's root
        frame) or the name of a model frame fixed to it (e.g. a camera or mount frame).
    control_point
        ``"pad"`` (drive the pad centres) or ``"contact"`` (the material contact points; needs a
        placement).
    """
    if not isinstance(hand, Hand):
        raise GraspError("hand", "a handctrl Hand", describe(hand))
    point = as_choice("control_point", control_point, CONTROL_POINTS)
    grasp, forces = _plan_parts(plan)
    fingers = _fingers(hand, grasp, placement)
    sub = hand if fingers == hand.fingers else hand.subset(fingers)
    if placement is None:
        if transform_object_to_palm is None:
            raise GraspError(
                "transform_object_to_palm",
                "the object pose (or a placement)",
                "None",
            )
        if point == "contact":
            raise GraspError("placement", "a placement (contact points need its q)", "None")
        T = _palm_pose(hand, transform_object_to_palm, frame)
        _, _, targets = pad_targets(sub, T, grasp.points, grasp.normals)
        return PalmSetpoint(
            sub,
            read_only(targets),
            read_only(rotate_vectors(T, forces)),
            None,
            fingers,
            T,
            point,
            read_only(_contacts(T, grasp) - targets),
        )
    T = as_transform("placement.transform_object_to_palm", placement.transform_object_to_palm)
    if transform_object_to_palm is not None:
        given = _palm_pose(hand, transform_object_to_palm, frame)
        if not np.allclose(given, T, atol=1e-9):
            raise GraspError(
                "transform_object_to_palm",
                "the placement's object pose (or None)",
                "another pose",
            )
    elif frame != "palm":
        raise GraspError("frame", "'palm' with a placement (its pose is in the palm frame)", frame)
    q = hand.check_q(placement.q, "placement.q")
    if point == "contact":
        sub = contact_point_hand(hand, placement)
        targets = sub.fingertip_positions(q)
        arms = np.zeros_like(targets)  # the control points are the contact points
    else:
        targets = np.asarray(placement.fingertip_positions, dtype=np.float64)
        arms = _contacts(T, grasp) - targets
    return PalmSetpoint(
        sub,
        read_only(targets),
        read_only(rotate_vectors(T, forces)),
        read_only(q),
        fingers,
        T,
        point,
        read_only(arms),
    )


def _contacts(T: FloatArray, grasp: Grasp) -> FloatArray:
    """The planned contact points (n, 3) [m], palm frame."""
    out: FloatArray = grasp.points @ T[:3, :3].T + T[:3, 3]
    return out


def plan_damping(grasp: Grasp, forces: Any, kp: float) -> float:
    r"""The fingertip damping k_v [N·s/m] that critically damps the object's least-damped mode
    of eq. 62 at the gain k_p (isotropic springs; :func:`~handctrl.gains.suggest_damping`), for
    the object-frame ``forces``; nan without the object's mass and inertia.
    """
    sym_k = sym_stiffness(moment_matrix(grasp.points, np.asarray(forces, dtype=np.float64)))
    return suggest_damping(grasp, grasp.points, sym_k, np.ones(grasp.n), float(kp))[0]
