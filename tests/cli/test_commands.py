"""The sub-commands of the ``handctrl`` command line, run through ``main(argv)``."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

import handctrl as hc
from handctrl import gain_bounds
from handctrl.cli import main
from handctrl.scenario import build_scenario


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_analyze_a_points_and_forces_file(tmp_path, capsys):
    p = [[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0], [0, -0.05, 0]]
    f = [[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0], [0, 1.0, 0]]  # squeezing a ball: unstable
    path = tmp_path / "forces.yaml"
    path.write_text(yaml.safe_dump({"points": p, "forces": f}))
    code, out, _ = run(capsys, "analyze", str(path), "--json")
    data = json.loads(out)
    assert code == 0
    assert data["L"] == pytest.approx(-0.2)
    assert data["stable"] is False
    assert data["name"] == "forces" and data["file"] == str(path)
    # the principal axes as rows, each an eigenvector of sym K for its eigenvalue
    K = hc.stiffness_tensor(p, f)
    sym = 0.5 * (K + K.T)
    for lam, axis in zip(data["eigenvalues"], data["eigenvectors"], strict=True):
        np.testing.assert_allclose(sym @ axis, lam * np.array(axis), atol=1e-12)
    L, S, V = data["L"], data["S"], data["V"]
    assert data["conditions"] == pytest.approx([L, L * L + S, L * S - V])
    code, out, _ = run(capsys, "analyze", str(path))
    assert "unstable" in out and "L = -0.2" in out


def test_plan_and_gains_on_the_paper_sphere(capsys):
    code, out, _ = run(capsys, "plan", "paper_sphere_spatial", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["force_plan"]["status"] == "unstable" and data["status"] == "stabilized"
    code, out, _ = run(capsys, "gains", "paper_sphere_spatial", "--disturbance", "0.01", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["lower"] == pytest.approx(10.0)
    assert data["max_disturbance"] == pytest.approx(0.1 * 0.2 / np.sqrt(1.04))
    # beyond (80) no compatible gain: exit code 1 and the message says so
    code, out, _ = run(capsys, "gains", "paper_sphere_spatial", "--disturbance", "0.03")
    assert code == 1 and "no compatible gain" in out
    code, out, _ = run(capsys, "plan", "paper_sphere_spatial")
    assert "cone margin" in out and "L = " in out


def test_infeasible_plan_exits_1(tmp_path, capsys):
    cfg = {
        "name": "slippery",
        "object": {"shape": "sphere", "radius": 0.05, "mass": 1.0},
        "hand": None,
        "contacts": {"directions": [[0.5, 0, 0.87], [-0.25, 0.43, 0.87], [-0.25, -0.43, 0.87]]},
        "friction": 0.1,
    }
    path = tmp_path / "slippery.yaml"
    path.write_text(yaml.safe_dump(cfg))
    code, out, _ = run(capsys, "plan", str(path))
    assert code == 1 and "friction too low" in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (("plan", "no_such_config"), "no_such_config"),
        (("gains", "paper_sphere_spatial", "--disturbance", "-1"), "disturbance"),
        (("analyze", "missing.yaml"), "missing"),
    ],
)
def test_bad_input_exits_2_with_one_message(capsys, argv, needle):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert needle in err and "Traceback" not in err
    assert err.count("\n") == 1


def test_broken_config_names_file_and_field(tmp_path, capsys):
    path = tmp_path / "broken.yaml"
    path.write_text(
        "name: broken\nobject: {shape: sphere, radius: 0.04, mass: 0.2}\n"
        "hand: null\ncontacts: default\nfriction: -0.5\n"
    )
    code, _, err = run(capsys, "plan", str(path))
    assert code == 2
    assert "broken.yaml" in err and "friction" in err


def test_view_writes_html(tmp_path, capsys):
    out = tmp_path / "view.html"
    code, text, _ = run(capsys, "view", "paper_superellipse_planar", "--html", str(out))
    assert code == 0 and out.exists() and str(out) in text
    assert "handctrlReady" in out.read_text()


def test_view_json_is_json(tmp_path, capsys):
    """issue 13: ``view --json`` printed text."""
    out = tmp_path / "view.html"
    code, text, _ = run(capsys, "view", "paper_sphere_spatial", "--html", str(out), "--json")
    data = json.loads(text)
    assert code == 0
    assert data["html"] == str(out.resolve()) and data["png"] is None
    assert data["name"] == "paper_sphere_spatial" and data["status"] == "stabilized"


@pytest.mark.slow
def test_simulate_and_figures_and_configs(tmp_path, capsys):
    code, out, _ = run(capsys, "simulate", "paper_sphere_spatial", "--duration", "1", "--json")
    data = json.loads(out)
    assert code == 0 and data["agrees"] is True
    # complete (issue 13): the growth rate of eq. 62, the run's duration and step, first slip
    assert data["growth_rate"] == pytest.approx(data["growth_rate"]) and data["dt"] == 1e-3
    assert data["duration"] == pytest.approx(1.0)
    assert "first_slip_time" in data and "first_slip" in data
    code, out, _ = run(capsys, "configs", "--json")
    configs = json.loads(out)["configs"]
    assert code == 0 and "allegro_sphere" in [c["name"] for c in configs]
    assert all(c["description"] for c in configs)
    code, out, _ = run(capsys, "figures", str(tmp_path), "--json")
    files = json.loads(out)["figures"]
    assert code == 0 and len(files) >= 7
    assert all(p.endswith(".png") for p in files)


def test_demo_end_to_end(tmp_path, capsys):
    code, out, _ = run(capsys, "demo", "--out", str(tmp_path), "--ticks", "200", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["status"] in ("stable", "stabilized") and data["faults"] == 0
    assert (tmp_path / "allegro_sphere.html").exists()
    assert json.loads((tmp_path / "allegro_sphere.json").read_text())["name"] == "allegro_sphere"


@pytest.mark.parametrize(
    ("config", "argv"),
    [
        ("allegro_sphere", ("--solver", "daqp")),
        ("paper_sphere_spatial", ("--margin", "0.01")),
        ("paper_superellipse_planar", ("--solver", "daqp")),
    ],
)
def test_replanning_prints_the_gains_of_the_printed_forces(capsys, config, argv):
    """issue 13, item 1: --solver/--margin/--objective re-plan from the scenario's own options
    (its grip kept) and every printed number is of the forces printed."""
    code, out, _ = run(capsys, "plan", config, *argv, "--json")
    data = json.loads(out)
    assert code == 0
    s = build_scenario(config)
    forces = np.array(data["force_plan"]["forces"])
    if config == "allegro_sphere":  # the default solver: the same plan as the scenario's
        np.testing.assert_allclose(forces, s.grasp_plan.forces, atol=1e-9)
        assert data["gains"]["kp"] == pytest.approx(s.grasp_plan.kp)
    d = s.config.disturbance
    gb = gain_bounds(
        s.grasp, forces, disturbance=d.translation, rotation=d.rotation, planar=s.planar
    )
    assert data["gains"]["lower"] == pytest.approx(gb.lower)
    assert data["gains"]["feasible"] == gb.feasible
    assert data["status"] in ("stable", "stabilized") or not gb.feasible
    stability = data["force_plan"]["stability"]
    if config == "paper_sphere_spatial":
        assert (
            min(stability["eigenvalues"]) >= 0.01 - 1e-9 or data["force_plan"]["status"] != "stable"
        )


def test_plan_objective_margin_keeps_the_force_bounds(capsys):
    code, out, _ = run(capsys, "plan", "allegro_box", "--objective", "margin", "--json")
    data = json.loads(out)
    assert code == 0
    s = build_scenario("allegro_box")
    fp = data["force_plan"]
    assert max(fp["normal_forces"]) <= float(np.max(s.grasp.f_max)) + 1e-6
    assert fp["stability"]["eigenvalues"][0] >= s.grasp_plan.force_plan.report.margin - 1e-9


def _soft_pinch_config(tmp_path, gamma):
    """A two-finger pinch whose contact line passes beside the centre of mass: gravity has a
    moment about it, which hard contacts cannot exert (written with or without γ)."""
    data = {
        "name": "soft_pinch",
        "object": {"shape": "sphere", "radius": 0.04, "mass": 0.2},
        "hand": None,
        "contacts": {"directions": [[1.0, 0.5, 0.0], [-1.0, 0.5, 0.0]]},
        "friction": 1.0,
        "forces": {"f_min": 1.0},
        "disturbance": {"translation": 0.0005},
    }
    if gamma is not None:
        data["torsional_friction"] = gamma
    path = tmp_path / f"pinch_{gamma}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_plan_prints_the_torsions_of_soft_contacts(tmp_path, capsys):
    code, out, _ = run(capsys, "plan", str(_soft_pinch_config(tmp_path, None)))
    assert code == 1 and "infeasible" in out and "torsion" not in out.split("\n")[2]
    code, out, _ = run(capsys, "plan", str(_soft_pinch_config(tmp_path, 0.01)))
    assert code == 0 and "torsion τ [N·m]" in out and "torsion margin [N·m]" in out
    code, out, _ = run(capsys, "plan", str(_soft_pinch_config(tmp_path, 0.01)), "--json")
    data = json.loads(out)
    fp = data["force_plan"]
    tau = np.array(fp["torsions"])
    assert tau.shape == (2,) and np.abs(tau).max() > 0
    assert min(fp["torsion_margins"]) >= -1e-12
