"""Tests of planning from files to files: npz shards in, result parts out, bounded memory."""

from __future__ import annotations

import json

import numpy as np
import pytest

import handctrl as hc
from handctrl.cases import random_grasps
from handctrl.planning.batch import plan_batch
from handctrl.planning.shards import load_results, open_dataset, plan_file


def _write(path, count, seed=1, compressed=False, **extra):
    gs = random_grasps(seed, count, 4, kind="tripod", mu=0.8, mass=0.2)
    arrays = {
        "points": np.stack([g.points for g in gs]),
        "normals": np.stack([g.normals for g in gs]),
        "mu": 0.8,
        "wrench": np.stack([g.wrench for g in gs]),
        "f_max": 20.0,
    }
    arrays.update(extra)
    (np.savez_compressed if compressed else np.savez)(path, **arrays)
    return arrays


def test_a_file_is_planned_into_parts_equal_to_the_batch(tmp_path):
    arrays = _write(tmp_path / "in.npz", 50)
    summary = plan_file(tmp_path / "in.npz", tmp_path / "out", workers=1, chunk=16)
    assert summary["rows"] == summary["planned"] == 50 and summary["parts"] == 4
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["rows"] == 50
    got = load_results(tmp_path / "in.npz", tmp_path / "out")
    ref = plan_batch(**arrays)
    np.testing.assert_array_equal(got.status, ref.status)
    np.testing.assert_array_equal(np.nan_to_num(got.forces), np.nan_to_num(ref.forces))
    assert got.check().ok
    assert sum(summary["counts"].values()) == 50


def test_shards_compressed_or_not_and_resume(tmp_path):
    shards = tmp_path / "shards"
    shards.mkdir()
    a = _write(shards / "a.npz", 20, seed=2)
    b = _write(shards / "b.npz", 13, seed=3, compressed=True)
    assert [s.rows for s in open_dataset(shards)] == [20, 13]
    first = plan_file(shards, tmp_path / "out", workers=1, chunk=10)
    assert first["parts"] == 4
    (tmp_path / "out" / "part-00001.npz").unlink()
    again = plan_file(shards, tmp_path / "out", workers=1, chunk=10, resume=True)
    assert again["planned"] == 10  # only the missing part
    got = load_results(shards, tmp_path / "out")
    ref = np.concatenate([plan_batch(**a).status, plan_batch(**b).status])
    np.testing.assert_array_equal(got.status, ref)
    with pytest.raises(hc.GraspError, match="parts"):
        plan_file(shards, tmp_path / "out", workers=1)


def test_reading_a_chunk_reads_only_its_rows(tmp_path):
    arrays = _write(tmp_path / "in.npz", 40)
    (shard,) = open_dataset(tmp_path / "in.npz")
    part = shard.read(10, 17)
    np.testing.assert_array_equal(part.points, arrays["points"][10:17])
    np.testing.assert_array_equal(part.wrench, arrays["wrench"][10:17])
    np.testing.assert_array_equal(part.mu, 0.8)
    assert all(m.offset is not None for m in shard.members)  # np.savez stores: byte ranges


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ({"points": np.zeros((3, 4, 3))}, "normals"),
        ({"points": np.zeros((3, 4)), "normals": np.zeros((3, 4)), "mu": 0.5}, "points"),
        ({"extra": np.zeros(3)}, "lacks 'points'"),
        (
            {
                "points": np.zeros((3, 4, 3)),
                "normals": np.zeros((3, 4, 3)),
                "mu": 0.5,
                "extra": np.zeros(3),
            },
            "only the arrays",
        ),
    ],
)
def test_bad_files_name_the_file_and_the_array(tmp_path, content, match):
    path = tmp_path / "bad.npz"
    np.savez(path, **content)
    with pytest.raises(hc.GraspError, match=match) as info:
        plan_file(path, tmp_path / "out", workers=1)
    assert "bad.npz" in str(info.value)


def test_bad_values_in_a_shard_name_the_file(tmp_path):
    arrays = _write(tmp_path / "in.npz", 5)
    normals = arrays["normals"].copy()
    normals[3, 1] *= 2.0
    np.savez(tmp_path / "bad.npz", **{**arrays, "normals": normals})
    with pytest.raises(hc.GraspError) as info:
        plan_file(tmp_path / "bad.npz", tmp_path / "out", workers=1)
    assert "bad.npz" in info.value.argument and "normals" in info.value.argument
    assert "row 3" in str(info.value)
    with pytest.raises(hc.GraspError, match="input"):
        plan_file(tmp_path / "missing.npz", tmp_path / "out2", workers=1)


def test_a_soft_dataset_is_planned_with_its_torsions(tmp_path):
    """A shard with torsional_friction: the parts carry the torsions, load_results returns them
    and the batch plan's; a hard shard beside it reads γ = 0 and torsions 0."""
    shards = tmp_path / "shards"
    shards.mkdir()
    gs = random_grasps(7, 18, 4, kind="tripod", mu=0.8, mass=0.2)
    moment = np.array([0.0, 0.0, 0.0, 0.01, 0.0, 0.0])
    arrays = {
        "points": np.stack([g.points for g in gs]),
        "normals": np.stack([g.normals for g in gs]),
        "mu": 0.8,
        "wrench": np.stack([g.wrench + moment for g in gs]),
        "f_max": 20.0,
        "torsional_friction": np.where(np.arange(18) % 3 == 0, 0.0, 0.005)[:, None] * np.ones(4),
    }
    np.savez(shards / "a.npz", **arrays)
    hard = _write(shards / "b.npz", 6, seed=4)
    summary = plan_file(shards, tmp_path / "out", workers=1, chunk=7)
    assert summary["planned"] == 24
    got = load_results(shards, tmp_path / "out")
    ref = plan_batch(**arrays)
    assert got.check().ok and ref.torsions is not None
    np.testing.assert_array_equal(got.status[:18], ref.status)
    np.testing.assert_array_equal(np.nan_to_num(got.forces[:18]), np.nan_to_num(ref.forces))
    np.testing.assert_array_equal(np.nan_to_num(got.torsions[:18]), np.nan_to_num(ref.torsions))
    assert np.any(np.nan_to_num(np.abs(got.torsions[:18])) > 1e-6)
    np.testing.assert_array_equal(got.status[18:], plan_batch(**hard).status)
    np.testing.assert_array_equal(got.torsions[18:][got.status[18:] <= 1], 0.0)
    with np.load(tmp_path / "out" / "part-00000.npz") as z:
        assert "torsions" in z
