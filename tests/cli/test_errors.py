"""Bad input on the command line (issue 13): exit code 2 and ONE line naming the file, the field
and its line — never a traceback, never exit 1 or 3 for what the user can fix.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from handctrl.cli import main
from handctrl.scenario import configs_dir


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def one_error(capsys, *argv) -> str:
    """Run, expect exit 2 and one line on stderr without a traceback; return that line."""
    code, _, err = run(capsys, *argv)
    assert code == 2, err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert err.startswith(f"handctrl {argv[0]}: error: ")
    return err.strip()


def shipped(name: str) -> str:
    return (configs_dir() / f"{name}.yaml").read_text(encoding="utf-8")


def line_of(text: str, needle: str) -> int:
    return next(i for i, s in enumerate(text.splitlines(), 1) if needle in s)


def edited(tmp_path: Path, name: str, old: str, new: str) -> tuple[Path, int]:
    """A copy of a shipped scenario with one line changed, and the number of that line."""
    text = shipped(name)
    line = line_of(text, old)
    lines = text.splitlines()
    lines[line - 1] = lines[line - 1].replace(old, new)
    path = tmp_path / f"{name}_edited.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path, line


# -- files -----------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["plan", "analyze", "gains", "view", "simulate"])
def test_a_file_that_is_not_utf8_names_the_file_and_the_byte(tmp_path, capsys, command):
    path = tmp_path / "latin1.yaml"
    path.write_bytes("name: café\nobject: {shape: sphere}\n".encode("latin-1"))
    err = one_error(capsys, command, str(path))
    assert str(path) in err and "UTF-8" in err and "line 1" in err


def test_a_points_file_error_names_the_file_field_and_line(tmp_path, capsys):
    path = tmp_path / "pts.yaml"
    path.write_text(
        "points: [[0.05, 0, 0], [-0.05, 0, 0], [0, 0.05, 0]]\n"
        "forces:\n  - [-1, 0, 0]\n  - [1, 0]\n  - [0, -1, 0]\n",
        encoding="utf-8",
    )
    err = one_error(capsys, "analyze", str(path))
    assert f"{path}: forces[1] (line 4):" in err


def test_a_points_file_without_forces_is_not_read_as_a_scenario(tmp_path, capsys):
    path = tmp_path / "pts.yaml"
    path.write_text("points: [[0.05, 0, 0], [-0.05, 0, 0]]\n", encoding="utf-8")
    err = one_error(capsys, "analyze", str(path))
    assert f"{path}: forces: required field is missing" in err
    assert "object:" not in err and "contacts" not in err


def test_a_points_file_with_other_counts_or_nan(tmp_path, capsys):
    path = tmp_path / "pts.yaml"
    path.write_text(
        "points: [[0.05, 0, 0], [-0.05, 0, 0]]\nforces: [[-1, 0, 0]]\n", encoding="utf-8"
    )
    err = one_error(capsys, "analyze", str(path))
    assert f"{path}: forces (line 2): expected 2 rows" in err
    path.write_text(
        "points: [[0.05, 0, 0], [-0.05, 0, 0]]\nforces: [[.nan, 0, 0], [1, 0, 0]]\n",
        encoding="utf-8",
    )
    err = one_error(capsys, "analyze", str(path))
    assert f"{path}: forces[0][0] (line 2): " in err and "finite" in err
    assert "index ()" not in err
    path.write_text(
        "points: [[0.05, 0, 0], [-0.05, 0, 0]]\nforces: [[-1, 0, 0], [1, 0, 0]]\nwrench: [1, 2]\n",
        encoding="utf-8",
    )
    err = one_error(capsys, "analyze", str(path))
    assert f"{path}: wrench (line 3): " in err


# -- fields that were blamed on the wrong field and line -------------------------------------
def test_friction_per_finger_names_friction_and_its_line(tmp_path, capsys):
    path, line = edited(tmp_path, "allegro_sphere", "friction: 1.0", "friction: [1, 1]")
    err = one_error(capsys, "plan", str(path))
    assert f"{path}: friction (line {line}): expected one number or 4" in err


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("f_max: 5.0", "f_max: 0.05", "forces.f_max"),
        ("f_max: 5.0", "f_max: [5, 5, 0.01, 5]", "forces.f_max[2]"),
    ],
)
def test_f_max_below_f_min_names_f_max(tmp_path, capsys, old, new, field):
    path, line = edited(tmp_path, "allegro_sphere", old, new)
    err = one_error(capsys, "plan", str(path))
    assert f"{path}: {field} (line {line}): expected f_max >= f_min" in err


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("radius: 0.04", "radius: 1e308", "object.radius"),
        ("mass: 0.2", "mass: 1e308", "object.mass"),
        ("grip: 2.0", "grip: 1e308", "forces.grip"),
        ("translation: 0.0005", "translation: 1e308", "disturbance.translation"),
        ("gravity: [0.0, 0.0, -9.81]", "gravity: [0.0, 0.0, -1e308]", "gravity[2]"),
        ("null_kp: 0.05", "null_kp: 1e308", "controller.null_kp"),
        ("radius: 0.04", "radius: .inf", "object.radius"),
        ("mass: 0.2", "mass: 1e400", "object.mass"),
    ],
)
def test_huge_numbers_name_their_field(tmp_path, capsys, old, new, field):
    path, line = edited(tmp_path, "allegro_sphere", old, new)
    err = one_error(capsys, "plan", str(path))
    assert f"{path}: {field} (line {line}): " in err


# -- outputs ---------------------------------------------------------------------------------
@pytest.mark.parametrize("ticks", ["0", "-5"])
def test_demo_ticks_must_be_positive(capsys, ticks, tmp_path):
    err = one_error(capsys, "demo", "--ticks", ticks, "--out", str(tmp_path))
    assert "ticks" in err and ticks in err


def test_an_output_folder_that_is_a_file(tmp_path, capsys):
    existing = tmp_path / "F"
    existing.write_text("")
    err = one_error(capsys, "figures", str(existing))
    assert str(existing) in err and "folder" in err
    err = one_error(capsys, "demo", "--out", str(existing))
    assert str(existing) in err and "folder" in err


def test_an_output_file_in_a_missing_folder(tmp_path, capsys):
    target = tmp_path / "no" / "such" / "plan.json"
    err = one_error(capsys, "plan", "paper_sphere_spatial", "--save", str(target))
    assert str(target) in err
    err = one_error(capsys, "plan", "paper_sphere_spatial", "--save", str(tmp_path / "p.txt"))
    assert ".json or .npz" in err


def test_a_closed_pipe_is_not_an_error():
    """``handctrl plan … --json | head`` printed a BrokenPipeError traceback."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "handctrl", "plan", "paper_sphere_spatial", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first byte
    err = proc.stderr.read().decode()
    assert proc.wait() == 0
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception ignored" not in err


def test_a_closed_pipe_keeps_the_exit_code(capsys, monkeypatch):
    class Closed:
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self):
            raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(sys, "stdout", Closed())
    assert main(["gains", "paper_sphere_spatial", "--disturbance", "0.03"]) == 1  # no window


# -- optional parts --------------------------------------------------------------------------
def test_no_chromium_exits_2_with_the_install_command(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("HANDCTRL_CHROMIUM", str(tmp_path / "no-chromium"))
    err = one_error(
        capsys,
        "view",
        "paper_sphere_spatial",
        "--html",
        str(tmp_path / "v.html"),
        "--png",
        str(tmp_path / "v.png"),
    )
    assert "apt-get install chromium" in err and "HANDCTRL_CHROMIUM" in err
    assert "no-chromium" in err and "the browser tests" not in err
    assert not (tmp_path / "v.html").exists()  # refused before any work


def test_no_mujoco_exits_2_with_the_install_command(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now fails
    err = one_error(capsys, "simulate", "allegro_sphere", "--engine", "mujoco")
    assert "pip install 'handctrl[sim]'" in err


# -- the scenario side of contact models and finger subsets ----------------------------------
def test_an_unavailable_contact_model_is_refused_not_computed_as_point(tmp_path, capsys):
    text = shipped("paper_sphere_spatial") + "contact_model: rolling\n"
    path = tmp_path / "paper_sphere_spatial_rolling.yaml"
    path.write_text(text, encoding="utf-8")
    err = one_error(capsys, "plan", str(path))  # a bare grasp has no pads
    assert f"{path}: contact_model (line {text.count(chr(10))}): " in err
    assert "it needs a hand" in err and "hand: null" in err
    err = one_error(capsys, "gains", "paper_sphere_spatial", "--contact-model", "rolling")
    assert "contact_model" in err and "it needs a hand" in err
    hand = tmp_path / "allegro_sphere_rolling.yaml"  # a hand scenario computes it
    hand.write_text(shipped("allegro_sphere") + "contact_model: rolling\n", encoding="utf-8")
    assert run(capsys, "plan", str(hand), "--json")[0] == 0
    path.write_text(shipped("paper_sphere_spatial") + "contact_model: sticky\n", encoding="utf-8")
    err = one_error(capsys, "plan", str(path))
    assert "contact_model" in err and "'point'" in err
    path.write_text(shipped("paper_sphere_spatial") + "contact_model: point\n", encoding="utf-8")
    assert run(capsys, "plan", str(path), "--json")[0] == 0
    # the model reaches the gain window (and its JSON)
    import json

    main(["plan", str(path), "--json"])
    assert json.loads(capsys.readouterr().out)["gains"]["contact_model"] == "point"


def test_fingers_are_checked_against_the_hand(tmp_path, capsys):
    base = shipped("allegro_sphere")
    path = tmp_path / "fingers.yaml"
    path.write_text(base + "fingers: [thumb, index, pinky]\n", encoding="utf-8")
    err = one_error(capsys, "plan", str(path))
    assert "fingers[2]" in err and "'pinky'" in err and "thumb" in err
    path.write_text(base + "fingers: [index, index]\n", encoding="utf-8")
    err = one_error(capsys, "plan", str(path))
    assert "fingers" in err and "more than once" in err
    path.write_text(base + "fingers: [index, middle, ring, thumb]\n", encoding="utf-8")
    assert run(capsys, "plan", str(path))[0] == 0  # every finger: as without the key
    path.write_text(base + "fingers: [thumb, index, middle]\n", encoding="utf-8")
    assert run(capsys, "plan", str(path))[0] == 0  # a subset: the ring finger idle
    path.write_text(
        base.replace("contacts: default", "contacts:\n  directions: [[0, 0, 1], [0, 1, 0]]")
        + "fingers: [thumb, index, middle]\n",
        encoding="utf-8",
    )
    err = one_error(capsys, "plan", str(path))  # 2 rays for 3 fingers
    assert "contacts.directions" in err and "expected 3 contacts" in err
