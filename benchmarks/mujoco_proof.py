"""The MuJoCo proof of the gain window (issue 14, items 3-5): friction contacts only, kicks and
pushes about and along each principal axis, 10 s horizons, the measured transition k* by bisection
on an axis-free criterion, the creep where there is no transition, the slip onset against the
static and dynamic upper bounds, and the robustness of the holds.

Run (CPU-heavy: ~30-60 min on a loaded 2-core machine; parts with --only):

    python -m benchmarks.mujoco_proof [--only transition,spin,horizon,slip,...] [--quick]
    (parts: transition, spin, slip, slip_free_spin, slip_free_slide, robust)
    python -m benchmarks.mujoco_proof --predictions-only   # the models' columns only, seconds
    python -m benchmarks.mujoco_proof --free-slide-predictions --out docs/results/mujoco_proof_slip.json
    python -m benchmarks.mujoco_proof --only slip --redo --out docs/results/mujoco_proof_slip.json

Writes docs/results/mujoco_proof.json (every run's numbers), docs/results/mujoco_proof.md (the
tables) and docs/results/mujoco_proof.png (the figure).

Response and criterion (the same for every kick; handctrl.sim.mujoco.classify_response): after a
kick at t_k = 1 s the deviation of the object from its pose at the kick is
e(t) = sqrt(θ(t)² + (|Δp(t)|/L)²) (θ the rotation angle [rad], Δp the displacement of the centre,
L the object's size). Over the window [t_k + 0.5 s, T] (T = 10 s) two models are fitted:
e = e_0 exp(σ t) (least squares on log e) and e = a + c t. A run

- "drops" when the object leaves the hand (drift > 2 cm);
- "diverges" when σ > 0, e grew by more than a factor e over the window and the exponential model
  fits at least as well as the linear one (R²);
- "departs" when, not diverging, it stays in the hand but turns more than 10° (or moves more
  than 5 mm) away from its planned pose at any time, before the kick included: the planned
  equilibrium was lost (a grasp below k* may roll away before the kick and rest far from the
  plan);
- "creeps" when it is not diverging but grows (c > 0 and e(T) > 1.1 e(t_k + 0.5 s)): creep rate c;
- "settles" otherwise.

A gain is **unstable** when any of the six kicks (rotations about and pushes along the object's
three principal axes) drops, diverges or departs: the criterion is a union over the axes, so it
does not depend on the kick axis. k* is bisected (geometrically) between an unstable and a stable gain.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.contact_models import (
    LOCKED_SPIN,
    point_lower_bounds,
    rolling_lower_bound,
    rolling_source,
)
from benchmarks.mujoco_experiments import critical_damping
from handctrl.hand import Hand
from handctrl.shapes import Box, Cylinder, Shape, Sphere
from handctrl.sim.mujoco import UNSTABLE_VERDICTS, Push, prepare_grasp, run_mujoco
from handctrl.theory import rotation_matrix

OUT = Path(__file__).resolve().parents[1] / "docs" / "results"
T_KICK = 1.0  # [s]
HORIZON = 10.0  # [s]
WINDOW = 0.5  # [s] after the kick before the fit starts
OMEGA_KICK = 2.0  # [rad/s] angular velocity a rotational kick gives the free object
V_KICK = 0.05  # [m/s] velocity a push gives the free object
KICK_TIME = 0.005  # [s]

GRASPS: dict[str, Shape] = {
    "ball": Sphere.with_mass(0.04, 0.2),
    "box": Box.with_mass((0.06, 0.06, 0.06), 0.2),
    "cylinder": Cylinder.with_mass(0.03, 0.03, 2.0, 0.10, 0.2),
    "small ball": Sphere.with_mass(0.03, 0.15),
}
#: palm up / down (mirror images: no contact normal along the palm normal), and "fingers_up":
#: gravity along the thumb–finger axis, i.e. along the contact normals.
PALMS = ("up", "down", "fingers_up")
POINTS = ("contact", "pad")


def size(shape: Shape) -> float:
    """L [m]: the radius of the ball or cylinder, half the box's edge."""
    if isinstance(shape, Sphere):
        return float(shape.radius)
    if isinstance(shape, Cylinder):
        return float(shape.a)
    return float(np.max(shape.half))  # type: ignore[attr-defined]


def grasp(hand: Hand, name: str, palm: str) -> tuple[Any, Any]:
    """(placement, plan) of a grasp for a palm orientation (the registry hint; the cylinder lies
    across the fingers, axis along the palm's y, gripped on its curved side)."""
    shape = GRASPS[name]
    if isinstance(shape, Cylinder):
        hint = hand.grasp_hint
        assert hint is not None
        R = rotation_matrix(np.array([-np.pi / 2, 0.0, 0.0]))  # object z → palm y
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, hint.position
        return prepare_grasp(
            hand, shape, palm=palm, transform_object_to_palm=T, directions=hint.directions @ R
        )
    return prepare_grasp(hand, shape, palm=palm)


def kicks(shape: Shape, placement: Any) -> list[tuple[str, Push]]:
    """Rotational kicks about and pushes along the object's principal axes (palm frame)."""
    R = placement.transform_object_to_palm[:3, :3]
    lam, Q = np.linalg.eigh(shape.inertia)
    out = []
    for j, axis in enumerate("xyz"):
        u = R @ Q[:, j]
        out.append(
            (
                f"rot {axis}",
                Push(torque=lam[j] * OMEGA_KICK / KICK_TIME * u, start=T_KICK, duration=KICK_TIME),
            )
        )
    for j, axis in enumerate("xyz"):
        u = R @ Q[:, j]
        out.append(
            (
                f"push {axis}",
                Push(force=shape.mass * V_KICK / KICK_TIME * u, start=T_KICK, duration=KICK_TIME),
            )
        )
    return out


@dataclass
class Response:
    kick: str
    verdict: str  # drops / diverges / departs / creeps / settles
    sigma: float  # [1/s] fitted exponential rate over the window
    creep_rate: float  # [rad/s] fitted linear rate of e
    r2_exp: float
    r2_lin: float
    growth: float  # e(end) / e(window start)
    e_start: float  # [rad]
    e_end: float  # [rad]
    max_rotation_deg: float
    max_drift_mm: float
    max_slide_mm: float
    saturation: int


def response(r: Any, kick: str, L: float) -> Response:
    """Classify one run (:func:`handctrl.sim.mujoco.classify_response`, module doc)."""
    c = r.response(T_KICK, L)
    return Response(
        kick,
        c.verdict,
        c.growth_rate,
        c.creep_rate,
        c.r2_exponential,
        c.r2_linear,
        c.growth,
        c.start_deviation,
        c.end_deviation,
        float(np.degrees(r.max_rotation)),
        r.max_drift * 1e3,
        float(r.max_slide.max() * 1e3),
        r.saturation_count,
    )


@dataclass
class Case:
    grasp: str
    palm: str
    point: str
    point_bound: float  # [N/m] isotropic (gain_bounds)
    point_bound_realised: float  # [N/m] with the controller's realised stiffness shapes
    rolling_bound: float  # [N/m]
    rolling_note: str
    rolling_locked_bound: float = float("nan")  # [N/m] the pads' spin on the object locked
    probes: dict[str, list[dict[str, Any]]] = field(default_factory=dict)  # multiplier → runs
    k_star: float = float("nan")  # [N/m]
    bracket: tuple[float, float] = (float("nan"), float("nan"))
    transition: str = ""  # "measured", "none above ...", "above ..."


def probe(
    hand: Hand,
    name: str,
    palm: str,
    point: str,
    placement: Any,
    plan: Any,
    kp: float,
    *,
    early_exit: bool,
    torsional_friction: float = 0.005,
    horizon: float = HORIZON,
    noslip_iterations: int = 20,
    impratio: float = 10.0,
) -> list[Response]:
    """Run the six kicks at gain kp (critical damping of eq. 62) for ``horizon`` [s]; stop at
    the first unstable one when ``early_exit``; ``torsional_friction`` γ [m] of the scene's
    contacts, ``noslip_iterations`` its no-slip solver's, ``impratio`` its friction-to-normal
    impedance ratio."""
    shape = GRASPS[name]
    L = size(shape)
    kv = critical_damping(plan.grasp, plan.forces, kp)
    out = []
    for label, push in kicks(shape, placement):
        r = run_mujoco(
            hand,
            placement,
            plan,
            shape=shape,
            duration=horizon,
            palm=palm,
            control_point=point,
            kp=kp,
            kv=kv,
            push=push,
            torsional_friction=torsional_friction,
            noslip_iterations=noslip_iterations,
            impratio=impratio,
        )
        out.append(response(r, label, L))
        if early_exit and out[-1].verdict in UNSTABLE_VERDICTS:
            break
    return out


def unstable(rs: list[Response]) -> bool:
    return any(x.verdict in UNSTABLE_VERDICTS for x in rs)


def transition(
    hand: Hand,
    case: Case,
    placement: Any,
    plan: Any,
    lo: float = 0.05,
    hi: float = 4.0,
    iters: int = 7,
    torsional_friction: float = 0.005,
    noslip_iterations: int = 20,
    impratio: float = 10.0,
) -> None:
    """Bisect k* (multipliers of the point bound, geometric) on the axis-free criterion."""
    base = case.point_bound

    def run(m: float) -> bool:
        rs = probe(
            hand,
            case.grasp,
            case.palm,
            case.point,
            placement,
            plan,
            m * base,
            early_exit=True,
            torsional_friction=torsional_friction,
            noslip_iterations=noslip_iterations,
            impratio=impratio,
        )
        case.probes[f"{m:.4g}"] = [asdict(x) for x in rs]
        print(
            f"    {case.grasp:10s} {case.palm:10s} {case.point:7s} {m:7.3f}x "
            f"{'UNSTABLE' if unstable(rs) else 'stable':8s} "
            + " ".join(f"{x.kick}:{x.verdict[:3]}" for x in rs),
            flush=True,
        )
        return unstable(rs)

    if run(hi):
        case.transition, case.bracket = f"above {hi:g}x", (hi * base, float("inf"))
        return
    if not run(lo):
        case.transition = f"none: holds down to {lo:g}x (creep)"
        case.bracket = (0.0, lo * base)
        return
    for _ in range(iters):
        mid = float(np.sqrt(lo * hi))
        lo, hi = (lo, mid) if not run(mid) else (mid, hi)
    case.k_star = float(np.sqrt(lo * hi)) * base
    case.bracket = (lo * base, hi * base)
    case.transition = "measured"


def creep(
    hand: Hand,
    case: Case,
    placement: Any,
    plan: Any,
    multipliers: tuple[float, ...] = (0.1, 0.3, 1.0, 3.0),
) -> None:
    """All six kicks at a few gains: the creep rate against k_p where the response is creep."""
    for m in multipliers:
        key = f"creep {m:.4g}"
        rs = probe(
            hand,
            case.grasp,
            case.palm,
            case.point,
            placement,
            plan,
            m * case.point_bound,
            early_exit=False,
        )
        case.probes[key] = [asdict(x) for x in rs]
        worst = max(rs, key=lambda x: x.creep_rate)
        print(
            f"    creep {case.grasp:10s} {case.palm:10s} {case.point:7s} {m:5.2f}x "
            f"max c = {np.degrees(worst.creep_rate):.4f} deg/s ({worst.kick}) "
            + " ".join(x.verdict[:3] for x in rs),
            flush=True,
        )


def models(hand: Hand, name: str, palm: str, point: str, placement: Any, plan: Any) -> Case:
    pb = point_lower_bounds(hand, placement, plan, point)
    rb = rolling_lower_bound(hand, GRASPS[name], placement, plan, point)
    locked = rolling_lower_bound(
        hand, GRASPS[name], placement, plan, point, spin_stiffness=LOCKED_SPIN
    )
    return Case(
        name,
        palm,
        point,
        pb["isotropic"],
        pb["realised"],
        float(rb["kp"]),
        str(rb.get("note", "")) or str(rb.get("limiting_direction", "")),
        float(locked["kp"]),
    )


def load(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text()) if path.is_file() else {}


def save(path: Path, data: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1, default=float))


def run_transitions(
    hand: Hand,
    data: dict[str, Any],
    path: Path,
    quick: bool,
    iters: int = 7,
    skip: tuple[str, ...] = (),
) -> None:
    data.setdefault("transition", {})
    data["rolling_source"] = rolling_source()
    names = ("ball",) if quick else tuple(GRASPS)
    palms = ("up",) if quick else PALMS
    for name in names:
        for palm in palms:
            placement, plan = grasp(hand, name, palm)
            for point in POINTS:
                key = f"{name}|{palm}|{point}"
                if key in data["transition"] or f"{name}|{palm}" in skip:
                    continue
                t0 = time.perf_counter()
                case = models(hand, name, palm, point, placement, plan)
                print(
                    f"  {key}: point {case.point_bound:.4g} (realised "
                    f"{case.point_bound_realised:.4g}), rolling {case.rolling_bound:.4g} N/m",
                    flush=True,
                )
                transition(hand, case, placement, plan, iters=4 if quick else iters)
                if case.transition != "measured":
                    creep(hand, case, placement, plan)
                data["transition"][key] = asdict(case) | {"wall_s": time.perf_counter() - t0}
                save(path, data)


#: The spin experiment: the scene's torsional friction γ [m] set to the two limits of the
#: rolling model, free spin (γ = 0: every grasp, palm and control point of the main table) and
#: held spin (γ = 10× MuJoCo's default, 5 cm: the palm-up ball, box and cylinder).
SPIN_GAMMAS = {"free": 0.0, "held": 0.05}
SPIN_CASES = {
    "free": tuple(f"{g}|{palm}|{p}" for g in GRASPS for palm in PALMS for p in POINTS),
    "held": tuple(f"{g}|up|{p}" for g in ("ball", "box", "cylinder") for p in POINTS),
}


def run_spin(hand: Hand, data: dict[str, Any], path: Path, iters: int = 6) -> None:
    """k* at the two limits of the pads' spin (:data:`SPIN_GAMMAS`), beside the rolling model's
    free-spin and held-spin bounds: the model's two limits tested one at a time."""
    data.setdefault("spin", {})
    for label, gamma in SPIN_GAMMAS.items():
        for key in SPIN_CASES[label]:
            k = f"{key}|{label}"
            if k in data["spin"]:
                continue
            name, palm, point = key.split("|")
            placement, plan = grasp(hand, name, palm)
            t0 = time.perf_counter()
            case = models(hand, name, palm, point, placement, plan)
            # hi 1.2×: both rolling bounds lie below the point bound on these grasps (with the
            # spin free the 4× gain of the main table creeps fast enough to read as growth)
            transition(hand, case, placement, plan, hi=1.2, iters=iters, torsional_friction=gamma)
            model = case.rolling_bound if label == "free" else case.rolling_locked_bound
            data["spin"][k] = asdict(case) | {
                "torsional_friction": gamma,
                "model_bound": model,
                "wall_s": time.perf_counter() - t0,
            }
            print(
                f"  spin {k}: k* {case.k_star:.4g} N/m, rolling model ({label} spin) "
                f"{model:.4g} N/m",
                flush=True,
            )
            save(path, data)


#: Between the spin table's two limits: k* of the palm-up grasps at contact-point control with
#: the scene's torsional friction γ [m] at 2× and 4× MuJoCo's default, with more no-slip
#: iterations at the default γ (box) and with stiffer friction rows (impratio, MuJoCo's
#: friction-to-normal impedance ratio; the scene's is 10) — does k* move from the free-spin
#: toward the held-spin bound as γ grows, is the default γ's spin held loosely because the 20
#: no-slip iterations have not converged, or because the friction rows are soft? (label: (γ [m],
#: no-slip iterations, impratio))
SPIN_SWEEP = {
    "gamma 1 cm": (0.01, 20, 10.0),
    "gamma 2 cm": (0.02, 20, 10.0),
    "noslip 100": (0.005, 100, 10.0),
    "noslip 400": (0.005, 400, 10.0),
    "impratio 100": (0.005, 20, 100.0),
    "impratio 1000": (0.005, 20, 1000.0),
}
#: [s] the horizon of the re-run of a sweep case found unstable at the top of its bisection
SWEEP_RECHECK = 60.0
SPIN_SWEEP_CASES = {
    "gamma 1 cm": ("ball|up|contact", "box|up|contact", "cylinder|up|contact"),
    "gamma 2 cm": ("ball|up|contact", "box|up|contact", "cylinder|up|contact"),
    "noslip 100": ("box|up|contact",),
    "noslip 400": ("box|up|contact",),
    "impratio 100": ("ball|up|contact", "box|up|contact", "cylinder|up|contact"),
    "impratio 1000": ("ball|up|contact", "box|up|contact", "cylinder|up|contact"),
}


def run_spin_sweep(hand: Hand, data: dict[str, Any], path: Path, iters: int = 6) -> None:
    """k* of :data:`SPIN_SWEEP_CASES` at the scene settings of :data:`SPIN_SWEEP` (the spin
    table's bisection: 0.05–1.2× the point bound, ``iters`` steps)."""
    data.setdefault("spin_sweep", {})
    for label, (gamma, noslip, impratio) in SPIN_SWEEP.items():
        for key in SPIN_SWEEP_CASES[label]:
            k = f"{key}|{label}"
            if k in data["spin_sweep"]:
                continue
            name, palm, point = key.split("|")
            placement, plan = grasp(hand, name, palm)
            t0 = time.perf_counter()
            case = models(hand, name, palm, point, placement, plan)
            transition(
                hand,
                case,
                placement,
                plan,
                hi=1.2,
                iters=iters,
                torsional_friction=gamma,
                noslip_iterations=noslip,
                impratio=impratio,
            )
            data["spin_sweep"][k] = asdict(case) | {
                "torsional_friction": gamma,
                "noslip_iterations": noslip,
                "impratio": impratio,
                "wall_s": time.perf_counter() - t0,
            }
            if case.transition.startswith("above"):  # unstable at the top: the same gain, 60 s
                rs = probe(hand, name, palm, point, placement, plan, 1.2 * case.point_bound,
                           early_exit=False, torsional_friction=gamma, horizon=SWEEP_RECHECK,
                           noslip_iterations=noslip, impratio=impratio)  # fmt: skip
                data["spin_sweep"][k]["recheck"] = [asdict(x) for x in rs]
                data["spin_sweep"][k]["recheck_horizon"] = SWEEP_RECHECK
            print(f"  spin sweep {k}: k* {case.k_star:.4g} N/m ({case.transition})", flush=True)
            save(path, data)


#: The main table's 24 transitions again with stiffer friction rows (impratio, the scene's 10):
#: the spin sweep found the box's k* near its held-spin bound there (diagnostic 3: the pads'
#: creep roughly halves) — how far does the held-spin model go once the engine's torsion creeps
#: less?
STIFF_IMPRATIO = 1000.0


def run_stiff(hand: Hand, data: dict[str, Any], path: Path, iters: int = 6) -> None:
    """k* of every grasp, palm and control point of the main table with impratio
    :data:`STIFF_IMPRATIO` (the spin table's bisection: 0.05–1.2× the point bound)."""
    data.setdefault("stiff", {})
    for name in GRASPS:
        for palm in PALMS:
            placement, plan = grasp(hand, name, palm)
            for point in POINTS:
                key = f"{name}|{palm}|{point}"
                if key in data["stiff"] or key not in data.get("transition", {}):
                    continue
                t0 = time.perf_counter()
                case = models(hand, name, palm, point, placement, plan)
                transition(hand, case, placement, plan, hi=1.2, iters=iters,
                           impratio=STIFF_IMPRATIO)  # fmt: skip
                data["stiff"][key] = asdict(case) | {
                    "impratio": STIFF_IMPRATIO,
                    "wall_s": time.perf_counter() - t0,
                }
                print(f"  stiff {key}: k* {case.k_star:.4g} N/m ({case.transition}), held "
                      f"{case.rolling_locked_bound:.4g}", flush=True)  # fmt: skip
                save(path, data)


#: The long-horizon check of the 10 s transitions (MuJoCo's default γ = 5 mm, where k* lies
#: between the rolling model's held- and free-spin bounds): grasp|palm|point and the gains
#: [N/m], one below the 10 s k* and the others above it, up to the free-spin bound.
LONG_CASES = {
    "ball|up|contact": (4.5, 6.0, 15.0, 25.0, 30.0),
    "box|up|contact": (19.0, 23.5, 25.0, 28.0),
}
LONG_HORIZON = 300.0  # [s]


def run_horizon(hand: Hand, data: dict[str, Any], path: Path) -> None:
    """The six kicks over :data:`LONG_HORIZON` at the gains of :data:`LONG_CASES`: is the 10 s
    verdict on either side of k* the verdict of a 30× longer run (no slow growth hidden)?"""
    data.setdefault("horizon", {})
    for key, gains in LONG_CASES.items():
        name, palm, point = key.split("|")
        placement, plan = grasp(hand, name, palm)
        measured = data.get("transition", {}).get(key, {})
        for kp in gains:
            k = f"{key}|{kp:g}"
            if k in data["horizon"]:
                continue
            rs = probe(hand, name, palm, point, placement, plan, kp, early_exit=False,
                       horizon=LONG_HORIZON)  # fmt: skip
            data["horizon"][k] = {
                "kp": kp,
                "horizon": LONG_HORIZON,
                **{f: measured.get(f) for f in ("k_star", "rolling_bound", "rolling_locked_bound")},
                "runs": [asdict(x) for x in rs],
            }
            print(f"  horizon {k}: " + ", ".join(f"{x.kick} {x.verdict}" for x in rs), flush=True)
            save(path, data)


def _rolling_model(
    hand: Hand, name: str, point: str, placement: Any, plan: Any, **bounds: Any
) -> Any:
    """The rolling model (spin free) of the grasp with the controller's fingertip stiffness
    (``bounds``: more arguments of gain_bounds; with any, the GainBounds is returned)."""
    from benchmarks.contact_models import run_controller
    from handctrl.control import fingertip_pads
    from handctrl.gains import gain_bounds

    ctrl = run_controller(hand, placement, plan, 1.0, point)
    fp = fingertip_pads(
        ctrl, GRASPS[name], plan.grasp.points, placement.transform_object_to_palm,
        radius=hand.pad_radius, control_point=point,
    )  # fmt: skip
    g, f = plan.grasp, plan.forces
    gb = gain_bounds(g, f, weights=fp.weights, contact_model="rolling", pads=fp.pads, **bounds)
    return gb if bounds else gb.model


def rolling_translation_onset(
    hand: Hand, name: str, point: str, placement: Any, plan: Any
) -> float:
    """The earlier (session 17) prediction, kept for the before → after table: the least k_p at
    which a contact leaves its cone under the object translation d u with the pads in
    equilibrium about the planned (unsettled) forces — the target step read as the object moving
    the other way (first order, bisection on k_p over the model's force rates)."""
    from handctrl.theory.friction import cone_distance, normal_parts

    u, _ = step_direction(plan)
    g, f = plan.grasp, plan.forces
    model = _rolling_model(hand, name, point, placement, plan)

    def margin(k: float) -> float:
        dF = model.response(k).force[:, :, :3] @ (D_STEP * u)
        return float(cone_distance(*normal_parts(f + dF, g.normals), g.mu).min())

    lo, hi = 1e-3, 1e6
    if margin(hi) > 0.0:
        return float("inf")
    for _ in range(60):
        mid = float(np.sqrt(lo * hi))
        lo, hi = (mid, hi) if margin(mid) > 0.0 else (lo, mid)
    return float(np.sqrt(lo * hi))


def rolling_pinned_onset(
    hand: Hand, name: str, point: str, placement: Any, plan: Any
) -> dict[str, float]:
    """The rolling model's (spin free) pinned slip onset [N/m] for the experiment: the object
    held, every target stepped by −d u (d = D_STEP, u the point model's worst direction) under
    the Cartesian law k_p I at the control point, from the forces the law settles to
    (:func:`handctrl.gains.rolling_bounds.pinned_step_limits`, along −u): ``along`` for the
    controller of run_mujoco (its arms' moments: the planned forces), ``force_only`` for a law
    without them (the controller before ImpedancePlan.arms); ``worst`` the bound over every step
    direction |δ| <= d (``gain_bounds(..., upper_bound="pinned")``), ``translation`` the
    object-translation reading of session 17."""
    from handctrl.gains.rolling_bounds import pinned_step_limits

    u, _ = step_direction(plan)
    model = _rolling_model(hand, name, point, placement, plan)
    zero = np.zeros((plan.grasp.n, 3))
    return {
        "along": float(pinned_step_limits(model, D_STEP, -u).min()),
        "force_only": float(pinned_step_limits(model, D_STEP, -u, law_moments=zero).min()),
        "worst": float(
            _rolling_model(
                hand, name, point, placement, plan, disturbance=D_STEP, upper_bound="pinned"
            ).upper
        ),
        "translation": rolling_translation_onset(hand, name, point, placement, plan),
    }


def update_slip_predictions(hand: Hand, path: Path) -> None:
    """The rolling model's pinned slip onset beside each measured one (no MuJoCo run)."""
    data = load(path)
    for key, s in data.get("slip", {}).items():
        name, palm, point = key.split("|")
        placement, plan = grasp(hand, name, palm)
        ro = rolling_pinned_onset(hand, name, point, placement, plan)
        s["rolling_pinned_onset"] = ro["along"]
        s["rolling_pinned_force_only"] = ro["force_only"]
        s["rolling_pinned_worst"] = ro["worst"]
        s["rolling_translation_onset"] = ro["translation"]
        print(
            f"  {key}: pinned onset {s['pinned_onset']:.4g}, rolling model (settled, target "
            f"step) {ro['along']:.4g} (any direction {ro['worst']:.4g}; object translation "
            f"{ro['translation']:.4g}) N/m",
            flush=True,
        )
    save(path, data)


def update_predictions(hand: Hand, data: dict[str, Any], path: Path) -> None:
    """Recompute the models' columns (point, realised point, rolling) of every measured case,
    keeping the measurements (k*, brackets, probes): no MuJoCo run."""
    data["rolling_source"] = rolling_source()
    for key, case in data.get("transition", {}).items():
        name, palm, point = key.split("|")
        placement, plan = grasp(hand, name, palm)
        fresh = models(hand, name, palm, point, placement, plan)
        for f in (
            "point_bound",
            "point_bound_realised",
            "rolling_bound",
            "rolling_note",
            "rolling_locked_bound",
        ):
            case[f] = getattr(fresh, f)
        print(
            f"  {key}: point {fresh.point_bound:.4g} (realised {fresh.point_bound_realised:.4g}), "
            f"rolling {fresh.rolling_bound:.4g} N/m (spin locked {fresh.rolling_locked_bound:.4g}); "
            f"measured k* {case['k_star']:.4g}",
            flush=True,
        )
    save(path, data)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--predictions-only",
        action="store_true",
        help="recompute the models' predictions of the cases in the JSON, keep the measurements",
    )
    ap.add_argument(
        "--only",
        default="transition,spin,spin_sweep,stiff,horizon,slip,slip_free_spin,slip_free_slide,"
        "robust",
    )
    ap.add_argument("--quick", action="store_true")
    ap.add_argument(
        "--free-slide-predictions",
        action="store_true",
        help="recompute the model's columns of slip_free_slide in --out, keep the measurements",
    )
    ap.add_argument(
        "--redo",
        action="store_true",
        help="measure the parts of --only again (drop their cases from the JSON first; the "
        "other parts are kept)",
    )
    ap.add_argument("--iters", type=int, default=7, help="bisection steps of k*")
    ap.add_argument("--skip", default="", help="grasp|palm pairs to leave out, comma-separated")
    ap.add_argument("--out", default=str(OUT / "mujoco_proof.json"))
    args = ap.parse_args(argv)
    path = Path(args.out)
    data = load(path)
    hand = Hand.allegro()
    if args.predictions_only:
        update_predictions(hand, data, path)
        slip = path.with_name(path.stem + "_slip.json")
        if slip.is_file():
            update_slip_predictions(hand, slip)
            update_free_slide_predictions(hand, load(slip), slip)
        return 0
    if args.free_slide_predictions:
        update_free_slide_predictions(hand, data, path)
        return 0
    parts = set(args.only.split(","))
    if args.redo:
        if "slip" in parts and "slip" in data and "slip_force_only_law" not in data:
            # the pinned onsets measured with the controller before ImpedancePlan.arms (a
            # force-only law at the pad centres), kept for the report's before → after table
            data["slip_force_only_law"] = {
                k: {f: v[f] for f in ("pinned_onset", "static_upper", "pinned_runs")}
                for k, v in data["slip"].items()
            }
        for part in parts:
            data.pop(part, None)
    if "transition" in parts:
        skip = tuple(x for x in args.skip.split(",") if x)
        run_transitions(hand, data, path, args.quick, args.iters, skip)
    if "spin" in parts:
        run_spin(hand, data, path, iters=4 if args.quick else 6)
    if "spin_sweep" in parts:
        run_spin_sweep(hand, data, path, iters=4 if args.quick else 6)
    if "stiff" in parts:
        run_stiff(hand, data, path, iters=4 if args.quick else 6)
    if "horizon" in parts:
        run_horizon(hand, data, path)
    if "slip" in parts:
        run_slip(hand, data, path, args.quick)
    if "slip_free_spin" in parts:
        run_slip_free_spin(hand, data, path, args.quick)
    if "slip_free_slide" in parts:
        run_slip_free_slide(hand, data, path, args.quick)
    if "robust" in parts:
        run_robust(hand, data, path, args.quick)
    save(path, data)
    return 0


# -- slip onset: the static (pinned) and dynamic (free) upper bounds ---------------------------
D_STEP = 1e-3  # [m] the target step
T_STEP = 0.5  # [s]
SLIDE_WINDOW = 0.5  # [s] the slide is integrated over this long after the step


def step_direction(plan: Any) -> tuple[np.ndarray, int]:
    """The worst translation direction u (object frame) of the point model and its contact:
    stepping every target by -d u loads the contacts as an object translation d u does."""
    from handctrl.sim import worst_translation

    wt = worst_translation(plan.grasp, forces=plan.forces, kp=1.0)
    return wt.direction, wt.contact


def apparent_inertia(hand: Hand, placement: Any, point: str, armature: float = 1e-4) -> np.ndarray:
    """Λ_i = (J_i M(q)⁻¹ J_iᵀ)⁻¹ (n, 3, 3) [kg] at the control points, object axes (Pinocchio;
    M with the scene's joint armature)."""
    import pinocchio as pin

    from handctrl.hand import contact_point_hand

    h = contact_point_hand(hand, placement) if point == "contact" else hand
    model, data = h.model, h.model.createData()
    q = np.array(placement.q)
    M = pin.crba(model, data, q)
    M = 0.5 * (M + M.T) + armature * np.eye(model.nv)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    R = placement.transform_object_to_palm[:3, :3]
    out = []
    for f in h.tip_frame_ids:
        J = R.T @ pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
        out.append(np.linalg.inv(J @ np.linalg.solve(M, J.T)))
    return np.array(out)


def dynamic_cone_use(
    plan: Any,
    shape: Shape,
    Lam: np.ndarray,
    kp: float,
    kv: float,
    step: np.ndarray,
    duration: float = SLIDE_WINDOW,
    dt: float = 1e-3,
) -> np.ndarray:
    """The point model's cone use max_t |f_t|/(μ f_n) per contact (n,) after every target is
    stepped by ``step`` (object frame) with the object free: the object and the fingertips'
    apparent inertias glued at the contacts (rolling.md §12, point contacts),
    (M_o + Σ GᵢᵀΛᵢGᵢ) z̈ + k_v Σ GᵢᵀGᵢ ż + K_o z = k_p Σ Gᵢᵀ d,
    f_i = f_i0 + k_p (d − G_i z) − k_v G_i ż − Λ_i G_i z̈ (exact by the matrix exponential)."""
    from scipy.linalg import expm

    from handctrl.theory import skew, stiffness_tensor

    g, f0 = plan.grasp, plan.forces
    n = g.n
    G = np.zeros((n, 3, 6))
    G[:, :, :3] = np.eye(3)
    G[:, :, 3:] = -skew(g.points)
    Mo = np.zeros((6, 6))
    Mo[:3, :3] = shape.mass * np.eye(3)
    Mo[3:, 3:] = shape.inertia
    M = Mo + np.einsum("iaj,iab,ibk->jk", G, Lam, G)
    GG = np.einsum("iaj,iak->jk", G, G)
    Kf = stiffness_tensor(g.points, f0)
    K = kp * GG
    K[3:, 3:] += 0.5 * (Kf + Kf.T)
    D = kv * GG
    b = kp * np.einsum("iaj,a->j", G, step)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-Minv @ K, -Minv @ D]])
    rhs = np.concatenate([np.zeros(6), Minv @ b])
    # y' = A y + rhs, y(0) = 0: y(t) = ∫ e^{A s} ds rhs, by the augmented exponential
    Aug = np.zeros((13, 13))
    Aug[:12, :12], Aug[:12, 12] = A, rhs
    E = expm(Aug * dt)
    y = np.zeros(13)
    y[12] = 1.0
    mu = g.mu
    worst = np.zeros(n)
    for _ in range(round(duration / dt) + 1):
        z, zd = y[:6], y[6:12]
        zdd = A[6:, :12] @ y[:12] + rhs[6:]
        e, ed, edd = G @ z, G @ zd, G @ zdd
        f = f0 + kp * (step - e) - kv * ed - np.einsum("iab,ib->ia", Lam, edd)
        fn = np.einsum("ia,ia->i", f, g.normals)
        ft = np.linalg.norm(f - fn[:, None] * g.normals, axis=1)
        use = np.where(fn > 0, ft / (mu * np.maximum(fn, 1e-300)), np.inf)
        worst = np.maximum(worst, use)
        y = E @ y
    return worst


def dynamic_bound(plan: Any, shape: Shape, Lam: np.ndarray, step: np.ndarray, hi: float) -> float:
    """The largest k_p [N/m] whose predicted free-object cone use stays below 1 (bisection)."""
    lo = 0.0
    if (
        dynamic_cone_use(
            plan, shape, Lam, hi, critical_damping(plan.grasp, plan.forces, hi), step
        ).max()
        < 1.0
    ):
        return float("inf")
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        kv = critical_damping(plan.grasp, plan.forces, mid)
        lo, hi = (
            (mid, hi) if dynamic_cone_use(plan, shape, Lam, mid, kv, step).max() < 1 else (lo, mid)
        )
        if hi - lo < 1e-4 * hi:
            break
    return 0.5 * (lo + hi)


def step_run(
    hand: Hand,
    name: str,
    palm: str,
    point: str,
    placement: Any,
    plan: Any,
    kp: float,
    pinned: bool,
    step_obj: np.ndarray,
    torsional_friction: float = 0.005,
) -> dict[str, Any]:
    """One target step and the same run without it: the slide of each pad over SLIDE_WINDOW after
    the step, less the slide of the run without the step (MuJoCo's soft friction lets a loaded pad
    creep at a steady rate with no disturbance at all: that creep is not the step's slip)."""
    R = placement.transform_object_to_palm[:3, :3]
    kv = critical_damping(plan.grasp, plan.forces, kp)
    vec = []
    for step in (R @ step_obj, None):
        r = run_mujoco(
            hand,
            placement,
            plan,
            shape=GRASPS[name],
            duration=T_STEP + SLIDE_WINDOW,
            palm=palm,
            control_point=point,
            kp=kp,
            kv=kv,
            pinned=pinned,
            target_step=step,
            step_time=T_STEP,
            settle_time=0.4,
            torsional_friction=torsional_friction,
        )
        k0, k1 = round(T_STEP / 1e-3), round((T_STEP + SLIDE_WINDOW) / 1e-3)
        vec.append(r.slip_velocity[k0:k1].sum(axis=0) * 1e-3)  # (n, 3) [m], object frame
        if step is not None:
            cone, dropped = float(r.cone_ratio[k0:].max()), r.dropped
    s = np.linalg.norm(vec[0] - vec[1], axis=1)
    return {
        "kp": kp,
        "slide_mm": (s * 1e3).tolist(),
        "max_slide_mm": float(s.max() * 1e3),
        "creep_without_step_mm": (np.linalg.norm(vec[1], axis=1) * 1e3).tolist(),
        "max_cone": cone,
        "dropped": dropped,
    }


def slip_case(hand: Hand, name: str, point: str) -> tuple[Any, ...]:
    """The palm-up grasp of a slip experiment: placement, plan, the 1 mm step along the worst
    direction (object frame), its limiting contact, the static upper bound, the fingertips'
    apparent inertia at the control point and the dynamic upper bound."""
    from handctrl.gains import gain_bounds

    placement, plan = grasp(hand, name, "up")
    u, contact = step_direction(plan)
    step = -D_STEP * u
    upper = float(gain_bounds(plan.grasp, plan.forces, disturbance=D_STEP).upper)
    Lam = apparent_inertia(hand, placement, point)
    dyn = dynamic_bound(plan, GRASPS[name], Lam, step, 20.0 * upper)
    return placement, plan, step, contact, upper, Lam, dyn


def free_runs(
    hand: Hand,
    name: str,
    point: str,
    placement: Any,
    plan: Any,
    upper: float,
    Lam: np.ndarray,
    step: np.ndarray,
    multipliers: tuple[float, ...],
    torsional_friction: float = 0.005,
) -> list[dict[str, Any]]:
    """The free object's step runs at ``multipliers`` of the static bound, each with the
    dynamic model's predicted cone use beside the measured one."""
    out = []
    for m in multipliers:
        kp = m * upper
        res = step_run(
            hand, name, "up", point, placement, plan, kp, False, step, torsional_friction
        )
        kv = critical_damping(plan.grasp, plan.forces, kp)
        res["multiplier"] = m
        res["predicted_max_cone"] = float(
            dynamic_cone_use(plan, GRASPS[name], Lam, kp, kv, step).max()
        )
        out.append(res)
    return out


def run_slip(hand: Hand, data: dict[str, Any], path: Path, quick: bool) -> None:
    """Pinned: the measured slip onset (slide > SLIDE_THRESHOLD within 0.5 s of a 1 mm step along
    the worst direction), by bisection on k_p, against the static upper bound. Free: the slide
    against k_p, its threshold crossing against the dynamic bound."""
    from handctrl.sim.mujoco import SLIDE_THRESHOLD

    data.setdefault("slip", {})
    names = ("ball",) if quick else ("ball", "box", "cylinder", "small ball")
    for name in names:
        for point in POINTS:
            key = f"{name}|up|{point}"
            if key in data["slip"]:
                continue
            placement, plan, step, contact, upper, Lam, dyn = slip_case(hand, name, point)
            out: dict[str, Any] = {
                "static_upper": upper,
                "dynamic_upper": dyn,
                "limiting_contact": contact,
                "step_object_frame": step.tolist(),
                "threshold_mm": SLIDE_THRESHOLD * 1e3,
            }
            lo, hi = 0.5 * upper, (2.0 if point == "contact" else 8.0) * upper
            runs = []
            for _ in range(6 if quick else 9):
                mid = float(np.sqrt(lo * hi))
                res = step_run(hand, name, "up", point, placement, plan, mid, True, step)
                runs.append(res)
                slid = res["max_slide_mm"] > SLIDE_THRESHOLD * 1e3
                lo, hi = (lo, mid) if slid else (mid, hi)
            out["pinned_runs"] = runs
            out["pinned_onset"] = float(np.sqrt(lo * hi))
            grid = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0) if not quick else (1.0, 3.0)
            free = free_runs(hand, name, point, placement, plan, upper, Lam, step, grid)
            out["free_runs"] = free
            ro = rolling_pinned_onset(hand, name, point, placement, plan)
            out["rolling_pinned_onset"] = ro["along"]
            out["rolling_pinned_force_only"] = ro["force_only"]
            out["rolling_pinned_worst"] = ro["worst"]
            out["rolling_translation_onset"] = ro["translation"]
            out["free_crossing"] = crossing(
                [r["kp"] for r in free], [r["max_slide_mm"] for r in free], SLIDE_THRESHOLD * 1e3
            )
            print(
                f"  slip {key}: static {upper:.4g}, pinned onset {out['pinned_onset']:.4g} "
                f"({out['pinned_onset'] / upper:.3f}x); dynamic {dyn:.4g}, free crossing "
                f"{out['free_crossing']:.4g} N/m",
                flush=True,
            )
            data["slip"][key] = out
            save(path, data)


#: A contact has left its cone when MuJoCo's force sits on the cone's surface (|f_t| ≥ 0.999 μ f_n).
CONE_EXIT = 0.999


def run_slip_free_spin(hand: Hand, data: dict[str, Any], path: Path, quick: bool) -> None:
    """The free object with the pads' spin free (γ = 0: no torsional friction, so MuJoCo's cone is
    the translational one the dynamic bound models): the gain at which the target step first
    drives a contact onto its cone's surface (:data:`CONE_EXIT`), by bisection, against the
    dynamic upper bound; and the cone use at the grid of the free runs beside its prediction."""

    data.setdefault("slip_free_spin", {})
    names = ("ball",) if quick else ("ball", "box", "cylinder", "small ball")
    for name in names:
        for point in POINTS:
            key = f"{name}|up|{point}"
            if key in data["slip_free_spin"]:
                continue
            placement, plan, step, contact, upper, Lam, dyn = slip_case(hand, name, point)
            lo, hi, runs = 0.5 * upper, 8.0 * upper, []
            for _ in range(5 if quick else 8):
                mid = float(np.sqrt(lo * hi))
                res = step_run(hand, name, "up", point, placement, plan, mid, False, step, 0.0)
                runs.append(res)
                lo, hi = (lo, mid) if res["max_cone"] >= CONE_EXIT else (mid, hi)
            multipliers = (0.5, 1.0, 2.0, 3.0, 4.0, 6.0) if not quick else (1.0, 3.0)
            grid = free_runs(hand, name, point, placement, plan, upper, Lam, step, multipliers, 0.0)
            onset = float(np.sqrt(lo * hi)) if hi < 8.0 * upper else float("inf")
            data["slip_free_spin"][key] = {
                "limiting_contact": contact,
                "static_upper": upper,
                "dynamic_upper": dyn,
                "cone_exit_onset": onset,
                "bracket": (lo, hi),
                "runs": runs,
                "grid": grid,
            }
            print(
                f"  free spin {key}: cone exit at {onset:.4g} N/m, dynamic bound {dyn:.4g} "
                f"({onset / dyn:.3f}x)",
                flush=True,
            )
            save(path, data)


#: The slide thresholds [m] of the free-object slide bound: the library's slip threshold
#: (handctrl.sim.mujoco.SLIDE_THRESHOLD, 0.05 mm in 0.5 s; the pinned onset's) and a tenth of a
#: 0.1 mm placement tolerance, 10 µm (10× the engine's creep without a step, <= 1.6 µm).
SLIDE_THRESHOLDS = (5e-5, 1e-5)
FREE_SLIDE_GRID = (0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0)
FREE_SLIDE_TOP = 16.0  # × static: the largest gain of the crossings' search


def predicted_slide(plan: Any, shape: Shape, Lam: np.ndarray, kp: float, step: np.ndarray) -> Any:
    """handctrl.sim.free_slide on the experiment's grasp, with the fingertips' apparent inertia Λ
    at the control point (the dynamic bound's) and the selector's damping (the same k_v as
    critical_damping, the controller's)."""
    from handctrl.sim import free_slide

    return free_slide(
        plan.grasp, plan.forces, Lam, kp, step, mass=shape.mass, inertia=shape.inertia
    )


def measured_crossing(
    hand: Hand,
    name: str,
    point: str,
    placement: Any,
    plan: Any,
    step: np.ndarray,
    grid: list[dict[str, Any]],
    threshold: float,
    top: float,
    iters: int,
) -> tuple[float, tuple[float, float], list[dict[str, Any]]]:
    """The least k_p at which the measured slide (γ = 0, free object) exceeds ``threshold`` [m]:
    bracketed by the grid (the last gain below, the first above; up to ``top`` N/m), then
    bisected geometrically. (inf, (last below, top)) when none exceeds it."""
    thr = threshold * 1e3
    above = [r["kp"] for r in grid if r["max_slide_mm"] > thr]
    lo = max(
        [r["kp"] for r in grid if r["max_slide_mm"] <= thr and (not above or r["kp"] < above[0])]
        or [0.0]
    )
    runs: list[dict[str, Any]] = []
    if above:
        hi = above[0]
    else:
        res = step_run(hand, name, "up", point, placement, plan, top, False, step, 0.0)
        runs.append(res)
        if res["max_slide_mm"] <= thr:
            return float("inf"), (lo, top), runs
        lo, hi = max(lo, grid[-1]["kp"]), top
    if lo <= 0.0:
        return float(hi), (0.0, hi), runs
    for _ in range(iters):
        mid = float(np.sqrt(lo * hi))
        res = step_run(hand, name, "up", point, placement, plan, mid, False, step, 0.0)
        runs.append(res)
        lo, hi = (lo, mid) if res["max_slide_mm"] > thr else (mid, hi)
    return float(np.sqrt(lo * hi)), (lo, hi), runs


def free_slide_predictions(
    hand: Hand, name: str, point: str, out: dict[str, Any], case: tuple[Any, ...] | None = None
) -> None:
    """The model's columns of a slip_free_slide case, in place (the measurements kept): per grid
    gain the slide handctrl.sim.free_slide predicts, per threshold the bound
    handctrl.sim.slide_bound (the fingertips' apparent inertia Λ at the control point)."""
    from handctrl.sim import slide_bound

    _, plan, step, contact, upper, Lam, dyn = case or slip_case(hand, name, point)
    shape = GRASPS[name]
    for r in out["grid"]:
        p = predicted_slide(plan, shape, Lam, r["kp"], step)
        r.update(
            predicted_slide_mm=(p.length * 1e3).tolist(),
            predicted_max_slide_mm=p.max_slide * 1e3,
            predicted_max_cone_use=p.max_cone_use.tolist(),
            predicted_separated=p.separated.tolist(),
            predicted_unresolved=p.unresolved,
            predicted_first_slide=p.first_slide.tolist(),
            kv=p.kv,
        )
    for x in out["thresholds"].values():
        x["predicted_bound"] = slide_bound(
            plan.grasp,
            plan.forces,
            Lam,
            step,
            x["threshold_mm"] * 1e-3,
            k_start=0.5 * upper,
            k_max=FREE_SLIDE_TOP * upper,
            mass=shape.mass,
            inertia=shape.inertia,
        )
    out["static_upper"], out["dynamic_upper"], out["limiting_contact"] = upper, dyn, contact


def update_free_slide_predictions(hand: Hand, data: dict[str, Any], path: Path) -> None:
    """Recompute the model's columns of every slip_free_slide case (--predictions-only)."""
    for key, out in data.get("slip_free_slide", {}).items():
        name, _, point = key.split("|")
        free_slide_predictions(hand, name, point, out)
        save(path, data)


def run_slip_free_slide(hand: Hand, data: dict[str, Any], path: Path, quick: bool) -> None:
    """The free object with the pads' spin free (γ = 0, the scene the model addresses: MuJoCo's
    cone is then the translational one of handctrl.sim.free_slide): the measured slide over
    SLIDE_WINDOW after the 1 mm step on a k_p grid, and per threshold of SLIDE_THRESHOLDS the
    measured crossing (bisection); beside them the model's (free_slide_predictions)."""
    data.setdefault("slip_free_slide", {})
    names = ("ball",) if quick else ("ball", "box", "cylinder", "small ball")
    for name in names:
        for point in POINTS:
            key = f"{name}|up|{point}"
            if key in data["slip_free_slide"]:
                continue
            t0 = time.time()
            case = slip_case(hand, name, point)
            placement, plan, step, _, upper, _, dyn = case
            grid = []
            for m in (2.0, 4.0, 8.0) if quick else FREE_SLIDE_GRID:
                res = step_run(
                    hand, name, "up", point, placement, plan, m * upper, False, step, 0.0
                )
                res["multiplier"] = m
                grid.append(res)
            out: dict[str, Any] = {"torsional_friction": 0.0, "grid": grid, "thresholds": {}}
            for thr in SLIDE_THRESHOLDS:
                meas, bracket, runs = measured_crossing(
                    hand,
                    name,
                    point,
                    placement,
                    plan,
                    step,
                    grid,
                    thr,
                    FREE_SLIDE_TOP * upper,
                    4 if quick else 7,
                )
                out["thresholds"][f"{thr:g}"] = {
                    "threshold_mm": thr * 1e3,
                    "measured_crossing": meas,
                    "bracket": bracket,
                    "runs": runs,
                }
            free_slide_predictions(hand, name, point, out, case)
            for t, x in out["thresholds"].items():
                print(
                    f"  free slide {key} {float(t) * 1e3:g} mm: measured "
                    f"{x['measured_crossing']:.4g}, predicted {x['predicted_bound']:.4g} N/m "
                    f"({x['measured_crossing'] / x['predicted_bound']:.3f}x; first-order "
                    f"dynamic {dyn:.4g})",
                    flush=True,
                )
            out["seconds"] = time.time() - t0
            data["slip_free_slide"][key] = out
            save(path, data)


def crossing(kp: list[float], slide: list[float], threshold: float) -> float:
    """The k_p [N/m] at which the slide first crosses the threshold (log-log interpolation)."""
    for i in range(1, len(kp)):
        if slide[i - 1] <= threshold < slide[i]:
            a, b = np.log([max(slide[i - 1], 1e-9), slide[i]])
            w = (np.log(threshold) - a) / (b - a)
            return float(np.exp((1 - w) * np.log(kp[i - 1]) + w * np.log(kp[i])))
    return float("nan") if slide[0] <= threshold else float(-np.inf)


# -- robustness ------------------------------------------------------------------------------
VARIANTS: dict[str, dict[str, Any]] = {
    "baseline (noslip 20, impratio 10, solref 0.005)": {},
    "mu 0.7 (planned 1.0)": {"mu": 0.7},
    "mu 0.5 (planned 1.0)": {"mu": 0.5},
    "mass 1.5x (0.3 kg)": {"object_mass": 1.5},
    "mass 0.5x": {"object_mass": 0.5},
    "URDF joint friction and damping": {"urdf_joint_dynamics": True},
    "joint sensor noise 1e-3 rad": {"sensor_noise": 1e-3},
    "latency 1 ms": {"latency": 1e-3},
    "latency 2 ms": {"latency": 2e-3},
    "placement error 1 mm (x)": {"object_offset": (1e-3, 0.0, 0.0)},
    "placement error 1 mm (y)": {"object_offset": (0.0, 1e-3, 0.0)},
    "placement error 1 mm (z)": {"object_offset": (0.0, 0.0, 1e-3)},
    "noslip 0": {"noslip_iterations": 0},
    "impratio 1": {"impratio": 1.0},
    "MuJoCo's default solref 0.02": {"solref": 0.02},
    "MuJoCo defaults (noslip 0, impratio 1, solref 0.02)": {
        "noslip_iterations": 0,
        "impratio": 1.0,
        "solref": 0.02,
    },
}


def run_robust(hand: Hand, data: dict[str, Any], path: Path, quick: bool) -> None:
    """Each variant for the ball and the box, three palms, both control points, at the plan's
    selected gain, 10 s with a rotational kick about the first principal axis at 1 s."""
    data.setdefault("robust", {})
    names = ("ball",) if quick else ("ball", "box")
    for name in names:
        shape = GRASPS[name]
        for palm in ("down",) if quick else PALMS:
            placement, plan = grasp(hand, name, palm)
            push = kicks(shape, placement)[0][1]
            for point in POINTS:
                for label, v in VARIANTS.items():
                    key = f"{name}|{palm}|{point}|{label}"
                    if key in data["robust"]:
                        continue
                    kw = dict(v)
                    if "object_mass" in kw:
                        kw["object_mass"] = kw["object_mass"] * shape.mass
                    r = run_mujoco(
                        hand,
                        placement,
                        plan,
                        shape=shape,
                        duration=HORIZON,
                        palm=palm,
                        control_point=point,
                        push=push,
                        **kw,
                    )
                    data["robust"][key] = {
                        "held": r.held,
                        "drop_time": r.drop_time,
                        "max_drift_mm": r.max_drift * 1e3,
                        "drift_after_mm": r.drift_after * 1e3,
                        "max_rotation_deg": float(np.degrees(r.max_rotation)),
                        "max_slide_mm": float(r.max_slide.max() * 1e3),
                        "first_slip": float(np.nanmin(r.first_slip))
                        if np.isfinite(r.first_slip).any()
                        else float("nan"),
                        "saturation": r.saturation_count,
                        "kp": plan.kp,
                        "kv": plan.kv,
                    }
                    print(
                        f"  robust {key}: {'held' if r.held else 'DROPPED'} drift "
                        f"{r.max_drift * 1e3:.3f} mm slide {r.max_slide.max() * 1e3:.3f} mm",
                        flush=True,
                    )
                save(path, data)


if __name__ == "__main__":
    raise SystemExit(main())
