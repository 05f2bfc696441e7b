"""Tests of the engines: local processes and a local Dask cluster give the same arrays."""

from __future__ import annotations

import os

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import random_grasps
from handctrl.planning.batch import plan_batch
from handctrl.planning.engines import chunk_rows, run_chunks


def _arrays(count: int):
    gs = random_grasps(4, count, 4, kind="tripod", mu=0.8, mass=0.2)
    return {
        "points": np.stack([g.points for g in gs]),
        "normals": np.stack([g.normals for g in gs]),
        "mu": 0.8,
        "wrench": np.stack([g.wrench for g in gs]),
        "f_max": 20.0,
    }


def _same(a, b):
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(np.nan_to_num(a.forces), np.nan_to_num(b.forces))
    np.testing.assert_array_equal(np.nan_to_num(a.margin), np.nan_to_num(b.margin))


def test_chunks_cover_the_rows():
    assert chunk_rows(10, 2, 4) == [(0, 4), (4, 8), (8, 10)]
    assert chunk_rows(0, 2, None) == []
    ranges = chunk_rows(100_000, 2, None)
    assert ranges[0] == (0, 2048) and ranges[-1][1] == 100_000


@pytest.mark.slow
def test_two_processes_give_the_same_arrays():
    arrays = _arrays(60)
    one = plan_batch(**arrays, workers=1)
    two = plan_batch(**arrays, workers=2, chunk=7)
    _same(one, two)


@pytest.mark.slow
def test_a_local_dask_cluster_of_two_workers_gives_the_same_arrays():
    from distributed import Client, LocalCluster

    arrays = _arrays(40)
    local = plan_batch(**arrays, workers=1)
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster,
        Client(cluster),
    ):
        distributed = plan_batch(**arrays, engine="dask", workers=2, chunk=9)
    _same(local, distributed)
    assert distributed.check().ok
    # without a running client the engine starts (and stops) its own local cluster
    own = plan_batch(**arrays, engine="dask", workers=2, chunk=20)
    _same(local, own)


def test_unknown_engine_is_refused():
    with pytest.raises(hc.GraspError) as info:
        plan_batch(**_arrays(2), engine="spark")
    assert info.value.argument == "engine"


def test_process_workers_are_kept_between_calls_and_see_the_callers_environment(monkeypatch):
    """engine="process" keeps its pool between calls (the workers start once), each task runs
    with the caller's HANDCTRL_* variables of that call, and shutdown_workers stops the pool."""
    from handctrl.planning import shutdown_workers

    shutdown_workers()
    calls, sizes = [()] * 6, [1] * 6
    first = set(run_chunks(os.getpid, calls, sizes, workers=2))
    second = set(run_chunks(os.getpid, calls, sizes, workers=2))
    assert os.getpid() not in first
    # the same processes: a pool of two that restarted would show more than two (which of the two
    # runs the instant tasks of one call is the scheduler's choice)
    assert len(first | second) <= 2
    name = "HANDCTRL_TEST_ENGINE_VARIABLE"
    monkeypatch.setenv(name, "one")
    assert run_chunks(os.getenv, [(name,)] * 4, [1] * 4, workers=2) == ["one"] * 4
    monkeypatch.delenv(name)
    assert run_chunks(os.getenv, [(name,)] * 4, [1] * 4, workers=2) == [None] * 4
    shutdown_workers()
    third = set(run_chunks(os.getpid, calls, sizes, workers=2))
    assert not third & (first | second)  # new processes
    shutdown_workers()


def _fail(x):
    raise ValueError(f"chunk {x}")


def test_a_failed_call_drops_its_pool_and_the_next_call_runs():
    from handctrl.planning import shutdown_workers

    shutdown_workers()
    before = set(run_chunks(os.getpid, [()] * 4, [1] * 4, workers=2))
    with pytest.raises(ValueError, match="chunk"):
        run_chunks(_fail, [(1,), (2,)], [1, 1], workers=2)
    after = set(run_chunks(os.getpid, [()] * 4, [1] * 4, workers=2))
    assert not after & before
    shutdown_workers()
