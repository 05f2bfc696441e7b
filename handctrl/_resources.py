"""Where the data the package ships lives (private): ``robots/`` and ``configs/``."""

from __future__ import annotations

import importlib.util
from pathlib import Path

__all__ = ["package_data_dir"]


def package_data_dir(package: str, folder: str) -> tuple[Path | None, list[Path]]:
    """The folder of YAML files shipped as package data ``package`` (a wheel install), else the
    top-level ``folder`` next to the package (a source checkout or an editable install).

    Returns (the first candidate holding ``*.yaml`` or None, every candidate looked at).
    """
    candidates = []
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    if spec is not None and spec.submodule_search_locations:
        candidates += [Path(p) for p in spec.submodule_search_locations]
    candidates.append(Path(__file__).resolve().parent.parent / folder)
    for path in candidates:
        if any(path.glob("*.yaml")):
            return path, candidates
    return None, candidates
