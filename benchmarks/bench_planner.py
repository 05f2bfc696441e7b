"""Force planner speed: issue 11's rows with the cvxpy + Clarabel anchor measured beside them
(block-interleaved: each side runs 25 calls in turn, under the same load, as in a loop over
grasps; the call-by-call figure, each call right after the other library's, is printed too),
plus the solvers' table and memory.

Rows (budgets of issue 11; the anchor is ``benchmarks/reference.py``: the same problem with
exact cones and LMI in cvxpy + Clarabel, compiled once with the wrench and the geometry as
parameters):

- ``plan_forces`` on a NEW 4-contact grasp (stability on): <= 100 µs and >= 20× the anchor;
- warm ``ForcePlanner.solve(wrench=...)``: <= 40 µs and >= 30× the anchor;
- warm re-plan as n grows 4 → 32 contacts: <= 2.5× (linear in n);
- batch planning (``plan_batch``; ``plan_many`` before it), 4-contact grasps: >= 10 000 grasps/s
  per core and >= 1.8× on 2 cores.

The cold-plan and batch rows are measured on every planner backend of the checkout
(``PlanOptions.backend``: the compiled kernel ``"numba"`` and the numpy path ``"numpy"``) side by
side, with the anchor in the same loop; the budgets are checked on the first (the default).

Run:  python benchmarks/bench_planner.py [--calls 300] [--batch 4000] [--replans 100000]
The same script runs on an older checkout (rows its API lacks are skipped), for "today" columns.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import handctrl as hc
from benchmarks.reference import ReferenceModel
from handctrl.cases import ball_grasp, box_grasp, plate_pinch, random_grasps


def wrenches(g: hc.Grasp, calls: int) -> list[np.ndarray]:
    out = []
    for k in range(calls):
        w = g.wrench.copy()
        w[:3] *= 1.0 + 0.1 * np.sin(0.7 * k)
        w[3:] += 1e-3 * np.array([np.cos(k), np.sin(k), 0.0])
        out.append(w)
    return out


def interleaved(ours, anchor, args: list) -> tuple[float, float]:
    """Medians [s] of ``ours(a)`` and ``anchor(a)`` called alternately over ``args``."""
    ours(args[0])
    anchor(args[0])
    t_ours, t_anchor = [], []
    for a in args:
        t0 = time.perf_counter()
        ours(a)
        t1 = time.perf_counter()
        anchor(a)
        t2 = time.perf_counter()
        t_ours.append(t1 - t0)
        t_anchor.append(t2 - t1)
    return float(np.median(t_ours)), float(np.median(t_anchor))


def median_time(fn, args: list) -> float:
    fn(args[0])
    times = []
    for a in args:
        t0 = time.perf_counter()
        fn(a)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def backends() -> list[str]:
    """The planner backends of this checkout (``PlanOptions.backend``): the compiled kernel
    first when Numba is installed, then the numpy path; [""] on a checkout without them.
    """
    fields = {f.name for f in dataclasses.fields(hc.PlanOptions)}
    if "backend" not in fields:
        return [""]
    return ["numba", "numpy"] if hc.PlanOptions(backend="auto").kernel else ["numpy"]


def _opts(backend: str) -> dict[str, str]:
    return {"backend": backend} if backend else {}


def interleaved_all(fns: list, args: list) -> list[float]:
    """Medians [s] of each of ``fns`` called in turn on every argument of ``args`` (call by
    call: each call runs right after the others' calls, with the caches they leave).
    """
    for fn in fns:
        fn(args[0])
    times: list[list[float]] = [[] for _ in fns]
    for a in args:
        for fn, t in zip(fns, times, strict=True):
            t0 = time.perf_counter()
            fn(a)
            t.append(time.perf_counter() - t0)
    return [float(np.median(t)) for t in times]


BLOCK = 25  # calls of one function in a row in block_interleaved


def block_interleaved(fns: list, args: list, block: int = BLOCK) -> list[float]:
    """Medians [s] of each of ``fns`` over ``args``, the functions taking turns block by block
    (``block`` consecutive arguments each): side by side in one run under the same load, each
    timed as it runs in a user's loop over many grasps (its own caches warm), not right after
    another library's call.
    """
    for fn in fns:
        fn(args[0])
    times: list[list[float]] = [[] for _ in fns]
    for start in range(0, len(args), block):
        chunk = args[start : start + block]
        for fn, t in zip(fns, times, strict=True):
            for a in chunk:
                t0 = time.perf_counter()
                fn(a)
                t.append(time.perf_counter() - t0)
    return [float(np.median(t)) for t in times]


def cold_plans(calls: int) -> dict[str, float]:
    """plan_forces on new 4-contact grasps (random tripods, stability on) on each backend, and
    the anchor, called in turn on every grasp.
    """
    grasps = random_grasps(1, calls, 4, kind="tripod", mu=0.8, mass=0.2)
    model = ReferenceModel(4, "norm")
    names = backends()
    fns = [lambda g, b=b: hc.plan_forces(g, **_opts(b)) for b in names]
    *ours, anchor = block_interleaved([*fns, lambda g: model.solve(g)], grasps)
    *cold_ours, cold_anchor = interleaved_all([*fns, lambda g: model.solve(g)], grasps)
    plans = [hc.plan_forces(g, **_opts(names[0])) for g in grasps[:100]]
    solves = float(np.median([p.iterations for p in plans]))
    stable = sum(p.status == "stable" for p in plans)
    for name, t, tc in zip(names, ours, cold_ours, strict=True):
        label = f" [{name}]" if name else ""
        print(
            f"plan_forces{label}, new 4-contact grasp: {t * 1e6:7.1f} µs, cvxpy+Clarabel "
            f"{anchor * 1e6:7.1f} µs, {anchor / t:5.1f}× (QP solves {solves:.0f}, "
            f"{stable}/100 stable)   budget <= 100 µs, >= 20×"
        )
        print(
            f"  call by call after each other's calls: {tc * 1e6:7.1f} µs vs "
            f"{cold_anchor * 1e6:7.1f} µs, {cold_anchor / tc:5.1f}×"
        )
    if len(ours) == 2:
        print(f"  compiled kernel vs numpy path: {ours[1] / ours[0]:.2f}× faster")
    return {"cold": ours[0], "cold_ratio": anchor / ours[0]}


def warm_plans(calls: int) -> dict[str, float]:
    """Warm re-plans with a varying wrench, plate pinch, vs the anchor."""
    g = plate_pinch()
    planner = hc.ForcePlanner(g)
    model = ReferenceModel(4, "norm")
    ws = wrenches(g, calls)
    ours, anchor = block_interleaved(
        [lambda w: planner.solve(wrench=w), lambda w: model.solve(g, wrench=w)], ws
    )
    cold_ours, cold_anchor = interleaved(
        lambda w: planner.solve(wrench=w), lambda w: model.solve(g, wrench=w), ws
    )
    print(
        f"ForcePlanner.solve(wrench=…), plate: {ours * 1e6:7.1f} µs, cvxpy+Clarabel "
        f"{anchor * 1e6:7.1f} µs, {anchor / ours:5.1f}×   budget <= 40 µs, >= 30×"
    )
    print(
        f"  call by call after each other's calls: {cold_ours * 1e6:7.1f} µs vs "
        f"{cold_anchor * 1e6:7.1f} µs, {cold_anchor / cold_ours:5.1f}×"
    )
    return {"warm": ours, "warm_ratio": anchor / ours}


def growth(calls: int) -> dict[str, float]:
    """Warm re-plans as the number of contacts grows (plate with n − 1 fingers on top)."""
    times = {}
    for n in (4, 8, 16, 32):
        g = plate_pinch(n)
        planner = hc.ForcePlanner(g)
        times[n] = median_time(lambda w, p=planner: p.solve(wrench=w), wrenches(g, calls))
    row = ", ".join(f"n={n}: {t * 1e6:.0f} µs" for n, t in times.items())
    ratio = times[32] / times[4]
    print(f"warm re-plan growth: {row}; 4 → 32: {ratio:.2f}×   budget <= 2.5×")
    return {"growth": ratio}


def batches(batch: int, repeats: int = 3) -> dict[str, float]:
    """Batch planning (plan_batch when available, else plan_many): each backend on 1 process and
    the first on 2, medians of ``repeats`` rounds taken in turn.
    """
    grasps = random_grasps(0, batch, 4, kind="tripod", mu=0.8, mass=0.2)
    arrays = None
    if hasattr(hc, "plan_batch"):
        arrays = {
            "points": np.stack([g.points for g in grasps]),
            "normals": np.stack([g.normals for g in grasps]),
            "mu": 0.8,
            "wrench": np.stack([g.wrench for g in grasps]),
            "f_max": 20.0,
        }
    names = backends()
    runs = [(b, 1) for b in names] + [(names[0], 2)]

    def run(backend: str, workers: int) -> float:
        t0 = time.perf_counter()
        if arrays is not None:
            hc.plan_batch(**arrays, workers=workers, **_opts(backend))
        else:
            hc.plan_many(grasps, workers=workers, progress=False)
        return batch / (time.perf_counter() - t0)

    run(names[0], 1)  # warm-up: the kernel loaded, the planners built
    samples: dict[tuple[str, int], list[float]] = {key: [] for key in runs}
    for _ in range(repeats):
        for key in runs:
            samples[key].append(run(*key))
    rates = {key: float(np.median(v)) for key, v in samples.items()}
    name = "plan_batch" if arrays is not None else "plan_many"
    one, two = rates[(names[0], 1)], rates[(names[0], 2)]
    for b in names:
        label = f" [{b}]" if b else ""
        print(f"{name}{label}, {batch} random 4-contact grasps, 1 worker: {rates[(b, 1)]:7.0f}/s")
    if len(names) == 2:
        print(f"  compiled kernel vs numpy path: {one / rates[(names[1], 1)]:.2f}× faster")
    print(
        f"{name} [{names[0] or 'default'}], 2 workers {two:7.0f}/s ({two / one:.2f}×)   "
        "budget >= 10 000/s/core, >= 1.8×"
    )
    return {"batch": one, "scaling": two / one}


def solvers(calls: int) -> None:
    """The daqp / proxqp / anchor table of the three canonical grasps (warm re-plans)."""
    print(f"\nwarm re-plans by solver, medians over {calls} calls [µs]")
    print(f"{'problem':<22} {'status':<9} {'daqp':>8} {'proxqp':>8} {'anchor':>9} {'ratio':>6}")
    for name, g in (
        ("plate pinch, 4", plate_pinch()),
        ("sphere, 4", ball_grasp()),
        ("box, 6", box_grasp()),
    ):
        ws = wrenches(g, calls)
        daqp, prox = hc.ForcePlanner(g), hc.ForcePlanner(g, solver="proxqp")
        model = ReferenceModel(g.n, "norm")
        t_d, t_ref = interleaved(
            lambda w, p=daqp: p.solve(wrench=w),
            lambda w, m=model, g=g: m.solve(g, wrench=w),
            ws[: max(30, calls // 5)],
        )
        t_p = median_time(lambda w, p=prox: p.solve(wrench=w), ws[: max(30, calls // 5)])
        status = daqp.solve().status
        print(
            f"{name:<22} {status:<9} {t_d * 1e6:8.1f} {t_p * 1e6:8.1f} {t_ref * 1e6:9.1f} "
            f"{t_ref / t_d:5.1f}×"
        )


def memory(replans: int) -> bool:
    """The traced heap across many re-plans; whether it stays flat."""
    g = plate_pinch()
    planner = hc.ForcePlanner(g)
    ws = wrenches(g, 1000)
    for w in ws:
        planner.solve(wrench=w)
    tracemalloc.start()
    base, _ = tracemalloc.get_traced_memory()
    for k in range(replans):
        planner.solve(wrench=ws[k % 1000])
    end, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"\n{replans} re-plans: traced heap {end - base:+d} B, peak {peak - base} B")
    return end - base < 64_000


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=300)
    parser.add_argument("--batch", type=int, default=4000)
    parser.add_argument("--replans", type=int, default=20_000)
    parser.add_argument("--quick", action="store_true", help="the issue's rows only")
    args = parser.parse_args(argv)
    r = cold_plans(args.calls)
    r |= warm_plans(args.calls)
    r |= growth(max(50, args.calls // 3))
    r |= batches(args.batch)
    budgets = {
        "cold plan <= 100 µs": r["cold"] <= 100e-6,
        "cold plan >= 20× anchor": r["cold_ratio"] >= 20.0,
        "warm re-plan <= 40 µs": r["warm"] <= 40e-6,
        "warm re-plan >= 30× anchor": r["warm_ratio"] >= 30.0,
        "growth 4 → 32 <= 2.5×": r["growth"] <= 2.5,
        "batch >= 10 000/s/core": r["batch"] >= 10_000,
        "batch >= 1.8× on 2 cores": r["scaling"] >= 1.8,
    }
    if not args.quick:
        solvers(args.calls)
        budgets["flat memory"] = memory(args.replans)
    missed = [k for k, ok in budgets.items() if not ok]
    print("\nall budgets met" if not missed else "\nMISSED: " + "; ".join(missed))
    return 0 if not missed else 1


if __name__ == "__main__":
    raise SystemExit(main())
