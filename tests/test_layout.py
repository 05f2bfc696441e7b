"""The package layout: the import chain along the data flow, no cycles, no facades, no fragments.

Every import of every module counts, also those inside functions and under ``TYPE_CHECKING``:
a type-only import is still a dependency a reader has to follow.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import handctrl

PACKAGE = Path(handctrl.__file__).parent

#: The data flow, left to right: a package may import packages of its own rank or to its left.
CHAIN = {
    "errors": 0,
    "files": 0,
    "_validation": 0,
    "_resources": 0,
    "theory": 1,
    "planning": 2,
    "gains": 3,
    "shapes": 4,
    "hand": 5,
    "control": 6,
    "sim": 7,
    "viewer": 8,
    "scenario": 9,
    "cases": 10,
    "cli": 11,
}
#: ``figures`` sits beside the chain: it draws the theory, the gains and the shapes only.
FIGURES_MAY_IMPORT = {"errors", "_validation", "theory", "gains", "shapes", "planning", "figures"}
#: The only private modules: helpers every stage shares.
PRIVATE_OK = {"_validation", "_resources"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The handctrl modules ``name`` imports (resolved to modules or packages that exist)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            # ``from pkg import module`` depends on that module; ``from pkg import name`` on pkg
            targets = [
                f"{mod}.{a.name}" if f"{mod}.{a.name}" in MODULES else mod for a in node.names
            ]
        if isinstance(node, ast.ImportFrom) and [a.name for a in node.names] == ["__version__"]:
            continue  # the version string is the one thing the top-level package defines itself
        for t in targets:
            if t.split(".")[0] != "handctrl":
                continue
            while t and t not in MODULES:
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m.count(".") >= 1))
def test_imports_follow_the_data_flow(module):
    stage = _stage(module)
    if stage == "__main__":
        return
    bad = []
    for target in sorted(GRAPH[module]):
        other = _stage(target)
        if other == "":  # the top-level package: only its lazy loader may be imported
            bad.append(f"{target} (the top-level package; import the stage that defines it)")
        elif stage == "figures":
            if other not in FIGURES_MAY_IMPORT:
                bad.append(target)
        elif other == "figures":
            if stage not in ("cli", "cases"):
                bad.append(target)
        elif CHAIN[other] > CHAIN[stage]:
            bad.append(target)
        elif (
            module.startswith("handctrl.sim.")
            and not module.startswith("handctrl.sim.mujoco")
            and target.startswith("handctrl.sim.mujoco")
        ):
            bad.append(f"{target} (sim may not depend on its optional MuJoCo part)")
    assert not bad, f"{module} imports against the chain: {bad}"


def test_no_import_cycles():
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(GRAPH[m]):
            if state.get(t) == 1:
                cycles.append([*stack[stack.index(t) :], t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_no_private_fragments():
    private = [
        m
        for m in MODULES
        if any(p.startswith("_") and not p.startswith("__") for p in m.split(".")[1:])
        and m.split(".")[-1] not in PRIVATE_OK
    ]
    assert not private, f"private modules (split by concept, not by length): {private}"


def test_no_facade_modules():
    """A module that only re-exports names from elsewhere is a facade (``__init__`` aside)."""
    facades = []
    for name, path in MODULES.items():
        if path.name in ("__init__.py", "__main__.py"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        body = [
            n
            for n in tree.body
            if not (isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant))
            and not isinstance(n, (ast.Import, ast.ImportFrom))
            and not (
                isinstance(n, ast.Assign)
                and any(getattr(t, "id", "") == "__all__" for t in n.targets)
            )
        ]
        if not body:
            facades.append(name)
    assert not facades, f"facade modules: {facades}"


def _isort_key(name: str) -> tuple[int, list[int | str]]:
    """ruff's RUF022 order: CONSTANTS, then Classes, then functions, each in natural order
    (``figure3`` before ``figure10``)."""
    bare = name.strip("_")
    kind = 0 if bare.isupper() and len(bare) > 1 else 1 if bare[:1].isupper() else 2
    return (kind, [int(p) if p.isdigit() else p for p in re.split(r"(\d+)", name)])


@pytest.mark.parametrize(
    "package", sorted(m for m, p in MODULES.items() if p.name == "__init__.py")
)
def test_package_init_exports_an_alphabetical_all(package):
    module = __import__(package, fromlist=["__all__"])
    names = list(getattr(module, "__all__", []))
    assert names, f"{package} has no __all__"
    assert names == sorted(names, key=_isort_key), f"{package}.__all__ is not sorted"
    assert module.__doc__ and "May import" in module.__doc__, f"{package}: say what it may import"
