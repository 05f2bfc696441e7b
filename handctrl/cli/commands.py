"""The sub-commands of the ``handctrl`` command line, one function each.

Each ``cmd_<name>(args)`` runs one sub-command on the parsed arguments, prints its text (or, with
``--json``, JSON) output and returns the exit code (0 success, 1 negative answer); bad input
raises :class:`~handctrl.errors.GraspError`, which :func:`handctrl.cli.main` turns into exit code
2. The heavy modules (scenario, planner, MuJoCo, matplotlib) are imported inside each command,
so that ``handctrl --help`` stays fast.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shutil
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from handctrl.cli.output import (
    clean,
    emit,
    fmt,
    gain_lines,
    output_dir,
    output_file,
    plan_lines,
    report_lines,
    say,
    table,
)
from handctrl.errors import GraspError

if TYPE_CHECKING:
    from handctrl.scenario import Scenario

__all__ = [
    "cmd_analyze",
    "cmd_bench",
    "cmd_configs",
    "cmd_demo",
    "cmd_figures",
    "cmd_gains",
    "cmd_plan",
    "cmd_schema",
    "cmd_simulate",
    "cmd_view",
]


# -- analyze ----------------------------------------------------------------------------------
def cmd_analyze(args: argparse.Namespace) -> int:
    """``handctrl analyze SOURCE``: L, S, V, eigen-axes and the verdict of given forces: a file
    of points and forces (with its ``wrench``, for the equilibrium check), or a scenario.
    """
    from handctrl.errors import ConfigError
    from handctrl.scenario.loader import is_forces_file, parse_forces_file, read_yaml
    from handctrl.scenario.schema import line_of
    from handctrl.theory.stability import analyze_stability

    source = Path(args.source)
    if source.is_file():
        data, lines = read_yaml(source)
        if is_forces_file(data):
            file = str(source)
            given = parse_forces_file(data, file=file, lines=lines)
            try:
                rep = analyze_stability(
                    given.points,
                    given.forces,
                    planar=args.planar or given.planar,
                    tol=args.tol,
                    wrench=given.wrench,
                )
            except GraspError as exc:  # a rule of the analysis: name the file and the field
                field = exc.argument
                line = line_of((field,), lines)
                raise ConfigError(_detail(exc), file=file, field=field, line=line) from None
            return _analysis_output(args, rep, given.name or source.stem, file)
    scenario = _scenario(args.source)
    rep = analyze_stability(
        scenario.grasp.points,
        scenario.grasp_plan.forces,
        planar=args.planar or scenario.planar,
        tol=args.tol,
        wrench=scenario.grasp.wrench,
    )
    return _analysis_output(args, rep, scenario.name, scenario.source)


def _analysis_output(args: argparse.Namespace, rep: Any, name: str, file: str | None) -> int:
    from handctrl.scenario.report import stability_summary

    emit(
        args,
        {"name": name, "file": file, **stability_summary(rep)},
        [f"{name}:", *report_lines(rep)],
    )
    return 0


def _detail(exc: GraspError) -> str:
    """The message of a GraspError without its leading ``"<argument>: "``."""
    text = str(exc)
    return text[len(exc.argument) + 2 :] if text.startswith(f"{exc.argument}: ") else text


# -- plan / gains -----------------------------------------------------------------------------
def _scenario(name: str, contact_model: str | None = None) -> Scenario:
    """The built scenario of a file or shipped name; ``contact_model`` (``--contact-model``)
    overrides the file's ``contact_model``.
    """
    from handctrl.scenario import build_scenario

    if contact_model is None:
        return build_scenario(name)
    from handctrl.scenario.loader import load_config

    cfg = load_config(name)
    return build_scenario(cfg.model_copy(update={"contact_model": contact_model}))


def _replanned(scenario: Scenario, **changes: Any) -> Scenario:
    """The scenario re-planned from its own PlanOptions with ``changes``: new forces, and the
    gains and status of those forces (for the config's disturbance).
    """
    from handctrl.gains import plan_grasp

    options = scenario.plan_options.replace(**changes)
    d = scenario.config.disturbance
    plan = plan_grasp(
        scenario.grasp,
        options,
        disturbance=d.translation,
        rotation=d.rotation,
        **scenario.gain_options,
    )
    return dataclasses.replace(scenario, grasp_plan=plan, plan_options=options, forces_given=False)


def cmd_plan(args: argparse.Namespace) -> int:
    """``handctrl plan CONFIG``: forces, cone margins, L-S-V, gains and status.

    ``--solver``, ``--margin`` and ``--objective`` re-plan from the scenario's own options (its
    grip, bounds and cone margin kept); every printed number is then of the re-planned forces.
    ``--save FILE`` writes the plan (``.json`` or ``.npz``), ``--controller FILE`` the settings
    of the hand's controller (:class:`~handctrl.files.ControllerSettings`).
    """
    from handctrl.scenario.report import plan_summary

    save = None if args.save is None else output_file("--save", args.save, (".json", ".npz"))
    ctl = (
        None
        if args.controller is None
        else output_file("--controller", args.controller, (".json", ".npz"))
    )
    scenario = _scenario(args.config, args.contact_model)
    changes = {
        name: value
        for name, value in (
            ("solver", args.solver),
            ("margin", args.margin),
            ("objective", args.objective),
        )
        if value is not None
    }
    if changes:
        scenario = _replanned(scenario, **changes)
    lines = plan_lines(scenario)
    written = {}
    if save is not None:
        written["plan_file"] = str(scenario.grasp_plan.save(save))
        lines.append(f"plan written to {save.resolve()}")
    if ctl is not None:
        written["controller_file"] = str(scenario.controller_settings().save(ctl))
        lines.append(f"controller settings written to {ctl.resolve()}")
    data = {"name": scenario.name, "file": scenario.source, **plan_summary(scenario.grasp_plan)}
    emit(args, {**data, **written}, lines)
    return 1 if scenario.grasp_plan.force_plan.status == "infeasible" else 0


def cmd_gains(args: argparse.Namespace) -> int:
    """``handctrl gains CONFIG``: the k_p window for the planned forces and a disturbance."""
    from handctrl.gains import gain_bounds
    from handctrl.scenario.report import gains_summary

    scenario = _scenario(args.config, args.contact_model)
    plan = scenario.grasp_plan
    if plan.status == "infeasible":
        say(f"{scenario.name}: {plan.message}", file=sys.stderr)
        return 1
    cfg = scenario.config.disturbance
    d = cfg.translation if args.disturbance is None else args.disturbance
    r = cfg.rotation if args.rotation is None else args.rotation
    gb = gain_bounds(
        scenario.grasp,
        plan.forces,
        disturbance=d,
        rotation=r,
        planar=scenario.planar,
        **scenario.gain_options,
    )
    data = {"name": scenario.name, "file": scenario.source, **gains_summary(gb)}
    emit(args, data, gain_lines(scenario.name, gb))
    return 0 if gb.feasible else 1


# -- view / simulate / demo -------------------------------------------------------------------
def _require_chromium(option: str) -> None:
    """A GraspError naming ``option`` with the install command when headless Chromium is
    missing (before any work is done).
    """
    from handctrl.errors import BrowserError
    from handctrl.viewer.browser import chromium_path

    try:
        chromium_path()
    except BrowserError as exc:
        raise GraspError(option, "headless Chromium", "none", detail=str(exc)) from None


def cmd_view(args: argparse.Namespace) -> int:
    """``handctrl view CONFIG``: the grasp as a self-contained meshcat page (and a screenshot).

    The page goes to ``--html`` or, by default, to ``OUT/<name>.html`` (``--out``, default
    ``handctrl-out``): one predictable file that the next call overwrites, never a new temporary
    folder. ``--png`` without a path writes ``OUT/<name>.png``.
    """
    import webbrowser

    if args.png is not None:
        _require_chromium("--png")  # before any work: the install command if it is missing
    scenario = _scenario(args.config)
    viewer = scenario.show(camera=args.camera, azimuth=args.azimuth, elevation=args.elevation)
    out = Path(args.out)
    path = Path(args.html) if args.html else out / f"{scenario.name}.html"
    png = (
        None if args.png is None else (Path(args.png) if args.png else out / f"{scenario.name}.png")
    )
    for written in (path, png):
        if written is not None:
            written.parent.mkdir(parents=True, exist_ok=True)
    viewer.save_html(path)
    viewer.close()
    position, target = viewer.camera()
    lines = [f"{scenario.name}: {scenario.label}", f"view written to {path.resolve()}"]
    if png is not None:
        from handctrl.viewer import render_screenshot

        render_screenshot(path, png)
        lines.append(f"screenshot written to {png.resolve()}")
    data = {
        "name": scenario.name,
        "file": scenario.source,
        "status": scenario.status,
        "label": scenario.label,
        "html": str(path.resolve()),
        "png": None if png is None else str(png.resolve()),
        "camera": {"position": position, "target": target, "direction": viewer.view},
        "legend": list(viewer.legend),
    }
    emit(args, clean(data), lines)
    if args.open:
        webbrowser.open(path.resolve().as_uri())
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    """``handctrl simulate CONFIG``: the object's response against the linear prediction."""
    html = None if args.html is None else output_file("--html", args.html, (".html", ".htm"))
    if args.engine == "mujoco":
        from handctrl.sim.mujoco.scene import require_mujoco

        require_mujoco()  # before any work: the install command if it is missing
    scenario = _scenario(args.config)
    if args.engine == "mujoco":
        from handctrl.scenario.mujoco import run_scenario

        result = run_scenario(scenario, duration=args.duration)
        data = {"name": scenario.name, "file": scenario.source, **result.summary()}
        emit(args, clean(data), [str(result)])
        return 0 if result.held else 1
    from handctrl.scenario.view import animate_response
    from handctrl.sim import run_simulation_report

    plan = scenario.grasp_plan
    if not plan.ok and plan.gains is None:
        say(f"{scenario.name}: {plan.message}", file=sys.stderr)
        return 1
    kp, kv, why = scenario.controller_gains()
    report = run_simulation_report(plan, kp=kp, kv=kv, duration=args.duration)
    lines = [
        f"{scenario.name}: {scenario.label}; k_p = {fmt(kp)} N/m ({why}), k_v = {fmt(kv)} N·s/m",
        *report.lines(),
    ]
    model = "point" if plan.gains is None else plan.gains.contact_model
    if model != "point":  # the gains' model is not the simulated one: say so
        lines.insert(
            1,
            f"note: k_p is sized by the {model} contact model; the object simulation (and its "
            "linear model, eq. 62) is the paper's point model — translational finger springs "
            "at the contact points"
            + (", without the soft contacts' rotational stiffness" if model == "soft" else ""),
        )
    if html is not None:
        viewer = scenario.show()
        animate_response(viewer, scenario, report.trajectory)
        viewer.save_html(html)
        viewer.close()
        lines.append(f"animated view written to {html.resolve()}")
    slip = report.first_slip
    data = {
        "name": scenario.name,
        "file": scenario.source,
        "planar": scenario.planar,
        "outcome": report.outcome,
        "verdict": report.verdict,
        "agrees": report.agrees,
        "growth": report.growth,
        "growth_rate": report.growth_rate,
        "duration": report.duration,
        "dt": report.dt,
        "initial_deviation": report.initial_deviation,
        "max_deviation": report.max_deviation,
        "final_deviation": report.final_deviation,
        "first_slip": None
        if slip is None
        else {"contact": slip.contact, "time": slip.time, "margin": slip.margin},
        "first_slip_time": None if slip is None else slip.time,
        "slipped_contacts": list(report.slipped_contacts),
        "disturbance": {
            "translation": report.disturbance.translation,
            "rotation": report.disturbance.rotation,
        },
        "kp": kp,
        "kv": kv,
        "gains_from": why,
        "contact_model": model,
        "simulated_contact_model": "point",
        "realtime_factor": report.realtime_factor,
        "orthonormality_error": report.orthonormality_error,
        "html": None if html is None else str(html.resolve()),
    }
    emit(args, clean(data), lines)
    return 0 if report.agrees else 1


def cmd_demo(args: argparse.Namespace) -> int:
    """``handctrl demo``: the default scenario end to end (:func:`~handctrl.cli.demo.run_demo`)."""
    from handctrl.cli.demo import run_demo

    result = run_demo(args.config, output_dir("--out", args.out), ticks=args.ticks)
    data = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(result).items()}
    emit(args, clean(data), result.lines())
    return 0


# -- figures / bench / configs / schema -------------------------------------------------------
def cmd_figures(args: argparse.Namespace) -> int:
    """``handctrl figures [OUTDIR]``: the paper's figures, recomputed."""
    from handctrl.figures import write_figures

    outdir = output_dir("OUTDIR", args.outdir)
    paths = write_figures(outdir, formats=tuple(args.format), dpi=args.dpi)
    emit(args, {"figures": [str(p) for p in paths]}, [f"wrote {p}" for p in paths])
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """``handctrl bench``: the speed budgets measured on this machine (the table once, at the
    end; what is being measured goes to stderr meanwhile).
    """
    from handctrl.cli.bench import run_benchmarks

    results = run_benchmarks(quick=args.quick, progress=not args.json)
    rows = [(r.name, r.value, r.unit, r.budget, "ok" if r.ok else "MISSED") for r in results]
    emit(
        args,
        {"results": [vars(r) for r in results], "quick": args.quick},
        [table(("benchmark", "median", "unit", "budget", ""), rows, left=(0, 2))],
    )
    return 0 if all(r.ok for r in results) else 1


def cmd_configs(args: argparse.Namespace) -> int:
    """``handctrl configs``: the shipped scenarios (``--copy NAME DIR``: start from one)."""
    from handctrl.scenario import configs_dir, find_config, known_configs, load_config

    if args.copy is not None:
        name, folder = args.copy
        source = find_config(name)
        if source.parent.resolve() != configs_dir().resolve():
            raise GraspError("--copy", f"a shipped name: {', '.join(known_configs())}", repr(name))
        out = output_dir("--copy DIR", folder)
        target = out / source.name
        if target.exists():
            raise GraspError(
                "--copy",
                "a folder without that file",
                f"{os.fspath(target)!r} exists (not replaced)",
            )
        out.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, target)
        emit(
            args,
            {"name": source.stem, "copied_from": str(source), "file": str(target.resolve())},
            [f"copied {source.stem} to {target.resolve()} (edit it, then: handctrl plan {target})"],
        )
        return 0
    entries: list[dict[str, Any]] = []
    for name in known_configs():
        cfg = load_config(name)
        entries.append(
            {
                "name": name,
                "file": cfg.source,
                "hand": cfg.hand,
                "object": cfg.object.shape,
                "planar": cfg.planar,
                "description": " ".join((cfg.description or "").split()),
            }
        )
    rows = [
        (
            e["name"],
            e["hand"] or "none",
            e["object"],
            e["description"] if len(e["description"]) <= 70 else e["description"][:67] + "...",
        )
        for e in entries
    ]
    emit(
        args,
        {"dir": str(configs_dir()), "configs": entries},
        [
            f"scenarios in {configs_dir()}:",
            table(("name", "hand", "object", "description"), rows, left=(0, 1, 2, 3)),
            "",
            "start from one: handctrl configs --copy NAME DIR; the format: handctrl schema",
        ],
    )
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    """``handctrl schema [scenario|forces]``: the JSON Schema of scenario files (or of the
    points-and-forces files of ``analyze``); ``--markdown``: the reference page of the format;
    ``--output FILE`` writes it.
    """
    import json

    from handctrl.scenario.reference import json_schema, reference_markdown

    if args.markdown:
        text, suffixes = reference_markdown(), (".md",)
    else:
        text, suffixes = (
            json.dumps(json_schema(args.kind), indent=2, ensure_ascii=False),
            (".json",),
        )
    if args.output is None:
        say(
            json.dumps({"markdown": text}, ensure_ascii=False)
            if args.json and args.markdown
            else text
        )
        return 0
    out = output_file("--output", args.output, suffixes)
    out.write_text(text + "\n", encoding="utf-8")
    what = "reference page" if args.markdown else f"{args.kind} schema"
    emit(
        args,
        {"kind": args.kind, "file": str(out.resolve())},
        [f"{what} written to {out.resolve()}"],
    )
    return 0
