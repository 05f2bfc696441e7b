r"""The hand control loop: fingertip springs around planned contact forces, tick by tick.

:class:`HandController` composes three parts, each with one job:

- an :class:`~handctrl.control.ImpedancePlan` (frozen): the targets x_d, the forces f_d, the
  fingertip gains K, D and the null-space posture and gains;
- a law that turns a sample (q, dq) into a torque: the Cartesian fingertip law
  (:class:`~handctrl.control.CartesianLaw`, paper eq. 61 through the joints, with the null-space
  posture term) or its linearisation at the planned configuration
  (:class:`~handctrl.control.JointLaw`);
- a :class:`~handctrl.control.SampleGuard`: the sample's range and finiteness, the torque's
  saturation to the hand's limits (counted), the fault bookkeeping and the last safe command;
  its :meth:`~handctrl.control.SampleGuard.run` is the tick, around the law.

Fingers and joints: ``fingers=`` runs the fingertip law on a subset of the hand's fingers (the
others idle, held in joint space with zero contact force); ``joint_order=`` makes the tick read
and write the driver's joint order (e.g. the Allegro driver's ``joint_0.0 … joint_15.0``, where
Pinocchio orders index, thumb, middle, ring). Everything else is in the model's order.

Safety: a non-finite, mis-shaped or out-of-range sample (q beyond the joint limits by
``q_margin``, |dq| above ``dq_max``) never raises: the tick returns the last safe command (gravity
compensation at the planned configuration before the first good tick) and records the reason
(:attr:`HandController.status`). The tick allocates only its result and a few small temporaries
(Pinocchio's gravity vector, one solve), and never logs. A controller is not thread-safe: one per
control loop.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handctrl._validation import (
    FloatArray,
    as_choice,
    as_per_contact,
    as_scalar,
    describe,
    read_only,
)
from handctrl.control.cartesian import CartesianLaw
from handctrl.control.guard import SampleGuard, StepInfo
from handctrl.control.joint import JointLaw
from handctrl.control.plan import IDLE_KP, IDLE_KV, ImpedancePlan
from handctrl.control.setpoint import palm_setpoint, plan_damping
from handctrl.errors import GraspError
from handctrl.hand.model import Hand

__all__ = ["HandController"]


def _joint_order(hand: Hand, joint_order: Any) -> Any:
    """``joint_order`` validated: None, joint names (:meth:`Hand.joint_order`) or an index
    array that is a permutation of range(nv).
    """
    if joint_order is None:
        return None
    if isinstance(joint_order, str) and joint_order == "driver":
        return hand.joint_order(None, "joint_order")
    if isinstance(joint_order, (list, tuple)) and all(isinstance(j, str) for j in joint_order):
        return hand.joint_order(joint_order, "joint_order")
    try:
        arr = np.asarray(joint_order)
    except (TypeError, ValueError):
        arr = np.zeros(0, dtype=np.float64)
    if arr.dtype.kind == "U" and arr.ndim == 1:
        return hand.joint_order(arr.tolist(), "joint_order")
    if arr.dtype.kind not in "iu" or sorted(arr.tolist()) != list(range(hand.nv)):
        raise GraspError(
            "joint_order",
            f"a permutation of 0 … {hand.nv - 1} (hand.joint_order(names)), joint names or 'driver'",
            describe(joint_order),
        )
    return arr.astype(np.int64)


#: Environment variable choosing the default backend: "auto" (default), "numba" or "numpy".
BACKEND_VARIABLE = "HANDCTRL_CONTROL_BACKEND"
BACKENDS = ("auto", "numba", "numpy")


def _compiled_tick(
    hand: Hand, law: CartesianLaw | JointLaw, guard: SampleGuard, backend: str | None
) -> tuple[str, Any]:
    """The backend in use and its compiled tick (None for NumPy): ``backend`` or the
    environment's :data:`BACKEND_VARIABLE`, ``"auto"`` meaning Numba when it imports.
    """
    import os

    chosen = as_choice(
        "backend",
        os.environ.get(BACKEND_VARIABLE, "auto") if backend is None else backend,
        BACKENDS,
    )
    if chosen == "numpy":
        return "numpy", None
    try:
        from handctrl.control.kernels import CompiledTick
    except ImportError as exc:
        if chosen == "numba":
            raise GraspError(
                "backend",
                "Numba installed (pip install 'handctrl[fast]')",
                "not importable",
                detail=f"backend 'numba' needs Numba (pip install 'handctrl[fast]'): {exc}",
            ) from None
        return "numpy", None
    if not CompiledTick.supports(law):
        if chosen == "numba":
            raise GraspError(
                "backend",
                "Pinocchio bindings that hand out live views of Data",
                "copies",
            )
        return "numpy", None
    return "numba", CompiledTick(hand, law, guard)


def _build_guard(
    hand: Hand,
    q_safe: FloatArray,
    torque_limits: Any,
    q_margin: Any,
    dq_max: Any,
    order: Any,
) -> SampleGuard:
    """The guard of a controller for ``hand``, validating the constructor's safety arguments."""
    nv = hand.nv
    lim = hand.torque_limits if torque_limits is None else torque_limits
    limits = as_per_contact("torque_limits", lim, nv, minimum=0.0, strict=True, allow_inf=True)
    margin = as_scalar("q_margin", q_margin, minimum=0.0)
    vmax = (
        2.0 * hand.velocity_limits
        if dq_max is None
        else as_per_contact("dq_max", dq_max, nv, minimum=0.0, strict=True, allow_inf=True)
    )
    safe = hand.gravity_torques(q_safe)
    return SampleGuard(
        hand.lower - margin,
        hand.upper + margin,
        vmax,
        limits,
        safe,
        order=order,
        joint_names=hand.joint_names,
    )


class HandController:
    r"""Fingertip impedance around planned contact forces (module docstring), built once.

    Parameters
    ----------
    hand
        The :class:`~handctrl.hand.Hand` (its model; the controller keeps its own Pinocchio Data).
    targets
        Desired fingertip (pad centre) positions x_d (n, 3) [m], palm frame.
    forces
        Desired forces f_d (n, 3) [N] each finger applies on the object, palm frame.
    kp, kv
        Fingertip stiffness [N/m] and damping [N·s/m]: scalar, (n,) or (n, 3, 3).
    arms
        Where each force acts relative to its target, a_i (n, 3) [m], palm frame: the law
        adds the moment :math:`a_i \times f_{d,i}` about the control point, so that a finger
        driven at its pad centre applies f_d at the contact point :math:`x_{d,i} + a_i` (the
        pad is then in equilibrium at the plan). Default zero; :meth:`from_plan` sets the
        planned contact points.
    q_posture
        Null-space posture (nq,) [rad]; default ``q_target``, else ``hand.q_default``.
    null_kp, null_kv
        Posture stiffness [N·m/rad] and damping [N·m·s/rad], scalar or per finger (n,).
    mode
        ``"cartesian"`` (default) or ``"joint"`` (needs ``q_target``).
    q_target
        The planned configuration q_d (nq,) (e.g. ``placement.q``).
    torque_limits
        |τ| limits (nv,) or scalar [N·m]; default ``hand.torque_limits``.
    q_margin
        How far [rad] beyond the joint limits a measured q is still accepted.
    dq_max
        Largest accepted |dq| [rad/s], scalar or (nv,); default twice the model's velocity limits.
    null_damping
        λ [m] of the damped pseudo-inverse in N.
    fingers
        The fingers in contact, in the order of ``targets`` and ``forces`` (e.g. ``["thumb",
        "index", "middle"]``); default every finger of ``hand``. The others are **idle**: no
        fingertip law, no contact force, no torque through their Jacobians — gravity
        compensation and a joint-space posture law (``idle_kp``, ``idle_kv``) towards
        ``q_posture`` hold them. The controller runs on ``hand.subset(fingers)``
        (:attr:`hand`).
    idle_kp, idle_kv
        Joint stiffness [N·m/rad] and damping [N·m·s/rad] of the idle fingers' joints, scalar or
        one per idle joint (``hand.subset(fingers).idle_joints``).
    backend
        ``"numba"`` (the compiled tick, :mod:`handctrl.control.kernels`; needs the ``fast``
        extra), ``"numpy"``, or ``"auto"``: Numba when it imports. Default: the environment
        variable ``HANDCTRL_CONTROL_BACKEND``, else ``"auto"``. Both give the same torques (to
        round-off) and verdicts; :attr:`backend` says which runs.
    joint_order
        The driver's joint order: ``hand.joint_order(names)`` (an index array), the names
        themselves, or ``"driver"`` (the registry's ``driver_joints``, e.g. the Allegro's
        ``joint_0.0 … joint_15.0``). Then :meth:`step` reads q, dq and writes τ in that order
        (and :attr:`last_command` is in it); every other argument and property stays in the
        model's order (``hand.joint_names``). Default: the model's order.

    Examples
    --------
    >>> import numpy as np
    >>> from handctrl.hand import Hand, default_placement
    >>> hand = Hand.allegro()
    >>> placed = default_placement(hand, fingers=["thumb", "index", "middle"])
    >>> ctrl = HandController(hand, placed.fingertip_positions, 0.5 * placed.contact_normals,
    ...                       kp=300.0, kv=2.0, q_target=placed.q, fingers=placed.fingers,
    ...                       joint_order="driver")
    >>> order = hand.joint_order()  # the driver's joint_0.0 … joint_15.0
    >>> tau = ctrl.step(placed.q[order], np.zeros(16))  # driver order in, driver order out
    >>> ctrl.hand.idle_fingers, tau.shape
    (('ring',), (16,))
    """

    __slots__ = (
        "_backend",
        "_compiled",
        "_compute",
        "_guard",
        "_hand",
        "_law",
        "_mode",
        "_order",
        "_plan",
        "_q_target",
        "_tick",
    )

    def __init__(
        self,
        hand: Hand,
        targets: Any,
        forces: Any,
        *,
        kp: Any,
        kv: Any = 0.0,
        q_posture: Any = None,
        null_kp: Any = 0.0,
        null_kv: Any = 0.0,
        mode: str = "cartesian",
        q_target: Any = None,
        torque_limits: Any = None,
        q_margin: float = 0.1,
        dq_max: Any = None,
        null_damping: float = 1e-3,
        fingers: Any = None,
        idle_kp: Any = IDLE_KP,
        idle_kv: Any = IDLE_KV,
        joint_order: Any = None,
        backend: str | None = None,
        arms: Any = None,
    ) -> None:
        if not isinstance(hand, Hand):
            raise GraspError("hand", "a handctrl Hand", describe(hand))
        self._mode = as_choice("mode", mode, ("cartesian", "joint"))
        if fingers is not None and hand.finger_indices(fingers) != tuple(range(hand.n)):
            hand = hand.subset(fingers)
        self._hand = hand
        self._order = _joint_order(hand, joint_order)
        if q_target is None and mode == "joint":
            raise GraspError("q_target", f"a ({hand.nv},) configuration in joint mode", "None")
        qd = None if q_target is None else read_only(hand.check_q(q_target, "q_target"))
        self._q_target = qd
        q_planned = hand.q_default if qd is None else qd
        self._plan = ImpedancePlan.build(
            hand,
            targets,
            forces,
            kp=kp,
            kv=kv,
            q_posture=q_planned if q_posture is None else q_posture,
            null_kp=null_kp,
            null_kv=null_kv,
            idle_kp=idle_kp,
            idle_kv=idle_kv,
            arms=arms,
        )
        self._guard = _build_guard(hand, q_planned, torque_limits, q_margin, dq_max, self._order)
        sample = self._guard.sample
        self._law: CartesianLaw | JointLaw
        if qd is not None and mode == "joint":
            self._law = JointLaw(hand, self._plan, sample, q_target=qd)
        else:
            self._law = CartesianLaw(hand, self._plan, sample, null_damping=null_damping)
        self._compute = self._law.compute  # bound once: the tick's law
        self._backend, self._compiled = _compiled_tick(hand, self._law, self._guard, backend)
        self._tick = self._numpy_tick if self._compiled is None else self._compiled.step

    def update(
        self,
        *,
        forces: Any = None,
        targets: Any = None,
        kp: Any = None,
        kv: Any = None,
        gains: Any = None,
        q_posture: Any = None,
        null_kp: Any = None,
        null_kv: Any = None,
        idle_kp: Any = None,
        idle_kv: Any = None,
        arms: Any = None,
    ) -> None:
        """Change the plan or the gains between ticks (re-planning hook); ``gains=(kp, kv)`` is
        shorthand. Validated like the constructor (model order, the contact fingers' order);
        nothing is rebuilt that did not change.
        """
        if gains is not None:
            if not isinstance(gains, (tuple, list)) or len(gains) != 2:
                raise GraspError("gains", "a pair (kp, kv)", describe(gains))
            kp, kv = gains
        self._plan = self._plan.replace(
            self._hand,
            forces=forces,
            targets=targets,
            kp=kp,
            kv=kv,
            q_posture=q_posture,
            null_kp=null_kp,
            null_kv=null_kv,
            idle_kp=idle_kp,
            idle_kv=idle_kv,
            arms=arms,
        )
        self._law.set_plan(self._plan)
        if self._compiled is not None:
            self._compiled.refresh()

    @classmethod
    def from_plan(
        cls,
        hand: Hand,
        plan: Any,
        placement: Any = None,
        *,
        frame: str = "palm",
        transform_object_to_palm: Any = None,
        control_point: str = "pad",
        kp: Any = None,
        kv: Any = None,
        **kwargs: Any,
    ) -> HandController:
        r"""A controller for a plan: the object-frame plan converted to the palm frame
        (:func:`~handctrl.control.palm_setpoint`: :math:`f_{palm} = R f`, targets
        :math:`R \rho + t - r R \hat n` or the placed fingertips), on the plan's fingers.

        Parameters
        ----------
        hand
            The hand.
        plan
            A :class:`~handctrl.GraspPlan` or :class:`~handctrl.ForcePlan` (object frame).
        placement
            The :class:`~handctrl.hand.Placement` of the plan's grasp (targets, ``q_target``,
            the object pose and the fingers); or None with ``transform_object_to_palm``.
        frame, transform_object_to_palm, control_point
            As in :func:`~handctrl.control.palm_setpoint`.
        kp, kv
            Fingertip stiffness [N/m] and damping [N·s/m] (palm frame). Default: the plan's
            (:attr:`GraspPlan.kp <handctrl.GraspPlan.kp>`, ``.kv``); a given ``kp`` without
            ``kv`` gets the damping that critically damps the object at that gain
            (:func:`~handctrl.control.plan_damping`, 0 without mass and inertia).
        kwargs
            The constructor's other keywords (``null_kp``, ``mode``, ``joint_order``, …);
            ``q_target`` defaults to the placement's q.

        Raises
        ------
        GraspError
            An infeasible plan, fingers that do not match, no gain (a ForcePlan, or a
            GraspPlan with no compatible gain, without ``kp``).
        """
        sp = palm_setpoint(
            hand,
            plan,
            placement,
            transform_object_to_palm=transform_object_to_palm,
            frame=frame,
            control_point=control_point,
        )
        if kp is None:
            kp = float(getattr(plan, "kp", np.nan))
            if not np.isfinite(kp):
                status = getattr(plan, "status", type(plan).__name__)
                raise GraspError(
                    "kp", "a fingertip stiffness (the plan selects none)", f"plan {status}"
                )
            if kv is None and np.isfinite(getattr(plan, "kv", np.nan)):
                kv = float(plan.kv)
        if kv is None:
            if np.ndim(kp) != 0:
                raise GraspError("kv", "a damping (k_p is not one number: give k_v)", "None")
            kv = plan_damping(plan.grasp, plan.forces, as_scalar("kp", kp, minimum=0.0))
            kv = float(kv) if np.isfinite(kv) else 0.0
        if sp.q_target is not None:
            kwargs.setdefault("q_target", sp.q_target)
        kwargs.setdefault("arms", sp.arms)
        return cls(sp.hand, sp.targets, sp.forces, kp=kp, kv=kv, **kwargs)

    # -- the tick -----------------------------------------------------------------------------
    def step(self, q: Any, dq: Any, out: FloatArray | None = None) -> FloatArray:
        r"""One control tick: the joint torque τ (nv,) [N·m] for the measured q, dq.

        q, dq and τ are in the driver's order when ``joint_order`` was given, else the model's.
        Never raises on a bad sample or a bad ``out`` (module docstring); ``out``, a writeable
        float64 (nv,) array, receives the torque when given (and is returned).
        """
        return self._tick(q, dq, out)

    def _numpy_tick(self, q: Any, dq: Any, out: FloatArray | None) -> FloatArray:
        return self._guard.run(q, dq, out, self._compute)

    # -- introspection ------------------------------------------------------------------------
    @property
    def status(self) -> StepInfo:
        """The counters and the last tick's verdict."""
        return self._guard.status(self._mode)

    ticks = property(lambda self: self._guard.ticks, doc="Ticks run.")
    fault = property(lambda self: self._guard.fault, doc="The last tick rejected its sample.")
    fault_reason = property(lambda self: self._guard.fault_reason, doc="Why, or None.")
    fault_count = property(lambda self: self._guard.fault_count, doc="Ticks with a fault.")
    saturated = property(lambda self: self._guard.saturated, doc="Joints the last tick saturated.")
    saturation_count = property(
        lambda self: self._guard.saturation_count, doc="Ticks that saturated a joint."
    )

    @property
    def mode(self) -> str:
        """``"cartesian"`` or ``"joint"``."""
        return self._mode

    @property
    def hand(self) -> Hand:
        """The hand the law runs on: the given one, or its :meth:`~handctrl.hand.Hand.subset`
        of the contact fingers (``hand.fingers``; ``hand.idle_fingers`` are idle).
        """
        return self._hand

    @property
    def backend(self) -> str:
        """``"numba"`` (the compiled tick of :mod:`handctrl.control.kernels`) or ``"numpy"``."""
        return self._backend

    @property
    def law(self) -> CartesianLaw | JointLaw:
        """The law the tick runs (:class:`CartesianLaw` or :class:`JointLaw`)."""
        return self._law

    @property
    def q_target(self) -> FloatArray | None:
        """The planned configuration q_d (nq,) [rad] (read-only), or None."""
        return self._q_target

    @property
    def fingers(self) -> tuple[str, ...]:
        """The fingers in contact (the rows of :attr:`targets` and :attr:`forces`)."""
        return self._hand.fingers

    @property
    def joint_order(self) -> Any:
        """The driver's joint order of :meth:`step` (an index array, a copy), or None."""
        return None if self._order is None else self._order.copy()

    @property
    def plan(self) -> ImpedancePlan:
        """The targets, forces, gains and posture the controller follows (frozen)."""
        return self._plan

    @property
    def targets(self) -> FloatArray:
        """Desired fingertip positions (n, 3) [m] (a copy)."""
        return self._plan.targets.copy()

    @property
    def forces(self) -> FloatArray:
        """Desired fingertip forces on the object (n, 3) [N] (a copy)."""
        return self._plan.forces.copy()

    @property
    def torque_limits(self) -> FloatArray:
        """|τ| limits (nv,) [N·m] (a copy)."""
        return self._guard.limits.copy()

    @property
    def last_command(self) -> FloatArray:
        """The last safe command (nv,) [N·m] (a copy), in :meth:`step`'s joint order."""
        return self._guard.last_command

    def __repr__(self) -> str:
        return (
            f"HandController({self._hand.name!r}, mode={self._mode!r}, ticks={self.ticks}, "
            f"faults={self.fault_count})"
        )
