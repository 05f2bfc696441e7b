"""Every ```python block of the README runs, and the numbers its comments state are printed."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
#: A number at the start of a comment: ``print(gains.lower)  # 10.0 N/m = f_n / a``.
STATED = re.compile(r"^\s*([-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?)\b")


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2
    assert [n for n in _stated_numbers(BLOCKS[0]) if n is not None] == [10.0, 19.6, 14.0, 0.0196]


def _stated_numbers(code: str) -> list[float | None]:
    """For each top-level ``print(...)`` in order: the number its trailing comment states."""
    lines = code.splitlines()
    out: list[float | None] = []
    for node in ast.parse(code).body:
        call = node.value if isinstance(node, ast.Expr) else None
        if isinstance(call, ast.Call) and getattr(call.func, "id", "") == "print":
            comment = lines[(node.end_lineno or node.lineno) - 1].partition("#")[2]
            found = STATED.match(comment)
            out.append(float(found.group(1)) if found else None)
    return out


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_a_readme_block_runs_and_prints_what_it_says(index, tmp_path, monkeypatch):
    code = BLOCKS[index]
    monkeypatch.chdir(tmp_path)  # a block that writes files writes them here
    printed: list[tuple[object, ...]] = []
    namespace = {"__name__": "__readme__", "print": lambda *args, **_: printed.append(args)}
    exec(compile(code, f"README.md block {index + 1}", "exec"), namespace)
    stated = _stated_numbers(code)
    assert len(printed) == len(stated)
    for args, number in zip(printed, stated, strict=True):
        if number is None or not isinstance(args[0], (int, float)):
            continue
        # the README rounds: agree to the digits it gives (at least 1 %)
        assert math.isclose(float(args[0]), number, rel_tol=1e-2, abs_tol=1e-12), (args, number)
