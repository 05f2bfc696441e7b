r"""Where the chunks of a batch are planned: this process, a pool of local processes, or an
existing distributed engine — Dask distributed (chosen: measured in ``docs/batch.md``) or Ray.

Every engine runs the same task on every chunk — :func:`~handctrl.planning.arrays.plan_rows` on
arrays, or a shard task that reads its rows from a file and writes its results
(:mod:`~handctrl.planning.shards`) — and returns the chunks' results in order, so every engine
gives the same arrays. Chunks are
sized so that sending them costs little beside planning them (:func:`chunk_rows`); each worker
keeps its warm planners between chunks (one per problem size, module-level in the worker).
``engine="process"`` keeps its pool of local processes between calls (one pool per worker
count, like joblib's reusable executor): a dataset planned shard by shard, or batch after batch,
starts its workers (imports, the compiled kernel's load: about 0.5 s) once, not per call;
:func:`shutdown_workers` stops them (the interpreter's exit does too). A call that fails or is
interrupted drops its pool.

``engine="dask"`` uses the running :class:`distributed.Client` if there is one (a cluster:
``docs/batch.md``), else starts a local cluster of ``workers`` single-threaded processes for the
call. ``engine="ray"`` uses a running Ray (``ray.init(address=...)``) or starts a local one.
Both are the optional extra ``handctrl[cluster]``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Literal

from handctrl._validation import as_choice
from handctrl.errors import GraspError

__all__ = ["ENGINES", "Engine", "chunk_rows", "cpu_count", "run_chunks", "shutdown_workers"]

Engine = Literal["process", "dask", "ray"]
#: The engines a batch can run on.
ENGINES: tuple[Engine, ...] = ("process", "dask", "ray")
#: Rows per chunk by default: ~0.1–1 s of planning, ~100 kB to send.
CHUNK = 2048

Results = Iterator[tuple[int, dict[str, Any]]]


def cpu_count() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def chunk_rows(total: int, workers: int, chunk: int | None) -> list[tuple[int, int]]:
    """Row ranges [lo, hi) of at most ``chunk`` rows (default :data:`CHUNK`, fewer for small
    batches so that every worker gets about 4 chunks).
    """
    if chunk is None:
        chunk = max(1, min(CHUNK, -(-total // (4 * max(workers, 1)))))
    return [(lo, min(lo + chunk, total)) for lo in range(0, total, chunk)]


Task = Callable[..., Any]


def _serial(task: Task, calls: Sequence[tuple[Any, ...]]) -> Results:
    for i, args in enumerate(calls):
        yield i, task(*args)


#: The local pools, one per worker count, kept between calls (module doc).
_POOLS: dict[int, ProcessPoolExecutor] = {}


def shutdown_workers() -> None:
    """Stop the local worker processes that ``engine="process"`` keeps between calls (they
    hold their warm planners; they are also stopped when the interpreter exits).
    """
    while _POOLS:
        _, pool = _POOLS.popitem()
        pool.shutdown(wait=True, cancel_futures=True)


def _handctrl_environment() -> dict[str, str]:
    """The caller's ``HANDCTRL_*`` variables (e.g. $HANDCTRL_PLAN_BACKEND, read at each call)."""
    return {k: v for k, v in os.environ.items() if k.startswith("HANDCTRL_")}


def _in_environment(env: dict[str, str], task: Task, *args: Any) -> Any:
    """``task(*args)`` in a kept worker with the caller's ``HANDCTRL_*`` variables of this call
    (the worker was started by an earlier call, with the environment of then).
    """
    for key in [k for k in os.environ if k.startswith("HANDCTRL_") and k not in env]:
        del os.environ[key]
    os.environ.update(env)
    return task(*args)


def _processes(task: Task, calls: Sequence[tuple[Any, ...]], workers: int) -> Results:
    pool = _POOLS.get(workers)
    if pool is None:
        pool = _POOLS[workers] = ProcessPoolExecutor(max_workers=workers)
    env = _handctrl_environment()
    try:
        try:
            futures = [pool.submit(_in_environment, env, task, *args) for args in calls]
        except BrokenProcessPool:  # a worker of an earlier call died: a fresh pool
            pool.shutdown(wait=False, cancel_futures=True)
            pool = _POOLS[workers] = ProcessPoolExecutor(max_workers=workers)
            futures = [pool.submit(_in_environment, env, task, *args) for args in calls]
        for i, fut in enumerate(futures):
            yield i, fut.result()
    except BaseException:
        # a failed chunk, a dead worker or an interrupted caller: drop the pool (the next call
        # starts a new one) rather than leave it busy with this call's chunks
        if _POOLS.get(workers) is pool:
            del _POOLS[workers]
        pool.shutdown(wait=False, cancel_futures=True)
        raise


def _dask(task: Task, calls: Sequence[tuple[Any, ...]], workers: int) -> Results:
    try:
        from distributed import Client, LocalCluster, as_completed, get_client
    except ImportError:  # pragma: no cover - the extra is missing
        raise _missing("dask", "distributed") from None
    try:
        client, own = get_client(), None
    except ValueError:  # no client running: a local cluster for this call
        own = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(own)
    try:
        futures = [client.submit(task, *args, pure=False) for args in calls]
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            yield index[fut.key], fut.result()
    finally:
        if own is not None:
            client.close()
            own.close()


def _ray(task: Task, calls: Sequence[tuple[Any, ...]], workers: int) -> Results:
    try:
        import ray
    except ImportError:  # pragma: no cover - the extra is missing
        raise _missing("ray", "ray") from None
    own = not ray.is_initialized()
    if own:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(task)
        refs = [remote.remote(*args) for args in calls]
        index = {r: i for i, r in enumerate(refs)}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield index[done[0]], ray.get(done[0])
    finally:
        if own:
            ray.shutdown()


def _missing(engine: str, package: str) -> GraspError:
    return GraspError(
        "engine",
        f"{engine!r} with its package installed",
        f"no module {package!r}",
        detail=f"engine={engine!r} needs {package}: pip install 'handctrl[cluster]'",
    )


def run_chunks(
    task: Task,
    calls: Sequence[tuple[Any, ...]],
    sizes: Sequence[int],
    *,
    engine: str = "process",
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
) -> list[Any]:
    """Run ``task(*args)`` for every tuple of ``calls`` (chunks of ``sizes`` rows) on
    ``engine`` with ``workers`` workers; the results in order. ``progress(rows)`` is called as
    chunks finish. ``task`` must be a module-level function (it is sent to the workers).
    """
    name = as_choice("engine", engine, ENGINES)
    if name == "process" and (workers == 1 or len(calls) <= 1):
        stream = _serial(task, calls)
    elif name == "process":
        stream = _processes(task, calls, workers)
    elif name == "dask":
        stream = _dask(task, calls, workers)
    else:
        stream = _ray(task, calls, workers)
    out: list[Any] = [None] * len(calls)
    for i, result in stream:
        out[i] = result
        if progress is not None:
            progress(sizes[i])
    return out


def stderr_is_terminal() -> bool:
    """Whether progress bars should show by default."""
    return sys.stderr.isatty()
