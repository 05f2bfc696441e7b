r"""The hand controller holding an object in MuJoCo: plan for a palm orientation, then run.

:func:`run_mujoco` builds the scene of :mod:`.scene`, then at every MuJoCo step (the control
period, 1 ms by default) reads the hand's joint state, maps it to Pinocchio's joint order **by
name**, calls :meth:`HandController.step` and writes the torques to the motors (:mod:`.loop`):

.. math:: \tau = g(q) + \sum_i J_i^T\big(f_{d,i} + k_p (x_{d,i} - x_i) - k_v \dot x_i\big) + N^T(\dots)

with the planned forces :math:`f_{d,i}` (object frame, rotated into the palm frame) and the gains of
the plan. The palm orientation is the gravity vector in the palm frame; the plan must carry the
object's weight for that gravity (:func:`prepare_grasp` plans it so), and the controller's
gravity compensation uses it (``hand.gravity`` is set for the run and restored afterwards).

``control_point="pad"`` drives the pad centres (the hand as given); ``"contact"`` drives frames
fixed to the distal links at the planned contact points, so that :math:`J_c^T f` also supplies the
moment :math:`r_i\,n_i\times f_i` a tangential force exerts about the pad centre (the paper's
material-point contact). Each tick records the object pose, the force of each finger on the object,
its use of the friction cone :math:`|f_t|/(\mu f_n)` and the sliding velocity of each pad on the
object; the :class:`~handctrl.sim.mujoco.MujocoResult` measures the run from them (slip from the
slide of the pads, the fall, the response after the settle time and after a push).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from handctrl._validation import FloatArray
from handctrl.control.controller import HandController
from handctrl.errors import GraspError
from handctrl.sim.mujoco.loop import control_loop
from handctrl.sim.mujoco.options import MujocoOptions
from handctrl.sim.mujoco.result import MujocoResult
from handctrl.sim.mujoco.scene import build_scene, palm_gravity

if TYPE_CHECKING:
    from handctrl.gains.grasp_plan import GraspPlan
    from handctrl.hand.model import Hand
    from handctrl.hand.placement import Placement
    from handctrl.shapes import Shape

__all__ = ["prepare_grasp", "run_mujoco"]


def prepare_grasp(
    hand: Hand,
    shape: Shape,
    *,
    palm: Any = "up",
    mu: float = 1.0,
    grip: float = 2.0,
    disturbance: float = 5e-4,
    rotation: float = 0.0,
    f_max: float = 5.0,
    **place_kwargs: Any,
) -> tuple[Placement, GraspPlan]:
    r"""Place the fingers and plan forces and gains with the object's weight for a palm orientation.

    The placement is the hand's registry hint unless ``place_kwargs`` say otherwise
    (:func:`~handctrl.place_grasp`); gravity :func:`~handctrl.sim.mujoco.palm_gravity` (palm
    frame) is rotated into the object frame by the placement (``Grasp.with_gravity``).
    ``hand.gravity`` is restored.

    Parameters
    ----------
    hand, shape
        The hand and the object.
    palm
        Orientation name or gravity (3,) in the palm frame [m/s²].
    mu, f_max
        Friction and the largest normal force [N] of the placement's grasp.
    grip
        The reference normal force per finger [N].
    disturbance, rotation
        The design disturbance [m], [rad] that sizes the gain window (:func:`~handctrl.plan_grasp`).
    **place_kwargs
        More arguments of :func:`~handctrl.place_grasp`.

    Returns
    -------
    placement, plan
        Where the fingers touch, and the forces and gains.
    """
    from handctrl.gains.grasp_plan import plan_grasp
    from handctrl.hand.placement import place_grasp

    old = hand.gravity
    hand.gravity = palm_gravity(palm)
    try:
        placement = place_grasp(hand, shape, mu=mu, f_max=f_max, **place_kwargs)
    finally:
        hand.gravity = old
    plan = plan_grasp(placement.grasp, disturbance=disturbance, rotation=rotation, reference=grip)
    return placement, plan


def _check_weight(plan: GraspPlan, placement: Placement, shape: Shape, g: FloatArray) -> None:
    """The plan's external force must be the object's weight for this gravity (object frame)."""
    R = placement.transform_object_to_palm[:3, :3]
    want = shape.mass * (R.T @ g)
    got = np.asarray(plan.grasp.wrench[:3])
    if np.linalg.norm(got - want) > 1e-6 * max(float(np.linalg.norm(want)), 1e-9):
        raise GraspError(
            "plan",
            "the weight for this gravity",
            str(got.tolist()),
            detail=f"its forces balance an external force {np.round(got, 4).tolist()} N (object "
            f"frame) but the object's weight for this palm orientation is "
            f"{np.round(want, 4).tolist()} N: plan with hand.gravity = palm_gravity(palm) "
            "(see prepare_grasp)",
        )


def run_mujoco(
    hand: Hand,
    placement: Placement,
    plan: GraspPlan,
    *,
    shape: Shape,
    options: MujocoOptions | None = None,
    **overrides: Any,
) -> MujocoResult:
    r"""Hold the object with :class:`~handctrl.HandController` in MuJoCo.

    Parameters
    ----------
    hand, placement, plan, shape
        The hand, where its fingers touch (:func:`~handctrl.place_grasp`; with a subset of the
        fingers, the others are idle: no pads, held in joint space), the forces and gains
        (:func:`~handctrl.plan_grasp`, with the weight for ``palm``: :func:`prepare_grasp`), the
        object (a Sphere or a Box).
    options
        How to run: :class:`~handctrl.sim.mujoco.MujocoOptions` (default ``MujocoOptions()``:
        3 s, palm up, the plan's gains, friction contacts, control at the pads).
    **overrides
        Fields of :class:`~handctrl.sim.mujoco.MujocoOptions` (``duration=``, ``palm=``,
        ``push=``, ``kp=``, ``kv=``, ``contact=``, ``control_point=`` …), applied over
        ``options``.

    Returns
    -------
    MujocoResult
        The trajectories and the measured outcome (drift, drop, saturation, slip, push).
    """
    opt = MujocoOptions.resolve(options, overrides)
    g = palm_gravity(opt.palm)
    if tuple(placement.fingers) != hand.fingers:
        # fewer contacts than fingers: the contact fingers get pads in the scene, the idle ones
        # are held by the controller's posture law (Hand.subset)
        hand = hand.subset(placement.fingers)
    _check_weight(plan, placement, shape, g)
    kp = plan.kp if opt.kp is None else opt.kp
    kv = plan.kv if opt.kv is None else opt.kv
    if not (np.all(np.isfinite(kp)) and np.all(np.isfinite(kv))):
        raise GraspError(
            "kp",
            "finite gains",
            f"{kp}, {kv}",
            detail=f"the plan has no gain ({plan.status}): give kp and kv",
        )
    scene = build_scene(
        hand,
        shape,
        placement,
        gravity=g,
        mu=opt.mu,
        contact=opt.contact,
        collide=opt.collide,
        torque_limits=opt.torque_limits,
        timestep=opt.timestep,
        urdf=opt.urdf,
        solref=opt.solref,
        impratio=opt.impratio,
        noslip_iterations=opt.noslip_iterations,
        joint_damping=opt.joint_damping,
        armature=opt.armature,
        urdf_joint_dynamics=opt.urdf_joint_dynamics,
        pinned=opt.pinned,
        object_mass=opt.object_mass,
        object_offset=opt.object_offset,
        torsional_friction=opt.torsional_friction,
    )
    step = None if opt.target_step is None else np.asarray(opt.target_step)
    if step is not None and step.ndim == 2 and step.shape != (hand.n, 3):
        raise GraspError("target_step", f"(3,) or ({hand.n}, 3) [m]", str(step.shape))
    if step is not None:
        step = np.broadcast_to(step, (hand.n, 3))
    old = hand.gravity
    try:
        ctrl = _controller(hand, placement, plan, opt, g, kp, kv)
        rec = control_loop(
            scene,
            ctrl,
            opt.duration,
            opt.push,
            sensor_noise=opt.sensor_noise,
            latency=round(opt.latency / opt.timestep),
            seed=opt.seed,
            target_step=step,
            step_time=opt.step_time,
        )
    finally:
        hand.gravity = old
    status = ctrl.status
    return MujocoResult.from_recording(
        rec,
        scene,
        push=opt.push,
        settle_time=opt.settle_time,
        drop_distance=opt.drop_distance,
        saturation_count=status.saturation_count,
        fault_count=status.fault_count,
        kp=kp,
        kv=kv,
        palm=opt.palm,
        control_point=opt.control_point,
    )


def _controller(
    hand: Hand,
    placement: Placement,
    plan: GraspPlan,
    opt: MujocoOptions,
    g: FloatArray,
    kp: Any,
    kv: Any,
) -> HandController:
    """The controller of the run (:meth:`HandController.from_plan`: the planned forces turned
    into the palm frame, the placement's targets and posture, its control point); its gravity
    compensation uses ``g`` (``hand.gravity`` is set to it, and the contact-point copy inherits
    it).
    """
    hand.gravity = g
    return HandController.from_plan(
        hand,
        plan,
        placement,
        control_point=opt.control_point,
        kp=kp,
        kv=kv,
        null_kp=opt.null_kp,
        null_kv=opt.null_kv,
        mode=opt.mode,
    )
