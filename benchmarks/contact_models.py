"""The predicted Liapunov lower bound of a hand grasp under the point and the rolling contact model,
from the hand and object descriptions only (no MuJoCo, nothing fitted to a measurement), by the
library alone.

- point: :func:`handctrl.gain_bounds` (the paper's model, eq. 65), isotropic k_p I at every contact,
  and with the 3 × 3 stiffness shapes the controller realises at the contacts.
- rolling: ``gain_bounds(..., contact_model="rolling")`` with the hand's pads (12 mm), the object's
  curvature at the contacts, and the controller's fingertip stiffness
  K_i = k_p W_i + K_0,i at its control point (:func:`handctrl.control.fingertip_pads`: from
  :func:`handctrl.control.stiffness_split`, the fingers' rigid directions from
  :func:`handctrl.control.realised_compliance`). The controller is the one
  :func:`handctrl.sim.mujoco.run_mujoco` runs (the placement's fingertips as targets, the planned
  forces, ``null_kp``, the contact points or the pad centres).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handctrl import HandController, gain_bounds
from handctrl.control import fingertip_pads, realised_compliance
from handctrl.gains.liapunov import twist_name

#: The null-space posture gain of the MuJoCo runs (MujocoOptions.null_kp) [N·m/rad].
NULL_KP = 0.5
#: The spin stiffness [N·m/rad] that stands for a locked spin (the scene's condim-4 torsional
#: friction held by the no-slip iterations): on the grasps of the MuJoCo proof the bounds change
#: by < 3 % from 10³ to 10⁴; stiffer, the spring is 10⁶× the fingers' rotational stiffness and
#: the elimination's round-off (≤ 5 % at 10⁵) outgrows the change.
LOCKED_SPIN = 1e4


def rolling_source() -> str:
    """What computes the rolling column (recorded in the JSON and the report)."""
    return "handctrl.gain_bounds(contact_model='rolling') with handctrl.control.fingertip_pads"


def run_controller(
    hand: Any, placement: Any, plan: Any, kp: float, control_point: str, null_kp: float = NULL_KP
) -> HandController:
    """The controller of :func:`handctrl.sim.mujoco.run_mujoco` at gain ``kp`` (palm frame),
    without torque limits."""
    return HandController.from_plan(
        hand,
        plan,
        placement,
        control_point=control_point,
        kp=kp,
        kv=0.0,
        null_kp=null_kp,
        torque_limits=np.inf,
    )


def rolling_lower_bound(
    hand: Any,
    shape: Any,
    placement: Any,
    plan: Any,
    control_point: str,
    null_kp: float = NULL_KP,
    spin_stiffness: float | None = None,
) -> dict[str, Any]:
    """The rolling model's least stabilising k_p [N/m], its neutral directions and the direction
    that sets it (:attr:`handctrl.GainBounds.lower_direction`); ``spin_stiffness`` [N·m/rad]:
    the pads' spin on the object resisted elastically (``Pads.spin_stiffness``; None: free)."""
    ctrl = run_controller(hand, placement, plan, 1.0, control_point, null_kp)
    fp = fingertip_pads(
        ctrl,
        shape,
        plan.grasp.points,
        placement.transform_object_to_palm,
        radius=hand.pad_radius,
        control_point=control_point,
        spin_stiffness=spin_stiffness,
    )
    gb = gain_bounds(
        plan.grasp, plan.forces, weights=fp.weights, contact_model="rolling", pads=fp.pads
    )
    L = float(np.linalg.norm(plan.grasp.points, axis=1).max())
    d = np.asarray(gb.lower_direction)
    size = float(np.linalg.norm(np.r_[d[:3] / L, d[3:]]))
    out: dict[str, Any] = {
        "kp": float(gb.lower),
        "neutral": list(gb.neutral),
        "asymmetry": float(gb.asymmetry),
        "note": "stable for every k_p" if gb.lower == 0 else "",
    }
    if size > 0:
        out["limiting_direction"] = twist_name(d / size)
    return out


def point_lower_bounds(
    hand: Any, placement: Any, plan: Any, control_point: str
) -> dict[str, float]:
    """The point model's bound: isotropic k_p I, and with the stiffness shapes the controller
    realises at the contacts (3 × 3 per finger, the translational stiffness of the same
    controller, object frame)."""
    g, f = plan.grasp, plan.forces
    iso = float(gain_bounds(g, f).lower)
    k = max(iso, 1.0)
    rc = realised_compliance(run_controller(hand, placement, plan, k, control_point))
    R = placement.transform_object_to_palm[:3, :3]
    W = np.einsum("ab,iac,cd->ibd", R, rc.translational_stiffness, R) / k
    shaped = float(gain_bounds(g, f, weights=0.5 * (W + np.swapaxes(W, 1, 2))).lower)
    return {"isotropic": iso, "realised": shaped}
