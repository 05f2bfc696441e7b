"""``handctrl plan-batch IN OUT``: the summary, --json, exit codes."""

from __future__ import annotations

import json

import numpy as np

from handctrl.cases import random_grasps
from handctrl.cli.main import main


def _dataset(path, count=12):
    gs = random_grasps(0, count, 4, kind="tripod", mu=0.8, mass=0.2)
    np.savez(
        path,
        points=np.stack([g.points for g in gs]),
        normals=np.stack([g.normals for g in gs]),
        mu=0.8,
        wrench=np.stack([g.wrench for g in gs]),
        f_max=20.0,
    )


def test_plan_batch_prints_a_summary_and_json(tmp_path, capsys):
    _dataset(tmp_path / "in.npz")
    assert (
        main(["plan-batch", str(tmp_path / "in.npz"), str(tmp_path / "out"), "--workers", "1"]) == 0
    )
    out = capsys.readouterr().out
    assert "planned 12 of 12 grasps" in out and "stable" in out
    code = main(
        [
            "plan-batch",
            str(tmp_path / "in.npz"),
            str(tmp_path / "o2"),
            "--json",
            "--workers",
            "1",
            "--objective",
            "margin",
            "--chunk",
            "5",
        ]
    )
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["rows"] == 12 and summary["parts"] == 3
    assert summary["options"]["objective"] == "margin"
    assert sorted((tmp_path / "o2").glob("part-*.npz"))


def test_plan_batch_plans_soft_contacts(tmp_path, capsys):
    """A dataset with torsional_friction: the parts carry the planned torsions, each row that of
    plan_forces for the soft grasp."""
    import handctrl as hc

    gs = random_grasps(3, 6, 3, kind="tripod", mu=0.8, mass=0.2)
    moment = np.array([0.0, 0.0, 0.0, 0.02, 0.0, 0.0])
    np.savez(
        tmp_path / "in.npz",
        points=np.stack([g.points for g in gs]),
        normals=np.stack([g.normals for g in gs]),
        mu=0.8,
        wrench=np.stack([g.wrench + moment for g in gs]),
        f_max=20.0,
        torsional_friction=0.01,
    )
    args = ["plan-batch", str(tmp_path / "in.npz"), str(tmp_path / "out"), "--workers", "1"]
    assert main([*args, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["planned"] == 6
    with np.load(tmp_path / "out" / "part-00000.npz") as z:
        status, forces, torsions = z["status"], z["forces"], z["torsions"]
    names = ("stable", "unstable", "infeasible", "failed")
    for i, g in enumerate(gs):
        single = hc.plan_forces(g.replace(torsional_friction=0.01, wrench=g.wrench + moment))
        assert names[status[i]] == single.status
        if single.status != "infeasible":
            np.testing.assert_allclose(forces[i], single.forces, rtol=1e-9, atol=0)
            np.testing.assert_allclose(torsions[i], single.torsions, rtol=1e-9, atol=0)


def test_plan_batch_bad_input_exits_2(tmp_path, capsys):
    assert main(["plan-batch", str(tmp_path / "none.npz"), str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "none.npz" in err and len(err.strip().splitlines()) == 1
    _dataset(tmp_path / "in.npz")
    assert (
        main(["plan-batch", str(tmp_path / "in.npz"), str(tmp_path / "o"), "--workers", "0"]) == 2
    )
