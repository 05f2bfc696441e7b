"""Plan many grasps: :func:`plan_many` for :class:`~handctrl.Grasp` objects (a list of
:class:`~handctrl.ForcePlan`), :func:`plan_batch` for arrays (a
:class:`~handctrl.planning.arrays.BatchPlan` of arrays), in order, on every core or on a cluster
(:mod:`~handctrl.planning.engines`), with a progress bar on long runs. Both give, row by row, the
plan :func:`~handctrl.plan_forces` gives; soft contacts (torsional friction) too.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from handctrl._validation import as_bool, as_int
from handctrl.errors import GraspError
from handctrl.planning.arrays import BatchInputs, BatchPlan, batch_inputs, plan_rows
from handctrl.planning.engines import chunk_rows, cpu_count, run_chunks
from handctrl.planning.grasp import Grasp
from handctrl.planning.options import PlanOptions
from handctrl.planning.planner import plan_forces
from handctrl.planning.result import ForcePlan

__all__ = ["plan_batch", "plan_many"]

#: Batches shorter than this never show a progress bar.
PROGRESS_MIN = 200


def _plan_chunk(grasps: Sequence[Grasp], options: PlanOptions) -> list[ForcePlan]:
    """Plan a chunk in one process (each grasp as :func:`plan_forces` plans it)."""
    return [plan_forces(g, options) for g in grasps]


def _workers(workers: Any) -> int:
    return cpu_count() if workers is None else as_int("workers", workers, minimum=1)


def _show(progress: Any, total: int) -> bool:
    if progress is None:
        return total >= PROGRESS_MIN and sys.stderr.isatty()
    return as_bool("progress", progress)


def plan_many(
    grasps: Iterable[Grasp],
    options: PlanOptions | None = None,
    *,
    workers: int | None = None,
    progress: bool | None = None,
    chunksize: int | None = None,
    **overrides: Any,
) -> list[ForcePlan]:
    r"""Plan the forces of many grasps; the plans come back in the order of ``grasps``.

    Parameters
    ----------
    grasps
        :class:`~handctrl.Grasp` objects (any mix of contact counts).
    workers
        Processes to use: ``None`` = every available core, 1 = in this process.
    progress
        Show a progress bar (tqdm, on stderr); ``None`` = only for batches of at least
        :data:`PROGRESS_MIN` grasps when stderr is a terminal.
    chunksize
        Grasps per task sent to a worker (default: about 8 tasks per worker).
    options, overrides
        The :class:`~handctrl.PlanOptions` of every plan, and fields replacing some of them.

    Notes
    -----
    Each plan is the one :func:`plan_forces` gives (each worker reuses one QP per problem size,
    from a cold start); soft grasps (``torsional_friction``) too, planned on the numpy path.
    For datasets, :func:`plan_batch` takes arrays and returns arrays, with no Python object per
    grasp.
    """
    opts = PlanOptions.resolve(options, overrides)
    items = list(grasps)
    for i, g in enumerate(items):
        if not isinstance(g, Grasp):
            raise GraspError("grasps", "Grasp objects", f"a {type(g).__name__} at item {i}")
    workers = min(_workers(workers), max(len(items), 1))
    show = _show(progress, len(items))
    if chunksize is None:
        size = max(1, -(-len(items) // (8 * workers)))
    else:
        size = as_int("chunksize", chunksize, minimum=1)
    chunks = [items[i : i + size] for i in range(0, len(items), size)]
    bar = _bar(len(items)) if show else None
    results: list[ForcePlan] = []
    try:
        if workers == 1:
            for chunk in chunks:
                results.extend(_plan_chunk(chunk, opts))
                if bar is not None:
                    bar.update(len(chunk))
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_plan_chunk, chunk, opts) for chunk in chunks]
                for chunk, fut in zip(chunks, futures, strict=True):
                    results.extend(fut.result())
                    if bar is not None:
                        bar.update(len(chunk))
    finally:
        if bar is not None:
            bar.close()
    return results


def _bar(total: int) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, unit="grasp", file=sys.stderr)


def plan_batch(
    points: Any,
    normals: Any,
    mu: Any,
    wrench: Any = None,
    f_min: Any = None,
    f_max: Any = None,
    options: PlanOptions | None = None,
    *,
    workers: int | None = 1,
    engine: str = "process",
    chunk: int | None = None,
    progress: bool | None = None,
    torsional_friction: Any = None,
    **overrides: Any,
) -> BatchPlan:
    r"""Plan B grasps of n contacts given as arrays; the results as arrays.

    Parameters
    ----------
    points, normals
        Contact points [m] and inward unit normals, (B, n, 3).
    mu
        Friction coefficients: a scalar, (B,) or (B, n).
    wrench
        The external wrenches [N, N·m]: (6,) for every row or (B, 6); default zero.
    f_min, f_max
        Normal-force bounds [N]: scalars, (B,) or (B, n) (defaults 0.1 N and +inf).
    options, overrides
        The :class:`~handctrl.PlanOptions` of every row, and fields replacing some of them.
    workers
        Processes (or cluster workers) to use; ``None`` = every core here.
    engine
        ``"process"`` (local processes; 1 worker = this process), ``"dask"`` or ``"ray"``
        (:mod:`~handctrl.planning.engines`).
    chunk
        Rows per task (default :func:`~handctrl.planning.engines.chunk_rows`).
    progress
        A tqdm progress bar on stderr (default: for long batches, on a terminal).
    torsional_friction
        Soft contacts: γ >= 0 [m], a scalar, (B,) or (B, n), with |τ_i| <= γ_i f_n,i for the
        torsion τ_i about each normal (:class:`~handctrl.Grasp`); default None: hard point
        contacts.

    Returns
    -------
    BatchPlan
        Forces (B, n, 3), status codes, λ_min, true-cone margins and residuals; every row is
        the plan :func:`plan_forces` gives for that grasp. :meth:`BatchPlan.check` re-verifies
        them from scratch.

    Notes
    -----
    Soft rows (some γ_i > 0) have no compiled path: the batch plans each of them with
    :func:`plan_forces` on its numpy path (at its speed, ``benchmarks/bench_batch.py --soft``;
    the same plan exactly; the hard rows of the same batch keep the compiled path), and the
    plan carries their torsions
    (:attr:`BatchPlan.torsions <handctrl.planning.arrays.BatchPlan.torsions>`,
    :mod:`~handctrl.planning.arrays`).
    """
    opts = PlanOptions.resolve(options, overrides)
    inputs = batch_inputs(points, normals, mu, wrench, f_min, f_max, torsional_friction)
    workers = _workers(workers)
    size = None if chunk is None else as_int("chunk", chunk, minimum=1)
    ranges = chunk_rows(inputs.size(), workers, size)
    parts = plan_inputs(inputs, opts, ranges, engine=engine, workers=workers, progress=progress)
    return BatchPlan.from_arrays(inputs, opts, parts)


def plan_inputs(
    inputs: BatchInputs,
    opts: PlanOptions,
    ranges: list[tuple[int, int]],
    *,
    engine: str,
    workers: int,
    progress: bool | None,
) -> dict[str, np.ndarray]:
    """Plan the row ranges of validated inputs on an engine; the joined result arrays."""
    calls = [(inputs.rows(lo, hi), opts) for lo, hi in ranges]
    bar = _bar(inputs.size()) if _show(progress, inputs.size()) else None
    try:
        results = run_chunks(
            plan_rows,
            calls,
            [hi - lo for lo, hi in ranges],
            engine=engine,
            workers=workers,
            progress=None if bar is None else bar.update,
        )
    finally:
        if bar is not None:
            bar.close()
    if not results:
        return plan_rows(inputs, opts)  # no rows: the empty arrays
    return {k: np.concatenate([r[k] for r in results]) for k in results[0]}
