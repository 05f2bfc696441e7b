"""The ``handctrl`` command line: analyse, plan, size gains, view, simulate, reproduce figures.

Exit codes: 0 success; 1 the answer is negative (no admissible forces, no compatible gain, the
simulation diverged or slipped against the prediction, a budget missed); 2 bad input (a file, a
field, an argument); 3 an unexpected internal error.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .errors import GraspError, HandctrlError

__all__ = ["main"]

EPILOG = """\
examples:
  handctrl demo                                  the default scenario end to end
  handctrl plan allegro_sphere                   forces, cone margins, L-S-V, status
  handctrl gains paper_sphere_spatial --disturbance 0.01
  handctrl analyze forces.yaml --json            L, S, V of given points and forces
  handctrl view allegro_box --html box.html      a self-contained page to share
  handctrl simulate paper_sphere_spatial         the object's response vs. the prediction
  handctrl figures out/ --format png svg         the paper's figures
  handctrl configs                               the shipped scenarios

CONFIG is a path to a scenario YAML or the name of a shipped one (see `handctrl configs`).
exit codes: 0 ok, 1 negative answer (infeasible / no compatible gain / diverged), 2 bad input.
"""


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "-"
    if isinstance(x, (float, np.floating)):
        if not np.isfinite(x):
            return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
        return f"{x:.{digits}g}"
    return str(x)


def _table(headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    cells = [[_fmt(c) for c in row] for row in rows]
    widths = [
        max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(headers)
    ]
    line = "  ".join(h.rjust(w) for h, w in zip(headers, widths, strict=True))
    body = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join([line, "  ".join("-" * w for w in widths), *body])


def _vec(v: Any) -> str:
    return "[" + ", ".join(_fmt(float(x)) for x in np.ravel(v)) + "]"


def _emit(args: argparse.Namespace, data: dict[str, Any], lines: list[str]) -> None:
    if args.json:
        print(json.dumps(data, indent=2, default=_json_default))
    else:
        print("\n".join(lines))


def _json_default(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, Path):
        return str(x)
    return str(x)


def _clean(x: Any) -> Any:
    """JSON has no inf/nan: map them to None, recursively."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else None
    return x


# -- analyze ----------------------------------------------------------------------------------
def _report_lines(rep: Any) -> list[str]:
    out = [
        f"L = {_fmt(rep.L, 6)}   S = {_fmt(rep.S, 6)}   V = {_fmt(rep.V, 6)}",
        f"conditions (14-16): L = {_fmt(rep.conditions[0])}, L² + S = "
        f"{_fmt(rep.conditions[1])}, LS − V = {_fmt(rep.conditions[2])}",
        "principal stiffness axes (eigenvalues of sym K, ascending):",
    ]
    for lam, axis in zip(rep.eigenvalues, rep.eigenvectors.T, strict=True):
        out.append(f"  {lam:+.6g} N·m/rad about {_vec(axis)}")
    out.append(f"verdict: {rep.message}")
    return out


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .stability import StabilityReport, analyze_stability

    source = Path(args.source)
    points = forces = None
    planar = args.planar
    if source.suffix.lower() in (".yaml", ".yml", ".json") and source.is_file():
        import yaml

        try:
            raw = yaml.safe_load(source.read_text())
        except yaml.YAMLError as exc:
            raise GraspError(f"{source}: not valid YAML/JSON ({exc})", argument="source") from None
        if isinstance(raw, dict) and "points" in raw and "forces" in raw:
            points, forces = raw["points"], raw["forces"]
            planar = planar or bool(raw.get("planar", False))
    if points is None:
        scenario = _scenario(args.source)
        points, forces = scenario.grasp.points, scenario.grasp_plan.forces
        planar = planar or scenario.planar
    rep = analyze_stability(points, forces, planar=planar, tol=args.tol)
    if not isinstance(rep, StabilityReport):
        raise GraspError("points: expected one grasp, (n, 3) points and forces", argument="points")
    data = {
        "L": rep.L,
        "S": rep.S,
        "V": rep.V,
        "eigenvalues": rep.eigenvalues,
        "eigenvectors": rep.eigenvectors.T,
        "margin": rep.margin,
        "stable": rep.stable,
        "asymmetry": rep.asymmetry,
        "in_equilibrium": rep.in_equilibrium,
        "scale": rep.scale,
        "planar": rep.planar,
        "message": rep.message,
    }
    _emit(args, _clean(data), _report_lines(rep))
    return 0


# -- plan / gains -----------------------------------------------------------------------------
def _scenario(name: str) -> Any:
    from .scenario import build_scenario

    return build_scenario(name)


def _plan_lines(scenario: Any) -> list[str]:
    plan = scenario.grasp_plan
    fp = plan.force_plan
    labels = scenario.grasp.labels or tuple(str(i) for i in range(scenario.grasp.n))
    rows = [
        (lab, _vec(f), fn, ft, m)
        for lab, f, fn, ft, m in zip(
            labels, fp.forces, fp.normal_forces, fp.tangential_forces, fp.cone_margins, strict=True
        )
    ]
    lines = [
        f"{scenario.name}: {fp.status} — {fp.message}",
        "",
        _table(
            ("contact", "force [N] (object frame)", "f_n [N]", "|f_t| [N]", "cone margin [N]"), rows
        ),
        "",
        *_report_lines(fp.report),
        f"equilibrium residual {fp.residual_norm:.2e} (relative); {fp.iterations} QP solves, "
        f"{fp.cuts} cuts, {fp.solve_time * 1e6:.0f} µs ({fp.solver})",
        f"grasp: {plan.label} — {plan.message}",
    ]
    return lines


def _cmd_plan(args: argparse.Namespace) -> int:
    scenario = _scenario(args.config)
    fp = scenario.grasp_plan.force_plan
    if args.solver or args.margin is not None or args.objective:
        from .planner import plan_forces

        fp = plan_forces(
            scenario.grasp,
            planar=scenario.planar,
            solver=args.solver or "daqp",
            margin=args.margin or 0.0,
            objective=args.objective or "norm",
            f_max=scenario.grasp.f_max,
        )
        scenario = _with_force_plan(scenario, fp)
    data = _clean(scenario.grasp_plan.summary())
    _emit(args, data, _plan_lines(scenario))
    return 1 if fp.status == "infeasible" else 0


def _with_force_plan(scenario: Any, fp: Any) -> Any:
    import dataclasses

    from .grasp_plan import GraspPlan

    old = scenario.grasp_plan
    plan = GraspPlan(old.grasp, fp, old.gains, old.status, old.message)
    return dataclasses.replace(scenario, grasp_plan=plan)


def _gain_lines(name: str, gb: Any) -> list[str]:
    contact = "-" if gb.limiting_contact is None else str(gb.limiting_contact)
    return [
        f"{name}: {gb.message}",
        _table(
            ("", "k_p [N/m]"),
            [
                ("Liapunov lower bound (eqs. 65-68)", gb.lower),
                ("contact-stable from (rotation)", gb.contact_lower),
                ("contact-stability upper bound (§7)", gb.upper),
                ("  paper (79), sufficient", gb.upper_79),
                ("  paper (80), necessary", gb.upper_80),
                ("selected k_p", gb.kp),
            ],
        ),
        f"window: ({_fmt(gb.window[0])}, {_fmt(gb.window[1])}) N/m — "
        f"{'feasible' if gb.feasible else 'EMPTY: no compatible gain'}; limiting contact {contact}",
        f"damping k_v = {_fmt(gb.kv)} N·s/m (least damping ratio {_fmt(gb.damping_ratio)})",
        f"largest disturbance with a compatible gain: {_fmt(gb.max_disturbance)} m "
        f"(disturbance {_fmt(gb.disturbance)} m, rotation {_fmt(gb.rotation)} rad)",
        f"policy: {gb.policy}",
    ]


def _cmd_gains(args: argparse.Namespace) -> int:
    from .gains import gain_bounds

    scenario = _scenario(args.config)
    plan = scenario.grasp_plan
    if plan.status == "infeasible":
        print(f"{scenario.name}: {plan.message}", file=sys.stderr)
        return 1
    cfg = scenario.config.disturbance
    d = cfg.translation if args.disturbance is None else args.disturbance
    r = cfg.rotation if args.rotation is None else args.rotation
    gb = gain_bounds(scenario.grasp, plan.forces, disturbance=d, rotation=r, planar=scenario.planar)
    data = _clean(
        {
            "lower": gb.lower,
            "contact_lower": gb.contact_lower,
            "upper": gb.upper,
            "feasible": gb.feasible,
            "kp": gb.kp,
            "kv": gb.kv,
            "damping_ratio": gb.damping_ratio,
            "max_disturbance": gb.max_disturbance,
            "limiting_contact": gb.limiting_contact,
            "upper_79": gb.upper_79,
            "upper_80": gb.upper_80,
            "upper_translation": gb.upper_translation,
            "upper_per_contact": gb.upper_per_contact.tolist(),
            "disturbance": d,
            "rotation": r,
            "policy": gb.policy,
            "message": gb.message,
        }
    )
    _emit(args, data, _gain_lines(scenario.name, gb))
    return 0 if gb.feasible else 1


# -- view / simulate / demo -------------------------------------------------------------------
def _cmd_view(args: argparse.Namespace) -> int:
    import tempfile
    import webbrowser

    scenario = _scenario(args.config)
    viewer = scenario.show()
    path = Path(args.html) if args.html else Path(tempfile.mkdtemp()) / f"{scenario.name}.html"
    viewer.save_html(path)
    viewer.close()
    print(f"{scenario.name}: {scenario.label}")
    print(f"view written to {path.resolve()}")
    if args.png:
        from .browser import render_screenshot

        render_screenshot(path, Path(args.png))
        print(f"screenshot written to {Path(args.png).resolve()}")
    if args.open:
        webbrowser.open(path.resolve().as_uri())
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    scenario = _scenario(args.config)
    if args.engine == "mujoco":
        from .mujoco_sim import run_scenario

        result = run_scenario(scenario, duration=args.duration)
        _emit(args, _clean(result.summary()), [str(result)])
        return 0 if result.held else 1
    from .sim import run_simulation_report

    plan = scenario.grasp_plan
    if not plan.ok and plan.gains is None:
        print(f"{scenario.name}: {plan.message}", file=sys.stderr)
        return 1
    kp, kv, why = scenario.controller_gains()
    report = run_simulation_report(plan, kp=kp, kv=kv, duration=args.duration)
    lines = [
        f"{scenario.name}: {scenario.label}; k_p = {kp:.4g} N/m ({why}), k_v = {kv:.4g} N·s/m",
        *report.lines(),
    ]
    if args.html:
        viewer = scenario.show()
        traj = report.trajectory
        every = max(1, len(traj.time) // 200)
        T = scenario.transform_object_to_palm
        viewer.animate(
            traj.time[::every],
            np.einsum("ij,tjk->tik", T, traj.poses[::every]),
            forces=np.einsum("ij,tnj->tni", T[:3, :3], traj.contact_forces[::every]),
        )
        viewer.save_html(args.html)
        viewer.close()
        lines.append(f"animated view written to {Path(args.html).resolve()}")
    data = {
        "outcome": report.outcome,
        "verdict": report.verdict,
        "agrees": report.agrees,
        "growth": report.growth,
        "max_deviation": report.max_deviation,
        "final_deviation": report.final_deviation,
        "slipped_contacts": list(report.slipped_contacts),
        "kp": kp,
        "kv": kv,
        "realtime_factor": report.realtime_factor,
    }
    _emit(args, _clean(data), lines)
    return 0 if report.agrees else 1


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    result = run_demo(args.config, args.out, ticks=args.ticks)
    data = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(result).items()}
    _emit(args, _clean(data), result.lines())
    return 0


# -- figures / bench / configs ----------------------------------------------------------------
def _cmd_figures(args: argparse.Namespace) -> int:
    from .figures import write_figures

    paths = write_figures(args.outdir, formats=tuple(args.format))
    _emit(args, {"figures": [str(p) for p in paths]}, [f"wrote {p}" for p in paths])
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_benchmarks

    results = run_benchmarks(quick=args.quick, progress=not args.json)
    rows = [(r.name, r.value, r.unit, r.budget, "ok" if r.ok else "MISSED") for r in results]
    _emit(
        args,
        {"results": [_clean(vars(r)) for r in results]},
        [_table(("benchmark", "median", "unit", "budget", ""), rows)],
    )
    return 0 if all(r.ok for r in results) else 1


def _cmd_configs(args: argparse.Namespace) -> int:
    from .config import configs_dir, known_configs, load_config

    rows = []
    for name in known_configs():
        cfg = load_config(name)
        text = " ".join((cfg.description or "").split())
        rows.append(
            (
                name,
                cfg.hand or "none",
                cfg.object.shape,
                text if len(text) <= 70 else text[:67] + "...",
            )
        )
    _emit(
        args,
        {"dir": str(configs_dir()), "configs": [r[0] for r in rows]},
        [f"scenarios in {configs_dir()}:", _table(("name", "hand", "object", "description"), rows)],
    )
    return 0


# -- parser -----------------------------------------------------------------------------------
def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="handctrl",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Stable multi-finger grasps (Svinin, Ueda & Kaneko): L-S-V analysis, force "
        "planning in friction cones, finger gains between the Liapunov and the "
        "contact-stability bounds, a hand controller and a browser viewer.",
        epilog=EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"handctrl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, help_: str, fn: Any) -> argparse.ArgumentParser:
        p = sub.add_parser(
            name,
            help=help_,
            description=help_,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        p.add_argument("--json", action="store_true", help="machine-readable output")
        p.set_defaults(func=fn)
        return p

    p = add(
        "analyze",
        "L, S, V, eigenvalues and the stability verdict of a force distribution",
        _cmd_analyze,
    )
    p.add_argument(
        "source",
        help="a YAML/JSON file with 'points' and 'forces' (n×3, object "
        "frame, from the centre of mass), or a scenario CONFIG",
    )
    p.add_argument("--planar", action="store_true", help="judge in-plane rotation only (L >= 0)")
    p.add_argument("--tol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")

    p = add("plan", "plan contact forces inside the friction cones (stably if possible)", _cmd_plan)
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument("--solver", help="QP solver: daqp (default), proxqp or a qpsolvers name")
    p.add_argument("--margin", type=float, help="least stiffness eigenvalue [N·m/rad]")
    p.add_argument(
        "--objective", choices=("norm", "margin"), help="closest to the grip, or most stable"
    )

    p = add("gains", "finger stiffness window between the Liapunov and contact bounds", _cmd_gains)
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument("--disturbance", type=float, help="translation radius [m] (default: config)")
    p.add_argument("--rotation", type=float, help="rotation about any axis [rad] (default: config)")

    p = add(
        "view", "draw the grasp in a meshcat page (hand, object, cones, forces, axes)", _cmd_view
    )
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument("--html", help="write the self-contained page here")
    p.add_argument("--png", help="also render a screenshot with headless Chromium")
    p.add_argument("--open", action="store_true", help="open the page in a browser")

    p = add(
        "simulate", "simulate the object's response and compare with the prediction", _cmd_simulate
    )
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument(
        "--engine",
        choices=("object", "mujoco"),
        default="object",
        help="object: rigid body under the planned forces and finger springs; "
        "mujoco: the Allegro hand in MuJoCo driven by HandController",
    )
    p.add_argument("--duration", type=float, help="simulated time [s]")
    p.add_argument("--html", help="write an animated view of the response")

    p = add(
        "demo", "the default scenario end to end: plan, gains, closed loop, HTML view", _cmd_demo
    )
    p.add_argument("--config", default="allegro_sphere", help="scenario (default allegro_sphere)")
    p.add_argument("--out", default="handctrl-out", help="output folder (default handctrl-out)")
    p.add_argument("--ticks", type=int, default=500, help="controller ticks (default 500)")

    p = add(
        "figures", "reproduce the paper's figures (and the gain window) as PNG/SVG", _cmd_figures
    )
    p.add_argument("outdir", nargs="?", default="figures", help="output folder")
    p.add_argument("--format", nargs="+", default=["png"], choices=("png", "svg", "pdf"))

    p = add("bench", "measure the speed budgets on this machine", _cmd_bench)
    p.add_argument("--quick", action="store_true", help="smaller sizes, fewer repetitions")

    add("configs", "list the shipped scenario configs", _cmd_configs)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handctrl`` console script; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except GraspError as exc:  # bad input: one clear message
        print(f"handctrl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except HandctrlError as exc:
        print(f"handctrl {args.command}: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:
        print(f"handctrl {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except Exception:  # an internal error: show everything, distinct exit code
        import traceback

        traceback.print_exc()
        return 3


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
