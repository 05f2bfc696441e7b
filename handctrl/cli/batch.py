"""``handctrl plan-batch IN OUT``: plan a grasp dataset from npz shards into result parts.

The formats are those of :mod:`handctrl.planning.shards`; the work runs on local processes or
on a Dask or Ray cluster (:mod:`handctrl.planning.engines`). Exit code 0 when every grasp was
planned (whatever its status), 1 when the solver gave no verdict on some, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable

__all__ = ["add_plan_batch", "cmd_plan_batch"]


def cmd_plan_batch(args: argparse.Namespace) -> int:
    """Run :func:`~handctrl.planning.shards.plan_file` and print its summary."""
    from handctrl.planning.options import PlanOptions
    from handctrl.planning.shards import plan_file

    changes = {
        k: v
        for k, v in (
            ("objective", args.objective),
            ("margin", args.margin),
            ("solver", args.solver),
            ("cone_margin", args.cone_margin),
        )
        if v is not None
    }
    if args.no_stability:
        changes["stability"] = False
    summary = plan_file(
        args.input,
        args.output,
        PlanOptions(**changes),
        workers=args.workers,
        engine=args.engine,
        chunk=args.chunk,
        progress=False if args.json else None,
        resume=args.resume,
    )
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        c = summary["counts"]
        rate = summary["planned"] / max(summary["seconds"], 1e-9)
        print(
            f"planned {summary['planned']} of {summary['rows']} grasps in "
            f"{summary['seconds']:.2f} s ({rate:.0f} grasps/s, {summary['workers']} "
            f"{summary['engine']} workers): {c['stable']} stable, {c['unstable']} unstable, "
            f"{c['infeasible']} infeasible, {c['failed']} failed -> {summary['output']}"
        )
    return 1 if summary["counts"]["failed"] else 0


def add_plan_batch(
    add: Callable[[str, str, Callable[[argparse.Namespace], int]], argparse.ArgumentParser],
) -> None:
    """Register ``plan-batch`` with the parser's ``add`` helper."""
    p = add(
        "plan-batch",
        "plan a dataset of grasps (npz shards) into result parts, on local cores or a cluster",
        cmd_plan_batch,
    )
    p.add_argument(
        "input",
        help="an .npz of points, normals, mu (wrench, f_min, f_max, torsional_friction: soft "
        "contacts) or a folder",
    )
    p.add_argument("output", help="the folder for part-*.npz and summary.json")
    p.add_argument("--workers", type=int, help="workers (default: every core)")
    p.add_argument("--engine", choices=("process", "dask", "ray"), default="process")
    p.add_argument("--chunk", type=int, help="grasps per task (default 2048)")
    p.add_argument("--resume", action="store_true", help="keep the parts already written")
    p.add_argument("--objective", choices=("norm", "margin"))
    p.add_argument("--margin", type=float, help="least stiffness eigenvalue [N·m/rad]")
    p.add_argument("--cone-margin", type=float, help="least distance to the cone surfaces [N]")
    p.add_argument("--solver", help="QP solver (default daqp)")
    p.add_argument("--no-stability", action="store_true", help="do not enforce sym K ⪰ margin")
