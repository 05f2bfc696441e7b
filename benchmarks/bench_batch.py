"""Batch planning throughput: arrays on 1 and 2 processes, Dask and Ray local clusters (same
arrays), files to files with the resident memory of every process, and projections.

Issue 11 rows: ``plan_many``/batch planning >= 10 000 grasps/s/core and >= 1.8x on 2 cores;
planning 10^7 grasps from a file within 1 GiB of resident memory beyond the output; a projected
wall time for 427 M grasps (DexGraspNet 2.0) on 64 cores.

Also the cost of soft rows (torsional friction), which have no compiled path.

Run:  python benchmarks/bench_batch.py [--batch 6000] [--file-rows 200000] [--engines] [--soft 300]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make the repository root importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import handctrl as hc
from handctrl.cases import random_grasps
from handctrl.planning.shards import peak_rss


def dataset(count: int, seed: int = 0) -> dict[str, np.ndarray]:
    gs = random_grasps(seed, count, 4, kind="tripod", mu=0.8, mass=0.2)
    return {
        "points": np.stack([g.points for g in gs]),
        "normals": np.stack([g.normals for g in gs]),
        "mu": np.full(count, 0.8),
        "wrench": np.stack([g.wrench for g in gs]),
        "f_max": np.full(count, 20.0),
    }


def timed(fn) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def arrays(batch: int) -> dict[str, float]:
    """plan_batch on 1 and 2 local processes (interleaved, best of 3), and the cost split."""
    data = dataset(batch)
    best: dict[int, float] = {1: np.inf, 2: np.inf}
    ref = None
    for _ in range(3):
        for w in (1, 2):
            dt, bp = timed(lambda w=w: hc.plan_batch(**data, workers=w))
            best[w] = min(best[w], dt)
            if ref is None:
                ref = bp
            else:
                assert np.array_equal(bp.status, ref.status)
    rate1, rate2 = batch / best[1], batch / best[2]
    print(f"plan_batch, {batch} random 4-contact tripods ({ref.counts()})")
    print(f"  1 process : {rate1:8.0f} grasps/s")
    print(f"  2 process : {rate2:8.0f} grasps/s  ({rate2 / rate1:.2f}x)")
    its = float(np.mean(ref.iterations))
    print(f"  QP solves per grasp {its:.2f}, cut rounds {np.mean(ref.cuts):.2f}")
    return {"rate1": rate1, "rate2": rate2, "solves": its}


def soft(rows: int, gamma: float = 0.005) -> dict[str, float]:
    """Soft rows (torsional friction γ on every contact): plan_batch on 1 process beside a loop
    of plan_forces on the same grasps and the same rows hard on the compiled path (interleaved,
    best of 3): the cost of a soft row, which has no compiled path (planning/arrays.py)."""
    data = dataset(rows, seed=1)
    grasps = [
        hc.Grasp(data["points"][b], data["normals"][b], 0.8, data["wrench"][b], f_max=20.0,
                 torsional_friction=gamma)
        for b in range(rows)
    ]  # fmt: skip
    best = {"batch": np.inf, "loop": np.inf, "hard": np.inf}
    for _ in range(3):
        for key, fn in (
            ("batch", lambda: hc.plan_batch(**data, torsional_friction=gamma)),
            ("loop", lambda: [hc.plan_forces(g) for g in grasps]),
            ("hard", lambda: hc.plan_batch(**data)),
        ):
            dt, _ = timed(fn)
            best[key] = min(best[key], dt)
    per = {k: v / rows for k, v in best.items()}
    print(f"soft rows (γ = {gamma:g} m), {rows} random 4-contact tripods, 1 process")
    print(f"  plan_batch, soft    : {per['batch'] * 1e3:6.3f} ms a row")
    print(f"  loop of plan_forces : {per['loop'] * 1e3:6.3f} ms a row "
          f"(batch / loop {per['batch'] / per['loop']:.2f})")  # fmt: skip
    print(f"  plan_batch, hard    : {per['hard'] * 1e3:6.3f} ms a row "
          f"(soft / hard {per['batch'] / per['hard']:.1f}x)")  # fmt: skip
    return per


def engines(batch: int) -> dict[str, float]:
    """Dask distributed and Ray local clusters of 2 workers: start-up, throughput, same arrays."""
    from distributed import Client, LocalCluster

    data = dataset(batch)
    ref = hc.plan_batch(**data, workers=1)
    out: dict[str, float] = {}
    t0 = time.perf_counter()
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster,
        Client(cluster),
    ):
        start = time.perf_counter() - t0
        hc.plan_batch(**dataset(64, 1), engine="dask", workers=2)  # warm the workers
        dt, bp = timed(lambda: hc.plan_batch(**data, engine="dask", workers=2, chunk=512))
    same = np.array_equal(bp.status, ref.status) and np.array_equal(
        np.nan_to_num(bp.forces), np.nan_to_num(ref.forces)
    )
    out["dask"] = batch / dt
    print(f"dask LocalCluster(2): start {start:.2f} s, {batch / dt:8.0f} grasps/s, same: {same}")
    import ray

    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        start = time.perf_counter() - t0
        hc.plan_batch(**dataset(64, 1), engine="ray", workers=2)
        dt, bp = timed(lambda: hc.plan_batch(**data, engine="ray", workers=2, chunk=512))
    finally:
        ray.shutdown()
    same = np.array_equal(bp.status, ref.status)
    out["ray"] = batch / dt
    print(f"ray local (2 CPUs)  : start {start:.2f} s, {batch / dt:8.0f} grasps/s, same: {same}")
    return out


def files(rows: int, workers: int) -> dict[str, float]:
    """A file of ``rows`` grasps planned to parts: wall time and peak RSS of every process."""
    with tempfile.TemporaryDirectory() as tmp:
        base = dataset(min(rows, 20_000), 3)
        reps = -(-rows // base["points"].shape[0])
        data = {k: np.concatenate([v] * reps)[:rows] for k, v in base.items()}
        np.savez(f"{tmp}/in.npz", **data)
        size = Path(f"{tmp}/in.npz").stat().st_size
        del data, base
        rss0 = peak_rss()
        s = hc.plan_file(f"{tmp}/in.npz", f"{tmp}/out", workers=workers, progress=False)
        print(
            f"plan_file, {rows} grasps ({size / 2**20:.0f} MiB in), {workers} workers: "
            f"{s['seconds']:.1f} s ({rows / s['seconds']:.0f} grasps/s); peak RSS: main "
            f"{s['peak_rss'] / 2**20:.0f} MiB (before {rss0 / 2**20:.0f}), worker "
            f"{s['worker_peak_rss'] / 2**20:.0f} MiB"
        )
        return {"rate": rows / s["seconds"], "rss": max(s["peak_rss"], s["worker_peak_rss"])}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=6000)
    parser.add_argument("--file-rows", type=int, default=100_000)
    parser.add_argument("--engines", action="store_true", help="also Dask and Ray clusters")
    parser.add_argument("--soft", type=int, default=300, help="soft rows timed (0: none)")
    args = parser.parse_args(argv)
    a = arrays(args.batch)
    if args.soft:
        soft(args.soft)
    if args.engines:
        engines(args.batch)
    f = files(args.file_rows, 2)
    per_core = a["rate1"]
    hours = 427e6 / (per_core * 64 * 0.9) / 3600  # 90 % parallel efficiency on a cluster
    print(
        f"\nprojection: 427 M grasps on 64 cores at {per_core:.0f} grasps/s/core and 90 % "
        f"efficiency: {hours:.1f} h"
    )
    ok = per_core >= 10_000 and a["rate2"] / a["rate1"] >= 1.8 and f["rss"] < 2**30
    print("all budgets met" if ok else "BUDGET MISSED (see docs/batch.md for where the time goes)")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
