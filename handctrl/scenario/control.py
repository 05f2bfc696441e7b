r"""The controller of a scenario: which gains it runs with, and the HandController built from them.

:func:`controller_gains` decides the fingertip stiffness and damping from the plan and the
config's ``controller`` section: the config's ``kp``/``kv`` win; else the plan's gains (inside
the window between the Liapunov and the contact-stability bounds). When that window is empty
(no compatible gain) Liapunov stability is kept: :math:`k_p` = ``SAFETY`` × the lower bound —
the contacts may slip under the full disturbance — with the damping that critically damps the
object's slowest mode at that gain (eq. 62).

:func:`controller_settings` gathers what the :class:`~handctrl.HandController` of a hand
scenario needs, in the palm frame (a :class:`~handctrl.files.ControllerSettings`, which a
planning process saves and a control process loads): the plan converted by
:func:`~handctrl.control.palm_setpoint` (fingertip springs around the placement's fingertips,
the planned forces in the palm frame, the contact fingers), the gains and the null-space posture
at the placement's q. :func:`hand_controller` builds the controller from them, and
:func:`settings_controller` from settings loaded from a file.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import TYPE_CHECKING, Any, NamedTuple, cast

import numpy as np

from handctrl._validation import as_choice
from handctrl.errors import GraspError
from handctrl.files import ControllerSettings
from handctrl.gains import SAFETY, GraspPlan
from handctrl.scenario.data import ScenarioData
from handctrl.scenario.schema import ControllerConfig

if TYPE_CHECKING:
    from handctrl.control import HandController
    from handctrl.hand import Placement

__all__ = [
    "ControllerGains",
    "controller_gains",
    "controller_settings",
    "hand_controller",
    "settings_controller",
]

#: The points a controller may drive: the fingertip pad centres, or the contact points.
CONTROL_POINTS = ("pad", "contact")


class ControllerGains(NamedTuple):
    """The gains a scenario's controller runs with, and why."""

    kp: float  #: fingertip stiffness [N/m]
    kv: float  #: fingertip damping [N·s/m]
    why: str  #: where k_p comes from (the selector's policy, the config, or the fallback)


def controller_gains(
    plan: GraspPlan, controller: ControllerConfig | None = None, *, name: str = "the grasp"
) -> ControllerGains:
    r"""(k_p [N/m], k_v [N·s/m], why) for the controller of ``plan`` (module docstring).

    Parameters
    ----------
    plan
        The scenario's :class:`~handctrl.GraspPlan`.
    controller
        The config's ``controller`` section (its ``kp``/``kv`` win), or None.
    name
        The scenario's name, for the error message.

    Raises
    ------
    GraspError
        When the plan has no admissible forces (status infeasible): nothing to control.
    """
    gains = plan.gains
    if gains is None:
        raise GraspError(
            "grasp_plan",
            "status stable/stabilized",
            plan.status,
            detail=f"{name!r} has no admissible forces ({plan.message}): "
            "there is nothing to control",
        )
    kp, why = plan.kp, f"selected: {gains.policy}"
    if not np.isfinite(kp):
        floor = max(gains.lower, gains.contact_lower)
        kp = SAFETY * floor if 0 < floor < np.inf else gains.upper / SAFETY
        why = f"no compatible gain: {SAFETY:g} × the Liapunov lower bound (contacts may slip)"
    if controller is not None and controller.kp is not None:
        kp, why = controller.kp, "controller.kp of the config"
    kv = plan.kv if controller is None or controller.kp is None else float("nan")
    if controller is not None and controller.kv is not None:
        kv = controller.kv
    elif not np.isfinite(kv):
        from handctrl.control import plan_damping

        kv = plan_damping(plan.grasp, plan.forces, kp)  # critical damping at k_p (eq. 62)
    return ControllerGains(float(kp), float(kv), why)


def controller_settings(
    scenario: ScenarioData, *, control_point: str | None = None, **overrides: Any
) -> ControllerSettings:
    """The :class:`~handctrl.files.ControllerSettings` of a hand scenario, in the palm frame: the
    fingertip targets of the placement, the planned forces :math:`R f_i`, the gains
    (:func:`controller_gains`), the config's mode and null-space gains, the placement's q as the
    posture; ``.save(path)`` writes them for a control process.

    Parameters
    ----------
    scenario
        A built scenario with a hand.
    control_point
        ``"pad"`` or ``"contact"`` (default: the config's ``controller.control_point``): the pad
        centres, or the material contact points (:func:`~handctrl.hand.contact_point_hand`).
    overrides
        Fields of the settings to replace (e.g. ``mode="joint"``, ``kp=...``).
    """
    from handctrl.control import palm_setpoint

    hand, placement = scenario.hand, scenario.placement
    if hand is None or placement is None:
        raise scenario.config.error(
            "hand", f"{scenario.name!r} is a bare grasp (hand: null); a controller needs a hand"
        )
    ctl = scenario.config.controller
    kp, kv, _ = controller_gains(scenario.grasp_plan, ctl, name=scenario.source or scenario.name)
    default = "pad" if ctl is None else ctl.control_point
    point = as_choice("control_point", control_point or default, CONTROL_POINTS)
    # the frames (object → palm), the contact fingers and the control point: one home
    sp = palm_setpoint(hand, scenario.grasp_plan, placement, control_point=point)
    fields: dict[str, Any] = {
        "targets": sp.targets,
        "forces": sp.forces,
        "kp": kp,
        "kv": kv,
        "mode": "cartesian" if ctl is None else ctl.mode,
        "null_kp": 0.05 if ctl is None else ctl.null_kp,
        "null_kv": 0.002 if ctl is None else ctl.null_kv,
        "q_target": placement.q if sp.q_target is None else sp.q_target,
        "hand": hand.name,
        "fingers": tuple(sp.fingers),
        "joint_names": tuple(hand.joint_names),
        "control_point": point,
        "transform_object_to_palm": sp.transform_object_to_palm,
    }
    fields.update(overrides)
    return ControllerSettings(**fields)


def hand_controller(
    scenario: ScenarioData, *, control_point: str | None = None, **overrides: Any
) -> HandController:
    """The :class:`~handctrl.HandController` of a hand scenario (module docstring), built from
    its :func:`controller_settings`.

    Parameters
    ----------
    scenario
        A built scenario with a hand.
    control_point
        ``"pad"`` or ``"contact"`` (default: the config's ``controller.control_point``): drive
        the pad centres, or the material contact points
        (:func:`~handctrl.hand.contact_point_hand`).
    overrides
        Passed to HandController (e.g. ``mode="joint"``, ``kp=...``).
    """
    settings = controller_settings(scenario, control_point=control_point)
    return settings_controller(scenario.hand, settings, **overrides)


def settings_controller(
    hand: Any, settings: ControllerSettings, **overrides: Any
) -> HandController:
    """The :class:`~handctrl.HandController` of ``settings`` (e.g. loaded from a file) for
    ``hand``, checked to be the hand they were made for; ``overrides`` are passed to
    HandController. With ``control_point="contact"`` the controller drives the material contact
    points (the hand's tips moved there, :func:`~handctrl.hand.contact_point_hand`).
    """
    from handctrl.control import HandController

    settings.check_hand(hand)
    if settings.control_point == "contact":
        from handctrl.hand import contact_point_hand

        if settings.q_target is None:
            raise GraspError("q_target", "the planned configuration (contact points)", "None")
        # contact_point_hand reads the placement's q and contact points (palm frame): here the
        # settings' planned q and targets, which are the contact points at that q
        at = SimpleNamespace(
            q=settings.q_target, contact_points=settings.targets, fingers=settings.fingers
        )
        hand = contact_point_hand(hand, cast("Placement", at))
    return HandController(hand, **{**settings.arguments(), **overrides})
