"""Text and JSON output of the ``handctrl`` command line.

Numbers to short strings (inf/nan spelled out, no "-0"), aligned tables, the human-readable lines
of a stability report (conditions 14–16), a force plan and a gain window (eqs. 65–68, 79–80,
§7), and JSON in the convention of :mod:`handctrl.files`: inf, -inf and nan are the strings
``"inf"``, ``"-inf"`` and ``"nan"`` (:data:`~handctrl.files.NON_FINITE`). A closed output pipe
(``handctrl plan … --json | head``) ends the output quietly (:func:`say`).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from handctrl.errors import GraspError
from handctrl.files import json_ready, pretty_json

if TYPE_CHECKING:
    from handctrl.gains import GainBounds
    from handctrl.scenario import Scenario
    from handctrl.theory import StabilityReport

__all__ = [
    "clean",
    "drop_stdout",
    "emit",
    "fmt",
    "gain_lines",
    "output_dir",
    "output_file",
    "plan_lines",
    "report_lines",
    "say",
    "signed",
    "table",
    "vec",
]


def fmt(x: Any, digits: int = 4) -> str:
    """A number in ``digits`` significant digits (inf, -inf, nan spelled out; None as "-"; a
    zero, or a number that rounds to zero, as "0", never "-0").
    """
    if x is None:
        return "-"
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    if isinstance(x, (float, np.floating)):
        if not np.isfinite(x):
            return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
        text = f"{x:.{digits}g}"
        return "0" if float(text) == 0.0 else text
    return str(x)


def signed(x: float, digits: int = 6) -> str:
    """A number with its sign (``+0.5``, ``-0.5``), zero as ``0`` (by :func:`fmt`)."""
    text = fmt(float(x), digits)
    return text if text in ("0", "nan") or text.startswith("-") else "+" + text


def table(
    headers: Sequence[str], rows: Sequence[Sequence[Any]], *, left: Sequence[int] = (0,)
) -> str:
    """A text table with a rule under the headers (cells by :func:`fmt`): the columns in
    ``left`` (default: the first, the names) aligned left, the others right.
    """
    cells = [[fmt(c) for c in row] for row in rows]
    widths = [
        max(len(h), *(len(r[i]) for r in cells)) if cells else len(h) for i, h in enumerate(headers)
    ]

    def line(texts: Sequence[str]) -> str:
        parts = [
            t.ljust(w) if i in left else t.rjust(w)
            for i, (t, w) in enumerate(zip(texts, widths, strict=True))
        ]
        return "  ".join(parts).rstrip()

    return "\n".join([line(headers), "  ".join("-" * w for w in widths), *map(line, cells)])


def vec(v: ArrayLike) -> str:
    """A vector as ``[x, y, z]`` (by :func:`fmt`)."""
    return "[" + ", ".join(fmt(float(x)) for x in np.ravel(v)) + "]"


def say(text: str, *, file: Any = None) -> None:
    """Print ``text`` (to stdout by default). When the reader has closed the pipe
    (``| head``), the rest of the output is dropped: stdout is pointed at the null device so
    that nothing more is written, and no BrokenPipeError reaches the user.
    """
    out = sys.stdout if file is None else file
    try:
        print(text, file=out, flush=True)
    except BrokenPipeError:
        drop_stdout()


def drop_stdout() -> None:
    """Point stdout at the null device (after a broken pipe), also for the exit flush."""
    devnull = open(os.devnull, "w")  # noqa: SIM115 - lives as long as the process
    with contextlib.suppress(AttributeError, OSError, ValueError):  # not a real file (pytest)
        os.dup2(devnull.fileno(), sys.stdout.fileno())
    sys.stdout = devnull


def emit(args: argparse.Namespace, data: dict[str, Any], lines: list[str]) -> None:
    """Print ``data`` as JSON with ``--json`` (:func:`clean`), else the human-readable
    ``lines``.
    """
    say(pretty_json(clean(data)) if args.json else "\n".join(lines))


def clean(x: Any) -> Any:
    """``x`` as JSON values: numpy arrays and numbers as lists and Python numbers, inf, -inf
    and nan as the strings ``"inf"``, ``"-inf"``, ``"nan"`` (:func:`handctrl.files.json_ready`).
    """
    return json_ready(x)


def output_dir(name: str, path: str | os.PathLike[str]) -> Path:
    """The folder ``path`` for outputs (created later if missing), or a GraspError naming the
    option ``name`` when it is an existing file.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise GraspError(name, "a folder (created if missing)", f"{os.fspath(out)!r}, a file")
    return out


def output_file(name: str, path: str | os.PathLike[str], suffixes: tuple[str, ...] = ()) -> Path:
    """The file ``path`` to write (replaced if it exists), or a GraspError naming the option
    ``name``: a folder, a missing parent folder, or a name not ending in one of ``suffixes``.
    """
    out = Path(path)
    if out.is_dir():
        raise GraspError(name, "a file name", f"{os.fspath(out)!r}, a folder")
    if not out.parent.is_dir():
        raise GraspError(
            name, "a file in an existing folder", f"{os.fspath(out)!r} (no folder {out.parent})"
        )
    if suffixes and out.suffix.lower() not in suffixes:
        raise GraspError(name, f"a file name ending in {' or '.join(suffixes)}", repr(str(out)))
    return out


def report_lines(rep: StabilityReport) -> list[str]:
    """L, S, V, conditions (14–16), the principal stiffness axes and the verdict."""
    out = [
        f"L = {fmt(rep.L, 6)}   S = {fmt(rep.S, 6)}   V = {fmt(rep.V, 6)}",
        f"conditions (14-16): L = {fmt(rep.conditions[0])}, L² + S = "
        f"{fmt(rep.conditions[1])}, LS − V = {fmt(rep.conditions[2])}",
        "principal stiffness axes (eigenvalues of sym K, ascending):",
    ]
    for lam, axis in zip(rep.eigenvalues, rep.eigenvectors.T, strict=True):
        out.append(f"  {signed(lam)} N·m/rad about {vec(axis)}")
    out.append(f"verdict: {rep.message}")
    return out


def plan_lines(scenario: Scenario) -> list[str]:
    """The force plan of a scenario: a table per contact, the certificate, the grasp's status."""
    plan = scenario.grasp_plan
    fp = plan.force_plan
    labels = scenario.grasp.labels or tuple(str(i) for i in range(scenario.grasp.n))
    rows = [
        (lab, vec(f), fn, ft, m)
        for lab, f, fn, ft, m in zip(
            labels, fp.forces, fp.normal_forces, fp.tangential_forces, fp.cone_margins, strict=True
        )
    ]
    lines = [
        f"{scenario.name}: {fp.status} — {fp.message}",
        "",
        table(
            ("contact", "force [N] (object frame)", "f_n [N]", "|f_t| [N]", "cone margin [N]"), rows
        ),
        "",
        *report_lines(fp.report),
        f"equilibrium residual {fp.residual_norm:.2e} (relative); {fp.iterations} QP solves, "
        f"{fp.cuts} cuts, {fp.solve_time * 1e6:.0f} µs ({fp.solver})",
        f"grasp: {plan.label} — {plan.message}",
    ]
    if fp.torsions is not None:  # soft contacts: the torsions about the normals
        margins = fp.torsion_margins if fp.torsion_margins is not None else fp.torsions * 0.0
        gamma = scenario.grasp.torsional_friction
        assert gamma is not None
        t_rows = [
            (lab, tau, g * fn, m)
            for lab, tau, g, fn, m in zip(
                labels, fp.torsions, gamma, fp.normal_forces, margins, strict=True
            )
        ]
        lines[3:3] = [
            "",
            table(("contact", "torsion τ [N·m]", "γ f_n [N·m]", "torsion margin [N·m]"), t_rows),
        ]
    return lines


def gain_lines(name: str, gb: GainBounds) -> list[str]:
    """The gain window (eqs. 65–68, 79–80, §7), damping, the largest disturbance, the policy."""
    contact = "-" if gb.limiting_contact is None else str(gb.limiting_contact)
    return [
        f"{name}: {gb.message}",
        table(
            ("", "k_p [N/m]"),
            [
                ("Liapunov lower bound (eqs. 65-68)", gb.lower),
                ("contact-stable from (rotation)", gb.contact_lower),
                ("contact-stability upper bound (§7)", gb.upper),
                ("  paper (79), sufficient", gb.paper_sufficient_upper),
                ("  paper (80), necessary", gb.paper_necessary_upper),
                ("selected k_p", gb.kp),
            ],
        ),
        f"window: ({fmt(gb.window[0])}, {fmt(gb.window[1])}) N/m — "
        f"{'feasible' if gb.feasible else 'EMPTY: no compatible gain'}; limiting contact {contact}",
        f"damping k_v = {fmt(gb.kv)} N·s/m (least damping ratio {fmt(gb.damping_ratio)})",
        f"largest disturbance with a compatible gain: {fmt(gb.max_disturbance)} m "
        f"(disturbance {fmt(gb.disturbance)} m, rotation {fmt(gb.rotation)} rad)",
        f"policy: {gb.policy}",
        f"contact model: {_MODEL_NAMES.get(gb.contact_model, gb.contact_model)}",
    ]


#: How gain_lines names each contact model.
_MODEL_NAMES = {
    "point": "point (the paper's: springs at the contact points, forces fixed in space)",
    "rolling": "rolling (the hand's pads rolling on the surface, the controller's 6×6 stiffness)",
    "soft": "soft (point contacts with torsional friction: the fingers' rotational stiffness "
    "holds each contact's spin)",
}
