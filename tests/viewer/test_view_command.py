"""``handctrl view``: outputs in one predictable folder (never a new temporary folder per call),
``--json`` prints JSON, ``--camera``/``--azimuth``/``--elevation`` choose the view.
"""

from __future__ import annotations

import json
import tempfile

import numpy as np
import pytest

from handctrl.cli import main
from handctrl.viewer import view_direction

NAME = "paper_superellipse_planar"  # no hand: the quickest page to build


@pytest.fixture
def no_stray_temp(tmp_path, monkeypatch):
    """Run in an empty folder with the temporary folder redirected to an empty one."""
    work, temp = tmp_path / "work", tmp_path / "temp"
    work.mkdir()
    temp.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    yield work
    assert list(temp.iterdir()) == [], "view left files in the temporary folder"


def test_view_writes_to_one_predictable_file(no_stray_temp, capsys):
    for _ in range(2):
        assert main(["view", NAME]) == 0
    out = capsys.readouterr().out
    page = no_stray_temp / "handctrl-out" / f"{NAME}.html"
    assert page.is_file()
    assert out.count(f"view written to {page}") == 2  # the same file, overwritten
    assert [p.name for p in (no_stray_temp / "handctrl-out").iterdir()] == [f"{NAME}.html"]


def test_view_out_folder_and_html_path(no_stray_temp, capsys):
    assert main(["view", NAME, "--out", "pages/today"]) == 0
    assert (no_stray_temp / "pages" / "today" / f"{NAME}.html").is_file()
    assert main(["view", NAME, "--html", "mine.html"]) == 0
    assert (no_stray_temp / "mine.html").is_file()


def test_view_json_is_json(no_stray_temp, capsys):
    capsys.readouterr()
    assert main(["view", NAME, "--json", "--camera", "side"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["name"] == NAME
    assert data["status"] == "stable"
    assert data["html"] == str(no_stray_temp / "handctrl-out" / f"{NAME}.html")
    assert data["png"] is None
    np.testing.assert_allclose(data["camera"]["direction"], view_direction("side"), atol=1e-12)
    assert any(line.startswith("in-plane stiffness L =") for line in data["legend"])


def test_view_angles(no_stray_temp, capsys):
    assert main(["view", NAME, "--json", "--azimuth", "30", "--elevation", "-20"]) == 0
    data = json.loads(capsys.readouterr().out)
    want = view_direction(azimuth=30.0, elevation=-20.0)
    np.testing.assert_allclose(data["camera"]["direction"], want, atol=1e-12)
    position, target = np.array(data["camera"]["position"]), np.array(data["camera"]["target"])
    np.testing.assert_allclose((position - target) / np.linalg.norm(position - target), want)


def test_view_bad_camera_is_a_usage_error(no_stray_temp, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["view", NAME, "--camera", "below"])
    assert exc.value.code == 2
    assert main(["view", NAME, "--elevation", "120"]) == 2
    assert "elevation" in capsys.readouterr().err


@pytest.mark.browser
@pytest.mark.slow
def test_view_png_defaults_to_the_output_folder(no_stray_temp, capsys):
    assert main(["view", NAME, "--png"]) == 0
    png = no_stray_temp / "handctrl-out" / f"{NAME}.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_view_runs_with_warnings_as_errors(tmp_path):
    """meshcat imports pyzmq's deprecated zmq.eventloop.ioloop: under ``-W error`` that
    DeprecationWarning made ``handctrl view`` an internal error (found by the contract fuzz)."""
    import subprocess
    import sys

    page = tmp_path / "page.html"
    done = subprocess.run(
        [sys.executable, "-W", "error", "-m", "handctrl", "view", NAME, "--html", str(page)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert page.stat().st_size > 100_000
