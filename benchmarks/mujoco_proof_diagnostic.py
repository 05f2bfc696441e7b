r"""Diagnostics of the MuJoCo proof's upper-bound section (issue 14): what the engine's contacts
carry, read from all four constraint rows of each pad contact (normal, two tangents and the
torsion of condim 4, which :class:`handctrl.sim.mujoco.ContactMonitor` does not record).

1. **Pinned, settled forces** (pad-centre control): the contact forces of the pinned grasp before
   any step, in MuJoCo's contact frame, beside the planned forces: with the controller's law
   (its arms' moments: the planned forces at the contact points) and with the force-only law it
   had before ImpedancePlan.arms, against the rolling model's settled forces of that law
   (:meth:`handctrl.gains.rolling_bounds.RollingGrasp.settled_forces` with zero moments: the
   moment a × f the law does not apply), for the scene's torsional friction (γ = 5 mm) and for
   γ = 0 (free spin: the rolling model's assumption).
2. **Free object, a 1 mm target step**: per contact the pad's spin slide on the object and the
   translational slide over the 0.5 s after the step (each less the run without the step),
   beside the **kinematic spin** of the pad, :math:`n_i^T J_{\omega,i}J_{c,i}^+\delta`: the
   rotation about the normal that a four-joint finger gives its pad when its control point moves
   by δ = −d u (the object follows the targets); and the cone use at the first tick after the
   step, translational (|f_t|/(μ f_n)) and combined (MuJoCo's elliptic cone of condim 4,
   :math:`\sqrt{|f_t|^2/\mu^2 + \tau^2/\gamma^2}/f_n`).

3. **Free object, kicked** (the lower-bound experiment's kicks, palm up, contact-point control,
   the scene's γ = 5 mm, at 0.85× and 1.15× the measured k*): per contact the largest torsion use
   after the kick, :math:`|\tau| / (\gamma\sqrt{f_n^2 - |f_t|^2/\mu^2})` (1: the elliptic cone
   of condim 4 saturated by the torsion), the share of ticks with the use above 0.98, the pad's
   spin slip on the object in the 0.2 s after the kick and its net spin creep from 1 s after the
   kick to the end of the 10 s run [mrad], and the mean torsion use over that window: is the
   spin held after the kick's transient, and how; the box once more with stiffer friction rows
   (impratio 1000).

Run: ``python -m benchmarks.mujoco_proof_diagnostic`` (about four minutes; ``--only kicked``
adds section 3 to the JSON there); writes
docs/results/mujoco_proof_diagnostic.json, which ``python -m benchmarks.mujoco_proof_report``
renders.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.mujoco_experiments import critical_damping
from benchmarks.mujoco_proof import (
    D_STEP,
    GRASPS,
    OUT,
    _rolling_model,
    grasp,
    kicks,
    step_direction,
)
from handctrl import HandController
from handctrl.gains import gain_bounds
from handctrl.hand import Hand, contact_point_hand
from handctrl.sim.mujoco import build_scene, palm_gravity
from handctrl.theory.friction import normal_parts

GAMMA = 0.005  # [m] the scene's torsional friction (handctrl.sim.mujoco.scene)
MULTIPLIERS = (0.5, 1.0, 3.0, 6.0)  # k_p / static upper bound, free object


def run(
    hand: Hand,
    name: str,
    point: str,
    kp: float,
    step: float,
    *,
    pinned: bool,
    gamma: float | None = None,
    force_only: bool = False,
    duration: float = 1.0,
    t_step: float = 0.5,
    push: Any = None,
    impratio: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One run (palm up, the run_mujoco controller and scene; ``gamma`` overrides the pads'
    torsional friction; ``force_only``: the law without its arms' moments, as it was before
    ImpedancePlan.arms; ``push``: a :class:`~handctrl.sim.mujoco.Push` on the object, as
    run_mujoco applies it; ``impratio`` overrides the scene's): the four constraint rows'
    forces and velocities per tick and pad, (T, n, 4) each ([N, N, N, N·m], [m/s, m/s, m/s,
    rad/s]; MuJoCo's contact frame)."""
    import mujoco

    placement, plan = grasp(hand, name, "up")
    R = placement.transform_object_to_palm[:3, :3]
    g = palm_gravity("up")
    u, _ = step_direction(plan)
    scene = build_scene(hand, GRASPS[name], placement, gravity=g, pinned=pinned)
    model = scene.model
    if impratio is not None:
        model.opt.impratio = impratio
    if gamma is not None:
        for pad in scene.pad_geoms:
            model.geom_friction[pad, 1] = gamma
    old = hand.gravity
    hand.gravity = g
    try:
        ctrl = HandController.from_plan(
            hand, plan, placement, control_point=point, kp=kp,
            kv=critical_damping(plan.grasp, plan.forces, kp), null_kp=0.5, null_kv=0.01,
            **({"arms": np.zeros((hand.n, 3))} if force_only else {}),
        )  # fmt: skip
        data = scene.make_data()
        qi, vi, ai = scene.qpos_index, scene.qvel_index, scene.actuator_index
        tau = np.zeros(hand.nv)
        ticks = round(duration / model.opt.timestep)
        force = np.zeros((ticks, hand.n, 4))
        vel = np.zeros((ticks, hand.n, 4))
        stepped = ctrl.targets + R @ (-step * u)
        pads = {g: i for i, g in enumerate(scene.pad_geoms)}
        if push is not None:
            k0 = round(push.start / model.opt.timestep)
            k1 = k0 + round(push.duration / model.opt.timestep)
            wrench = np.r_[push.force, push.torque]
        for k in range(ticks):
            if step and k == round(t_step / model.opt.timestep):
                ctrl.update(targets=stepped)
            if push is not None:
                data.xfrc_applied[scene.object_body] = wrench if k0 <= k < k1 else 0.0
            ctrl.step(data.qpos[qi], data.qvel[vi], tau)
            data.ctrl[ai] = tau
            mujoco.mj_step(model, data)
            for c in range(data.ncon):
                con = data.contact[c]
                pair = (int(con.geom1), int(con.geom2))
                if scene.object_geom not in pair or con.efc_address < 0:
                    continue
                other = pair[1] if pair[0] == scene.object_geom else pair[0]
                if other in pads:
                    a, dim = int(con.efc_address), int(con.dim)
                    force[k, pads[other], :dim] = data.efc_force[a : a + dim]
                    vel[k, pads[other], :dim] = data.efc_vel[a : a + dim]
    finally:
        hand.gravity = old
    return force, vel


def kinematic_spin(hand: Hand, name: str, point: str) -> np.ndarray:
    r"""(n,) [rad] the spin :math:`n_i^TJ_{\omega,i}J_{c,i}^+\delta` of each pad when its control
    point moves by δ = −d u (palm frame; minimum-norm joint motion on the finger's joints)."""
    import pinocchio as pin

    placement, plan = grasp(hand, name, "up")
    R = placement.transform_object_to_palm[:3, :3]
    u, _ = step_direction(plan)
    h = contact_point_hand(hand, placement) if point == "contact" else hand
    model, data = h.model, h.model.createData()
    q = np.array(placement.q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    normals = plan.grasp.normals @ R.T
    out = []
    for i, cols in enumerate(hand.finger_joints):
        J = pin.getFrameJacobian(model, data, h.tip_frame_ids[i], pin.LOCAL_WORLD_ALIGNED)
        dq = np.linalg.pinv(J[:3, cols]) @ (R @ (-D_STEP * u))
        out.append(float(normals[i] @ (J[3:, cols] @ dq)))
    return np.array(out)


def _parts(f: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """(f_n, |f_t|, τ) per pad from rows (n, 4)."""
    return f[:, 0].tolist(), np.hypot(f[:, 1], f[:, 2]).tolist(), f[:, 3].tolist()


def settled(hand: Hand) -> dict[str, Any]:
    """Section 1 of the module doc, at k_p = the static upper bound, pad-centre control: the law
    with its arms' moments (run_mujoco's) and the force-only law of before."""
    out: dict[str, Any] = {}
    zero = np.zeros((hand.n, 3))
    for name in GRASPS:
        placement, plan = grasp(hand, name, "up")
        g, f = plan.grasp, plan.forces
        kp = float(gain_bounds(g, f, disturbance=D_STEP).upper)
        model = _rolling_model(hand, name, "pad", placement, plan)
        entry: dict[str, Any] = {"kp": kp}
        for label, forces in (("planned", f), ("model_force_only", model.settled_forces(kp, zero))):
            fn, ft = normal_parts(forces, g.normals)
            entry[label] = {"fn": fn.tolist(), "ft": ft.tolist()}
        for label, gamma, only in (
            ("mujoco", None, False),
            ("mujoco_force_only", None, True),
            ("mujoco_force_only_free_spin", 0.0, True),
        ):
            rows, _ = run(hand, name, "pad", kp, 0.0, pinned=True, gamma=gamma, force_only=only)
            fn, ft, tau = _parts(rows[400:500].mean(axis=0))
            entry[label] = {"fn": fn, "ft": ft, "tau": tau}
        out[name] = entry
        print(f"  settled {name}: done", flush=True)
    return out


def free_step(hand: Hand) -> dict[str, Any]:
    """Section 2 of the module doc, both control points."""
    out: dict[str, Any] = {}
    for name in GRASPS:
        _, plan = grasp(hand, name, "up")
        upper = float(gain_bounds(plan.grasp, plan.forces, disturbance=D_STEP).upper)
        for point in ("contact", "pad"):
            entry: dict[str, Any] = {"kinematic_spin": kinematic_spin(hand, name, point).tolist()}
            runs = []
            for m in MULTIPLIERS:
                kp = m * upper
                rows, vel = run(hand, name, point, kp, D_STEP, pinned=False)
                _, vel0 = run(hand, name, point, kp, 0.0, pinned=False)
                dv = (vel[500:1000] - vel0[500:1000]).sum(axis=0) * 1e-3
                first = rows[500]
                fn = np.maximum(first[:, 0], 1e-12)
                trans = np.hypot(first[:, 1], first[:, 2]) / fn
                comb = np.sqrt(trans**2 + (first[:, 3] / (GAMMA * fn)) ** 2)
                runs.append(
                    {
                        "multiplier": m,
                        "kp": kp,
                        "spin_slide": dv[:, 3].tolist(),
                        "slide_mm": (np.hypot(dv[:, 1], dv[:, 2]) * 1e3).tolist(),
                        "first_tick_translational_use": trans.tolist(),
                        "first_tick_combined_use": comb.tolist(),
                    }
                )
            entry["runs"] = runs
            out[f"{name}|{point}"] = entry
            print(f"  free {name} {point}: done", flush=True)
    return out


#: Section 3: the grasps and the gains, multiples of the measured k* (palm up, contact point)
KICKED = ("ball", "box", "cylinder")
KICKED_GAINS = (0.85, 1.15)
KICKED_HORIZON = 10.0  # [s] as the lower-bound experiment
#: and the box again with stiffer friction rows (impratio 1000, the scene's 10)
KICKED_STIFF = ("box", 1000.0)


def kicked(hand: Hand) -> dict[str, Any]:
    """Section 3 of the module doc (k* from docs/results/mujoco_proof.json)."""
    proof = json.loads((OUT / "mujoco_proof.json").read_text())["transition"]
    out: dict[str, Any] = {}
    variants = [(name, None) for name in KICKED] + [KICKED_STIFF]
    for name, impratio in variants:
        k_star = float(proof[f"{name}|up|contact"]["k_star"])
        placement, _ = grasp(hand, name, "up")
        tag = "" if impratio is None else f"|impratio {impratio:g}"
        for m in KICKED_GAINS:
            for label, push in kicks(GRASPS[name], placement):
                rows, vel = run(hand, name, "contact", m * k_star, 0.0, pinned=False,
                                duration=KICKED_HORIZON, push=push, impratio=impratio)  # fmt: skip
                dt = 1e-3
                k1 = round((push.start + push.duration) / dt)
                late = k1 + round(1.0 / dt)
                fn, ft, tau = rows[..., 0], np.hypot(rows[..., 1], rows[..., 2]), rows[..., 3]
                cap = GAMMA * np.sqrt(np.maximum(fn**2 - ft**2, 0.0))  # μ = 1 (the scene's)
                use = np.where(cap > 0, np.abs(tau) / np.maximum(cap, 1e-300), 0.0)
                out[f"{name}|{m:g}|{label}{tag}"] = {
                    "k_star": k_star,
                    "kp": m * k_star,
                    "max_use": use[k1:].max(axis=0).tolist(),
                    "saturated_share": (use[k1:] > 0.98).mean(axis=0).tolist(),
                    "kick_slip_mrad": (
                        np.abs(vel[k1 : k1 + 200, :, 3]).sum(axis=0) * dt * 1e3
                    ).tolist(),
                    "late_creep_mrad": (vel[late:, :, 3].sum(axis=0) * dt * 1e3).tolist(),
                    "late_mean_use": use[late:].mean(axis=0).tolist(),
                }
            print(f"  kicked {name}{tag} {m:g}x k*: done", flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="settled,free,kicked", help="sections, comma-separated")
    parts = set(ap.parse_args(argv).only.split(","))
    hand = Hand.allegro()
    path = OUT / "mujoco_proof_diagnostic.json"
    data = json.loads(path.read_text()) if path.is_file() else {}
    data["gamma"] = GAMMA
    for part, fn in (("settled", settled), ("free", free_step), ("kicked", kicked)):
        if part in parts:
            data[part] = fn(hand)
    path.write_text(json.dumps(data, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
