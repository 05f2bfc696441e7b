r"""The rolling and soft contact models' description of a controlled hand: what
:func:`~handctrl.gain_bounds` needs (``weights`` and ``pads``) from the controller that holds the
object, in the object frame.

The controller's fingertip stiffness at the plan is :math:`K_i = k_{p,i}W_i + K_{0,i}`
(:func:`~handctrl.control.stiffness_split`, palm frame, at its control points: the pad centres,
or the contact points of a :func:`~handctrl.hand.contact_point_hand`), and a finger with fewer
than six joints is rigid along the wrenches :math:`N_i` with :math:`J_i^TN_i = 0`
(:attr:`FingertipCompliance.constraints <handctrl.hand.FingertipCompliance.constraints>`). Both
turn into the object frame by :math:`B = \operatorname{blkdiag}(R^T, R^T)` (R the object's
orientation in the palm frame): :math:`BKB^T`, :math:`BN`. The object's surface gives the
curvature at the contacts (:meth:`~handctrl.shapes.Shape.curvature`), the hand the pad radii.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from handctrl._validation import FloatArray, as_choice, as_transform, as_vectors
from handctrl.control.stiffness import realised_compliance, stiffness_split
from handctrl.errors import GraspError
from handctrl.gains import Pads

if TYPE_CHECKING:
    from handctrl.control.controller import HandController
    from handctrl.shapes import Shape

__all__ = ["FingertipPads", "fingertip_pads"]

#: The controller's control points and the pads' names for them.
_CONTROL = {"pad": "centre", "contact": "contact"}


class FingertipPads(NamedTuple):
    """The inputs of the pad models of :func:`~handctrl.gain_bounds`, object frame."""

    weights: FloatArray  #: (n, 6, 6) W_i: the fingertip stiffness per unit k_p
    pads: Pads  #: radii, curvature, control point, K_0 and the fingers' rigid directions
    kp: FloatArray  #: (n,) the controller's gains k_p,i [N/m] (K_i = k_p,i W_i + K_0,i)


def fingertip_pads(
    controller: HandController,
    shape: Shape,
    points: Any,
    transform_object_to_palm: Any,
    *,
    radius: Any,
    control_point: str = "pad",
    torsional_friction: Any = None,
    spin_stiffness: Any = None,
) -> FingertipPads:
    r"""The ``weights`` and ``pads`` of :func:`~handctrl.gain_bounds` (``contact_model="rolling"``
    or ``"soft"``) for the fingers of ``controller`` holding ``shape`` (module docstring).

    Parameters
    ----------
    controller
        The Cartesian-mode :class:`~handctrl.HandController` of the plan (e.g.
        :meth:`HandController.from_plan <handctrl.HandController.from_plan>`), one finger per
        contact, in contact order; isotropic gains.
    shape
        The object (its curvature at the contacts).
    points
        The contact points (n, 3) [m], object frame (the grasp's).
    transform_object_to_palm
        (4, 4) the object's pose in the palm frame.
    radius
        The pad radii [m], scalar or (n,) (``hand.pad_radius`` of the contact fingers; a
        contact-point controller's hand has radius 0, so it is given here).
    control_point
        ``"pad"`` (the controller drives the pad centres) or ``"contact"`` (the material contact
        points): the pads' ``control`` ``"centre"`` or ``"contact"``. The soft model's point
        contacts need ``"contact"``.
    torsional_friction
        γ_i [m] of soft contacts (``Pads.torsional_friction``), or None.
    spin_stiffness
        k_t,i [N·m/rad] of pads whose spin on the object is resisted elastically
        (``Pads.spin_stiffness``), or None (free spin).

    Raises
    ------
    GraspError
        A joint-mode controller or matrix gains (:func:`~handctrl.control.stiffness_split`),
        a finger count that does not match the points, points off the surface.
    """
    point = as_choice("control_point", control_point, tuple(_CONTROL))
    p = as_vectors("points", points)
    T = as_transform("transform_object_to_palm", transform_object_to_palm)
    n = controller.hand.n
    if p.shape[0] != n:
        raise GraspError("points", f"{n} contact points (one per finger)", f"{p.shape[0]}")
    W, K0 = stiffness_split(controller)
    rigid = realised_compliance(controller).constraints
    B = np.zeros((6, 6))
    B[:3, :3] = B[3:, 3:] = T[:3, :3].T
    W = np.einsum("ab,nbc,dc->nad", B, W, B)
    K0 = np.einsum("ab,nbc,dc->nad", B, K0, B)
    local = shape.curvature(p)
    pads = Pads(
        radius=radius,
        curvature=local.principal,
        directions=local.directions,
        control=_CONTROL[point],
        base_stiffness=0.5 * (K0 + np.swapaxes(K0, 1, 2)),
        torsional_friction=torsional_friction,
        constraints=[B @ N for N in rigid],
        spin_stiffness=spin_stiffness,
    )
    kp = np.array([float(np.trace(k)) / 3.0 for k in controller.plan.kp])
    return FingertipPads(0.5 * (W + np.swapaxes(W, 1, 2)), pads, kp)
