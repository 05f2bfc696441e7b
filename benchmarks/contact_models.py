"""The predicted Liapunov lower bound of a hand grasp under the point and the rolling contact model,
from the hand and object descriptions only (no MuJoCo, nothing fitted to a measurement).

- point: :func:`handctrl.gain_bounds` (the paper's model, eq. 65), isotropic k_p I at every contact.
- rolling: rigid 12 mm pads rolling without slipping on the object's surface (its curvature), the
  finger's full law at the control point from its joint stiffness K_q(k_p) and its 6 × n_i frame
  Jacobian (Pinocchio). K_q(k_p) = -∂(τ - g)/∂q of the controller that runs in MuJoCo, by central
  differences (the Cartesian spring, the null-space posture term and the loaded-finger term
  ∂(J^T f_d)/∂q all in it); it is affine in k_p, so two evaluations give it for every k_p.

The rolling model is computed by the library (``gain_bounds(..., contact_model="rolling")``) once
that lands; until then by the scratch implementation of issue 14 (rolling.py, its location given
by ``HANDCTRL_ROLLING_PY``; default /work/scratch/rolling/rolling.py). :func:`rolling_source` says
which one was used.
"""

from __future__ import annotations

import importlib.util
import inspect
import os
import sys
from functools import cache
from types import ModuleType
from typing import Any

import numpy as np
import pinocchio as pin

from handctrl import HandController, gain_bounds
from handctrl.hand import contact_point_hand
from handctrl.shapes import Box, Cylinder, Sphere

ROLLING_PY = os.environ.get("HANDCTRL_ROLLING_PY", "/work/scratch/rolling/rolling.py")


def library_has_rolling() -> bool:
    """Whether handctrl's own gain_bounds takes ``contact_model`` (issue 14, item 1)."""
    return "contact_model" in inspect.signature(gain_bounds).parameters


@cache
def _scratch() -> ModuleType | None:
    if not os.path.isfile(ROLLING_PY):
        return None
    spec = importlib.util.spec_from_file_location("rolling_scratch", ROLLING_PY)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["rolling_scratch"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def rolling_source() -> str:
    if library_has_rolling():
        return "handctrl.gain_bounds(contact_model='rolling')"
    return f"scratch rolling.py ({ROLLING_PY})" if _scratch() is not None else "unavailable"


def joint_stiffness(
    hand: Any,
    placement: Any,
    plan: Any,
    kp: float,
    control_point: str,
    null_kp: float = 0.5,
    eps: float = 1e-6,
) -> np.ndarray:
    """-∂(τ - g)/∂q (nv, nv) of the controller at the placement, gain kp (palm frame)."""
    ctrl_hand = contact_point_hand(hand, placement) if control_point == "contact" else hand
    R = placement.transform_object_to_palm[:3, :3]
    ctrl = HandController(
        ctrl_hand,
        ctrl_hand.fingertip_positions(placement.q),
        plan.forces @ R.T,
        kp=kp,
        null_kp=null_kp,
        q_target=placement.q,
        torque_limits=np.inf,
    )
    q0, nv = np.array(placement.q), hand.nv
    Kq = np.zeros((nv, nv))
    for j in range(nv):
        dq = np.zeros(nv)
        dq[j] = eps
        tp = ctrl.step(q0 + dq, np.zeros(nv)) - ctrl_hand.gravity_torques(q0 + dq)
        tm = ctrl.step(q0 - dq, np.zeros(nv)) - ctrl_hand.gravity_torques(q0 - dq)
        Kq[:, j] = -(tp - tm) / (2 * eps)
    return Kq


def frame_jacobians(hand: Any, placement: Any, control_point: str) -> list[np.ndarray]:
    """Per finger the 6 × n_i Jacobian [v; ω] of its control frame over its own joints, object
    axes (LOCAL_WORLD_ALIGNED, turned from the palm frame)."""
    ctrl_hand = contact_point_hand(hand, placement) if control_point == "contact" else hand
    model, data = ctrl_hand.model, ctrl_hand.model.createData()
    q = np.array(placement.q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    R = placement.transform_object_to_palm[:3, :3]
    out = []
    for i, f in enumerate(ctrl_hand.tip_frame_ids):
        J = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)
        J = np.vstack([R.T @ J[:3], R.T @ J[3:]])
        out.append(J[:, hand.finger_joints[i]])
    return out


def surface_curvature(rl: ModuleType, shape: Any, points: np.ndarray) -> np.ndarray:
    """The shape operators (n, 3, 3) [1/m] of the object at the contact points (rolling.py)."""
    if isinstance(shape, Sphere):
        geo = rl.Sphere(shape.radius)
    elif isinstance(shape, Box):
        geo = rl.Box(shape.half)
    elif isinstance(shape, Cylinder):
        geo = rl.Cylinder(shape.a, shape.b, shape.m)
    else:
        raise TypeError(type(shape).__name__)
    _, k, d = geo.frame(points)
    return rl.shape_operator(k, d)


def rolling_lower_bound(
    hand: Any,
    shape: Any,
    placement: Any,
    plan: Any,
    control_point: str,
    null_kp: float = 0.5,
) -> dict[str, Any]:
    """The rolling model's least stabilising k_p [N/m] (scan + bisection of the least eigenvalue
    of sym K_roll(k_p) outside the directions that no k_p stiffens), with its limiting direction.
    """
    rl = _scratch()
    if rl is None:
        return {"kp": float("nan"), "note": "rolling model unavailable"}
    g = plan.grasp
    P, N, F = g.points, g.normals, plan.forces
    kappa = surface_curvature(rl, shape, P)
    Jac = frame_jacobians(hand, placement, control_point)
    K1 = joint_stiffness(hand, placement, plan, 1.0, control_point, null_kp)
    K2 = joint_stiffness(hand, placement, plan, 2.0, control_point, null_kp)
    slope, icpt = K2 - K1, 2 * K1 - K2  # K_q(k) = icpt + k slope
    control = "contact" if control_point == "contact" else "centre"
    radii = np.asarray(hand.pad_radius, dtype=float)
    L = float(np.linalg.norm(P, axis=1).max())
    sc = np.r_[L, L, L, 1.0, 1.0, 1.0]

    def K(k: float) -> np.ndarray:
        Kq = icpt + k * slope
        blocks = [Kq[np.ix_(j, j)] for j in hand.finger_joints]
        law = rl.finger_law_from_joints(Jac, blocks)
        Kr = rl.rolling_stiffness(P, N, kappa, radii, F, finger_law=law, control=control)
        return sc[:, None] * Kr * sc

    k_ref = float(plan.gains.lower) if plan.gains is not None else 50.0
    A, B = K(k_ref), K(7.3 * k_ref)
    Nb, Cb = rl._null_common([0.5 * (A + A.T), 0.5 * (B + B.T)])
    scale = np.abs(A).max()

    def margin(k: float) -> tuple[float, np.ndarray]:
        try:
            Kk = K(k)
        except (np.linalg.LinAlgError, rl.GraspError):  # indeterminate pad at this gain
            return -np.inf, np.zeros(6)
        w, V = np.linalg.eigh(Cb.T @ (0.5 * (Kk + Kk.T)) @ Cb)
        return float(w[0] / scale), Cb @ V[:, 0]

    ks = np.geomspace(1e-2 * k_ref, 1e2 * k_ref, 41)
    ok = [margin(k)[0] >= -1e-11 for k in ks]
    neutral = [rl.describe_direction(v, 1.0) for v in Nb.T]
    asym = float(np.abs(A - A.T).max() / scale)
    if ok[0]:
        return {"kp": 0.0, "neutral": neutral, "asymmetry": asym, "note": "stable for every k_p"}
    if not any(ok):
        return {
            "kp": float("inf"),
            "neutral": neutral,
            "asymmetry": asym,
            "note": "not stabilisable on the scanned range",
        }
    j = int(np.argmax(ok))
    lo, hi = ks[j - 1], ks[j]
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if margin(mid)[0] >= -1e-11 else (mid, hi)
    worst = margin(lo)[1]
    return {
        "kp": float(hi),
        "neutral": neutral,
        "asymmetry": asym,
        "limiting_direction": rl.describe_direction(worst / np.linalg.norm(worst), L),
        "note": "" if all(ok[j:]) else "stabilising set not an interval on the grid",
    }


def point_lower_bounds(
    hand: Any, placement: Any, plan: Any, control_point: str
) -> dict[str, float]:
    """The point model's bound: isotropic k_p I, and with the stiffness shapes the controller
    realises at the contacts (3 × 3 per finger, from the same K_q)."""
    from handctrl import cartesian_stiffness

    g, f = plan.grasp, plan.forces
    iso = float(gain_bounds(g, f).lower)
    ctrl_hand = contact_point_hand(hand, placement) if control_point == "contact" else hand
    R = placement.transform_object_to_palm[:3, :3]
    k = max(iso, 1.0)
    Kq = joint_stiffness(hand, placement, plan, k, control_point)
    block = np.zeros_like(Kq, dtype=bool)
    for cols in hand.finger_joints:
        block[np.ix_(cols, cols)] = True
    Kq = np.where(block, 0.5 * (Kq + Kq.T), 0.0)
    Kx = cartesian_stiffness(ctrl_hand, placement.q, Kq, forces=f @ R.T).K
    W = np.einsum("ab,iac,cd->ibd", R, Kx, R) / k
    shaped = float(gain_bounds(g, f, weights=0.5 * (W + np.swapaxes(W, 1, 2))).lower)
    return {"isotropic": iso, "realised": shaped}
