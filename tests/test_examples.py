"""Every script in examples/ runs (as ``python examples/NAME.py``) and says what it should.

Each example is run in this process with ``runpy`` (``__name__ == "__main__"``, its own argv),
its exit code and its printed numbers checked against what the example claims in its docstring.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run(name: str, *argv: str, monkeypatch, capsys) -> tuple[int, str]:
    monkeypatch.setattr(sys, "argv", [str(EXAMPLES / name), *argv])
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    return int(exc.value.code or 0), capsys.readouterr().out


def test_every_example_has_a_test():
    tested = {
        "analyze_forces.py",
        "plan_forces.py",
        "size_gains.py",
        "place_and_control.py",
        "save_and_load_plan.py",
        "view_grasp.py",
        "mujoco_hold.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_analyze_forces(monkeypatch, capsys):
    code, out = run("analyze_forces.py", monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert "squeezed ball: L = -0.4" in out and "unstable for rotation" in out
    assert "with k_p = 100 N/m finger springs: stable" in out
    assert "stable for in-plane rotation" in out


def test_plan_forces(monkeypatch, capsys):
    code, out = run("plan_forces.py", monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert "ForcePlan(unstable" in out and "PlanCheck(ok=True" in out
    assert "re-planned under a push" in out


def test_size_gains(monkeypatch, capsys):
    code, out = run("size_gains.py", monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert "|Δx| ≤ 1 cm: k_p in (10, 19.61) N/m" in out
    assert "|Δx| ≤ 2.5 cm: no compatible gain" in out
    assert "largest disturbance any gain survives: 1.96 cm" in out
    assert "(79), (80): 16.7, 25 N/m" in out


def test_place_and_control(monkeypatch, capsys):
    code, out = run(
        "place_and_control.py", "--ticks", "200", monkeypatch=monkeypatch, capsys=capsys
    )
    assert code == 0
    assert "plan: stabilized by k_p" in out
    assert "200 ticks: median" in out and "fault=False" in out
    assert "after a NaN sample: q[0] is not finite" in out


def test_view_grasp(tmp_path, monkeypatch, capsys):
    code, out = run(
        "view_grasp.py",
        "--out",
        str(tmp_path),
        "--camera",
        "top",
        monkeypatch=monkeypatch,
        capsys=capsys,
    )
    assert code == 0
    for page in ("allegro_box.html", "astroid.html"):
        assert (tmp_path / page).stat().st_size > 100_000
    assert "allegro_box: stabilized by k_p" in out and "1 N = 2 cm" in out
    assert "astroid: stable for in-plane rotation" in out


def test_save_and_load_plan(tmp_path, monkeypatch, capsys):
    code, out = run(
        "save_and_load_plan.py",
        "--out",
        str(tmp_path),
        "--ticks",
        "200",
        monkeypatch=monkeypatch,
        capsys=capsys,
    )
    assert code == 0
    assert (tmp_path / "allegro_sphere.plan.json").is_file()
    assert (tmp_path / "allegro_sphere.controller.json").is_file()
    assert "loaded stabilized by k_p" in out and "fault=False" in out


@pytest.mark.mujoco
def test_mujoco_hold(monkeypatch, capsys):
    code, out = run("mujoco_hold.py", "--duration", "1.0", monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert ": held" in out
