"""Text and JSON output of the command line: numbers, tables, the inf/nan convention, bench."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

import handctrl as hc
from handctrl.cli import main
from handctrl.cli.bench import BenchResult, run_benchmarks
from handctrl.cli.output import clean, fmt, report_lines, signed, table
from handctrl.files import json_ready


def test_numbers_never_read_minus_zero():
    assert fmt(-0.0) == "0" and fmt(0.0) == "0"
    assert fmt(-1e-30, 4) == "-1e-30"  # a tiny number is not zero
    assert fmt(float("inf")) == "inf" and fmt(-math.inf) == "-inf" and fmt(math.nan) == "nan"
    assert fmt(None) == "-" and fmt(np.float64(2.5)) == "2.5" and fmt(True) == "True"
    assert signed(0.0) == "0" and signed(-0.0) == "0"
    assert signed(0.25) == "+0.25" and signed(-0.25) == "-0.25"


def test_report_lines_have_no_signed_zero():
    # an in-plane squeeze: V = det M = 0 (and -0.0 with these signs), an eigenvalue is 0
    p = [[0.1, 0, 0], [-0.1, 0, 0]]
    f = [[-1.0, 0, 0], [1.0, 0, 0]]
    rep = dataclasses.replace(
        hc.analyze_stability(p, f), V=-0.0, eigenvalues=np.array([-0.2, -0.0, 0.0])
    )
    text = "\n".join(report_lines(rep))
    assert not re.search(r"[-+]0(?![.\d])", text), text  # no "-0", no "+0"
    assert "V = 0" in text
    assert "  0 N·m/rad about" in text


def test_json_writes_inf_and_nan_distinctly():
    data = {"a": math.inf, "b": -math.inf, "c": math.nan, "d": np.array([1.0, np.inf]), "e": None}
    out = clean(data)
    assert out == {"a": "inf", "b": "-inf", "c": "nan", "d": [1.0, "inf"], "e": None}
    json.dumps(out, allow_nan=False)  # standard JSON
    assert json_ready((np.int64(3), np.bool_(True), np.float32(0.5))) == [3, True, 0.5]


def test_plan_json_spells_out_inf(capsys):
    code = main(["plan", "paper_superellipse_planar", "--json"])
    text = capsys.readouterr().out
    data = json.loads(text)  # standard JSON: no NaN/Infinity literals
    assert code == 0 and "Infinity" not in text and "NaN" not in text
    assert data["gains"]["max_disturbance"] == "inf"  # stable forces: any disturbance
    assert data["contacts"] == ["0", "1", "2", "3"]
    assert (
        data["force_plan"]["cuts"] == 0
        and len(data["force_plan"]["stability"]["eigenvectors"]) == 3
    )


def test_plan_json_names_the_fingers(capsys):
    main(["plan", "allegro_box", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert data["contacts"] == ["index", "middle", "ring", "thumb"]
    assert isinstance(data["force_plan"]["cuts"], int)
    gains = data["gains"]
    assert "paper_sufficient_upper" in gains and "paper_necessary_upper" in gains
    assert not any(k.startswith("upper_79") or k.startswith("upper_80") for k in gains)


def test_tables_align_names_left_and_numbers_right():
    text = table(("name", "value"), [("a", 1.5), ("long name", 10.25)])
    lines = text.splitlines()
    assert lines[0].startswith("name ") and lines[2].startswith("a ")
    assert lines[2].endswith("  1.5") and lines[3].endswith("10.25")


def test_bench_prints_its_table_once(capsys, monkeypatch):
    fake = [
        ("one", lambda reps, quick: [BenchResult("lsv", 1.5, "ms", "< 50 ms", True)]),
        ("two", lambda reps, quick: [BenchResult("step", 60.0, "µs", "<= 40 µs", False)]),
    ]
    import handctrl.cli.bench as bench

    monkeypatch.setattr(bench, "SECTIONS", tuple(fake))
    code = main(["bench", "--quick"])
    out, err = capsys.readouterr()
    assert code == 1  # a budget missed
    assert out.count("lsv") == 1 and out.count("step") == 1 and "MISSED" in out
    assert "1.5" not in err and "60" not in err  # progress says what, not the numbers
    assert "measuring one (1/2)" in err


def test_run_benchmarks_runs_the_sections_in_order():
    seen = []

    def section(name):
        return name, lambda reps, quick: seen.append((name, reps, quick)) or []

    assert run_benchmarks(quick=True, progress=False, sections=[section("a"), section("b")]) == []
    assert seen == [("a", 5, True), ("b", 5, True)]


@pytest.mark.parametrize("name", ["configs", "schema"])
def test_format_commands_print(capsys, name):
    assert main([name]) == 0
    assert capsys.readouterr().out.strip()
