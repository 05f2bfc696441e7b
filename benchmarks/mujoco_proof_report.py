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
        "model k_p,min [N/m] | measured k* [N/m] (bracket) | k*/point | k*/rolling | rolling "
        "within ±15 % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for key, c in data.get("transition", {}).items():
        g, palm, point = key.split("|")
        pb, pr, rb = c["point_bound"], c["point_bound_realised"], c["rolling_bound"]
        if c["transition"] == "measured":
            k = c["k_star"]
            lo, hi = c["bracket"]
            meas = f"{_f(k)} ({_f(lo)}–{_f(hi)})"
            r1, r2 = _f(k / pb, 2), _f(k / rb, 2)
            ok = "yes" if abs(k / rb - 1) <= 0.15 else "no"
        else:
            meas = c["transition"] + (f"; creep {_creep(c)}" if _creep(c) else "")
            r1 = r2 = "–"
            ok = "–"
        lines.append(
            f"| {g} | {palm} | {point} | {_f(pb)} ({_f(pr)}) | {_f(rb)} | {meas} | {r1} | {r2} "
            f"| {ok} |"
        )
    return lines


def transition_summary(data: dict[str, Any]) -> list[str]:
    """The closing counts of the lower-bound table, from the data."""
    cases = [c for c in data.get("transition", {}).values() if c["transition"] == "measured"]
    if not cases:
        return []
    pt = [c["k_star"] / c["point_bound"] for c in cases]
    ro = [c["k_star"] / c["rolling_bound"] for c in cases]
    n = len(cases)
    within = sum(abs(r - 1) <= 0.15 for r in ro)
    return [
        f"Of {n} measured transitions: the rolling bound is within ±15 % of k* in {within}; "
        f"k* lies below the point bound in {sum(r <= 1 for r in pt)} (k*/point "
        f"{min(pt):.2g}–{max(pt):.2g}) and below the rolling bound in "
        f"{sum(r <= 1 for r in ro)} (k*/rolling {min(ro):.2g}–{max(ro):.2g}). Both are static "
        "linearisations with rigid pads (the rolling model's roll without slipping and spin "
        "freely); the scene's contacts are soft and carry torsional friction (condim 4), and the "
        "fingers have inertia: none of that is in the models, and the measured grasps are more "
        "stable than either predicts, most of all with the controller on the contact points.",
    ]


def slip_table(data: dict[str, Any]) -> list[str]:
    lines = [
        "| grasp | control point | static upper [N/m] | measured onset, pinned [N/m] (ratio) | "
        "dynamic upper [N/m] | measured crossing, free [N/m] (ratio to dynamic) | free slide "
        "over 0.5 s [mm] at k_p/static = 0.5, 1, 1.5, 2, 3, 4, 6 | predicted cone use |",
        "|---|---|---|---|---|---|---|---|",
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
        lines.append(
            f"| {g} | {point} | {_f(st)} | {_f(on)} ({_f(on / st, 3)}) | {_f(dy)} | {cross} "
            f"| {slides} | {cones} |"
        )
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
    for v in variants:
        cells = []
        for c in cols:
            r = rob.get(f"{c}|{v}")
            if r is None:
                cells.append("")
            elif r["held"]:
                cells.append(f"held {_f(r['max_drift_mm'], 2)} / {_f(r['max_slide_mm'], 2)}")
            else:
                cells.append(f"**drops** at {_f(r['drop_time'], 2)} s")
        lines.append(f"| {v} | " + " | ".join(cells) + " |")
    return lines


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
    lim = np.array([2.0, 200.0])
    a.plot(lim, lim, "k-", lw=0.8)
    a.fill_between(lim, 0.85 * lim, 1.15 * lim, color="0.85")
    a.set(
        xscale="log",
        yscale="log",
        xlabel="predicted lower bound [N/m]",
        ylabel="measured k* [N/m]",
        title="k*: point (open) and rolling (filled) model;\n"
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
        "## Upper bound: slip onset after a 1 mm target step along the worst direction",
        "",
        *slip_table(data),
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
