"""The argparse tree of the ``handctrl`` command line: one sub-command per use, each with --json.

:func:`build_parser` makes the parser; each sub-command's ``func`` default is its
``cmd_<name>`` in :mod:`handctrl.cli.commands`.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import NoReturn

from handctrl import __version__
from handctrl.cli.batch import add_plan_batch
from handctrl.cli.commands import (
    cmd_analyze,
    cmd_bench,
    cmd_configs,
    cmd_demo,
    cmd_figures,
    cmd_gains,
    cmd_plan,
    cmd_schema,
    cmd_simulate,
    cmd_view,
)

__all__ = ["EPILOG", "Parser", "build_parser", "finite", "positive"]

#: The examples and exit codes at the end of ``handctrl --help``.
EPILOG = """\
examples:
  handctrl demo                                  the default scenario end to end
  handctrl plan allegro_sphere                   forces, cone margins, L-S-V, status
  handctrl gains paper_sphere_spatial --disturbance 0.01
  handctrl analyze forces.yaml --json            L, S, V of given points and forces
  handctrl view allegro_box --camera top --png   handctrl-out/allegro_box.html and .png
  handctrl simulate paper_sphere_spatial         the object's response vs. the prediction
  handctrl figures out/ --format png svg         the paper's figures
  handctrl configs                               the shipped scenarios
  handctrl plan-batch grasps.npz results/        a dataset of grasps, on every core
  handctrl configs --copy allegro_box .          start from a shipped scenario
  handctrl schema --output scenario.schema.json  the scenario format (JSON Schema)
  handctrl plan allegro_box --save plan.json     the plan as a file (GraspPlan.load)

CONFIG is a path to a scenario YAML or the name of a shipped one (see `handctrl configs`).
exit codes: 0 ok, 1 negative answer (infeasible / no compatible gain / diverged), 2 bad input
or a missing optional part (the message says how to install it), 3 a solver or internal failure.
"""

Command = Callable[[argparse.Namespace], int]


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are ONE line on stderr (exit code 2), like every
    other error of the command line: ``handctrl plan: error: … (see handctrl plan --help)``.
    """

    def error(self, message: str) -> NoReturn:
        """Print the one-line error and exit with code 2."""
        text = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def finite(text: str) -> float:
    """An argparse type: a finite number (not nan, not inf)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def positive(text: str) -> float:
    """An argparse type: a finite number > 0."""
    x = finite(text)
    if x <= 0.0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return x


def build_parser() -> argparse.ArgumentParser:
    """The ``handctrl`` parser with its sub-commands (see ``handctrl --help``)."""
    parser = Parser(
        prog="handctrl",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Stable multi-finger grasps (Svinin, Ueda & Kaneko): L-S-V analysis, force "
        "planning in friction cones, finger gains between the Liapunov and the "
        "contact-stability bounds, a hand controller and a browser viewer.",
        epilog=EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"handctrl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name: str, help_: str, fn: Command) -> argparse.ArgumentParser:
        p = sub.add_parser(
            name,
            help=help_,
            description=help_,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        p.add_argument("--json", action="store_true", help="machine-readable output")
        p.set_defaults(func=fn)
        return p

    _analysis_commands(add)
    add_plan_batch(add)
    _output_commands(add)
    _format_commands(add)
    return parser


def _analysis_commands(add: Callable[[str, str, Command], argparse.ArgumentParser]) -> None:
    """analyze, plan, gains: the answers for given or planned forces."""
    p = add(
        "analyze",
        "L, S, V, eigenvalues and the stability verdict of a force distribution",
        cmd_analyze,
    )
    p.add_argument(
        "source",
        help="a YAML/JSON file with 'points' and 'forces' (n×3, object "
        "frame, from the centre of mass), or a scenario CONFIG",
    )
    p.add_argument("--planar", action="store_true", help="judge in-plane rotation only (L >= 0)")
    p.add_argument("--tol", type=finite, default=1e-9, help="relative tolerance (default 1e-9)")

    p = add("plan", "plan contact forces inside the friction cones (stably if possible)", cmd_plan)
    p.add_argument("config", help="scenario YAML path or shipped name")
    _contact_model_option(p)
    p.add_argument("--solver", help="QP solver: daqp (default), proxqp or a qpsolvers name")
    p.add_argument("--margin", type=finite, help="least stiffness eigenvalue [N·m/rad]")
    p.add_argument(
        "--objective", choices=("norm", "margin"), help="closest to the grip, or most stable"
    )
    p.add_argument(
        "--save", metavar="FILE", help="write the plan (.json or .npz; GraspPlan.load reads it)"
    )
    p.add_argument(
        "--controller",
        metavar="FILE",
        help="write the hand controller's settings, palm frame (.json or .npz; "
        "ControllerSettings.load reads them)",
    )

    p = add("gains", "finger stiffness window between the Liapunov and contact bounds", cmd_gains)
    p.add_argument("config", help="scenario YAML path or shipped name")
    _contact_model_option(p)
    p.add_argument("--disturbance", type=finite, help="translation radius [m] (default: config)")
    p.add_argument(
        "--rotation", type=finite, help="rotation about any axis [rad] (default: config)"
    )


#: The values of ``--contact-model`` (scenario.schema.CONTACT_MODELS; not imported: pydantic
#: would slow every command's start-up).
CONTACT_MODELS = ("point", "rolling", "soft")


def _contact_model_option(p: argparse.ArgumentParser) -> None:
    """``--contact-model``: the gain window's contact model, overriding the file's."""
    p.add_argument(
        "--contact-model",
        choices=CONTACT_MODELS,
        help="contact model of the gain window: point (the paper's), rolling (the hand's "
        "pads; needs a hand) or soft (point contacts with torsional friction; needs "
        "torsional_friction, and rotational_stiffness on a bare grasp) (default: the file's "
        "contact_model, else point)",
    )


def _output_commands(add: Callable[[str, str, Command], argparse.ArgumentParser]) -> None:
    """view, simulate, demo, figures, bench: pages, simulations, figures and timings."""
    p = add(
        "view", "draw the grasp in a meshcat page (hand, object, cones, forces, axes)", cmd_view
    )
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument(
        "--out",
        default="handctrl-out",
        help="folder of the default outputs OUT/NAME.html, OUT/NAME.png (default handctrl-out)",
    )
    p.add_argument("--html", help="write the self-contained page here (default OUT/NAME.html)")
    p.add_argument(
        "--png",
        nargs="?",
        const="",
        help="also render a screenshot with headless Chromium (default path OUT/NAME.png)",
    )
    p.add_argument(
        "--camera",
        choices=("front", "side", "top", "iso"),
        help="named view in the palm frame (default: a 3/4 view, from above for planar scenarios)",
    )
    p.add_argument("--azimuth", type=float, help="camera azimuth [deg] from +x towards +y")
    p.add_argument("--elevation", type=float, help="camera elevation [deg] above the xy plane")
    p.add_argument("--open", action="store_true", help="open the page in a browser")

    p = add(
        "simulate", "simulate the object's response and compare with the prediction", cmd_simulate
    )
    p.add_argument("config", help="scenario YAML path or shipped name")
    p.add_argument(
        "--engine",
        choices=("object", "mujoco"),
        default="object",
        help="object: rigid body under the planned forces and finger springs; "
        "mujoco: the Allegro hand in MuJoCo driven by HandController",
    )
    p.add_argument("--duration", type=positive, help="simulated time [s]")
    p.add_argument("--html", help="write an animated view of the response")

    p = add(
        "demo", "the default scenario end to end: plan, gains, closed loop, HTML view", cmd_demo
    )
    p.add_argument("--config", default="allegro_sphere", help="scenario (default allegro_sphere)")
    p.add_argument("--out", default="handctrl-out", help="output folder (default handctrl-out)")
    p.add_argument("--ticks", type=int, default=500, help="controller ticks (default 500)")

    p = add(
        "figures", "reproduce the paper's figures (and the gain window) as PNG/SVG", cmd_figures
    )
    p.add_argument("outdir", nargs="?", default="figures", help="output folder")
    p.add_argument("--format", nargs="+", default=["png"], choices=("png", "svg", "pdf"))
    p.add_argument("--dpi", type=int, default=300, help="raster resolution (default 300)")

    p = add("bench", "measure the speed budgets on this machine", cmd_bench)
    p.add_argument("--quick", action="store_true", help="smaller sizes, fewer repetitions")


def _format_commands(add: Callable[[str, str, Command], argparse.ArgumentParser]) -> None:
    """configs, schema: the shipped scenarios and the scenario format."""
    p = add("configs", "list the shipped scenario configs (or copy one to start from)", cmd_configs)
    p.add_argument(
        "--copy",
        nargs=2,
        metavar=("NAME", "DIR"),
        help="copy the shipped scenario NAME into the folder DIR (created if missing)",
    )
    p = add(
        "schema", "the JSON Schema of scenario files (docs/scenario-format.md in words)", cmd_schema
    )
    p.add_argument(
        "kind",
        nargs="?",
        default="scenario",
        choices=("scenario", "forces"),
        help="scenario files (default), or the points-and-forces files of `handctrl analyze`",
    )
    p.add_argument(
        "--markdown", action="store_true", help="the reference page of the format (Markdown)"
    )
    p.add_argument("--output", metavar="FILE", help="write it to FILE instead of stdout")
