"""Tables and the figure of the MuJoCo proof from the JSON of benchmarks/mujoco_proof.py.

Run:  python -m benchmarks.mujoco_proof_report  → docs/results/mujoco_proof.md and .png
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "docs" / "results"


def _load(*names: str) -> dict[str, Any]:
    data: dict[str, Any] = {}
    for name in names:
        p = OUT / name
        if p.is_file():
            for k, v in json.loads(p.read_text()).items():
                if isinstance(v, dict):
                    data.setdefault(k, {}).update(v)
                else:
                    data[k] = v
    return data


def _f(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    return f"{x:.{digits}g}"


def _creep(case: dict[str, Any]) -> str:
    rows = []
    for key, runs in case["probes"].items():
        if key.startswith("creep "):
            m = float(key.split()[1])
            c = max(r["creep_rate"] for r in runs)
            rows.append(f"{m:g}×: {np.degrees(c):.2g}°/s")
    return "; ".join(rows)


def transition_table(data: dict[str, Any]) -> list[str]:
    lines = [
        "| grasp | palm | control point | point model k_p,min [N/m] (realised shapes) | rolling "
        "model k_p,min [N/m], spin free | rolling, spin held (the scene's contact) [N/m] | "
        "measured k* [N/m] (bracket) | k*/point | k*/rolling (free; held) | rolling (spin held) "
        "within ±15 % | k* between held and free |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for key, c in data.get("transition", {}).items():
        g, palm, point = key.split("|")
        pb, pr, rb = c["point_bound"], c["point_bound_realised"], c["rolling_bound"]
        rl = c.get("rolling_locked_bound", float("nan"))
        if c["transition"] == "measured":
            k = c["k_star"]
            lo, hi = c["bracket"]
            meas = f"{_f(k)} ({_f(lo)}–{_f(hi)})"
            r1, r2 = _f(k / pb, 2), f"{_f(k / rb, 2)}; {_f(k / rl, 2)}"
            ok = "yes" if abs(k / rl - 1) <= 0.15 else "no"
            between = "yes" if min(rl, rb) <= k <= max(rl, rb) else "no"
        else:
            meas = c["transition"] + (f"; creep {_creep(c)}" if _creep(c) else "")
            r1 = r2 = ok = between = "–"
        lines.append(
            f"| {g} | {palm} | {point} | {_f(pb)} ({_f(pr)}) | {_f(rb)} | {_f(rl)} | {meas} | "
            f"{r1} | {r2} | {ok} | {between} |"
        )
    return lines


def transition_summary(data: dict[str, Any]) -> list[str]:
    """The closing counts of the lower-bound table, from the data."""
    cases = [c for c in data.get("transition", {}).values() if c["transition"] == "measured"]
    if not cases:
        return []
    pt = [c["k_star"] / c["point_bound"] for c in cases]
    ro = [c["k_star"] / c["rolling_bound"] for c in cases]
    lk = [c["k_star"] / c.get("rolling_locked_bound", float("nan")) for c in cases]
    n = len(cases)
    within = sum(abs(r - 1) <= 0.15 for r in ro)
    within_locked = sum(abs(r - 1) <= 0.15 for r in lk)
    between = sum(
        min(c["rolling_bound"], c["rolling_locked_bound"])
        <= c["k_star"]
        <= max(c["rolling_bound"], c["rolling_locked_bound"])
        for c in cases
        if "rolling_locked_bound" in c
    )
    outside = [
        key
        for key, c in data["transition"].items()
        if c["transition"] == "measured"
        and not (
            min(c["rolling_bound"], c.get("rolling_locked_bound", np.inf))
            <= c["k_star"]
            <= max(c["rolling_bound"], c.get("rolling_locked_bound", -np.inf))
        )
    ]
    by_point = {
        point: sum(
            abs(c["k_star"] / c.get("rolling_locked_bound", np.nan) - 1) <= 0.15
            for key, c in data["transition"].items()
            if c["transition"] == "measured" and key.endswith("|" + point)
        )
        for point in ("contact", "pad")
    }
    counts = {
        point: sum(
            c["transition"] == "measured" and key.endswith("|" + point)
            for key, c in data["transition"].items()
        )
        for point in ("contact", "pad")
    }
    before = data.get("transition_before_moment_fix", {})
    history = ""
    if before:
        pairs = [
            f"{key.replace('|', ' ')} {_f(v['k_star'])} → {_f(data['transition'][key]['k_star'])}"
            for key, v in before.items()
            if key in data["transition"] and data["transition"][key]["transition"] == "measured"
        ]
        history = (
            " Before the pad-centre law applied the planned forces at the contact points "
            "(HandController's arms: the moment a_i × f_i about the pad centre), the pad-centre "
            "grasps settled away from the plan by an offset growing as 1/k_p (max drift "
            f"{_force_only_drift(data)}) and k* measured the loss of "
            "that offset, not the stability of the plan: k* [N/m] then → now: "
            + "; ".join(pairs)
            + "."
        )
    return [
        f"Of {n} measured transitions: the rolling bound with the spin held — the scene's "
        f"contact, condim 4 with torsional friction — is within ±15 % of k* in {within_locked} "
        f"(pad-centre control {by_point['pad']} of {counts['pad']}, contact-point control "
        f"{by_point['contact']} of {counts['contact']}), the free-spin bound (a condim-3 "
        f"contact) in {within}; k* lies below the point bound in {sum(r <= 1 for r in pt)} (k*/point "
        f"{min(pt):.2g}–{max(pt):.2g}), below the free-spin rolling bound in "
        f"{sum(r <= 1 for r in ro)} (k*/rolling {min(ro):.2g}–{max(ro):.2g}) and above the "
        f"locked-spin bound in {sum(r >= 1 for r in lk)} (k*/locked {min(lk):.2g}–{max(lk):.2g}): "
        f"the two rolling bounds bracket k* in {between} of {n}"
        + (f" (not: {', '.join(k.replace('|', ' ') for k in outside)})" if outside else "")
        + ". The scene's contacts carry torsional friction (condim 4, γ = 5 mm, held by the "
        "no-slip iterations up to γ f_n), which the free-spin model leaves out and the locked "
        "model takes as rigid (Pads.spin_stiffness = 10⁴ N·m/rad, from the scene's description, "
        "not fitted to k*): where k* is bracketed the engine's spin is held, but not rigidly. "
        "Both are static linearisations with rigid pads and massless fingers; the scene's normal "
        "contacts are soft (solref 5 ms) and the fingers have inertia, which neither model has."
        + history,
    ]


def spin_table(data: dict[str, Any]) -> list[str]:
    """k* with the scene's torsional friction at the rolling model's two limits."""
    spin = data.get("spin", {})
    if not spin:
        return []
    lines = [
        "| grasp | palm | control point | γ [m] | pads' spin | rolling model k_p,min [N/m] | "
        "measured k* [N/m] (bracket) | k*/model | within ±15 % | k* at γ = 5 mm (main table) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    count: dict[str, list[int]] = {"free": [0, 0], "held": [0, 0]}
    ratios: dict[str, list[float]] = {"free": [], "held": []}
    order = {"free": 0, "held": 1}
    for key, c in sorted(spin.items(), key=lambda kv: order.get(kv[0].rsplit("|", 1)[1], 2)):
        g, palm, point, label = key.split("|")
        base = data.get("transition", {}).get(f"{g}|{palm}|{point}", {})
        ref = _f(base["k_star"]) if base.get("transition") == "measured" else "–"
        model = c["model_bound"]
        if c["transition"] == "measured":
            k = c["k_star"]
            lo, hi = c["bracket"]
            ok = abs(k / model - 1) <= 0.15
            count[label][0] += ok
            count[label][1] += 1
            ratios[label].append(k / model)
            meas, ratio, mark = (
                f"{_f(k)} ({_f(lo)}–{_f(hi)})",
                _f(k / model, 2),
                "yes" if ok else "no",
            )
        else:
            meas, ratio, mark = c["transition"], "–", "–"
        lines.append(
            f"| {g} | {palm} | {point} | {c['torsional_friction']:g} | {label} | {_f(model)} | "
            f"{meas} | {ratio} | {mark} | {ref} |"
        )

    def span(label: str) -> str:
        r = ratios[label]
        return f"k*/model {min(r):.2f}–{max(r):.2f}" if r else "none measured"

    lines += [
        "",
        f"Free spin (γ = 0): the rolling model's free-spin bound is within ±15 % of k* in "
        f"{count['free'][0]} of {count['free'][1]} ({span('free')}). Ten times MuJoCo's "
        f"torsional friction (γ = 5 cm): the held-spin bound in {count['held'][0]} of "
        f"{count['held'][1]} ({span('held')}); where it misses, k* stays near the free-spin "
        "bound: MuJoCo's torsion holds the spin less than the held model's rigid one (not for "
        "want of no-slip iterations: the table after this one). "
        "The scene's default γ = 5 mm lies between the two: the counts above; "
        "the same transitions over 300 s: the horizon table below.",
    ]
    before = data.get("spin_before_departs", {})
    if before:
        pairs = "; ".join(
            f"{k.replace('|', ' ')} {_f(v['k_star'])} → {_f(spin[k]['k_star'])}"
            for k, v in before.items()
            if k in spin and spin[k]["transition"] == "measured"
        )
        lines[-1] += (
            " A run also counts as unstable when the object turns more than 10° (or moves more "
            "than 5 mm) from its planned pose, before the kick included: below k* a grasp may "
            "roll away while settling and rest far from the plan, which the growth fit after "
            f"the kick does not see (k* [N/m] before this rule → with it: {pairs})."
        )
    return lines


def spin_sweep_table(data: dict[str, Any]) -> list[str]:
    """k* between the spin table's limits: γ at 2× and 4× MuJoCo's default, and more no-slip
    iterations at the default γ, beside k* at γ = 0, 5 mm and 5 cm."""
    sweep = data.get("spin_sweep", {})
    if not sweep:
        return []
    spin, main = data.get("spin", {}), data.get("transition", {})

    def k_at(case: dict[str, Any] | None) -> str:
        if not case:
            return "–"
        return _f(case["k_star"]) if case["transition"] == "measured" else case["transition"]

    lines = [
        "### Between the limits: the scene's γ and its no-slip iterations",
        "",
        "k* at contact-point control, palm up, with the scene's torsional friction γ, its "
        "no-slip iterations or its impratio (MuJoCo's friction-to-normal impedance ratio: "
        "stiffer friction rows as it grows) changed (`benchmarks/mujoco_proof.py --only "
        "spin_sweep`, the bisection of the spin table), beside k* at γ = 0, 5 mm (20 "
        "iterations, impratio 10: the main table) and 5 cm.",
        "",
        "| grasp | γ [m] | no-slip iterations | impratio | measured k* [N/m] (bracket) | k* at "
        "γ = 0 / 5 mm / 5 cm [N/m] | rolling, spin held / free [N/m] |",
        "|---|---|---|---|---|---|---|",
    ]
    rechecks = []
    for key, c in sorted(sweep.items(), key=lambda kc: (kc[0].split("|")[0], kc[0])):
        name, palm, point, _ = key.split("|")
        base = f"{name}|{palm}|{point}"
        if c["transition"] == "measured":
            lo, hi = c["bracket"]
            meas = f"{_f(c['k_star'])} ({_f(lo)}–{_f(hi)})"
        else:
            meas = c["transition"]
        if "recheck" in c:
            runs = c["recheck"]
            verdicts = [r["verdict"] for r in runs]
            meas += "†"
            rechecks.append(
                f"{name} at γ = {c['torsional_friction']:g} m: unstable at the top of the "
                f"bisection (1.2× the point bound, {_f(1.2 * c['point_bound'])} N/m) by the "
                "10 s growth fit, on a response of "
                f"{max(r['max_rotation_deg'] for r in c['probes']['1.2']):.2g}°; the same gain "
                f"over {c['recheck_horizon']:g} s: "
                + ", ".join(f"{verdicts.count(v)} {v}" for v in dict.fromkeys(verdicts))
                + f", at most {max(r['max_rotation_deg'] for r in runs):.2g}° and "
                f"{max(r['max_drift_mm'] for r in runs):.2g} mm"
            )
        limits = " / ".join(
            k_at(x) for x in (spin.get(f"{base}|free"), main.get(base), spin.get(f"{base}|held"))
        )
        lines.append(
            f"| {name} | {c['torsional_friction']:g} | {c['noslip_iterations']} | "
            f"{c['impratio']:g} | {meas} | "
            f"{limits} | {_f(c['rolling_locked_bound'])} / {_f(c['rolling_bound'])} |"
        )
    noslip = [c["k_star"] for c in sweep.values() if c["noslip_iterations"] != 20]
    box = main.get("box|up|contact", {}).get("k_star")
    text = ""
    if noslip and box:
        text += (
            f"More no-slip iterations leave the box's k* where it was ({_f(box)} N/m with 20, "
            f"{'–'.join(dict.fromkeys(_f(k) for k in noslip))} N/m with 100 and 400): the "
            "spin held loosely at γ = 5 mm is not an unconverged no-slip solve. "
        )
    text += (
        "Between γ = 0 and 5 cm k* does not move monotonically from the free-spin toward the "
        "held-spin bound: the ball's is near its held bound at every γ > 0 measured, the "
        "box's reaches its held bound only at 5 cm, the cylinder's stays within 10 % of its "
        "free-spin value throughout (the pads' "
        "torsion shares MuJoCo's elliptic condim-4 cone with the tangential force, "
        "√(|f_t|²/μ² + τ²/γ²) ≤ f_n, so γ changes how the cone is shared as well as how much "
        "spin it holds; no handctrl model has that cone)."
    )
    stiff = {
        k.split("|")[0]: c
        for k, c in sweep.items()
        if c["impratio"] == max(x["impratio"] for x in sweep.values()) and c["impratio"] > 10
    }
    if stiff:
        top = next(iter(stiff.values()))["impratio"]
        parts = []
        for name, c in stiff.items():
            base = main.get(f"{name}|up|contact", {})
            held = c["rolling_locked_bound"]
            parts.append(
                f"the {name} {_f(base.get('k_star', float('nan')))} → {_f(c['k_star'])} N/m "
                f"(k*/held {c['k_star'] / held:.2f})"
            )
        text += (
            f" Stiffer friction rows do move k* toward the held-spin bound: with impratio "
            f"{top:g} instead of 10, " + ", ".join(parts) + ". The creep of diagnostic 3 "
            "below is the regularised friction constraint yielding: as it stiffens the box's k* "
            "comes to within 10 % of its held-spin bound, the cylinder's moves a third of the "
            "way, the "
            "ball's not at all (its k* stays 1.7× its held bound, a miss the spin does not "
            "explain)."
        )
    if rechecks:
        text += (
            " † " + "; ".join(rechecks) + ": a false positive of the growth fit on a "
            "response too small to read (the criterion's weak point: a growth factor of e "
            "from a start of a tenth of a degree)."
        )
    return [*lines, "", text]


def stiff_table(data: dict[str, Any]) -> list[str]:
    """The main table's transitions with stiffer friction rows (impratio), beside the rolling
    model's held- and free-spin bounds."""
    stiff, main = data.get("stiff", {}), data.get("transition", {})
    if not stiff:
        return []
    imp = next(iter(stiff.values()))["impratio"]
    lines = [
        f"### Stiffer friction rows: the {len(stiff)} transitions at impratio {imp:g}",
        "",
        f"The main table's grasps, palms and control points with impratio {imp:g} instead of the "
        "scene's 10 (`benchmarks/mujoco_proof.py --only stiff`; γ = 5 mm, 20 no-slip "
        "iterations, the spin table's bisection): the engine's friction rows, torsion included, "
        "made stiffer, so that the pads' spin creeps less (diagnostic 3).",
        "",
        "| grasp | palm | control point | rolling, spin held / free [N/m] | k* at impratio 10 "
        f"[N/m] | k* at impratio {imp:g} [N/m] (bracket) | k*/held | within ±15 % of held |",
        "|---|---|---|---|---|---|---|---|",
    ]
    hits = {"contact": [0, 0], "pad": [0, 0]}
    before = 0
    ratios: list[float] = []
    closed: list[float] = []  # the share of the gap from k* (impratio 10) to the held bound closed
    by_grasp: dict[str, list[float]] = {}
    for key, c in stiff.items():
        name, palm, point = key.split("|")
        held, free = c["rolling_locked_bound"], c["rolling_bound"]
        base = main.get(key, {})
        if c["transition"] == "measured":
            lo, hi = c["bracket"]
            r = c["k_star"] / held
            ok = abs(r - 1) <= 0.15
            hits[point][0] += ok
            hits[point][1] += 1
            ratios.append(r)
            by_grasp.setdefault(name, []).append(r)
            meas, ratio, mark = (
                f"{_f(c['k_star'])} ({_f(lo)}–{_f(hi)})",
                f"{r:.2f}",
                "yes" if ok else "no",
            )
        else:
            meas, ratio, mark = c["transition"], "–", "–"
        if base.get("transition") == "measured":
            before += abs(base["k_star"] / held - 1) <= 0.15
            if c["transition"] == "measured" and base["k_star"] != held:
                closed.append((base["k_star"] - c["k_star"]) / (base["k_star"] - held))
        lines.append(
            f"| {name} | {palm} | {point} | {_f(held)} / {_f(free)} | "
            f"{_f(base.get('k_star', float('nan')))} | {meas} | {ratio} | {mark} |"
        )
    total = hits["contact"][1] + hits["pad"][1]
    within = hits["contact"][0] + hits["pad"][0]
    lines += [
        "",
        f"With impratio {imp:g} the held-spin rolling bound is within ±15 % of k* in {within} of "
        f"{total} (contact-point control {hits['contact'][0]} of {hits['contact'][1]}, "
        f"pad-centre control {hits['pad'][0]} of {hits['pad'][1]}; k*/held "
        f"{min(ratios):.2f}–{max(ratios):.2f}), against {before} of {len(stiff)} with the "
        f"scene's impratio 10; k* moves toward the held bound in {sum(x > 0 for x in closed)} "
        f"of {len(closed)} and closes a median {np.median(closed):.0%} of the gap. By grasp, "
        "k*/held: "
        + "; ".join(
            f"{g} {min(v):.2f}–{max(v):.2f} ({sum(abs(x - 1) <= 0.15 for x in v)} of {len(v)} "
            "within)"
            for g, v in by_grasp.items()
        )
        + ": where k* stays well above the held bound with the stiffer rows, the miss is not "
        "the spin's creep alone (the static model also leaves out the fingers' inertia and the "
        "soft normal contacts). This is a diagnostic of what the held model misses, not the "
        "proof's scene: the proof's numbers stay those of the main table.",
    ]
    return lines


def horizon_table(data: dict[str, Any]) -> list[str]:
    """The 10 s transitions checked over 300 s on both sides of k* (MuJoCo's default γ).

    Over 300 s the growth fit of the 10 s criterion reads a slow wander of a degree as growth
    (e(end)/e(start) of a tiny start), so a 300 s run is read by the pose alone: lost when the
    object drops or leaves the planned pose by DEPART_ROTATION or DEPART_DRIFT, held otherwise.
    """
    from handctrl.sim.mujoco.response import DEPART_DRIFT, DEPART_ROTATION

    runs = data.get("horizon", {})
    if not runs:
        return []

    def turn(c: dict[str, Any]) -> float:
        return max(r["max_rotation_deg"] for r in c["runs"])

    def drift(c: dict[str, Any]) -> float:
        return max(r["max_drift_mm"] for r in c["runs"])

    def lost(c: dict[str, Any]) -> bool:
        return (
            any(r["verdict"] == "drops" for r in c["runs"])
            or turn(c) > math.degrees(DEPART_ROTATION)
            or drift(c) > DEPART_DRIFT * 1e3
        )

    lines = [
        "### The horizon: the 10 s transitions over 300 s",
        "",
        "MuJoCo's default γ = 5 mm, the six kicks of the main table, each run 300 s instead of "
        "10 s (`benchmarks/mujoco_proof.py --only horizon`). Read by the pose: lost when the "
        f"object drops or leaves its planned pose by {math.degrees(DEPART_ROTATION):.0f}° or "
        f"{DEPART_DRIFT * 1e3:g} mm (the criterion's 'departs'); the 10 s growth fit's verdicts "
        "beside it (over 300 s it reads a slow wander of a degree from a tiny start as growth).",
        "",
        "| grasp | palm | control point | k_p [N/m] | 10 s k* [N/m] | k_p / k* | rolling, "
        "spin held / free [N/m] | over 300 s | max turn [°] / drift [mm] | the growth fit's "
        "verdicts (six kicks), largest σ [1/s] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    agree = 0
    for key, c in sorted(runs.items(), key=lambda kc: (kc[0].rsplit("|", 1)[0], kc[1]["kp"])):
        name, palm, point, _ = key.split("|")
        verdicts = [r["verdict"] for r in c["runs"]]
        agree += lost(c) != (c["kp"] > c["k_star"])
        counts = ", ".join(f"{verdicts.count(v)} {v}" for v in dict.fromkeys(verdicts))
        lines.append(
            f"| {name} | {palm} | {point} | {_f(c['kp'])} | {_f(c['k_star'])} | "
            f"{c['kp'] / c['k_star']:.2f} | {_f(c['rolling_locked_bound'])} / "
            f"{_f(c['rolling_bound'])} | {'lost' if lost(c) else 'held'} | "
            f"{turn(c):.3g} / {drift(c):.3g} | {counts}; "
            f"{max(r['sigma'] for r in c['runs']):.2g} |"
        )
    text = (
        f"In {agree} of {len(runs)} the 300 s runs fall on the side of k* where the 10 s "
        "bisection put them."
    )
    groups: dict[str, list[dict[str, Any]]] = {}
    for k, c in runs.items():
        groups.setdefault(k.rsplit("|", 1)[0], []).append(c)
    for g, cs in groups.items():
        cs = sorted(cs, key=lambda c: c["kp"])
        below = [c["kp"] for c in cs if lost(c)]
        above = [c["kp"] for c in cs if not lost(c) and (not below or c["kp"] > max(below))]
        held = [c for c in cs if not lost(c)]
        part = f" {g.replace('|', ' ')}: "
        if below and above:
            part += f"over 300 s the transition lies in {_f(max(below))}–{_f(min(above))} N/m"
        elif above:
            part += f"held over 300 s from {_f(min(above))} N/m"
        else:
            part += f"lost over 300 s up to {_f(max(below))} N/m"
        part += (
            f" (10 s k* {_f(cs[0]['k_star'])}, rolling bound with the spin held "
            f"{_f(cs[0]['rolling_locked_bound'])}, free {_f(cs[0]['rolling_bound'])})"
        )
        if held:
            lo, hi = f"{min(map(turn, held)):.2g}", f"{max(map(turn, held)):.2g}"
            part += f"; held runs turn {lo if lo == hi else lo + '–' + hi}° over 300 s"
        text += part + "."
    lines += ["", text]
    return lines


def slip_table(data: dict[str, Any]) -> list[str]:
    old = data.get("slip_force_only_law", {})
    lines = [
        "| grasp | control point | static upper (point model) [N/m] | measured onset, pinned "
        "[N/m] (/ static) | rolling model before: object translation, planned forces [N/m] "
        "(measured / model) | rolling model now: target step, settled forces [N/m] (measured / "
        "model) | now, any step direction: gain_bounds(upper_bound='pinned') [N/m] | "
        "force-only law (before ImpedancePlan.arms): measured onset [N/m] / model with "
        "law_moments = 0 [N/m] (ratio) | "
        "dynamic upper [N/m] | measured crossing, free [N/m] (ratio to dynamic) | free slide "
        "over 0.5 s [mm] at k_p/static = 0.5, 1, 1.5, 2, 3, 4, 6 | predicted cone use |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for key, s in data.get("slip", {}).items():
        g, _, point = key.split("|")
        st, on, dy, cr = (
            s["static_upper"],
            s["pinned_onset"],
            s["dynamic_upper"],
            s["free_crossing"],
        )
        slides = ", ".join(_f(r["max_slide_mm"], 2) for r in s["free_runs"])
        cones = ", ".join(_f(r["predicted_max_cone"], 2) for r in s["free_runs"])
        top = max(r["multiplier"] for r in s["free_runs"])
        if np.isfinite(cr) and cr > 0:
            cross = f"{_f(cr)} ({_f(cr / dy, 2) if np.isfinite(dy) else '–'})"
        else:
            cross = f"none up to {top:g}× static"
        ro = s.get("rolling_pinned_onset", float("nan"))
        rt = s.get("rolling_translation_onset", float("nan"))
        rw = s.get("rolling_pinned_worst", float("nan"))
        rf = s.get("rolling_pinned_force_only", float("nan"))
        of = old.get(key, {}).get("pinned_onset", float("nan"))
        lines.append(
            f"| {g} | {point} | {_f(st)} | {_f(on)} ({_f(on / st, 3)}) | {_f(rt)} "
            f"({_f(on / rt, 3)}) | {_f(ro)} ({_f(on / ro, 3)}) | {_f(rw)} | {_f(of)} / {_f(rf)} "
            f"({_f(of / rf, 3)}) | {_f(dy)} | {cross} | {slides} | {cones} |"
        )
    return lines


def _ratios(slip: dict[str, Any]) -> str:
    """The span of the measured free crossings over the dynamic bound, where there is one."""
    r = [
        s["free_crossing"] / s["dynamic_upper"]
        for s in slip.values()
        if np.isfinite(s["free_crossing"]) and s["free_crossing"] > 0
    ]
    return f"{min(r):.2g}–{max(r):.2g}" if r else "–"


def slip_note(data: dict[str, Any]) -> list[str]:
    """The pinned onset's before → after summary and what the free-object column still lacks."""
    slip = data.get("slip", {})
    old = data.get("slip_force_only_law", {})
    if not slip:
        return []

    def span(key: str, point: str, src: dict[str, Any] | None = None) -> str:
        r = [
            (src[k]["pinned_onset"] if src else s["pinned_onset"]) / s[key]
            for k, s in slip.items()
            if k.endswith(point) and key in s and (src is None or k in src)
        ]
        return f"{min(r):.3g}–{max(r):.3g}" if r else "–"

    return [
        "",
        "Measured / model, pinned onset. The measurements of session 17 were taken with the "
        "pad-centre law as it was then, a force alone at the pad centre: "
        f"{span('static_upper', 'pad', old)} × the point bound and "
        f"{span('rolling_translation_onset', 'pad', old)} × the rolling model of then; the "
        "rolling model now (the target step from the forces that law settles to, "
        "`law_moments = 0`) gives "
        f"**{span('rolling_pinned_force_only', 'pad', old)}**. Since ImpedancePlan.arms (main, "
        "session 18) the law applies the planned forces at the contact points; re-measured "
        f"with it the pad-centre onset is {span('static_upper', 'pad')} × the point bound, "
        f"{span('rolling_translation_onset', 'pad')} × the object-translation reading and "
        f"**{span('rolling_pinned_onset', 'pad')}** × the rolling model now (settled forces = "
        "the planned ones). Contact-point control: "
        f"{span('static_upper', 'contact')} × the point bound, "
        f"{span('rolling_translation_onset', 'contact')} × the reading of then → "
        f"**{span('rolling_pinned_onset', 'contact')}** now (the step's rates there are the "
        "point model's; the 1.5–2.3 % left is the engine's: its cone use at the onset reads "
        "0.998–0.9999, the slide threshold 0.05 mm in 0.5 s, the contact's softness). The bound "
        "compared is `handctrl.gains.rolling_bounds.pinned_step_limits(model, d, −u)` on the "
        "rolling model of `gain_bounds(contact_model='rolling')` (spin free, the controller's "
        "fingertip stiffness): the object held, every target stepped by −d u (d = 1 mm, u the "
        "point model's worst direction, as in the experiment); over every step direction "
        "|δ| <= d it is what `gain_bounds(..., contact_model='rolling', upper_bound='pinned')` "
        "reports as `upper`. What the earlier model missed, from first principles (and found by "
        "diagnostic 1 below): (i) a target step is not the object moving the other way — it "
        "loads each finger by the wrench (k_p δ, 0) at its control point, with the object "
        "held, without dragging the finger's joints through its posture term and rigid "
        "directions; the four-joint finger carries the wrench's moment about the contact in its "
        "two rigid directions, whose reactions change the contact force, and its one free pad "
        "rotation rolls to balance the rest (handctrl.gains.rolling, step 10, "
        "`wrench_response`); (ii) with a force-only law the moment a_i × f_i = −r n_i × f_i of "
        "the planned tangential force about the pad centre, which the model's nominal state "
        "takes as applied, is not: the same response shifts the forces before any step "
        "(`RollingGrasp.settled_forces`). Parameters: the hand's pad radius, kinematics and "
        "joint gains, the object's curvature; nothing fitted to the onset.",
        "",
        "Free object with the scene's default γ = 5 mm (the table's last columns): the dynamic "
        "bound there is the first-order cone use of `dynamic_cone_use` (apparent inertia Λ_i, "
        "critical damping); the measured slides stay below 0.05 mm up to 6× static for box and "
        "cylinder while the model's cone use passes 1 at 3–4×, and the balls' crossings are "
        f"{_ratios(slip)} × the dynamic bound: with torsional friction the ±25 % acceptance of "
        "the free-object slide is not met (diagnostic 2 below shows why: a spin-coupled slide "
        "no handctrl model has). With the pads' spin free (γ = 0), the scene the slide model "
        "addresses, the predicted slide and the threshold-defined bound `slide_bound` stand "
        'beside the measured ones in the table "the slide against k_p" below.',
    ]


def diagnostic_tables(diag: dict[str, Any]) -> list[str]:
    """The tables of benchmarks/mujoco_proof_diagnostic.py (module doc there)."""
    if not diag:
        return []
    lines = [
        "",
        "### Diagnostic 1: the pinned grasp's settled forces, pad-centre control",
        "",
        "Before any step, k_p = the static bound; per contact f_n / |f_t| [N] (MuJoCo: its "
        "contact frame, all four constraint rows; `python -m benchmarks.mujoco_proof_diagnostic`). "
        "The controller's law (its arms' moments) settles to the planned forces; the force-only "
        "law it had before ImpedancePlan.arms settles where the rolling model's `settled_forces` "
        "(zero moments) says, to within the scene's torsional friction.",
        "",
        "| grasp | contact | planned | MuJoCo, the law with its moments | force-only law: "
        "rolling model (`settled_forces`, zero moments) | force-only law: MuJoCo, free spin "
        "(γ = 0) | force-only law: MuJoCo, the scene (γ = 5 mm) | its torsion / (γ f_n) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    gamma = float(diag.get("gamma", 0.005))
    for name, e in diag.get("settled", {}).items():
        for i in range(len(e["planned"]["fn"])):
            cells = [
                f"{_f(e[k]['fn'][i], 3)} / {_f(e[k]['ft'][i], 3)}"
                for k in (
                    "planned", "mujoco", "model_force_only", "mujoco_force_only_free_spin",
                    "mujoco_force_only",
                )
            ]  # fmt: skip
            r = e["mujoco_force_only"]
            use = abs(r["tau"][i]) / (gamma * r["fn"][i])
            lines.append(f"| {name} | {i} | " + " | ".join(cells) + f" | {_f(use, 2)} |")
    lines += [
        "",
        "### Diagnostic 2: the free object after the 1 mm step, spin and slide per contact",
        "",
        "Per contact (0–3): the pad's spin slide on the object over 0.5 s [mrad] and its "
        "translational slide [µm] (each less the run without the step), beside the kinematic "
        "spin n_iᵀ J_ω,i J_c,i⁺ δ [mrad] a four-joint finger gives its pad when its control point "
        "follows the step (compare magnitudes: the two signs are opposite throughout, MuJoCo's row "
        "measuring the other body's spin); and the "
        "combined cone use √(|f_t|²/μ² + τ²/γ²)/f_n of MuJoCo's condim-4 contact at the first "
        "tick after the step.",
        "",
        "| grasp | control point | kinematic spin [mrad] | k_p/static | spin slide [mrad] | "
        "slide [µm] | combined cone use, first tick |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, e in diag.get("free", {}).items():
        g, point = key.split("|")
        kin = ", ".join(_f(1e3 * x, 2) for x in e["kinematic_spin"])
        for r in e["runs"]:
            spin = ", ".join(_f(1e3 * x, 2) for x in r["spin_slide"])
            slide = ", ".join(_f(1e3 * x, 2) for x in r["slide_mm"])
            comb = ", ".join(_f(x, 2) for x in r["first_tick_combined_use"])
            lines.append(
                f"| {g} | {point} | {kin} | {r['multiplier']:g} | {spin} | {slide} | {comb} |"
            )
    lines += [
        "",
        "What the free slide is: already at 0.5× the static bound the combined cone of the "
        "index and ring contacts (0, 2) is saturated at the first tick after the step, their "
        "pads slide in **spin** on the object by about the kinematic spin (at 6×, contacts 0 "
        "and 2: the balls 5.5–12.8 mrad against the kinematic 6.9–11.9 mrad; box and cylinder "
        "1.3–8.9 mrad against 2.4–5.5 mrad, not contact by contact: the object turns too), and "
        "the translational slide rides on it (on the elliptic "
        "cone the slip is along the cone's normal, v_t/ω_n = γ²|f_t|/(μ²|τ|), which grows as "
        "the tangential force takes more of the cone: the slide grows with k_p). The thumb "
        "(contact 3, the largest normal force) does not slide. So the measured free slide is a "
        "torsion-coupled slide of MuJoCo's condim-4 contacts driven by the four-joint fingers' "
        "spin, not a translational cone exit: the dynamic bound (translational cone, glued "
        "contacts, free spin) is not a prediction of it, and no model in handctrl has the pads' "
        "spin with the combined cone. A prediction of the same quantity needs the pads' spin "
        "coordinate with the elliptic cone (γ = 5 mm, the scene's), the finger's spin–translation "
        "coupling (the kinematic spin above) and the transient of the free object; not done "
        "here.",
    ]
    return lines + _kicked_table(diag.get("kicked", {}))


def _kicked_table(kicked: dict[str, Any]) -> list[str]:
    """Diagnostic 3: the pads' torsion and spin after the lower-bound experiment's kicks."""
    if not kicked:
        return []
    lines = [
        "",
        "### Diagnostic 3: the pads' spin after a kick (the lower bound's runs, γ = 5 mm)",
        "",
        "Palm up, contact-point control, the six kicks of the lower-bound table, 10 s, at 0.85× "
        "and 1.15× the measured k*. Per contact (0–3, the thumb last): the largest torsion use "
        "after the kick |τ| / (γ √(f_n² − |f_t|²/μ²)) (1: MuJoCo's elliptic condim-4 cone "
        "saturated by the torsion) and the share of ticks above 0.98; the pad's spin slip on the "
        "object in the 0.2 s after the kick; its net spin from 1 s after the kick to the end "
        "[mrad]; and the mean torsion use over that window.",
        "",
        "| grasp | impratio | k_p / k* | kick | largest use | ticks above 0.98 [%] | slip in "
        "0.2 s [mrad] | net spin, 2–10 s [mrad] | mean use, 2–10 s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    fingers: list[tuple[str, list[float]]] = []
    thumb, shares, uses = [], [], []
    creep: dict[tuple[str, str, str], list[float]] = {}  # (grasp, impratio, k_p/k*) → creep
    for key, c in kicked.items():
        name, m, kick, *variant = key.split("|")
        imp = variant[0].split()[1] if variant else "10"
        creep.setdefault((name, imp, m), []).extend(abs(x) for x in c["late_creep_mrad"][:-1])

        def cells(xs: list[float], scale: float = 1.0, digits: int = 2) -> str:
            return ", ".join(_f(scale * x, digits) for x in xs)

        lines.append(
            f"| {name} | {imp} | {m} | {kick} | {cells(c['max_use'])} | "
            f"{cells(c['saturated_share'], 100.0)} | {cells(c['kick_slip_mrad'])} | "
            f"{cells(c['late_creep_mrad'])} | {cells(c['late_mean_use'])} |"
        )
        if variant:
            continue
        fingers.append((m, [abs(x) for x in c["late_creep_mrad"][:-1]]))
        thumb.append(abs(c["late_creep_mrad"][-1]))
        shares.append(max(c["saturated_share"]))
        uses += c["late_mean_use"]
    groups: dict[str, list[float]] = {}
    for m, v in fingers:
        groups.setdefault(m, []).extend(v)
    lines += [
        "",
        f"The torsion saturates the cone only around the kick (at most {100 * max(shares):.2g} % "
        "of the ticks after it), where the pads slip in spin by about a milliradian; from 1 s "
        f"after the kick on the torsion uses {min(uses):.2g}–{max(uses):.2g} of the cone on "
        "average, and yet the three fingers' pads keep turning on the object over 8 s: "
        + "; ".join(
            f"at {m}× k* a median {np.median(v):.2g} mrad (largest {max(v):.2g})"
            for m, v in groups.items()
        )
        + f", while the thumb's (the largest normal force) turns at most {max(thumb):.2g} mrad. "
        "MuJoCo's condim-4 torsion holds the spin against fast motion and lets it creep under "
        "a torsion well inside the cone"
        + "".join(
            f" (the {name}'s fingers with impratio {imp} instead of 10: "
            + "; ".join(
                f"at {m}× k* a median {np.median(creep[(name, '10', m)]):.2g} → "
                f"{np.median(v):.2g} mrad"
                for (g, i, m), v in creep.items()
                if (g, i) == (name, imp)
            )
            + "; its k* moves toward the held bound, the γ sweep above)"
            for name, imp in dict.fromkeys((g, i) for g, i, _ in creep if i != "10")
        )
        + ": neither the held-spin model's rigid spin nor the "
        "free-spin model's, but a slow yield whose effect grows with the horizon (the horizon "
        "table: the box's transition reaches its free-spin bound over 300 s). More no-slip "
        "iterations do not stop it (the γ sweep above). A model of it needs the engine's "
        "regularised torsion and the object's dynamics, which the static rolling model has not.",
    ]
    return lines


def free_spin_slip_table(data: dict[str, Any]) -> list[str]:
    """The free object with the pads' spin free: the cone-exit onset against the dynamic bound."""
    rows = data.get("slip_free_spin", {})
    if not rows:
        return []
    lines = [
        "| grasp | control point | static upper [N/m] | dynamic upper [N/m] | measured cone exit, "
        "free [N/m] (bracket) | measured / dynamic | within ±25 % | cone use at k_p/static = "
        "0.5, 1, 2, 3, 4, 6: measured (predicted) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    ok = total = 0
    for key, c in rows.items():
        g, _, point = key.split("|")
        onset, dyn = c["cone_exit_onset"], c["dynamic_upper"]
        lo, hi = c["bracket"]
        if np.isfinite(onset):
            r = onset / dyn
            hit = abs(r - 1) <= 0.25
            ok, total = ok + hit, total + 1
            meas, ratio, mark = f"{_f(onset)} ({_f(lo)}–{_f(hi)})", _f(r, 3), "yes" if hit else "no"
        else:
            meas, ratio, mark = f"none up to {_f(hi)}", "–", "–"
        cones = ", ".join(
            f"{_f(x['max_cone'], 3)} ({_f(x['predicted_max_cone'], 2)})" for x in c["grid"]
        )
        lines.append(
            f"| {g} | {point} | {_f(c['static_upper'])} | {_f(dyn)} | {meas} | {ratio} | {mark} "
            f"| {cones} |"
        )
    lines += [
        "",
        f"With the pads' spin free (γ = 0) MuJoCo's cone is the translational one the dynamic bound "
        f"models, and the gain at which the 1 mm step first drives a contact onto its cone "
        f"(|f_t| ≥ {0.999:g} μ f_n) is within ±25 % of the dynamic upper bound in {ok} of {total}; "
        "below the exit the measured cone use follows the prediction. With the scene's default "
        "γ = 5 mm the spin shares the cone and slides first (the table above).",
    ]
    return lines


def free_slide_table(data: dict[str, Any]) -> list[str]:
    """The free object at γ = 0: the measured slide against k_p beside handctrl.sim.free_slide's
    prediction, and the measured threshold crossings against handctrl.sim.slide_bound."""
    rows = data.get("slip_free_slide", {})
    if not rows:
        return []
    first = next(iter(rows.values()))
    grid = ", ".join(f"{r['multiplier']:g}" for r in first["grid"])
    thresholds = list(first["thresholds"])
    head = (
        "| grasp | control point | static upper [N/m] | first-order dynamic upper (cone use "
        "= 1) [N/m] | measured cone exit [N/m] | slide over 0.5 s [µm] at k_p/static = "
        f"{grid}: measured / predicted |"
    )
    sep = "|---|---|---|---|---|---|"
    for t in thresholds:
        mm = first["thresholds"][t]["threshold_mm"]
        head += (
            f" {mm * 1e3:g} µm: measured crossing [N/m] (bracket) | slide_bound [N/m] | "
            "measured / bound | within ±25 % |"
        )
        sep += "---|---|---|---|"
    lines = [head, sep]
    spin = data.get("slip_free_spin", {})
    hits: dict[tuple[str, str], list[float]] = {}
    grid_ratio: dict[str, list[float]] = {}
    stuck: list[float] = []  # the measured slide where the model sticks throughout [µm]
    unresolved: list[str] = []
    for key, c in rows.items():
        g, _, point = key.split("|")
        exit_ = spin.get(key, {}).get("cone_exit_onset", float("nan"))
        cells = []
        for r in c["grid"]:
            meas, pred = r["max_slide_mm"] * 1e3, r["predicted_max_slide_mm"] * 1e3
            mark = "†" if any(r["predicted_separated"]) else ""
            cells.append(f"{_f(meas, 2)} / {_f(pred, 2)}{mark}")
            if meas >= 5.0 and not mark:
                grid_ratio.setdefault(point, []).append(pred / meas)
            if pred == 0.0:
                stuck.append(meas)
            if r["predicted_unresolved"]:
                unresolved.append(f"{g} {point} {r['multiplier']:g}×")
        line = (
            f"| {g} | {point} | {_f(c['static_upper'])} | {_f(c['dynamic_upper'])} | "
            f"{_f(exit_)} | {'; '.join(cells)} |"
        )
        for t in thresholds:
            x = c["thresholds"][t]
            meas, pred = x["measured_crossing"], x["predicted_bound"]
            lo, hi = x["bracket"]
            ok = np.isfinite(meas) and np.isfinite(pred)
            r = meas / pred if ok else float("nan")
            hits.setdefault((t, point), []).append(r)
            line += (
                f" {_f(meas, 4)} ({_f(lo, 4)}–{_f(hi, 4)}) |"
                if np.isfinite(meas)
                else f" none up to {_f(hi)} |"
            )
            line += f" {_f(pred)} | {_f(r, 3)} | {('yes' if abs(r - 1) <= 0.25 else 'no') if ok else '–'} |"
        lines.append(line)

    def count(t: str, points: tuple[str, ...]) -> str:
        r = [x for p in points for x in hits.get((t, p), [])]
        ok = sum(bool(np.isfinite(x) and abs(x - 1.0) <= 0.25) for x in r)
        fin = [x for x in r if np.isfinite(x)]
        span = f"{min(fin):.3g}–{max(fin):.3g}" if fin else "–"
        return f"{ok} of {len(r)} ({span})"

    notes = [
        f"at {first['thresholds'][t]['threshold_mm'] * 1e3:g} µm in "
        f"{count(t, ('contact', 'pad'))} — contact-point control {count(t, ('contact',))}, "
        f"pad-centre control {count(t, ('pad',))}"
        for t in thresholds
    ]

    def span(v: list[float], digits: int = 2) -> str:
        return f"{min(v):.{digits}g}–{max(v):.{digits}g}" if v else "–"

    pad_bound = [1.0 / x for t in thresholds for x in hits.get((t, "pad"), []) if x > 0]
    lines += [
        "",
        "The scene the model addresses: the pads' spin free (γ = 0, no torsional friction), so "
        "MuJoCo's cone is the translational cone of `handctrl.sim.free_slide`: the free object; "
        "each finger as its apparent inertia Λ_i = (J_i M⁻¹ J_iᵀ)⁻¹ at the control point (the "
        "dynamic bound's, the same Λ) on the controller's spring k_p and damping k_v (the "
        "selector's, as in the runs) toward its stepped target; rigid stick–slip Coulomb "
        "contacts; Moreau time stepping at 0.1 ms; nothing fitted to the measured slides. "
        "Measured: the slide of each pad over 0.5 s after the 1 mm step, less the run without "
        "the step, the largest over the pads (`step_run`); the crossing by geometric bisection "
        "(7 steps) between the grid's last gain below and first above the threshold. The "
        "dynamic bound defined by a slide threshold is `handctrl.sim.slide_bound`, the least "
        "k_p at which the predicted slide exceeds it. Thresholds: 50 µm (the library's slip "
        "threshold `SLIDE_THRESHOLD`, the pinned onset's) and 10 µm (above the engine's "
        f"slide where the model sticks, {span(stuck)} µm). The bound is within ±25 % of the "
        f"measured crossing {'; '.join(notes)}. Predicted / measured slide on the grid where "
        "the measured one is ≥ 5 µm and no contact of the model separates: contact-point "
        f"control {span(grid_ratio.get('contact', []))}, pad-centre control "
        f"{span(grid_ratio.get('pad', []))}. What the model misses: (i) where the rigid model "
        f"sticks MuJoCo's soft friction still slides {span(stuck)} µm, so the slide's onset is "
        "no threshold of a few µm; (ii) pad-centre control: the law leaves the pad free to "
        "roll about the pad centre, which moves the contact point relative to the spring's "
        "point; Λ at the pad centre takes them as one point, predicts less slide than "
        f"measured and a bound {span(pad_bound, 3)} × the measured crossing; the finger seen "
        "at both points (J M⁻¹ Jᵀ, J = [J_pad; J_contact]) needs the law's null-space posture "
        "term as well, without which the contact slides along the unrestrained roll with no "
        "restoring force (not offered); (iii) † a contact of the model loses its normal force "
        "in the window (rigid contacts: the scene's are soft, solref 5 ms, and keep their load; "
        "the model's slide there falls behind the measured one and need not grow with k_p)"
        + (
            f"; steps whose modes the model left unresolved: {', '.join(unresolved)}"
            if unresolved
            else ""
        )
        + ". The γ = 5 mm rows of the slip table above (the scene's default contact) are "
        "unchanged: there the spin shares the cone and slides first, which this model does "
        "not have.",
    ]
    return lines


def robust_table(data: dict[str, Any]) -> list[str]:
    rob = data.get("robust", {})
    cols = sorted({"|".join(k.split("|")[:3]) for k in rob})
    variants: list[str] = []
    for k in rob:
        v = k.split("|")[3]
        if v not in variants:
            variants.append(v)
    lines = [
        "| variant | " + " | ".join(c.replace("|", " ") for c in cols) + " |",
        "|---|" + "---|" * len(cols),
    ]

    def cell(r: dict[str, Any] | None) -> str:
        if r is None:
            return ""
        if r["held"]:
            return f"held {_f(r['max_drift_mm'], 2)} / {_f(r['max_slide_mm'], 2)}"
        return f"**drops** at {_f(r['drop_time'], 2)} s"

    for v in variants:
        cells = [cell(rob.get(f"{c}|{v}")) for c in cols]
        lines.append(f"| {v} | " + " | ".join(cells) + " |")
    before = data.get("robust_force_only_law", {})
    base = next(iter(variants), None)
    if before and base is not None:
        cells = [cell(before.get(f"{c}|{base}")) for c in cols]
        lines.append(
            "| baseline with the force-only pad-centre law (before ImpedancePlan.arms) | "
            + " | ".join(cells)
            + " |"
        )
    return lines


def _force_only_drift(data: dict[str, Any]) -> str:
    """The pad-centre baseline drift [mm] with the force-only law and with the moments."""
    before = data.get("robust_force_only_law", {})
    now = data.get("robust", {})
    keys = [k for k in before if k.endswith("|baseline (noslip 20, impratio 10, solref 0.005)")]
    if not keys or not all(k in now for k in keys):
        return ""
    old = [before[k]["max_drift_mm"] for k in keys]
    new = [now[k]["max_drift_mm"] for k in keys]
    return (
        f"{_f(min(old), 2)}–{_f(max(old), 2)} mm at the plans' selected gains, "
        f"{_f(min(new), 2)}–{_f(max(new), 2)} mm with the moments (the robustness table)"
    )


def figure(data: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 5))
    for key, c in data.get("transition", {}).items():
        if c["transition"] != "measured":
            continue
        point = key.split("|")[2]
        mk = "o" if point == "contact" else "s"
        a.plot(c["point_bound"], c["k_star"], mk, color="tab:blue", mfc="none")
        a.plot(c["rolling_bound"], c["k_star"], mk, color="tab:red")
        if "rolling_locked_bound" in c:
            a.plot(c["rolling_locked_bound"], c["k_star"], mk, color="tab:green")
            a.plot(
                [c["rolling_locked_bound"], c["rolling_bound"]],
                [c["k_star"]] * 2,
                "-",
                color="0.6",
                lw=0.8,
            )
    lim = np.array([1.0, 200.0])
    a.plot(lim, lim, "k-", lw=0.8)
    a.fill_between(lim, 0.85 * lim, 1.15 * lim, color="0.85")
    a.set(
        xscale="log",
        yscale="log",
        xlabel="predicted lower bound [N/m]",
        ylabel="measured k* [N/m]",
        title="k*: point (open blue), rolling spin free (red) and locked (green);\n"
        "circles: contact point, squares: pad centre",
    )
    for key, s in data.get("slip", {}).items():
        runs = s["free_runs"]
        kp = [r["kp"] / s["static_upper"] for r in runs]
        (line,) = b.plot(kp, [r["max_slide_mm"] for r in runs], "o-", label=key.replace("|", " "))
        if np.isfinite(s["dynamic_upper"]):
            b.axvline(s["dynamic_upper"] / s["static_upper"], color=line.get_color(), ls=":")
        b.plot(
            s["pinned_onset"] / s["static_upper"],
            s["threshold_mm"],
            "x",
            color=line.get_color(),
            ms=10,
        )
    b.axhline(0.05, color="k", lw=0.8)
    b.set(
        xscale="log",
        yscale="log",
        xlabel="k_p / static upper bound",
        ylabel="slide over 0.5 s after a 1 mm step [mm]",
        title="free object: slide vs k_p (dotted: dynamic bound);\nx: pinned onset",
    )
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> int:
    data = _load("mujoco_proof.json", "mujoco_proof_slip.json")
    md = [
        "# The MuJoCo proof of the gain window (issue 14)",
        "",
        "Generated by `python -m benchmarks.mujoco_proof_report` from the JSON of "
        "`benchmarks/mujoco_proof.py` (Allegro hand, mujoco 4.0.1, friction contacts only: "
        "elliptic cones, condim 4, μ = 1, impratio 10, 20 no-slip iterations, solref 0.005 s; "
        f"rolling model: {data.get('rolling_source', '?')}).",
        "",
        "## Lower bound: measured k* against the point and the rolling model",
        "",
        *transition_table(data),
        "",
        *transition_summary(data),
        "",
        "## The pads' spin: the scene's torsional friction at the model's two limits",
        "",
        *spin_table(data),
        "",
        *spin_sweep_table(data),
        "",
        *stiff_table(data),
        "",
        *horizon_table(data),
        "",
        "## Upper bound: slip onset after a 1 mm target step along the worst direction",
        "",
        *slip_table(data),
        "",
        "### The free object with the pads' spin free (γ = 0): the cone exit",
        "",
        *free_spin_slip_table(data),
        *slip_note(data),
        "",
        "### The free object with the pads' spin free (γ = 0): the slide against k_p",
        "",
        *free_slide_table(data),
        *diagnostic_tables(_load("mujoco_proof_diagnostic.json")),
        "",
        "## Robustness: the plan's selected gain, 10 s, a rotational kick at 1 s",
        "",
        "Cells: held, max drift [mm] / max slide of a pad on the object [mm]; or the drop time.",
        "",
        *robust_table(data),
        "",
        "![k* and slide](mujoco_proof.png)",
    ]
    (OUT / "mujoco_proof.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    figure(data, OUT / "mujoco_proof.png")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
